//! Revising the model as it runs: a learned model that does not know that the turn toward the
//! button presses the bumper at the wall loops there for the whole budget; revised after it has
//! seen its turns press and free the bumper twice in one state, the same run completes the task,
//! and its report says which rows were revised. And a learned grip that does not come is given
//! up once the wait is longer than its learned rate makes likely.

use qcm_scenario::{Policy, Report, Scenario, explore, random_layout, run, with_layout};

mod common;

/// The model that `steps` guided steps of `seed` learn, run on `layout` of the learning curve's
/// working set without revisions and with them (after two surprises in one state).
fn without_and_with_revisions(seed: u64, steps: u64, layout: usize) -> (Report, Report) {
    let scenario = Scenario::load(common::canonical()).expect("loads");
    let mut options = qcm_scenario::ExploreOptions::new(steps, Policy::Guided);
    options.seed = seed;
    let exploration = explore(&scenario, &options, &mut |_| {}).expect("explores");
    let learned = common::with_learned(&scenario, &exploration);
    let layout = random_layout(&scenario.file.spec.world, 8, layout).expect("room for it");
    let mut on_layout = with_layout(&learned, layout);
    on_layout.file.spec.control.revise_after = 0;
    let fixed = run(&on_layout).expect("runs").report;
    on_layout.file.spec.control.revise_after = 2;
    let revised = run(&on_layout).expect("runs").report;
    (fixed, revised)
}

#[test]
fn a_model_revised_while_running_gets_round_the_wall() {
    // Guided seed 3 at 24,000 steps: its bumper relation does not know that the turn toward the
    // button presses the bumper at the wall. Layout 19 of the working set: the wall between the
    // robot and the button, where the robot turns clear of the wall and back into it for the
    // whole run. (Seed 1 at 48,000 steps was the example until the planner kept its lines clear
    // of the band where driving presses, and seed 2 until the exploration kept its episodes
    // from starting inside the standing wall's ring.)
    let (fixed, revised) = without_and_with_revisions(3, 24_000, 19);
    assert!(!fixed.success, "{}", qcm_scenario::summary(&fixed));
    assert!(fixed.revisions.is_empty());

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

/// The other way round: a learned grip that does not come. Guided seed 7's model at 24,000 steps
/// says driving on grips the object 0.238 to 0.254 m from it with the object's bearing below
/// 11.4 degrees (13 stays, every one gripping); on layout 43 of the working set it
/// drives there and waits for the grip for the whole run. Revised once it has driven there for
/// longer than the learned rate of the grip makes likely, it no longer counts on that row, grips
/// by the others, and completes the task. (Seed 6, layout 1, was the example until the
/// exploration kept its episodes from starting inside the standing wall's ring.)
#[test]
fn a_model_revised_while_running_gives_up_a_grip_that_does_not_come() {
    let (fixed, revised) = without_and_with_revisions(7, 24_000, 43);
    assert!(!fixed.success, "{}", qcm_scenario::summary(&fixed));
    assert!(revised.success, "{}", qcm_scenario::summary(&revised));
    assert!(
        revised
            .revisions
            .iter()
            .any(|r| r.contains("d_holding may be 0 under drive = 0")
                && r.contains("did not come")),
        "{:?}",
        revised.revisions
    );
}

/// A revision holds where the change was seen, not over the whole region. Guided seed 19's
/// model at 24,000 steps never saw the bumper pressed at the wall. On layout 2 of the working
/// set it turns at the wall and presses the bumper there, in turns either way. Revised over the
/// whole region (as the run did before revisions had a place), the model then held that any
/// turn may press the bumper anywhere: the planner no longer turned to face the button (a turn
/// that may stop the approach does not pay), and the robot circled the button with it at its
/// side for the rest of the run. Revised where it was seen, it faces the button and completes
/// the task.
#[test]
fn a_model_revised_where_it_was_seen_still_faces_the_button_elsewhere() {
    let (fixed, revised) = without_and_with_revisions(19, 24_000, 2);
    assert!(!fixed.success, "{}", qcm_scenario::summary(&fixed));
    assert!(revised.success, "{}", qcm_scenario::summary(&revised));
    let at_wall: Vec<&String> = revised
        .revisions
        .iter()
        .filter(|r| r.contains("d_bumper may be +"))
        .collect();
    assert!(!at_wall.is_empty(), "{:?}", revised.revisions);
    for r in at_wall {
        // The place: what the turn held still (the distances), near where it was seen; not
        // the bearings it swept through.
        assert!(r.contains("where it was seen: "), "{r}");
        assert!(r.contains("dist_green in ["), "{r}");
        assert!(!r.contains("or_"), "{r}");
    }
}
