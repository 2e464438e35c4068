//! The layers agree with each other: closed form (analytic) = collocation (elastica) = the steady
//! state a released bucklebot reaches in time (sim), and the clamped beam between the collars of
//! that moving bucklebot carries the steady internal force. The module `bench_cases` checks the
//! benchmark catalogue (`bucklebot-benches`).

use bucklebot_analytic::{onset, pinned};
use bucklebot_elastica::{onset_force, solve_steady, SteadyConfig, SteadyProblem};
use bucklebot_sim::release::{release, ReleaseOptions};

mod bench_cases;

#[test]
fn analytic_elastica_and_dynamics_agree_at_lambda_zero() {
    let force = 30.0;
    let exact = pinned::steady(force, 1).expect("exact");
    let steady = solve_steady(&SteadyProblem::new(force, 0.0), &SteadyConfig::default()).expect("steady");
    let run = release(force, 0.0, &ReleaseOptions::default()).expect("release");
    assert!((steady.psi - exact.psi).abs() < 1e-10);
    assert!((steady.width - exact.width).abs() < 1e-10);
    assert!((run.psi - exact.psi).abs() < 1e-4, "{} vs {}", run.psi, exact.psi);
    assert!((run.v_over_vf - exact.v_over_vf).abs() < 1e-4);
    // The beam of the moving bucklebot is compressed by n = (−𝓕 cos ψ, 0) in the frame of its chord.
    let n = run.state.beams[0].n;
    let chord = run.state.poses[1].position - run.state.poses[0].position;
    let along = n.dot(&chord.normalize());
    assert!((along - steady.axial_force).abs() < 1e-3 * force, "{along} vs {}", steady.axial_force);
}

#[test]
fn onset_is_the_same_in_every_layer() {
    for lambda in [0.0, 0.5, 1.5] {
        let analytic = onset::critical_force(lambda).expect("f_c");
        let discrete = onset_force(lambda, 1, &SteadyConfig::default()).expect("onset");
        assert!((analytic - discrete).abs() < 1e-9 * analytic);
        // Just below onset a released bucklebot straightens; just above it buckles. (At the
        // default step, 0.02 ℓ/V_f. With 0.05 ℓ/V_f backward Euler holds the λ = 0 bucklebot at
        // 1.2 f_c on the unstable straight state: see docs/SIMULATION.md, "Known limitation".)
        let options = ReleaseOptions { duration: 400.0, ..Default::default() };
        let below = release(0.9 * analytic, lambda, &options).expect("below");
        let above = release(1.2 * analytic, lambda, &options).expect("above");
        assert!(below.psi.abs() < 1e-3, "λ {lambda}: ψ = {}", below.psi);
        assert!(
            (above.psi - above.psi_steady).abs() < 1e-3 && above.psi_steady > 0.1,
            "λ {lambda}: ψ = {}",
            above.psi
        );
    }
}
