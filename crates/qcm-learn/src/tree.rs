//! Operating regions from samples: a tree that splits the context space at landmarks until each
//! part has a qualitatively deterministic truth table.
//!
//! A node's *loss* is the number of samples whose change sign differs from the majority sign of
//! their action tuple in that node. A split is placed where it lowers the loss most; among
//! boundaries that lower it equally (a plateau between the nearest samples that behave
//! differently), the landmark is put in the middle, and half the plateau's width is its
//! uncertainty. When no single split lowers the loss enough, but a rare behaviour (a grip, a
//! button press) was seen often enough, the tree *peels* toward it: it cuts away the part of
//! the space where it never happens, one condition at a time, until a box holds it. After
//! growing, a subtree that fixes fewer than `min_support` samples is pruned back to a leaf, so
//! a few contradicting samples (noise) do not earn a region of their own, while a rare event
//! that always happens in one part of the space does.

use qcm_algebra::{Sign, SignSet};

use crate::samples::Samples;

/// What bounds one context variable in a leaf.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// A continuous variable in `[min, max]`.
    Range(f64, f64),
    /// A discrete variable whose sign is in the set.
    Signs(SignSet),
}

/// A region of the context space with its sign counts per action tuple.
#[derive(Debug, Clone, PartialEq)]
pub struct Leaf {
    /// Bounds on context variables (index into [`Samples::observed`]), in the order the tree split on them.
    pub bounds: Vec<(usize, Bound)>,
    /// `counts[tuple][sign]`: samples of each change sign (`-`, `0`, `+`) per action tuple.
    pub counts: Vec<[u32; 3]>,
    /// The range of each context variable (index into [`Samples::observed`]) over the leaf's
    /// samples: where its table was seen, inside the bounds that reach to the next landmark.
    pub seen: Vec<(usize, f64, f64)>,
}

/// A landmark the tree placed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    /// The context variable (index into [`Samples::observed`]).
    pub var: usize,
    /// The border.
    pub value: f64,
    /// Half the gap between the nearest samples on either side that behave differently.
    pub error: f64,
}

/// Options of the tree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeOptions {
    /// Share of contradicting samples a row tolerates (see [`row_output`]); two sibling
    /// leaves whose rows read the same are merged.
    pub noise: f64,
    /// A split must fix at least this many samples.
    pub min_support: u32,
    /// Deepest split.
    pub max_depth: usize,
    /// Whether the target is an event (a discrete variable's change): rare signs there are
    /// structure, not noise, so the noise share does not stop splitting.
    pub events: bool,
}

/// The leaves and landmarks learned for one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    /// The regions, a partition of the context space.
    pub leaves: Vec<Leaf>,
    /// Every landmark, in the order the splits were made.
    pub landmarks: Vec<Landmark>,
}

fn loss_of(c: &[u32; 3]) -> u32 {
    c[0] + c[1] + c[2] - c[0].max(c[1]).max(c[2])
}

/// Grows the tree for the change of observed variable `target`, splitting on `contexts`
/// (indices into [`Samples::observed`]) whose domains are `root`.
pub fn grow(
    samples: &Samples,
    target: usize,
    contexts: &[usize],
    root: &[(usize, Bound)],
    options: TreeOptions,
) -> Tree {
    let labels = &samples.change[target];
    let sorted: Vec<Vec<u32>> = contexts
        .iter()
        .map(|&c| {
            let mut order: Vec<u32> = (0..samples.len() as u32).collect();
            let values = &samples.context[c];
            order.sort_by(|a, b| {
                values[*a as usize]
                    .total_cmp(&values[*b as usize])
                    .then(a.cmp(b))
            });
            order
        })
        .collect();
    let mut grower = Grower {
        root,
        samples,
        labels,
        contexts,
        options,
        leaves: Vec::new(),
        landmarks: Vec::new(),
        goes_left: vec![false; samples.len()],
    };
    if sorted.is_empty() {
        // Nothing to split on: one region over all samples.
        let all: Vec<u32> = (0..samples.len() as u32).collect();
        let counts = grower.counts(&all);
        grower.leaves.push(Leaf {
            bounds: Vec::new(),
            counts,
            seen: Vec::new(),
        });
    } else {
        grower.node(sorted, Vec::new(), 0);
    }
    Tree {
        leaves: grower.leaves,
        landmarks: grower.landmarks,
    }
}

struct Grower<'s> {
    root: &'s [(usize, Bound)],
    samples: &'s Samples,
    labels: &'s [u8],
    contexts: &'s [usize],
    options: TreeOptions,
    leaves: Vec<Leaf>,
    landmarks: Vec<Landmark>,
    goes_left: Vec<bool>,
}

struct Best {
    axis: usize,
    value: f64,
    error: f64,
}

impl Grower<'_> {
    fn counts(&self, members: &[u32]) -> Vec<[u32; 3]> {
        let mut counts = vec![[0u32; 3]; self.samples.n_tuples()];
        for &i in members {
            counts[self.samples.tuple[i as usize] as usize][self.labels[i as usize] as usize] += 1;
        }
        counts
    }

    /// Grows the subtree of a node, given its samples sorted by each context variable (at least
    /// one); returns the loss of its leaves (samples misclassified).
    fn node(&mut self, sorted: Vec<Vec<u32>>, bounds: Vec<(usize, Bound)>, depth: usize) -> u32 {
        let counts = self.counts(&sorted[0]);
        let loss: u32 = counts.iter().map(loss_of).sum();
        // Each list is sorted by its variable: its ends are the range seen.
        let seen: Vec<(usize, f64, f64)> = sorted
            .iter()
            .enumerate()
            .filter_map(|(axis, list)| {
                let var = self.contexts[axis];
                let value = |i: &u32| self.samples.context[var][*i as usize];
                Some((var, value(list.first()?), value(list.last()?)))
            })
            .collect();
        let best = if loss == 0 || depth >= self.options.max_depth {
            None
        } else {
            self.best_split(&counts, loss, &sorted)
        };
        let Some(best) = best else {
            self.leaves.push(Leaf {
                bounds,
                counts,
                seen,
            });
            return loss;
        };
        let var = self.contexts[best.axis];
        let values = &self.samples.context[var];
        for &i in &sorted[0] {
            self.goes_left[i as usize] = values[i as usize] < best.value;
        }
        let mut left_sorted = Vec::with_capacity(sorted.len());
        let mut right_sorted = Vec::with_capacity(sorted.len());
        for list in sorted {
            let (l, r): (Vec<u32>, Vec<u32>) =
                list.into_iter().partition(|&i| self.goes_left[i as usize]);
            left_sorted.push(l);
            right_sorted.push(r);
        }
        let (n_leaves, n_landmarks) = (self.leaves.len(), self.landmarks.len());
        self.landmarks.push(Landmark {
            var,
            value: best.value,
            error: best.error,
        });
        let (left_bounds, right_bounds) = split_bounds(&bounds, self.root, var, best.value);
        let subtree_loss = self.node(left_sorted, left_bounds, depth + 1)
            + self.node(right_sorted, right_bounds, depth + 1);
        // Pruning: a subtree that fixes fewer than `min_support` samples is noise, not context;
        // two leaves that say the same thing are one region (fewest regions).
        let same_leaves = self.leaves.len() == n_leaves + 2 && {
            let (a, b) = (&self.leaves[n_leaves], &self.leaves[n_leaves + 1]);
            a.counts.iter().zip(&b.counts).all(|(x, y)| {
                row_output(x, self.options.noise) == row_output(y, self.options.noise)
            })
        };
        if same_leaves || loss.saturating_sub(subtree_loss) < self.options.min_support {
            self.leaves.truncate(n_leaves);
            self.landmarks.truncate(n_landmarks);
            self.leaves.push(Leaf {
                bounds,
                counts,
                seen,
            });
            return loss;
        }
        subtree_loss
    }

    /// The split to make: a peel toward a minority behaviour when it lives in a box (one
    /// condition of that box at a time); otherwise the boundary that lowers the loss most
    /// (pruning undoes it if the subtree does not pay off).
    fn best_split(&self, counts: &[[u32; 3]], loss: u32, sorted: &[Vec<u32>]) -> Option<Best> {
        // When every row holds within the tolerated share of contradicting samples, a rule holds:
        // for a quantity's change, what stays is noise or a border effect. An event (a discrete
        // variable's change) is rare by nature, so there `min_support` samples suffice.
        if !self.options.events
            && counts
                .iter()
                .all(|c| row_output(c, self.options.noise).is_none_or(|o| o.single().is_some()))
        {
            return None;
        }
        self.peel(counts, sorted)
            .or_else(|| self.loss_split(counts, loss, sorted))
    }

    /// The boundary with the lowest loss over every context variable, widened to the plateau
    /// of equally good boundaries around it.
    fn loss_split(&self, counts: &[[u32; 3]], loss: u32, sorted: &[Vec<u32>]) -> Option<Best> {
        // The best boundary so far, with the samples it fixes.
        let mut best: Option<(u32, Best)> = None;
        for (axis, list) in sorted.iter().enumerate() {
            let values = &self.samples.context[self.contexts[axis]];
            let mut left = vec![[0u32; 3]; counts.len()];
            let mut right = counts.to_vec();
            let mut total = loss;
            // Boundaries of the lowest loss: the first and last of the first plateau.
            let mut axis_best: Option<(u32, usize, usize)> = None;
            let mut in_plateau = false;
            for k in 0..list.len().saturating_sub(1) {
                let i = list[k] as usize;
                let (t, y) = (self.samples.tuple[i] as usize, self.labels[i] as usize);
                total -= loss_of(&left[t]) + loss_of(&right[t]);
                left[t][y] += 1;
                right[t][y] -= 1;
                total += loss_of(&left[t]) + loss_of(&right[t]);
                if values[i] >= values[list[k + 1] as usize] {
                    continue;
                }
                match axis_best {
                    Some((b, start, _)) if total == b && in_plateau => {
                        axis_best = Some((b, start, k))
                    }
                    Some((b, _, _)) if total >= b => in_plateau = false,
                    _ => {
                        axis_best = Some((total, k, k));
                        in_plateau = true;
                    }
                }
            }
            let Some((axis_loss, start, end)) = axis_best else {
                continue;
            };
            if axis_loss >= loss
                || best
                    .as_ref()
                    .is_some_and(|(gain, _)| loss - axis_loss <= *gain)
            {
                continue;
            }
            let lo = values[list[start] as usize];
            let hi = values[list[end + 1] as usize];
            best = Some((
                loss - axis_loss,
                Best {
                    axis,
                    value: lo + (hi - lo) / 2.0,
                    error: (hi - lo) / 2.0,
                },
            ));
        }
        best.map(|(_, b)| b)
    }

    /// The smallest box around `members` on each of the first `n_axes` context variables.
    fn bounding_box(&self, members: &[usize], n_axes: usize) -> Vec<(f64, f64)> {
        (0..n_axes)
            .map(|a| {
                let values = &self.samples.context[self.contexts[a]];
                members
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &i| {
                        (lo.min(values[i]), hi.max(values[i]))
                    })
            })
            .collect()
    }

    /// The events of a pure core: where an event's zone is not a box (a button pressed from an
    /// angle only when nearer), the box around all its samples also holds samples where it did
    /// not happen. The core drops the events at the box's faces, the face that lets out the most
    /// of the other samples per event first, until no other sample is inside; it is empty when
    /// no face lets any out.
    fn pure_core(&self, mut events: Vec<usize>, others: &[usize], n_axes: usize) -> Vec<usize> {
        let value = |axis: usize, i: usize| self.samples.context[self.contexts[axis]][i];
        let inside = |bx: &[(f64, f64)], i: usize| {
            (0..n_axes).all(|a| (bx[a].0..=bx[a].1).contains(&value(a, i)))
        };
        loop {
            let bx = self.bounding_box(&events, n_axes);
            let intruders: Vec<usize> =
                others.iter().copied().filter(|&i| inside(&bx, i)).collect();
            if intruders.is_empty() || events.is_empty() {
                return events;
            }
            // (intruders let out, events dropped, axis, low face?)
            let mut best: Option<(usize, usize, usize, bool)> = None;
            for (a, &(lo, hi)) in bx.iter().enumerate() {
                for low in [true, false] {
                    let face = if low { lo } else { hi };
                    let dropped = events.iter().filter(|&&i| value(a, i) == face).count();
                    // The face the remaining events put there.
                    let rest = events.iter().map(|&i| value(a, i)).filter(|v| *v != face);
                    let new_face = if low {
                        rest.fold(f64::INFINITY, f64::min)
                    } else {
                        rest.fold(f64::NEG_INFINITY, f64::max)
                    };
                    let out = intruders
                        .iter()
                        .filter(|&&i| {
                            if low {
                                value(a, i) < new_face
                            } else {
                                value(a, i) > new_face
                            }
                        })
                        .count();
                    let better = best.is_none_or(|(bo, bd, _, _)| out * bd > bo * dropped);
                    if out > 0 && dropped < events.len() && better {
                        best = Some((out, dropped, a, low));
                    }
                }
            }
            let Some((_, _, a, low)) = best else {
                return Vec::new();
            };
            let face = if low { bx[a].0 } else { bx[a].1 };
            events.retain(|&i| value(a, i) != face);
        }
    }

    /// A peel: a boundary that keeps every sample of a rare behaviour (a minority sign of one
    /// action tuple, seen at least `min_support` times) on one side and moves at least
    /// `min_support` samples of that tuple to the other (one sample, around an event). Repeated peels close a box around where
    /// the rare behaviour happens, even when no single split lowers the loss yet (the behaviour
    /// needs several conditions at once, such as an object that is both near and ahead).
    ///
    /// Only a behaviour that makes up at least half of its tuple's samples inside its box is
    /// peeled toward.
    ///
    /// The landmark goes midway between the rare behaviour's extreme and the nearest sample of
    /// the same tuple that behaves otherwise *inside the rare samples' box on every other
    /// variable*: the nearest sample that behaves differently in the same context.
    fn peel(&self, counts: &[[u32; 3]], sorted: &[Vec<u32>]) -> Option<Best> {
        let mut best: Option<(u32, Best)> = None;
        // Around an event every sample that behaves otherwise is evidence of the box's border;
        // for a quantity's change, a cut must move `min_support` of them.
        let min_cut = if self.options.events {
            1
        } else {
            self.options.min_support
        };
        let n_axes = sorted.len();
        for (t, c) in counts.iter().enumerate() {
            let majority = (0..3)
                .max_by_key(|&y| (c[y], std::cmp::Reverse(y)))
                .unwrap_or(1);
            // Around an event the box also closes in on the event when it is the majority of
            // the node already: the samples that did not fire there lie on its border.
            let wanted = |y: usize| {
                y != majority || (self.options.events && y != 1 && c[y] < c.iter().sum::<u32>())
            };
            for y in (0..3).filter(|&y| wanted(y) && c[y] >= self.options.min_support) {
                let is_rare =
                    |i: usize| self.samples.tuple[i] as usize == t && self.labels[i] as usize == y;
                let value = |axis: usize, i: usize| self.samples.context[self.contexts[axis]][i];
                // The rare samples' box.
                let mut rare: Vec<usize> = sorted[0]
                    .iter()
                    .map(|&i| i as usize)
                    .filter(|&i| is_rare(i))
                    .collect();
                if self.options.events {
                    let others: Vec<usize> = sorted[0]
                        .iter()
                        .map(|&i| i as usize)
                        .filter(|&i| self.samples.tuple[i] as usize == t && !is_rare(i))
                        .collect();
                    rare = self.pure_core(rare, &others, n_axes);
                    if rare.len() < self.options.min_support as usize {
                        continue;
                    }
                }
                let bx = self.bounding_box(&rare, n_axes);
                let inside_except = |i: usize, skip: usize| {
                    (0..n_axes).all(|a| a == skip || (bx[a].0..=bx[a].1).contains(&value(a, i)))
                };
                // Only a behaviour that would be the majority inside its box is worth closing in
                // on; scattered contradicting samples (noise) span a box they are a sliver of.
                let n_inside = sorted[0]
                    .iter()
                    .filter(|&&i| {
                        self.samples.tuple[i as usize] as usize == t
                            && inside_except(i as usize, usize::MAX)
                    })
                    .count();
                if rare.len() * 2 < n_inside {
                    continue;
                }
                for (axis, list) in sorted.iter().enumerate() {
                    let (lo, hi) = bx[axis];
                    // Samples cut away count over the whole node; the landmark prefers the
                    // nearest one in the same context (inside the box on the other variables).
                    let (mut n_below, mut n_above) = (0u32, 0u32);
                    let (mut below, mut above) = ([f64::NEG_INFINITY; 2], [f64::INFINITY; 2]);
                    for i in list.iter().map(|&i| i as usize) {
                        if self.samples.tuple[i] as usize != t || self.labels[i] as usize == y {
                            continue;
                        }
                        let v = value(axis, i);
                        let same_context = inside_except(i, axis);
                        if v < lo {
                            n_below += 1;
                            below[0] = below[0].max(v);
                            if same_context {
                                below[1] = below[1].max(v);
                            }
                        } else if v > hi {
                            n_above += 1;
                            above[0] = above[0].min(v);
                            if same_context {
                                above[1] = above[1].min(v);
                            }
                        }
                    }
                    let near_below = if below[1].is_finite() {
                        below[1]
                    } else {
                        below[0]
                    };
                    let near_above = if above[1].is_finite() {
                        above[1]
                    } else {
                        above[0]
                    };
                    for (n, value, error) in [
                        (
                            n_below,
                            near_below + (lo - near_below) / 2.0,
                            (lo - near_below) / 2.0,
                        ),
                        (
                            n_above,
                            hi + (near_above - hi) / 2.0,
                            (near_above - hi) / 2.0,
                        ),
                    ] {
                        if n >= min_cut
                            && value.is_finite()
                            && best.as_ref().is_none_or(|(m, _)| n > *m)
                        {
                            best = Some((n, Best { axis, value, error }));
                        }
                    }
                }
            }
        }
        best.map(|(_, b)| b)
    }
}

/// Bounds on context variables, as a leaf keeps them.
type Bounds = Vec<(usize, Bound)>;

/// The bounds of the two children of a split at `at` on `var`; a variable not split on before
/// starts from its `root` bound (its domain).
fn split_bounds(
    bounds: &[(usize, Bound)],
    root: &[(usize, Bound)],
    var: usize,
    at: f64,
) -> (Bounds, Bounds) {
    let mut left = bounds.to_vec();
    let mut right = bounds.to_vec();
    let current = bounds
        .iter()
        .chain(root)
        .find(|(v, _)| *v == var)
        .map(|(_, b)| *b)
        .unwrap_or(Bound::Range(f64::NEG_INFINITY, f64::INFINITY));
    let (l, r) = match current {
        Bound::Range(min, max) => (Bound::Range(min, at), Bound::Range(at, max)),
        Bound::Signs(signs) => (
            Bound::Signs(signs.iter().filter(|s| f64::from(s.value()) < at).collect()),
            Bound::Signs(
                signs
                    .iter()
                    .filter(|s| f64::from(s.value()) >= at)
                    .collect(),
            ),
        ),
    };
    for (list, bound) in [(&mut left, l), (&mut right, r)] {
        match list.iter_mut().find(|(v, _)| *v == var) {
            Some(slot) => slot.1 = bound,
            None => list.push((var, bound)),
        }
    }
    (left, right)
}

/// The sign (or ambiguous set) of one row from its counts: the majority when its share is at
/// least `1 - noise`, else every sign seen more often than `noise` allows; `None` when unseen.
pub fn row_output(counts: &[u32; 3], noise: f64) -> Option<SignSet> {
    let total: u32 = counts.iter().sum();
    if total == 0 {
        return None;
    }
    let (max_idx, max) = counts
        .iter()
        .enumerate()
        .max_by_key(|(i, c)| (**c, std::cmp::Reverse(*i)))
        .map(|(i, c)| (i, *c))?;
    if f64::from(max) >= (1.0 - noise) * f64::from(total) {
        return Some(SignSet::from(Sign::ALL[max_idx]));
    }
    let floor = noise * f64::from(total);
    Some(
        Sign::ALL
            .iter()
            .zip(counts)
            .filter(|(_, c)| f64::from(**c) > floor)
            .map(|(s, _)| *s)
            .collect(),
    )
}
