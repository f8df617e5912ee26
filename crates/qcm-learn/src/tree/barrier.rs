//! Barriers: where the world stops a value in one context and lets it pass in another.
//!
//! The description-length criterion of the tree explains the *sign* of a change where samples
//! are. It cannot see where samples are not: a value pushed toward a point and stopped there,
//! again and again, under one value of a discrete variable (a carried load dropped where it
//! meets a standing wall; a body stopped by it), while under another value the same pushes carry
//! it past. The rows on both sides read the same, so no cut pays, and a planner reading the
//! model would push on against the barrier for ever.
//!
//! The *push* toward one end of the relation's own value `x` is every sample that moves `x` with
//! the one sign `s` that its leaf's row for its action tuple gives. A barrier is found for one cut of a discrete
//! context variable `c` between two of its signs:
//!
//! - on one side of the cut, the push never takes `x` past an extreme `e` in the direction of
//!   `s`, and at least [`MIN_STOPS`] stays (runs of consecutive pushing steps with the same
//!   actions) end within `δ` of `e` *with the actions unchanged*: the world ended them (at the
//!   next step the value stopped moving, or the state left the push), not the agent. Two such
//!   stays are enough where they are unlikely to lie together by chance: of the stays the world
//!   ended on that side, wherever they ended, few enough that another falling within `δ` of the
//!   extreme has a chance under [`PAIR_CHANCE`] were they spread evenly over where the push went
//!   (a tour that carried a load into a standing wall twice, and into the arena's edges at a few
//!   other places);
//! - on the other side, at least [`MIN_PASSES`] stays of the push take `x` beyond `e` by more
//!   than `δ`.
//!
//! `δ` is three times the median step of `x` along the stopped side's stays: how close to one
//! place the stops must be to be one place. Where an explorer merely did not go, stays end where
//! the agent changed its actions, and are not counted. Of correlated contexts that stop the push
//! at one place (a proxy), the one with the most stops there names the barrier (the first by
//! name of those alike): a bumper pressed after some of the drops at a standing wall stops the
//! push there too, but the wall's own state explains every drop.
//!
//! Every leaf of the push that reaches past `e` is then cut on `c`, and its stopped side again on
//! `x` at `e` (a landmark with `δ` as its uncertainty). The stopped side beyond `e` holds no
//! pushing sample, so its pushing rows are unknown: a planner that looks ahead along `x` sees
//! that this context does not take the value past `e`, and that the other one does.

use qcm_algebra::Sign;

use super::{Bound, Grower, Landmark, interval_bounds, read_row};

/// Stays that must end at the same place, with the actions unchanged, to make a barrier.
pub const MIN_STOPS: usize = 3;

/// How unlikely by chance two stops at one place must be to make a barrier of two (see
/// [`unlikely_pair`]).
pub const PAIR_CHANCE: f64 = 0.05;

/// Stays on the other side of the context's cut that must go past it.
pub const MIN_PASSES: usize = 3;

/// A barrier: pushing the value the way of `sign`, the side of the discrete context
/// `context`'s cut at `between` (below it when `stopped_below`) stops at `mark`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Barrier {
    sign: Sign,
    context: usize,
    between: f64,
    stopped_below: bool,
    mark: Landmark,
}

/// How far `a` lies beyond `b` in the direction of `sign`.
fn beyond(sign: Sign, a: f64, b: f64) -> f64 {
    if sign == Sign::Plus { a - b } else { b - a }
}

impl Grower<'_> {
    /// Cuts the leaves at every barrier on the target's own value `x` (see the module
    /// documentation), one barrier at a time, until no new one is found.
    pub(super) fn barriers(&mut self, x: usize) {
        let mut found: Vec<Barrier> = Vec::new();
        for sign in [Sign::Minus, Sign::Plus] {
            while let Some(barrier) = self.barrier(x, sign, &found) {
                self.cut_at(barrier);
                found.push(barrier);
            }
        }
    }

    /// The next sample after `i` in its episode, repeats left out.
    fn next_sample(&self, i: u32) -> Option<u32> {
        let s = self.samples;
        let j = (i as usize + 1..s.len()).find(|&j| !s.repeat[j])?;
        (s.episode[j] == s.episode[i as usize]).then_some(j as u32)
    }

    /// The stays of some samples (sorted by index): runs of samples that follow one another
    /// with the same actions.
    fn stays(&self, members: &[u32]) -> Vec<Vec<u32>> {
        let tuple = |i: u32| self.samples.tuple[i as usize];
        let mut stays: Vec<Vec<u32>> = Vec::new();
        for &i in members {
            match stays.last_mut() {
                Some(stay)
                    if stay.last().is_some_and(|&p| {
                        self.next_sample(p) == Some(i) && tuple(p) == tuple(i)
                    }) =>
                {
                    stay.push(i)
                }
                _ => stays.push(vec![i]),
            }
        }
        stays
    }

    /// Whether leaf `l`'s row for `tuple` reads `sign` alone.
    fn pushes(&self, l: usize, tuple: usize, sign: Sign) -> bool {
        read_row(&self.leaves[l].visits[tuple], self.options.noise, false)
            .and_then(|out| out.single())
            == Some(sign)
    }

    /// Per sample, whether it pushes the way of `sign` and moves that way (see the module
    /// documentation).
    fn push(&self, sign: Sign) -> Vec<bool> {
        let moving = (sign.value() + 1) as u32;
        let mut push = vec![false; self.samples.len()];
        for (l, members) in self.members.iter().enumerate() {
            for &i in members {
                let key = self.keys[i as usize];
                push[i as usize] = key % 3 == moving && self.pushes(l, (key / 3) as usize, sign);
            }
        }
        push
    }

    /// The barrier on `x` for pushes the way of `sign` not yet in `found` whose stopped side
    /// holds the most stops (of correlated contexts that stop the push at one place, the one
    /// that explains the most stops; the first by name of those alike).
    fn barrier(&self, x: usize, sign: Sign, found: &[Barrier]) -> Option<Barrier> {
        let push = self.push(sign);
        let pushing: Vec<u32> = (0..self.samples.len() as u32)
            .filter(|&i| push[i as usize])
            .collect();
        if pushing.is_empty() {
            return None;
        }
        let mut best: Option<(usize, Barrier)> = None;
        for (axis, &c) in self.contexts.iter().enumerate() {
            let Some((_, Bound::Signs(signs))) = self.root.iter().find(|(v, _)| *v == c) else {
                continue;
            };
            if self.continuous[axis] || c == x {
                continue;
            }
            let values: Vec<f64> = signs.iter().map(|s| f64::from(s.value())).collect();
            for pair in values.windows(2) {
                let between = (pair[0] + pair[1]) / 2.0;
                for stopped_below in [true, false] {
                    let side =
                        |i: &u32| (self.samples.context[c][*i as usize] < between) == stopped_below;
                    let (stopped, other): (Vec<u32>, Vec<u32>) =
                        pushing.iter().copied().partition(side);
                    let Some((mark, stops)) = self.stop(sign, &stopped, &other, x, &push) else {
                        continue;
                    };
                    let again = found.iter().any(|b| {
                        b.sign == sign
                            && (b.mark.value - mark.value).abs() <= b.mark.error.max(mark.error)
                    });
                    if !again && best.as_ref().is_none_or(|(n, _)| stops > *n) {
                        let barrier = Barrier {
                            sign,
                            context: c,
                            between,
                            stopped_below,
                            mark,
                        };
                        best = Some((stops, barrier));
                    }
                }
            }
        }
        best.map(|(_, barrier)| barrier)
    }

    /// Whether the stays of `stopped` (pushing samples) end at one extreme of `x` that the
    /// stays of `other` pass: the landmark there and the number of stays the world ended
    /// there, if so.
    fn stop(
        &self,
        sign: Sign,
        stopped: &[u32],
        other: &[u32],
        x: usize,
        push: &[bool],
    ) -> Option<(Landmark, usize)> {
        let values = &self.samples.context[x];
        let value = |i: u32| values[i as usize];
        let extreme = stopped
            .iter()
            .map(|&i| value(i))
            .max_by(|a, b| beyond(sign, *a, *b).total_cmp(&0.0))?;
        let stays = self.stays(stopped);
        let mut steps: Vec<f64> = stays
            .iter()
            .flat_map(|s| s.windows(2).map(|w| (value(w[1]) - value(w[0])).abs()))
            .collect();
        if steps.is_empty() {
            return None;
        }
        steps.sort_by(f64::total_cmp);
        let delta = (3.0 * steps[steps.len() / 2]).max(self.options.resolution);
        let tuple = |i: u32| self.samples.tuple[i as usize];
        // Where the stays the world ended (the next step under the same actions no longer
        // pushes) ended.
        let ends: Vec<f64> = stays
            .iter()
            .filter_map(|stay| {
                let &last = stay.last()?;
                self.next_sample(last)
                    .is_some_and(|next| tuple(next) == tuple(last) && !push[next as usize])
                    .then(|| value(last))
            })
            .collect();
        let at_extreme = ends
            .iter()
            .filter(|&&end| beyond(sign, extreme, end) <= delta)
            .count();
        // Where the push went on the stopped side: the span the ends could have lain over.
        let span = || {
            let (lo, hi) = stopped
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &i| {
                    (lo.min(value(i)), hi.max(value(i)))
                });
            hi - lo
        };
        let enough = at_extreme >= MIN_STOPS
            || (at_extreme == 2 && unlikely_pair(ends.len(), span(), delta));
        if !enough {
            return None;
        }
        let passes = self
            .stays(other)
            .iter()
            .filter(|stay| {
                stay.iter()
                    .any(|&i| beyond(sign, value(i), extreme) > delta)
            })
            .count();
        (passes >= MIN_PASSES).then_some((
            Landmark {
                var: x,
                value: extreme,
                error: delta,
            },
            at_extreme,
        ))
    }

    /// Cuts every leaf that pushes the barrier's way and reaches past it: on the context, and
    /// the stopped side again at the barrier.
    fn cut_at(&mut self, barrier: Barrier) {
        let context_mark = Landmark {
            var: barrier.context,
            value: barrier.between,
            error: 0.0,
        };
        let (x, sign, at) = (barrier.mark.var, barrier.sign, barrier.mark.value);
        let mut cut_any = false;
        for l in (0..self.leaves.len()).rev() {
            if !(0..self.leaves[l].visits.len()).any(|t| self.pushes(l, t, sign)) {
                continue;
            }
            let bounds = &self.leaves[l].bounds;
            let (lo, hi) = match bounds.iter().chain(self.root).find(|(v, _)| *v == x) {
                Some((_, Bound::Range(lo, hi))) => (*lo, *hi),
                _ => (f64::NEG_INFINITY, f64::INFINITY),
            };
            let (near, far) = if sign == Sign::Plus {
                (lo, hi)
            } else {
                (hi, lo)
            };
            if beyond(sign, far, at) <= 0.0 {
                continue;
            }
            let by_context = interval_bounds(bounds, self.root, barrier.context, &[context_mark]);
            let (stopped, passing) = if barrier.stopped_below {
                (&by_context[0], &by_context[1])
            } else {
                (&by_context[1], &by_context[0])
            };
            let empty = |b: &[(usize, Bound)]| {
                b.iter()
                    .any(|(_, bound)| matches!(bound, Bound::Signs(s) if s.is_empty()))
            };
            let mut parts = Vec::new();
            if !empty(passing) {
                parts.push(passing.clone());
            }
            if !empty(stopped) {
                if beyond(sign, at, near) > 0.0 {
                    parts.extend(interval_bounds(stopped, self.root, x, &[barrier.mark]));
                } else {
                    parts.push(stopped.clone());
                }
            }
            if parts.len() > 1 {
                self.replace(l, parts);
                cut_any = true;
            }
        }
        if cut_any {
            self.landmarks.push(Some(context_mark));
            self.landmarks.push(Some(barrier.mark));
        }
    }

    /// Replaces leaf `l` by parts with these bounds, each holding the members inside it.
    fn replace(&mut self, l: usize, parts: Vec<Vec<(usize, Bound)>>) {
        let leaf = self.leaves.remove(l);
        let members = self.members.remove(l);
        for (k, bounds) in parts.into_iter().enumerate() {
            let inside: Vec<u32> = members
                .iter()
                .copied()
                .filter(|&i| self.inside(&bounds, i, usize::MAX))
                .collect();
            // Where the part was seen: over its own samples (none: a point at the parent's
            // lowest value, so that no stretch of it reads as seen).
            let seen = leaf
                .seen
                .iter()
                .map(|&(v, lo, hi)| {
                    let values = &self.samples.context[v];
                    let range = inside.iter().map(|&i| values[i as usize]).fold(
                        None,
                        |acc: Option<(f64, f64)>, x| {
                            Some(acc.map_or((x, x), |(a, b)| (a.min(x), b.max(x))))
                        },
                    );
                    let (a, b) = range.unwrap_or((lo, lo.min(hi)));
                    (v, a, b)
                })
                .collect();
            let part = self.leaf(bounds, &inside, seen);
            self.leaves.insert(l + k, part);
            self.members.insert(l + k, inside);
        }
    }
}

/// Whether two stops within `delta` of the farthest place the push reached are unlikely by
/// chance, of the `ends` stays the world ended while the push went over a `span` of the value:
/// were those ends spread evenly over the span, the chance that another falls within `delta`
/// of the farthest is `1 - (1 - delta / span)^(ends - 1)`, and it must be below
/// [`PAIR_CHANCE`]. The world stopping the value at one place twice, and at few other places,
/// is a barrier; two stops that happen to lie together among many, at the edges of where the
/// value went, are not.
fn unlikely_pair(ends: usize, span: f64, delta: f64) -> bool {
    if ends < 2 || span <= delta {
        return false;
    }
    let chance = 1.0 - (1.0 - delta / span).powi(ends as i32 - 1);
    chance < PAIR_CHANCE
}
