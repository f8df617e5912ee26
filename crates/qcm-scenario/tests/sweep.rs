//! Sweeps: random layouts are valid and depend only on (seed, index), classes mean what they
//! say, a sweep gives the same results on any number of threads, a failed layout's scenario file
//! reproduces its run, the table renders the rates and quantiles, and a failed run says what it
//! was stuck on.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use qcm_scenario::{
    LayoutClass, LayoutError, LayoutResult, Scenario, check_layout, classify, random_layout,
    random_layouts, sweep, sweep_csv, sweep_table,
};
use qcm_sim::math::Vec2;
use qcm_sim::{Layout, World, WorldParams};

mod common;

fn canonical() -> Scenario {
    Scenario::load(common::canonical()).unwrap_or_else(|e| panic!("{e}"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("qcm-sweep-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

#[test]
fn every_generated_layout_is_accepted_and_keeps_its_clearances() {
    let params = WorldParams::default();
    let layouts = random_layouts(&params, 1, 500).expect("room for layouts");
    for (i, layout) in layouts.iter().enumerate() {
        assert_eq!(check_layout(&params, layout), Ok(()), "layout {i}");
        assert!(World::new(params, *layout).is_ok(), "layout {i}");
        assert!(!layout.wall_open);
    }
    // Layout i depends only on (seed, i): a prefix is the shorter sweep, and one layout alone is
    // the same.
    assert_eq!(random_layouts(&params, 1, 10).expect("room"), layouts[..10]);
    assert_eq!(random_layout(&params, 1, 321).expect("room"), layouts[321]);
    assert_ne!(random_layout(&params, 2, 0).expect("room"), layouts[0]);
    // Every class turns up among 500.
    for class in LayoutClass::ALL {
        assert!(
            layouts
                .iter()
                .any(|l| classify(&params, l).contains(&class)),
            "{class}"
        );
    }
}

#[test]
fn sizes_without_room_give_an_error_not_a_hang() {
    let params = WorldParams {
        arena_m: Vec2::new(1.0, 1.0),
        ..WorldParams::default()
    };
    assert!(matches!(
        random_layout(&params, 1, 0),
        Err(LayoutError::NoRoom { index: 0, .. })
    ));
}

fn layout(robot: (f64, f64), button: (f64, f64), object: (f64, f64)) -> Layout {
    Layout {
        robot: Vec2::new(robot.0, robot.1),
        heading_deg: 0.0,
        object: Vec2::new(object.0, object.1),
        green: Vec2::new(1.5, 1.0),
        button: Vec2::new(button.0, button.1),
        wall_open: false,
    }
}

#[test]
fn classes_follow_their_definitions() {
    let p = WorldParams::default();
    // Everything below the wall, well apart.
    let clear = layout((0.4, 0.3), (1.2, 0.3), (2.2, 0.3));
    assert_eq!(classify(&p, &clear), vec![LayoutClass::ClearWay]);
    // The segment from button to object passes 0.4 m from the green location: within the
    // wall's outer radius (0.31) plus the robot's (0.10).
    let behind = layout((0.4, 0.3), (0.8, 0.6), (2.2, 0.6));
    assert_eq!(classify(&p, &behind), vec![LayoutClass::WallButtonObject]);
    // The object 0.3 m from the button: nearer than the gripper's offset, the body's radius
    // and the sensor's (0.35).
    let close = layout((0.4, 0.3), (1.2, 0.3), (1.2, 0.6));
    assert_eq!(classify(&p, &close), vec![LayoutClass::ObjectClose]);
    // With the wall open nothing is in the way.
    let open = Layout {
        wall_open: true,
        ..layout((0.4, 1.0), (2.6, 1.0), (2.2, 0.3))
    };
    assert_eq!(classify(&p, &open), vec![LayoutClass::ClearWay]);
}

#[test]
fn a_sweep_is_the_same_on_one_and_on_two_threads() {
    let scenario = canonical();
    let layouts = random_layouts(&scenario.file.spec.world, 1, 8).expect("room");
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let calls = AtomicUsize::new(0);
        let results = pool
            .install(|| {
                sweep(&scenario, &layouts, || {
                    calls.fetch_add(1, Ordering::Relaxed);
                })
            })
            .expect("runs");
        assert_eq!(calls.load(Ordering::Relaxed), layouts.len());
        results
    };
    let one = on(1);
    let two = on(2);
    assert_eq!(one, two);
    assert_eq!(sweep_table(&one), sweep_table(&two));
    assert_eq!(sweep_csv(&one), sweep_csv(&two));
    for (i, r) in one.iter().enumerate() {
        assert_eq!((r.index, r.layout), (i, layouts[i]));
        assert!(r.bound_steps.is_some_and(|b| b > 0));
    }
    assert_eq!(sweep_csv(&one).lines().count(), 1 + layouts.len());
}

#[test]
fn a_layout_scenario_file_reproduces_its_run() {
    let scenario = canonical();
    let layouts = random_layouts(&scenario.file.spec.world, 7, 1).expect("room");
    let results = sweep(&scenario, &layouts, || {}).expect("runs");
    let dir = scratch("reproduce");
    let model = std::fs::canonicalize(&scenario.model_path).expect("model");
    let folder = std::fs::canonicalize(&dir).expect("dir");
    let relative = qcm_scenario::relative_path(&folder, &model).expect("common root");
    let text = qcm_scenario::layout_scenario_ron(
        &scenario,
        &results[0],
        &relative.to_string_lossy(),
        "a test",
    );
    let file = dir.join(format!(
        "{}.ron",
        qcm_scenario::layout_file_stem(&scenario, 0)
    ));
    std::fs::write(&file, text).expect("write");
    let again = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.file.spec.layout, layouts[0]);
    assert_eq!(again.file.spec.goal, scenario.file.spec.goal);
    assert_eq!(again.file.spec.world, scenario.file.spec.world);
    assert_eq!(again.file.spec.control, scenario.file.spec.control);
    let report = qcm_scenario::run(&again).expect("runs").report;
    assert_eq!(
        (report.success, report.outcome.as_str(), report.steps),
        (
            results[0].success,
            results[0].outcome.as_str(),
            results[0].steps
        )
    );
}

fn result(index: usize, classes: Vec<LayoutClass>, steps: Option<u64>, bound: u64) -> LayoutResult {
    LayoutResult {
        index,
        layout: layout((0.4, 0.3), (1.2, 0.3), (2.2, 0.3)),
        classes,
        success: steps.is_some(),
        outcome: if steps.is_some() {
            "goal attained"
        } else {
            "step budget spent"
        }
        .to_owned(),
        steps: steps.unwrap_or(3000),
        bound_steps: Some(bound),
        ratio: Some(steps.unwrap_or(3000) as f64 / bound as f64),
        stuck_on: steps
            .is_none()
            .then(|| "bumper (drive = -) + or_red (drive = +)".to_owned()),
    }
}

/// A failed run says what its last steps worked on; a success says nothing.
#[test]
fn a_failed_run_says_what_it_was_stuck_on() {
    let mut scenario = canonical();
    let layout = scenario.file.spec.layout;
    let done = sweep(&scenario, &[layout], || {}).expect("runs");
    assert!(
        done[0].success && done[0].stuck_on.is_none(),
        "{:?}",
        done[0]
    );
    // Stopped early, the canonical run is still turning to face the button (its first subgoal).
    scenario.file.spec.max_steps = 20;
    let cut = sweep(&scenario, &[layout], || {}).expect("runs");
    assert!(!cut[0].success);
    assert_eq!(cut[0].stuck_on.as_deref(), Some("or_red (drive = -)"));
    let csv = sweep_csv(&cut);
    assert!(
        csv.lines()
            .nth(1)
            .is_some_and(|row| row.ends_with(",\"or_red (drive = -)\"")),
        "{csv}"
    );
}

#[test]
fn table_of_rates_and_quantiles() {
    use LayoutClass::*;
    let mut results: Vec<LayoutResult> = (0..10)
        .map(|i| result(i, vec![ClearWay], Some(1000 + 100 * i as u64), 1000))
        .collect();
    results.push(result(10, vec![WallRobotButton, ObjectClose], None, 1200));
    results.push(result(11, vec![WallRobotButton], Some(2400), 1200));
    insta::assert_snapshot!(sweep_table(&results));
}
