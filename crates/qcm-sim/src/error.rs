//! Errors found when building a world from parameters and a layout.

use thiserror::Error;

use crate::math::Vec2;

/// Why [`World::new`](crate::World::new) refused its parameters or layout.
/// Each variant names the offending field.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A size, speed or step length is zero, negative, NaN or infinite.
    #[error("{field} must be positive and finite, got {value}")]
    NotPositive {
        /// Field name, e.g. `dt_s`, `arena_m.x` or `faults.left_wheel_scale`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A standard deviation or a length that may be zero is negative, NaN or infinite.
    #[error("{field} must be zero or positive and finite, got {value}")]
    NotNonNegative {
        /// Field name, e.g. `faults.distance_noise_m`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A probability or a fraction is outside [0, 1], or NaN.
    #[error("{field} must be in [0, 1], got {value}")]
    NotFraction {
        /// Field name, e.g. `faults.dropout_probability` or `faults.slip`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A layout coordinate or heading is NaN or infinite.
    #[error("{field} must be finite, got {value}")]
    NotFinite {
        /// Field name, e.g. `robot.x` or `heading_deg`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The wall ring is at least as thick as its diameter, so it has no inside.
    #[error("wall_thickness_m ({thickness_m}) must be less than twice wall_radius_m ({radius_m})")]
    WallTooThick {
        /// `wall_thickness_m` as given.
        thickness_m: f64,
        /// `wall_radius_m` as given.
        radius_m: f64,
    },
    /// An entity starts outside the arena (for the robot and the object: its disc does not fit inside).
    #[error("{field} at ({}, {}) is outside the arena", position.x, position.y)]
    OutsideArena {
        /// Layout field name: `robot`, `object`, `green` or `button`.
        field: &'static str,
        /// The position given.
        position: Vec2,
    },
    /// The robot body starts overlapping the closed wall.
    #[error("robot at ({}, {}) overlaps the wall", position.x, position.y)]
    RobotOverlapsWall {
        /// The robot position given.
        position: Vec2,
    },
    /// The object starts overlapping or inside the closed wall.
    #[error("object at ({}, {}) starts inside the closed wall", position.x, position.y)]
    ObjectInsideWall {
        /// The object position given.
        position: Vec2,
    },
}
