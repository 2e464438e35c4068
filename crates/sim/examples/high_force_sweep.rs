//! Can any physical input make the noisy 𝓕 ≈ 1000 bucklebot cover ~100× less area than the
//! 𝓕 ≈ 40 one (Fig. 2d)? A sweep over the two inputs the paper leaves uncertain: the noise
//! strength (D_r = m/τ, τ = 1.3 s, m from 1/4 to 64) and the force mismatch within the pair
//! (𝓕₁/𝓕₀ = 1, 0.95, 0.85). fig2d's two beams, RUNS runs of 30 s each from the settled arch,
//! free space; prints MSD at a 10 s lag for each beam and their ratio.
//! `cargo run --release -p bucklebot-sim --example high_force_sweep -- [RUNS]`
#![allow(clippy::unwrap_used)]
use bucklebot_microbot::observables::msd;
use bucklebot_microbot::MicrobotSpec;
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::observables::center_of_mass;
use bucklebot_sim::{BodyParams, Stepper, StepperConfig, System};
use nalgebra::Vector2;

/// MSD (mm²) at a 10 s lag of the bucklebot on the beam `thickness_mm` × `length_mm`.
fn msd_10s(thickness_mm: f64, length_mm: f64, noise: f64, ratio: f64, runs: u64) -> f64 {
    let spec = MicrobotSpec::paper();
    let beam = bucklebot_elastica::BeamSpec::polyester(thickness_mm * 1e-3, length_mm * 1e-3).unwrap();
    let groups = spec.groups(beam.length_m, beam.bending_stiffness()).unwrap();
    let body = BodyParams {
        rot_diffusion: noise * BodyParams::from_groups(&groups).rot_diffusion,
        ..BodyParams::from_groups(&groups)
    };
    let t_o = groups.t_overdamped_s;
    let (dt, duration, sample) = (0.002 / t_o, 30.0 / t_o, 5usize);
    let quiet = BodyParams { rot_diffusion: 0.0, trans_diffusion: 0.0, ..body };
    let mut system = System::bucklebot(body);
    system.bodies[1].force *= ratio;
    let config = StepperConfig::default();
    let trajectories: Vec<Vec<Vector2<f64>>> = (0..runs)
        .map(|run| {
            let mut stepper = Stepper::new(system.clone(), config, Some((13, run))).unwrap();
            let settled =
                settled_bucklebot(quiet, config, 30.0, Vector2::zeros(), 0.5 * std::f64::consts::PI).unwrap();
            let mut state = stepper.adopt(settled);
            let mut traj = vec![center_of_mass(&state) * length_mm];
            let mut k = 0;
            while state.time < duration - 1e-12 {
                stepper.step(&mut state, dt).unwrap();
                k += 1;
                if k % sample == 0 {
                    traj.push(center_of_mass(&state) * length_mm);
                }
            }
            traj
        })
        .collect();
    let lag = (10.0 / (0.002 * sample as f64)).round() as usize;
    msd(&trajectories, &[lag])[0].msd
}

fn main() {
    let runs: u64 = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(4);
    println!("noise ×, force ratio, MSD(10 s) 𝓕≈40 (mm²), MSD(10 s) 𝓕≈1000 (mm²), ratio");
    for noise in [0.25, 1.0, 4.0, 16.0, 64.0] {
        for ratio in [1.0, 0.95, 0.85] {
            let low = msd_10s(0.191, 152.0, noise, ratio, runs);
            let high = msd_10s(0.102, 297.0, noise, ratio, runs);
            println!("{noise}, {ratio}, {low:.4e}, {high:.4e}, {:.2}", low / high);
        }
    }
}
