//! Criterion benchmarks of the linear stability (`cargo bench -p bucklebot-benches --bench
//! stability`).
//!
//! * `stability/spectrum`: the spectrum of the steady arch at 𝓕 = 40, λ = 0.3 (mode 1, degree
//!   14), quasi-static beam and with the beam drag, from a state already solved (the cost of one
//!   stability point: linearisation, constraint reduction, eigenvalues, leading mode);
//! * `stability/point`: the same with the steady state solved first (`bucklebot_steady`: the
//!   elastica's arch polished on the stepper's discretisation);
//! * `stability/tail_onset`: the tail's Hopf point at λ = 0.3 (≈ 40 spectra).
//!
//! Issue target: ≤ 200 µs per stability point at the default discretisation (median).

use bucklebot_sim::stability::{bucklebot_steady, spectrum, tail_onset, BeamModel};
use bucklebot_sim::StepperConfig;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn stability(c: &mut Criterion) {
    let mut group = c.benchmark_group("stability");
    let config = StepperConfig::default();
    let (stepper, state, motion) = bucklebot_steady(40.0, 0.3, 1, 1.0, config).expect("steady");
    for (name, model) in
        [("spectrum/quasi_static", BeamModel::QuasiStatic), ("spectrum/drag", BeamModel::Drag)]
    {
        group.bench_function(name, |b| {
            b.iter(|| spectrum(&stepper, black_box(&state), motion, model).expect("spectrum"))
        });
    }
    group.bench_function("point/quasi_static", |b| {
        b.iter(|| {
            let (st, s, m) = bucklebot_steady(black_box(40.0), 0.3, 1, 1.0, config).expect("steady");
            spectrum(&st, &s, m, BeamModel::QuasiStatic).expect("spectrum")
        })
    });
    group.bench_function("tail_onset/quasi_static", |b| {
        b.iter(|| tail_onset(black_box(0.3), config, BeamModel::QuasiStatic).expect("onset"))
    });
    group.finish();
}

criterion_group!(benches, stability);
criterion_main!(benches);
