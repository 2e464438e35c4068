//! The settings of the paper's Fig. 3a–b as `cargo xtask reproduce fig3ab` runs them: a noisy
//! bucklebot launched at a flat wall (`bucklebot_sim::encounter`). The figure and the
//! `wall_residence` example take them from here.

use std::f64::consts::PI;

/// Seed of the launches' noise streams (launch k of the figure draws from `(SEED, k)`).
pub const SEED: u64 = 0x3ab0;
/// Seed of the bootstrap intervals of the exponents (its own, so that they draw no stream a
/// launch uses).
pub const BOOTSTRAP_SEED: u64 = 0x3ab0_b007;
/// Replicas of each exponent's bootstrap interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;
/// Range of the target 𝓕 of the residence set (6 log-spaced values in full mode).
pub const FORCE_RANGE: (f64, f64) = (20.0, 600.0);
/// Target 𝓕 of the β-versus-α sweep and of the single-microbot launches (the paper's Fig. 3a).
pub const SWEEP_FORCE: f64 = 60.0;
/// Longest time at the wall after the first contact, ℓ/V_f (full mode): a launch still there is
/// stuck (censored).
pub const MAX_CONTACT: f64 = 30.0;
/// The approach angles α of the residence set and their labels (also the tail model's of
/// `fig3b-model`).
pub const ALPHAS: [(f64, &str); 3] = [(PI / 6.0, "π/6"), (PI / 3.0, "π/3"), (4.0 * PI / 9.0, "4π/9")];
