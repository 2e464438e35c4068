//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong in `bucklebot-microbot`.
///
/// Fallible functions validate their inputs first and name the offending argument, with its value
/// and the rule it broke, instead of panicking or returning `NaN`. The per-step kernels of
/// [`crate::abp`] do not validate (they sit in the hot loop): validate their parameters once with
/// [`crate::abp::AbpParams::validate`] and [`crate::abp::InertialParams::validate`].
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum MicrobotError {
    /// A parameter is outside its domain (non-finite, negative, zero where a positive value is
    /// needed, …).
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter, as spelled in the field or argument.
        name: &'static str,
        /// The value that was passed (counts are reported as floats).
        value: f64,
        /// Which rule the value broke.
        reason: &'static str,
    },
    /// Two slices that must pair up element by element have different lengths.
    #[error("`{left_name}` has {left} elements but `{right_name}` has {right}")]
    LengthMismatch {
        /// Name of the first slice.
        left_name: &'static str,
        /// Its length.
        left: usize,
        /// Name of the second slice.
        right_name: &'static str,
        /// Its length.
        right: usize,
    },
    /// A fit needs more usable points than it was given.
    #[error("{what} needs at least {needed} usable points, found {found}")]
    TooFewPoints {
        /// What was being computed.
        what: &'static str,
        /// Points needed.
        needed: usize,
        /// Usable points found.
        found: usize,
    },
}

/// Shorthand used throughout the crate.
pub(crate) type Result<T> = core::result::Result<T, MicrobotError>;

/// `Ok(x)` if `x` is finite.
pub(crate) fn finite(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(MicrobotError::InvalidParameter { name, value: x, reason: "must be finite" })
    }
}

/// `Ok(x)` if `x` is finite and `x ≥ 0`.
pub(crate) fn non_negative(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(MicrobotError::InvalidParameter { name, value: x, reason: "must be finite and non-negative" })
    }
}

/// `Ok(x)` if `x` is finite and `x > 0`.
pub(crate) fn positive(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(MicrobotError::InvalidParameter { name, value: x, reason: "must be finite and positive" })
    }
}
