//! Biased microbots circle with radius V/ω_b.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use bucklebot_microbot::abp::{circle_center, circle_radius, simulate_free, step_overdamped, AbpParams};
use bucklebot_microbot::noise::NoiseStream;
use bucklebot_microbot::observables::{fit_circle, positions};
use bucklebot_microbot::Pose;
use std::f64::consts::PI;

#[test]
fn noise_free_biased_microbot_runs_on_the_exact_circle() {
    // Counter- and clockwise, small and very large steps (1.3 rad per step), many turns.
    for &(v, w, dt, steps) in
        &[(0.7, 1.3, 0.01, 20_000usize), (0.7, 1.3, 1.0, 5_000), (2.0, -0.4, 0.05, 20_000)]
    {
        let p = AbpParams { bias_rate: w, ..AbpParams::new(v, 0.0) };
        let pose0 = Pose::new(1.0, -2.0, 0.4);
        let r = circle_radius(v, w);
        assert!((r - (v / w).abs()).abs() < 1e-15);
        let c = circle_center(&pose0, v, w);
        let mut noise = NoiseStream::new(5, 0, 0);
        let traj = simulate_free(pose0, &p, dt, steps, 1, &mut noise).unwrap();
        let worst = traj.iter().map(|(_, q)| ((q.position - c).norm() - r).abs()).fold(0.0, f64::max);
        eprintln!("v = {v}, ω_b = {w}, dt = {dt}: worst radial error {worst:.2e} over {steps} steps");
        for (t, pose) in &traj {
            let d = (pose.position - c).norm();
            assert!((d - r).abs() < 1e-9, "t = {t}: distance {d} vs radius {r}");
            // The heading is tangent: the centre stays put when recomputed from any pose.
            assert!((circle_center(pose, v, w) - c).norm() < 1e-9);
            // ψ advances exactly at ω_b.
            assert!((pose.angle - 0.4 - w * t).abs() < 1e-9 * (1.0 + (w * t).abs()));
        }
    }
    assert!(circle_radius(1.0, 0.0).is_infinite());
}

#[test]
fn weakly_noisy_biased_microbot_circles_with_the_same_mean_radius() {
    // R = V/ω_b = 1, D_r/ω_b = 0.01: fit one circle per revolution, average over revolutions
    // and runs.
    let (v, w, dr) = (1.0, 1.0, 0.01);
    let p = AbpParams { bias_rate: w, ..AbpParams::new(v, dr) };
    let dt = 0.01;
    let per_turn = (2.0 * PI / w / dt).round() as usize;
    let turns = 10;
    let mut radii = Vec::new();
    for run in 0..20 {
        let mut noise = NoiseStream::new(21, run, 0);
        let pts = positions(
            &simulate_free(Pose::new(0.0, 0.0, 0.0), &p, dt, per_turn * turns, 1, &mut noise).unwrap(),
        );
        for k in 0..turns {
            let fit = fit_circle(&pts[k * per_turn..(k + 1) * per_turn]).unwrap();
            radii.push(fit.radius);
        }
    }
    let n = radii.len() as f64;
    let mean = radii.iter().sum::<f64>() / n;
    let sd = (radii.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / (n - 1.0)).sqrt();
    eprintln!("mean fitted radius {mean:.4} ± {:.4} (sd {sd:.4}) vs V/ω_b = 1", sd / n.sqrt());
    assert!((mean - circle_radius(v, w)).abs() < 0.02, "mean radius {mean}");
    assert!(sd < 0.2);
}

#[test]
fn one_step_of_the_circle_is_the_exact_arc() {
    // A single huge step (3 rad) lands exactly where the circle says.
    let (v, w, dt) = (1.5, 1.0, 3.0);
    let p = AbpParams { bias_rate: w, ..AbpParams::new(v, 0.0) };
    let pose0 = Pose::new(0.0, 0.0, 0.0);
    let c = circle_center(&pose0, v, w);
    let mut noise = NoiseStream::new(0, 0, 0);
    let pose1 = step_overdamped(pose0, &p, dt, &mut noise);
    let r = v / w;
    let expected = c + r * nalgebra::Vector2::new((w * dt).sin(), -(w * dt).cos());
    assert!((pose1.position - expected).norm() < 1e-14, "{:?} vs {expected:?}", pose1.position);
}
