//! The protocol's overhead per step: the same number of steps of a world in another process
//! (the Python thermostat) and of a built-in world (the tank).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use qcm_algebra::Sign;
use qcm_world::World;

fn bench_protocol(c: &mut Criterion) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/worlds/thermostat.py");
    let command = vec!["python3".to_owned(), script.display().to_string()];
    let Ok(mut process) = qcm_process::ProcessWorld::start(&command, Path::new("."), 5.0) else {
        return;
    };
    let mut group = c.benchmark_group("world_step");
    group.bench_function("process_thermostat", |b| {
        b.iter(|| {
            process.step(&[Some(Sign::Plus)]);
            process.sense()
        })
    });
    let Ok(mut tank) = qcm_tank::Tank::new(
        qcm_tank::TankParams::default(),
        qcm_tank::TankSetup {
            level_m: 0.5,
            temp_c: 20.0,
        },
    ) else {
        return;
    };
    group.bench_function("builtin_tank", |b| {
        b.iter(|| {
            tank.step(&[Some(Sign::Zero), Some(Sign::Plus)]);
            tank.sense()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_protocol);
criterion_main!(benches);
