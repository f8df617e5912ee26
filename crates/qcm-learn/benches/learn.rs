//! Learner throughput in samples per second, on a synthetic system with one action, three
//! context variables (one of which matters, with a landmark) and a rare event.
//! Sizes 10^3 to 10^5 by default; set QCM_BENCH_LARGE=1 to add 10^6.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use qcm_learn::{LearnOptions, Trace, learn};

fn trace(n: usize) -> Trace {
    let mut trace = Trace::new(vec![
        "u".into(),
        "x".into(),
        "y".into(),
        "z".into(),
        "s".into(),
    ]);
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..n {
        let u = [-1.0, 0.0, 1.0][(next() * 3.0) as usize % 3];
        let (x, y, z) = (next() * 2.0 - 1.0, next(), next());
        let step = if x < 0.3 { 0.01 * u } else { -0.01 * u };
        let fires = u > 0.0 && y > 0.9 && z < 0.1;
        trace.start_episode();
        trace.push(vec![u, x, y, z, 0.0]);
        trace.push(vec![u, x + step, y, z, if fires { 1.0 } else { 0.0 }]);
    }
    trace
}

fn bench_learn(c: &mut Criterion) {
    let Ok(schema) = qcm_model::parse_spec(
        r#"(name: "bench", actions: [(name: "u")],
            states: [(name: "x", min: -1.0, max: 1.0), (name: "y", min: 0.0, max: 1.0), (name: "z", min: 0.0, max: 1.0)],
            discretes: [(name: "s")])"#,
        "bench.ron".as_ref(),
    ) else {
        return;
    };
    let mut sizes = vec![1_000, 10_000, 100_000];
    if std::env::var_os("QCM_BENCH_LARGE").is_some() {
        sizes.push(1_000_000);
    }
    let mut group = c.benchmark_group("learn");
    group.sample_size(10);
    for n in sizes {
        let data = trace(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &data, |b, data| {
            b.iter(|| learn(&schema, data, &LearnOptions::default()).map(|l| l.n_samples))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_learn);
criterion_main!(benches);
