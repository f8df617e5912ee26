//! qcm side by side with reinforcement learning on the same robot world (issue 10): tabular
//! Q-learning and Dyna-Q (`qcm-rl`) against models learned from qcm's exploration policies and
//! the hand-written model, over several seeds, measured on the same start poses, the same new
//! layouts and the same new goals; rendered as one table and drawn as SVG.
//!
//! What is measured, per method and seed (every number but the wall time depends only on the
//! options and the seed, so the table is the same on any number of threads):
//!
//! - **first success**: for a baseline, the environment steps of training until its first
//!   episode reached the goal; for qcm, the first exploration checkpoint whose learned model
//!   completes the scenario on its own layout;
//! - **90% of start poses**: the first checkpoint at which the greedy policy (for qcm, the
//!   learned model's closed loop) completes the task from at least 90% of a fixed set of random
//!   start poses on the scenario's layout ([`start_poses`]);
//! - **working model** (qcm only): the first checkpoint whose model is working
//!   ([`crate::is_working`]);
//! - **new layouts**: the last checkpoint's policy or model on 200 random layouts (the working
//!   set's, seed 8), without retraining;
//! - **new goals**: the same on the attainable goals of a goal suite (`scenarios/goals/`); a
//!   baseline keeps the policy it learned for the scenario's goal, and succeeds where the new
//!   goal happens to hold on its way;
//! - **learning time**: the wall time of training (for qcm, exploring and learning once from all
//!   the steps), on whatever the machine was doing besides;
//! - **explains**: what the method can say about an action.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use qcm_learn::{LearnOptions, learn};
use qcm_model::{Model, VarId, VarKind};
use qcm_plan::{Goal, Planner, State};
use qcm_rl::{Bins, Discretiser, RlError, RlOptions, Trainer};
use qcm_sim::math::Vec2;
use qcm_sim::{Layout, Observation, World};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::chart::LogChart;
use crate::curve::{median_by, policy_name, prefix};
use crate::error::ScenarioError;
use crate::explore::{ExploreOptions, Policy, explore, schema_of};
use crate::layouts::{Clearances, random_layouts};
use crate::robot::RobotWorld;
use crate::run::{Scenario, run};
use crate::sweep::sweep;
use crate::working::{WORKING_LAYOUTS, WORKING_SEED, WorkingSet, WorkingVerdict};

/// A method of the comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The scenario's own (hand-written) model: the reference, nothing learned.
    HandWritten,
    /// A model learned by qcm from this exploration policy's trace.
    Qcm(Policy),
    /// Tabular Q-learning.
    QLearning,
    /// Dyna-Q.
    DynaQ,
}

impl Method {
    /// The method's name in the table.
    pub fn name(self) -> String {
        match self {
            Method::HandWritten => "hand-written model".to_owned(),
            Method::Qcm(policy) => format!("qcm, {}", policy_name(policy)),
            Method::QLearning => "Q-learning".to_owned(),
            Method::DynaQ => "Dyna-Q".to_owned(),
        }
    }
}

/// How the robot's observations are cut into bins for the baselines: quantities (distances) at
/// `quantity_edges`, angles (the model's `angle: true` variables) in `angle_sectors` sectors
/// centred on straight ahead, discrete variables by sign. An observation the model does not
/// name is ignored.
#[derive(Debug, Clone, PartialEq)]
pub struct BinSpec {
    /// The edges of every quantity's bins, in its unit (metres for the robot's distances).
    pub quantity_edges: Vec<f64>,
    /// Sectors of every angle.
    pub angle_sectors: u32,
}

impl BinSpec {
    /// Four distance bins (edges at 0.25, 0.5 and 1 m) and eight 45-degree sectors: about
    /// 880,000 states for the robot, of which few are ever visited.
    pub fn coarse() -> BinSpec {
        BinSpec {
            quantity_edges: vec![0.25, 0.5, 1.0],
            angle_sectors: 8,
        }
    }

    /// Six distance bins (edges at 0.15, 0.25, 0.4, 0.7 and 1.2 m) and twelve 30-degree sectors.
    pub fn fine() -> BinSpec {
        BinSpec {
            quantity_edges: vec![0.15, 0.25, 0.4, 0.7, 1.2],
            angle_sectors: 12,
        }
    }

    /// The discretiser of the world's observations (`names`, in the world's order) with the
    /// model's variable kinds.
    pub fn discretiser(&self, model: &Model, names: &[String]) -> Result<Discretiser, RlError> {
        let bins = names
            .iter()
            .map(|name| match model.id(name).map(|id| model.var(id)) {
                Some(var) if var.kind == VarKind::Discrete => Bins::Sign,
                Some(var) if var.angle => Bins::Angle {
                    sectors: self.angle_sectors,
                },
                Some(var) if var.kind == VarKind::State => Bins::Edges(self.quantity_edges.clone()),
                _ => Bins::Edges(Vec::new()),
            })
            .collect();
        Discretiser::new(bins)
    }
}

/// A baseline's hyperparameters: the learner's, the bins, and ε's schedule as a share of the
/// budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    /// The learner's options (the seed is replaced by each run's, and
    /// `epsilon_decay_steps` by `epsilon_decay_share` of its budget).
    pub options: RlOptions,
    /// The bins.
    pub bins: BinSpec,
    /// The share of the budget over which ε falls from its start to its end.
    pub epsilon_decay_share: f64,
}

impl Baseline {
    /// Q-learning as [`compare`] runs it by default: the best of the grid ([`rl_grid`], 10,000,000
    /// steps on seeds 101 to 103, in the README): learning rate 0.5, ε from 1 to 0.05 over the
    /// first 60% of the budget, discount 0.999 per decision, coarse bins, decisions held 30
    /// steps (half a simulated second).
    pub fn q_learning() -> Baseline {
        Baseline {
            options: RlOptions {
                learning_rate: 0.5,
                discount: 0.999,
                hold_steps: 30,
                ..RlOptions::q_learning()
            },
            bins: BinSpec::coarse(),
            epsilon_decay_share: 0.6,
        }
    }

    /// Dyna-Q as [`compare`] runs it by default: Q-learning's best with the best number of
    /// planning updates per decision of the grid's second stage ([`dyna_grid`]).
    pub fn dyna_q() -> Baseline {
        let mut baseline = Baseline::q_learning();
        baseline.options.planning_updates = 20;
        baseline
    }

    /// The learner's options for a run of `budget` steps with `seed`.
    fn options_for(&self, seed: u64, budget: u64) -> RlOptions {
        RlOptions {
            seed,
            epsilon_decay_steps: (budget as f64 * self.epsilon_decay_share) as u64,
            ..self.options
        }
    }
}

/// What a comparison measures; every field documents its default ([`CompareOptions::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CompareOptions {
    /// The seeds (no default: the caller says). Each seeds a baseline's learner and a qcm
    /// policy's exploration.
    pub seeds: Vec<u64>,
    /// Environment steps each baseline trains for (default 10,000,000: about 46 simulated hours).
    pub rl_budget: u64,
    /// The qcm exploration policies (default babble, guided, curious).
    pub policies: Vec<Policy>,
    /// Exploration steps at which qcm learns (default 3000, 12000, 48000).
    pub qcm_checkpoints: Vec<u64>,
    /// How many random start poses the task is judged from (default 20).
    pub n_start_poses: usize,
    /// The seed of the start poses (default 1).
    pub start_seed: u64,
    /// How many new random layouts the last policy or model is judged on (default 200, the
    /// working set's), drawn with [`WORKING_SEED`].
    pub n_layouts: usize,
    /// Q-learning's hyperparameters (default [`Baseline::q_learning`]).
    pub q_learning: Baseline,
    /// Dyna-Q's hyperparameters (default [`Baseline::dyna_q`]).
    pub dyna_q: Baseline,
}

impl CompareOptions {
    /// The defaults for these seeds.
    pub fn new(seeds: &[u64]) -> CompareOptions {
        CompareOptions {
            seeds: seeds.to_vec(),
            rl_budget: 10_000_000,
            policies: vec![Policy::Babble, Policy::Guided, Policy::Curious],
            qcm_checkpoints: vec![3000, 12_000, 48_000],
            n_start_poses: 20,
            start_seed: 1,
            n_layouts: WORKING_LAYOUTS,
            q_learning: Baseline::q_learning(),
            dyna_q: Baseline::dyna_q(),
        }
    }

    /// The methods, in the table's order.
    pub fn methods(&self) -> Vec<Method> {
        std::iter::once(Method::HandWritten)
            .chain(self.policies.iter().map(|&p| Method::Qcm(p)))
            .chain([Method::QLearning, Method::DynaQ])
            .collect()
    }

    /// The baselines' checkpoints: 10,000 steps, then 20,000, 50,000, 100,000 and so on (1, 2,
    /// 5 per decade) below the budget, and the budget.
    pub fn rl_checkpoints(&self) -> Vec<u64> {
        let mut out: Vec<u64> = (4..19)
            .flat_map(|decade| [1, 2, 5].map(|m| m * 10u64.pow(decade)))
            .take_while(|&c| c < self.rl_budget)
            .collect();
        out.push(self.rl_budget);
        out
    }

    /// How many steps of progress [`compare`] reports: one per checkpoint of every run.
    pub fn n_progress(&self) -> u64 {
        let per_seed = self.policies.len() * (self.qcm_checkpoints.len() + 1)
            + 2 * (self.rl_checkpoints().len() + 1);
        (1 + per_seed * self.seeds.len()) as u64
    }
}

/// One checkpoint of a run: the steps learned from and the share of the start poses completed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComparePoint {
    /// Environment steps (exploration steps for qcm).
    pub steps: u64,
    /// Start poses completed.
    pub n_completed: usize,
    /// Start poses tried.
    pub n_poses: usize,
}

impl ComparePoint {
    /// The share of the start poses completed.
    pub fn share(&self) -> f64 {
        self.n_completed as f64 / self.n_poses.max(1) as f64
    }
}

/// One method and seed of a comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRun {
    /// The method.
    pub method: Method,
    /// The seed (0 for the hand-written model, which learns nothing).
    pub seed: u64,
    /// The checkpoints, in order.
    pub points: Vec<ComparePoint>,
    /// Steps to the first success (see the module doc), `None` within the budget.
    pub first_success: Option<u64>,
    /// Steps until at least 90% of the start poses are completed, `None` within the budget.
    pub to_90: Option<u64>,
    /// qcm only: the first checkpoint with a working model.
    pub working: Option<u64>,
    /// Baselines only: the training episodes that reached the goal.
    pub training_successes: u64,
    /// New layouts completed by the last policy or model, of how many.
    pub layouts: (usize, usize),
    /// New goals attained, of how many.
    pub goals: (usize, usize),
    /// The budget: the last checkpoint.
    pub budget: u64,
    /// Wall time of learning, seconds (0 for the hand-written model); the only number that
    /// depends on the machine.
    pub learn_s: f64,
    /// Baselines only: how many states their table of values holds.
    pub visited_states: Option<usize>,
}

/// `n` random start poses on the scenario's layout (seed `seed`): the robot's position and
/// heading drawn uniformly, kept when the simulator accepts it and the robot keeps the sweep's
/// clearances ([`Clearances`]: its body clear of the wall ring, a body diameter from the button
/// and the object), everything else as the scenario has it.
pub fn start_poses(scenario: &Scenario, seed: u64, n: usize) -> Vec<Layout> {
    let spec = &scenario.file.spec;
    let params = spec.world;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    let need = Clearances::of(&params);
    let margin = need.robot_to_edge_m;
    // The scenario's own layout is valid, so a start is found well within the attempts; the
    // attempts bound the loop for a world that leaves no room.
    for _ in 0..n * 1000 {
        if out.len() == n {
            break;
        }
        let layout = Layout {
            robot: Vec2::new(
                rng.random_range(margin..params.arena_m.x - margin),
                rng.random_range(margin..params.arena_m.y - margin),
            ),
            heading_deg: -rng.random_range(-180.0..180.0),
            ..spec.layout
        };
        let clear = layout.robot.distance(layout.green) >= need.robot_to_green_m
            && layout.robot.distance(layout.button) >= need.apart_m
            && layout.robot.distance(layout.object) >= need.apart_m;
        if clear && World::new(params, layout).is_ok() {
            out.push(layout);
        }
    }
    out
}

/// A baseline's error as a scenario error (only bad bins or options give one).
fn rl_error(e: RlError) -> ScenarioError {
    ScenarioError::Learn(format!("reinforcement-learning baseline: {e}"))
}

/// A goal as a predicate over the robot world's observed values (in [`Observation::NAMES`]
/// order): every goal state holds, as the planner judges it.
struct GoalCheck<'m> {
    planner: Planner<'m>,
    goal: &'m Goal,
    template: State,
    slots: Vec<(VarId, usize)>,
}

impl<'m> GoalCheck<'m> {
    fn new(model: &'m Model, goal: &'m Goal) -> GoalCheck<'m> {
        let slots = model
            .observed()
            .filter_map(|id| {
                let idx = Observation::NAMES
                    .iter()
                    .position(|n| *n == model.name(id))?;
                Some((id, idx))
            })
            .collect();
        GoalCheck {
            planner: Planner::new(model),
            goal,
            template: State::from_fn(model, |_| None),
            slots,
        }
    }

    fn holds(&self, values: &[f64]) -> bool {
        let mut state = self.template.clone();
        for &(id, idx) in &self.slots {
            if let Some(&x) = values.get(idx) {
                state.set(id, x);
            }
        }
        self.goal.0.iter().all(|g| self.planner.holds(g, &state))
    }
}

/// What every run of a comparison shares: the scenario, its start poses, the new layouts and
/// the working set, and the goal suite.
struct Task<'s> {
    scenario: &'s Scenario,
    goals: &'s [Scenario],
    poses: Vec<Layout>,
    layouts: Vec<Layout>,
    set: WorkingSet,
}

impl Task<'_> {
    /// The robot world of a layout, for a scenario of the comparison.
    fn world(scenario: &Scenario, layout: Layout) -> Result<RobotWorld, ScenarioError> {
        let spec = &scenario.file.spec;
        let world = World::new(spec.world, layout)
            .map_err(|reason| scenario.invalid("layout", &reason.to_string()))?;
        Ok(RobotWorld {
            world,
            action: spec.control.action.clone(),
        })
    }

    /// A training episode's world: the robot at a random pose and, in half the episodes, the
    /// object at a random place, as qcm's exploration starts its episodes; the scenario's layout
    /// where the world refuses 200 draws.
    fn training_world(&self, fallback: &RobotWorld, episode_seed: u64) -> RobotWorld {
        let spec = &self.scenario.file.spec;
        let params = spec.world;
        let mut rng = ChaCha8Rng::seed_from_u64(episode_seed);
        let draw = |rng: &mut ChaCha8Rng, margin: f64| {
            Vec2::new(
                rng.random_range(margin..params.arena_m.x - margin),
                rng.random_range(margin..params.arena_m.y - margin),
            )
        };
        for _ in 0..200 {
            let object = match rng.random_bool(0.5) {
                true => spec.layout.object,
                false => draw(&mut rng, 0.15),
            };
            let layout = Layout {
                robot: draw(&mut rng, params.robot_radius_m + 0.05),
                heading_deg: rng.random_range(-180.0..180.0),
                object,
                ..spec.layout
            };
            if let Ok(world) = Task::world(self.scenario, layout) {
                return world;
            }
        }
        fallback.clone()
    }
}

/// The median (nearest rank, the lower of two middle values) of steps where `None` ("not within
/// the budget") counts as more than any number, and how many are `Some`.
fn median_steps(values: &[Option<u64>]) -> (Option<u64>, usize) {
    let key = |s: &Option<u64>| (s.is_none(), s.unwrap_or(0));
    let mut sorted = values.to_vec();
    sorted.sort_by_key(key);
    let median = (!sorted.is_empty())
        .then(|| sorted[sorted.len().div_ceil(2) - 1])
        .flatten();
    (median, values.iter().filter(|s| s.is_some()).count())
}

/// The first checkpoint at which at least 90% of the start poses are completed.
fn first_90(points: &[ComparePoint]) -> Option<u64> {
    points.iter().find(|p| p.share() >= 0.9).map(|p| p.steps)
}

/// One baseline run: trains with `baseline` and `seed` up to the budget, judging the greedy
/// policy on the start poses at each checkpoint; with `transfer`, the last policy on the new
/// layouts and goals.
fn rl_run(
    task: &Task<'_>,
    method: Method,
    baseline: &Baseline,
    (seed, budget, transfer): (u64, u64, bool),
    progress: &(impl Fn() + Sync),
) -> Result<CompareRun, ScenarioError> {
    let scenario = task.scenario;
    let names: Vec<String> = Observation::NAMES.iter().map(|n| (*n).to_owned()).collect();
    let discretiser = baseline
        .bins
        .discretiser(&scenario.model, &names)
        .map_err(rl_error)?;
    let fallback = Task::world(scenario, scenario.file.spec.layout)?;
    let options = baseline.options_for(seed, budget);
    let mut trainer = Trainer::new(discretiser, &qcm_world::World::actions(&fallback), options)
        .map_err(rl_error)?;
    let check = GoalCheck::new(&scenario.model, &scenario.goal);
    let goal = |values: &[f64]| check.holds(values);
    let mut new_world = |episode_seed: u64| task.training_world(&fallback, episode_seed);
    let completed = |trainer: &Trainer<RobotWorld>,
                     scenario: &Scenario,
                     check: &GoalCheck<'_>,
                     layouts: &[Layout]|
     -> Result<usize, ScenarioError> {
        let worlds: Vec<RobotWorld> = layouts
            .iter()
            .map(|&layout| Task::world(scenario, layout))
            .collect::<Result<_, _>>()?;
        let goal = |values: &[f64]| check.holds(values);
        let steps = trainer
            .greedy()
            .evaluate(worlds, &goal, scenario.file.spec.max_steps)
            .map_err(rl_error)?;
        Ok(steps.iter().filter(|s| s.is_some()).count())
    };
    let checkpoints = CompareOptions {
        rl_budget: budget,
        ..CompareOptions::new(&[])
    }
    .rl_checkpoints();
    let (mut points, mut learn_s) = (Vec::new(), 0.0);
    for steps in checkpoints {
        let started = Instant::now();
        trainer
            .train_until(&mut new_world, &goal, steps)
            .map_err(rl_error)?;
        learn_s += started.elapsed().as_secs_f64();
        points.push(ComparePoint {
            steps,
            n_completed: completed(&trainer, scenario, &check, &task.poses)?,
            n_poses: task.poses.len(),
        });
        progress();
    }
    let (mut layouts, mut goals) = ((0, 0), (0, 0));
    if transfer {
        layouts = (
            completed(&trainer, scenario, &check, &task.layouts)?,
            task.layouts.len(),
        );
        for g in task.goals {
            let check = GoalCheck::new(&g.model, &g.goal);
            goals.0 += completed(&trainer, g, &check, &[g.file.spec.layout])?;
        }
        goals.1 = task.goals.len();
    }
    progress();
    Ok(CompareRun {
        method,
        seed,
        to_90: first_90(&points),
        points,
        first_success: trainer.progress().first_success,
        training_successes: trainer.progress().successes,
        working: None,
        layouts,
        goals,
        budget,
        learn_s,
        visited_states: Some(trainer.n_visited()),
    })
}

/// How many of `goals` a model attains: each goal's scenario with the model in place of its
/// own (a goal the model cannot bind counts as not attained).
fn goals_attained(
    goals: &[Scenario],
    model: Option<(&Model, &qcm_model::spec::ModelSpec)>,
) -> Result<usize, ScenarioError> {
    let mut n = 0;
    for g in goals {
        let scenario = match model {
            Some((model, spec)) => match g.with_model(model.clone(), spec.clone()) {
                Ok(s) => s,
                Err(_) => continue,
            },
            None => g.clone(),
        };
        n += usize::from(run(&scenario)?.report.success);
    }
    Ok(n)
}

/// How many runs of `scenario` on `layouts` succeed.
fn n_succeeded(scenario: &Scenario, layouts: &[Layout]) -> Result<usize, ScenarioError> {
    Ok(sweep(scenario, layouts, || {})?
        .iter()
        .filter(|r| r.success)
        .count())
}

/// One qcm run: explores with `policy` and `seed` up to the last checkpoint, learns at each
/// checkpoint, judges the model (canonical run, start poses, working), and the last one on the
/// new layouts and goals.
fn qcm_run(
    task: &Task<'_>,
    policy: Policy,
    (seed, checkpoints): (u64, &[u64]),
    progress: &(impl Fn() + Sync),
) -> Result<CompareRun, ScenarioError> {
    let scenario = task.scenario;
    let budget = checkpoints.iter().copied().max().unwrap_or(0);
    let started = Instant::now();
    let mut explore_options = ExploreOptions::new(budget, policy);
    explore_options.seed = seed;
    let exploration = explore(scenario, &explore_options, &mut |_| {})?;
    let explore_s = started.elapsed().as_secs_f64();
    let schema = schema_of(scenario);
    let (mut points, mut first_success, mut working) = (Vec::new(), None, None);
    let (mut layouts, mut goals, mut learn_s) =
        ((0, task.layouts.len()), (0, task.goals.len()), 0.0);
    for (idx, &steps) in checkpoints.iter().enumerate() {
        let last = idx + 1 == checkpoints.len();
        let trace = prefix(&exploration.trace, steps);
        let started = Instant::now();
        let learned = learn(&schema, &trace, &LearnOptions::default())
            .map_err(|e| ScenarioError::Learn(e.to_string()))?;
        learn_s = explore_s + started.elapsed().as_secs_f64();
        let bound = Model::from_spec(&learned.spec)
            .ok()
            .and_then(|model| scenario.with_model(model, learned.spec.clone()).ok());
        let Some(with_learned) = bound else {
            points.push(ComparePoint {
                steps,
                n_completed: 0,
                n_poses: task.poses.len(),
            });
            progress();
            continue;
        };
        let canonical = run(&with_learned)?.report.success;
        if canonical {
            first_success.get_or_insert(steps);
        }
        points.push(ComparePoint {
            steps,
            n_completed: n_succeeded(&with_learned, &task.poses)?,
            n_poses: task.poses.len(),
        });
        // A model that fails the canonical run is not working whatever the layouts give; the
        // last one runs them all, for the transfer.
        if canonical || last {
            let results = sweep(&with_learned, &task.layouts, || {})?;
            let eligible = task
                .set
                .eligible
                .iter()
                .filter(|(i, _)| results.get(*i).is_some_and(|r| r.success))
                .count();
            let verdict = WorkingVerdict::new(canonical, Some(eligible), task.set.eligible.len());
            if verdict.working {
                working.get_or_insert(steps);
            }
            if last {
                layouts.0 = results.iter().filter(|r| r.success).count();
                goals.0 =
                    goals_attained(task.goals, Some((&with_learned.model, &with_learned.spec)))?;
            }
        }
        progress();
    }
    progress();
    Ok(CompareRun {
        method: Method::Qcm(policy),
        seed,
        to_90: first_90(&points),
        points,
        first_success,
        training_successes: 0,
        working,
        layouts,
        goals,
        budget,
        learn_s,
        visited_states: None,
    })
}

/// The hand-written model: nothing learned; judged like the others.
fn hand_run(task: &Task<'_>, progress: &(impl Fn() + Sync)) -> Result<CompareRun, ScenarioError> {
    let scenario = task.scenario;
    let canonical = run(scenario)?.report.success;
    let point = ComparePoint {
        steps: 0,
        n_completed: n_succeeded(scenario, &task.poses)?,
        n_poses: task.poses.len(),
    };
    let verdict = WorkingVerdict::new(
        canonical,
        Some(task.set.eligible.len()),
        task.set.eligible.len(),
    );
    let goals = (goals_attained(task.goals, None)?, task.goals.len());
    progress();
    Ok(CompareRun {
        method: Method::HandWritten,
        seed: 0,
        first_success: canonical.then_some(0),
        training_successes: 0,
        to_90: first_90(&[point]),
        points: vec![point],
        working: verdict.working.then_some(0),
        layouts: (task.set.eligible.len(), task.set.n_drawn),
        goals,
        budget: 0,
        learn_s: 0.0,
        visited_states: None,
    })
}

/// The goal suite in `dir`: every scenario file in it whose name does not begin with
/// `unattainable` (those are goals no model of the world can attain), in file-name order.
pub fn goal_suite(dir: &Path) -> Result<Vec<Scenario>, ScenarioError> {
    let entries = std::fs::read_dir(dir).map_err(|e| ScenarioError::Io {
        file: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut paths: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "ron")
                && p.file_name()
                    .is_some_and(|n| !n.to_string_lossy().starts_with("unattainable"))
        })
        .collect();
    paths.sort();
    paths.iter().map(Scenario::load).collect()
}

/// The comparison: every method of `options` over its seeds (the hand-written model once), in
/// parallel on rayon's current thread pool, the runs in the order of [`CompareOptions::methods`]
/// and the seeds whatever the threads. `goals` is the goal suite ([`goal_suite`]); `progress`
/// is called once per checkpoint measured ([`CompareOptions::n_progress`] in all), from
/// whichever thread measured it.
///
/// ```no_run
/// use qcm_scenario::Scenario;
/// use qcm_scenario::compare::{CompareOptions, compare, compare_table, goal_suite};
///
/// let scenario = Scenario::load("scenarios/pick_and_place.ron")?;
/// let goals = goal_suite("scenarios/goals".as_ref())?;
/// let options = CompareOptions::new(&[1, 2, 3, 4, 5]);
/// let runs = compare(&scenario, &goals, &options, || {})?;
/// print!("{}", compare_table(&runs, &options));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn compare(
    scenario: &Scenario,
    goals: &[Scenario],
    options: &CompareOptions,
    progress: impl Fn() + Sync,
) -> Result<Vec<CompareRun>, ScenarioError> {
    if scenario.file.spec.tank.is_some() || scenario.file.spec.process.is_some() {
        return Err(scenario.invalid(
            "layout",
            "the comparison runs in the robot's world only (its start poses and layouts)",
        ));
    }
    let layouts = random_layouts(&scenario.file.spec.world, WORKING_SEED, options.n_layouts)
        .map_err(|e| scenario.invalid("world", &e.to_string()))?;
    let results = sweep(scenario, &layouts, || {})?;
    let set = WorkingSet {
        seed: WORKING_SEED,
        n_drawn: layouts.len(),
        eligible: results
            .iter()
            .filter(|r| r.success)
            .map(|r| (r.index, crate::working::Start::Layout(r.layout)))
            .collect(),
        kind: crate::working::StartKind::Layouts,
    };
    let task = Task {
        scenario,
        goals,
        poses: start_poses(scenario, options.start_seed, options.n_start_poses),
        layouts,
        set,
    };
    let jobs: Vec<(Method, u64)> = options
        .methods()
        .into_iter()
        .flat_map(|m| {
            let seeds = match m {
                Method::HandWritten => vec![0],
                _ => options.seeds.clone(),
            };
            seeds.into_iter().map(move |s| (m, s))
        })
        .collect();
    let runs: Vec<Result<CompareRun, ScenarioError>> = jobs
        .par_iter()
        .map(|&(method, seed)| match method {
            Method::HandWritten => hand_run(&task, &progress),
            Method::Qcm(policy) => {
                qcm_run(&task, policy, (seed, &options.qcm_checkpoints), &progress)
            }
            Method::QLearning => rl_run(
                &task,
                method,
                &options.q_learning,
                (seed, options.rl_budget, true),
                &progress,
            ),
            Method::DynaQ => rl_run(
                &task,
                method,
                &options.dyna_q,
                (seed, options.rl_budget, true),
                &progress,
            ),
        })
        .collect();
    runs.into_iter().collect()
}

/// A number of steps with thousands separated: `1,000,000`.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (idx, c) in digits.chars().enumerate() {
        if idx > 0 && (digits.len() - idx).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A steps cell: the median over the seeds and how many got there, or "not within" the budget.
fn steps_cell(values: &[Option<u64>], budget: u64) -> String {
    let (median, n) = median_steps(values);
    let of = format!("{n}/{}", values.len());
    match median {
        Some(steps) => format!("{} ({of})", grouped(steps)),
        None => format!("not within {} ({of})", grouped(budget)),
    }
}

/// The runs of one method, in order.
fn runs_of(runs: &[CompareRun], method: Method) -> Vec<&CompareRun> {
    runs.iter().filter(|r| r.method == method).collect()
}

/// The methods of `runs`, in the order they first appear.
fn methods_of(runs: &[CompareRun]) -> Vec<Method> {
    let mut out: Vec<Method> = Vec::new();
    for r in runs {
        if !out.contains(&r.method) {
            out.push(r.method);
        }
    }
    out
}

/// The comparison as one Markdown table, one row per method, with what the columns mean above
/// it. Steps are medians over the seeds (nearest rank, "not within" the budget counted as the
/// most) with the seeds that got there; layouts, goals and time are medians, with the best seed's
/// layouts and goals.
pub fn compare_table(runs: &[CompareRun], options: &CompareOptions) -> String {
    let mut out = String::new();
    let n_poses = runs
        .first()
        .map_or(0, |r| r.points.first().map_or(0, |p| p.n_poses));
    let _ = writeln!(
        out,
        "first success: a baseline's first training episode that reached the goal; qcm's first checkpoint ({}) whose learned model completes the scenario\n\
         90% of start poses: the first checkpoint at which the greedy policy (qcm: the learned model) completes the task from 90% of {n_poses} random start poses (seed {})\n\
         working model: completes the scenario and 95% of the layouts the hand-written model completes (qcm only)\n\
         new layouts, new goals: the last policy or model, without retraining, on {} random layouts (seed {WORKING_SEED}) and on the goal suite's attainable goals\n\
         steps are environment steps (60 per simulated second): medians over the seeds (nearest rank) with the seeds that got there\n",
        options
            .qcm_checkpoints
            .iter()
            .map(|&c| grouped(c))
            .collect::<Vec<_>>()
            .join(", "),
        options.start_seed,
        options.n_layouts,
    );
    out.push_str("| method | first success | 90% of start poses | working model | new layouts | new goals | learning (s) | explains |\n");
    out.push_str("|---|---|---|---|---|---|---|---|\n");
    for method in methods_of(runs) {
        let mine = runs_of(runs, method);
        let budget = mine.iter().map(|r| r.budget).max().unwrap_or(0);
        let steps = |f: &dyn Fn(&CompareRun) -> Option<u64>| {
            let values: Vec<Option<u64>> = mine.iter().map(|r| f(r)).collect();
            steps_cell(&values, budget)
        };
        let share = |(n, of): (usize, usize)| n as f64 / of.max(1) as f64;
        let layouts: Vec<f64> = mine.iter().map(|r| share(r.layouts)).collect();
        let goals: Vec<usize> = mine.iter().map(|r| r.goals.0).collect();
        let times: Vec<f64> = mine.iter().map(|r| r.learn_s).collect();
        let best_layouts = layouts.iter().copied().fold(0.0, f64::max);
        let n_goals = mine.first().map_or(0, |r| r.goals.1);
        let (working, learning) = match method {
            Method::HandWritten => ("0 (written by hand)".to_owned(), "-".to_owned()),
            Method::Qcm(_) => (
                steps(&|r| r.working),
                format!("{:.1}", median_by(&times, |&x| x).unwrap_or(0.0)),
            ),
            _ => (
                "-".to_owned(),
                format!("{:.1}", median_by(&times, |&x| x).unwrap_or(0.0)),
            ),
        };
        let explains = match method {
            Method::HandWritten => "its subgoal chain, read through the model".to_owned(),
            Method::Qcm(_) => "its subgoal chain, read through the learned model".to_owned(),
            // The visited states differ by seed; the median says how big the table is.
            Method::QLearning | Method::DynaQ => {
                let states: Vec<usize> = mine.iter().filter_map(|r| r.visited_states).collect();
                format!(
                    "nothing: a table of values over {} visited states",
                    grouped(median_by(&states, |&x| x).unwrap_or(0) as u64)
                )
            }
        };
        let _ =
            writeln!(
                out,
                "| {} | {} | {} | {} | {:.1}% (best {:.1}%) | {}/{n_goals} (best {}) | {} | {} |",
                method.name(),
                match method {
                    Method::HandWritten => "0 (nothing to learn)".to_owned(),
                    _ => steps(&|r| r.first_success),
                },
                match method {
                    Method::HandWritten => mine.first().and_then(|r| r.points.first()).map_or(
                        "-".to_owned(),
                        |p| format!("{}/{} poses", p.n_completed, p.n_poses)
                    ),
                    _ => steps(&|r| r.to_90),
                },
                working,
                100.0 * median_by(&layouts, |&x| x).unwrap_or(0.0),
                100.0 * best_layouts,
                median_by(&goals, |&x| x).unwrap_or(0),
                goals.iter().copied().max().unwrap_or(0),
                learning,
                explains,
            );
    }
    out
}

/// Every run as a Markdown table, one row per method and seed: first success, 90% of the start
/// poses, working model (each the steps, or `-` within the budget), the start poses at the last
/// checkpoint, the new layouts and goals, the learning time.
pub fn compare_runs_table(runs: &[CompareRun]) -> String {
    let mut out = String::from(
        "| method | seed | first success | 90% of start poses | working model | start poses at the end | new layouts | new goals | learning (s) |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let steps = |s: Option<u64>| s.map_or("-".to_owned(), grouped);
    for r in runs {
        let last = r
            .points
            .last()
            .map_or((0, 0), |p| (p.n_completed, p.n_poses));
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {}/{} | {}/{} | {}/{} | {:.1} |",
            r.method.name(),
            r.seed,
            steps(r.first_success),
            steps(r.to_90),
            match r.method {
                Method::QLearning | Method::DynaQ => "n/a".to_owned(),
                _ => steps(r.working),
            },
            last.0,
            last.1,
            r.layouts.0,
            r.layouts.1,
            r.goals.0,
            r.goals.1,
            r.learn_s
        );
    }
    out
}

/// The mean share of the start poses completed at each checkpoint of one method, over its
/// seeds, in checkpoint order. (The mean, not the median: one seed in five that gets there shows.)
fn mean_curve(mine: &[&CompareRun]) -> Vec<(u64, f64)> {
    let mut steps: Vec<u64> = mine
        .iter()
        .flat_map(|r| r.points.iter().map(|p| p.steps))
        .collect();
    steps.sort_unstable();
    steps.dedup();
    steps
        .into_iter()
        .map(|s| {
            let shares: Vec<f64> = mine
                .iter()
                .filter_map(|r| {
                    r.points
                        .iter()
                        .find(|p| p.steps == s)
                        .map(ComparePoint::share)
                })
                .collect();
            (s, shares.iter().sum::<f64>() / shares.len().max(1) as f64)
        })
        .collect()
}

/// The comparison drawn as SVG: environment steps on a log x axis, the mean share of the
/// start poses completed on the y axis, one line per method with its own colour and dash (the
/// hand-written model, which learns nothing, as a level across the plot), a legend and axis
/// labels; each point's tooltip gives the numbers.
pub fn compare_svg(runs: &[CompareRun]) -> String {
    let curves: Vec<(Method, Vec<(u64, f64)>)> = methods_of(runs)
        .into_iter()
        .map(|m| (m, mean_curve(&runs_of(runs, m))))
        .collect();
    let decades: Vec<f64> = curves
        .iter()
        .filter(|(m, _)| *m != Method::HandWritten)
        .flat_map(|(_, c)| c.iter().map(|&(s, _)| (s.max(1) as f64).log10()))
        .collect();
    let lo = decades.iter().copied().fold(3.0, f64::min).floor();
    let hi = decades.iter().copied().fold(lo + 1.0, f64::max).ceil();
    let chart = LogChart::new(lo, hi);
    let n_poses = runs
        .first()
        .and_then(|r| r.points.first())
        .map_or(0, |p| p.n_poses);
    let mut out = chart.begin(
        &format!(
            "Success from {n_poses} random start poses against environment steps (mean over seeds)"
        ),
        "environment steps (log scale; qcm: exploration steps; 60 per simulated second)",
        "start poses completed",
    );
    for decade in (lo as i32)..=(hi as i32) {
        chart.x_tick(&mut out, 10f64.powi(decade), &format!("10^{decade}"));
    }
    for (idx, (method, curve)) in curves.iter().enumerate() {
        let (left, right) = chart.x_range();
        let line: Vec<(f64, f64)> = match method {
            Method::HandWritten => curve
                .first()
                .map(|&(_, share)| vec![(left, chart.y(share)), (right, chart.y(share))])
                .unwrap_or_default(),
            _ => curve
                .iter()
                .map(|&(s, share)| (chart.x(s as f64), chart.y(share)))
                .collect(),
        };
        chart.line(&mut out, idx, &line, &method.name());
        if *method != Method::HandWritten {
            for &(s, share) in curve {
                let title = format!(
                    "{} at {} steps: {:.0}% of the start poses (mean over seeds)",
                    method.name(),
                    grouped(s),
                    100.0 * share
                );
                chart.point(&mut out, idx, (chart.x(s as f64), chart.y(share)), &title);
            }
        }
    }
    out.push_str("</svg>\n");
    out
}

/// One configuration of the baselines' hyperparameter grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridCase {
    /// Q-learning or Dyna-Q.
    pub method: Method,
    /// Its hyperparameters.
    pub baseline: Baseline,
    /// The bins' name (`coarse` or `fine`).
    pub bins_name: &'static str,
}

impl GridCase {
    /// The configuration as table cells: method, learning rate, ε decay, discount, bins, hold,
    /// planning updates.
    pub fn label(&self) -> String {
        let o = &self.baseline.options;
        format!(
            "{} | {} | {:.0}% | {} | {} | {} | {}",
            self.method.name(),
            o.learning_rate,
            100.0 * self.baseline.epsilon_decay_share,
            o.discount,
            self.bins_name,
            o.hold_steps,
            o.planning_updates
        )
    }
}

/// The grid's first stage, Q-learning: learning rate 0.1 or 0.5; ε from 1 to 0.05 over the first
/// 20% or 60% of the budget; discount 0.99 or 0.999 per decision; coarse or fine bins
/// ([`BinSpec::coarse`], [`BinSpec::fine`]); decisions held 10 or 30 steps. The rest at
/// [`RlOptions`]' defaults: 32 configurations.
pub fn rl_grid() -> Vec<GridCase> {
    let mut out = Vec::new();
    for learning_rate in [0.1, 0.5] {
        for epsilon_decay_share in [0.2, 0.6] {
            for discount in [0.99, 0.999] {
                for (bins_name, bins) in [("coarse", BinSpec::coarse()), ("fine", BinSpec::fine())]
                {
                    for hold_steps in [10, 30] {
                        out.push(GridCase {
                            method: Method::QLearning,
                            baseline: Baseline {
                                options: RlOptions {
                                    learning_rate,
                                    discount,
                                    hold_steps,
                                    ..RlOptions::default()
                                },
                                bins: bins.clone(),
                                epsilon_decay_share,
                            },
                            bins_name,
                        });
                    }
                }
            }
        }
    }
    out
}

/// The grid's second stage, Dyna-Q: the best Q-learning configuration with 5, 20 or 50 planning
/// updates per decision.
pub fn dyna_grid(best: &GridCase) -> Vec<GridCase> {
    [5, 20, 50]
        .into_iter()
        .map(|planning_updates| {
            let mut case = best.clone();
            case.method = Method::DynaQ;
            case.baseline.options.planning_updates = planning_updates;
            case
        })
        .collect()
}

/// One configuration of the grid over its seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct GridResult {
    /// The configuration.
    pub case: GridCase,
    /// One run per seed (without the new layouts and goals).
    pub runs: Vec<CompareRun>,
}

impl GridResult {
    /// How good it is, larger is better: the seeds that reach 90% of the start poses, then the
    /// fewest steps to it (median), then the median share of the start poses at the budget, then
    /// the seeds with a first success, the median training episodes that reached the goal, and
    /// the fewest steps to the first success.
    fn score(&self) -> (usize, i64, u64, usize, u64, i64) {
        let (to_90, n_90) = median_steps(&self.runs.iter().map(|r| r.to_90).collect::<Vec<_>>());
        let (first, n_first) = median_steps(
            &self
                .runs
                .iter()
                .map(|r| r.first_success)
                .collect::<Vec<_>>(),
        );
        let last: Vec<f64> = self
            .runs
            .iter()
            .map(|r| r.points.last().map_or(0.0, ComparePoint::share))
            .collect();
        let share = median_by(&last, |&x| x).unwrap_or(0.0);
        let successes: Vec<u64> = self.runs.iter().map(|r| r.training_successes).collect();
        (
            n_90,
            -(to_90.unwrap_or(u64::MAX / 2) as i64),
            (share * 1000.0).round() as u64,
            n_first,
            median_by(&successes, |&x| x).unwrap_or(0),
            -(first.unwrap_or(u64::MAX / 2) as i64),
        )
    }
}

/// Runs every case of the grid on `seeds` with `budget` steps each, in parallel, in the order of
/// `cases` and `seeds`; `progress` is called once per checkpoint measured.
pub fn grid_search(
    scenario: &Scenario,
    cases: &[GridCase],
    seeds: &[u64],
    budget: u64,
    progress: impl Fn() + Sync,
) -> Result<Vec<GridResult>, ScenarioError> {
    let options = CompareOptions::new(seeds);
    let task = Task {
        scenario,
        goals: &[],
        poses: start_poses(scenario, options.start_seed, options.n_start_poses),
        layouts: Vec::new(),
        set: WorkingSet {
            seed: WORKING_SEED,
            n_drawn: 0,
            eligible: Vec::new(),
            kind: crate::working::StartKind::Layouts,
        },
    };
    let jobs: Vec<(usize, u64)> = (0..cases.len())
        .flat_map(|c| seeds.iter().map(move |&s| (c, s)))
        .collect();
    let runs: Vec<Result<CompareRun, ScenarioError>> = jobs
        .par_iter()
        .map(|&(c, seed)| {
            let case = &cases[c];
            rl_run(
                &task,
                case.method,
                &case.baseline,
                (seed, budget, false),
                &progress,
            )
        })
        .collect();
    let mut runs = runs.into_iter();
    let mut out = Vec::with_capacity(cases.len());
    for case in cases {
        let mine: Result<Vec<CompareRun>, ScenarioError> =
            runs.by_ref().take(seeds.len()).collect();
        out.push(GridResult {
            case: case.clone(),
            runs: mine?,
        });
    }
    Ok(out)
}

/// How many checkpoints one grid run measures (for a progress bar): the baselines' checkpoints
/// and the end.
pub fn grid_progress_per_run(budget: u64) -> u64 {
    let options = CompareOptions {
        rl_budget: budget,
        ..CompareOptions::new(&[])
    };
    options.rl_checkpoints().len() as u64 + 1
}

/// The grid as a Markdown table, one row per configuration (first success and 90% of the start
/// poses as in [`compare_table`], and the median share of the start poses at the budget), and
/// the best configuration of each method.
pub fn grid_table(results: &[GridResult]) -> String {
    let mut out = String::from(
        "| method | learning rate | ε decay | discount | bins | hold | planning | first success | successful episodes | 90% of start poses | start poses at the budget |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let budget = r.runs.iter().map(|r| r.budget).max().unwrap_or(0);
        let cell = |f: &dyn Fn(&CompareRun) -> Option<u64>| {
            steps_cell(&r.runs.iter().map(f).collect::<Vec<_>>(), budget)
        };
        let last: Vec<f64> = r
            .runs
            .iter()
            .map(|x| x.points.last().map_or(0.0, ComparePoint::share))
            .collect();
        let successes: Vec<u64> = r.runs.iter().map(|x| x.training_successes).collect();
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.0}% |",
            r.case.label(),
            cell(&|x| x.first_success),
            median_by(&successes, |&x| x).unwrap_or(0),
            cell(&|x| x.to_90),
            100.0 * median_by(&last, |&x| x).unwrap_or(0.0)
        );
    }
    for method in [Method::QLearning, Method::DynaQ] {
        if let Some(best) = grid_best(results, method) {
            let _ = writeln!(out, "\nbest {}: {}", method.name(), best.label());
        }
    }
    out
}

/// The best configuration of `method` in the results ([`GridResult`]'s order: seeds at 90%,
/// steps to 90%, start poses at the budget, seeds with a success, successful episodes, steps to
/// the first success); the first listed of equals.
pub fn grid_best(results: &[GridResult], method: Method) -> Option<&GridCase> {
    let mut best: Option<&GridResult> = None;
    for r in results.iter().filter(|r| r.case.method == method) {
        if best.is_none_or(|b| r.score() > b.score()) {
            best = Some(r);
        }
    }
    best.map(|r| &r.case)
}
