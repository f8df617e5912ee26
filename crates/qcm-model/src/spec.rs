//! The model file as written: serde types that mirror the RON text, before validation.
//!
//! These types are public so that a model can also be written in Rust (or produced by a learner)
//! and validated by [`crate::Model::from_spec`] like a file.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// A whole model file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// A short name for reports.
    pub name: String,
    /// What the model describes.
    #[serde(default)]
    pub doc: String,
    /// Action variables: what the agent sets.
    #[serde(default)]
    pub actions: Vec<ActionSpec>,
    /// Continuous state variables; each has an implicit derivative `d_<name>`.
    #[serde(default)]
    pub states: Vec<StateSpec>,
    /// Discrete state variables valued by signs; each has an implicit change variable `d_<name>`.
    #[serde(default)]
    pub discretes: Vec<DiscreteSpec>,
    /// Qualitative functions.
    #[serde(default)]
    pub relations: Vec<RelationSpec>,
    /// Sub-graphs declared once (such as the Pole Coordinate Graph) and instantiated per entity.
    #[serde(default)]
    pub templates: Vec<TemplateSpec>,
    /// Instantiations of templates.
    #[serde(default)]
    pub instances: Vec<InstanceSpec>,
}

impl ModelSpec {
    /// The model's variables without its relations (top-level and in templates): what a
    /// learner is told about a world, or a trace's schema.
    pub fn without_relations(&self) -> ModelSpec {
        let mut skeleton = self.clone();
        skeleton.relations.clear();
        for template in &mut skeleton.templates {
            template.relations.clear();
        }
        skeleton
    }
}

/// An action variable.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSpec {
    /// The variable's name.
    pub name: String,
    /// The signs the action can take, as a sign set (`?` = all three, the default).
    #[serde(default = "any_signs")]
    pub values: String,
    /// What each sign means.
    #[serde(default)]
    pub doc: String,
}

/// A continuous state variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpec {
    /// The variable's name.
    pub name: String,
    /// Smallest value the variable takes (default: no bound).
    #[serde(default = "neg_inf")]
    pub min: f64,
    /// Largest value the variable takes (default: no bound).
    #[serde(default = "pos_inf")]
    pub max: f64,
    /// An angle in degrees that wraps from `max` to `min` (such as an orientation in (-180, 180]).
    #[serde(default)]
    pub angle: bool,
    /// Unit of the values, for reports (`m`, `deg`, ...).
    #[serde(default)]
    pub unit: String,
    /// For a distance: the orientation variable that points at the same target; planners may
    /// use it to face the target before approaching (the paper's anti-orbit rule).
    #[serde(default)]
    pub bearing: Option<String>,
    /// The plain-language phrase for reaching a goal on this variable ("go to the red button").
    #[serde(default)]
    pub says: Option<String>,
    /// The state whose value is this one's rate of change, in this one's unit per second (a
    /// position's velocity): the pair is a second-order chain, and a planner may reason over its
    /// momentum (QSIM's `DERIV` constraint). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub derivative: Option<String>,
    /// What the variable is.
    #[serde(default)]
    pub doc: String,
}

/// A discrete state variable, valued by signs (`0` and `+` for a yes/no state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscreteSpec {
    /// The variable's name.
    pub name: String,
    /// The signs the variable can take, as a sign set (default `0+`).
    #[serde(default = "yes_no")]
    pub values: String,
    /// Plain-language phrases for reaching each value, keyed by sign ("0": "remove the wall").
    #[serde(default)]
    pub says: BTreeMap<String, String>,
    /// What the variable is.
    #[serde(default)]
    pub doc: String,
}

/// A qualitative function, possibly contextual.
///
/// The target is either the change `d_<x>` of a state or discrete variable (a dynamic relation:
/// the state integrates it), or a state or discrete variable itself (an instantaneous relation).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelationSpec {
    /// The variable whose sign the function gives.
    pub target: String,
    /// The direct causes, in the order of the truth-table rows' signs.
    #[serde(default)]
    pub parents: Vec<String>,
    /// The operating regions, each with its own truth table. A relation with no context has one
    /// region with an empty `when`.
    pub regions: Vec<RegionSpec>,
    /// The truth table for every part of the context space that no region covers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub otherwise: Option<TableSpec>,
    /// For a learned model: the landmarks of the regions, with their uncertainty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub landmarks: Vec<LandmarkSpec>,
    /// Why the relation holds.
    #[serde(default)]
    pub doc: String,
}

/// A truth table as written: rows of parent signs (one character per parent, `""` for no
/// parents) to an output sign set (`+`, `0`, `-`, or ambiguous such as `0+` or `?`), or to
/// `unknown` for a row that was never observed (a learner writes these; a planner never relies on them).
///
/// Kept as a list of pairs so that a row written twice is reported, not silently merged.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TableSpec(pub Vec<(String, String)>);

impl Serialize for TableSpec {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (row, out) in &self.0 {
            map.serialize_entry(row, out)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for TableSpec {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Rows;
        impl<'de> serde::de::Visitor<'de> for Rows {
            type Value = TableSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a truth table such as {{\"0\": \"-\", \"+\": \"0\"}}")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<TableSpec, A::Error> {
                let mut rows = Vec::new();
                while let Some(entry) = map.next_entry::<String, String>()? {
                    rows.push(entry);
                }
                Ok(TableSpec(rows))
            }
        }
        deserializer.deserialize_map(Rows)
    }
}

/// One operating region: conditions on context variables and the truth table that holds there.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    /// Conditions that all hold in the region, each on one context variable, in the order a
    /// planner pursues them when it must enter the region.
    pub when: Vec<(String, ConditionSpec)>,
    /// The truth table in the region.
    pub table: TableSpec,
    /// For a learned model: the samples behind each row, keyed like the table.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub evidence: BTreeMap<String, Evidence>,
    /// For a learned model: the range of each continuous context variable over the samples in
    /// the region, `(min, max)`. A region's box reaches past its samples (to the next landmark or
    /// the domain's end); a planner can tell where its table was seen from where it is guessed.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub seen: BTreeMap<String, (f64, f64)>,
    /// For a learned event (a discrete variable's change): the range of continuous variables
    /// over the samples where the event happened in the region, `(min, max)`: the region's
    /// context variables and the bearings they declare. A region is where the data cannot tell
    /// the event's absence from its presence; this is where it was seen to happen, which a
    /// planner can aim for (a press seen only with the button straight ahead, although too few
    /// presses were seen to bound the bearing by a landmark).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub happened: BTreeMap<String, (f64, f64)>,
    /// How fast the target changes under each row, keyed like the table: a typical magnitude
    /// per second with its spread (written by hand, or learned as the median of |change| per
    /// second). A row's sign says which way the target moves; its rate says how fast, so that a
    /// planner can take the faster of two rows that both give the needed sign.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub rates: BTreeMap<String, RateSpec>,
}

/// The typical rate of change under one truth-table row.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateSpec {
    /// Typical magnitude of the change, in the target's unit per second (>= 0).
    pub per_s: f64,
    /// Its spread, in the same unit (>= 0): how far rates seen under the row stray from `per_s`
    /// (for a learned row, the median absolute deviation).
    #[serde(default)]
    pub spread: f64,
}

/// How well the samples support one learned truth-table row.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evidence {
    /// Samples that fell in the row.
    pub support: u64,
    /// Share of them with the row's sign, in [0, 1].
    pub purity: f64,
}

/// A learned landmark: where the samples place a border between operating regions.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarkSpec {
    /// The context variable.
    pub var: String,
    /// The border value.
    pub value: f64,
    /// How far from `value` the border may be: the learner states half the stretch where a cut
    /// is likely (without noise, half the gap between the nearest samples on either side that
    /// behave differently), and at least twice the variable's sensor noise as the trace shows
    /// it. The landmark lies within `value +- error`.
    pub error: f64,
}

/// A condition on a context variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ConditionSpec {
    /// The variable lies in `[min, max]`; the bounds are landmarks. `inf` and `-inf` are allowed.
    In(f64, f64),
    /// The variable's sign is in this set (`+`, `0`, `0+`, ...).
    Is(String),
}

/// A sub-graph declared once with parameters, such as the Pole Coordinate Graph of one entity.
///
/// Every string in it may use `{param}` placeholders, replaced by an instance's arguments.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TemplateSpec {
    /// The template's name.
    pub name: String,
    /// The parameter names used as `{param}`.
    pub params: Vec<String>,
    /// State variables of the sub-graph.
    #[serde(default)]
    pub states: Vec<StateSpec>,
    /// Discrete variables of the sub-graph.
    #[serde(default)]
    pub discretes: Vec<DiscreteSpec>,
    /// Relations of the sub-graph.
    #[serde(default)]
    pub relations: Vec<RelationSpec>,
}

/// One instantiation of a template.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    /// The template's name.
    pub template: String,
    /// A value for every parameter.
    pub args: BTreeMap<String, String>,
}

fn any_signs() -> String {
    "?".to_owned()
}

fn yes_no() -> String {
    "0+".to_owned()
}

fn neg_inf() -> f64 {
    f64::NEG_INFINITY
}

fn pos_inf() -> f64 {
    f64::INFINITY
}
