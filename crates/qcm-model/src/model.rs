//! The validated causal model: variables, relations, operating regions, and the queries planners need.

use std::collections::BTreeMap;

use qcm_algebra::{Domain, Interval, OperatingRegion, Sign, SignSet, TruthTable};

/// An angle in degrees wrapped into (-180, 180]: the difference of two values of an `angle`
/// variable, taken the short way round.
pub fn wrap_deg(x: f64) -> f64 {
    let r = x.rem_euclid(360.0);
    if r > 180.0 { r - 360.0 } else { r }
}

/// Index of a variable in its [`Model`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct VarId(pub(crate) usize);

impl VarId {
    /// The index, for tables of per-variable values.
    pub fn index(self) -> usize {
        self.0
    }
}

/// Index of a relation in its [`Model`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RelId(pub(crate) usize);

impl RelId {
    /// The index in [`Model::relations`].
    pub fn index(self) -> usize {
        self.0
    }
}

/// What role a variable plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    /// Set by the agent.
    Action,
    /// A continuous quantity observed in the world.
    State,
    /// A quantity valued by signs (`0`/`+` for yes/no), observed in the world.
    Discrete,
    /// The time derivative of a state, or the change (event) of a discrete variable.
    Change {
        /// The variable that changes.
        of: VarId,
    },
}

/// One variable of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// Its role.
    pub kind: VarKind,
    /// The values it can take.
    pub domain: Domain,
    /// An angle in degrees that wraps around its domain.
    pub angle: bool,
    /// Unit of the values.
    pub unit: String,
    /// The orientation variable that points at the same target as this distance.
    pub bearing: Option<VarId>,
    /// The state whose value is this one's rate of change per second (a position's velocity),
    /// when the model declares it.
    pub derivative: Option<VarId>,
    /// Its change variable `d_<name>`, for states and discrete variables.
    pub change: Option<VarId>,
    /// Plain-language phrase for reaching any goal on it.
    pub says: Option<String>,
    /// Plain-language phrases for reaching each value of a discrete variable.
    pub says_by_sign: BTreeMap<Sign, String>,
    /// What the variable is.
    pub doc: String,
}

impl Variable {
    /// Whether the variable has a current value in the world (a state or discrete variable).
    pub fn is_observed(&self) -> bool {
        matches!(self.kind, VarKind::State | VarKind::Discrete)
    }

    /// The phrase for reaching a goal on the variable, if the model gives one.
    pub fn phrase(&self, sign: Option<Sign>) -> Option<&str> {
        sign.and_then(|s| self.says_by_sign.get(&s))
            .or(self.says.as_ref())
            .map(String::as_str)
    }
}

/// One operating region of a relation and its truth table.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Where the region holds.
    pub when: OperatingRegion<VarId>,
    /// The qualitative function there.
    pub table: TruthTable,
    /// Where samples were seen in the region, per continuous variable (learned models; empty
    /// for a hand-written one, whose regions hold everywhere they say).
    pub seen: Vec<(VarId, Interval)>,
    /// For a learned event: where it happened in the region, per continuous variable (see
    /// [`crate::spec::RegionSpec::happened`]); empty when not declared.
    pub happened: Vec<(VarId, Interval)>,
    /// The typical rate of the target's change under each row that declares one.
    pub rates: Vec<(Vec<Sign>, Rate)>,
    /// For a learned model: how many samples agree with each row that declares its evidence
    /// (support times purity); empty for a hand-written one.
    pub evidence: Vec<(Vec<Sign>, f64)>,
}

/// How fast a relation's target changes under one row: magnitude per second and its spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rate {
    /// Typical magnitude, in the target's unit per second.
    pub per_s: f64,
    /// Spread of the magnitude, same unit.
    pub spread: f64,
}

impl Region {
    /// Whether a value of `var` lies where the region's table was seen (always, when the
    /// region does not say).
    pub fn seen_at(&self, var: VarId, x: f64) -> bool {
        self.seen
            .iter()
            .find(|(k, _)| *k == var)
            .is_none_or(|(_, range)| range.contains(x))
    }

    /// Whether a row was measured from samples: the region declares evidence for it (a learned
    /// row), which a hand-written row, and a row revised while running, do not.
    pub fn measured(&self, row: &[Sign]) -> bool {
        self.agreeing(row).is_some_and(|n| n > 0.0)
    }

    /// How many samples agree with a row (support times purity), when the region declares its
    /// evidence.
    pub fn agreeing(&self, row: &[Sign]) -> Option<f64> {
        self.evidence
            .iter()
            .find(|(r, _)| r.as_slice() == row)
            .map(|(_, n)| *n)
    }

    /// The declared rate of a row, if any.
    pub fn rate(&self, row: &[Sign]) -> Option<Rate> {
        self.rates
            .iter()
            .find(|(r, _)| r.as_slice() == row)
            .map(|(_, rate)| *rate)
    }
}

/// Which truth table of a relation is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RegionIdx {
    /// One of [`Relation::regions`].
    Listed(usize),
    /// The [`Relation::otherwise`] table.
    Otherwise,
}

/// A qualitative function `Q(target) = QF(Q(parents))`, one truth table per operating region.
#[derive(Debug, Clone, PartialEq)]
pub struct Relation {
    /// The variable whose sign it gives.
    pub target: VarId,
    /// The direct causes, in row order.
    pub parents: Vec<VarId>,
    /// Operating regions in file order.
    pub regions: Vec<Region>,
    /// The table for the rest of the context space.
    pub otherwise: Option<TruthTable>,
    /// The template instance it came from, such as `pcg(e=red)`.
    pub instance: Option<String>,
    /// Why it holds.
    pub doc: String,
    /// For a learned model: where its borders were found, with their uncertainty (the regions'
    /// bounds say the same values, without it).
    pub landmarks: Vec<Landmark>,
}

/// A border a learner found on a context variable: it lies within `value +- error`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    /// The context variable.
    pub var: VarId,
    /// The border value.
    pub value: f64,
    /// Its uncertainty, in the variable's unit.
    pub error: f64,
}

impl Relation {
    /// The active region for the current values (`None` for a missing value where no `otherwise` catches it).
    ///
    /// At a landmark shared by two regions the first listed wins.
    pub fn active(&self, value: impl Fn(VarId) -> Option<f64>) -> Option<RegionIdx> {
        self.regions
            .iter()
            .position(|r| r.when.holds(|k| value(*k)))
            .map(RegionIdx::Listed)
            .or(self.otherwise.as_ref().map(|_| RegionIdx::Otherwise))
    }

    /// A listed region by index (`None` for [`RegionIdx::Otherwise`], which has no conditions).
    pub fn region(&self, region: RegionIdx) -> Option<&Region> {
        match region {
            RegionIdx::Listed(i) => self.regions.get(i),
            RegionIdx::Otherwise => None,
        }
    }

    /// The truth table of a region.
    pub fn table(&self, region: RegionIdx) -> Option<&TruthTable> {
        match region {
            RegionIdx::Listed(i) => self.regions.get(i).map(|r| &r.table),
            RegionIdx::Otherwise => self.otherwise.as_ref(),
        }
    }

    /// Whether the function depends on context (has more than one table, or conditions).
    pub fn is_contextual(&self) -> bool {
        self.regions.len() + usize::from(self.otherwise.is_some()) > 1
            || self.regions.iter().any(|r| !r.when.conditions.is_empty())
    }

    /// The context variables, in order of first mention.
    pub fn context_vars(&self) -> Vec<VarId> {
        let mut vars = Vec::new();
        for (k, _) in self.regions.iter().flat_map(|r| &r.when.conditions) {
            if !vars.contains(k) {
                vars.push(*k);
            }
        }
        vars
    }
}

/// A validated contextual qualitative causal model.
///
/// Build one with [`crate::load_str`] / [`crate::load_file`] from RON, or with [`Model::from_spec`] from code.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// A short name.
    pub name: String,
    /// What it describes.
    pub doc: String,
    pub(crate) variables: Vec<Variable>,
    pub(crate) relations: Vec<Relation>,
    pub(crate) by_name: BTreeMap<String, VarId>,
    pub(crate) relation_of: Vec<Option<RelId>>,
}

impl Model {
    /// Every variable, indexed by [`VarId::index`].
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// Every relation.
    pub fn relations(&self) -> &[Relation] {
        &self.relations
    }

    /// A relation by id.
    pub fn relation(&self, id: RelId) -> &Relation {
        &self.relations[id.0]
    }

    /// Revises what a row of a listed region gives: it may also give `sign` (seen to happen
    /// there, against the table). Returns whether the table changed: not for the
    /// [`RegionIdx::Otherwise`] table, a row the table does not declare, or a sign it already
    /// allows.
    pub fn widen(&mut self, id: RelId, region: RegionIdx, row: &[Sign], sign: Sign) -> bool {
        let RegionIdx::Listed(i) = region else {
            return false;
        };
        let Some(region) = self
            .relations
            .get_mut(id.0)
            .and_then(|r| r.regions.get_mut(i))
        else {
            return false;
        };
        region.table.widen(row, sign)
    }

    /// Revises what a row of a listed region gives only `within` part of it: a copy of the
    /// region narrowed to `within` (the two regions' conditions together), whose row may also
    /// give `sign`, is listed just before it, so that it is the one active there; the rest of
    /// the region is left as it was. Returns the index of the region whose row now gives `sign`:
    /// the region itself when it lies within `within` already (it is widened in place). `None`
    /// when nothing changed: as for [`Self::widen`], or where the two hold nowhere together.
    ///
    /// The copy overlaps its region on purpose: a loaded model's regions partition the context
    /// space, a revised one's are matched in order ([`Relation::active`]: the first that holds),
    /// and the copy differs from the region it narrows only by the sign its row may also give.
    pub fn widen_within(
        &mut self,
        id: RelId,
        region: RegionIdx,
        row: &[Sign],
        sign: Sign,
        within: &OperatingRegion<VarId>,
    ) -> Option<RegionIdx> {
        let RegionIdx::Listed(i) = region else {
            return None;
        };
        let relation = self.relations.get_mut(id.0)?;
        let base = relation.regions.get(i)?;
        let when = base.when.and(within)?;
        if when == base.when {
            return self.widen(id, region, row, sign).then_some(region);
        }
        let mut narrowed = base.clone();
        narrowed.when = when;
        if !narrowed.table.widen(row, sign) {
            return None;
        }
        relation.regions.insert(i, narrowed);
        Some(region)
    }

    /// A variable by id.
    pub fn var(&self, id: VarId) -> &Variable {
        &self.variables[id.0]
    }

    /// A variable's name.
    pub fn name(&self, id: VarId) -> &str {
        &self.variables[id.0].name
    }

    /// A variable's id by name.
    pub fn id(&self, name: &str) -> Option<VarId> {
        self.by_name.get(name).copied()
    }

    /// Every variable id, in declaration order.
    pub fn ids(&self) -> impl Iterator<Item = VarId> + '_ {
        (0..self.variables.len()).map(VarId)
    }

    /// The relation whose target is `id`.
    pub fn relation_for(&self, id: VarId) -> Option<&Relation> {
        self.relation_of[id.0].map(|r| &self.relations[r.0])
    }

    /// The id of the relation whose target is `id`.
    pub fn relation_id_for(&self, id: VarId) -> Option<RelId> {
        self.relation_of[id.0]
    }

    /// The action variables.
    pub fn actions(&self) -> impl Iterator<Item = VarId> + '_ {
        self.ids()
            .filter(|id| self.var(*id).kind == VarKind::Action)
    }

    /// The variables with a value in the world (states and discrete variables): what a caller must supply.
    pub fn observed(&self) -> impl Iterator<Item = VarId> + '_ {
        self.ids().filter(|id| self.var(*id).is_observed())
    }

    /// The signs a sign-valued variable can take (all three for a continuous one).
    pub fn signs_of(&self, id: VarId) -> SignSet {
        match self.var(id).domain {
            Domain::Signs(signs) => signs,
            Domain::Continuous(_) => SignSet::ANY,
        }
    }
}
