//! Noisy bucklebot runs at a fixed physical step: how many steps need the Brownian-bridge split.
//! `cargo run --release -p bucklebot-sim --example noisy_robustness`
use bucklebot_sim::release::release_state;
use bucklebot_sim::{BodyParams, SimError, Stepper, StepperConfig, System};

fn main() -> Result<(), SimError> {
    // Paper microbots on a 0.102 mm × 100 mm beam: 𝓕 = 113.1, λ = 0.45, T_o = 73.43 s, D_r T_o = 56.5.
    let body = BodyParams { rot_diffusion: 73.43 / 1.3, ..BodyParams::new(113.08, 0.45) };
    let t_o = 73.43;
    for dt_s in [2e-3, 1e-3] {
        let dt = dt_s / t_o;
        let mut total_bridged = 0;
        let mut failed = 0;
        for seed in 0..8 {
            let mut stepper =
                Stepper::new(System::bucklebot(body), StepperConfig::default(), Some((seed, 0)))?;
            let mut state = release_state(&mut stepper, 0.05)?;
            let steps = (4.0 / dt_s) as usize;
            let mut ok = true;
            for _ in 0..steps {
                if stepper.step(&mut state, dt).is_err() {
                    ok = false;
                    break;
                }
            }
            if !ok {
                failed += 1;
            }
            total_bridged += stepper.bridged_steps();
        }
        println!("dt = {dt_s} s: 8 seeds × 4 s, {total_bridged} bridged splits, {failed} runs failed");
    }
    Ok(())
}
