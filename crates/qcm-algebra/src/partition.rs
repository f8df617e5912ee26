//! The check that a set of operating regions partitions a context space: the space cut into
//! cells at the regions' landmarks, each cell covered exactly once.

use std::fmt;

use crate::region::fmt_bound;
use crate::{Condition, Interval, OperatingRegion, Sign, SignSet};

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
pub(crate) const MAX_CELLS: usize = 1 << 16;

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
    let (vars, axes) = grid(regions, domain);
    let n_cells = axes
        .iter()
        .map(Vec::len)
        .try_fold(1usize, usize::checked_mul);
    match n_cells {
        Some(n) if n <= MAX_CELLS => check_by_enumerating(regions, &vars, &axes),
        _ => check_by_counting(regions, &vars, &axes),
    }
}

/// The axes of the space the regions cut: their context variables in order of first mention, and
/// each variable's cells with a representative value.
type Grid<K> = (Vec<K>, Vec<Vec<(CellValue, f64)>>);

fn grid<K: Clone + PartialEq>(
    regions: &[OperatingRegion<K>],
    domain: impl Fn(&K) -> Domain,
) -> Grid<K> {
    let mut vars: Vec<K> = Vec::new();
    for region in regions {
        for (k, _) in &region.conditions {
            if !vars.contains(k) {
                vars.push(k.clone());
            }
        }
    }
    let axes = vars
        .iter()
        .map(|k| cells_of(domain(k), regions.iter().flat_map(|r| conditions_on(r, k))))
        .collect();
    (vars, axes)
}

/// The check for a small space: every cell tested at its representative point, in cell order.
fn check_by_enumerating<K: Clone + PartialEq>(
    regions: &[OperatingRegion<K>],
    vars: &[K],
    axes: &[Vec<(CellValue, f64)>],
) -> Vec<PartitionProblem<K>> {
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
            let mut marks = vec![range.min(), range.max()];
            let mut by_sign = false;
            for condition in conditions {
                match condition {
                    Condition::InRange(interval) => marks.extend(
                        [interval.min(), interval.max()]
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

    /// How a random space names a variable's values.
    #[derive(Debug, Clone, Copy)]
    enum Axis {
        /// A continuous variable on [-10, 10], cut by ranges with integer bounds.
        Continuous,
        /// A discrete variable whose values are these signs.
        Signs(SignSet),
    }

    const DOMAIN: f64 = 10.0;

    fn domain_of(axes: &[Axis]) -> impl Fn(&usize) -> Domain + '_ {
        move |k| match axes[*k] {
            Axis::Continuous => Domain::Continuous(Interval::new(-DOMAIN, DOMAIN).unwrap()),
            Axis::Signs(signs) => Domain::Signs(signs),
        }
    }

    /// Any set of signs, the empty one included.
    fn sign_set() -> impl Strategy<Value = SignSet> {
        prop::collection::vec(prop::sample::select(Sign::ALL.to_vec()), 0..=3)
            .prop_map(|signs| signs.into_iter().collect())
    }

    fn axis() -> impl Strategy<Value = Axis> {
        prop_oneof![
            3 => Just(Axis::Continuous),
            1 => sign_set().prop_filter("a discrete variable has a value", |s| !s.is_empty()).prop_map(Axis::Signs),
        ]
    }

    /// A landmark: an integer, sometimes beyond the domain or infinite.
    fn bound() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => (-12i32..=12).prop_map(f64::from),
            1 => Just(f64::NEG_INFINITY),
            1 => Just(f64::INFINITY),
        ]
    }

    fn condition(axis: Axis) -> BoxedStrategy<Condition> {
        match axis {
            Axis::Continuous => prop_oneof![
                4 => (bound(), bound()).prop_map(|(a, b)| range(a.min(b), a.max(b))),
                1 => sign_set().prop_map(Condition::SignIn),
            ]
            .boxed(),
            Axis::Signs(_) => sign_set().prop_map(Condition::SignIn).boxed(),
        }
    }

    /// Random regions over `n_vars` variables: each names some of them (one twice, at times),
    /// so the regions leave gaps and overlap as often as they partition.
    fn space(
        n_vars: std::ops::RangeInclusive<usize>,
        n_regions: std::ops::RangeInclusive<usize>,
    ) -> impl Strategy<Value = (Vec<Axis>, Vec<OperatingRegion<usize>>)> {
        prop::collection::vec(axis(), n_vars).prop_flat_map(move |axes| {
            let n = axes.len();
            let condition_on = {
                let axes = axes.clone();
                (0..n).prop_flat_map(move |k| condition(axes[k]).prop_map(move |c| (k, c)))
            };
            let region = prop::collection::vec(condition_on, 0..=n + 1)
                .prop_map(|conditions| OperatingRegion { conditions });
            (Just(axes), prop::collection::vec(region, n_regions.clone()))
        })
    }

    /// Points to sample: per variable a value strictly between two integers (never a landmark),
    /// or 0 where a sign condition makes 0 a cell of its own, or a sign of a discrete variable.
    fn points(n: usize) -> impl Strategy<Value = Vec<Vec<(i32, f64, bool, usize)>>> {
        let coordinate = (
            -10i32..10,
            0.01f64..0.99,
            prop::bool::weighted(0.1),
            0usize..3,
        );
        prop::collection::vec(prop::collection::vec(coordinate, 6), n)
    }

    fn point_of(
        axes: &[Axis],
        regions: &[OperatingRegion<usize>],
        raw: &[(i32, f64, bool, usize)],
    ) -> Vec<f64> {
        (0..axes.len())
            .map(|k| {
                let (whole, fraction, zero, pick) = raw[k];
                match axes[k] {
                    Axis::Signs(signs) => {
                        let signs: Vec<Sign> = signs.iter().collect();
                        f64::from(signs[pick % signs.len()].value())
                    }
                    Axis::Continuous => {
                        let by_sign = regions.iter().any(|r| {
                            r.conditions
                                .iter()
                                .any(|(v, c)| *v == k && matches!(c, Condition::SignIn(_)))
                        });
                        if zero && by_sign {
                            0.0
                        } else {
                            f64::from(whole) + fraction
                        }
                    }
                }
            })
            .collect()
    }

    /// The regions that hold at `point`, by brute force.
    fn covering(regions: &[OperatingRegion<usize>], point: &[f64]) -> Vec<usize> {
        (0..regions.len())
            .filter(|&i| regions[i].holds(|k| Some(point[*k])))
            .collect()
    }

    fn cell_holds(cell: &[(usize, CellValue)], point: &[f64]) -> bool {
        cell.iter().all(|(k, value)| {
            let x = point[*k];
            match *value {
                CellValue::Between(lo, hi) => lo < x && x < hi,
                CellValue::Sign(sign) => Sign::of(x) == sign,
                CellValue::At(at) => x == at,
            }
        })
    }

    /// A point of a reported cell (the variables the cell does not name at 0).
    fn point_in(n_vars: usize, cell: &[(usize, CellValue)]) -> Vec<f64> {
        let mut point = vec![0.0; n_vars];
        for (k, value) in cell {
            point[*k] = match *value {
                CellValue::Between(lo, hi) => cell_point(lo, hi),
                CellValue::Sign(sign) => f64::from(sign.value()),
                CellValue::At(at) => at,
            };
        }
        point
    }

    fn overlaps(problems: &[PartitionProblem<usize>]) -> Vec<(usize, usize)> {
        problems
            .iter()
            .filter_map(|p| match p {
                PartitionProblem::Overlap { first, second, .. } => Some((*first, *second)),
                _ => None,
            })
            .collect()
    }

    /// A cell as a key, to find a point's cell among many.
    fn key(cell: &[(usize, CellValue)]) -> Vec<(usize, u64, u64)> {
        cell.iter()
            .map(|(k, value)| match *value {
                CellValue::Between(lo, hi) => (*k, lo.to_bits(), hi.to_bits()),
                CellValue::Sign(sign) => (*k, 1, sign as u64),
                CellValue::At(at) => (*k, 2, at.to_bits()),
            })
            .collect()
    }

    /// Both paths on the same regions, each against brute-force sampling, and against each other.
    /// Every reported problem is checked on small spaces, every `stride`-th one on large ones.
    fn check_both_paths(
        axes: &[Axis],
        regions: &[OperatingRegion<usize>],
        samples: &[Vec<(i32, f64, bool, usize)>],
    ) -> Result<(), TestCaseError> {
        let domain = domain_of(axes);
        let (vars, grid_axes) = grid(regions, &domain);
        let listed = check_by_enumerating(regions, &vars, &grid_axes);
        let counted = check_by_counting(regions, &vars, &grid_axes);
        let n_cells: u128 = grid_axes.iter().map(|a| a.len() as u128).product();
        let path = if n_cells <= MAX_CELLS as u128 {
            &listed
        } else {
            &counted
        };
        prop_assert_eq!(&check_partition(regions, &domain), path);
        let stride = (listed.len() / 500).max(1);

        // Every reported problem is real.
        for problem in listed.iter().step_by(stride) {
            match problem {
                PartitionProblem::Gap { cell } => {
                    prop_assert!(covering(regions, &point_in(axes.len(), cell)).is_empty());
                }
                PartitionProblem::Overlap {
                    first,
                    second,
                    cell,
                } => {
                    let cover = covering(regions, &point_in(axes.len(), cell));
                    prop_assert_eq!(&cover[..2], &[*first, *second][..]);
                }
                PartitionProblem::Uncovered { .. } => prop_assert!(false, "listing never counts"),
            }
        }
        for problem in &counted {
            match problem {
                PartitionProblem::Overlap {
                    first,
                    second,
                    cell,
                } => {
                    let cover = covering(regions, &point_in(axes.len(), cell));
                    prop_assert!(cover.contains(first) && cover.contains(second));
                }
                PartitionProblem::Uncovered {
                    n_cells: uncovered,
                    of,
                } => {
                    prop_assert_eq!(*of, n_cells);
                    prop_assert!(*uncovered > 0 && uncovered <= of);
                }
                PartitionProblem::Gap { .. } => prop_assert!(false, "counting never lists"),
            }
        }

        // Every sampled point that is covered other than once is reported, in its own cell.
        let by_cell: std::collections::HashMap<_, _> = listed
            .iter()
            .filter_map(|p| match p {
                PartitionProblem::Gap { cell } => Some((key(cell), None)),
                PartitionProblem::Overlap {
                    first,
                    second,
                    cell,
                } => Some((key(cell), Some((*first, *second)))),
                PartitionProblem::Uncovered { .. } => None,
            })
            .collect();
        let counted_pairs = overlaps(&counted);
        for raw in samples {
            let point = point_of(axes, regions, raw);
            let cover = covering(regions, &point);
            let cell: Vec<(usize, CellValue)> = vars
                .iter()
                .zip(&grid_axes)
                .filter_map(|(k, axis)| {
                    axis.iter()
                        .find(|(value, _)| cell_holds(&[(*k, *value)], &point))
                        .map(|(value, _)| (*k, *value))
                })
                .collect();
            prop_assert_eq!(cell.len(), vars.len(), "{:?} lies in a cell", &point);
            let reported = by_cell.get(&key(&cell));
            match cover.len() {
                0 => {
                    prop_assert_eq!(reported, Some(&None), "gap at {:?} not listed", &point);
                    prop_assert!(!counted.is_empty(), "gap at {:?} not counted", &point);
                }
                1 => prop_assert_eq!(reported, None, "{:?} is covered once", &point),
                _ => {
                    let pair = (cover[0], cover[1]);
                    prop_assert_eq!(reported, Some(&Some(pair)), "overlap at {:?}", &point);
                    prop_assert!(counted_pairs.contains(&pair));
                }
            }
        }

        // The two paths agree with each other.
        prop_assert_eq!(listed.is_empty(), counted.is_empty());
        let listed_pairs = overlaps(&listed);
        prop_assert!(listed_pairs.iter().all(|p| counted_pairs.contains(p)));
        prop_assert_eq!(listed_pairs.is_empty(), counted_pairs.is_empty());
        if counted_pairs.is_empty() {
            let uncovered = counted.iter().find_map(|p| match p {
                PartitionProblem::Uncovered { n_cells, .. } => Some(*n_cells),
                _ => None,
            });
            prop_assert_eq!(uncovered.unwrap_or(0), listed.len() as u128);
        }
        Ok(())
    }

    use proptest::prelude::*;

    proptest! {
        #[test]
        fn both_paths_agree_with_sampling_on_small_spaces(
            (axes, regions) in space(1..=3, 1..=6),
            samples in points(64),
        ) {
            check_both_paths(&axes, &regions, &samples)?;
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]
        #[test]
        fn both_paths_agree_with_sampling_where_the_space_is_counted(
            (axes, regions) in space(5..=6, 10..=16)
                .prop_filter("more cells than are listed, few enough to list", |(axes, regions)| {
                    let (_, grid_axes) = grid(regions, domain_of(axes));
                    let n_cells = grid_axes.iter().map(|a| a.len()).product::<usize>();
                    (MAX_CELLS + 1..=2 * MAX_CELLS).contains(&n_cells)
                }),
            samples in points(200),
        ) {
            check_both_paths(&axes, &regions, &samples)?;
        }
    }

    /// A partition stays one when brute force says so: regions cut from a grid of boxes.
    #[test]
    fn boxes_of_a_grid_are_a_partition_on_both_paths() {
        let mut regions = Vec::new();
        for a in -10..10 {
            for b in [-10, -3, 4] {
                let top = if b == 4 { 10 } else { b + 7 };
                regions.push(OperatingRegion {
                    conditions: vec![
                        (0, range(f64::from(a), f64::from(a + 1))),
                        (1, range(f64::from(b), f64::from(top))),
                    ],
                });
            }
        }
        let axes = [Axis::Continuous, Axis::Continuous];
        let (vars, grid_axes) = grid(&regions, domain_of(&axes));
        assert!(check_by_enumerating(&regions, &vars, &grid_axes).is_empty());
        assert!(check_by_counting(&regions, &vars, &grid_axes).is_empty());
    }
}
