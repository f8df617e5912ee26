//! The reverse-graph traversal (the paper's Algorithms 1 and 2, as section 5.1 describes them).

use std::cell::RefCell;
use std::cmp::Ordering;

use qcm_algebra::{Condition, Interval, Sign, SignSet};
use qcm_model::{Model, Region, RegionIdx, RelId, Relation, VarId, VarKind, wrap_deg};

use crate::ahead::goes_all_the_way;
use crate::goal::{Goal, Subgoal, Target, remaining};
use crate::plan::{Link, Plan, PlanOptions, Proposal, Reason, State, Via, Walk};
use crate::replan::{Guard, pairwise, reached};

/// A row of an event with fewer than the best-backed row's agreeing samples over this is ordered
/// after it by the evidence; rows backed alike are ordered by how fast they bring the event
/// about.
const EVIDENCE_RATIO: f64 = 4.0;

/// The reverse-graph planner over one model.
///
/// ```
/// use qcm_plan::{Goal, Planner, State, Subgoal, Target};
/// let model = qcm_model::load_str(r#"(
///     name: "heater",
///     actions: [(name: "power", values: "0+")],
///     states: [(name: "temp")],
///     relations: [(target: "d_temp", parents: ["power"], regions: [(when: [], table: {"0": "-", "+": "+"})])],
/// )"#, "heater.ron").unwrap();
/// let goal = Goal(vec![Subgoal::new(&model, "temp", Target::Approx { value: 21.0, tolerance: 0.5 }).unwrap()]);
/// let state = State::from_fn(&model, |_| Some(18.0));
/// let plan = Planner::new(&model).plan(&goal, &state);
/// assert_eq!(plan.proposals[0].sign.to_string(), "+");
/// assert_eq!(plan.proposals[0].chain.len(), 3); // temp -> d_temp -> power
/// ```
#[derive(Debug, Clone)]
pub struct Planner<'m> {
    pub(crate) model: &'m Model,
    pub(crate) options: PlanOptions,
    /// Per relation: the values the face-first check reads (its contexts, and those of the
    /// changes of its sign conditions' variables), computed once.
    pub(crate) face_reads: Vec<Vec<VarId>>,
    /// Per relation and region: for a learned event region, its range conditions narrowed to
    /// the middle of where its events happened ([`event_core`]); `None` elsewhere.
    pub(crate) cores: Vec<Vec<Option<Conditions>>>,
    /// Per variable: the distances that declare it as their bearing, computed once.
    pub(crate) bearing_of: Vec<Vec<VarId>>,
}

impl<'m> Planner<'m> {
    /// A planner with default options.
    pub fn new(model: &'m Model) -> Planner<'m> {
        Planner::with_options(model, PlanOptions::default())
    }

    /// A planner with the given options.
    pub fn with_options(model: &'m Model, options: PlanOptions) -> Planner<'m> {
        let face_reads = model
            .relations()
            .iter()
            .map(|relation| {
                let mut reads = relation.context_vars();
                for (k, condition) in relation.regions.iter().flat_map(|r| &r.when.conditions) {
                    let change = model.var(*k).change.and_then(|c| model.relation_for(c));
                    if let (Condition::SignIn(_), Some(r)) = (condition, change) {
                        for v in r.context_vars() {
                            if !reads.contains(&v) {
                                reads.push(v);
                            }
                        }
                    }
                }
                reads
            })
            .collect();
        let mut bearing_of = vec![Vec::new(); model.variables().len()];
        for id in model.observed() {
            if let Some(bearing) = model.var(id).bearing {
                bearing_of[bearing.index()].push(id);
            }
        }
        let cores = model
            .relations()
            .iter()
            .map(|relation| {
                relation
                    .regions
                    .iter()
                    .map(|region| event_core(model, region, options.step_s))
                    .collect()
            })
            .collect();
        Planner {
            model,
            options,
            face_reads,
            cores,
            bearing_of,
        }
    }

    /// The model planned over.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// Algorithm 1: runs the reverse traversal from every goal state that does not hold yet.
    ///
    /// Goal states that the model cannot undo once they hold (a latch) are pursued first, in
    /// the order given, then the others in the order given: what cannot be undone must not wait
    /// for what it would disturb. The region a subgoal asks to enter is never one that breaks a
    /// goal state the model could not restore afterwards: such goals conflict, and the branch
    /// is reported as [`Reason::Conflict`].
    pub fn plan(&self, goal: &Goal, state: &State) -> Plan {
        self.plan_recording(goal, state, None)
    }

    /// [`Self::plan`], recording in `guards` every reading of the state that the state's cells
    /// do not decide (see [`crate::Replanner`]).
    pub(crate) fn plan_recording(
        &self,
        goal: &Goal,
        state: &State,
        guards: Option<&RefCell<Vec<(usize, Guard)>>>,
    ) -> Plan {
        let mut plan = Plan {
            attained: true,
            ..Plan::default()
        };
        // What every branch asks of the goal, once: which goal states hold, and which are on
        // a variable.
        let holding: Vec<bool> = goal.0.iter().map(|g| self.holds(g, state)).collect();
        let attained: Vec<Subgoal> = (goal.0.iter().zip(&holding))
            .filter_map(|(g, h)| h.then_some(*g))
            .collect();
        let mut by_var: Vec<(VarId, usize)> =
            goal.0.iter().enumerate().map(|(i, g)| (g.var, i)).collect();
        by_var.sort_unstable();
        let walk = Walk {
            goal: &goal.0,
            attained: &attained,
            holding: &holding,
            by_var: &by_var,
            guards,
            ..Walk::of(state)
        };
        let latched = goal.0.iter().filter(|g| self.cannot_undo(g));
        let rest = goal.0.iter().filter(|g| !self.cannot_undo(g));
        for goal_state in latched.chain(rest) {
            if self.holds_in(goal_state, &walk, &plan) {
                continue;
            }
            plan.attained = false;
            let mut chain = vec![Link {
                subgoal: *goal_state,
                via: Via::Goal,
            }];
            self.reverse(&mut chain, &walk, &mut plan);
        }
        plan
    }

    /// Whether a goal state holds in `state` (a change or action goal never "holds": it is a wish).
    pub fn holds(&self, subgoal: &Subgoal, state: &State) -> bool {
        let var = self.model.var(subgoal.var);
        var.is_observed()
            && state
                .get(subgoal.var)
                .is_some_and(|x| remaining(subgoal.target, x, var.angle).is_none())
    }

    /// [`Self::holds`] within a traversal, recorded as a guard.
    pub(crate) fn holds_in(&self, subgoal: &Subgoal, state: &Walk<'_>, plan: &Plan) -> bool {
        let holds = self.holds(subgoal, state);
        state.record(plan, || Guard::Holds {
            subgoal: *subgoal,
            holds,
        });
        holds
    }

    /// How far the current value of `var` is from `target` (see [`remaining`]) within a
    /// traversal, recorded as a guard: what the traversal reads of it (the step's sign, where it
    /// ends) is what the guard checks.
    pub(crate) fn remaining_in(
        &self,
        var: VarId,
        target: Target,
        current: f64,
        state: &Walk<'_>,
        plan: &Plan,
    ) -> Option<f64> {
        let step = remaining(target, current, self.model.var(var).angle);
        state.record(plan, || Guard::Remaining {
            var,
            target,
            seen: reached(current, step),
        });
        step
    }

    /// Algorithm 2 (inverseGraph) from the last link of `chain`.
    pub(crate) fn reverse(&self, chain: &mut Vec<Link>, state: &Walk<'_>, plan: &mut Plan) {
        let Some(&Link { subgoal, .. }) = chain.last() else {
            return;
        };
        if let Some(reason) = self.cut(chain) {
            plan.block(chain, reason);
            return;
        }
        let var = self.model.var(subgoal.var);
        match (var.kind, subgoal.target) {
            (VarKind::Action, Target::Sign(sign)) => {
                if self.model.signs_of(subgoal.var).contains(sign) {
                    plan.proposals.push(Proposal {
                        action: subgoal.var,
                        sign,
                        chain: chain.clone(),
                    });
                } else {
                    plan.block(chain, Reason::ActionCannot { sign });
                }
            }
            (VarKind::Change { .. }, Target::Sign(sign)) => {
                self.through_relation(chain, sign, state, plan)
            }
            (VarKind::State | VarKind::Discrete, target) => {
                let Some(current) = state.get(subgoal.var) else {
                    plan.block(chain, Reason::NoValue { var: subgoal.var });
                    return;
                };
                let Some(step) = self.remaining_in(subgoal.var, target, current, state, plan)
                else {
                    return;
                };
                // A value set by an instantaneous relation is reached through its parents' values:
                // the relation gives signs, so the target becomes the sign it needs.
                if self.model.relation_for(subgoal.var).is_some() {
                    match sign_needed(target, current) {
                        Some(sign) => self.through_relation(chain, sign, state, plan),
                        None => plan.block(chain, Reason::BeyondSigns),
                    }
                    return;
                }
                if self.options.momentum && var.derivative.is_some() {
                    let choice = self.momentum_choice(subgoal.var, target, state);
                    state.record(plan, || Guard::Momentum {
                        var: subgoal.var,
                        target,
                        choice,
                    });
                    if let Some(momentum) = choice {
                        self.swing(chain, subgoal.var, momentum, state, plan);
                        return;
                    }
                }
                let desired = Sign::of(step);
                let Some(change) = var.change else {
                    plan.block(chain, Reason::NoRelation);
                    return;
                };
                if !var.angle
                    && self.clear_ahead(
                        chain,
                        subgoal.var,
                        change,
                        (current, current + step),
                        state,
                        plan,
                    )
                {
                    return;
                }
                if self.face_first(chain, subgoal.var, change, desired, state, plan) {
                    return;
                }
                let before = (plan.proposals.len(), plan.waiting.len());
                self.follow(
                    chain,
                    Subgoal {
                        var: change,
                        target: Target::Sign(desired),
                    },
                    Via::Change,
                    state,
                    plan,
                );
                // An angle reaches its target the other way round too: where the model knows no
                // way to move it the short way from here (a learned band where that turn was
                // never seen), it is moved the long way.
                if var.angle
                    && desired != Sign::Zero
                    && (plan.proposals.len(), plan.waiting.len()) == before
                {
                    self.follow(
                        chain,
                        Subgoal {
                            var: change,
                            target: Target::Sign(-desired),
                        },
                        Via::Change,
                        state,
                        plan,
                    );
                }
            }
            // Ranges or values asked of an action or a change are rejected when goals are built;
            // one that arrives anyway is a branch with nothing to do.
            _ => plan.block(chain, Reason::NoRelation),
        }
    }

    /// Why the chain must stop at its last link: its subgoal is already on the chain (a loop),
    /// or the chain is longer than [`PlanOptions::max_depth`].
    pub(crate) fn cut(&self, chain: &[Link]) -> Option<Reason> {
        let (last, earlier) = chain.split_last()?;
        if earlier.iter().any(|l| l.subgoal == last.subgoal) {
            Some(Reason::Loop)
        } else if chain.len() > self.options.max_depth {
            Some(Reason::TooDeep)
        } else {
            None
        }
    }

    pub(crate) fn follow(
        &self,
        chain: &mut Vec<Link>,
        subgoal: Subgoal,
        via: Via,
        state: &Walk<'_>,
        plan: &mut Plan,
    ) {
        chain.push(Link { subgoal, via });
        self.reverse(chain, state, plan);
        chain.pop();
    }

    /// Whether every parent of a truth-table row has the row's sign in the state, each
    /// reading recorded as a guard; an action never has one, and a row of no parents always holds.
    fn row_holds(&self, relation: &Relation, row: &[Sign], state: &Walk<'_>, plan: &Plan) -> bool {
        relation.parents.iter().zip(row).all(|(parent, sign)| {
            let subgoal = Subgoal {
                var: *parent,
                target: Target::Sign(*sign),
            };
            self.model.var(*parent).is_observed() && self.holds_in(&subgoal, state, plan)
        })
    }

    /// Subgoals that meet the given region conditions, in the order listed.
    pub(crate) fn pursue(
        &self,
        chain: &mut Vec<Link>,
        unmet: &[&(VarId, Condition)],
        via: Via,
        state: &Walk<'_>,
        plan: &mut Plan,
    ) {
        for (ctx, condition) in unmet {
            let target = condition_target(condition, state.get(*ctx));
            self.follow(chain, Subgoal { var: *ctx, target }, via, state, plan);
        }
    }

    /// A desired sign on the target of a relation: Qinverse in the active region when it can give
    /// the sign, otherwise subgoals that move the state into a region that can (getContext).
    pub(crate) fn through_relation(
        &self,
        chain: &mut Vec<Link>,
        sign: Sign,
        state: &Walk<'_>,
        plan: &mut Plan,
    ) {
        let Some(last) = chain.last().map(|l| l.subgoal.var) else {
            return;
        };
        let (Some(rel_id), Some(relation)) = (
            self.model.relation_id_for(last),
            self.model.relation_for(last),
        ) else {
            plan.block(chain, Reason::NoRelation);
            return;
        };
        let value = |k: VarId| state.get(k);
        let Some(region) = relation.active(value) else {
            let var = relation
                .context_vars()
                .into_iter()
                .find(|k| state.get(*k).is_none())
                .unwrap_or(last);
            plan.block(chain, Reason::NoValue { var });
            return;
        };
        // A learned event is sought where it was seen to happen: in its region but short of
        // the middle of where its events happened, the state moves there first; but not back
        // along a value that every row bringing the event about moves away from there (a turn
        // that frees the bumper turns the bearing out of the middle, and would be pulled back
        // every step).
        let mut rows = relation
            .table(region)
            .map(|t| t.inverse(sign))
            .unwrap_or_default();
        if let Some(core) = self.core(rel_id, region)
            && !rows.is_empty()
        {
            let unmet: Vec<_> = unmet_in(core, |k| state.get(k))
                .into_iter()
                .filter(|(k, condition)| !self.moves_away(*k, condition, relation, &rows, state))
                .collect();
            if !unmet.is_empty() {
                let via = Via::Context {
                    relation: rel_id,
                    region,
                };
                self.pursue(chain, &unmet, via, state, plan);
                return;
            }
        }
        if rows.len() > 1 {
            // The row that gets furthest first (see `rooms`). A stable sort keeps the table's
            // order among equals.
            let entering = self.entering(chain);
            let room = self.rooms(relation, region, &rows, entering, state);
            state.record(plan, || Guard::Room {
                relation: rel_id,
                region,
                rows: rows.clone(),
                entering,
                order: pairwise(&room),
            });
            // Approaching a distance that declares a bearing, a row that turns the bearing fast
            // (swinging a carried load round) loses the straight line the reach rule faced
            // along: the rows that move the bearing least come first (by its declared rate
            // under each row; where a rate is missing this criterion says nothing).
            let bearing = match self.model.var(last).kind {
                VarKind::Change { of } => self.model.var(of).bearing,
                _ => None,
            };
            let swing: Vec<f64> = rows
                .iter()
                .map(|row| bearing.map_or(0.0, |b| self.rate_of(b, relation, row, state)))
                .collect();
            let swing = if swing.iter().all(|r| r.is_finite()) {
                swing
            } else {
                vec![0.0; rows.len()]
            };
            // A row that moves the variable of a goal state that holds now would undo it: rows
            // that leave the attained goal states be come first.
            state.record(plan, || Guard::Holding(state.holding.to_vec()));
            let attained = state.attained;
            let disturbs: Vec<bool> = rows
                .iter()
                .map(|row| {
                    attained.iter().any(|g| {
                        self.effect(g.var, relation, row, state)
                            .and_then(|o| o.single())
                            .is_some_and(|s| s != Sign::Zero)
                    })
                })
                .collect();
            // The row more samples agree with (a learned model's evidence; a hand-written model
            // declares none, and this criterion says nothing): for an event (the change of a
            // discrete value, read from the stays that brought it about) before the room, since
            // how long a row keeps the state in the region says little of whether the event
            // comes; for a flow, among rows otherwise alike.
            let event = matches!(
                self.model.var(last).kind,
                VarKind::Change { of } if self.model.var(of).kind == VarKind::Discrete
            );
            let backing: Vec<f64> = rows
                .iter()
                .map(|row| {
                    relation
                        .region(region)
                        .and_then(|r| r.agreeing(row))
                        .unwrap_or(0.0)
                })
                .collect();
            // For an event the evidence goes before the room only where it is clear: rows with
            // less than a fourth of the best-backed row's agreeing samples come last. Among rows
            // the data back alike, the faster (a learned event's rate: how often it happens
            // under the row) goes first, as for a flow.
            let best_backed = backing.iter().copied().fold(0.0, f64::max);
            let thin: Vec<bool> = backing
                .iter()
                .map(|b| b * EVIDENCE_RATIO < best_backed)
                .collect();
            // Short of the middle of where a learned event happened, on a value that every row
            // bringing it about moves away from (so the middle is not sought first): the row
            // that moves it away slowest keeps the state near where the event came.
            let outside: Vec<VarId> = self
                .core(rel_id, region)
                .map(|core| unmet_in(core, |k| state.get(k)))
                .unwrap_or_default()
                .into_iter()
                .filter(|(_, c)| matches!(c, Condition::InRange(_)))
                .map(|(k, _)| *k)
                .collect();
            let leaving: Vec<f64> = rows
                .iter()
                .map(|row| {
                    outside
                        .iter()
                        .map(|k| self.rate_of(*k, relation, row, state))
                        .sum()
                })
                .collect();
            let mut order: Vec<usize> = (0..rows.len()).collect();
            order.sort_by(|a, b| {
                let backed = backing[*b].total_cmp(&backing[*a]);
                disturbs[*a]
                    .cmp(&disturbs[*b])
                    .then(if event {
                        thin[*a].cmp(&thin[*b])
                    } else {
                        Ordering::Equal
                    })
                    .then(leaving[*a].total_cmp(&leaving[*b]))
                    .then(swing[*a].total_cmp(&swing[*b]))
                    .then(room[*b].total_cmp(&room[*a]))
                    .then(backed)
            });
            rows = order.into_iter().map(|i| rows[i].clone()).collect();
        }
        if rows
            .iter()
            .any(|row| self.row_holds(relation, row, state, plan))
        {
            // A row whose parents all have their signs where the state is (a relation without
            // parents, or one on values only) yields the sign now: the world brings it about
            // with no action (a reflex, a latch, a value that drives itself).
            plan.waiting.push(chain.clone());
            return;
        }
        if !rows.is_empty() {
            // Each (parent, sign) once, however many rows ask for it.
            let mut asked: Vec<(VarId, Sign)> = Vec::new();
            for row in rows {
                for (parent, parent_sign) in relation.parents.iter().zip(row) {
                    if asked.contains(&(*parent, parent_sign)) {
                        continue;
                    }
                    asked.push((*parent, parent_sign));
                    let subgoal = Subgoal {
                        var: *parent,
                        target: Target::Sign(parent_sign),
                    };
                    self.follow(
                        chain,
                        subgoal,
                        Via::Inverse {
                            relation: rel_id,
                            region,
                        },
                        state,
                        plan,
                    );
                }
            }
            return;
        }
        // getContext: the region that yields the sign with the fewest conditions still to meet.
        // A region that needs the changing variable itself elsewhere first cannot be entered
        // by changing it (that is the change sought): it is taken only when nothing else can.
        let changing = match self.model.var(last).kind {
            VarKind::Change { of } => Some(of),
            _ => None,
        };
        // Where the changing value is headed, when it has a target of its own on the chain.
        let heading = changing.and_then(|x| {
            let link = chain.iter().rev().find(|l| l.subgoal.var == x)?;
            let now = state.get(x)?;
            let var = self.model.var(x);
            let step = self.remaining_in(x, link.subgoal.target, now, state, plan)?;
            (!var.angle).then_some((x, now, now + step))
        });
        // One pass: each yielding region's unmet conditions are computed once; the key puts
        // regions that need the changing variable itself last, then regions from which the
        // value cannot go all the way to its target, then fewest unmet first.
        let mut conflict = None;
        let best = relation
            .regions
            .iter()
            .enumerate()
            .filter(|(_, r)| r.table.can_yield(sign))
            .filter(
                |(_, r)| match self.breaks_for_good(&r.when.conditions, state) {
                    Some(goal) => {
                        conflict = Some(goal);
                        false
                    }
                    None => true,
                },
            )
            .map(|(idx, r)| {
                let conditions = self
                    .core(rel_id, RegionIdx::Listed(idx))
                    .unwrap_or(&r.when.conditions);
                (idx, unmet_in(conditions, value))
            })
            // A region whose conditions all hold, yet that is not the active one, is entered off
            // a landmark it shares with an earlier region (below); one that holds the state
            // inside, not on a border, lies under an earlier region that overlaps it (a
            // revision's narrowed copy, see `Model::widen_within`) and cannot be entered here.
            .filter(|(idx, unmet)| {
                !unmet.is_empty() || on_a_border(&relation.regions[*idx].when.conditions, value)
            })
            .min_by_key(|(idx, unmet)| {
                let stops = heading.is_some_and(|(x, from, to)| {
                    !goes_all_the_way(relation, unmet, x, (from, to), sign, state)
                });
                // A sliver (a range narrower than one control step of its value) is left the
                // step after it is entered: of regions otherwise alike, it comes last.
                let sliver = unmet.iter().any(|(k, condition)| {
                    matches!(condition, Condition::InRange(range)
                        if range.max() - range.min() < self.step_of(*k))
                });
                // A condition that no row of its change can work on where the state is (the
                // change waits for other conditions first: a held object's distance to where it
                // goes, while nothing is held) is further off than one a row can work on now.
                let indirect = unmet
                    .iter()
                    .filter(|(k, condition)| !self.workable(*k, condition, state))
                    .count();
                // A region every row of which would take the state back out the way it came in
                // (see `bounces`) is a way back, not on: after regions that are ways on.
                let bounces = self.bounces(relation, *idx, sign, unmet, state);
                (
                    unmet.iter().any(|(k, _)| Some(*k) == changing),
                    stops,
                    bounces,
                    indirect,
                    unmet.len(),
                    sliver,
                )
            });
        let Some((region_idx, unmet)) = best else {
            let only_otherwise = relation
                .otherwise
                .as_ref()
                .is_some_and(|t| t.can_yield(sign));
            let reason = if let Some(goal) = conflict {
                Reason::Conflict {
                    relation: rel_id,
                    sign,
                    goal,
                }
            } else if only_otherwise {
                Reason::OnlyOtherwiseYields {
                    relation: rel_id,
                    sign,
                }
            } else {
                Reason::NoRegionYields {
                    relation: rel_id,
                    sign,
                }
            };
            plan.block(chain, reason);
            return;
        };
        let via = Via::Context {
            relation: rel_id,
            region: RegionIdx::Listed(region_idx),
        };
        if unmet.is_empty() {
            // Every condition holds, yet the region is not the active one: the value sits on a
            // landmark it shares with a region listed earlier, which owns the landmark (see
            // `Relation::active`). The way in is off the landmark, into this region.
            self.off_the_landmark(
                chain,
                &relation.regions[region_idx].when.conditions,
                via,
                state,
                plan,
            );
            return;
        }
        self.pursue(chain, &unmet, via, state, plan);
    }

    /// Whether some row of the active region of `k`'s change gives the sign that moves `k`
    /// toward `condition` where the state is.
    fn workable(&self, k: VarId, condition: &Condition, state: &Walk<'_>) -> bool {
        let Some(x) = state.get(k) else {
            return false;
        };
        let Some(step) = self.step_toward(k, condition, x) else {
            return true;
        };
        let sign = Sign::of(step);
        self.change_relation(k)
            .and_then(|r| r.table(r.active(|v| state.get(v))?))
            .is_some_and(|t| t.can_yield(sign))
    }

    /// How far `k`, now at `x`, must move to meet `condition`, the way the traversal takes it
    /// (see [`remaining`]; the shorter way round for an angle); `None` where it holds.
    fn step_toward(&self, k: VarId, condition: &Condition, x: f64) -> Option<f64> {
        remaining(
            condition_target(condition, Some(x)),
            x,
            self.model.var(k).angle,
        )
    }

    /// The relation of `var`'s change, where the model has one.
    pub(crate) fn change_relation(&self, var: VarId) -> Option<&'m Relation> {
        self.model.relation_for(self.model.var(var).change?)
    }

    /// How far `var` moves in one control step at its fastest declared rate (0 without
    /// [`PlanOptions::step_s`]).
    fn step_of(&self, var: VarId) -> f64 {
        step_of(self.model, self.options.step_s, var)
    }

    /// Whether region `idx` of `relation` is a way back rather than a way on, for the change
    /// `sign`: for one of its `unmet` range bounds, every row of the region that gives the sign
    /// moves the bound's value back the way the state comes from, where the state enters the
    /// range, at least half as fast as the fastest row brings it in. The region is then left by
    /// the border it is entered by, about as soon as it is entered: turning toward a place
    /// swings a held load nearer it only until the place is ahead, and a region entered from
    /// there by turning away, to be worked by turning back, leaves the load where it was. (A
    /// drive that moves a bearing back slowly while a turn brought it in keeps the state in the
    /// region for most of the time: a way on.) Rates a model does not declare count as alike.
    pub(crate) fn bounces(
        &self,
        relation: &Relation,
        idx: usize,
        sign: Sign,
        unmet: &[&(VarId, Condition)],
        state: &Walk<'_>,
    ) -> bool {
        let rows = relation.regions[idx].table.inverse(sign);
        !rows.is_empty()
            && unmet.iter().any(|(k, condition)| {
                let (Condition::InRange(range), Some(x)) = (condition, state.get(*k)) else {
                    return false;
                };
                let Some(step) = self.step_toward(*k, condition, x).filter(|s| *s != 0.0) else {
                    return false;
                };
                let toward = Sign::of(step);
                // The fastest way in: the rows of the value's change that move it toward the
                // range where the state is.
                let Some(k_relation) = self.change_relation(*k) else {
                    return false;
                };
                let way_in = k_relation
                    .active(|v| state.get(v))
                    .and_then(|r| k_relation.table(r))
                    .map(|t| t.inverse(toward))
                    .unwrap_or_default()
                    .iter()
                    .map(|row| self.rate_of(*k, k_relation, row, state))
                    .fold(0.0, f64::max);
                // Just inside the range, at the border the state crosses.
                let inside = (range.max() - range.min()).min(1e-6) / 2.0;
                let entry = x + step + inside.copysign(step);
                let entry = if self.model.var(*k).angle {
                    wrap_deg(entry)
                } else {
                    entry
                };
                let mut overlay = state.overlay.to_vec();
                overlay.push((*k, entry));
                let entered = Walk {
                    overlay: &overlay,
                    ..*state
                };
                let back = SignSet::from(-toward);
                let as_fast =
                    |rate: f64| !rate.is_finite() || !way_in.is_finite() || rate >= way_in / 2.0;
                way_in > 0.0
                    && rows.iter().all(|row| {
                        self.effect(*k, relation, row, &entered) == Some(back)
                            && as_fast(self.rate_of(*k, relation, row, &entered))
                    })
            })
    }

    /// Whether every one of `rows` (of `relation`) moves `k` away from the range of `condition`
    /// where the state is (below it and moving down, or above it and moving up); `false` when
    /// there is no row, or one leaves `k` be or may move it toward the range.
    fn moves_away(
        &self,
        k: VarId,
        condition: &Condition,
        relation: &Relation,
        rows: &[Vec<Sign>],
        state: &Walk<'_>,
    ) -> bool {
        let (Condition::InRange(range), Some(x)) = (condition, state.get(k)) else {
            return false;
        };
        let away = if x < range.min() {
            Sign::Minus
        } else if x > range.max() {
            Sign::Plus
        } else {
            return false;
        };
        !rows.is_empty()
            && rows.iter().all(|row| {
                self.effect(k, relation, row, state)
                    .is_some_and(|moves| moves == SignSet::from(away))
            })
    }

    /// The narrowed conditions of a learned event region ([`Planner::cores`]), if it has any.
    pub(crate) fn core(&self, relation: RelId, region: RegionIdx) -> Option<&[(VarId, Condition)]> {
        let RegionIdx::Listed(i) = region else {
            return None;
        };
        self.cores.get(relation.index())?.get(i)?.as_deref()
    }

    /// Subgoals that move values sitting on a landmark of `conditions` into the range beyond it:
    /// the change of each such value gets the sign that leads inside. Where no value can be
    /// moved so, the branch is blocked ([`Reason::OnLandmark`]).
    pub(crate) fn off_the_landmark(
        &self,
        chain: &mut Vec<Link>,
        conditions: &[(VarId, Condition)],
        via: Via,
        state: &Walk<'_>,
        plan: &mut Plan,
    ) {
        let before = (plan.proposals.len(), plan.blocked.len(), plan.waiting.len());
        for (k, condition) in conditions {
            let (Condition::InRange(range), Some(x), Some(change)) =
                (condition, state.get(*k), self.model.var(*k).change)
            else {
                continue;
            };
            let inward = if x == range.min() && range.max() > x {
                Sign::Plus
            } else if x == range.max() && range.min() < x {
                Sign::Minus
            } else {
                continue;
            };
            let subgoal = Subgoal {
                var: change,
                target: Target::Sign(inward),
            };
            self.follow(chain, subgoal, via, state, plan);
        }
        if (plan.proposals.len(), plan.blocked.len(), plan.waiting.len()) == before {
            plan.block(chain, Reason::OnLandmark);
        }
    }
}

/// The target that meets a region's condition from the current value: its range, or the sign
/// of the set nearest the current one.
fn condition_target(condition: &Condition, current: Option<f64>) -> Target {
    match condition {
        Condition::InRange(range) => Target::Range(*range),
        Condition::SignIn(signs) => Target::Sign(nearest_sign(*signs, current)),
    }
}

/// The sign of a set closest to the current value's sign (a set of one gives its sign).
pub(crate) fn nearest_sign(signs: SignSet, current: Option<f64>) -> Sign {
    let now = current.map_or(0, |x| Sign::of(x).value());
    signs
        .iter()
        .min_by_key(|s| (s.value() - now).abs())
        .unwrap_or(Sign::Zero)
}

/// The sign an instantaneous target needs: the sign of the values the target accepts that is
/// nearest to the current one; `None` when the current sign is acceptable but the magnitude is not.
pub(crate) fn sign_needed(target: Target, current: f64) -> Option<Sign> {
    let accepted: Vec<Sign> = match target {
        Target::Sign(sign) => vec![sign],
        Target::Approx { value, tolerance } => Sign::ALL
            .into_iter()
            .filter(|s| sign_interval_meets(*s, value - tolerance, value + tolerance))
            .collect(),
        Target::Range(range) => Sign::ALL
            .into_iter()
            .filter(|s| sign_interval_meets(*s, range.min(), range.max()))
            .collect(),
    };
    let now = Sign::of(current);
    if accepted.contains(&now) {
        return None;
    }
    accepted
        .into_iter()
        .min_by_key(|s| (s.value() - now.value()).abs())
}

/// Whether some value of sign `s` lies in `[lo, hi]`.
pub(crate) fn sign_interval_meets(s: Sign, lo: f64, hi: f64) -> bool {
    match s {
        Sign::Minus => lo < 0.0,
        Sign::Zero => lo <= 0.0 && 0.0 <= hi,
        Sign::Plus => hi > 0.0,
    }
}

/// The conditions that do not hold where `value` says, in order (as
/// [`qcm_algebra::OperatingRegion::unmet`], for a region's narrowed conditions too).
fn unmet_in(
    conditions: &[(VarId, Condition)],
    value: impl Fn(VarId) -> Option<f64>,
) -> Vec<&(VarId, Condition)> {
    conditions
        .iter()
        .filter(|(k, c)| !value(*k).is_some_and(|x| c.holds(x)))
        .collect()
}

/// Whether a value sits on an end of the range of one of `conditions`.
fn on_a_border(conditions: &[(VarId, Condition)], value: impl Fn(VarId) -> Option<f64>) -> bool {
    conditions.iter().any(|(k, condition)| {
        matches!((condition, value(*k)), (Condition::InRange(range), Some(x))
            if x == range.min() || x == range.max())
    })
}

/// A region's conditions, by variable.
pub(crate) type Conditions = Vec<(VarId, Condition)>;

/// The conditions of a learned event region with each range narrowed to the middle of where its
/// events happened ([`qcm_model::Region::happened`]): the middle half of the stretch that the
/// range and the events share, where that half is still more than two control steps of the
/// value's fastest declared rate wide (else the whole shared stretch, and where even that is
/// narrower, two control steps round its middle inside the range). The edges of that stretch
/// are where the few events seen happened last; arriving there, the event may not come, and the
/// region's table claims it for every action alike. `None` when nothing narrows.
fn event_core(model: &Model, region: &Region, step_s: Option<f64>) -> Option<Conditions> {
    if region.happened.is_empty() {
        return None;
    }
    let mut narrowed = false;
    let conditions = region
        .when
        .conditions
        .iter()
        .map(|(k, condition)| {
            let (Condition::InRange(range), Some((_, seen))) =
                (condition, region.happened.iter().find(|(v, _)| v == k))
            else {
                return (*k, *condition);
            };
            let (lo, hi) = (range.min().max(seen.min()), range.max().min(seen.max()));
            if lo >= hi || (model.var(*k).angle && hi - lo > 180.0) {
                return (*k, *condition);
            }
            let floor = 2.0 * step_of(model, step_s, *k);
            let quarter = (hi - lo) / 4.0;
            let (lo, hi) = if 2.0 * quarter > floor {
                (lo + quarter, hi - quarter)
            } else if hi - lo >= floor {
                (lo, hi)
            } else {
                // Narrower than two control steps (one or two events seen, at one value): a
                // target no step can land in. Two steps round its middle, within the range.
                let middle = (lo + hi) / 2.0;
                (
                    range.min().max(middle - floor / 2.0),
                    range.max().min(middle + floor / 2.0),
                )
            };
            match Interval::new(lo, hi) {
                Ok(core) if core != *range => {
                    narrowed = true;
                    (*k, Condition::InRange(core))
                }
                _ => (*k, *condition),
            }
        })
        .collect();
    narrowed.then_some(conditions)
}

/// How far `var` moves in one control step of `step_s` at its fastest declared rate (0 without
/// a step).
fn step_of(model: &Model, step_s: Option<f64>, var: VarId) -> f64 {
    step_s.map_or(0.0, |dt| fastest_rate(model, var) * dt)
}

/// The fastest rate declared for any row of `var`'s change, anywhere (0 when none is).
fn fastest_rate(model: &Model, var: VarId) -> f64 {
    model
        .var(var)
        .change
        .and_then(|c| model.relation_for(c))
        .into_iter()
        .flat_map(|r| &r.regions)
        .flat_map(|r| &r.rates)
        .map(|(_, rate)| rate.per_s)
        .fold(0.0, f64::max)
}
