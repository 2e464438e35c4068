//! The mean squared displacement of free microbots against the active-Brownian closed form.
//!
//! Two references: the continuous closed form ([`msd_closed_form`], [`msd_closed_form_biased`]),
//! which the simulation must match within 4 standard errors plus the scheme's documented weak
//! error (relative ≤ D_r·dt/2), and the *exact* MSD of the discrete scheme of
//! [`step_overdamped`] (computed below in closed form), which it must match within 4 standard
//! errors alone, at every lag down to one step.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use bucklebot_microbot::abp::{msd_closed_form, msd_closed_form_biased, simulate_free, AbpParams};
use bucklebot_microbot::noise::NoiseStream;
use bucklebot_microbot::observables::{
    local_exponent, log_lags, long_time_exponent, msd, positions, MsdPoint,
};
use bucklebot_microbot::Pose;
use nalgebra::{Complex, Vector2};

/// `runs` free trajectories (positions at every step) of microbot 0 in experiment `seed`, each
/// from a random initial angle.
fn ensemble(seed: u64, p: &AbpParams, dt: f64, steps: usize, runs: u64) -> Vec<Vec<Vector2<f64>>> {
    (0..runs)
        .map(|run| {
            let mut noise = NoiseStream::new(seed, run, 0);
            let angle = 2.0 * std::f64::consts::PI * noise.uniform();
            positions(&simulate_free(Pose::new(0.0, 0.0, angle), p, dt, steps, 1, &mut noise).unwrap())
        })
        .collect()
}

/// Composite Simpson rule on [0, 1] for a complex integrand.
fn simpson(f: impl Fn(f64) -> Complex<f64>) -> Complex<f64> {
    let n = 2000;
    let h = 1.0 / f64::from(n);
    let mut s = f(0.0) + f(1.0);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += f(f64::from(i) * h) * w;
    }
    s * (h / 3.0)
}

/// The exact MSD after `k` steps of `step_overdamped` (ψ linear within a step, exact Brownian ψ
/// at the steps). With θ = ω_b dt, a = D_r dt, Δ ~ N(θ, 2a), g(Δ) = (e^{iΔ} − 1)/(iΔ):
/// MSD_k = v²dt² [k E|g|² + 2 Re Σ_{j=1}^{k−1} (k − j) E[g]² c^{j−1}] + 4 D_t k dt, c = e^{iθ − a}.
fn scheme_msd(k: usize, p: &AbpParams, dt: f64) -> f64 {
    let (theta, a) = (p.bias_rate * dt, p.rot_diffusion * dt);
    let g = simpson(|u| Complex::new(-a * u * u, theta * u).exp());
    let g2 = simpson(|u| Complex::new(2.0 * (1.0 - u) * (theta * u).cos() * (-a * u * u).exp(), 0.0)).re;
    let c = Complex::new(-a, theta).exp();
    let mut cross = Complex::new(0.0, 0.0);
    let mut cj = Complex::new(1.0, 0.0);
    for j in 1..k {
        cross += cj * (k - j) as f64;
        cj *= c;
    }
    let kf = k as f64;
    p.speed * p.speed * dt * dt * (kf * g2 + 2.0 * (g * g * cross).re) + 4.0 * p.trans_diffusion * kf * dt
}

/// Checks every lag against both references; returns the worst |z| against the scheme.
fn check(points: &[MsdPoint], p: &AbpParams, dt: f64, continuous: impl Fn(f64) -> f64) -> f64 {
    let mut worst: f64 = 0.0;
    for pt in points {
        let t = pt.lag as f64 * dt;
        let exact = continuous(t);
        let scheme = scheme_msd(pt.lag, p, dt);
        let z = (pt.msd - scheme) / pt.stderr;
        eprintln!(
            "t = {t:7.3}  msd = {:.6e}  continuous = {exact:.6e}  scheme/continuous − 1 = {:+.2e}  z(scheme) = {z:+.2}",
            pt.msd,
            scheme / exact - 1.0
        );
        assert!(z.abs() < 4.0, "t = {t}: {} vs scheme {scheme} ± {}", pt.msd, pt.stderr);
        let weak = 0.5 * p.rot_diffusion * dt * exact;
        assert!((scheme - exact).abs() <= weak, "t = {t}: weak error {} > {weak}", scheme - exact);
        assert!(
            (pt.msd - exact).abs() < 4.0 * pt.stderr + weak,
            "t = {t}: {} vs {exact} ± {}",
            pt.msd,
            pt.stderr
        );
        worst = worst.max(z.abs());
    }
    worst
}

#[test]
fn free_msd_matches_closed_form_with_and_without_translational_noise() {
    // Units with v = 1, D_r = 1; 400 runs × 2000 steps, lags from dt to 10/D_r.
    let dt = 0.01;
    for &d_t in &[0.0, 0.25] {
        let p = AbpParams { trans_diffusion: d_t, ..AbpParams::new(1.0, 1.0) };
        let trajs = ensemble(11, &p, dt, 2000, 400);
        let pts = msd(&trajs, &log_lags(1000, 12));
        assert_eq!(pts[0].samples, 400 * 2000);
        check(&pts, &p, dt, |t| msd_closed_form(t, 1.0, 1.0, d_t));

        if d_t <= 0.0 {
            // Short times: ballistic, exponent 2 (the closed form gives 2 − D_r t/3 + …).
            let short: Vec<&MsdPoint> = pts.iter().filter(|q| q.lag <= 5).collect();
            let t: Vec<f64> = short.iter().map(|q| q.lag as f64 * dt).collect();
            let m: Vec<f64> = short.iter().map(|q| q.msd).collect();
            for a in local_exponent(&t, &m).unwrap() {
                assert!((a - 2.0).abs() < 0.03, "short-time exponent {a}");
            }
        }
    }
}

#[test]
fn long_time_exponent_tends_to_one() {
    // 100 runs × 4000 steps of dt = 0.05/D_r: lags up to 100/D_r.
    let dt = 0.05;
    let p = AbpParams::new(1.0, 1.0);
    let trajs = ensemble(12, &p, dt, 4000, 100);
    let pts = msd(&trajs, &log_lags(2000, 16));
    let t: Vec<f64> = pts.iter().map(|q| q.lag as f64 * dt).collect();
    let m: Vec<f64> = pts.iter().map(|q| q.msd).collect();
    let alpha = long_time_exponent(&t, &m, 20.0).unwrap();
    let exact: Vec<f64> = t.iter().map(|&x| msd_closed_form(x, 1.0, 1.0, 0.0)).collect();
    let alpha_exact = long_time_exponent(&t, &exact, 20.0).unwrap();
    eprintln!("long-time exponent: simulated {alpha:.4}, closed form {alpha_exact:.4}");
    assert!((alpha_exact - 1.0).abs() < 0.05);
    assert!((alpha - 1.0).abs() < 0.1, "long-time exponent {alpha}");
    // The local exponent falls from 2 to 1 across t ~ 1/D_r.
    let local = local_exponent(&t, &m).unwrap();
    assert!(local[0] > 1.9 && local[local.len() - 1] < 1.2, "{local:?}");
}

#[test]
fn biased_noisy_msd_matches_circle_swimmer_closed_form() {
    let dt = 0.01;
    let p = AbpParams { bias_rate: 2.0, trans_diffusion: 0.01, ..AbpParams::new(1.0, 0.2) };
    let trajs = ensemble(13, &p, dt, 2000, 200);
    let pts = msd(&trajs, &log_lags(1000, 10));
    check(&pts, &p, dt, |t| msd_closed_form_biased(t, 1.0, 0.2, 2.0, 0.01));
}

#[test]
fn scheme_weak_error_is_first_order_in_dt() {
    // Relative deviation of the discrete scheme from the closed form at fixed physical lags:
    // between D_r·dt/6 (one step) and D_r·dt/3 (many steps) to leading order, so first order in
    // dt and below the D_r·dt/2 documented on step_overdamped.
    for &t in &[0.1f64, 1.0, 5.0] {
        for &dt in &[0.1f64, 0.05, 0.025, 0.0125] {
            let p = AbpParams::new(1.0, 1.0);
            let k = (t / dt).round() as usize;
            let rel = scheme_msd(k, &p, dt) / msd_closed_form(t, 1.0, 1.0, 0.0) - 1.0;
            assert!(rel >= dt / 8.0 && rel <= dt / 2.0, "t = {t}, dt = {dt}: {rel}");
        }
    }
}
