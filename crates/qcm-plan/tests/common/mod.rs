//! What the planner's property tests share: the landmarks their random states are drawn on.

use qcm_algebra::Condition;
use qcm_model::Model;

/// Every finite landmark the model's regions name, per variable index: where a value on a
/// border shared by two regions counts for the first one listed.
pub fn landmarks(model: &Model) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::new(); model.variables().len()];
    for relation in model.relations() {
        for (k, condition) in relation.regions.iter().flat_map(|r| &r.when.conditions) {
            if let Condition::InRange(range) = condition {
                for x in [range.min(), range.max()] {
                    if x.is_finite() {
                        out[k.index()].push(x);
                    }
                }
            }
        }
    }
    out
}
