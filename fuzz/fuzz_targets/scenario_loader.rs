//! The scenario loader on any text, with the repository's models at hand instead of the file
//! system: parsing, the checks against the model, the world's own checks and a few steps of the
//! closed loop either succeed or give an error that renders, never a panic.
#![no_main]

use std::path::{Path, PathBuf};

use libfuzzer_sys::fuzz_target;
use qcm_model::source::Style;
use qcm_scenario::{Scenario, ScenarioError, ScenarioFile};

/// The models a scenario may name, by file stem; any other name gets the first.
const MODELS: [(&str, &str); 6] = [
    (
        "pick_and_place",
        include_str!("../../models/pick_and_place.ron"),
    ),
    ("tank", include_str!("../../models/tank.ron")),
    ("thermostat", include_str!("../../models/thermostat.ron")),
    (
        "learned_guided",
        include_str!("../../models/learned_guided.ron"),
    ),
    (
        "moon",
        include_str!("../../crates/qcm-scenario/tests/bad/models/moon.ron"),
    ),
    (
        "no_drive",
        include_str!("../../crates/qcm-scenario/tests/bad/models/no_drive.ron"),
    ),
];

/// Steps of the closed loop run on a scenario that loads: enough to reach the world, the
/// planner and the faults, few enough to keep the fuzzer fast.
const MAX_STEPS: u64 = 30;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = match ScenarioFile::parse(PathBuf::from("scenarios/fuzz.ron"), text.to_owned()) {
        Ok(file) => file,
        Err(e) => return rendered(&e),
    };
    let stem = Path::new(&file.spec.model)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or_default();
    let model_source = MODELS
        .iter()
        .find(|(name, _)| *name == stem)
        .map_or(MODELS[0].1, |(_, source)| source);
    let mut scenario = match Scenario::from_source(file, model_source) {
        Ok(scenario) => scenario,
        Err(e) => return rendered(&e),
    };
    // A process scenario starts the command it names: not something to fuzz.
    if scenario.file.spec.process.is_some() {
        return;
    }
    scenario.file.spec.max_steps = scenario.file.spec.max_steps.min(MAX_STEPS);
    match qcm_scenario::run(&scenario) {
        Ok(run) => {
            assert!(run.report.steps <= MAX_STEPS);
            let _ = qcm_scenario::summary(&run.report);
            let _ = qcm_scenario::chain_text(&run.report);
            let _ = qcm_scenario::report_ron(&run.report);
            let _ = qcm_scenario::svg(&run);
        }
        Err(e) => rendered(&e),
    }
});

/// An error renders in both styles.
fn rendered(error: &ScenarioError) {
    let _ = error.render(Style::Plain);
    let _ = error.render(Style::Terminal);
}
