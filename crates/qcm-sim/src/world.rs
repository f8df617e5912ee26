//! The world state and its fixed-step update: driving, wall collisions, gripping, carrying and the button.

use crate::error::SimError;
use crate::math::{Vec2, polar_from, unit_from_deg, wrap_deg};
use crate::observation::Observation;
use crate::params::{Layout, WheelCommand, WorldParams};

/// The simulated world: one robot, one object, the green location, the red button and the wall.
///
/// Build it with [`World::new`], advance it with [`World::step`], read it with [`World::observe`]
/// or the drawing accessors. The same parameters, layout and commands give the same states bit for bit.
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
    /// In order: the robot turns and drives (its translation is cancelled if its body would
    /// overlap or cross the standing wall, or leave the arena); a held object follows the gripper,
    /// or is dropped where it is if it would overlap or cross the wall or leave the arena; the button latches if
    /// the gripper centre is on it, which removes the wall from the next step on; the grip reflex
    /// fires if the object centre is within the gripper sensor.
    pub fn step(&mut self, cmd: WheelCommand) {
        let p = self.params;
        let cmd = cmd.clamped();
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

        let gripper = self.gripper_centre();
        if self.holding {
            if self.fits(self.object, gripper, p.object_radius_m) {
                self.object = gripper;
            } else {
                self.holding = false;
                self.regrip_blocked = true;
            }
        }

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

        self.step_count += 1;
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
    Ok(())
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
