//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong in an experiment: the layer below's error with its source kept,
/// or a setting of the experiment itself that is out of its domain.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// A beam could not be made (`bucklebot-elastica`).
    #[error(transparent)]
    Elastica(#[from] bucklebot_elastica::ElasticaError),
    /// The microbot's groups could not be formed (`bucklebot-microbot`).
    #[error(transparent)]
    Microbot(#[from] bucklebot_microbot::MicrobotError),
    /// The world could not be converted or checked (`bucklebot-contact`).
    #[error(transparent)]
    Contact(#[from] bucklebot_contact::ContactError),
    /// The simulation could not be set up or run (`bucklebot-sim`).
    #[error(transparent)]
    Sim(#[from] bucklebot_sim::SimError),
    /// A noise-free release did not end on the steady state it should reach.
    #[error("release at 𝓕 = {force}, λ = {lambda} ended at ψ = {psi}, not the steady {psi_steady}")]
    NotSteady {
        /// 𝓕.
        force: f64,
        /// λ.
        lambda: f64,
        /// ψ at the end of the release.
        psi: f64,
        /// The steady solver's ψ.
        psi_steady: f64,
    },
    /// A world file that should bound a room has no walls.
    #[error("{0} has no walls")]
    NoWalls(String),
    /// A setting of the experiment is outside its domain.
    #[error("invalid setting `{name}` = {value}: {reason}")]
    InvalidSetting {
        /// The setting's name, as spelled in its field.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it broke.
        reason: &'static str,
    },
}

/// Result with [`ExperimentError`].
pub type Result<T> = std::result::Result<T, ExperimentError>;
