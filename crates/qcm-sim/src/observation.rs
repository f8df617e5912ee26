//! The named state variables the world reports each step, in egocentric polar coordinates: the
//! ground truth ([`Observation`]) and what the robot's sensors report ([`Sensed`]).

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

    /// The observation with these values, in the order of [`Observation::NAMES`].
    pub(crate) fn from_values(v: [f64; 11]) -> Self {
        Observation {
            dist_red: v[0],
            or_red: v[1],
            dist_obj: v[2],
            or_obj: v[3],
            dist_green: v[4],
            or_green: v[5],
            dist_obj_green: v[6],
            holding: v[7],
            red_pressed: v[8],
            wall_there: v[9],
            bumper: v[10],
        }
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

/// What a sensed variable measures, which decides the noise it gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A distance in metres, noisy and clamped at 0.
    Distance,
    /// An orientation in degrees, noisy and wrapped into (-180, 180].
    Orientation,
    /// A flag, never noisy.
    Flag,
}

/// The kind of each variable, in the order of [`Observation::NAMES`].
pub(crate) const KINDS: [Kind; 11] = [
    Kind::Distance,
    Kind::Orientation,
    Kind::Distance,
    Kind::Orientation,
    Kind::Distance,
    Kind::Orientation,
    Kind::Distance,
    Kind::Flag,
    Kind::Flag,
    Kind::Flag,
    Kind::Flag,
];

/// What the robot's sensors report in one step: the [`Observation`] with sensor noise added and
/// with dropped variables missing, in the order of [`Observation::NAMES`].
///
/// Built by [`World::sense`](crate::World::sense). Distances are at least 0, orientations are in
/// (-180, 180], flags are exactly 0.0 or 1.0 (they get no noise, but can be missing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensed {
    values: [Option<f64>; 11],
}

impl Sensed {
    /// The sensed values from their values in the order of [`Observation::NAMES`], `None` for a
    /// missing one.
    pub(crate) fn from_values(values: [Option<f64>; 11]) -> Self {
        Sensed { values }
    }

    /// The values in the order of [`Observation::NAMES`], `None` for a missing one.
    pub fn values(&self) -> [Option<f64>; 11] {
        self.values
    }

    /// `(name, value)` pairs in the order of [`Observation::NAMES`], the value `None` where the
    /// variable is missing this step.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, Option<f64>)> + use<> {
        Observation::NAMES.into_iter().zip(self.values)
    }

    /// The value of the variable called `name`, or `None` if it is missing this step or there is
    /// no such variable (tell them apart with [`Observation::NAMES`]).
    pub fn get(&self, name: &str) -> Option<f64> {
        self.iter().find(|(n, _)| *n == name).and_then(|(_, v)| v)
    }

    /// Whether no variable is missing.
    pub fn is_complete(&self) -> bool {
        self.values.iter().all(Option::is_some)
    }

    /// An observation with the reported values, and each missing one taken from `fallback` (for
    /// example the last value seen, to go on with it).
    pub fn or_from(&self, fallback: &Observation) -> Observation {
        let fallback = fallback.values();
        Observation::from_values(std::array::from_fn(|idx| {
            self.values[idx].unwrap_or(fallback[idx])
        }))
    }
}

/// Every variable of the observation reported as it is: what the sensors give with all faults off.
impl From<Observation> for Sensed {
    fn from(observation: Observation) -> Self {
        Sensed {
            values: observation.values().map(Some),
        }
    }
}
