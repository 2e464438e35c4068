//! Does contact between the microbots and the beam change the noisy bucklebot at 𝓕 ≈ 1000?
//! Fig. 2d's two beams (the paper's microbots with D_r = 1/1.3 s; 0.191 mm × 152 mm, 𝓕 ≈ 40, and
//! 0.102 mm × 297 mm, 𝓕 ≈ 1000) run for 30 s from the settled arch, in free space (no contact)
//! and in a 20 m × 20 m room whose walls are never reached (so only microbot–microbot,
//! beam–microbot and beam–beam contact act), with the same noise streams; prints the centre's
//! MSD at a 10 s lag (mean over runs and start times) and the range of ψ.
//! `cargo run --release -p bucklebot-sim --example contact_at_high_force -- [RUNS]`
#![allow(clippy::unwrap_used)]
use bucklebot_contact::World;
use bucklebot_microbot::observables::msd;
use bucklebot_microbot::MicrobotSpec;
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::observables::{bending_angle, center_of_mass};
use bucklebot_sim::{BodyParams, Environment, Stepper, StepperConfig, System};
use nalgebra::Vector2;

const ROOM: &str = "unit = \"mm\"\nname = \"far_walls\"\ndescription = \"20 m room\"\n\
                    [[rectangle]]\nmin = [-10000.0, -10000.0]\nmax = [10000.0, 10000.0]\n";

fn main() {
    let runs: u64 = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(4);
    let spec = MicrobotSpec::paper();
    for (thickness_mm, length_mm) in [(0.191, 152.0), (0.102, 297.0)] {
        let beam = bucklebot_elastica::BeamSpec::polyester(thickness_mm * 1e-3, length_mm * 1e-3).unwrap();
        let groups = spec.groups(beam.length_m, beam.bending_stiffness()).unwrap();
        let body = BodyParams::from_groups(&groups);
        let t_o = groups.t_overdamped_s;
        let (dt, duration, sample) = (0.002 / t_o, 30.0 / t_o, 5usize);
        let quiet = BodyParams { rot_diffusion: 0.0, trans_diffusion: 0.0, ..body };
        for contact in [false, true] {
            let mut trajectories = Vec::new();
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for run in 0..runs {
                let config =
                    if contact { StepperConfig::for_contact(body.force) } else { StepperConfig::default() };
                let mut stepper = Stepper::new(System::bucklebot(body), config, Some((11, run))).unwrap();
                if contact {
                    let world = World::from_toml_str(ROOM).unwrap().in_beam_lengths(length_mm).unwrap();
                    stepper = stepper.with_environment(Environment::for_lambda(world, body.lambda).unwrap());
                }
                let settled =
                    settled_bucklebot(quiet, config, 30.0, Vector2::zeros(), 0.5 * std::f64::consts::PI)
                        .unwrap();
                let mut state = stepper.adopt(settled);
                let mut traj = vec![center_of_mass(&state) * length_mm];
                let mut k = 0;
                while state.time < duration - 1e-12 {
                    stepper.step(&mut state, dt).unwrap();
                    k += 1;
                    if k % sample == 0 {
                        traj.push(center_of_mass(&state) * length_mm);
                        let psi = bending_angle(&state);
                        lo = lo.min(psi);
                        hi = hi.max(psi);
                    }
                }
                trajectories.push(traj);
            }
            let lag = (10.0 / (0.002 * sample as f64)).round() as usize;
            let m = msd(&trajectories, &[lag]);
            println!(
                "𝓕 = {:.1} ({thickness_mm} mm × {length_mm} mm), {}: MSD(10 s) = {:.4e} mm², ψ in [{lo:.2}, {hi:.2}]",
                body.force,
                if contact { "with contact" } else { "free space" },
                m[0].msd
            );
        }
    }
}
