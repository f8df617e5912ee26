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
            Err(BadInput(e)) => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
    }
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
    print!("{}", qcm_scenario::summary(&run.report));
    let outputs = [
        (report, qcm_scenario::report_ron(&run.report), "report"),
        (svg, qcm_scenario::svg(&run), "drawing"),
        (dot, scenario.model.to_dot(), "causal graph"),
    ];
    for (file, text, what) in outputs {
        if let Some(file) = file {
            std::fs::write(&file, text)
                .with_context(|| format!("cannot write the {what} to {}", file.display()))
                .map_err(BadInput)?;
            println!("wrote the {what} to {}", file.display());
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
