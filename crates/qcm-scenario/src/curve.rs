//! The learning curve: for each exploration policy, how many steps of exploration it takes
//! before the model learned from them completes the scenario's task, and how close that model is
//! to the scenario's own (hand-written) model at each checkpoint.

use std::fmt::Write as _;

use qcm_learn::{LearnOptions, Trace, learn};
use qcm_model::Model;

use crate::error::ScenarioError;
use crate::explore::{ExploreOptions, Policy, explore};
use crate::run::{Report, Scenario, run};

/// A run's subgoal chain as the planner pursued it: the (variable, action) of each entry on a
/// quantity (not on a discrete variable such as a grip, whose one-step entries depend on where a
/// model puts the grip's border), with the step it began. Two models give the same chain when
/// these agree; the targets' numbers (landmarks) may differ.
pub fn chain_signature(model: &Model, report: &Report) -> Vec<(String, String, u64)> {
    report
        .chain
        .iter()
        .filter_map(|entry| {
            let inner = entry.goal.split_once('(')?.1;
            let var = inner.split_once(" ->")?.0;
            let id = model.id(var)?;
            (model.var(id).kind != qcm_model::VarKind::Discrete)
                .then(|| (var.to_owned(), entry.action.clone(), entry.step))
        })
        .collect()
}

/// Whether two signatures name the same (variable, action) sequence, whatever the steps.
pub fn same_chain(a: &[(String, String, u64)], b: &[(String, String, u64)]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.0 == y.0 && x.1 == y.1)
}

/// One checkpoint of one policy.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// The policy.
    pub policy: Policy,
    /// Exploration steps learned from.
    pub steps: u64,
    /// Whether the learned model loaded (it always should; `false` names a learner bug).
    pub valid: bool,
    /// Whether the scenario, run with the learned model, attained its goal.
    pub success: bool,
    /// Whether that run's subgoal chain is the hand-written model's (see [`chain_signature`]).
    pub same_chain: bool,
    /// The run's outcome (`goal attained`, `step budget spent`, `no plan`).
    pub outcome: String,
    /// Share of the hand-written model's relations with the same parents and contexts.
    pub structure: f64,
    /// Share of truth-table rows that agree over the common landmark grid.
    pub rows: f64,
    /// The largest distance from a hand-written landmark to the nearest learned one.
    pub max_landmark_error: Option<f64>,
}

/// The first `n_rows` rows of a trace, episodes kept.
fn prefix(trace: &Trace, n_rows: u64) -> Trace {
    let mut out = Trace::new(trace.columns.clone());
    out.step_s = trace.step_s;
    let mut left = n_rows as usize;
    for episode in &trace.episodes {
        if left == 0 {
            break;
        }
        let take = episode.len().min(left);
        out.start_episode();
        for row in &episode[..take] {
            out.push(row.clone());
        }
        left -= take;
    }
    out
}

/// Explores once per policy up to the last checkpoint, then learns from each prefix and runs the
/// scenario with the learned model. `progress` is told each point as it is measured.
pub fn learning_curve(
    scenario: &Scenario,
    policies: &[Policy],
    checkpoints: &[u64],
    seed: u64,
    progress: &mut dyn FnMut(&CurvePoint),
) -> Result<Vec<CurvePoint>, ScenarioError> {
    let last = checkpoints.iter().copied().max().unwrap_or(0);
    let hand = chain_signature(&scenario.model, &run(scenario)?.report);
    let mut points = Vec::new();
    for &policy in policies {
        let mut options = ExploreOptions::new(last, policy);
        options.seed = seed;
        let exploration = explore(scenario, &options, &mut |_| {})?;
        for &steps in checkpoints {
            let trace = prefix(&exploration.trace, steps);
            let learned = learn(&exploration.schema, &trace, &LearnOptions::default())
                .map_err(|e| ScenarioError::Learn(e.to_string()))?;
            let point = match Model::from_spec(&learned.spec) {
                Ok(model) => {
                    let diff = qcm_model::diff(&scenario.model, &model);
                    let with_learned = scenario.with_model(model, learned.spec)?;
                    let outcome = run(&with_learned)?.report;
                    let mine = chain_signature(&with_learned.model, &outcome);
                    CurvePoint {
                        policy,
                        steps,
                        valid: true,
                        success: outcome.success,
                        same_chain: outcome.success && same_chain(&hand, &mine),
                        outcome: outcome.outcome,
                        structure: diff.structure_score(),
                        rows: diff.row_score(),
                        max_landmark_error: diff.max_landmark_error(),
                    }
                }
                Err(_) => CurvePoint {
                    policy,
                    steps,
                    valid: false,
                    success: false,
                    same_chain: false,
                    outcome: "learned model invalid".into(),
                    structure: 0.0,
                    rows: 0.0,
                    max_landmark_error: None,
                },
            };
            progress(&point);
            points.push(point);
        }
    }
    Ok(points)
}

/// The learning curve as a table: one line per checkpoint, then steps to the first success per policy.
pub fn curve_table(points: &[CurvePoint]) -> String {
    let mut out = format!(
        "{:<8} {:>8}  {:<18} {:>10} {:>9} {:>6} {:>13}\n",
        "policy", "steps", "outcome", "same chain", "structure", "rows", "max landmark"
    );
    for p in points {
        let landmark = p
            .max_landmark_error
            .map_or("unmatched".to_owned(), |e| format!("{e:.3}"));
        let _ = writeln!(
            out,
            "{:<8} {:>8}  {:<18} {:>10} {:>8.0}% {:>5.0}% {:>13}",
            format!("{:?}", p.policy).to_lowercase(),
            p.steps,
            p.outcome,
            if p.same_chain { "yes" } else { "no" },
            100.0 * p.structure,
            100.0 * p.rows,
            landmark
        );
    }
    out.push('\n');
    let mut policies: Vec<Policy> = Vec::new();
    for p in points {
        if !policies.contains(&p.policy) {
            policies.push(p.policy);
        }
    }
    for policy in policies {
        let mine: Vec<&CurvePoint> = points.iter().filter(|p| p.policy == policy).collect();
        let name = format!("{policy:?}").to_lowercase();
        match mine.iter().find(|p| p.success) {
            Some(p) => {
                let _ = writeln!(
                    out,
                    "{name}: the learned model first completes the task after {} exploration steps{}",
                    p.steps,
                    match mine.iter().find(|p| p.same_chain) {
                        Some(q) =>
                            format!(", with the hand-written model's chain after {}", q.steps),
                        None => ", never with the hand-written model's chain".to_owned(),
                    }
                );
            }
            None => {
                let max = mine.iter().map(|p| p.steps).max().unwrap_or(0);
                let _ = writeln!(
                    out,
                    "{name}: no learned model completed the task within {max} exploration steps"
                );
            }
        }
    }
    out
}
