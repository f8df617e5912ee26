//! The planner is never silent: for any state and any goal, a plan has a proposal, a blocked
//! branch with its reason, a branch the world completes by itself, or an attained goal. States are drawn on the model's landmarks as
//! often as between them, since a value exactly on a landmark shared by two regions is where a
//! subgoal can count as attained while its region is not the active one.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use proptest::prelude::*;
use qcm_algebra::{Interval, Sign};
use qcm_model::{Model, VarKind};
use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, Target};

mod common;

fn model() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/pick_and_place.ron");
    qcm_model::load_file(path).unwrap()
}

/// A value for each observed variable: a landmark, or a number drawn in its domain.
fn state(model: &Model, picks: &[(bool, usize, f64)]) -> State {
    let marks = common::landmarks(model);
    let mut values = vec![None; model.variables().len()];
    for (id, pick) in model.observed().zip(picks) {
        let var = model.var(id);
        let (on_landmark, which, unit) = *pick;
        let value = match var.kind {
            VarKind::Discrete => f64::from(u8::from(unit > 0.5)),
            _ if on_landmark && !marks[id.index()].is_empty() => {
                marks[id.index()][which % marks[id.index()].len()]
            }
            _ if var.angle => -180.0 + 360.0 * unit,
            _ => 3.0 * unit,
        };
        values[id.index()] = Some(value);
    }
    State::from_fn(model, |name| {
        model.id(name).and_then(|id| values[id.index()])
    })
}

/// A goal state on an observed variable: an approximate target, a range, or a sign.
fn goal_state(model: &Model, var_pick: usize, kind: u8, a: f64, b: f64) -> Subgoal {
    let ids: Vec<_> = model.observed().collect();
    let id = ids[var_pick % ids.len()];
    let var = model.var(id);
    let name = model.name(id);
    let scale = |u: f64| {
        if var.angle {
            -180.0 + 360.0 * u
        } else {
            3.0 * u
        }
    };
    let target = match (var.kind, kind % 3) {
        (VarKind::Discrete, _) | (_, 2) => {
            Target::Sign(if a > 0.5 { Sign::Plus } else { Sign::Zero })
        }
        (_, 0) => Target::Approx {
            value: scale(a),
            tolerance: 0.01 + b,
        },
        _ => {
            let (lo, hi) = (scale(a.min(b)), scale(a.max(b)));
            Target::Range(Interval::new(lo, hi).unwrap())
        }
    };
    Subgoal::new(model, name, target).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn every_plan_has_a_proposal_a_reason_or_an_attained_goal(
        picks in prop::collection::vec((any::<bool>(), 0usize..16, 0.0f64..1.0), 12),
        goals in prop::collection::vec((0usize..16, 0u8..3, 0.0f64..1.0, 0.0f64..1.0), 1..4),
        reach in any::<bool>(),
    ) {
        let model = model();
        let state = state(&model, &picks);
        let goal = Goal(goals.iter().map(|(v, k, a, b)| goal_state(&model, *v, *k, *a, *b)).collect());
        let options = PlanOptions { reach, step_s: Some(1.0 / 60.0), ..PlanOptions::default() };
        let plan = Planner::with_options(&model, options).plan(&goal, &state);
        prop_assert!(
            plan.attained || !plan.proposals.is_empty() || !plan.blocked.is_empty() || !plan.waiting.is_empty(),
            "silent plan for {:?} in {:?}",
            goal.0.iter().map(|g| g.render(&model)).collect::<Vec<_>>(),
            model.observed().map(|id| (model.name(id).to_owned(), state.get(id))).collect::<Vec<_>>()
        );
    }
}
