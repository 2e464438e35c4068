//! Coupled systems of self-propelled microbots and elastic beams, advanced in time by an
//! implicit step, with noise and observables.
//!
//! Dimensionless throughout (MODEL.md §1, §3): lengths in the beam length ℓ, forces in B/ℓ²,
//! time in the overdamped unit $T_o = \gamma\ell^3/B$, in which a free microbot moves at speed
//! 𝓕. The overdamped microbot equations are
//! $$\dot x = \mathcal F e_\parallel + R,\qquad \tfrac{\lambda^2}{12}\dot\psi = \tfrac\lambda2\\,e_\parallel\times R + Q,$$
//! with R, Q the force and moment of the beam (MODEL.md §4); the beam is quasi-static up to a
//! small documented drag (see [`stepper`]).
//!
//! | item | what |
//! |---|---|
//! | [`System`], [`BodyParams`], [`BeamLink`], [`Anchor`] | single microbot, bucklebot, tail, chains |
//! | [`State`], [`BeamState`] | poses, velocities, beam shapes |
//! | [`Stepper`], [`StepperConfig`] | backward-Euler step (monolithic Newton, dense LU; sparse from 128 unknowns), adaptive advance |
//! | [`observables`] | center of mass, orientation, speed, bending angle, beam shape |
//! | [`release`] | the noise-free release of a bucklebot from a straight beam (Fig. 2a) |
//! | [`clusters`] | clusters of movable discs (union–find over a grid), the coagulation fit N₀/(1 + t/τ_c) |
//! | [`contact`], [`Environment`] | walls, slits, mazes and movable discs in the step (contact crate) |
//! | [`encounter`] | a microbot or bucklebot launched at a wall or a slit, run until the outcome is decided (Fig. 3) |
//! | [`launch`] | a bucklebot settled in free space, placed and aimed ([`State::transformed`], [`Stepper::adopt`]) |
//! | [`tail`] | the single tail: time for ψ to go from α to π, onset and period of self-oscillation |
//! | [`stability`] | linear stability of steady states: the spectrum of the step's own semi-discrete dynamics ([`Stepper::dynamics`]), steady rigid motions (unequal microbots turn), the tail's Hopf onset |
//! | [`driver`] | the run driver: one loop for every run, with observers, an outcome and one failure policy |
//! | [`control`] | error- and growth-controlled noise-free steps: `dt` is a maximum, and no step damps a growing mode away |
//!
//! # Example
//! ```
//! use bucklebot_sim::release::{release, ReleaseOptions};
//! let run = release(40.0, 0.3, &ReleaseOptions::default())?;
//! assert!((run.psi - run.psi_steady).abs() < 1e-4);
//! # Ok::<(), bucklebot_sim::SimError>(())
//! ```

pub mod clusters;
pub mod contact;
pub mod control;
pub mod driver;
pub mod encounter;
pub mod error;
pub mod launch;
mod layout;
pub mod observables;
pub mod release;
pub mod stability;
pub mod stepper;
pub mod system;
pub mod tail;
pub mod wall_state;

pub use contact::Environment;
pub use error::SimError;
pub use stepper::{
    contact_degree, median_of_counts, Dynamics, Kick, NewtonLimits, StepReport, StepTally, Stepper,
    StepperCheckpoint, StepperConfig,
};
pub use system::{Anchor, BeamLink, BeamState, BodyParams, State, System};
