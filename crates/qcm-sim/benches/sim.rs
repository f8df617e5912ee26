//! Throughput of the simulator: World::step followed by World::observe, as a controller would call
//! them, and World::step followed by World::sense with every fault on.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use qcm_sim::{Faults, Layout, WheelCommand, World, WorldParams, math::Vec2};

fn layout() -> Layout {
    Layout {
        robot: Vec2::new(0.5, 1.0),
        heading_deg: 0.0,
        object: Vec2::new(1.0, 1.5),
        green: Vec2::new(2.3, 1.0),
        button: Vec2::new(1.5, 0.3),
        wall_open: false,
    }
}

/// A fixed, varied command pattern: drive, curve left, turn in place, curve right.
fn command(step_idx: u64) -> WheelCommand {
    match (step_idx / 90) % 4 {
        0 => WheelCommand::FORWARD,
        1 => WheelCommand::new(0.3, 1.0),
        2 => WheelCommand::TURN_RIGHT,
        _ => WheelCommand::new(1.0, 0.6),
    }
}

/// Steps per measured run; one tier keeps the default run short.
const N_STEPS: u64 = 10_000;

fn step_observe(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_observe");
    group.throughput(Throughput::Elements(N_STEPS));
    group.bench_with_input(
        BenchmarkId::from_parameter(N_STEPS),
        &N_STEPS,
        |b, &n_steps| {
            b.iter(|| {
                let Ok(mut world) = World::new(WorldParams::default(), layout()) else {
                    return 0.0;
                };
                let mut sum = 0.0;
                for step_idx in 0..n_steps {
                    world.step(command(step_idx));
                    sum += black_box(world.observe()).dist_obj;
                }
                sum
            });
        },
    );
    group.finish();
}

/// Every fault on, as a closed loop under faults would run: noise, dropouts, slip, scale errors
/// and a chance of each perturbation every step.
fn all_faults() -> WorldParams {
    WorldParams {
        faults: Faults {
            seed: 1,
            distance_noise_m: 0.01,
            orientation_noise_deg: 2.0,
            dropout_probability: 0.05,
            slip: 0.1,
            left_wheel_scale: 0.98,
            right_wheel_scale: 1.01,
            knock_probability: 0.001,
            move_object_probability: 0.001,
            push_probability: 0.001,
            close_wall_probability: 0.001,
            ..Faults::default()
        },
        ..WorldParams::default()
    }
}

fn step_sense_faults(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_sense_faults");
    group.throughput(Throughput::Elements(N_STEPS));
    group.bench_with_input(
        BenchmarkId::from_parameter(N_STEPS),
        &N_STEPS,
        |b, &n_steps| {
            b.iter(|| {
                let Ok(mut world) = World::new(all_faults(), layout()) else {
                    return 0.0;
                };
                let mut sum = 0.0;
                for step_idx in 0..n_steps {
                    world.step(command(step_idx));
                    sum += black_box(world.sense()).get("dist_obj").unwrap_or(0.0);
                }
                sum
            });
        },
    );
    group.finish();
}

criterion_group!(benches, step_observe, step_sense_faults);
criterion_main!(benches);
