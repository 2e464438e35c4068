//! Natural-parameter continuation of the steady branch in 𝓕.
//!
//! Each step starts Newton from the secant extrapolation of the last two discrete states (φ on
//! the nodes and the amplitude $q = \psi^2$), keeping the previous step's factorized Jacobian
//! (modified Newton, refactorized only when convergence slows). Because $q$ crosses zero transversally at onset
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
    previous: Option<SteadyState>,
    guess: SteadyState,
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
            guess: SteadyState::placeholder(),
            stats: SolverStats::default(),
            cold_starts: 0,
        })
    }

    /// The predictor: secant extrapolation of the whole discrete state (φ on the nodes and q)
    /// from the last two points, or the last point alone. `None` without a usable last point.
    fn predict(&mut self, force: f64) -> bool {
        let Some(last) = self.last.as_ref().filter(|l| l.q.is_finite()) else {
            return false;
        };
        self.guess.clone_from(last);
        if let Some(prev) =
            self.previous.as_ref().filter(|p| p.q.is_finite() && p.phi.len() == last.phi.len())
        {
            let df = last.force - prev.force;
            if df.abs() > 0.0 {
                let t = (force - last.force) / df;
                for (g, (a, b)) in self.guess.phi.iter_mut().zip(last.phi.iter().zip(&prev.phi)) {
                    *g = a + t * (a - b);
                }
                self.guess.q = last.q + t * (last.q - prev.q);
            }
        }
        true
    }

    /// Solves at `force`, warm-started from the previous steps.
    pub fn step(&mut self, force: f64) -> Result<SteadyState, ElasticaError> {
        let problem = SteadyProblem { force, lambda: self.lambda, mode: self.mode };
        problem.validate()?;
        let warm = self.predict(force);
        let guess = &self.guess;
        let (state, cold) = with_solver(&self.config, self.mode, |solver| {
            if warm {
                match solver.solve_from(&problem, guess, guess.q) {
                    Ok(state) => return Ok((state, false)),
                    Err(_) => return solver.solve(&problem).map(|s| (s, true)),
                }
            }
            solver.solve(&problem).map(|s| (s, false))
        })?;
        if cold {
            self.cold_starts += 1;
        }
        self.stats.accumulate(&state.stats);
        self.previous = self.last.take();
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

/// `n` values from `a` to `b` (both > 0) equally spaced in log, endpoints exact: the forces of a
/// sweep. `n = 0` gives none, `n = 1` gives `[a]`.
///
/// ```
/// let f = bucklebot_elastica::continuation::log_space(10.0, 1000.0, 3);
/// assert_eq!(f.len(), 3);
/// assert!((f[1] - 100.0).abs() < 1e-12 && f[2].to_bits() == 1000f64.to_bits());
/// ```
pub fn log_space(a: f64, b: f64, n: usize) -> Vec<f64> {
    let (la, lb) = (a.ln(), b.ln());
    (0..n)
        .map(|i| match i {
            0 => a,
            i if i + 1 == n => b,
            i => (la + (lb - la) * i as f64 / (n - 1) as f64).exp(),
        })
        .collect()
}
