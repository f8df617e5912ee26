//! Renderings of a run: the terminal summary, the subgoal chain, and the RON report.

use std::fmt::Write;

use crate::run::Report;

/// The subgoal chain, one line per entry, in the paper's notation: `3. RangedGoal(dist_red -> [0, 0.24]) A: drive = 0`.
pub fn chain_text(report: &Report) -> String {
    let mut out = String::new();
    for (idx, e) in report.chain.iter().enumerate() {
        let _ = writeln!(
            out,
            "{}. {} A: {}{}",
            idx + 1,
            e.goal,
            e.action,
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
        report.scenario, report.model, report.outcome, report.steps, report.sim_seconds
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
            e.goal,
            e.action,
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
