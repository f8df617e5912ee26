//! Typed errors of model loading and validation, each with where in the file it was found.

use std::fmt;
use std::path::PathBuf;

pub use crate::source::Location;
use crate::source::{Style, render};

/// One problem with a model, and where it is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ModelError {
    /// Where in the file; `None` for a model built in code with [`crate::Model::from_spec`].
    pub location: Option<Location>,
    /// What is wrong.
    pub kind: ModelErrorKind,
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(loc) = &self.location {
            write!(f, "{loc}: ")?;
        }
        write!(f, "{}", self.kind)
    }
}

impl ModelError {
    /// The `file:line:col: message` line, then the line of the file with carets under what it
    /// is about.
    pub fn render(&self, style: Style) -> String {
        render(&self.to_string(), self.location.as_ref(), style)
    }
}

/// Every problem found in one model; loading reports them all, not just the first.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ModelErrors(pub Vec<ModelError>);

impl fmt::Display for ModelErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (idx, error) in self.0.iter().enumerate() {
            if idx > 0 {
                writeln!(f)?;
            }
            write!(f, "{error}")?;
        }
        Ok(())
    }
}

impl ModelErrors {
    /// Every error rendered with its excerpt ([`ModelError::render`]), a blank line between two.
    pub fn render(&self, style: Style) -> String {
        self.0
            .iter()
            .map(|e| e.render(style))
            .collect::<Vec<_>>()
            .join("\n\n")
    }
}

/// What can be wrong with a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelErrorKind {
    /// The file could not be read.
    #[error("{}: cannot read the model file: {message}", file.display())]
    Io {
        /// The file as the caller named it.
        file: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// The text is not valid RON for a model (a typo, an unknown field, a wrong type).
    #[error("{message}")]
    Syntax {
        /// RON's message.
        message: String,
    },
    /// A name that no variable has.
    #[error("unknown variable `{name}` used as {role}")]
    UnknownVariable {
        /// The name as written.
        name: String,
        /// Where it was used: "a parent of d_x", "a context of d_x", ...
        role: String,
    },
    /// Two variables with one name (every state `x` also declares `d_x`).
    #[error("variable `{name}` is declared twice")]
    DuplicateVariable {
        /// The name.
        name: String,
    },
    /// An instance of a template that does not exist.
    #[error("unknown template `{name}`")]
    UnknownTemplate {
        /// The name as written.
        name: String,
    },
    /// An instance that gives no value for a template parameter.
    #[error("instance of template `{template}` gives no value for parameter `{param}`")]
    MissingArgument {
        /// The template.
        template: String,
        /// The parameter.
        param: String,
    },
    /// An instance that gives a value for a parameter the template does not have.
    #[error("template `{template}` has no parameter `{arg}`")]
    UnknownArgument {
        /// The template.
        template: String,
        /// The argument as written.
        arg: String,
    },
    /// A `{placeholder}` left after instantiation.
    #[error("`{text}` has a placeholder that no template parameter fills")]
    UnresolvedPlaceholder {
        /// The text after substitution.
        text: String,
    },
    /// A sign or sign set that cannot be read.
    #[error("`{text}` is not a sign set (use `+`, `0`, `-`, combinations such as `0+`, or `?`)")]
    BadSigns {
        /// The text as written.
        text: String,
    },
    /// A range with min above max, or a NaN bound.
    #[error("range of `{name}` is invalid: {reason}")]
    InvalidRange {
        /// The variable the range is on.
        name: String,
        /// Why.
        reason: String,
    },
    /// A truth-table row that cannot be read or is given twice.
    #[error("truth table of `{relation}`: {reason}")]
    BadRow {
        /// The relation's target.
        relation: String,
        /// Why.
        reason: String,
    },
    /// A truth-table row that uses a sign a parent cannot take.
    #[error(
        "truth table of `{relation}`: row `{row}` gives `{parent}` the sign {sign}, which it cannot take"
    )]
    RowOutsideDomain {
        /// The relation's target.
        relation: String,
        /// The row.
        row: String,
        /// The parent.
        parent: String,
        /// The sign.
        sign: char,
    },
    /// Truth-table rows that are not given.
    #[error("truth table of `{relation}` misses the rows {rows}")]
    MissingRows {
        /// The relation's target.
        relation: String,
        /// The missing rows, comma separated.
        rows: String,
    },
    /// A part of the context space that no operating region covers.
    #[error(
        "operating regions of `{relation}` leave a gap where {cell} (add a region or an `otherwise` table)"
    )]
    Gap {
        /// The relation's target.
        relation: String,
        /// The uncovered cell, rendered.
        cell: String,
    },
    /// A part of the context space that two operating regions cover.
    #[error("operating regions {first} and {second} of `{relation}` overlap where {cell}")]
    Overlap {
        /// The relation's target.
        relation: String,
        /// First region, from 1.
        first: usize,
        /// Second region, from 1.
        second: usize,
        /// The cell both cover, rendered.
        cell: String,
    },
    /// Parts of a large context space that no operating region covers.
    #[error(
        "operating regions of `{relation}` leave {n_cells} of {of} context cells uncovered (add regions or an `otherwise` table)"
    )]
    Uncovered {
        /// The relation's target.
        relation: String,
        /// Cells uncovered.
        n_cells: u128,
        /// Cells in all.
        of: u128,
    },
    /// Instantaneous relations that depend on each other in a loop.
    #[error("instantaneous relations form a cycle: {path}")]
    Cycle {
        /// The variables of the loop, `a -> b -> a`.
        path: String,
    },
    /// A relation whose target is an action variable.
    #[error("relation target `{name}` is an action; actions are set by the agent, not caused")]
    TargetIsAction {
        /// The name.
        name: String,
    },
    /// A parent listed twice.
    #[error("relation `{relation}` lists parent `{parent}` twice")]
    DuplicateParent {
        /// The relation's target.
        relation: String,
        /// The parent.
        parent: String,
    },
    /// More parents than a truth table may have.
    #[error("relation `{relation}` has {n_parents} parents; a truth table may have at most {max}")]
    TooManyParents {
        /// The relation's target.
        relation: String,
        /// Parents given.
        n_parents: usize,
        /// The limit.
        max: usize,
    },
    /// Two templates with one name.
    #[error("template `{name}` is declared twice")]
    DuplicateTemplate {
        /// The name.
        name: String,
    },
    /// A value that is both set by an instantaneous relation and integrated from its change.
    #[error(
        "`{name}` is the target of an instantaneous relation and its change `d_{name}` has a relation too; it can be determined only one way"
    )]
    DeterminedTwice {
        /// The variable.
        name: String,
    },
    /// Two relations for one target.
    #[error("`{name}` is the target of two relations")]
    DuplicateRelation {
        /// The target.
        name: String,
    },
    /// A context condition on a variable that has no current value (an action or a change).
    #[error("context variable `{name}` of `{relation}` must be a state or discrete variable")]
    ContextNotState {
        /// The context variable.
        name: String,
        /// The relation's target.
        relation: String,
    },
    /// A relation with neither regions nor an `otherwise` table.
    #[error("relation `{relation}` has no operating region")]
    NoRegion {
        /// The relation's target.
        relation: String,
    },
    /// A `bearing` that is not a state variable.
    #[error("bearing `{name}` of `{of}` must be a state variable")]
    BearingNotState {
        /// The bearing as written.
        name: String,
        /// The variable that declares it.
        of: String,
    },
    /// A `derivative` that is not another state variable.
    #[error("derivative `{name}` of `{of}` must be another state variable")]
    DerivativeNotState {
        /// The derivative as written.
        name: String,
        /// The variable that declares it.
        of: String,
    },
    /// A rate whose key is not a row of the relation's table, or whose value is not a finite
    /// number >= 0.
    #[error(
        "relation `{relation}` has a bad rate for row `{row}`: the key must be one sign per parent and `per_s` and `spread` finite numbers >= 0"
    )]
    InvalidRate {
        /// The relation's target.
        relation: String,
        /// The row as written.
        row: String,
    },
    /// A learned landmark whose value or uncertainty is not a finite number (the uncertainty
    /// also >= 0).
    #[error(
        "relation `{relation}` has a bad landmark on `{var}`: `value` must be a finite number and `error` a finite number >= 0"
    )]
    InvalidLandmark {
        /// The relation's target.
        relation: String,
        /// The landmark's variable.
        var: String,
    },
}
