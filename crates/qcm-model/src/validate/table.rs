//! Truth tables: every row read and checked against the parents' domains, rows left
//! `unknown` on purpose, and the rows that are missing.

use qcm_algebra::{AlgebraError, Domain, Sign, SignSet, TruthTable};

use crate::error::ModelErrorKind;
use crate::locate::Site;
use crate::model::VarId;
use crate::spec::TableSpec;

use super::Builder;

/// The output written for a truth-table row that was never observed.
pub const UNKNOWN: &str = "unknown";

/// A truth table being filled, and the rows written `unknown`: never observed, deliberately
/// left without a sign.
struct Filling {
    table: TruthTable,
    unknown: Vec<Vec<Sign>>,
}

impl Builder {
    /// Builds a truth table; `site_of(Some((row, nth)))` locates the `nth` writing of a row,
    /// `site_of(None)` the table.
    pub(super) fn table(
        &mut self,
        spec: &TableSpec,
        parents: &[VarId],
        relation: &str,
        site_of: impl Fn(Option<(String, usize)>) -> Site,
    ) -> TruthTable {
        let Ok(table) = TruthTable::new(parents.len()) else {
            // Too many parents was reported where the parents were read.
            return TruthTable::new(0)
                .unwrap_or_else(|_| unreachable!("a table of no parents is always possible"));
        };
        let mut filling = Filling {
            table,
            unknown: Vec::new(),
        };
        for (row_idx, (row_text, out_text)) in spec.0.iter().enumerate() {
            let nth = spec.0[..row_idx]
                .iter()
                .filter(|(r, _)| r == row_text)
                .count();
            let read = self.row(&mut filling, parents, relation, (row_text, out_text));
            if let Err(kind) = read {
                self.problems
                    .push((kind, site_of(Some((row_text.clone(), nth)))));
            }
        }
        self.missing_rows(&filling, parents, relation, site_of(None));
        filling.table
    }

    /// Reads one row `(row, output)` into the table, or says what is wrong with it (the
    /// caller knows where the row is).
    fn row(
        &self,
        filling: &mut Filling,
        parents: &[VarId],
        relation: &str,
        (row_text, out_text): (&String, &String),
    ) -> Result<(), ModelErrorKind> {
        let bad = |reason: String| ModelErrorKind::BadRow {
            relation: relation.to_owned(),
            reason,
        };
        let row = Sign::parse_row(row_text)
            .map_err(|_| bad(format!("row `{row_text}` is not a row of signs")))?;
        let out = match out_text.as_str() {
            UNKNOWN => None,
            text => Some(
                text.parse::<SignSet>()
                    .map_err(|_| ModelErrorKind::BadSigns {
                        text: out_text.clone(),
                    })?,
            ),
        };
        if let Some((parent, sign)) = self.outside_domain(parents, &row) {
            return Err(ModelErrorKind::RowOutsideDomain {
                relation: relation.to_owned(),
                row: row_text.clone(),
                parent: self.variables[parent.0].name.clone(),
                sign: sign.as_char(),
            });
        }
        let result = match out {
            _ if filling.unknown.contains(&row) => Err(AlgebraError::DuplicateRow {
                row: row_text.clone(),
            }),
            Some(out) => filling.table.set(&row, out),
            None if row.len() != parents.len() => Err(AlgebraError::Arity {
                row: row_text.clone(),
                expected: parents.len(),
                found: row.len(),
            }),
            None if filling.table.eval(&row).is_some() => Err(AlgebraError::DuplicateRow {
                row: row_text.clone(),
            }),
            None => {
                filling.unknown.push(row);
                Ok(())
            }
        };
        result.map_err(|e| {
            bad(match e {
                AlgebraError::Arity {
                    expected, found, ..
                } => format!(
                    "row `{row_text}` has {found} signs but the relation has {expected} parents"
                ),
                other => other.to_string(),
            })
        })
    }

    /// The rows neither given nor left `unknown`, except those a parent's domain rules out.
    fn missing_rows(&mut self, filling: &Filling, parents: &[VarId], relation: &str, site: Site) {
        let missing: Vec<String> = filling
            .table
            .missing()
            .into_iter()
            .filter(|row| {
                !filling.unknown.contains(row) && self.outside_domain(parents, row).is_none()
            })
            .map(|row| format!("`{}`", Sign::format_row(&row)))
            .collect();
        if !missing.is_empty() {
            self.problems.push((
                ModelErrorKind::MissingRows {
                    relation: relation.to_owned(),
                    rows: missing.join(", "),
                },
                site,
            ));
        }
    }

    /// The first parent of a row whose sign it cannot take, with that sign.
    fn outside_domain(&self, parents: &[VarId], row: &[Sign]) -> Option<(VarId, Sign)> {
        parents
            .iter()
            .zip(row)
            .find(
                |(p, s)| matches!(self.variables[p.0].domain, Domain::Signs(d) if !d.contains(**s)),
            )
            .map(|(p, s)| (*p, *s))
    }
}
