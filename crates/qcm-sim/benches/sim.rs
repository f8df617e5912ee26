//! Throughput of the simulator: World::step followed by World::observe, as a controller would call them.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use qcm_sim::{Layout, WheelCommand, World, WorldParams, math::Vec2};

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

criterion_group!(benches, step_observe);
criterion_main!(benches);
