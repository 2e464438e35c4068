//! The steady, symmetric, translating bucklebot (MODEL.md section 5).
//!
//! With $\psi_0 = \psi$, $\psi_1 = \pi - \psi$ and $\boldsymbol n = (-\mathcal F\cos\psi, 0)$ the
//! beam solves
//! $$\theta'' = -\mathcal F\cos\psi\\,\sin\theta,\quad \theta(0) = \psi,\ \theta(1) = -\psi,\quad
//! \theta'(0) = \theta'(1) = -\tfrac12\mathcal F\lambda\cos\psi\sin\psi,$$
//! and the bucklebot moves at $V/V_f = \sin\psi$ with width $w = \int_0^1\cos\theta\\,ds$.
//!
//! # Formulation (see `docs/NUMERICS.md`)
//! * **Half beam.** The symmetric family has $\theta(1-s) = -\theta(s)$, so we solve on
//!   $s\in[0,\tfrac12]$ with $\theta(\tfrac12) = 0$. This removes the near-singular direction of
//!   the full-beam formulation at $\lambda = 0$ (where both ends carry the same Neumann condition).
//! * **Blow-up of the trivial branch.** We write $\theta = \psi\\,\varphi(s)$ with $\varphi(0) = 1$
//!   and take $q = \psi^2$ as the unknown amplitude. Every term is an even analytic function of
//!   $\psi$, hence analytic in $q$:
//!   $\varphi'' = -\mathcal F\\,C(q)\\,\varphi\\,S(q\varphi^2)$,
//!   $\varphi'(0) = -\tfrac12\mathcal F\lambda\\,C(q)\\,S(q)$, $\varphi(\tfrac12) = 0$, with
//!   $S(z) = \sin\sqrt z/\sqrt z$ and $C(z) = \cos\sqrt z$ (continued to $z < 0$ by sinh, cosh).
//!   The straight beam is no longer a solution for all $\mathcal F$: the branch crosses $q = 0$
//!   transversally at the onset force, $q < 0$ below it (the straight beam is returned) and
//!   $q > 0$ above. Newton cannot "fall back" onto the straight beam above onset.
//! * **Chebyshev collocation** on $N+1$ Gauss–Lobatto nodes of $[0, \tfrac12]$, dense Newton
//!   (the crate's dense LU, [`crate::dense`]). The solution is analytic, so the error falls geometrically with $N$.
//! * **Mode check.** Mode $j$ has $2j-1$ half-waves of θ on the full beam, i.e. $j - 1$ sign
//!   changes of $\varphi$ in $(0, \tfrac12)$; the solver counts them and refuses another mode.

use crate::cheb::Cheb;
use crate::dense::DenseLu;
use crate::error::{finite, non_negative, ElasticaError};
use crate::newton::{newton_with, NewtonOptions, NewtonScratch, NewtonSystem};
use crate::stats::SolverStats;
use bucklebot_analytic::{onset, pinned};
use serde::Serialize;
use std::cell::RefCell;
use std::f64::consts::PI;

/// Tuning knobs of the steady solver, with documented defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyConfig {
    /// Chebyshev degree `N` on the half beam (`N + 1` nodes) for mode 1; mode j uses
    /// `degree · (2j − 1)` (capped at 512), as it has 2j − 1 times as many half-waves. Default 20:
    /// see `docs/NUMERICS.md` for the measured error (`cargo test -p bucklebot-elastica --test
    /// suite accuracy:: -- --nocapture` prints it).
    pub degree: usize,
    /// Newton stops when the max-norm of the update is below `tol`. Default 1e-12.
    pub tol: f64,
    /// Newton iteration limit. Default 40.
    pub max_iter: usize,
}

impl Default for SteadyConfig {
    fn default() -> Self {
        Self { degree: 20, tol: 1e-12, max_iter: 40 }
    }
}

impl SteadyConfig {
    /// The collocation degree used for `mode`.
    pub fn degree_for_mode(&self, mode: usize) -> usize {
        (self.degree * (2 * mode.max(1) - 1)).min(512)
    }

    /// Checks the knobs before any work.
    pub fn validate(&self) -> Result<(), ElasticaError> {
        if !(4..=512).contains(&self.degree) {
            return Err(ElasticaError::InvalidParameter {
                name: "degree",
                value: self.degree as f64,
                reason: "must be in 4..=512",
            });
        }
        crate::error::newton_knobs(self.tol, self.max_iter)
    }
}

/// The steady problem: dimensionless force 𝓕 = Fℓ²/B, length ratio λ = L/ℓ, mode j ≥ 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyProblem {
    /// Elasto-active number 𝓕 = Fℓ²/B (≥ 0).
    pub force: f64,
    /// Microbot-to-beam length ratio λ = L/ℓ (≥ 0).
    pub lambda: f64,
    /// Mode j of the symmetric family (1: the single arch).
    pub mode: usize,
}

impl SteadyProblem {
    /// First mode at (𝓕, λ).
    pub fn new(force: f64, lambda: f64) -> Self {
        Self { force, lambda, mode: 1 }
    }

    /// The same problem for mode `mode`.
    pub fn with_mode(self, mode: usize) -> Self {
        Self { mode, ..self }
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), ElasticaError> {
        non_negative("force", self.force)?;
        non_negative("lambda", self.lambda)?;
        if self.mode == 0 {
            return Err(ElasticaError::InvalidParameter {
                name: "mode",
                value: 0.0,
                reason: "modes are numbered from 1",
            });
        }
        Ok(())
    }
}

/// A steady state: the straight beam below onset, the arch of the requested mode above.
/// All quantities dimensionless (lengths in ℓ, forces in B/ℓ², moments in B/ℓ, speeds in V_f).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyState {
    /// 𝓕 = Fℓ²/B.
    pub force: f64,
    /// λ = L/ℓ.
    pub lambda: f64,
    /// Mode j.
    pub mode: usize,
    /// Bending angle ψ = θ(0) ∈ [0, π/2) (radians).
    pub psi: f64,
    /// V/V_f = sin ψ.
    pub v_over_vf: f64,
    /// Width w = x(1) − x(0) = ∫₀¹ cos θ ds (units of ℓ).
    pub width: f64,
    /// End moment m(0) = θ'(0) = −½𝓕λ cos ψ sin ψ (units of B/ℓ); m(1) is the same.
    pub end_moment: f64,
    /// Internal force n_x = −𝓕 cos ψ (n_y = 0), units of B/ℓ².
    pub axial_force: f64,
    /// Whether the beam is buckled (ψ > 0).
    pub buckled: bool,
    /// Solver statistics.
    pub stats: SolverStats,
    /// Amplitude q = ψ², continued to q < 0 below onset (kept for warm starts).
    #[serde(skip)]
    pub(crate) q: f64,
    /// φ = θ/ψ on the half-beam nodes (kept for warm starts and shapes).
    #[serde(skip)]
    pub(crate) phi: Vec<f64>,
}

/// One point of a beam shape.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShapePoint {
    /// Arc length s ∈ [0, 1].
    pub s: f64,
    /// x(s) − x(0), units of ℓ (x along the line joining the collars).
    pub x: f64,
    /// y(s) − y(0), units of ℓ (y along the direction of travel).
    pub y: f64,
    /// Tangent angle θ(s).
    pub theta: f64,
}

impl SteadyState {
    /// The amplitude q = ψ² of the solved branch, continued to q < 0 below onset where Newton
    /// ran (the straight beam's distance below onset; NaN where the solve was skipped far below
    /// onset). The warm-start value for [`SteadySolver::solve_from`].
    pub fn amplitude(&self) -> f64 {
        self.q
    }

    /// An empty state used as a buffer (no nodes).
    pub(crate) fn placeholder() -> Self {
        Self {
            force: 0.0,
            lambda: 0.0,
            mode: 1,
            psi: 0.0,
            v_over_vf: 0.0,
            width: 1.0,
            end_moment: 0.0,
            axial_force: 0.0,
            buckled: false,
            stats: SolverStats::default(),
            q: f64::NAN,
            phi: Vec::new(),
        }
    }

    fn cheb(&self) -> Cheb {
        Cheb::new(self.phi.len() - 1, 0.0, 0.5)
    }

    /// θ(s) for s ∈ [0, 1] (spectral interpolation; antisymmetric about s = ½).
    pub fn theta(&self, s: f64) -> f64 {
        let cheb = self.cheb();
        let coef = cheb.coefficients(&self.theta_half(&cheb));
        theta_from(&cheb, &coef, s.clamp(0.0, 1.0))
    }

    /// θ at each of the arc lengths `s` (as [`SteadyState::theta`], with the interpolant built
    /// once instead of once per point).
    pub fn thetas(&self, s: &[f64]) -> Vec<f64> {
        let cheb = self.cheb();
        let coef = cheb.coefficients(&self.theta_half(&cheb));
        s.iter().map(|&x| theta_from(&cheb, &coef, x.clamp(0.0, 1.0))).collect()
    }

    fn theta_half(&self, _cheb: &Cheb) -> Vec<f64> {
        self.phi.iter().map(|p| p * self.psi).collect()
    }

    /// The beam centerline at `points ≥ 2` equally spaced arc lengths, from the collar of
    /// microbot 0 at the origin.
    pub fn shape(&self, points: usize) -> Vec<ShapePoint> {
        let points = points.max(2);
        let cheb = self.cheb();
        let theta_nodes = self.theta_half(&cheb);
        let theta_coef = cheb.coefficients(&theta_nodes);
        let cos_nodes: Vec<f64> = theta_nodes.iter().map(|t| t.cos()).collect();
        let sin_nodes: Vec<f64> = theta_nodes.iter().map(|t| t.sin()).collect();
        let x_coef = cheb.antiderivative(&cheb.coefficients(&cos_nodes));
        let y_coef = cheb.antiderivative(&cheb.coefficients(&sin_nodes));
        let x_half = cheb.eval_coefficients(&x_coef, 0.5);
        (0..points)
            .map(|i| {
                let s = i as f64 / (points - 1) as f64;
                let (x, y) = if s <= 0.5 {
                    (cheb.eval_coefficients(&x_coef, s), cheb.eval_coefficients(&y_coef, s))
                } else {
                    let u = 1.0 - s;
                    (2.0 * x_half - cheb.eval_coefficients(&x_coef, u), cheb.eval_coefficients(&y_coef, u))
                };
                ShapePoint { s, x, y, theta: theta_from(&cheb, &theta_coef, s) }
            })
            .collect()
    }
}

fn theta_from(cheb: &Cheb, coef: &[f64], s: f64) -> f64 {
    if s <= 0.5 {
        cheb.eval_coefficients(coef, s)
    } else {
        -cheb.eval_coefficients(coef, 1.0 - s)
    }
}

// ---------------------------------------------------------------------------------------------
// Even analytic functions of ψ written in q = ψ².

/// S(z) = sin√z/√z (sinh for z < 0).
pub(crate) fn sinc_q(z: f64) -> f64 {
    if z.abs() < 1e-3 {
        1.0 - z / 6.0 * (1.0 - z / 20.0 * (1.0 - z / 42.0 * (1.0 - z / 72.0)))
    } else if z > 0.0 {
        let r = z.sqrt();
        r.sin() / r
    } else {
        let r = (-z).sqrt();
        r.sinh() / r
    }
}

/// C(z) = cos√z (cosh for z < 0).
pub(crate) fn cos_q(z: f64) -> f64 {
    if z >= 0.0 {
        z.sqrt().cos()
    } else {
        (-z).sqrt().cosh()
    }
}

/// S'(z) = (C(z) − S(z)) / (2z).
pub(crate) fn sinc_q_prime(z: f64) -> f64 {
    if z.abs() < 1e-2 {
        // −1/6 + z/60 − z²/1680 + z³/90720 − z⁴/7983360
        -1.0 / 6.0 + z * (1.0 / 60.0 + z * (-1.0 / 1680.0 + z * (1.0 / 90720.0 - z / 7983360.0)))
    } else {
        (cos_q(z) - sinc_q(z)) / (2.0 * z)
    }
}

/// S(z) from a = √|z| (z = ±a²): sin a / a, or sinh a / a for z < 0.
#[inline]
fn sinc_root(a: f64, negative: bool) -> f64 {
    if a < 0.03 {
        sinc_q(if negative { -a * a } else { a * a })
    } else if negative {
        a.sinh() / a
    } else {
        a.sin() / a
    }
}

/// (S(z), C(z), S'(z)) from a = √|z|, one sin_cos for the three.
#[inline]
fn sinc_cos_prime_root(a: f64, negative: bool) -> (f64, f64, f64) {
    let z = if negative { -a * a } else { a * a };
    if a < 0.1 {
        return (sinc_q(z), cos_q(z), sinc_q_prime(z));
    }
    let (s, c) = if negative {
        let e = a.exp();
        let ei = 1.0 / e;
        (0.5 * (e - ei) / a, 0.5 * (e + ei))
    } else {
        let (sa, ca) = a.sin_cos();
        (sa / a, ca)
    };
    (s, c, (c - s) / (2.0 * z))
}

// ---------------------------------------------------------------------------------------------
// The discrete problem.

/// Which scalar closes the system besides the interior values of φ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Unknown {
    /// 𝓕 is given, q = ψ² is unknown.
    Amplitude { force: f64 },
    /// q is given, 𝓕 is unknown.
    Force { q: f64 },
}

/// Residual and Jacobian of the collocated half-arch. Unknowns `x = [φ_1 .. φ_{N−1}, p]`, with
/// φ_0 = 1, φ_N = 0 and p = q or 𝓕 according to [`Unknown`].
pub(crate) struct HalfArch<'a> {
    pub cheb: &'a Cheb,
    pub lambda: f64,
    pub unknown: Unknown,
}

impl HalfArch<'_> {
    pub fn size(&self) -> usize {
        self.cheb.degree
    }

    fn split(&self, x: &[f64]) -> (f64, f64) {
        let p = x[self.size() - 1];
        match self.unknown {
            Unknown::Amplitude { force } => (force, p),
            Unknown::Force { q } => (p, q),
        }
    }

    /// φ at node j from the unknowns.
    fn phi(&self, x: &[f64], j: usize) -> f64 {
        let n = self.cheb.degree;
        if j == 0 {
            1.0
        } else if j == n {
            0.0
        } else {
            x[j - 1]
        }
    }

    /// The constant part of the Jacobian (the collocation matrices), column-major `size × size`.
    pub fn jacobian_template(&self) -> Vec<f64> {
        let n = self.cheb.degree;
        let m = self.size();
        let mut t = vec![0.0; m * m];
        for i in 1..n {
            let row = self.cheb.d2_row(i);
            for j in 1..n {
                t[(i - 1) + (j - 1) * m] = row[j];
            }
        }
        let row = self.cheb.d1_row(0);
        for j in 1..n {
            t[(m - 1) + (j - 1) * m] = row[j];
        }
        t
    }

    /// Residual into `r`; if `jac` is given (column-major `size × size`, already holding
    /// [`HalfArch::jacobian_template`]), adds the solution-dependent entries of the Jacobian:
    /// the diagonal of the interior block and the last column.
    pub fn eval(&self, x: &[f64], r: &mut [f64], mut jac: Option<&mut [f64]>) {
        let n = self.cheb.degree;
        let m = self.size();
        let (force, q) = self.split(x);
        let cq = cos_q(q);
        let dcq = -0.5 * sinc_q(q);
        // √|q| once; at node i, √|z| = √|q| |φ_i| (z = q φ_i²).
        let root = q.abs().sqrt();
        let negative = q < 0.0;
        let interior = &x[..n - 1];
        for i in 1..n {
            let row = &self.cheb.d2_row(i)[1..n];
            // φ_0 = 1 contributes row[0]; φ_N = 0 contributes nothing.
            let acc = self.cheb.d2_row(i)[0] + dot(row, interior);
            let phi = x[i - 1];
            let a = root * phi.abs();
            match jac.as_deref_mut() {
                None => r[i - 1] = acc + force * cq * phi * sinc_root(a, negative),
                Some(jac) => {
                    let (s, c, sp) = sinc_cos_prime_root(a, negative);
                    r[i - 1] = acc + force * cq * phi * s;
                    jac[(i - 1) * (m + 1)] += force * cq * c;
                    jac[(i - 1) + (m - 1) * m] = match self.unknown {
                        Unknown::Amplitude { .. } => force * (dcq * phi * s + cq * phi * phi * phi * sp),
                        Unknown::Force { .. } => cq * phi * s,
                    };
                }
            }
        }
        // Neumann condition at s = 0: φ'(0) + ½ 𝓕 λ C(q) S(q) = 0.
        let row = self.cheb.d1_row(0);
        let acc = row[0] + dot(&row[1..n], interior);
        let sq = sinc_q(q);
        r[m - 1] = acc + 0.5 * force * self.lambda * cq * sq;
        if let Some(jac) = jac {
            jac[(m - 1) + (m - 1) * m] = match self.unknown {
                Unknown::Amplitude { .. } => 0.5 * force * self.lambda * (dcq * sq + cq * sinc_q_prime(q)),
                Unknown::Force { .. } => 0.5 * self.lambda * cq * sq,
            };
        }
    }

    /// Interior sign changes of φ over the nodes 0..N−1 (mode j has j − 1).
    pub fn sign_changes(&self, x: &[f64]) -> usize {
        let n = self.cheb.degree;
        let mut changes = 0;
        let mut last = 1.0;
        for j in 1..n {
            let v = self.phi(x, j);
            if v * last < 0.0 {
                changes += 1;
                last = v;
            } else if last == 0.0 {
                last = v;
            }
        }
        changes
    }
}

/// Reusable steady solver: Chebyshev data and LU workspace for one degree.
#[derive(Debug)]
pub struct SteadySolver {
    config: SteadyConfig,
    cheb: Cheb,
    template: Vec<f64>,
    lu: DenseLu,
    x: Vec<f64>,
    scratch: NewtonScratch,
    /// λ of the amplitude-unknown Jacobian that `lu` holds factorized, if any.
    factored_lambda: Option<f64>,
}

/// The half arch with its Jacobian storage, as a Newton system.
struct ArchSystem<'a> {
    arch: HalfArch<'a>,
    template: &'a [f64],
    lu: &'a mut DenseLu,
}

impl NewtonSystem for ArchSystem<'_> {
    fn size(&self) -> usize {
        self.arch.size()
    }

    fn residual(&mut self, x: &[f64], r: &mut [f64]) {
        self.arch.eval(x, r, None);
    }

    fn residual_and_factor(&mut self, x: &[f64], r: &mut [f64]) -> bool {
        let jac = self.lu.data_mut();
        jac.copy_from_slice(self.template);
        self.arch.eval(x, r, Some(jac));
        self.lu.factor()
    }

    fn solve(&mut self, rhs: &mut [f64]) -> bool {
        self.lu.solve(rhs)
    }
}

impl SteadySolver {
    /// Builds the collocation data for `config` (validated).
    pub fn new(config: SteadyConfig) -> Result<Self, ElasticaError> {
        config.validate()?;
        let cheb = Cheb::new(config.degree, 0.0, 0.5);
        let m = config.degree;
        let template =
            HalfArch { cheb: &cheb, lambda: 0.0, unknown: Unknown::Force { q: 0.0 } }.jacobian_template();
        Ok(Self {
            config,
            template,
            cheb,
            lu: DenseLu::new(m),
            x: vec![0.0; m],
            scratch: NewtonScratch::default(),
            factored_lambda: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SteadyConfig {
        &self.config
    }

    /// Solves from a cold start (an initial guess of the right mode built from the λ = 0
    /// elliptic solution at the same distance from onset).
    pub fn solve(&mut self, problem: &SteadyProblem) -> Result<SteadyState, ElasticaError> {
        problem.validate()?;
        let j = problem.mode;
        let fc = onset::critical_force_mode(problem.lambda, j).map_err(|source| ElasticaError::Analytic {
            what: "the onset force of the mode asked for (the cold start's guess)",
            source,
        })?;
        if problem.force < 0.98 * fc {
            return Ok(self.straight(problem, SolverStats::default(), None));
        }
        // Guess: the same relative distance above onset on the λ = 0 curve of that mode.
        let f0 = ((2 * j - 1) as f64 * PI).powi(2);
        let psi0 = pinned::psi_from_force(problem.force * f0 / fc, j).unwrap_or(0.0);
        let q0 = if problem.force < fc { 0.0 } else { psi0 * psi0 };
        let n = self.cheb.degree;
        let k = (2 * j - 1) as f64 * PI;
        for i in 1..n {
            self.x[i - 1] = (k * self.cheb.nodes[i]).cos();
        }
        self.x[n - 1] = q0;
        self.finish(problem, false)
    }

    /// Solves from a previous state (same degree), e.g. the last point of a continuation, with
    /// the amplitude `q_guess = ψ²` (negative below onset) as the starting value.
    pub fn solve_from(
        &mut self,
        problem: &SteadyProblem,
        guess: &SteadyState,
        q_guess: f64,
    ) -> Result<SteadyState, ElasticaError> {
        problem.validate()?;
        let n = self.cheb.degree;
        if guess.phi.len() != n + 1 || !q_guess.is_finite() {
            return self.solve(problem);
        }
        self.x[..n - 1].copy_from_slice(&guess.phi[1..n]);
        self.x[n - 1] = q_guess;
        self.finish(problem, true)
    }

    /// Newton on the amplitude problem from `self.x`. `warm`: the guess is a nearby solution, so
    /// the factorization kept from the previous solve at the same λ is reused (modified Newton,
    /// refactorizing only when convergence slows).
    fn finish(&mut self, problem: &SteadyProblem, warm: bool) -> Result<SteadyState, ElasticaError> {
        let unknown = Unknown::Amplitude { force: problem.force };
        let reuse = warm && self.factored_lambda.is_some_and(|l| l.to_bits() == problem.lambda.to_bits());
        self.factored_lambda = None;
        let stats = self.newton(problem.lambda, unknown, reuse)?;
        self.factored_lambda = Some(problem.lambda);
        let n = self.cheb.degree;
        let q = self.x[n - 1];
        let arch = HalfArch { cheb: &self.cheb, lambda: problem.lambda, unknown };
        let found = arch.sign_changes(&self.x) + 1;
        if q <= 0.0 {
            return Ok(self.straight(problem, stats, Some(q)));
        }
        if found != problem.mode {
            return Err(ElasticaError::WrongMode { expected: problem.mode, found });
        }
        if q >= (PI / 2.0).powi(2) {
            return Err(ElasticaError::NewtonDiverged { iterations: stats.iterations, residual: f64::NAN });
        }
        Ok(self.state(problem, stats, q))
    }

    fn state(&self, problem: &SteadyProblem, stats: SolverStats, q: f64) -> SteadyState {
        let n = self.cheb.degree;
        let psi = q.sqrt();
        let mut phi = Vec::with_capacity(n + 1);
        phi.push(1.0);
        phi.extend_from_slice(&self.x[..n - 1]);
        phi.push(0.0);
        let cos_theta: Vec<f64> = phi.iter().map(|p| (psi * p).cos()).collect();
        let width = 2.0 * self.cheb.integrate(&cos_theta);
        SteadyState {
            force: problem.force,
            lambda: problem.lambda,
            mode: problem.mode,
            psi,
            v_over_vf: psi.sin(),
            width,
            end_moment: -0.5 * problem.force * problem.lambda * psi.cos() * psi.sin(),
            axial_force: -problem.force * psi.cos(),
            buckled: true,
            stats,
            q,
            phi,
        }
    }

    /// The straight beam; `q` is the converged (non-positive) amplitude of the continued branch,
    /// or `None` when the solve was skipped far below onset (then no warm start is kept).
    fn straight(&self, problem: &SteadyProblem, stats: SolverStats, q: Option<f64>) -> SteadyState {
        let n = self.cheb.degree;
        let k = (2 * problem.mode - 1) as f64 * PI;
        let phi = if q.is_some() {
            let mut phi = vec![1.0];
            phi.extend_from_slice(&self.x[..n - 1]);
            phi.push(0.0);
            phi
        } else {
            self.cheb.nodes.iter().map(|s| (k * s).cos()).collect()
        };
        let q = q.unwrap_or(f64::NAN);
        SteadyState {
            force: problem.force,
            lambda: problem.lambda,
            mode: problem.mode,
            psi: 0.0,
            v_over_vf: 0.0,
            width: 1.0,
            end_moment: 0.0,
            axial_force: -problem.force,
            buckled: false,
            stats,
            q,
            phi,
        }
    }

    /// Newton from `self.x` (large steps checked by backtracking, see [`crate::newton`]).
    fn newton(&mut self, lambda: f64, unknown: Unknown, reuse: bool) -> Result<SolverStats, ElasticaError> {
        let mut system = ArchSystem {
            arch: HalfArch { cheb: &self.cheb, lambda, unknown },
            template: &self.template,
            lu: &mut self.lu,
        };
        let options = NewtonOptions {
            tol: self.config.tol,
            max_iter: self.config.max_iter,
            trust: 1e-2,
            reuse_jacobian: reuse,
            use_existing_factorization: reuse,
            estimate_error: false,
            // A high degree (mode 2 and up, or a reference solve) can leave the update at its
            // rounding floor above 1e-12: stop there rather than report divergence.
            round_off_floor: 100.0 * self.config.tol,
        };
        newton_with(&mut system, &mut self.x, &options, &mut self.scratch)
    }

    /// The discrete onset force of `mode` at `lambda`: q = 0, 𝓕 unknown.
    pub fn onset_force(&mut self, lambda: f64, mode: usize) -> Result<(f64, SolverStats), ElasticaError> {
        self.force_at_q(lambda, mode, 0.0)
    }

    /// 𝓕 on the branch of `mode` where the bending angle is `psi` (ψ-parameterized solve).
    pub fn force_at_psi(&mut self, lambda: f64, mode: usize, psi: f64) -> Result<SteadyState, ElasticaError> {
        let psi = finite("psi", psi)?;
        if !(0.0..PI / 2.0).contains(&psi) {
            return Err(ElasticaError::InvalidParameter {
                name: "psi",
                value: psi,
                reason: "must be in [0, π/2)",
            });
        }
        let (force, stats) = self.force_at_q(lambda, mode, psi * psi)?;
        let problem = SteadyProblem { force, lambda, mode };
        Ok(self.state(&problem, stats, psi * psi))
    }

    fn force_at_q(&mut self, lambda: f64, mode: usize, q: f64) -> Result<(f64, SolverStats), ElasticaError> {
        SteadyProblem { force: 0.0, lambda, mode }.validate()?;
        let n = self.cheb.degree;
        let k = (2 * mode - 1) as f64 * PI;
        for i in 1..n {
            self.x[i - 1] = (k * self.cheb.nodes[i]).cos();
        }
        let guess = onset::critical_force_mode(lambda, mode).unwrap_or(k * k);
        self.x[n - 1] = guess;
        self.factored_lambda = None;
        let stats = self.newton(lambda, Unknown::Force { q }, false)?;
        let arch = HalfArch { cheb: &self.cheb, lambda, unknown: Unknown::Force { q } };
        let found = arch.sign_changes(&self.x) + 1;
        if found != mode {
            return Err(ElasticaError::WrongMode { expected: mode, found });
        }
        Ok((self.x[n - 1], stats))
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

thread_local! {
    static SOLVERS: RefCell<Vec<SteadySolver>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` with this thread's cached solver for `config` and `mode` (built on first use; the
/// collocation degree grows with the mode, see [`SteadyConfig::degree_for_mode`]).
pub(crate) fn with_solver<T>(
    config: &SteadyConfig,
    mode: usize,
    f: impl FnOnce(&mut SteadySolver) -> Result<T, ElasticaError>,
) -> Result<T, ElasticaError> {
    config.validate()?;
    let effective = SteadyConfig { degree: config.degree_for_mode(mode), ..*config };
    SOLVERS.with(|cell| {
        let mut solvers = cell.borrow_mut();
        let index = match solvers.iter().position(|s| s.config == effective) {
            Some(index) => index,
            None => {
                if solvers.len() >= 8 {
                    solvers.remove(0);
                }
                solvers.push(SteadySolver::new(effective)?);
                solvers.len() - 1
            }
        };
        f(&mut solvers[index])
    })
}

/// Solves the steady problem from a cold start.
///
/// ```
/// use bucklebot_elastica::{solve_steady, SteadyConfig, SteadyProblem};
/// let state = solve_steady(&SteadyProblem::new(100.0, 0.0), &SteadyConfig::default()).unwrap();
/// assert!(state.buckled && state.psi > 1.0 && state.psi < std::f64::consts::FRAC_PI_2);
/// assert!((state.v_over_vf - state.psi.sin()).abs() < 1e-15);
/// ```
pub fn solve_steady(problem: &SteadyProblem, config: &SteadyConfig) -> Result<SteadyState, ElasticaError> {
    with_solver(config, problem.mode, |solver| solver.solve(problem))
}

/// Solves the steady problem warm-started from `guess` (same configuration), following its branch.
pub fn solve_steady_from(
    problem: &SteadyProblem,
    guess: &SteadyState,
    config: &SteadyConfig,
) -> Result<SteadyState, ElasticaError> {
    with_solver(config, problem.mode, |solver| solver.solve_from(problem, guess, guess.q))
}

/// The discrete onset force of `mode` at λ (the force where the branch leaves the straight beam).
pub fn onset_force(lambda: f64, mode: usize, config: &SteadyConfig) -> Result<f64, ElasticaError> {
    with_solver(config, mode, |solver| solver.onset_force(lambda, mode).map(|(f, _)| f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thetas_is_theta_at_each_point() {
        let state = solve_steady(&SteadyProblem::new(40.0, 0.3), &SteadyConfig::default()).expect("steady");
        let s: Vec<f64> = (0..=20).map(|k| k as f64 / 20.0).collect();
        for (x, t) in s.iter().zip(state.thetas(&s)) {
            assert!((t - state.theta(*x)).abs() <= 1e-15 * (1.0 + t.abs()), "s = {x}");
        }
    }

    #[test]
    fn even_functions_are_smooth_across_zero() {
        for z in [-1e-2 - 1e-9, -1e-2 + 1e-9, -1e-3, 1e-3, 1e-2 - 1e-9, 1e-2 + 1e-9] {
            let h = 1e-6;
            let fd = (sinc_q(z + h) - sinc_q(z - h)) / (2.0 * h);
            assert!((fd - sinc_q_prime(z)).abs() < 1e-8, "z = {z}");
        }
        assert!((sinc_q(1e-3 - 1e-15) - sinc_q(1e-3 + 1e-15)).abs() < 1e-14);
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let cheb = Cheb::new(12, 0.0, 0.5);
        for unknown in
            [Unknown::Amplitude { force: 40.0 }, Unknown::Force { q: 0.7 }, Unknown::Amplitude { force: 5.0 }]
        {
            let arch = HalfArch { cheb: &cheb, lambda: 0.4, unknown };
            let m = arch.size();
            let mut x: Vec<f64> = (1..12).map(|i| (PI * cheb.nodes[i]).cos() + 0.01 * i as f64).collect();
            x.push(match unknown {
                Unknown::Amplitude { .. } => 0.8,
                Unknown::Force { .. } => 30.0,
            });
            let mut jac = arch.jacobian_template();
            let mut r = vec![0.0; m];
            arch.eval(&x, &mut r, Some(&mut jac));
            let jac = faer::MatRef::from_column_major_slice(&jac, m, m);
            for k in 0..m {
                let h = 1e-6 * (1.0 + x[k].abs());
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[k] += h;
                xm[k] -= h;
                let (mut rp, mut rm) = (vec![0.0; m], vec![0.0; m]);
                arch.eval(&xp, &mut rp, None);
                arch.eval(&xm, &mut rm, None);
                for i in 0..m {
                    let fd = (rp[i] - rm[i]) / (2.0 * h);
                    let scale = 1.0 + jac[(i, k)].abs();
                    assert!((fd - jac[(i, k)]).abs() < 1e-6 * scale, "J[{i},{k}] = {} vs {fd}", jac[(i, k)]);
                }
            }
        }
    }
}
