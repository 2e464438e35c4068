//! Heading diffusion of a noisy bucklebot: linear theory against simulation.
#![allow(clippy::unwrap_used)]
use bucklebot_sim::observables::orientation;
use bucklebot_sim::stability::{bucklebot_steady, heading_diffusion, BeamModel};
use bucklebot_sim::{Stepper, StepperConfig};
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let force = args.first().copied().unwrap_or(40.0);
    let lambda = args.get(1).copied().unwrap_or(0.3);
    let dr = args.get(2).copied().unwrap_or(1.0);
    let runs = args.get(3).copied().unwrap_or(100.0) as u64;
    if runs == 0 {
        let (st, state, motion) = bucklebot_steady(force, lambda, 1, 1.0, StepperConfig::default()).unwrap();
        let mut system = st.system().clone();
        for b in &mut system.bodies {
            b.rot_diffusion = 1.0;
        }
        let st = Stepper::new(system, StepperConfig::default(), None).unwrap();
        let r = heading_diffusion(&st, &state, motion, BeamModel::QuasiStatic).unwrap();
        println!("𝓕 {force} λ {lambda}: D_φ/D_r = {r:.4e}, ψ = {:.4}", state.poses[0].angle);
        return;
    }
    let cfg = StepperConfig::default();
    let (st, state, motion) = bucklebot_steady(force, lambda, 1, 1.0, cfg).unwrap();
    let mut system = st.system().clone();
    for b in &mut system.bodies {
        b.rot_diffusion = dr;
    }
    let st = Stepper::new(system.clone(), cfg, None).unwrap();
    let dq = heading_diffusion(&st, &state, motion, BeamModel::QuasiStatic).unwrap();
    let dd = heading_diffusion(&st, &state, motion, BeamModel::Drag).unwrap();
    println!(
        "𝓕 {force} λ {lambda} D_r {dr}: D_φ linear quasi-static {dq:.6}, drag {dd:.6} (ratio to D_r {:.4})",
        dq / dr
    );
    let t_end = 2.0 / (force.max(1.0));
    let dt = 1e-3 / force.max(1.0);
    let mut sum2 = 0.0;
    for run in 0..runs {
        let mut stn = Stepper::new(system.clone(), cfg, Some((7, run))).unwrap();
        let mut s = state.clone();
        let a0 = orientation(&s);
        while s.time < t_end - 1e-12 {
            stn.step(&mut s, dt).unwrap();
        }
        let d = orientation(&s) - a0;
        sum2 += d * d;
    }
    let var = sum2 / runs as f64;
    println!(
        "simulated ⟨Δφ²⟩/(2t) = {:.6} over {runs} runs (±{:.0} %)",
        var / (2.0 * t_end),
        100.0 * (2.0 / runs as f64).sqrt()
    );
}
