//! Criterion benchmarks of the dynamics (`cargo bench -p bucklebot-benches --bench dynamics`).
//!
//! * `sim/step`: one backward-Euler step of a bucklebot with the paper's microbots at 𝓕 = 40
//!   (beam 0.191 mm × 10 mm, ℓ from 𝓕), Δt = 1 ms of physical time, with and without noise;
//! * `sim/one_second`: one second of physical time of the same noisy bucklebot (1000 steps);
//! * `sim/disc_room`: one second of physical time of a noisy bucklebot at 𝓕 ≈ 380 among the 50
//!   movable discs of `worlds/room_50_discs.toml` ([`bucklebot_benches::DiscRoom`], the setup
//!   of `xtask reproduce fig4cd`: Δt = 5 ms, 200 steps), after 10 s of warm-up so that discs
//!   are being pushed; a run that fails a step is rebuilt (outside the timing);
//! * `clamped/warm`: one warm-started clamped solve per discretization.
//!
//! Issue targets: one step with noise ≤ 10 µs (median); one physical second ≤ 10 ms; one
//! physical second in the disc room ≤ 50 ms.

use bucklebot_benches::{paper_bucklebot, DiscRoom};
use bucklebot_elastica::{
    solve_steady, ClampedConfig, ClampedProblem, ClampedSolver, Discretization, SteadyConfig, SteadyProblem,
};
use bucklebot_sim::release::release_state;
use bucklebot_sim::{Stepper, StepperConfig, System};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::Vector2;
use std::hint::black_box;
use std::time::Duration;

fn sim_step(c: &mut Criterion) {
    let (body, groups) = paper_bucklebot(40.0);
    let dt = 1e-3 / groups.t_overdamped_s;
    let mut group = c.benchmark_group("sim/step");
    for (name, noise) in [("bucklebot_F40_noise", Some((1, 0))), ("bucklebot_F40_noise_free", None)] {
        let mut stepper =
            Stepper::new(System::bucklebot(body), StepperConfig::default(), noise).expect("stepper");
        let mut state = release_state(&mut stepper, 0.05).expect("state");
        // Start from a buckled, moving bucklebot.
        stepper.advance(&mut state, 0.05, dt).expect("settle");
        group.bench_function(name, |b| b.iter(|| stepper.step(black_box(&mut state), dt).expect("step")));
    }
    group.finish();
}

fn sim_second(c: &mut Criterion) {
    let (body, groups) = paper_bucklebot(40.0);
    let dt = 1e-3 / groups.t_overdamped_s;
    let mut group = c.benchmark_group("sim/one_second");
    group.sample_size(20);
    let mut stepper =
        Stepper::new(System::bucklebot(body), StepperConfig::default(), Some((2, 0))).expect("stepper");
    let mut state = release_state(&mut stepper, 0.05).expect("state");
    stepper.advance(&mut state, 0.05, dt).expect("settle");
    group.bench_function("bucklebot_F40_noise", |b| {
        b.iter(|| {
            for _ in 0..1000 {
                stepper.step(black_box(&mut state), dt).expect("step");
            }
        })
    });
    group.finish();
}

fn sim_disc_room(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim/disc_room");
    group.sample_size(10);
    let (mut room, mut seed) = DiscRoom::warmed(1, 10.0).expect("warm-up");
    group.bench_function("bucklebot_F380_50_discs_one_second", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let start = std::time::Instant::now();
                let ok = room.run(1.0).is_ok();
                total += start.elapsed();
                if !ok {
                    (room, seed) = DiscRoom::warmed(seed + 1, 10.0).expect("warm-up");
                }
            }
            total
        })
    });
    group.finish();
}

fn clamped_warm(c: &mut Criterion) {
    let steady = solve_steady(&SteadyProblem::new(100.0, 0.3), &SteadyConfig::default()).expect("steady");
    let problem =
        ClampedProblem::new(Vector2::zeros(), steady.psi, Vector2::new(steady.width, 0.0), -steady.psi);
    let mut group = c.benchmark_group("clamped/warm");
    for discretization in [
        Discretization::Spectral { degree: 16 },
        Discretization::Spectral { degree: 32 },
        Discretization::FiniteDifference { segments: 128 },
    ] {
        let mut solver =
            ClampedSolver::new(ClampedConfig { discretization, ..Default::default() }).expect("solver");
        let base = solver.solve(&problem, None).expect("base");
        let mut moved = problem.clone();
        moved.r_end.x -= 1e-4;
        group.bench_with_input(
            BenchmarkId::from_parameter(format!("{discretization:?}")),
            &moved,
            |b, moved| b.iter(|| solver.solve(black_box(moved), Some(&base)).expect("solve")),
        );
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
    name = dynamics;
    config = config();
    targets = sim_step, sim_second, sim_disc_room, clamped_warm
}
criterion_main!(dynamics);
