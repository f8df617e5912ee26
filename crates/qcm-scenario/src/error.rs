//! Errors of loading a scenario: everything a user can get wrong in the files.

use std::path::PathBuf;

/// Bad input: the scenario cannot be run. Each variant names the file and, where it has one, the position.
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
    #[error("{}:{line}:{column}: {message}", file.display())]
    Syntax {
        /// The file.
        file: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// RON's message.
        message: String,
    },
    /// The model the scenario names has problems.
    #[error(transparent)]
    Model(#[from] qcm_model::ModelErrors),
    /// A goal state that does not fit the model.
    #[error("{}:{line}:{column}: {reason}", file.display())]
    Goal {
        /// The scenario file.
        file: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// What is wrong.
        reason: qcm_plan::GoalError,
    },
    /// A variable of the model that the simulator does not observe.
    #[error("{}:{line}:{column}: model variable `{name}` is not observed by the simulator (it observes {observed})", file.display())]
    Unobserved {
        /// The model file.
        file: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// The variable.
        name: String,
        /// What the simulator observes, comma separated.
        observed: String,
    },
    /// A control option that names no action of the model.
    #[error("{}:{line}:{column}: control action `{name}` is not an action of the model", file.display())]
    UnknownAction {
        /// The scenario file.
        file: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// The name.
        name: String,
    },
    /// A scenario value out of its range (a step budget of zero, a negative tolerance).
    #[error("{}:{line}:{column}: {message}", file.display())]
    Invalid {
        /// The scenario file.
        file: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The world's sizes or layout are impossible.
    #[error("{}:{line}:{column}: {reason}", file.display())]
    World {
        /// The scenario file.
        file: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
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
    #[error("{}:{line}:{column}: cannot read the model file {}: {message}", file.display(), model.display())]
    ModelFile {
        /// The scenario file.
        file: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// The model path, resolved against the scenario's folder.
        model: PathBuf,
        /// The operating system's message.
        message: String,
    },
}

impl From<qcm_learn::TraceError> for ScenarioError {
    fn from(e: qcm_learn::TraceError) -> Self {
        ScenarioError::Trace(e)
    }
}
