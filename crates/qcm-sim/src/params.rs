//! The world's inputs: physical parameters, the world's faults, the starting layout and the wheel command.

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
    /// Sensor noise, actuation error and perturbations, with the seed of their randomness; every
    /// fault is off by default (see [`Faults`]).
    pub faults: Faults,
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
            faults: Faults::default(),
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

/// What is not perfect in the world: sensor noise, dropped observations, actuation error and
/// perturbations, all driven by one seed.
///
/// Every fault is off by default, and a world whose faults are all off draws no random number:
/// it runs exactly as a world without faults, bit for bit, whatever the seed. A scenario file may
/// set any subset of the fields; unknown fields are rejected.
///
/// Sensor faults show only in [`World::sense`](crate::World::sense); [`World::observe`](crate::World::observe)
/// stays the ground truth. Actuation error and perturbations act in [`World::step`](crate::World::step).
/// A perturbation is given by a step (`*_at_step`: it happens in the call to `step` made when
/// [`World::step_count`](crate::World::step_count) is that number, so `Some(0)` is the first
/// step) and/or a probability per step (`*_probability`: each step, independently); both may be
/// set. Perturbations act at the end of the step, after the motion, the carry, the button and the
/// grip reflex, so the state after that step shows them. An event that does not apply when it
/// comes (nothing held to knock or no place for it to land, no room to push, the robot inside the
/// wall ring) is skipped, not postponed.
///
/// The randomness of a step is a function of the seed, the step count and the kind of fault, so
/// enabling one fault does not change the draws of another, and sensing does not change the
/// trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Faults {
    /// Seed of all the world's randomness; default 0. The same seed, parameters, layout and
    /// commands give the same states and the same sensed values, bit for bit.
    pub seed: u64,
    /// Standard deviation in metres of the Gaussian noise added to each sensed distance
    /// (`dist_red`, `dist_obj`, `dist_green`, `dist_obj_green`) each step; the noisy distance is
    /// clamped at 0. Default 0 (exact).
    pub distance_noise_m: f64,
    /// Standard deviation in degrees of the Gaussian noise added to each sensed orientation
    /// (`or_red`, `or_obj`, `or_green`) each step; the result is wrapped into (-180, 180].
    /// Default 0 (exact).
    pub orientation_noise_deg: f64,
    /// Probability in [0, 1], per variable and per step, that a sensed variable is missing (not
    /// reported) that step; flags can be missing too. Default 0 (nothing is dropped).
    pub dropout_probability: f64,
    /// Wheel slip, a fraction in [0, 1]: each step, each wheel's commanded speed is reduced by a
    /// fraction drawn uniformly in [0, `slip`], independently per wheel. Default 0 (no slip).
    pub slip: f64,
    /// Multiplier on the left wheel's speed (a speed-scale error; 0.98 is a left wheel 2% slow),
    /// positive; default 1.0 (exact). Driving "straight" curves toward the slower wheel.
    pub left_wheel_scale: f64,
    /// Multiplier on the right wheel's speed, positive; default 1.0 (exact). Both scales above 1
    /// make turns overshoot, below 1 undershoot.
    pub right_wheel_scale: f64,
    /// Step at which a held object is knocked out of the gripper: it lands `knock_distance_m`
    /// from the gripper centre in a random direction (the first of up to 8 random directions in
    /// which its disc stays in the arena, clear of the robot's body and, while the wall stands,
    /// neither overlaps nor crosses the wall ring; skipped if none fits), and the grip reflex
    /// closes on it again only when the gripper reaches it. Default `None`.
    pub knock_at_step: Option<u64>,
    /// Probability in [0, 1] per step of a knock (see `knock_at_step`); default 0.
    pub knock_probability: f64,
    /// How far in metres a knocked object lands from the gripper centre, zero or positive;
    /// default 0.10. Within the gripper sensor (`gripper_sensor_radius_m`, 0.05 by default) the
    /// reflex grips it again at the next step, so a knock that short undoes itself.
    pub knock_distance_m: f64,
    /// Step at which the object (held or not) is moved to a random free place: drawn uniformly
    /// among the places where its disc lies inside the arena, outside the wall ring (whether or
    /// not the wall stands), clear of the robot's body and outside the gripper sensor, so it is
    /// not held afterwards. Skipped if 64 draws find no such place. Default `None`.
    pub move_object_at_step: Option<u64>,
    /// Probability in [0, 1] per step of moving the object (see `move_object_at_step`); default 0.
    pub move_object_probability: f64,
    /// Step at which the robot is pushed aside: moved by `push_distance_m` in a random direction
    /// (its heading unchanged), the first of up to 8 random directions in which its body stays in
    /// the arena and, while the wall stands, neither overlaps nor crosses the wall ring (skipped
    /// if none fits). A held object follows the gripper, or is dropped where it is if it would
    /// not fit there. Default `None`.
    pub push_at_step: Option<u64>,
    /// Probability in [0, 1] per step of a push (see `push_at_step`); default 0.
    pub push_probability: f64,
    /// Length in metres of a push, zero or positive; default 0.10.
    pub push_distance_m: f64,
    /// Step at which the wall closes again: the button un-latches (`red_pressed` 0) and the wall
    /// stands (`wall_there` 1), also in a layout whose wall started open. Skipped where the robot's
    /// body or the object would be inside or overlapping the wall ring. Default `None`.
    pub close_wall_at_step: Option<u64>,
    /// Probability in [0, 1] per step of the wall closing (see `close_wall_at_step`); default 0.
    pub close_wall_probability: f64,
}

impl Default for Faults {
    fn default() -> Self {
        Faults {
            seed: 0,
            distance_noise_m: 0.0,
            orientation_noise_deg: 0.0,
            dropout_probability: 0.0,
            slip: 0.0,
            left_wheel_scale: 1.0,
            right_wheel_scale: 1.0,
            knock_at_step: None,
            knock_probability: 0.0,
            knock_distance_m: 0.10,
            move_object_at_step: None,
            move_object_probability: 0.0,
            push_at_step: None,
            push_probability: 0.0,
            push_distance_m: 0.10,
            close_wall_at_step: None,
            close_wall_probability: 0.0,
        }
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
