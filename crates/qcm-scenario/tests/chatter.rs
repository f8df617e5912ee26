//! Holding on against turning to and fro: a learned model whose plan turns the robot one way
//! and back at every step, at the wrap of a bearing, holds there for the whole budget without
//! the hold; with it (the default), the same run turns on through, completes the task, and its
//! report says when it held on.

use qcm_scenario::{Policy, Scenario, explore, random_layout, run, with_layout};

mod common;

#[test]
fn a_plan_of_two_minds_at_a_bearings_wrap_is_held_through() {
    // Guided seed 16 at 24,000 steps, layout 111 of the learning curve's working set: after
    // the press the object lies right behind the robot, between the two regions of `d_dist_obj`
    // on either side of ahead; the region listed first is reachable by the left turn only
    // through a band where that model never saw the left turn, and from the other side of the
    // wrap the right turn leads to it, so the plan asks left and right in turn.
    let scenario = Scenario::load(common::canonical()).expect("loads");
    let mut options = qcm_scenario::ExploreOptions::new(24_000, Policy::Guided);
    options.seed = 16;
    let exploration = explore(&scenario, &options, &mut |_| {}).expect("explores");
    let learned = common::with_learned(&scenario, &exploration);
    let layout = random_layout(&scenario.file.spec.world, 8, 111).expect("room for it");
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
