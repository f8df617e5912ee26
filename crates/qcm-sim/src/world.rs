//! The world state and its fixed-step update: driving, wall collisions, gripping, carrying and the
//! button; the world's faults (actuation error, perturbations) and what its sensors report.

use rand_chacha::ChaCha8Rng;

use crate::error::SimError;
use crate::math::{Vec2, polar_from, unit_from_deg, wrap_deg};
use crate::observation::{KINDS, Kind, Observation, Sensed};
use crate::params::{Faults, Layout, WheelCommand, WorldParams};
use crate::random::{Purpose, standard_normal, stream, unit};

/// Places drawn for an object moved by a perturbation before the move is skipped. At the default
/// sizes a draw is free with a probability above 0.9, so a skip practically never happens.
const MOVE_ATTEMPTS: usize = 64;

/// Directions drawn for a push before it is skipped. Against a straight edge or the wall half the
/// directions fit, so a skip happens there about once in 256 pushes; only in a corner or in the
/// gap between the wall and the edge more often.
const PUSH_ATTEMPTS: usize = 8;

/// Directions drawn for a knocked object before the knock is skipped: as for a push, only in a
/// corner, against the wall or beside the robot's body do many directions not fit.
const KNOCK_ATTEMPTS: usize = 8;

/// The uniform draws of one step, each kind of fault at its own fixed position so that enabling
/// one does not shift the draws of another: the left and right wheels' slip, then the chances of
/// a knock, a move of the object, a push and the wall closing. One stream serves them all, so a
/// step costs one ChaCha block whatever is on.
#[derive(Debug, Clone, Copy, Default)]
struct StepDraws {
    slip: [f64; 2],
    knock: f64,
    move_object: f64,
    push: f64,
    close_wall: f64,
}

impl StepDraws {
    /// The draws of step `step_idx`, or all zeros (and no stream at all) where slip and every
    /// chance are off: a zero slip fraction and a draw against probability 0 change nothing.
    fn new(f: &Faults, step_idx: u64) -> Self {
        let any = f.slip > 0.0
            || f.knock_probability > 0.0
            || f.move_object_probability > 0.0
            || f.push_probability > 0.0
            || f.close_wall_probability > 0.0;
        if !any {
            return StepDraws::default();
        }
        let mut rng = stream(f.seed, step_idx, Purpose::Step);
        StepDraws {
            slip: [unit(&mut rng), unit(&mut rng)],
            knock: unit(&mut rng),
            move_object: unit(&mut rng),
            push: unit(&mut rng),
            close_wall: unit(&mut rng),
        }
    }
}

/// The simulated world: one robot, one object, the green location, the red button and the wall.
///
/// Build it with [`World::new`], advance it with [`World::step`], read the ground truth with
/// [`World::observe`] or the drawing accessors, and what the robot's sensors report with
/// [`World::sense`]. The same parameters (seed included), layout and commands give the same states
/// and the same sensed values, bit for bit. The world holds no random generator: each step's
/// randomness is derived from the seed and the step count (see [`Faults`]).
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    params: WorldParams,
    layout: Layout,
    robot: Vec2,
    heading_deg: f64,
    object: Vec2,
    holding: bool,
    /// Set when the object is dropped; the grip reflex stays off until the object has left the
    /// gripper sensor, so a dropped object is not gripped again at once.
    regrip_blocked: bool,
    button_pressed: bool,
    wall_there: bool,
    step_count: u64,
}

impl World {
    /// Checks the parameters and layout and builds the world at step 0.
    ///
    /// The robot heading is wrapped into (-180, 180]. If the object starts within the gripper sensor
    /// it is not gripped until the first [`World::step`].
    ///
    /// ```
    /// use qcm_sim::{Layout, WheelCommand, World, WorldParams, math::Vec2};
    ///
    /// let layout = Layout {
    ///     robot: Vec2::new(0.5, 1.0),
    ///     heading_deg: 0.0,
    ///     object: Vec2::new(1.0, 1.0),
    ///     green: Vec2::new(2.3, 1.0),
    ///     button: Vec2::new(1.5, 0.3),
    ///     wall_open: false,
    /// };
    /// let mut world = World::new(WorldParams::default(), layout)?;
    /// // Drive straight at the object: the gripper, 0.2 m ahead, reaches it after 0.3 m.
    /// for _ in 0..75 {
    ///     world.step(WheelCommand::FORWARD);
    /// }
    /// let obs = world.observe();
    /// assert_eq!(obs.get("holding"), Some(1.0));
    /// assert!((obs.dist_obj - 0.2).abs() < 1e-9);
    /// assert!((world.time_s() - 1.25).abs() < 1e-12);
    /// # Ok::<(), qcm_sim::SimError>(())
    /// ```
    pub fn new(params: WorldParams, layout: Layout) -> Result<World, SimError> {
        validate_params(&params)?;
        validate_layout(&params, &layout)?;
        Ok(World {
            params,
            layout,
            robot: layout.robot,
            heading_deg: wrap_deg(layout.heading_deg),
            object: layout.object,
            holding: false,
            regrip_blocked: false,
            button_pressed: false,
            wall_there: !layout.wall_open,
            step_count: 0,
        })
    }

    /// Advances the world by one step of `dt_s` under `cmd` (clamped, see [`WheelCommand::clamped`]).
    ///
    /// In order: the actuation error changes the wheel speeds (each wheel times its scale, less
    /// its slip, see [`Faults`]); the robot turns and drives (its translation is cancelled if its
    /// body would overlap or cross the standing wall, or leave the arena); a held object follows
    /// the gripper, or is dropped where it is if it would overlap or cross the wall or leave the
    /// arena; the button latches if the gripper centre is on it, which removes the wall from the
    /// next step on; the grip reflex fires if the object centre is within the gripper sensor; then
    /// the perturbations of this step happen, in the order knock, move the object, push the robot,
    /// close the wall.
    pub fn step(&mut self, cmd: WheelCommand) {
        let p = self.params;
        let step_idx = self.step_count;
        let draws = StepDraws::new(&p.faults, step_idx);
        let cmd = self.actuated(cmd.clamped(), draws.slip);
        let speed_m_s = p.forward_speed_m_s * (cmd.left + cmd.right) / 2.0;
        let turn_deg_s = p.turn_speed_deg_s * (cmd.right - cmd.left) / 2.0;
        let turn_deg = turn_deg_s * p.dt_s;

        // The chord of a constant-rate arc points along the midpoint heading; taking the arc length
        // as its length errs by a relative (turn in radians)^2 / 24, about 3e-5 at the defaults.
        let travel = unit_from_deg(self.heading_deg + turn_deg / 2.0) * (speed_m_s * p.dt_s);
        self.heading_deg = wrap_deg(self.heading_deg + turn_deg);
        let candidate = self.robot + travel;
        if self.fits(self.robot, candidate, p.robot_radius_m) {
            self.robot = candidate;
        }

        self.carry();
        let gripper = self.gripper_centre();

        if !self.button_pressed && gripper.distance(self.layout.button) <= p.button_radius_m {
            self.button_pressed = true;
            self.wall_there = false;
        }

        if !self.holding {
            let in_sensor = self.object.distance(gripper) <= p.gripper_sensor_radius_m;
            if !in_sensor {
                self.regrip_blocked = false;
            } else if !self.regrip_blocked && self.fits(self.object, gripper, p.object_radius_m) {
                self.holding = true;
                self.object = gripper;
            }
        }

        self.perturb(step_idx, &draws);
        self.step_count += 1;
    }

    /// The wheel speeds the world applies for the clamped `cmd`: each wheel times its speed-scale
    /// error, reduced by a fraction drawn uniformly in [0, slip]. The scales are exact at 1.0, so
    /// without faults this is `cmd` bit for bit.
    fn actuated(&self, cmd: WheelCommand, slip_draws: [f64; 2]) -> WheelCommand {
        let f = &self.params.faults;
        let mut left = cmd.left * f.left_wheel_scale;
        let mut right = cmd.right * f.right_wheel_scale;
        if f.slip > 0.0 {
            left *= 1.0 - f.slip * slip_draws[0];
            right *= 1.0 - f.slip * slip_draws[1];
        }
        WheelCommand { left, right }
    }

    /// A held object follows the gripper, or is dropped where it is if it would not fit there.
    fn carry(&mut self) {
        if !self.holding {
            return;
        }
        let gripper = self.gripper_centre();
        if self.fits(self.object, gripper, self.params.object_radius_m) {
            self.object = gripper;
        } else {
            self.holding = false;
            self.regrip_blocked = true;
        }
    }

    /// The perturbations of step `step_idx`, in a fixed order. Each happens at its given step or
    /// when its chance falls below its probability (never at probability 0); where the object
    /// goes and which way a push goes are drawn from their own streams, made only then.
    fn perturb(&mut self, step_idx: u64, draws: &StepDraws) {
        let f = self.params.faults;
        let happens = |at_step: Option<u64>, chance: f64, probability: f64| {
            at_step == Some(step_idx) || chance < probability
        };
        if happens(f.knock_at_step, draws.knock, f.knock_probability) {
            self.knock(&mut stream(f.seed, step_idx, Purpose::Knock));
        }
        if happens(
            f.move_object_at_step,
            draws.move_object,
            f.move_object_probability,
        ) {
            self.move_object(&mut stream(f.seed, step_idx, Purpose::MoveObject));
        }
        if happens(f.push_at_step, draws.push, f.push_probability) {
            self.push(&mut stream(f.seed, step_idx, Purpose::Push));
        }
        if happens(
            f.close_wall_at_step,
            draws.close_wall,
            f.close_wall_probability,
        ) {
            self.close_wall();
        }
    }

    /// The held object is knocked out of the gripper: it lands `knock_distance_m` from the
    /// gripper centre, in the first of [`KNOCK_ATTEMPTS`] random directions where its disc fits
    /// (inside the arena, clear of the robot's body and, while the wall stands, neither
    /// overlapping nor crossing the wall ring), and the grip reflex is armed at once. An object
    /// knocked out of a gripper does not stay in it: were it left where it was with the reflex
    /// disarmed (as after a drop at the wall), the robot would see the object in its gripper, not
    /// held, with nothing it observes to say why the reflex does not close. With nothing held, or
    /// no direction that fits, the knock is skipped.
    fn knock(&mut self, rng: &mut ChaCha8Rng) {
        if !self.holding {
            return;
        }
        let p = self.params;
        let gripper = self.gripper_centre();
        for _ in 0..KNOCK_ATTEMPTS {
            let to = gripper + unit_from_deg(360.0 * unit(rng)) * p.faults.knock_distance_m;
            let clear_of_body = to.distance(self.robot) >= p.robot_radius_m + p.object_radius_m;
            if clear_of_body && self.fits(gripper, to, p.object_radius_m) {
                self.object = to;
                self.holding = false;
                self.regrip_blocked = false;
                return;
            }
        }
    }

    /// The object goes to a place drawn uniformly in the arena that is outside the wall ring,
    /// clear of the robot's body and outside the gripper sensor, if one of [`MOVE_ATTEMPTS`]
    /// draws finds one.
    fn move_object(&mut self, rng: &mut ChaCha8Rng) {
        let p = self.params;
        let radius_m = p.object_radius_m;
        let gripper = self.gripper_centre();
        for _ in 0..MOVE_ATTEMPTS {
            let place = Vec2::new(
                radius_m + (p.arena_m.x - 2.0 * radius_m).max(0.0) * unit(rng),
                radius_m + (p.arena_m.y - 2.0 * radius_m).max(0.0) * unit(rng),
            );
            let free = p.disc_inside_arena(place, radius_m)
                && place.distance(self.layout.green) >= p.wall_outer_radius_m() + radius_m
                && place.distance(self.robot) >= p.robot_radius_m + radius_m
                && place.distance(gripper) > p.gripper_sensor_radius_m;
            if free {
                self.object = place;
                self.holding = false;
                self.regrip_blocked = false;
                return;
            }
        }
    }

    /// The robot moves by `push_distance_m` in the first of [`PUSH_ATTEMPTS`] random directions
    /// where its body fits (as a step's translation must), and a held object is carried along.
    fn push(&mut self, rng: &mut ChaCha8Rng) {
        let p = self.params;
        for _ in 0..PUSH_ATTEMPTS {
            let to = self.robot + unit_from_deg(360.0 * unit(rng)) * p.faults.push_distance_m;
            if self.fits(self.robot, to, p.robot_radius_m) {
                self.robot = to;
                self.carry();
                return;
            }
        }
    }

    /// The wall stands again and the button un-latches, unless the robot's body or the object
    /// is inside or overlapping the wall ring.
    fn close_wall(&mut self) {
        let p = self.params;
        let green = self.layout.green;
        let clear = |centre: Vec2, radius_m: f64| {
            centre.distance(green) >= p.wall_outer_radius_m() + radius_m
        };
        if !self.wall_there
            && clear(self.robot, p.robot_radius_m)
            && clear(self.object, p.object_radius_m)
        {
            self.wall_there = true;
            self.button_pressed = false;
        }
    }

    /// The observed variables now, see [`Observation`].
    pub fn observe(&self) -> Observation {
        let (dist_red, or_red) = polar_from(self.robot, self.heading_deg, self.layout.button);
        let (dist_obj, or_obj) = polar_from(self.robot, self.heading_deg, self.object);
        let (dist_green, or_green) = polar_from(self.robot, self.heading_deg, self.layout.green);
        Observation {
            dist_red,
            or_red,
            dist_obj,
            or_obj,
            dist_green,
            or_green,
            dist_obj_green: self.object.distance(self.layout.green),
            holding: flag(self.holding),
            red_pressed: flag(self.button_pressed),
            wall_there: flag(self.wall_there),
            bumper: flag(self.bumped()),
        }
    }

    /// What the robot's sensors report this step: [`World::observe`] with the sensor faults of
    /// [`Faults`] applied.
    ///
    /// Each distance gets Gaussian noise of `distance_noise_m` and is clamped at 0; each
    /// orientation gets Gaussian noise of `orientation_noise_deg` and is wrapped into
    /// (-180, 180]; flags get no noise. Then each variable is missing with
    /// `dropout_probability`. The draws depend on the seed and the step count only, so sensing
    /// twice in one step reports the same values, and sensing (or not) never changes the world.
    /// With all sensor faults off it equals `observe()` exactly.
    ///
    /// ```
    /// use qcm_sim::{Faults, Layout, World, WorldParams, math::Vec2};
    ///
    /// let layout = Layout {
    ///     robot: Vec2::new(0.5, 1.0),
    ///     heading_deg: 0.0,
    ///     object: Vec2::new(1.0, 1.6),
    ///     green: Vec2::new(2.3, 1.0),
    ///     button: Vec2::new(1.5, 0.3),
    ///     wall_open: false,
    /// };
    /// let faults = Faults { distance_noise_m: 0.01, seed: 7, ..Faults::default() };
    /// let world = World::new(WorldParams { faults, ..WorldParams::default() }, layout)?;
    /// let sensed = world.sense();
    /// let truth = world.observe();
    /// let dist_obj = sensed.get("dist_obj").unwrap_or(f64::NAN);
    /// assert!(dist_obj != truth.dist_obj && (dist_obj - truth.dist_obj).abs() < 0.1);
    /// assert_eq!(sensed.get("or_obj"), Some(truth.or_obj));
    /// assert_eq!(world.sense(), sensed);
    /// # Ok::<(), qcm_sim::SimError>(())
    /// ```
    pub fn sense(&self) -> Sensed {
        let f = &self.params.faults;
        let truth = self.observe().values();
        let noisy = f.distance_noise_m > 0.0 || f.orientation_noise_deg > 0.0;
        if !noisy && f.dropout_probability <= 0.0 {
            return Sensed::from_values(truth.map(Some));
        }
        // Every draw at a fixed position (a normal per distance and orientation, then a uniform
        // per variable), so one kind of noise does not depend on whether another is on.
        let mut rng = stream(f.seed, self.step_count, Purpose::Sensing);
        let mut values = [None; 11];
        for ((sensed, value), kind) in values.iter_mut().zip(truth).zip(KINDS) {
            *sensed = Some(match kind {
                Kind::Distance => {
                    let z = standard_normal(&mut rng);
                    if f.distance_noise_m > 0.0 {
                        (value + f.distance_noise_m * z).max(0.0)
                    } else {
                        value
                    }
                }
                Kind::Orientation => {
                    let z = standard_normal(&mut rng);
                    if f.orientation_noise_deg > 0.0 {
                        wrap_deg(value + f.orientation_noise_deg * z)
                    } else {
                        value
                    }
                }
                Kind::Flag => value,
            });
        }
        for sensed in &mut values {
            if unit(&mut rng) < f.dropout_probability {
                *sensed = None;
            }
        }
        Sensed::from_values(values)
    }

    /// Whether a full-speed step straight ahead from here would be stopped.
    fn bumped(&self) -> bool {
        let p = self.params;
        let ahead = self.robot + unit_from_deg(self.heading_deg) * (p.forward_speed_m_s * p.dt_s);
        !self.fits(self.robot, ahead, p.robot_radius_m)
    }

    /// Number of steps taken since [`World::new`].
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// Simulated time in seconds: `step_count * dt_s` (computed, not accumulated, so it does not drift).
    pub fn time_s(&self) -> f64 {
        self.step_count as f64 * self.params.dt_s
    }

    /// Robot centre in metres.
    pub fn robot(&self) -> Vec2 {
        self.robot
    }

    /// Robot heading in degrees in (-180, 180]: 0 = +x, counter-clockwise positive.
    pub fn heading_deg(&self) -> f64 {
        self.heading_deg
    }

    /// Gripper centre in metres: `gripper_offset_m` ahead of the robot centre along the heading.
    pub fn gripper_centre(&self) -> Vec2 {
        self.robot + unit_from_deg(self.heading_deg) * self.params.gripper_offset_m
    }

    /// Object centre in metres.
    pub fn object(&self) -> Vec2 {
        self.object
    }

    /// Green location centre in metres (also the wall's centre).
    pub fn green(&self) -> Vec2 {
        self.layout.green
    }

    /// Red button centre in metres.
    pub fn button(&self) -> Vec2 {
        self.layout.button
    }

    /// Whether the gripper holds the object.
    pub fn holding(&self) -> bool {
        self.holding
    }

    /// Whether the button has been pressed; once pressed it stays pressed.
    pub fn button_pressed(&self) -> bool {
        self.button_pressed
    }

    /// Whether the wall stands.
    pub fn wall_there(&self) -> bool {
        self.wall_there
    }

    /// The parameters the world was built with.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }

    /// The starting layout the world was built with.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Whether a disc of `radius_m` may move from `from` to `to`: it stays in the arena and, while
    /// the wall stands, neither overlaps the wall ring nor ends on the other side of it. The side
    /// test makes the per-step check safe against jumping across the ring, whatever the step length.
    fn fits(&self, from: Vec2, to: Vec2, radius_m: f64) -> bool {
        let p = &self.params;
        if !p.disc_inside_arena(to, radius_m) {
            return false;
        }
        if !self.wall_there {
            return true;
        }
        let green = self.layout.green;
        let inside = |point: Vec2| point.distance(green) < p.wall_radius_m;
        !p.overlaps_wall(green, to, radius_m) && inside(from) == inside(to)
    }
}

fn flag(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

fn positive(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::NotPositive { field, value })
    }
}

fn finite(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SimError::NotFinite { field, value })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SimError::NotNonNegative { field, value })
    }
}

fn fraction(field: &'static str, value: f64) -> Result<(), SimError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(SimError::NotFraction { field, value })
    }
}

fn validate_faults(f: &Faults) -> Result<(), SimError> {
    non_negative("faults.distance_noise_m", f.distance_noise_m)?;
    non_negative("faults.orientation_noise_deg", f.orientation_noise_deg)?;
    fraction("faults.dropout_probability", f.dropout_probability)?;
    fraction("faults.slip", f.slip)?;
    positive("faults.left_wheel_scale", f.left_wheel_scale)?;
    positive("faults.right_wheel_scale", f.right_wheel_scale)?;
    fraction("faults.knock_probability", f.knock_probability)?;
    non_negative("faults.knock_distance_m", f.knock_distance_m)?;
    fraction("faults.move_object_probability", f.move_object_probability)?;
    fraction("faults.push_probability", f.push_probability)?;
    non_negative("faults.push_distance_m", f.push_distance_m)?;
    fraction("faults.close_wall_probability", f.close_wall_probability)?;
    Ok(())
}

fn validate_params(p: &WorldParams) -> Result<(), SimError> {
    positive("dt_s", p.dt_s)?;
    positive("forward_speed_m_s", p.forward_speed_m_s)?;
    positive("turn_speed_deg_s", p.turn_speed_deg_s)?;
    positive("robot_radius_m", p.robot_radius_m)?;
    positive("gripper_offset_m", p.gripper_offset_m)?;
    positive("gripper_sensor_radius_m", p.gripper_sensor_radius_m)?;
    positive("object_radius_m", p.object_radius_m)?;
    positive("button_radius_m", p.button_radius_m)?;
    positive("green_radius_m", p.green_radius_m)?;
    positive("wall_radius_m", p.wall_radius_m)?;
    positive("wall_thickness_m", p.wall_thickness_m)?;
    positive("arena_m.x", p.arena_m.x)?;
    positive("arena_m.y", p.arena_m.y)?;
    if p.wall_thickness_m >= 2.0 * p.wall_radius_m {
        return Err(SimError::WallTooThick {
            thickness_m: p.wall_thickness_m,
            radius_m: p.wall_radius_m,
        });
    }
    validate_faults(&p.faults)
}

fn validate_layout(p: &WorldParams, l: &Layout) -> Result<(), SimError> {
    let points = [
        ("robot.x", "robot.y", l.robot),
        ("object.x", "object.y", l.object),
        ("green.x", "green.y", l.green),
        ("button.x", "button.y", l.button),
    ];
    for (field_x, field_y, point) in points {
        finite(field_x, point.x)?;
        finite(field_y, point.y)?;
    }
    finite("heading_deg", l.heading_deg)?;
    if !p.disc_inside_arena(l.robot, p.robot_radius_m) {
        return Err(SimError::OutsideArena {
            field: "robot",
            position: l.robot,
        });
    }
    if !p.disc_inside_arena(l.object, p.object_radius_m) {
        return Err(SimError::OutsideArena {
            field: "object",
            position: l.object,
        });
    }
    if !p.disc_inside_arena(l.green, 0.0) {
        return Err(SimError::OutsideArena {
            field: "green",
            position: l.green,
        });
    }
    if !p.disc_inside_arena(l.button, 0.0) {
        return Err(SimError::OutsideArena {
            field: "button",
            position: l.button,
        });
    }
    if !l.wall_open {
        if p.overlaps_wall(l.green, l.robot, p.robot_radius_m) {
            return Err(SimError::RobotOverlapsWall { position: l.robot });
        }
        let inside_or_on = l.object.distance(l.green) < p.wall_outer_radius_m() + p.object_radius_m;
        if inside_or_on {
            return Err(SimError::ObjectInsideWall { position: l.object });
        }
    }
    Ok(())
}
