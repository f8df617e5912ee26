//! A reference time for the pick-and-place task from the robot's speeds alone: turn in place to
//! face the red button, drive until the gripper reaches it, then the same for the object, then
//! for the green location. No planning, no corrections: what an ideal straight-line run costs.

use qcm_sim::World;
use qcm_sim::math::{Vec2, polar_from};

/// The turn-then-drive reference for one layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Control steps, rounded up.
    pub steps: u64,
    /// Seconds.
    pub seconds: f64,
}

/// The turn-then-drive reference of the pick-and-place task in `world` (at its start), bringing
/// the object to within `tolerance_m` of the green location. The button leg is skipped when the
/// wall is already open.
///
/// It is a reference, not a proof of optimality: it assumes each target is approached head-on,
/// which is what a robot that only drives straight or turns in place does at best, but a run that
/// reaches a target's edge at an angle can be a little shorter.
pub fn pick_and_place_reference(world: &World, tolerance_m: f64) -> Reference {
    let p = world.params();
    let mut pose = (world.robot(), world.heading_deg());
    let mut seconds = 0.0;
    let mut legs: Vec<(Vec2, f64)> = Vec::new();
    if world.wall_there() {
        legs.push((world.button(), p.gripper_offset_m + p.button_radius_m));
    }
    legs.push((
        world.object(),
        p.gripper_offset_m + p.gripper_sensor_radius_m,
    ));
    legs.push((world.green(), p.gripper_offset_m + tolerance_m));
    for (target, reach_m) in legs {
        let (dist, bearing) = polar_from(pose.0, pose.1, target);
        let drive_m = (dist - reach_m).max(0.0);
        seconds += bearing.abs() / p.turn_speed_deg_s + drive_m / p.forward_speed_m_s;
        let heading = pose.1 + bearing;
        let direction = (target - pose.0).normalize_or_zero();
        pose = (pose.0 + direction * drive_m, heading);
    }
    Reference {
        steps: (seconds / p.dt_s).ceil() as u64,
        seconds,
    }
}
