//! A microbot's physical parameters in SI and the dimensionless groups they form with a beam.

use crate::abp::{AbpParams, InertialParams};
use crate::error::{finite, non_negative, positive, Result};
use serde::{Deserialize, Serialize};

/// The paper's single-microbot reorientation time $\tau \approx 1.3$ s (s).
pub const PAPER_REORIENTATION_TIME_S: f64 = 1.3;

/// A microbot's parameters, **in SI units** (m, kg, N, s).
///
/// Both the active force $F$ and the free speed $V_f$ are given; the translational drag follows as
/// $\gamma = F/V_f$ ([`MicrobotSpec::drag_n_s_m`]). The body is modelled as a slender rod of
/// length $L$ for its rotational drag $\Gamma = \gamma L^2/12$ and moment of inertia
/// $I = ML^2/12$ (MODEL.md §3); the width $W$ is for contact only.
///
/// The derived quantities ([`drag_n_s_m`](Self::drag_n_s_m), [`rot_drag`](Self::rot_drag),
/// [`inertia`](Self::inertia), …) are plain arithmetic: they are meaningful once
/// [`validate`](Self::validate) has passed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MicrobotSpec {
    /// Body length $L$ (m, > 0).
    pub length_m: f64,
    /// Body width $W$ (m, > 0).
    pub width_m: f64,
    /// Mass $M$ (kg, > 0).
    pub mass_kg: f64,
    /// Active (propulsive) force $F$ (N, > 0).
    pub active_force_n: f64,
    /// Free speed $V_f$ (m/s, > 0).
    pub free_speed_m_s: f64,
    /// Rotational diffusion coefficient $D_r$ (1/s, ≥ 0).
    pub rot_diffusion_per_s: f64,
    /// Bias rate $\omega_b$ (rad/s; positive turns counter-clockwise).
    pub bias_rate_rad_s: f64,
    /// Translational diffusion coefficient $D_t$ (m²/s, ≥ 0).
    pub trans_diffusion_m2_s: f64,
}

impl MicrobotSpec {
    /// The Hexbug Nano of the paper (Materials and Methods; MODEL.md §1): $L$ = 45 mm,
    /// $W$ = 15 mm, $M$ = 7.5 g, $F$ = 20 mN, $V_f$ = 154 mm/s (so $\gamma \approx 0.13$ N·s/m),
    /// no bias, no translational noise, and $D_r = 1/\tau$ with
    /// $\tau$ = [`PAPER_REORIENTATION_TIME_S`] = 1.3 s.
    ///
    /// $\tau \approx 1.3$ s is the paper's *reorientation time* of a single microbot; reading it as
    /// $D_r = 1/\tau$ is this project's calibration (MODEL.md §8), not a number the paper prints.
    /// The calibration against the measured MSD of Fig. 2d is refined elsewhere.
    pub fn paper() -> Self {
        Self {
            length_m: 45e-3,
            width_m: 15e-3,
            mass_kg: 7.5e-3,
            active_force_n: 20e-3,
            free_speed_m_s: 154e-3,
            rot_diffusion_per_s: 1.0 / PAPER_REORIENTATION_TIME_S,
            bias_rate_rad_s: 0.0,
            trans_diffusion_m2_s: 0.0,
        }
    }

    /// Checks that every field is finite, the sizes, mass, force and speed positive, and the
    /// diffusion coefficients non-negative (the bias rate may have either sign).
    pub fn validate(&self) -> Result<()> {
        positive("length_m", self.length_m)?;
        positive("width_m", self.width_m)?;
        positive("mass_kg", self.mass_kg)?;
        positive("active_force_n", self.active_force_n)?;
        positive("free_speed_m_s", self.free_speed_m_s)?;
        non_negative("rot_diffusion_per_s", self.rot_diffusion_per_s)?;
        finite("bias_rate_rad_s", self.bias_rate_rad_s)?;
        non_negative("trans_diffusion_m2_s", self.trans_diffusion_m2_s)?;
        Ok(())
    }

    /// Translational drag coefficient $\gamma = F/V_f$ (N·s/m).
    pub fn drag_n_s_m(&self) -> f64 {
        self.active_force_n / self.free_speed_m_s
    }

    /// Rotational drag coefficient $\Gamma = \gamma L^2/12$ (N·m·s).
    pub fn rot_drag(&self) -> f64 {
        self.drag_n_s_m() * self.length_m * self.length_m / 12.0
    }

    /// Moment of inertia about the centre $I = ML^2/12$ (kg·m²).
    pub fn inertia(&self) -> f64 {
        self.mass_kg * self.length_m * self.length_m / 12.0
    }

    /// Active-Brownian parameters **in SI** (m/s, 1/s, rad/s, m²/s).
    pub fn abp_params(&self) -> AbpParams {
        AbpParams {
            speed: self.free_speed_m_s,
            rot_diffusion: self.rot_diffusion_per_s,
            bias_rate: self.bias_rate_rad_s,
            trans_diffusion: self.trans_diffusion_m2_s,
        }
    }

    /// Mass and drags for the inertial form **in SI** (kg, N·s/m, kg·m², N·m·s).
    pub fn inertial_params(&self) -> InertialParams {
        InertialParams {
            mass: self.mass_kg,
            drag: self.drag_n_s_m(),
            inertia: self.inertia(),
            rot_drag: self.rot_drag(),
        }
    }

    /// The dimensionless groups of this microbot on a beam of length $\ell$ = `beam_length_m`
    /// (m) and bending stiffness $B$ = `bending_stiffness_nm2` (N·m²).
    ///
    /// Errors: an invalid spec ([`validate`](Self::validate)), or $\ell$ or $B$ not finite and
    /// positive.
    pub fn groups(&self, beam_length_m: f64, bending_stiffness_nm2: f64) -> Result<Groups> {
        self.validate()?;
        let l = positive("beam_length_m", beam_length_m)?;
        let b = positive("bending_stiffness_nm2", bending_stiffness_nm2)?;
        let gamma = self.drag_n_s_m();
        let l3 = l * l * l;
        let t_overdamped_s = gamma * l3 / b;
        let t_inertial_s = (self.mass_kg * l3 / b).sqrt();
        let groups = Groups {
            force: self.active_force_n * l * l / b,
            lambda: self.length_m / l,
            zeta: gamma / (self.mass_kg * b / l3).sqrt(),
            t_overdamped_s,
            t_inertial_s,
            rot_diffusion: self.rot_diffusion_per_s * t_overdamped_s,
            bias_rate: self.bias_rate_rad_s * t_overdamped_s,
            trans_diffusion: self.trans_diffusion_m2_s * t_overdamped_s / (l * l),
            beam_length_m: l,
            bending_stiffness_nm2: b,
        };
        // Guard against overflow/underflow of extreme but finite inputs.
        for (name, value) in [
            ("force", groups.force),
            ("lambda", groups.lambda),
            ("zeta", groups.zeta),
            ("t_overdamped_s", groups.t_overdamped_s),
            ("t_inertial_s", groups.t_inertial_s),
        ] {
            positive(name, value)?;
        }
        for (name, value) in [
            ("rot_diffusion", groups.rot_diffusion),
            ("bias_rate", groups.bias_rate),
            ("trans_diffusion", groups.trans_diffusion),
        ] {
            finite(name, value)?;
        }
        Ok(groups)
    }
}

/// The dimensionless groups of a microbot on a beam (MODEL.md §1).
///
/// Scales: lengths by $\ell$, forces by $B/\ell^2$, moments by $B/\ell$, time by the overdamped
/// unit $T_o = \gamma\ell^3/B$ (the rates below are in $T_o$ units). In $T_o$ units a free
/// microbot moves at speed exactly $\mathcal F$: $V_f T_o/\ell = (F/\gamma)(\gamma\ell^3/B)/\ell
/// = F\ell^2/B$. The inertial unit is $T_i = \sqrt{M\ell^3/B} = T_o/\zeta$.
///
/// Only the two `_s` fields and the two beam fields are SI; all others are dimensionless.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Groups {
    /// Elasto-active number $\mathcal F = F\ell^2/B$ (drive vs bending; also the free speed in
    /// $\ell/T_o$).
    pub force: f64,
    /// Length ratio $\lambda = L/\ell$.
    pub lambda: f64,
    /// Damping ratio $\zeta = \gamma/\sqrt{MB/\ell^3}$ ($\gg 1$: overdamped).
    pub zeta: f64,
    /// Overdamped time unit $T_o = \gamma\ell^3/B$ (s).
    pub t_overdamped_s: f64,
    /// Inertial time unit $T_i = \sqrt{M\ell^3/B}$ (s).
    pub t_inertial_s: f64,
    /// Rotational diffusion $D_r T_o$.
    pub rot_diffusion: f64,
    /// Bias rate $\omega_b T_o$ (rad per $T_o$).
    pub bias_rate: f64,
    /// Translational diffusion $D_t T_o/\ell^2$.
    pub trans_diffusion: f64,
    /// The beam length $\ell$ these groups were formed with (m).
    pub beam_length_m: f64,
    /// The bending stiffness $B$ these groups were formed with (N·m²).
    pub bending_stiffness_nm2: f64,
}

impl Groups {
    /// Active-Brownian parameters **dimensionless, time in $T_o$**, lengths in $\ell$:
    /// speed $\mathcal F$, $D_rT_o$, $\omega_bT_o$, $D_tT_o/\ell^2$. In these units the overdamped
    /// drags are $\gamma = 1$ and $\Gamma = \lambda^2/12$ (MODEL.md §3).
    pub fn abp_overdamped(&self) -> AbpParams {
        AbpParams {
            speed: self.force,
            rot_diffusion: self.rot_diffusion,
            bias_rate: self.bias_rate,
            trans_diffusion: self.trans_diffusion,
        }
    }

    /// Active-Brownian parameters **dimensionless, time in $T_i$**, lengths in $\ell$:
    /// speed $\mathcal F/\zeta$, $D_rT_i$, $\omega_bT_i$, $D_tT_i/\ell^2$ (each $T_o$ rate divided
    /// by $\zeta$). Use with [`Groups::inertial_params`].
    pub fn abp_inertial(&self) -> AbpParams {
        AbpParams {
            speed: self.force / self.zeta,
            rot_diffusion: self.rot_diffusion / self.zeta,
            bias_rate: self.bias_rate / self.zeta,
            trans_diffusion: self.trans_diffusion / self.zeta,
        }
    }

    /// Mass and drags **dimensionless, time in $T_i$** (MODEL.md §3,
    /// $\ddot x + \zeta\dot x = \mathcal F e_\parallel$,
    /// $(\lambda^2/12)(\ddot\psi + \zeta\dot\psi) = \dots$): mass 1, drag $\zeta$, inertia
    /// $\lambda^2/12$, rotational drag $\zeta\lambda^2/12$.
    pub fn inertial_params(&self) -> InertialParams {
        let i = self.lambda * self.lambda / 12.0;
        InertialParams { mass: 1.0, drag: self.zeta, inertia: i, rot_drag: self.zeta * i }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_numbers() {
        let s = MicrobotSpec::paper();
        assert!(s.validate().is_ok());
        assert_relative_eq!(s.drag_n_s_m(), 0.02 / 0.154, max_relative = 1e-15);
        assert_relative_eq!(s.rot_diffusion_per_s, 1.0 / 1.3, max_relative = 1e-15);
        assert_relative_eq!(s.inertia(), 7.5e-3 * 45e-3 * 45e-3 / 12.0, max_relative = 1e-15);
        assert_relative_eq!(s.rot_drag(), 0.02 / 0.154 * 45e-3 * 45e-3 / 12.0, max_relative = 1e-15);
    }

    #[test]
    fn time_units_relate_by_zeta_and_speed_is_force() {
        let g = MicrobotSpec::paper().groups(0.1, 1.2e-5);
        let g = match g {
            Ok(g) => g,
            Err(e) => panic!("{e}"),
        };
        assert_relative_eq!(g.t_overdamped_s, g.zeta * g.t_inertial_s, max_relative = 1e-14);
        let v_over = 0.154 * g.t_overdamped_s / 0.1;
        assert_relative_eq!(v_over, g.force, max_relative = 1e-14);
        assert_relative_eq!(g.abp_inertial().speed * g.zeta, g.force, max_relative = 1e-15);
        let ip = g.inertial_params();
        assert_relative_eq!(ip.rot_drag / ip.inertia, g.zeta, max_relative = 1e-15);
    }
}
