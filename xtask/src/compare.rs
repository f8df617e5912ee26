//! `cargo xtask compare`: qcm against reinforcement learning, and the baselines' grid.

use std::path::{Path, PathBuf};

use qcm_scenario::compare::{
    CompareOptions, Method, compare, compare_runs_table, compare_svg, compare_table, dyna_grid,
    goal_suite, grid_best, grid_progress_per_run, grid_search, grid_table, rl_grid,
};

use crate::{BadInput, refuse_inputs, say, seed_list, write};

/// The command line's options of `compare`.
#[derive(clap::Args)]
pub(crate) struct CompareArgs {
    /// The scenario (a robot scenario), such as scenarios/pick_and_place.ron.
    scenario: PathBuf,
    /// Seeds: a comma-separated list of seeds and inclusive ranges, such as `1..5`.
    #[arg(long, alias = "seed", default_value = "1..5", value_delimiter = ',', value_parser = crate::seed_range)]
    seeds: Vec<std::ops::RangeInclusive<u64>>,
    /// Environment steps each baseline (Q-learning, Dyna-Q) trains for.
    #[arg(long, default_value_t = 10_000_000)]
    budget: u64,
    /// qcm's exploration policies, comma separated.
    #[arg(long, default_value = "babble,guided,curious", value_delimiter = ',')]
    policies: Vec<qcm_scenario::Policy>,
    /// Exploration steps at which qcm learns, comma separated.
    #[arg(long, default_value = "3000,12000,48000", value_delimiter = ',')]
    checkpoints: Vec<u64>,
    /// The goal suite (default: the folder `goals` beside the scenario, if there is one).
    #[arg(long, value_name = "DIR")]
    goals: Option<PathBuf>,
    /// Also print every run's row (method and seed) after the table.
    #[arg(long)]
    runs: bool,
    /// Draw success against environment steps for each method (log axis) as SVG to this file.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Run the baselines' hyperparameter grid instead (32 Q-learning configurations, then Dyna-Q
    /// with 5, 20 or 50 planning updates at the best of them, on --grid-seeds with --grid-budget
    /// steps each) and print it with the best of each method.
    #[arg(long)]
    grid: bool,
    /// The grid's seeds (not the comparison's, so the table is not measured on the seeds the
    /// hyperparameters were chosen on).
    #[arg(long, default_value = "101..103", value_delimiter = ',', value_parser = crate::seed_range)]
    grid_seeds: Vec<std::ops::RangeInclusive<u64>>,
    /// Environment steps of each grid run.
    #[arg(long, default_value_t = 10_000_000)]
    grid_budget: u64,
}

fn bar(len: u64, message: String) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} checkpoints ({elapsed}, {eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(message);
    bar
}

/// The grid in two stages (Q-learning's 32 configurations, then Dyna-Q's planning updates at
/// the best of them), printed as one table.
fn grid(
    scenario: &qcm_scenario::Scenario,
    path: &Path,
    seeds: &[u64],
    budget: u64,
) -> Result<(), BadInput> {
    let per_run = grid_progress_per_run(budget) * seeds.len() as u64;
    let stage = |cases: &[qcm_scenario::compare::GridCase], what: &str| {
        let bar = bar(per_run * cases.len() as u64, format!("grid, {what}"));
        let results = grid_search(scenario, cases, seeds, budget, || bar.inc(1))
            .map_err(|e| BadInput(e.into()));
        bar.finish_and_clear();
        results
    };
    let mut results = stage(&rl_grid(), "Q-learning")?;
    let best = grid_best(&results, Method::QLearning).cloned();
    if let Some(best) = best {
        results.extend(stage(&dyna_grid(&best), "Dyna-Q")?);
    }
    say(&format!(
        "hyperparameter grid of the baselines on {} ({}), seeds {seeds:?}, {budget} steps each\n\n",
        scenario.file.spec.name,
        path.display(),
    ));
    say(&grid_table(&results));
    Ok(())
}

/// Runs the comparison (or the grid) and prints its table.
pub(crate) fn run(args: CompareArgs) -> Result<(), BadInput> {
    let path = &args.scenario;
    let scenario = qcm_scenario::Scenario::load(path).map_err(|e| BadInput(e.into()))?;
    let inputs = [scenario.file.path.clone(), scenario.model_path.clone()];
    if let Some(file) = &args.svg {
        refuse_inputs(file, &inputs).map_err(BadInput)?;
    }
    if args.grid {
        return grid(
            &scenario,
            path,
            &seed_list(&args.grid_seeds),
            args.grid_budget,
        );
    }
    let goals_dir = args.goals.clone().or_else(|| {
        let beside = path.parent().unwrap_or(Path::new(".")).join("goals");
        beside.is_dir().then_some(beside)
    });
    let goals = match &goals_dir {
        Some(dir) => goal_suite(dir).map_err(|e| BadInput(e.into()))?,
        None => Vec::new(),
    };
    let mut options = CompareOptions::new(&seed_list(&args.seeds));
    options.rl_budget = args.budget;
    options.policies = args.policies;
    options.qcm_checkpoints = args.checkpoints;
    let bar = bar(
        options.n_progress(),
        format!("comparing ({} seeds)", options.seeds.len()),
    );
    let runs =
        compare(&scenario, &goals, &options, || bar.inc(1)).map_err(|e| BadInput(e.into()))?;
    bar.finish_and_clear();
    say(&format!(
        "qcm against reinforcement learning on {} ({}), seeds {:?}, baselines {} steps, goals from {}\n\n",
        scenario.file.spec.name,
        path.display(),
        options.seeds,
        args.budget,
        goals_dir.map_or("nowhere".to_owned(), |d| d.display().to_string())
    ));
    say(&compare_table(&runs, &options));
    if args.runs {
        say("\n");
        say(&compare_runs_table(&runs));
    }
    if let Some(file) = &args.svg {
        write(file, &compare_svg(&runs), "drawing")?;
    }
    Ok(())
}
