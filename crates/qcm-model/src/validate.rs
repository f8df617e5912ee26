//! Turning a [`ModelSpec`] into a [`Model`]: template expansion, name resolution, truth tables,
//! partition and cycle checks. Every problem is collected with a [`Site`] that the loader turns
//! into a line and column.

use std::collections::BTreeMap;

use qcm_algebra::{
    AlgebraError, Condition, Domain, Interval, OperatingRegion, PartitionProblem, Sign, SignSet,
    TruthTable, check_partition,
};

use crate::error::{ModelError, ModelErrorKind};
use crate::locate::{Detail, Occurrences, Site};
use crate::model::{Model, Rate, Region, RelId, Relation, VarId, VarKind, Variable};
use crate::spec::{
    ConditionSpec, DiscreteSpec, ModelSpec, RateSpec, RegionSpec, RelationSpec, StateSpec,
    TableSpec,
};

pub(crate) type Problem = (ModelErrorKind, Site);

/// The output written for a truth-table row that was never observed.
pub const UNKNOWN: &str = "unknown";

/// An item of the expanded model with the site of its raw (pre-substitution) text.
struct Sited<T> {
    item: T,
    /// The item as written, before template substitution: what the file's text holds.
    raw: T,
    site: Site,
    instance: Option<String>,
}

pub(crate) fn validate(spec: &ModelSpec) -> Result<Model, Vec<Problem>> {
    let mut problems = Vec::new();
    let mut occ = Occurrences::default();
    let (states, discretes, relations) = expand(spec, &mut occ, &mut problems);
    let mut b = Builder {
        tainted: Vec::new(),
        variables: Vec::new(),
        by_name: BTreeMap::new(),
        problems,
    };

    for action in &spec.actions {
        let site = occ.site("actions", "name", &action.name);
        let values = b.signs(&action.values, &site);
        b.declare(
            Variable::new(&action.name, VarKind::Action, Domain::Signs(values)),
            &site,
        );
    }
    for s in &states {
        b.declare_state(s);
    }
    for d in &discretes {
        b.declare_discrete(d);
    }
    for s in &states {
        b.resolve_bearing(s);
    }

    let mut rels: Vec<Relation> = Vec::new();
    let mut rel_sites: Vec<Site> = Vec::new();
    let mut relation_of = vec![None; b.variables.len()];
    for r in &relations {
        if let Some(relation) = b.relation(r) {
            let slot = &mut relation_of[relation.target.0];
            if slot.is_some() {
                b.problems.push((
                    ModelErrorKind::DuplicateRelation {
                        name: r.item.target.clone(),
                    },
                    r.site.clone(),
                ));
                continue;
            }
            *slot = Some(RelId(rels.len()));
            rels.push(relation);
            rel_sites.push(r.site.clone());
        }
    }
    let Builder {
        variables,
        by_name,
        mut problems,
        ..
    } = b;
    // A value set instantaneously cannot also be integrated from its own change.
    for (r, site) in rels.iter().zip(&rel_sites) {
        let var = &variables[r.target.0];
        if var.is_observed() && var.change.is_some_and(|c| relation_of[c.0].is_some()) {
            problems.push((
                ModelErrorKind::DeterminedTwice {
                    name: var.name.clone(),
                },
                site.clone(),
            ));
        }
    }
    // The cycle check runs on the relations that were valid, whatever else is wrong.
    if let Some((path, site)) = find_cycle(&variables, &rels, &rel_sites) {
        problems.push((ModelErrorKind::Cycle { path }, site));
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    Ok(Model {
        name: spec.name.clone(),
        doc: spec.doc.clone(),
        variables,
        relations: rels,
        by_name,
        relation_of,
    })
}

/// The site where variable `name` is declared: its action, state or discrete variable (a change
/// `d_x` is declared with `x`; a name a template makes, in the template).
pub(crate) fn declaration_site(spec: &ModelSpec, name: &str) -> Option<Site> {
    let mut occ = Occurrences::default();
    let (states, discretes, _) = expand(spec, &mut occ, &mut Vec::new());
    let actions: Vec<(String, Site)> = spec
        .actions
        .iter()
        .map(|a| (a.name.clone(), occ.site("actions", "name", &a.name)))
        .collect();
    let declared = states
        .iter()
        .map(|s| (s.item.name.clone(), s.site.clone()))
        .chain(
            discretes
                .iter()
                .map(|d| (d.item.name.clone(), d.site.clone())),
        )
        .chain(actions);
    let (exact, change): (Vec<_>, Vec<_>) = declared
        .filter(|(n, _)| n == name || name.strip_prefix("d_") == Some(n.as_str()))
        .partition(|(n, _)| n == name);
    exact.into_iter().chain(change).next().map(|(_, site)| site)
}

impl Variable {
    fn new(name: &str, kind: VarKind, domain: Domain) -> Variable {
        Variable {
            name: name.to_owned(),
            kind,
            domain,
            angle: false,
            unit: String::new(),
            bearing: None,
            change: None,
            says: None,
            says_by_sign: BTreeMap::new(),
            doc: String::new(),
        }
    }
}

/// Items written at the top level of the file, each with its site and no template instance.
fn top_level<T: Clone>(
    items: &[T],
    occ: &mut Occurrences,
    section: &'static str,
    field: &'static str,
    key: impl Fn(&T) -> &String,
) -> Vec<Sited<T>> {
    items
        .iter()
        .map(|item| Sited {
            site: occ.site(section, field, key(item)),
            item: item.clone(),
            raw: item.clone(),
            instance: None,
        })
        .collect()
}

/// Expands templates into flat lists of states, discretes and relations, each with its site.
#[allow(clippy::type_complexity)]
fn expand(
    spec: &ModelSpec,
    occ: &mut Occurrences,
    problems: &mut Vec<Problem>,
) -> (
    Vec<Sited<StateSpec>>,
    Vec<Sited<DiscreteSpec>>,
    Vec<Sited<RelationSpec>>,
) {
    let mut states = top_level(&spec.states, occ, "states", "name", |s| &s.name);
    let mut discretes = top_level(&spec.discretes, occ, "discretes", "name", |d| &d.name);
    let mut relations = top_level(&spec.relations, occ, "relations", "target", |r| &r.target);

    // Sites of template items are counted once per template, not once per instance.
    let mut template_sites: BTreeMap<&str, (Vec<Site>, Vec<Site>, Vec<Site>)> = BTreeMap::new();
    for t in &spec.templates {
        let name_site = occ.site("templates", "name", &t.name);
        let s = t
            .states
            .iter()
            .map(|s| occ.site("templates", "name", &s.name))
            .collect();
        let d = t
            .discretes
            .iter()
            .map(|d| occ.site("templates", "name", &d.name))
            .collect();
        let r = t
            .relations
            .iter()
            .map(|r| occ.site("templates", "target", &r.target))
            .collect();
        if template_sites.insert(&t.name, (s, d, r)).is_some() {
            problems.push((
                ModelErrorKind::DuplicateTemplate {
                    name: t.name.clone(),
                },
                name_site,
            ));
        }
    }
    for inst in &spec.instances {
        let inst_site = occ.site("instances", "template", &inst.template);
        let Some(template) = spec.templates.iter().find(|t| t.name == inst.template) else {
            problems.push((
                ModelErrorKind::UnknownTemplate {
                    name: inst.template.clone(),
                },
                inst_site,
            ));
            continue;
        };
        let mut ok = true;
        for param in &template.params {
            if !inst.args.contains_key(param) {
                problems.push((
                    ModelErrorKind::MissingArgument {
                        template: template.name.clone(),
                        param: param.clone(),
                    },
                    inst_site.with(Detail::Field("args")),
                ));
                ok = false;
            }
        }
        for arg in inst.args.keys() {
            if !template.params.contains(arg) {
                problems.push((
                    ModelErrorKind::UnknownArgument {
                        template: template.name.clone(),
                        arg: arg.clone(),
                    },
                    inst_site.with(Detail::Literal(arg.clone())),
                ));
                ok = false;
            }
        }
        if !ok {
            continue;
        }
        let label = format!(
            "{}({})",
            template.name,
            inst.args
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let sub = |text: &str| substitute(text, &inst.args);
        let Some((s_sites, d_sites, r_sites)) = template_sites.get(template.name.as_str()) else {
            continue;
        };
        for (s, site) in template.states.iter().zip(s_sites) {
            let item = StateSpec {
                name: sub(&s.name),
                bearing: s.bearing.as_deref().map(sub),
                says: s.says.as_deref().map(sub),
                doc: sub(&s.doc),
                ..s.clone()
            };
            states.push(Sited {
                item,
                raw: s.clone(),
                site: site.clone(),
                instance: Some(label.clone()),
            });
        }
        for (d, site) in template.discretes.iter().zip(d_sites) {
            let item = DiscreteSpec {
                name: sub(&d.name),
                says: d.says.iter().map(|(k, v)| (k.clone(), sub(v))).collect(),
                doc: sub(&d.doc),
                ..d.clone()
            };
            discretes.push(Sited {
                item,
                raw: d.clone(),
                site: site.clone(),
                instance: Some(label.clone()),
            });
        }
        for (r, site) in template.relations.iter().zip(r_sites) {
            let item = RelationSpec {
                target: sub(&r.target),
                parents: r.parents.iter().map(|p| sub(p)).collect(),
                regions: r
                    .regions
                    .iter()
                    .map(|reg| RegionSpec {
                        when: reg.when.iter().map(|(k, c)| (sub(k), c.clone())).collect(),
                        table: reg.table.clone(),
                        evidence: reg.evidence.clone(),
                        seen: reg.seen.iter().map(|(k, v)| (sub(k), *v)).collect(),
                        rates: reg.rates.clone(),
                    })
                    .collect(),
                otherwise: r.otherwise.clone(),
                landmarks: r
                    .landmarks
                    .iter()
                    .map(|l| crate::spec::LandmarkSpec {
                        var: sub(&l.var),
                        ..l.clone()
                    })
                    .collect(),
                doc: sub(&r.doc),
            };
            relations.push(Sited {
                item,
                raw: r.clone(),
                site: site.clone(),
                instance: Some(label.clone()),
            });
        }
    }
    (states, discretes, relations)
}

fn substitute(text: &str, args: &BTreeMap<String, String>) -> String {
    args.iter().fold(text.to_owned(), |acc, (k, v)| {
        acc.replace(&format!("{{{k}}}"), v)
    })
}

struct Builder {
    /// Variables whose declaration had a problem.
    tainted: Vec<VarId>,
    variables: Vec<Variable>,
    by_name: BTreeMap<String, VarId>,
    problems: Vec<Problem>,
}

impl Builder {
    fn placeholder_free(&mut self, text: &str, site: &Site) -> bool {
        if text.contains('{') || text.contains('}') {
            self.problems.push((
                ModelErrorKind::UnresolvedPlaceholder {
                    text: text.to_owned(),
                },
                site.clone(),
            ));
            return false;
        }
        true
    }

    fn declare(&mut self, var: Variable, site: &Site) -> Option<VarId> {
        if !self.placeholder_free(&var.name, site) {
            return None;
        }
        if self.by_name.contains_key(&var.name) {
            self.problems.push((
                ModelErrorKind::DuplicateVariable {
                    name: var.name.clone(),
                },
                site.clone(),
            ));
            return None;
        }
        let id = VarId(self.variables.len());
        self.by_name.insert(var.name.clone(), id);
        self.variables.push(var);
        Some(id)
    }

    fn signs(&mut self, text: &str, site: &Site) -> SignSet {
        text.parse().unwrap_or_else(|_| {
            self.problems.push((
                ModelErrorKind::BadSigns {
                    text: text.to_owned(),
                },
                site.with(Detail::Literal(text.to_owned())),
            ));
            SignSet::ANY
        })
    }

    fn declare_change(&mut self, of: VarId, site: &Site) {
        let name = format!("d_{}", self.variables[of.0].name);
        let mut change = Variable::new(&name, VarKind::Change { of }, Domain::Signs(SignSet::ANY));
        change.doc = format!("change of {}", self.variables[of.0].name);
        if let Some(id) = self.declare(change, site) {
            self.variables[of.0].change = Some(id);
        }
    }

    fn declare_state(&mut self, s: &Sited<StateSpec>) {
        let spec = &s.item;
        let domain = match Interval::new(spec.min, spec.max) {
            Ok(range) => range,
            Err(e) => {
                self.problems.push((
                    ModelErrorKind::InvalidRange {
                        name: spec.name.clone(),
                        reason: e.to_string(),
                    },
                    s.site.with(Detail::Field("min")),
                ));
                Interval::ALL
            }
        };
        let mut var = Variable::new(&spec.name, VarKind::State, Domain::Continuous(domain));
        var.angle = spec.angle;
        var.unit = spec.unit.clone();
        var.says = spec.says.clone();
        var.doc = spec.doc.clone();
        if let Some(id) = self.declare(var, &s.site) {
            self.declare_change(id, &s.site);
        }
    }

    fn declare_discrete(&mut self, d: &Sited<DiscreteSpec>) {
        let spec = &d.item;
        let n_before = self.problems.len();
        let values = self.signs(&spec.values, &d.site);
        let bad_values = self.problems.len() > n_before;
        let mut var = Variable::new(&spec.name, VarKind::Discrete, Domain::Signs(values));
        var.doc = spec.doc.clone();
        for (key, phrase) in &spec.says {
            match key.parse::<Sign>() {
                Ok(sign) => {
                    var.says_by_sign.insert(sign, phrase.clone());
                }
                Err(_) => self.problems.push((
                    ModelErrorKind::BadSigns { text: key.clone() },
                    d.site.with(Detail::Literal(key.clone())),
                )),
            }
        }
        if let Some(id) = self.declare(var, &d.site) {
            if bad_values {
                self.tainted.push(id);
            }
            self.declare_change(id, &d.site);
        }
    }

    fn resolve_bearing(&mut self, s: &Sited<StateSpec>) {
        let (Some(bearing), Some(id)) = (&s.item.bearing, self.by_name.get(&s.item.name).copied())
        else {
            return;
        };
        let site = s
            .site
            .with(Detail::Literal(s.raw.bearing.clone().unwrap_or_default()));
        match self.by_name.get(bearing).copied() {
            Some(b) if self.variables[b.0].kind == VarKind::State => {
                self.variables[id.0].bearing = Some(b)
            }
            Some(_) => self.problems.push((
                ModelErrorKind::BearingNotState {
                    name: bearing.clone(),
                    of: s.item.name.clone(),
                },
                site,
            )),
            None => self.problems.push((
                ModelErrorKind::UnknownVariable {
                    name: bearing.clone(),
                    role: format!("the bearing of {}", s.item.name),
                },
                site,
            )),
        }
    }

    fn lookup(&mut self, name: &str, role: String, site: Site) -> Option<VarId> {
        let id = self.by_name.get(name).copied();
        if id.is_none() && self.placeholder_free(name, &site) {
            self.problems.push((
                ModelErrorKind::UnknownVariable {
                    name: name.to_owned(),
                    role,
                },
                site,
            ));
        }
        id
    }

    fn relation(&mut self, r: &Sited<RelationSpec>) -> Option<Relation> {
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
        let mut regions = Vec::new();
        for (idx, reg) in spec.regions.iter().enumerate() {
            let region_site = r.site.with(Detail::Region(idx));
            let mut conditions = Vec::new();
            let raw_when = r
                .raw
                .regions
                .get(idx)
                .map(|raw| raw.when.as_slice())
                .unwrap_or_default();
            for (k, (ctx, cond)) in reg.when.iter().enumerate() {
                let raw_ctx = raw_when.get(k).map_or(ctx, |(raw, _)| raw);
                let Some(id) = self.lookup(
                    ctx,
                    format!("a context of {name}"),
                    r.site.with(Detail::RegionLiteral(idx, raw_ctx.clone(), 0)),
                ) else {
                    continue;
                };
                if !self.variables[id.0].is_observed() {
                    self.problems.push((
                        ModelErrorKind::ContextNotState {
                            name: ctx.clone(),
                            relation: name.clone(),
                        },
                        r.site.with(Detail::RegionLiteral(idx, raw_ctx.clone(), 0)),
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
            let mut seen = Vec::new();
            for (var, (min, max)) in &reg.seen {
                let Some(id) = self.lookup(
                    var,
                    format!("a variable seen in a region of {name}"),
                    region_site.clone(),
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
                        region_site.clone(),
                    )),
                }
            }
            if let Some(parents) = &parents {
                let table = self.table(&reg.table, parents, &name, |row| {
                    r.site.with(
                        row.map_or(Detail::Table(idx), |(row, nth)| Detail::Row(idx, row, nth)),
                    )
                });
                let rates = self.rates(&reg.rates, parents.len(), &name, &region_site);
                regions.push(Region {
                    when: OperatingRegion { conditions },
                    table,
                    seen,
                    rates,
                });
            }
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
        let relation = Relation {
            target: target?,
            parents: parents?,
            regions,
            otherwise,
            instance: r.instance.clone(),
            doc: spec.doc.clone(),
        };
        if self.problems.len() > n_before {
            return None;
        }
        self.check_regions(&relation, &name, &r.site);
        Some(relation)
    }

    /// Reads a region's rates: each key a row of `n_parents` signs, each rate finite and >= 0.
    fn rates(
        &mut self,
        spec: &BTreeMap<String, RateSpec>,
        n_parents: usize,
        relation: &str,
        site: &Site,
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
                    site.clone(),
                )),
            }
        }
        rates
    }

    /// Builds a truth table; `site_of(Some((row, nth)))` locates the `nth` writing of a row, `site_of(None)` the table.
    fn table(
        &mut self,
        spec: &TableSpec,
        parents: &[VarId],
        relation: &str,
        site_of: impl Fn(Option<(String, usize)>) -> Site,
    ) -> TruthTable {
        let Ok(mut table) = TruthTable::new(parents.len()) else {
            // Too many parents was reported where the parents were read.
            return TruthTable::new(0)
                .unwrap_or_else(|_| unreachable!("a table of no parents is always possible"));
        };
        // Rows written as `unknown`: never observed, deliberately left without a sign.
        let mut unknown: Vec<Vec<Sign>> = Vec::new();
        for (row_idx, (row_text, out_text)) in spec.0.iter().enumerate() {
            let nth = spec.0[..row_idx]
                .iter()
                .filter(|(r, _)| r == row_text)
                .count();
            let site_of = |row: Option<String>| site_of(row.map(|r| (r, nth)));
            let bad = |reason: String| {
                (
                    ModelErrorKind::BadRow {
                        relation: relation.to_owned(),
                        reason,
                    },
                    site_of(Some(row_text.clone())),
                )
            };
            let Ok(row) = Sign::parse_row(row_text) else {
                self.problems
                    .push(bad(format!("row `{row_text}` is not a row of signs")));
                continue;
            };
            let out = if out_text == UNKNOWN {
                None
            } else if let Ok(out) = out_text.parse::<SignSet>() {
                Some(out)
            } else {
                self.problems.push((
                    ModelErrorKind::BadSigns {
                        text: out_text.clone(),
                    },
                    site_of(Some(row_text.clone())),
                ));
                continue;
            };
            if let Some((parent, sign)) = self.outside_domain(parents, &row) {
                self.problems.push((
                    ModelErrorKind::RowOutsideDomain {
                        relation: relation.to_owned(),
                        row: row_text.clone(),
                        parent: self.variables[parent.0].name.clone(),
                        sign: sign.as_char(),
                    },
                    site_of(Some(row_text.clone())),
                ));
                continue;
            }
            let result = match out {
                _ if unknown.contains(&row) => Err(AlgebraError::DuplicateRow {
                    row: row_text.clone(),
                }),
                Some(out) => table.set(&row, out),
                None if row.len() != parents.len() => Err(AlgebraError::Arity {
                    row: row_text.clone(),
                    expected: parents.len(),
                    found: row.len(),
                }),
                None if table.eval(&row).is_some() => Err(AlgebraError::DuplicateRow {
                    row: row_text.clone(),
                }),
                None => {
                    unknown.push(row.clone());
                    Ok(())
                }
            };
            if let Err(e) = result {
                let reason = match e {
                    AlgebraError::Arity {
                        expected, found, ..
                    } => {
                        format!(
                            "row `{row_text}` has {found} signs but the relation has {expected} parents"
                        )
                    }
                    other => other.to_string(),
                };
                self.problems.push(bad(reason));
            }
        }
        let missing: Vec<String> = table
            .missing()
            .into_iter()
            .filter(|row| !unknown.contains(row) && self.outside_domain(parents, row).is_none())
            .map(|row| format!("`{}`", Sign::format_row(&row)))
            .collect();
        if !missing.is_empty() {
            self.problems.push((
                ModelErrorKind::MissingRows {
                    relation: relation.to_owned(),
                    rows: missing.join(", "),
                },
                site_of(None),
            ));
        }
        table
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

/// Finds a cycle among instantaneous dependencies: parent -> target and context -> target edges.
/// The integration of a change into its state is delayed, so `d_x -> x` is not an edge.
fn find_cycle(
    variables: &[Variable],
    relations: &[Relation],
    sites: &[Site],
) -> Option<(String, Site)> {
    let n = variables.len();
    let mut edges: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (rel_idx, r) in relations.iter().enumerate() {
        for from in r.parents.iter().chain(r.context_vars().iter()) {
            edges[from.0].push((r.target.0, rel_idx));
        }
    }
    // 0 = unvisited, 1 = on the stack, 2 = done.
    let mut state = vec![0u8; n];
    let mut stack: Vec<usize> = Vec::new();
    fn dfs(
        v: usize,
        edges: &[Vec<(usize, usize)>],
        state: &mut [u8],
        stack: &mut Vec<usize>,
    ) -> Option<(Vec<usize>, usize)> {
        state[v] = 1;
        stack.push(v);
        for &(w, rel) in &edges[v] {
            if state[w] == 1 {
                let start = stack.iter().position(|&x| x == w).unwrap_or(0);
                let mut cycle = stack[start..].to_vec();
                cycle.push(w);
                return Some((cycle, rel));
            }
            if state[w] == 0
                && let Some(found) = dfs(w, edges, state, stack)
            {
                return Some(found);
            }
        }
        stack.pop();
        state[v] = 2;
        None
    }
    for v in 0..n {
        if state[v] == 0
            && let Some((cycle, rel)) = dfs(v, &edges, &mut state, &mut stack)
        {
            let path = cycle
                .iter()
                .map(|&i| variables[i].name.as_str())
                .collect::<Vec<_>>()
                .join(" -> ");
            return Some((path, sites[rel].clone()));
        }
    }
    None
}

pub(crate) fn into_errors(
    problems: Vec<Problem>,
    locate: impl Fn(&Site) -> Option<crate::Location>,
) -> Vec<ModelError> {
    problems
        .into_iter()
        .map(|(kind, site)| ModelError {
            location: locate(&site),
            kind,
        })
        .collect()
}
