//! Landmarks, intervals, conditions on context variables, operating regions, and the check that
//! a set of regions partitions a context space.

use std::fmt;

use crate::{AlgebraError, Sign, SignSet};

/// A closed range `[min, max]` of a continuous variable; its bounds are landmarks.
///
/// Either bound may be infinite. Two intervals that share only a landmark do not overlap: a
/// landmark is the border between operating regions, and a value exactly on it is taken by the
/// first region that lists it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    min: f64,
    max: f64,
}

impl Interval {
    /// The range `[min, max]`; an error when a bound is NaN or `min > max`.
    pub fn new(min: f64, max: f64) -> Result<Interval, AlgebraError> {
        if min.is_nan() || max.is_nan() {
            return Err(AlgebraError::NanBound);
        }
        if min > max {
            return Err(AlgebraError::MinAboveMax { min, max });
        }
        Ok(Interval { min, max })
    }

    /// The whole real line.
    pub const ALL: Interval = Interval {
        min: f64::NEG_INFINITY,
        max: f64::INFINITY,
    };

    /// The lower landmark.
    pub fn min(&self) -> f64 {
        self.min
    }

    /// The upper landmark.
    pub fn max(&self) -> f64 {
        self.max
    }

    /// Whether `x` lies in the closed range.
    pub fn contains(&self, x: f64) -> bool {
        self.min <= x && x <= self.max
    }

    /// Whether the two ranges share more than a landmark.
    pub fn overlaps(&self, other: &Interval) -> bool {
        self.min.max(other.min) < self.max.min(other.max)
    }

    /// The point of the range nearest to `x` (`x` itself when inside).
    pub fn nearest(&self, x: f64) -> f64 {
        x.clamp(self.min, self.max)
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}]", fmt_bound(self.min), fmt_bound(self.max))
    }
}

fn fmt_bound(x: f64) -> String {
    if x == f64::INFINITY {
        "inf".to_owned()
    } else if x == f64::NEG_INFINITY {
        "-inf".to_owned()
    } else {
        format!("{x}")
    }
}

/// What a context variable must satisfy for an operating region to hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Condition {
    /// A continuous variable inside a range bounded by landmarks.
    InRange(Interval),
    /// A variable whose sign is one of these (a discrete variable such as "holding", valued 0 or 1).
    SignIn(SignSet),
}

impl Condition {
    /// Whether a variable with value `x` satisfies the condition.
    pub fn holds(&self, x: f64) -> bool {
        match self {
            Condition::InRange(interval) => interval.contains(x),
            Condition::SignIn(signs) => signs.contains(Sign::of(x)),
        }
    }
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Condition::InRange(interval) => write!(f, "in {interval}"),
            Condition::SignIn(signs) => match signs.single() {
                Some(sign) => write!(f, "= {sign}"),
                None => write!(f, "in {signs}"),
            },
        }
    }
}

/// A part of the state space, as a conjunction of conditions on context variables named by `K`.
///
/// A region with no conditions is the whole space.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingRegion<K> {
    /// The conditions, all of which must hold, in the order the model gives them.
    pub conditions: Vec<(K, Condition)>,
}

impl<K> OperatingRegion<K> {
    /// Whether every condition holds for the values `value` gives; a variable without a value fails its condition.
    pub fn holds(&self, value: impl Fn(&K) -> Option<f64>) -> bool {
        self.conditions
            .iter()
            .all(|(k, c)| value(k).is_some_and(|x| c.holds(x)))
    }

    /// The conditions that do not hold, in order: what must change to enter the region.
    pub fn unmet(&self, value: impl Fn(&K) -> Option<f64>) -> Vec<&(K, Condition)> {
        self.conditions
            .iter()
            .filter(|(k, c)| !value(k).is_some_and(|x| c.holds(x)))
            .collect()
    }
}

/// The values a context variable can take, for [`check_partition`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Domain {
    /// A continuous variable within a range.
    Continuous(Interval),
    /// A variable whose value is one of these signs.
    Signs(SignSet),
}

/// One cell of a context space, as [`check_partition`] reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CellValue {
    /// The open range between two consecutive landmarks.
    Between(f64, f64),
    /// One sign of a discrete variable.
    Sign(Sign),
    /// Exactly this value: zero, on a continuous variable that a sign condition splits there.
    At(f64),
}

impl fmt::Display for CellValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CellValue::Between(lo, hi) => write!(f, "in ({}, {})", fmt_bound(*lo), fmt_bound(*hi)),
            CellValue::Sign(sign) => write!(f, "= {sign}"),
            CellValue::At(x) => write!(f, "= {x}"),
        }
    }
}

/// Why a set of operating regions does not cover a context space exactly once.
#[derive(Debug, Clone, PartialEq)]
pub enum PartitionProblem<K> {
    /// A cell that no region covers.
    Gap {
        /// The cell, one value per context variable.
        cell: Vec<(K, CellValue)>,
    },
    /// A cell that two regions cover.
    Overlap {
        /// Index of the first region.
        first: usize,
        /// Index of the second region.
        second: usize,
        /// The cell, one value per context variable.
        cell: Vec<(K, CellValue)>,
    },
    /// Cells that no region covers, in a space too large to name them one by one.
    Uncovered {
        /// How many cells are uncovered.
        n_cells: u128,
        /// How many cells the space has.
        of: u128,
    },
}

/// The most cells [`check_partition`] enumerates one by one; beyond that it counts per region.
pub const MAX_CELLS: usize = 1 << 16;

/// Checks that `regions` cover the space of their context variables exactly once.
///
/// The space is cut into cells at every landmark the regions name and at the domain bounds; each
/// open cell is tested at one interior point, so landmarks themselves are borders, not cells.
/// Problems are returned in cell order; an empty list means the regions form a partition.
///
/// ```
/// use qcm_algebra::{check_partition, Condition, Domain, Interval, OperatingRegion};
///
/// let front = OperatingRegion { conditions: vec![("or", Condition::InRange(Interval::new(-90.0, 90.0).unwrap()))] };
/// let left = OperatingRegion { conditions: vec![("or", Condition::InRange(Interval::new(90.0, 180.0).unwrap()))] };
/// let domain = |_: &&str| Domain::Continuous(Interval::new(-180.0, 180.0).unwrap());
/// let problems = check_partition(&[front, left], domain);
/// assert_eq!(problems.len(), 1); // (-180, -90) is covered by neither
/// ```
pub fn check_partition<K: Clone + PartialEq>(
    regions: &[OperatingRegion<K>],
    domain: impl Fn(&K) -> Domain,
) -> Vec<PartitionProblem<K>> {
    let mut vars: Vec<K> = Vec::new();
    for region in regions {
        for (k, _) in &region.conditions {
            if !vars.contains(k) {
                vars.push(k.clone());
            }
        }
    }
    let axes: Vec<Vec<(CellValue, f64)>> = vars
        .iter()
        .map(|k| cells_of(domain(k), regions.iter().flat_map(|r| conditions_on(r, k))))
        .collect();
    let n_cells = axes
        .iter()
        .map(Vec::len)
        .try_fold(1usize, usize::checked_mul);
    match n_cells {
        Some(n) if n <= MAX_CELLS => {}
        _ => return check_by_counting(regions, &vars, &axes),
    }
    let mut problems = Vec::new();
    let mut cursor = vec![0usize; axes.len()];
    if axes.iter().any(Vec::is_empty) {
        return problems;
    }
    loop {
        let point = |k: &K| {
            vars.iter()
                .position(|v| v == k)
                .map(|i| axes[i][cursor[i]].1)
        };
        let covering: Vec<usize> = (0..regions.len())
            .filter(|&i| regions[i].holds(point))
            .collect();
        let cell = || {
            vars.iter()
                .cloned()
                .zip(cursor.iter().enumerate().map(|(i, &c)| axes[i][c].0))
                .collect()
        };
        match covering.as_slice() {
            [] => problems.push(PartitionProblem::Gap { cell: cell() }),
            [_] => {}
            [first, second, ..] => problems.push(PartitionProblem::Overlap {
                first: *first,
                second: *second,
                cell: cell(),
            }),
        }
        // Advance the mixed-radix cursor, last axis fastest.
        let mut axis = axes.len();
        loop {
            if axis == 0 {
                return problems;
            }
            axis -= 1;
            cursor[axis] += 1;
            if cursor[axis] < axes[axis].len() {
                break;
            }
            cursor[axis] = 0;
        }
    }
}

/// The check for a large space: regions are boxes on the cell grid, so two overlap exactly when
/// their admitted cells meet on every axis, and non-overlapping regions cover the space exactly
/// when their cell counts add up to the grid's.
fn check_by_counting<K: Clone + PartialEq>(
    regions: &[OperatingRegion<K>],
    vars: &[K],
    axes: &[Vec<(CellValue, f64)>],
) -> Vec<PartitionProblem<K>> {
    let admitted: Vec<Vec<Vec<bool>>> = regions
        .iter()
        .map(|r| {
            vars.iter()
                .zip(axes)
                .map(|(k, axis)| {
                    axis.iter()
                        .map(|(_, x)| conditions_on(r, k).all(|c| c.holds(*x)))
                        .collect()
                })
                .collect()
        })
        .collect();
    let mut problems = Vec::new();
    for a in 0..regions.len() {
        for b in a + 1..regions.len() {
            let common: Option<Vec<usize>> = (0..vars.len())
                .map(|i| (0..axes[i].len()).find(|&c| admitted[a][i][c] && admitted[b][i][c]))
                .collect();
            if let Some(common) = common {
                let cell = vars
                    .iter()
                    .cloned()
                    .zip(common.iter().enumerate().map(|(i, &c)| axes[i][c].0))
                    .collect();
                problems.push(PartitionProblem::Overlap {
                    first: a,
                    second: b,
                    cell,
                });
            }
        }
    }
    if problems.is_empty() {
        let count = |r: &Vec<Vec<bool>>| {
            r.iter()
                .map(|axis| axis.iter().filter(|x| **x).count() as u128)
                .product::<u128>()
        };
        let covered: u128 = admitted.iter().map(count).sum();
        let of: u128 = axes.iter().map(|a| a.len() as u128).product();
        if covered < of {
            problems.push(PartitionProblem::Uncovered {
                n_cells: of - covered,
                of,
            });
        }
    }
    problems
}

fn conditions_on<'a, K: PartialEq>(
    region: &'a OperatingRegion<K>,
    k: &'a K,
) -> impl Iterator<Item = &'a Condition> + 'a {
    region
        .conditions
        .iter()
        .filter(move |(v, _)| v == k)
        .map(|(_, c)| c)
}

/// The cells of one axis, each with a representative value.
fn cells_of<'a>(
    domain: Domain,
    conditions: impl Iterator<Item = &'a Condition>,
) -> Vec<(CellValue, f64)> {
    match domain {
        Domain::Signs(signs) => signs
            .iter()
            .map(|s| (CellValue::Sign(s), f64::from(s.value())))
            .collect(),
        Domain::Continuous(range) => {
            let mut marks = vec![range.min, range.max];
            let mut by_sign = false;
            for condition in conditions {
                match condition {
                    Condition::InRange(interval) => marks.extend(
                        [interval.min, interval.max]
                            .into_iter()
                            .filter(|x| range.contains(*x)),
                    ),
                    // A sign condition on a continuous variable cuts it at 0, and 0 itself is a cell.
                    Condition::SignIn(_) => by_sign = true,
                }
            }
            let zero_cell = by_sign && range.contains(0.0);
            if zero_cell {
                marks.push(0.0);
            }
            marks.sort_by(f64::total_cmp);
            marks.dedup();
            if marks.len() == 1 {
                return vec![(CellValue::Between(marks[0], marks[0]), marks[0])];
            }
            let mut cells: Vec<(CellValue, f64)> = marks
                .windows(2)
                .map(|w| (CellValue::Between(w[0], w[1]), cell_point(w[0], w[1])))
                .collect();
            if zero_cell {
                cells.push((CellValue::At(0.0), 0.0));
            }
            cells
        }
    }
}

/// A point inside the open range `(lo, hi)` that stands for it: the midpoint, or one unit in
/// from the finite bound of a half-infinite range, or 0 for the whole line.
pub fn cell_point(lo: f64, hi: f64) -> f64 {
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => lo + (hi - lo) / 2.0,
        (true, false) => lo + 1.0,
        (false, true) => hi - 1.0,
        (false, false) => 0.0,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn range(min: f64, max: f64) -> Condition {
        Condition::InRange(Interval::new(min, max).unwrap())
    }

    #[test]
    fn two_variable_partition_with_a_sign_axis() {
        let holding = Condition::SignIn(SignSet::from(Sign::Plus));
        let free = Condition::SignIn(SignSet::from(Sign::Zero));
        let regions = vec![
            OperatingRegion {
                conditions: vec![("h", holding), ("or", range(-90.0, 90.0))],
            },
            OperatingRegion {
                conditions: vec![("h", holding), ("or", range(90.0, 180.0))],
            },
            OperatingRegion {
                conditions: vec![("h", holding), ("or", range(-180.0, -90.0))],
            },
            OperatingRegion {
                conditions: vec![("h", free)],
            },
        ];
        let domain = |k: &&str| match *k {
            "h" => Domain::Signs(SignSet::from(Sign::Zero).with(Sign::Plus)),
            _ => Domain::Continuous(Interval::new(-180.0, 180.0).unwrap()),
        };
        assert!(check_partition(&regions, domain).is_empty());
        let overlapping = vec![regions[0].clone(), regions[0].clone(), regions[3].clone()];
        let problems = check_partition(&overlapping, domain);
        assert!(problems.iter().any(|p| matches!(
            p,
            PartitionProblem::Overlap {
                first: 0,
                second: 1,
                ..
            }
        )));
        assert!(
            problems
                .iter()
                .any(|p| matches!(p, PartitionProblem::Gap { .. }))
        );
    }

    #[test]
    fn sign_conditions_on_a_continuous_axis_cut_it_at_zero() {
        let plus = OperatingRegion {
            conditions: vec![("x", Condition::SignIn(SignSet::from(Sign::Plus)))],
        };
        let minus = OperatingRegion {
            conditions: vec![("x", Condition::SignIn(SignSet::from(Sign::Minus)))],
        };
        let domain = |_: &&str| Domain::Continuous(Interval::new(-180.0, 180.0).unwrap());
        // + and - leave exactly the point 0 uncovered.
        let problems = check_partition(&[plus.clone(), minus], domain);
        assert_eq!(
            problems,
            vec![PartitionProblem::Gap {
                cell: vec![("x", CellValue::At(0.0))]
            }]
        );
        // Two identical sign regions overlap.
        let problems = check_partition(&[plus.clone(), plus], domain);
        assert!(
            problems
                .iter()
                .any(|p| matches!(p, PartitionProblem::Overlap { .. }))
        );
    }

    #[test]
    fn large_spaces_are_checked_by_counting_cells() {
        // Ten slabs of variable 0; slab c is cut into ten pieces along variable 1 + c % 4.
        // Every variable then has ten cells: 10^5 cells, more than are enumerated one by one.
        let mut regions: Vec<OperatingRegion<usize>> = Vec::new();
        for c in 0..10 {
            for piece in 0..10 {
                let (lo, hi) = (piece as f64, piece as f64 + 1.0);
                regions.push(OperatingRegion {
                    conditions: vec![
                        (0, range(c as f64, c as f64 + 1.0)),
                        (1 + c % 4, range(lo, hi)),
                    ],
                });
            }
        }
        let domain = |_: &usize| Domain::Continuous(Interval::new(0.0, 10.0).unwrap());
        assert!(check_partition(&regions, domain).is_empty());
        let mut missing = regions.clone();
        missing.remove(17);
        assert_eq!(
            check_partition(&missing, domain),
            vec![PartitionProblem::Uncovered {
                n_cells: 1000,
                of: 100_000
            }]
        );
        let mut doubled = regions.clone();
        doubled.push(regions[42].clone());
        assert!(matches!(
            check_partition(&doubled, domain).as_slice(),
            [PartitionProblem::Overlap {
                first: 42,
                second: 100,
                ..
            }]
        ));
    }

    #[test]
    fn interval_rejects_bad_bounds() {
        assert_eq!(
            Interval::new(2.0, 1.0),
            Err(AlgebraError::MinAboveMax { min: 2.0, max: 1.0 })
        );
        assert_eq!(Interval::new(f64::NAN, 1.0), Err(AlgebraError::NanBound));
        assert!(
            !Interval::new(0.0, 1.0)
                .unwrap()
                .overlaps(&Interval::new(1.0, 2.0).unwrap())
        );
    }
}
