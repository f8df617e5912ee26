//! The world's inputs: physical parameters, the starting layout and the wheel command.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

/// Sizes and speeds of the world.
///
/// Every field has a default (the experiment's values), so a scenario file may override any subset;
/// unknown fields are rejected so a typo does not pass unnoticed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldParams {
    /// Length of one step in seconds; default 1/60 (60 Hz).
    pub dt_s: f64,
    /// Forward speed in m/s at wheel command (1, 1); default 0.25.
    pub forward_speed_m_s: f64,
    /// Turn rate in degrees per second at wheel command (-1, 1); default 90.
    pub turn_speed_deg_s: f64,
    /// Radius in metres of the robot body, which is a disc; default 0.10.
    pub robot_radius_m: f64,
    /// Distance in metres from the robot centre to the gripper centre, along the heading; default 0.20.
    pub gripper_offset_m: f64,
    /// The grip reflex fires when the object centre is within this many metres of the gripper centre; default 0.05.
    pub gripper_sensor_radius_m: f64,
    /// Radius in metres of the object, a disc; default 0.04.
    pub object_radius_m: f64,
    /// The button latches pressed when the gripper centre comes within this many metres of the button centre; default 0.06.
    pub button_radius_m: f64,
    /// Drawn radius in metres of the green location; it has no physical effect; default 0.05.
    pub green_radius_m: f64,
    /// Radius in metres of the centre line of the circular wall around the green location; default 0.30.
    pub wall_radius_m: f64,
    /// Thickness in metres of the wall ring, centred on `wall_radius_m`; default 0.02.
    pub wall_thickness_m: f64,
    /// Size in metres of the arena, which spans from (0, 0) to this corner; default (3.0, 2.0).
    pub arena_m: Vec2,
}

impl Default for WorldParams {
    fn default() -> Self {
        WorldParams {
            dt_s: 1.0 / 60.0,
            forward_speed_m_s: 0.25,
            turn_speed_deg_s: 90.0,
            robot_radius_m: 0.10,
            gripper_offset_m: 0.20,
            gripper_sensor_radius_m: 0.05,
            object_radius_m: 0.04,
            button_radius_m: 0.06,
            green_radius_m: 0.05,
            wall_radius_m: 0.30,
            wall_thickness_m: 0.02,
            arena_m: Vec2::new(3.0, 2.0),
        }
    }
}

impl WorldParams {
    /// Inner radius in metres of the wall ring, around the green location.
    pub fn wall_inner_radius_m(&self) -> f64 {
        self.wall_radius_m - self.wall_thickness_m / 2.0
    }

    /// Outer radius in metres of the wall ring, around the green location.
    pub fn wall_outer_radius_m(&self) -> f64 {
        self.wall_radius_m + self.wall_thickness_m / 2.0
    }

    /// Whether a disc of `radius_m` at `centre` overlaps the wall ring around `green`.
    /// Touching is not overlapping.
    pub fn overlaps_wall(&self, green: Vec2, centre: Vec2, radius_m: f64) -> bool {
        let dist_m = centre.distance(green);
        (dist_m - self.wall_radius_m).abs() < self.wall_thickness_m / 2.0 + radius_m
    }

    /// Whether a disc of `radius_m` at `centre` lies wholly inside the arena (touching the edge is inside).
    pub fn disc_inside_arena(&self, centre: Vec2, radius_m: f64) -> bool {
        centre.x - radius_m >= 0.0
            && centre.y - radius_m >= 0.0
            && centre.x + radius_m <= self.arena_m.x
            && centre.y + radius_m <= self.arena_m.y
    }
}

/// Where everything starts. Every field is required except `wall_open`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layout {
    /// Robot centre in metres.
    pub robot: Vec2,
    /// Robot heading in degrees: 0 = +x, counter-clockwise positive. Wrapped into (-180, 180].
    pub heading_deg: f64,
    /// Object centre in metres.
    pub object: Vec2,
    /// Centre in metres of the green location, which is also the centre of the wall.
    pub green: Vec2,
    /// Centre in metres of the red button.
    pub button: Vec2,
    /// `true`: there is no wall from the start (and the button starts unpressed). Default `false`.
    #[serde(default)]
    pub wall_open: bool,
}

/// One step's motor command: each wheel's speed as a fraction of full speed, clamped to [-1, 1].
/// A non-finite value counts as 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelCommand {
    /// Left wheel, -1 (full reverse) to 1 (full forward).
    pub left: f64,
    /// Right wheel, -1 (full reverse) to 1 (full forward).
    pub right: f64,
}

impl WheelCommand {
    /// Both wheels still.
    pub const STOP: WheelCommand = WheelCommand {
        left: 0.0,
        right: 0.0,
    };
    /// Both wheels full forward: drive straight ahead.
    pub const FORWARD: WheelCommand = WheelCommand {
        left: 1.0,
        right: 1.0,
    };
    /// Turn left (counter-clockwise) in place at full rate.
    pub const TURN_LEFT: WheelCommand = WheelCommand {
        left: -1.0,
        right: 1.0,
    };
    /// Turn right (clockwise) in place at full rate.
    pub const TURN_RIGHT: WheelCommand = WheelCommand {
        left: 1.0,
        right: -1.0,
    };

    /// A command from the two wheel values; they are clamped when the world applies them.
    pub const fn new(left: f64, right: f64) -> Self {
        WheelCommand { left, right }
    }

    /// The command as the world applies it: each wheel clamped to [-1, 1], non-finite values as 0.
    pub fn clamped(self) -> Self {
        fn clamp(v: f64) -> f64 {
            if v.is_finite() {
                v.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        }
        WheelCommand {
            left: clamp(self.left),
            right: clamp(self.right),
        }
    }
}
