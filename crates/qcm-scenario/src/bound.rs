//! Reference times for the pick-and-place task from the robot's speeds alone: turn in place to
//! face the red button, drive until the gripper reaches it, then the same for the object, then
//! for the green location. No planning, no corrections: what an ideal run costs.
//!
//! [`pick_and_place_reference`] drives straight at every target, through the wall if it is in the
//! way; [`pick_and_place_lower_bound`] goes around the standing wall where it blocks the way to
//! the button.

use std::f64::consts::{FRAC_PI_2, TAU};

use qcm_sim::math::{Vec2, polar_from, unit_from_deg, wrap_deg};
use qcm_sim::{World, WorldParams};

use crate::layouts::segment_distance_m;

/// The goal's tolerance when it is the pick-and-place task that the references and bounds price:
/// one `ApproxGoal` bringing `dist_obj_green` to 0.
pub(crate) fn pick_and_place_tolerance(goal: &[crate::GoalSpec]) -> Option<f64> {
    match goal {
        [
            crate::GoalSpec::ApproxGoal {
                var,
                target,
                tolerance,
            },
        ] if var == "dist_obj_green" && *target == 0.0 => Some(*tolerance),
        _ => None,
    }
}

/// The turn-then-drive reference for one layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Control steps, rounded up.
    pub steps: u64,
    /// Seconds.
    pub seconds: f64,
}

/// Where the robot centre is and which way it faces, degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pose {
    at: Vec2,
    heading_deg: f64,
}

/// The start of the task in `world`.
fn start_pose(world: &World) -> Pose {
    Pose {
        at: world.robot(),
        heading_deg: world.heading_deg(),
    }
}

/// Seconds and steps (rounded up) of `seconds` in `params`' world.
fn reference(params: &WorldParams, seconds: f64) -> Reference {
    Reference {
        steps: (seconds / params.dt_s).ceil() as u64,
        seconds,
    }
}

/// A straight leg: turn in place to face `target`, then drive at it until the robot centre is
/// within `reach_m` of it. Returns the seconds it takes and the pose it ends in.
fn straight_leg(p: &WorldParams, pose: Pose, target: Vec2, reach_m: f64) -> (f64, Pose) {
    let (dist, bearing) = polar_from(pose.at, pose.heading_deg, target);
    let drive_m = (dist - reach_m).max(0.0);
    let seconds = bearing.abs() / p.turn_speed_deg_s + drive_m / p.forward_speed_m_s;
    let direction = (target - pose.at).normalize_or_zero();
    let end = Pose {
        at: pose.at + direction * drive_m,
        heading_deg: pose.heading_deg + bearing,
    };
    (seconds, end)
}

/// A straight leg that turns only until the line of travel meets the disc of `reach_m` around
/// the target (`asin(reach_m / d)` short of facing it, `d` its distance) and drives the distance
/// less the reach: no robot that turns in place and drives straight gets its centre into that
/// disc with less turning or less driving. It ends where [`straight_leg`] does, head-on at reach.
fn reaching_leg(p: &WorldParams, pose: Pose, target: Vec2, reach_m: f64) -> (f64, Pose) {
    let (dist_m, bearing_deg) = polar_from(pose.at, pose.heading_deg, target);
    let (_, end) = straight_leg(p, pose, target, reach_m);
    let spare_deg = (reach_m / dist_m).min(1.0).asin().to_degrees();
    let turn_deg = (bearing_deg.abs() - spare_deg).max(0.0);
    let drive_m = (dist_m - reach_m).max(0.0);
    (
        turn_deg / p.turn_speed_deg_s + drive_m / p.forward_speed_m_s,
        end,
    )
}

/// A leg to `target` (reached within `reach_m`) for a robot centre that may not enter the disc of
/// `radius_m` around `centre`: the straight leg where its segment is clear, else the cheaper of
/// the two ways around (see [`pick_and_place_lower_bound`] for the geometry). Returns the seconds
/// and the pose it ends in.
fn leg_around(
    p: &WorldParams,
    pose: Pose,
    target: Vec2,
    reach_m: f64,
    centre: Vec2,
    radius_m: f64,
) -> (f64, Pose) {
    let robot_m = pose.at.distance(centre);
    let target_m = target.distance(centre);
    // A smaller obstacle only shortens the way: keep the target's reach disc and the robot's
    // start outside it.
    let rho = radius_m.min(target_m - reach_m).min(robot_m);
    if rho.is_nan() || rho <= 0.0 || segment_distance_m(pose.at, target, centre) >= rho {
        return reaching_leg(p, pose, target, reach_m);
    }
    let tangent_robot_m = (robot_m * robot_m - rho * rho).max(0.0).sqrt();
    let tangent_target_m = (target_m * target_m - rho * rho).max(0.0).sqrt();
    // The angle at the centre between a point and its tangent point.
    let alpha_robot = (rho / robot_m).min(1.0).acos();
    let alpha_target = (rho / target_m).min(1.0).acos();
    let polar = |v: Vec2| v.y.atan2(v.x);
    let robot_polar = polar(pose.at - centre);
    let target_polar = polar(target - centre);
    let mut best: Option<(f64, Pose)> = None;
    // Counter-clockwise around the centre, then clockwise.
    for side in [1.0, -1.0] {
        let swept = (side * (target_polar - robot_polar)).rem_euclid(TAU);
        let arc = (swept - alpha_robot - alpha_target).max(0.0);
        // The tangent point is at polar angle robot_polar + side * alpha_robot; going round the
        // circle that way, its tangent direction is a right angle further on.
        let first = robot_polar + side * (alpha_robot + FRAC_PI_2);
        let last_deg = (first + side * arc).to_degrees();
        let turn_deg = wrap_deg(first.to_degrees() - pose.heading_deg).abs() + arc.to_degrees();
        let drive_m = tangent_robot_m + rho * arc + tangent_target_m - reach_m;
        let seconds = turn_deg / p.turn_speed_deg_s + drive_m / p.forward_speed_m_s;
        let end = Pose {
            at: target - unit_from_deg(last_deg) * reach_m,
            heading_deg: wrap_deg(last_deg),
        };
        if best.is_none_or(|(b, _)| seconds < b) {
            best = Some((seconds, end));
        }
    }
    best.unwrap_or_else(|| straight_leg(p, pose, target, reach_m))
}

/// The turn-then-drive reference of the pick-and-place task in `world` (at its start), bringing
/// the object to within `tolerance_m` of the green location. The button leg is skipped when the
/// wall is already open.
///
/// It is a reference, not a proof of optimality: it assumes each target is approached head-on,
/// which is what a robot that only drives straight or turns in place does at best, but a run that
/// reaches a target's edge at an angle can be a little shorter. It drives straight at the button
/// even where the wall stands in the way; [`pick_and_place_lower_bound`] goes around.
pub fn pick_and_place_reference(world: &World, tolerance_m: f64) -> Reference {
    let p = world.params();
    let mut pose = start_pose(world);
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
        let (leg_seconds, end) = straight_leg(p, pose, target, reach_m);
        seconds += leg_seconds;
        pose = end;
    }
    reference(p, seconds)
}

/// One leg of the task: where to, how near the robot centre must come, and whether the wall
/// still stands on the way.
#[derive(Debug, Clone, Copy)]
struct Leg {
    target: Vec2,
    reach_m: f64,
    wall: bool,
}

/// Seconds of the legs in order from the start of `world`.
fn legs_seconds(world: &World, legs: &[Leg]) -> f64 {
    let p = world.params();
    let wall_m = p.wall_outer_radius_m() + p.robot_radius_m;
    let mut pose = start_pose(world);
    let mut seconds = 0.0;
    for leg in legs {
        let (leg_seconds, end) = if pose.at.distance(leg.target) <= leg.reach_m {
            (0.0, pose)
        } else if leg.wall {
            leg_around(p, pose, leg.target, leg.reach_m, world.green(), wall_m)
        } else {
            reaching_leg(p, pose, leg.target, leg.reach_m)
        };
        seconds += leg_seconds;
        pose = end;
    }
    seconds
}

/// A lower bound on the time of the pick-and-place task in `world` (at its start), bringing the
/// object to within `tolerance_m` of the green location, for a robot that turns in place or
/// drives straight, as this one does, and that has to go around the standing wall.
///
/// **Targets.** A target counts as reached when the robot centre is within `gripper_offset_m`
/// plus the target's reach of it (`button_radius_m` for the red button,
/// `gripper_sensor_radius_m` for the object, `tolerance_m` for the green location): the gripper,
/// and a held object, are `gripper_offset_m` ahead of the centre, so no run gets them there
/// sooner, whichever way it approaches or swings them round.
///
/// **Orders.** While the wall stands the button comes first, then the object, then the green
/// location; but a run may grip the object on its way to the button (the grip reflex fires as
/// the gripper passes), so the order object, button (the wall still standing), green location
/// is priced too, and the cheaper order counts. With the wall open from the start, the legs are
/// the object and the green location.
///
/// **Legs.** Each costs its heading changes at `turn_speed_deg_s` plus its length at
/// `forward_speed_m_s`, from where the previous leg ended; a target already within reach costs
/// nothing.
///
/// - A straight leg (the way clear, or the wall gone): the robot must turn until its line of
///   travel meets the reach disc, `asin(reach / d)` short of facing a target `d` away, and drive
///   at least `d - reach`. It ends head-on at reach, as in [`pick_and_place_reference`].
/// - A leg while the wall stands, whose segment passes through the disc the robot centre cannot
///   enter: radius `rho = wall_outer_radius_m + robot_radius_m` around the green location. The
///   shortest way around is a tangent from the robot to the circle (length
///   `sqrt(d_r^2 - rho^2)`, `d_r` the robot's distance to the green location), an arc of the
///   circle (`rho * theta`) and the tangent from the circle to the target
///   (`sqrt(d_t^2 - rho^2)`), of which the last `reach` need not be driven. The arc's angle is
///   `theta = gamma - acos(rho / d_r) - acos(rho / d_t)`, with `gamma` the angle at the green
///   location from the robot to the target, the way round. A robot that cannot drive on an arc
///   goes round on a polygon outside it, longer than the arc and turning at least `theta`, so
///   the leg costs the turn to face the first tangent point, `theta` of turning, and that
///   length. Both ways round are priced and the cheaper counts; it ends facing along the last
///   tangent, at reach.
/// - `rho` is lowered, where needed, to `d_t` less the reach and to `d_r`, so that the robot
///   starts outside the disc and the target's reach disc stays clear of it: then the segment
///   from any point within reach to the target is clear, and no such point is nearer the robot,
///   around the disc, than the one on the last tangent. A smaller disc only shortens the way. In
///   the layouts of [`crate::random_layout`] it lowers `rho` by at most `button_radius_m`.
///
/// **What is proved.** Each leg on its own, from where the previous one is taken to end, is a
/// true bound on a straight way and the cost of the best way of its shape around the wall. The
/// chain takes every leg to end head-on at reach, where a run may end it elsewhere and save on
/// the next turn, so the sum is not a proof; over the 1000 layouts of `cargo xtask sweep`
/// (seed 1) no run was quicker.
///
/// ```
/// use qcm_scenario::{pick_and_place_lower_bound, pick_and_place_reference};
/// use qcm_sim::{Layout, World, WorldParams, math::Vec2};
///
/// // The canonical layout: the wall is not in the way, so the bound differs from the reference
/// // only by aiming at the edges of the reach discs, and by the order.
/// let layout = Layout {
///     robot: Vec2::new(0.4, 0.5),
///     heading_deg: 0.0,
///     object: Vec2::new(0.8, 1.8),
///     green: Vec2::new(2.3, 0.8),
///     button: Vec2::new(1.2, 1.6),
///     wall_open: false,
/// };
/// let world = World::new(WorldParams::default(), layout)?;
/// let bound = pick_and_place_lower_bound(&world, 0.02);
/// let reference = pick_and_place_reference(&world, 0.02);
/// assert!(bound.steps <= reference.steps && bound.steps > 600);
/// # Ok::<(), qcm_sim::SimError>(())
/// ```
pub fn pick_and_place_lower_bound(world: &World, tolerance_m: f64) -> Reference {
    let p = world.params();
    let button = |wall| Leg {
        target: world.button(),
        reach_m: p.gripper_offset_m + p.button_radius_m,
        wall,
    };
    let object = |wall| Leg {
        target: world.object(),
        reach_m: p.gripper_offset_m + p.gripper_sensor_radius_m,
        wall,
    };
    let green = Leg {
        target: world.green(),
        reach_m: p.gripper_offset_m + tolerance_m,
        wall: false,
    };
    let orders = if world.wall_there() {
        vec![
            vec![button(true), object(false), green],
            vec![object(true), button(true), green],
        ]
    } else {
        vec![vec![object(false), green]]
    };
    let seconds = orders
        .iter()
        .map(|legs| legs_seconds(world, legs))
        .fold(f64::INFINITY, f64::min);
    reference(p, seconds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use qcm_sim::Layout;

    fn world(
        robot: (f64, f64),
        heading_deg: f64,
        button: Vec2,
        object: Vec2,
        green: Vec2,
    ) -> World {
        let layout = Layout {
            robot: Vec2::new(robot.0, robot.1),
            heading_deg,
            object,
            green,
            button,
            wall_open: false,
        };
        World::new(WorldParams::default(), layout).expect("a valid layout")
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-9, "{a} != {b}");
    }

    /// Degrees of turning a reaching leg saves: the line of travel need only meet the reach disc.
    fn spare_deg(reach_m: f64, dist_m: f64) -> f64 {
        (reach_m / dist_m).asin().to_degrees()
    }

    #[test]
    fn straight_legs_where_the_wall_is_not_in_the_way() {
        // Straight ahead to the button (0.74 m to drive), a quarter turn left to the object
        // (0.75 m), a quarter turn right to the green location (0.78 m); each turn stops short
        // by the angle at which the line of travel meets the reach disc, 1 m away.
        let w = world(
            (0.5, 0.5),
            0.0,
            Vec2::new(1.5, 0.5),
            Vec2::new(1.24, 1.5),
            Vec2::new(2.24, 1.25),
        );
        let seconds = 0.74 / 0.25
            + (90.0 - spare_deg(0.25, 1.0)) / 90.0
            + 0.75 / 0.25
            + (90.0 - spare_deg(0.22, 1.0)) / 90.0
            + 0.78 / 0.25;
        let bound = pick_and_place_lower_bound(&w, 0.02);
        close(bound.seconds, seconds);
        assert_eq!(bound.steps, (seconds * 60.0).ceil() as u64);
        // The reference turns all the way: 90 degrees twice.
        let reference = pick_and_place_reference(&w, 0.02);
        close(
            reference.seconds,
            0.74 / 0.25 + 1.0 + 0.75 / 0.25 + 1.0 + 0.78 / 0.25,
        );
        assert_eq!(reference.steps, 665);
    }

    #[test]
    fn around_the_wall_when_it_stands_between_robot_and_button() {
        // Robot and button 0.8 m either side of the green location, on one line; the robot faces
        // 10 degrees to the right, so going round below (counter-clockwise about the green
        // location) turns least. The object lies within reach of the robot's start, so the
        // cheaper order grips it first, at no cost, then goes round to the button.
        let (d, rho, reach) = (0.8_f64, 0.31 + 0.10, 0.20 + 0.06);
        let green = Vec2::new(1.5, 1.0);
        let alpha = (rho / d).acos();
        // Face the tangent point: the angle at the robot between the centre and the tangent
        // point is 90 degrees less alpha, below the line.
        let first_deg = -(90.0 - alpha.to_degrees());
        let arc = std::f64::consts::PI - 2.0 * alpha;
        let tangent = (d * d - rho * rho).sqrt();
        let around = ((first_deg + 10.0).abs() + arc.to_degrees()) / 90.0
            + (2.0 * tangent + rho * arc - reach) / 0.25;
        // The robot ends facing up the last tangent (as steep as the first), at reach from the
        // button: 0.8 m - 0.26 m along the line back to the green location, nearly behind it.
        let last_deg = -first_deg;
        let button = green + Vec2::new(d, 0.0);
        let end = button - unit_from_deg(last_deg) * reach;
        let to_green = green - end;
        let turn_deg = 180.0 - last_deg - to_green.y.atan2(-to_green.x).to_degrees();
        let home = (turn_deg - spare_deg(0.22, to_green.length())) / 90.0
            + (to_green.length() - 0.22) / 0.25;
        let w = world(
            (green.x - d, green.y),
            -10.0,
            button,
            Vec2::new(green.x - d, green.y + 0.2),
            green,
        );
        let bound = pick_and_place_lower_bound(&w, 0.02);
        close(bound.seconds, around + home);
        assert_eq!(bound.steps, ((around + home) * 60.0).ceil() as u64);
    }

    #[test]
    fn the_leg_around_ends_at_reach_along_the_last_tangent() {
        let p = WorldParams::default();
        let green = Vec2::new(1.5, 1.0);
        let start = Pose {
            at: Vec2::new(0.5, 1.0),
            heading_deg: 10.0,
        };
        // Facing 10 degrees left, clockwise about the green location (over the top) is cheaper.
        let (_, end) = leg_around(&p, start, Vec2::new(2.5, 1.0), 0.26, green, 0.41);
        let last_deg = -(90.0 - (0.41_f64).acos().to_degrees());
        close(end.heading_deg, last_deg);
        let at = Vec2::new(2.5, 1.0) - unit_from_deg(last_deg) * 0.26;
        close(end.at.distance(at), 0.0);
    }

    #[test]
    fn a_target_within_reach_of_the_disc_lowers_the_disc() {
        // The button 0.5 m from the green location, so its reach disc (0.26 m) enters the
        // robot's 0.41 m disc: the bound goes around a 0.24 m disc instead.
        let p = WorldParams::default();
        let green = Vec2::new(1.5, 1.0);
        let start = Pose {
            at: Vec2::new(0.5, 1.0),
            heading_deg: 0.0,
        };
        let (lowered, _) = leg_around(&p, start, Vec2::new(2.0, 1.0), 0.26, green, 0.41);
        let (same, _) = leg_around(&p, start, Vec2::new(2.0, 1.0), 0.26, green, 0.24);
        close(lowered, same);
    }
}
