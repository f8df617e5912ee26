//! Property tests: whatever the commands and the faults, the robot and the object stay in the
//! arena and out of the standing wall, and every observed and sensed value is in its range.

use proptest::prelude::*;
use qcm_sim::math::Vec2;
use qcm_sim::{Faults, Layout, WheelCommand, World, WorldParams};

const TOL: f64 = 1e-9;

fn layout(robot: Vec2, heading_deg: f64) -> Layout {
    Layout {
        robot,
        heading_deg,
        object: Vec2::new(1.2, 1.0),
        green: Vec2::new(2.3, 1.0),
        button: Vec2::new(1.5, 0.3),
        wall_open: false,
    }
}

/// Commands held for a random number of steps, so runs reach the walls and the arena edges.
fn held_commands() -> impl Strategy<Value = Vec<(f64, f64, usize)>> {
    prop::collection::vec((-1.5..1.5f64, -1.5..1.5f64, 1..120usize), 1..40)
}

/// Random faults, each within the range a scenario might use and beyond.
fn faults() -> impl Strategy<Value = Faults> {
    (
        any::<u64>(),
        (0.0..0.05f64, 0.0..10.0f64, 0.0..0.3f64),
        (0.0..0.5f64, 0.7..1.3f64, 0.7..1.3f64),
        (0.0..0.05f64, 0.0..0.05f64, 0.0..0.05f64, 0.0..0.05f64),
        0.0..0.5f64,
    )
        .prop_map(
            |(seed, sensing, actuation, chances, push_distance_m)| Faults {
                seed,
                distance_noise_m: sensing.0,
                orientation_noise_deg: sensing.1,
                dropout_probability: sensing.2,
                slip: actuation.0,
                left_wheel_scale: actuation.1,
                right_wheel_scale: actuation.2,
                knock_probability: chances.0,
                move_object_probability: chances.1,
                push_probability: chances.2,
                close_wall_probability: chances.3,
                push_distance_m,
                ..Faults::default()
            },
        )
}

/// Runs the held commands and checks the invariants after every step.
fn check_run(mut w: World, cmds: Vec<(f64, f64, usize)>) -> Result<(), TestCaseError> {
    let p = *w.params();
    for (left, right, n_steps) in cmds {
        for _ in 0..n_steps {
            w.step(WheelCommand::new(left, right));
            let robot = w.robot();
            prop_assert!(
                robot.x >= p.robot_radius_m - TOL
                    && robot.x <= p.arena_m.x - p.robot_radius_m + TOL
            );
            prop_assert!(
                robot.y >= p.robot_radius_m - TOL
                    && robot.y <= p.arena_m.y - p.robot_radius_m + TOL
            );
            prop_assert!(w.heading_deg() > -180.0 && w.heading_deg() <= 180.0);
            let obj = w.object();
            prop_assert!(
                obj.x >= p.object_radius_m - TOL && obj.x <= p.arena_m.x - p.object_radius_m + TOL
            );
            prop_assert!(
                obj.y >= p.object_radius_m - TOL && obj.y <= p.arena_m.y - p.object_radius_m + TOL
            );
            if w.wall_there() {
                let robot_gap = (robot.distance(w.green()) - p.wall_radius_m).abs();
                prop_assert!(robot_gap >= p.wall_thickness_m / 2.0 + p.robot_radius_m - TOL);
                let obj_gap = (obj.distance(w.green()) - p.wall_radius_m).abs();
                prop_assert!(obj_gap >= p.wall_thickness_m / 2.0 + p.object_radius_m - TOL);
            }
            let obs = w.observe();
            for (name, value) in obs.iter() {
                prop_assert!(value.is_finite(), "{} is {}", name, value);
            }
            for or in [obs.or_red, obs.or_obj, obs.or_green] {
                prop_assert!(or > -180.0 && or <= 180.0);
            }
            // Without faults the sensed values are the observation (tested in `faults.rs`).
            if p.faults == Faults::default() {
                continue;
            }
            for (name, value) in w.sense().iter() {
                let Some(value) = value else { continue };
                prop_assert!(value.is_finite(), "sensed {} is {}", name, value);
                if name.starts_with("dist_") {
                    prop_assert!(value >= 0.0, "sensed {} is {}", name, value);
                } else if name.starts_with("or_") {
                    prop_assert!(
                        value > -180.0 && value <= 180.0,
                        "sensed {} is {}",
                        name,
                        value
                    );
                } else {
                    prop_assert_eq!(Some(value), obs.get(name), "the flag {} is exact", name);
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn robot_stays_in_arena_and_out_of_the_standing_wall(
        start in (0.1..1.7f64, 0.1..1.9f64),
        heading_deg in -400.0..400.0f64,
        cmds in held_commands(),
    ) {
        let Ok(w) = World::new(WorldParams::default(), layout(Vec2::new(start.0, start.1), heading_deg)) else {
            return Err(TestCaseError::reject("start overlaps the wall or leaves the arena"));
        };
        check_run(w, cmds)?;
    }
}

proptest! {
    // Fewer and shorter runs: a step with faults derives random streams, which is slow in a
    // debug build; the perturbations carry the robot and the object about instead.
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn no_fault_breaks_the_invariants(
        start in (0.1..1.7f64, 0.1..1.9f64),
        heading_deg in -400.0..400.0f64,
        cmds in prop::collection::vec((-1.5..1.5f64, -1.5..1.5f64, 1..100usize), 1..20),
        faults in faults(),
    ) {
        let params = WorldParams { faults, ..WorldParams::default() };
        let Ok(w) = World::new(params, layout(Vec2::new(start.0, start.1), heading_deg)) else {
            return Err(TestCaseError::reject("start overlaps the wall or leaves the arena"));
        };
        check_run(w, cmds)?;
    }
}
