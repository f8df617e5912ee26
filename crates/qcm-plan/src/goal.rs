//! Goals and subgoals: a variable and the condition it should meet.

use std::fmt;

use qcm_algebra::{Interval, Sign};
use qcm_model::{Model, VarId, wrap_deg};

/// What a goal asks of its variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// Within `tolerance` of `value` (the paper's `ApproxGoal`).
    Approx {
        /// The value to reach.
        value: f64,
        /// How close counts as reached (inclusive).
        tolerance: f64,
    },
    /// Inside a range (the paper's `RangedGoal`).
    Range(Interval),
    /// A sign: for a change variable, the direction it should change in; for a state or discrete
    /// variable, the sign its value should have (the paper's `DesiredSignGoal`).
    Sign(Sign),
}

/// A variable and its target: one goal state, or one link of a subgoal chain.
///
/// Built only through the constructors, which check the target against the model (an action
/// or a change takes only a sign; values are finite, tolerances not negative); the planner
/// builds the links of its chains itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Subgoal {
    pub(crate) var: VarId,
    pub(crate) target: Target,
}

/// A list of goal states, all of which should hold.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Goal(pub Vec<Subgoal>);

/// A goal that does not fit the model.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum GoalError {
    /// A variable the model does not have.
    #[error("goal names unknown variable `{name}`")]
    UnknownVariable {
        /// The name as given.
        name: String,
    },
    /// A target that the variable cannot have (a range on an action, a value on a change).
    #[error("goal on `{name}` must be {expected}")]
    WrongTarget {
        /// The variable.
        name: String,
        /// What the variable accepts.
        expected: &'static str,
    },
    /// A range whose bounds are not a range (a bound not a number, the minimum above the
    /// maximum).
    #[error("goal on `{name}`: {reason}")]
    BadRange {
        /// The variable.
        name: String,
        /// What is wrong with the bounds.
        reason: String,
    },
    /// A sign that is not `+`, `0` or `-`.
    #[error("goal on `{name}`: {reason}")]
    BadSign {
        /// The variable.
        name: String,
        /// What is wrong with the text.
        reason: String,
    },
    /// A target value that is not a finite number.
    #[error("goal on `{name}` has {what} {value}; it must be a finite number")]
    NotFinite {
        /// The variable.
        name: String,
        /// Which value.
        what: String,
        /// The value given.
        value: String,
    },
    /// A tolerance that is negative, infinite or not a number.
    #[error("goal on `{name}` has tolerance {tolerance}; it must be a finite number >= 0")]
    BadTolerance {
        /// The variable.
        name: String,
        /// The tolerance given.
        tolerance: String,
    },
}

impl Subgoal {
    /// A goal state on the variable named `name`, checked against the model.
    ///
    /// Actions and changes only take sign targets; states and discrete variables take any.
    pub fn new(model: &Model, name: &str, target: Target) -> Result<Subgoal, GoalError> {
        let var = model.id(name).ok_or_else(|| GoalError::UnknownVariable {
            name: name.to_owned(),
        })?;
        Subgoal::on(model, var, target)
    }

    /// A goal state on the model's variable `var`, checked as [`Subgoal::new`] checks it.
    pub fn on(model: &Model, var: VarId, target: Target) -> Result<Subgoal, GoalError> {
        let name = model.name(var);
        let observed = model.var(var).is_observed();
        if !observed && !matches!(target, Target::Sign(_)) {
            return Err(GoalError::WrongTarget {
                name: name.to_owned(),
                expected: "a desired sign",
            });
        }
        let bad = |what: &str, value: f64| GoalError::NotFinite {
            name: name.to_owned(),
            what: what.to_owned(),
            value: value.to_string(),
        };
        match target {
            Target::Approx { value, .. } if !value.is_finite() => return Err(bad("target", value)),
            Target::Approx { tolerance, .. } if !(tolerance.is_finite() && tolerance >= 0.0) => {
                return Err(GoalError::BadTolerance {
                    name: name.to_owned(),
                    tolerance: tolerance.to_string(),
                });
            }
            _ => {}
        }
        Ok(Subgoal { var, target })
    }

    /// `ApproxGoal(name -> value, tolerance)`: within `tolerance` of `value`, checked as
    /// [`Subgoal::new`] checks it. The goal specs of files are turned into subgoals here.
    pub fn approx(
        model: &Model,
        name: &str,
        value: f64,
        tolerance: f64,
    ) -> Result<Subgoal, GoalError> {
        Subgoal::new(model, name, Target::Approx { value, tolerance })
    }

    /// `RangedGoal(name -> [min, max])`: inside the range; bounds that are not a range are an
    /// error ([`GoalError::BadRange`]).
    pub fn ranged(model: &Model, name: &str, min: f64, max: f64) -> Result<Subgoal, GoalError> {
        let range = Interval::new(min, max).map_err(|e| GoalError::BadRange {
            name: name.to_owned(),
            reason: e.to_string(),
        })?;
        Subgoal::new(model, name, Target::Range(range))
    }

    /// `DesiredSignGoal(name -> sign)` from the sign as written (`+`, `0` or `-`); other text
    /// is an error ([`GoalError::BadSign`]).
    pub fn desired_sign(model: &Model, name: &str, sign: &str) -> Result<Subgoal, GoalError> {
        let sign = sign.parse::<Sign>().map_err(|e| GoalError::BadSign {
            name: name.to_owned(),
            reason: e.to_string(),
        })?;
        Subgoal::new(model, name, Target::Sign(sign))
    }

    /// The variable.
    pub fn var(&self) -> VarId {
        self.var
    }

    /// What the variable should reach.
    pub fn target(&self) -> Target {
        self.target
    }

    /// The subgoal in the paper's notation: `ApproxGoal(dist_red -> 0.24, 0.02)`,
    /// `RangedGoal(or_red -> [-10, 10])`, `DesiredSignGoal(d_dist_red -> -)`.
    pub fn render(&self, model: &Model) -> String {
        self.target.render(model.name(self.var))
    }

    /// Whether the variable is an observed value (a state or a discrete variable), rather than
    /// an action or a change.
    pub(crate) fn is_on_value(&self, model: &Model) -> bool {
        model.var(self.var).is_observed()
    }
}

/// A number as a reader wants it in a chain: at most three decimals, trailing zeros dropped.
fn short(x: f64) -> String {
    let text = format!("{x:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_owned()
    } else {
        text.to_owned()
    }
}

/// How far `current` is from `target` on a variable, as a signed step (`target - current`, taken
/// the short way round for an angle), or `None` when the target is met.
pub(crate) fn remaining(target: Target, current: f64, angle: bool) -> Option<f64> {
    let diff = |to: f64| {
        if angle {
            wrap_deg(to - current)
        } else {
            to - current
        }
    };
    match target {
        Target::Approx { value, tolerance } => Some(diff(value)).filter(|d| d.abs() > tolerance),
        Target::Range(range) if range.contains(current) => None,
        Target::Range(range) if !angle => Some(range.nearest(current) - current),
        Target::Range(range) => {
            let (to_min, to_max) = (diff(range.min()), diff(range.max()));
            Some(if to_min == 0.0 {
                // The value is a bound's angle from outside the range (180 for a range from
                // -180): the range begins just past it, one way round.
                f64::EPSILON
            } else if to_max == 0.0 {
                -f64::EPSILON
            } else if to_min.abs() <= to_max.abs() {
                to_min
            } else {
                to_max
            })
        }
        Target::Sign(sign) => {
            let now = Sign::of(current);
            (now != sign).then(|| f64::from(sign.value() - now.value()))
        }
    }
}

impl Target {
    /// The target on the variable called `name`, in the paper's notation (see
    /// [`Subgoal::render`]): what a subgoal chain shows where the model is not at hand.
    pub fn render(&self, name: &str) -> String {
        match *self {
            Target::Approx { value, tolerance } => {
                format!(
                    "ApproxGoal({name} -> {}, {})",
                    short(value),
                    short(tolerance)
                )
            }
            Target::Range(range) => format!("RangedGoal({name} -> {range})"),
            Target::Sign(sign) => format!("DesiredSignGoal({name} -> {sign})"),
        }
    }
}

impl fmt::Display for Target {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Target::Approx { value, tolerance } => write!(f, "{value} +- {tolerance}"),
            Target::Range(range) => write!(f, "{range}"),
            Target::Sign(sign) => write!(f, "{sign}"),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn ranges_on_angles_are_approached_the_short_way() {
        let front = Target::Range(Interval::new(-90.0, 90.0).unwrap());
        assert_eq!(remaining(front, 170.0, true), Some(-80.0));
        assert_eq!(remaining(front, -100.0, true), Some(10.0));
        assert_eq!(remaining(front, 45.0, true), None);
        let behind = Target::Range(Interval::new(90.0, 180.0).unwrap());
        assert_eq!(remaining(behind, -170.0, true), Some(-10.0));
        // 180 is the angle of -180, but outside [-180, -90]: the way in is the short one.
        let left_behind = Target::Range(Interval::new(-180.0, -90.0).unwrap());
        assert_eq!(
            remaining(left_behind, 180.0, true).map(Sign::of),
            Some(Sign::Plus)
        );
        assert_eq!(
            remaining(behind, -180.0, true).map(Sign::of),
            Some(Sign::Minus)
        );
    }

    #[test]
    fn approx_and_sign_targets() {
        let zero = Target::Approx {
            value: 0.0,
            tolerance: 2.0,
        };
        assert_eq!(remaining(zero, 1.5, true), None);
        assert_eq!(remaining(zero, 359.0, true), None);
        assert_eq!(remaining(zero, 350.0, true), Some(10.0));
        assert_eq!(remaining(zero, 181.0, true), Some(179.0));
        assert_eq!(remaining(Target::Sign(Sign::Zero), 1.0, false), Some(-1.0));
        assert_eq!(remaining(Target::Sign(Sign::Plus), 1.0, false), None);
    }
}
