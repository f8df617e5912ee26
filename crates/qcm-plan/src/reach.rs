//! The reach rule (the principled answer to the orbit problem) and the paper's anti-orbit rule:
//! face a distance's bearing before approaching it, and what rates say about a row's effects.

use qcm_algebra::{Condition, Interval, Sign, SignSet};
use qcm_model::{RegionIdx, Relation, VarId, wrap_deg};

use crate::clear::{Approach, Clearing};
use crate::goal::{Subgoal, Target};
use crate::plan::{Link, Plan, State, Via, Walk};
use crate::planner::Planner;
use crate::replan::Guard;

impl<'m> Planner<'m> {
    /// Face before approaching (the anti-orbit rule, or the reach rule of
    /// [`PlanOptions::reach`]): when `var` is about to be decreased by the active region of its
    /// change (the robot would drive at it) and declares a bearing that no link of the chain is
    /// about yet, the bearing must first be within a tolerance of 0. Returns whether it took over
    /// the branch.
    ///
    /// Facing is skipped where the approach itself may undo a sign condition of the region it
    /// works in once faced (the change relation of that condition's variable, for the
    /// approach's row, may move it out of the condition; unless it may as well where the robot
    /// is, by a region that bounds no value), or where every turn toward the target may itself
    /// undo one ([`Self::pays_to_face`]): near what blocks the way, turning to face would only
    /// turn back into it, so the approach goes on at the bearing it has and slides along.
    /// Facing is not needed where one more turning step toward the target would leave the
    /// approach's region for one where no row gives the approach (a learned region's edge near
    /// straight ahead): the bearing is then as good as it can be from inside the region.
    pub(crate) fn face_first(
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
        let Some(&last) = chain.last() else {
            return false;
        };
        let candidate = self.face_candidate(var, change, last, state.state);
        let face = candidate.filter(|c| self.pays_to_face(c, change, state.state));
        state.record(plan, || Guard::Face {
            var,
            change,
            last,
            candidate,
            pays: face.is_some(),
        });
        let Some(face) = face else {
            return false;
        };
        self.follow(chain, face, Via::AntiOrbit, state, plan);
        true
    }

    /// The facing subgoal that [`Self::face_first`] would pursue before `var` (whose change is
    /// `change`, whose bearing no link of the chain is about) is decreased from the chain's
    /// `last` link, or `None` when facing is not needed; it is pursued only where it pays
    /// ([`Self::pays_to_face`]). Where a band round another point must be kept clear of
    /// (`clear.rs`), the subgoal turns the bearing to the tangent past it instead of to 0, or is
    /// `None` when the line as it is passes. A function of the state alone.
    pub(crate) fn face_candidate(
        &self,
        var: VarId,
        change: VarId,
        last: Link,
        state: &State,
    ) -> Option<Subgoal> {
        let desired = Sign::Minus;
        let bearing = self.model.var(var).bearing?;
        let relation = self.model.relation_for(change)?;
        let region = relation.active(|k| state.get(k))?;
        if !relation.table(region).is_some_and(|t| t.can_yield(desired)) {
            return None;
        }
        let state = &Walk::of(state);
        let tolerance = match self.options.anti_orbit_tolerance {
            Some(tolerance) => tolerance,
            None if self.options.reach => {
                // A band round another point that the line must keep clear of comes first.
                let approach = Approach {
                    var,
                    bearing,
                    relation,
                    region,
                    desired,
                };
                let clearing = self.clearing(approach, state);
                let face_anyway = match clearing {
                    Some(Clearing::AsItIs) => return None,
                    Some(Clearing::Turn(target)) => {
                        let face = Subgoal {
                            var: bearing,
                            target,
                        };
                        return (!self.holds(&face, state)).then_some(face);
                    }
                    Some(Clearing::Face) => true,
                    None => false,
                };
                let link = &last;
                // The offset of the point from the line is measured from the robot: of the
                // distances that declare this bearing, the farthest is the robot's own (a point
                // carried ahead of it, such as a held load, is nearer the target).
                let d = std::iter::once(var)
                    .chain(
                        self.bearing_of
                            .get(bearing.index())
                            .into_iter()
                            .flatten()
                            .copied(),
                    )
                    .filter_map(|k| state.get(k))
                    .reduce(f64::max)?;
                let reach = match link.subgoal.target {
                    Target::Approx { value, tolerance } => value + tolerance,
                    Target::Range(range) => range.max(),
                    Target::Sign(_) => return None,
                };
                // Where the distance is a condition of a region to enter that also bounds the
                // bearing (the gripper reaches only what is ahead), the line must pass within
                // the distance at the largest bearing that region allows.
                let reach = match self.arrival_bearing(link.via, bearing) {
                    Some(arrival_deg) => reach * arrival_deg.to_radians().sin(),
                    None => reach,
                };
                if reach >= d {
                    return None;
                }
                // Accept a line that passes within the reach (or a bearing as fine as one
                // control step can set); aim, when facing, at half the reach. The gap between
                // the two is the hysteresis that keeps the robot from correcting every step.
                let step = self.step_turn(bearing, state).unwrap_or(0.0);
                let floor = self.bearing_floor(step);
                let now = state.get(bearing)?;
                let off_line = d * wrap_deg(now).to_radians().sin().abs();
                // One more turning step toward 0 would leave the region where the approach works
                // for one where it does not (no row that gives the approach here gives it
                // there: a turn that does, swinging a carried load, is no approach): as well
                // faced as it can be from inside it.
                let leaves = || {
                    let toward = [(bearing, wrap_deg(now) - step * wrap_deg(now).signum())];
                    let turned = Walk {
                        overlay: &toward,
                        ..*state
                    };
                    let beyond = relation.active(|k| turned.get(k));
                    let approach = relation
                        .table(region)
                        .map(|t| t.inverse(desired))
                        .unwrap_or_default();
                    beyond != Some(region)
                        && !beyond.and_then(|r| relation.table(r)).is_some_and(|t| {
                            approach
                                .iter()
                                .any(|row| t.eval(row).and_then(|o| o.single()) == Some(desired))
                        })
                };
                if (off_line <= reach && !face_anyway) || wrap_deg(now).abs() <= floor || leaves() {
                    return None;
                }
                (reach.max(0.0) / 2.0 / d).asin().to_degrees().max(floor)
            }
            None => return None,
        };
        let face = Subgoal {
            var: bearing,
            target: Target::Approx {
                value: 0.0,
                tolerance,
            },
        };
        (!self.holds(&face, state)).then_some(face)
    }

    /// Whether turning the bearing of `face` to its target (0, or a tangent) pays before
    /// decreasing the distance whose change is `change`: once faced, the approach can go on, and
    /// the turn itself does not stop it. A function of the state alone.
    pub(crate) fn pays_to_face(&self, face: &Subgoal, change: VarId, state: &State) -> bool {
        let desired = Sign::Minus;
        let bearing = face.var;
        // The bearing to turn to: 0, or the tangent past a band round another point
        // (`clear.rs`).
        let to = match face.target {
            Target::Approx { value, .. } => value,
            Target::Range(_) | Target::Sign(_) => 0.0,
        };
        let Some(relation) = self.model.relation_for(change) else {
            return false;
        };
        let state = &Walk::of(state);
        // Facing pays only if the approach can go on once faced: where the state will be after
        // the turn (predicted from the declared rates; the state now where they are missing),
        // the approach must not undo a sign condition of its own region.
        // Only the values the check reads are predicted.
        let reads = self
            .model
            .relation_id_for(change)
            .and_then(|id| self.face_reads.get(id.index()))
            .map_or(&[][..], Vec::as_slice);
        let faced = self.after_facing(bearing, to, reads, state);
        let at = Walk {
            overlay: faced.as_deref().unwrap_or_default(),
            ..*state
        };
        // Whether every row that gives the approach at `at` may stop it, by a change of a
        // variable for which `counts` holds.
        let blocked = |at: &Walk<'_>, counts: &dyn Fn(VarId) -> bool| {
            relation.active(|k| at.get(k)).is_none_or(|region| {
                let rows = relation
                    .table(region)
                    .map(|t| t.inverse(desired))
                    .unwrap_or_default();
                rows.is_empty()
                    || rows
                        .iter()
                        .all(|row| self.may_break(relation, region, row, desired, at, counts))
            })
        };
        // An approach that the model says may stop itself here wherever the robot is (a bumper
        // that any drive may press, by a region that bounds no value from above) is no worse
        // for being faced first; where the stop has a place (a wall ahead), facing may drive
        // into it. A range open upward (everywhere farther than some distance, as a revision
        // at the arena's edge says) is no place, nor a bound on what the approach does not move
        // (a revision made where the robot was seen bounds the distance of a load it left
        // lying): driving on cannot run into it.
        let anywhere = |_: VarId| true;
        // The approach's rows at `at`, found only when a place is asked about (the last of the
        // checks below, on the planner's every facing decision).
        let approach_rows = std::cell::OnceCell::new();
        let moved = |v: VarId| {
            let rows: &Vec<Vec<Sign>> = approach_rows.get_or_init(|| {
                relation
                    .active(|k| at.get(k))
                    .and_then(|r| relation.table(r))
                    .map(|t| t.inverse(desired))
                    .unwrap_or_default()
            });
            rows.iter().any(|row| {
                self.effect(v, relation, row, &at)
                    .is_some_and(|out| out.iter().any(|s| s != Sign::Zero))
            })
        };
        let has_place = |k: VarId| {
            self.change_relation(k)
                .is_some_and(|r| match r.active(|v| at.get(v)) {
                    Some(RegionIdx::Listed(i)) => {
                        r.regions[i].when.conditions.iter().any(|(v, c)| {
                            matches!(c, Condition::InRange(r) if r.max().is_finite()) && moved(*v)
                        })
                    }
                    _ => false,
                })
        };
        // A turn to the tangent past a band round another point (a bearing other than 0,
        // `clear.rs`) is placed by where the band lies, which the check would only repeat with
        // the band's own region: it is judged by the turn alone.
        let tangent = to != 0.0;
        let facing_blocks = !tangent
            && blocked(&at, &anywhere)
            && (!blocked(state, &anywhere) || blocked(&at, &has_place));
        !facing_blocks && !self.turn_stops(bearing, to, relation, desired, state)
    }

    /// Whether every row that turns `bearing` toward `to` may itself stop the approach (`relation`,
    /// for `desired`): the turn may move a sign condition of the approach's active region out of
    /// its set, and with the variable at that sign no row that gives `desired` now gives it
    /// alone (a turn that presses the bumper against what the robot has just turned free of,
    /// as a model revised while running learns). Facing would only undo itself, so the approach
    /// goes on at the bearing it has.
    fn turn_stops(
        &self,
        bearing: VarId,
        to: f64,
        relation: &Relation,
        desired: Sign,
        state: &Walk<'_>,
    ) -> bool {
        let Some(now) = state.get(bearing) else {
            return false;
        };
        let Some(turn) = self.change_relation(bearing) else {
            return false;
        };
        let turns = turn
            .active(|k| state.get(k))
            .and_then(|r| turn.table(r))
            .map(|t| t.inverse(Sign::of(-wrap_deg(now - to))))
            .unwrap_or_default();
        let Some(region) = relation.active(|k| state.get(k)) else {
            return false;
        };
        let approach = relation
            .table(region)
            .map(|t| t.inverse(desired))
            .unwrap_or_default();
        !turns.is_empty()
            && turns.iter().all(|row| {
                self.undoes(relation, region, turn, row, state, |moved| {
                    !self.thin_event(moved.0, turn, row, state)
                        && approach
                            .iter()
                            .all(|a| !self.goes_on(relation, a, desired, moved, state))
                })
            })
    }

    /// The largest bearing, in degrees, at which the region that `via` enters holds, when it
    /// bounds `bearing` (a range around 0 to its nearer end, a range to one side of 0 to its
    /// farther end; a learned border taken in by its landmark's uncertainty, where that leaves
    /// a range), or at which a learned event was seen to happen there
    /// ([`qcm_model::Region::happened`]), whichever is narrower; at most 90.
    pub(crate) fn arrival_bearing(&self, via: Via, bearing: VarId) -> Option<f64> {
        let (Via::Context { relation, region }
        | Via::Ahead {
            relation, region, ..
        }) = via
        else {
            return None;
        };
        let relation = self.model.relation(relation);
        let region = relation.region(region)?;
        // A learned border lies within its landmark's uncertainty: the bearing is sure to be
        // inside the region only that far in from it.
        let error = |x: f64| {
            relation
                .landmarks
                .iter()
                .filter(|l| l.var == bearing && l.value == x)
                .map(|l| l.error)
                .fold(0.0, f64::max)
        };
        let sure = |range: Interval| {
            Interval::new(
                range.min() + error(range.min()),
                range.max() - error(range.max()),
            )
            .ok()
            .filter(|sure| sure.min() < sure.max())
            .unwrap_or(range)
        };
        // Where a learned event was seen to happen bounds the bearing too: a region often
        // leaves it unbounded where too few events were seen to place a landmark on it.
        region
            .when
            .conditions
            .iter()
            .filter_map(|(k, c)| match c {
                Condition::InRange(range) if *k == bearing => Some(sure(*range)),
                _ => None,
            })
            .chain(
                region
                    .happened
                    .iter()
                    .filter(|(k, _)| *k == bearing)
                    .map(|(_, range)| *range),
            )
            .map(|range| bearing_bound(&range))
            .reduce(f64::min)
    }

    /// The state once `bearing` has been turned to `to` by the fastest row that turns it, predicted
    /// from the declared rates: each of the `needed` values that row moves (at its declared
    /// rate) moves for as long as the turn takes; the others are left as they are. The values
    /// that change, to lay over the state (a copy of the whole state would cost as much as the
    /// model is large); `None` when the rates needed are not declared.
    pub(crate) fn after_facing(
        &self,
        bearing: VarId,
        to: f64,
        needed: &[VarId],
        state: &Walk<'_>,
    ) -> Option<Vec<(VarId, f64)>> {
        let now = wrap_deg(state.get(bearing)? - to);
        let relation = self.change_relation(bearing)?;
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
        let mut faced = Vec::with_capacity(needed.len() + 1);
        for &k in needed {
            let (Some(x), Some(r)) = (state.get(k), self.change_relation(k)) else {
                continue;
            };
            let Some(RegionIdx::Listed(j)) = r.active(|v| state.get(v)) else {
                continue;
            };
            let sub = row_for(r, relation, &row);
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
            let moved = if self.model.var(k).angle {
                wrap_deg(moved)
            } else {
                moved
            };
            faced.push((k, moved));
        }
        faced.push((bearing, to));
        Some(faced)
    }

    /// How far the fastest row of `var`'s change moves it in one control step, from the
    /// declared rates of the active region: the finest step a sign control can make.
    pub(crate) fn step_turn(&self, var: VarId, state: &Walk<'_>) -> Option<f64> {
        let step_s = self.options.step_s?;
        let relation = self.change_relation(var)?;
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

    /// The finest bearing tolerance, in degrees, a turn of `step` degrees a step can land in:
    /// half a step each side (a narrower band a turn in place steps over, one way and back), and
    /// no less than [`PlanOptions::face_floor_deg`](crate::PlanOptions::face_floor_deg).
    pub(crate) fn bearing_floor(&self, step: f64) -> f64 {
        (step / 2.0).max(self.options.face_floor_deg)
    }

    /// Whether working `row` of `relation` in `region` may undo one of the region's sign
    /// conditions in a way that stops it: the change relation of the condition's variable, for
    /// the same parent signs, may move it out of the condition's set, and with the variable at
    /// that sign the row no longer gives `desired` alone (a bumper pressed stops the approach; a
    /// button pressed on the way, where the approach goes on as before, does not). Only the
    /// changes of variables for which `counts` holds are considered.
    fn may_break(
        &self,
        relation: &Relation,
        region: RegionIdx,
        row: &[Sign],
        desired: Sign,
        state: &Walk<'_>,
        counts: &dyn Fn(VarId) -> bool,
    ) -> bool {
        self.undoes(relation, region, relation, row, state, |moved| {
            counts(moved.0) && !self.goes_on(relation, row, desired, moved, state)
        })
    }

    /// Whether working `row` of `by` may move a variable of a sign condition of `region` (of
    /// `relation`) out of the condition's set, to a sign for which `stops` holds.
    fn undoes(
        &self,
        relation: &Relation,
        region: RegionIdx,
        by: &Relation,
        row: &[Sign],
        state: &Walk<'_>,
        stops: impl Fn((VarId, Sign)) -> bool,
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
                let Some(outputs) = self.effect(*k, by, row, state) else {
                    return false;
                };
                self.moves_out(*k, x, *signs, outputs, |next| stops((*k, next)))
            })
    }

    /// Whether one of the signs `outputs` of `k`'s change moves `k` (now `x`) out of `signs`,
    /// to a sign for which `stops` holds. A change that would take the variable out of its own
    /// domain does not happen.
    pub(crate) fn moves_out(
        &self,
        k: VarId,
        x: f64,
        signs: SignSet,
        outputs: SignSet,
        stops: impl Fn(Sign) -> bool,
    ) -> bool {
        let now = Sign::of(x).value();
        let domain = self.model.signs_of(k);
        outputs.iter().any(|s| {
            let next = Sign::of(f64::from(now + s.value()));
            s != Sign::Zero && domain.contains(next) && !signs.contains(next) && stops(next)
        })
    }

    /// Whether `row` of `relation` still gives `desired` alone once the discrete variable `k`
    /// has sign `next`, the rest of `state` as it is.
    pub(crate) fn goes_on(
        &self,
        relation: &Relation,
        row: &[Sign],
        desired: Sign,
        (k, next): (VarId, Sign),
        state: &Walk<'_>,
    ) -> bool {
        let mut overlay = state.overlay.to_vec();
        overlay.push((k, f64::from(next.value())));
        let then = Walk {
            overlay: &overlay,
            ..*state
        };
        relation
            .active(|v| then.get(v))
            .and_then(|r| relation.table(r))
            .and_then(|t| t.eval(row))
            == Some(SignSet::from(desired))
    }

    /// How fast `k` changes under `row` of `relation` (mapped by parent as in [`Self::effect`]):
    /// 0 where it does not change, its declared rate where it does, infinite where the rate is
    /// not declared.
    pub(crate) fn rate_of(
        &self,
        k: VarId,
        relation: &Relation,
        row: &[Sign],
        state: &Walk<'_>,
    ) -> f64 {
        let Some(effect) = self.effect(k, relation, row, state) else {
            return f64::INFINITY;
        };
        if effect == SignSet::from(Sign::Zero) {
            return 0.0;
        }
        let rate = self.change_relation(k).and_then(|r| {
            let RegionIdx::Listed(i) = r.active(|v| state.get(v))? else {
                return None;
            };
            let sub = row_for(r, relation, row);
            r.regions[i].rate(&sub?)
        });
        rate.map_or(f64::INFINITY, |r| r.per_s)
    }

    /// Whether the change of discrete `k` under `row` of `relation` is a learned event too thinly
    /// seen to refuse a turn by: its region declares the row's evidence (a learned model) and a
    /// rate whose standard error is as large as the rate itself, or nearly (fewer than two
    /// events, [`THIN_EVENTS`]). A turn that dropped the load once, at a wall the region does
    /// not know of, says little of whether turning drops it here.
    fn thin_event(&self, k: VarId, relation: &Relation, row: &[Sign], state: &Walk<'_>) -> bool {
        let Some(r) = self.change_relation(k) else {
            return false;
        };
        let (Some(sub), Some(region)) = (
            row_for(r, relation, row),
            r.active(|v| state.get(v)).and_then(|i| r.region(i)),
        ) else {
            return false;
        };
        region.measured(&sub)
            && region.rate(&sub).is_some_and(|rate| {
                rate.spread > 0.0 && (rate.per_s / rate.spread).powi(2) < THIN_EVENTS
            })
    }

    /// The signs `k` may change with under `row` of `relation` (mapped to the parents of `k`'s
    /// change relation by variable), in that relation's active region; `None` when the model
    /// does not say.
    pub(crate) fn effect(
        &self,
        k: VarId,
        relation: &Relation,
        row: &[Sign],
        state: &Walk<'_>,
    ) -> Option<SignSet> {
        let r = self.change_relation(k)?;
        let sub = row_for(r, relation, row);
        r.table(r.active(|v| state.get(v))?)?.eval(&sub?)
    }
}

/// Fewer events than this under a learned row (read from its rate and the rate's standard error,
/// the rate over the square root of the events) are too few to refuse a facing turn by
/// (`Planner::turn_stops`).
pub(crate) const THIN_EVENTS: f64 = 2.0;

/// How far from straight ahead, in degrees, a bearing range reaches for a line driven past its
/// point: a range around 0 to its nearer end, a range to one side of 0 to its farther end; at
/// most 90.
pub(crate) fn bearing_bound(range: &Interval) -> f64 {
    let (a, b) = (range.min().abs(), range.max().abs());
    if range.contains(0.0) {
        a.min(b)
    } else {
        a.max(b)
    }
    .min(90.0)
}

/// A row of `from` (one sign per parent of `from`) as a row of `to`: each parent of `to` takes
/// the sign it has in `row`; `None` when `to` has a parent that `from` does not.
pub(crate) fn row_for(to: &Relation, from: &Relation, row: &[Sign]) -> Option<Vec<Sign>> {
    to.parents
        .iter()
        .map(|p| from.parents.iter().position(|q| q == p).map(|j| row[j]))
        .collect()
}
