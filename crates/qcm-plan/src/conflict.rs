//! Goals that conflict: goal states the model cannot undo once they hold, and regions that would
//! break a goal state for good.

use qcm_algebra::{Condition, Sign};
use qcm_model::{VarId, VarKind};

use crate::goal::{Subgoal, Target};
use crate::plan::Walk;
use crate::planner::Planner;

impl<'m> Planner<'m> {
    /// Whether the model can change `var` with this sign at all: some table of its change
    /// relation yields it.
    pub(crate) fn can_change(&self, var: VarId, sign: Sign) -> bool {
        let Some(relation) = self.change_relation(var) else {
            return false;
        };
        relation.regions.iter().any(|r| r.table.can_yield(sign))
            || relation
                .otherwise
                .as_ref()
                .is_some_and(|t| t.can_yield(sign))
    }

    /// Whether a goal state on a sign-valued variable, once it holds, can never be left: no
    /// table of the variable's change moves it away from the sign.
    pub(crate) fn cannot_undo(&self, goal_state: &Subgoal) -> bool {
        let Target::Sign(sign) = goal_state.target else {
            return false;
        };
        let domain = self.model.signs_of(goal_state.var);
        [Sign::Minus, Sign::Plus].into_iter().all(|away| {
            let next = Sign::of(f64::from(sign.value() + away.value()));
            !domain.contains(next) || next == sign || !self.can_change(goal_state.var, away)
        }) && self.model.var(goal_state.var).kind == VarKind::Discrete
    }

    /// The goal state that a region's conditions break for good: one on a condition's variable
    /// whose target the condition excludes, and from which the model cannot bring the variable
    /// back.
    pub(crate) fn breaks_for_good(
        &self,
        conditions: &[(VarId, Condition)],
        walk: &Walk<'_>,
    ) -> Option<Subgoal> {
        conditions.iter().find_map(|(k, condition)| {
            walk.goal_on(*k).find(|g| match (condition, g.target) {
                (Condition::SignIn(signs), Target::Sign(want)) => {
                    !signs.contains(want)
                        && signs.iter().all(|s| {
                            !self.can_change(*k, Sign::of(f64::from(want.value() - s.value())))
                        })
                }
                (Condition::InRange(range), Target::Approx { value, tolerance }) => {
                    let (lo, hi) = (value - tolerance, value + tolerance);
                    let apart = hi < range.min() || lo > range.max();
                    let back = Sign::of(value - range.nearest(value));
                    apart && !self.model.var(*k).angle && !self.can_change(*k, back)
                }
                (Condition::InRange(range), Target::Range(want)) => {
                    let apart = want.max() < range.min() || want.min() > range.max();
                    let back = Sign::of(want.nearest(range.min()) - range.nearest(want.min()));
                    apart && !self.model.var(*k).angle && !self.can_change(*k, back)
                }
                _ => false,
            })
        })
    }
}
