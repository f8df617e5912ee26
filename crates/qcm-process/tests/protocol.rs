//! The protocol's contract: a well-behaved world is driven step by step; one that sends a bad
//! line, dies or falls silent gives an error naming the line, never a panic or a hang.

use std::path::Path;

use qcm_algebra::Sign;
use qcm_process::{ProcessError, ProcessWorld};
use qcm_world::World;

fn python(script: &str) -> Vec<String> {
    vec!["python3".to_owned(), "-c".to_owned(), script.to_owned()]
}

fn start(command: &[String], timeout_s: f64) -> Result<ProcessWorld, ProcessError> {
    ProcessWorld::start(command, Path::new("."), timeout_s)
}

#[test]
fn the_thermostat_example_is_driven_step_by_step() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/worlds/thermostat.py");
    let command = vec!["python3".to_owned(), script.display().to_string()];
    let mut world = match start(&command, 5.0) {
        Ok(w) => w,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(world.observed(), ["temp", "window"]);
    assert_eq!(world.actions()[0].name, "heater");
    let before = world.sense()[0];
    world.step(&[Some(Sign::Plus)]);
    let after = world.sense()[0];
    assert!(after > before, "{before:?} -> {after:?}");
    world.step(&[None]);
    assert!(world.sense()[0] < after);
    assert!(world.error().is_none() && !world.episode_over());
}

#[test]
fn a_malformed_description_names_its_line() {
    let error = start(&python("print('hello')"), 5.0).err();
    assert!(
        matches!(error, Some(ProcessError::Malformed { line: 1, .. })),
        "{error:?}"
    );
}

#[test]
fn a_wrong_number_of_values_is_an_error() {
    let script = "import json; print(json.dumps({'observed': ['x'], 'actions': [], 'step_s': 1})); print(json.dumps({'values': [1, 2]}))";
    let error = start(&python(script), 5.0).err().map(|e| e.to_string());
    assert!(
        error
            .as_deref()
            .is_some_and(|e| e.contains("line 2") && e.contains("2 values for 1")),
        "{error:?}"
    );
}

#[test]
fn a_world_that_dies_ends_the_episode_with_an_error() {
    let script = "import json, sys; print(json.dumps({'observed': ['x'], 'actions': [{'name': 'a'}], 'step_s': 1})); print(json.dumps({'values': [0.0]})); sys.stdout.flush()";
    let mut world = match start(&python(script), 5.0) {
        Ok(w) => w,
        Err(e) => panic!("{e}"),
    };
    world.step(&[Some(Sign::Plus)]);
    assert!(world.episode_over());
    assert!(
        matches!(
            world.error(),
            Some(ProcessError::Ended { line: 3 } | ProcessError::Write { .. })
        ),
        "{:?}",
        world.error()
    );
}

#[test]
fn a_silent_world_times_out() {
    let error = start(&python("import time; time.sleep(10)"), 0.3).err();
    assert!(
        matches!(error, Some(ProcessError::Timeout { line: 1, .. })),
        "{error:?}"
    );
}

#[test]
fn a_command_that_does_not_exist_is_an_error() {
    let error = start(&["no-such-program-qcm".to_owned()], 1.0).err();
    assert!(
        matches!(error, Some(ProcessError::Start { .. })),
        "{error:?}"
    );
}
