//! Sweeping a scenario over many layouts: run it on each (in parallel, with the results in
//! layout order), classify the layouts, compare the steps with the wall-aware lower bound, and
//! render the success rates and step ratios as a table, every result as CSV or RON, and a failed
//! layout as a scenario file that reproduces it.
//!
//! A result depends only on the scenario and its layout, and rayon's `collect` keeps the order,
//! so a sweep gives the same results, table and files on any number of threads.

use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

use qcm_sim::Layout;
use rayon::prelude::*;
use serde::Serialize;

use crate::bound::pick_and_place_lower_bound;
use crate::error::ScenarioError;
use crate::file::ScenarioSpec;
use crate::layouts::{LayoutClass, classify};
use crate::run::{Scenario, run};

/// What one layout of a sweep gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LayoutResult {
    /// The layout's index in the sweep (for random layouts, its index in [`crate::random_layout`]).
    pub index: usize,
    /// The layout.
    pub layout: Layout,
    /// Its classes ([`classify`]).
    pub classes: Vec<LayoutClass>,
    /// Whether every goal state held before the step budget was spent.
    pub success: bool,
    /// `goal attained`, `step budget spent`, or `no plan`.
    pub outcome: String,
    /// Control steps taken.
    pub steps: u64,
    /// Steps of the wall-aware lower bound ([`crate::pick_and_place_lower_bound`]) when the goal
    /// is the pick-and-place goal (one `ApproxGoal` on `dist_obj_green`).
    pub bound_steps: Option<u64>,
    /// `steps / bound_steps`, when there is a bound of at least one step.
    pub ratio: Option<f64>,
    /// For a failed run, what it was stuck on ([`stuck_on`]).
    pub stuck_on: Option<String>,
}

/// The share of a failed run's last steps that [`stuck_on`] reads.
pub const STUCK_TAIL: f64 = 0.3;

/// The share of those steps a subgoal must have been active for to be named.
pub const STUCK_SHARE: f64 = 0.2;

/// What a run spent the last [`STUCK_TAIL`] of its steps on, from its chain as it happened: the
/// subgoal variables active for at least [`STUCK_SHARE`] of them, by name, joined by ` + `, each
/// with the actions it was worked on with, by sign (`bumper (drive = -) + or_red (drive = +)`:
/// turning free and turning to face, in turn). Runs that fail the same way read the same,
/// whatever their numbers; `None` for a run with no chain.
pub fn stuck_on(report: &crate::run::Report) -> Option<String> {
    let mut named: Vec<(String, Vec<String>)> =
        qcm_agent::worked_on(&report.full_chain, report.steps, STUCK_TAIL)
            .into_iter()
            .filter(|(_, share, _)| *share >= STUCK_SHARE)
            .map(|(var, _, mut actions)| {
                actions.sort();
                (var, actions)
            })
            .collect();
    named.sort();
    let named: Vec<String> = named
        .into_iter()
        .map(|(var, actions)| format!("{var} ({})", actions.join(", ")))
        .collect();
    (!named.is_empty()).then(|| named.join(" + "))
}

/// The scenario with its layout replaced: the same model, goal, world, control and step budget.
pub fn with_layout(scenario: &Scenario, layout: Layout) -> Scenario {
    let mut out = scenario.clone();
    out.file.spec.layout = layout;
    out
}

/// The world of layout `index`: the scenario's, with the faults drawing from a stream of their
/// own (the fault seed mixed with the index), so that a fault rate means the same in every run
/// instead of striking every run at the same steps.
fn layout_world(world: &qcm_sim::WorldParams, index: usize) -> qcm_sim::WorldParams {
    let mut world = *world;
    world.faults.seed = world
        .faults
        .seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(index as u64);
    world
}

/// Runs layout `index` of a sweep.
fn run_layout(
    scenario: &Scenario,
    index: usize,
    layout: Layout,
) -> Result<LayoutResult, ScenarioError> {
    let mut scenario = with_layout(scenario, layout);
    scenario.file.spec.world = layout_world(&scenario.file.spec.world, index);
    let spec = &scenario.file.spec;
    let outcome = run(&scenario)?;
    let bound_steps = crate::bound::pick_and_place_tolerance(&spec.goal)
        .zip(outcome.start.as_ref())
        .map(|(tolerance_m, start)| pick_and_place_lower_bound(start, tolerance_m).steps);
    let report = outcome.report;
    let stuck_on = if report.success {
        None
    } else {
        stuck_on(&report)
    };
    Ok(LayoutResult {
        index,
        layout,
        classes: classify(&spec.world, &layout),
        success: report.success,
        outcome: report.outcome.as_str().to_owned(),
        steps: report.steps,
        bound_steps,
        ratio: bound_steps
            .filter(|&b| b > 0)
            .map(|b| report.steps as f64 / b as f64),
        stuck_on,
    })
}

/// Runs the scenario once per layout, in parallel on rayon's current thread pool (the global one
/// unless called inside [`rayon::ThreadPool::install`]), and returns one result per layout in
/// the order of `layouts`. `progress` is called once after each run, from whichever thread ran it.
///
/// A layout that cannot be run (one the simulator refuses) is an error; the one returned is that
/// of the first such layout in order, whatever the threads.
///
/// ```no_run
/// use qcm_scenario::{Scenario, random_layouts, sweep, sweep_table};
///
/// let scenario = Scenario::load("scenarios/pick_and_place.ron")?;
/// let layouts = random_layouts(&scenario.file.spec.world, 1, 100)?;
/// let results = sweep(&scenario, &layouts, || {})?;
/// print!("{}", sweep_table(&results));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sweep(
    scenario: &Scenario,
    layouts: &[Layout],
    progress: impl Fn() + Sync,
) -> Result<Vec<LayoutResult>, ScenarioError> {
    let results: Vec<Result<LayoutResult, ScenarioError>> = layouts
        .par_iter()
        .enumerate()
        .map(|(index, &layout)| {
            let result = run_layout(scenario, index, layout);
            progress();
            result
        })
        .collect();
    results.into_iter().collect()
}

/// The value of rank `q` (0 to 1) in `sorted`, by nearest rank: the smallest value with at least
/// that share of the values at or below it.
fn quantile<T: Copy>(sorted: &[T], q: f64) -> Option<T> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let rank = ((q * n as f64).ceil() as usize).clamp(1, n);
    Some(sorted[rank - 1])
}

/// `successes` of `count` as a percentage, or `-` of none.
fn rate(successes: usize, count: usize) -> String {
    if count == 0 {
        "-".to_owned()
    } else {
        format!("{:.1}%", 100.0 * successes as f64 / count as f64)
    }
}

/// One row of the quantile table: `name`, then the [`QUANTILES`] of `sorted`, or `-` when empty.
fn quantile_row<T: Copy>(name: &str, sorted: &[T], show: impl Fn(T) -> String) -> String {
    let cells: Vec<String> = QUANTILES
        .iter()
        .map(|&q| quantile(sorted, q).map_or("-".to_owned(), &show))
        .collect();
    format!(
        "{:<32} {:>8} {:>10} {:>7} {:>7}\n",
        name, cells[0], cells[1], cells[2], cells[3]
    )
}

/// The quantiles a table row shows: median, p90, p99, max.
const QUANTILES: [f64; 4] = [0.5, 0.9, 0.99, 1.0];

/// How many of the worst layouts and of the failed ones the table names.
const NAMED: usize = 10;

/// The sweep as a table: the count of each outcome; the success rate per class and overall
/// (layouts, successes, rate, and the median steps / lower bound of the successful runs); over
/// the successful runs, the median, p90, p99 and max (by nearest rank) of steps / lower bound,
/// of the steps and of the bound; and the layouts with the largest ratios and the first failed
/// layouts, by index.
pub fn sweep_table(results: &[LayoutResult]) -> String {
    let successes = results.iter().filter(|r| r.success).count();
    let mut out = format!(
        "{} layouts: {} succeeded ({})\n",
        results.len(),
        successes,
        rate(successes, results.len())
    );
    let mut outcomes: Vec<(&str, usize)> = Vec::new();
    for r in results {
        match outcomes.iter_mut().find(|(o, _)| *o == r.outcome) {
            Some((_, n)) => *n += 1,
            None => outcomes.push((&r.outcome, 1)),
        }
    }
    outcomes.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
    let outcomes: Vec<String> = outcomes.iter().map(|(o, n)| format!("{o} {n}")).collect();
    let _ = writeln!(out, "outcomes: {}\n", outcomes.join(", "));

    let _ = writeln!(
        out,
        "{:<32} {:>8} {:>10} {:>7} {:>13}",
        "class", "layouts", "succeeded", "rate", "median ratio"
    );
    let class_row = |name: &str, of: &[&LayoutResult]| {
        let won = of.iter().filter(|r| r.success).count();
        let mut ratios: Vec<f64> = of
            .iter()
            .filter(|r| r.success)
            .filter_map(|r| r.ratio)
            .collect();
        ratios.sort_by(f64::total_cmp);
        let median = quantile(&ratios, 0.5).map_or("-".to_owned(), |x| format!("{x:.2}"));
        format!(
            "{:<32} {:>8} {:>10} {:>7} {:>13}\n",
            name,
            of.len(),
            won,
            rate(won, of.len()),
            median
        )
    };
    for class in LayoutClass::ALL {
        let of: Vec<&LayoutResult> = results
            .iter()
            .filter(|r| r.classes.contains(&class))
            .collect();
        out += &class_row(class.name(), &of);
    }
    out += &class_row("all", &results.iter().collect::<Vec<_>>());
    out += "\n";

    let won: Vec<&LayoutResult> = results.iter().filter(|r| r.success).collect();
    let mut ratios: Vec<f64> = won.iter().filter_map(|r| r.ratio).collect();
    ratios.sort_by(f64::total_cmp);
    let mut steps: Vec<u64> = won.iter().map(|r| r.steps).collect();
    steps.sort_unstable();
    let mut bounds: Vec<u64> = won.iter().filter_map(|r| r.bound_steps).collect();
    bounds.sort_unstable();
    let _ = writeln!(
        out,
        "{:<32} {:>8} {:>10} {:>7} {:>7}",
        format!("over {} successful runs", won.len()),
        "median",
        "p90",
        "p99",
        "max"
    );
    out += &quantile_row("steps / lower bound", &ratios, |x| format!("{x:.2}"));
    out += &quantile_row("steps", &steps, |x| x.to_string());
    out += &quantile_row("lower bound (steps)", &bounds, |x| x.to_string());

    let mut worst: Vec<(usize, f64)> = won
        .iter()
        .filter_map(|r| Some((r.index, r.ratio?)))
        .collect();
    worst.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    if !worst.is_empty() {
        let named: Vec<String> = worst
            .iter()
            .take(NAMED)
            .map(|(index, ratio)| format!("{index} ({ratio:.2})"))
            .collect();
        let _ = writeln!(out, "\nlargest ratios: {}", named.join(", "));
    }
    let failed: Vec<String> = results
        .iter()
        .filter(|r| !r.success)
        .map(|r| r.index.to_string())
        .collect();
    if !failed.is_empty() {
        let more = if failed.len() > NAMED { ", ..." } else { "" };
        let named = &failed[..failed.len().min(NAMED)];
        let _ = writeln!(out, "failed layouts: {}{more}", named.join(", "));
    }
    let n_failed = results.iter().filter(|r| !r.success).count();
    if n_failed > 0 {
        let _ = writeln!(out, "\n{}", stuck_heading(n_failed));
        out += &stuck_table(
            results.iter().map(|r| (r.success, r.stuck_on.as_deref())),
            NAMED,
        );
    }
    out
}

/// The failed runs counted by what they were stuck on ([`stuck_on`]), most first (ties by
/// name), at most `named` lines and a line for the rest; empty when none failed. `runs` gives
/// each run's success and what it was stuck on.
pub fn stuck_table<'a>(
    runs: impl Iterator<Item = (bool, Option<&'a str>)>,
    named: usize,
) -> String {
    let mut counts: Vec<(&str, usize)> = Vec::new();
    let mut failed = 0;
    for (_, stuck) in runs.filter(|(success, _)| !success) {
        failed += 1;
        let key = stuck.unwrap_or("(no chain)");
        match counts.iter_mut().find(|(k, _)| *k == key) {
            Some((_, n)) => *n += 1,
            None => counts.push((key, 1)),
        }
    }
    if failed == 0 {
        return String::new();
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
    let mut out = String::new();
    for (key, n) in counts.iter().take(named) {
        let _ = writeln!(out, "{n:>6}  {key}");
    }
    if counts.len() > named {
        let rest: usize = counts[named..].iter().map(|(_, n)| n).sum();
        let _ = writeln!(out, "{rest:>6}  ({} other kinds)", counts.len() - named);
    }
    out
}

/// `n` failed runs, in words.
fn failed_runs(n: usize) -> String {
    format!("{n} failed run{}", if n == 1 { "" } else { "s" })
}

/// The heading of a [`stuck_table`] of `n` failed runs.
pub fn stuck_heading(n: usize) -> String {
    format!(
        "{} by what the last {:.0}% of their steps worked on:",
        failed_runs(n),
        100.0 * STUCK_TAIL
    )
}

/// A class's key in CSV: its variant name.
fn class_key(class: LayoutClass) -> String {
    format!("{class:?}")
}

/// Every result as CSV, one row per layout with a header; classes are joined by `;`, a missing
/// bound or ratio is an empty cell, numbers are written so that they read back exactly, and what
/// a failed run was stuck on is quoted (empty for a success).
pub fn sweep_csv(results: &[LayoutResult]) -> String {
    let mut out = String::from(
        "index,classes,success,outcome,steps,bound_steps,ratio,robot_x,robot_y,heading_deg,button_x,button_y,object_x,object_y,green_x,green_y,stuck_on\n",
    );
    for r in results {
        let classes: Vec<String> = r.classes.iter().map(|&c| class_key(c)).collect();
        let l = &r.layout;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.index,
            classes.join(";"),
            r.success,
            r.outcome,
            r.steps,
            r.bound_steps.map_or(String::new(), |b| b.to_string()),
            r.ratio.map_or(String::new(), |x| x.to_string()),
            l.robot.x,
            l.robot.y,
            l.heading_deg,
            l.button.x,
            l.button.y,
            l.object.x,
            l.object.y,
            l.green.x,
            l.green.y,
            // Quoted: an entry with several actions holds commas.
            r.stuck_on
                .as_deref()
                .map_or(String::new(), |s| format!("\"{}\"", s.replace('"', "\"\""))),
        );
    }
    out
}

/// Every result as RON: a list with one entry per layout.
pub fn sweep_ron(results: &[LayoutResult]) -> String {
    let config = ron::ser::PrettyConfig::new().struct_names(false);
    ron::ser::to_string_pretty(results, config)
        .map(|text| text + "\n")
        .unwrap_or_else(|e| format!("// the results could not be written: {e}\n"))
}

/// The file name, without extension, of the scenario that reproduces layout `index`:
/// `<scenario name>_layout_<index>`.
pub fn layout_file_stem(scenario: &Scenario, index: usize) -> String {
    format!("{}_layout_{index}", scenario.file.spec.name)
}

/// A scenario file (RON) that reproduces one layout of a sweep with `cargo xtask run`: the
/// scenario's model (written as `model`, which must resolve from the folder the file goes to),
/// goal, world, control and step budget, and the layout. `origin` says in the file's first line
/// and in its `doc` where the layout came from (the sweep's command line, say).
pub fn layout_scenario_ron(
    scenario: &Scenario,
    result: &LayoutResult,
    model: &str,
    origin: &str,
) -> String {
    let classes: Vec<&str> = result.classes.iter().map(|c| c.name()).collect();
    let bound = result
        .bound_steps
        .map_or(String::new(), |b| format!(" (lower bound {b})"));
    let doc = format!(
        "Layout {} of {origin}: {} after {} steps{bound}; {}",
        result.index,
        result.outcome,
        result.steps,
        classes.join(", ")
    );
    let spec = ScenarioSpec {
        name: layout_file_stem(scenario, result.index),
        doc: doc.clone(),
        model: model.to_owned(),
        layout: result.layout,
        world: layout_world(&scenario.file.spec.world, result.index),
        ..scenario.file.spec.clone()
    };
    let config = ron::ser::PrettyConfig::new().struct_names(false);
    let body = ron::ser::to_string_pretty(&spec, config)
        .unwrap_or_else(|e| format!("// the scenario could not be written: {e}"));
    format!("// {doc}\n{body}\n")
}

/// The path to `to` relative to the folder `from_dir`, both absolute (canonical) paths: as many
/// `..` as `from_dir` has components past the common prefix, then the rest of `to`. `None` when
/// they have no common root (two drives).
///
/// ```
/// use std::path::{Path, PathBuf};
/// use qcm_scenario::relative_path;
///
/// let rel = relative_path(Path::new("/w/target/sweep"), Path::new("/w/models/m.ron"));
/// assert_eq!(rel, Some(PathBuf::from("../../models/m.ron")));
/// ```
pub fn relative_path(from_dir: &Path, to: &Path) -> Option<PathBuf> {
    let from: Vec<Component> = from_dir.components().collect();
    let to: Vec<Component> = to.components().collect();
    let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return None;
    }
    let mut out = PathBuf::new();
    for _ in common..from.len() {
        out.push("..");
    }
    for part in &to[common..] {
        out.push(part.as_os_str());
    }
    Some(out)
}
