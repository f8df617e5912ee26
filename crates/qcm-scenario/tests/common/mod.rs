//! What the scenario tests share: where the repository's files are, written once.

use std::path::{Path, PathBuf};

/// A file of the repository, from its path relative to the repository's root.
pub fn repo(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(relative)
}

/// The canonical scenario: the paper's task in its layout. Not every test file uses it.
#[allow(dead_code)]
pub fn canonical() -> PathBuf {
    repo("scenarios/pick_and_place.ron")
}

/// The scenario with the model learned (default options) from an exploration of its world in
/// place of its own. Not every test file uses it.
#[allow(dead_code)]
pub fn with_learned(
    scenario: &qcm_scenario::Scenario,
    exploration: &qcm_scenario::Exploration,
) -> qcm_scenario::Scenario {
    let learned = qcm_learn::learn(
        &exploration.schema,
        &exploration.trace,
        &qcm_scenario::LearnOptions::default(),
    )
    .expect("learns");
    let model = qcm_model::Model::from_spec(&learned.spec).expect("valid model");
    scenario.with_model(model, learned.spec).expect("binds")
}
