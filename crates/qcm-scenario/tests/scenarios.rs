//! Every scenario under `scenarios/` runs to completion and its subgoal chain is snapshot, one
//! snapshot per file: adding a scenario adds a test. Broken scenarios under `tests/bad/` must
//! fail to load with an error naming the file and position.

use std::path::Path;

/// Runs a scenario and renders its outcome, chain (one line per subgoal) and plain-language plan.
fn check(path: &Path) -> String {
    let scenario = qcm_scenario::Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let run = qcm_scenario::run(&scenario).unwrap_or_else(|e| panic!("{e}"));
    let r = &run.report;
    let mut out = format!(
        "{}: success {}, {}, {} steps\n",
        r.scenario, r.success, r.outcome, r.steps
    );
    out += &qcm_scenario::chain_text(r);
    out += "plan:\n";
    for line in &r.plan {
        out += &format!("- {line}\n");
    }
    out
}

#[test]
fn scenario_chains() {
    insta::glob!("../../..", "scenarios/*.ron", |path| {
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(check(path));
        });
    });
}

#[test]
fn every_repository_scenario_succeeds() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    for entry in std::fs::read_dir(folder).expect("scenarios folder") {
        let path = entry.expect("entry").path();
        let scenario = qcm_scenario::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let run = qcm_scenario::run(&scenario).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            run.report.success,
            "{}: {}",
            path.display(),
            qcm_scenario::summary(&run.report)
        );
    }
}

#[test]
fn the_canonical_chain_passes_through_the_regions_in_the_papers_order() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/pick_and_place.ron");
    let run = qcm_scenario::run(&qcm_scenario::Scenario::load(path).expect("loads")).expect("runs");
    // The variable of each entry, with repeats (corrections) collapsed.
    let mut order: Vec<String> = Vec::new();
    for e in &run.report.chain {
        let var = e
            .goal
            .split(['(', ' '])
            .nth(1)
            .unwrap_or_default()
            .to_owned();
        if !order.contains(&var) {
            order.push(var);
        }
    }
    assert_eq!(
        order,
        [
            "or_red",
            "dist_red",
            "or_obj",
            "dist_obj",
            "or_green",
            "dist_obj_green"
        ]
    );
    assert_eq!(
        run.report.plan[..3],
        [
            "go to the red button to press the red button and remove the wall",
            "go to the object to pick up the object",
            "go to the green location",
        ]
    );
}

#[test]
fn the_same_scenario_gives_the_same_report_bytes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/pick_and_place.ron");
    let scenario = qcm_scenario::Scenario::load(path).expect("loads");
    let first = qcm_scenario::report_ron(&qcm_scenario::run(&scenario).expect("runs").report);
    let second = qcm_scenario::report_ron(&qcm_scenario::run(&scenario).expect("runs").report);
    assert_eq!(first, second);
    assert!(
        first.contains("success: true")
            && first.contains("sim_seconds:")
            && first.contains("chain:"),
        "{first}"
    );
}

#[test]
fn broken_scenarios_name_file_and_position() {
    insta::glob!("bad/*.ron", |path| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let relative = path.strip_prefix(root).unwrap_or(path);
        let error = match qcm_scenario::Scenario::load(relative).and_then(|s| qcm_scenario::run(&s))
        {
            Ok(_) => panic!("{} ran", path.display()),
            Err(e) => e.to_string(),
        };
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(error);
        });
    });
}
