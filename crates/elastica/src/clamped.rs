//! The clamped elastica: both end positions and tangent angles given (MODEL.md sections 2, 4).
//!
//! Unknowns: θ(s) on the nodes and the internal force at the start, $\boldsymbol n_0 = \boldsymbol
//! n(0)$. Equations:
//! $$\theta'' = n_x(s)\sin\theta - n_y(s)\cos\theta,\qquad \theta(0) = \theta_0,\ \theta(1) =
//! \theta_1,\qquad \int_0^1(\cos\theta, \sin\theta)\\,ds = \boldsymbol r(1) - \boldsymbol r(0).$$
//! $\boldsymbol n(s)$ is the force that the part beyond $s$ exerts on the part before $s$; it is
//! constant in free space and jumps by $-\boldsymbol P_k$ across a nodal load $\boldsymbol P_k$
//! (a force applied to the beam at $s_k$): $\boldsymbol n(s_k^+) = \boldsymbol n(s_k^-) -
//! \boldsymbol P_k$. The moments are $m = \theta'$. With the clamping of MODEL.md section 4 the
//! beam acts on microbot 0 with $\boldsymbol R_0 = \boldsymbol n(0)$, $Q_0 = m(0)$ and on microbot
//! 1 with $\boldsymbol R_1 = -\boldsymbol n(1)$, $Q_1 = -m(1)$.
//!
//! Two discretizations (see `docs/NUMERICS.md`):
//! * [`Discretization::Spectral`] (default): Chebyshev collocation on $[0, 1]$, dense LU;
//!   geometric convergence for smooth (load-free) beams.
//! * [`Discretization::FiniteDifference`]: uniform grid, second order, sparse LU whose symbolic
//!   factorization is computed once per solver; supports nodal loads at grid nodes (contact).

use crate::cheb::Cheb;
use crate::dense::DenseLu;
use crate::error::{finite, ElasticaError};
use crate::newton::{newton, NewtonScratch, NewtonSystem};
use crate::sparse::SparseLu;
use crate::stats::SolverStats;
use nalgebra::Vector2;
use serde::Serialize;

/// How the beam is discretized.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Discretization {
    /// Chebyshev collocation of degree `degree` (`degree + 1` nodes) on the whole beam.
    Spectral {
        /// Polynomial degree (≥ 4).
        degree: usize,
    },
    /// Central differences on `segments` equal segments (`segments + 1` nodes), second order.
    FiniteDifference {
        /// Number of segments (≥ 4).
        segments: usize,
    },
}

/// Tuning knobs of the clamped solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClampedConfig {
    /// Discretization. Default: spectral, degree 32.
    pub discretization: Discretization,
    /// Newton stops when the max-norm of the update is below `tol`. Default 1e-11.
    pub tol: f64,
    /// Newton iteration limit. Default 50.
    pub max_iter: usize,
}

impl Default for ClampedConfig {
    fn default() -> Self {
        Self { discretization: Discretization::Spectral { degree: 32 }, tol: 1e-11, max_iter: 50 }
    }
}

impl ClampedConfig {
    /// Checks the knobs.
    pub fn validate(&self) -> Result<(), ElasticaError> {
        let (name, size) = match self.discretization {
            Discretization::Spectral { degree } => ("degree", degree),
            Discretization::FiniteDifference { segments } => ("segments", segments),
        };
        if !(4..=100_000).contains(&size) {
            return Err(ElasticaError::InvalidParameter {
                name,
                value: size as f64,
                reason: "must be in 4..=100000",
            });
        }
        if matches!(self.discretization, Discretization::Spectral { .. }) && size > 512 {
            return Err(ElasticaError::InvalidParameter {
                name,
                value: size as f64,
                reason: "spectral degree must be <= 512 (use finite differences for finer grids)",
            });
        }
        crate::error::newton_knobs(self.tol, self.max_iter)
    }
}

/// A point force applied to the beam at arc length `s` (snapped to the nearest interior grid
/// node; finite differences only). Dimensionless, units of B/ℓ².
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NodalLoad {
    /// Arc length s ∈ (0, 1) where the load acts.
    pub s: f64,
    /// The force on the beam.
    pub force: Vector2<f64>,
}

/// The clamped problem (dimensionless: lengths in ℓ).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClampedProblem {
    /// r(0).
    pub r_start: Vector2<f64>,
    /// θ(0).
    pub theta_start: f64,
    /// r(1).
    pub r_end: Vector2<f64>,
    /// θ(1).
    pub theta_end: f64,
    /// Nodal loads (finite differences only).
    pub loads: Vec<NodalLoad>,
}

impl ClampedProblem {
    /// A load-free problem.
    pub fn new(r_start: Vector2<f64>, theta_start: f64, r_end: Vector2<f64>, theta_end: f64) -> Self {
        Self { r_start, theta_start, r_end, theta_end, loads: Vec::new() }
    }

    /// Checks the data: finite values, chord not longer than the beam, loads inside (0, 1).
    pub fn validate(&self) -> Result<(), ElasticaError> {
        for (name, v) in [
            ("r_start.x", self.r_start.x),
            ("r_start.y", self.r_start.y),
            ("theta_start", self.theta_start),
            ("r_end.x", self.r_end.x),
            ("r_end.y", self.r_end.y),
            ("theta_end", self.theta_end),
        ] {
            finite(name, v)?;
        }
        let chord = (self.r_end - self.r_start).norm();
        if chord >= 1.0 {
            return Err(ElasticaError::InvalidParameter {
                name: "chord",
                value: chord,
                reason: "the ends must be closer than the beam length (inextensible beam)",
            });
        }
        for load in &self.loads {
            finite("load.force.x", load.force.x)?;
            finite("load.force.y", load.force.y)?;
            if !(load.s > 0.0 && load.s < 1.0) {
                return Err(ElasticaError::InvalidParameter {
                    name: "load.s",
                    value: load.s,
                    reason: "loads act strictly inside (0, 1)",
                });
            }
        }
        Ok(())
    }
}

/// Solution of the clamped problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClampedSolution {
    /// Arc lengths of the nodes, increasing from 0 to 1.
    pub s: Vec<f64>,
    /// θ at the nodes.
    pub theta: Vec<f64>,
    /// Centerline r at the nodes (r(0) = `r_start`).
    pub r: Vec<Vector2<f64>>,
    /// n(0): force of the beam on microbot 0, R₀.
    pub n_start: Vector2<f64>,
    /// n(1) = n(0) − Σ P_k; the beam pushes microbot 1 with R₁ = −n(1).
    pub n_end: Vector2<f64>,
    /// m(0) = θ'(0); the moment on microbot 0, Q₀.
    pub m_start: f64,
    /// m(1) = θ'(1); the moment on microbot 1 is Q₁ = −m(1).
    pub m_end: f64,
    /// Solver statistics.
    pub stats: SolverStats,
}

/// The discrete operators of one discretization (one per solver, so the size gap between
/// variants does not matter).
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
enum Grid {
    Spectral {
        cheb: Cheb,
        lu: DenseLu,
        template: Vec<f64>,
    },
    Fd {
        segments: usize,
        lu: SparseLu,
        diag: Vec<usize>,
        lower: Vec<usize>,
        upper: Vec<usize>,
        nx_col: Vec<usize>,
        ny_col: Vec<usize>,
        cx_row: Vec<usize>,
        cy_row: Vec<usize>,
    },
}

/// A reusable clamped solver: one discretization, its factorization workspace (and for finite
/// differences the symbolic factorization, computed once here).
#[derive(Debug)]
pub struct ClampedSolver {
    config: ClampedConfig,
    grid: Grid,
    nodes: Vec<f64>,
    weights: Vec<f64>,
    scratch: NewtonScratch,
    x: Vec<f64>,
    symbolic_factorizations: usize,
}

struct System<'a> {
    grid: &'a mut Grid,
    weights: &'a [f64],
    problem: &'a ClampedProblem,
    /// Per node: Σ of loads strictly before it plus half the load at it.
    load_shift: &'a [Vector2<f64>],
}

impl ClampedSolver {
    /// Builds the operators for `config` (validated).
    pub fn new(config: ClampedConfig) -> Result<Self, ElasticaError> {
        config.validate()?;
        let (grid, nodes, weights, symbolic) = match config.discretization {
            Discretization::Spectral { degree } => {
                let cheb = Cheb::new(degree, 0.0, 1.0);
                let np = degree + 1;
                let m = np + 2;
                let mut template = vec![0.0; m * m];
                template[0] = 1.0;
                template[degree + degree * m] = 1.0;
                for i in 1..degree {
                    for (j, d) in cheb.d2_row(i).iter().enumerate() {
                        template[i + j * m] = *d;
                    }
                }
                let nodes = cheb.nodes.clone();
                let weights = cheb.weights.clone();
                (Grid::Spectral { lu: DenseLu::new(m), template, cheb }, nodes, weights, 0)
            }
            Discretization::FiniteDifference { segments } => {
                let n = segments;
                let m = n + 3;
                let mut entries = vec![(0, 0), (n, n)];
                for i in 1..n {
                    entries.extend_from_slice(&[(i, i - 1), (i, i), (i, i + 1), (i, n + 1), (i, n + 2)]);
                }
                for j in 0..=n {
                    entries.push((n + 1, j));
                    entries.push((n + 2, j));
                }
                let lu =
                    SparseLu::new(m, &entries).ok_or(ElasticaError::SingularJacobian { iteration: 0 })?;
                let pos = |r: usize, c: usize| lu.position(r, c).unwrap_or(usize::MAX);
                let diag = (0..=n).map(|i| pos(i, i)).collect();
                let lower =
                    (0..=n).map(|i| if i >= 1 && i < n { pos(i, i - 1) } else { usize::MAX }).collect();
                let upper =
                    (0..=n).map(|i| if i >= 1 && i < n { pos(i, i + 1) } else { usize::MAX }).collect();
                let nx_col =
                    (0..=n).map(|i| if i >= 1 && i < n { pos(i, n + 1) } else { usize::MAX }).collect();
                let ny_col =
                    (0..=n).map(|i| if i >= 1 && i < n { pos(i, n + 2) } else { usize::MAX }).collect();
                let cx_row = (0..=n).map(|j| pos(n + 1, j)).collect();
                let cy_row = (0..=n).map(|j| pos(n + 2, j)).collect();
                let h = 1.0 / n as f64;
                let nodes = (0..=n).map(|i| i as f64 * h).collect();
                let mut weights = vec![h; n + 1];
                weights[0] = 0.5 * h;
                weights[n] = 0.5 * h;
                (
                    Grid::Fd { segments: n, lu, diag, lower, upper, nx_col, ny_col, cx_row, cy_row },
                    nodes,
                    weights,
                    1,
                )
            }
        };
        Ok(Self {
            config,
            grid,
            nodes,
            weights,
            scratch: NewtonScratch::default(),
            x: Vec::new(),
            symbolic_factorizations: symbolic,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ClampedConfig {
        &self.config
    }

    /// Arc lengths of the nodes.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }

    /// Solves from `guess` (a previous solution of this solver, to follow its branch) or, without
    /// one, from θ linear between the end angles and n = 0.
    pub fn solve(
        &mut self,
        problem: &ClampedProblem,
        guess: Option<&ClampedSolution>,
    ) -> Result<ClampedSolution, ElasticaError> {
        match guess {
            Some(g) if g.theta.len() == self.nodes.len() => {
                let theta = g.theta.clone();
                self.solve_from_nodes(problem, &theta, g.n_start)
            }
            _ => {
                let (a, b) = (problem.theta_start, problem.theta_end);
                self.solve_with(problem, |s| a + (b - a) * s, Vector2::zeros())
            }
        }
    }

    /// Solves from the initial shape θ(s) = `theta_guess(s)` and force `n_guess`.
    pub fn solve_with(
        &mut self,
        problem: &ClampedProblem,
        theta_guess: impl Fn(f64) -> f64,
        n_guess: Vector2<f64>,
    ) -> Result<ClampedSolution, ElasticaError> {
        let theta: Vec<f64> = self.nodes.iter().map(|&s| theta_guess(s)).collect();
        self.solve_from_nodes(problem, &theta, n_guess)
    }

    fn solve_from_nodes(
        &mut self,
        problem: &ClampedProblem,
        theta: &[f64],
        n_guess: Vector2<f64>,
    ) -> Result<ClampedSolution, ElasticaError> {
        problem.validate()?;
        let np = self.nodes.len();
        let load_shift = self.load_shift(problem)?;
        self.x.clear();
        self.x.extend_from_slice(theta);
        self.x.push(n_guess.x);
        self.x.push(n_guess.y);
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(ElasticaError::InvalidParameter {
                name: "guess",
                value: f64::NAN,
                reason: "must be finite",
            });
        }
        let mut system =
            System { grid: &mut self.grid, weights: &self.weights, problem, load_shift: &load_shift };
        let mut stats =
            newton(&mut system, &mut self.x, self.config.tol, self.config.max_iter, 0.5, &mut self.scratch)?;
        stats.symbolic_factorizations = self.symbolic_factorizations;
        self.symbolic_factorizations = 0;
        let theta = self.x[..np].to_vec();
        let n_start = Vector2::new(self.x[np], self.x[np + 1]);
        let total_load: Vector2<f64> = problem.loads.iter().map(|l| l.force).sum();
        let n_end = n_start - total_load;
        let (m_start, m_end, r) = self.moments_and_centerline(problem, &theta, n_start, n_end);
        Ok(ClampedSolution { s: self.nodes.clone(), theta, r, n_start, n_end, m_start, m_end, stats })
    }

    fn load_shift(&self, problem: &ClampedProblem) -> Result<Vec<Vector2<f64>>, ElasticaError> {
        let np = self.nodes.len();
        let mut shift = vec![Vector2::zeros(); np];
        if problem.loads.is_empty() {
            return Ok(shift);
        }
        let Grid::Fd { segments, .. } = &self.grid else {
            return Err(ElasticaError::InvalidParameter {
                name: "loads",
                value: problem.loads.len() as f64,
                reason: "nodal loads need Discretization::FiniteDifference",
            });
        };
        let n = *segments;
        let mut at_node = vec![Vector2::zeros(); np];
        for load in &problem.loads {
            let k = ((load.s * n as f64).round() as usize).clamp(1, n - 1);
            at_node[k] += load.force;
        }
        let mut before = Vector2::zeros();
        for i in 0..np {
            shift[i] = before + 0.5 * at_node[i];
            before += at_node[i];
        }
        Ok(shift)
    }

    fn moments_and_centerline(
        &self,
        problem: &ClampedProblem,
        theta: &[f64],
        n_start: Vector2<f64>,
        n_end: Vector2<f64>,
    ) -> (f64, f64, Vec<Vector2<f64>>) {
        let np = theta.len();
        match &self.grid {
            Grid::Spectral { cheb, .. } => {
                let m_start = dot(cheb.d1_row(0), theta);
                let m_end = dot(cheb.d1_row(np - 1), theta);
                let cos: Vec<f64> = theta.iter().map(|t| t.cos()).collect();
                let sin: Vec<f64> = theta.iter().map(|t| t.sin()).collect();
                let xc = cheb.antiderivative(&cheb.coefficients(&cos));
                let yc = cheb.antiderivative(&cheb.coefficients(&sin));
                let r = cheb
                    .nodes
                    .iter()
                    .map(|&s| {
                        problem.r_start
                            + Vector2::new(cheb.eval_coefficients(&xc, s), cheb.eval_coefficients(&yc, s))
                    })
                    .collect();
                (m_start, m_end, r)
            }
            Grid::Fd { segments, .. } => {
                let h = 1.0 / *segments as f64;
                let curv = |t: f64, n: Vector2<f64>| n.x * t.sin() - n.y * t.cos();
                let m_start = (theta[1] - theta[0]) / h - 0.5 * h * curv(theta[0], n_start);
                let m_end = (theta[np - 1] - theta[np - 2]) / h + 0.5 * h * curv(theta[np - 1], n_end);
                let mut r = Vec::with_capacity(np);
                let mut p = problem.r_start;
                r.push(p);
                for i in 1..np {
                    // Trapezoid on the tangent, consistent with the closure constraint.
                    p += 0.5
                        * h
                        * Vector2::new(
                            theta[i - 1].cos() + theta[i].cos(),
                            theta[i - 1].sin() + theta[i].sin(),
                        );
                    r.push(p);
                }
                (m_start, m_end, r)
            }
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl System<'_> {
    /// Residual and Jacobian assembly without the factorization (for tests).
    #[cfg(test)]
    fn eval_assemble_only(&mut self, x: &[f64], r: &mut [f64]) {
        self.eval_inner(x, r, true, false);
    }

    fn eval(&mut self, x: &[f64], r: &mut [f64], assemble: bool) -> bool {
        self.eval_inner(x, r, assemble, true)
    }

    fn eval_inner(&mut self, x: &[f64], r: &mut [f64], assemble: bool, factor: bool) -> bool {
        let np = self.weights.len();
        let n = np - 1;
        let n0 = Vector2::new(x[np], x[np + 1]);
        let theta = &x[..np];
        let chord = self.problem.r_end - self.problem.r_start;
        r[0] = theta[0] - self.problem.theta_start;
        r[n] = theta[n] - self.problem.theta_end;
        let (mut cx, mut cy) = (-chord.x, -chord.y);
        for j in 0..np {
            cx += self.weights[j] * theta[j].cos();
            cy += self.weights[j] * theta[j].sin();
        }
        r[n + 1] = cx;
        r[n + 2] = cy;
        match self.grid {
            Grid::Spectral { cheb, lu, template } => {
                let m = np + 2;
                for i in 1..n {
                    let nn = n0 - self.load_shift[i];
                    let (s, c) = theta[i].sin_cos();
                    r[i] = dot(cheb.d2_row(i), theta) - nn.x * s + nn.y * c;
                }
                if !assemble {
                    return true;
                }
                let a = lu.data_mut();
                a.copy_from_slice(template);
                for i in 1..n {
                    let nn = n0 - self.load_shift[i];
                    let (s, c) = theta[i].sin_cos();
                    a[i + i * m] += -nn.x * c - nn.y * s;
                    a[i + (n + 1) * m] = -s;
                    a[i + (n + 2) * m] = c;
                }
                for j in 0..np {
                    let (s, c) = theta[j].sin_cos();
                    a[(n + 1) + j * m] = -self.weights[j] * s;
                    a[(n + 2) + j * m] = self.weights[j] * c;
                }
                !factor || lu.factor()
            }
            Grid::Fd { segments, lu, diag, lower, upper, nx_col, ny_col, cx_row, cy_row } => {
                let h2 = 1.0 / (*segments as f64 * *segments as f64);
                let inv_h2 = 1.0 / h2;
                for i in 1..n {
                    let nn = n0 - self.load_shift[i];
                    let (s, c) = theta[i].sin_cos();
                    r[i] = (theta[i + 1] - 2.0 * theta[i] + theta[i - 1]) * inv_h2 - nn.x * s + nn.y * c;
                }
                if !assemble {
                    return true;
                }
                let v = lu.values_mut();
                v[diag[0]] = 1.0;
                v[diag[n]] = 1.0;
                for i in 1..n {
                    let nn = n0 - self.load_shift[i];
                    let (s, c) = theta[i].sin_cos();
                    v[diag[i]] = -2.0 * inv_h2 - nn.x * c - nn.y * s;
                    v[lower[i]] = inv_h2;
                    v[upper[i]] = inv_h2;
                    v[nx_col[i]] = -s;
                    v[ny_col[i]] = c;
                }
                for j in 0..np {
                    let (s, c) = theta[j].sin_cos();
                    v[cx_row[j]] = -self.weights[j] * s;
                    v[cy_row[j]] = self.weights[j] * c;
                }
                !factor || lu.factor()
            }
        }
    }
}

impl NewtonSystem for System<'_> {
    fn size(&self) -> usize {
        self.weights.len() + 2
    }

    fn residual(&mut self, x: &[f64], r: &mut [f64]) {
        self.eval(x, r, false);
    }

    fn residual_and_factor(&mut self, x: &[f64], r: &mut [f64]) -> bool {
        self.eval(x, r, true)
    }

    fn solve(&mut self, rhs: &mut [f64]) -> bool {
        match self.grid {
            Grid::Spectral { lu, .. } => lu.solve(rhs),
            Grid::Fd { lu, .. } => lu.solve(rhs),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The assembled Jacobian (dense for spectral; the sparse values scattered to dense for
    /// finite differences) against central differences of the residual, with a nodal load.
    #[test]
    fn jacobian_matches_central_differences() {
        for discretization in
            [Discretization::Spectral { degree: 10 }, Discretization::FiniteDifference { segments: 10 }]
        {
            let mut solver =
                ClampedSolver::new(ClampedConfig { discretization, ..Default::default() }).expect("solver");
            let mut problem = ClampedProblem::new(Vector2::new(0.1, -0.2), 0.4, Vector2::new(0.7, 0.3), -0.9);
            if matches!(discretization, Discretization::FiniteDifference { .. }) {
                problem.loads.push(NodalLoad { s: 0.4, force: Vector2::new(2.0, -3.0) });
            }
            let shift = solver.load_shift(&problem).expect("shift");
            let np = solver.nodes.len();
            let m = np + 2;
            let x: Vec<f64> =
                (0..m).map(|k| 0.3 * (1.3 * k as f64).sin() + if k >= np { -5.0 } else { 0.0 }).collect();
            let weights = solver.weights.clone();
            let mut system =
                System { grid: &mut solver.grid, weights: &weights, problem: &problem, load_shift: &shift };
            let mut r = vec![0.0; m];
            // Assemble without factorizing: read the matrix back before `factor` overwrites it.
            let jac = assembled(&mut system, &x, &mut r, m);
            for k in 0..m {
                let h = 1e-6;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[k] += h;
                xm[k] -= h;
                let (mut rp, mut rm) = (vec![0.0; m], vec![0.0; m]);
                system.residual(&xp, &mut rp);
                system.residual(&xm, &mut rm);
                for i in 0..m {
                    let fd = (rp[i] - rm[i]) / (2.0 * h);
                    let exact = jac[i + k * m];
                    assert!(
                        (fd - exact).abs() < 1e-5 * (1.0 + exact.abs()),
                        "{discretization:?} J[{i},{k}] = {exact} vs {fd}"
                    );
                }
            }
        }
    }

    /// The Jacobian as a dense column-major matrix, assembled by `eval` (before factorization).
    fn assembled(system: &mut System<'_>, x: &[f64], r: &mut [f64], m: usize) -> Vec<f64> {
        system.eval_assemble_only(x, r);
        let mut dense = vec![0.0; m * m];
        match &mut *system.grid {
            Grid::Spectral { lu, .. } => dense.copy_from_slice(lu.data_mut()),
            Grid::Fd { lu, .. } => {
                for col in 0..m {
                    for row in 0..m {
                        if let Some(p) = lu.position(row, col) {
                            dense[row + col * m] = lu.values_mut()[p];
                        }
                    }
                }
            }
        }
        dense
    }
}
