//! Learner throughput on synthetic traces, against the number of samples and the number of
//! variables.
//!
//! - `learn/N`: one action, three context variables (one of which matters, with a landmark) and a
//!   rare event; N from 10^3 to 10^5 by default; QCM_BENCH_LARGE=1 adds 10^6 and 10^7 (the last
//!   takes minutes and about 2 GB).
//! - `learn_variables/V`: V variables (one action and V - 1 states, one of which has a context
//!   with a landmark on another) at 10^4 samples, V from 4 to 64.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use qcm_learn::{LearnOptions, Trace, learn};

/// Numbers uniform in [0, 1) from a seed (xorshift).
fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn trace(n: usize) -> Trace {
    let mut trace = Trace::new(vec![
        "u".into(),
        "x".into(),
        "y".into(),
        "z".into(),
        "s".into(),
    ]);
    let mut next = uniform(0x9e3779b97f4a7c15);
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

/// `n_vars - 1` states under one action, `n` samples: each state moves with the action, and the
/// first one the other way where the second is above 0.5 (a context with a landmark).
fn wide_trace(n_vars: usize, n: usize) -> Trace {
    let columns = std::iter::once("u".to_owned())
        .chain((1..n_vars).map(|i| format!("x{i}")))
        .collect();
    let mut trace = Trace::new(columns);
    let mut next = uniform(0x2545f4914f6cdd1d);
    for _ in 0..n {
        let u = [-1.0, 0.0, 1.0][(next() * 3.0) as usize % 3];
        let before: Vec<f64> = (1..n_vars).map(|_| next()).collect();
        let gate = before.get(1).copied().unwrap_or(0.0);
        let after = before.iter().enumerate().map(|(i, x)| {
            let sign = if i == 0 && gate > 0.5 { -1.0 } else { 1.0 };
            x + sign * 0.01 * u
        });
        trace.start_episode();
        trace.push(std::iter::once(u).chain(before.iter().copied()).collect());
        trace.push(std::iter::once(u).chain(after).collect());
    }
    trace
}

fn wide_schema(n_vars: usize) -> String {
    let states: String = (1..n_vars)
        .map(|i| format!("(name: \"x{i}\", min: -1.0, max: 2.0),"))
        .collect();
    format!(r#"(name: "wide", actions: [(name: "u")], states: [{states}])"#)
}

fn bench_learn(c: &mut Criterion) {
    let schema = qcm_model::parse_spec(
        r#"(name: "bench", actions: [(name: "u")],
            states: [(name: "x", min: -1.0, max: 1.0), (name: "y", min: 0.0, max: 1.0), (name: "z", min: 0.0, max: 1.0)],
            discretes: [(name: "s")])"#,
        "bench.ron".as_ref(),
    )
    .unwrap_or_else(|e| panic!("the bench schema: {e}"));
    let mut sizes = vec![1_000, 10_000, 100_000];
    if std::env::var_os("QCM_BENCH_LARGE").is_some() {
        sizes.extend([1_000_000, 10_000_000]);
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

    let n = 10_000;
    let mut group = c.benchmark_group("learn_variables");
    group.sample_size(10);
    for n_vars in [4, 8, 16, 32, 64] {
        let schema = qcm_model::parse_spec(&wide_schema(n_vars), "wide.ron".as_ref())
            .unwrap_or_else(|e| panic!("the schema of {n_vars} variables: {e}"));
        let data = wide_trace(n_vars, n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n_vars), &data, |b, data| {
            b.iter(|| learn(&schema, data, &LearnOptions::default()).map(|l| l.n_samples))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_learn);
criterion_main!(benches);
