//! Euler buckling loads of a uniform beam under an end thrust (SI Section F).
//!
//! A straight elastic beam of length $\ell$ and bending stiffness $B$ loaded by a
//! compressive end force $P$ first buckles at $P = c\\,B/\ell^2$, where the constant $c$
//! depends only on how the ends are held. The loads here are returned in units of
//! $B/\ell^2$, i.e. as the critical value of the elasto-active number
//! $\mathcal F = F\ell^2/B$.

/// How the two ends of the beam are held.
///
/// This is a closed set (the three cases of SI Section F), so it is deliberately not
/// `#[non_exhaustive]`: callers may match on it exhaustively.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EndConditions {
    /// Both ends pinned (free to rotate): $\mathcal F_c = \pi^2$.
    PinnedPinned,
    /// Both ends clamped (rotation blocked): $\mathcal F_c = 4\pi^2$.
    ClampedClamped,
    /// One end clamped, the other free (a cantilever): $\mathcal F_c = \pi^2/4$.
    ClampedFree,
}

/// Euler buckling load, dimensionless (units of $B/\ell^2$).
///
/// | ends | load |
/// |---|---|
/// | pinned–pinned | $\pi^2$ |
/// | clamped–clamped | $4\pi^2$ |
/// | clamped–free | $\pi^2/4$ |
///
/// ```
/// use bucklebot_analytic::euler::{euler_load, EndConditions};
/// let pi2 = std::f64::consts::PI.powi(2);
/// assert!((euler_load(EndConditions::PinnedPinned) - pi2).abs() < 1e-15);
/// ```
pub fn euler_load(ends: EndConditions) -> f64 {
    let pi2 = core::f64::consts::PI * core::f64::consts::PI;
    match ends {
        EndConditions::PinnedPinned => pi2,
        EndConditions::ClampedClamped => 4.0 * pi2,
        EndConditions::ClampedFree => 0.25 * pi2,
    }
}
