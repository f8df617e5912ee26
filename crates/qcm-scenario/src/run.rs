//! The closed loop: observe, plan, choose, drive, step; and the record of what happened.

use std::path::{Path, PathBuf};

use qcm_algebra::{Interval, Sign};
use qcm_drive::{Controller, drive_skill};
use qcm_model::{Model, VarId};
use qcm_plan::{Goal, PlanOptions, Planner, State, Subgoal, Target, explain, why_not};
use qcm_sim::math::Vec2;
use qcm_sim::{Observation, SimError, WheelCommand, World};
use serde::Serialize;

use crate::error::ScenarioError;
use crate::file::{GoalSpec, ScenarioFile};
use qcm_model::line_col;

/// A scenario ready to run: its file, its validated model and goal.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file it came from.
    pub file: ScenarioFile,
    /// The model file's path.
    pub model_path: PathBuf,
    /// The world model.
    pub model: Model,
    /// The world model as written (before validation), for tools that rewrite it.
    pub spec: qcm_model::spec::ModelSpec,
    /// The goal, checked against the model.
    pub goal: Goal,
    /// The action variable the drive skill executes.
    pub action: VarId,
}

impl Scenario {
    /// Reads a scenario file and the model it names, and checks that they fit together and
    /// with the simulator.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let file = ScenarioFile::read(path)?;
        let model_path = file.model_path();
        let model_source = std::fs::read_to_string(&model_path).map_err(|e| {
            let (line, column) = file.position_of(&file.spec.model);
            ScenarioError::ModelFile {
                file: file.path.clone(),
                line,
                column,
                model: model_path.clone(),
                message: e.to_string(),
            }
        })?;
        let model = qcm_model::load_str(&model_source, &model_path)?;
        let model_spec = qcm_model::parse_spec(&model_source, &model_path)?;
        Scenario::bind(file, model_path, &model_source, model, model_spec)
    }

    /// The same scenario with another model (a learned one, say): the goal and the control
    /// action are bound again by name.
    pub fn with_model(
        &self,
        model: Model,
        spec: qcm_model::spec::ModelSpec,
    ) -> Result<Scenario, ScenarioError> {
        Scenario::bind(self.file.clone(), self.model_path.clone(), "", model, spec)
    }

    /// Checks a model against the scenario's goal, control action and the simulator's observations.
    fn bind(
        file: ScenarioFile,
        model_path: PathBuf,
        model_source: &str,
        model: Model,
        model_spec: qcm_model::spec::ModelSpec,
    ) -> Result<Scenario, ScenarioError> {
        let spec = &file.spec;
        let at = |text: &str| file.position_of(text);
        let invalid_field = |field: &str, message: &str| {
            let (line, column) = file.position_of_field(field);
            ScenarioError::Invalid {
                file: file.path.clone(),
                line,
                column,
                message: message.to_owned(),
            }
        };
        if spec.max_steps == 0 {
            return Err(invalid_field("max_steps", "max_steps must be at least 1"));
        }
        if spec.goal.is_empty() {
            return Err(invalid_field("goal", "the goal has no goal state"));
        }
        if spec
            .control
            .anti_orbit_deg
            .is_some_and(|x| !(x.is_finite() && x > 0.0))
        {
            return Err(invalid_field(
                "anti_orbit_deg",
                "anti_orbit_deg must be a positive number of degrees, or None",
            ));
        }
        let mut goal = Vec::new();
        for g in &spec.goal {
            let invalid = |var: &str, reason: String| {
                let (line, column) = at(var);
                ScenarioError::Invalid {
                    file: file.path.clone(),
                    line,
                    column,
                    message: format!("goal on `{var}`: {reason}"),
                }
            };
            let target = match g {
                GoalSpec::ApproxGoal {
                    target, tolerance, ..
                } => Target::Approx {
                    value: *target,
                    tolerance: *tolerance,
                },
                GoalSpec::RangedGoal { min, max, var } => Target::Range(
                    Interval::new(*min, *max).map_err(|e| invalid(var, e.to_string()))?,
                ),
                GoalSpec::DesiredSignGoal { sign, var } => Target::Sign(
                    sign.parse::<Sign>()
                        .map_err(|e| invalid(var, e.to_string()))?,
                ),
            };
            let subgoal = Subgoal::new(&model, g.var(), target).map_err(|source| {
                let (line, column) = at(g.var());
                ScenarioError::Goal {
                    file: file.path.clone(),
                    line,
                    column,
                    reason: source,
                }
            })?;
            goal.push(subgoal);
        }
        let action = model
            .id(&spec.control.action)
            .filter(|id| model.actions().any(|a| a == *id))
            .ok_or_else(|| {
                let (line, column) = at(&spec.control.action);
                ScenarioError::UnknownAction {
                    file: file.path.clone(),
                    line,
                    column,
                    name: spec.control.action.clone(),
                }
            })?;
        if let Some(name) = model
            .observed()
            .map(|id| model.name(id))
            .find(|n| !Observation::NAMES.contains(n))
        {
            // A name made by a template is not in the text: point at the instance's argument instead.
            let offset = std::iter::once(name)
                .chain(name.rsplit('_'))
                .find_map(|part| model_source.find(&format!("\"{part}\"")))
                .unwrap_or(0);
            let (line, column) = line_col(model_source, offset);
            return Err(ScenarioError::Unobserved {
                file: model_path.clone(),
                line,
                column,
                name: name.to_owned(),
                observed: Observation::NAMES.join(", "),
            });
        }
        Ok(Scenario {
            file,
            model_path,
            model,
            spec: model_spec,
            goal: Goal(goal),
            action,
        })
    }
}

/// One entry of the subgoal chain: a change of the active subgoal or of its action.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainEntry {
    /// The step at which it became active.
    pub step: u64,
    /// The variable of the active subgoal.
    pub var: String,
    /// The active subgoal, in the paper's notation.
    pub goal: String,
    /// The action, as `drive = -`.
    pub action: String,
    /// The proposal's chain read as plain language.
    pub says: String,
    /// Corrections folded into this entry: short stretches on another subgoal after which
    /// this one came back (see [`fold_corrections`]); 0 in [`Report::full_chain`].
    pub corrections: u32,
}

/// The chain as the paper lists it: an entry that comes back right after another one (`A B A`)
/// absorbs the one between when that one held for fewer steps than it did: a correction made
/// while working on it (re-facing a bearing that drifted, freeing a bumper), which it counts.
/// Returns the folded chain and, for each entry of `full`, the index of the folded entry that
/// holds it.
pub fn fold_corrections(full: &[ChainEntry]) -> (Vec<ChainEntry>, Vec<usize>) {
    // Steps each entry of `full` was active (the last one: until the run ended, unknown here).
    let held: Vec<u64> = (0..full.len())
        .map(|i| {
            full.get(i + 1)
                .map_or(1, |next| next.step.saturating_sub(full[i].step))
        })
        .collect();
    // Each folded entry with the steps it held, corrections included.
    let mut folded: Vec<(ChainEntry, u64)> = Vec::new();
    let mut map = Vec::with_capacity(full.len());
    let same = |a: &ChainEntry, b: &ChainEntry| a.var == b.var && a.action == b.action;
    for (entry, &steps) in full.iter().zip(&held) {
        let n = folded.len();
        if n >= 2 && same(&folded[n - 2].0, entry) && folded[n - 1].1 < folded[n - 2].1 {
            let Some((between, between_steps)) = folded.pop() else {
                continue;
            };
            let back = &mut folded[n - 2];
            back.0.corrections += between.corrections + 1;
            back.0.goal = entry.goal.clone();
            back.1 += between_steps + steps;
            // What pointed at the folded entry now points at the one that absorbed it.
            for slot in map.iter_mut().filter(|i| **i == n - 1) {
                *slot = n - 2;
            }
            map.push(n - 2);
        } else {
            map.push(n);
            folded.push((entry.clone(), steps));
        }
    }
    (folded.into_iter().map(|(entry, _)| entry).collect(), map)
}

/// What a run reports; written as RON by `--report`, the same bytes for the same scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The scenario's name.
    pub scenario: String,
    /// The model's name.
    pub model: String,
    /// Whether every goal state held before the step budget was spent.
    pub success: bool,
    /// `goal attained`, `step budget spent`, or `no plan`.
    pub outcome: String,
    /// Control steps taken.
    pub steps: u64,
    /// Simulated time, in seconds.
    pub sim_seconds: f64,
    /// Steps of the turn-then-drive reference for this layout ([`crate::pick_and_place_reference`]),
    /// when the goal is one `ApproxGoal` whose tolerance it can use.
    pub reference_steps: Option<u64>,
    /// The subgoal chain as the paper lists it, corrections folded into the entries they
    /// correct ([`fold_corrections`]).
    pub chain: Vec<ChainEntry>,
    /// Every change of active subgoal or action, as it happened (a range and then a tighter
    /// target on the same variable with the same action count as one).
    pub full_chain: Vec<ChainEntry>,
    /// The plan read as plain language: the distinct explanations, in order of first appearance.
    pub plan: Vec<String>,
    /// When there is no plan: why, one line per blocked branch.
    pub why_not: Vec<String>,
}

/// One sample of the run, for drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Step number.
    pub step: u64,
    /// Gripper centre, m.
    pub gripper: Vec2,
    /// Index of the chain entry active at this step, if any.
    pub entry: Option<usize>,
}

/// A finished run: its report, the trace, and the world at the start and the end.
#[derive(Debug, Clone)]
pub struct Run {
    /// The report.
    pub report: Report,
    /// Gripper positions, one per step.
    pub trace: Vec<TracePoint>,
    /// The world before the first step.
    pub start: World,
    /// The world after the last step.
    pub end: World,
}

/// Runs the closed loop until the goal holds, the plan runs out, or the step budget is spent.
pub fn run(scenario: &Scenario) -> Result<Run, ScenarioError> {
    let spec = &scenario.file.spec;
    let model = &scenario.model;
    let world = World::new(spec.world, spec.layout).map_err(|source| {
        let field = sim_error_field(&source);
        let (line, column) = scenario
            .file
            .position_of_field(field.split('.').next().unwrap_or(field));
        ScenarioError::World {
            file: scenario.file.path.clone(),
            line,
            column,
            reason: source,
        }
    })?;
    let start = world.clone();
    let mut world = world;
    let options = PlanOptions {
        anti_orbit_tolerance: spec.control.anti_orbit_deg,
        reach: spec.control.reach,
        step_s: Some(spec.world.dt_s),
        ..PlanOptions::default()
    };
    let planner = Planner::with_options(model, options);
    let mut controller = Controller::new(scenario.action, spec.control.persistence);
    let mut chain: Vec<ChainEntry> = Vec::new();
    let mut trace = vec![TracePoint {
        step: 0,
        gripper: world.gripper_centre(),
        entry: None,
    }];
    let mut outcome = "step budget spent";
    let mut why = Vec::new();
    let mut success = false;
    let mut last_var: Option<VarId> = None;
    loop {
        let observation = world.observe();
        let state = State::from_fn(model, |name| observation.get(name));
        let plan = planner.plan(&scenario.goal, &state);
        if plan.attained {
            success = true;
            outcome = "goal attained";
            break;
        }
        if world.step_count() >= spec.max_steps {
            break;
        }
        let choice = controller.choose(model, &plan);
        // Nothing to do and something blocked, with nothing the world does by itself: no plan.
        if choice.is_none() && !plan.blocked.is_empty() && plan.waiting.is_empty() {
            outcome = "no plan";
            why = plan.blocked.iter().map(|b| why_not(model, b)).collect();
            break;
        }
        if let Some(choice) = &choice {
            let active = choice.proposal.active_subgoal(model);
            let goal = active.render(model);
            let action = format!("{} = {}", model.name(scenario.action), choice.sign);
            match chain.last_mut() {
                // A range and then the tighter target inside it on the same variable, with the same
                // action, is one stretch of behaviour: one entry, named after the subgoal that ends it.
                Some(last) if last.action == action && last_var == Some(active.var) => {
                    last.goal = goal
                }
                _ => {
                    let says = explain(model, &choice.proposal);
                    chain.push(ChainEntry {
                        step: world.step_count(),
                        var: model.name(active.var).to_owned(),
                        goal,
                        action,
                        says,
                        corrections: 0,
                    });
                }
            }
            last_var = Some(active.var);
        }
        let wheels = drive_skill(choice.map(|c| c.sign));
        world.step(WheelCommand::new(wheels.left, wheels.right));
        let entry = chain.len().checked_sub(1);
        trace.push(TracePoint {
            step: world.step_count(),
            gripper: world.gripper_centre(),
            entry,
        });
    }
    let (folded, map) = fold_corrections(&chain);
    for point in &mut trace {
        point.entry = point.entry.and_then(|i| map.get(i).copied());
    }
    let mut plan: Vec<String> = Vec::new();
    for entry in &chain {
        if !plan.contains(&entry.says) {
            plan.push(entry.says.clone());
        }
    }
    let report = Report {
        scenario: spec.name.clone(),
        model: model.name.clone(),
        success,
        outcome: outcome.to_owned(),
        steps: world.step_count(),
        sim_seconds: world.time_s(),
        // The reference is the simulator's task: the object to the green location.
        reference_steps: crate::bound::pick_and_place_tolerance(&spec.goal)
            .map(|tolerance| crate::pick_and_place_reference(&start, tolerance).steps),
        chain: folded,
        full_chain: chain,
        plan,
        why_not: why,
    };
    Ok(Run {
        report,
        trace,
        start,
        end: world,
    })
}

/// The scenario field a simulator error is about, to point at it.
fn sim_error_field(error: &SimError) -> &'static str {
    match error {
        SimError::NotPositive { field, .. }
        | SimError::NotFinite { field, .. }
        | SimError::OutsideArena { field, .. } => field,
        SimError::WallTooThick { .. } => "wall_thickness_m",
        SimError::RobotOverlapsWall { .. } => "robot",
        SimError::ObjectInsideWall { .. } => "object",
        _ => "layout",
    }
}
