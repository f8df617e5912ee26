//! Holding on against turning to and fro: a learned model whose plan turns the robot one way
//! and back at every step, at a landmark of a bearing, holds there for the whole budget without
//! the hold; with it (the default), the same run turns on through, completes the task, and its
//! report says when it held on.

use qcm_scenario::{Policy, Scenario, explore, random_layout, run, with_layout};

mod common;

#[test]
fn a_plan_of_two_minds_is_held_through() {
    // Guided seed 5 at 24,000 steps, layout 3 of the learning curve's working set: with the
    // object just gripped, the green location's bearing lies near -12.9 degrees, where that
    // model's carried-object relation (`d_dist_obj_green`) has two regions of its own: from one
    // side the plan turns to face the green location (`drive = -`), from the other it turns
    // back to the region beyond the landmark (`drive = +`), so it asks one and the other in turn.
    // (Until the exploration kept its episodes from starting inside the standing wall's ring,
    // the case was guided seed 16, layout 111, at a bearing's wrap.)
    let scenario = Scenario::load(common::canonical()).expect("loads");
    let mut options = qcm_scenario::ExploreOptions::new(24_000, Policy::Guided);
    options.seed = 5;
    let exploration = explore(&scenario, &options, &mut |_| {}).expect("explores");
    let learned = common::with_learned(&scenario, &exploration);
    let layout = random_layout(&scenario.file.spec.world, 8, 3).expect("room for it");
    let mut on_layout = with_layout(&learned, layout);

    on_layout.file.spec.control.chatter_hold = 0;
    let fixed = run(&on_layout).expect("runs").report;
    assert!(!fixed.success, "{}", qcm_scenario::summary(&fixed));
    assert!(fixed.holds.is_empty());

    on_layout.file.spec.control.chatter_hold = 40;
    let held = run(&on_layout).expect("runs").report;
    assert!(held.success, "{}", qcm_scenario::summary(&held));
    assert!(!held.holds.is_empty());
    let text = qcm_scenario::summary(&held);
    assert!(
        text.contains("held on against turning to and fro:"),
        "{text}"
    );
}
