//! Solver statistics returned with each result.
use serde::Serialize;

/// What one solve cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct SolverStats {
    /// Newton iterations (Jacobian solves).
    pub iterations: usize,
    /// Max-norm of the residual at the returned iterate.
    pub residual: f64,
    /// Numeric factorizations of the Jacobian.
    pub factorizations: usize,
    /// Symbolic factorizations (sparse solvers only; reused across iterations and solves).
    pub symbolic_factorizations: usize,
}

impl SolverStats {
    /// Adds the counts of `other` to `self` (the residual is taken from `other`).
    pub fn accumulate(&mut self, other: &SolverStats) {
        self.iterations += other.iterations;
        self.factorizations += other.factorizations;
        self.symbolic_factorizations += other.symbolic_factorizations;
        self.residual = other.residual;
    }
}
