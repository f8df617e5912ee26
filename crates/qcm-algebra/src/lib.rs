//! Qualitative algebra: the signs, truth tables, landmarks and operating regions that qualitative causal models are built from.
//!
//! A qualitative model describes a causal influence only by its direction: PLUS, MINUS or ZERO.
//! This crate holds that algebra and nothing else: it knows no variables by name, no model files, no robots.
//! Everything here is pure and total: no I/O, and nothing panics on data; constructors that can be
//! given bad values return an [`AlgebraError`].
//!
//! - [`Sign`] and [`SignSet`]: the three signs, and sets of them for ambiguity (`?` is any sign),
//!   with qualitative negation, addition and multiplication.
//! - [`SignTuples`]: tuples of signs numbered in base 3, the one numbering of a table's rows and
//!   a trace's action tuples.
//! - [`TruthTable`]: a ternary truth table from the signs of any number of parents to a sign set,
//!   with evaluation and inversion (every parent sign tuple that yields a desired sign).
//! - [`Interval`] and landmarks: closed ranges of a continuous variable, bounded by landmark values.
//! - [`Condition`], [`OperatingRegion`] and [`check_partition`]: the part of the state space where
//!   one truth table holds, and the check that a set of regions covers a space exactly once.
//!
//! ```
//! use qcm_algebra::{Sign, SignSet, TruthTable};
//!
//! // d(dist) as a function of Drive while the object is in front: forward (0) brings it closer.
//! let mut table = TruthTable::new(1).unwrap();
//! table.set(&[Sign::Zero], SignSet::from(Sign::Minus)).unwrap();
//! table.set(&[Sign::Minus], SignSet::from(Sign::Zero)).unwrap();
//! table.set(&[Sign::Plus], SignSet::from(Sign::Zero)).unwrap();
//! assert_eq!(table.inverse(Sign::Minus), vec![vec![Sign::Zero]]);
//! assert_eq!(Sign::Plus + Sign::Minus, SignSet::ANY);
//! ```

mod partition;
mod region;
mod sign;
mod table;
mod tuple;

pub use partition::{CellValue, Domain, PartitionProblem, cell_point, check_partition};
pub use region::{Condition, Interval, OperatingRegion};
pub use sign::{ParseSignError, Sign, SignSet};
pub use table::TruthTable;
pub use tuple::SignTuples;

/// What can go wrong when building algebra values from data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AlgebraError {
    /// An interval whose minimum is above its maximum.
    #[error("range has min {min} > max {max}")]
    MinAboveMax {
        /// The lower bound given.
        min: f64,
        /// The upper bound given.
        max: f64,
    },
    /// An interval bound that is not a number.
    #[error("range bound is not a number")]
    NanBound,
    /// A truth-table row with the wrong number of parent signs.
    #[error("truth-table row `{row}` has {found} parent signs, the table has {expected} parents")]
    Arity {
        /// The row as written.
        row: String,
        /// The number of parents of the table.
        expected: usize,
        /// The number of signs in the row.
        found: usize,
    },
    /// The same truth-table row given twice.
    #[error("truth-table row `{row}` is given twice")]
    DuplicateRow {
        /// The row as written.
        row: String,
    },
    /// A table with more parents than [`TruthTable::MAX_PARENTS`].
    #[error("a truth table over {n_parents} parents is too large (at most {max})")]
    TooManyParents {
        /// Parents asked for.
        n_parents: usize,
        /// The limit.
        max: usize,
    },
    /// A truth-table row whose output is the empty set of signs.
    #[error("truth-table row `{row}` yields no sign")]
    EmptyOutput {
        /// The row as written.
        row: String,
    },
}
