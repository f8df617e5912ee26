//! Closed-loop speed: the canonical scenario run end to end (plan, choose, drive, step every control step).

use criterion::{Criterion, criterion_group, criterion_main};

fn bench_closed_loop(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/pick_and_place.ron"
    );
    let Ok(scenario) = qcm_scenario::Scenario::load(path) else {
        return;
    };
    let mut group = c.benchmark_group("closed_loop");
    group.sample_size(10);
    group.bench_function("pick_and_place", |b| {
        b.iter(|| qcm_scenario::run(&scenario).map(|r| r.report.steps))
    });
    group.finish();
}

criterion_group!(benches, bench_closed_loop);
criterion_main!(benches);
