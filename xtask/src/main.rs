//! `cargo xtask`: the qcm command line. Argument parsing and printing only; the work is in `qcm-scenario`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::{Parser, Subcommand};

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
    },
    /// For each policy, explore, learn at checkpoints, and run the scenario with each learned model.
    LearningCurve {
        /// The scenario whose task the learned models must complete.
        scenario: PathBuf,
        /// Policies, comma separated.
        #[arg(long, default_value = "babble,guided,curious", value_delimiter = ',')]
        policies: Vec<qcm_scenario::Policy>,
        /// Exploration steps at which to learn, comma separated.
        #[arg(long, default_value = "2000,5000,10000,20000", value_delimiter = ',')]
        checkpoints: Vec<u64>,
        /// Seed of every random choice.
        #[arg(long, default_value_t = 1)]
        seed: u64,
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
        } => done(explore(&scenario, steps, policy, seed, &out)),
        Command::Learn {
            trace,
            schema,
            out,
            noise,
            deadband,
            min_support,
        } => {
            let options = qcm_scenario::LearnOptions {
                noise,
                deadband,
                min_support,
                ..qcm_scenario::LearnOptions::default()
            };
            done(learn(&trace, schema, &out, options))
        }
        Command::LearningCurve {
            scenario,
            policies,
            checkpoints,
            seed,
        } => done(curve(&scenario, &policies, &checkpoints, seed)),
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

fn bad(e: anyhow::Error) -> ExitCode {
    eprintln!("error: {e:#}");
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
    seed: u64,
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
    let exploration = qcm_scenario::explore(&scenario, &options, &mut |n| bar.set_position(n))
        .map_err(|e| BadInput(e.into()))?;
    bar.finish_and_clear();
    let (csv, schema) = qcm_scenario::exploration_files(&exploration);
    write(out, &csv, "trace")?;
    write(&schema_path, &schema, "schema")?;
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

fn curve(
    path: &Path,
    policies: &[qcm_scenario::Policy],
    checkpoints: &[u64],
    seed: u64,
) -> Result<(), BadInput> {
    let scenario = qcm_scenario::Scenario::load(path).map_err(|e| BadInput(e.into()))?;
    let bar = indicatif::ProgressBar::new((policies.len() * checkpoints.len()) as u64);
    let points =
        qcm_scenario::learning_curve(&scenario, policies, checkpoints, seed, &mut |_| bar.inc(1))
            .map_err(|e| BadInput(e.into()))?;
    bar.finish_and_clear();
    say(&qcm_scenario::curve_table(&points));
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
                run.report.outcome,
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
