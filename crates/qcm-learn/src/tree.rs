//! Operating regions from samples: a tree that cuts the context space at landmarks, where each cut
//! must pay for itself in description length.
//!
//! # The criterion
//!
//! What a region has to explain is the sign of the target's change at each of its samples; the
//! action tuple of a sample is given. A set of samples `S` codes these labels in
//!
//! ```text
//! L(S) = Σ_t Σ_y −n_ty·log2 q_ty   bits,
//! ```
//!
//! where `n_ty` counts the samples of tuple `t` whose change has sign `y` and `q_ty` is the
//! share the code gives that sign. For an event (a discrete variable's change) `q_ty` is the
//! sign's frequency `n_ty / n_t`, so `L(S) = Σ_t n_t·H(S_t)`. For a quantity's change, a sign
//! other than the tuple's majority is given at least the tolerated share `noise` (and the
//! majority what remains): contradicting samples within the tolerance then cost the same
//! however the samples are cut, and only a cut that gives some sign more than the tolerance
//! anywhere can save bits. That is "the fewest regions consistent with the tolerated noise".
//!
//! A cut of `S` into `S1` and `S2` at a landmark on one variable pays when the bits it saves
//! exceed the bits that describe it (the MDL stopping rule of Fayyad & Irani, 1993, with the
//! class entropy taken per action tuple):
//!
//! ```text
//! L(S) − L(S1) − L(S2)  >  log2 B + log2 m + Σ_t [ log2(3^k_t − 2) − k_t·H(S_t) + k1_t·H(S1_t) + k2_t·H(S2_t) ]
//! ```
//!
//! `B` is the number of places the cut could go (distinct values of the variable in `S`, less
//! one); `m` the number of context variables, paid once per node to name the one it splits on;
//! `k_t`, `k1_t`, `k2_t` the numbers of signs tuple `t` shows in `S`, `S1` and `S2` (the sum
//! says which signs each side holds and at what frequencies).
//!
//! # Growing
//!
//! A region is an interval on each variable, so at each node every context variable is judged
//! by its best cut and, where it pays, one more cut on either side of it (a band: two landmarks,
//! such as the front between two bearings). The pair is judged as one, so a band can pay for
//! its two cuts when neither pays alone. The variable that saves the most bits wins, ties going
//! to fewer cuts and then to the variable first by name: of two correlated variables that both
//! separate the behaviours, the one that does it with fewer regions and purer rows. Each part
//! is then grown in turn, choosing again among every variable; a variable is not judged by how
//! many cuts it could make, which would favour a proxy that names every place the system
//! happened to sit. For an event, a node where no split pays alone looks one level ahead: a cut
//! is made where it and the best splits of its two parts pay together (an event in a corner of
//! two variables, where each strip alone holds too many samples without it). A continuous
//! variable's interval must span more than `resolution` among its samples: a region is never a
//! point.
//!
//! The criterion tells noise from a region by how the contradicting samples lie, not by their
//! share: samples scattered along every axis lower no interval's code, while a contiguous block
//! of samples that behave alike does, however small a share of its parent it is, once it is
//! large enough to pay for its landmarks. A rare event (a grip, a press) is such a block:
//! cutting around it saves the bits of every sample where it did not happen.
//!
//! For an event the caller counts stays rather than steps (see `learn.rs`): the samples that
//! only continue a stay under the same actions without the event, and have not moved far since
//! its last counted sample, are left out, and they do not break a stay in [`Leaf::visits`].
//!
//! # Landmarks
//!
//! A landmark goes where the behaviour changes: in the middle of the stretch where a cut costs
//! at most [`LIKELY_BITS`] more than the best one (a likelihood interval), with half that stretch
//! as its uncertainty. Without noise that is the gap between the nearest samples on either side
//! that behave like their side; samples whose behaviour is the same on both sides (a tuple the
//! context does not affect) say nothing about where the border is. Once the tree is grown each
//! landmark is placed again in context: only the leaves across it that read differently tell
//! where it is, through their samples inside both of them on every other variable, and only
//! when those samples show a likely change of behaviour (two leaves that read otherwise because
//! of samples outside their overlap say nothing of where the border between them is).
//!
//! # Fewest regions
//!
//! After a node's parts are grown, neighbouring parts that ended as single leaves whose rows
//! read the same (see [`read_row`]: within the tolerated noise share; a row one of them never
//! saw reads like anything) are merged again, and the landmark between them dropped: the code
//! lengths see differences of frequency, the model keeps only differences of sign.
//!
//! Growing is greedy: a discrete variable that matters only where some other value lies (a
//! bumper that stops every motion, seen pressed only at the arena's edges, where the bearing
//! has put the samples into two parts) is split on in each part, and the part it was never seen
//! in says nothing of it. For a quantity's change, where two or more landmarks of the grown tree
//! lie on one discrete variable, the tree split on that variable first is grown too, and the
//! one with the shorter description (its labels, which signs each row shows and its landmarks:
//! `Grower::description_bits`) is kept: the same samples, in fewer regions with fewer landmarks.

use qcm_algebra::{Sign, SignSet};

use crate::samples::Samples;

mod barrier;
mod blur;

/// How many bits above the shortest code a cut may cost and still be a likely place for a
/// border: `1.92 / ln 2`, the 95% likelihood interval of one parameter (`χ²₁ = 3.84`).
pub const LIKELY_BITS: f64 = 2.77;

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
    /// `visits[tuple][sign]`, for an event: the stays in the leaf with the same actions (runs
    /// of consecutive steps) that ended with each change; a stay with no event counts for `0`.
    /// The event's rows are read from these: what holding the actions in the region brings
    /// about, rather than how many of the steps on the way did (the bumper comes free only
    /// after turning for a while). For a quantity's change, the same as `counts`.
    pub visits: Vec<[u32; 3]>,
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
    /// Half the stretch where the border is likely (see [`LIKELY_BITS`]); without noise, half
    /// the gap between the nearest samples on either side that behave like their side.
    pub error: f64,
}

/// Options of the tree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeOptions {
    /// Share of contradicting samples a row tolerates (see [`row_output`]): for a quantity's
    /// change, contradicting samples within it cost the same however they are cut, and
    /// neighbouring leaves whose rows read the same are merged.
    pub noise: f64,
    /// Each side of a cut must hold at least this many samples.
    pub min_support: u32,
    /// Deepest split (a split at two landmarks of one variable is one level).
    pub max_depth: usize,
    /// Values of a continuous variable closer than this are one value: every interval a cut
    /// leaves must span more than this among its samples, so a region is never a point (a block
    /// of samples at one value, such as a bearing held at exactly zero while an object is
    /// carried, is a place the system sat, not a range it moves through).
    pub resolution: f64,
    /// Whether the target is an event (a discrete variable's change): its rows are read with
    /// [`event_output`].
    pub events: bool,
    /// Whether to look for barriers on the target's own value once the tree is grown (see
    /// `tree/barrier.rs`): for a quantity that does not wrap around.
    pub barriers: bool,
    /// For an event: split first on the event's own value (which changes can happen at all
    /// depends on it), and put each landmark where the events end (see `Grower::border`).
    pub by_value: bool,
}

/// The leaves and landmarks learned for one target.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    /// The regions, a partition of the context space.
    pub leaves: Vec<Leaf>,
    /// Every landmark, in the order the splits were made.
    pub landmarks: Vec<Landmark>,
}

/// The samples sorted by each context variable, and a table of `n·log2 n`: computed once and
/// shared by the trees of every target.
#[derive(Debug, Clone, PartialEq)]
pub struct Sorted {
    /// The context variables (indices into [`Samples::observed`]), in the order ties between
    /// equally good splits are broken.
    contexts: Vec<usize>,
    /// `orders[a]`: sample indices sorted by the value of `contexts[a]` (ties by index).
    orders: Vec<Vec<u32>>,
    /// `nlog[n] = n·log2 n`, for `n` up to the number of samples.
    nlog: Vec<f64>,
}

impl Sorted {
    /// Sorts the samples by each of `contexts` (indices into [`Samples::observed`]), leaving
    /// out repeats (see [`Samples::repeat`]).
    pub fn new(samples: &Samples, contexts: &[usize]) -> Sorted {
        let distinct: Vec<u32> = (0..samples.len() as u32)
            .filter(|&i| !samples.repeat[i as usize])
            .collect();
        let orders = contexts
            .iter()
            .map(|&c| {
                let values = &samples.context[c];
                // Sorting keys held beside the indices is faster than looking values up.
                let mut keyed: Vec<(u64, u32)> = distinct
                    .iter()
                    .map(|&i| (total_order_bits(values[i as usize]), i))
                    .collect();
                keyed.sort_unstable();
                keyed.into_iter().map(|(_, i)| i).collect()
            })
            .collect();
        let nlog = (0..=samples.len())
            .map(|n| {
                let n = n as f64;
                if n > 0.0 { n * n.log2() } else { 0.0 }
            })
            .collect();
        Sorted {
            contexts: contexts.to_vec(),
            orders,
            nlog,
        }
    }
}

/// The bits of `x` as an integer that sorts as [`f64::total_cmp`] does.
fn total_order_bits(x: f64) -> u64 {
    let bits = x.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | (1 << 63)
    }
}

/// Grows the tree for the change of observed variable `target`, splitting on the context
/// variables of `sorted` whose domains are `root`; samples `i` with `skip[i]` are left out.
pub fn grow(
    samples: &Samples,
    sorted: &Sorted,
    target: usize,
    root: &[(usize, Bound)],
    skip: Option<&[bool]>,
    options: TreeOptions,
) -> Tree {
    let labels = &samples.change[target];
    let keys: Vec<u32> = samples
        .tuple
        .iter()
        .zip(labels)
        .map(|(t, y)| t * 3 + u32::from(*y))
        .collect();
    let continuous: Vec<bool> = sorted
        .contexts
        .iter()
        .map(|c| {
            !root
                .iter()
                .any(|(v, b)| v == c && matches!(b, Bound::Signs(_)))
        })
        .collect();
    let run = |force: Option<usize>| {
        let mut grower = Grower {
            samples,
            target,
            continuous: continuous.clone(),
            contexts: &sorted.contexts,
            root,
            nlog: &sorted.nlog,
            floor_bits: if options.events || options.noise <= 0.0 {
                f64::INFINITY
            } else {
                -options.noise.min(1.0).log2()
            },
            agree_bits: -(1.0 - options.noise.clamp(0.0, 0.5)).log2(),
            keys: keys.clone(),
            n_keys: samples.n_tuples() * 3,
            name_bits: (sorted.contexts.len().max(1) as f64).log2(),
            options,
            leaves: Vec::new(),
            landmarks: Vec::new(),
            interval: vec![0; samples.len()],
            members: Vec::new(),
            skip,
            force,
        };
        if sorted.orders.is_empty() {
            // Nothing to split on: one region over all samples.
            let all: Vec<u32> = (0..samples.len() as u32)
                .filter(|&i| !samples.repeat[i as usize] && !skip.is_some_and(|s| s[i as usize]))
                .collect();
            let leaf = grower.leaf(Vec::new(), &all, Vec::new());
            grower.leaves.push(leaf);
            grower.members.push(all);
        } else {
            let lists = match skip {
                None => sorted.orders.clone(),
                Some(skip) => sorted
                    .orders
                    .iter()
                    .map(|list| {
                        list.iter()
                            .copied()
                            .filter(|&i| !skip[i as usize])
                            .collect()
                    })
                    .collect(),
            };
            grower.node(lists, Vec::new(), 0);
            grower.refine();
            grower.unblur();
            if options.barriers && !options.events {
                grower.barriers(target);
            }
        }
        grower
    };
    let mut grower = run(None);
    // A split on a discrete variable made in several subtrees, where it could have been made
    // once above them: the tree split on that variable first is grown too, and the one with the
    // shorter description kept (see `Grower::description_bits`).
    if !options.events {
        let mut shortest = None;
        for axis in grower.repeated_discrete_splits() {
            let lifted = run(Some(axis));
            let bits = lifted.description_bits();
            if bits < *shortest.get_or_insert_with(|| grower.description_bits()) {
                grower = lifted;
                shortest = Some(bits);
            }
        }
    }
    Tree {
        leaves: grower.leaves,
        landmarks: grower.landmarks.into_iter().flatten().collect(),
    }
}

struct Grower<'s> {
    samples: &'s Samples,
    /// The observed variable whose change the tree explains.
    target: usize,
    contexts: &'s [usize],
    /// Per context: whether it is continuous (its intervals must not be points).
    continuous: Vec<bool>,
    root: &'s [(usize, Bound)],
    nlog: &'s [f64],
    /// What a contradicting sample costs at most, in bits: `-log2 noise` for a quantity's
    /// change (contradicting samples within the tolerated share of a row cost as if they had
    /// that share), unbounded for an event.
    floor_bits: f64,
    /// What an agreeing sample costs in a row within the tolerance: `-log2 (1 - noise)`.
    agree_bits: f64,
    /// `keys[i] = tuple * 3 + sign` of sample `i`: the index of its cell in flat counts.
    keys: Vec<u32>,
    n_keys: usize,
    /// Bits to name the variable a node splits on.
    name_bits: f64,
    options: TreeOptions,
    leaves: Vec<Leaf>,
    /// `None` once the intervals on either side were merged again.
    landmarks: Vec<Option<Landmark>>,
    /// Scratch: the interval of each sample of the node being split.
    interval: Vec<u16>,
    /// The samples left out (see [`grow`]); between two samples of a stay they do not break it.
    skip: Option<&'s [bool]>,
    /// `members[l]`: the samples of leaf `l`.
    members: Vec<Vec<u32>>,
    /// A discrete context (its axis) the root is split on first, whatever the bits say.
    force: Option<usize>,
}

/// A cut of a sorted slice: between `list[k]` and `list[k + 1]`.
struct Cut {
    k: usize,
    left: Vec<u32>,
    right: Vec<u32>,
    left_bits: f64,
    right_bits: f64,
    /// The bits that describe the cut.
    cost: f64,
}

/// The split a node makes: on one variable, at one or two positions in its sorted list.
struct Split {
    axis: usize,
    cuts: Vec<usize>,
}

impl Grower<'_> {
    /// Flat counts (`tuple * 3 + sign`) of some samples.
    fn counts(&self, members: &[u32]) -> Vec<u32> {
        let mut counts = vec![0u32; self.n_keys];
        for &i in members {
            counts[self.keys[i as usize] as usize] += 1;
        }
        counts
    }

    /// Flat counts as rows of a leaf.
    fn rows(&self, counts: &[u32]) -> Vec<[u32; 3]> {
        counts.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
    }

    /// `L(S)`: the code length of the labels, given the tuples, in bits.
    fn bits(&self, counts: &[u32]) -> f64 {
        counts.chunks(3).map(|c| self.row_bits(c)).sum()
    }

    /// The least code length samples with these counts could have, however they were cut:
    /// every sample agreeing with its row.
    fn least_bits(&self, counts: &[u32]) -> f64 {
        if self.floor_bits.is_finite() {
            f64::from(counts.iter().sum::<u32>()) * self.agree_bits
        } else {
            0.0
        }
    }

    /// The code length of one row's signs. For an event, `n·H` of the row's frequencies. For a
    /// quantity's change, first whether each sample shows the row's majority sign, coded with
    /// the share of those that do not but at least the tolerated share `noise`, then which other
    /// sign each of those shows; that is `n·H` again once the contradicting samples exceed the
    /// tolerance.
    ///
    /// A row whose contradicting samples stay within the tolerance then costs the same per sample
    /// however it is cut (scattered noise lowers no interval's code), and only a cut that gives
    /// some sign a share beyond the tolerance can pay: a block of samples that behave otherwise
    /// does, however small a share of its parent it is, once it is large enough to pay for its
    /// landmarks. Events are rare by nature, so their frequencies are taken as they are.
    fn row_bits(&self, c: &[u32]) -> f64 {
        let nlog = self.nlog;
        let (c0, c1, c2) = (c[0] as usize, c[1] as usize, c[2] as usize);
        let n = c0 + c1 + c2;
        if !self.floor_bits.is_finite() {
            return nlog[n] - nlog[c0] - nlog[c1] - nlog[c2];
        }
        let (major, a, b) = if c0 >= c1 && c0 >= c2 {
            (c0, c1, c2)
        } else if c1 >= c2 {
            (c1, c0, c2)
        } else {
            (c2, c0, c1)
        };
        let others = a + b;
        let which = nlog[others] - nlog[a] - nlog[b];
        if (others as f64) < self.options.noise * n as f64 {
            others as f64 * self.floor_bits + major as f64 * self.agree_bits + which
        } else {
            nlog[n] - nlog[others] - nlog[major] + which
        }
    }

    /// The bits that say which signs each side of a cut holds (the `Δ` of Fayyad & Irani, per
    /// tuple).
    fn delta(&self, all: &[u32], left: &[u32], right: &[u32]) -> f64 {
        let kh = |c: &[u32]| -> f64 {
            let n = c.iter().sum::<u32>() as usize;
            if n == 0 {
                return 0.0;
            }
            let k = c.iter().filter(|&&x| x > 0).count() as f64;
            let bits = self.nlog[n] - c.iter().map(|&x| self.nlog[x as usize]).sum::<f64>();
            k * bits / n as f64
        };
        all.chunks(3)
            .zip(left.chunks(3))
            .zip(right.chunks(3))
            .filter(|((a, _), _)| a.iter().any(|&x| x > 0))
            .map(|((a, l), r)| signs_bits(a) - kh(a) + kh(l) + kh(r))
            .sum()
    }

    /// Grows the subtree of a node, given its samples sorted by each context variable.
    fn node(&mut self, sorted: Vec<Vec<u32>>, bounds: Vec<(usize, Bound)>, depth: usize) {
        let counts = self.counts(&sorted[0]);
        let bits = self.bits(&counts);
        let seen = self.seen(&sorted);
        let own = if depth == 0 {
            self.own_split(&sorted)
        } else {
            None
        };
        let forced = own.is_some();
        let best = if forced {
            own
        } else if bits <= self.least_bits(&counts) + 1e-9 || depth >= self.options.max_depth {
            None
        } else {
            self.best_split(&sorted, &counts, bits)
                .map(|(split, _)| split)
                .or_else(|| {
                    (depth + 1 < self.options.max_depth)
                        .then(|| self.ahead_split(&sorted, &counts, bits))
                        .flatten()
                })
        };
        let Some(split) = best else {
            let members = sorted.into_iter().next().unwrap_or_default();
            let leaf = self.leaf(bounds, &members, seen);
            self.leaves.push(leaf);
            self.members.push(members);
            return;
        };
        let var = self.contexts[split.axis];
        let marks = if forced {
            self.midpoints(&sorted[split.axis], var, &split.cuts)
        } else {
            self.place_landmarks(&sorted[split.axis], var, &split.cuts)
        };
        let values = &self.samples.context[var];
        for &i in &sorted[0] {
            let x = values[i as usize];
            self.interval[i as usize] = marks.partition_point(|l| l.value <= x) as u16;
        }
        let n_children = marks.len() + 1;
        let mut children: Vec<Vec<Vec<u32>>> = (0..n_children)
            .map(|_| Vec::with_capacity(sorted.len()))
            .collect();
        for list in sorted {
            let mut parts: Vec<Vec<u32>> = vec![Vec::new(); n_children];
            for i in list {
                parts[self.interval[i as usize] as usize].push(i);
            }
            for (child, part) in children.iter_mut().zip(parts) {
                child.push(part);
            }
        }
        let child_bounds = interval_bounds(&bounds, self.root, var, &marks);
        let first_mark = self.landmarks.len();
        self.landmarks.extend(marks.iter().copied().map(Some));
        let first_leaf = self.leaves.len();
        let mut n_leaves = Vec::with_capacity(n_children);
        for (child, child_bound) in children.into_iter().zip(child_bounds) {
            let before = self.leaves.len();
            self.node(child, child_bound, depth + 1);
            n_leaves.push(self.leaves.len() - before);
        }
        self.merge(first_leaf, &n_leaves, first_mark, var, bounds);
    }

    /// Merges neighbouring intervals of a split that ended as single leaves and read the same;
    /// when all of them merge, the node is one leaf with its own bounds again.
    fn merge(
        &mut self,
        first_leaf: usize,
        n_leaves: &[usize],
        first_mark: usize,
        var: usize,
        bounds: Vec<(usize, Bound)>,
    ) {
        let tail = self.leaves.split_off(first_leaf);
        let tail_members = self.members.split_off(first_leaf);
        let mut tail = tail.into_iter().zip(tail_members);
        // The last leaf pushed, when it came from a single-leaf interval and may take the next.
        let mut open = false;
        for (child, &n) in n_leaves.iter().enumerate() {
            if n != 1 {
                for (leaf, members) in tail.by_ref().take(n) {
                    self.leaves.push(leaf);
                    self.members.push(members);
                }
                open = false;
                continue;
            }
            let Some((leaf, members)) = tail.next() else {
                break;
            };
            match self.leaves.len().checked_sub(1) {
                Some(last) if open && self.reads_same(&self.leaves[last], &leaf) => {
                    self.members[last].extend(members);
                    let mut merged = merge_leaves(&self.leaves[last], &leaf, var);
                    merged.visits = self.visits(&self.members[last]);
                    self.leaves[last] = merged;
                    self.landmarks[first_mark + child - 1] = None;
                }
                _ => {
                    self.leaves.push(leaf);
                    self.members.push(members);
                }
            }
            open = true;
        }
        if self.leaves.len() == first_leaf + 1 && n_leaves.iter().all(|&n| n == 1) {
            self.leaves[first_leaf].bounds = bounds;
        }
    }

    /// Places every landmark again, in context: where a landmark borders leaves that were split
    /// further on other variables, only the neighbours across it that read differently tell
    /// where the behaviour changes, and only through their samples inside both of them on every
    /// other variable (a press that needs `y` high tells the `x` border only among samples with
    /// `y` high), and only a pair whose shared samples show a likely border ([`Grower::border`]
    /// saves more than [`LIKELY_BITS`] there). The border lies in each such pair's gap; it goes
    /// midway in their common part (or in the hull of the gaps when they do not meet). Leaves
    /// are then counted again.
    fn refine(&mut self) {
        let mut moved = false;
        for li in 0..self.landmarks.len() {
            let Some(mark) = self.landmarks[li] else {
                continue;
            };
            let var = mark.var;
            let Some(root) = self.root_range(var) else {
                continue;
            };
            let touching = |upper: bool| -> Vec<usize> {
                (0..self.leaves.len())
                    .filter(|&l| {
                        self.leaves[l].bounds.iter().any(|(v, b)| {
                            *v == var
                                && matches!(b, Bound::Range(lo, hi)
                                    if (if upper { *hi } else { *lo }) == mark.value)
                        })
                    })
                    .collect()
            };
            let (below, above) = (touching(true), touching(false));
            let values = &self.samples.context[var];
            let (mut meet, mut hull) = (
                (f64::NEG_INFINITY, f64::INFINITY),
                (f64::INFINITY, f64::NEG_INFINITY),
            );
            // For an event, where each pair's events end (see `Grower::border`).
            let mut ats = Vec::new();
            for &a in &below {
                for &b in &above {
                    let (la, lb) = (&self.leaves[a], &self.leaves[b]);
                    if self.reads_same(la, lb) {
                        continue;
                    }
                    let a_in: Vec<u32> = self.members[a]
                        .iter()
                        .copied()
                        .filter(|&i| self.inside(&lb.bounds, i, var))
                        .collect();
                    let b_in: Vec<u32> = self.members[b]
                        .iter()
                        .copied()
                        .filter(|&i| self.inside(&la.bounds, i, var))
                        .collect();
                    if a_in.is_empty() || b_in.is_empty() {
                        continue;
                    }
                    let mut pair: Vec<u32> = a_in.into_iter().chain(b_in).collect();
                    pair.sort_unstable_by(|x, y| {
                        values[*x as usize]
                            .total_cmp(&values[*y as usize])
                            .then(x.cmp(y))
                    });
                    let (lo, hi, at, saved) = self.border(&pair, values);
                    // A pair whose samples inside both show no likely change of behaviour (the
                    // leaves read differently where they do not overlap) says nothing of where
                    // the border is: every place would do, and its middle is no place.
                    if lo >= hi || saved <= LIKELY_BITS {
                        continue;
                    }
                    ats.push(at);
                    meet = (meet.0.max(lo), meet.1.min(hi));
                    hull = (hull.0.min(lo), hull.1.max(hi));
                }
            }
            if !hull.0.is_finite() {
                continue;
            }
            let (mut lo, mut hi) = if meet.0 < meet.1 { meet } else { hull };
            // The landmark stays between its leaves' other borders on the variable.
            for &l in &below {
                if let Some((_, Bound::Range(min, _))) =
                    self.leaves[l].bounds.iter().find(|(v, _)| *v == var)
                {
                    lo = lo.max(*min);
                }
            }
            for &l in &above {
                if let Some((_, Bound::Range(_, max))) =
                    self.leaves[l].bounds.iter().find(|(v, _)| *v == var)
                {
                    hi = hi.min(*max);
                }
            }
            let mid = lo + (hi - lo) / 2.0;
            let value = if self.by_value() && lo < hi {
                (ats.iter().sum::<f64>() / ats.len() as f64).clamp(lo, hi)
            } else {
                mid
            };
            let error = (value - lo).max(hi - value);
            if !(lo < hi && root.0 < value && value < root.1) {
                continue;
            }
            if value == mark.value {
                // An event's landmark that stays where the events end may still be less sure
                // of the other side than its first placing said.
                if self.by_value() && error > mark.error {
                    self.landmarks[li] = Some(Landmark { error, ..mark });
                }
                continue;
            }
            for &l in below.iter().chain(&above) {
                for (v, b) in &mut self.leaves[l].bounds {
                    if let (true, Bound::Range(min, max)) = (*v == var, b) {
                        if *max == mark.value {
                            *max = value;
                        }
                        if *min == mark.value {
                            *min = value;
                        }
                    }
                }
            }
            self.landmarks[li] = Some(Landmark { var, value, error });
            moved = true;
        }
        if moved {
            self.recount();
        }
    }

    /// The domain of a continuous context variable.
    fn root_range(&self, var: usize) -> Option<(f64, f64)> {
        match self.root.iter().find(|(v, _)| *v == var).map(|(_, b)| *b) {
            Some(Bound::Range(lo, hi)) => Some((lo, hi)),
            Some(Bound::Signs(_)) => None,
            None => Some((f64::NEG_INFINITY, f64::INFINITY)),
        }
    }

    /// Whether sample `i` is inside `bounds` on every variable but `skip`, as the tree assigns
    /// samples: below a landmark goes left, and a domain's ends hold what lies beyond them.
    fn inside(&self, bounds: &[(usize, Bound)], i: u32, skip: usize) -> bool {
        bounds.iter().all(|(v, b)| {
            if *v == skip {
                return true;
            }
            let x = self.samples.context[*v][i as usize];
            match b {
                Bound::Signs(signs) => signs.contains(Sign::of(x)),
                Bound::Range(lo, hi) => {
                    let (min, max) = self
                        .root_range(*v)
                        .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
                    (*lo <= min || x >= *lo) && (*hi >= max || x < *hi)
                }
            }
        })
    }

    /// Assigns every sample to its leaf again, after landmarks moved.
    fn recount(&mut self) {
        let all: Vec<u32> = self.members.iter().flatten().copied().collect();
        let mut members = vec![Vec::new(); self.leaves.len()];
        for i in all {
            if let Some(l) =
                (0..self.leaves.len()).find(|&l| self.inside(&self.leaves[l].bounds, i, usize::MAX))
            {
                members[l].push(i);
            }
        }
        for (l, list) in members.iter().enumerate() {
            let counts = self.counts(list);
            self.leaves[l].counts = self.rows(&counts);
            self.leaves[l].visits = self.visits(list);
            for (v, lo, hi) in &mut self.leaves[l].seen {
                let values = &self.samples.context[*v];
                let (a, b) = list
                    .iter()
                    .map(|&i| values[i as usize])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                        (a.min(x), b.max(x))
                    });
                if a <= b {
                    (*lo, *hi) = (a, b);
                }
            }
        }
        self.members = members;
    }

    /// The discrete contexts (their axes) that two or more of the tree's landmarks split on.
    fn repeated_discrete_splits(&self) -> Vec<usize> {
        (0..self.contexts.len())
            .filter(|&axis| !self.continuous[axis])
            .filter(|&axis| {
                let var = self.contexts[axis];
                self.landmarks
                    .iter()
                    .flatten()
                    .filter(|l| l.var == var)
                    .count()
                    >= 2
            })
            .collect()
    }

    /// The tree's description length, in bits: its leaves' labels ([`Grower::bits`]), which
    /// signs each leaf's rows show (`log2 (3^k - 2)` per row, as a cut's `Δ` counts them), and
    /// per landmark the variable it is on and where it lies among that variable's values
    /// (nothing for a discrete variable of two values). Two trees of the same samples are
    /// compared by it.
    fn description_bits(&self) -> f64 {
        let data: f64 = self
            .members
            .iter()
            .map(|m| self.bits(&self.counts(m)))
            .sum();
        let tables: f64 = self
            .leaves
            .iter()
            .flat_map(|l| &l.counts)
            .filter(|c| c.iter().any(|&x| x > 0))
            .map(|c| signs_bits(c))
            .sum();
        let marks: f64 = self
            .landmarks
            .iter()
            .flatten()
            .map(|l| {
                let axis = self.contexts.iter().position(|&c| c == l.var);
                let places = match axis {
                    Some(axis) if !self.continuous[axis] => 1.0,
                    _ => (self.samples.len().max(2) - 1) as f64,
                };
                self.name_bits + places.log2()
            })
            .sum();
        data + tables + marks
    }

    /// A leaf over some samples.
    fn leaf(
        &self,
        bounds: Vec<(usize, Bound)>,
        members: &[u32],
        seen: Vec<(usize, f64, f64)>,
    ) -> Leaf {
        let counts = self.rows(&self.counts(members));
        Leaf {
            bounds,
            visits: self.visits(members),
            counts,
            seen,
        }
    }

    /// The stays of some samples, by action tuple and the change they ended with (see
    /// [`Leaf::visits`]): samples one after another in an episode (repeats between them left
    /// out) with the same actions are one stay.
    fn visits(&self, members: &[u32]) -> Vec<[u32; 3]> {
        if !self.options.events {
            return self.rows(&self.counts(members));
        }
        let mut order = members.to_vec();
        order.sort_unstable();
        let mut visits = vec![[0u32; 3]; self.n_keys / 3];
        let samples = self.samples;
        let mut k = 0;
        while k < order.len() {
            let t = samples.tuple[order[k] as usize];
            let mut outcome = [false; 3];
            let mut j = k;
            loop {
                outcome[self.keys[order[j] as usize] as usize % 3] = true;
                let Some(&next) = order.get(j + 1) else { break };
                let (i, next) = (order[j] as usize, next as usize);
                let joined = samples.episode[next] == samples.episode[i]
                    && samples.tuple[next] == t
                    && (i + 1..next).all(|r| samples.repeat[r] || self.skip.is_some_and(|s| s[r]));
                if !joined {
                    break;
                }
                j += 1;
            }
            let row = &mut visits[t as usize];
            if outcome[0] || outcome[2] {
                row[0] += u32::from(outcome[0]);
                row[2] += u32::from(outcome[2]);
            } else {
                row[1] += 1;
            }
            k = j + 1;
        }
        visits
    }

    /// Whether two leaves' rows read the same, a row never seen in one reading like anything.
    fn reads_same(&self, a: &Leaf, b: &Leaf) -> bool {
        a.visits.iter().zip(&b.visits).all(|(x, y)| {
            let read = |c| read_row(c, self.options.noise, self.options.events);
            match (read(x), read(y)) {
                (Some(p), Some(q)) => p == q,
                _ => true,
            }
        })
    }

    /// The range of every context variable over a node's samples (the ends of its sorted lists).
    fn seen(&self, sorted: &[Vec<u32>]) -> Vec<(usize, f64, f64)> {
        sorted
            .iter()
            .enumerate()
            .filter_map(|(axis, list)| {
                let var = self.contexts[axis];
                let value = |i: &u32| self.samples.context[var][*i as usize];
                Some((var, value(list.first()?), value(list.last()?)))
            })
            .collect()
    }

    /// Whether the tree is an event's, split first on its own value and with landmarks where
    /// the events end ([`TreeOptions::by_value`]).
    fn by_value(&self) -> bool {
        self.options.events && self.options.by_value
    }

    /// For an event, the first split is on the event's own value, between each two values it
    /// takes: which changes can happen at all depends on it (a latched button already pressed
    /// cannot be pressed, an object not held cannot be dropped), so each value's part is where
    /// one kind of event is told from its absence, and the samples that could not show it do
    /// not dilute it. Parts that end up reading the same are merged again. Where the tree is
    /// grown with a discrete context forced first ([`Grower::force`], see [`grow`]), the first
    /// split is on that context instead.
    fn own_split(&self, sorted: &[Vec<u32>]) -> Option<Split> {
        let axis = match self.force {
            Some(axis) => axis,
            None if self.by_value() => self.contexts.iter().position(|&c| c == self.target)?,
            None => return None,
        };
        let var = self.contexts[axis];
        let list = &sorted[axis];
        let values = &self.samples.context[var];
        let cuts: Vec<usize> = (0..list.len().saturating_sub(1))
            .filter(|&k| values[list[k] as usize] != values[list[k + 1] as usize])
            .collect();
        (!cuts.is_empty() && cuts.len() <= 2).then_some(Split { axis, cuts })
    }

    /// The variable whose best interval codes the node's labels shortest, if any cut pays.
    fn best_split(&self, sorted: &[Vec<u32>], counts: &[u32], bits: f64) -> Option<(Split, f64)> {
        let net = |c: &Cut, bits: f64| bits - c.left_bits - c.right_bits - c.cost;
        let tops: Vec<Option<Cut>> = sorted
            .iter()
            .enumerate()
            .map(|(axis, list)| {
                let values = &self.samples.context[self.contexts[axis]];
                self.best_cut(axis, list, values, counts, bits, self.name_bits)
            })
            .collect();
        // (bits saved, cuts, axis): the most saved wins, then fewer cuts, then the first axis.
        let mut best: Option<(f64, Vec<usize>, usize)> = None;
        let better = |best: &Option<(f64, Vec<usize>, usize)>, saved: f64, n_cuts: usize| {
            best.as_ref()
                .is_none_or(|(b, cuts, _)| saved.total_cmp(b).then(cuts.len().cmp(&n_cuts)).is_gt())
        };
        for (axis, top) in tops.iter().enumerate() {
            if let Some(top) = top {
                let single = net(top, bits);
                if single > 0.0 && better(&best, single, 1) {
                    best = Some((single, vec![top.k], axis));
                }
            }
        }
        // A region is an interval: on one variable it needs at most two landmarks, so each
        // variable is judged by its best cut and one more cut on either side of it (a band, such
        // as the front between two bearings). The pair is judged as one: a band can pay for its
        // two cuts when neither pays alone (a grip that happens only while the object is ahead,
        // not left or right). What the interval leaves unexplained the parts explain by choosing
        // again among every variable; a variable is not judged by how many cuts it could make,
        // which would favour a proxy that names every place the system happened to sit. A second
        // cut saves at most the bits of its side, so it is looked for only where that could win.
        for (axis, top) in tops.iter().enumerate() {
            let Some(top) = top else { continue };
            let (list, values) = (&sorted[axis], &self.samples.context[self.contexts[axis]]);
            let single = net(top, bits);
            let k = top.k;
            let sides = [
                (&list[..=k], &top.left, top.left_bits, 0),
                (&list[k + 1..], &top.right, top.right_bits, k + 1),
            ];
            for (side, side_counts, side_bits, offset) in sides {
                let best_saved = best.as_ref().map_or(0.0, |b| b.0);
                if single + side_bits - self.least_bits(side_counts) <= best_saved {
                    continue;
                }
                let Some(c) = self.best_cut(axis, side, values, side_counts, side_bits, 0.0) else {
                    continue;
                };
                let saved = single + net(&c, side_bits);
                let mut cuts = vec![k, offset + c.k];
                cuts.sort_unstable();
                if saved > 0.0 && better(&best, saved, 2) {
                    best = Some((saved, cuts, axis));
                }
            }
        }
        best.map(|(saved, cuts, axis)| (Split { axis, cuts }, saved))
    }

    /// For an event, where no split pays alone: the single cut that, with the best split of each
    /// of its parts (which those parts will then find for themselves), saves the most bits over
    /// what the two levels cost, if that is more than nothing. An event in a corner of two
    /// variables (a press needs the gripper both near the button and facing it) may pay for
    /// neither border alone, when each strip holds many samples without the event.
    fn ahead_split(&self, sorted: &[Vec<u32>], counts: &[u32], bits: f64) -> Option<Split> {
        if !self.options.events {
            return None;
        }
        let mut best: Option<(f64, usize, usize)> = None;
        let mut left = vec![false; self.samples.len()];
        for (axis, list) in sorted.iter().enumerate() {
            let values = &self.samples.context[self.contexts[axis]];
            let Some(top) = self.best_cut(axis, list, values, counts, bits, self.name_bits) else {
                continue;
            };
            let net = bits - top.left_bits - top.right_bits - top.cost;
            for &i in &list[..=top.k] {
                left[i as usize] = true;
            }
            let mut total = net;
            for (side, side_counts, side_bits) in [
                (true, &top.left, top.left_bits),
                (false, &top.right, top.right_bits),
            ] {
                if side_bits <= self.least_bits(side_counts) + 1e-9 {
                    continue;
                }
                let part: Vec<Vec<u32>> = sorted
                    .iter()
                    .map(|l| {
                        l.iter()
                            .copied()
                            .filter(|&i| left[i as usize] == side)
                            .collect()
                    })
                    .collect();
                if let Some((_, saved)) = self.best_split(&part, side_counts, side_bits) {
                    total += saved;
                }
            }
            for &i in &list[..=top.k] {
                left[i as usize] = false;
            }
            if total > 0.0 && best.is_none_or(|(b, _, _)| total > b) {
                best = Some((total, axis, top.k));
            }
        }
        best.map(|(_, axis, k)| Split {
            axis,
            cuts: vec![k],
        })
    }

    /// Moves the samples of `list` (sorted by `values`, with flat `counts` and code length
    /// `bits`) one by one from the right part to the left, and at each boundary between
    /// distinct values (between `list[k]` and `list[k + 1]`) calls `at(k, L(left) + L(right))`.
    /// Returns the number of boundaries.
    fn scan(
        &self,
        list: &[u32],
        values: &[f64],
        counts: &[u32],
        bits: f64,
        mut at: impl FnMut(usize, f64),
    ) -> usize {
        let mut left = vec![0u32; self.n_keys];
        let mut right = counts.to_vec();
        let mut left_rows = vec![0.0f64; self.n_keys / 3];
        let mut right_rows: Vec<f64> = right.chunks(3).map(|c| self.row_bits(c)).collect();
        let (mut left_bits, mut right_bits) = (0.0f64, bits);
        let mut n_boundaries = 0;
        for k in 0..list.len().saturating_sub(1) {
            let i = list[k] as usize;
            let key = self.keys[i] as usize;
            let (t, row) = (key / 3, key - key % 3);
            left[key] += 1;
            right[key] -= 1;
            let (l, r) = (
                self.row_bits(&left[row..row + 3]),
                self.row_bits(&right[row..row + 3]),
            );
            left_bits += l - left_rows[t];
            right_bits += r - right_rows[t];
            (left_rows[t], right_rows[t]) = (l, r);
            if values[i] == values[list[k + 1] as usize] {
                continue;
            }
            n_boundaries += 1;
            at(k, left_bits + right_bits);
        }
        n_boundaries
    }

    /// The binary cut of `list` that leaves the shortest code, with what it costs (whether it
    /// pays is for the caller to judge).
    fn best_cut(
        &self,
        axis: usize,
        list: &[u32],
        values: &[f64],
        counts: &[u32],
        bits: f64,
        extra: f64,
    ) -> Option<Cut> {
        let n = list.len();
        let min = self.options.min_support.max(1) as usize;
        if n < 2 * min || bits <= self.least_bits(counts) + 1e-9 {
            return None;
        }
        let mut best: Option<(f64, usize)> = None;
        let (first, last) = (values[list[0] as usize], values[list[n - 1] as usize]);
        let resolution = if self.continuous[axis] {
            self.options.resolution
        } else {
            -1.0
        };
        let n_boundaries = self.scan(list, values, counts, bits, |k, total| {
            if k + 1 < min
                || n - k - 1 < min
                || values[list[k] as usize] - first <= resolution
                || last - values[list[k + 1] as usize] <= resolution
            {
                return;
            }
            if best.is_none_or(|(b, _)| total < b) {
                best = Some((total, k));
            }
        });
        let (_, k) = best?;
        let left = self.counts(&list[..=k]);
        let right: Vec<u32> = counts.iter().zip(&left).map(|(a, l)| a - l).collect();
        let (left_bits, right_bits) = (self.bits(&left), self.bits(&right));
        let cost = (n_boundaries as f64).log2() + self.delta(counts, &left, &right) + extra;
        Some(Cut {
            k,
            left,
            right,
            left_bits,
            right_bits,
            cost,
        })
    }

    /// Where the border in `list` (sorted by `values`, one change of behaviour inside) is likely:
    /// from the lowest to the highest place a cut could go whose code length is within
    /// [`LIKELY_BITS`] of the shortest (a likelihood interval). Without noise that is the gap
    /// between the nearest samples on either side that behave like their side (moving a cut
    /// over a sample whose behaviour is the same on both sides costs nothing, over one that
    /// behaves like its side costs a contradiction); with noise it widens as far as the data
    /// leave the border in doubt.
    ///
    /// Returns that stretch, where the border's landmark goes, and the bits the best cut saves
    /// over none (how sure the samples are that a border is there at all). The landmark goes in
    /// the middle for a quantity's change. For an event, where the events end:
    /// a sample without the event says little of where the event stops happening (most steps
    /// have none), while the last place an event happened bounds the place where it is seen to
    /// happen, which is what a planner aims for. The landmark then goes between the last event
    /// and the next sample, and its uncertainty reaches across the whole likely stretch.
    fn border(&self, list: &[u32], values: &[f64]) -> (f64, f64, f64, f64) {
        let counts = self.counts(list);
        let bits = self.bits(&counts);
        let mut totals: Vec<(usize, f64)> = Vec::new();
        self.scan(list, values, &counts, bits, |k, total| {
            totals.push((k, total))
        });
        let value = |k: usize| values[list[k] as usize];
        let Some(best) = (0..totals.len()).min_by(|&a, &b| totals[a].1.total_cmp(&totals[b].1))
        else {
            let (lo, hi) = (value(0), value(list.len() - 1));
            return (lo, hi, lo + (hi - lo) / 2.0, 0.0);
        };
        let saved = bits - totals[best].1;
        let within = |j: usize| totals[j].1 <= totals[best].1 + LIKELY_BITS;
        let first = (0..best)
            .rev()
            .take_while(|&j| within(j))
            .last()
            .unwrap_or(best);
        let last = (best + 1..totals.len())
            .take_while(|&j| within(j))
            .last()
            .unwrap_or(best);
        let (lo, hi) = (value(totals[first].0), value(totals[last].0 + 1));
        if !self.by_value() {
            return (lo, hi, lo + (hi - lo) / 2.0, saved);
        }
        // The side where events are more frequent, judged at the best cut.
        let share = |part: &[u32]| {
            let c = self.counts(part);
            let events: u32 = c.chunks(3).map(|r| r[0] + r[2]).sum();
            f64::from(events) / part.len().max(1) as f64
        };
        let k = totals[best].0;
        let gap = |k: usize| value(k) + (value(k + 1) - value(k)) / 2.0;
        let at = if share(&list[..=k]) >= share(&list[k + 1..]) {
            gap(totals[first].0)
        } else {
            gap(totals[last].0)
        };
        (lo, hi, at, saved)
    }

    /// The landmarks of cuts in `list` (sorted by `var`) at the midpoints between the values on
    /// either side of each, with half that gap as the uncertainty.
    fn midpoints(&self, list: &[u32], var: usize, cuts: &[usize]) -> Vec<Landmark> {
        let values = &self.samples.context[var];
        cuts.iter()
            .map(|&k| {
                let (lo, hi) = (values[list[k] as usize], values[list[k + 1] as usize]);
                Landmark {
                    var,
                    value: lo + (hi - lo) / 2.0,
                    error: (hi - lo) / 2.0,
                }
            })
            .collect()
    }

    /// The landmarks of a node's cuts on `var`: each where [`Grower::border`] puts it within the
    /// stretch where the border between its two neighbouring intervals is likely (its middle,
    /// or for an event where the events end), with the farther end of that stretch as its
    /// uncertainty.
    fn place_landmarks(&self, list: &[u32], var: usize, cuts: &[usize]) -> Vec<Landmark> {
        let values = &self.samples.context[var];
        let value = |k: usize| values[list[k] as usize];
        let plain = self.midpoints(list, var, cuts);
        let mut marks = Vec::with_capacity(cuts.len());
        for c in 0..cuts.len() {
            let start = if c == 0 { 0 } else { cuts[c - 1] + 1 };
            let end = cuts.get(c + 1).map_or(list.len(), |&next| next + 1);
            let (lo, hi, at, _) = self.border(&list[start..end], values);
            marks.push(Landmark {
                var,
                value: at,
                error: (at - lo).max(hi - at),
            });
        }
        // Landmarks placed that way must still keep every interval's samples apart; where they
        // would not, the plain midpoints between neighbouring values do.
        let keeps_order = marks.windows(2).all(|w| w[0].value < w[1].value)
            && marks.iter().enumerate().all(|(c, m)| {
                let start = if c == 0 { 0 } else { cuts[c - 1] + 1 };
                let end = cuts.get(c + 1).map_or(list.len() - 1, |&next| next);
                value(start) < m.value && m.value <= value(end)
            });
        if keeps_order { marks } else { plain }
    }
}

/// The bits that say which signs a row with these counts shows (some of the three, at least
/// one): `log2 (3^k - 2)` for `k` signs seen, as Fayyad & Irani's `Δ` counts them.
fn signs_bits(counts: &[u32]) -> f64 {
    let k = counts.iter().filter(|&&x| x > 0).count() as i32;
    (3f64.powi(k) - 2.0).log2()
}

/// Two neighbouring leaves as one: bounds joined on `var`, counts summed, ranges seen joined.
fn merge_leaves(a: &Leaf, b: &Leaf, var: usize) -> Leaf {
    let bounds = a
        .bounds
        .iter()
        .map(|&(v, bound)| {
            if v != var {
                return (v, bound);
            }
            let other = b.bounds.iter().find(|(w, _)| *w == var).map(|(_, x)| *x);
            let joined = match (bound, other) {
                (Bound::Range(lo, _), Some(Bound::Range(_, hi))) => Bound::Range(lo, hi),
                (Bound::Signs(p), Some(Bound::Signs(q))) => Bound::Signs(p.union(q)),
                (bound, _) => bound,
            };
            (v, joined)
        })
        .collect();
    let counts = a
        .counts
        .iter()
        .zip(&b.counts)
        .map(|(x, y)| [x[0] + y[0], x[1] + y[1], x[2] + y[2]])
        .collect();
    let seen = a
        .seen
        .iter()
        .map(|&(v, lo, hi)| {
            b.seen
                .iter()
                .find(|(w, _, _)| *w == v)
                .map_or((v, lo, hi), |&(_, l, h)| (v, lo.min(l), hi.max(h)))
        })
        .collect();
    Leaf {
        bounds,
        visits: Vec::new(),
        counts,
        seen,
    }
}

/// Bounds on context variables, as a leaf keeps them.
type Bounds = Vec<(usize, Bound)>;

/// The bounds of the intervals of a split at `marks` on `var`; a variable not split on before
/// starts from its `root` bound (its domain).
fn interval_bounds(
    bounds: &[(usize, Bound)],
    root: &[(usize, Bound)],
    var: usize,
    marks: &[Landmark],
) -> Vec<Bounds> {
    let current = bounds
        .iter()
        .chain(root)
        .find(|(v, _)| *v == var)
        .map(|(_, b)| *b)
        .unwrap_or(Bound::Range(f64::NEG_INFINITY, f64::INFINITY));
    (0..=marks.len())
        .map(|c| {
            let lo = if c == 0 {
                f64::NEG_INFINITY
            } else {
                marks[c - 1].value
            };
            let hi = marks.get(c).map_or(f64::INFINITY, |m| m.value);
            let bound = match current {
                Bound::Range(min, max) => Bound::Range(min.max(lo), max.min(hi)),
                Bound::Signs(signs) => Bound::Signs(
                    signs
                        .iter()
                        .filter(|s| (lo..hi).contains(&f64::from(s.value())))
                        .collect(),
                ),
            };
            let mut list = bounds.to_vec();
            match list.iter_mut().find(|(v, _)| *v == var) {
                Some(slot) => slot.1 = bound,
                None => list.push((var, bound)),
            }
            list
        })
        .collect()
}

/// A row read as [`event_output`] reads it when `events`, else as [`row_output`] does.
pub fn read_row(counts: &[u32; 3], noise: f64, events: bool) -> Option<SignSet> {
    if events {
        event_output(counts, noise)
    } else {
        row_output(counts, noise)
    }
}

/// The sign of one row of an event (a discrete variable's change): every change seen in more
/// than the `noise` share of the row's samples, else what [`row_output`] reads.
///
/// No change is the absence of an event, not a behaviour of its own: an event that happens in
/// more than the tolerated share of a row's samples is what the row can do, even when most of
/// them did not change. Where an event's zone is not a box in the context variables, a row
/// also holds the steps on the way into the zone (an object approached at an angle is gripped
/// a few steps after it is first ahead), and driving on gets the event there.
pub fn event_output(counts: &[u32; 3], noise: f64) -> Option<SignSet> {
    let total: u32 = counts.iter().sum();
    let floor = noise * f64::from(total);
    let changes: SignSet = [(Sign::Minus, counts[0]), (Sign::Plus, counts[2])]
        .into_iter()
        .filter(|(_, c)| f64::from(*c) > floor)
        .map(|(s, _)| s)
        .collect();
    if changes.is_empty() {
        row_output(counts, noise)
    } else {
        Some(changes)
    }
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
