//! The closed loop: observe, plan, choose, drive, step; and the record of what happened.

use std::path::{Path, PathBuf};

use qcm_agent::{AgentOptions, Binding, ChainEntry, Outcome, fold_corrections};
use qcm_model::{Model, VarId};
use qcm_plan::{Goal, GoalError, PlanOptions, Subgoal};
use qcm_sim::math::Vec2;
use qcm_sim::{Observation, SimError, World};
use qcm_swing::{Swing, SwingError};
use qcm_tank::{Tank, TankError};
use serde::Serialize;

use crate::error::ScenarioError;
use crate::file::{GoalSpec, ProcessSpec, ScenarioFile, SwingSpec, TankSpec};
use crate::robot::RobotWorld;
use qcm_process::ProcessWorld;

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
        let model_source =
            std::fs::read_to_string(&model_path).map_err(|e| ScenarioError::ModelFile {
                at: file.locate_string("model", &file.spec.model).into(),
                model: model_path.clone(),
                message: e.to_string(),
            })?;
        Scenario::from_source(file, &model_source)
    }

    /// [`Scenario::load`] without the file system: a parsed scenario file
    /// ([`ScenarioFile::parse`]) and the text of the model it names, which the caller read from
    /// [`ScenarioFile::model_path`] (or has at hand, as the fuzz targets do). The same checks,
    /// the same errors.
    pub fn from_source(file: ScenarioFile, model_source: &str) -> Result<Scenario, ScenarioError> {
        let model_path = file.model_path();
        let model = qcm_model::load_str(model_source, &model_path)?;
        let model_spec = qcm_model::parse_spec(model_source, &model_path)?;
        Scenario::bind(file, model_path, model_source, model, model_spec)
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

    /// An error about a field of the scenario file, at the field's position.
    pub(crate) fn invalid(&self, field: &str, message: &str) -> ScenarioError {
        self.file.invalid(field, message)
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
        let invalid_field = |field: &str, message: &str| file.invalid(field, message);
        if spec.max_steps == 0 {
            return Err(invalid_field("max_steps", "max_steps must be at least 1"));
        }
        if spec.goal.is_empty() {
            return Err(invalid_field("goal", "the goal has no goal state"));
        }
        if !(spec.control.face_floor_deg.is_finite() && spec.control.face_floor_deg >= 0.0) {
            return Err(invalid_field(
                "face_floor_deg",
                "face_floor_deg must be a finite number of degrees >= 0",
            ));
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
        for (goal_idx, g) in spec.goal.iter().enumerate() {
            let subgoal = match g {
                GoalSpec::ApproxGoal {
                    var,
                    target,
                    tolerance,
                } => Subgoal::approx(&model, var, *target, *tolerance),
                GoalSpec::RangedGoal { var, min, max } => Subgoal::ranged(&model, var, *min, *max),
                GoalSpec::DesiredSignGoal { var, sign } => Subgoal::desired_sign(&model, var, sign),
            };
            let subgoal = subgoal.map_err(|reason| {
                // The literal the problem is about: the target's value, the bounds, the sign,
                // or the name.
                let field = match &reason {
                    GoalError::NotFinite { what, .. } => what.as_str(),
                    GoalError::BadTolerance { .. } => "tolerance",
                    GoalError::BadRange { .. } => "min",
                    GoalError::BadSign { .. } => "sign",
                    _ => "var",
                };
                ScenarioError::Goal {
                    at: file.locate_goal(goal_idx, field).into(),
                    reason,
                }
            })?;
            goal.push(subgoal);
        }
        // Another world's actions are its own (the tank's valve and heater); the robot's is
        // the one the drive skill executes.
        let action_name =
            match spec.tank.is_some() || spec.swing.is_some() || spec.process.is_some() {
                true => model
                    .actions()
                    .next()
                    .map(|id| model.name(id).to_owned())
                    .unwrap_or_default(),
                false => spec.control.action.clone(),
            };
        let action = model
            .id(&action_name)
            .filter(|id| model.actions().any(|a| a == *id))
            .ok_or_else(|| ScenarioError::UnknownAction {
                // A default action that the model lacks is the model's matter.
                at: match file.is_written("control.action") {
                    true => file.locate_string("control.action", &spec.control.action),
                    false => file.locate_string("model", &spec.model),
                }
                .into(),
                name: spec.control.action.clone(),
            })?;
        // A process names its observations only once it runs: they are bound then.
        let observed: &[&str] = match (spec.tank, spec.swing) {
            (Some(_), _) => &qcm_tank::OBSERVED,
            (_, Some(_)) => &qcm_swing::OBSERVED,
            _ => &Observation::NAMES,
        };
        if let Some(name) = model
            .observed()
            .map(|id| model.name(id))
            .find(|n| spec.process.is_none() && !observed.contains(n))
        {
            return Err(ScenarioError::Unobserved {
                at: qcm_model::locate_declaration(model_source, &model_path, name).map(Box::new),
                model: model_path.clone(),
                name: name.to_owned(),
                observed: observed.join(", "),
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

/// What a run reports; written as RON by `--report`, the same bytes for the same scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// The scenario's name.
    pub scenario: String,
    /// The model's name.
    pub model: String,
    /// Whether every goal state held before the step budget was spent.
    pub success: bool,
    /// How the run ended; the report writes it as [`Outcome::as_str`] does (`goal attained`,
    /// `step budget spent`, `no plan`, `episode over`).
    #[serde(serialize_with = "crate::render::outcome_ron")]
    pub outcome: Outcome,
    /// Control steps taken.
    pub steps: u64,
    /// Simulated time, in seconds.
    pub sim_seconds: f64,
    /// Steps of the turn-then-drive reference for this layout ([`crate::pick_and_place_reference`]),
    /// when the goal is one `ApproxGoal` whose tolerance it can use.
    pub reference_steps: Option<u64>,
    /// The subgoal chain as the paper lists it, corrections folded into the entries they
    /// correct ([`fold_corrections`]).
    #[serde(serialize_with = "crate::render::chain_ron")]
    pub chain: Vec<ChainEntry>,
    /// Every change of active subgoal or action, as it happened (a range and then a tighter
    /// target on the same variable with the same action count as one).
    #[serde(serialize_with = "crate::render::chain_ron")]
    pub full_chain: Vec<ChainEntry>,
    /// The plan read as plain language: the distinct explanations, in order of first appearance.
    pub plan: Vec<String>,
    /// When there is no plan: why, one line per blocked branch.
    pub why_not: Vec<String>,
    /// The rows of the model revised while running (see `ControlSpec::revise_after`), one line
    /// each, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub revisions: Vec<String>,
    /// The holds against turning to and fro (see `ControlSpec::chatter_hold`), one line each, in
    /// order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub holds: Vec<String>,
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

/// A finished run: its report, the trace, and the robot world at the start and the end.
#[derive(Debug, Clone)]
pub struct Run {
    /// The report.
    pub report: Report,
    /// Gripper positions, one per step (empty for a world that is not the robot).
    pub trace: Vec<TracePoint>,
    /// The robot world before the first step (`None` for another world).
    pub start: Option<World>,
    /// The robot world after the last step (`None` for another world).
    pub end: Option<World>,
}

/// The agent loop's options from the scenario's control options.
fn agent_options(scenario: &Scenario, step_s: f64) -> AgentOptions {
    let control = &scenario.file.spec.control;
    AgentOptions {
        plan: PlanOptions {
            anti_orbit_tolerance: control.anti_orbit_deg,
            reach: control.reach,
            step_s: Some(step_s),
            face_floor_deg: control.face_floor_deg,
            ..PlanOptions::default()
        },
        persistence: control.persistence,
        revise_after: (control.revise_after > 0).then_some(control.revise_after),
        chatter_hold: control.chatter_hold,
        max_steps: scenario.file.spec.max_steps,
        reuse_plans: true,
    }
}

/// A bound as a report prints it: three decimals at most (infinite ones as `inf`).
fn round(x: f64) -> String {
    if x.is_finite() {
        let r = (x * 1000.0).round() / 1000.0;
        format!("{r}")
    } else if x > 0.0 {
        "inf".to_owned()
    } else {
        "-inf".to_owned()
    }
}

/// The report of a finished agent run: its outcome, the chain folded for reading and as it
/// happened, and the plan in plain language.
fn report_of(
    scenario: &Scenario,
    done: qcm_agent::AgentRun,
    sim_seconds: f64,
    reference_steps: Option<u64>,
) -> (Report, Vec<usize>) {
    let folded = fold_corrections(&done.chain);
    let model = &scenario.model;
    let revisions = done
        .revisions
        .iter()
        .map(|r| {
            let relation = model.relation(r.relation);
            let row: Vec<String> = relation
                .parents
                .iter()
                .zip(&r.row)
                .map(|(p, s)| format!("{} = {s}", model.name(*p)))
                .collect();
            let mut region = match r.region {
                qcm_model::RegionIdx::Listed(i) => format!("region {}", i + 1),
                qcm_model::RegionIdx::Otherwise => "otherwise".to_owned(),
            };
            if let Some(within) = &r.within {
                let place: Vec<String> = within
                    .conditions
                    .iter()
                    .map(|(v, c)| match c {
                        // A place near where it was seen: its bounds to three decimals
                        // (a millimetre) are enough to read.
                        qcm_algebra::Condition::InRange(r) => {
                            format!("{} in [{}, {}]", model.name(*v), round(r.min()), round(r.max()))
                        }
                        _ => format!("{} {c}", model.name(*v)),
                    })
                    .collect();
                region = format!("{region} where it was seen: {}", place.join(", "));
            }
            let why = if r.sign == qcm_algebra::Sign::Zero {
                "the change it is sure of there did not come for longer than its learned rate makes likely".to_owned()
            } else {
                format!(
                    "seen {} times there where the model said it cannot",
                    scenario.file.spec.control.revise_after
                )
            };
            format!(
                "after step {}: {} may be {} under {} in its {region} ({why})",
                r.step,
                model.name(relation.target),
                r.sign,
                row.join(", "),
            )
        })
        .collect();
    let holds = done
        .holds
        .iter()
        .map(|h| {
            format!(
                "from step {}: {} = {} for {} steps (it had turned one way and back at each of {} steps)",
                h.step,
                model.name(h.action),
                h.sign,
                scenario.file.spec.control.chatter_hold + 1,
                qcm_agent::CHATTER_STEPS,
            )
        })
        .collect();
    let report = Report {
        scenario: scenario.file.spec.name.clone(),
        model: scenario.model.name.clone(),
        success: done.outcome == Outcome::Attained,
        outcome: done.outcome,
        steps: done.steps,
        sim_seconds,
        reference_steps,
        plan: plain_plan(&done.chain),
        chain: folded.entries,
        full_chain: done.chain,
        why_not: done.why_not,
        revisions,
        holds,
    };
    (report, folded.entry_of)
}

/// The plan in plain language: the distinct explanations of a chain, in order of first
/// appearance.
fn plain_plan(chain: &[ChainEntry]) -> Vec<String> {
    let mut plan: Vec<String> = Vec::new();
    for entry in chain {
        if !plan.contains(&entry.says) {
            plan.push(entry.says.clone());
        }
    }
    plan
}

/// Runs the closed loop until the goal holds, the plan runs out, or the step budget is spent:
/// in the robot simulator, or in the tank, the swing or the process the scenario names.
pub fn run(scenario: &Scenario) -> Result<Run, ScenarioError> {
    if let Some(tank) = &scenario.file.spec.tank {
        return run_tank(scenario, tank);
    }
    if let Some(swing) = &scenario.file.spec.swing {
        return run_swing(scenario, swing);
    }
    if let Some(process) = &scenario.file.spec.process {
        return run_process(scenario, process);
    }
    let spec = &scenario.file.spec;
    let model = &scenario.model;
    let world = World::new(spec.world, spec.layout).map_err(|source| {
        // `arena_m.x` is shown at `arena_m`, the nearest part of the path that is a field.
        ScenarioError::World {
            at: scenario.file.locate(sim_error_field(&source)).into(),
            reason: source,
        }
    })?;
    let start = world.clone();
    let mut robot = RobotWorld {
        world,
        action: spec.control.action.clone(),
    };
    let binding =
        Binding::new(model, &robot).map_err(|e| scenario.invalid("model", &e.to_string()))?;
    let mut trace = vec![TracePoint {
        step: 0,
        gripper: robot.world.gripper_centre(),
        entry: None,
    }];
    let done = qcm_agent::run(
        &mut robot,
        &binding,
        model,
        &scenario.goal,
        &agent_options(scenario, spec.world.dt_s),
        |r, entry| {
            trace.push(TracePoint {
                step: r.world.step_count(),
                gripper: r.world.gripper_centre(),
                entry,
            })
        },
    );
    // The reference is the simulator's task: the object to the green location.
    let reference = crate::bound::pick_and_place_tolerance(&spec.goal)
        .map(|tolerance| crate::pick_and_place_reference(&start, tolerance).steps);
    let (report, map) = report_of(scenario, done, robot.world.time_s(), reference);
    for point in &mut trace {
        point.entry = point.entry.and_then(|i| map.get(i).copied());
    }
    Ok(Run {
        report,
        trace,
        start: Some(start),
        end: Some(robot.world),
    })
}

/// Starts a scenario's world process in the scenario file's folder.
pub(crate) fn start_process(
    scenario: &Scenario,
    process: &ProcessSpec,
) -> Result<ProcessWorld, ScenarioError> {
    let dir = scenario.file.path.parent().unwrap_or(Path::new("."));
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    ProcessWorld::start(&process.command, dir, process.timeout_s)
        .map_err(|e| scenario.invalid("process.command", &e.to_string()))
}

/// The closed loop in a world in another process.
fn run_process(scenario: &Scenario, process: &ProcessSpec) -> Result<Run, ScenarioError> {
    let mut world = start_process(scenario, process)?;
    run_other(scenario, &mut world, |w| match w.error() {
        Some(error) => Err(scenario.invalid("process", &error.to_string())),
        None => Ok(()),
    })
}

/// The closed loop in the tank world.
fn run_tank(scenario: &Scenario, tank: &TankSpec) -> Result<Run, ScenarioError> {
    let mut world = Tank::new(tank.params, tank.setup).map_err(|source| {
        let field = match &source {
            TankError::NotPositive { field, .. }
            | TankError::NotFinite { field, .. }
            | TankError::OutsideTank { field, .. } => *field,
            _ => "tank",
        };
        scenario.invalid(field, &source.to_string())
    })?;
    run_other(scenario, &mut world, |_| Ok(()))
}

/// The closed loop in the swing world.
fn run_swing(scenario: &Scenario, swing: &SwingSpec) -> Result<Run, ScenarioError> {
    let mut world = swing_world(scenario, swing)?;
    run_other(scenario, &mut world, |_| Ok(()))
}

/// The swing world of a scenario, or an error at the field it is about.
pub(crate) fn swing_world(scenario: &Scenario, swing: &SwingSpec) -> Result<Swing, ScenarioError> {
    Swing::new(swing.params, swing.setup).map_err(|source| {
        let field = match &source {
            SwingError::NotPositive { field, .. }
            | SwingError::NotFinite { field, .. }
            | SwingError::OffTrack { field, .. } => *field,
            _ => "swing",
        };
        scenario.invalid(field, &source.to_string())
    })
}

/// The closed loop in a world other than the robot's, and its report (no drawing, no
/// reference); `after` checks the world once the loop is done.
fn run_other<W: qcm_world::World>(
    scenario: &Scenario,
    world: &mut W,
    after: impl FnOnce(&W) -> Result<(), ScenarioError>,
) -> Result<Run, ScenarioError> {
    let model = &scenario.model;
    let binding =
        Binding::new(model, world).map_err(|e| scenario.invalid("model", &e.to_string()))?;
    let step_s = world.step_s();
    let done = qcm_agent::run(
        world,
        &binding,
        model,
        &scenario.goal,
        &agent_options(scenario, step_s),
        |_, _| {},
    );
    after(world)?;
    let sim_seconds = done.steps as f64 * step_s;
    let (report, _) = report_of(scenario, done, sim_seconds, None);
    Ok(Run {
        report,
        trace: Vec::new(),
        start: None,
        end: None,
    })
}

/// The scenario field a simulator error is about, to point at it.
pub(crate) fn sim_error_field(error: &SimError) -> &'static str {
    match error {
        SimError::NotPositive { field, .. }
        | SimError::NotFinite { field, .. }
        | SimError::NotNonNegative { field, .. }
        | SimError::NotFraction { field, .. }
        | SimError::OutsideArena { field, .. } => field,
        SimError::WallTooThick { .. } => "wall_thickness_m",
        SimError::RobotOverlapsWall { .. } => "robot",
        SimError::ObjectInsideWall { .. } => "object",
        _ => "layout",
    }
}
