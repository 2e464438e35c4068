//! Physical (SI) description of a beam, and the project's choice of beam width.
//!
//! The paper gives the material (polyester shim, E = 2 GPa) and, in its published version, three
//! thicknesses (≈ 0.102, 0.191 and 0.254 mm), but not the beam width. We take
//! [`BEAM_WIDTH_M`] = 10 mm (one named constant, used everywhere) — the width of a strip that fits
//! the microbot's collar (the microbot is 15 mm wide).

use crate::error::ElasticaError;
use serde::Serialize;

/// Young's modulus of the polyester shim, Pa (Materials and Methods).
pub const YOUNGS_MODULUS_PA: f64 = 2.0e9;
/// Beam width b, m (our choice; the paper does not report it).
pub const BEAM_WIDTH_M: f64 = 10.0e-3;
/// The three shim thicknesses of Fig. 2b–c, m.
pub const PAPER_THICKNESSES_M: [f64; 3] = [0.102e-3, 0.191e-3, 0.254e-3];

/// A rectangular-section beam in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BeamSpec {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Width b, m.
    pub width_m: f64,
    /// Thickness t, m.
    pub thickness_m: f64,
    /// Length ℓ, m.
    pub length_m: f64,
}

impl BeamSpec {
    /// A polyester beam of the paper's material and our width, with thickness and length in m.
    pub fn polyester(thickness_m: f64, length_m: f64) -> Result<Self, ElasticaError> {
        let spec =
            Self { youngs_modulus_pa: YOUNGS_MODULUS_PA, width_m: BEAM_WIDTH_M, thickness_m, length_m };
        spec.validate()?;
        Ok(spec)
    }

    /// Checks that every field is finite and positive.
    pub fn validate(&self) -> Result<(), ElasticaError> {
        for (name, value) in [
            ("youngs_modulus_pa", self.youngs_modulus_pa),
            ("width_m", self.width_m),
            ("thickness_m", self.thickness_m),
            ("length_m", self.length_m),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ElasticaError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and > 0",
                });
            }
        }
        Ok(())
    }

    /// Bending stiffness B = E b t³ / 12, N·m².
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus_pa * self.width_m * self.thickness_m.powi(3) / 12.0
    }

    /// 𝓕 = F ℓ² / B for an active force `force_n` (N).
    pub fn elasto_active_number(&self, force_n: f64) -> f64 {
        force_n * self.length_m.powi(2) / self.bending_stiffness()
    }
}
