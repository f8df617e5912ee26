//! Blurred borders: one landmark where sensor noise smears a border into a band.
//!
//! With noise on a context variable, the samples near a border carry readings from either side
//! of it, so the behaviour there is a mixture of the two sides. The description-length
//! criterion then cuts a thin band between two landmarks: below it one behaviour, inside it the
//! mixture, above it the other. Each landmark claims the precision of its own cut, far smaller
//! than its real error, and the band is no region of the system: it is where the sensor cannot
//! tell the sides apart.
//!
//! A band is taken for a blurred border when, on one variable, it lies between two leaves whose
//! bounds on every other variable are the same as its own, it is narrower than either of them
//! (by the span of their samples), every row it has reads as a sign the one neighbour or the
//! other gives for that row, and at least one row where they differ reads as both (a mixture,
//! not a behaviour of its own: a dead zone that reads `0` between `+` and `-` is a region and
//! stays, and so is a band whose rows each read as one side, a staircase), and handing its
//! samples to the side of its middle they lie on leaves every row of both sides reading as it
//! did (a blur moves a few readings across the border; a band whose samples would change how a
//! side reads holds a behaviour of its own, such as a held load nearest its target where the
//! target is ahead, where one turn may take it either way but driving brings it nearer). The band then
//! becomes one landmark in its middle, with half its width (plus the larger uncertainty of its
//! two landmarks) as the uncertainty, and its samples go to the side of it they lie on.

use qcm_algebra::SignSet;

use super::{Bound, Grower, Landmark, read_row};

impl Grower<'_> {
    /// Replaces every blurred band (see the module documentation) by one landmark, until none
    /// is left.
    pub(super) fn unblur(&mut self) {
        while let Some((below, band, above, var)) = self.blurred() {
            self.collapse(below, band, above, var);
        }
    }

    /// The range of leaf `l` on `var`, and the span of its samples there.
    fn extent(&self, l: usize, var: usize) -> Option<((f64, f64), f64)> {
        let range = self.leaves[l].bounds.iter().find_map(|(v, b)| match b {
            Bound::Range(lo, hi) if *v == var => Some((*lo, *hi)),
            _ => None,
        })?;
        let values = &self.samples.context[var];
        let (lo, hi) = self.members[l]
            .iter()
            .map(|&i| values[i as usize])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        Some((range, (hi - lo).max(0.0)))
    }

    /// Whether two leaves have the same bounds on every variable but `var`.
    fn same_but(&self, a: usize, b: usize, var: usize) -> bool {
        let others = |l: usize| {
            let mut list: Vec<(usize, Bound)> = self.leaves[l]
                .bounds
                .iter()
                .filter(|(v, _)| *v != var)
                .copied()
                .collect();
            list.sort_by_key(|(v, _)| *v);
            list
        };
        others(a) == others(b)
    }

    /// The first blurred band: (the leaf below it, the band, the leaf above it, the variable).
    fn blurred(&self) -> Option<(usize, usize, usize, usize)> {
        let n = self.leaves.len();
        for band in 0..n {
            for &(var, bound) in &self.leaves[band].bounds {
                let Bound::Range(lo, hi) = bound else {
                    continue;
                };
                let Some((_, width)) = self.extent(band, var) else {
                    continue;
                };
                let neighbour = |at: f64, upper: bool| {
                    (0..n).find(|&l| {
                        l != band
                            && self.same_but(l, band, var)
                            && self
                                .extent(l, var)
                                .is_some_and(|((a, b), _)| if upper { a == at } else { b == at })
                    })
                };
                let (Some(below), Some(above)) = (neighbour(lo, false), neighbour(hi, true)) else {
                    continue;
                };
                let wider = |l: usize| self.extent(l, var).is_some_and(|(_, w)| w > width);
                if wider(below)
                    && wider(above)
                    && self.mixes(band, below, above)
                    && self.keeps_readings(below, band, above, var)
                {
                    return Some((below, band, above, var));
                }
            }
        }
        None
    }

    /// Whether every row of `band` reads as a sign that `below` or `above` gives for that row,
    /// and at least one row where the two differ reads as both: a mixture. A band whose rows
    /// each read as one side (a staircase of behaviours) is a region.
    fn mixes(&self, band: usize, below: usize, above: usize) -> bool {
        let read = |l: usize, t: usize| {
            read_row(
                &self.leaves[l].visits[t],
                self.options.noise,
                self.options.events,
            )
        };
        let mut mixed = false;
        for t in 0..self.leaves[band].visits.len() {
            let (a, c) = (read(below, t), read(above, t));
            let Some(b) = read(band, t) else {
                continue;
            };
            if let (Some(a), Some(c)) = (a, c) {
                mixed |= a != c && a.iter().chain(c.iter()).all(|s| b.contains(s));
            }
            let either: SignSet = a.into_iter().chain(c).flat_map(|s| s.iter()).collect();
            if b.iter().any(|s| !either.contains(s)) {
                return false;
            }
        }
        mixed
    }

    /// Whether `below` and `above` read every row as they do once they take the band's samples
    /// on their side of its middle (see [`Self::collapse`]). A sensor's blur moves a few
    /// readings of each side across the border; a band whose samples would change how a side
    /// reads holds a behaviour of its own (a held load nearest its target where the target is
    /// ahead, and turning either way takes it farther), and stays a region.
    fn keeps_readings(&self, below: usize, band: usize, above: usize, var: usize) -> bool {
        let (Some(((_, mid_lo), _)), Some(((mid_hi, _), _))) =
            (self.extent(below, var), self.extent(above, var))
        else {
            return false;
        };
        let middle = mid_lo + (mid_hi - mid_lo) / 2.0;
        let values = &self.samples.context[var];
        let (lower, upper): (Vec<u32>, Vec<u32>) = self.members[band]
            .iter()
            .partition(|&&i| values[i as usize] < middle);
        let read = |visits: &[u32; 3]| read_row(visits, self.options.noise, self.options.events);
        [(below, lower), (above, upper)]
            .into_iter()
            .all(|(l, extra)| {
                let mut members = self.members[l].clone();
                members.extend(extra);
                let visits = self.visits(&members);
                self.leaves[l]
                    .visits
                    .iter()
                    .zip(&visits)
                    .all(|(before, after)| read(before).is_none_or(|b| read(after) == Some(b)))
            })
    }

    /// Replaces the band between `below` and `above` by one landmark in its middle.
    fn collapse(&mut self, below: usize, band: usize, above: usize, var: usize) {
        let (Some(((lo, mid_lo), _)), Some(((mid_hi, hi), _))) =
            (self.extent(below, var), self.extent(above, var))
        else {
            return;
        };
        let mut error = 0.0f64;
        for at in [mid_lo, mid_hi] {
            if let Some(slot) = self
                .landmarks
                .iter_mut()
                .find(|m| m.is_some_and(|m| m.var == var && m.value == at))
            {
                error = error.max(slot.map_or(0.0, |m| m.error));
                *slot = None;
            }
        }
        let mark = Landmark {
            var,
            value: mid_lo + (mid_hi - mid_lo) / 2.0,
            error: (mid_hi - mid_lo) / 2.0 + error,
        };
        self.landmarks.push(Some(mark));
        let values = &self.samples.context[var];
        let band_members = self.members[band].clone();
        let (lower, upper): (Vec<u32>, Vec<u32>) = band_members
            .into_iter()
            .partition(|&i| values[i as usize] < mark.value);
        for (l, range, extra) in [
            (below, (lo, mark.value), lower),
            (above, (mark.value, hi), upper),
        ] {
            let mut members = std::mem::take(&mut self.members[l]);
            members.extend(extra);
            let mut bounds = self.leaves[l].bounds.clone();
            for (v, b) in &mut bounds {
                if *v == var {
                    *b = Bound::Range(range.0, range.1);
                }
            }
            let seen = self.leaves[l]
                .seen
                .iter()
                .map(|&(v, a, b)| {
                    let values = &self.samples.context[v];
                    members
                        .iter()
                        .map(|&i| values[i as usize])
                        .fold((v, a, b), |(v, a, b), x| (v, a.min(x), b.max(x)))
                })
                .collect();
            self.leaves[l] = self.leaf(bounds, &members, seen);
            self.members[l] = members;
        }
        self.leaves.remove(band);
        self.members.remove(band);
    }
}
