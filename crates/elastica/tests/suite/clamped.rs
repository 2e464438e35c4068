//! The clamped solver against the steady arch, a sub-beam cut at a nodal load, and its
//! convergence order under refinement.

use bucklebot_elastica::{
    solve_steady, ClampedConfig, ClampedProblem, ClampedSolution, ClampedSolver, Discretization, NodalLoad,
    SteadyConfig, SteadyProblem,
};
use nalgebra::Vector2;

fn spectral(degree: usize) -> ClampedSolver {
    ClampedSolver::new(ClampedConfig {
        discretization: Discretization::Spectral { degree },
        ..Default::default()
    })
    .expect("config")
}

fn fd(segments: usize) -> ClampedSolver {
    ClampedSolver::new(ClampedConfig {
        discretization: Discretization::FiniteDifference { segments },
        ..Default::default()
    })
    .expect("config")
}

/// The clamped problem whose solution is the steady arch at (𝓕, λ).
fn arch_problem(force: f64, lambda: f64) -> (ClampedProblem, bucklebot_elastica::SteadyState) {
    let state = solve_steady(&SteadyProblem::new(force, lambda), &SteadyConfig::default()).expect("steady");
    let problem =
        ClampedProblem::new(Vector2::zeros(), state.psi, Vector2::new(state.width, 0.0), -state.psi);
    (problem, state)
}

#[test]
fn spectral_clamped_reproduces_the_steady_arch() {
    for (force, lambda) in [(20.0, 0.0), (100.0, 0.3), (800.0, 1.0)] {
        let (problem, state) = arch_problem(force, lambda);
        let sol = spectral(32).solve(&problem, None).expect("clamped");
        assert!(
            (sol.n_start.x - state.axial_force).abs() < 1e-8 * force,
            "n_x {} vs {}",
            sol.n_start.x,
            state.axial_force
        );
        assert!(sol.n_start.y.abs() < 1e-8 * force);
        assert!((sol.m_start - state.end_moment).abs() < 1e-7 * (1.0 + state.end_moment.abs()));
        assert!((sol.m_end - state.end_moment).abs() < 1e-7 * (1.0 + state.end_moment.abs()));
        let end = sol.r[sol.r.len() - 1];
        assert!((end - problem.r_end).norm() < 1e-12);
    }
}

fn errors_vs_steady(force: f64, lambda: f64, segments: &[usize]) -> Vec<f64> {
    let (problem, state) = arch_problem(force, lambda);
    segments
        .iter()
        .map(|&n| {
            let sol = fd(n).solve(&problem, None).expect("fd");
            ((sol.n_start.x - state.axial_force).abs() + (sol.m_start - state.end_moment).abs()) / force
        })
        .collect()
}

#[test]
fn finite_differences_converge_at_second_order() {
    let segments = [16, 32, 64, 128, 256];
    for (force, lambda) in [(30.0, 0.0), (200.0, 0.5)] {
        let errors = errors_vs_steady(force, lambda, &segments);
        let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        println!("𝓕 = {force}, λ = {lambda}: errors {errors:?}, observed orders {orders:?}");
        for order in &orders[1..] {
            assert!((order - 2.0).abs() < 0.15, "order {order}");
        }
    }
}

fn solution_at(sol: &ClampedSolution, s: f64) -> (Vector2<f64>, f64) {
    let k = sol.s.iter().position(|&x| (x - s).abs() < 1e-12).expect("node at s");
    (sol.r[k], sol.theta[k])
}

#[test]
fn a_nodal_load_splits_the_beam_into_two_load_free_beams() {
    // Arch pressed at mid-span by a point force. Cut at s = ½: each half is a load-free clamped
    // beam of length ½; rescaled to unit length its force is n/4 (θ'' scales with ℓ²), so n = 4 n_unit.
    let (mut problem, _) = arch_problem(60.0, 0.2);
    let load = Vector2::new(3.0, -25.0);
    problem.loads.push(NodalLoad { s: 0.5, force: load });
    // Each loaded solution's left half against a load-free spectral solve of that half (with the
    // solution's own mid-point as the clamped end): the gap closes at O(h²).
    let mut gaps = Vec::new();
    for n in [64, 128, 256] {
        let sol = fd(n).solve(&problem, None).expect("loaded fd");
        assert!((sol.n_start - sol.n_end - load).norm() < 1e-12, "n jumps by the load");
        let (r_mid, theta_mid) = solution_at(&sol, 0.5);
        let half = ClampedProblem::new(2.0 * problem.r_start, problem.theta_start, 2.0 * r_mid, theta_mid);
        let left = spectral(40).solve(&half, None).expect("left half");
        gaps.push((4.0 * left.n_start - sol.n_start).norm());
    }
    let orders: Vec<f64> = gaps.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!("loaded beam vs cut halves: gaps {gaps:?}, orders {orders:?}");
    assert!(gaps[2] < 1e-2, "{gaps:?}");
    for order in orders {
        assert!(order > 1.8, "{order}");
    }
}

#[test]
fn warm_start_follows_the_branch_and_symbolic_factorization_is_reused() {
    let (problem, _) = arch_problem(100.0, 0.0);
    let mut solver = fd(128);
    let first = solver.solve(&problem, None).expect("first");
    assert_eq!(first.stats.symbolic_factorizations, 1);
    let mut moved = problem.clone();
    moved.r_end.x -= 0.01;
    let second = solver.solve(&moved, Some(&first)).expect("second");
    assert_eq!(second.stats.symbolic_factorizations, 0, "symbolic analysis reused");
    assert!(second.stats.iterations <= 4, "warm start: {} iterations", second.stats.iterations);
    assert!(second.n_start.x < first.n_start.x, "more compression");
    // The mirror-image (down-buckled) branch is a solution too, reached from a mirrored guess.
    let mirrored =
        ClampedProblem::new(Vector2::zeros(), -problem.theta_start, problem.r_end, problem.theta_end.abs());
    let down = solver.solve(&mirrored, None).expect("mirror");
    assert!((down.n_start.x - first.n_start.x).abs() < 1e-9);
}

#[test]
fn bad_input_is_an_error() {
    let mut solver = spectral(16);
    let too_far = ClampedProblem::new(Vector2::zeros(), 0.0, Vector2::new(1.2, 0.0), 0.0);
    assert!(solver.solve(&too_far, None).is_err());
    let nan = ClampedProblem::new(Vector2::new(f64::NAN, 0.0), 0.0, Vector2::new(0.5, 0.0), 0.0);
    assert!(solver.solve(&nan, None).is_err());
    let mut loaded = ClampedProblem::new(Vector2::zeros(), 0.3, Vector2::new(0.9, 0.0), -0.3);
    loaded.loads.push(NodalLoad { s: 0.5, force: Vector2::new(0.0, 1.0) });
    assert!(solver.solve(&loaded, None).is_err(), "spectral refuses nodal loads");
    loaded.loads[0].s = 1.0;
    assert!(fd(32).solve(&loaded, None).is_err(), "loads strictly inside");
    assert!(ClampedSolver::new(ClampedConfig {
        discretization: Discretization::Spectral { degree: 2 },
        ..Default::default()
    })
    .is_err());
}
