//! A world in another process end to end: babble in the Python thermostat, learn a model from
//! the trace, and warm the room with the learned model alone.

use std::path::Path;

use qcm_scenario::{ExploreOptions, Policy, Scenario, explore};

mod common;

#[test]
fn a_model_learned_in_a_python_world_warms_the_room() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/process/thermostat.ron");
    let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let mut options = ExploreOptions::new(600, Policy::Babble);
    options.episode_steps = 200;
    let exploration = explore(&scenario, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    // 600 steps in three episodes, each ending with the state its last step led to.
    assert_eq!(exploration.trace.n_rows(), 600 + 3);
    let with_learned = common::with_learned(&scenario, &exploration);
    let report = qcm_scenario::run(&with_learned).expect("runs").report;
    assert!(report.success, "{}", qcm_scenario::summary(&report));
    assert_eq!(qcm_scenario::action_text(&report.chain[0]), "heater = +");
}

#[test]
fn a_world_process_that_does_not_start_is_bad_input_with_a_position() {
    let dir = std::env::temp_dir().join(format!("qcm-process-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("broken.ron");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/thermostat.ron");
    std::fs::write(
        &file,
        format!(
            "(\n    name: \"broken\",\n    model: {:?},\n    goal: [ApproxGoal(var: \"temp\", target: 21.0, tolerance: 0.5)],\n    process: (command: [\"no-such-program-qcm\"]),\n    max_steps: 10,\n)\n",
            model.display().to_string()
        ),
    )
    .expect("writes");
    let scenario = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let error = qcm_scenario::run(&scenario).err().map(|e| e.to_string());
    assert!(
        error
            .as_deref()
            .is_some_and(|e| e.contains("broken.ron:5:24") && e.contains("cannot start")),
        "{error:?}"
    );
}
