//! The world's faults: off by default and then bit for bit the world without them; seeded; sensor
//! noise and dropouts with the stated statistics; actuation error; each perturbation; bad values.

use qcm_sim::math::{Vec2, wrap_deg};
use qcm_sim::{Faults, Layout, Observation, Sensed, SimError, WheelCommand, World, WorldParams};

const EPS: f64 = 1e-9;

/// The experiment's arrangement, as in `world.rs`.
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

/// The object 0.5 m straight ahead: 80 steps forward grip it.
fn object_ahead() -> Layout {
    Layout {
        object: Vec2::new(1.0, 1.0),
        ..layout()
    }
}

fn world_with(faults: Faults, layout: Layout) -> World {
    let params = WorldParams {
        faults,
        ..WorldParams::default()
    };
    match World::new(params, layout) {
        Ok(world) => world,
        Err(err) => panic!("test world rejected: {err}"),
    }
}

fn run(world: &mut World, cmd: WheelCommand, n_steps: usize) {
    for _ in 0..n_steps {
        world.step(cmd);
    }
}

/// A fixed pseudo-random command sequence (a 64-bit LCG), as in `world.rs`.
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

/// Every fault on, moderately: what a run of the closed loop under faults might use.
fn all_faults(seed: u64) -> Faults {
    Faults {
        seed,
        distance_noise_m: 0.01,
        orientation_noise_deg: 2.0,
        dropout_probability: 0.05,
        slip: 0.1,
        left_wheel_scale: 0.98,
        right_wheel_scale: 1.01,
        knock_probability: 0.002,
        move_object_probability: 0.002,
        push_probability: 0.002,
        close_wall_probability: 0.002,
        ..Faults::default()
    }
}

/// The bits of everything a step leaves behind: the true state, the observation and the sensed values.
fn snapshot(world: &World) -> Vec<u64> {
    let mut bits = vec![
        world.robot().x.to_bits(),
        world.robot().y.to_bits(),
        world.heading_deg().to_bits(),
        world.object().x.to_bits(),
        world.object().y.to_bits(),
    ];
    bits.extend(world.observe().values().map(f64::to_bits));
    bits.extend(
        world
            .sense()
            .values()
            .map(|v| v.map_or(u64::MAX, f64::to_bits)),
    );
    bits
}

fn trace(mut world: World, cmds: &[WheelCommand]) -> Vec<Vec<u64>> {
    cmds.iter()
        .map(|&cmd| {
            world.step(cmd);
            snapshot(&world)
        })
        .collect()
}

/// Press the button, fetch the object and carry it off, then wander: every rule of the world acts.
fn scripted_commands() -> Vec<WheelCommand> {
    let script = [
        (WheelCommand::FORWARD, 60),
        (WheelCommand::new(-1.0, -1.0), 30),
        (WheelCommand::TURN_LEFT, 60),
        (WheelCommand::FORWARD, 100),
        (WheelCommand::TURN_RIGHT, 60),
        (WheelCommand::FORWARD, 400),
        (WheelCommand::new(0.3, 1.0), 200),
    ];
    let mut cmds: Vec<WheelCommand> = script
        .into_iter()
        .flat_map(|(cmd, n_steps)| std::iter::repeat_n(cmd, n_steps))
        .collect();
    cmds.extend(commands(6_000));
    cmds
}

fn scripted_layout() -> Layout {
    Layout {
        robot: Vec2::new(1.0, 0.3),
        object: Vec2::new(1.125, 0.9),
        ..layout()
    }
}

#[test]
fn faults_off_change_nothing_bit_for_bit() {
    let cmds = scripted_commands();
    let plain = World::new(WorldParams::default(), scripted_layout());
    let Ok(mut plain) = plain else {
        panic!("the scripted layout is valid");
    };
    // Faults at their defaults, whatever the seed, are the world without faults.
    let mut seeded = world_with(
        Faults {
            seed: 12_345,
            ..Faults::default()
        },
        scripted_layout(),
    );
    let mut n_held = 0;
    let mut obs_sum = 0.0;
    for &cmd in &cmds {
        plain.step(cmd);
        seeded.step(cmd);
        assert_eq!(snapshot(&plain), snapshot(&seeded));
        assert_eq!(seeded.sense(), Sensed::from(seeded.observe()));
        n_held += usize::from(plain.holding());
        obs_sum += plain.observe().values().iter().sum::<f64>();
    }
    // Pinned with the simulator as it was before it had faults (the same script and layout).
    assert_eq!(plain.robot().x.to_bits(), 0x4005_0e85_3c78_444c);
    assert_eq!(plain.robot().y.to_bits(), 0x3fe5_d6c4_649c_781c);
    assert_eq!(plain.heading_deg().to_bits(), 0x402e_853b_e2d1_3afe);
    assert_eq!(plain.object().x.to_bits(), 0x4006_99ad_98d5_a9ef);
    assert_eq!(plain.object().y.to_bits(), 0x3fe7_85ff_e084_3e68);
    assert_eq!(obs_sum.to_bits(), 0x4122_52e5_026f_81de);
    assert_eq!(n_held, 1_117);
    assert!(plain.button_pressed());
}

#[test]
fn same_seed_gives_the_same_run_and_another_seed_another() {
    let cmds = commands(3_000);
    let first = trace(world_with(all_faults(1), layout()), &cmds);
    assert_eq!(first, trace(world_with(all_faults(1), layout()), &cmds));
    let other = trace(world_with(all_faults(2), layout()), &cmds);
    assert_ne!(first[0], other[0], "the first step already differs");
    assert_ne!(first[2_999], other[2_999]);
}

#[test]
fn a_cloned_world_continues_the_same_way() {
    let cmds = commands(1_000);
    let mut world = world_with(all_faults(3), layout());
    for &cmd in &cmds[..500] {
        world.step(cmd);
    }
    let copy = world.clone();
    assert_eq!(copy, world);
    assert_eq!(trace(world, &cmds[500..]), trace(copy, &cmds[500..]));
}

#[test]
fn sensing_reads_once_per_step_and_never_changes_the_world() {
    let cmds = commands(2_000);
    let mut sensing = world_with(all_faults(4), layout());
    let mut blind = world_with(all_faults(4), layout());
    for &cmd in &cmds {
        let sensed = sensing.sense();
        assert_eq!(
            sensing.sense(),
            sensed,
            "the same step reads the same values"
        );
        sensing.step(cmd);
        blind.step(cmd);
        assert_eq!(sensing, blind);
    }
    // Sensor noise alone leaves the trajectory as it is without faults.
    let noisy = Faults {
        distance_noise_m: 0.05,
        orientation_noise_deg: 5.0,
        dropout_probability: 0.5,
        ..Faults::default()
    };
    let mut noisy = world_with(noisy, layout());
    let Ok(mut exact) = World::new(WorldParams::default(), layout()) else {
        panic!("the layout is valid");
    };
    for &cmd in &cmds {
        noisy.step(cmd);
        exact.step(cmd);
        assert_eq!(noisy.observe(), exact.observe());
    }
}

/// Mean and standard deviation of `samples`.
fn mean_std(samples: &[f64]) -> (f64, f64) {
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Sensor errors of a standing robot over `n_steps`: distances and orientations, from all variables of each kind.
fn sensor_errors(faults: Faults, n_steps: usize) -> (Vec<f64>, Vec<f64>) {
    let mut world = world_with(faults, layout());
    let (mut dist_err, mut or_err) = (Vec::new(), Vec::new());
    for _ in 0..n_steps {
        let truth = world.observe();
        let sensed = world.sense();
        for (name, value) in sensed.iter() {
            let (Some(value), Some(true_value)) = (value, truth.get(name)) else {
                panic!("{name} missing without dropouts");
            };
            if name.starts_with("dist_") {
                dist_err.push(value - true_value);
            } else if name.starts_with("or_") {
                or_err.push(wrap_deg(value - true_value));
            } else {
                assert_eq!(value, true_value, "{name} is a flag, never noisy");
            }
        }
        world.step(WheelCommand::STOP);
    }
    (dist_err, or_err)
}

#[test]
fn sensor_noise_has_mean_zero_and_the_stated_deviation() {
    // Tolerances of 5 standard errors: with n samples the mean's standard error is sigma/sqrt(n)
    // and the standard deviation's about sigma/sqrt(2n). A correct Gaussian misses them for
    // fewer than one seed in a million; the seed is fixed, so the test is deterministic. Every
    // distance of this layout is over 0.3 m, 30 sigma, so the clamp at 0 never acts.
    let (sigma_m, sigma_deg) = (0.01, 2.0);
    let faults = Faults {
        seed: 5,
        distance_noise_m: sigma_m,
        orientation_noise_deg: sigma_deg,
        ..Faults::default()
    };
    let (dist_err, or_err) = sensor_errors(faults, 3_000);
    for (errors, sigma) in [(dist_err, sigma_m), (or_err, sigma_deg)] {
        let n = errors.len() as f64;
        let (mean, std) = mean_std(&errors);
        assert!(
            mean.abs() < 5.0 * sigma / n.sqrt(),
            "mean {mean} of sigma {sigma}"
        );
        assert!(
            (std / sigma - 1.0).abs() < 5.0 / (2.0 * n).sqrt(),
            "std {std} of sigma {sigma}"
        );
    }
}

#[test]
fn one_kind_of_sensor_fault_does_not_shift_another() {
    let dist_only = Faults {
        seed: 6,
        distance_noise_m: 0.01,
        ..Faults::default()
    };
    let both = Faults {
        orientation_noise_deg: 3.0,
        ..dist_only
    };
    assert_eq!(sensor_errors(dist_only, 50).0, sensor_errors(both, 50).0);
    let (_, or_err) = sensor_errors(dist_only, 50);
    assert!(or_err.iter().all(|&e| e == 0.0));
    // Dropouts hide values but do not change the ones reported.
    let dropping = Faults {
        dropout_probability: 0.3,
        ..both
    };
    let (mut full, mut partial) = (world_with(both, layout()), world_with(dropping, layout()));
    let mut n_missing = 0;
    for _ in 0..50 {
        for (all, some) in full
            .sense()
            .values()
            .into_iter()
            .zip(partial.sense().values())
        {
            assert!(some.is_none() || some == all);
            n_missing += usize::from(some.is_none());
        }
        full.step(WheelCommand::STOP);
        partial.step(WheelCommand::STOP);
    }
    assert!(n_missing > 0);
}

#[test]
fn noisy_values_stay_in_their_ranges() {
    // The object right behind the robot, at 180 degrees: noise wraps it across the seam.
    let behind = Layout {
        robot: Vec2::new(1.5, 1.0),
        object: Vec2::new(1.0, 1.0),
        ..layout()
    };
    let faults = Faults {
        seed: 7,
        distance_noise_m: 1.0,
        orientation_noise_deg: 30.0,
        ..Faults::default()
    };
    let mut world = world_with(faults, behind);
    let (mut n_clamped, mut n_wrapped) = (0, 0);
    for _ in 0..500 {
        let sensed = world.sense();
        for (name, value) in sensed.iter() {
            let Some(value) = value else {
                panic!("{name} missing without dropouts");
            };
            if name.starts_with("dist_") {
                assert!(value >= 0.0, "{name} {value}");
                n_clamped += usize::from(value == 0.0);
            } else if name.starts_with("or_") {
                assert!(value > -180.0 && value <= 180.0, "{name} {value}");
                n_wrapped += usize::from(name == "or_obj" && value < 0.0);
            }
        }
        world.step(WheelCommand::STOP);
    }
    assert!(n_clamped > 0 && n_wrapped > 0, "{n_clamped} {n_wrapped}");
}

#[test]
fn dropped_variables_are_missing_at_the_stated_rate() {
    // 11 variables over 3000 steps: 33,000 draws, a rate's standard error sqrt(p(1-p)/n) is 0.0017
    // overall and 0.0055 per variable; the tolerance is 5 of them, as for the noise.
    let p = 0.1;
    let faults = Faults {
        seed: 8,
        dropout_probability: p,
        ..Faults::default()
    };
    let n_steps = 3_000;
    let mut world = world_with(faults, layout());
    let mut n_missing = [0usize; 11];
    for cmd in commands(n_steps) {
        let truth = world.observe().values();
        for (var_idx, value) in world.sense().values().into_iter().enumerate() {
            match value {
                None => n_missing[var_idx] += 1,
                Some(v) => assert_eq!(v.to_bits(), truth[var_idx].to_bits()),
            }
        }
        world.step(cmd);
    }
    let total: usize = n_missing.iter().sum();
    let n_draws = (n_steps * 11) as f64;
    let rate = total as f64 / n_draws;
    assert!(
        (rate - p).abs() < 5.0 * (p * (1.0 - p) / n_draws).sqrt(),
        "{rate}"
    );
    for (name, n) in Observation::NAMES.iter().zip(n_missing) {
        let rate = n as f64 / n_steps as f64;
        let tolerance = 5.0 * (p * (1.0 - p) / n_steps as f64).sqrt();
        assert!((rate - p).abs() < tolerance, "{name}: {rate}");
    }
}

#[test]
fn a_sensed_reading_is_read_by_name_and_filled_from_a_fallback() {
    let faults = Faults {
        seed: 9,
        dropout_probability: 0.5,
        ..Faults::default()
    };
    let mut world = world_with(faults, layout());
    // Step until some variable is missing.
    while world.sense().is_complete() {
        world.step(WheelCommand::STOP);
    }
    let truth = world.observe();
    let sensed = world.sense();
    // Each name read against the truth's field of that name, written out, not zipped.
    let fields = [
        ("dist_red", truth.dist_red),
        ("or_red", truth.or_red),
        ("dist_obj", truth.dist_obj),
        ("or_obj", truth.or_obj),
        ("dist_green", truth.dist_green),
        ("or_green", truth.or_green),
        ("dist_obj_green", truth.dist_obj_green),
        ("holding", truth.holding),
        ("red_pressed", truth.red_pressed),
        ("wall_there", truth.wall_there),
        ("bumper", truth.bumper),
    ];
    for (name, field) in fields {
        let value = sensed.get(name);
        assert!(value.is_none() || value == Some(field), "{name}");
    }
    assert!(fields.iter().any(|(name, _)| sensed.get(name).is_none()));
    for (name, value) in sensed.iter() {
        assert_eq!(sensed.get(name), value);
        assert!(value.is_none() || value == truth.get(name));
    }
    assert_eq!(sensed.get("dist_blue"), None);
    // Missing values come from the fallback, the others from the reading.
    let fallback = Observation {
        dist_red: -1.0,
        or_red: -1.0,
        dist_obj: -1.0,
        or_obj: -1.0,
        dist_green: -1.0,
        or_green: -1.0,
        dist_obj_green: -1.0,
        holding: -1.0,
        red_pressed: -1.0,
        wall_there: -1.0,
        bumper: -1.0,
    };
    let filled = sensed.or_from(&fallback);
    for (name, value) in filled.iter() {
        assert_eq!(value, sensed.get(name).unwrap_or(-1.0), "{name}");
    }
    assert_eq!(Sensed::from(truth).or_from(&fallback), truth);
    assert!(Sensed::from(truth).is_complete());
}

/// Heading and position after `n_steps` of `cmd` from the standard layout with these wheel scales.
fn drive_scaled(left: f64, right: f64, cmd: WheelCommand, n_steps: usize) -> World {
    let faults = Faults {
        left_wheel_scale: left,
        right_wheel_scale: right,
        ..Faults::default()
    };
    let mut world = world_with(faults, layout());
    run(&mut world, cmd, n_steps);
    world
}

#[test]
fn a_slow_wheel_curves_a_straight_drive_toward_it() {
    // A left wheel 10% slow turns at 90 * (1 - 0.9) / 2 = 4.5 deg/s: 9 degrees left in 2 s.
    let slow_left = drive_scaled(0.9, 1.0, WheelCommand::FORWARD, 120);
    assert!((slow_left.heading_deg() - 9.0).abs() < EPS);
    assert!(slow_left.robot().y > layout().robot.y + 0.01);
    let slow_right = drive_scaled(1.0, 0.9, WheelCommand::FORWARD, 120);
    assert!((slow_right.heading_deg() + 9.0).abs() < EPS);
    assert!(slow_right.robot().y < layout().robot.y - 0.01);
}

#[test]
fn scaled_wheels_make_turns_overshoot_or_undershoot() {
    let fast = drive_scaled(1.1, 1.1, WheelCommand::TURN_LEFT, 60);
    assert!((fast.heading_deg() - 99.0).abs() < EPS);
    let slow = drive_scaled(0.9, 0.9, WheelCommand::TURN_LEFT, 60);
    assert!((slow.heading_deg() - 81.0).abs() < EPS);
    assert_eq!(slow.robot(), layout().robot, "still in place");
}

#[test]
fn slip_shortens_the_distance_driven() {
    // Each wheel loses a fraction uniform in [0, 0.2], 0.1 on average: about 90% of the distance.
    // Over 240 steps the mean's standard error is 0.003, and the random heading wanders by about
    // a degree, which shortens the chord by far less; 0.02 leaves room for both.
    let faults = Faults {
        seed: 10,
        slip: 0.2,
        ..Faults::default()
    };
    let mut world = world_with(faults, layout());
    run(&mut world, WheelCommand::FORWARD, 240);
    let driven_m = world.robot().distance(layout().robot);
    let full_m = 240.0 * 0.25 / 60.0;
    assert!((driven_m / full_m - 0.9).abs() < 0.02, "{driven_m}");
}

#[test]
fn a_knock_throws_the_held_object_out_of_the_gripper() {
    let faults = Faults {
        seed: 4,
        knock_at_step: Some(80),
        ..Faults::default()
    };
    let mut world = world_with(faults, object_ahead());
    run(&mut world, WheelCommand::FORWARD, 80);
    assert!(world.holding());
    world.step(WheelCommand::FORWARD);
    assert!(!world.holding());
    assert_eq!(world.observe().holding, 0.0);
    let knocked_to = world.object();
    let from_gripper_m = knocked_to.distance(world.gripper_centre());
    assert!((from_gripper_m - 0.10).abs() < EPS, "{from_gripper_m}");
    assert!(
        knocked_to.distance(world.robot()) >= 0.14,
        "clear of the body"
    );
    // It stays where it landed while the robot stands still, and the reflex grips it as soon as
    // the gripper reaches it: nothing the robot does not observe keeps it from gripping.
    run(&mut world, WheelCommand::STOP, 30);
    assert!(!world.holding());
    assert_eq!(world.object(), knocked_to);
    let obs = world.observe();
    let turn = if obs.or_obj > 0.0 {
        WheelCommand::TURN_LEFT
    } else {
        WheelCommand::TURN_RIGHT
    };
    for _ in 0..240 {
        if world.holding() {
            break;
        }
        let obs = world.observe();
        let facing = obs.or_obj.abs() < 1.0;
        world.step(match (facing, obs.dist_obj > 0.2) {
            (false, _) => turn,
            (true, true) => WheelCommand::FORWARD,
            (true, false) => WheelCommand::new(-1.0, -1.0),
        });
    }
    assert!(world.holding());
}

/// A knock lands the object on a free place or not at all: never in the wall ring, never
/// under the robot's body, never out of the arena, whatever the seed.
#[test]
fn a_knocked_object_lands_where_it_fits() {
    // Held 0.06 m outside the wall ring: half the directions would land it on the wall.
    let near_wall = Layout {
        robot: Vec2::new(1.74, 1.0),
        object: Vec2::new(1.94, 1.0),
        ..layout()
    };
    let mut n_knocked = 0;
    for seed in 0..200 {
        let faults = Faults {
            seed,
            knock_at_step: Some(20),
            ..Faults::default()
        };
        let mut world = world_with(faults, near_wall);
        run(&mut world, WheelCommand::STOP, 20);
        assert!(world.holding());
        world.step(WheelCommand::STOP);
        let p = world.params();
        let object = world.object();
        assert!(
            p.disc_inside_arena(object, p.object_radius_m),
            "seed {seed}"
        );
        assert!(
            !p.overlaps_wall(world.green(), object, p.object_radius_m),
            "seed {seed}: {object}"
        );
        assert!(
            object.distance(world.green()) > p.wall_radius_m,
            "seed {seed}"
        );
        if !world.holding() {
            n_knocked += 1;
            assert!(
                object.distance(world.robot()) >= p.robot_radius_m + p.object_radius_m,
                "seed {seed}"
            );
        }
    }
    assert!(n_knocked > 190, "most knocks find a place: {n_knocked}");
}

/// A knock shorter than the gripper sensor undoes itself: the reflex grips the object again
/// at the next step.
#[test]
fn a_knock_within_the_gripper_sensor_is_gripped_again() {
    let faults = Faults {
        knock_at_step: Some(80),
        knock_distance_m: 0.02,
        ..Faults::default()
    };
    let mut world = world_with(faults, object_ahead());
    run(&mut world, WheelCommand::FORWARD, 81);
    assert!(!world.holding());
    world.step(WheelCommand::STOP);
    assert!(world.holding());
}

#[test]
fn knocks_every_step_never_let_the_object_be_held() {
    let faults = Faults {
        seed: 11,
        knock_probability: 1.0,
        ..Faults::default()
    };
    let mut world = world_with(faults, object_ahead());
    for _ in 0..200 {
        world.step(WheelCommand::FORWARD);
        assert!(!world.holding());
    }
}

#[test]
fn closing_the_wall_unpresses_the_button() {
    let faults = Faults {
        close_wall_at_step: Some(100),
        ..Faults::default()
    };
    // Facing the button 0.5 m away, as in `world.rs`: 60 steps press it.
    let mut world = world_with(
        faults,
        Layout {
            robot: Vec2::new(1.0, 0.3),
            ..layout()
        },
    );
    run(&mut world, WheelCommand::FORWARD, 60);
    assert!(world.button_pressed() && !world.wall_there());
    run(&mut world, WheelCommand::new(-1.0, -1.0), 40);
    assert!(world.button_pressed() && !world.wall_there());
    world.step(WheelCommand::STOP);
    assert!(!world.button_pressed() && world.wall_there());
    let obs = world.observe();
    assert_eq!((obs.red_pressed, obs.wall_there), (0.0, 1.0));
    // The button works again.
    run(&mut world, WheelCommand::FORWARD, 40);
    assert!(world.button_pressed() && !world.wall_there());
}

#[test]
fn the_wall_does_not_close_on_the_robot_or_the_object() {
    let close_now = Faults {
        close_wall_at_step: Some(0),
        ..Faults::default()
    };
    let open = Layout {
        wall_open: true,
        ..layout()
    };
    let cases = [
        ("robot inside", Vec2::new(2.3, 0.9), open.object),
        ("robot on the ring", Vec2::new(2.0, 1.0), open.object),
        ("object inside", open.robot, Vec2::new(2.4, 1.0)),
        ("object on the ring", open.robot, Vec2::new(2.3, 1.32)),
    ];
    for (case, robot, object) in cases {
        let mut world = world_with(
            close_now,
            Layout {
                robot,
                object,
                ..open
            },
        );
        world.step(WheelCommand::STOP);
        assert!(!world.wall_there(), "{case}");
    }
    // Clear of the ring, the open wall closes.
    let mut world = world_with(close_now, open);
    world.step(WheelCommand::STOP);
    assert!(world.wall_there());
}

#[test]
fn a_push_moves_the_robot_by_its_distance() {
    let mut directions = Vec::new();
    for seed in 0..4 {
        let faults = Faults {
            seed,
            push_at_step: Some(0),
            push_distance_m: 0.15,
            ..Faults::default()
        };
        let mut world = world_with(faults, layout());
        world.step(WheelCommand::STOP);
        let moved = world.robot() - layout().robot;
        assert!((moved.length() - 0.15).abs() < EPS, "{moved}");
        assert_eq!(world.heading_deg(), 0.0);
        world.step(WheelCommand::STOP);
        assert_eq!(world.robot() - layout().robot, moved, "once only");
        directions.push(moved);
    }
    directions.dedup();
    assert_eq!(directions.len(), 4, "each seed its own direction");
}

#[test]
fn a_pushed_robot_carries_what_it_holds() {
    let faults = Faults {
        seed: 12,
        push_at_step: Some(80),
        ..Faults::default()
    };
    let mut world = world_with(faults, object_ahead());
    run(&mut world, WheelCommand::FORWARD, 80);
    let before = world.robot();
    world.step(WheelCommand::STOP);
    assert!((world.robot().distance(before) - 0.1).abs() < EPS);
    assert!(world.holding());
    assert_eq!(world.object(), world.gripper_centre());
}

/// The world's invariants, which no fault may break.
fn assert_valid(world: &World) {
    let p = WorldParams::default();
    let (robot, object, green) = (world.robot(), world.object(), world.green());
    assert!(
        p.disc_inside_arena(robot, p.robot_radius_m),
        "robot {robot}"
    );
    assert!(
        p.disc_inside_arena(object, p.object_radius_m),
        "object {object}"
    );
    if world.wall_there() {
        assert!(
            !p.overlaps_wall(green, robot, p.robot_radius_m),
            "robot {robot}"
        );
        assert!(
            !p.overlaps_wall(green, object, p.object_radius_m),
            "object {object}"
        );
    }
}

#[test]
fn pushes_never_go_into_the_wall_or_out_of_the_arena() {
    // A push every step while driving about, much of it pressed against the wall and the edges.
    let faults = Faults {
        seed: 13,
        push_probability: 1.0,
        push_distance_m: 0.05,
        ..Faults::default()
    };
    let mut world = world_with(faults, layout());
    let mut n_moved = 0;
    for (step_idx, cmd) in commands(1_500).into_iter().enumerate() {
        // Standing still every third step, the robot moves only where a push fits.
        let before = world.robot();
        let cmd = if step_idx % 3 == 0 {
            WheelCommand::STOP
        } else {
            cmd
        };
        world.step(cmd);
        assert_valid(&world);
        if cmd == WheelCommand::STOP {
            let moved_m = world.robot().distance(before);
            assert!(moved_m == 0.0 || (moved_m - 0.05).abs() < EPS, "{moved_m}");
            n_moved += usize::from(moved_m > 0.0);
        }
    }
    assert!(n_moved > 490, "{n_moved} of 500 pushes fitted");
}

#[test]
fn a_moved_object_lands_somewhere_free() {
    let p = WorldParams::default();
    let faults = Faults {
        seed: 14,
        move_object_probability: 1.0,
        ..Faults::default()
    };
    let mut world = world_with(faults, layout());
    let mut places = Vec::new();
    for cmd in commands(500) {
        world.step(cmd);
        assert_valid(&world);
        let object = world.object();
        assert!(!world.holding());
        assert!(object.distance(world.green()) >= p.wall_outer_radius_m() + p.object_radius_m);
        assert!(object.distance(world.robot()) >= p.robot_radius_m + p.object_radius_m);
        assert!(object.distance(world.gripper_centre()) > p.gripper_sensor_radius_m);
        places.push(object);
    }
    places.dedup();
    assert_eq!(places.len(), 500, "a new place every step");
    // The places spread over the arena: some in each half.
    assert!(places.iter().any(|o| o.x < 1.5) && places.iter().any(|o| o.x > 1.5));
}

#[test]
fn a_held_object_moved_away_is_no_longer_held() {
    let faults = Faults {
        seed: 15,
        move_object_at_step: Some(80),
        ..Faults::default()
    };
    let mut world = world_with(faults, object_ahead());
    run(&mut world, WheelCommand::FORWARD, 80);
    assert!(world.holding());
    world.step(WheelCommand::FORWARD);
    assert!(!world.holding());
    assert!(world.object().distance(world.gripper_centre()) > 0.05);
}

#[test]
fn every_fault_at_once_keeps_the_world_valid() {
    let faults = Faults {
        knock_probability: 0.02,
        move_object_probability: 0.02,
        push_probability: 0.02,
        close_wall_probability: 0.02,
        ..all_faults(16)
    };
    let mut world = world_with(faults, scripted_layout());
    for cmd in scripted_commands().into_iter().take(3_000) {
        world.step(cmd);
        assert_valid(&world);
    }
}

#[test]
fn bad_faults_are_errors_naming_the_field() {
    let base = Faults::default();
    let cases: Vec<(Faults, SimError)> = vec![
        (
            Faults {
                distance_noise_m: -0.01,
                ..base
            },
            SimError::NotNonNegative {
                field: "faults.distance_noise_m",
                value: -0.01,
            },
        ),
        (
            Faults {
                orientation_noise_deg: f64::INFINITY,
                ..base
            },
            SimError::NotNonNegative {
                field: "faults.orientation_noise_deg",
                value: f64::INFINITY,
            },
        ),
        (
            Faults {
                dropout_probability: 1.5,
                ..base
            },
            SimError::NotFraction {
                field: "faults.dropout_probability",
                value: 1.5,
            },
        ),
        (
            Faults { slip: -0.1, ..base },
            SimError::NotFraction {
                field: "faults.slip",
                value: -0.1,
            },
        ),
        (
            Faults {
                left_wheel_scale: 0.0,
                ..base
            },
            SimError::NotPositive {
                field: "faults.left_wheel_scale",
                value: 0.0,
            },
        ),
        (
            Faults {
                right_wheel_scale: -1.0,
                ..base
            },
            SimError::NotPositive {
                field: "faults.right_wheel_scale",
                value: -1.0,
            },
        ),
        (
            Faults {
                knock_probability: 2.0,
                ..base
            },
            SimError::NotFraction {
                field: "faults.knock_probability",
                value: 2.0,
            },
        ),
        (
            Faults {
                move_object_probability: -0.5,
                ..base
            },
            SimError::NotFraction {
                field: "faults.move_object_probability",
                value: -0.5,
            },
        ),
        (
            Faults {
                push_probability: 1.01,
                ..base
            },
            SimError::NotFraction {
                field: "faults.push_probability",
                value: 1.01,
            },
        ),
        (
            Faults {
                push_distance_m: -0.1,
                ..base
            },
            SimError::NotNonNegative {
                field: "faults.push_distance_m",
                value: -0.1,
            },
        ),
        (
            Faults {
                close_wall_probability: f64::NEG_INFINITY,
                ..base
            },
            SimError::NotFraction {
                field: "faults.close_wall_probability",
                value: f64::NEG_INFINITY,
            },
        ),
    ];
    for (faults, expected) in cases {
        let params = WorldParams {
            faults,
            ..WorldParams::default()
        };
        assert_eq!(World::new(params, layout()).err(), Some(expected));
    }
    // NaN is refused everywhere; NaN != NaN, so compare the field.
    let nans = [
        (
            Faults {
                distance_noise_m: f64::NAN,
                ..base
            },
            "faults.distance_noise_m",
        ),
        (
            Faults {
                slip: f64::NAN,
                ..base
            },
            "faults.slip",
        ),
        (
            Faults {
                right_wheel_scale: f64::NAN,
                ..base
            },
            "faults.right_wheel_scale",
        ),
        (
            Faults {
                close_wall_probability: f64::NAN,
                ..base
            },
            "faults.close_wall_probability",
        ),
    ];
    for (faults, field) in nans {
        let params = WorldParams {
            faults,
            ..WorldParams::default()
        };
        let got = World::new(params, layout()).err();
        let named = match got {
            Some(
                SimError::NotNonNegative { field, .. }
                | SimError::NotFraction { field, .. }
                | SimError::NotPositive { field, .. },
            ) => Some(field),
            _ => None,
        };
        assert_eq!(named, Some(field));
    }
    // The edges of the ranges are fine.
    let edges = Faults {
        dropout_probability: 1.0,
        slip: 1.0,
        push_distance_m: 0.0,
        knock_probability: 0.0,
        ..base
    };
    let params = WorldParams {
        faults: edges,
        ..WorldParams::default()
    };
    assert!(World::new(params, layout()).is_ok());
}

#[test]
fn fault_error_messages_are_lowercase_without_trailing_period() {
    let negative = SimError::NotNonNegative {
        field: "faults.distance_noise_m",
        value: -0.01,
    };
    assert_eq!(
        negative.to_string(),
        "faults.distance_noise_m must be zero or positive and finite, got -0.01"
    );
    let fraction = SimError::NotFraction {
        field: "faults.slip",
        value: 1.5,
    };
    assert_eq!(
        fraction.to_string(),
        "faults.slip must be in [0, 1], got 1.5"
    );
}

#[test]
fn faults_read_from_ron_with_defaults_and_no_unknown_fields() {
    let text = "(forward_speed_m_s: 0.5, faults: (seed: 3, slip: 0.1, knock_at_step: Some(120)))";
    let params: WorldParams = match ron::from_str(text) {
        Ok(p) => p,
        Err(err) => panic!("{err}"),
    };
    let expected = WorldParams {
        forward_speed_m_s: 0.5,
        faults: Faults {
            seed: 3,
            slip: 0.1,
            knock_at_step: Some(120),
            ..Faults::default()
        },
        ..WorldParams::default()
    };
    assert_eq!(params, expected);
    let without: WorldParams = match ron::from_str("(forward_speed_m_s: 0.5)") {
        Ok(p) => p,
        Err(err) => panic!("{err}"),
    };
    assert_eq!(without.faults, Faults::default());
    assert!(ron::from_str::<WorldParams>("(faults: (slipp: 0.1))").is_err());
}
