//! Exploration records reproducible traces that the learner turns into models the planner loads.

use std::path::Path;

use qcm_scenario::{ExploreOptions, LearnOptions, Policy, Scenario, exploration_files, explore};

fn scenario() -> Scenario {
    Scenario::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/pick_and_place.ron"))
        .expect("loads")
}

#[test]
fn the_same_seed_gives_the_same_trace_bytes() {
    let scenario = scenario();
    for policy in [Policy::Babble, Policy::Guided, Policy::Curious] {
        let mut options = ExploreOptions::new(1500, policy);
        options.seed = 3;
        options.episode_steps = 1000;
        let a = exploration_files(&explore(&scenario, &options, &mut |_| {}).expect("explores")).0;
        let b = exploration_files(&explore(&scenario, &options, &mut |_| {}).expect("explores")).0;
        assert_eq!(a, b, "{policy:?}");
        assert_eq!(
            a.lines().count(),
            1 + 1500 + 2,
            "{policy:?}: header, one row per step, and a last row per episode"
        );
    }
}

#[test]
fn every_policy_yields_a_trace_the_learner_turns_into_a_valid_model() {
    let scenario = scenario();
    for policy in [Policy::Babble, Policy::Guided, Policy::Curious] {
        let exploration =
            explore(&scenario, &ExploreOptions::new(2400, policy), &mut |_| {}).expect("explores");
        let learned = qcm_learn::learn(
            &exploration.schema,
            &exploration.trace,
            &LearnOptions::default(),
        )
        .expect("learns");
        let model = qcm_model::Model::from_spec(&learned.spec)
            .unwrap_or_else(|e| panic!("{policy:?}: {e}"));
        // Turning in place moves every bearing: the learner finds drive as a parent of d_or_red.
        let d_or_red = model
            .relation_for(model.id("d_or_red").expect("variable"))
            .expect("learned");
        assert_eq!(
            d_or_red.parents,
            vec![model.id("drive").expect("action")],
            "{policy:?}"
        );
    }
}

/// Closing the loop: explore with the guided tour, learn, and run the canonical task with the
/// learned model alone. It completes, and its chain ends as the hand-written model's does: it
/// approaches the object, then brings it to the green location. Whether it presses the button
/// first or meets the standing wall on the way depends on the trace (see issue 8: the learner is
/// not yet robust across seeds), so that part is not asserted; the entries on distances (the
/// variables that declare a bearing) are compared from the object on.
#[test]
fn a_model_learned_from_the_guided_tour_completes_the_task() {
    let scenario = scenario();
    let hand = qcm_scenario::run(&scenario).expect("runs").report;
    let exploration = explore(
        &scenario,
        &ExploreOptions::new(48_000, Policy::Guided),
        &mut |_| {},
    )
    .expect("explores");
    let learned = qcm_learn::learn(
        &exploration.schema,
        &exploration.trace,
        &LearnOptions::default(),
    )
    .expect("learns");
    let model = qcm_model::Model::from_spec(&learned.spec).expect("valid model");
    let with_learned = scenario.with_model(model, learned.spec).expect("binds");
    let report = qcm_scenario::run(&with_learned).expect("runs").report;
    let text = qcm_scenario::chain_text(&report);
    assert!(report.success, "{}\n{text}", report.outcome);
    let approaches = |model: &qcm_model::Model, report: &qcm_scenario::Report| -> Vec<String> {
        qcm_scenario::chain_signature(model, report)
            .into_iter()
            .filter(|(var, _, _)| {
                model
                    .id(var)
                    .is_some_and(|id| model.var(id).bearing.is_some())
            })
            .map(|(var, action, _)| format!("{var} {action}"))
            .collect()
    };
    let hand_approaches = approaches(&scenario.model, &hand);
    assert_eq!(
        hand_approaches,
        [
            "dist_red drive = 0",
            "dist_obj drive = 0",
            "dist_obj_green drive = 0"
        ]
    );
    let learned_approaches = approaches(&with_learned.model, &report);
    assert!(
        learned_approaches.ends_with(&hand_approaches[1..]),
        "{learned_approaches:?}\n{text}"
    );
}
