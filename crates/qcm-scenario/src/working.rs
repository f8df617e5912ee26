//! What a *working* learned model is (issue 8): one that completes the canonical scenario and at
//! least [`WORKING_SHARE`] of a fixed set of random layouts that the hand-written model completes.
//!
//! One completed run can be luck: the learned model may hold a proxy that happens to agree with
//! the true context on the canonical layout. The layouts make it show that it plans from the
//! right contexts elsewhere too. Only the layouts the hand-written model completes count, so the
//! learned model is not blamed for what no model of this form can do (a layout where the
//! hand-written model spends its budget is a planner or world problem, not a learning one).

use qcm_sim::Layout;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::error::ScenarioError;
use crate::layouts::{LayoutError, random_layouts};
use crate::run::{Report, Scenario, run};
use crate::sweep::sweep;

/// Seed of the random layouts of the standard working set ([`WorkingSet::standard`]). It is not
/// the sweep's default seed 1, so the layouts the sweep table in the README was made on (and any
/// tuning that looked at them) are not the ones a learned model is judged on.
pub const WORKING_SEED: u64 = 8;

/// How many random layouts the standard working set draws ([`WorkingSet::standard`]).
pub const WORKING_LAYOUTS: usize = 200;

/// The least share of the eligible layouts a working model completes.
pub const WORKING_SHARE: f64 = 0.95;

/// Why a [`WorkingSet`] could not be computed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WorkingSetError {
    /// The world's sizes leave no room for random layouts.
    #[error("cannot draw the working layouts: {0}")]
    Layouts(#[from] LayoutError),
    /// The hand-written model could not be run on a layout.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// Where one run of a working set starts.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Start {
    /// A layout of the robot's world.
    Layout(Layout),
    /// A level and a temperature of the tank.
    Tank(qcm_tank::TankSetup),
    /// A position and a velocity of the swing world's cart.
    Swing(qcm_swing::SwingSetup),
}

/// What kind of starts a [`WorkingSet`] draws, whichever of them the hand-written model
/// completes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum StartKind {
    /// Random layouts of the robot's world.
    #[default]
    Layouts,
    /// Random levels and temperatures of the tank.
    TankSetups,
    /// Random positions and velocities of the swing world's cart.
    SwingStarts,
}

impl StartKind {
    /// The starts in words: `random layouts`, `random tank setups`.
    pub fn text(self) -> &'static str {
        match self {
            StartKind::Layouts => "random layouts",
            StartKind::TankSetups => "random tank setups",
            StartKind::SwingStarts => "random swing starts",
        }
    }
}

/// The starts a learned model is judged on: those of `n_drawn` seeded random starts of the
/// scenario's world that the scenario, with its own (hand-written) model, completes. For the
/// robot's world they are random layouts ([`random_layouts`]); for the tank, random levels and
/// temperatures, and for the swing world random positions and velocities (as exploration draws
/// them); a world in another process has none here, so there
/// a working model is one that completes the scenario.
///
/// Computing it runs the hand-written model once per drawn start, in parallel; it is computed
/// once and shared by every judgement.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkingSet {
    /// The seed of the starts.
    pub seed: u64,
    /// How many starts were drawn.
    pub n_drawn: usize,
    /// The starts the hand-written model completes, with their index among the drawn ones, in
    /// index order.
    pub eligible: Vec<(usize, Start)>,
    /// What kind of starts were drawn (known even when none is eligible).
    pub kind: StartKind,
}

impl WorkingSet {
    /// Draws `n_layouts` random layouts of `seed` for the scenario's world and keeps those the
    /// scenario, with its own model, completes. `progress` is called once per layout run, from
    /// whichever thread ran it.
    pub fn new(
        scenario: &Scenario,
        seed: u64,
        n_layouts: usize,
        progress: impl Fn() + Sync,
    ) -> Result<WorkingSet, WorkingSetError> {
        let spec = &scenario.file.spec;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let others: Option<(StartKind, Vec<Start>)> = if let Some(tank) = spec.tank {
            let draw = |_| Start::Tank(crate::explore::random_tank_setup(&tank.params, &mut rng));
            Some((StartKind::TankSetups, (0..n_layouts).map(draw).collect()))
        } else if let Some(swing) = spec.swing {
            let draw =
                |_| Start::Swing(crate::explore::random_swing_setup(&swing.params, &mut rng));
            Some((StartKind::SwingStarts, (0..n_layouts).map(draw).collect()))
        } else {
            None
        };
        if let Some((kind, starts)) = others {
            let done: Vec<Result<bool, ScenarioError>> = starts
                .par_iter()
                .map(|start| {
                    let completed = completes(scenario, *start);
                    progress();
                    completed
                })
                .collect();
            let mut eligible = Vec::new();
            for (index, (start, completed)) in starts.into_iter().zip(done).enumerate() {
                if completed? {
                    eligible.push((index, start));
                }
            }
            return Ok(WorkingSet {
                seed,
                n_drawn: n_layouts,
                eligible,
                kind,
            });
        }
        if spec.process.is_some() {
            return Ok(WorkingSet {
                seed,
                n_drawn: 0,
                eligible: Vec::new(),
                kind: StartKind::default(),
            });
        }
        let layouts = random_layouts(&spec.world, seed, n_layouts)?;
        let results = sweep(scenario, &layouts, progress)?;
        Ok(WorkingSet {
            seed,
            n_drawn: n_layouts,
            eligible: results
                .iter()
                .filter(|r| r.success)
                .map(|r| (r.index, Start::Layout(r.layout)))
                .collect(),
            kind: StartKind::Layouts,
        })
    }

    /// The set the learning curve and the tests use: [`WORKING_LAYOUTS`] layouts of
    /// [`WORKING_SEED`].
    ///
    /// ```no_run
    /// use qcm_scenario::{Scenario, WorkingSet, is_working};
    ///
    /// let scenario = Scenario::load("scenarios/pick_and_place.ron")?;
    /// let set = WorkingSet::standard(&scenario, || {})?;
    /// // The hand-written model judged by its own yardstick: it completes every eligible layout.
    /// let verdict = is_working(&scenario, &set)?;
    /// assert!(verdict.working);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn standard(
        scenario: &Scenario,
        progress: impl Fn() + Sync,
    ) -> Result<WorkingSet, WorkingSetError> {
        WorkingSet::new(scenario, WORKING_SEED, WORKING_LAYOUTS, progress)
    }

    /// The eligible layouts of the robot's world, without their indices.
    pub fn layouts(&self) -> Vec<Layout> {
        self.eligible
            .iter()
            .filter_map(|&(_, start)| match start {
                Start::Layout(layout) => Some(layout),
                Start::Tank(_) | Start::Swing(_) => None,
            })
            .collect()
    }

    /// What the starts are, in words: `random layouts`, `random tank setups`; the kind drawn,
    /// also when the hand-written model completes none of them.
    pub fn kind(&self) -> &'static str {
        self.kind.text()
    }
}

/// Whether the scenario (with the model it holds) completes its task from `start`.
fn completes(scenario: &Scenario, start: Start) -> Result<bool, ScenarioError> {
    match start {
        Start::Layout(layout) => Ok(sweep(scenario, &[layout], || {})?[0].success),
        Start::Tank(setup) => {
            let mut scenario = scenario.clone();
            if let Some(tank) = scenario.file.spec.tank.as_mut() {
                tank.setup = setup;
            }
            Ok(run(&scenario)?.report.success)
        }
        Start::Swing(setup) => {
            let mut scenario = scenario.clone();
            if let Some(swing) = scenario.file.spec.swing.as_mut() {
                swing.setup = setup;
            }
            Ok(run(&scenario)?.report.success)
        }
    }
}

/// How a model fared against the working definition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkingVerdict {
    /// Whether it completes the canonical scenario (its own layout).
    pub canonical: bool,
    /// How many of the eligible layouts it completes; `None` when they were not run (a
    /// [`Judging::StopAtCanonical`] judgement of a model that fails the canonical scenario).
    pub n_completed: Option<usize>,
    /// How many layouts are eligible (those the hand-written model completes).
    pub n_eligible: usize,
    /// `n_completed / n_eligible` (1 when none is eligible), when the layouts were run.
    pub share: Option<f64>,
    /// `canonical` and `share >= WORKING_SHARE`.
    pub working: bool,
}

impl WorkingVerdict {
    /// The verdict for these counts.
    pub fn new(canonical: bool, n_completed: Option<usize>, n_eligible: usize) -> WorkingVerdict {
        let share = n_completed.map(|n| {
            if n_eligible == 0 {
                1.0
            } else {
                n as f64 / n_eligible as f64
            }
        });
        WorkingVerdict {
            canonical,
            n_completed,
            n_eligible,
            share,
            working: canonical && share.is_some_and(|s| s >= WORKING_SHARE),
        }
    }
}

/// How much of the working set a judgement runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Judging {
    /// Every eligible layout, whatever the canonical run gave: the share means the same for
    /// every model.
    Full,
    /// The layouts only when the canonical run succeeds (the default): a model that fails it is
    /// not working whatever the layouts give, and a learned model that fails tends to spend the
    /// whole step budget on every layout, which is most of a learning curve's time.
    #[default]
    StopAtCanonical,
}

/// Judges the model in `scenario` (usually a learned one, put there with
/// [`Scenario::with_model`]): runs it on the scenario's own layout and on every layout of `set`
/// (computed from the same scenario with its hand-written model), and says whether it is
/// working. Every layout is run, even when the canonical run fails ([`Judging::Full`]).
pub fn is_working(scenario: &Scenario, set: &WorkingSet) -> Result<WorkingVerdict, ScenarioError> {
    Ok(judge(scenario, set, Judging::Full)?.verdict)
}

/// What [`judge`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Judgement {
    /// The canonical run's report.
    pub canonical: Report,
    /// The verdict.
    pub verdict: WorkingVerdict,
    /// What each layout of the set that failed was stuck on ([`crate::stuck_on`]; `(no chain)`
    /// for a run without one), in the set's order; empty when the layouts were not run.
    pub stuck: Vec<String>,
}

/// [`is_working`] with a choice of how much to run, the canonical run's report, and what the
/// failed layouts were stuck on.
pub fn judge(
    scenario: &Scenario,
    set: &WorkingSet,
    judging: Judging,
) -> Result<Judgement, ScenarioError> {
    let canonical = run(scenario)?.report;
    let mut stuck = Vec::new();
    let n_completed = if canonical.success || judging == Judging::Full {
        let layouts = set.layouts();
        let results = sweep(scenario, &layouts, || {})?;
        stuck = results
            .iter()
            .filter(|r| !r.success)
            .map(|r| {
                r.stuck_on
                    .clone()
                    .unwrap_or_else(|| "(no chain)".to_owned())
            })
            .collect();
        let on_layouts = results.iter().filter(|r| r.success).count();
        let others: Vec<Result<bool, ScenarioError>> = set
            .eligible
            .par_iter()
            .filter(|(_, start)| !matches!(start, Start::Layout(_)))
            .map(|&(_, start)| completes(scenario, start))
            .collect();
        let mut n = on_layouts;
        for completed in others {
            n += usize::from(completed?);
        }
        Some(n)
    } else {
        None
    };
    let verdict = WorkingVerdict::new(canonical.success, n_completed, set.eligible.len());
    Ok(Judgement {
        canonical,
        verdict,
        stuck,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_share_is_counted_against_the_eligible_layouts() {
        let exactly = WorkingVerdict::new(true, Some(19), 20);
        assert_eq!((exactly.share, exactly.working), (Some(0.95), true));
        assert!(!WorkingVerdict::new(true, Some(18), 20).working);
        assert!(
            !WorkingVerdict::new(false, Some(20), 20).working,
            "the canonical run must succeed too"
        );
        let none_eligible = WorkingVerdict::new(true, Some(0), 0);
        assert_eq!(
            (none_eligible.share, none_eligible.working),
            (Some(1.0), true)
        );
        let not_run = WorkingVerdict::new(false, None, 20);
        assert_eq!((not_run.share, not_run.working), (None, false));
    }
}
