//! Newton cost per step of a noisy bucklebot (𝓕 = 40, paper microbots, Δt = 1 ms):
//! `cargo run --release -p bucklebot-sim --example step_stats`.
use bucklebot_sim::release::release_state;
use bucklebot_sim::{BodyParams, SimError, Stepper, StepperConfig, System};

fn main() -> Result<(), SimError> {
    // 𝓕 = 40, λ = 0.296, D_r T_o = 30.3: the paper's microbots on a 0.191 mm beam (T_o ≈ 39 s).
    let body = BodyParams { rot_diffusion: 30.3, ..BodyParams::new(40.0, 0.296) };
    let dt = 1e-3 / 39.4;
    for (name, config) in [
        ("default", StepperConfig::default()),
        ("tol 1e-8", StepperConfig { tol: 1e-8, ..Default::default() }),
        ("degree 12", StepperConfig { degree: 12, ..Default::default() }),
        ("full Newton", StepperConfig { reuse_jacobian: false, ..Default::default() }),
    ] {
        for noise in [None, Some((1, 0))] {
            let mut stepper = Stepper::new(System::bucklebot(body), config, noise)?;
            let mut state = release_state(&mut stepper, 0.05)?;
            stepper.advance(&mut state, 0.05, dt)?;
            let before = stepper.stats;
            let t = std::time::Instant::now();
            for _ in 0..2000 {
                stepper.step(&mut state, dt)?;
            }
            let us = t.elapsed().as_secs_f64() * 1e6 / 2000.0;
            println!(
                "{name:12} noise {:5}: {:.2} µs/step, {:.2} iterations, {:.2} factorizations per step",
                noise.is_some(),
                us,
                (stepper.stats.iterations - before.iterations) as f64 / 2000.0,
                (stepper.stats.factorizations - before.factorizations) as f64 / 2000.0
            );
        }
    }
    Ok(())
}
