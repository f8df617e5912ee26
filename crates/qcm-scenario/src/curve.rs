//! The learning curve over seeds: for each exploration policy and seed, how many steps of
//! exploration it takes before the model learned from them is *working* ([`crate::is_working`]),
//! and how close that model is to the scenario's own (hand-written) model at each checkpoint;
//! the curve summed up over seeds as a table and drawn as SVG.
//!
//! Every (policy, seed) run is independent and rayon's `collect` keeps their order, so the
//! points, the table and the drawing are the same on any number of threads.

use std::fmt::Write as _;

use qcm_agent::ActionSign;
use qcm_learn::{LearnOptions, Trace, learn};
use qcm_model::Model;
use rayon::prelude::*;

use crate::chart::LogChart;
use crate::error::ScenarioError;
use crate::explore::{ExploreOptions, Policy, explore};
use crate::run::{Report, Scenario, run};
use crate::working::{Judging, WORKING_SHARE, WorkingSet, WorkingVerdict, judge};

/// One entry of a chain's signature: the variable pursued, the actions taken for it, and the
/// step at which it began.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainStep {
    /// The variable of the active subgoal.
    pub var: String,
    /// The actions chosen.
    pub actions: Vec<ActionSign>,
    /// The step at which the entry began.
    pub step: u64,
}

/// A run's subgoal chain as the planner pursued it: the variable and actions of each entry on a
/// quantity (not on a discrete variable such as a grip, whose one-step entries depend on where a
/// model puts the grip's border), with the step it began. Two models give the same chain when
/// these agree; the targets' numbers (landmarks) may differ.
pub fn chain_signature(model: &Model, report: &Report) -> Vec<ChainStep> {
    report
        .chain
        .iter()
        .filter_map(|entry| {
            let id = model.id(&entry.var)?;
            (model.var(id).kind != qcm_model::VarKind::Discrete).then(|| ChainStep {
                var: entry.var.clone(),
                actions: entry.actions.clone(),
                step: entry.step,
            })
        })
        .collect()
}

/// Whether two signatures name the same (variable, actions) sequence, whatever the steps.
pub fn same_chain(a: &[ChainStep], b: &[ChainStep]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.var == y.var && x.actions == y.actions)
}

/// One checkpoint of one policy and seed.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// The policy.
    pub policy: Policy,
    /// The exploration seed.
    pub seed: u64,
    /// Exploration steps learned from.
    pub steps: u64,
    /// Whether the learned model loaded (it always should; `false` names a learner bug).
    pub valid: bool,
    /// Whether the scenario, run with the learned model, attained its goal.
    pub success: bool,
    /// Whether that run's subgoal chain is the hand-written model's (see [`chain_signature`]).
    pub same_chain: bool,
    /// The run's outcome (`goal attained`, `step budget spent`, `no plan`).
    pub outcome: String,
    /// The learned model against the working definition ([`crate::is_working`]); an invalid
    /// model completes nothing.
    pub verdict: WorkingVerdict,
    /// What each failed layout of the working set was stuck on ([`crate::Judgement::stuck`]).
    pub stuck: Vec<String>,
    /// Share of the hand-written model's relations with the same parents and contexts.
    pub structure: f64,
    /// Share of truth-table rows that agree over the common landmark grid.
    pub rows: f64,
    /// The largest distance from a hand-written landmark to the nearest learned one (`None`
    /// when some hand-written landmark has no learned one on its variable).
    pub max_landmark_error: Option<f64>,
}

/// The first `n_rows` rows of a trace, episodes kept.
pub(crate) fn prefix(trace: &Trace, n_rows: u64) -> Trace {
    let mut out = Trace::new(trace.columns.clone());
    out.step_s = trace.step_s;
    let mut left = n_rows as usize;
    for episode in &trace.episodes {
        if left == 0 {
            break;
        }
        let take = episode.len().min(left);
        out.start_episode();
        for row in &episode[..take] {
            out.push(row.clone());
        }
        left -= take;
    }
    out
}

/// What a learning curve measures.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveOptions {
    /// The exploration policies.
    pub policies: Vec<Policy>,
    /// Exploration steps at which to learn.
    pub checkpoints: Vec<u64>,
    /// Exploration seeds.
    pub seeds: Vec<u64>,
    /// How much of the working set each learned model runs (default
    /// [`Judging::StopAtCanonical`]: the layouts only for a model that completes the canonical
    /// scenario).
    pub judging: Judging,
    /// How the models are learned at each checkpoint (default [`LearnOptions::default`]).
    pub learn: LearnOptions,
    /// Explore the robot's world in random layouts ([`ExploreOptions::random_layouts`],
    /// default `false`).
    pub random_layouts: bool,
}

impl CurveOptions {
    /// These policies, checkpoints and seeds, judged with the default [`Judging`].
    pub fn new(policies: &[Policy], checkpoints: &[u64], seeds: &[u64]) -> CurveOptions {
        CurveOptions {
            policies: policies.to_vec(),
            checkpoints: checkpoints.to_vec(),
            seeds: seeds.to_vec(),
            judging: Judging::default(),
            learn: LearnOptions::default(),
            random_layouts: false,
        }
    }
}

/// The learning curve: for every policy and every seed, explores once up to the last
/// checkpoint, then learns (with [`CurveOptions::learn`]) from the first `steps` steps at
/// each checkpoint, and judges the learned model against the working definition on `set`
/// (computed from the same scenario, see [`WorkingSet::standard`]), comparing it with the
/// scenario's own model as it goes.
///
/// The (policy, seed) runs go in parallel on rayon's current thread pool; the points come back
/// policy by policy, seed by seed, checkpoint by checkpoint in the order given, whatever the
/// threads. `progress` is told each point as it is measured, from whichever thread measured it.
///
/// ```no_run
/// use qcm_scenario::{CurveOptions, Policy, Scenario, WorkingSet, curve_table, learning_curve};
///
/// let scenario = Scenario::load("scenarios/pick_and_place.ron")?;
/// let set = WorkingSet::standard(&scenario, || {})?;
/// let seeds: Vec<u64> = (1..=20).collect();
/// let options = CurveOptions::new(&[Policy::Guided], &[12_000, 24_000], &seeds);
/// let points = learning_curve(&scenario, &options, &set, |_| {})?;
/// print!("{}", curve_table(&points, &set));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn learning_curve(
    scenario: &Scenario,
    options: &CurveOptions,
    set: &WorkingSet,
    progress: impl Fn(&CurvePoint) + Sync,
) -> Result<Vec<CurvePoint>, ScenarioError> {
    let hand = chain_signature(&scenario.model, &run(scenario)?.report);
    let runs: Vec<(Policy, u64)> = options
        .policies
        .iter()
        .flat_map(|&policy| options.seeds.iter().map(move |&seed| (policy, seed)))
        .collect();
    let points: Vec<Result<Vec<CurvePoint>, ScenarioError>> = runs
        .par_iter()
        .map(|&(policy, seed)| curve_run(scenario, &hand, (policy, seed), options, set, &progress))
        .collect();
    let mut out = Vec::new();
    for run_points in points {
        out.extend(run_points?);
    }
    Ok(out)
}

/// One (policy, seed) run of [`learning_curve`].
fn curve_run(
    scenario: &Scenario,
    hand: &[ChainStep],
    (policy, seed): (Policy, u64),
    options: &CurveOptions,
    set: &WorkingSet,
    progress: &(impl Fn(&CurvePoint) + Sync),
) -> Result<Vec<CurvePoint>, ScenarioError> {
    let last = options.checkpoints.iter().copied().max().unwrap_or(0);
    let mut explore_options = ExploreOptions::new(last, policy);
    explore_options.seed = seed;
    explore_options.random_layouts = options.random_layouts;
    let exploration = explore(scenario, &explore_options, &mut |_| {})?;
    let mut points = Vec::with_capacity(options.checkpoints.len());
    for &steps in &options.checkpoints {
        let trace = prefix(&exploration.trace, steps);
        let learned = learn(&exploration.schema, &trace, &options.learn)
            .map_err(|e| ScenarioError::Learn(e.to_string()))?;
        let point = match Model::from_spec(&learned.spec) {
            Ok(model) => {
                let diff = qcm_model::diff(&scenario.model, &model);
                let with_learned = scenario.with_model(model, learned.spec)?;
                let judgement = judge(&with_learned, set, options.judging)?;
                let (report, verdict) = (judgement.canonical, judgement.verdict);
                let mine = chain_signature(&with_learned.model, &report);
                CurvePoint {
                    policy,
                    seed,
                    steps,
                    valid: true,
                    success: report.success,
                    same_chain: report.success && same_chain(hand, &mine),
                    outcome: report.outcome.as_str().to_owned(),
                    verdict,
                    stuck: judgement.stuck,
                    structure: diff.structure_score(),
                    rows: diff.row_score(),
                    max_landmark_error: diff.max_landmark_error(),
                }
            }
            Err(_) => CurvePoint {
                policy,
                seed,
                steps,
                valid: false,
                success: false,
                same_chain: false,
                outcome: "learned model invalid".into(),
                verdict: WorkingVerdict::new(false, None, set.eligible.len()),
                stuck: Vec::new(),
                structure: 0.0,
                rows: 0.0,
                max_landmark_error: None,
            },
        };
        progress(&point);
        points.push(point);
    }
    Ok(points)
}

/// The policy's name as the command line spells it.
pub fn policy_name(policy: Policy) -> String {
    format!("{policy:?}").to_lowercase()
}

/// The median by nearest rank (the lower of the two middle values for an even count) of values
/// ordered by `key`, or `None` when there are none.
pub(crate) fn median_by<T: Copy, K: PartialOrd>(values: &[T], key: impl Fn(&T) -> K) -> Option<T> {
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| {
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    (!sorted.is_empty()).then(|| sorted[sorted.len().div_ceil(2) - 1])
}

/// A value where `None` means "never" or "unmatched": larger than every number.
fn none_last(value: &Option<f64>) -> (bool, f64) {
    (value.is_none(), value.unwrap_or(0.0))
}

/// The learning curve at one checkpoint of one policy, over its seeds. Medians are by nearest
/// rank (the lower of the two middle values for an even count of seeds).
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSummary {
    /// The policy.
    pub policy: Policy,
    /// Exploration steps learned from.
    pub steps: u64,
    /// Seeds measured.
    pub n_seeds: usize,
    /// Seeds whose learned model is working.
    pub n_working: usize,
    /// Seeds whose learned model completes the canonical scenario.
    pub n_canonical: usize,
    /// Median share of the working set's layouts completed, over the seeds whose model ran them
    /// (with [`Judging::StopAtCanonical`], those that complete the canonical scenario); `None`
    /// when none did.
    pub median_share: Option<f64>,
    /// Median structure score.
    pub median_structure: f64,
    /// Median rows score.
    pub median_rows: f64,
    /// Median largest landmark error; `None` when more than half the seeds leave a hand-written
    /// landmark unmatched (an unmatched landmark counts as larger than any error).
    pub median_landmark_error: Option<f64>,
}

/// The (policy, steps) pairs of `points`, in the order they first appear.
fn checkpoints_of(points: &[CurvePoint]) -> Vec<(Policy, u64)> {
    let mut out: Vec<(Policy, u64)> = Vec::new();
    for p in points {
        if !out.contains(&(p.policy, p.steps)) {
            out.push((p.policy, p.steps));
        }
    }
    out
}

/// The policies of `points`, in the order they first appear.
fn policies_of(points: &[CurvePoint]) -> Vec<Policy> {
    let mut out: Vec<Policy> = Vec::new();
    for p in points {
        if !out.contains(&p.policy) {
            out.push(p.policy);
        }
    }
    out
}

/// The curve summed up over seeds: one summary per (policy, checkpoint), in the order of the points.
pub fn curve_summary(points: &[CurvePoint]) -> Vec<CurveSummary> {
    checkpoints_of(points)
        .into_iter()
        .map(|(policy, steps)| {
            let mine: Vec<&CurvePoint> = points
                .iter()
                .filter(|p| p.policy == policy && p.steps == steps)
                .collect();
            let median = |f: &dyn Fn(&CurvePoint) -> f64| {
                let values: Vec<f64> = mine.iter().map(|p| f(p)).collect();
                median_by(&values, |&x| x).unwrap_or(0.0)
            };
            let landmarks: Vec<Option<f64>> = mine.iter().map(|p| p.max_landmark_error).collect();
            let shares: Vec<f64> = mine.iter().filter_map(|p| p.verdict.share).collect();
            CurveSummary {
                policy,
                steps,
                n_seeds: mine.len(),
                n_working: mine.iter().filter(|p| p.verdict.working).count(),
                n_canonical: mine.iter().filter(|p| p.verdict.canonical).count(),
                median_share: median_by(&shares, |&x| x),
                median_structure: median(&|p| p.structure),
                median_rows: median(&|p| p.rows),
                median_landmark_error: median_by(&landmarks, none_last).flatten(),
            }
        })
        .collect()
}

/// How many exploration steps each seed of one policy needed before its learned model was working.
#[derive(Debug, Clone, PartialEq)]
pub struct StepsToWorking {
    /// The policy.
    pub policy: Policy,
    /// Per seed, in the order of the points: the smallest checkpoint at which the learned model
    /// is working, or `None` when it is at none. (A model working at one checkpoint need not be
    /// at the next: the curve is not monotone.)
    pub per_seed: Vec<(u64, Option<u64>)>,
    /// The median over the seeds by nearest rank, `None` ("never") counting as more than any
    /// number of steps: `None` when half the seeds or more never get a working model.
    pub median: Option<u64>,
    /// The worst seed's: `None` when some seed never gets a working model.
    pub worst: Option<u64>,
}

/// Steps to a working model, per policy, in the order of the points.
pub fn steps_to_working(points: &[CurvePoint]) -> Vec<StepsToWorking> {
    policies_of(points)
        .into_iter()
        .map(|policy| {
            let mut per_seed: Vec<(u64, Option<u64>)> = Vec::new();
            for p in points.iter().filter(|p| p.policy == policy) {
                let idx = match per_seed.iter().position(|&(seed, _)| seed == p.seed) {
                    Some(idx) => idx,
                    None => {
                        per_seed.push((p.seed, None));
                        per_seed.len() - 1
                    }
                };
                if p.verdict.working {
                    let first = &mut per_seed[idx].1;
                    *first = Some(first.map_or(p.steps, |s| s.min(p.steps)));
                }
            }
            let firsts: Vec<Option<u64>> = per_seed.iter().map(|&(_, s)| s).collect();
            let key = |s: &Option<u64>| (s.is_none(), s.unwrap_or(0));
            let median = median_by(&firsts, key).flatten();
            let worst = firsts.iter().copied().max_by_key(key).flatten();
            StepsToWorking {
                policy,
                per_seed,
                median,
                worst,
            }
        })
        .collect()
}

/// `Some(steps)` as a number, `None` as `never`.
fn steps_or_never(steps: Option<u64>) -> String {
    steps.map_or("never".to_owned(), |s| s.to_string())
}

/// The learning curve summed up over seeds: what a working model is on `set`; one line per
/// policy and checkpoint with the seeds whose model is working, those whose model completes the
/// canonical task, and the medians of the layouts' share, the structure score, the rows score
/// and the largest landmark error; per policy and checkpoint, the three commonest things the
/// failed layouts were stuck on, over the seeds ([`crate::stuck_on`]); then, per policy, the
/// steps to a working model (median and worst seed, and each seed that gets one).
pub fn curve_table(points: &[CurvePoint], set: &WorkingSet) -> String {
    let working = if set.n_drawn == 0 {
        "working: completes the canonical task (this world has no random starts to judge on)"
            .to_owned()
    } else {
        format!(
            "working: completes the canonical task and at least {:.0}% of the {} of {} {} (seed {}) that the hand-written model completes",
            100.0 * WORKING_SHARE,
            set.eligible.len(),
            set.n_drawn,
            set.kind(),
            set.seed
        )
    };
    let mut out = format!(
        "{working}\n\
         working, canonical: the seeds whose learned model is working, and those whose model completes the canonical task\n\
         layouts: median share of the layouts completed, over the seeds whose model ran them (by default those that complete the canonical task)\n\
         structure, rows, max landmark: medians over the seeds (nearest rank); unmatched: a hand-written landmark has no learned one\n\n"
    );
    let _ = writeln!(
        out,
        "{:<8} {:>8} {:>8} {:>10} {:>8} {:>10} {:>6} {:>13}",
        "policy", "steps", "working", "canonical", "layouts", "structure", "rows", "max landmark"
    );
    for s in curve_summary(points) {
        let landmark = s
            .median_landmark_error
            .map_or("unmatched".to_owned(), |e| format!("{e:.3}"));
        let share = s
            .median_share
            .map_or("-".to_owned(), |x| format!("{:.1}%", 100.0 * x));
        let _ = writeln!(
            out,
            "{:<8} {:>8} {:>8} {:>10} {:>8} {:>9.0}% {:>5.0}% {:>13}",
            policy_name(s.policy),
            s.steps,
            format!("{}/{}", s.n_working, s.n_seeds),
            format!("{}/{}", s.n_canonical, s.n_seeds),
            share,
            100.0 * s.median_structure,
            100.0 * s.median_rows,
            landmark
        );
    }
    // What the failed layouts were stuck on, over the seeds, per policy and checkpoint.
    let mut stuck = String::new();
    for (policy, steps) in checkpoints_of(points) {
        let of: Vec<&CurvePoint> = points
            .iter()
            .filter(|p| p.policy == policy && p.steps == steps)
            .collect();
        let n: usize = of.iter().map(|p| p.stuck.len()).sum();
        if n == 0 {
            continue;
        }
        let _ = writeln!(
            stuck,
            "  {} at {steps} steps, {}",
            policy_name(policy),
            crate::sweep::stuck_heading(n)
        );
        stuck += &crate::sweep::stuck_table(
            of.iter()
                .flat_map(|p| p.stuck.iter().map(|s| (false, Some(s.as_str())))),
            STUCK_NAMED,
        );
    }
    if !stuck.is_empty() {
        out.push_str("\nthe layouts that failed, over the seeds:\n");
        out += &stuck;
    }
    out.push_str("\nsteps to a working model (the first checkpoint at which it is working):\n");
    for s in steps_to_working(points) {
        let working: Vec<String> = s
            .per_seed
            .iter()
            .filter_map(|&(seed, steps)| steps.map(|steps| format!("seed {seed} at {steps}")))
            .collect();
        let _ = writeln!(
            out,
            "{:<8} median {}, worst seed {}; working: {}",
            policy_name(s.policy),
            steps_or_never(s.median),
            steps_or_never(s.worst),
            if working.is_empty() {
                "none".to_owned()
            } else {
                working.join(", ")
            }
        );
    }
    out
}

/// How many kinds of failure the learning curve names per policy and checkpoint.
const STUCK_NAMED: usize = 3;

/// Every point as a table, one line per policy, seed and checkpoint: the canonical run's
/// outcome, whether its chain is the hand-written model's, the layouts completed, whether the
/// model is working, and the scores.
pub fn curve_points_table(points: &[CurvePoint]) -> String {
    let mut out = format!(
        "{:<8} {:>5} {:>8}  {:<18} {:>10} {:>9} {:>7} {:>9} {:>6} {:>13}\n",
        "policy",
        "seed",
        "steps",
        "outcome",
        "same chain",
        "layouts",
        "working",
        "structure",
        "rows",
        "max landmark"
    );
    for p in points {
        let landmark = p
            .max_landmark_error
            .map_or("unmatched".to_owned(), |e| format!("{e:.3}"));
        let _ = writeln!(
            out,
            "{:<8} {:>5} {:>8}  {:<18} {:>10} {:>9} {:>7} {:>8.0}% {:>5.0}% {:>13}",
            policy_name(p.policy),
            p.seed,
            p.steps,
            p.outcome,
            if p.same_chain { "yes" } else { "no" },
            p.verdict
                .n_completed
                .map_or("-".to_owned(), |n| format!("{n}/{}", p.verdict.n_eligible)),
            if p.verdict.working { "yes" } else { "no" },
            100.0 * p.structure,
            100.0 * p.rows,
            landmark
        );
    }
    out
}

/// The learning curve drawn as SVG: exploration steps on a log x axis, the share of seeds with
/// a working model on the y axis, one line per policy (its own colour and dash, so lines that
/// coincide stay visible), with a legend and axis labels. Each point's tooltip gives the count.
pub fn curve_svg(points: &[CurvePoint]) -> String {
    let summary = curve_summary(points);
    let steps: Vec<f64> = summary.iter().map(|s| s.steps.max(1) as f64).collect();
    let lo = steps.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = steps.iter().copied().fold(0.0f64, f64::max);
    let (lo, hi) = if steps.is_empty() {
        (1.0, 10.0)
    } else {
        (lo.log10() - 0.1, hi.log10().max(lo.log10() + 0.2) + 0.1)
    };
    let chart = LogChart::new(lo, hi);
    let mut out = chart.begin(
        "Learning curve: share of seeds whose learned model is working",
        "exploration steps (log scale, 60 per simulated second)",
        "seeds with a working model",
    );
    let mut ticks: Vec<u64> = summary.iter().map(|s| s.steps.max(1)).collect();
    ticks.sort_unstable();
    ticks.dedup();
    for tick in ticks {
        chart.x_tick(&mut out, tick as f64, &tick.to_string());
    }
    for (idx, policy) in policies_of(points).into_iter().enumerate() {
        let mut mine: Vec<&CurveSummary> = summary.iter().filter(|s| s.policy == policy).collect();
        mine.sort_by_key(|s| s.steps);
        let share = |s: &CurveSummary| s.n_working as f64 / s.n_seeds.max(1) as f64;
        let at = |s: &CurveSummary| (chart.x(s.steps.max(1) as f64), chart.y(share(s)));
        let seeds = match mine.first().map_or(0, |s| s.n_seeds) {
            1 => "1 seed".to_owned(),
            n => format!("{n} seeds"),
        };
        let line: Vec<(f64, f64)> = mine.iter().map(|s| at(s)).collect();
        chart.line(
            &mut out,
            idx,
            &line,
            &format!("{} ({seeds})", policy_name(policy)),
        );
        for s in &mine {
            let title = format!(
                "{} at {} steps: {}/{} seeds working",
                policy_name(policy),
                s.steps,
                s.n_working,
                s.n_seeds
            );
            chart.point(&mut out, idx, at(s), &title);
        }
    }
    out.push_str("</svg>\n");
    out
}
