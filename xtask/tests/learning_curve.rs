//! `cargo xtask learning-curve`: seeds as ranges and lists, the same output on any number of
//! threads, the drawing written where asked, and bad seeds reported as bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

fn xtask(args: &[&str], threads: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("xtask runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("qcm-curve-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

#[test]
fn the_curve_over_two_seeds_is_the_same_on_one_thread_and_on_two() {
    let dir = scratch("threads");
    let svg = dir.join("curve.svg");
    let args = |seeds_flag: &'static str, seeds: &'static str| {
        vec![
            "learning-curve",
            common::CANONICAL,
            "--policies",
            "babble,guided",
            "--checkpoints",
            "600,1200",
            seeds_flag,
            seeds,
        ]
    };
    let mut with_svg = args("--seeds", "1..2");
    with_svg.extend(["--svg", svg.to_str().expect("utf-8")]);
    let one = xtask(&with_svg, "1");
    let stdout = String::from_utf8_lossy(&one.stdout);
    assert_eq!(
        one.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&one.stderr)
    );
    assert!(stdout.contains("2 seeds"), "{stdout}");
    for policy in ["babble", "guided"] {
        assert_eq!(
            stdout
                .lines()
                .filter(|l| l.starts_with(policy) && l.contains("/2"))
                .count(),
            2,
            "one line per checkpoint with a count of 2 seeds:\n{stdout}"
        );
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with(policy) && l.contains("median")),
            "{stdout}"
        );
    }
    let drawing = std::fs::read_to_string(&svg).expect("svg written");
    assert!(drawing.contains("guided (2 seeds)"), "{drawing}");

    // `--seed` is the same option, and a comma list the same seeds as the range.
    let two = xtask(&args("--seed", "1,2"), "2");
    assert_eq!(two.status.code(), Some(0));
    let without_svg_line = |text: &str| -> String {
        text.lines()
            .filter(|l| !l.starts_with("wrote the drawing"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(
        without_svg_line(&stdout),
        without_svg_line(&String::from_utf8_lossy(&two.stdout))
    );
}

#[test]
fn an_empty_seed_range_is_bad_input() {
    let out = xtask(
        &["learning-curve", common::CANONICAL, "--seeds", "3..1"],
        "1",
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("empty"));
}
