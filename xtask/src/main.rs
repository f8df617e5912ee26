//! `cargo xtask`: the qcm command line. Argument parsing and printing only; the work is in `qcm-scenario`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::{Parser, Subcommand};

mod bench_report;
mod compare;

/// Qualitative causal models: plan, control and explain.
#[derive(Parser)]
#[command(name = "cargo xtask", bin_name = "cargo xtask", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario in the simulator and print the outcome, the subgoal chain and the plan.
    ///
    /// Exit status: 0 when the goal is attained, 1 when the run fails (step budget spent, no
    /// plan), 2 for bad input.
    Run {
        /// The scenario file (RON), such as scenarios/pick_and_place.ron.
        scenario: PathBuf,
        /// Write the report (success, steps, sim_seconds, chain, plan) as RON to this file.
        #[arg(long, value_name = "FILE")]
        report: Option<PathBuf>,
        /// Draw the run from above as SVG to this file.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// Write the model's causal graph as Graphviz DOT to this file.
        #[arg(long, value_name = "FILE")]
        dot: Option<PathBuf>,
    },
    /// Let the robot explore a scenario's world and record a trace (CSV) and its schema (RON).
    Explore {
        /// The scenario whose world and variables to explore.
        scenario: PathBuf,
        /// Steps to record.
        #[arg(long, default_value_t = 20_000)]
        steps: u64,
        /// babble, guided or curious.
        #[arg(long, default_value = "guided")]
        policy: qcm_scenario::Policy,
        /// Seed of every random choice.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The trace to write; the schema goes beside it as NAME.schema.ron.
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// The robot's world: start every episode in a random layout (the sweep's generator)
        /// instead of the scenario's, with the robot and the object moved.
        #[arg(long)]
        random_layouts: bool,
    },
    /// Learn a model from a trace and write it in the format the planner reads.
    Learn {
        /// The trace (CSV).
        trace: PathBuf,
        /// The schema: a model file whose variables are kept (default: TRACE.schema.ron).
        #[arg(long, value_name = "FILE")]
        schema: Option<PathBuf>,
        /// Where to write the learned model (RON).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Share of contradicting samples a row tolerates.
        #[arg(long, default_value_t = 0.05)]
        noise: f64,
        /// A change within this many units per step counts as zero.
        #[arg(long, default_value_t = 1e-6)]
        deadband: f64,
        /// A context split must fix at least this many samples.
        #[arg(long, default_value_t = 3)]
        min_support: u32,
        /// Read a value's change over this many steps (its least-squares slope while the
        /// actions stay the same): more than 1 for sensors noisier than a step's motion.
        #[arg(long, default_value_t = 1)]
        window: usize,
        /// Split each event's regions first on the event's own value, with landmarks where the
        /// events end (`false`: in one tree with the rest, landmarks midway; see README, "The
        /// learning curve over seeds").
        #[arg(long, default_value_t = true, action = clap::ArgAction::Set, value_name = "BOOL")]
        events_by_value: bool,
    },
    /// For each policy and seed, explore, learn at checkpoints, and judge each learned model:
    /// working when it completes the scenario and at least 95% of the 200 random layouts (seed
    /// 8) that the scenario's own model completes.
    ///
    /// Prints, per policy and checkpoint, the seeds with a working model and the median scores,
    /// what the failed layouts were stuck on (the subgoals of the last 30% of their steps, the
    /// commonest three), then the steps to a working model per policy; with one seed (or
    /// --runs), every run's line first. The (policy, seed) runs go in parallel
    /// (RAYON_NUM_THREADS sets how many threads); the output is the same on any number. Exit
    /// status: 0 when the curve was measured; 2 for bad input.
    LearningCurve {
        /// The scenario whose task the learned models must complete.
        scenario: PathBuf,
        /// Policies, comma separated.
        #[arg(long, default_value = "babble,guided,curious", value_delimiter = ',')]
        policies: Vec<qcm_scenario::Policy>,
        /// Exploration steps at which to learn, comma separated.
        #[arg(
            long,
            default_value = "3000,6000,12000,24000,48000",
            value_delimiter = ','
        )]
        checkpoints: Vec<u64>,
        /// Exploration seeds: a comma-separated list of seeds and inclusive ranges, such as
        /// `1..20` or `1,4,10..12` (`--seed` is the same option).
        #[arg(
            long,
            alias = "seed",
            default_value = "1",
            value_delimiter = ',',
            value_parser = seed_range
        )]
        seeds: Vec<std::ops::RangeInclusive<u64>>,
        /// Run the 200 layouts for every learned model, not only for those that complete the
        /// scenario (slower: a failing model tends to spend the step budget on every layout).
        #[arg(long)]
        all_layouts: bool,
        /// Print every run's line (policy, seed, checkpoint) before the summary; always done
        /// with one seed.
        #[arg(long)]
        runs: bool,
        /// Draw the curve (share of seeds working against steps, one line per policy) as SVG to
        /// this file.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// As `learn --events-by-value`.
        #[arg(long, default_value_t = true, action = clap::ArgAction::Set, value_name = "BOOL")]
        events_by_value: bool,
        /// As `learn --window`: for a scenario whose world has noisy sensors.
        #[arg(long, default_value_t = 1)]
        window: usize,
        /// As `learn --noise`.
        #[arg(long, default_value_t = 0.05)]
        noise: f64,
        /// As `explore --random-layouts`.
        #[arg(long)]
        random_layouts: bool,
    },
    /// Run a scenario on many random layouts and print the success rate per class of layout and
    /// the steps against the wall-aware lower bound.
    ///
    /// Layout i depends only on the seed and i, so the same seed gives the same table and files on
    /// any number of threads (RAYON_NUM_THREADS sets how many). Exit status: 0 when the sweep ran,
    /// whatever its failures; 2 for bad input.
    Sweep {
        /// The scenario whose model, goal, world, control and step budget every layout uses.
        scenario: PathBuf,
        /// How many random layouts.
        #[arg(long, default_value_t = 1000)]
        layouts: usize,
        /// Seed of the layouts.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Write every layout's result to this file: CSV if it ends in .csv, else RON.
        #[arg(long, value_name = "FILE")]
        report: Option<PathBuf>,
        /// Write each failed layout as a scenario file, DIR/NAME_layout_INDEX.ron, that
        /// `cargo xtask run` reproduces (default: write none).
        #[arg(long, value_name = "DIR")]
        failures: Option<PathBuf>,
        /// Also draw each failed run as DIR/NAME_layout_INDEX.svg (needs --failures).
        #[arg(long, requires = "failures")]
        svg: bool,
    },
    /// Compare qcm with reinforcement learning (tabular Q-learning and Dyna-Q) on a robot
    /// scenario over several seeds: steps to the first success, to 90% of random start poses and
    /// to a working model, new layouts and goals without retraining, learning time, and what
    /// each can explain. Every number but the time is the same on any number of threads. Exit
    /// status: 0 when it ran; 2 for bad input.
    Compare(compare::CompareArgs),
    /// Measure the headline numbers (planner, learner, closed loop, sweep; the comparison with
    /// --compare) in one run and write them to BENCHMARKS.md.
    BenchReport(bench_report::BenchReportArgs),
    /// Print the structural difference between two models.
    DiffModel {
        /// The reference model.
        a: PathBuf,
        /// The model compared with it.
        b: PathBuf,
    },
}

/// Bad input (exit 2) as opposed to a run that failed (exit 1).
struct BadInput(anyhow::Error);

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            report,
            svg,
            dot,
        } => match run(&scenario, report, svg, dot) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::from(1),
            Err(BadInput(e)) => bad(e),
        },
        Command::Explore {
            scenario,
            steps,
            policy,
            seed,
            out,
            random_layouts,
        } => done(explore(
            &scenario,
            steps,
            policy,
            (seed, random_layouts),
            &out,
        )),
        Command::Learn {
            trace,
            schema,
            out,
            noise,
            deadband,
            min_support,
            window,
            events_by_value,
        } => {
            let options = qcm_scenario::LearnOptions {
                noise,
                deadband,
                min_support,
                window,
                events_by_value,
                ..qcm_scenario::LearnOptions::default()
            };
            done(learn(&trace, schema, &out, options))
        }
        Command::LearningCurve {
            scenario,
            policies,
            checkpoints,
            seeds,
            all_layouts,
            runs,
            svg,
            events_by_value,
            window,
            noise,
            random_layouts,
        } => {
            let mut options =
                qcm_scenario::CurveOptions::new(&policies, &checkpoints, &seed_list(&seeds));
            options.random_layouts = random_layouts;
            if all_layouts {
                options.judging = qcm_scenario::Judging::Full;
            }
            options.learn.events_by_value = events_by_value;
            options.learn.window = window;
            options.learn.noise = noise;
            done(curve(&scenario, &options, runs, svg.as_deref()))
        }
        Command::Sweep {
            scenario,
            layouts,
            seed,
            report,
            failures,
            svg,
        } => done(sweep(
            &scenario,
            layouts,
            seed,
            report.as_deref(),
            failures.as_deref(),
            svg,
        )),
        Command::Compare(args) => done(compare::run(args)),
        Command::BenchReport(args) => done(bench_report::run(args)),
        Command::DiffModel { a, b } => done(
            qcm_scenario::diff_files(&a, &b)
                .map(|d| say(&d.to_string()))
                .map_err(|e| BadInput(e.into())),
        ),
    }
}

/// Prints to standard output; a closed pipe (`| head`) is not an error worth a panic.
fn say(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// Prints bad input: a scenario's, model's or trace's error with the line it is about and
/// carets under the place (coloured only on a terminal), anything else as its chain.
fn bad(e: anyhow::Error) -> ExitCode {
    use std::io::IsTerminal;
    let style = match std::io::stderr().is_terminal() {
        true => qcm_scenario::Style::Terminal,
        false => qcm_scenario::Style::Plain,
    };
    let outermost = e.chain().next();
    match outermost.and_then(|e| e.downcast_ref::<qcm_scenario::ScenarioError>()) {
        Some(scenario) => eprintln!("error: {}", scenario.render(style)),
        None => eprintln!("error: {e:#}"),
    }
    ExitCode::from(2)
}

fn done(result: Result<(), BadInput>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(BadInput(e)) => bad(e),
    }
}

fn explore(
    path: &Path,
    steps: u64,
    policy: qcm_scenario::Policy,
    (seed, random_layouts): (u64, bool),
    out: &Path,
) -> Result<(), BadInput> {
    let scenario = qcm_scenario::Scenario::load(path).map_err(|e| BadInput(e.into()))?;
    let schema_path = qcm_scenario::schema_path_for(out);
    let inputs = [scenario.file.path.clone(), scenario.model_path.clone()];
    for file in [out, schema_path.as_path()] {
        refuse_inputs(file, &inputs).map_err(BadInput)?;
    }
    let bar = indicatif::ProgressBar::new(steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} steps ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!("exploring ({policy:?})"));
    let mut options = qcm_scenario::ExploreOptions::new(steps, policy);
    options.seed = seed;
    options.random_layouts = random_layouts;
    let exploration = qcm_scenario::explore(&scenario, &options, &mut |n| bar.set_position(n))
        .map_err(|e| BadInput(e.into()))?;
    bar.finish_and_clear();
    let files = qcm_scenario::exploration_files(&exploration);
    write(out, &files.trace_csv, "trace")?;
    write(&schema_path, &files.schema_ron, "schema")?;
    Ok(())
}

fn learn(
    trace: &Path,
    schema: Option<PathBuf>,
    out: &Path,
    options: qcm_scenario::LearnOptions,
) -> Result<(), BadInput> {
    let schema = schema.unwrap_or_else(|| qcm_scenario::schema_path_for(trace));
    refuse_inputs(out, &[trace.to_path_buf(), schema.clone()]).map_err(BadInput)?;
    let learned =
        qcm_scenario::learn_files(trace, &schema, &options).map_err(|e| BadInput(e.into()))?;
    say(&qcm_scenario::learn_report(&learned));
    let header = format!("// Learned by `cargo xtask learn {}`.\n", trace.display());
    write(
        out,
        &format!("{header}{}", qcm_scenario::model_ron(&learned.spec)),
        "model",
    )
}

/// A seed or an inclusive range of seeds: `7` or `1..20`.
fn seed_range(text: &str) -> Result<std::ops::RangeInclusive<u64>, String> {
    let number = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|_| format!("`{t}` is not a seed (a whole number)"))
    };
    match text.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (number(a)?, number(b.strip_prefix('=').unwrap_or(b))?);
            if a > b {
                return Err(format!(
                    "the range {text} is empty (write the smaller seed first)"
                ));
            }
            Ok(a..=b)
        }
        None => number(text).map(|n| n..=n),
    }
}

/// The seeds of the ranges, each once, in the order first given.
fn seed_list(ranges: &[std::ops::RangeInclusive<u64>]) -> Vec<u64> {
    let mut seeds: Vec<u64> = Vec::new();
    for seed in ranges.iter().flat_map(|r| r.clone()) {
        if !seeds.contains(&seed) {
            seeds.push(seed);
        }
    }
    seeds
}

fn curve(
    path: &Path,
    options: &qcm_scenario::CurveOptions,
    runs: bool,
    svg: Option<&Path>,
) -> Result<(), BadInput> {
    let (policies, seeds) = (&options.policies, &options.seeds);
    let scenario = qcm_scenario::Scenario::load(path).map_err(|e| BadInput(e.into()))?;
    let inputs = [scenario.file.path.clone(), scenario.model_path.clone()];
    if let Some(file) = svg {
        refuse_inputs(file, &inputs).map_err(BadInput)?;
    }
    let style = |unit: &str| {
        indicatif::ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{elapsed}}, {{eta}} left)"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    };
    let bar = indicatif::ProgressBar::new(qcm_scenario::WORKING_LAYOUTS as u64);
    bar.set_style(style("layouts"));
    bar.set_message("the working set (hand-written model)");
    let set = qcm_scenario::WorkingSet::standard(&scenario, || bar.inc(1))
        .map_err(|e| BadInput(e.into()))?;
    bar.finish_and_clear();
    let bar = indicatif::ProgressBar::new(
        (policies.len() * seeds.len() * options.checkpoints.len()) as u64,
    );
    bar.set_style(style("learned models"));
    bar.set_message(format!(
        "learning curve ({} policies x {} seeds)",
        policies.len(),
        seeds.len()
    ));
    let points = qcm_scenario::learning_curve(&scenario, options, &set, |_| bar.inc(1))
        .map_err(|e| BadInput(e.into()))?;
    bar.finish_and_clear();
    let seeds_text = match seeds.as_slice() {
        [one] => format!("seed {one}"),
        _ => format!("{} seeds", seeds.len()),
    };
    say(&format!(
        "learning curve of {} ({}), {seeds_text}\n",
        scenario.file.spec.name,
        path.display()
    ));
    if runs || seeds.len() == 1 {
        say(&qcm_scenario::curve_points_table(&points));
        say("\n");
    }
    say(&qcm_scenario::curve_table(&points, &set));
    if let Some(file) = svg {
        write(file, &qcm_scenario::curve_svg(&points), "drawing")?;
    }
    Ok(())
}

fn sweep(
    path: &Path,
    n_layouts: usize,
    seed: u64,
    report: Option<&Path>,
    failures: Option<&Path>,
    svg: bool,
) -> Result<(), BadInput> {
    let scenario = qcm_scenario::Scenario::load(path).map_err(|e| BadInput(e.into()))?;
    let inputs = [scenario.file.path.clone(), scenario.model_path.clone()];
    if let Some(file) = report {
        refuse_inputs(file, &inputs).map_err(BadInput)?;
    }
    let layouts = qcm_scenario::random_layouts(&scenario.file.spec.world, seed, n_layouts)
        .map_err(|e| BadInput(e.into()))?;
    let bar = indicatif::ProgressBar::new(n_layouts as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} layouts ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!("sweeping {}", scenario.file.spec.name));
    let results =
        qcm_scenario::sweep(&scenario, &layouts, || bar.inc(1)).map_err(|e| BadInput(e.into()))?;
    bar.finish_and_clear();
    say(&format!(
        "sweep of {} ({}), seed {seed}\n",
        scenario.file.spec.name,
        path.display()
    ));
    say(&qcm_scenario::sweep_table(&results));
    if let Some(file) = report {
        let text = if file.extension().is_some_and(|e| e == "csv") {
            qcm_scenario::sweep_csv(&results)
        } else {
            qcm_scenario::sweep_ron(&results)
        };
        write(file, &text, "results")?;
    }
    if let Some(dir) = failures {
        write_failures(&scenario, &results, path, seed, dir, svg, &inputs)?;
    }
    Ok(())
}

/// Writes each failed layout as a scenario file in `dir` (and its drawing, with `svg`), runs the
/// written file again, and warns if it does not reproduce the sweep's result.
fn write_failures(
    scenario: &qcm_scenario::Scenario,
    results: &[qcm_scenario::LayoutResult],
    path: &Path,
    seed: u64,
    dir: &Path,
    svg: bool,
    inputs: &[PathBuf],
) -> Result<(), BadInput> {
    let failed: Vec<&qcm_scenario::LayoutResult> = results.iter().filter(|r| !r.success).collect();
    if failed.is_empty() {
        say("no failed layouts to write\n");
        return Ok(());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create {}", dir.display()))
        .map_err(BadInput)?;
    // The model path as the new files must name it: relative to their folder where there is a
    // common root, else absolute.
    let model = std::fs::canonicalize(&scenario.model_path)
        .with_context(|| format!("cannot find {}", scenario.model_path.display()))
        .map_err(BadInput)?;
    let folder = std::fs::canonicalize(dir)
        .with_context(|| format!("cannot find {}", dir.display()))
        .map_err(BadInput)?;
    let model = qcm_scenario::relative_path(&folder, &model).unwrap_or(model);
    let origin = format!("`cargo xtask sweep {} --seed {seed}`", path.display());
    for result in &failed {
        let stem = qcm_scenario::layout_file_stem(scenario, result.index);
        let file = dir.join(format!("{stem}.ron"));
        refuse_inputs(&file, inputs).map_err(BadInput)?;
        let text =
            qcm_scenario::layout_scenario_ron(scenario, result, &model.to_string_lossy(), &origin);
        std::fs::write(&file, text)
            .with_context(|| format!("cannot write {}", file.display()))
            .map_err(BadInput)?;
        let again = qcm_scenario::Scenario::load(&file).map_err(|e| BadInput(e.into()))?;
        let run = qcm_scenario::run(&again).map_err(|e| BadInput(e.into()))?;
        if (run.report.success, run.report.steps) != (result.success, result.steps) {
            eprintln!(
                "warning: {} does not reproduce layout {}: {} after {} steps",
                file.display(),
                result.index,
                run.report.outcome.as_str(),
                run.report.steps
            );
        }
        if svg {
            let drawing = dir.join(format!("{stem}.svg"));
            refuse_inputs(&drawing, inputs).map_err(BadInput)?;
            std::fs::write(&drawing, qcm_scenario::svg(&run))
                .with_context(|| format!("cannot write {}", drawing.display()))
                .map_err(BadInput)?;
        }
    }
    let what = match (failed.len(), svg) {
        (1, false) => "failed layout as a scenario",
        (1, true) => "failed layout as a scenario and a drawing",
        (_, false) => "failed layouts as scenarios",
        (_, true) => "failed layouts as scenarios and drawings",
    };
    say(&format!(
        "wrote {} {what} to {}\n",
        failed.len(),
        dir.display()
    ));
    Ok(())
}

fn write(file: &Path, text: &str, what: &str) -> Result<(), BadInput> {
    std::fs::write(file, text)
        .with_context(|| format!("cannot write the {what} to {}", file.display()))
        .map_err(BadInput)?;
    say(&format!("wrote the {what} to {}\n", file.display()));
    Ok(())
}

fn run(
    path: &Path,
    report: Option<PathBuf>,
    svg: Option<PathBuf>,
    dot: Option<PathBuf>,
) -> Result<bool, BadInput> {
    let scenario = qcm_scenario::Scenario::load(path).map_err(|e| BadInput(e.into()))?;
    let inputs = [scenario.file.path.clone(), scenario.model_path.clone()];
    for out in [&report, &svg, &dot].into_iter().flatten() {
        refuse_inputs(out, &inputs).map_err(BadInput)?;
    }
    let run = qcm_scenario::run(&scenario).map_err(|e| BadInput(e.into()))?;
    say(&qcm_scenario::summary(&run.report));
    let outputs = [
        (report, qcm_scenario::report_ron(&run.report), "report"),
        (svg, qcm_scenario::svg(&run), "drawing"),
        (dot, scenario.model.to_dot(), "causal graph"),
    ];
    for (file, text, what) in outputs {
        if let Some(file) = file {
            write(&file, &text, what)?;
        }
    }
    Ok(run.report.success)
}

/// An output file must not be one of the files the user wrote as input.
fn refuse_inputs(out: &Path, inputs: &[PathBuf]) -> anyhow::Result<()> {
    let canonical = |p: &Path| std::fs::canonicalize(p).ok();
    if let Some(out_c) = canonical(out)
        && inputs.iter().any(|i| canonical(i).as_ref() == Some(&out_c))
    {
        bail!(
            "{} is an input of this run; refusing to overwrite it",
            out.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{seed_list, seed_range};

    #[test]
    fn seeds_are_single_numbers_and_inclusive_ranges_each_taken_once() {
        let ranges: Vec<_> = ["1..3", "7", "2..=4"]
            .iter()
            .map(|t| seed_range(t).expect("parses"))
            .collect();
        assert_eq!(seed_list(&ranges), [1, 2, 3, 7, 4]);
        assert_eq!(seed_range("5..5"), Ok(5..=5));
        assert!(seed_range("3..1").is_err_and(|e| e.contains("empty")));
        assert!(seed_range("a..2").is_err_and(|e| e.contains("`a`")));
        assert!(seed_range("-1").is_err());
    }
}
