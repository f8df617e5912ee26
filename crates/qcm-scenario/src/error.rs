//! Errors of loading a scenario: everything a user can get wrong in the files.

use std::path::PathBuf;

pub use qcm_model::source::Style;
use qcm_model::source::{Location, render};

/// Bad input: the scenario cannot be run. Each variant names the file and, where it has one,
/// the position (`file:line:col`), found by the same token-aware locator as the model's.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A file could not be read.
    #[error("{}: cannot read: {message}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// The scenario file is not valid RON for a scenario.
    #[error("{at}: {message}")]
    Syntax {
        /// Where RON says.
        at: Box<Location>,
        /// RON's message.
        message: String,
    },
    /// The model the scenario names has problems.
    #[error(transparent)]
    Model(#[from] qcm_model::ModelErrors),
    /// A goal state that does not fit the model.
    #[error("{at}: {reason}")]
    Goal {
        /// The goal state's field in the scenario file.
        at: Box<Location>,
        /// What is wrong.
        reason: qcm_plan::GoalError,
    },
    /// A variable of the model that the simulator does not observe.
    #[error("{}: model variable `{name}` is not observed by the simulator (it observes {observed})", at.as_ref().map_or_else(|| model.display().to_string(), ToString::to_string))]
    Unobserved {
        /// The model file.
        model: PathBuf,
        /// Where the model declares the variable, when its text is known.
        at: Option<Box<Location>>,
        /// The variable.
        name: String,
        /// What the simulator observes, comma separated.
        observed: String,
    },
    /// A control option that names no action of the model.
    #[error("{at}: control action `{name}` is not an action of the model")]
    UnknownAction {
        /// The name in the scenario file.
        at: Box<Location>,
        /// The name.
        name: String,
    },
    /// A scenario value out of its range (a step budget of zero, a negative tolerance).
    #[error("{at}: {message}")]
    Invalid {
        /// The field in the scenario file.
        at: Box<Location>,
        /// What is wrong.
        message: String,
    },
    /// The world's sizes or layout are impossible.
    #[error("{at}: {reason}")]
    World {
        /// The field in the scenario file.
        at: Box<Location>,
        /// What is wrong.
        reason: qcm_sim::SimError,
    },
    /// A trace file is bad (the error names the file, the row and the column).
    #[error(transparent)]
    Trace(qcm_learn::TraceError),
    /// Learning could not run.
    #[error("{0}")]
    Learn(String),
    /// The model file the scenario names cannot be read.
    #[error("{at}: cannot read the model file {}: {message}", model.display())]
    ModelFile {
        /// The model's name in the scenario file.
        at: Box<Location>,
        /// The model path, resolved against the scenario's folder.
        model: PathBuf,
        /// The operating system's message.
        message: String,
    },
}

impl ScenarioError {
    /// Where in which file the problem is, for an error about one place (a model's errors
    /// each have their own).
    pub fn location(&self) -> Option<&Location> {
        match self {
            ScenarioError::Syntax { at, .. }
            | ScenarioError::Goal { at, .. }
            | ScenarioError::UnknownAction { at, .. }
            | ScenarioError::Invalid { at, .. }
            | ScenarioError::World { at, .. }
            | ScenarioError::ModelFile { at, .. } => Some(at),
            ScenarioError::Unobserved { at, .. } => at.as_deref(),
            ScenarioError::Trace(e) => Some(&e.position.at),
            _ => None,
        }
    }

    /// The `file:line:col: message` line of every problem, each followed by the line of its
    /// file with carets under what it is about (see [`qcm_model::source`]).
    pub fn render(&self, style: Style) -> String {
        match self {
            ScenarioError::Model(errors) => errors.render(style),
            other => render(&other.to_string(), other.location(), style),
        }
    }
}

impl From<qcm_learn::TraceError> for ScenarioError {
    fn from(e: qcm_learn::TraceError) -> Self {
        ScenarioError::Trace(e)
    }
}
