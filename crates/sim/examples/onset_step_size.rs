//! Backward Euler and large steps near onset: a noise-free λ = 0 release at 1.2 f_c with
//! Δt = 0.05 and 0.02 ℓ/V_f (see docs/SIMULATION.md, "Known limitation"):
//! `cargo run --release -p bucklebot-sim --example onset_step_size`.
use bucklebot_sim::release::{release, ReleaseOptions};
use bucklebot_sim::SimError;

fn main() -> Result<(), SimError> {
    let fc = std::f64::consts::PI.powi(2);
    for dt in [0.05, 0.02] {
        let run = release(1.2 * fc, 0.0, &ReleaseOptions { duration: 400.0, dt, ..Default::default() })?;
        println!("Δt = {dt} ℓ/V_f: ψ = {:.9} (steady {:.9}), {} steps", run.psi, run.psi_steady, run.steps);
    }
    Ok(())
}
