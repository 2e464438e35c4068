//! Follows the symmetric mode-2 steady state in 𝓕 on the stepper's discretisation (1 % steps)
//! and prints the tilt from the chord, the sign changes of θ − χ (3 on mode 2), θ − χ on the
//! nodes and the leading eigenvalue, until the continuation fails.
//! `cargo run --release -p bucklebot-sim --example mode2_branch -- [LAMBDA] [FROM] [TO]`
#![allow(clippy::unwrap_used)]
use bucklebot_sim::stability::{bucklebot_steady, spectrum, steady_motion, BeamModel};
use bucklebot_sim::{BodyParams, Stepper, StepperConfig, System};
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let lambda = args.first().copied().unwrap_or(0.3);
    let from = args.get(1).copied().unwrap_or(100.0);
    let to = args.get(2).copied().unwrap_or(1000.0);
    let cfg = StepperConfig::default();
    let (_, mut state, mut motion) = bucklebot_steady(from, lambda, 2, 1.0, cfg).unwrap();
    let mut f = from;
    let mut k = 0;
    while f < to {
        let next = f * 1.01;
        let st = Stepper::new(System::bucklebot(BodyParams::new(next, lambda)), cfg, None).unwrap();
        match steady_motion(&st, &state, motion) {
            Ok((s, m)) => {
                state = s;
                motion = m;
                f = next;
                k += 1;
                if k % 2 == 0 {
                    let sp = spectrum(&st, &state, motion, BeamModel::QuasiStatic).unwrap();
                    let th = &state.beams[0].theta;
                    let c0 = st.system().collar(0, &state.poses[0]);
                    let c1 = st.system().collar(1, &state.poses[1]);
                    let chi = (c1 - c0).y.atan2((c1 - c0).x);
                    let d: Vec<f64> = th.iter().map(|t| t - chi).collect();
                    let changes = d.windows(2).filter(|w| (w[0] > 0.0) != (w[1] > 0.0)).count();
                    println!(
                        "𝓕 {f:.2}: tilt {:.4} changes {changes} θ−χ {:?} lead {:?} min|σ| {:.3e}",
                        state.poses[0].angle - chi,
                        d.iter().map(|t| (t * 100.0).round() / 100.0).collect::<Vec<_>>(),
                        sp.eigenvalues[0],
                        sp.eigenvalues.iter().map(|e| e.re.hypot(e.im)).fold(f64::INFINITY, f64::min)
                    );
                }
            }
            Err(e) => {
                println!("continuation failed from 𝓕 = {f:.3} to {next:.3}: {e}");
                let th = &state.beams[0].theta;
                println!(
                    "last: ψ₀ {:.4}, θ {:?}",
                    state.poses[0].angle,
                    th.iter().map(|t| (t * 1000.0).round() / 1000.0).collect::<Vec<_>>()
                );
                let p0 = state.poses[0].position;
                let p1 = state.poses[1].position;
                println!("bodies {:?} {:?} angles {} {}", p0, p1, state.poses[0].angle, state.poses[1].angle);
                break;
            }
        }
    }
}
