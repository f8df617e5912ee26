//! Revising the model as it runs: a learned model that does not know that the turn toward the
//! button presses the bumper at the wall loops there for the whole budget; revised after it has
//! seen its turns press and free the bumper twice in one state, the same run completes the task,
//! and its report says which rows were revised.

use qcm_scenario::{Policy, Scenario, explore, random_layout, run, with_layout};

mod common;

#[test]
fn a_model_revised_while_running_gets_round_the_wall() {
    let scenario = Scenario::load(common::canonical()).expect("loads");
    // Guided seed 2 at 24,000 steps: its bumper relation does not know that the turn toward the
    // button presses the bumper at the wall (seed 1 at 48,000 steps was the example until the
    // planner kept its lines clear of the band where driving presses: it no longer needs the
    // revisions there).
    let mut options = qcm_scenario::ExploreOptions::new(24_000, Policy::Guided);
    options.seed = 2;
    let exploration = explore(&scenario, &options, &mut |_| {}).expect("explores");
    let learned = common::with_learned(&scenario, &exploration);
    // Layout 2 of the learning curve's working set: the wall between the robot and the button.
    let layout = random_layout(&scenario.file.spec.world, 8, 2).expect("room for it");
    let mut on_layout = with_layout(&learned, layout);

    on_layout.file.spec.control.revise_after = 0;
    let fixed = run(&on_layout).expect("runs").report;
    assert!(!fixed.success, "{}", qcm_scenario::summary(&fixed));
    assert!(fixed.revisions.is_empty());

    on_layout.file.spec.control.revise_after = 2;
    let revised = run(&on_layout).expect("runs").report;
    assert!(revised.success, "{}", qcm_scenario::summary(&revised));
    assert!(
        revised
            .revisions
            .iter()
            .any(|r| r.contains("d_bumper may be")),
        "{:?}",
        revised.revisions
    );
    let text = qcm_scenario::summary(&revised);
    assert!(text.contains("model revised while running:"), "{text}");
}
