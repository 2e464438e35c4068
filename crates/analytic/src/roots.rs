//! A safeguarded scalar Newton solver (Newton steps inside a shrinking bisection bracket).

use crate::error::{AnalyticError, Result};

/// Iteration budget of [`newton_bracketed`]; bisection alone needs < 1100 steps to exhaust
/// the doubles between any two finite bounds, and the Newton phase far fewer.
const MAX_ITERATIONS: usize = 200;

/// Root of `f` in `[lo, hi]`, where `f(lo)` and `f(hi)` have opposite signs (or one is 0).
///
/// `fdf(x)` returns `(f(x), f'(x))`. Newton steps are taken from `x0` (clamped into the
/// bracket); a step that leaves the bracket, or fails to shrink at least geometrically, is
/// replaced by bisection (the `rtsafe` scheme of Numerical Recipes). Stops when a step is
/// below `4 ε |x|` (plus a tiny absolute floor), when the bracket has collapsed to that
/// size, or when `f(x) = 0` exactly.
pub(crate) fn newton_bracketed(
    what: &'static str,
    mut fdf: impl FnMut(f64) -> (f64, f64),
    mut lo: f64,
    mut hi: f64,
    x0: f64,
) -> Result<f64> {
    let (f_lo, _) = fdf(lo);
    let (f_hi, _) = fdf(hi);
    if f_lo == 0.0 {
        return Ok(lo);
    }
    if f_hi == 0.0 {
        return Ok(hi);
    }
    if !(f_lo.is_finite() && f_hi.is_finite()) || (f_lo > 0.0) == (f_hi > 0.0) {
        return Err(AnalyticError::NoConvergence { what, iterations: 0 });
    }
    // Orient so that f(lo) < 0 < f(hi) (lo may then exceed hi; only the labels matter).
    if f_lo > 0.0 {
        core::mem::swap(&mut lo, &mut hi);
    }
    let tolerance = |x: f64| 4.0 * f64::EPSILON * x.abs() + 1e-300;
    let mut x = if x0.is_finite() && (x0 - lo) * (x0 - hi) <= 0.0 { x0 } else { 0.5 * (lo + hi) };
    let mut step_old = (hi - lo).abs();
    let mut step = step_old;
    for _ in 0..MAX_ITERATIONS {
        let (fx, dfx) = fdf(x);
        if fx == 0.0 {
            return Ok(x);
        }
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - fx / dfx;
        if newton.is_finite() && (newton - x).abs() <= tolerance(x) {
            // Converged: the Newton correction is at rounding level.
            return Ok(newton);
        }
        let inside = newton.is_finite() && (newton - lo) * (newton - hi) < 0.0;
        let fast_enough = (2.0 * fx).abs() <= (step_old * dfx).abs();
        step_old = step;
        let next = if inside && fast_enough { newton } else { 0.5 * (lo + hi) };
        step = (next - x).abs();
        x = next;
        if step <= tolerance(x) || (hi - lo).abs() <= tolerance(x) {
            return Ok(x);
        }
    }
    Err(AnalyticError::NoConvergence { what, iterations: MAX_ITERATIONS })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    #[test]
    fn finds_sqrt_two() {
        let r = newton_bracketed("sqrt 2", |x| (x * x - 2.0, 2.0 * x), 0.0, 2.0, 1.0).unwrap();
        assert!((r - core::f64::consts::SQRT_2).abs() <= 2.0 * f64::EPSILON);
    }

    #[test]
    fn decreasing_function_and_bad_guess() {
        let r = newton_bracketed("cos", |x| (x.cos(), -x.sin()), 3.0, 0.0, 1e9).unwrap();
        assert!((r - core::f64::consts::FRAC_PI_2).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn zero_derivative_falls_back_to_bisection() {
        // f = x³ has f'(0) = 0: Newton from 0 would divide by zero.
        let r = newton_bracketed("cube", |x| (x * x * x - 1e-3, 3.0 * x * x), -1.0, 1.0, 0.0).unwrap();
        assert!((r - 0.1).abs() < 1e-15);
    }

    #[test]
    fn no_sign_change_is_an_error() {
        let e = newton_bracketed("square", |x| (x * x + 1.0, 2.0 * x), -1.0, 1.0, 0.0);
        assert!(matches!(e, Err(AnalyticError::NoConvergence { .. })));
    }
}
