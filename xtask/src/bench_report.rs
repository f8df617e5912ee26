//! `cargo xtask bench-report`: the headline numbers measured in one run and written to
//! `BENCHMARKS.md`, so that the README's figures can be regenerated.
//!
//! It runs the criterion benches with short times (as `cargo bench` would, in the bench
//! profile, and reads their `--output-format bencher` lines), the sweep's release binary on all
//! cores and on one, and, with `--compare`, `cargo xtask compare` in release; then it writes the
//! tables with the commands that made them, the machine's core count and the date.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context, bail};

use crate::{BadInput, write};

/// The command line's options of `bench-report`.
#[derive(clap::Args)]
pub(crate) struct BenchReportArgs {
    /// Where to write the report.
    #[arg(long, default_value = "BENCHMARKS.md", value_name = "FILE")]
    out: PathBuf,
    /// Seconds each criterion benchmark measures for (it warms up for half as long).
    #[arg(long, default_value_t = 1.0)]
    measure_s: f64,
    /// Also run the comparison with reinforcement learning (`cargo xtask compare`, in release)
    /// and include its table; it takes far longer than the rest.
    #[arg(long)]
    compare: bool,
    /// The comparison's seeds (with --compare).
    #[arg(long, default_value = "1..5")]
    compare_seeds: String,
    /// Environment steps each baseline trains for in the comparison (with --compare).
    #[arg(long, default_value_t = 10_000_000)]
    compare_budget: u64,
}

/// The canonical scenario every measurement of a whole task runs.
const SCENARIO: &str = "scenarios/pick_and_place.ron";
/// Layouts of the sweep measured.
const N_LAYOUTS: usize = 1000;

pub(crate) fn run(args: BenchReportArgs) -> Result<(), BadInput> {
    let report = measure(&args).map_err(BadInput)?;
    write(&args.out, &report, "benchmark report")
}

/// One bench's medians by benchmark name, in nanoseconds per iteration.
type Medians = BTreeMap<String, f64>;

fn measure(args: &BenchReportArgs) -> anyhow::Result<String> {
    let root = workspace_root()?;
    let criterion = [
        "--warm-up-time".to_owned(),
        format!("{}", args.measure_s / 2.0),
        "--measurement-time".to_owned(),
        format!("{}", args.measure_s),
        "--output-format".to_owned(),
        "bencher".to_owned(),
    ];
    let mut medians = Medians::new();
    let mut commands = Vec::new();
    for (package, bench) in [
        ("qcm-plan", "plan"),
        ("qcm-learn", "learn"),
        ("qcm-scenario", "closed_loop"),
    ] {
        let mut cargo = vec!["bench", "-p", package, "--bench", bench, "--"];
        cargo.extend(criterion.iter().map(String::as_str));
        commands.push(format!("cargo {}", cargo.join(" ")));
        eprintln!("running cargo {}", cargo.join(" "));
        let output = Command::new("cargo")
            .args(&cargo)
            .current_dir(&root)
            .output()
            .context("cannot run cargo bench")?;
        if !output.status.success() {
            bail!(
                "cargo bench -p {package} failed:\n{}",
                String::from_utf8_lossy(&output.stderr)
            );
        }
        medians.extend(bencher_lines(&String::from_utf8_lossy(&output.stdout)));
    }
    let sweep = sweep_speeds(&root)?;
    let dt_s = qcm_scenario::Scenario::load(root.join(SCENARIO))
        .map(|s| s.file.spec.world.dt_s)
        .context("cannot load the canonical scenario")?;
    let compare = if args.compare {
        Some(compare_table(&root, args)?)
    } else {
        None
    };
    Ok(render(
        &medians,
        &commands,
        &sweep,
        dt_s,
        compare.as_deref(),
        args,
    ))
}

/// The workspace's root: where `cargo xtask` runs from.
fn workspace_root() -> anyhow::Result<PathBuf> {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent()
        .map(Path::to_path_buf)
        .context("xtask has no parent folder")
}

/// Criterion's `--output-format bencher` lines: `test NAME ... bench: 1,234 ns/iter (+/- 56)`.
fn bencher_lines(stdout: &str) -> Medians {
    stdout
        .lines()
        .filter_map(|line| {
            let rest = line.strip_prefix("test ")?;
            let (name, rest) = rest.split_once(" ... bench:")?;
            let mut words = rest.split_whitespace();
            let number: f64 = words.next()?.replace(',', "").parse().ok()?;
            let scale = match words.next()? {
                "ps/iter" => 1e-3,
                "ns/iter" => 1.0,
                "us/iter" | "µs/iter" => 1e3,
                "ms/iter" => 1e6,
                "s/iter" => 1e9,
                _ => return None,
            };
            Some((name.trim().to_owned(), number * scale))
        })
        .collect()
}

/// The sweep of the canonical scenario: (threads, seconds) on all cores and on one.
struct SweepSpeeds {
    command: String,
    runs: Vec<(usize, f64)>,
}

fn sweep_speeds(root: &Path) -> anyhow::Result<SweepSpeeds> {
    eprintln!("building the release binary for the sweep");
    let status = Command::new("cargo")
        .args(["build", "--release", "-q", "-p", "xtask"])
        .current_dir(root)
        .status()
        .context("cannot run cargo build")?;
    if !status.success() {
        bail!("cargo build --release -p xtask failed");
    }
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or(root.join("target"), PathBuf::from);
    let binary = target.join("release").join("xtask");
    let layouts = N_LAYOUTS.to_string();
    let args = ["sweep", SCENARIO, "--layouts", &layouts, "--seed", "1"];
    let n_cores = cores();
    let mut runs = Vec::new();
    for threads in [n_cores, 1] {
        eprintln!("sweeping {N_LAYOUTS} layouts on {threads} thread(s)");
        let start = Instant::now();
        let output = Command::new(&binary)
            .args(args)
            .env("RAYON_NUM_THREADS", threads.to_string())
            .current_dir(root)
            .output()
            .with_context(|| format!("cannot run {}", binary.display()))?;
        let seconds = start.elapsed().as_secs_f64();
        if !output.status.success() {
            bail!(
                "the sweep failed:\n{}",
                String::from_utf8_lossy(&output.stderr)
            );
        }
        runs.push((threads, seconds));
    }
    Ok(SweepSpeeds {
        command: format!("target/release/xtask {}", args.join(" ")),
        runs,
    })
}

/// The comparison's table, from `cargo xtask compare` in release.
fn compare_table(root: &Path, args: &BenchReportArgs) -> anyhow::Result<String> {
    let budget = args.compare_budget.to_string();
    let cargo = [
        "run",
        "--release",
        "-q",
        "-p",
        "xtask",
        "--",
        "compare",
        SCENARIO,
        "--seeds",
        &args.compare_seeds,
        "--budget",
        &budget,
    ];
    eprintln!("running cargo {}", cargo.join(" "));
    let output = Command::new("cargo")
        .args(cargo)
        .current_dir(root)
        .output()
        .context("cannot run cargo xtask compare")?;
    if !output.status.success() {
        bail!(
            "the comparison failed:\n{}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    Ok(format!(
        "`cargo {}`\n\n{}",
        cargo.join(" "),
        String::from_utf8_lossy(&output.stdout).trim_end()
    ))
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// A duration in nanoseconds, in the unit that reads best.
fn time(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.2} s", ns / 1e9)
    } else if ns >= 1e6 {
        format!("{:.2} ms", ns / 1e6)
    } else if ns >= 1e3 {
        format!("{:.2} us", ns / 1e3)
    } else {
        format!("{ns:.0} ns")
    }
}

/// A number with thousands separators.
fn count(x: f64) -> String {
    let digits = format!("{:.0}", x.max(0.0));
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The benchmarks of one group, by the size in their names, in size order.
fn sized<'a>(medians: &'a Medians, prefix: &str) -> Vec<(u64, &'a f64)> {
    let mut rows: Vec<(u64, &f64)> = medians
        .iter()
        .filter_map(|(name, ns)| Some((name.strip_prefix(prefix)?.parse().ok()?, ns)))
        .collect();
    rows.sort_by_key(|(size, _)| *size);
    rows
}

fn render(
    medians: &Medians,
    commands: &[String],
    sweep: &SweepSpeeds,
    dt_s: f64,
    compare: Option<&str>,
    args: &BenchReportArgs,
) -> String {
    let mut out = String::new();
    let line = |out: &mut String, text: &str| {
        out.push_str(text);
        out.push('\n');
    };
    line(&mut out, "# Benchmarks");
    line(&mut out, "");
    line(
        &mut out,
        &format!(
            "Written by `cargo xtask bench-report{}` on {} (UTC) on a machine with {} cores, at \
             commit {}. Times are criterion's medians (warm-up {} s, measurement {} s per \
             benchmark), from:",
            if args.compare { " --compare" } else { "" },
            today(),
            cores(),
            commit(),
            args.measure_s / 2.0,
            args.measure_s
        ),
    );
    line(&mut out, "");
    for command in commands {
        line(&mut out, &format!("- `{command}`"));
    }
    line(&mut out, "");
    line(
        &mut out,
        "Other programs running on the machine slow every row; compare rows of one table, \
         measured within minutes of each other, rather than numbers across runs.",
    );

    line(
        &mut out,
        "\n## The planner, one control step of the canonical model\n",
    );
    line(&mut out, "| state | time |\n|---|---|");
    for (name, ns) in medians.iter().filter(|(n, _)| n.starts_with("plan_step/")) {
        line(
            &mut out,
            &format!("| {} | {} |", &name["plan_step/".len()..], time(*ns)),
        );
    }

    line(&mut out, "\n## The planner against the model's size\n");
    line(
        &mut out,
        "Generated models of N Pole Coordinate Graph entities (a distance and its bearing moved \
         by one drive action, as the canonical model's `pcg` template), every entity ahead and \
         to the left so that each approach faces first. One goal: on the last entity's distance \
         (the traversal visits the same relations whatever N). Every goal: one goal state per \
         entity (the traversal visits N times as many).\n",
    );
    line(
        &mut out,
        "| entities | one goal | every goal | every goal, per goal state |\n|---|---|---|---|",
    );
    let every = sized(medians, "plan_entities/every_goal/");
    for (n, one) in sized(medians, "plan_entities/one_goal/") {
        let all = every.iter().find(|(m, _)| *m == n).map(|(_, ns)| **ns);
        line(
            &mut out,
            &format!(
                "| {n} | {} | {} | {} |",
                time(*one),
                all.map_or("-".to_owned(), time),
                all.map_or("-".to_owned(), |ns| time(ns / n as f64)),
            ),
        );
    }
    line(
        &mut out,
        "\nContext chains: `x` rises under the action only where `c1` is `+`, `c1` only where \
         `c2` is, and so on, every context at 0: the plan goes through every level.\n",
    );
    line(&mut out, "| depth | time | per level |\n|---|---|---|");
    for (depth, ns) in sized(medians, "plan_contexts/") {
        line(
            &mut out,
            &format!("| {depth} | {} | {} |", time(*ns), time(ns / depth as f64)),
        );
    }

    line(&mut out, "\n## The learner\n");
    line(
        &mut out,
        "Samples: one action, three context variables (one matters, with a landmark) and a rare \
         event (sizes 10^6 and 10^7 with `QCM_BENCH_LARGE=1`).\n",
    );
    line(
        &mut out,
        "| samples | time | samples per second |\n|---|---|---|",
    );
    for (n, ns) in sized(medians, "learn/") {
        line(
            &mut out,
            &format!(
                "| {} | {} | {} |",
                count(n as f64),
                time(*ns),
                count(n as f64 / (ns / 1e9))
            ),
        );
    }
    line(
        &mut out,
        "\nVariables: 10,000 samples of V variables (one action, V - 1 states under it, one \
         with a context on another); each state's change is a relation of its own.\n",
    );
    line(
        &mut out,
        "| variables | time | per variable |\n|---|---|---|",
    );
    for (v, ns) in sized(medians, "learn_variables/") {
        line(
            &mut out,
            &format!("| {v} | {} | {} |", time(*ns), time(ns / v as f64)),
        );
    }

    line(&mut out, "\n## The closed loop against the simulator\n");
    line(
        &mut out,
        &format!(
            "The canonical scenario (`{SCENARIO}`), {:.0} Hz control. The simulator alone \
             replays the loop's actions through the same world interface (sense, step): the \
             speed the loop can approach. Planning every step is the same run with \
             `AgentOptions::reuse_plans` off.\n",
            1.0 / dt_s
        ),
    );
    line(
        &mut out,
        "| what | time per run | steps per second | simulated seconds per second | share of the simulator's speed |\n|---|---|---|---|---|",
    );
    let loops = [
        ("simulator_alone", "the simulator alone"),
        ("agent_loop", "the closed loop"),
        (
            "agent_loop_planning_every_step",
            "the closed loop, planning every step",
        ),
    ];
    let of = |what: &str| {
        sized(medians, &format!("closed_loop/{what}/"))
            .first()
            .map(|(n, ns)| (*n, **ns))
    };
    let limit = of("simulator_alone");
    for (what, label) in loops {
        if let Some((n_steps, ns)) = of(what) {
            let per_s = n_steps as f64 / (ns / 1e9);
            let share = limit.map_or("-".to_owned(), |(_, lim)| {
                format!("{:.0}%", 100.0 * lim / ns)
            });
            line(
                &mut out,
                &format!(
                    "| {label} ({n_steps} steps) | {} | {} | {} | {share} |",
                    time(ns),
                    count(per_s),
                    count(per_s * dt_s)
                ),
            );
        }
    }
    if let Some(ns) = medians.get("closed_loop/pick_and_place") {
        line(
            &mut out,
            &format!(
                "| the scenario end to end (loop, reference run, report) | {} | | | |",
                time(*ns)
            ),
        );
    }

    line(&mut out, "\n## The sweep\n");
    line(
        &mut out,
        &format!("`{}` (RAYON_NUM_THREADS as below)\n", sweep.command),
    );
    line(
        &mut out,
        "| threads | wall time | layouts per second |\n|---|---|---|",
    );
    for (threads, seconds) in &sweep.runs {
        line(
            &mut out,
            &format!(
                "| {threads} | {seconds:.2} s | {} |",
                count(N_LAYOUTS as f64 / seconds)
            ),
        );
    }

    line(&mut out, "\n## qcm against reinforcement learning\n");
    match compare {
        Some(table) => line(&mut out, table),
        None => line(
            &mut out,
            "Not run: `cargo xtask bench-report --compare` adds the table of `cargo xtask \
             compare` (qcm, Q-learning and Dyna-Q on the canonical scenario; seeds and budget \
             with --compare-seeds and --compare-budget). It takes far longer than the rest.",
        ),
    }
    out
}

/// The commit measured, with `+` when the working tree has changes.
fn commit() -> String {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
    };
    let hash = git(&["rev-parse", "--short", "HEAD"]).unwrap_or_else(|| "unknown".to_owned());
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    if dirty { format!("{hash}+") } else { hash }
}

/// Today's date, `YYYY-MM-DD`, in UTC (the civil calendar from days since 1970).
fn today() -> String {
    let days = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() / 86_400) as i64;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bencher_lines_are_read_in_nanoseconds() {
        let medians = bencher_lines(
            "Benchmarking x\ntest plan_step/carry ... bench:       1,283 ns/iter (+/- 689)\n\
             test closed_loop/agent_loop/840 ... bench:     823,014 ns/iter (+/- 1,000)\nnoise\n",
        );
        assert_eq!(medians.get("plan_step/carry"), Some(&1283.0));
        assert_eq!(medians.get("closed_loop/agent_loop/840"), Some(&823_014.0));
        assert_eq!(medians.len(), 2);
        assert_eq!(
            sized(&medians, "closed_loop/agent_loop/"),
            vec![(840, &823_014.0)]
        );
    }

    #[test]
    fn numbers_read_as_a_reader_wants_them() {
        assert_eq!(count(1_234_567.4), "1,234,567");
        assert_eq!(count(999.0), "999");
        assert_eq!(time(1_283.0), "1.28 us");
        assert_eq!(time(2.5e9), "2.50 s");
    }
}
