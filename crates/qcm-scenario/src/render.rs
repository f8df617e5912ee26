//! Renderings of a run: the terminal summary, the subgoal chain, and the RON report. A report
//! holds what happened, typed (the outcome, each chain entry's variable, target and action
//! signs); this is where it becomes text.

use std::fmt::Write;

use qcm_agent::{ChainEntry, Outcome};
use serde::{Serialize, Serializer};

use crate::run::Report;

/// A chain entry's active subgoal in the paper's notation: `RangedGoal(dist_red -> [0.16, 0.24])`.
pub fn goal_text(entry: &ChainEntry) -> String {
    entry.target.render(&entry.var)
}

/// A chain entry's actions: `drive = -`, several joined by `, `.
pub fn action_text(entry: &ChainEntry) -> String {
    let actions: Vec<String> = entry
        .actions
        .iter()
        .map(|a| format!("{} = {}", a.action, a.sign))
        .collect();
    actions.join(", ")
}

/// The subgoal chain, one line per entry, in the paper's notation: `3. RangedGoal(dist_red -> [0, 0.24]) A: drive = 0`.
pub fn chain_text(report: &Report) -> String {
    let mut out = String::new();
    for (idx, e) in report.chain.iter().enumerate() {
        let _ = writeln!(
            out,
            "{}. {} A: {}{}",
            idx + 1,
            goal_text(e),
            action_text(e),
            corrections(e.corrections)
        );
    }
    out
}

fn corrections(n: u32) -> String {
    match n {
        0 => String::new(),
        1 => " (1 correction)".to_owned(),
        n => format!(" ({n} corrections)"),
    }
}

/// The summary printed by `cargo xtask run`: outcome, steps, the chain with steps, the plan in plain language.
pub fn summary(report: &Report) -> String {
    let mut out = String::new();
    let verdict = if report.success {
        "succeeded"
    } else {
        "failed"
    };
    let _ = writeln!(
        out,
        "scenario {} (model {}): {verdict}, {} after {} steps ({:.2} s simulated)",
        report.scenario,
        report.model,
        report.outcome.as_str(),
        report.steps,
        report.sim_seconds
    );
    if let Some(reference) = report.reference_steps {
        let ratio = report.steps as f64 / reference.max(1) as f64;
        let _ = writeln!(
            out,
            "turn-then-drive reference for this layout: {reference} steps; this run took {ratio:.2} times as many"
        );
    }
    let _ = writeln!(out, "\nsubgoal chain:");
    for (idx, e) in report.chain.iter().enumerate() {
        let _ = writeln!(
            out,
            "  {:>2}. {:<42} A: {:<10} (from step {}{})",
            idx + 1,
            goal_text(e),
            action_text(e),
            e.step,
            match e.corrections {
                0 => String::new(),
                1 => "; 1 correction".to_owned(),
                n => format!("; {n} corrections"),
            }
        );
    }
    let _ = writeln!(out, "\nplan in plain language:");
    for (idx, p) in report.plan.iter().enumerate() {
        let _ = writeln!(out, "  {}. {p}", idx + 1);
    }
    if !report.revisions.is_empty() {
        let _ = writeln!(out, "\nmodel revised while running:");
        for r in &report.revisions {
            let _ = writeln!(out, "  {r}");
        }
    }
    if !report.holds.is_empty() {
        let _ = writeln!(out, "\nheld on against turning to and fro:");
        for h in &report.holds {
            let _ = writeln!(out, "  {h}");
        }
    }
    if !report.why_not.is_empty() {
        let _ = writeln!(out, "\nno plan, because:");
        for w in &report.why_not {
            let _ = writeln!(out, "  - {w}");
        }
    }
    out
}

/// The report as RON, byte for byte the same for the same scenario.
pub fn report_ron(report: &Report) -> String {
    let config = ron::ser::PrettyConfig::new().struct_names(true);
    ron::ser::to_string_pretty(report, config)
        .unwrap_or_else(|e| format!("// report could not be written: {e}\n"))
}

/// A chain entry as the RON report writes it: the goal and the actions as text.
#[derive(Serialize)]
#[serde(rename = "ChainEntry")]
struct EntryRon<'a> {
    step: u64,
    var: &'a str,
    goal: String,
    action: String,
    says: &'a str,
    corrections: u32,
}

/// Writes a chain into the RON report, each entry's goal and actions as text.
pub(crate) fn chain_ron<S: Serializer>(chain: &[ChainEntry], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(chain.iter().map(|e| EntryRon {
        step: e.step,
        var: &e.var,
        goal: goal_text(e),
        action: action_text(e),
        says: &e.says,
        corrections: e.corrections,
    }))
}

/// Writes the outcome into the RON report as its text.
pub(crate) fn outcome_ron<S: Serializer>(outcome: &Outcome, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(outcome.as_str())
}
