//! Relations and their operating regions: the target and parents resolved, each region's
//! context conditions, the samples' ranges it was `seen` over, its truth table and rates; the
//! `otherwise` table; and the partition the regions make of the context space.

use std::collections::BTreeMap;

use qcm_algebra::{
    Condition, Interval, OperatingRegion, PartitionProblem, Sign, TruthTable, check_partition,
};

use crate::error::ModelErrorKind;
use crate::locate::{Detail, Site};
use crate::model::{Landmark, Rate, Region, Relation, VarId, VarKind};
use crate::spec::{ConditionSpec, RateSpec, RegionSpec, RelationSpec};

use super::expand::Sited;
use super::{Builder, Problem};

impl Builder {
    /// Resolves a relation, or `None` when anything in it is wrong (each problem is recorded).
    /// Its regions are checked to partition the context space only when the rest is right.
    pub(super) fn relation(&mut self, r: &Sited<RelationSpec>) -> Option<Relation> {
        let spec = &r.item;
        let name = spec.target.clone();
        let n_before = self.problems.len();
        let target = self.lookup(&name, "a relation target".to_owned(), r.site.clone());
        if let Some(t) = target
            && self.variables[t.0].kind == VarKind::Action
        {
            self.problems.push((
                ModelErrorKind::TargetIsAction { name: name.clone() },
                r.site.clone(),
            ));
        }
        let parents = self.parents(r);
        let mut regions = Vec::new();
        for (idx, reg) in spec.regions.iter().enumerate() {
            let region = self.region(r, idx, reg, parents.as_deref());
            regions.extend(region);
        }
        let otherwise = match (&spec.otherwise, &parents) {
            (Some(table), Some(parents)) => Some(self.table(table, parents, &name, |row| {
                r.site.with(Detail::Otherwise(
                    row.map(|(row, _)| row).unwrap_or_default(),
                ))
            })),
            _ => None,
        };
        if spec.regions.is_empty() && spec.otherwise.is_none() {
            self.problems.push((
                ModelErrorKind::NoRegion {
                    relation: name.clone(),
                },
                r.site.clone(),
            ));
        }
        let landmarks = self.landmarks(r);
        let relation = Relation {
            target: target?,
            parents: parents?,
            regions,
            otherwise,
            instance: r.instance.clone(),
            doc: spec.doc.clone(),
            landmarks,
        };
        if self.problems.len() > n_before {
            return None;
        }
        self.check_regions(&relation, &name, &r.site);
        Some(relation)
    }

    /// The learned landmarks, each on a known variable with a finite value and uncertainty.
    fn landmarks(&mut self, r: &Sited<RelationSpec>) -> Vec<Landmark> {
        let mut out = Vec::new();
        for (idx, l) in r.item.landmarks.iter().enumerate() {
            let site = r.site.with(Detail::FieldItem("landmarks", idx));
            let var = self.lookup(&l.var, "a landmark".to_owned(), site.clone());
            if !(l.value.is_finite() && l.error.is_finite() && l.error >= 0.0) {
                self.problems.push((
                    ModelErrorKind::InvalidLandmark {
                        relation: r.item.target.clone(),
                        var: l.var.clone(),
                    },
                    site.clone(),
                ));
            } else if let Some(var) = var {
                out.push(Landmark {
                    var,
                    value: l.value,
                    error: l.error,
                });
            }
        }
        out
    }

    /// The parents, or `None` when one is unknown, listed twice, or there are too many for a
    /// truth table.
    fn parents(&mut self, r: &Sited<RelationSpec>) -> Option<Vec<VarId>> {
        let spec = &r.item;
        let name = &spec.target;
        let parents: Vec<Option<VarId>> = spec
            .parents
            .iter()
            .zip(&r.raw.parents)
            .map(|(p, raw)| {
                self.lookup(
                    p,
                    format!("a parent of {name}"),
                    r.site.with(Detail::Literal(raw.clone())),
                )
            })
            .collect();
        let mut parents: Option<Vec<VarId>> = parents.into_iter().collect();
        for (idx, p) in spec.parents.iter().enumerate() {
            let earlier = spec.parents[..idx].iter().filter(|q| *q == p).count();
            // Reported once per parent, at its second writing.
            if earlier == 1 {
                self.problems.push((
                    ModelErrorKind::DuplicateParent {
                        relation: name.clone(),
                        parent: p.clone(),
                    },
                    r.site
                        .with(Detail::LiteralNth(r.raw.parents[idx].clone(), 1)),
                ));
            }
            if earlier > 0 {
                parents = None;
            }
        }
        if spec.parents.len() > TruthTable::MAX_PARENTS {
            self.problems.push((
                ModelErrorKind::TooManyParents {
                    relation: name.clone(),
                    n_parents: spec.parents.len(),
                    max: TruthTable::MAX_PARENTS,
                },
                r.site.with(Detail::Field("parents")),
            ));
            parents = None;
        }
        parents
    }

    /// Region `idx` of a relation: its conditions and seen ranges are read whatever else is
    /// wrong; the region is built only when the parents are known (its table needs them).
    fn region(
        &mut self,
        r: &Sited<RelationSpec>,
        idx: usize,
        reg: &RegionSpec,
        parents: Option<&[VarId]>,
    ) -> Option<Region> {
        let name = &r.item.target;
        let conditions = self.conditions(r, idx, reg);
        let seen = self.ranges(&reg.seen, "seen in", name, |var| {
            r.site.with(Detail::RegionKey(idx, "seen", var.to_owned()))
        });
        let happened = self.ranges(&reg.happened, "where an event happened in", name, |var| {
            r.site
                .with(Detail::RegionKey(idx, "happened", var.to_owned()))
        });
        let parents = parents?;
        let table = self.table(&reg.table, parents, name, |row| {
            r.site
                .with(row.map_or(Detail::Table(idx), |(row, nth)| Detail::Row(idx, row, nth)))
        });
        let rates = self.rates(&reg.rates, parents.len(), name, |row| {
            r.site.with(Detail::RegionKey(idx, "rates", row.to_owned()))
        });
        // Evidence is what a learner reports; a key that is not a row of the table says nothing.
        let evidence = reg
            .evidence
            .iter()
            .filter_map(|(row, e)| {
                let row = Sign::parse_row(row)
                    .ok()
                    .filter(|r| r.len() == parents.len())?;
                let agreeing = e.support as f64 * e.purity;
                agreeing.is_finite().then_some((row, agreeing))
            })
            .collect();
        Some(Region {
            when: OperatingRegion { conditions },
            table,
            seen,
            happened,
            rates,
            evidence,
        })
    }

    /// The context conditions of region `idx` that are valid: on a known state or discrete
    /// variable, with a valid range or sign set.
    fn conditions(
        &mut self,
        r: &Sited<RelationSpec>,
        idx: usize,
        reg: &RegionSpec,
    ) -> Vec<(VarId, Condition)> {
        let name = &r.item.target;
        let raw_when = r
            .raw
            .regions
            .get(idx)
            .map(|raw| raw.when.as_slice())
            .unwrap_or_default();
        let mut conditions = Vec::new();
        for (k, (ctx, cond)) in reg.when.iter().enumerate() {
            // The context's name as written, for a template's `{placeholder}`.
            let raw_ctx = raw_when.get(k).map_or(ctx, |(raw, _)| raw);
            let ctx_site = r.site.with(Detail::RegionLiteral(idx, raw_ctx.clone(), 0));
            let Some(id) = self.lookup(ctx, format!("a context of {name}"), ctx_site.clone())
            else {
                continue;
            };
            if !self.variables[id.0].is_observed() {
                self.problems.push((
                    ModelErrorKind::ContextNotState {
                        name: ctx.clone(),
                        relation: name.clone(),
                    },
                    ctx_site,
                ));
                continue;
            }
            let condition = match cond {
                ConditionSpec::In(min, max) => match Interval::new(*min, *max) {
                    Ok(interval) => Condition::InRange(interval),
                    Err(e) => {
                        self.problems.push((
                            ModelErrorKind::InvalidRange {
                                name: ctx.clone(),
                                reason: e.to_string(),
                            },
                            r.site.with(Detail::Condition(idx, raw_ctx.clone())),
                        ));
                        continue;
                    }
                },
                ConditionSpec::Is(text) => Condition::SignIn(self.signs(
                    text,
                    &r.site.with(Detail::RegionLiteral(idx, text.clone(), 0)),
                )),
            };
            conditions.push((id, condition));
        }
        conditions
    }

    /// The ranges of a region's map field (`seen`, `happened`: where its samples or its events
    /// were), each on a known variable and valid; `what` says how the field uses a variable, in
    /// the error for one unknown; `site_of(var)` is where the range of `var` is written.
    fn ranges(
        &mut self,
        ranges: &BTreeMap<String, (f64, f64)>,
        what: &str,
        relation: &str,
        site_of: impl Fn(&str) -> Site,
    ) -> Vec<(VarId, Interval)> {
        let mut seen = Vec::new();
        for (var, (min, max)) in ranges {
            let site = site_of(var);
            let Some(id) = self.lookup(
                var,
                format!("a variable {what} a region of {relation}"),
                site.clone(),
            ) else {
                continue;
            };
            match Interval::new(*min, *max) {
                Ok(interval) => seen.push((id, interval)),
                Err(e) => self.problems.push((
                    ModelErrorKind::InvalidRange {
                        name: var.clone(),
                        reason: e.to_string(),
                    },
                    site,
                )),
            }
        }
        seen
    }

    /// Reads a region's rates: each key a row of `n_parents` signs, each rate finite and >= 0;
    /// `site_of(row)` is where the rate of `row` is written.
    fn rates(
        &mut self,
        spec: &BTreeMap<String, RateSpec>,
        n_parents: usize,
        relation: &str,
        site_of: impl Fn(&str) -> Site,
    ) -> Vec<(Vec<Sign>, Rate)> {
        let mut rates = Vec::new();
        for (row_text, rate) in spec {
            let row = Sign::parse_row(row_text)
                .ok()
                .filter(|row| row.len() == n_parents);
            let valid = |x: f64| x.is_finite() && x >= 0.0;
            match row {
                Some(row) if valid(rate.per_s) && valid(rate.spread) => rates.push((
                    row,
                    Rate {
                        per_s: rate.per_s,
                        spread: rate.spread,
                    },
                )),
                _ => self.problems.push((
                    ModelErrorKind::InvalidRate {
                        relation: relation.to_owned(),
                        row: row_text.clone(),
                    },
                    site_of(row_text),
                )),
            }
        }
        rates
    }

    fn check_regions(&mut self, relation: &Relation, name: &str, site: &Site) {
        // A context variable whose declaration was bad has no trustworthy domain to check against.
        if relation
            .context_vars()
            .iter()
            .any(|k| self.tainted.contains(k))
        {
            return;
        }
        let whens: Vec<OperatingRegion<VarId>> =
            relation.regions.iter().map(|r| r.when.clone()).collect();
        let problems = check_partition(&whens, |k| self.variables[k.0].domain);
        let render = |cell: &[(VarId, qcm_algebra::CellValue)]| {
            cell.iter()
                .map(|(k, v)| format!("{} {v}", self.variables[k.0].name))
                .collect::<Vec<_>>()
                .join(" and ")
        };
        let mut found = Vec::new();
        for p in problems {
            match p {
                PartitionProblem::Gap { cell } if relation.otherwise.is_none() => {
                    found.push((
                        ModelErrorKind::Gap {
                            relation: name.to_owned(),
                            cell: render(&cell),
                        },
                        site.clone(),
                    ));
                }
                PartitionProblem::Gap { .. } => {}
                PartitionProblem::Overlap {
                    first,
                    second,
                    cell,
                } => found.push((
                    ModelErrorKind::Overlap {
                        relation: name.to_owned(),
                        first: first + 1,
                        second: second + 1,
                        cell: render(&cell),
                    },
                    site.with(Detail::Region(second)),
                )),
                PartitionProblem::Uncovered { .. } if relation.otherwise.is_some() => {}
                PartitionProblem::Uncovered { n_cells, of } => found.push((
                    ModelErrorKind::Uncovered {
                        relation: name.to_owned(),
                        n_cells,
                        of,
                    },
                    site.clone(),
                )),
            }
        }
        // Three reports per kind of problem and place are enough to fix the file.
        let mut kept: Vec<Problem> = Vec::new();
        for problem in found {
            let same = |p: &&Problem| {
                std::mem::discriminant(&p.0) == std::mem::discriminant(&problem.0)
                    && p.1 == problem.1
            };
            if kept.iter().filter(same).count() < 3 {
                kept.push(problem);
            }
        }
        self.problems.extend(kept);
    }
}
