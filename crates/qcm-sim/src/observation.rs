//! The named state variables the world reports each step, in egocentric polar coordinates.

use serde::Serialize;

/// What the robot observes, as named values in a fixed order (the order of [`Observation::NAMES`]).
///
/// Distances are in metres from the robot centre. Orientations are bearings in degrees in
/// (-180, 180] from the robot centre: 0 is straight ahead and positive is to the robot's left
/// (counter-clockwise). Flags are 0.0 (false) or 1.0 (true).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Observation {
    /// Distance to the red button centre, m.
    pub dist_red: f64,
    /// Bearing of the red button, degrees, positive to the left.
    pub or_red: f64,
    /// Distance to the object centre, m.
    pub dist_obj: f64,
    /// Bearing of the object, degrees, positive to the left.
    pub or_obj: f64,
    /// Distance to the green location centre, m.
    pub dist_green: f64,
    /// Bearing of the green location, degrees, positive to the left.
    pub or_green: f64,
    /// Distance from the object centre to the green location centre, m.
    pub dist_obj_green: f64,
    /// 1.0 while the gripper holds the object.
    pub holding: f64,
    /// 1.0 once the button has been pressed (it latches).
    pub red_pressed: f64,
    /// 1.0 while the wall stands.
    pub wall_there: f64,
    /// 1.0 while the robot's front bumper touches the wall or the arena's edge: a step forward
    /// from here would be stopped.
    pub bumper: f64,
}

impl Observation {
    /// The names of the observed variables, in the order [`Observation::iter`] yields them.
    pub const NAMES: [&'static str; 11] = [
        "dist_red",
        "or_red",
        "dist_obj",
        "or_obj",
        "dist_green",
        "or_green",
        "dist_obj_green",
        "holding",
        "red_pressed",
        "wall_there",
        "bumper",
    ];

    /// The values in the order of [`Observation::NAMES`].
    pub fn values(&self) -> [f64; 11] {
        [
            self.dist_red,
            self.or_red,
            self.dist_obj,
            self.or_obj,
            self.dist_green,
            self.or_green,
            self.dist_obj_green,
            self.holding,
            self.red_pressed,
            self.wall_there,
            self.bumper,
        ]
    }

    /// `(name, value)` pairs in the order of [`Observation::NAMES`].
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + use<> {
        Self::NAMES.into_iter().zip(self.values())
    }

    /// The value of the variable called `name`, or `None` if there is no such variable.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }
}
