//! The planner on random models: random graphs of actions, states and contexts, random tables,
//! regions and rates, and states that declare another as their derivative (the momentum rule's
//! second-order chains). Planning always returns, never panics, is never silent, and its work is bounded:
//! no chain holds the same subgoal twice (every loop is cut and reported) and none is longer than
//! the traversal's depth limit.
#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use qcm_algebra::{Sign, SignTuples};
use qcm_model::spec::{
    ActionSpec, ConditionSpec, DiscreteSpec, ModelSpec, RateSpec, RegionSpec, RelationSpec,
    StateSpec, TableSpec,
};
use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, Target};

const SIGNS: [&str; 5] = ["-", "0", "+", "-0", "?"];

/// Every row of a table over `n` parents, each output drawn from `outputs`.
fn rows(n: usize, outputs: &[u8]) -> TableSpec {
    let mut rows = Vec::new();
    for (idx, row) in SignTuples::new(n).iter().enumerate() {
        let key = Sign::format_row(&row);
        let out = SIGNS[usize::from(outputs[idx % outputs.len()]) % SIGNS.len()];
        rows.push((key, out.to_owned()));
    }
    TableSpec(rows)
}

/// A rate for every row of a table over `n` parents (some of them 0), drawn from `outputs`, so
/// that the momentum rule has accelerations to read.
fn rates(n: usize, outputs: &[u8]) -> std::collections::BTreeMap<String, RateSpec> {
    SignTuples::new(n)
        .iter()
        .enumerate()
        .map(|(idx, row)| {
            let byte = outputs[(idx + 1) % outputs.len()];
            let rate = RateSpec {
                per_s: f64::from(byte % 5) * 0.1,
                spread: f64::from(byte % 3) * 0.02,
            };
            (Sign::format_row(&row), rate)
        })
        .collect()
}

#[derive(Debug, Clone)]
struct Recipe {
    n_actions: usize,
    n_states: usize,
    n_discretes: usize,
    /// Per relation: parent choice bits, context choice, landmark, outputs.
    relations: Vec<(u8, u8, f64, Vec<u8>)>,
}

fn recipe() -> impl Strategy<Value = Recipe> {
    (1usize..=2, 1usize..=4, 0usize..=2).prop_flat_map(|(a, s, d)| {
        let rel = (
            any::<u8>(),
            any::<u8>(),
            -5.0f64..5.0,
            prop::collection::vec(any::<u8>(), 9),
        );
        prop::collection::vec(rel, s + d).prop_map(move |relations| Recipe {
            n_actions: a,
            n_states: s,
            n_discretes: d,
            relations,
        })
    })
}

fn model_of(r: &Recipe) -> ModelSpec {
    let actions: Vec<String> = (0..r.n_actions).map(|i| format!("a{i}")).collect();
    let states: Vec<String> = (0..r.n_states).map(|i| format!("s{i}")).collect();
    let discretes: Vec<String> = (0..r.n_discretes).map(|i| format!("k{i}")).collect();
    let observed: Vec<&String> = states.iter().chain(&discretes).collect();
    let mut relations = Vec::new();
    for (target, (parents_bits, context, landmark, outputs)) in observed.iter().zip(&r.relations) {
        let parents: Vec<String> = actions
            .iter()
            .enumerate()
            .filter(|(i, _)| parents_bits & (1 << i) != 0)
            .map(|(_, a)| a.clone())
            .collect();
        let n = parents.len();
        let ctx = observed[usize::from(*context) % observed.len()];
        let regions = if context % 3 == 0 {
            vec![RegionSpec {
                when: vec![],
                table: rows(n, outputs),
                rates: rates(n, outputs),
                ..Default::default()
            }]
        } else if ctx.starts_with('k') {
            vec![
                RegionSpec {
                    when: vec![(ctx.clone(), ConditionSpec::Is("0".to_owned()))],
                    table: rows(n, outputs),
                    rates: rates(n, outputs),
                    ..Default::default()
                },
                RegionSpec {
                    when: vec![(ctx.clone(), ConditionSpec::Is("+".to_owned()))],
                    table: rows(n, &outputs[3..]),
                    rates: rates(n, &outputs[3..]),
                    ..Default::default()
                },
            ]
        } else {
            vec![
                RegionSpec {
                    when: vec![(ctx.clone(), ConditionSpec::In(f64::NEG_INFINITY, *landmark))],
                    table: rows(n, outputs),
                    rates: rates(n, outputs),
                    ..Default::default()
                },
                RegionSpec {
                    when: vec![(ctx.clone(), ConditionSpec::In(*landmark, f64::INFINITY))],
                    table: rows(n, &outputs[4..]),
                    rates: rates(n, &outputs[4..]),
                    ..Default::default()
                },
            ]
        };
        relations.push(RelationSpec {
            target: format!("d_{target}"),
            parents,
            regions,
            ..Default::default()
        });
    }
    ModelSpec {
        name: "random".to_owned(),
        actions: actions
            .iter()
            .map(|name| ActionSpec {
                name: name.clone(),
                values: "?".to_owned(),
                doc: String::new(),
            })
            .collect(),
        states: states
            .iter()
            .enumerate()
            .map(|(i, name)| StateSpec {
                name: name.clone(),
                min: f64::NEG_INFINITY,
                max: f64::INFINITY,
                angle: false,
                unit: String::new(),
                bearing: None,
                // Some states declare the next one as their derivative (a second-order chain).
                derivative: (states.len() > 1 && r.relations[i].0 & 0x80 != 0)
                    .then(|| states[(i + 1) % states.len()].clone()),
                says: None,
                doc: String::new(),
            })
            .collect(),
        discretes: discretes
            .iter()
            .map(|name| DiscreteSpec {
                name: name.clone(),
                values: "0+".to_owned(),
                says: Default::default(),
                doc: String::new(),
            })
            .collect(),
        relations,
        ..Default::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn planning_on_random_models_returns_is_never_silent_and_is_bounded(
        recipe in recipe(),
        values in prop::collection::vec(prop_oneof![Just(0.0), Just(1.0), -5.0f64..5.0], 6),
        goal_var in 0usize..6,
        goal_value in -5.0f64..5.0,
    ) {
        let spec = model_of(&recipe);
        let Ok(model) = qcm_model::Model::from_spec(&spec) else {
            // A random graph can be invalid (a cycle, say); the loader says so, which other
            // tests cover.
            return Ok(());
        };
        let observed: Vec<_> = model.observed().collect();
        let mut value_of = std::collections::BTreeMap::new();
        for (id, v) in observed.iter().zip(&values) {
            let var = model.var(*id);
            let v = if var.kind == qcm_model::VarKind::Discrete { f64::from(u8::from(*v > 0.5)) } else { *v };
            value_of.insert(model.name(*id).to_owned(), v);
        }
        let state = State::from_fn(&model, |name| value_of.get(name).copied());
        let target_var = observed[goal_var % observed.len()];
        let target = if model.var(target_var).kind == qcm_model::VarKind::Discrete {
            Target::Sign(if goal_value > 0.0 { Sign::Plus } else { Sign::Zero })
        } else {
            Target::Approx { value: goal_value, tolerance: 0.1 }
        };
        let goal = Goal(vec![Subgoal::new(&model, model.name(target_var), target).unwrap()]);
        let options = PlanOptions::default();
        let plan = Planner::with_options(&model, options).plan(&goal, &state);
        prop_assert!(plan.attained || !plan.proposals.is_empty() || !plan.blocked.is_empty() || !plan.waiting.is_empty());
        let chains = plan.proposals.iter().map(|p| &p.chain).chain(plan.blocked.iter().map(|b| &b.chain)).chain(plan.waiting.iter());
        for chain in chains {
            prop_assert!(chain.len() <= options.max_depth + 1, "a chain of {}", chain.len());
            // A loop's last link repeats an earlier one and is cut there; before it, no subgoal
            // appears twice.
            let body = &chain[..chain.len().saturating_sub(1)];
            for (i, a) in body.iter().enumerate() {
                prop_assert!(!body[i + 1..].iter().any(|b| b.subgoal == a.subgoal), "a subgoal twice");
            }
        }
    }
}

/// The generator makes models whose plans go through the momentum rule (so the property above
/// judges it too).
#[test]
fn the_generator_makes_second_order_chains_that_the_momentum_rule_plans() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut with_momentum = 0;
    for _ in 0..400 {
        let recipe = recipe().new_tree(&mut runner).unwrap().current();
        let Ok(model) = qcm_model::Model::from_spec(&model_of(&recipe)) else {
            continue;
        };
        let Some(x) = model
            .observed()
            .find(|id| model.var(*id).derivative.is_some())
        else {
            continue;
        };
        let state = State::from_fn(&model, |_| Some(0.5));
        let target = Target::Approx {
            value: 3.0,
            tolerance: 0.1,
        };
        let goal = Goal(vec![Subgoal::new(&model, model.name(x), target).unwrap()]);
        let plan = Planner::new(&model).plan(&goal, &state);
        let momentum = plan
            .proposals
            .iter()
            .flat_map(|p| &p.chain)
            .any(|l| matches!(l.via, qcm_plan::Via::Momentum { .. }));
        with_momentum += usize::from(momentum);
    }
    assert!(
        with_momentum >= 20,
        "only {with_momentum} plans went through the momentum rule"
    );
}

/// The generator makes valid models (so the property above is not vacuous).
#[test]
fn the_generator_makes_valid_models() {
    let mut valid = 0;
    for seed in 0u8..50 {
        let recipe = Recipe {
            n_actions: 1 + usize::from(seed % 2),
            n_states: 1 + usize::from(seed % 4),
            n_discretes: usize::from(seed % 3),
            relations: (0..7)
                .map(|i| {
                    (
                        seed.wrapping_mul(7).wrapping_add(i),
                        seed.wrapping_add(i),
                        f64::from(seed) / 10.0 - 2.0,
                        (0..9).map(|j| seed.wrapping_mul(j + 3)).collect(),
                    )
                })
                .collect(),
        };
        if qcm_model::Model::from_spec(&model_of(&recipe)).is_ok() {
            valid += 1;
        }
    }
    assert!(valid >= 40, "only {valid} of 50 random models are valid");
}
