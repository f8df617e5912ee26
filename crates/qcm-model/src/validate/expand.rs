//! Template expansion: every instance of a template becomes the states, discretes and relations
//! of its body with the instance's arguments substituted, each with the site of its text.

use std::collections::BTreeMap;

use crate::error::ModelErrorKind;
use crate::locate::{Detail, Occurrences, Site};
use crate::spec::{
    DiscreteSpec, InstanceSpec, LandmarkSpec, ModelSpec, RegionSpec, RelationSpec, StateSpec,
    TemplateSpec,
};

use super::Problem;

/// An item of the expanded model with the site of its raw (pre-substitution) text.
pub(super) struct Sited<T> {
    pub item: T,
    /// The item as written, before template substitution: what the file's text holds.
    pub raw: T,
    pub site: Site,
    /// The instance that made it, `pcg(e=red)`, or `None` for an item written at the top level.
    pub instance: Option<String>,
}

impl<T: Clone> Sited<T> {
    /// An item an instance made from `raw`, the template's text.
    fn instance(item: T, raw: &T, site: &Site, label: &str) -> Sited<T> {
        Sited {
            item,
            raw: raw.clone(),
            site: site.clone(),
            instance: Some(label.to_owned()),
        }
    }
}

/// The model's items with every template instantiated.
pub(super) struct Expanded {
    pub states: Vec<Sited<StateSpec>>,
    pub discretes: Vec<Sited<DiscreteSpec>>,
    pub relations: Vec<Sited<RelationSpec>>,
}

/// The sites of a template's items, counted once per template and shared by its instances.
struct TemplateSites {
    states: Vec<Site>,
    discretes: Vec<Site>,
    relations: Vec<Site>,
}

/// Expands templates into flat lists of states, discretes and relations, each with its site.
pub(super) fn expand(
    spec: &ModelSpec,
    occ: &mut Occurrences,
    problems: &mut Vec<Problem>,
) -> Expanded {
    let mut expanded = Expanded {
        states: top_level(&spec.states, occ, "states", "name", |s| &s.name),
        discretes: top_level(&spec.discretes, occ, "discretes", "name", |d| &d.name),
        relations: top_level(&spec.relations, occ, "relations", "target", |r| &r.target),
    };
    let sites = template_sites(spec, occ, problems);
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
        if !arguments_fit(template, inst, &inst_site, problems) {
            continue;
        }
        if let Some(sites) = sites.get(template.name.as_str()) {
            expanded.instantiate(template, inst, sites);
        }
    }
    expanded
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

/// The sites of every template's items by template name; a second template of one name is a
/// problem, and instances use the first (as they take its items).
fn template_sites<'a>(
    spec: &'a ModelSpec,
    occ: &mut Occurrences,
    problems: &mut Vec<Problem>,
) -> BTreeMap<&'a str, TemplateSites> {
    let mut by_name = BTreeMap::new();
    for t in &spec.templates {
        let name_site = occ.site("templates", "name", &t.name);
        let mut sites = |field, key: &str| occ.site("templates", field, key);
        let template_sites = TemplateSites {
            states: t.states.iter().map(|s| sites("name", &s.name)).collect(),
            discretes: t.discretes.iter().map(|d| sites("name", &d.name)).collect(),
            relations: t
                .relations
                .iter()
                .map(|r| sites("target", &r.target))
                .collect(),
        };
        if by_name.contains_key(t.name.as_str()) {
            problems.push((
                ModelErrorKind::DuplicateTemplate {
                    name: t.name.clone(),
                },
                name_site,
            ));
        } else {
            by_name.insert(t.name.as_str(), template_sites);
        }
    }
    by_name
}

/// Whether an instance gives every parameter of its template a value and no other; each
/// mismatch is a problem.
fn arguments_fit(
    template: &TemplateSpec,
    inst: &InstanceSpec,
    inst_site: &Site,
    problems: &mut Vec<Problem>,
) -> bool {
    let n_before = problems.len();
    for param in &template.params {
        if !inst.args.contains_key(param) {
            problems.push((
                ModelErrorKind::MissingArgument {
                    template: template.name.clone(),
                    param: param.clone(),
                },
                inst_site.with(Detail::Field("args")),
            ));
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
        }
    }
    problems.len() == n_before
}

impl Expanded {
    /// Adds a template's items with the instance's arguments substituted.
    fn instantiate(&mut self, template: &TemplateSpec, inst: &InstanceSpec, sites: &TemplateSites) {
        let args = inst
            .args
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(", ");
        let label = format!("{}({args})", template.name);
        let sub = |text: &str| substitute(text, &inst.args);
        for (s, site) in template.states.iter().zip(&sites.states) {
            let item = StateSpec {
                name: sub(&s.name),
                bearing: s.bearing.as_deref().map(sub),
                derivative: s.derivative.as_deref().map(sub),
                says: s.says.as_deref().map(sub),
                doc: sub(&s.doc),
                ..s.clone()
            };
            self.states.push(Sited::instance(item, s, site, &label));
        }
        for (d, site) in template.discretes.iter().zip(&sites.discretes) {
            let item = DiscreteSpec {
                name: sub(&d.name),
                says: d.says.iter().map(|(k, v)| (k.clone(), sub(v))).collect(),
                doc: sub(&d.doc),
                ..d.clone()
            };
            self.discretes.push(Sited::instance(item, d, site, &label));
        }
        for (r, site) in template.relations.iter().zip(&sites.relations) {
            let item = relation_instance(r, &sub);
            self.relations.push(Sited::instance(item, r, site, &label));
        }
    }
}

/// A template's relation with every name in it substituted.
fn relation_instance(r: &RelationSpec, sub: &impl Fn(&str) -> String) -> RelationSpec {
    RelationSpec {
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
                happened: reg.happened.iter().map(|(k, v)| (sub(k), *v)).collect(),
                rates: reg.rates.clone(),
            })
            .collect(),
        otherwise: r.otherwise.clone(),
        landmarks: r
            .landmarks
            .iter()
            .map(|l| LandmarkSpec {
                var: sub(&l.var),
                ..l.clone()
            })
            .collect(),
        doc: sub(&r.doc),
    }
}

fn substitute(text: &str, args: &BTreeMap<String, String>) -> String {
    args.iter().fold(text.to_owned(), |acc, (k, v)| {
        acc.replace(&format!("{{{k}}}"), v)
    })
}
