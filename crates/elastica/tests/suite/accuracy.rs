//! Accuracy of the steady solver against the exact λ = 0 elastica and the onset formula,
//! and its convergence under refinement. `--nocapture` prints the measured errors.

use bucklebot_analytic::{onset, pinned};
use bucklebot_elastica::{onset_force, solve_steady, sweep, SteadyConfig, SteadyProblem, SteadySolver};
use proptest::prelude::*;

fn log_forces(from: f64, to: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| from * (to / from).powf(i as f64 / (n - 1) as f64)).collect()
}

#[test]
fn lambda_zero_matches_the_elliptic_solution_to_1e_8() {
    let config = SteadyConfig::default();
    let (mut psi_err, mut width_err) = (0.0f64, 0.0f64);
    for force in log_forces(11.0, 2000.0, 300) {
        let state = solve_steady(&SteadyProblem::new(force, 0.0), &config).expect("solves");
        let exact = pinned::steady(force, 1).expect("exact");
        assert!(state.buckled);
        psi_err = psi_err.max((state.psi - exact.psi).abs());
        width_err = width_err.max((state.width - exact.width).abs());
    }
    println!("default degree {}: max |ψ − ψ_exact| = {psi_err:.2e}, max |w − w_exact| = {width_err:.2e} (𝓕 ∈ [11, 2000])", config.degree);
    assert!(psi_err <= 1e-8 && width_err <= 1e-8);
}

#[test]
fn higher_modes_match_the_elliptic_solution() {
    let config = SteadyConfig::default();
    for mode in 2..=3 {
        let onset = ((2 * mode - 1) as f64 * std::f64::consts::PI).powi(2);
        for force in log_forces(onset * 1.1, 2000.0, 20) {
            let state =
                solve_steady(&SteadyProblem::new(force, 0.0).with_mode(mode), &config).expect("solves");
            let exact = pinned::steady(force, mode).expect("exact");
            assert_eq!(state.mode, mode);
            assert!(
                (state.psi - exact.psi).abs() < 1e-8,
                "mode {mode} 𝓕 {force}: {} vs {}",
                state.psi,
                exact.psi
            );
            assert!((state.width - exact.width).abs() < 1e-8);
        }
    }
}

#[test]
fn discrete_onset_matches_the_formula_for_lambda_in_0_2() {
    let config = SteadyConfig::default();
    let mut worst = 0.0f64;
    for i in 0..=40 {
        let lambda = 2.0 * i as f64 / 40.0;
        let discrete = onset_force(lambda, 1, &config).expect("onset");
        let exact = onset::critical_force(lambda).expect("f_c");
        worst = worst.max((discrete - exact).abs() / exact);
    }
    println!("max relative onset error over λ ∈ [0, 2]: {worst:.2e}");
    assert!(worst <= 1e-6);
}

#[test]
fn spectral_convergence_is_geometric() {
    // Error against the exact solution at 𝓕 = 200 for increasing degree: each +2 in degree
    // must divide the error by at least 3 until round-off (1e-12) is reached.
    let exact = pinned::steady(200.0, 1).expect("exact");
    let mut errors = Vec::new();
    for degree in [6, 8, 10, 12, 14] {
        let config = SteadyConfig { degree, ..Default::default() };
        let state = solve_steady(&SteadyProblem::new(200.0, 0.0), &config).expect("solves");
        errors.push((degree, (state.psi - exact.psi).abs()));
    }
    println!("degree, |ψ − ψ_exact|: {errors:?}");
    let rates: Vec<f64> = errors.windows(2).filter(|w| w[0].1 > 1e-12).map(|w| w[0].1 / w[1].1).collect();
    assert!(rates.len() >= 3, "{errors:?}");
    for rate in rates {
        assert!(rate > 3.0, "{errors:?}");
    }
}

#[test]
fn below_onset_is_straight_and_just_above_is_a_small_arch() {
    let config = SteadyConfig::default();
    for lambda in [0.0, 0.3, 1.5] {
        let fc = onset::critical_force(lambda).expect("f_c");
        let far_below = solve_steady(&SteadyProblem::new(0.5 * fc, lambda), &config).expect("solves");
        assert!(!far_below.buckled && far_below.psi.to_bits() == 0.0f64.to_bits());
        for eps in [1e-6, 1e-4, 1e-2] {
            let above = solve_steady(&SteadyProblem::new(fc * (1.0 + eps), lambda), &config).expect("solves");
            assert!(above.buckled, "λ {lambda}, 𝓕 = f_c(1 + {eps})");
            // Pitchfork: ψ² ∝ (𝓕 − f_c) just above onset.
            assert!(above.psi > 0.0 && above.psi < 10.0 * eps.sqrt(), "ψ = {}", above.psi);
        }
        // Newton started on an arch just below onset must leave it for the straight beam: the
        // amplitude q = ψ² of the continued branch crosses zero transversally, so at
        // 𝓕 = f_c(1 − ε) it converges to q ≈ −q(f_c(1 + ε)), to O(ε²).
        let mut solver = SteadySolver::new(config).expect("solver");
        for eps in [1e-3, 1e-4] {
            let above = solve_steady(&SteadyProblem::new(fc * (1.0 + eps), lambda), &config).expect("solves");
            let below = solver
                .solve_from(&SteadyProblem::new(fc * (1.0 - eps), lambda), &above, above.amplitude())
                .expect("solves");
            assert!(
                !below.buckled && below.psi.to_bits() == 0.0f64.to_bits(),
                "λ {lambda}: straight below onset"
            );
            let symmetric = (below.amplitude() + above.amplitude()).abs() / above.amplitude();
            println!(
                "λ {lambda}, ε {eps}: q above {:e}, below {:e}, asymmetry {symmetric:e}",
                above.amplitude(),
                below.amplitude()
            );
            assert!(
                below.amplitude() < 0.0 && symmetric < 3.0 * eps,
                "λ {lambda}, ε {eps}: {} vs {}",
                below.amplitude(),
                above.amplitude()
            );
        }
    }
}

#[test]
fn sweep_agrees_with_cold_solves_and_stays_on_mode_one() {
    let config = SteadyConfig::default();
    let forces = log_forces(1.0, 3000.0, 400);
    for lambda in [0.0, 0.3, 2.0] {
        let states = sweep(lambda, &forces, 1, &config).expect("sweep");
        let mut last_psi = 0.0;
        for state in &states {
            let cold = solve_steady(&SteadyProblem::new(state.force, lambda), &config).expect("cold");
            assert!((cold.psi - state.psi).abs() < 1e-10, "λ {lambda} 𝓕 {}", state.force);
            assert!(state.psi >= last_psi - 1e-12, "ψ must grow along the first branch");
            last_psi = state.psi;
        }
        assert!(states.last().is_some_and(|s| s.psi > 1.5));
    }
}

#[test]
fn steady_arch_is_symmetric_and_closes() {
    let config = SteadyConfig::default();
    for (force, lambda) in [(15.0, 0.0), (100.0, 0.3), (1500.0, 1.2)] {
        let state = solve_steady(&SteadyProblem::new(force, lambda), &config).expect("solves");
        let shape = state.shape(201);
        let last = shape[200];
        assert!((last.x - state.width).abs() < 1e-12);
        assert!(last.y.abs() < 1e-12, "y(1) = {}", last.y);
        assert!((shape[0].theta - state.psi).abs() < 1e-12 && (last.theta + state.psi).abs() < 1e-12);
        for i in 0..=100 {
            let (a, b) = (shape[i], shape[200 - i]);
            assert!((a.theta + b.theta).abs() < 1e-12, "θ(s) = −θ(1 − s)");
            assert!((a.y - b.y).abs() < 1e-12 && (a.x + b.x - state.width).abs() < 1e-12, "mirror symmetry");
        }
        // Mode 1: θ falls monotonically from ψ to −ψ.
        assert!(shape.windows(2).all(|w| w[1].theta < w[0].theta));
    }
}

/// The case proptest found (crates/elastica/tests/proptest-regressions/accuracy.txt): at
/// degree 48 the update stalls at its rounding floor, a little above the 1e-12 tolerance, and
/// Newton used to run to its 40-iteration limit and report divergence. It now stops at the floor
/// (`NewtonOptions::round_off_floor`) and agrees with the default degree to 1e-10.
#[test]
fn a_high_degree_stops_at_its_rounding_floor() {
    let lambda = 1.755453860623162;
    let fc = onset::critical_force(lambda).expect("f_c");
    let force = fc * (1.0 + 10f64.powf(-1.1226247155012672));
    let coarse =
        solve_steady(&SteadyProblem::new(force, lambda), &SteadyConfig::default()).expect("degree 20");
    let fine =
        solve_steady(&SteadyProblem::new(force, lambda), &SteadyConfig { degree: 48, ..Default::default() })
            .expect("degree 48");
    assert!(fine.stats.iterations < 10, "{:?}", fine.stats);
    assert!((fine.psi - coarse.psi).abs() < 1e-10, "{} vs {}", fine.psi, coarse.psi);
    // The fine solve says that it stopped at its floor; the default one reached the tolerance.
    assert_eq!(fine.stats.round_off_stops, 1, "{:?}", fine.stats);
    assert_eq!(coarse.stats.round_off_stops, 0, "{:?}", coarse.stats);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Over the parameter space: the default solver agrees with a much finer one to 1e-9
    /// (and with the exact solution at λ = 0), returns mode 1, and V/V_f = sin ψ.
    #[test]
    fn default_solver_is_converged_over_the_parameter_space(
        lambda in 0.0f64..2.0,
        log_excess in -5.0f64..2.5,
    ) {
        let fc = onset::critical_force(lambda).expect("f_c");
        let force = (fc * (1.0 + 10f64.powf(log_excess))).min(2000.0);
        let state = solve_steady(&SteadyProblem::new(force, lambda), &SteadyConfig::default()).expect("solves");
        let fine = solve_steady(&SteadyProblem::new(force, lambda), &SteadyConfig { degree: 48, ..Default::default() }).expect("fine");
        prop_assert!(state.buckled);
        prop_assert_eq!(state.mode, 1);
        prop_assert!((state.psi - fine.psi).abs() < 1e-9);
        prop_assert!((state.width - fine.width).abs() < 1e-9);
        prop_assert!((state.v_over_vf - state.psi.sin()).abs() < 1e-15);
        prop_assert!(state.psi < std::f64::consts::FRAC_PI_2);
    }

    /// At λ = 0, anywhere above onset: the exact elliptic solution to 1e-8.
    #[test]
    fn lambda_zero_is_exact_anywhere_above_onset(log_excess in -6.0f64..2.4) {
        let force = std::f64::consts::PI.powi(2) * (1.0 + 10f64.powf(log_excess));
        let state = solve_steady(&SteadyProblem::new(force, 0.0), &SteadyConfig::default()).expect("solves");
        let exact = pinned::steady(force, 1).expect("exact");
        prop_assert!((state.psi - exact.psi).abs() < 1e-8, "𝓕 {}: {} vs {}", force, state.psi, exact.psi);
        prop_assert!((state.width - exact.width).abs() < 1e-8);
    }

    /// Bad input is an error value, never a panic.
    #[test]
    fn invalid_input_is_rejected(bad in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), -1e3f64..-1e-12]) {
        let config = SteadyConfig::default();
        prop_assert!(solve_steady(&SteadyProblem::new(bad, 0.3), &config).is_err());
        prop_assert!(solve_steady(&SteadyProblem::new(50.0, bad), &config).is_err());
        prop_assert!(onset_force(bad, 1, &config).is_err());
    }
}
