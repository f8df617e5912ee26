//! Declarations: actions, states and discrete variables, each with its change variable `d_x`,
//! and the bearings that states declare.

use std::collections::BTreeMap;

use qcm_algebra::{Domain, Interval, Sign, SignSet};

use crate::error::ModelErrorKind;
use crate::locate::{Detail, Occurrences, Site};
use crate::model::{VarId, VarKind, Variable};
use crate::spec::{DiscreteSpec, ModelSpec, StateSpec};

use super::Builder;
use super::expand::{Expanded, Sited, expand};

/// The site where variable `name` is declared: its action, state or discrete variable (a change
/// `d_x` is declared with `x`; a name a template makes, in the template).
pub(crate) fn declaration_site(spec: &ModelSpec, name: &str) -> Option<Site> {
    let mut occ = Occurrences::default();
    let expanded = expand(spec, &mut occ, &mut Vec::new());
    let actions: Vec<(String, Site)> = spec
        .actions
        .iter()
        .map(|a| (a.name.clone(), occ.site("actions", "name", &a.name)))
        .collect();
    let declared = expanded
        .states
        .iter()
        .map(|s| (s.item.name.clone(), s.site.clone()))
        .chain(
            expanded
                .discretes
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
            derivative: None,
            change: None,
            says: None,
            says_by_sign: BTreeMap::new(),
            doc: String::new(),
        }
    }
}

impl Builder {
    /// Declares the actions, then the states and discretes (each with its change), then
    /// resolves the bearings, which may name any state.
    pub(super) fn declare_all(
        &mut self,
        spec: &ModelSpec,
        expanded: &Expanded,
        occ: &mut Occurrences,
    ) {
        for action in &spec.actions {
            let site = occ.site("actions", "name", &action.name);
            let values = self.signs(&action.values, &site);
            self.declare(
                Variable::new(&action.name, VarKind::Action, Domain::Signs(values)),
                &site,
            );
        }
        for s in &expanded.states {
            self.declare_state(s);
        }
        for d in &expanded.discretes {
            self.declare_discrete(d);
        }
        for s in &expanded.states {
            self.resolve_bearing(s);
            self.resolve_derivative(s);
        }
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
        let (Some(name), Some(id)) = (&s.item.bearing, self.by_name.get(&s.item.name).copied())
        else {
            return;
        };
        let not_state = ModelErrorKind::BearingNotState {
            name: name.clone(),
            of: s.item.name.clone(),
        };
        if let Some(b) = self.other_state(s, name, "bearing", not_state, |_| true) {
            self.variables[id.0].bearing = Some(b);
        }
    }

    fn resolve_derivative(&mut self, s: &Sited<StateSpec>) {
        let (Some(name), Some(id)) = (&s.item.derivative, self.by_name.get(&s.item.name).copied())
        else {
            return;
        };
        let not_state = ModelErrorKind::DerivativeNotState {
            name: name.clone(),
            of: s.item.name.clone(),
        };
        if let Some(d) = self.other_state(s, name, "derivative", not_state, |d| d != id) {
            self.variables[id.0].derivative = Some(d);
        }
    }

    /// The state variable `name` that state `s` refers to in its field `role`, when it is one
    /// and `allowed`; otherwise the problem is recorded at the field's value: `not_state`, or an
    /// unknown variable.
    fn other_state(
        &mut self,
        s: &Sited<StateSpec>,
        name: &str,
        role: &'static str,
        not_state: ModelErrorKind,
        allowed: impl Fn(VarId) -> bool,
    ) -> Option<VarId> {
        let site = s.site.with(Detail::Field(role));
        let problem = match self.by_name.get(name).copied() {
            Some(v) if self.variables[v.0].kind == VarKind::State && allowed(v) => return Some(v),
            Some(_) => not_state,
            None => ModelErrorKind::UnknownVariable {
                name: name.to_owned(),
                role: format!("the {role} of {}", s.item.name),
            },
        };
        self.problems.push((problem, site));
        None
    }
}
