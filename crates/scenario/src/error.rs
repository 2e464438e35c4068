//! What can go wrong loading or running a scenario. Every variant keeps its cause
//! ([`std::error::Error::source`]), and [`ScenarioError::is_input`] tells the user's mistakes
//! (bad files, bad parameters, an output folder in use) from the solver's failures.

use bucklebot_contact::ContactError;
use bucklebot_elastica::ElasticaError;
use bucklebot_sim::SimError;
use std::path::PathBuf;

/// A scenario's error.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The scenario file is not valid TOML, has an unknown key, or a value out of its domain.
    /// The message names the file and, where it can, the line, the table and the key.
    #[error("{0}")]
    Invalid(String),
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The `[world]` file could not be loaded, or does not fit the scenario.
    #[error("{scenario}: [world] file {}: {source}", path.display())]
    World {
        /// The scenario's name.
        scenario: String,
        /// The world file.
        path: PathBuf,
        /// The contact crate's error (it names the world file's key).
        source: Box<ContactError>,
    },
    /// The simulator refused the scenario's system or initial state (`context` says what was
    /// being built).
    #[error("{context}{}{source}{hint}", if context.is_empty() { "" } else { ": " })]
    Setup {
        /// What was being built (`"name: [world]"` for a start inside an obstacle, or empty).
        context: String,
        /// The simulator's error.
        source: Box<SimError>,
        /// What to change (may be empty), after the cause.
        hint: String,
    },
    /// The output folder cannot be used as asked.
    #[error("{}: {reason}", path.display())]
    Output {
        /// The folder or file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// An output file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A run failed: the step failed, or the state became non-finite. `note` gives the time unit
    /// of the simulator's message.
    #[error("solver failed: {source}{note}")]
    Run {
        /// The simulator's error.
        source: Box<SimError>,
        /// E.g. ` (times in T_o = 0.0241 s)`.
        note: String,
    },
    /// A run asked for a step the physics does not allow (a fixed noisy step that damps a growing
    /// mode away, docs/STABILITY.md).
    #[error("{0}")]
    StepTooLong(String),
    /// The state became non-finite.
    #[error("the state became non-finite at t = {time} T_o")]
    NonFinite {
        /// Time of the state (T_o).
        time: f64,
    },
    /// summary.json could not be formatted.
    #[error("cannot format the summary: {0}")]
    Format(#[from] serde_json::Error),
}

impl ScenarioError {
    /// Whether this is the user's input (exit status 2 in the CLI) rather than a failure of the
    /// solver or of the output (1).
    pub fn is_input(&self) -> bool {
        match self {
            Self::Invalid(_) | Self::Read { .. } | Self::World { .. } | Self::Output { .. } => true,
            Self::StepTooLong(_) => true,
            Self::Setup { source, .. } => sim_is_input(source),
            Self::Run { .. } | Self::Write { .. } | Self::NonFinite { .. } | Self::Format(_) => false,
        }
    }
}

/// A simulator error caused by its input: a parameter out of its domain, a microbot or contact
/// parameter refused, or a start inside an obstacle.
pub fn sim_is_input(e: &SimError) -> bool {
    matches!(
        e,
        SimError::InvalidParameter { .. }
            | SimError::Elastica(ElasticaError::InvalidParameter { .. })
            | SimError::Microbot(_)
            | SimError::Contact { .. }
            | SimError::Overlap { .. }
    )
}

/// Shorthand.
pub type Result<T, E = ScenarioError> = std::result::Result<T, E>;
