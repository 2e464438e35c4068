//! Newton's method with backtracking, shared by the solvers of this crate.

use crate::error::ElasticaError;
use crate::stats::SolverStats;

/// A square nonlinear system with a factorizable Jacobian.
pub trait NewtonSystem {
    /// Number of unknowns (= equations).
    fn size(&self) -> usize;
    /// Residual `r(x)`.
    fn residual(&mut self, x: &[f64], r: &mut [f64]);
    /// Residual `r(x)` and the Jacobian at `x`, factorized; `false` if the factorization failed.
    fn residual_and_factor(&mut self, x: &[f64], r: &mut [f64]) -> bool;
    /// Solves `J dx = rhs` in place with the last factorization; `false` if not finite.
    fn solve(&mut self, rhs: &mut [f64]) -> bool;
    /// Whether the iterate may move from `from` to `to` (default: always). A system with
    /// one-sided constraints (contact with thin walls) refuses moves that jump across them; Newton
    /// then halves the update until the move is admissible, so that it cannot converge onto a
    /// spurious root on the far side.
    fn admissible(&mut self, _from: &[f64], _to: &[f64]) -> bool {
        true
    }
    /// The fraction α ∈ (0, 1] of the update from `from` to `to` that the system allows (default
    /// 1). Newton starts its backtracking from it: a system whose laws are only trustworthy
    /// within some distance of the iterate (a contact that opens, a friction that reverses) says
    /// how far along the update that is, instead of leaving it to halving.
    ///
    /// `to` is the full update's end `from − dx`; the trial Newton then takes at α is
    /// `from[i] − α·dx[i]`, computed exactly so ([`trial_point`]), so a system that prepares the
    /// shortened move (its geometry, say) can recognise it bit for bit in [`Self::admissible`].
    fn step_limit(&mut self, _from: &[f64], _dx: &[f64], _to: &[f64]) -> f64 {
        1.0
    }
    /// The size of an update for the trust test of [`NewtonOptions::trust`] (default: its
    /// max-norm). A system whose unknowns have different units (angles and forces, say) scales
    /// them here.
    fn step_norm(&self, dx: &[f64]) -> f64 {
        max_norm(dx)
    }
    /// Whether Newton should insist on a decreasing residual once the residual has failed to
    /// decrease (default: no). Off for the smooth problems of this crate, where the trust test
    /// may rightly accept a step that raises the residual (the λ = 0 bucklebot's near-singular
    /// rotation). A system with piecewise laws, whose plain iteration can be trapped in a
    /// 2-cycle, may turn it on; the contact stepper does not (its Newton filters and backtracking
    /// keep the iteration out of such cycles).
    fn descent_on_stall(&self) -> bool {
        false
    }
}

/// Scratch vectors for [`newton`].
#[derive(Debug, Clone, Default)]
pub struct NewtonScratch {
    r: Vec<f64>,
    dx: Vec<f64>,
    trial: Vec<f64>,
}

/// Newton's trial iterate at the fraction `alpha` of the update `dx`: `trial[i] = x[i] − α·dx[i]`
/// (with α = 1, `x[i] − dx[i]` exactly). [`newton_with`] builds every trial so; a
/// [`NewtonSystem::step_limit`] that prepares a shortened move calls it to get the same bits.
pub fn trial_point(x: &[f64], dx: &[f64], alpha: f64, trial: &mut [f64]) {
    for ((t, xi), di) in trial.iter_mut().zip(x).zip(dx) {
        *t = xi - alpha * di;
    }
}

fn max_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, b| if b.is_nan() { f64::NAN } else { a.max(b.abs()) })
}

/// Options of [`newton_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Stop when the max-norm of the update is below `tol`.
    pub tol: f64,
    /// Iteration limit.
    pub max_iter: usize,
    /// Updates with max-norm above `trust` are checked by backtracking on the residual.
    pub trust: f64,
    /// Modified Newton: keep the Jacobian factorized at the first iterate and refactorize only
    /// when an update fails to shrink by a factor 4 (cheaper per iteration, linear convergence).
    pub reuse_jacobian: bool,
    /// Start from the factorization the system already holds (from an earlier solve of a nearby
    /// problem) instead of factorizing at the first iterate. With `reuse_jacobian` it is kept as
    /// long as it contracts; without, only the first update uses it (a predictor from the last
    /// solve's linearization) and every later iterate is factorized.
    pub use_existing_factorization: bool,
    /// Stop on the estimated distance to the solution instead of the size of the last update:
    /// after two full (undamped, freshly factorized) updates whose sizes shrink by ρ < ½, the
    /// iterate is within about ρ/(1 − ρ) times the last update of the root (Hairer & Wanner's
    /// rule), and Newton stops once that is below `tol`. A quadratically converging Newton then
    /// saves the last, confirming iteration; the rule is already the one used with a kept
    /// Jacobian. The contact stepper turns it on; the steady solver and free-space steps do not.
    pub estimate_error: bool,
    /// Round-off stall (0: off). Stop when two full Newton updates in a row (fresh Jacobian,
    /// undamped) are both below this and the second is at least half the first: a quadratically
    /// converging Newton cannot do that, so the update has reached the rounding floor of the
    /// residual and cannot fall below `tol` (a high collocation degree at `tol` = 1e-12). Only
    /// the steady solver turns it on; a solve that reaches `tol` first is unchanged.
    pub round_off_floor: f64,
}

/// Newton from `x` (updated in place) until the max-norm of the update is below `tol`.
///
/// Large steps (max-norm above `trust`) are checked: if the residual would grow by more than
/// half, the step is halved (at most six times). Small steps are taken as they are.
pub fn newton<S: NewtonSystem>(
    system: &mut S,
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
    trust: f64,
    scratch: &mut NewtonScratch,
) -> Result<SolverStats, ElasticaError> {
    newton_with(
        system,
        x,
        &NewtonOptions {
            tol,
            max_iter,
            trust,
            reuse_jacobian: false,
            use_existing_factorization: false,
            estimate_error: false,
            round_off_floor: 0.0,
        },
        scratch,
    )
}

/// Newton's method with [`NewtonOptions`].
pub fn newton_with<S: NewtonSystem>(
    system: &mut S,
    x: &mut [f64],
    options: &NewtonOptions,
    scratch: &mut NewtonScratch,
) -> Result<SolverStats, ElasticaError> {
    let m = system.size();
    scratch.r.resize(m, 0.0);
    scratch.dx.resize(m, 0.0);
    scratch.trial.resize(m, 0.0);
    let mut stats = SolverStats::default();
    let mut refactor = !options.use_existing_factorization;
    let mut last_step = f64::INFINITY;
    let mut last_norm = f64::INFINITY;
    // Whether the last update was a full Newton update (α = 1, fresh Jacobian).
    let mut last_full = false;
    for iteration in 0..options.max_iter {
        let norm = if refactor {
            stats.factorizations += 1;
            let factored = system.residual_and_factor(x, &mut scratch.r);
            let norm = max_norm(&scratch.r);
            if norm.is_finite() && !factored {
                return Err(ElasticaError::SingularJacobian { iteration });
            }
            norm
        } else {
            system.residual(x, &mut scratch.r);
            max_norm(&scratch.r)
        };
        if !norm.is_finite() {
            return Err(ElasticaError::NewtonDiverged { iterations: iteration, residual: norm });
        }
        scratch.dx.copy_from_slice(&scratch.r);
        if !system.solve(&mut scratch.dx) {
            return Err(ElasticaError::SingularJacobian { iteration });
        }
        stats.iterations += 1;
        let step = max_norm(&scratch.dx);
        let size = system.step_norm(&scratch.dx);
        let strict = norm >= last_norm && system.descent_on_stall();
        last_norm = norm;
        trial_point(x, &scratch.dx, 1.0, &mut scratch.trial);
        let mut alpha = system.step_limit(x, &scratch.dx, &scratch.trial).clamp(1e-6, 1.0);
        loop {
            trial_point(x, &scratch.dx, alpha, &mut scratch.trial);
            if !system.admissible(x, &scratch.trial) {
                if alpha < 1e-6 {
                    return Err(ElasticaError::NewtonDiverged { iterations: iteration + 1, residual: norm });
                }
                alpha *= 0.5;
                continue;
            }
            if alpha < 1.0 / 64.0 || (size * alpha < options.trust && !strict) {
                break;
            }
            system.residual(&scratch.trial, &mut scratch.r);
            let trial_norm = max_norm(&scratch.r);
            let bound = if strict { norm } else { 1.5 * norm };
            if trial_norm.is_finite() && trial_norm < bound {
                break;
            }
            alpha *= 0.5;
        }
        x.copy_from_slice(&scratch.trial);
        // With a kept Jacobian convergence is linear with rate ρ = step / last step; the distance
        // to the solution is then about ρ/(1 − ρ) · step (Hairer & Wanner's stopping rule).
        let rho = step / last_step;
        let full = refactor && alpha >= 1.0;
        let estimated = !refactor || (options.estimate_error && full && last_full);
        let by_estimate = estimated && last_step.is_finite() && rho < 0.5;
        let converged = if by_estimate { rho / (1.0 - rho) * step < options.tol } else { step < options.tol };
        let floor = options.round_off_floor;
        let stalled = floor > 0.0 && full && last_full && step < floor && last_step < floor && rho >= 0.5;
        if converged || stalled {
            system.residual(x, &mut scratch.r);
            stats.residual = max_norm(&scratch.r);
            stats.round_off_stops = usize::from(!converged);
            return Ok(stats);
        }
        // A stale Jacobian is kept while it contracts the update by at least 4.
        refactor = !options.reuse_jacobian || step > 0.25 * last_step || alpha < 1.0;
        last_step = step;
        last_full = full;
    }
    system.residual(x, &mut scratch.r);
    Err(ElasticaError::NewtonDiverged { iterations: options.max_iter, residual: max_norm(&scratch.r) })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x_i² = c_i, i = 1, 2, coupled weakly: r(x) = (x₀² + 0.1 x₁ − c₀, x₁² + 0.1 x₀ − c₁).
    struct Squares {
        c: [f64; 2],
        jac: [[f64; 2]; 2],
        /// `step_limit` halves this many updates first (then allows every update).
        shortened: usize,
    }

    impl NewtonSystem for Squares {
        fn size(&self) -> usize {
            2
        }
        fn residual(&mut self, x: &[f64], r: &mut [f64]) {
            r[0] = x[0] * x[0] + 0.1 * x[1] - self.c[0];
            r[1] = x[1] * x[1] + 0.1 * x[0] - self.c[1];
        }
        fn residual_and_factor(&mut self, x: &[f64], r: &mut [f64]) -> bool {
            self.residual(x, r);
            self.jac = [[2.0 * x[0], 0.1], [0.1, 2.0 * x[1]]];
            true
        }
        fn solve(&mut self, rhs: &mut [f64]) -> bool {
            let [[a, b], [c, d]] = self.jac;
            let det = a * d - b * c;
            let (r0, r1) = (rhs[0], rhs[1]);
            rhs[0] = (d * r0 - b * r1) / det;
            rhs[1] = (a * r1 - c * r0) / det;
            det.is_finite() && det != 0.0
        }
        fn step_limit(&mut self, _from: &[f64], _dx: &[f64], _to: &[f64]) -> f64 {
            if self.shortened > 0 {
                self.shortened -= 1;
                0.5
            } else {
                1.0
            }
        }
    }

    fn solve(estimate_error: bool, start: [f64; 2]) -> ([f64; 2], SolverStats) {
        solve_shortened(estimate_error, start, 0)
    }

    fn solve_shortened(estimate_error: bool, start: [f64; 2], shortened: usize) -> ([f64; 2], SolverStats) {
        // The root is x = (2, 3): c = (4 + 0.3, 9 + 0.2).
        let mut system = Squares { c: [4.3, 9.2], jac: [[0.0; 2]; 2], shortened };
        let options = NewtonOptions {
            tol: 1e-8,
            max_iter: 50,
            trust: f64::INFINITY,
            reuse_jacobian: false,
            use_existing_factorization: false,
            estimate_error,
            round_off_floor: 0.0,
        };
        let mut x = start;
        let stats = newton_with(&mut system, &mut x, &options, &mut NewtonScratch::default()).unwrap();
        (x, stats)
    }

    /// The error estimate never takes more iterations than the plain rule, saves the confirming
    /// iteration of the quadratic tail where the last update but one was already small (not
    /// from every start: from (3, 4) the estimate after the fourth update is 1.4 tol), and the
    /// root it stops at is still within the tolerance (here far within: the estimate is
    /// conservative for quadratic convergence).
    #[test]
    fn estimated_error_saves_the_confirming_iteration() {
        let (mut plain_total, mut estimated_total) = (0, 0);
        for start in [[1.5, 2.5], [3.0, 4.0], [10.0, 0.5], [2.1, 2.9], [0.5, 8.0]] {
            let (plain, plain_stats) = solve(false, start);
            let (estimated, estimated_stats) = solve(true, start);
            assert!(estimated_stats.iterations <= plain_stats.iterations, "from {start:?}");
            assert!(estimated_stats.iterations + 1 >= plain_stats.iterations, "from {start:?}");
            plain_total += plain_stats.iterations;
            estimated_total += estimated_stats.iterations;
            for x in [plain, estimated] {
                assert!((x[0] - 2.0).abs() < 1e-10 && (x[1] - 3.0).abs() < 1e-10, "{x:?} from {start:?}");
            }
        }
        assert!(estimated_total + 3 <= plain_total, "{estimated_total} against {plain_total} iterations");
    }

    /// Updates shortened by `step_limit` (α = ½) are not full updates: no estimate is taken
    /// across them, and the stop still lands within the tolerance of the root, in no more
    /// iterations than the plain rule.
    #[test]
    fn no_estimate_across_shortened_updates() {
        for shortened in 1..6 {
            for start in [[1.5, 2.5], [3.0, 4.0], [10.0, 0.5]] {
                let (plain, plain_stats) = solve_shortened(false, start, shortened);
                let (estimated, estimated_stats) = solve_shortened(true, start, shortened);
                assert!(
                    estimated_stats.iterations <= plain_stats.iterations,
                    "from {start:?}, {shortened} shortened"
                );
                for x in [plain, estimated] {
                    assert!(
                        (x[0] - 2.0).abs() < 1e-10 && (x[1] - 3.0).abs() < 1e-10,
                        "{x:?} from {start:?}, {shortened} shortened"
                    );
                }
            }
        }
    }
}
