//! How the microbot–wall friction μ changes a bucklebot's wall encounters: residence time τ_r,
//! reflection angle β, following fraction and outcomes for μ ∈ {0.25, 0.5, 1} at α = π/6, π/3,
//! 4π/9, over seeded noisy launches (the measurement behind the choice of μ in
//! `docs/CONTACT.md`, "Walls and slits").
//!
//! The microbots are the paper's (noise D_r = 1/1.3 s) on the 187 mm, 0.191 mm shim (𝓕 ≈ 60,
//! λ ≈ 0.24), the launches those of `bucklebot_sim::encounter` with its defaults and
//! `max_contact = 30` ℓ/V_f (as in `fig3ab`).
//!
//! `cargo run --release -p bucklebot-sim --example wall_friction [LAUNCHES]` (default 16)

use bucklebot_elastica::BeamSpec;
use bucklebot_microbot::MicrobotSpec;
use bucklebot_sim::encounter::{EncounterConfig, Launcher, Structure, WallEncounter, WallOutcome};
use bucklebot_sim::BodyParams;
use rayon::prelude::*;
use std::f64::consts::PI;

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, sd)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let launches: u64 = match std::env::args().nth(1) {
        Some(a) => a.parse()?,
        None => 16,
    };
    let spec = MicrobotSpec::paper();
    let beam = BeamSpec::polyester(0.191e-3, 0.187)?;
    let groups = spec.groups(0.187, beam.bending_stiffness())?;
    let body = BodyParams::from_groups(&groups);
    println!(
        "𝓕 = {:.1}, λ = {:.3}, ℓ/V_f = {:.2} s, D_r = {:.2} per ℓ/V_f",
        groups.force,
        groups.lambda,
        groups.t_overdamped_s / groups.force,
        groups.rot_diffusion / groups.force
    );
    println!(
        "{:>5} {:>6} {:>5} {:>5} {:>6} {:>6} {:>15} {:>15} {:>9}",
        "μ", "α", "left", "stuck", "folded", "failed", "τ_r (ℓ/V_f)", "β (°)", "following"
    );
    for mu in [0.25, 0.5, 1.0] {
        let config = EncounterConfig { microbot_wall: mu, max_contact: 30.0, ..EncounterConfig::default() };
        let launcher = Launcher::new(Structure::Bucklebot, body, config)?;
        for (alpha, label) in [(PI / 6.0, "π/6"), (PI / 3.0, "π/3"), (4.0 * PI / 9.0, "4π/9")] {
            let out: Vec<WallEncounter> = (0..launches)
                .into_par_iter()
                .map(|r| launcher.wall(alpha, Some((0xf71c, r))))
                .collect::<Result<_, _>>()?;
            let count = |o: WallOutcome| out.iter().filter(|e| e.outcome == o).count();
            let left: Vec<&WallEncounter> = out.iter().filter(|e| e.outcome == WallOutcome::Left).collect();
            let tau: Vec<f64> = left.iter().filter_map(|e| e.residence_time).collect();
            let beta: Vec<f64> = left.iter().filter_map(|e| e.beta.map(f64::to_degrees)).collect();
            let following: f64 = left.iter().map(|e| e.following_time).sum::<f64>() / tau.iter().sum::<f64>();
            let (tm, ts) = mean_sd(&tau);
            let (bm, bs) = mean_sd(&beta);
            println!(
                "{mu:>5} {label:>6} {:>5} {:>5} {:>6} {:>6} {:>7.2} ± {:<5.2} {:>7.1} ± {:<5.1} {:>9.2}",
                left.len(),
                count(WallOutcome::Stuck),
                count(WallOutcome::Folded),
                count(WallOutcome::Failed),
                tm,
                ts,
                bm,
                bs,
                following
            );
        }
    }
    Ok(())
}
