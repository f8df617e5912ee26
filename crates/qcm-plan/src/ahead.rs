//! Rules for learned models: look ahead along a value's own axis, and how much room a row leaves
//! in its region.

use qcm_algebra::{Condition, Domain, Sign};
use qcm_model::{RegionIdx, RelId, Relation, VarId};

use crate::plan::{Link, Plan, State, Via, Walk};
use crate::planner::{Planner, nearest_sign};

impl<'m> Planner<'m> {
    /// The region the chain is entering: that of its last link reached through getContext or
    /// the look-ahead (none when it enters no region).
    pub(crate) fn entering(&self, chain: &[Link]) -> Option<(RelId, RegionIdx)> {
        chain.iter().rev().find_map(|l| match l.via {
            Via::Context { relation, region }
            | Via::Ahead {
                relation, region, ..
            } => Some((relation, region)),
            _ => None,
        })
    }

    /// How far each of `rows` (of `relation` in its active `region`) gets: its declared rate (1
    /// where the model declares none for every row) times the room it leaves in its own region
    /// and in the region the chain is `entering` (a row that meets one condition of it by
    /// breaking another helps nothing).
    pub(crate) fn rooms(
        &self,
        relation: &Relation,
        region: RegionIdx,
        rows: &[Vec<Sign>],
        entering: Option<(RelId, RegionIdx)>,
        state: &Walk<'_>,
    ) -> Vec<f64> {
        let own = relation.region(region);
        let rates: Option<Vec<f64>> = rows
            .iter()
            .map(|row| own.and_then(|r| r.rate(row)).map(|r| r.per_s))
            .collect();
        let own = own.map_or(&[][..], |r| r.when.conditions.as_slice());
        let entering = entering
            .and_then(|(relation, region)| self.model.relation(relation).region(region))
            .map_or(&[][..], |r| r.when.conditions.as_slice());
        rows.iter()
            .enumerate()
            .map(|(j, row)| {
                let rate = rates.as_ref().map_or(1.0, |r| r[j]);
                rate * self
                    .room(own, relation, row, state)
                    .min(self.room(entering, relation, row, state))
            })
            .collect()
    }

    /// Looking ahead along a value's own axis: moving from `from` to `to`, the value passes the
    /// landmarks that its change relation places on it. When a stretch beyond one of them lies in
    /// a region (the other values as they are now, but for a distance approached, whose point
    /// is taken to be straight ahead as the approach will have it) where the change cannot have
    /// the needed sign, the value would stop there; so the unmet conditions of a region that
    /// covers the stretch and does yield the sign are pursued first, fewest unmet first, for the
    /// blocked stretch nearest the target. Of a learned model only regions
    /// whose samples reach into the stretch count ([`qcm_model::Region::seen_at`]): a box that
    /// merely extends there says nothing about passing it. Returns whether it took over the
    /// branch; where no region lets the value pass a stretch, the value goes as far as the
    /// model lets it.
    pub(crate) fn clear_ahead(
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
        // What moves along is read only where a stretch does not pass as the state is.
        let mut along = None;
        // A distance to a point is approached facing the point (the anti-orbit and reach
        // rules): the stretches are judged as the approach will cross them, with the point
        // ahead, not as the robot happens to be turned now.
        let faced = self
            .model
            .var(var)
            .bearing
            .filter(|_| desired == Sign::Minus);
        // The stretch nearest the target first: what the last stretch needs is what the
        // approach must bring along; the stretches before it are cleared on the way.
        for (cut, at) in stretches(relation, var, from, to).into_iter().rev() {
            let value = |k: VarId| {
                if k == var {
                    Some(at)
                } else if Some(k) == faced {
                    Some(0.0)
                } else {
                    state.get(k)
                }
            };
            if passes(relation, var, at, desired, value) {
                continue;
            }
            let along = along.get_or_insert_with(|| self.along(relation, var, desired, state));
            if passes_along(relation, var, at, desired, along, state) {
                continue;
            }
            let best = relation
                .regions
                .iter()
                .enumerate()
                .filter(|(_, r)| r.table.can_yield(desired) && r.seen_at(var, at))
                .map(|(idx, r)| (idx, r.when.unmet(|k| value(*k))))
                .filter(|(_, unmet)| unmet.iter().all(|(k, _)| *k != var))
                // A way back (see `Planner::bounces`) after the ways on.
                .min_by_key(|(idx, unmet)| {
                    (
                        self.bounces(relation, *idx, desired, unmet, state),
                        unmet.len(),
                    )
                });
            let Some((region, unmet)) = best else {
                continue;
            };
            let via = Via::Ahead {
                relation: rel_id,
                region: RegionIdx::Listed(region),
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

    /// The other values that moving `var` the `desired` way moves along with it (the first row
    /// of the active region's inverse, through each value's own change where it gives one sign),
    /// each with the places it passes on its way: a point in every stretch between the landmarks
    /// of `relation` on it, in travel order from where it is to the end of its domain. Read
    /// from the state's cells only (which region is active, which side of each landmark).
    pub(crate) fn along(
        &self,
        relation: &Relation,
        var: VarId,
        desired: Sign,
        state: &Walk<'_>,
    ) -> Vec<(VarId, Vec<f64>)> {
        let Some(row) = relation
            .active(|k| state.get(k))
            .and_then(|r| relation.table(r))
            .and_then(|t| t.inverse(desired).into_iter().next())
        else {
            return Vec::new();
        };
        relation
            .context_vars()
            .into_iter()
            .filter(|k| *k != var)
            .filter_map(|k| {
                let Domain::Continuous(domain) = self.model.var(k).domain else {
                    return None;
                };
                let sign = self.effect(k, relation, &row, state)?.single()?;
                let x = state.get(k)?;
                let end = match sign {
                    Sign::Plus => domain.max(),
                    Sign::Minus => domain.min(),
                    Sign::Zero => return None,
                };
                let last = landmarks_on(relation, k)
                    .filter(|l| l.is_finite())
                    .fold(x, |a, l| {
                        if sign == Sign::Plus {
                            a.max(l)
                        } else {
                            a.min(l)
                        }
                    });
                let end = if end.is_finite() {
                    end
                } else {
                    last + f64::from(sign.value())
                };
                let places = stretches(relation, k, x, end)
                    .into_iter()
                    .map(|(_, at)| at)
                    .collect();
                Some((k, places))
            })
            .collect()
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
    pub(crate) fn room(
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
}

/// The bounds that the range conditions of `relation`'s regions put on `var` (with repeats).
pub(crate) fn landmarks_on(relation: &Relation, var: VarId) -> impl Iterator<Item = f64> + '_ {
    relation
        .regions
        .iter()
        .flat_map(|r| &r.when.conditions)
        .filter(move |(k, _)| *k == var)
        .filter_map(|(_, c)| match c {
            Condition::InRange(range) => Some([range.min(), range.max()]),
            Condition::SignIn(_) => None,
        })
        .flatten()
}

/// The stretches a value passes moving from `from` to `to`: for each landmark the relation
/// places on it in between, in travel order, the landmark and a point beyond it (midway to the
/// next landmark or the target).
pub(crate) fn stretches(relation: &Relation, var: VarId, from: f64, to: f64) -> Vec<(f64, f64)> {
    let (lo, hi) = (from.min(to), from.max(to));
    let mut cuts: Vec<f64> = landmarks_on(relation, var)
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
pub(crate) fn passes(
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

/// Whether the change of `var` can have `desired` at `at` with the values that move along
/// ([`Planner::along`]) anywhere on their way, each where it is or in a stretch it passes: a
/// value looked ahead to alone would be judged in a state that cannot come (a load near its
/// target while the robot carrying it is still far from it). At most [`ALONG_STATES`] states.
pub(crate) fn passes_along(
    relation: &Relation,
    var: VarId,
    at: f64,
    desired: Sign,
    along: &[(VarId, Vec<f64>)],
    state: &Walk<'_>,
) -> bool {
    if along.iter().all(|(_, places)| places.is_empty()) {
        return false;
    }
    // Each moving value's choice: 0 where it is, i where its (i - 1)th stretch is. Every value
    // where it is, the first state, is the one the caller judged already.
    let mut pick = vec![0usize; along.len()];
    for _ in 1..ALONG_STATES {
        // The next combination, the first value fastest.
        let mut j = 0;
        loop {
            if j == pick.len() {
                return false;
            }
            pick[j] += 1;
            if pick[j] <= along[j].1.len() {
                break;
            }
            pick[j] = 0;
            j += 1;
        }
        let value = |k: VarId| {
            if k == var {
                return Some(at);
            }
            match along.iter().position(|(v, _)| *v == k) {
                Some(j) if pick[j] > 0 => along[j].1.get(pick[j] - 1).copied(),
                _ => state.get(k),
            }
        };
        if passes(relation, var, at, desired, value) {
            return true;
        }
    }
    false
}

/// The most states [`passes_along`] judges for one stretch, the state as it is included.
const ALONG_STATES: usize = 256;

/// Whether, once `unmet` is met (each range at its nearest point, each sign set at its
/// nearest sign), `x` can go from `from` to `to` with its change keeping the sign `desired` on
/// every stretch (see [`passes`]).
pub(crate) fn goes_all_the_way(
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
