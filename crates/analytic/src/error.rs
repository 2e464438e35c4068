//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong in `bucklebot-analytic`.
///
/// Every fallible function validates its inputs first and reports the offending argument by
/// name, with its value and the rule it broke, instead of panicking or returning `NaN`.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum AnalyticError {
    /// An argument is outside the function's domain (non-finite, negative, mode 0, …).
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the argument, as spelled in the function's signature.
        name: &'static str,
        /// The value that was passed (a length is reported as a float).
        value: f64,
        /// Which rule the value broke.
        reason: &'static str,
    },
    /// A scalar root finder did not reach its tolerance within its iteration budget.
    #[error("{what} did not converge in {iterations} iterations")]
    NoConvergence {
        /// What was being solved for.
        what: &'static str,
        /// Iterations spent before giving up.
        iterations: usize,
    },
}

/// Shorthand used throughout the crate.
pub(crate) type Result<T> = core::result::Result<T, AnalyticError>;

/// `Ok(x)` if `x` is finite, else [`AnalyticError::InvalidParameter`].
pub(crate) fn finite(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(AnalyticError::InvalidParameter { name, value: x, reason: "must be finite" })
    }
}

/// `Ok(x)` if `x` is finite and `x ≥ 0`, else [`AnalyticError::InvalidParameter`].
pub(crate) fn non_negative(name: &'static str, x: f64) -> Result<f64> {
    let x = finite(name, x)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(AnalyticError::InvalidParameter { name, value: x, reason: "must be non-negative" })
    }
}

/// `Ok(mode)` if `mode ≥ 1`, else [`AnalyticError::InvalidParameter`].
pub(crate) fn mode_at_least_one(mode: usize) -> Result<usize> {
    if mode >= 1 {
        Ok(mode)
    } else {
        Err(AnalyticError::InvalidParameter { name: "mode", value: 0.0, reason: "modes are numbered from 1" })
    }
}
