//! Behaviour of the world under hand-picked commands: kinematics, sign conventions, gripping, the button and the wall.

use qcm_sim::math::Vec2;
use qcm_sim::{Layout, Observation, SimError, WheelCommand, World, WorldParams};

const EPS: f64 = 1e-9;

/// The experiment's arrangement: the robot left of centre facing +x, the object above it,
/// the walled green location on the right and the button below.
fn layout() -> Layout {
    Layout {
        robot: Vec2::new(0.5, 1.0),
        heading_deg: 0.0,
        object: Vec2::new(1.0, 1.6),
        green: Vec2::new(2.3, 1.0),
        button: Vec2::new(1.5, 0.3),
        wall_open: false,
    }
}

fn world(layout: Layout) -> World {
    match World::new(WorldParams::default(), layout) {
        Ok(world) => world,
        Err(err) => panic!("test layout rejected: {err}"),
    }
}

fn run(world: &mut World, cmd: WheelCommand, n_steps: usize) {
    for _ in 0..n_steps {
        world.step(cmd);
    }
}

fn step_m() -> f64 {
    let p = WorldParams::default();
    p.forward_speed_m_s * p.dt_s
}

#[test]
fn forward_step_moves_forward_speed_times_dt_along_heading() {
    let mut w = world(Layout {
        heading_deg: 30.0,
        ..layout()
    });
    w.step(WheelCommand::FORWARD);
    let moved = w.robot() - layout().robot;
    assert!((moved.length() - 0.25 / 60.0).abs() < 1e-15);
    assert!((moved.y.atan2(moved.x).to_degrees() - 30.0).abs() < EPS);
    assert_eq!(w.heading_deg(), 30.0);
    assert_eq!(w.step_count(), 1);
}

#[test]
fn wheel_commands_scale_and_clamp() {
    let mut half = world(layout());
    half.step(WheelCommand::new(0.5, 0.5));
    assert!((half.robot().x - 0.5 - step_m() / 2.0).abs() < 1e-15);

    let mut over = world(layout());
    let mut full = world(layout());
    over.step(WheelCommand::new(3.0, 7.0));
    full.step(WheelCommand::FORWARD);
    assert_eq!(over.robot(), full.robot());

    let mut nan = world(layout());
    nan.step(WheelCommand::new(f64::NAN, f64::INFINITY));
    assert_eq!(nan.robot(), layout().robot);
    assert_eq!(nan.heading_deg(), 0.0);
}

#[test]
fn turning_in_place_keeps_position_and_turns_left_counter_clockwise() {
    let mut w = world(layout());
    run(&mut w, WheelCommand::TURN_LEFT, 60);
    assert_eq!(w.robot(), layout().robot);
    assert!((w.heading_deg() - 90.0).abs() < EPS);
    run(&mut w, WheelCommand::TURN_RIGHT, 120);
    assert_eq!(w.robot(), layout().robot);
    assert!((w.heading_deg() + 90.0).abs() < EPS);
}

#[test]
fn heading_wraps_into_half_open_interval() {
    let mut w = world(Layout {
        heading_deg: 179.5,
        ..layout()
    });
    w.step(WheelCommand::TURN_LEFT);
    assert!((w.heading_deg() + 179.0).abs() < EPS);
    let w = world(Layout {
        heading_deg: -180.0,
        ..layout()
    });
    assert_eq!(w.heading_deg(), 180.0);
}

#[test]
fn entity_to_the_left_has_positive_orientation_and_turning_left_decreases_it() {
    // The object at (1.0, 1.6) is ahead and to the left of the robot at (0.5, 1.0) facing +x.
    let mut w = world(layout());
    let start = w.observe();
    assert!((start.or_obj - 0.6_f64.atan2(0.5).to_degrees()).abs() < EPS);
    assert!(
        start.or_red < 0.0,
        "the button is to the right: {}",
        start.or_red
    );
    assert!(
        start.or_green.abs() < EPS,
        "the green location is straight ahead"
    );

    w.step(WheelCommand::TURN_LEFT);
    let after_left = w.observe();
    assert!((start.or_obj - after_left.or_obj - 1.5).abs() < EPS);
    assert!((after_left.or_green + 1.5).abs() < EPS);

    w.step(WheelCommand::TURN_RIGHT);
    w.step(WheelCommand::TURN_RIGHT);
    assert!(w.observe().or_obj > start.or_obj);
    assert_eq!(w.observe().dist_obj, start.dist_obj);
}

#[test]
fn entity_behind_is_at_180_not_minus_180() {
    let w = world(Layout {
        robot: Vec2::new(1.5, 1.0),
        heading_deg: 0.0,
        object: Vec2::new(1.0, 1.0),
        ..layout()
    });
    assert_eq!(w.observe().or_obj, 180.0);
}

#[test]
fn grip_reflex_fires_when_the_object_enters_the_sensor() {
    // Facing the object 0.5 m ahead: the gripper (0.2 m ahead) reaches the sensor radius (0.05) after 0.25 m.
    let mut w = world(Layout {
        object: Vec2::new(1.0, 1.0),
        ..layout()
    });
    let mut n_steps = 0;
    while !w.holding() && n_steps < 200 {
        assert!(w.object().distance(w.gripper_centre()) > 0.05 - EPS);
        w.step(WheelCommand::FORWARD);
        n_steps += 1;
    }
    assert!(w.holding());
    assert!((n_steps as f64 * step_m() - 0.25).abs() <= step_m());
    assert_eq!(w.object(), w.gripper_centre());
    assert_eq!(w.observe().holding, 1.0);
}

#[test]
fn held_object_follows_the_gripper() {
    let mut w = world(Layout {
        object: Vec2::new(1.0, 1.0),
        ..layout()
    });
    run(&mut w, WheelCommand::FORWARD, 80);
    assert!(w.holding());
    for cmd in [
        WheelCommand::TURN_LEFT,
        WheelCommand::new(0.2, 1.0),
        WheelCommand::new(-1.0, -0.5),
    ] {
        run(&mut w, cmd, 40);
        assert!(w.holding());
        assert_eq!(w.object(), w.gripper_centre());
        let obs = w.observe();
        assert!((obs.dist_obj - 0.2).abs() < EPS);
        assert!(obs.or_obj.abs() < EPS);
    }
}

#[test]
fn object_not_held_is_not_pushed() {
    // The object starts under the robot body, out of the gripper's reach: driving carries the body over it.
    let mut w = world(Layout {
        object: Vec2::new(0.5, 1.08),
        ..layout()
    });
    run(&mut w, WheelCommand::FORWARD, 30);
    assert!(!w.holding());
    assert_eq!(w.object(), Vec2::new(0.5, 1.08));
}

#[test]
fn pressing_the_button_removes_the_wall_and_latches() {
    // Face the button from 0.5 m away; the gripper reaches its radius (0.06) after 0.24 m.
    let mut w = world(Layout {
        robot: Vec2::new(1.0, 0.3),
        ..layout()
    });
    assert!(w.wall_there());
    run(&mut w, WheelCommand::FORWARD, 56);
    assert!(!w.button_pressed());
    run(&mut w, WheelCommand::FORWARD, 4);
    assert!(w.button_pressed());
    assert!(!w.wall_there());
    run(&mut w, WheelCommand::new(-1.0, -1.0), 120);
    let obs = w.observe();
    assert_eq!((obs.red_pressed, obs.wall_there), (1.0, 0.0));
}

#[test]
fn wall_stops_the_robot_from_outside_but_keeps_rotation() {
    let p = WorldParams::default();
    let mut w = world(layout());
    run(&mut w, WheelCommand::FORWARD, 600);
    let dist_m = w.robot().distance(w.green());
    let stop_m = p.wall_outer_radius_m() + p.robot_radius_m;
    assert!(
        dist_m >= stop_m && dist_m < stop_m + step_m(),
        "stopped at {dist_m}"
    );
    let stuck = w.robot();
    w.step(WheelCommand::new(0.5, 1.0));
    assert_eq!(w.robot(), stuck, "translation into the wall is cancelled");
    assert!(w.heading_deg() > 0.0, "rotation still applies");
}

#[test]
fn wall_keeps_the_robot_in_from_inside() {
    let p = WorldParams::default();
    let mut w = world(Layout {
        robot: Vec2::new(2.3, 1.0),
        ..layout()
    });
    run(&mut w, WheelCommand::FORWARD, 600);
    let dist_m = w.robot().distance(w.green());
    let stop_m = p.wall_inner_radius_m() - p.robot_radius_m;
    assert!(
        dist_m <= stop_m && dist_m > stop_m - step_m(),
        "stopped at {dist_m}"
    );
}

#[test]
fn long_steps_cannot_jump_the_wall() {
    // At 1 s per step the robot moves 0.25 m, more than the 0.22 m band in which its body overlaps
    // the ring; the side test still stops it.
    let params = WorldParams {
        dt_s: 1.0,
        ..WorldParams::default()
    };
    let Ok(mut w) = World::new(params, layout()) else {
        panic!("long steps are valid");
    };
    run(&mut w, WheelCommand::FORWARD, 20);
    assert!(w.robot().distance(w.green()) > params.wall_outer_radius_m() + params.robot_radius_m);
}

#[test]
fn open_wall_lets_the_robot_through() {
    let mut w = world(Layout {
        wall_open: true,
        ..layout()
    });
    assert!(!w.wall_there() && !w.button_pressed());
    run(&mut w, WheelCommand::FORWARD, 400);
    assert!(w.robot().x > 2.0);
    assert_eq!(w.observe().wall_there, 0.0);
}

#[test]
fn robot_stays_in_the_arena() {
    let mut w = world(Layout {
        heading_deg: 180.0,
        ..layout()
    });
    run(&mut w, WheelCommand::FORWARD, 600);
    assert!(w.robot().x >= 0.1 && w.robot().x < 0.1 + step_m());
}

#[test]
fn object_is_dropped_at_the_wall_and_regripped_only_after_leaving_the_sensor() {
    let p = WorldParams::default();
    // Grip the object 0.5 m ahead, then carry it toward the walled green location.
    let mut w = world(Layout {
        object: Vec2::new(1.0, 1.0),
        ..layout()
    });
    let mut last_held = w.object();
    let mut n_steps = 0;
    while n_steps < 600 && (w.holding() || n_steps < 80) {
        w.step(WheelCommand::FORWARD);
        if w.holding() {
            last_held = w.object();
        }
        n_steps += 1;
    }
    assert!(!w.holding(), "the object was dropped");
    assert_eq!(w.object(), last_held, "dropped where it last fitted");
    let dist_m = w.object().distance(w.green());
    assert!(dist_m >= p.wall_outer_radius_m() + p.object_radius_m);
    assert!(dist_m < p.wall_outer_radius_m() + p.object_radius_m + step_m());

    // The robot itself keeps driving until its body reaches the wall, leaving the object behind.
    let robot_at_drop = w.robot();
    run(&mut w, WheelCommand::FORWARD, 60);
    assert!(w.robot().x > robot_at_drop.x + 0.1);
    assert_eq!(w.object(), last_held);
    assert!(!w.holding());

    // Backing up brings the gripper back over the object, which has left the sensor: it is gripped again.
    run(&mut w, WheelCommand::new(-1.0, -1.0), 60);
    assert!(w.holding());
}

#[test]
fn dropped_object_is_not_regripped_while_still_in_the_sensor() {
    let mut w = world(Layout {
        object: Vec2::new(1.0, 1.0),
        ..layout()
    });
    while w.step_count() < 600 && (w.holding() || w.step_count() < 80) {
        w.step(WheelCommand::FORWARD);
    }
    assert!(!w.holding());
    // Back off by less than the sensor radius: the object never leaves the sensor.
    run(&mut w, WheelCommand::new(-1.0, -1.0), 1);
    assert!(!w.holding());
}

/// A fixed pseudo-random command sequence (a 64-bit LCG), so both runs see the same inputs.
fn commands(n_steps: usize) -> Vec<WheelCommand> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.4 - 1.2
    };
    (0..n_steps)
        .map(|_| WheelCommand::new(next(), next()))
        .collect()
}

fn trace(cmds: &[WheelCommand]) -> Vec<Vec<u64>> {
    let mut w = world(layout());
    cmds.iter()
        .map(|&cmd| {
            w.step(cmd);
            w.observe().values().iter().map(|v| v.to_bits()).collect()
        })
        .collect()
}

#[test]
fn same_commands_give_bit_identical_observations() {
    let cmds = commands(5_000);
    let first = trace(&cmds);
    assert_eq!(first, trace(&cmds));
    assert_ne!(first[0], first[4_999], "the world actually moved");
}

#[test]
fn observation_names_are_fixed_and_looked_up_by_name() {
    // Every field a value of its own, so a name paired with another field's value shows.
    let distinct = Observation {
        dist_red: 1.0,
        or_red: 2.0,
        dist_obj: 3.0,
        or_obj: 4.0,
        dist_green: 5.0,
        or_green: 6.0,
        dist_obj_green: 7.0,
        holding: 8.0,
        red_pressed: 9.0,
        wall_there: 10.0,
        bumper: 11.0,
    };
    let expected = [
        ("dist_red", 1.0),
        ("or_red", 2.0),
        ("dist_obj", 3.0),
        ("or_obj", 4.0),
        ("dist_green", 5.0),
        ("or_green", 6.0),
        ("dist_obj_green", 7.0),
        ("holding", 8.0),
        ("red_pressed", 9.0),
        ("wall_there", 10.0),
        ("bumper", 11.0),
    ];
    assert_eq!(distinct.iter().collect::<Vec<_>>(), expected);
    for (name, value) in expected {
        assert_eq!(distinct.get(name), Some(value), "{name}");
    }
    assert_eq!(
        Observation::NAMES.to_vec(),
        expected.map(|(name, _)| name).to_vec()
    );
    let obs = world(layout()).observe();
    assert_eq!(
        obs.get("dist_obj_green"),
        Some(Vec2::new(1.0, 1.6).distance(Vec2::new(2.3, 1.0)))
    );
    assert_eq!(obs.get("wall_there"), Some(1.0));
    assert_eq!(obs.get("holding"), Some(0.0));
    assert_eq!(obs.get("dist_blue"), None);
}

#[test]
fn bad_params_are_typed_errors_naming_the_field() {
    let base = WorldParams::default();
    let cases: Vec<(WorldParams, SimError)> = vec![
        (
            WorldParams { dt_s: 0.0, ..base },
            SimError::NotPositive {
                field: "dt_s",
                value: 0.0,
            },
        ),
        (
            WorldParams {
                forward_speed_m_s: -0.25,
                ..base
            },
            SimError::NotPositive {
                field: "forward_speed_m_s",
                value: -0.25,
            },
        ),
        (
            WorldParams {
                turn_speed_deg_s: f64::INFINITY,
                ..base
            },
            SimError::NotPositive {
                field: "turn_speed_deg_s",
                value: f64::INFINITY,
            },
        ),
        (
            WorldParams {
                arena_m: Vec2::new(3.0, -2.0),
                ..base
            },
            SimError::NotPositive {
                field: "arena_m.y",
                value: -2.0,
            },
        ),
        (
            WorldParams {
                wall_thickness_m: 0.6,
                ..base
            },
            SimError::WallTooThick {
                thickness_m: 0.6,
                radius_m: 0.3,
            },
        ),
    ];
    for (params, expected) in cases {
        assert_eq!(World::new(params, layout()).err(), Some(expected));
    }
    let nan = World::new(
        WorldParams {
            robot_radius_m: f64::NAN,
            ..base
        },
        layout(),
    );
    assert!(matches!(
        nan,
        Err(SimError::NotPositive {
            field: "robot_radius_m",
            ..
        })
    ));
}

#[test]
fn bad_layouts_are_typed_errors() {
    let cases: Vec<(Layout, SimError)> = vec![
        (
            Layout {
                robot: Vec2::new(0.05, 1.0),
                ..layout()
            },
            SimError::OutsideArena {
                field: "robot",
                position: Vec2::new(0.05, 1.0),
            },
        ),
        (
            Layout {
                button: Vec2::new(3.5, 1.0),
                ..layout()
            },
            SimError::OutsideArena {
                field: "button",
                position: Vec2::new(3.5, 1.0),
            },
        ),
        (
            Layout {
                robot: Vec2::new(2.0, 1.0),
                ..layout()
            },
            SimError::RobotOverlapsWall {
                position: Vec2::new(2.0, 1.0),
            },
        ),
        (
            Layout {
                object: Vec2::new(2.4, 1.0),
                ..layout()
            },
            SimError::ObjectInsideWall {
                position: Vec2::new(2.4, 1.0),
            },
        ),
        (
            Layout {
                heading_deg: f64::NAN,
                ..layout()
            },
            SimError::NotFinite {
                field: "heading_deg",
                value: f64::NAN,
            },
        ),
    ];
    for (bad, expected) in cases {
        let got = World::new(WorldParams::default(), bad).err();
        // NaN != NaN, so compare the rendered messages.
        assert_eq!(got.map(|e| e.to_string()), Some(expected.to_string()));
    }
    // With the wall open from the start, positions on or inside the ring are fine.
    let open = Layout {
        robot: Vec2::new(2.0, 1.0),
        object: Vec2::new(2.4, 1.0),
        wall_open: true,
        ..layout()
    };
    assert!(World::new(WorldParams::default(), open).is_ok());
}

#[test]
fn error_messages_are_lowercase_without_trailing_period() {
    let messages = [
        SimError::NotPositive {
            field: "dt_s",
            value: 0.0,
        }
        .to_string(),
        SimError::ObjectInsideWall {
            position: Vec2::new(2.4, 1.0),
        }
        .to_string(),
    ];
    assert_eq!(messages[0], "dt_s must be positive and finite, got 0");
    assert_eq!(
        messages[1],
        "object at (2.4, 1) starts inside the closed wall"
    );
}

#[test]
fn params_and_layout_read_from_ron_with_defaults_and_no_unknown_fields() {
    let params: WorldParams = match ron::from_str("(forward_speed_m_s: 0.5, arena_m: (4.0, 2.5))") {
        Ok(p) => p,
        Err(err) => panic!("{err}"),
    };
    assert_eq!(
        params,
        WorldParams {
            forward_speed_m_s: 0.5,
            arena_m: Vec2::new(4.0, 2.5),
            ..WorldParams::default()
        }
    );
    assert!(ron::from_str::<WorldParams>("(forward_speed: 0.5)").is_err());

    let text = "(robot: (0.5, 1.0), heading_deg: 0.0, object: (1.0, 1.6), green: (2.3, 1.0), button: (1.5, 0.3))";
    let read: Layout = match ron::from_str(text) {
        Ok(l) => l,
        Err(err) => panic!("{err}"),
    };
    assert_eq!(read, layout());
    assert!(ron::from_str::<Layout>("(robot: (0.5, 1.0), heading_deg: 0.0)").is_err());
}

#[test]
fn the_bumper_touches_when_the_wall_stops_the_next_step_ahead() {
    let mut w = world(layout());
    assert_eq!(w.observe().bumper, 0.0);
    run(&mut w, WheelCommand::FORWARD, 600);
    assert_eq!(w.observe().bumper, 1.0, "driven up against the wall");
    // Turned away from the wall, the way ahead is free again.
    run(&mut w, WheelCommand::TURN_LEFT, 120);
    assert_eq!(w.observe().bumper, 0.0);
}
