//! Landmarks, intervals, conditions on context variables and operating regions.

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

    /// The values both ranges hold (a single landmark where they only touch), or `None` when
    /// they hold none in common.
    pub fn intersection(&self, other: &Interval) -> Option<Interval> {
        Interval::new(self.min.max(other.min), self.max.min(other.max)).ok()
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}]", fmt_bound(self.min), fmt_bound(self.max))
    }
}

pub(crate) fn fmt_bound(x: f64) -> String {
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

    /// The region where both hold: every condition of each, those of one kind on one variable
    /// merged (ranges intersected, sign sets too), in the order of `self` and then of `other`'s
    /// new variables; `None` when some variable is left no value.
    pub fn and(&self, other: &OperatingRegion<K>) -> Option<OperatingRegion<K>>
    where
        K: PartialEq + Clone,
    {
        let mut conditions = self.conditions.clone();
        for (k, c) in &other.conditions {
            let same = conditions.iter_mut().find(|(j, d)| {
                j == k
                    && matches!(
                        (d, c),
                        (Condition::InRange(_), Condition::InRange(_))
                            | (Condition::SignIn(_), Condition::SignIn(_))
                    )
            });
            match (same, c) {
                (Some((_, Condition::InRange(a))), Condition::InRange(b)) => {
                    *a = a.intersection(b)?;
                }
                (Some((_, Condition::SignIn(a))), Condition::SignIn(b)) => {
                    *a = a.intersection(*b);
                    if a.is_empty() {
                        return None;
                    }
                }
                _ => conditions.push((k.clone(), *c)),
            }
        }
        Some(OperatingRegion { conditions })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn two_regions_hold_together_where_each_of_their_conditions_does() {
        let range = |a, b| Condition::InRange(Interval::new(a, b).unwrap());
        let signs =
            |s: &str| Condition::SignIn(s.chars().map(|c| Sign::from_char(c).unwrap()).collect());
        let a = OperatingRegion {
            conditions: vec![("x", range(0.0, 2.0)), ("k", signs("0+"))],
        };
        let b = OperatingRegion {
            conditions: vec![
                ("y", range(-1.0, 1.0)),
                ("x", range(1.0, 3.0)),
                ("k", signs("+")),
            ],
        };
        let both = a.and(&b).unwrap();
        assert_eq!(
            both.conditions,
            vec![
                ("x", range(1.0, 2.0)),
                ("k", signs("+")),
                ("y", range(-1.0, 1.0))
            ]
        );
        let values = |x: f64, y: f64, k: f64| {
            move |v: &&str| {
                Some(match *v {
                    "x" => x,
                    "y" => y,
                    _ => k,
                })
            }
        };
        assert!(both.holds(values(1.5, 0.0, 1.0)));
        assert!(!both.holds(values(0.5, 0.0, 1.0)), "outside b's range of x");
        assert!(!both.holds(values(1.5, 0.0, 0.0)), "outside b's signs of k");
        let apart = OperatingRegion {
            conditions: vec![("x", range(2.5, 3.0))],
        };
        assert_eq!(a.and(&apart), None, "no x is in both");
        let none = OperatingRegion {
            conditions: vec![("k", signs("-"))],
        };
        assert_eq!(a.and(&none), None, "no sign of k is in both");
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
