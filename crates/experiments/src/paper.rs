//! The paper's hardware (Xi et al., PNAS 121(45), 2024, Materials and Methods; MODEL.md
//! section 1) and the physical beams the figures choose.
//!
//! The microbot is [`MicrobotSpec::paper`] (SI: L = 45 mm, W = 15 mm, M = 7.5 g, F = 20 mN,
//! V_f = 154 mm/s, D_r = 1/τ with τ = 1.3 s): figures read it through [`microbot`] only. The
//! beam's constants (Young's modulus, our beam width, the three thicknesses) belong to
//! `bucklebot_elastica::beam`. What is left here is our own choices: the beam length of the
//! Fig. 2b–c experiments ([`EXPERIMENTAL_BEAM_LENGTH_M`]) and the rule that turns a target 𝓕 into
//! one of the paper's shims and a length ([`beam_for_force`]).

use crate::error::{ExperimentError, Result};
use bucklebot_elastica::{beam, BeamSpec};
use bucklebot_microbot::{Groups, MicrobotSpec};
use serde::Serialize;

/// The paper's microbot (Hexbug Nano), SI: [`MicrobotSpec::paper`].
pub fn microbot() -> MicrobotSpec {
    MicrobotSpec::paper()
}

/// Beam length ℓ of the experiments in Fig. 2b–c, m: **our choice**, 150 mm, which makes
/// λ = L/ℓ = 0.3 (see [`experimental_lambda`]). The paper's text only says λ ≈ 0.1–0.9 overall.
pub const EXPERIMENTAL_BEAM_LENGTH_M: f64 = 150.0e-3;

/// λ = L/ℓ of the experiments, at ℓ = [`EXPERIMENTAL_BEAM_LENGTH_M`]: 0.3 (our choice).
pub fn experimental_lambda() -> f64 {
    microbot().length_m / EXPERIMENTAL_BEAM_LENGTH_M
}

/// The λ that [`beam_for_force`] aims at when it picks a shim: the experimental 0.3.
pub const TARGET_LAMBDA: f64 = 0.3;

/// A physical beam carrying the paper's microbots, and the groups they form (SI fields say their
/// unit; `groups` holds 𝓕, λ, T_o, …).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PhysicalBeam {
    /// Shim thickness t, m (one of `beam::PAPER_THICKNESSES_M`, or any for [`beam_of`]).
    pub thickness_m: f64,
    /// Beam length ℓ, m.
    pub length_m: f64,
    /// Beam width b, m (`beam::BEAM_WIDTH_M`).
    pub width_m: f64,
    /// Bending stiffness B = E b t³/12, N·m².
    pub bending_stiffness_n_m2: f64,
    /// The dimensionless groups of the paper's microbot on this beam.
    pub groups: Groups,
    /// ℓ/V_f, s: the time a free microbot takes to travel one beam length (= T_o/𝓕).
    pub travel_time_s: f64,
}

/// The paper's microbot on a polyester beam of thickness `thickness_m` and length `length_m`.
pub fn beam_of(thickness_m: f64, length_m: f64) -> Result<PhysicalBeam> {
    let spec = BeamSpec::polyester(thickness_m, length_m)?;
    let bot = microbot();
    let groups = bot.groups(length_m, spec.bending_stiffness())?;
    Ok(PhysicalBeam {
        thickness_m,
        length_m,
        width_m: spec.width_m,
        bending_stiffness_n_m2: spec.bending_stiffness(),
        groups,
        travel_time_s: length_m / bot.free_speed_m_s,
    })
}

/// The length ℓ = √(𝓕 B / F), m, that gives elasto-active number `force` on a shim of thickness
/// `thickness_m`.
pub fn length_for_force(force: f64, thickness_m: f64) -> Result<f64> {
    let b = BeamSpec::polyester(thickness_m, 1.0)?.bending_stiffness();
    Ok((force * b / microbot().active_force_n).sqrt())
}

/// A physical beam for a target 𝓕 (**our rule**): of the paper's three shims
/// (`beam::PAPER_THICKNESSES_M`), the one whose length ℓ = √(𝓕B/F) gives λ = L/ℓ closest to
/// [`TARGET_LAMBDA`] (in ratio), with ℓ rounded to a whole millimetre as one would cut it; 𝓕 then
/// differs from the target by the rounding (below 1 % for ℓ > 50 mm). This keeps λ within the
/// paper's 0.1–0.9 from 𝓕 ≈ 10 to 2000 (0.254 mm for 𝓕 ≲ 25, 0.191 mm up to 𝓕 ≈ 100, 0.102 mm
/// above).
pub fn beam_for_force(force: f64) -> Result<PhysicalBeam> {
    let bot = microbot();
    let mut best: Option<(f64, f64, f64)> = None; // (|ln(λ/target)|, thickness, length)
    for &thickness in &beam::PAPER_THICKNESSES_M {
        let length = (length_for_force(force, thickness)? * 1e3).round().max(1.0) * 1e-3;
        let miss = (bot.length_m / length / TARGET_LAMBDA).ln().abs();
        if best.is_none_or(|b| miss < b.0) {
            best = Some((miss, thickness, length));
        }
    }
    let (_, thickness, length) = best.ok_or(ExperimentError::InvalidSetting {
        name: "force",
        value: force,
        reason: "no shim thickness gives a beam for it",
    })?;
    beam_of(thickness, length)
}

/// The microbot's constants by name with their unit, and our choices, for `meta.json`.
pub fn constants_json() -> serde_json::Value {
    let bot = microbot();
    serde_json::json!({
        "microbot": bot,
        "microbot_source": "bucklebot_microbot::MicrobotSpec::paper() (SI; D_r = 1/τ, τ = 1.3 s, our calibration)",
        "drag_coefficient_n_s_m": bot.drag_n_s_m(),
        "experimental_beam_length_m": EXPERIMENTAL_BEAM_LENGTH_M,
        "experimental_lambda": experimental_lambda(),
        "beam_width_m": beam::BEAM_WIDTH_M,
        "youngs_modulus_pa": beam::YOUNGS_MODULUS_PA,
        "paper_thicknesses_m": beam::PAPER_THICKNESSES_M,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    #[test]
    fn derived_constants() {
        assert!((experimental_lambda() - 0.3).abs() < 1e-15);
        assert!((microbot().drag_n_s_m() - 0.13).abs() < 0.01);
    }

    #[test]
    fn beams_for_forces_follow_the_rule() {
        // 𝓕 ≈ 40 on the 0.191 mm shim (ℓ = 152 mm), 𝓕 ≈ 1000 on the 0.102 mm one (ℓ = 297 mm).
        let a = beam_for_force(40.0).unwrap();
        assert_eq!((a.thickness_m, (a.length_m * 1e3).round()), (0.191e-3, 152.0));
        assert!((a.groups.force / 40.0 - 1.0).abs() < 0.01);
        let b = beam_for_force(1000.0).unwrap();
        assert_eq!((b.thickness_m, (b.length_m * 1e3).round()), (0.102e-3, 297.0));
        assert!((b.travel_time_s * b.groups.force - b.groups.t_overdamped_s).abs() < 1e-9);
        let c = beam_for_force(60.0).unwrap();
        assert_eq!((c.thickness_m, (c.length_m * 1e3).round()), (0.191e-3, 187.0));
        for f in [10.0, 2000.0] {
            let lambda = beam_for_force(f).unwrap().groups.lambda;
            assert!((0.1..0.9).contains(&lambda), "𝓕 = {f}: λ = {lambda}");
        }
    }
}
