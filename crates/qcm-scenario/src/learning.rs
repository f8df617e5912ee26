//! Learning from files: read a trace and its schema, learn, write the model and a readable
//! report; compare two model files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use qcm_learn::{LearnOptions, Learned};
use qcm_model::spec::ModelSpec;
use qcm_model::{Model, ModelDiff};

use crate::error::ScenarioError;
use crate::explore::Exploration;

/// The schema file that goes with a trace: `trace.csv` -> `trace.schema.ron`.
pub fn schema_path_for(trace: &Path) -> PathBuf {
    trace.with_extension("schema.ron")
}

/// A model spec as RON, the format `qcm_model::load_file` reads.
pub fn model_ron(spec: &ModelSpec) -> String {
    let config = ron::ser::PrettyConfig::new()
        .struct_names(false)
        .depth_limit(6);
    ron::ser::to_string_pretty(spec, config)
        .unwrap_or_else(|e| format!("// model could not be written: {e}\n"))
}

/// An exploration's files, ready to be written side by side.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExplorationFiles {
    /// The trace as CSV.
    pub trace_csv: String,
    /// The schema as RON: the scenario's model with its relations removed.
    pub schema_ron: String,
}

/// The trace as CSV and the schema as RON, ready to be written side by side.
pub fn exploration_files(exploration: &Exploration) -> ExplorationFiles {
    let header = "// What the columns of the trace beside this file are: a model with its relations removed.\n";
    ExplorationFiles {
        trace_csv: exploration.trace.to_csv(),
        schema_ron: format!("{header}{}", model_ron(&exploration.schema)),
    }
}

/// Reads a trace and its schema and learns a model.
pub fn learn_files(
    trace: &Path,
    schema: &Path,
    options: &LearnOptions,
) -> Result<Learned, ScenarioError> {
    let schema_text = std::fs::read_to_string(schema).map_err(|e| ScenarioError::Io {
        file: schema.to_path_buf(),
        message: e.to_string(),
    })?;
    let spec = qcm_model::parse_spec(&schema_text, schema)?;
    // The schema's relations are ignored; only when its variables are bad do the file's own
    // positioned errors come into it.
    let schema_model = match Model::from_spec(&spec.without_relations()) {
        Ok(model) => model,
        Err(unpositioned) => {
            return Err(qcm_model::load_str(&schema_text, schema)
                .err()
                .unwrap_or(unpositioned)
                .into());
        }
    };
    let trace_text = std::fs::read_to_string(trace).map_err(|e| ScenarioError::Io {
        file: trace.to_path_buf(),
        message: e.to_string(),
    })?;
    let trace = qcm_learn::read_trace_for(&schema_model, &trace_text, trace)?;
    qcm_learn::learn(&spec, &trace, options).map_err(|e| ScenarioError::Learn(e.to_string()))
}

/// The learning report: per relation, its parents, contexts, regions and row quality.
pub fn learn_report(learned: &Learned) -> String {
    let mut out = format!(
        "learned from {} samples in {} episodes\n",
        learned.n_samples, learned.n_episodes
    );
    for (r, spec) in learned.relations.iter().zip(&learned.spec.relations) {
        let _ = write!(
            out,
            "  {:<20} parents [{}]  contexts [{}]  {} region(s)",
            r.target,
            r.parents.join(", "),
            r.contexts.join(", "),
            r.n_regions
        );
        if r.n_unknown_rows > 0 || r.n_ambiguous_rows > 0 {
            let _ = write!(
                out,
                "  ({} unknown, {} ambiguous rows)",
                r.n_unknown_rows, r.n_ambiguous_rows
            );
        }
        out.push('\n');
        for l in &spec.landmarks {
            let _ = writeln!(out, "      landmark {} = {} +- {}", l.var, l.value, l.error);
        }
    }
    out
}

/// Loads two model files and compares them.
pub fn diff_files(a: &Path, b: &Path) -> Result<ModelDiff, ScenarioError> {
    let (ma, mb): (Model, Model) = (qcm_model::load_file(a)?, qcm_model::load_file(b)?);
    Ok(qcm_model::diff(&ma, &mb))
}
