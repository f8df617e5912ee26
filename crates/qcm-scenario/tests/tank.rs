//! The second world end to end: explore the tank (babbling, or curious), learn a model from the trace, and attain a
//! goal that needs a context first (heat from a level below the heater: fill first) with the
//! learned model alone. No line of the planner, the learner or the agent loop knows the tank.

use qcm_scenario::{Exploration, ExploreOptions, Policy, Scenario, explore};

mod common;

fn scenario(name: &str) -> Scenario {
    Scenario::load(common::repo("scenarios/tank").join(name)).unwrap_or_else(|e| panic!("{e}"))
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

/// `steps` steps of `policy` in the scenario's world, and the scenario with the model learned
/// from them.
fn learned(scenario: &Scenario, policy: Policy, steps: u64) -> (Exploration, Scenario) {
    let exploration =
        explore(scenario, &ExploreOptions::new(steps, policy), &mut |_| {}).expect("explores");
    let with_learned = common::with_learned(scenario, &exploration);
    (exploration, with_learned)
}

fn fills_before_it_heats(policy: Policy, steps: u64) {
    let heat = scenario("heat_from_low.ron");
    let (_, with_learned) = learned(&heat, policy, steps);
    let model = &with_learned.model;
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

/// The learning curve's yardstick for the tank: random levels and temperatures (not the robot's
/// layouts), those the hand-written model completes; a model learned from babbling is working on
/// it, one with no relations is not.
#[test]
fn a_working_tank_model_completes_random_tank_setups() {
    use qcm_scenario::{Start, WorkingSet, is_working};
    let heat = scenario("heat_from_low.ron");
    let set = WorkingSet::new(&heat, 8, 40, || {}).expect("draws the setups");
    assert!(
        set.eligible
            .iter()
            .all(|(_, start)| matches!(start, Start::Tank(_))),
        "{set:?}"
    );
    assert!(set.eligible.len() >= 30, "{} of 40", set.eligible.len());
    assert!(is_working(&heat, &set).expect("judges").working);
    let (exploration, with_learned) = learned(&heat, Policy::Babble, 20_000);
    let mut empty = exploration.schema.clone();
    empty.relations.clear();
    let verdict = is_working(&with_learned, &set).expect("judges");
    assert!(verdict.working, "{verdict:?}");
    let nothing = qcm_model::Model::from_spec(&empty).expect("valid model");
    let with_nothing = heat.with_model(nothing, empty).expect("binds");
    assert!(!is_working(&with_nothing, &set).expect("judges").working);
}
