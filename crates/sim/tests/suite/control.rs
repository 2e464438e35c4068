//! Time steps that cannot lie (`bucklebot_sim::control`): a step too long for a growing mode is
//! refused or shortened, never allowed to damp the mode away.
#![allow(clippy::unwrap_used)] // tests may panic on failure

use bucklebot_sim::control::{advance_controlled, StepControl};
use bucklebot_sim::release::release_state;
use bucklebot_sim::stability::{bucklebot_guess, steady_motion};
use bucklebot_sim::{BodyParams, Stepper, StepperConfig, System};

fn bucklebot() -> Stepper {
    Stepper::new(System::bucklebot(BodyParams::new(40.0, 0.3)), StepperConfig::default(), None).unwrap()
}

/// The counter-example and its cure: released at 𝓕 = 40, λ = 0.3 with steps of 2.5 T_o
/// (100 ℓ/V_f), plain backward Euler (`Stepper::advance`) ends on the straight beam, an unstable
/// state whose buckling mode grows at σ₊ with σ₊Δt ≫ 2; the controlled step ends on the arch.
#[test]
fn a_long_step_damps_the_buckling_unless_controlled() {
    let mut st = bucklebot();
    let mut plain = release_state(&mut st, 0.02).unwrap();
    st.advance(&mut plain, 1.5, 2.5).unwrap();
    assert!(plain.poses[0].angle.abs() < 1e-6, "plain ψ₀ = {}", plain.poses[0].angle);
    let mut st = bucklebot();
    let mut controlled = release_state(&mut st, 0.02).unwrap();
    let mut dt = 2.5;
    let stats =
        advance_controlled(&mut st, &mut controlled, 1.5, 2.5, &StepControl::default(), &mut dt).unwrap();
    assert!(stats.growth_limited > 0 && stats.max_growth_rate > 100.0, "{stats:?}");
    let (guess, motion) = bucklebot_guess(&st, 1).unwrap();
    let (arch, _) = steady_motion(&st, &guess, motion).unwrap();
    let gap = |s: &bucklebot_sim::State| s.poses[1].angle - s.poses[0].angle;
    assert!((gap(&controlled) - gap(&arch)).abs() < 1e-6, "{} vs {}", gap(&controlled), gap(&arch));
}

/// On a stable steady state the control does not hold the step back: the arch translates with
/// no error (backward Euler is exact for a uniform translation), so the step reaches dt_max.
#[test]
fn a_steady_arch_runs_at_the_largest_step() {
    let mut st = bucklebot();
    let (guess, motion) = bucklebot_guess(&st, 1).unwrap();
    let (mut arch, _) = steady_motion(&st, &guess, motion).unwrap();
    let mut dt = 0.5;
    let stats = advance_controlled(&mut st, &mut arch, 5.0, 0.5, &StepControl::default(), &mut dt).unwrap();
    assert_eq!(stats.accepted, 10, "{stats:?}");
    assert_eq!(stats.rejected + stats.growth_limited, 0, "{stats:?}");
}

#[test]
fn bad_settings_and_noise_are_errors() {
    let mut st = bucklebot();
    let mut s = release_state(&mut st, 0.02).unwrap();
    let mut dt = 0.1;
    for control in [
        StepControl { tol: 0.0, ..StepControl::default() },
        StepControl { growth: 2.0, ..StepControl::default() },
    ] {
        assert!(advance_controlled(&mut st, &mut s, 0.1, 0.1, &control, &mut dt).is_err());
    }
    let mut noisy =
        Stepper::new(System::bucklebot(BodyParams::new(40.0, 0.3)), StepperConfig::default(), Some((1, 0)))
            .unwrap();
    let mut s = release_state(&mut noisy, 0.02).unwrap();
    assert!(advance_controlled(&mut noisy, &mut s, 0.1, 0.1, &StepControl::default(), &mut dt).is_err());
}

/// A fixed step that damps the straight bucklebot's growing mode is reported (the quasi-static
/// rate at 𝓕 = 40, λ = 0.3 is about 1150 per T_o), one that resolves it is not.
#[test]
fn damped_growth_flags_a_step_too_long_for_the_instability() {
    use bucklebot_sim::control::damped_growth;
    use bucklebot_sim::stability::straight_bucklebot;
    let st = bucklebot();
    let straight = straight_bucklebot(&st).unwrap();
    let sigma = damped_growth(&st, &straight, 0.01).unwrap();
    assert!(sigma.is_some_and(|s| s * 0.01 > 2.0), "{sigma:?}");
    assert_eq!(damped_growth(&st, &straight, 1e-5).unwrap(), None);
    let (guess, motion) = bucklebot_guess(&st, 1).unwrap();
    let (arch, _) = steady_motion(&st, &guess, motion).unwrap();
    assert_eq!(damped_growth(&st, &arch, 10.0).unwrap(), None, "the arch is stable");
}
