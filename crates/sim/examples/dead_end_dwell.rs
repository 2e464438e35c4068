//! How long a noisy bucklebot stays at the closed end of a dead end, against the dead end's
//! width, the time step and the microbot–wall friction μ (the measurement behind "Dwell at a
//! closed end" in `docs/CONTACT.md`).
//!
//! The bucklebot is the one of `crates/sim/tests/suite/paths.rs` and Fig. 4a at 𝓕 ≈ 160: the paper's
//! microbots (noise D_r = 1/1.3 s) on the 0.102 mm shim cut to 119 mm (λ ≈ 0.38, steady width
//! 0.73 ℓ). It starts on its settled arch 0.45 ℓ outside a dead end 3 ℓ long and is followed until
//! its centre, having entered and come within 1.25 ℓ of the end, is back out, or until the cap.
//! The stepper's default knobs (degree 14, at most 30 Newton iterations: those of
//! `crates/sim/tests/suite/paths.rs`); every step must succeed (a failed step ends the program with its
//! error).
//!
//! `cargo run --release -p bucklebot-sim --example dead_end_dwell -- WIDTH DT MU [SEEDS] [CAP] [VEPS]`
//!
//! WIDTH in ℓ, DT in ℓ/V_f, MU the microbot–wall friction (0.5 by default in the model), SEEDS
//! noise seeds (default 6), CAP in ℓ/V_f (default 300), VEPS friction's regularization speed as
//! a fraction of V_f (default: the stepper's floor, 0.01; a vibrating contact slides like one
//! regularized on the scale of its vibration speed). Prints one line per seed (return time
//! in ℓ/V_f, or `none` at the cap) and the count of prompt returns (under 20 ℓ/V_f: the round trip
//! at the steady speed is about 6).

use bucklebot_contact::generate::dead_end;
use bucklebot_contact::geometry::Vec2;
use bucklebot_contact::world::LengthUnit;
use bucklebot_contact::World;
use bucklebot_elastica::BeamSpec;
use bucklebot_microbot::MicrobotSpec;
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::observables::center_of_mass;
use bucklebot_sim::{BodyParams, Environment, Stepper, StepperConfig, System};
use rayon::prelude::*;

fn arg(i: usize, default: Option<f64>) -> Result<f64, Box<dyn std::error::Error>> {
    match std::env::args().nth(i) {
        Some(a) => Ok(a.parse()?),
        None => default.ok_or_else(|| "usage: dead_end_dwell WIDTH DT MU [SEEDS] [CAP] [VEPS]".into()),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (width, dt_travel, mu) = (arg(1, None)?, arg(2, None)?, arg(3, None)?);
    let seeds = arg(4, Some(6.0))? as u64;
    let cap_travel = arg(5, Some(300.0))?;
    let veps = arg(6, Some(bucklebot_sim::stepper::MIN_SLIP_FRACTION))?;
    let length = 3.0;
    let length_m = 0.119;
    let beam = BeamSpec::polyester(0.102e-3, length_m)?;
    let body = BodyParams::from_groups(&MicrobotSpec::paper().groups(length_m, beam.bending_stiffness())?);
    let mut world = World::new(LengthUnit::BeamLength).with_walls(dead_end(width, length)?);
    world.params.friction.microbot_wall = mu;
    let mut env = Environment::for_lambda(world, body.lambda)?;
    env.set_slip_velocity(veps * body.force);
    let config = StepperConfig::default();
    let placed = settled_bucklebot(body, config, 30.0, Vec2::new(-0.45, 0.0), 0.0)?;
    let (dt, cap) = (dt_travel / body.force, cap_travel / body.force);
    println!(
        "width {width} ℓ, Δt {dt_travel} ℓ/V_f, μ_mw {mu}, 𝓕 = {:.1}, cap {cap_travel} ℓ/V_f",
        body.force
    );
    let results: Vec<Result<(Option<f64>, bool), String>> = (0..seeds)
        .into_par_iter()
        .map(|seed| {
            let mut stepper = Stepper::new(System::bucklebot(body), config, Some((2024, seed)))
                .map_err(|e| e.to_string())?
                .with_environment(env.clone());
            let mut state = stepper.adopt(placed.clone());
            let (mut entered, mut reached) = (false, false);
            while state.time < cap {
                stepper.step(&mut state, dt).map_err(|e| format!("seed {seed}, t = {}: {e}", state.time))?;
                let c = center_of_mass(&state);
                entered |= c.x > 0.0;
                reached |= c.x > length - 1.25;
                if entered && c.x <= 0.0 {
                    return Ok((Some(state.time * body.force), reached));
                }
            }
            Ok((None, reached))
        })
        .collect();
    let mut prompt = 0;
    for (seed, r) in results.into_iter().enumerate() {
        match r? {
            (Some(t), false) => println!("seed {seed}: left after {t:.1} ℓ/V_f without reaching the end"),
            (Some(t), true) => {
                prompt += usize::from(t < 20.0);
                println!("seed {seed}: back after {t:.1} ℓ/V_f");
            }
            (None, _) => println!("seed {seed}: none (not back within the cap)"),
        }
    }
    println!("prompt returns (< 20 ℓ/V_f): {prompt} of {seeds}");
    Ok(())
}
