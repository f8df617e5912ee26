//! The dependency direction of ARCHITECTURE.md, checked over `cargo metadata`: each crate of
//! ours may depend only on the crates of ours listed for it.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// For each crate of the workspace, the crates of ours it may use (normal and dev dependencies alike).
const ALLOWED: &[(&str, &[&str])] = &[
    ("qcm-algebra", &[]),
    ("qcm-model", &["qcm-algebra"]),
    ("qcm-learn", &["qcm-algebra", "qcm-model"]),
    ("qcm-plan", &["qcm-algebra", "qcm-model"]),
    ("qcm-drive", &["qcm-algebra", "qcm-model", "qcm-plan"]),
    ("qcm-sim", &[]),
    (
        "qcm-scenario",
        &[
            "qcm-algebra",
            "qcm-model",
            "qcm-learn",
            "qcm-plan",
            "qcm-drive",
            "qcm-sim",
        ],
    ),
    ("xtask", &["qcm-scenario"]),
];

#[test]
fn crates_depend_only_downwards() {
    let output = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metadata: serde_json::Value =
        serde_json::from_slice(&output.stdout).expect("metadata is JSON");
    let packages = metadata["packages"].as_array().expect("packages");
    let ours: BTreeSet<String> = packages
        .iter()
        .filter_map(|p| p["name"].as_str().map(str::to_owned))
        .collect();
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    for name in &ours {
        assert!(
            allowed.contains_key(name.as_str()),
            "crate {name} is not in the layering table; add it here and to ARCHITECTURE.md"
        );
    }
    for package in packages {
        let name = package["name"].as_str().expect("name");
        for dep in package["dependencies"].as_array().expect("dependencies") {
            let dep_name = dep["name"].as_str().expect("dependency name");
            if ours.contains(dep_name) {
                assert!(
                    allowed[name].contains(&dep_name),
                    "{name} depends on {dep_name}, which breaks the layering in ARCHITECTURE.md"
                );
            }
        }
    }
}
