//! MODEL.md §5 check values and the closed forms of SI Sections E–F.

#![allow(clippy::unwrap_used)] // tests may panic on failure
#![allow(clippy::float_cmp)] // exact values (θ(½) = 0, ψ = 0 below onset, …) are part of the contract

use approx::assert_relative_eq;
use bucklebot_analytic::euler::{euler_load, EndConditions};
use bucklebot_analytic::onset::{critical_force, critical_force_mode, lambda_at_onset};
use bucklebot_analytic::pinned::{force_from_psi, psi_from_force, steady, theta, width_from_psi};
use bucklebot_analytic::slit::min_slit_width;
use bucklebot_analytic::AnalyticError;
use core::f64::consts::{FRAC_PI_2, PI};

const PI2: f64 = PI * PI;

#[test]
fn euler_loads() {
    assert_relative_eq!(euler_load(EndConditions::PinnedPinned), PI2, max_relative = 1e-15);
    assert_relative_eq!(euler_load(EndConditions::ClampedClamped), 4.0 * PI2, max_relative = 1e-15);
    assert_relative_eq!(euler_load(EndConditions::ClampedFree), PI2 / 4.0, max_relative = 1e-15);
}

#[test]
fn pinned_force_check_values() {
    // 𝓕 cos ψ = 11.367 at ψ = 60°.
    let psi = PI / 3.0;
    let at60 = force_from_psi(psi, 1).unwrap() * psi.cos();
    assert!((at60 - 11.367).abs() < 5e-4, "{at60}");
    assert_relative_eq!(at60, 11.367_017_035_003_174, max_relative = 1e-14);
    // 𝓕 cos ψ → 13.750 as ψ → 90° (ψ = π/2 itself needs infinite force).
    let psi = FRAC_PI_2 - 1e-9;
    let at90 = force_from_psi(psi, 1).unwrap() * psi.cos();
    assert!((at90 - 13.750).abs() < 5e-4, "{at90}");
    // ψ → 0 gives π², and mode j starts at (2j − 1)² π².
    for j in 1..=4 {
        let n2 = ((2 * j - 1) * (2 * j - 1)) as f64;
        assert_relative_eq!(force_from_psi(0.0, j).unwrap(), n2 * PI2, max_relative = 1e-15);
        assert_relative_eq!(force_from_psi(1e-8, j).unwrap(), n2 * PI2, max_relative = 1e-15);
    }
}

#[test]
fn onset_check_values() {
    assert_relative_eq!(critical_force(0.0).unwrap(), PI2, max_relative = 1e-15);
    // Printed digits of MODEL.md §5 (4 decimals) …
    for (lambda, printed) in [(0.1, 8.1667), (0.3, 5.9531), (1.0, 2.9607)] {
        let fc = critical_force(lambda).unwrap();
        assert!((fc - printed).abs() <= 5e-5, "f_c({lambda}) = {fc}, printed {printed}");
    }
    // … and mpmath references (findroot of cot x = λ x at 30 digits, rounded to 16).
    for (lambda, reference) in
        [(0.1, 8.166_678_035_787_666), (0.3, 5.953_131_664_269_007), (1.0, 2.960_695_537_579_868)]
    {
        assert_relative_eq!(critical_force(lambda).unwrap(), reference, max_relative = 1e-14);
    }
}

#[test]
fn onset_large_lambda_tends_to_four_over_lambda() {
    let mut previous_gap = f64::INFINITY;
    for lambda in [1e1, 1e2, 1e4, 1e6, 1e8, 1e12] {
        let fc = critical_force(lambda).unwrap();
        let gap = (fc * lambda - 4.0).abs();
        // Next order: f_c = 4/(λ + 1/3) + O(λ⁻³), so f_c λ − 4 ≈ −4/(3λ).
        assert!(gap <= 1.5 / lambda + 1e-14, "λ = {lambda}: f_c λ = {}", fc * lambda);
        assert!(gap < previous_gap);
        previous_gap = gap;
        assert_relative_eq!(fc, 4.0 / (lambda + 1.0 / 3.0), max_relative = 0.1 / lambda.powi(2));
    }
}

#[test]
fn onset_higher_modes() {
    for j in 1..=5 {
        let n2 = ((2 * j - 1) * (2 * j - 1)) as f64;
        assert_relative_eq!(critical_force_mode(0.0, j).unwrap(), n2 * PI2, max_relative = 1e-15);
        for lambda in [0.01, 0.3, 2.0, 100.0] {
            let fc = critical_force_mode(lambda, j).unwrap();
            let x = 0.5 * fc.sqrt();
            let c = (j - 1) as f64 * PI;
            assert!(x > c && x < c + FRAC_PI_2, "mode {j}, λ = {lambda}: x = {x}");
            assert!((1.0 / x.tan() - lambda * x).abs() < 1e-12 * (1.0 + lambda * x));
            // Onset is lowered by the microbot length.
            assert!(fc < n2 * PI2);
        }
    }
    // Each mode onsets above the previous one.
    for lambda in [0.0, 0.5, 5.0] {
        let f: Vec<f64> = (1..=4).map(|j| critical_force_mode(lambda, j).unwrap()).collect();
        assert!(f.windows(2).all(|w| w[0] < w[1]));
    }
}

#[test]
fn onset_is_inverse_of_lambda_at_onset() {
    assert!(lambda_at_onset(PI2).abs() < 1e-15);
    assert_eq!(lambda_at_onset(0.0), f64::INFINITY);
    assert!(lambda_at_onset(-1.0).is_nan());
    assert!(lambda_at_onset(f64::NAN).is_nan());
    assert!(lambda_at_onset(f64::INFINITY).is_nan());
    // The misprinted form 2 cot(√(f/2))/√f would not vanish at π².
    let misprint = 2.0 / (PI2 / 2.0).sqrt().tan() / PI;
    assert!(misprint.abs() > 0.1);
}

#[test]
fn pinned_below_and_at_onset_is_straight() {
    for j in 1..=3 {
        let onset = ((2 * j - 1) * (2 * j - 1)) as f64 * PI2;
        for force in [0.0, 1.0, 0.999 * onset, onset] {
            let st = steady(force, j).unwrap();
            assert_eq!(st.psi, 0.0);
            assert_eq!(st.v_over_vf, 0.0);
            assert_relative_eq!(st.width, 1.0, max_relative = 1e-15);
            assert_eq!((st.force, st.mode), (force, j));
        }
    }
}

#[test]
fn pinned_steady_fields_are_consistent() {
    for force in [10.0, 20.0, 50.0, 100.0, 600.0, 1e4, 1e8, 1e15] {
        let st = steady(force, 1).unwrap();
        assert!(st.psi > 0.0 && st.psi < FRAC_PI_2);
        assert_eq!(st.v_over_vf, st.psi.sin());
        assert_eq!(st.width, width_from_psi(st.psi));
        // 𝓕 → ψ → 𝓕: one ulp of ψ moves 𝓕 by a relative ε tan ψ (ψ → π/2 at large 𝓕).
        let tol = 4.0 * f64::EPSILON * (1.0 + st.psi.tan());
        assert_relative_eq!(force_from_psi(st.psi, 1).unwrap(), force, max_relative = tol);
    }
    // Large 𝓕: ψ → π/2 (plateau of Fig. 2b–c), width → 2E(1/√2)/K(1/√2) − 1.
    let st = steady(1e4, 1).unwrap();
    assert!(st.v_over_vf > 0.999_99);
    assert!((st.width - 0.456_946_581_438_531).abs() < 1e-3);
}

#[test]
fn width_check_values() {
    assert_eq!(width_from_psi(0.0), 1.0);
    // 2E(m)/K(m) − 1 at m = 1/4 (ψ = 60°): E = 1.467462209339427, K = 1.685750354812596.
    let w = width_from_psi(PI / 3.0);
    assert_relative_eq!(w, 2.0 * 1.467_462_209_339_427 / 1.685_750_354_812_596 - 1.0, max_relative = 1e-14);
    for bad in [-0.1, FRAC_PI_2, 2.0, f64::NAN, f64::INFINITY] {
        assert!(width_from_psi(bad).is_nan(), "{bad}");
    }
}

#[test]
fn theta_end_values() {
    for j in 1..=4 {
        for psi in [1e-3, 0.3, 1.0, 1.5] {
            assert_relative_eq!(theta(psi, j, 0.0).unwrap(), psi, max_relative = 2e-16);
            assert_eq!(theta(psi, j, 0.5).unwrap(), 0.0);
            assert_relative_eq!(theta(psi, j, 1.0).unwrap(), -psi, max_relative = 2e-16);
        }
    }
    assert_eq!(theta(0.0, 1, 0.3).unwrap(), 0.0);
}

#[test]
fn slit_width() {
    assert_relative_eq!(min_slit_width(PI2).unwrap(), 1.0, max_relative = 1e-15);
    assert_relative_eq!(min_slit_width(400.0).unwrap(), PI / 20.0, max_relative = 1e-15);
    // Not the misprinted π²/𝓕.
    assert!((min_slit_width(400.0).unwrap() - PI2 / 400.0).abs() > 0.1);
}

fn is_invalid<T: core::fmt::Debug>(r: Result<T, AnalyticError>, expected: &str) -> bool {
    matches!(r, Err(AnalyticError::InvalidParameter { name, .. }) if name == expected)
}

#[test]
fn invalid_inputs_are_rejected() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1e-300, -1.0] {
        assert!(is_invalid(critical_force(bad), "lambda"), "{bad}");
        assert!(is_invalid(psi_from_force(bad, 1), "force"), "{bad}");
        assert!(is_invalid(steady(bad, 1), "force"), "{bad}");
        assert!(is_invalid(force_from_psi(bad, 1), "psi"), "{bad}");
        assert!(is_invalid(theta(bad, 1, 0.5), "psi"), "{bad}");
        assert!(is_invalid(theta(0.5, 1, bad), "s"), "{bad}");
        assert!(is_invalid(min_slit_width(bad), "force"), "{bad}");
    }
    assert!(is_invalid(min_slit_width(0.0), "force"));
    for bad in [FRAC_PI_2, 1.6, 3.0] {
        assert!(is_invalid(force_from_psi(bad, 1), "psi"));
        assert!(is_invalid(theta(bad, 1, 0.5), "psi"));
    }
    assert!(is_invalid(theta(0.5, 1, 1.0 + 1e-15), "s"));
    assert!(is_invalid(critical_force_mode(0.3, 0), "mode"));
    assert!(is_invalid(force_from_psi(0.3, 0), "mode"));
    assert!(is_invalid(psi_from_force(30.0, 0), "mode"));
    assert!(is_invalid(steady(30.0, 0), "mode"));
    assert!(is_invalid(theta(0.3, 0, 0.5), "mode"));
    // Beyond ~1e17 the tilt rounds to π/2.
    assert!(is_invalid(psi_from_force(1e300, 1), "force"));
    assert!(is_invalid(psi_from_force(f64::MAX, 1), "force"));
    // Errors display their numbers.
    let msg = critical_force(-2.0).unwrap_err().to_string();
    assert!(msg.contains("lambda") && msg.contains("-2"), "{msg}");
}
