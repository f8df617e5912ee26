//! Turning a [`ModelSpec`] into a [`Model`], in the order the parts need each other: templates
//! are expanded (`expand`), variables declared (`declare`), relations and their regions resolved
//! (`relation`, with their truth tables in `table`), and instantaneous dependencies checked
//! (`cycle`). Every problem is collected with a [`Site`] that the loader turns into a line and
//! column.

mod cycle;
mod declare;
mod expand;
mod relation;
mod table;

use std::collections::BTreeMap;

use qcm_algebra::SignSet;

use crate::error::{ModelError, ModelErrorKind};
use crate::locate::{Detail, Occurrences, Site};
use crate::model::{Model, RelId, Relation, VarId, Variable};
use crate::spec::ModelSpec;

pub(crate) use declare::declaration_site;
pub use table::UNKNOWN;

pub(crate) type Problem = (ModelErrorKind, Site);

pub(crate) fn validate(spec: &ModelSpec) -> Result<Model, Vec<Problem>> {
    let mut problems = Vec::new();
    let mut occ = Occurrences::default();
    let expanded = expand::expand(spec, &mut occ, &mut problems);
    let mut b = Builder {
        tainted: Vec::new(),
        variables: Vec::new(),
        by_name: BTreeMap::new(),
        problems,
    };
    b.declare_all(spec, &expanded, &mut occ);
    let (relations, sites, relation_of) = b.relations(&expanded.relations);
    let Builder {
        variables,
        by_name,
        mut problems,
        ..
    } = b;
    problems.extend(cycle::determined_twice(
        &variables,
        &relations,
        &sites,
        &relation_of,
    ));
    // The cycle check runs on the relations that were valid, whatever else is wrong.
    if let Some((path, site)) = cycle::find_cycle(&variables, &relations, &sites) {
        problems.push((ModelErrorKind::Cycle { path }, site));
    }
    if !problems.is_empty() {
        return Err(problems);
    }
    Ok(Model {
        name: spec.name.clone(),
        doc: spec.doc.clone(),
        variables,
        relations,
        by_name,
        relation_of,
    })
}

/// The model as it is built: the variables declared so far and every problem found.
struct Builder {
    /// Variables whose declaration had a problem.
    tainted: Vec<VarId>,
    variables: Vec<Variable>,
    by_name: BTreeMap<String, VarId>,
    problems: Vec<Problem>,
}

impl Builder {
    /// Resolves every relation that is valid; a second relation for one target is a problem.
    /// Returns the relations, their sites, and the relation of each variable.
    fn relations(
        &mut self,
        specs: &[expand::Sited<crate::spec::RelationSpec>],
    ) -> (Vec<Relation>, Vec<Site>, Vec<Option<RelId>>) {
        let mut relations: Vec<Relation> = Vec::new();
        let mut sites: Vec<Site> = Vec::new();
        let mut relation_of = vec![None; self.variables.len()];
        for r in specs {
            let Some(relation) = self.relation(r) else {
                continue;
            };
            let slot = &mut relation_of[relation.target.0];
            if slot.is_some() {
                self.problems.push((
                    ModelErrorKind::DuplicateRelation {
                        name: r.item.target.clone(),
                    },
                    r.site.clone(),
                ));
                continue;
            }
            *slot = Some(RelId(relations.len()));
            relations.push(relation);
            sites.push(r.site.clone());
        }
        (relations, sites, relation_of)
    }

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
