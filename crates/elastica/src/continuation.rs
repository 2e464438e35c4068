//! Natural-parameter continuation of the steady branch in 𝓕.
//!
//! Each step starts Newton from the previous state with the amplitude $q = \psi^2$ predicted by
//! secant extrapolation of the last two points. Because $q$ crosses zero transversally at onset
//! (see [`crate::steady`]), a sweep passes from the straight beam ($q < 0$) onto the buckled
//! branch ($q > 0$) without special treatment: the switch at onset is the sign change of $q$.

use crate::error::ElasticaError;
use crate::stats::SolverStats;
use crate::steady::{with_solver, SteadyConfig, SteadyProblem, SteadyState};

/// Follows one branch (λ and mode fixed) through a sequence of forces.
#[derive(Debug, Clone)]
pub struct Continuation {
    config: SteadyConfig,
    lambda: f64,
    mode: usize,
    last: Option<SteadyState>,
    previous: Option<(f64, f64)>,
    /// Statistics summed over all steps.
    pub stats: SolverStats,
    /// Steps that had to fall back to a cold start.
    pub cold_starts: usize,
}

impl Continuation {
    /// A continuation of mode `mode` at λ = `lambda`.
    pub fn new(lambda: f64, mode: usize, config: SteadyConfig) -> Result<Self, ElasticaError> {
        config.validate()?;
        SteadyProblem { force: 0.0, lambda, mode }.validate()?;
        Ok(Self {
            config,
            lambda,
            mode,
            last: None,
            previous: None,
            stats: SolverStats::default(),
            cold_starts: 0,
        })
    }

    /// Solves at `force`, warm-started from the previous step.
    pub fn step(&mut self, force: f64) -> Result<SteadyState, ElasticaError> {
        let problem = SteadyProblem { force, lambda: self.lambda, mode: self.mode };
        problem.validate()?;
        let predicted = match (&self.last, self.previous) {
            (Some(last), Some((f_prev, q_prev))) if last.q.is_finite() && q_prev.is_finite() => {
                let df = last.force - f_prev;
                if df.abs() > 0.0 {
                    Some(last.q + (last.q - q_prev) / df * (force - last.force))
                } else {
                    Some(last.q)
                }
            }
            (Some(last), _) if last.q.is_finite() => Some(last.q),
            _ => None,
        };
        let result = with_solver(&self.config, self.mode, |solver| match (&self.last, predicted) {
            (Some(last), Some(q)) => match solver.solve_from(&problem, last, q) {
                Ok(state) => Ok((state, false)),
                Err(_) => solver.solve(&problem).map(|s| (s, true)),
            },
            _ => solver.solve(&problem).map(|s| (s, false)),
        })?;
        let (state, cold) = result;
        if cold {
            self.cold_starts += 1;
        }
        self.stats.accumulate(&state.stats);
        self.previous = self.last.as_ref().map(|l| (l.force, l.q));
        self.last = Some(state.clone());
        Ok(state)
    }
}

/// Solves the steady problem at each of `forces` in order by continuation.
///
/// ```
/// use bucklebot_elastica::{sweep, SteadyConfig};
/// let forces: Vec<f64> = (0..50).map(|i| 5.0 + i as f64).collect();
/// let states = sweep(0.0, &forces, 1, &SteadyConfig::default()).unwrap();
/// assert!(!states[0].buckled && states[49].buckled); // onset at π² ≈ 9.87
/// ```
pub fn sweep(
    lambda: f64,
    forces: &[f64],
    mode: usize,
    config: &SteadyConfig,
) -> Result<Vec<SteadyState>, ElasticaError> {
    let mut continuation = Continuation::new(lambda, mode, *config)?;
    forces.iter().map(|&f| continuation.step(f)).collect()
}
