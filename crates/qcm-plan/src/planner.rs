//! The reverse-graph traversal (the paper's Algorithms 1 and 2, as section 5.1 describes them).

use qcm_algebra::{Condition, Sign, SignSet};
use qcm_model::{Model, RegionIdx, RelId, Relation, VarId, VarKind, wrap_deg};

use crate::goal::{Goal, Subgoal, Target, remaining};

/// Current values of the observed variables, indexed by [`VarId::index`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct State {
    values: Vec<Option<f64>>,
}

impl State {
    /// A state with a value for every observed variable that `value` knows by name.
    pub fn from_fn(model: &Model, mut value: impl FnMut(&str) -> Option<f64>) -> State {
        let mut values = vec![None; model.variables().len()];
        for id in model.observed() {
            values[id.index()] = value(model.name(id));
        }
        State { values }
    }

    /// The value of a variable, if known.
    pub fn get(&self, id: VarId) -> Option<f64> {
        self.values.get(id.index()).copied().flatten()
    }

    /// Sets the value of a variable.
    pub fn set(&mut self, id: VarId, value: f64) {
        if let Some(slot) = self.values.get_mut(id.index()) {
            *slot = Some(value);
        }
    }
}

/// One traversal's inputs: the state, and the goal states that a subgoal must not break for
/// good. It reads as the state.
#[derive(Debug, Clone, Copy)]
struct Walk<'a> {
    state: &'a State,
    goal: &'a [Subgoal],
}

impl std::ops::Deref for Walk<'_> {
    type Target = State;
    fn deref(&self) -> &State {
        self.state
    }
}

/// How a link of a chain was derived from the link before it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Via {
    /// The original goal state.
    Goal,
    /// One step up from a value to its change: to reach the target the value must move this way.
    Change,
    /// The inverse of the active truth table of a relation (the paper's Qinverse).
    Inverse {
        /// The relation.
        relation: RelId,
        /// Its active region.
        region: RegionIdx,
    },
    /// A condition of the operating region where the relation yields the needed sign (the
    /// paper's getContext): the state must first move into that region.
    Context {
        /// The relation.
        relation: RelId,
        /// The region to enter.
        region: usize,
    },
    /// Face the target before approaching it (the reach rule, or the paper's anti-orbit rule), from the distance's
    /// declared bearing.
    AntiOrbit,
    /// A condition of the operating region that lets the value pass a landmark on its own axis
    /// between it and its target: where the value stands now the change has the needed sign, but
    /// beyond `at` (other values as they are) it would not, so the way is cleared first.
    Ahead {
        /// The change relation.
        relation: RelId,
        /// The region that lets the value pass.
        region: usize,
        /// The landmark the value could not pass otherwise.
        at: f64,
    },
}

/// One link of a subgoal chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// The subgoal.
    pub subgoal: Subgoal,
    /// How it follows from the previous link.
    pub via: Via,
}

/// An action sign the planner proposes, with the chain from the original goal down to it: its explanation.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposal {
    /// The action variable.
    pub action: VarId,
    /// The sign proposed for it.
    pub sign: Sign,
    /// From the original goal state (first) to the action (last).
    pub chain: Vec<Link>,
}

impl Proposal {
    /// The deepest subgoal on an observed value: what the action is working on now (the entry
    /// of the paper's list of subgoals).
    pub fn active_subgoal(&self, model: &Model) -> Subgoal {
        self.chain
            .iter()
            .rev()
            .map(|l| l.subgoal)
            .find(|s| s.is_on_value(model))
            .or(self.chain.first().map(|l| l.subgoal))
            .unwrap_or(Subgoal {
                var: self.action,
                target: Target::Sign(self.sign),
            })
    }
}

/// Why a branch of the traversal found no action.
#[derive(Debug, Clone, PartialEq)]
pub enum Reason {
    /// Nothing in the model changes this variable.
    NoRelation,
    /// No operating region of the relation yields the needed sign deterministically.
    NoRegionYields {
        /// The relation.
        relation: RelId,
        /// The sign needed.
        sign: Sign,
    },
    /// Only the `otherwise` part of the context space yields the sign, and it is not a region a
    /// planner can aim at.
    OnlyOtherwiseYields {
        /// The relation.
        relation: RelId,
        /// The sign needed.
        sign: Sign,
    },
    /// The state has no value for a variable the traversal needs.
    NoValue {
        /// The variable.
        var: VarId,
    },
    /// The action cannot take the sign.
    ActionCannot {
        /// The sign needed.
        sign: Sign,
    },
    /// The subgoal is already on the chain: following it again would loop.
    Loop,
    /// The chain reached [`PlanOptions::max_depth`] links.
    TooDeep,
    /// Every region that yields the needed sign breaks another goal state that the model could
    /// not restore afterwards (a latch, a grip nothing releases): the goals conflict.
    Conflict {
        /// The relation.
        relation: RelId,
        /// The sign needed.
        sign: Sign,
        /// The goal state every way breaks.
        goal: Subgoal,
    },
    /// The state meets every condition of the region that yields the sign, but sits on a
    /// landmark that an earlier-listed region owns, and nothing moves it off.
    OnLandmark,
    /// The target asks for a magnitude that a relation on signs cannot give (a value set by an
    /// instantaneous relation can only be steered to a sign).
    BeyondSigns,
}

/// A branch of the traversal that ended without an action.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocked {
    /// From the original goal state to the subgoal that could not be served.
    pub chain: Vec<Link>,
    /// Why.
    pub reason: Reason,
}

/// What the planner returns for one state: the proposals of every goal state not yet attained.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// Proposed actions, in traversal order: goal states in order, region conditions in the order
    /// the model lists them.
    pub proposals: Vec<Proposal>,
    /// Branches that found no action, loops among them.
    pub blocked: Vec<Blocked>,
    /// Branches that need no action: a relation without parents yields the needed sign where
    /// the state is (a reflex or a latch), so the world brings it about by itself.
    pub waiting: Vec<Vec<Link>>,
    /// Whether every goal state holds.
    pub attained: bool,
}

/// Options of the traversal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// The paper's anti-orbit rule: before approaching a distance that declares a `bearing`, face
    /// it to within this many units of the bearing (degrees for an orientation). `None`: off
    /// (the default). When set, it replaces [`PlanOptions::reach`].
    pub anti_orbit_tolerance: Option<f64>,
    /// The principled answer to the orbit problem (the default): a distance that declares a
    /// `bearing` is a pair of polar coordinates of one point, and driving on along the heading
    /// brings the distance no lower than `d * |sin(bearing)|`, the offset of the point from the
    /// line. So before the distance is approached, the bearing is brought to within
    /// `asin(b / 2d)` of 0, where `b` is the largest distance the target accepts, as soon as the
    /// line misses the target by more than `b` (aiming at half of it and accepting all of it is
    /// the hysteresis that keeps the robot from correcting every step); no closer than
    /// half the turn one control step makes (from the bearing's rate and [`PlanOptions::step_s`]).
    /// Along a straight line `d * sin(bearing)` does not change, so once faced the robot drives
    /// on without correcting. `false` with no anti-orbit tolerance: the distance is approached
    /// at whatever bearing it has (the paper's orbit).
    pub reach: bool,
    /// The control period in seconds, for the finest bearing the reach rule asks for (`None`:
    /// no floor).
    pub step_s: Option<f64>,
    /// Longest chain followed before the branch is cut as a loop (default 64).
    pub max_depth: usize,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            anti_orbit_tolerance: None,
            reach: true,
            step_s: None,
            max_depth: 64,
        }
    }
}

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
    model: &'m Model,
    options: PlanOptions,
    /// Per relation: the values the face-first check reads (its contexts, and those of the
    /// changes of its sign conditions' variables), computed once.
    face_reads: Vec<Vec<VarId>>,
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
        Planner {
            model,
            options,
            face_reads,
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
        let mut plan = Plan {
            attained: true,
            ..Plan::default()
        };
        let walk = Walk {
            state,
            goal: &goal.0,
        };
        let (latched, rest): (Vec<&Subgoal>, Vec<&Subgoal>) =
            goal.0.iter().partition(|g| self.cannot_undo(g));
        for goal_state in latched.into_iter().chain(rest) {
            if self.holds(goal_state, state) {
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

    /// Whether the model can change `var` with this sign at all: some table of its change
    /// relation yields it.
    fn can_change(&self, var: VarId, sign: Sign) -> bool {
        let Some(relation) = self
            .model
            .var(var)
            .change
            .and_then(|c| self.model.relation_for(c))
        else {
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
    fn cannot_undo(&self, goal_state: &Subgoal) -> bool {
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
    fn breaks_for_good(
        &self,
        conditions: &[(VarId, Condition)],
        goal: &[Subgoal],
    ) -> Option<Subgoal> {
        conditions.iter().find_map(|(k, condition)| {
            goal.iter().copied().find(|g| {
                if g.var != *k {
                    return false;
                }
                match (condition, g.target) {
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
                }
            })
        })
    }

    /// Whether a goal state holds in `state` (a change or action goal never "holds": it is a wish).
    pub fn holds(&self, subgoal: &Subgoal, state: &State) -> bool {
        let var = self.model.var(subgoal.var);
        var.is_observed()
            && state
                .get(subgoal.var)
                .is_some_and(|x| remaining(subgoal.target, x, var.angle).is_none())
    }

    /// Algorithm 2 (inverseGraph) from the last link of `chain`.
    fn reverse(&self, chain: &mut Vec<Link>, state: &Walk<'_>, plan: &mut Plan) {
        let Some(&Link { subgoal, .. }) = chain.last() else {
            return;
        };
        let earlier = &chain[..chain.len() - 1];
        let cut = if earlier.iter().any(|l| l.subgoal == subgoal) {
            Some(Reason::Loop)
        } else if chain.len() > self.options.max_depth {
            Some(Reason::TooDeep)
        } else {
            None
        };
        if let Some(reason) = cut {
            plan.blocked.push(Blocked {
                chain: chain.clone(),
                reason,
            });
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
                    plan.blocked.push(Blocked {
                        chain: chain.clone(),
                        reason: Reason::ActionCannot { sign },
                    });
                }
            }
            (VarKind::Change { .. }, Target::Sign(sign)) => {
                self.through_relation(chain, sign, state, plan)
            }
            (VarKind::State | VarKind::Discrete, target) => {
                let Some(current) = state.get(subgoal.var) else {
                    plan.blocked.push(Blocked {
                        chain: chain.clone(),
                        reason: Reason::NoValue { var: subgoal.var },
                    });
                    return;
                };
                let Some(step) = remaining(target, current, var.angle) else {
                    return;
                };
                // A value set by an instantaneous relation is reached through its parents' values:
                // the relation gives signs, so the target becomes the sign it needs.
                if self.model.relation_for(subgoal.var).is_some() {
                    match sign_needed(target, current) {
                        Some(sign) => self.through_relation(chain, sign, state, plan),
                        None => plan.blocked.push(Blocked {
                            chain: chain.clone(),
                            reason: Reason::BeyondSigns,
                        }),
                    }
                    return;
                }
                let desired = Sign::of(step);
                let Some(change) = var.change else {
                    plan.blocked.push(Blocked {
                        chain: chain.clone(),
                        reason: Reason::NoRelation,
                    });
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
            }
            // Ranges or values asked of an action or a change are rejected when goals are built;
            // one that arrives anyway is a branch with nothing to do.
            _ => plan.blocked.push(Blocked {
                chain: chain.clone(),
                reason: Reason::NoRelation,
            }),
        }
    }

    fn follow(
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

    /// Face before approaching (the anti-orbit rule, or the reach rule of
    /// [`PlanOptions::reach`]): when `var` is about to be decreased by the active region of its
    /// change (the robot would drive at it) and declares a bearing that no link of the chain is
    /// about yet, the bearing must first be within a tolerance of 0. Returns whether it took over
    /// the branch.
    ///
    /// Facing is skipped where the approach itself may undo a sign condition of the region it
    /// works in (the change relation of that condition's variable, for the approach's row, may
    /// move it out of the condition): near what blocks the way, turning to face would only turn
    /// back into it, so the approach goes on at the bearing it has and slides along.
    fn face_first(
        &self,
        chain: &mut Vec<Link>,
        var: VarId,
        change: VarId,
        desired: Sign,
        state: &Walk<'_>,
        plan: &mut Plan,
    ) -> bool {
        let Some(bearing) = self.model.var(var).bearing else {
            return false;
        };
        if desired != Sign::Minus || chain.iter().any(|l| l.subgoal.var == bearing) {
            return false;
        }
        let Some(relation) = self.model.relation_for(change) else {
            return false;
        };
        let Some(region) = relation.active(|k| state.get(k)) else {
            return false;
        };
        let rows = relation
            .table(region)
            .map(|t| t.inverse(desired))
            .unwrap_or_default();
        if rows.is_empty() {
            return false;
        }
        let tolerance = match self.options.anti_orbit_tolerance {
            Some(tolerance) => tolerance,
            None if self.options.reach => {
                let Some(link) = chain.last() else {
                    return false;
                };
                // The offset of the point from the line is measured from the robot: of the
                // distances that declare this bearing, the farthest is the robot's own (a point
                // carried ahead of it, such as a held load, is nearer the target).
                let Some(d) = self
                    .model
                    .observed()
                    .filter(|k| *k == var || self.model.var(*k).bearing == Some(bearing))
                    .filter_map(|k| state.get(k))
                    .reduce(f64::max)
                else {
                    return false;
                };
                let reach = match link.subgoal.target {
                    Target::Approx { value, tolerance } => value + tolerance,
                    Target::Range(range) => range.max(),
                    Target::Sign(_) => return false,
                };
                // Where the distance is a condition of a region to enter that also bounds the
                // bearing (the gripper reaches only what is ahead), the line must pass within
                // the distance at the largest bearing that region allows.
                let reach = match self.arrival_bearing(link.via, bearing) {
                    Some(arrival_deg) => reach * arrival_deg.to_radians().sin(),
                    None => reach,
                };
                if reach >= d {
                    return false;
                }
                // Accept a line that passes within the reach (or a bearing as fine as one
                // control step can set); aim, when facing, at half the reach. The gap between
                // the two is the hysteresis that keeps the robot from correcting every step.
                let floor = self.step_turn(bearing, state).unwrap_or(0.0) / 2.0;
                let Some(now) = state.get(bearing) else {
                    return false;
                };
                let off_line = d * wrap_deg(now).to_radians().sin().abs();
                if off_line <= reach || wrap_deg(now).abs() <= floor {
                    return false;
                }
                (reach.max(0.0) / 2.0 / d).asin().to_degrees().max(floor)
            }
            None => return false,
        };
        let face = Subgoal {
            var: bearing,
            target: Target::Approx {
                value: 0.0,
                tolerance,
            },
        };
        if self.holds(&face, state) {
            return false;
        }
        // Facing pays only if the approach can go on once faced: where the state will be after
        // the turn (predicted from the declared rates; the state now where they are missing),
        // the approach must not undo a sign condition of its own region.
        // Only the values the check reads are predicted.
        let reads = self
            .model
            .relation_id_for(change)
            .and_then(|id| self.face_reads.get(id.index()))
            .map_or(&[][..], Vec::as_slice);
        let faced = self.after_facing(bearing, reads, state);
        let at = Walk {
            state: faced.as_ref().unwrap_or(state.state),
            goal: state.goal,
        };
        let blocked_once_faced = relation.active(|k| at.get(k)).is_none_or(|faced_region| {
            let faced_rows = relation
                .table(faced_region)
                .map(|t| t.inverse(desired))
                .unwrap_or_default();
            faced_rows.is_empty()
                || faced_rows
                    .iter()
                    .all(|row| self.may_break(relation, faced_region, row, &at))
        });
        if blocked_once_faced {
            return false;
        }
        self.follow(chain, face, Via::AntiOrbit, state, plan);
        true
    }

    /// The conditions of the region the chain is entering: that of its last link reached
    /// through getContext or the look-ahead (none when it enters no region).
    fn entering(&self, chain: &[Link]) -> &'m [(VarId, Condition)] {
        chain
            .iter()
            .rev()
            .find_map(|l| match l.via {
                Via::Context { relation, region }
                | Via::Ahead {
                    relation, region, ..
                } => self
                    .model
                    .relations()
                    .get(relation.index())
                    .and_then(|r| r.regions.get(region)),
                _ => None,
            })
            .map_or(&[], |r| r.when.conditions.as_slice())
    }

    /// The largest bearing, in degrees, at which the region that `via` enters holds, when it
    /// bounds `bearing` by a range around 0.
    fn arrival_bearing(&self, via: Via, bearing: VarId) -> Option<f64> {
        let (Via::Context { relation, region }
        | Via::Ahead {
            relation, region, ..
        }) = via
        else {
            return None;
        };
        let region = self
            .model
            .relations()
            .get(relation.index())?
            .regions
            .get(region)?;
        region.when.conditions.iter().find_map(|(k, c)| match c {
            Condition::InRange(range) if *k == bearing && range.contains(0.0) => {
                Some(range.min().abs().min(range.max().abs()).min(90.0))
            }
            _ => None,
        })
    }

    /// The state once `bearing` has been turned to 0 by the fastest row that turns it, predicted
    /// from the declared rates: each of the `needed` values that row moves (at its declared
    /// rate) moves for as long as the turn takes; the others are left as they are. `None` when
    /// the rates needed are not declared.
    fn after_facing(&self, bearing: VarId, needed: &[VarId], state: &Walk<'_>) -> Option<State> {
        let now = wrap_deg(state.get(bearing)?);
        let relation = self.model.relation_for(self.model.var(bearing).change?)?;
        let RegionIdx::Listed(i) = relation.active(|k| state.get(k))? else {
            return None;
        };
        let region = &relation.regions[i];
        let (row, rate) = region
            .table
            .inverse(Sign::of(-now))
            .into_iter()
            .filter_map(|row| region.rate(&row).map(|r| (row, r.per_s)))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        if rate <= 0.0 {
            return None;
        }
        let seconds = now.abs() / rate;
        let mut faced = state.state.clone();
        for &k in needed {
            let (Some(x), Some(change)) = (state.get(k), self.model.var(k).change) else {
                continue;
            };
            let Some(r) = self.model.relation_for(change) else {
                continue;
            };
            let Some(RegionIdx::Listed(j)) = r.active(|v| state.get(v)) else {
                continue;
            };
            let sub: Option<Vec<Sign>> = r
                .parents
                .iter()
                .map(|p| relation.parents.iter().position(|q| q == p).map(|j| row[j]))
                .collect();
            let Some(sub) = sub else {
                continue;
            };
            let (Some(sign), Some(k_rate)) = (
                r.regions[j].table.eval(&sub).and_then(|o| o.single()),
                r.regions[j].rate(&sub),
            ) else {
                continue;
            };
            let moved = x + f64::from(sign.value()) * k_rate.per_s * seconds;
            faced.set(
                k,
                if self.model.var(k).angle {
                    wrap_deg(moved)
                } else {
                    moved
                },
            );
        }
        faced.set(bearing, 0.0);
        Some(faced)
    }

    /// How far the fastest row of `var`'s change moves it in one control step, from the
    /// declared rates of the active region: the finest step a sign control can make.
    fn step_turn(&self, var: VarId, state: &Walk<'_>) -> Option<f64> {
        let step_s = self.options.step_s?;
        let relation = self.model.relation_for(self.model.var(var).change?)?;
        let RegionIdx::Listed(i) = relation.active(|k| state.get(k))? else {
            return None;
        };
        let fastest = relation.regions[i]
            .rates
            .iter()
            .map(|(_, rate)| rate.per_s)
            .fold(0.0, f64::max);
        (fastest > 0.0).then_some(fastest * step_s)
    }

    /// Whether working `row` of `relation` in `region` may undo one of the region's sign
    /// conditions: the change relation of the condition's variable, for the same parent signs,
    /// may move it out of the condition's set.
    fn may_break(
        &self,
        relation: &Relation,
        region: RegionIdx,
        row: &[Sign],
        state: &Walk<'_>,
    ) -> bool {
        let RegionIdx::Listed(i) = region else {
            return false;
        };
        relation.regions[i]
            .when
            .conditions
            .iter()
            .any(|(k, condition)| {
                let (Condition::SignIn(signs), Some(x)) = (condition, state.get(*k)) else {
                    return false;
                };
                let Some(outputs) = self.effect(*k, relation, row, state) else {
                    return false;
                };
                // A change that would take the variable out of its own domain does not happen.
                let now = Sign::of(x).value();
                let domain = self.model.signs_of(*k);
                outputs.iter().any(|s| {
                    let next = Sign::of(f64::from(now + s.value()));
                    s != Sign::Zero && domain.contains(next) && !signs.contains(next)
                })
            })
    }

    /// How fast `k` changes under `row` of `relation` (mapped by parent as in [`Self::effect`]):
    /// 0 where it does not change, its declared rate where it does, infinite where the rate is
    /// not declared.
    fn rate_of(&self, k: VarId, relation: &Relation, row: &[Sign], state: &Walk<'_>) -> f64 {
        let Some(effect) = self.effect(k, relation, row, state) else {
            return f64::INFINITY;
        };
        if effect == SignSet::from(Sign::Zero) {
            return 0.0;
        }
        let rate = self
            .model
            .var(k)
            .change
            .and_then(|c| self.model.relation_for(c))
            .and_then(|r| {
                let RegionIdx::Listed(i) = r.active(|v| state.get(v))? else {
                    return None;
                };
                let sub: Option<Vec<Sign>> = r
                    .parents
                    .iter()
                    .map(|p| relation.parents.iter().position(|q| q == p).map(|j| row[j]))
                    .collect();
                r.regions[i].rate(&sub?)
            });
        rate.map_or(f64::INFINITY, |r| r.per_s)
    }

    /// The signs `k` may change with under `row` of `relation` (mapped to the parents of `k`'s
    /// change relation by variable), in that relation's active region; `None` when the model
    /// does not say.
    fn effect(
        &self,
        k: VarId,
        relation: &Relation,
        row: &[Sign],
        state: &Walk<'_>,
    ) -> Option<SignSet> {
        let r = self.model.relation_for(self.model.var(k).change?)?;
        let sub: Option<Vec<Sign>> = r
            .parents
            .iter()
            .map(|p| relation.parents.iter().position(|q| q == p).map(|j| row[j]))
            .collect();
        r.table(r.active(|v| state.get(v))?)?.eval(&sub?)
    }

    /// Looking ahead along a value's own axis: moving from `from` to `to`, the value passes the
    /// landmarks that its change relation places on it. When a stretch beyond one of them lies in
    /// a region (the other values as they are now) where the change cannot have the needed sign,
    /// the value would stop there; so the unmet conditions of a region that covers the stretch and
    /// does yield the sign are pursued first, fewest unmet first, for the blocked stretch nearest
    /// the target. Of a learned model only regions
    /// whose samples reach into the stretch count ([`qcm_model::Region::seen_at`]): a box that
    /// merely extends there says nothing about passing it. Returns whether it took over the
    /// branch; where no region lets the value pass a stretch, the value goes as far as the
    /// model lets it.
    fn clear_ahead(
        &self,
        chain: &mut Vec<Link>,
        var: VarId,
        change: VarId,
        (from, to): (f64, f64),
        state: &Walk<'_>,
        plan: &mut Plan,
    ) -> bool {
        let (Some(rel_id), Some(relation)) = (
            self.model.relation_id_for(change),
            self.model.relation_for(change),
        ) else {
            return false;
        };
        let desired = Sign::of(to - from);
        // The stretch nearest the target first: what the last stretch needs is what the
        // approach must bring along; the stretches before it are cleared on the way.
        for (cut, at) in stretches(relation, var, from, to).into_iter().rev() {
            let value = |k: VarId| if k == var { Some(at) } else { state.get(k) };
            if passes(relation, var, at, desired, value) {
                continue;
            }
            let best = relation
                .regions
                .iter()
                .enumerate()
                .filter(|(_, r)| r.table.can_yield(desired) && r.seen_at(var, at))
                .map(|(idx, r)| (idx, r.when.unmet(|k| value(*k))))
                .filter(|(_, unmet)| unmet.iter().all(|(k, _)| *k != var))
                .min_by_key(|(_, unmet)| unmet.len());
            let Some((region, unmet)) = best else {
                continue;
            };
            let via = Via::Ahead {
                relation: rel_id,
                region,
                at: cut,
            };
            let before = plan.proposals.len();
            self.pursue(chain, &unmet, via, state, plan);
            // When the way cannot be cleared (its branches are blocked, reported as such), the
            // value still goes as far as it can.
            return plan.proposals.len() > before;
        }
        false
    }

    /// How much room a row of `relation` leaves before the state leaves `region`: for each range
    /// condition on a value whose change the model gives from the relation's parents alone, the
    /// share of the range still ahead in the direction the row moves the value (1 where the row
    /// does not move it or the range is open that way, 0.5 where an open range leaves no scale).
    /// The smallest share over the conditions; 1 when no condition says.
    ///
    /// Two rows that both give the needed sign now can differ in how long they keep giving it:
    /// turning toward a target swings a carried load toward it only until the load is on the
    /// line, while driving on keeps bringing it closer.
    fn room(
        &self,
        conditions: &[(VarId, Condition)],
        relation: &Relation,
        row: &[Sign],
        state: &Walk<'_>,
    ) -> f64 {
        let mut least: f64 = 1.0;
        for (k, condition) in conditions {
            let (Condition::InRange(range), Some(x)) = (condition, state.get(*k)) else {
                continue;
            };
            if !range.contains(x) {
                continue;
            }
            let Some(moves) = self.effect(*k, relation, row, state) else {
                continue;
            };
            let width = range.max() - range.min();
            for sign in moves.iter() {
                let ahead = match sign {
                    Sign::Zero => continue,
                    Sign::Plus => range.max() - x,
                    Sign::Minus => x - range.min(),
                };
                let share = if ahead.is_infinite() {
                    1.0
                } else if width.is_infinite() {
                    0.5
                } else {
                    (ahead / width).clamp(0.0, 1.0)
                };
                least = least.min(share);
            }
        }
        least
    }

    /// Subgoals that meet the given region conditions, in the order listed.
    fn pursue(
        &self,
        chain: &mut Vec<Link>,
        unmet: &[&(VarId, Condition)],
        via: Via,
        state: &Walk<'_>,
        plan: &mut Plan,
    ) {
        for (ctx, condition) in unmet {
            let target = match condition {
                Condition::InRange(range) => Target::Range(*range),
                Condition::SignIn(signs) => Target::Sign(nearest_sign(*signs, state.get(*ctx))),
            };
            self.follow(chain, Subgoal { var: *ctx, target }, via, state, plan);
        }
    }

    /// A desired sign on the target of a relation: Qinverse in the active region when it can give
    /// the sign, otherwise subgoals that move the state into a region that can (getContext).
    fn through_relation(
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
            plan.blocked.push(Blocked {
                chain: chain.clone(),
                reason: Reason::NoRelation,
            });
            return;
        };
        let value = |k: VarId| state.get(k);
        let Some(region) = relation.active(value) else {
            let var = relation
                .context_vars()
                .into_iter()
                .find(|k| state.get(*k).is_none())
                .unwrap_or(last);
            plan.blocked.push(Blocked {
                chain: chain.clone(),
                reason: Reason::NoValue { var },
            });
            return;
        };
        let mut rows = relation
            .table(region)
            .map(|t| t.inverse(sign))
            .unwrap_or_default();
        if rows.len() > 1 {
            // The row that gets furthest first: its declared rate (1 where the model declares
            // none for every row) times the share of its region it still has ahead. A stable
            // sort keeps the table's order among equals.
            let rates: Option<Vec<f64>> = rows
                .iter()
                .map(|row| match region {
                    RegionIdx::Listed(i) => relation.regions[i].rate(row).map(|r| r.per_s),
                    RegionIdx::Otherwise => None,
                })
                .collect();
            // Room in the row's own region, and in the region the chain is entering (a row
            // that meets one condition of it by breaking another helps nothing).
            let own: &[(VarId, Condition)] = match region {
                RegionIdx::Listed(i) => &relation.regions[i].when.conditions,
                RegionIdx::Otherwise => &[],
            };
            let entering = self.entering(chain);
            let room: Vec<f64> = rows
                .iter()
                .enumerate()
                .map(|(j, row)| {
                    let rate = rates.as_ref().map_or(1.0, |r| r[j]);
                    rate * self
                        .room(own, relation, row, state)
                        .min(self.room(entering, relation, row, state))
                })
                .collect();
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
            let mut order: Vec<usize> = (0..rows.len()).collect();
            order.sort_by(|a, b| {
                swing[*a]
                    .total_cmp(&swing[*b])
                    .then(room[*b].total_cmp(&room[*a]))
            });
            rows = order.into_iter().map(|i| rows[i].clone()).collect();
        }
        if rows.iter().any(Vec::is_empty) {
            // A relation without parents that yields the sign where the state is: the world
            // brings it about with no action (a reflex, a latch).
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
            let step = remaining(link.subgoal.target, now, var.angle)?;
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
                |(_, r)| match self.breaks_for_good(&r.when.conditions, state.goal) {
                    Some(goal) => {
                        conflict = Some(goal);
                        false
                    }
                    None => true,
                },
            )
            .map(|(idx, r)| (idx, r.when.unmet(|k| value(*k))))
            .min_by_key(|(_, unmet)| {
                let stops = heading.is_some_and(|(x, from, to)| {
                    !goes_all_the_way(relation, unmet, x, (from, to), sign, state)
                });
                (
                    unmet.iter().any(|(k, _)| Some(*k) == changing),
                    stops,
                    unmet.len(),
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
            plan.blocked.push(Blocked {
                chain: chain.clone(),
                reason,
            });
            return;
        };
        let via = Via::Context {
            relation: rel_id,
            region: region_idx,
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

    /// Subgoals that move values sitting on a landmark of `conditions` into the range beyond it:
    /// the change of each such value gets the sign that leads inside. Where no value can be
    /// moved so, the branch is blocked ([`Reason::OnLandmark`]).
    fn off_the_landmark(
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
            plan.blocked.push(Blocked {
                chain: chain.clone(),
                reason: Reason::OnLandmark,
            });
        }
    }
}

/// The stretches a value passes moving from `from` to `to`: for each landmark the relation
/// places on it in between, in travel order, the landmark and a point beyond it (midway to the
/// next landmark or the target).
fn stretches(relation: &Relation, var: VarId, from: f64, to: f64) -> Vec<(f64, f64)> {
    let (lo, hi) = (from.min(to), from.max(to));
    let mut cuts: Vec<f64> = relation
        .regions
        .iter()
        .flat_map(|r| &r.when.conditions)
        .filter(|(k, _)| *k == var)
        .filter_map(|(_, c)| match c {
            Condition::InRange(range) => Some([range.min(), range.max()]),
            Condition::SignIn(_) => None,
        })
        .flatten()
        .filter(|x| lo < *x && *x < hi)
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    if to < from {
        cuts.reverse();
    }
    (0..cuts.len())
        .map(|i| {
            (
                cuts[i],
                (cuts[i] + cuts.get(i + 1).copied().unwrap_or(to)) / 2.0,
            )
        })
        .collect()
}

/// Whether the change of `var` can have `desired` at `at` (other values from `value`): the
/// active region there yields it, and, for a learned region, its samples reach `at`.
fn passes(
    relation: &Relation,
    var: VarId,
    at: f64,
    desired: Sign,
    value: impl Fn(VarId) -> Option<f64>,
) -> bool {
    relation.active(value).is_some_and(|r| {
        let seen = match r {
            RegionIdx::Listed(i) => relation.regions[i].seen_at(var, at),
            RegionIdx::Otherwise => true,
        };
        seen && relation.table(r).is_some_and(|t| t.can_yield(desired))
    })
}

/// Whether, once `unmet` is met (each range at its nearest point, each sign set at its
/// nearest sign), `x` can go from `from` to `to` with its change keeping the sign `desired` on
/// every stretch (see [`passes`]).
fn goes_all_the_way(
    relation: &Relation,
    unmet: &[&(VarId, Condition)],
    x: VarId,
    (from, to): (f64, f64),
    desired: Sign,
    state: &State,
) -> bool {
    let met = |k: VarId| -> Option<f64> {
        let now = state.get(k);
        match unmet.iter().find(|(v, _)| *v == k) {
            Some((_, Condition::InRange(range))) => Some(range.nearest(now.unwrap_or(0.0))),
            Some((_, Condition::SignIn(signs))) => {
                Some(f64::from(nearest_sign(*signs, now).value()))
            }
            None => now,
        }
    };
    stretches(relation, x, from, to).into_iter().all(|(_, at)| {
        passes(relation, x, at, desired, |k| {
            if k == x { Some(at) } else { met(k) }
        })
    })
}

/// The sign of a set closest to the current value's sign (a set of one gives its sign).
fn nearest_sign(signs: SignSet, current: Option<f64>) -> Sign {
    let now = current.map_or(0, |x| Sign::of(x).value());
    signs
        .iter()
        .min_by_key(|s| (s.value() - now).abs())
        .unwrap_or(Sign::Zero)
}

/// The sign an instantaneous target needs: the sign of the values the target accepts that is
/// nearest to the current one; `None` when the current sign is acceptable but the magnitude is not.
fn sign_needed(target: Target, current: f64) -> Option<Sign> {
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
fn sign_interval_meets(s: Sign, lo: f64, hi: f64) -> bool {
    match s {
        Sign::Minus => lo < 0.0,
        Sign::Zero => lo <= 0.0 && 0.0 <= hi,
        Sign::Plus => hi > 0.0,
    }
}
