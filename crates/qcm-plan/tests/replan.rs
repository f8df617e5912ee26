//! The replanner returns exactly the planner's plan, state after state: random walks through the
//! repository's models (small steps, as a closed loop makes them, now and then onto a landmark,
//! discrete values flipping now and then), for goals on every kind of target, with the reach
//! rule and with the paper's anti-orbit rule. The walks are slow enough that plans are reused,
//! which the test also checks, so that it tests the reuse and not only the planning.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use proptest::prelude::Rng as _;
use proptest::test_runner::{RngAlgorithm, TestRng};
use qcm_algebra::{Condition, Interval, Sign};
use qcm_model::{Model, VarKind};
use qcm_plan::{Goal, PlanOptions, Planner, Replanner, State, Subgoal, Target};

fn model(name: &str) -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../models/{name}.ron"));
    qcm_model::load_file(path).unwrap()
}

/// Numbers uniform in [0, 1) from a seeded generator.
struct Rng(TestRng);

impl Rng {
    fn new(seed: u64) -> Rng {
        let mut bytes = [0u8; 32];
        bytes[..8].copy_from_slice(&seed.to_le_bytes());
        Rng(TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
    }

    fn next(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The finite landmarks of each variable, by index.
fn landmarks(model: &Model) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::new(); model.variables().len()];
    for relation in model.relations() {
        for (k, condition) in relation.regions.iter().flat_map(|r| &r.when.conditions) {
            if let Condition::InRange(range) = condition {
                out[k.index()].extend(
                    [range.min(), range.max()]
                        .into_iter()
                        .filter(|x| x.is_finite()),
                );
            }
        }
    }
    out
}

/// Goals on the first observed variables: an approximate value, a range, a sign, and two at once.
fn goals(model: &Model) -> Vec<Goal> {
    let ids: Vec<_> = model.observed().collect();
    let mut goals = Vec::new();
    for (i, id) in ids.iter().enumerate() {
        let var = model.var(*id);
        let target = match (var.kind, i % 3) {
            (VarKind::Discrete, _) => {
                Target::Sign(if i % 2 == 0 { Sign::Plus } else { Sign::Zero })
            }
            (_, 0) => Target::Approx {
                value: 0.2,
                tolerance: 0.02,
            },
            (_, 1) => Target::Range(Interval::new(-10.0, 10.0).unwrap()),
            _ => Target::Approx {
                value: 0.0,
                tolerance: 0.0,
            },
        };
        goals.push(Goal(vec![Subgoal::on(model, *id, target).unwrap()]));
    }
    for pair in goals.clone().windows(2) {
        goals.push(Goal(pair.iter().flat_map(|g| g.0.clone()).collect()));
    }
    goals
}

/// Walks `n_steps` states from a random start and checks every plan against the planner's, and
/// every plan known in part against the planner's first proposals (counted in `n_partial`).
/// Returns how many plans were reused.
fn walk(
    model: &Model,
    options: PlanOptions,
    goal: &Goal,
    (seed, n_steps): (u64, usize),
    n_partial: &mut u64,
) -> u64 {
    let planner = Planner::with_options(model, options);
    let mut replanner = Replanner::new(&planner, goal);
    // Another replanner asked only what is known, as the closed loop asks.
    let mut knower = Replanner::new(&planner, goal);
    let marks = landmarks(model);
    let mut rng = Rng::new(seed);
    let ids: Vec<_> = model.observed().collect();
    let mut values: Vec<f64> = ids
        .iter()
        .map(|id| match model.var(*id).kind {
            VarKind::Discrete => f64::from(u8::from(rng.next() < 0.5)),
            _ if model.var(*id).angle => -180.0 + 360.0 * rng.next(),
            _ => 2.0 * rng.next(),
        })
        .collect();
    for step in 0..n_steps {
        for (value, id) in values.iter_mut().zip(&ids) {
            let var = model.var(*id);
            let r = rng.next();
            *value = match var.kind {
                VarKind::Discrete if r < 0.01 => 1.0 - *value,
                VarKind::Discrete => *value,
                _ if r < 0.01 && !marks[id.index()].is_empty() => {
                    let m = &marks[id.index()];
                    m[(rng.next() * m.len() as f64) as usize % m.len()]
                }
                // Most steps move only some values, by a little.
                _ if r < 0.5 => *value,
                _ if var.angle => qcm_plan::wrap_deg(*value + 4.0 * (rng.next() - 0.5)),
                _ => (*value + 0.02 * (rng.next() - 0.5)).max(0.0),
            };
        }
        let state = State::from_fn(model, |name| {
            let id = model.id(name)?;
            ids.iter().position(|k| *k == id).map(|i| values[i])
        });
        let plan = planner.plan(goal, &state);
        let at = format!("step {step} of seed {seed}, goal {goal:?}");
        assert_eq!(*replanner.plan(&state), plan, "{at}");
        let known = knower.known(&state);
        if known.complete {
            assert_eq!(*known.plan, plan, "{at}");
        } else {
            assert!(plan.proposals.starts_with(&known.plan.proposals), "{at}");
            assert!(!known.plan.proposals.is_empty() && !plan.attained, "{at}");
            *n_partial += 1;
        }
    }
    replanner.n_reused()
}

#[test]
fn the_replanner_gives_the_planners_plans() {
    let reach = PlanOptions {
        step_s: Some(1.0 / 60.0),
        face_floor_deg: 1.0,
        ..PlanOptions::default()
    };
    let anti_orbit = PlanOptions {
        anti_orbit_tolerance: Some(5.0),
        ..PlanOptions::default()
    };
    let mut n_partial = 0;
    for name in ["pick_and_place", "learned_guided", "tank", "thermostat"] {
        let model = model(name);
        let mut n_reused = 0;
        for (g, goal) in goals(&model).iter().enumerate() {
            for (o, options) in [reach, anti_orbit].into_iter().enumerate() {
                let seed = 1 + (g * 2 + o) as u64;
                n_reused += walk(&model, options, goal, (seed, 300), &mut n_partial);
            }
        }
        assert!(n_reused > 0, "{name}: no plan was reused");
    }
    assert!(n_partial > 0, "no plan was known in part");
}
