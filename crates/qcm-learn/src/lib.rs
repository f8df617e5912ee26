//! Learning contextual qualitative causal models from exploration traces (the paper's section 4).
//!
//! From a trace (rows of actions and observed values, cut into episodes), the learner takes the
//! sign of every variable's change from one step to the next (with a deadband), and for each such
//! change finds:
//!
//! - the actions it depends on (the parents of a qualitative-deterministic function);
//! - where that function is not the same across the state space, the context: which variables
//!   and which landmarks split the samples into operating regions with deterministic truth
//!   tables ([`tree`]). A cut is kept only when it pays for itself in description length (an
//!   MDL criterion in the manner of Fayyad & Irani), so the model has the fewest context
//!   variables and regions the data support; each landmark sits where the behaviour changes,
//!   with its uncertainty;
//! - for every truth-table row, its support and purity; rows never observed are `unknown`, and
//!   rows with more contradicting samples than the noise share allows are ambiguous.
//!
//! Samples that repeat the one before (the world holding the agent still) count once, and a
//! quantity's relation leaves out the steps where an event happened (a discrete variable
//! changed): what the values do then is the event's doing, not the actions'.
//!
//! A state whose change per second is another state's value (a position and its velocity)
//! declares it as its `derivative` ([`derivative`]), so that a planner can reason over the pair's
//! momentum.
//!
//! The output is a [`qcm_model::spec::ModelSpec`] in the same format the planner reads. The
//! learner is generic: it knows nothing of robots or of any simulator; what the variables are
//! comes from the schema, a model file whose relations it replaces.
//!
//! ```
//! use qcm_learn::{learn, LearnOptions, Trace};
//! // x moves with the push below 0 and against it above 0.
//! let schema = qcm_model::parse_spec(
//!     r#"(name: "flip", actions: [(name: "push")], states: [(name: "x", min: -1.0, max: 1.0)])"#,
//!     "flip.ron".as_ref(),
//! ).unwrap();
//! let mut trace = Trace::new(vec!["push".into(), "x".into()]);
//! for k in 0..40 {
//!     let x = -0.95 + 0.05 * f64::from(k);
//!     let push = [1.0, -1.0, 0.0][k as usize % 3];
//!     let step = if x < 0.0 { 0.01 * push } else { -0.01 * push };
//!     trace.start_episode();
//!     trace.push(vec![push, x]);
//!     trace.push(vec![push, x + step]);
//! }
//! let learned = learn(&schema, &trace, &LearnOptions::default()).unwrap();
//! let landmark = &learned.spec.relations[0].landmarks[0];
//! assert!((landmark.value - 0.0).abs() <= landmark.error + 1e-9);
//! assert!(qcm_model::Model::from_spec(&learned.spec).is_ok());
//! ```

pub mod derivative;
mod learn;
mod samples;
mod trace;
pub mod tree;

pub use learn::{LearnOptions, Learned, RelationReport, learn};
pub use samples::{Samples, samples};
pub use trace::{ColumnKind, Trace, TraceError, TraceErrorKind, TracePosition, read_trace};

/// What can stop learning.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LearnError {
    /// The schema is not a valid model skeleton.
    #[error("{0}")]
    Schema(qcm_model::ModelErrors),
    /// A schema variable without a trace column.
    #[error("the trace has no column for the schema's variable `{name}`")]
    MissingColumn {
        /// The variable.
        name: String,
    },
    /// The trace itself is bad.
    #[error("{0}")]
    Trace(#[from] TraceError),
    /// An option out of its range.
    #[error("learner option `{name}` is {value}: it must be {must}")]
    BadOption {
        /// The option's field in [`LearnOptions`].
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        must: &'static str,
    },
}

/// Reads a trace for a schema: every action, state and discrete variable must have a column.
pub fn read_trace_for(
    schema: &qcm_model::Model,
    text: &str,
    file: &std::path::Path,
) -> Result<Trace, TraceError> {
    let kind_of = |name: &str| {
        schema.id(name).and_then(|id| match schema.var(id).kind {
            qcm_model::VarKind::Action => Some(ColumnKind::Action),
            qcm_model::VarKind::State | qcm_model::VarKind::Discrete => Some(ColumnKind::Value),
            qcm_model::VarKind::Change { .. } => None,
        })
    };
    let required: Vec<&str> = schema
        .actions()
        .chain(schema.observed())
        .map(|id| schema.name(id))
        .collect();
    read_trace(text, file, kind_of, &required)
}
