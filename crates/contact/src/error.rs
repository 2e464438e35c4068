//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong in `bucklebot-contact`.
///
/// Constructors and loaders validate their inputs and name the offending parameter or world-file
/// key (`disc[3].radius`, `maze[0].layout`), with the value and the rule it broke. The per-contact
/// kernels of [`crate::loads`] do not validate (they sit in the stepper's hot loop): build their
/// inputs through the validating constructors ([`crate::law::NormalLaw::new`],
/// [`crate::law::Friction::new`], [`crate::world::World::validate`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ContactError {
    /// A numeric parameter is outside its domain (non-finite, negative, zero where a positive
    /// value is needed, …).
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter, as spelled in the field or argument.
        name: &'static str,
        /// The value that was passed (counts are reported as floats).
        value: f64,
        /// Which rule the value broke.
        reason: &'static str,
    },
    /// A world (from a file or built in code) is inconsistent; `key` names the offending entry
    /// as a path into the world file (`polyline[2].points`).
    #[error("invalid world entry `{key}`: {reason}")]
    InvalidWorld {
        /// Path of the offending key, e.g. `disc[3].radius`.
        key: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The world file is not valid TOML or does not match the schema (unknown key, wrong type,
    /// missing field). The message is the TOML parser's, which names the key and its line.
    #[error("world file{}: {message}", path.as_deref().map(|p| format!(" `{p}`")).unwrap_or_default())]
    Parse {
        /// The file, when the text came from one.
        path: Option<String>,
        /// The parser's message (key, line and column).
        message: String,
    },
    /// Reading or writing a world file failed.
    #[error("cannot access world file `{path}`: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A maze layout (ASCII art) has a character where the grid does not allow one.
    #[error("maze layout line {line}, column {column}: {reason}")]
    MazeLayout {
        /// Line of the layout, counted from 1 (the first non-empty line).
        line: usize,
        /// Column, counted from 1.
        column: usize,
        /// What was expected there.
        reason: String,
    },
    /// Random placement of non-overlapping discs gave up.
    #[error("placed only {placed} of {requested} discs after {attempts} attempts: region too crowded")]
    Placement {
        /// Discs placed before giving up.
        placed: usize,
        /// Discs asked for.
        requested: usize,
        /// Candidate positions tried.
        attempts: usize,
    },
}

/// Shorthand used throughout the crate.
pub(crate) type Result<T> = core::result::Result<T, ContactError>;

/// `Ok(x)` if `x` is finite.
pub(crate) fn finite(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ContactError::InvalidParameter { name, value: x, reason: "must be finite" })
    }
}

/// `Ok(x)` if `x` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(ContactError::InvalidParameter { name, value: x, reason: "must be finite and > 0" })
    }
}

/// `Ok(x)` if `x` is finite and non-negative.
pub(crate) fn non_negative(name: &'static str, x: f64) -> Result<f64> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(ContactError::InvalidParameter { name, value: x, reason: "must be finite and >= 0" })
    }
}
