//! Criterion benchmarks of the steady solver (`cargo bench -p bucklebot-benches --bench solvers`).
//!
//! Groups, fed by the catalogue in `benches/lib.rs`:
//! * `steady/cold`: one steady solve from a cold start (no warm-start guess) at default settings;
//! * `steady/sweep_1000`: a continuation sweep of 1000 log-spaced forces from 10 to 1000;
//! * `steady/onset`: the discrete onset force.
//!
//! Issue targets: one solve ≤ 20 µs (median), one 1000-point sweep ≤ 20 ms. Measurement times
//! are kept short so the whole run takes about two minutes on a 2-core machine.

use bucklebot_benches::{ONSET_LAMBDAS, STEADY_CASES, SWEEP_CASES};
use bucklebot_elastica::{onset_force, solve_steady, sweep, SteadyConfig, SteadyProblem};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Duration;

fn steady_cold(c: &mut Criterion) {
    let config = SteadyConfig::default();
    let mut group = c.benchmark_group("steady/cold");
    for case in STEADY_CASES {
        let problem = SteadyProblem::new(case.force, case.lambda);
        group.bench_with_input(BenchmarkId::from_parameter(case.name), &problem, |b, problem| {
            b.iter(|| solve_steady(black_box(problem), &config))
        });
    }
    group.finish();
}

fn steady_sweep(c: &mut Criterion) {
    let config = SteadyConfig::default();
    let mut group = c.benchmark_group("steady/sweep_1000");
    group.sample_size(10);
    for case in SWEEP_CASES {
        let forces = case.forces();
        group.bench_with_input(BenchmarkId::from_parameter(case.name), &forces, |b, forces| {
            b.iter(|| sweep(black_box(case.lambda), black_box(forces), 1, &config))
        });
    }
    group.finish();
}

fn steady_onset(c: &mut Criterion) {
    let config = SteadyConfig::default();
    let mut group = c.benchmark_group("steady/onset");
    for &lambda in ONSET_LAMBDAS {
        group.bench_with_input(BenchmarkId::new("lambda", lambda), &lambda, |b, &lambda| {
            b.iter(|| onset_force(black_box(lambda), 1, &config))
        });
    }
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = solvers;
    config = config();
    targets = steady_cold, steady_sweep, steady_onset
}
criterion_main!(solvers);
