//! The paper's measured constants (Xi et al., PNAS 121(45), 2024, Materials and Methods; MODEL.md
//! section 1), in SI units unless the name says otherwise.
//!
//! They live here until a microbot crate owns them; figures read them from this module only.
//! The beam's constants (Young's modulus, our beam width, the three thicknesses) belong to
//! `bucklebot_elastica::beam`.

/// Microbot (Hexbug Nano) length L, m.
pub const MICROBOT_LENGTH_M: f64 = 45.0e-3;

/// Microbot width W, m.
pub const MICROBOT_WIDTH_M: f64 = 15.0e-3;

/// Microbot mass M, kg.
pub const MICROBOT_MASS_KG: f64 = 7.5e-3;

/// Active (propulsive) force F of one microbot, N (measured 20 ± 3 mN).
pub const ACTIVE_FORCE_N: f64 = 20.0e-3;

/// Free speed V_f of a single microbot, m/s (measured 154 ± 15 mm/s).
pub const FREE_SPEED_M_S: f64 = 154.0e-3;

/// Reorientation time τ of a single microbot, s (its rotational diffusion is D_r = 1/τ).
pub const REORIENTATION_TIME_S: f64 = 1.3;

/// Drag coefficient γ = F / V_f, N·s/m (≈ 0.13).
pub const DRAG_COEFFICIENT_N_S_M: f64 = ACTIVE_FORCE_N / FREE_SPEED_M_S;

/// Beam length ℓ of the experiments in Fig. 2b–c, m: **our choice**, 150 mm, which makes
/// λ = L/ℓ = 0.3 (see [`EXPERIMENTAL_LAMBDA`]). The paper's text only says λ ≈ 0.1–0.9 overall.
pub const EXPERIMENTAL_BEAM_LENGTH_M: f64 = 150.0e-3;

/// λ = L/ℓ of the experiments, at ℓ = [`EXPERIMENTAL_BEAM_LENGTH_M`]: 0.3 (our choice).
pub const EXPERIMENTAL_LAMBDA: f64 = MICROBOT_LENGTH_M / EXPERIMENTAL_BEAM_LENGTH_M;

/// Every constant above, by name with its unit, for `meta.json`.
pub fn constants_json() -> serde_json::Value {
    serde_json::json!({
        "microbot_length_m": MICROBOT_LENGTH_M,
        "microbot_width_m": MICROBOT_WIDTH_M,
        "microbot_mass_kg": MICROBOT_MASS_KG,
        "active_force_n": ACTIVE_FORCE_N,
        "free_speed_m_s": FREE_SPEED_M_S,
        "reorientation_time_s": REORIENTATION_TIME_S,
        "drag_coefficient_n_s_m": DRAG_COEFFICIENT_N_S_M,
        "experimental_beam_length_m": EXPERIMENTAL_BEAM_LENGTH_M,
        "experimental_lambda": EXPERIMENTAL_LAMBDA,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_constants() {
        assert!((EXPERIMENTAL_LAMBDA - 0.3).abs() < 1e-15);
        assert!((DRAG_COEFFICIENT_N_S_M - 0.13).abs() < 0.01);
    }
}
