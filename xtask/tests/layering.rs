//! The dependency direction of ARCHITECTURE.md, checked over `cargo metadata`: each crate of
//! ours may depend only on the crates of ours that the table in ARCHITECTURE.md lists for it.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// The layering table of ARCHITECTURE.md: for each crate, the crates of ours it may use
/// (normal and dev dependencies alike). Short names in the table stand for `qcm-<name>`.
fn allowed() -> BTreeMap<String, Vec<String>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../ARCHITECTURE.md");
    let text = std::fs::read_to_string(path).expect("ARCHITECTURE.md is readable");
    let mut table = BTreeMap::new();
    for line in text.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let [name, deps] = cells[..] else { continue };
        let deps = match deps {
            "nothing" => Vec::new(),
            list => list
                .split(',')
                .map(|d| format!("qcm-{}", d.trim()))
                .collect(),
        };
        table.insert(name.trim_matches('`').to_owned(), deps);
    }
    table
}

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
    let allowed = allowed();
    for name in &ours {
        assert!(
            allowed.contains_key(name.as_str()),
            "crate {name} is not in the layering table of ARCHITECTURE.md"
        );
    }
    for package in packages {
        let name = package["name"].as_str().expect("name");
        for dep in package["dependencies"].as_array().expect("dependencies") {
            let dep_name = dep["name"].as_str().expect("dependency name");
            if ours.contains(dep_name) {
                assert!(
                    allowed[name].iter().any(|a| a == dep_name),
                    "{name} depends on {dep_name}, which breaks the layering in ARCHITECTURE.md"
                );
            }
        }
    }
}
