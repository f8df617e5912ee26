//! Second-order chains: a value whose rate of change is another value (a position and its
//! velocity, declared by the model's `derivative`), and a slope the action alone cannot climb.
//!
//! The paper's traversal asks the position to move, so the velocity to have the position's sign,
//! so its change to have that sign: where a slope makes that change impossible for every action,
//! getContext sends the position back to the nearest region that can give it, and from there up
//! the slope again, and the system oscillates at the foot of the slope for ever.
//!
//! What lets the value through is not a region but energy. The velocity's change relation, with
//! its rates, is an acceleration that depends on the position (one typical value per region and
//! row). Under a fixed way of acting (always the row that accelerates most toward the target),
//! that acceleration is a force field along the position's axis, and the system keeps the energy
//! `v²/2 + U(x)`, where `U` is minus the integral of the acceleration. So the target is reachable
//! by pushing toward it from now on exactly when `U` stays below that energy all the way there,
//! counting the excursion first away from it while the velocity points away. The accelerations
//! are taken cautiously (each row's typical rate less its spread), and since `U` is linear between
//! the relation's landmarks, checking it at the landmarks is exact for that estimate.
//!
//! The rule: push toward the target, except while the value moves away from it without the
//! energy to come back over what lies ahead; then push on, away (every push along the velocity
//! adds energy), until it has. From rest the first push is toward the target, so that if a slope
//! stops the value, the swing back starts from higher up. Where the cautious estimate says the
//! energy is short and the typical one (the rates as they are) says it is enough, both ways are
//! proposed, pumping first: a controller that keeps its choice then turns back only once the
//! cautious estimate agrees, and does not flicker back when the estimate drifts near the turn.
//!
//! The same energy says when to brake: moving toward a target whose far side lies inside the
//! domain, the value brakes (the rows that push back) where braking from then on (cautiously)
//! would stop it only beyond that side, and goes on braking until it would stop before the
//! target's middle, so that it comes to rest in the target rather than run past it (a goal on
//! the derivative too: come to rest there).
//!
//! Nothing here names a world: the pair comes from `derivative`, the force field from the
//! relation's regions, tables and rates.

use qcm_algebra::Sign;
use qcm_model::{RegionIdx, RelId, Relation, VarId};

use crate::ahead::landmarks_on;
use crate::goal::{Subgoal, Target, remaining};
use crate::plan::{Energy, Link, Plan, Via, Walk};
use crate::planner::Planner;

/// What the momentum rule decides for a value with a declared derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Momentum {
    /// The derivative (the velocity).
    pub(crate) derivative: VarId,
    /// Its change relation (the acceleration).
    pub(crate) relation: RelId,
    /// The sign the derivative is pushed toward now, and what the energy is for the target.
    pub(crate) first: (Sign, Energy),
    /// Where the cautious and the typical estimate disagree, the other way too, proposed
    /// second: a controller that keeps its last choice keeps pumping until the cautious
    /// estimate says the energy is enough, and keeps going for the target until even the typical
    /// one says it is not (the hysteresis that keeps the swing from flickering at its turn); and
    /// likewise for braking.
    pub(crate) second: Option<(Sign, Energy)>,
}

impl<'m> Planner<'m> {
    /// The momentum rule's decision for `var` (a value with a declared derivative) to reach
    /// `target` from the state; `None` when the rule does not apply: no derivative, no value for
    /// it, no action among the parents of its change, the target already holds, or the model
    /// determines no row where the value is (every row of more than one sign, or a row that moves
    /// it without a rate).
    pub(crate) fn momentum_choice(
        &self,
        var: VarId,
        target: Target,
        state: &Walk<'_>,
    ) -> Option<Momentum> {
        let x = self.model.var(var);
        let derivative = x.derivative?;
        if x.angle {
            return None;
        }
        let from = state.get(var)?;
        let step = remaining(target, from, false)?;
        let vel = state.get(derivative)?;
        let change = self.model.var(derivative).change?;
        let relation_id = self.model.relation_id_for(change)?;
        let relation = self.model.relation(relation_id);
        // With no action among its parents, nothing can push the derivative.
        if relation
            .parents
            .iter()
            .all(|p| self.model.var(*p).is_observed())
        {
            return None;
        }
        let toward = Sign::of(step);
        if toward == Sign::Zero {
            return None;
        }
        let reaches = |cautious| {
            Field::new(self, relation, var, toward, cautious, state)
                .map(|f| f.reaches(from, from + step, vel, toward))
        };
        let (cautious, typical) = (reaches(true)?, reaches(false)?);
        let dir = f64::from(toward.value());
        // Moving toward the target: where would braking from now on (the rows that push back,
        // each less its spread: the braking it can count on) stop the value, beyond the target's
        // far side (it must brake now), beyond the target's middle, or before it? `None` where
        // the target has no far side inside the domain (an end stops the value there).
        let braking_stops = || -> Option<Option<(bool, bool)>> {
            let far = far_side(target, toward)?;
            let within = match self.model.var(var).domain {
                qcm_algebra::Domain::Continuous(d) => d.min() < far && far < d.max(),
                qcm_algebra::Domain::Signs(_) => false,
            };
            if !within || (far - from) * dir <= 0.0 {
                return Some(None);
            }
            let middle = (from + step + far) / 2.0;
            let field = Field::new(self, relation, var, -toward, true, state)?;
            let stop = field.stop(from, vel * vel / 2.0, dir).map(|s| s.at);
            let beyond = |x: f64| stop.is_none_or(|s| (s - x) * dir >= 0.0);
            Some(Some((beyond(far), beyond(middle))))
        };
        // Moving away without the energy to come back over what lies ahead: on, away (the
        // swing). Otherwise toward the target: from rest too, so that if a slope stops the value
        // the swing back starts from higher up; but not so fast that it runs past the target.
        let away = vel * dir < 0.0;
        let toward_now = (
            toward,
            if cautious {
                Energy::Enough
            } else {
                Energy::Short
            },
        );
        let (first, second) = if away {
            match (cautious, typical) {
                (true, _) => (toward_now, None),
                (false, false) => ((-toward, Energy::Short), None),
                (false, true) => ((-toward, Energy::Short), Some((toward, Energy::Enough))),
            }
        } else if vel * dir > 0.0 {
            // Braking starts where the stop would lie beyond the far side, and once braking, it
            // goes on until the stop lies before the middle (in between, both are proposed, and
            // the controller keeps what it was doing): the stop lands in the target's far half.
            let brake = (-toward, Energy::TooMuch);
            match braking_stops()? {
                Some((true, _)) => (brake, None),
                Some((false, true)) => (toward_now, Some(brake)),
                Some((false, false)) | None => (toward_now, None),
            }
        } else {
            (toward_now, None)
        };
        // The active region must say how to push each way.
        for (way, _) in std::iter::once(first).chain(second) {
            self.best_row(relation, var, from, way, false, state)?;
        }
        Some(Momentum {
            derivative,
            relation: relation_id,
            first,
            second,
        })
    }

    /// Follows the momentum rule's decision from the last link of `chain` (the value's target):
    /// the derivative toward `toward`, through the row of its change relation's active region
    /// that accelerates most that way, to the actions of that row.
    pub(crate) fn swing(
        &self,
        chain: &mut Vec<Link>,
        var: VarId,
        momentum: Momentum,
        state: &Walk<'_>,
        plan: &mut Plan,
    ) {
        for way in std::iter::once(momentum.first).chain(momentum.second) {
            self.push_way(chain, var, &momentum, way, state, plan);
        }
    }

    /// One way of the momentum rule: the derivative toward `toward`, then the actions of the
    /// row that accelerates most that way.
    fn push_way(
        &self,
        chain: &mut Vec<Link>,
        var: VarId,
        momentum: &Momentum,
        (toward, energy): (Sign, Energy),
        state: &Walk<'_>,
        plan: &mut Plan,
    ) {
        let relation = self.model.relation(momentum.relation);
        let Some(from) = state.get(var) else {
            return;
        };
        let Some((region, row, _)) = self.best_row(relation, var, from, toward, false, state)
        else {
            return;
        };
        chain.push(Link {
            subgoal: Subgoal {
                var: momentum.derivative,
                target: Target::Sign(toward),
            },
            via: Via::Momentum {
                relation: momentum.relation,
                energy,
            },
        });
        // The link is a step of the traversal like any other: cut as a loop or too deep.
        if let Some(reason) = self.cut(chain) {
            plan.block(chain, reason);
            chain.pop();
            return;
        }
        for (parent, sign) in relation.parents.iter().zip(&row) {
            if self.model.var(*parent).is_observed() {
                continue;
            }
            let subgoal = Subgoal {
                var: *parent,
                target: Target::Sign(*sign),
            };
            let via = Via::Inverse {
                relation: momentum.relation,
                region,
            };
            self.follow(chain, subgoal, via, state, plan);
        }
        chain.pop();
    }

    /// Of the rows the actions can choose in the region of `relation` active with `var` at `at`
    /// (other values as they are; a parent that is a value keeps its sign), the one whose
    /// acceleration (sign times rate) is largest toward `toward`, with its region and
    /// acceleration. Rows of more than one sign (unknown, ambiguous) are passed over; `None`
    /// when no row is left, or when one moves the derivative without a rate.
    /// `cautious` counts each row's spread against it: the acceleration toward `toward` is the
    /// typical one less the spread.
    fn best_row(
        &self,
        relation: &Relation,
        var: VarId,
        at: f64,
        toward: Sign,
        cautious: bool,
        state: &Walk<'_>,
    ) -> Option<(RegionIdx, Vec<Sign>, f64)> {
        let overlay = [(var, at)];
        let here = Walk {
            overlay: &overlay,
            ..*state
        };
        let region = relation.active(|k| here.get(k))?;
        let table = relation.table(region)?;
        let listed = relation.region(region);
        let mut rows: Vec<Vec<Sign>> = vec![Vec::new()];
        for parent in &relation.parents {
            let signs: Vec<Sign> = if self.model.var(*parent).is_observed() {
                vec![Sign::of(here.get(*parent)?)]
            } else {
                self.model.signs_of(*parent).iter().collect()
            };
            rows = rows
                .into_iter()
                .flat_map(|row| {
                    signs.iter().map(move |s| {
                        let mut row = row.clone();
                        row.push(*s);
                        row
                    })
                })
                .collect();
        }
        let mut best: Option<(Vec<Sign>, f64)> = None;
        for row in rows {
            let Some(sign) = table.eval(&row).and_then(|o| o.single()) else {
                continue;
            };
            let rate = listed.and_then(|r| r.rate(&row));
            let (acc, spread) = match (sign, rate) {
                (Sign::Zero, _) => (0.0, rate.map_or(0.0, |r| r.spread)),
                (_, Some(rate)) => (f64::from(sign.value()) * rate.per_s, rate.spread),
                // It moves the derivative, but how fast the model does not say.
                (_, None) => return None,
            };
            let gain = acc * f64::from(toward.value()) - if cautious { spread } else { 0.0 };
            if best.as_ref().is_none_or(|(_, b)| gain > *b) {
                best = Some((row, gain));
            }
        }
        best.map(|(row, gain)| (region, row, gain * f64::from(toward.value())))
    }
}

/// The acceleration along a value's axis under the rows that push toward one sign (typical, or
/// cautious: each less its spread, what the value can count on): constant between the landmarks
/// of the relation on the value (and the ends of its domain).
struct Field {
    /// Borders of the stretches, ascending, from the domain's lower end (or `-inf`) to its upper
    /// end (or `+inf`).
    borders: Vec<f64>,
    /// The acceleration on each stretch (`None` where the model determines no row: nothing
    /// there can be counted on).
    acc: Vec<Option<f64>>,
}

/// Where a value moving through a [`Field`] stops.
struct Stop {
    /// Where.
    at: f64,
    /// The energy it keeps, counted from the potential where it started: what it started with
    /// when it turned freely, less when an end or a stretch the model says nothing of stopped
    /// it first.
    energy: f64,
}

impl Field {
    /// Where the value, at `from` with kinetic energy `energy` and moving the way `motion` (1 or
    /// -1) says, turns: where the potential (0 at `from`) rises to the energy. An end of the
    /// domain stops it there, and so does a stretch the model says nothing of, with the
    /// potential it has there; `None` when it never turns (an open end).
    fn stop(&self, from: f64, energy: f64, motion: f64) -> Option<Stop> {
        let mut i = self.stretch(from);
        let mut at = from;
        let mut potential = 0.0;
        loop {
            let Some(acc) = self.acc[i] else {
                return Some(Stop {
                    at,
                    energy: energy.min(potential),
                });
            };
            // Moving by `motion`, the potential changes by -acc * motion per unit.
            let rise = -acc * motion;
            let end = if motion < 0.0 {
                self.borders[i]
            } else {
                self.borders[i + 1]
            };
            let length = (at - end).abs();
            if rise > 0.0 && potential + rise * length >= energy {
                let at = at + motion * (energy - potential) / rise;
                return Some(Stop { at, energy });
            }
            if end.is_infinite() {
                return None;
            }
            potential += rise * length;
            at = end;
            let next = if motion < 0.0 {
                i.checked_sub(1)
            } else {
                Some(i + 1)
            };
            match next.filter(|n| *n < self.acc.len()) {
                Some(n) => i = n,
                None => {
                    return Some(Stop {
                        at,
                        energy: potential,
                    });
                }
            }
        }
    }

    fn new(
        planner: &Planner<'_>,
        relation: &Relation,
        var: VarId,
        toward: Sign,
        cautious: bool,
        state: &Walk<'_>,
    ) -> Option<Field> {
        let domain = match planner.model.var(var).domain {
            qcm_algebra::Domain::Continuous(range) => range,
            qcm_algebra::Domain::Signs(_) => return None,
        };
        let mut borders: Vec<f64> = landmarks_on(relation, var)
            .filter(|b| b.is_finite() && domain.min() < *b && *b < domain.max())
            .collect();
        borders.push(domain.min());
        borders.push(domain.max());
        borders.sort_by(f64::total_cmp);
        borders.dedup();
        if borders.len() < 2 {
            // A domain of one point: nowhere to move.
            return None;
        }
        let acc = borders
            .windows(2)
            .map(|w| {
                let at = match (w[0].is_finite(), w[1].is_finite()) {
                    (true, true) => (w[0] + w[1]) / 2.0,
                    (false, true) => w[1] - 1.0,
                    (true, false) => w[0] + 1.0,
                    (false, false) => 0.0,
                };
                planner
                    .best_row(relation, var, at, toward, cautious, state)
                    .map(|(_, _, acc)| acc)
            })
            .collect();
        Some(Field { borders, acc })
    }

    /// The stretch holding `x` (the one above a border it sits on, the last at the upper end).
    fn stretch(&self, x: f64) -> usize {
        let above = self.borders.partition_point(|b| *b <= x);
        above.saturating_sub(1).min(self.acc.len() - 1)
    }

    /// Whether the value, at `from` with velocity `vel` and pushed toward `toward` from now on,
    /// gets to `to`: the potential stays below the energy all the way (after the excursion away
    /// from `to` while the velocity points away; an end of the domain stops the value there, and
    /// so does a stretch the model says nothing of). A stretch the model says nothing of on the
    /// way to `to` is not passed.
    fn reaches(&self, from: f64, to: f64, vel: f64, toward: Sign) -> bool {
        let dir = f64::from(toward.value());
        let mut energy = vel * vel / 2.0;
        if vel * dir < 0.0 {
            // Away first, to where the value turns (or is stopped).
            match self.stop(from, energy, -dir) {
                Some(stop) => energy = stop.energy,
                None => return false,
            }
        }
        // Toward the target: the potential must stay below the energy at every border passed
        // and at the target (it is linear in between).
        let mut potential = 0.0;
        let mut at = from;
        let mut i = self.stretch(from);
        loop {
            let end = if dir > 0.0 {
                self.borders[i + 1].min(to)
            } else {
                self.borders[i].max(to)
            };
            let Some(acc) = self.acc[i] else {
                return false;
            };
            potential -= acc * dir * (end - at).abs();
            if potential >= energy {
                return false;
            }
            if end == to {
                return true;
            }
            at = end;
            let next = if dir > 0.0 {
                Some(i + 1)
            } else {
                i.checked_sub(1)
            };
            match next.filter(|n| *n < self.acc.len()) {
                Some(n) => i = n,
                None => return false,
            }
        }
    }
}

/// The side of `target` a value moving toward it by `toward` would run out of: `None` for a
/// sign target.
fn far_side(target: Target, toward: Sign) -> Option<f64> {
    let dir = f64::from(toward.value());
    match target {
        Target::Approx { value, tolerance } => Some(value + dir * tolerance),
        Target::Range(range) if dir > 0.0 => Some(range.max()),
        Target::Range(range) => Some(range.min()),
        Target::Sign(_) => None,
    }
}
