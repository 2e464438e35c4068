//! The $\lambda = 0$ steady state: the pinned elastica (MODEL.md §5).
//!
//! With point-like microbots ($\lambda = 0$) the ends carry no moment, and the steady beam solves
//! the pendulum equation
//!
//! $$\theta'' = -P\sin\theta,\qquad P = \mathcal F\cos\psi,\qquad
//! \theta(0) = \psi,\ \theta'(0) = 0,\ \theta(1) = -\psi ,$$
//!
//! where $\psi$ is the microbots' tilt and $-\mathcal F\cos\psi$ the thrust along the beam's
//! chord. Mode $j \ge 1$ makes $2j-1$ half swings of the pendulum over $s \in [0, 1]$. With modulus
//! $k = \sin(\psi/2)$ (parameter $m = k^2$) and the complete elliptic integrals $K(k)$, $E(k)$:
//!
//! | quantity | closed form |
//! |---|---|
//! | force | $\mathcal F\cos\psi = 4(2j-1)^2K(k)^2$ |
//! | shape | $\sin(\theta/2) = k\\,\operatorname{cd}(\mu s \mid k)$, $\mu = 2(2j-1)K(k) = \sqrt{P}$ |
//! | width | $w = \int_0^1\cos\theta\\,ds = 2E(k)/K(k) - 1$ (any mode) |
//! | speed | $V/V_f = \sin\psi$ |
//!
//! The straight beam buckles into mode $j$ at $\mathcal F = (2j-1)^2\pi^2$ ($\psi\to0$), and
//! $\psi \to \pi/2$ as $\mathcal F\to\infty$. Everything is dimensionless: lengths in $\ell$,
//! forces in $B/\ell^2$, angles in radians. $K$ and $E$ come from the `ellip` crate.

use crate::error::{finite, mode_at_least_one, non_negative, AnalyticError, Result};
use crate::jacobi::sn_cn_dn;
use crate::roots::newton_bracketed;
use core::f64::consts::{FRAC_PI_2, PI};

/// Largest admissible tilt: the last double below `FRAC_PI_2` (ψ = π/2 needs infinite force).
const PSI_MAX: f64 = f64::from_bits(FRAC_PI_2.to_bits() - 1);

/// Complete elliptic integrals at tilt ψ: returns $(k, K(k), E(k))$ with $k = \sin(\psi/2)$.
fn complete(psi: f64) -> Result<(f64, f64, f64)> {
    let k = (0.5 * psi).sin();
    let m = k * k;
    let (kk, ee) = ellip::ellipke(m).map_err(|reason| AnalyticError::InvalidParameter {
        name: "m = k²",
        value: m,
        reason,
    })?;
    Ok((k, kk, ee))
}

/// $dK/dk = E/(k(1-k^2)) - K/k$; its Maclaurin series below $k = 10^{-2}$, where the
/// identity loses digits to cancellation ($dK/dk \to \pi k/4$ as $k\to0$).
fn d_ellipk_dk(k: f64, kk: f64, ee: f64) -> f64 {
    if k < 1e-2 {
        let k2 = k * k;
        FRAC_PI_2 * k * (0.5 + k2 * (9.0 / 16.0 + k2 * (75.0 / 128.0 + k2 * (1225.0 / 2048.0))))
    } else {
        (ee - (1.0 - k * k) * kk) / (k * (1.0 - k * k))
    }
}

/// Checks $\psi \in [0, \pi/2)$.
fn check_psi(psi: f64) -> Result<f64> {
    let psi = non_negative("psi", psi)?;
    if psi < FRAC_PI_2 {
        Ok(psi)
    } else {
        Err(AnalyticError::InvalidParameter {
            name: "psi",
            value: psi,
            reason: "must be below π/2 (ψ = π/2 needs infinite force)",
        })
    }
}

/// $(2j-1)$ as a float.
fn half_waves(mode: usize) -> f64 {
    2.0 * mode as f64 - 1.0
}

/// $\mathcal F\cos\psi = 4(2j-1)^2K(k)^2$, defined on $\psi \in [0, \pi]$ (including ψ = π/2,
/// where $\mathcal F$ itself is infinite). Unvalidated helper.
pub(crate) fn force_cos_psi(psi: f64, mode: usize) -> Result<f64> {
    let (_, kk, _) = complete(psi)?;
    let n = half_waves(mode);
    Ok(4.0 * n * n * kk * kk)
}

/// Force of the mode-`mode` pinned elastica at tilt `psi`:
/// $\mathcal F = 4(2j-1)^2K(k)^2/\cos\psi$, $k = \sin(\psi/2)$, in units of $B/\ell^2$.
///
/// `psi` ($\psi$, radians) must lie in $[0, \pi/2)$; `mode` ($j$) must be $\ge 1$.
/// $\psi = 0$ gives the onset $(2j-1)^2\pi^2$.
///
/// ```
/// use bucklebot_analytic::pinned::force_from_psi;
/// let psi = std::f64::consts::FRAC_PI_3;
/// assert!((force_from_psi(psi, 1)? * psi.cos() - 11.367).abs() < 5e-4);
/// # Ok::<(), bucklebot_analytic::AnalyticError>(())
/// ```
///
/// # Errors
/// [`AnalyticError::InvalidParameter`] for `psi` outside $[0, \pi/2)$ or not finite, or
/// `mode = 0`.
pub fn force_from_psi(psi: f64, mode: usize) -> Result<f64> {
    let psi = check_psi(psi)?;
    let mode = mode_at_least_one(mode)?;
    Ok(force_cos_psi(psi, mode)? / psi.cos())
}

/// Tilt $\psi$ (radians) of the mode-`mode` pinned elastica under force `force`
/// ($\mathcal F$, units of $B/\ell^2$): the inverse of [`force_from_psi`].
///
/// Returns 0 (straight beam) at and below the onset $\mathcal F = (2j-1)^2\pi^2$; above it the
/// root in $(0, \pi/2)$ of $h(\psi) = 4(2j-1)^2K(k)^2 - \mathcal F\cos\psi$, which increases
/// strictly. Newton's method on $h$, with
/// $h' = 4(2j-1)^2\\,K\\,\tfrac{dK}{dk}\cos(\psi/2) + \mathcal F\sin\psi$ and
/// $\tfrac{dK}{dk} = \tfrac{E}{k(1-k^2)} - \tfrac{K}{k}$, is safeguarded by bisection inside the
/// bracket $\arccos(4(2j-1)^2K(1/\sqrt2)^2/\mathcal F) \le \psi \le
/// \arccos((2j-1)^2\pi^2/\mathcal F)$. Accuracy: a few ulp of $h$, i.e. $|\Delta\psi| \lesssim
/// 10^{-14}$ except just above onset, where $\psi$ is ill-conditioned in $\mathcal F$
/// ($d\psi/d\mathcal F \propto 1/\psi$).
///
/// ```
/// use bucklebot_analytic::pinned::{force_from_psi, psi_from_force};
/// let psi = psi_from_force(50.0, 1)?;
/// assert!((force_from_psi(psi, 1)? - 50.0).abs() < 1e-12);
/// assert_eq!(psi_from_force(5.0, 1)?, 0.0);
/// # Ok::<(), bucklebot_analytic::AnalyticError>(())
/// ```
///
/// # Errors
/// [`AnalyticError::InvalidParameter`] for a negative or non-finite `force`, `mode = 0`, or a
/// force so large (beyond about $10^{17}$) that $\psi$ rounds to $\pi/2$ in double precision;
/// [`AnalyticError::NoConvergence`] if the root finder fails (not expected for valid input).
pub fn psi_from_force(force: f64, mode: usize) -> Result<f64> {
    let force = non_negative("force", force)?;
    let mode = mode_at_least_one(mode)?;
    let n2 = half_waves(mode).powi(2);
    let onset = n2 * PI * PI;
    if force <= onset {
        return Ok(0.0);
    }
    let h = |psi: f64| -> (f64, f64) {
        match complete(psi) {
            Ok((k, kk, ee)) => {
                let value = 4.0 * n2 * kk * kk - force * psi.cos();
                let slope = 4.0 * n2 * kk * d_ellipk_dk(k, kk, ee) * (0.5 * psi).cos() + force * psi.sin();
                (value, slope)
            }
            // Not reachable for ψ ∈ [0, π/2]; a NaN makes the solver report failure.
            Err(_) => (f64::NAN, f64::NAN),
        }
    };
    let (_, k_max, _) = complete(FRAC_PI_2)?;
    let mut lo = (4.0 * n2 * k_max * k_max / force).min(1.0).acos();
    let mut hi = (onset / force).acos().min(PSI_MAX);
    // The bracket is exact in real arithmetic; rounding may nudge it past the root.
    if h(lo).0 > 0.0 {
        lo = 0.0;
    }
    if h(hi).0 < 0.0 {
        hi = PSI_MAX;
        if h(hi).0 < 0.0 {
            return Err(AnalyticError::InvalidParameter {
                name: "force",
                value: force,
                reason: "too large: ψ is not resolvable below π/2 in double precision",
            });
        }
    }
    let guess = (1.6 * (force / onset - 1.0)).sqrt();
    newton_bracketed("pinned elastica tilt ψ(𝓕)", h, lo, hi, guess)
}

/// Width (end-to-end distance along the chord) of the pinned elastica at tilt `psi`:
/// $w = \int_0^1\cos\theta\\,ds = 2E(k)/K(k) - 1$, $k = \sin(\psi/2)$, in units of $\ell$.
///
/// The same for every mode. $w(0) = 1$ (straight), decreasing to $w \approx 0.457$ as
/// $\psi\to\pi/2$. Returns a plain `f64`: `NaN` for `psi` outside $[0, \pi/2)$.
///
/// ```
/// use bucklebot_analytic::pinned::width_from_psi;
/// assert!((width_from_psi(0.0) - 1.0).abs() < 1e-15);
/// assert!(width_from_psi(2.0).is_nan());
/// ```
pub fn width_from_psi(psi: f64) -> f64 {
    match check_psi(psi).and_then(complete) {
        Ok((_, kk, ee)) => 2.0 * ee / kk - 1.0,
        Err(_) => f64::NAN,
    }
}

/// The translating steady state of a $\lambda = 0$ bucklebot (all fields dimensionless).
///
/// Below onset the beam stays straight: `psi = 0`, `v_over_vf = 0`, `width = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinnedSteady {
    /// Elasto-active number $\mathcal F = F\ell^2/B$ (units of $B/\ell^2$), as given.
    pub force: f64,
    /// Mode $j \ge 1$ of the symmetric family ($2j-1$ half-waves of $\theta$).
    pub mode: usize,
    /// Microbot tilt $\psi \in [0, \pi/2)$ (radians): $\theta(0) = \psi$, $\theta(1) = -\psi$.
    pub psi: f64,
    /// Translation speed over the free speed, $V/V_f = \sin\psi$.
    pub v_over_vf: f64,
    /// Width $w = 2E(k)/K(k) - 1$ (units of $\ell$).
    pub width: f64,
}

/// Steady state of mode `mode` under force `force` ($\mathcal F$, units of $B/\ell^2$) at
/// $\lambda = 0$: $\psi$ from [`psi_from_force`], $V/V_f = \sin\psi$, $w$ from
/// [`width_from_psi`].
///
/// ```
/// use bucklebot_analytic::pinned::steady;
/// let st = steady(1000.0, 1)?;
/// assert!(st.v_over_vf > 0.99 && st.width < 0.5);
/// # Ok::<(), bucklebot_analytic::AnalyticError>(())
/// ```
///
/// # Errors
/// As [`psi_from_force`].
pub fn steady(force: f64, mode: usize) -> Result<PinnedSteady> {
    let psi = psi_from_force(force, mode)?;
    let (_, kk, ee) = complete(psi)?;
    Ok(PinnedSteady { force, mode, psi, v_over_vf: psi.sin(), width: 2.0 * ee / kk - 1.0 })
}

/// Tangent angle $\theta(s)$ (radians) of the mode-`mode` pinned elastica at tilt `psi`, at arc
/// length `s` $\in [0, 1]$ (units of $\ell$):
///
/// $$\sin\frac{\theta}{2} = k\\,\operatorname{cd}(\mu s \mid k),\qquad k = \sin\frac\psi2,\qquad
/// \mu = 2(2j-1)K(k),$$
///
/// so that $\theta(0) = \psi$, $\theta'(0) = 0$, $\theta(1) = -\psi$, and
/// $\theta'' = -\mu^2\sin\theta = -\mathcal F\cos\psi\\,\sin\theta$. The Jacobi function
/// $\operatorname{cd} = \operatorname{cn}/\operatorname{dn}$ is evaluated as
/// $\operatorname{sn}(K - u)$ after reducing $u$ to $[0, K]$ by its symmetries, with
/// $\operatorname{sn}$ from the arithmetic–geometric mean; $\theta(\tfrac12) = 0$ exactly.
///
/// ```
/// use bucklebot_analytic::pinned::theta;
/// assert!((theta(1.0, 1, 0.0)? - 1.0).abs() < 1e-15);
/// assert_eq!(theta(1.0, 1, 0.5)?, 0.0);
/// # Ok::<(), bucklebot_analytic::AnalyticError>(())
/// ```
///
/// # Errors
/// [`AnalyticError::InvalidParameter`] for `psi` outside $[0, \pi/2)$, `mode = 0`, or `s`
/// outside $[0, 1]$ or not finite.
pub fn theta(psi: f64, mode: usize, s: f64) -> Result<f64> {
    let psi = check_psi(psi)?;
    let mode = mode_at_least_one(mode)?;
    let s = finite("s", s)?;
    if !(0.0..=1.0).contains(&s) {
        return Err(AnalyticError::InvalidParameter {
            name: "s",
            value: s,
            reason: "arc length must lie in [0, 1]",
        });
    }
    if psi == 0.0 {
        return Ok(0.0);
    }
    let (k, kk, _) = complete(psi)?;
    // u = μ s = t K with t = 2(2j−1)s; cd has period 4K, is even, and cd(2K − u) = −cd(u).
    let t = (2.0 * half_waves(mode) * s) % 4.0;
    let (sign, v) = if t <= 1.0 {
        (1.0, t)
    } else if t <= 2.0 {
        (-1.0, 2.0 - t)
    } else if t <= 3.0 {
        (-1.0, t - 2.0)
    } else {
        (1.0, 4.0 - t)
    };
    // cd(vK) = sn((1 − v)K), with the end points exact.
    let w = 1.0 - v;
    let cd = if w <= 0.0 {
        0.0
    } else if w >= 1.0 {
        1.0
    } else {
        sn_cn_dn(w * kk, k * k).0
    };
    Ok(2.0 * (k * sign * cd).asin())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    #[test]
    fn psi_max_is_the_double_below_half_pi() {
        assert_eq!(PSI_MAX.to_bits() + 1, FRAC_PI_2.to_bits());
    }

    #[test]
    fn force_cos_psi_check_values() {
        // MODEL.md §5: 11.367 at 60°, 13.750 at 90°, π² at 0.
        let at60 = force_cos_psi(PI / 3.0, 1).unwrap();
        let at90 = force_cos_psi(FRAC_PI_2, 1).unwrap();
        assert!((at60 - 11.367_017_035_003_174).abs() < 1e-13, "{at60}");
        assert!((at90 - 13.750_371_636_040_746).abs() < 1e-13, "{at90}");
        assert!((force_cos_psi(0.0, 1).unwrap() - PI * PI).abs() < 1e-14);
        assert!((force_cos_psi(FRAC_PI_2, 2).unwrap() - 9.0 * at90).abs() < 1e-12);
    }

    #[test]
    fn dk_dk_matches_finite_differences_and_is_continuous() {
        for &k in &[1e-3, 0.009_999, 0.01, 0.1, 0.5, 0.7] {
            let kk = |k: f64| ellip::ellipk(k * k).unwrap();
            let ee = ellip::ellipe(k * k).unwrap();
            let d = d_ellipk_dk(k, kk(k), ee);
            let h = 1e-5_f64.min(k / 4.0);
            let fd = (kk(k + h) - kk(k - h)) / (2.0 * h);
            assert!((d - fd).abs() <= 1e-8 * fd.abs().max(1e-12), "k={k}: {d} vs {fd}");
        }
        // The k → 0 limit πk/4 (finite differences of K are pure noise there).
        for &k in &[0.0, 1e-300, 1e-8, 1e-4] {
            let d = d_ellipk_dk(k, FRAC_PI_2, FRAC_PI_2);
            // dK/dk = (πk/4)(1 + 9k²/8 + …)
            let limit = PI * k / 4.0;
            assert!((d - limit).abs() <= (1.2 * k * k + 4.0 * f64::EPSILON) * limit, "k={k}: {d}");
        }
        // Both branches agree at the switch.
        let k = 1e-2;
        let (kk, ee) = ellip::ellipke(k * k).unwrap();
        let series = d_ellipk_dk(k * (1.0 - 1e-15), kk, ee);
        let identity = (ee - (1.0 - k * k) * kk) / (k * (1.0 - k * k));
        // (the identity itself carries a relative error ~ ε/k² ≈ 2e-12 there)
        assert!((series - identity).abs() < 1e-11 * identity);
    }
}
