//! Power-law fits $y = a x^b$, as used for scaling exponents (e.g. $\tau_r \propto
//! \sqrt{\mathcal F}$, MSD $\propto t^{1.4}$).

use crate::error::{AnalyticError, Result};

/// Least-squares fit of $y = a x^b$ on log–log axes: ordinary least squares of
/// $\ln y = \ln a + b\ln x$. Returns $(a, b)$.
///
/// Units are the caller's: $a$ carries the units of $y/x^b$, $b$ is dimensionless.
///
/// ```
/// use bucklebot_analytic::fit::power_law;
/// let x = [1.0, 2.0, 4.0, 8.0];
/// let y: Vec<f64> = x.iter().map(|x: &f64| 3.0 * x.powf(0.5)).collect();
/// let (a, b) = power_law(&x, &y)?;
/// assert!((a - 3.0).abs() < 1e-12 && (b - 0.5).abs() < 1e-12);
/// # Ok::<(), bucklebot_analytic::AnalyticError>(())
/// ```
///
/// # Errors
/// [`AnalyticError::InvalidParameter`] if `x` and `y` differ in length, hold fewer than two
/// points, contain a value that is not finite and strictly positive, or if all `x` are equal
/// (the slope is then undetermined).
pub fn power_law(x: &[f64], y: &[f64]) -> Result<(f64, f64)> {
    if x.len() != y.len() {
        return Err(AnalyticError::InvalidParameter {
            name: "y",
            value: y.len() as f64,
            reason: "must have as many points as x",
        });
    }
    if x.len() < 2 {
        return Err(AnalyticError::InvalidParameter {
            name: "x",
            value: x.len() as f64,
            reason: "need at least two points",
        });
    }
    for (name, data) in [("x", x), ("y", y)] {
        if let Some(&bad) = data.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(AnalyticError::InvalidParameter {
                name,
                value: bad,
                reason: "every value must be finite and strictly positive",
            });
        }
    }
    let n = x.len() as f64;
    let mean_lx = x.iter().map(|v| v.ln()).sum::<f64>() / n;
    let mean_ly = y.iter().map(|v| v.ln()).sum::<f64>() / n;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for (xi, yi) in x.iter().zip(y) {
        let dx = xi.ln() - mean_lx;
        sxx += dx * dx;
        sxy += dx * (yi.ln() - mean_ly);
    }
    if sxx <= 0.0 {
        return Err(AnalyticError::InvalidParameter {
            name: "x",
            value: x[0],
            reason: "all x are equal: the exponent is undetermined",
        });
    }
    let b = sxy / sxx;
    let a = (mean_ly - b * mean_lx).exp();
    Ok((a, b))
}
