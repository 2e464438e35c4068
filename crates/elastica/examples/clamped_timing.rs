//! Times one clamped solve (warm-started, as in a time step) for each discretization and prints
//! its error against the steady arch: `cargo run --release -p bucklebot-elastica --example clamped_timing`.
use bucklebot_elastica::*;
use nalgebra::Vector2;
use std::time::Instant;

fn main() -> Result<(), ElasticaError> {
    let state = solve_steady(&SteadyProblem::new(100.0, 0.3), &SteadyConfig::default())?;
    let problem =
        ClampedProblem::new(Vector2::zeros(), state.psi, Vector2::new(state.width, 0.0), -state.psi);
    println!("discretization, error in n_x / 𝓕, median µs per warm solve (end moved by 1e-4)");
    let cases = [
        Discretization::Spectral { degree: 16 },
        Discretization::Spectral { degree: 24 },
        Discretization::Spectral { degree: 32 },
        Discretization::FiniteDifference { segments: 64 },
        Discretization::FiniteDifference { segments: 256 },
        Discretization::FiniteDifference { segments: 1024 },
    ];
    for discretization in cases {
        let mut solver = ClampedSolver::new(ClampedConfig { discretization, ..Default::default() })?;
        let base = solver.solve(&problem, None)?;
        let error = (base.n_start.x - state.axial_force).abs() / 100.0;
        let mut times = Vec::new();
        for k in 0..201 {
            let mut moved = problem.clone();
            moved.r_end.x -= 1e-4 * (k % 2) as f64;
            let t = Instant::now();
            let sol = solver.solve(&moved, Some(&base))?;
            times.push(t.elapsed().as_secs_f64() * 1e6);
            if k == 1 {
                print!("[{} it] ", sol.stats.iterations);
            }
            std::hint::black_box(sol);
        }
        times.sort_by(f64::total_cmp);
        println!("{discretization:?}: {error:.2e}, {:.2} µs", times[times.len() / 2]);
    }
    Ok(())
}
