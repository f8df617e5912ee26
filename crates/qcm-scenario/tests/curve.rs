//! The working-model definition and the learning curve over seeds that counts it.
//!
//! Measured (release, 20 seeds, checkpoints 24,000 and 48,000 steps): two guided seeds of 20
//! (1 and 13) give a working model at 48,000 steps, no seed of any policy at 24,000 (issue 8).
//! The tests check that the verdict is what the definition says: the hand-written model is
//! working by its own yardstick; a model with no relations, and one that completes the canonical
//! task but is blind to blocking, are not; the guided tour's model of seed 1 (the committed one)
//! is; and per policy, the curve's verdict on a learned model is the one an independent explore,
//! learn and judge gives.

use std::sync::OnceLock;

mod common;

use qcm_scenario::{
    CurveOptions, CurvePoint, Judging, Policy, Scenario, WORKING_LAYOUTS, WORKING_SEED, WorkingSet,
    WorkingVerdict, curve_summary, curve_svg, curve_table, explore, is_working, judge,
    learning_curve, steps_to_working,
};

fn scenario() -> &'static Scenario {
    static SCENARIO: OnceLock<Scenario> = OnceLock::new();
    SCENARIO.get_or_init(|| Scenario::load(common::canonical()).expect("loads"))
}

/// The set the learning curve uses: 200 layouts of the documented seed.
fn standard() -> &'static WorkingSet {
    static SET: OnceLock<WorkingSet> = OnceLock::new();
    SET.get_or_init(|| WorkingSet::standard(scenario(), || {}).expect("computes"))
}

/// The first 20 layouts of the standard set, for the tests that judge learned models: a debug
/// build runs a learned model's failing run about 50 times slower than a release one.
fn small() -> &'static WorkingSet {
    static SET: OnceLock<WorkingSet> = OnceLock::new();
    SET.get_or_init(|| WorkingSet::new(scenario(), WORKING_SEED, 20, || {}).expect("computes"))
}

/// The scenario with its model's spec changed by `edit`.
fn with_spec(edit: impl FnOnce(&mut qcm_model::spec::ModelSpec)) -> Scenario {
    let mut spec = scenario().spec.clone();
    edit(&mut spec);
    let model = qcm_model::Model::from_spec(&spec).expect("valid model");
    scenario().with_model(model, spec).expect("binds")
}

#[test]
fn the_hand_written_model_is_working_by_its_own_yardstick() {
    let set = standard();
    assert_eq!((set.seed, set.n_drawn), (WORKING_SEED, WORKING_LAYOUTS));
    assert!(!set.eligible.is_empty());
    assert!(
        set.eligible.windows(2).all(|w| w[0].0 < w[1].0),
        "eligible layouts are in index order"
    );
    let n = set.eligible.len();
    // Runs are deterministic: every layout it completed when the set was drawn, it completes again.
    assert_eq!(
        is_working(scenario(), set).expect("judges"),
        WorkingVerdict {
            canonical: true,
            n_completed: Some(n),
            n_eligible: n,
            share: Some(1.0),
            working: true,
        }
    );
}

#[test]
fn a_model_without_relations_is_not_working() {
    let empty = with_spec(|spec| *spec = spec.without_relations());
    let verdict = is_working(&empty, small()).expect("judges");
    assert_eq!(
        (verdict.canonical, verdict.n_completed, verdict.working),
        (false, Some(0), false),
        "{verdict:?}"
    );
    // Stopping at the failed canonical run leaves the layouts unrun, not failed.
    let judgement = judge(&empty, small(), Judging::StopAtCanonical).expect("judges");
    let (report, lazy) = (judgement.canonical, judgement.verdict);
    assert!(judgement.stuck.is_empty(), "no layout was run");
    assert_eq!(report.outcome, qcm_agent::Outcome::NoPlan);
    assert_eq!(
        (lazy.n_completed, lazy.share, lazy.working),
        (None, None, false)
    );
}

/// One completed run is not enough: without the relation that says how the bumper is freed, the
/// hand-written model still completes the canonical task, but not the layouts where the robot
/// meets the standing wall on its way.
#[test]
fn a_model_blind_to_blocking_completes_the_canonical_task_but_is_not_working() {
    let mut removed = 0;
    let blind = with_spec(|spec| {
        let before = spec.relations.len();
        spec.relations.retain(|r| r.target != "d_bumper");
        removed = before - spec.relations.len();
    });
    assert_eq!(removed, 1, "the hand-written model has a d_bumper relation");
    let set = standard();
    let verdict = is_working(&blind, set).expect("judges");
    assert!(verdict.canonical, "{verdict:?}");
    let n_completed = verdict.n_completed.expect("the layouts were run");
    assert!(
        (n_completed as f64) < 0.95 * set.eligible.len() as f64 && !verdict.working,
        "{verdict:?}"
    );
}

/// The model the guided tour teaches in 48,000 steps (seed 10; `tests/explore.rs` checks that
/// `models/learned_guided.ron` is the learner's output from that trace, byte for byte) is
/// working: it completes the canonical task and at least 95% of the 200 layouts.
#[test]
fn the_guided_tours_model_is_working() {
    let path = common::repo("models/learned_guided.ron");
    let text = std::fs::read_to_string(&path).expect("reads the committed learned model");
    let spec = qcm_model::parse_spec(&text, &path).expect("parses");
    let model = qcm_model::Model::from_spec(&spec).expect("valid model");
    let learned = scenario().with_model(model, spec).expect("binds");
    let set = standard();
    let verdict = is_working(&learned, set).expect("judges");
    assert!(verdict.working, "{verdict:?}");
}

/// Another guided tour, explored, learned and judged here: seed 2's 48,000 steps, every
/// episode in a random layout, give a working model too.
#[test]
fn the_guided_tour_of_seed_2_over_random_layouts_gives_a_working_model() {
    let mut options = qcm_scenario::ExploreOptions::new(48_000, Policy::Guided);
    options.seed = 2;
    options.random_layouts = true;
    let exploration = explore(scenario(), &options, &mut |_| {}).expect("explores");
    let learned = common::with_learned(scenario(), &exploration);
    let verdict = is_working(&learned, standard()).expect("judges");
    assert!(verdict.working, "{verdict:?}");
}

/// Learned from noisy sensors: 48,000 guided steps of seed 2 in the world of
/// `scenarios/faults/noise.ron` (1 cm, 2 degrees, 2% of the observations missing), read over
/// 12-step windows with 30% of contradicting samples tolerated, give a model that is working in
/// that world (the canonical task and at least 95% of the 200 layouts the hand-written model
/// completes there). With the learner's defaults (a window of one step) the same trace gives a
/// model that completes none of them. (Seed 17 was the one seed of 20 whose model was working
/// until the exploration kept its episodes from starting inside the standing wall's ring and
/// the guided tour pushed on against what blocks it; 13 of 20 are now.)
#[test]
fn the_noisy_guided_tour_of_seed_2_gives_a_working_model_read_over_windows() {
    let noisy = Scenario::load(common::repo("scenarios/faults/noise.ron")).expect("loads");
    let set = WorkingSet::standard(&noisy, || {}).expect("computes");
    let mut options = qcm_scenario::ExploreOptions::new(48_000, Policy::Guided);
    options.seed = 2;
    let exploration = explore(&noisy, &options, &mut |_| {}).expect("explores");
    let judged = |learn: &qcm_scenario::LearnOptions| {
        let learned =
            qcm_learn::learn(&exploration.schema, &exploration.trace, learn).expect("learns");
        let model = qcm_model::Model::from_spec(&learned.spec).expect("valid model");
        let with_learned = noisy.with_model(model, learned.spec).expect("binds");
        judge(&with_learned, &set, Judging::StopAtCanonical)
            .expect("judges")
            .verdict
    };
    let windowed = judged(&qcm_scenario::LearnOptions {
        window: 12,
        noise: 0.3,
        ..qcm_scenario::LearnOptions::default()
    });
    assert!(windowed.working, "{windowed:?}");
    let step_by_step = judged(&qcm_scenario::LearnOptions::default());
    assert!(!step_by_step.canonical, "{step_by_step:?}");
}

/// Per policy: the curve's verdict at its last checkpoint is the one an independent
/// exploration of that many steps, learned from and judged, gives; the earlier checkpoint is
/// learned from a prefix of the same trace; the table counts what the points say.
fn check_policy(policy: Policy, seed: u64, checkpoints: [u64; 2]) {
    let set = small();
    let mut options = CurveOptions::new(&[policy], &checkpoints, &[seed]);
    options.judging = Judging::Full;
    let points = learning_curve(scenario(), &options, set, |_| {}).expect("measures");
    assert_eq!(
        points
            .iter()
            .map(|p| (p.policy, p.seed, p.steps))
            .collect::<Vec<_>>(),
        checkpoints.map(|steps| (policy, seed, steps))
    );
    for p in &points {
        assert!(p.valid, "{p:?}");
        assert_eq!(p.verdict.n_eligible, set.eligible.len());
        assert!(p.verdict.n_completed.is_some(), "Full runs every layout");
        assert_eq!(p.success, p.verdict.canonical);
        assert_eq!(
            p.verdict.working,
            p.verdict.canonical && p.verdict.share.is_some_and(|s| s >= 0.95),
            "{p:?}"
        );
        assert!((0.0..=1.0).contains(&p.rows) && (0.0..=1.0).contains(&p.structure));
        // Every layout that failed says what it was stuck on.
        assert_eq!(
            p.stuck.len(),
            p.verdict.n_eligible - p.verdict.n_completed.unwrap_or(0),
            "{p:?}"
        );
    }

    let mut explore_options = qcm_scenario::ExploreOptions::new(checkpoints[1], policy);
    explore_options.seed = seed;
    let exploration = explore(scenario(), &explore_options, &mut |_| {}).expect("explores");
    let with_learned = common::with_learned(scenario(), &exploration);
    let verdict = is_working(&with_learned, set).expect("judges");
    assert_eq!(verdict, points[1].verdict, "{policy:?} seed {seed}");
    let canonical = qcm_scenario::run(&with_learned).expect("runs").report;
    assert_eq!(canonical.outcome.as_str(), points[1].outcome);

    let summary = curve_summary(&points);
    assert_eq!(summary.len(), 2);
    assert_eq!(
        summary.iter().map(|s| s.n_working).collect::<Vec<_>>(),
        points
            .iter()
            .map(|p| usize::from(p.verdict.working))
            .collect::<Vec<_>>()
    );
    let table = curve_table(&points, set);
    let name = format!("{policy:?}").to_lowercase();
    assert_eq!(
        table
            .lines()
            .filter(|l| l.starts_with(&format!("{name} ")))
            .count(),
        3,
        "two checkpoints and the steps to a working model:\n{table}"
    );
}

#[test]
fn the_curve_judges_babbling_as_an_independent_run_does() {
    check_policy(Policy::Babble, 1, [3000, 6000]);
}

/// With the learner of commit `47243d5`, the model from seed 4 at 48,000 guided steps completes
/// the canonical task, so the check covers a learned model that plans. The check holds whatever
/// the learner gives.
#[test]
fn the_curve_judges_the_guided_tour_as_an_independent_run_does() {
    check_policy(Policy::Guided, 4, [24_000, 48_000]);
}

#[test]
fn the_curve_judges_curiosity_as_an_independent_run_does() {
    check_policy(Policy::Curious, 1, [1500, 3000]);
}

/// A point of a hand-made curve: working or not, a structure score and a landmark error.
fn point(
    policy: Policy,
    seed: u64,
    steps: u64,
    working: bool,
    landmark: Option<f64>,
) -> CurvePoint {
    CurvePoint {
        policy,
        seed,
        steps,
        valid: true,
        success: working,
        same_chain: false,
        outcome: if working { "goal attained" } else { "no plan" }.to_owned(),
        verdict: WorkingVerdict::new(working, working.then_some(190), 200),
        stuck: Vec::new(),
        structure: seed as f64 / 10.0,
        rows: 0.5,
        max_landmark_error: landmark,
    }
}

/// Three guided seeds (working from 6,000, from 3,000 and never) and one babble seed that never
/// works: counts, medians by nearest rank, steps to a working model, and the drawing.
#[test]
fn the_summary_counts_seeds_and_takes_medians_by_nearest_rank() {
    use Policy::{Babble, Guided};
    let points = vec![
        point(Guided, 1, 3000, false, None),
        point(Guided, 1, 6000, true, Some(0.2)),
        point(Guided, 2, 3000, true, Some(0.1)),
        point(Guided, 2, 6000, false, Some(0.3)),
        point(Guided, 3, 3000, false, None),
        point(Guided, 3, 6000, false, None),
        point(Babble, 1, 3000, false, None),
        point(Babble, 1, 6000, false, None),
    ];
    let summary = curve_summary(&points);
    let rows: Vec<(Policy, u64, usize, usize, Option<f64>)> = summary
        .iter()
        .map(|s| {
            (
                s.policy,
                s.steps,
                s.n_working,
                s.n_seeds,
                s.median_landmark_error,
            )
        })
        .collect();
    assert_eq!(
        rows,
        [
            (Guided, 3000, 1, 3, None),
            (Guided, 6000, 1, 3, Some(0.3)),
            (Babble, 3000, 0, 1, None),
            (Babble, 6000, 0, 1, None),
        ]
    );
    assert_eq!(summary[0].median_structure, 0.2);
    assert_eq!(
        summary[0].median_share,
        Some(0.95),
        "over the seeds that ran the layouts"
    );
    assert_eq!(summary[2].median_share, None);

    let steps = steps_to_working(&points);
    assert_eq!(
        steps[0].per_seed,
        [(1, Some(6000)), (2, Some(3000)), (3, None)]
    );
    assert_eq!((steps[0].median, steps[0].worst), (Some(6000), None));
    assert_eq!((steps[1].median, steps[1].worst), (None, None));

    let set = WorkingSet {
        seed: WORKING_SEED,
        n_drawn: 200,
        eligible: (0..199)
            .map(|idx| {
                (
                    idx,
                    qcm_scenario::Start::Layout(scenario().file.spec.layout),
                )
            })
            .collect(),
        kind: qcm_scenario::StartKind::Layouts,
    };
    insta::with_settings!({ omit_expression => true }, {
        insta::assert_snapshot!(curve_table(&points, &set));
    });

    let svg = curve_svg(&points);
    assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
    assert_eq!(svg.matches("<polyline").count(), 2, "one line per policy");
    assert!(svg.contains("guided (3 seeds)") && svg.contains("babble (1 seed)"));
    assert!(svg.contains("log scale") && svg.contains("seeds with a working model"));
    assert!(svg.contains("guided at 6000 steps: 1/3 seeds working"));
}

/// A working set names the kind of starts it drew, not that of its first eligible one: a tank
/// set with none eligible was called "random layouts".
#[test]
fn a_tank_set_with_no_start_eligible_still_says_tank_setups() {
    let tank = Scenario::load(common::repo("scenarios/tank/heat_from_low.ron")).expect("loads");
    for (scenario, kind) in [
        (&tank, "random tank setups"),
        (scenario(), "random layouts"),
    ] {
        let set = WorkingSet::new(scenario, WORKING_SEED, 0, || {}).expect("computes");
        assert!(set.eligible.is_empty());
        assert_eq!(set.kind(), kind);
    }
}
