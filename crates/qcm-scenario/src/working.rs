//! What a *working* learned model is (issue 8): one that completes the canonical scenario and at
//! least [`WORKING_SHARE`] of a fixed set of random layouts that the hand-written model completes.
//!
//! One completed run can be luck: the learned model may hold a proxy that happens to agree with
//! the true context on the canonical layout. The layouts make it show that it plans from the
//! right contexts elsewhere too. Only the layouts the hand-written model completes count, so the
//! learned model is not blamed for what no model of this form can do (a layout where the
//! hand-written model spends its budget is a planner or world problem, not a learning one).

use qcm_sim::Layout;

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

/// The layouts a learned model is judged on: those of `n_drawn` seeded random layouts
/// ([`random_layouts`]) that the scenario, with its own (hand-written) model, completes.
///
/// Computing it runs the hand-written model once per drawn layout, in parallel; it is computed
/// once and shared by every judgement.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkingSet {
    /// The seed of the layouts.
    pub seed: u64,
    /// How many layouts were drawn.
    pub n_drawn: usize,
    /// The layouts the hand-written model completes, with their index among the drawn ones, in
    /// index order.
    pub eligible: Vec<(usize, Layout)>,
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
        let layouts = random_layouts(&scenario.file.spec.world, seed, n_layouts)?;
        let results = sweep(scenario, &layouts, progress)?;
        Ok(WorkingSet {
            seed,
            n_drawn: n_layouts,
            eligible: results
                .iter()
                .filter(|r| r.success)
                .map(|r| (r.index, r.layout))
                .collect(),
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

    /// The eligible layouts, without their indices.
    pub fn layouts(&self) -> Vec<Layout> {
        self.eligible.iter().map(|&(_, layout)| layout).collect()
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
    Ok(judge(scenario, set, Judging::Full)?.1)
}

/// [`is_working`] with a choice of how much to run, and the canonical run's report.
pub fn judge(
    scenario: &Scenario,
    set: &WorkingSet,
    judging: Judging,
) -> Result<(Report, WorkingVerdict), ScenarioError> {
    let canonical = run(scenario)?.report;
    let n_completed = if canonical.success || judging == Judging::Full {
        let results = sweep(scenario, &set.layouts(), || {})?;
        Some(results.iter().filter(|r| r.success).count())
    } else {
        None
    };
    let verdict = WorkingVerdict::new(canonical.success, n_completed, set.eligible.len());
    Ok((canonical, verdict))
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
