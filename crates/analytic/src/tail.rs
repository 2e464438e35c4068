//! Linear stability of the straight tail (MODEL.md §7 and §10) with a quasi-static beam, in closed
//! form.
//!
//! The beam is clamped at s = 0 along +x; the microbot sits in the terminal collar at s = 1 and
//! pushes back toward the clamp with force 𝓕 (ψ = π, n = (−𝓕, 0)). Perturb the tip angle by φ
//! (ψ = π + φ) and the beam's force by n_y. The quasi-static beam θ'' + 𝓕θ + n_y = 0 with θ(0) = 0
//! gives, with k = √𝓕 and ñ = n_y/𝓕,
//!
//! ```text
//! θ(s) = a sin ks + ñ (cos ks − 1)
//! ```
//!
//! and the microbot (overdamped, drag 1 and λ²/12, collar at its front) adds
//!
//! ```text
//! θ(1) = φ                                                     (clamp in the collar)
//! σ [∫θ ds + (λ/2) φ] = −𝓕 φ − 𝓕 ñ                              (y of its centre)
//! σ (λ²/12) φ = (λ/2)(𝓕 ñ + 𝓕 φ) − θ'(1)                       (its angle)
//! ```
//!
//! (its x is fixed at first order by the inextensible beam). Modes e^{σt} exist where the 3 × 3
//! determinant in (a, ñ, φ) vanishes: a quadratic c₂σ² + c₁σ + c₀ = 0. The straight tail loses
//! stability to beating (a Hopf bifurcation) where c₁ changes sign with c₀/c₂ > 0: then
//! σ = ±iω, ω = √(c₀/c₂). This is the independent reference of the simulation crate's
//! eigenvalue computation (which linearises the discretised equations numerically).

use crate::error::{finite, AnalyticError, Result};

/// The coefficients (c₀, c₁, c₂) of the straight tail's characteristic polynomial
/// c₂σ² + c₁σ + c₀ at force `force` (𝓕 > 0) and length ratio `lambda` (λ ≥ 0), in the
/// quasi-static-beam limit (time unit T_o).
pub fn characteristic(force: f64, lambda: f64) -> Result<[f64; 3]> {
    let f = finite("force", force)?;
    let l = finite("lambda", lambda)?;
    if f <= 0.0 {
        return Err(AnalyticError::InvalidParameter { name: "force", value: f, reason: "must be > 0" });
    }
    if l < 0.0 {
        return Err(AnalyticError::InvalidParameter {
            name: "lambda",
            value: l,
            reason: "must be non-negative",
        });
    }
    let k = f.sqrt();
    let (s, c) = k.sin_cos();
    // Rows: unknowns (a, ñ, φ); each row is m0 + σ m1.
    let m0 = [[s, c - 1.0, -1.0], [0.0, f, f], [k * c, -0.5 * l * f - k * s, -0.5 * l * f]];
    let m1 = [[0.0, 0.0, 0.0], [(1.0 - c) / k, s / k - 1.0, 0.5 * l], [0.0, 0.0, l * l / 12.0]];
    let det_at = |sigma: f64| {
        let m: Vec<[f64; 3]> = (0..3)
            .map(|i| [m0[i][0] + sigma * m1[i][0], m0[i][1] + sigma * m1[i][1], m0[i][2] + sigma * m1[i][2]])
            .collect();
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    // The determinant is exactly quadratic in σ (σ enters two rows linearly).
    let (d0, dp, dm) = (det_at(0.0), det_at(1.0), det_at(-1.0));
    Ok([d0, 0.5 * (dp - dm), 0.5 * (dp + dm) - d0])
}

/// The straight tail's onset of beating (quasi-static beam).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TailHopf {
    /// 𝓕_c.
    pub force: f64,
    /// ω at onset (rad/T_o).
    pub omega: f64,
}

/// The Hopf point of the straight tail for `lambda` > 0: the smallest 𝓕 where c₁ changes sign
/// with c₀/c₂ > 0 ([`characteristic`]), bracketed by a scan (×1.01 from 𝓕 = 0.1 up to 10⁴) and
/// bisected to the last bit.
pub fn hopf(lambda: f64) -> Result<TailHopf> {
    let l = finite("lambda", lambda)?;
    if l <= 0.0 {
        return Err(AnalyticError::InvalidParameter {
            name: "lambda",
            value: l,
            reason: "must be > 0 (at λ = 0 the microbot has no rotational drag and the tail cannot beat)",
        });
    }
    let c1 = |f: f64| characteristic(f, l).map(|c| c[1] / c[2]);
    let mut lo = 0.1;
    let mut g_lo = c1(lo)?;
    loop {
        let hi = lo * 1.01;
        if hi > 1e4 {
            return Err(AnalyticError::NoConvergence { what: "tail Hopf bracket", iterations: 0 });
        }
        let g_hi = c1(hi)?;
        let [c0, _, c2] = characteristic(hi, l)?;
        if (g_lo > 0.0) != (g_hi > 0.0) && c0 / c2 > 0.0 {
            let (mut a, mut b) = (lo, hi);
            let positive_at_a = g_lo > 0.0;
            for _ in 0..200 {
                let mid = 0.5 * (a + b);
                if mid <= a || mid >= b {
                    break;
                }
                if (c1(mid)? > 0.0) == positive_at_a {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            let force = 0.5 * (a + b);
            let [c0, _, c2] = characteristic(force, l)?;
            return Ok(TailHopf { force, omega: (c0 / c2).sqrt() });
        }
        lo = hi;
        g_lo = g_hi;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    /// At small 𝓕 the straight tail is stable: both roots have Re σ < 0 (c₁/c₂ > 0, c₀/c₂ > 0).
    #[test]
    fn weak_push_is_stable() {
        let [c0, c1, c2] = characteristic(1.0, 0.3).unwrap();
        assert!(c1 / c2 > 0.0 && c0 / c2 > 0.0);
    }

    /// As 𝓕 → 0 the tip's translational root tends to the cantilever's −3 B/ℓ³ (over a drag of
    /// 1) and the rotational one to the collar's −(θ'(1) per φ)/(λ²/12) at zero force.
    #[test]
    fn zero_force_roots_are_the_cantilever_and_the_collar() {
        // λ → 0 makes c₂ → 0: then the single root is −c₀/c₁ = −3.
        let [c0, c1, _] = characteristic(1e-8, 0.0).unwrap();
        assert!((-c0 / c1 + 3.0).abs() < 1e-6, "{}", -c0 / c1);
    }

    #[test]
    fn onset_is_a_crossing() {
        for l in [0.05, 0.3, 0.9] {
            let h = hopf(l).unwrap();
            let below = characteristic(h.force * 0.99, l).unwrap();
            let above = characteristic(h.force * 1.01, l).unwrap();
            assert!(below[1] / below[2] > 0.0 && above[1] / above[2] < 0.0, "λ = {l}");
            assert!(h.omega > 0.0);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(hopf(0.0).is_err());
        assert!(hopf(f64::NAN).is_err());
        assert!(characteristic(-1.0, 0.3).is_err());
    }
}
