//! Onset and period of the tail's self-oscillation: `cargo run --release -p bucklebot-sim --example tail_onset`.
use bucklebot_sim::tail::{critical_force, critical_force_by_simulation, stability, TailOptions};
use bucklebot_sim::SimError;

fn main() -> Result<(), SimError> {
    let options = TailOptions { duration: 100.0, ..Default::default() };
    for lambda in [0.1, 0.3] {
        for force in [5.0, 10.0, 20.0, 30.0, 40.0, 60.0, 100.0, 200.0] {
            let s = stability(force, lambda, 1e-3, &options)?;
            println!(
                "λ {lambda} 𝓕 {force}: growth {:.3e}, amplitude {:.3}, period {:?} T_o",
                s.growth, s.amplitude, s.period
            );
        }
    }
    for lambda in [0.05, 0.1, 0.3] {
        let fc = critical_force(lambda, &options)?;
        let simulated = critical_force_by_simulation(lambda, 5.0, 200.0, 1e-3, &options);
        println!("critical 𝓕 at λ = {lambda}: {fc:.6} (eigenvalues), {simulated:?} (bisection on simulated growth)");
    }
    Ok(())
}
