//! Property tests: whatever the commands, the robot stays in the arena and out of the standing wall.

use proptest::prelude::*;
use qcm_sim::math::Vec2;
use qcm_sim::{Layout, WheelCommand, World, WorldParams};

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

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn robot_stays_in_arena_and_out_of_the_standing_wall(
        start in (0.1..1.7f64, 0.1..1.9f64),
        heading_deg in -400.0..400.0f64,
        cmds in held_commands(),
    ) {
        let p = WorldParams::default();
        let Ok(mut w) = World::new(p, layout(Vec2::new(start.0, start.1), heading_deg)) else {
            return Err(TestCaseError::reject("start overlaps the wall or leaves the arena"));
        };
        for (left, right, n_steps) in cmds {
            for _ in 0..n_steps {
                w.step(WheelCommand::new(left, right));
                let robot = w.robot();
                prop_assert!(robot.x >= p.robot_radius_m - TOL && robot.x <= p.arena_m.x - p.robot_radius_m + TOL);
                prop_assert!(robot.y >= p.robot_radius_m - TOL && robot.y <= p.arena_m.y - p.robot_radius_m + TOL);
                prop_assert!(w.heading_deg() > -180.0 && w.heading_deg() <= 180.0);
                let obj = w.object();
                prop_assert!(obj.x >= p.object_radius_m - TOL && obj.x <= p.arena_m.x - p.object_radius_m + TOL);
                prop_assert!(obj.y >= p.object_radius_m - TOL && obj.y <= p.arena_m.y - p.object_radius_m + TOL);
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
            }
        }
    }
}
