//! The narrowest slit a bucklebot can squeeze through (SI Section F).
//!
//! Pressed into a slit of width $\delta$, the beam is a pinned–pinned strut of length
//! $\delta$ under the microbot thrust $F$; it passes while $F \ge \pi^2 B/\delta^2$, so the
//! smallest passable width is $\delta_{\min} = \pi\sqrt{B/F}$, i.e.
//! $\delta_{\min}/\ell = \pi/\sqrt{\mathcal F}$.
//!
//! The paper's eq:hinge_hinge3 misprints this as $\pi^2 B/(F\ell^2)$; see MODEL.md §6.

use crate::error::{AnalyticError, Result};

/// Smallest passable slit width $\delta_{\min}/\ell = \pi/\sqrt{\mathcal F}$, in units of $\ell$.
///
/// `force` is the elasto-active number $\mathcal F = F\ell^2/B$; it must be finite and
/// strictly positive.
///
/// ```
/// use bucklebot_analytic::slit::min_slit_width;
/// let d = min_slit_width(100.0)?;
/// assert!((d - std::f64::consts::PI / 10.0).abs() < 1e-15);
/// # Ok::<(), bucklebot_analytic::AnalyticError>(())
/// ```
///
/// # Errors
/// [`AnalyticError::InvalidParameter`] if `force` is not finite or not strictly positive.
pub fn min_slit_width(force: f64) -> Result<f64> {
    let force = crate::error::finite("force", force)?;
    if force <= 0.0 {
        return Err(AnalyticError::InvalidParameter {
            name: "force",
            value: force,
            reason: "must be strictly positive",
        });
    }
    Ok(core::f64::consts::PI / force.sqrt())
}
