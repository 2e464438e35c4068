//! Follows the symmetric mode-2 steady state in 𝓕 on the stepper's discretisation, with steps
//! refined down to 1e-9 where Newton leaves the family, and prints the tilt from the chord, the
//! collar-to-collar chord w and the distance between the microbots' centres (ℓ); then jumps past
//! the last point. At λ = 0.3 the chord shrinks to 0 at 𝓕 ≈ 306.35: beyond it the family goes on
//! only with the collars crossed (the tilt measured from the reversed chord jumps by π).
//! `cargo run --release -p bucklebot-sim --example mode2_branch -- [LAMBDA] [FROM]`
#![allow(clippy::unwrap_used)]
use bucklebot_sim::stability::{bucklebot_steady, steady_motion, Chord};
use bucklebot_sim::{BodyParams, State, Stepper, StepperConfig, System};

/// (sign changes of θ − χ, tilt of microbot 0 from the chord, chord length, centre distance).
fn describe(st: &Stepper, s: &State) -> (usize, f64, f64, f64) {
    let chord = Chord::of(st, s);
    (chord.half_waves(s), chord.psi_0, chord.length, (s.poses[1].position - s.poses[0].position).norm())
}

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let lambda = args.first().copied().unwrap_or(0.3);
    let from = args.get(1).copied().unwrap_or(200.0);
    let cfg = StepperConfig::default();
    let (_, mut state, mut motion) = bucklebot_steady(from, lambda, 2, 1.0, cfg).unwrap();
    let (mut f, mut step, mut printed) = (from, 0.01, 0.0);
    while step > 1e-9 {
        let next = f * (1.0 + step);
        let st = Stepper::new(System::bucklebot(BodyParams::new(next, lambda)), cfg, None).unwrap();
        match steady_motion(&st, &state, motion).ok().filter(|(s, _)| describe(&st, s).0 == 3) {
            Some((s, m)) => {
                let (_, tilt, w, d) = describe(&st, &s);
                if next - printed > 10.0 || step < 1e-6 {
                    println!("𝓕 {next:.6}: tilt {tilt:.6}, chord {w:.5}, centres {d:.5}");
                    printed = next;
                }
                (state, motion, f) = (s, m, next);
                step = (step * 1.5).min(0.01);
            }
            None => step *= 0.25,
        }
    }
    println!("mode 2 followed to 𝓕 = {f:.6}");
    for target in [f * 1.001, f * 1.01, f * 1.03] {
        let st = Stepper::new(System::bucklebot(BodyParams::new(target, lambda)), cfg, None).unwrap();
        if let Ok((s, _)) = steady_motion(&st, &state, motion) {
            let (changes, tilt, w, d) = describe(&st, &s);
            println!("past it, 𝓕 {target:.3}: tilt {tilt:.6}, chord {w:.5}, centres {d:.5}, {changes} sign changes");
        }
    }
}
