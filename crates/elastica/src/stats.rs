//! Solver statistics returned with each result.
use serde::Serialize;

/// What one solve cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct SolverStats {
    /// Newton iterations (Jacobian solves).
    pub iterations: usize,
    /// Max-norm of the residual at the returned iterate (NaN, `null` in JSON, if none).
    #[serde(deserialize_with = "nan_for_null")]
    pub residual: f64,
    /// Numeric factorizations of the Jacobian.
    pub factorizations: usize,
    /// Symbolic factorizations (sparse solvers only; reused across iterations and solves).
    pub symbolic_factorizations: usize,
    /// Solves that stopped at the rounding floor of their residual
    /// ([`crate::newton::NewtonOptions::round_off_floor`]: two full updates in a row below it, the
    /// second at least half the first) instead of at the tolerance: their last update is at
    /// most the floor, not below `tol`. Only the steady solver sets a floor (absent in older
    /// outputs and checkpoints: 0).
    #[serde(default)]
    pub round_off_stops: usize,
}

fn nan_for_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(<Option<f64> as serde::Deserialize>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl SolverStats {
    /// Adds the counts of `other` to `self` (the residual is taken from `other`).
    pub fn accumulate(&mut self, other: &SolverStats) {
        self.iterations += other.iterations;
        self.factorizations += other.factorizations;
        self.symbolic_factorizations += other.symbolic_factorizations;
        self.round_off_stops += other.round_off_stops;
        self.residual = other.residual;
    }
}
