//! Property tests: inverses, the elastica ODE, and its width integral.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use approx::assert_relative_eq;
use bucklebot_analytic::onset::{critical_force, lambda_at_onset};
use bucklebot_analytic::pinned::{force_from_psi, psi_from_force, theta, width_from_psi};
use proptest::prelude::*;

/// Composite Simpson rule for ∫₀¹ cos θ(s) ds with `n` (even) intervals.
fn simpson_width(psi: f64, mode: usize, n: usize) -> f64 {
    let h = 1.0 / n as f64;
    let mut sum = 0.0;
    for i in 0..=n {
        let weight = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += weight * theta(psi, mode, i as f64 * h).unwrap().cos();
    }
    sum * h / 3.0
}

/// Round-trip tolerance for ψ → 𝓕 → ψ: 1e-12, plus the conditioning of ψ(𝓕) near onset.
///
/// There 𝓕 ≈ (2j − 1)²π² (1 + 5ψ²/8), so one ulp of 𝓕 (relative ε) moves ψ by ≈ 0.8 ε/ψ:
/// 1.8e-12 at ψ = 1e-4, below 1e-13 from ψ = 2e-3 on. (A scan of 60 000 ψ ∈ [1e-4, 1.5] found a
/// worst error of 4.1e-12 at ψ = 1.25e-4.)
fn psi_tolerance(psi: f64) -> f64 {
    1e-12 + 8.0 * f64::EPSILON / psi
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn lambda_at_onset_inverts_critical_force(lambda in 0.0..50.0_f64) {
        let fc = critical_force(lambda).unwrap();
        prop_assert!((lambda_at_onset(fc) - lambda).abs() <= 1e-12, "λ = {lambda}");
    }

    #[test]
    fn psi_round_trip(psi in 1e-4..1.5_f64, mode in 1..=3_usize) {
        let force = force_from_psi(psi, mode).unwrap();
        let back = psi_from_force(force, mode).unwrap();
        prop_assert!((back - psi).abs() <= psi_tolerance(psi), "ψ = {psi}, mode {mode}: {back}");
    }

    #[test]
    fn psi_round_trip_log_uniform(log_psi in (1e-4_f64).ln()..(1.5_f64).ln(), mode in 1..=3_usize) {
        // Samples the ill-conditioned end near onset that a uniform ψ rarely reaches.
        let psi = log_psi.exp();
        let force = force_from_psi(psi, mode).unwrap();
        let back = psi_from_force(force, mode).unwrap();
        prop_assert!((back - psi).abs() <= psi_tolerance(psi), "ψ = {psi}, mode {mode}: {back}");
    }

    #[test]
    fn force_round_trip(excess in 1e-6..1e4_f64, mode in 1..=3_usize) {
        // 𝓕 → ψ → 𝓕 to a few ulp of ψ; one ulp of ψ moves 𝓕 by a relative ε tan ψ.
        let onset = ((2 * mode - 1) * (2 * mode - 1)) as f64 * core::f64::consts::PI.powi(2);
        let force = onset * (1.0 + excess);
        let psi = psi_from_force(force, mode).unwrap();
        prop_assert!(psi > 0.0);
        let back = force_from_psi(psi, mode).unwrap();
        let tol = 4.0 * f64::EPSILON * (1.0 + psi.tan());
        prop_assert!(((back - force) / force).abs() <= tol, "𝓕 = {force}: {back}");
    }

    #[test]
    fn width_decreases_in_psi(a in 0.0..1.57_f64, b in 0.0..1.57_f64) {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let (wl, wh) = (width_from_psi(lo), width_from_psi(hi));
        prop_assert!(wh > 0.0 && wl <= 1.0);
        prop_assert!(wh <= wl, "w({lo}) = {wl}, w({hi}) = {wh}");
    }

    #[test]
    fn theta_solves_the_pendulum_equation(
        psi in 0.05..1.55_f64, mode in 1..=3_usize, s in 0.01..0.99_f64
    ) {
        // θ'' = −𝓕 cos ψ sin θ by central differences (truncation ~ h² θ''''/12).
        let p = force_from_psi(psi, mode).unwrap() * psi.cos();
        let h = 2e-4;
        let t = |s: f64| theta(psi, mode, s).unwrap();
        let second = (t(s + h) - 2.0 * t(s) + t(s - h)) / (h * h);
        let rhs = -p * t(s).sin();
        prop_assert!((second - rhs).abs() <= 1e-5 * p, "{second} vs {rhs}");
        // and θ'(0) = 0 (pinned end, no moment): one-sided, θ even about s = 0.
        let slope0 = (t(h) - t(0.0)) / h;
        prop_assert!(slope0.abs() <= p * h);
    }
}

#[test]
fn width_integral_matches_closed_form() {
    for mode in 1..=3 {
        for psi in [0.01, 0.4, 1.0, 1.3, 1.55] {
            let w = simpson_width(psi, mode, 2000);
            assert!((w - width_from_psi(psi)).abs() <= 1e-9, "ψ = {psi}, mode {mode}: {w}");
        }
    }
}

#[test]
fn theta_is_monotone_for_mode_one_and_has_2j_minus_1_half_waves() {
    for psi in [0.2, 1.0, 1.5] {
        let values: Vec<f64> = (0..=400).map(|i| theta(psi, 1, f64::from(i) / 400.0).unwrap()).collect();
        assert!(values.windows(2).all(|w| w[1] < w[0]));
        for mode in 1..=4_usize {
            // Zeros of θ at s = (2i − 1)/(2(2j − 1)), i = 1..=2j − 1.
            let n = 2 * mode - 1;
            for i in 1..=n {
                let s = (2 * i - 1) as f64 / (2 * n) as f64;
                assert!(theta(psi, mode, s).unwrap().abs() < 1e-14);
            }
            // Extremes ±ψ at s = i/(2j − 1).
            for i in 0..=n {
                let s = i as f64 / n as f64;
                let expected = if i % 2 == 0 { psi } else { -psi };
                assert_relative_eq!(theta(psi, mode, s).unwrap(), expected, max_relative = 1e-14);
            }
        }
    }
}
