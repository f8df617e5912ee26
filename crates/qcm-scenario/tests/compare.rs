//! The comparison with reinforcement learning on a tiny budget: one row per method, the same
//! numbers on one thread and on several, an SVG line per method.

use qcm_scenario::Scenario;
use qcm_scenario::compare::{
    CompareOptions, CompareRun, compare, compare_runs_table, compare_svg, compare_table,
};
use qcm_scenario::{Policy, WORKING_LAYOUTS};

fn scenario(path: &str) -> Scenario {
    Scenario::load(format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"))).expect("loads")
}

/// Everything but the wall time, which is the machine's.
fn numbers(runs: &[CompareRun]) -> Vec<CompareRun> {
    runs.iter()
        .map(|r| CompareRun {
            learn_s: 0.0,
            ..r.clone()
        })
        .collect()
}

#[test]
fn a_tiny_comparison_has_one_row_per_method_and_the_same_numbers_on_any_threads() {
    let canonical = scenario("scenarios/pick_and_place.ron");
    let goals = [
        scenario("scenarios/goals/press.ron"),
        scenario("scenarios/goals/near_the_object.ron"),
    ];
    let mut options = CompareOptions::new(&[1, 2]);
    options.rl_budget = 20_000;
    options.policies = vec![Policy::Babble];
    options.qcm_checkpoints = vec![600, 1200];
    options.n_start_poses = 3;
    options.n_layouts = 4;
    let ran = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool");
        pool.install(|| compare(&canonical, &goals, &options, || {}))
            .expect("runs")
    };
    let runs = ran(2);
    assert_eq!(numbers(&runs), numbers(&ran(1)), "the same on one thread");

    let methods = options.methods();
    assert_eq!(methods.len(), 4);
    // The hand-written model once, every other method once per seed, in order.
    let order: Vec<_> = runs.iter().map(|r| (r.method, r.seed)).collect();
    let mut expected = vec![(methods[0], 0)];
    for &m in &methods[1..] {
        expected.extend([(m, 1), (m, 2)]);
    }
    assert_eq!(order, expected);

    let hand = &runs[0];
    assert_eq!(
        hand.layouts,
        (4, 4),
        "the hand-written model completes the 4 layouts"
    );
    assert_eq!(hand.goals, (2, 2), "and both goals");
    assert_eq!(hand.points[0].n_completed, 3, "and the 3 start poses");
    assert_eq!(hand.working, Some(0));
    for r in &runs[1..] {
        assert_eq!(r.layouts.1, 4);
        assert_eq!(r.goals.1, 2);
        assert!(r.points.iter().all(|p| p.n_poses == 3));
    }
    let q = runs
        .iter()
        .find(|r| r.method == methods[2])
        .expect("Q-learning ran");
    assert_eq!(
        q.points.iter().map(|p| p.steps).collect::<Vec<_>>(),
        [10_000, 20_000],
        "the baselines' checkpoints"
    );
    assert!(q.visited_states.is_some_and(|n| n > 0));

    let table = compare_table(&runs, &options);
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ")).collect();
    assert_eq!(
        rows.len(),
        1 + methods.len(),
        "a header and one row per method:\n{table}"
    );
    for (row, method) in rows[1..].iter().zip(&methods) {
        assert!(row.starts_with(&format!("| {} |", method.name())), "{row}");
    }
    assert!(rows[1].contains("| 3/3 poses |"), "{}", rows[1]);
    assert!(
        table.contains("not within 20,000"),
        "a baseline this short never gets there:\n{table}"
    );

    let per_run = compare_runs_table(&runs);
    assert_eq!(
        per_run.lines().count(),
        2 + runs.len(),
        "a header and one row per run"
    );

    let svg = compare_svg(&runs);
    assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
    assert_eq!(
        svg.matches("<polyline").count(),
        methods.len(),
        "one line per method"
    );
    assert!(svg.contains("log scale") && svg.contains("Q-learning at 20,000 steps"));
    assert_eq!(WORKING_LAYOUTS, CompareOptions::new(&[1]).n_layouts);
}
