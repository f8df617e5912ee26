//! Contextual qualitative causal models: the variables of a world, the qualitative functions
//! between them, and the operating regions where each truth table holds.
//!
//! This crate sits between the algebra and the crates that produce models (learners) or consume
//! them (planners). It loads models from RON files and validates them, reporting every problem with
//! the file, line and column, and the line itself with carets under the problem
//! ([`ModelErrors::render`]; [`source`] is the locator and renderer, which the scenario loader
//! uses too); it exports the causal graph as Graphviz DOT.
//! It deliberately knows nothing of robots, simulators or planning: a model is data.
//!
//! Every state variable `x` and discrete variable `x` has an implicit change variable `d_x`. A
//! relation whose target is `d_x` is dynamic (the world integrates it); one whose target is a
//! state or discrete variable is instantaneous, and instantaneous relations must not form a cycle.
//!
//! ```
//! let source = r#"(
//!     name: "one_dimensional",
//!     actions: [(name: "push")],
//!     states: [(name: "x", min: -1.0, max: 1.0)],
//!     relations: [(
//!         target: "d_x",
//!         parents: ["push"],
//!         regions: [
//!             (when: [("x", In(-1.0, 0.0))], table: {"-": "-", "0": "0", "+": "+"}),
//!             (when: [("x", In(0.0, 1.0))], table: {"-": "+", "0": "0", "+": "-"}),
//!         ],
//!     )],
//! )"#;
//! let model = qcm_model::load_str(source, "inline.ron").unwrap();
//! let d_x = model.id("d_x").unwrap();
//! assert!(model.relation_for(d_x).unwrap().is_contextual());
//!
//! let broken = source.replace("In(0.0, 1.0)", "In(0.5, 1.0)");
//! let errors = qcm_model::load_str(&broken, "inline.ron").unwrap_err();
//! assert_eq!(
//!     errors.to_string(),
//!     "inline.ron:6:17: operating regions of `d_x` leave a gap where x in (0, 0.5) (add a region or an `otherwise` table)"
//! );
//! ```

mod diff;
mod dot;
mod error;
mod load;
mod locate;
mod model;
pub mod source;
pub mod spec;
mod validate;

pub use diff::{LandmarkMatch, ModelDiff, diff};
pub use error::{Location, ModelError, ModelErrorKind, ModelErrors};
pub use load::{load_file, load_str, locate_declaration, parse_spec};
pub use model::{
    Landmark, Model, Rate, Region, RegionIdx, RelId, Relation, VarId, VarKind, Variable, wrap_deg,
};
pub use validate::UNKNOWN;
