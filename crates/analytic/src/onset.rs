//! Onset of buckling for finite microbot length $\lambda = L/\ell$ (SI Section E).
//!
//! Linearizing the steady state of MODEL.md §5 about the straight beam, $\theta'' = -f\theta$
//! with $\theta(0) = \theta_0 = -\theta(1)$ and $\theta'(0) = -\tfrac12 f\lambda\theta_0$, gives the
//! solution antisymmetric about $s = \tfrac12$,
//! $\theta = \theta_0\sin(\sqrt f\\,(\tfrac12 - s))/\sin(\sqrt f/2)$, whose slope condition
//! $\theta'(0) = -\theta_0\sqrt f\cot(\sqrt f/2)$ reads
//! $\theta_0 = \tfrac12\lambda\sqrt f\tan(\sqrt f/2)\\,\theta_0$. A non-trivial solution
//! exists when
//!
//! $$\lambda = \frac{2\cot(\sqrt{f_c}/2)}{\sqrt{f_c}}
//! \quad\Longleftrightarrow\quad \cot x = \lambda x,\qquad x = \sqrt{f_c}/2 .$$
//!
//! The paper's eq:critical force prints $\cot\sqrt{f_c/2}$; that form does not tend to
//! $f_c = \pi^2$ as $\lambda\to0$ and is a misprint (MODEL.md §6).
//!
//! Mode $j \ge 1$ of the symmetric family is the root with $x \in ((j-1)\pi,\\,(j-1)\pi+\pi/2)$
//! (the interval's right end for $\lambda = 0$): $f_c^{(j)}(0) = (2j-1)^2\pi^2$, and
//! $f_c^{(1)}(\lambda) \approx 4/(\lambda + 1/3)$ for large $\lambda$.
//!
//! All forces are the dimensionless $\mathcal F = F\ell^2/B$ (units of $B/\ell^2$).

use crate::error::{mode_at_least_one, non_negative, Result};
use crate::roots::newton_bracketed;
use core::f64::consts::{FRAC_PI_2, PI};

/// Microbot length $\lambda$ at which `force` is the onset force:
/// $\lambda = 2\cot(\sqrt{\mathcal F}/2)/\sqrt{\mathcal F}$ (dimensionless).
///
/// Inverse of [`critical_force`] on $\mathcal F \in (0, \pi^2]$, where it decreases from
/// $+\infty$ to $0$. Beyond $\pi^2$ the formula is evaluated as written (negative between
/// $\pi^2$ and $4\pi^2$, the branches of higher modes further on).
///
/// This function returns a plain `f64`, as its callers use it in plots and tests: `force = 0`
/// gives `+∞`, and a negative or non-finite `force` gives `NaN`.
///
/// ```
/// use bucklebot_analytic::onset::lambda_at_onset;
/// let pi2 = std::f64::consts::PI.powi(2);
/// assert!(lambda_at_onset(pi2).abs() < 1e-15);
/// ```
pub fn lambda_at_onset(force: f64) -> f64 {
    if !(force.is_finite() && force >= 0.0) {
        return f64::NAN;
    }
    if force == 0.0 {
        return f64::INFINITY;
    }
    let x = 0.5 * force.sqrt();
    let (sin, cos) = x.sin_cos();
    cos / (x * sin)
}

/// Onset force of mode `mode` ($j \ge 1$) of the symmetric family at microbot length
/// `lambda` ($\lambda \ge 0$): $f_c = 4x^2$ with $x$ the root of $\cot x = \lambda x$ in
/// $((j-1)\pi,\\,(j-1)\pi+\pi/2]$. Units of $B/\ell^2$.
///
/// The root is found as $y = x - (j-1)\pi \in [0, \pi/2]$ of
/// $g(y) = \operatorname{arccot}(\lambda x) - y$, which is strictly decreasing and convex,
/// by Newton's method safeguarded with bisection (relative accuracy a few ulp).
///
/// # Errors
/// [`AnalyticError::InvalidParameter`](crate::AnalyticError::InvalidParameter) if `lambda` is
/// negative or not finite, or if `mode` is 0;
/// [`AnalyticError::NoConvergence`](crate::AnalyticError::NoConvergence) if the root finder
/// fails (not expected for valid input).
pub fn critical_force_mode(lambda: f64, mode: usize) -> Result<f64> {
    let lambda = non_negative("lambda", lambda)?;
    let mode = mode_at_least_one(mode)?;
    let c = PI * (mode - 1) as f64;
    let g = |y: f64| {
        let x = c + y;
        let lx = lambda * x;
        (1.0_f64.atan2(lx) - y, -lambda / (1.0 + lx * lx) - 1.0)
    };
    let guess = if mode == 1 {
        (1.0 / (lambda + 1.0 / 3.0).sqrt()).min(FRAC_PI_2)
    } else {
        1.0_f64.atan2(lambda * (c + 0.5 * FRAC_PI_2))
    };
    let y = newton_bracketed("onset force: cot x = λ x", g, 0.0, FRAC_PI_2, guess)?;
    let x = c + y;
    Ok(4.0 * x * x)
}

/// Onset force $f_c(\lambda)$ of the first (single-arch) mode, units of $B/\ell^2$:
/// the root of $\lambda = 2\cot(\sqrt{f_c}/2)/\sqrt{f_c}$ with $\sqrt{f_c}/2 \in (0, \pi/2]$.
///
/// $f_c(0) = \pi^2$, $f_c(0.1) \approx 8.1667$, $f_c(0.3) \approx 5.9531$,
/// $f_c(1) \approx 2.9607$, and $f_c \approx 4/\lambda$ for large $\lambda$. Same as
/// [`critical_force_mode`]`(lambda, 1)`.
///
/// ```
/// use bucklebot_analytic::onset::{critical_force, lambda_at_onset};
/// let fc = critical_force(0.3)?;
/// assert!((fc - 5.9531).abs() < 5e-5);
/// assert!((lambda_at_onset(fc) - 0.3).abs() < 1e-14);
/// # Ok::<(), bucklebot_analytic::AnalyticError>(())
/// ```
///
/// # Errors
/// As [`critical_force_mode`].
pub fn critical_force(lambda: f64) -> Result<f64> {
    critical_force_mode(lambda, 1)
}
