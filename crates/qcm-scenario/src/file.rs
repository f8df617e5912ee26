//! The scenario file: which model, which world layout, which goal, which control options.

use std::path::{Path, PathBuf};

use qcm_drive::Persistence;
use qcm_model::source::{Location, RonText, Span};
use qcm_sim::{Layout, WorldParams};
use qcm_swing::{SwingParams, SwingSetup};
use qcm_tank::{TankParams, TankSetup};
use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;

/// A scenario as written in its RON file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// A short name for reports.
    pub name: String,
    /// What the scenario shows.
    #[serde(default)]
    pub doc: String,
    /// The world model, relative to the scenario file.
    pub model: String,
    /// The goal: goal states that should all hold.
    pub goal: Vec<GoalSpec>,
    /// Where things start in the robot's world (required unless the scenario has a `tank`).
    #[serde(default = "no_layout")]
    pub layout: Layout,
    /// The tank world instead of the robot's: its setup and parameters. A scenario with a tank
    /// has no `layout` and no `world`.
    #[serde(default)]
    pub tank: Option<TankSpec>,
    /// The swing world instead of the robot's (a cart in a valley, see `qcm_swing`): its setup
    /// and parameters. A scenario with a swing has no `layout` and no `world`.
    #[serde(default)]
    pub swing: Option<SwingSpec>,
    /// A world in another process instead of the robot's (see `qcm_process` for the protocol).
    /// A scenario with a process has no `layout` and no `world`.
    #[serde(default)]
    pub process: Option<ProcessSpec>,
    /// Sizes and speeds of the world; every field has a documented default.
    #[serde(default)]
    pub world: WorldParams,
    /// Control options.
    #[serde(default)]
    pub control: ControlSpec,
    /// Steps after which the run stops and fails (at 60 Hz, 3600 is one simulated minute).
    pub max_steps: u64,
}

/// The tank world of a scenario (see `qcm_tank`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Level and temperature at the start.
    pub setup: TankSetup,
    /// Sizes and rates; every field has a default.
    #[serde(default)]
    pub params: TankParams,
}

/// The swing world of a scenario (see `qcm_swing`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwingSpec {
    /// Position and velocity at the start.
    pub setup: SwingSetup,
    /// The track and its physics; every field has a default.
    #[serde(default)]
    pub params: SwingParams,
}

/// A world in another process.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessSpec {
    /// The program and its arguments, run in the scenario file's folder:
    /// `["python3", "../../examples/worlds/thermostat.py"]`.
    pub command: Vec<String>,
    /// Seconds to wait for each line of the process before it counts as hung (default 5).
    #[serde(default = "five_s")]
    pub timeout_s: f64,
}

fn five_s() -> f64 {
    5.0
}

/// The layout a scenario without one gets: never used, since only a tank scenario may leave
/// it out, and the loader says so otherwise.
fn no_layout() -> Layout {
    Layout {
        robot: qcm_sim::math::Vec2::new(f64::NAN, f64::NAN),
        heading_deg: 0.0,
        object: qcm_sim::math::Vec2::new(f64::NAN, f64::NAN),
        green: qcm_sim::math::Vec2::new(f64::NAN, f64::NAN),
        button: qcm_sim::math::Vec2::new(f64::NAN, f64::NAN),
        wall_open: false,
    }
}

/// One goal state, in the paper's names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum GoalSpec {
    /// Within `tolerance` of `target`: `ApproxGoal(var: "dist_obj_green", target: 0.0, tolerance: 0.02)`.
    ApproxGoal {
        /// The variable.
        var: String,
        /// The value to reach.
        target: f64,
        /// How close counts as reached.
        tolerance: f64,
    },
    /// Inside `[min, max]`: `RangedGoal(var: "or_obj", min: -90.0, max: 90.0)`.
    RangedGoal {
        /// The variable.
        var: String,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// A sign: `DesiredSignGoal(var: "wall_there", sign: "0")`.
    DesiredSignGoal {
        /// The variable.
        var: String,
        /// `+`, `0` or `-`.
        sign: String,
    },
}

impl GoalSpec {
    /// The variable the goal is on.
    pub fn var(&self) -> &str {
        match self {
            GoalSpec::ApproxGoal { var, .. }
            | GoalSpec::RangedGoal { var, .. }
            | GoalSpec::DesiredSignGoal { var, .. } => var,
        }
    }
}

/// How the controller chooses and what the planner adds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlSpec {
    /// The action variable the drive skill executes (default `drive`).
    pub action: String,
    /// When the previous action is kept (default `SameSubgoal`).
    pub persistence: Persistence,
    /// The paper's anti-orbit rule: face a target to within this many degrees before
    /// approaching it. `None` (the default) leaves the orbit to `reach`; when set, it replaces
    /// `reach`.
    pub anti_orbit_deg: Option<f64>,
    /// The principled answer to the orbit problem (default `true`): before approaching a
    /// distance, face its bearing closely enough that driving straight on reaches the target
    /// (see `qcm_plan::PlanOptions::reach`). With `reach: false` and no `anti_orbit_deg`, the
    /// robot approaches at whatever bearing it has, and may orbit as in the paper.
    pub reach: bool,
    /// A deadband for the reach rule, in degrees: it never asks to face a bearing more finely
    /// than this (default 0: as finely as one control step can turn). With noisy bearings, about
    /// twice the noise's standard deviation keeps the robot from correcting on noise.
    pub face_floor_deg: f64,
    /// Revising the model as it runs (default 2): a change of a discrete value that an action
    /// brought about where the model's row says it cannot, seen this many times at the same
    /// place, lets that row give it there, near where it was last seen (see
    /// `qcm_agent::AgentOptions::revise_after`); 0 never revises.
    pub revise_after: u32,
    /// Holding on against turning to and fro (default 40 steps): once the action's sign has
    /// reversed at every one of six steps in a row, it is kept for this many steps, as long as
    /// the plan asks for one (see `qcm_agent::AgentOptions::chatter_hold`); 0 never holds.
    pub chatter_hold: u32,
}

impl Default for ControlSpec {
    fn default() -> Self {
        ControlSpec {
            action: "drive".to_owned(),
            persistence: Persistence::default(),
            anti_orbit_deg: None,
            reach: true,
            face_floor_deg: 0.0,
            revise_after: 2,
            chatter_hold: 40,
        }
    }
}

/// A scenario file read and parsed, with its text kept for positioning later errors.
#[derive(Debug, Clone)]
pub struct ScenarioFile {
    /// The file as named by the caller.
    pub path: PathBuf,
    /// Its text.
    pub source: String,
    /// Its content.
    pub spec: ScenarioSpec,
}

impl ScenarioFile {
    /// Reads and parses a scenario file.
    pub fn read(path: impl AsRef<Path>) -> Result<ScenarioFile, ScenarioError> {
        let path = path.as_ref().to_path_buf();
        let source = std::fs::read_to_string(&path).map_err(|e| ScenarioError::Io {
            file: path.clone(),
            message: e.to_string(),
        })?;
        ScenarioFile::parse(path, source)
    }

    /// Parses scenario text; `path` names it in errors and anchors the relative model path.
    pub fn parse(path: PathBuf, source: String) -> Result<ScenarioFile, ScenarioError> {
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        let spec =
            options
                .from_str::<ScenarioSpec>(&source)
                .map_err(|e| ScenarioError::Syntax {
                    at: Location::of_ron_error(&path, &source, &e).into(),
                    message: e.code.to_string(),
                })?;
        let file = ScenarioFile { path, source, spec };
        let misfit = |field: &str, message: &str| file.invalid(field, message);
        let others = [
            ("tank", file.spec.tank.is_some()),
            ("swing", file.spec.swing.is_some()),
            ("process", file.spec.process.is_some()),
        ];
        let written: Vec<&str> = others.iter().filter(|(_, w)| *w).map(|(k, _)| *k).collect();
        let other_world = written.first().copied();
        match (other_world, file.is_written("layout")) {
            _ if written.len() > 1 => {
                return Err(misfit(
                    written[1],
                    "a scenario has one of `tank`, `swing` and `process`, not two",
                ));
            }
            (None, false) => {
                return Err(misfit(
                    "name",
                    "the scenario has neither a `layout` (the robot's world) nor a `tank`, a `swing` or a `process`",
                ));
            }
            (Some(kind), true) => {
                return Err(misfit(
                    "layout",
                    &format!(
                        "a scenario with a `{kind}` has no `layout` (that is the robot's world)"
                    ),
                ));
            }
            (Some(kind), false) if file.is_written("world") => {
                return Err(misfit(
                    "world",
                    &format!("a scenario with a `{kind}` has no `world` (that is the robot's)"),
                ));
            }
            _ => {}
        }
        Ok(file)
    }

    /// The model file's path, resolved against the scenario's folder.
    pub fn model_path(&self) -> PathBuf {
        self.path
            .parent()
            .unwrap_or(Path::new("."))
            .join(&self.spec.model)
    }

    /// Where the field at `path` is written (`"control.anti_orbit_deg"`, `"goal"`): its value
    /// when that fits on one line, else its name. Each part of the path is looked for inside the
    /// value of the one before, at any depth, in file order; a field that is not written (a
    /// default) is shown by the nearest part of its path that is, or by the file's opening
    /// bracket.
    pub fn locate(&self, path: &str) -> Location {
        let ron = RonText::new(&self.source);
        let span = self.field_span(&ron, path).unwrap_or_else(|| ron.start());
        self.location(span)
    }

    /// Whether every part of the field path is written in the file (not left to its default).
    pub fn is_written(&self, path: &str) -> bool {
        self.field(&RonText::new(&self.source), path).is_some()
    }

    /// Where the string `"text"` is written inside the field at `path`, or the field when it is
    /// not (a name given by default).
    pub fn locate_string(&self, path: &str, text: &str) -> Location {
        let ron = RonText::new(&self.source);
        let within = self
            .field(&ron, path)
            .map_or_else(|| ron.all(), |f| f.value);
        match ron.string(within, text) {
            Some(span) => self.location(span),
            None => self.locate(path),
        }
    }

    /// Where `field` of the goal state `goal_idx` (from 0) is written: its value (the name of
    /// the variable for `var`), or the goal state when the field is not written.
    pub fn locate_goal(&self, goal_idx: usize, field: &str) -> Location {
        let ron = RonText::new(&self.source);
        let item = self
            .field(&ron, "goal")
            .and_then(|goal| ron.item(goal.value, goal_idx));
        let Some(item) = item else {
            return self.locate("goal");
        };
        let span = ron
            .field(item.clone(), field)
            .map_or(item, |f| f.shown(&self.source));
        self.location(span)
    }

    /// An error about the value of the field at `path`, at the field's position.
    pub(crate) fn invalid(&self, path: &str, message: &str) -> ScenarioError {
        ScenarioError::Invalid {
            at: self.locate(path).into(),
            message: message.to_owned(),
        }
    }

    fn location(&self, span: Span) -> Location {
        Location::new(&self.path, &self.source, span)
    }

    /// The field at `path`, if every part of it is written.
    fn field(&self, ron: &RonText<'_>, path: &str) -> Option<qcm_model::source::Field> {
        path.split('.')
            .try_fold(None, |within: Option<qcm_model::source::Field>, part| {
                let span = within.map_or_else(|| ron.all(), |f| f.value);
                ron.field(span, part).map(Some)
            })
            .flatten()
    }

    /// What to show for the field at `path`: the field, or the nearest written part of its path.
    fn field_span(&self, ron: &RonText<'_>, path: &str) -> Option<Span> {
        let parts: Vec<&str> = path.split('.').collect();
        (1..=parts.len())
            .rev()
            .find_map(|n| self.field(ron, &parts[..n].join(".")))
            .map(|f| f.shown(&self.source))
    }
}
