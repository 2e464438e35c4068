//! Prints the cost of a 1000-point continuation sweep: `cargo run --release -p bucklebot-elastica --example sweep_stats`.
use bucklebot_elastica::{Continuation, ElasticaError, SteadyConfig};
use std::time::Instant;

fn main() -> Result<(), ElasticaError> {
    for (degree, tol) in [(20, 1e-12), (14, 1e-10), (14, 1e-6)] {
        let config = SteadyConfig { degree, tol, ..Default::default() };
        let forces: Vec<f64> = (0..1000).map(|i| 10.0 * 100f64.powf(i as f64 / 999.0)).collect();
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..20 {
            let mut c = Continuation::new(0.3, 1, config)?;
            let t = Instant::now();
            for &f in &forces {
                c.step(f)?;
            }
            best = best.min(t.elapsed().as_secs_f64());
            last = Some(c);
        }
        if let Some(c) = last {
            println!(
                "degree {degree} tol {tol:e}: best {:.2} ms, {} iterations, {} factorizations, {} cold starts",
                best * 1e3,
                c.stats.iterations,
                c.stats.factorizations,
                c.cold_starts
            );
        }
    }
    Ok(())
}
