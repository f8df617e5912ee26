//! The command line's contract: exit 0 on success, 1 on a failed run, 2 on bad input; outputs
//! written where asked; inputs never overwritten.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("xtask runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("qcm-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

#[test]
fn canonical_run_succeeds_and_writes_report_svg_and_dot() {
    let dir = scratch("ok");
    let (report, svg, dot) = (
        dir.join("report.ron"),
        dir.join("run.svg"),
        dir.join("model.dot"),
    );
    let out = xtask(&[
        "run",
        common::CANONICAL,
        "--report",
        report.to_str().expect("utf-8"),
        "--svg",
        svg.to_str().expect("utf-8"),
        "--dot",
        dot.to_str().expect("utf-8"),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("succeeded")
            && stdout.contains("subgoal chain:")
            && stdout.contains("plan in plain language:"),
        "{stdout}"
    );
    let report = std::fs::read_to_string(report).expect("report written");
    assert!(report.contains("success: true"), "{report}");
    assert!(
        std::fs::read_to_string(svg)
            .expect("svg written")
            .starts_with("<svg")
    );
    assert!(
        std::fs::read_to_string(dot)
            .expect("dot written")
            .contains("[style=dashed]")
    );
}

#[test]
fn spent_step_budget_exits_1() {
    let dir = scratch("budget");
    let source = std::fs::read_to_string(root().join(common::CANONICAL)).expect("scenario");
    let short = source.replace("max_steps: 3000", "max_steps: 50").replace(
        "\"../models/pick_and_place.ron\"",
        &format!("{:?}", root().join("models/pick_and_place.ron")),
    );
    let path = dir.join("short.ron");
    std::fs::write(&path, short).expect("write scenario");
    let out = xtask(&["run", path.to_str().expect("utf-8")]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("step budget spent"));
}

#[test]
fn bad_input_exits_2_with_file_position_and_line() {
    let out = xtask(&[
        "run",
        "crates/qcm-scenario/tests/bad/unknown_goal_variable.ron",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("unknown_goal_variable.ron:4:28:"),
        "{stderr}"
    );
    // The line itself follows, with carets under the name, and no colour in a pipe.
    assert!(
        stderr.contains("4 |     goal: [ApproxGoal(var: \"dist_obj_gren\"")
            && stderr.contains("  |                            ^^^^^^^^^^^^^^^")
            && !stderr.contains('\u{1b}'),
        "{stderr}"
    );
    let missing = xtask(&["run", "scenarios/does_not_exist.ron"]);
    assert_eq!(missing.status.code(), Some(2));
}

#[test]
fn outputs_never_overwrite_inputs() {
    // On a copy: were the refusal to regress, the copy would be overwritten, not the repository.
    let dir = scratch("inputs");
    for file in [common::CANONICAL, "models/pick_and_place.ron"] {
        std::fs::create_dir_all(dir.join(file).parent().expect("folder")).expect("folder");
        std::fs::copy(root().join(file), dir.join(file)).expect("copy");
    }
    let scenario = dir.join(common::CANONICAL);
    for input in [dir.join("models/pick_and_place.ron"), scenario.clone()] {
        let before = std::fs::read_to_string(&input).expect("input");
        let out = xtask(&[
            "run",
            scenario.to_str().expect("utf-8 path"),
            "--report",
            input.to_str().expect("utf-8 path"),
        ]);
        assert_eq!(out.status.code(), Some(2), "{}", input.display());
        assert!(String::from_utf8_lossy(&out.stderr).contains("refusing to overwrite"));
        assert_eq!(std::fs::read_to_string(&input).expect("input"), before);
    }
}
