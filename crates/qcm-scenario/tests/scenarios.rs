//! Every scenario under `scenarios/` runs to completion and its subgoal chain is snapshot, one
//! snapshot per file: adding a scenario adds a test. The goal suite under `scenarios/goals/` is
//! held to its names: an `unattainable_*` goal ends at once with a why-not, every other goal is
//! attained. Broken scenarios under `tests/bad/` must fail to load with an error naming the file
//! and position.

use std::path::Path;

use qcm_agent::Outcome;

mod common;

/// Runs a scenario and renders its outcome, chain (one line per subgoal) and plain-language plan.
fn check(path: &Path) -> String {
    let scenario = qcm_scenario::Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let run = qcm_scenario::run(&scenario).unwrap_or_else(|e| panic!("{e}"));
    let r = &run.report;
    let mut out = format!(
        "{}: success {}, {}, {} steps\n",
        r.scenario,
        r.success,
        r.outcome.as_str(),
        r.steps
    );
    out += &qcm_scenario::chain_text(r);
    out += "plan:\n";
    for line in &r.plan {
        out += &format!("- {line}\n");
    }
    for line in &r.why_not {
        out += &format!("why not: {line}\n");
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

/// The paper's orbit, on purpose: with neither face-first rule the robot circles the green
/// location (the gripper winds around it more than once) and spends the budget; with the reach
/// rule, the default, the same layout is attained.
#[test]
fn without_face_first_the_robot_orbits_as_in_the_paper() {
    let path = common::repo("scenarios/failures/paper_orbit.ron");
    let scenario = qcm_scenario::Scenario::load(&path).expect("loads");
    let run = qcm_scenario::run(&scenario).expect("runs");
    assert_eq!(run.report.outcome, Outcome::BudgetSpent);
    let green = run.start.as_ref().expect("a robot run").green();
    let mut winding = 0.0;
    for pair in run.trace.windows(2) {
        let (a, b) = (pair[0].gripper - green, pair[1].gripper - green);
        winding += a.perp_dot(b).atan2(a.dot(b));
    }
    let turns = winding.abs() / std::f64::consts::TAU;
    assert!(turns > 1.0, "the gripper went {turns:.2} times around");
    let mut reach = scenario.clone();
    reach.file.spec.control.reach = true;
    assert!(qcm_scenario::run(&reach).expect("runs").report.success);
}

#[test]
fn failure_chains() {
    insta::glob!("../../..", "scenarios/failures/*.ron", |path| {
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(check(path));
        });
    });
}

#[test]
fn tank_chains() {
    insta::glob!("../../..", "scenarios/tank/*.ron", |path| {
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(check(path));
        });
    });
}

/// The world that needs a swing: the chain shows the swings (`vel -> -`, `vel -> +`).
#[test]
fn swing_chains() {
    insta::glob!("../../..", "scenarios/swing/*.ron", |path| {
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(check(path));
        });
    });
}

/// The canonical task in a world that is not perfect (noise, dropouts, slip, knocks, the wall
/// closing again): recovery comes from the model, and the chain shows it.
#[test]
fn fault_chains() {
    insta::glob!("../../..", "scenarios/faults/*.ron", |path| {
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(check(path));
        });
    });
}

/// Every scenario of `folder` attains its goal.
fn all_attain(folder: &str) {
    let folder = common::repo(folder);
    for entry in std::fs::read_dir(folder).expect("scenario folder") {
        let path = entry.expect("entry").path();
        let scenario = qcm_scenario::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let r = qcm_scenario::run(&scenario)
            .unwrap_or_else(|e| panic!("{e}"))
            .report;
        assert!(
            r.success,
            "{}: {}",
            path.display(),
            qcm_scenario::summary(&r)
        );
    }
}

/// The second world, with the same loop: every tank scenario attains its goal.
#[test]
fn every_tank_scenario_attains_its_goal() {
    all_attain("scenarios/tank");
}

/// A second-order world, with the same loop: every swing scenario attains its goal.
#[test]
fn every_swing_scenario_attains_its_goal() {
    all_attain("scenarios/swing");
}

#[test]
fn every_fault_scenario_attains_its_goal() {
    all_attain("scenarios/faults");
}

/// A world in another process (Python), through the same loop.
#[test]
fn every_process_scenario_attains_its_goal() {
    all_attain("scenarios/process");
}

#[test]
fn process_chains() {
    insta::glob!("../../..", "scenarios/process/*.ron", |path| {
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(check(path));
        });
    });
}

#[test]
fn goal_suite_chains() {
    insta::glob!("../../..", "scenarios/goals/*.ron", |path| {
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(check(path));
        });
    });
}

/// An attainable goal of the suite is attained; an unattainable one (its file is named
/// `unattainable_*`) ends at step 0 with exit status 1's outcome, "no plan", and a why-not;
/// no budget is burnt on a goal with no plan.
#[test]
fn the_goal_suite_is_attained_or_answered_at_once() {
    let folder = common::repo("scenarios/goals");
    let mut n_goals = 0;
    for entry in std::fs::read_dir(folder).expect("goals folder") {
        let path = entry.expect("entry").path();
        let scenario = qcm_scenario::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let r = qcm_scenario::run(&scenario)
            .unwrap_or_else(|e| panic!("{e}"))
            .report;
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        if name.starts_with("unattainable_") {
            assert!(
                !r.success && r.outcome == Outcome::NoPlan && r.steps == 0 && !r.why_not.is_empty(),
                "{name}: {}",
                qcm_scenario::summary(&r)
            );
        } else {
            assert!(r.success, "{name}: {}", qcm_scenario::summary(&r));
        }
        n_goals += 1;
    }
    assert!(n_goals >= 20, "the suite has {n_goals} goals");
}

#[test]
fn every_repository_scenario_succeeds() {
    let folder = common::repo("scenarios");
    for entry in std::fs::read_dir(folder).expect("scenarios folder") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            continue;
        }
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
    let scenario = qcm_scenario::Scenario::load(common::canonical()).expect("loads");
    let run = qcm_scenario::run(&scenario).expect("runs");
    // The variable of each entry, with repeats (corrections) collapsed.
    let mut order: Vec<&str> = Vec::new();
    for e in &run.report.chain {
        if !order.contains(&e.var.as_str()) {
            order.push(&e.var);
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
    let scenario = qcm_scenario::Scenario::load(common::canonical()).expect("loads");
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
            Err(e) => e.render(qcm_model::source::Style::Plain),
        };
        insta::with_settings!({ omit_expression => true }, {
            insta::assert_snapshot!(error);
        });
    });
}

/// No snapshot outlives what it was taken of: every snapshot of the workspace names a test file
/// that still has its test function, and a snapshot of a fixture or a scenario (one per file,
/// through `insta::glob!`) names a file that still exists. A deleted scenario or fixture
/// otherwise leaves its snapshot behind, and CI, which never writes snapshots, stays green.
#[test]
fn every_snapshot_has_its_test_and_its_file() {
    let root = common::repo("");
    let mut folders: Vec<std::path::PathBuf> = std::fs::read_dir(root.join("crates"))
        .expect("crates folder")
        .map(|entry| entry.expect("entry").path().join("tests/snapshots"))
        .collect();
    folders.push(root.join("xtask/tests/snapshots"));
    let mut n_snapshots = 0;
    let mut orphans = Vec::new();
    for folder in folders.iter().filter(|f| f.is_dir()) {
        for entry in std::fs::read_dir(folder).expect("snapshot folder") {
            let path = entry.expect("entry").path();
            let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
                continue;
            };
            let Some(stem) = name.strip_suffix(".snap") else {
                continue;
            };
            n_snapshots += 1;
            let text = std::fs::read_to_string(&path).expect("snapshot readable");
            let header = |key: &str| {
                text.lines()
                    .skip(1)
                    .take_while(|l| *l != "---")
                    .find_map(|l| l.strip_prefix(key))
                    .map(str::trim)
            };
            // `file__test@input.ron`: the test function is between `__` and `@`.
            let test = stem.split_once("__").map_or(stem, |(_, t)| t);
            let test = test.split_once('@').map_or(test, |(t, _)| t);
            match header("source:").map(|s| root.join(s)) {
                Some(source) => match std::fs::read_to_string(&source) {
                    Ok(code) if code.contains(&format!("fn {test}(")) => {}
                    _ => orphans.push(format!("{name}: no test `{test}` in {}", source.display())),
                },
                None => orphans.push(format!("{name}: no source")),
            }
            if let Some(input) = header("input_file:") {
                if !root.join(input).is_file() {
                    orphans.push(format!("{name}: its file {input} is gone"));
                }
            } else if stem.contains('@') {
                orphans.push(format!(
                    "{name}: a snapshot of a file that does not say which"
                ));
            }
        }
    }
    assert!(n_snapshots > 50, "only {n_snapshots} snapshots found");
    assert!(
        orphans.is_empty(),
        "orphan snapshots:\n{}",
        orphans.join("\n")
    );
}
