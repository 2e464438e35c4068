//! Planar Kirchhoff elastica (being written).
#![allow(missing_docs)]
pub mod cheb;
pub mod continuation;
mod dense;
pub mod error;
mod newton;
mod sparse;
pub mod stats;
pub mod steady;

pub mod beam;
pub mod clamped;

pub use continuation::{sweep, Continuation};
pub use error::ElasticaError;
pub use stats::SolverStats;
pub use steady::{onset_force, solve_steady, solve_steady_from, SteadyConfig, SteadyProblem, SteadyState};

pub use beam::BeamSpec;
pub use clamped::{ClampedConfig, ClampedProblem, ClampedSolution, ClampedSolver, Discretization, NodalLoad};
