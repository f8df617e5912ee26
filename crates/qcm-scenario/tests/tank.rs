//! The second world end to end: explore the tank (babbling, or curious), learn a model from the trace, and attain a
//! goal that needs a context first (heat from a level below the heater: fill first) with the
//! learned model alone. No line of the planner, the learner or the agent loop knows the tank.

use std::path::Path;

use qcm_scenario::{ExploreOptions, LearnOptions, Policy, Scenario, explore};

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/tank")
        .join(name);
    Scenario::load(path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_model_learned_from_babbling_in_the_tank_fills_before_it_heats() {
    fills_before_it_heats(Policy::Babble, 20_000);
}

/// The curious explorer is the agent's, generic over worlds: it explores the tank as it explores
/// the robot's world, from the values and its own model alone.
#[test]
fn a_model_learned_from_curious_exploration_of_the_tank_fills_before_it_heats() {
    fills_before_it_heats(Policy::Curious, 8_000);
}

fn fills_before_it_heats(policy: Policy, steps: u64) {
    let heat = scenario("heat_from_low.ron");
    let exploration =
        explore(&heat, &ExploreOptions::new(steps, policy), &mut |_| {}).expect("explores");
    let learned = qcm_learn::learn(
        &exploration.schema,
        &exploration.trace,
        &LearnOptions::default(),
    )
    .expect("learns");
    let model = qcm_model::Model::from_spec(&learned.spec).expect("valid model");
    // The heater's context was learned: the change of the temperature depends on the level.
    let d_temp = model.id("d_temp").expect("d_temp");
    let relation = model.relation_for(d_temp).expect("a learned relation");
    assert!(
        relation
            .context_vars()
            .contains(&model.id("level").expect("level")),
        "{:?}",
        relation.context_vars()
    );
    let with_learned = heat.with_model(model, learned.spec).expect("binds");
    let report = qcm_scenario::run(&with_learned).expect("runs").report;
    let text = qcm_scenario::chain_text(&report);
    assert!(report.success, "{}\n{text}", report.outcome.as_str());
    assert_eq!(report.chain[0].var, "level", "{text}");
    assert_eq!(
        report.chain.last().map(|e| e.var.as_str()),
        Some("temp"),
        "{text}"
    );
}

#[test]
fn the_guided_tour_explores_the_robots_world_only() {
    let heat = scenario("heat_from_low.ron");
    let error = explore(
        &heat,
        &ExploreOptions::new(100, Policy::Guided),
        &mut |_| {},
    )
    .err()
    .map(|e| e.to_string())
    .unwrap_or_default();
    assert!(error.contains("the robot's world only"), "{error}");
}
