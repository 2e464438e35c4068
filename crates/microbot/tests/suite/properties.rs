//! Dimensionless groups from the paper's numbers, parameter validation, and properties of the
//! closed forms over the parameter space.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use approx::assert_relative_eq;
use bucklebot_microbot::abp::{effective_diffusion, msd_closed_form, msd_closed_form_biased, AbpParams};
use bucklebot_microbot::{MicrobotError, MicrobotSpec};
use proptest::prelude::*;

/// The representative beam: polyester shim, E = 2 GPa, b = 10 mm, t = 0.191 mm, ℓ = 100 mm.
const E_PA: f64 = 2e9;
const WIDTH_M: f64 = 10e-3;
const THICKNESS_M: f64 = 0.191e-3;
const LENGTH_M: f64 = 0.1;

fn bending_stiffness() -> f64 {
    E_PA * WIDTH_M * THICKNESS_M.powi(3) / 12.0
}

#[test]
fn groups_from_the_papers_numbers_equal_the_hand_formulas() {
    let spec = MicrobotSpec::paper();
    let b = bending_stiffness();
    let g = spec.groups(LENGTH_M, b).unwrap();
    let gamma = 0.020 / 0.154;
    assert_relative_eq!(g.force, 0.020 * LENGTH_M * LENGTH_M / b, max_relative = 1e-14);
    assert_relative_eq!(g.lambda, 0.045 / LENGTH_M, max_relative = 1e-14);
    assert_relative_eq!(g.zeta, gamma / (7.5e-3 * b / LENGTH_M.powi(3)).sqrt(), max_relative = 1e-14);
    assert_relative_eq!(g.t_overdamped_s, gamma * LENGTH_M.powi(3) / b, max_relative = 1e-14);
    assert_relative_eq!(g.t_inertial_s, (7.5e-3 * LENGTH_M.powi(3) / b).sqrt(), max_relative = 1e-14);
    assert_relative_eq!(g.rot_diffusion, g.t_overdamped_s / 1.3, max_relative = 1e-14);
    assert!(g.bias_rate.abs() < 1e-300 && g.trans_diffusion.abs() < 1e-300);
    // The numbers themselves (B ≈ 1.161e-5 N·m²): 𝓕 ≈ 17.2, ζ ≈ 13.9, T_o ≈ 11.2 s.
    assert_relative_eq!(b, 1.161_3e-5, max_relative = 1e-4);
    assert_relative_eq!(g.force, 17.22, max_relative = 1e-3);
    assert_relative_eq!(g.zeta, 13.9, max_relative = 2e-3);
    assert_relative_eq!(g.t_overdamped_s, 11.18, max_relative = 1e-3);
    // In T_o units a free microbot moves at exactly 𝓕.
    assert_relative_eq!(g.abp_overdamped().speed, g.force);
    assert_relative_eq!(spec.free_speed_m_s * g.t_overdamped_s / LENGTH_M, g.force, max_relative = 1e-14);
}

#[test]
fn invalid_parameters_are_errors() {
    let ok = MicrobotSpec::paper();
    let b = bending_stiffness();
    let cases: [(&str, MicrobotSpec); 8] = [
        ("length_m", MicrobotSpec { length_m: 0.0, ..ok }),
        ("width_m", MicrobotSpec { width_m: -1.0, ..ok }),
        ("mass_kg", MicrobotSpec { mass_kg: f64::NAN, ..ok }),
        ("active_force_n", MicrobotSpec { active_force_n: 0.0, ..ok }),
        ("free_speed_m_s", MicrobotSpec { free_speed_m_s: f64::INFINITY, ..ok }),
        ("rot_diffusion_per_s", MicrobotSpec { rot_diffusion_per_s: -0.1, ..ok }),
        ("bias_rate_rad_s", MicrobotSpec { bias_rate_rad_s: f64::NAN, ..ok }),
        ("trans_diffusion_m2_s", MicrobotSpec { trans_diffusion_m2_s: -1e-9, ..ok }),
    ];
    for (name, spec) in cases {
        match spec.validate() {
            Err(MicrobotError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
        assert!(spec.groups(LENGTH_M, b).is_err());
    }
    assert!(ok.validate().is_ok());
    // A negative bias (clockwise) is fine.
    assert!(MicrobotSpec { bias_rate_rad_s: -2.0, ..ok }.validate().is_ok());
    for (l, bb) in [(0.0, b), (-1.0, b), (f64::NAN, b), (LENGTH_M, 0.0), (LENGTH_M, f64::INFINITY)] {
        assert!(matches!(ok.groups(l, bb), Err(MicrobotError::InvalidParameter { .. })), "{l}, {bb}");
    }
    // Overflow of extreme finite inputs is reported, not returned as inf.
    assert!(ok.groups(1e200, 1e-200).is_err());
    let e = ok.groups(0.0, b).unwrap_err();
    assert!(e.to_string().contains("beam_length_m"), "{e}");
}

#[test]
fn types_round_trip_through_json() {
    let spec = MicrobotSpec::paper();
    let back: MicrobotSpec = serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
    assert_relative_eq!(back.rot_diffusion_per_s, spec.rot_diffusion_per_s, max_relative = 1e-15);
    assert_relative_eq!(back.free_speed_m_s, spec.free_speed_m_s, max_relative = 1e-15);
    let g = spec.groups(LENGTH_M, bending_stiffness()).unwrap();
    let back: bucklebot_microbot::Groups = serde_json::from_str(&serde_json::to_string(&g).unwrap()).unwrap();
    // serde_json's default float parser may be off by one ulp (its `float_roundtrip` feature is
    // exact); the fields must survive to round-off.
    assert_relative_eq!(back.lambda, g.lambda, max_relative = 1e-15);
    assert_relative_eq!(back.force, g.force, max_relative = 1e-15);
    assert_relative_eq!(back.t_overdamped_s, g.t_overdamped_s, max_relative = 1e-15);
    let s = bucklebot_microbot::MicrobotState::at_rest(bucklebot_microbot::Pose::new(1.0, -2.0, 0.25));
    let back: bucklebot_microbot::MicrobotState =
        serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
    assert_relative_eq!(back.pose.angle, s.pose.angle, max_relative = 1e-15);
    assert_relative_eq!(back.pose.position.y, s.pose.position.y, max_relative = 1e-15);
    assert_relative_eq!(spec.rot_diffusion_per_s * bucklebot_microbot::PAPER_REORIENTATION_TIME_S, 1.0);
}

proptest! {
    #[test]
    fn groups_never_panic(
        l in prop_oneof![Just(f64::NAN), Just(0.0), -1.0..1.0f64, 1e-6..1e3f64],
        b in prop_oneof![Just(f64::INFINITY), Just(-1.0), 1e-12..1e2f64],
        m in prop_oneof![Just(0.0), 1e-6..1e3f64],
        f in prop_oneof![Just(-1.0), 1e-6..1e3f64],
    ) {
        let spec = MicrobotSpec { mass_kg: m, active_force_n: f, ..MicrobotSpec::paper() };
        // Every input in these ranges that is positive and finite gives groups (no overflow:
        // 𝓕 ≤ 1e3·1e6/1e-12), and every other input is refused, never a NaN or a panic.
        let valid = l.is_finite() && l > 0.0 && b.is_finite() && b > 0.0 && m > 0.0 && f > 0.0;
        let groups = spec.groups(l, b);
        prop_assert_eq!(groups.is_ok(), valid, "l {} b {} m {} f {}: {:?}", l, b, m, f, groups);
        if let Ok(g) = groups {
            for x in [g.force, g.lambda, g.zeta, g.t_overdamped_s, g.t_inertial_s] {
                prop_assert!(x.is_finite() && x > 0.0);
            }
            prop_assert!((g.t_overdamped_s - g.zeta * g.t_inertial_s).abs() <= 1e-12 * g.t_overdamped_s);
            prop_assert!(g.abp_overdamped().validate().is_ok());
            prop_assert!(g.abp_inertial().validate().is_ok());
            prop_assert!(g.inertial_params().validate().is_ok());
        }
    }

    #[test]
    fn msd_is_bounded_by_ballistic_and_diffusive_envelopes(
        t in 0.0..1e3f64, v in 0.0..10.0f64, dr in 0.0..10.0f64, dt in 0.0..1.0f64,
    ) {
        let m = msd_closed_form(t, v, dr, dt);
        prop_assert!(m.is_finite() && m >= 0.0);
        // Never faster than ballistic, never faster than the long-time diffusion.
        prop_assert!(m <= (v * v * t * t + 4.0 * dt * t) * (1.0 + 1e-12) + 1e-300);
        if dr > 0.0 {
            prop_assert!(m <= 4.0 * effective_diffusion(v, dr, 0.0, dt) * t * (1.0 + 1e-12) + 1e-300);
        }
        // Monotone in t.
        prop_assert!(msd_closed_form(t * 1.01 + 1e-9, v, dr, dt) >= m);
    }

    #[test]
    fn msd_is_continuous_across_the_series_switch(
        v in 0.1..10.0f64, dr in 0.01..10.0f64, w in -10.0..10.0f64,
    ) {
        // |a t| = 0.5 is where the evaluation switches from the series to the closed form.
        let t = 0.5 / (dr * dr + w * w).sqrt();
        let lo = msd_closed_form_biased(t * (1.0 - 1e-12), v, dr, w, 0.0);
        let hi = msd_closed_form_biased(t * (1.0 + 1e-12), v, dr, w, 0.0);
        prop_assert!((lo - hi).abs() <= 1e-10 * hi.abs());
    }

    #[test]
    fn abp_validation_never_panics(s in any::<f64>(), d in any::<f64>(), w in any::<f64>(), t in any::<f64>()) {
        let p = AbpParams { speed: s, rot_diffusion: d, bias_rate: w, trans_diffusion: t };
        let ok = p.validate().is_ok();
        prop_assert_eq!(ok, s >= 0.0 && d >= 0.0 && t >= 0.0 && w.is_finite() && s.is_finite() && d.is_finite() && t.is_finite());
    }
}
