//! The planar Kirchhoff elastica of the bucklebot model, discretized in the tangent angle θ(s)
//! and solved by Newton's method (the crate's own dense LU for small systems, faer's sparse LU
//! for large ones).
//!
//! Dimensionless throughout: arc length $s$ from 0 to 1 in units of the beam length ℓ, forces in
//! $B/\ell^2$, moments in $B/\ell$ (bending stiffness 1). The tangent is
//! $\boldsymbol e_t = (\cos\theta, \sin\theta)$, $\boldsymbol r' = \boldsymbol e_t$, $m = \theta'$,
//! and $\boldsymbol n(s)$ is the force that the part beyond $s$ exerts on the part before $s$ (a
//! compressed beam has $\boldsymbol n\cdot\boldsymbol e_t < 0$). Moment balance gives
//! $$\theta'' = n_x\sin\theta - n_y\cos\theta,$$
//! with $\boldsymbol n$ constant in free space and piecewise constant under nodal loads.
//!
//! | item | solves |
//! |---|---|
//! | [`solve_steady`], [`solve_steady_from`], [`SteadyProblem`] → [`SteadyState`] | the steady translating bucklebot at (𝓕, λ): ψ, V/V_f = sin ψ, width, shape; mode j on request |
//! | [`onset_force`] | the discrete onset force of a mode at λ (compare `bucklebot_analytic::onset`) |
//! | [`sweep`], [`Continuation`] | continuation in 𝓕 along one branch, across the onset |
//! | [`ClampedSolver`], [`ClampedProblem`] → [`ClampedSolution`] | both ends clamped (positions and angles given), optional [`NodalLoad`]s: θ(s), r(s), n, m(0), m(1) |
//! | [`BeamSpec`] | SI beam data (E, b, t, ℓ) → B and 𝓕 = Fℓ²/B |
//! | [`cheb`], [`dense`], [`newton`] | the building blocks, public for coupled solvers built on this crate: Chebyshev collocation, a reusable dense LU (the crate's own kernel; faer's sparse LU from 128 unknowns), Newton with backtracking |
//!
//! Errors are values ([`ElasticaError`]); each result carries [`SolverStats`]. The numerical
//! methods and their measured accuracy are described in `docs/NUMERICS.md`.
//!
//! # Example
//! ```
//! use bucklebot_elastica::{
//!     solve_steady, ClampedProblem, ClampedSolver, ClampedConfig, SteadyConfig, SteadyProblem,
//! };
//! use nalgebra::Vector2;
//!
//! // The steady arch of a bucklebot with 𝓕 = 100 and λ = 0.3 ...
//! let state = solve_steady(&SteadyProblem::new(100.0, 0.3), &SteadyConfig::default())?;
//! assert!(state.buckled && (state.v_over_vf - state.psi.sin()).abs() < 1e-15);
//!
//! // ... is the clamped beam between its two collars, compressed by n = (−𝓕 cos ψ, 0).
//! let problem = ClampedProblem::new(Vector2::zeros(), state.psi, Vector2::new(state.width, 0.0), -state.psi);
//! let beam = ClampedSolver::new(ClampedConfig::default())?.solve(&problem, None)?;
//! assert!((beam.n_start.x - state.axial_force).abs() < 1e-8);
//! assert!((beam.m_start - state.end_moment).abs() < 1e-8);
//! # Ok::<(), bucklebot_elastica::ElasticaError>(())
//! ```

pub mod beam;
pub mod cheb;
pub mod clamped;
pub mod continuation;
pub mod dense;
pub mod error;
pub mod newton;
mod sparse;
pub mod stats;
pub mod steady;

pub use beam::BeamSpec;
pub use clamped::{ClampedConfig, ClampedProblem, ClampedSolution, ClampedSolver, Discretization, NodalLoad};
pub use continuation::{sweep, Continuation};
pub use error::ElasticaError;
pub use stats::SolverStats;
pub use steady::{
    onset_force, solve_steady, solve_steady_from, ShapePoint, SteadyConfig, SteadyProblem, SteadySolver,
    SteadyState,
};
