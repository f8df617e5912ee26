//! Ternary truth tables: the qualitative function from the signs of a variable's parents to its sign.

use crate::{AlgebraError, Sign, SignSet, SignTuples};

/// A qualitative function `Q(v) = QF(Q(Pa(v)))` as a ternary truth table.
///
/// Each row maps one tuple of parent signs to the set of signs the variable can take there.
/// A singleton output is qualitatively deterministic; a larger set is ambiguous; a row that was
/// never given is unknown ([`TruthTable::eval`] returns `None`), which is not the same as `?`.
/// A table with no parents has the single row `()`: a constant sign.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TruthTable {
    n_parents: usize,
    /// One entry per parent sign tuple, numbered as [`SignTuples`] numbers them.
    rows: Vec<Option<SignSet>>,
}

impl TruthTable {
    /// An empty table over `n_parents` parents: every row unknown.
    ///
    /// Tables are dense (3^n rows), which is what qualitative functions of a handful of parents
    /// need; more than [`TruthTable::MAX_PARENTS`] parents is an error, not an allocation.
    pub fn new(n_parents: usize) -> Result<TruthTable, AlgebraError> {
        if n_parents > TruthTable::MAX_PARENTS {
            return Err(AlgebraError::TooManyParents {
                n_parents,
                max: TruthTable::MAX_PARENTS,
            });
        }
        Ok(TruthTable {
            n_parents,
            rows: vec![None; SignTuples::new(n_parents).count()],
        })
    }

    /// The most parents a table may have (3^10 = 59049 rows).
    pub const MAX_PARENTS: usize = 10;

    /// The number of parents.
    pub fn n_parents(&self) -> usize {
        self.n_parents
    }

    fn index(&self, row: &[Sign]) -> Option<usize> {
        SignTuples::new(self.n_parents).index(row)
    }

    fn row_at(&self, idx: usize) -> Vec<Sign> {
        SignTuples::new(self.n_parents).tuple(idx)
    }

    /// Gives the output of one row; a row may be given only once.
    pub fn set(&mut self, row: &[Sign], output: SignSet) -> Result<(), AlgebraError> {
        let text = Sign::format_row(row);
        let idx = self.index(row).ok_or(AlgebraError::Arity {
            row: text.clone(),
            expected: self.n_parents,
            found: row.len(),
        })?;
        if output.is_empty() {
            return Err(AlgebraError::EmptyOutput { row: text });
        }
        match self.rows[idx] {
            Some(_) => Err(AlgebraError::DuplicateRow { row: text }),
            None => {
                self.rows[idx] = Some(output);
                Ok(())
            }
        }
    }

    /// Lets a declared row also give `sign` (a revision: it was seen to). Returns whether the
    /// row changed; an undeclared row or a wrong arity changes nothing.
    pub fn widen(&mut self, row: &[Sign], sign: Sign) -> bool {
        let Some(idx) = self.index(row) else {
            return false;
        };
        match self.rows[idx] {
            Some(out) if !out.contains(sign) => {
                self.rows[idx] = Some(out.with(sign));
                true
            }
            _ => false,
        }
    }

    /// The signs the variable can take for these parent signs; `None` when the row is unknown
    /// or the tuple has the wrong length.
    pub fn eval(&self, row: &[Sign]) -> Option<SignSet> {
        self.index(row).and_then(|idx| self.rows[idx])
    }

    /// Every parent sign tuple whose output is exactly `desired`: the rows a planner can rely on
    /// to produce that sign (the paper's Qinverse). Ordered by parent signs, `-` before `0` before `+`.
    pub fn inverse(&self, desired: Sign) -> Vec<Vec<Sign>> {
        self.rows_where(|out| out.single() == Some(desired))
    }

    /// Every parent sign tuple whose output may be `desired` (deterministically or not).
    pub fn possible(&self, desired: Sign) -> Vec<Vec<Sign>> {
        self.rows_where(|out| out.contains(desired))
    }

    /// Whether some row yields exactly `desired`.
    pub fn can_yield(&self, desired: Sign) -> bool {
        self.rows
            .iter()
            .flatten()
            .any(|out| out.single() == Some(desired))
    }

    fn rows_where(&self, keep: impl Fn(SignSet) -> bool) -> Vec<Vec<Sign>> {
        (0..self.rows.len())
            .filter(|&idx| self.rows[idx].is_some_and(&keep))
            .map(|idx| self.row_at(idx))
            .collect()
    }

    /// The known rows with their outputs, in row order.
    pub fn rows(&self) -> impl Iterator<Item = (Vec<Sign>, SignSet)> + '_ {
        (0..self.rows.len()).filter_map(|idx| self.rows[idx].map(|out| (self.row_at(idx), out)))
    }

    /// The rows never given.
    pub fn missing(&self) -> Vec<Vec<Sign>> {
        (0..self.rows.len())
            .filter(|&idx| self.rows[idx].is_none())
            .map(|idx| self.row_at(idx))
            .collect()
    }

    /// Whether every row is known.
    pub fn is_complete(&self) -> bool {
        self.rows.iter().all(Option::is_some)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_indexed_first_parent_most_significant() {
        let mut table = TruthTable::new(2).unwrap();
        table
            .set(&[Sign::Plus, Sign::Minus], SignSet::from(Sign::Plus))
            .unwrap();
        assert_eq!(
            table.inverse(Sign::Plus),
            vec![vec![Sign::Plus, Sign::Minus]]
        );
        assert_eq!(table.missing().len(), 8);
        assert_eq!(table.eval(&[Sign::Minus, Sign::Plus]), None);
    }

    #[test]
    fn a_widened_row_may_give_the_sign_seen_and_no_longer_yields_alone() {
        let mut table = TruthTable::new(1).unwrap();
        table.set(&[Sign::Plus], SignSet::from(Sign::Zero)).unwrap();
        assert!(table.widen(&[Sign::Plus], Sign::Plus));
        assert_eq!(table.eval(&[Sign::Plus]), Some("0+".parse().unwrap()));
        assert!(table.possible(Sign::Plus) == vec![vec![Sign::Plus]]);
        assert!(table.inverse(Sign::Zero).is_empty());
        // Nothing to widen: a sign it allows, an undeclared row, a wrong arity.
        assert!(!table.widen(&[Sign::Plus], Sign::Zero));
        assert!(!table.widen(&[Sign::Minus], Sign::Plus));
        assert_eq!(table.eval(&[Sign::Minus]), None);
        assert!(!table.widen(&[Sign::Plus, Sign::Plus], Sign::Minus));
    }

    #[test]
    fn bad_rows_are_errors() {
        let mut table = TruthTable::new(1).unwrap();
        assert!(matches!(
            table.set(&[Sign::Plus, Sign::Plus], SignSet::ANY),
            Err(AlgebraError::Arity {
                expected: 1,
                found: 2,
                ..
            })
        ));
        table.set(&[Sign::Plus], SignSet::ANY).unwrap();
        assert!(matches!(
            table.set(&[Sign::Plus], SignSet::ANY),
            Err(AlgebraError::DuplicateRow { .. })
        ));
        assert!(matches!(
            table.set(&[Sign::Zero], SignSet::EMPTY),
            Err(AlgebraError::EmptyOutput { .. })
        ));
    }

    #[test]
    fn too_many_parents_is_an_error_not_an_allocation() {
        assert!(matches!(
            TruthTable::new(41),
            Err(AlgebraError::TooManyParents { n_parents: 41, .. })
        ));
        assert!(TruthTable::new(TruthTable::MAX_PARENTS).is_ok());
    }

    #[test]
    fn constant_table_has_one_row() {
        let mut table = TruthTable::new(0).unwrap();
        table.set(&[], SignSet::from(Sign::Plus)).unwrap();
        assert!(table.is_complete());
        assert_eq!(table.inverse(Sign::Plus), vec![Vec::<Sign>::new()]);
        assert!(!table.can_yield(Sign::Minus));
    }
}
