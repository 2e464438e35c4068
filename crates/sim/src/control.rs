//! Time steps that cannot lie: error and growth control of the noise-free step (MODEL.md §10).
//!
//! Backward Euler on δq̇ = σ δq multiplies a perturbation by 1/(1 − σΔt) per step: a growing
//! mode (σ > 0) is damped once σΔt > 2, so a step that is too large turns an unstable state
//! (the straight beam above onset) into a stable one and the run ends on the wrong state with no
//! error. [`advance_controlled`] makes the step size `dt_max` a maximum, not a promise:
//!
//! * **growth:** a step is kept only if the fastest local growth rate σ₊ at the state it reached
//!   (the largest Re σ of the linearised dynamics there, [`crate::stability::growth_rate`])
//!   (with the beam drag: the equations the step integrates, whose nearly straight compressed beam
//!   buckles at a rate of order 𝓕/η, so the first steps of a release are short)
//!   satisfies σ₊Δt ≤ `growth` (default 0.2: backward Euler then grows a mode by 1.25 per step
//!   where the exact growth is e^0.2 = 1.22, instead of damping it); otherwise it is redone with
//!   Δt = `growth`/σ₊, and σ₊ caps the next step. σ₊ is taken on the step's result because a
//!   state's beam force n is only consistent with its poses after a step (a release's start has
//!   n = 0, no compression, and no instability to see);
//! * **accuracy:** each step is taken once with Δt and again as two steps of Δt/2; their
//!   difference (max-norm over angles and positions) estimates the local error of the step. A
//!   step above `tol` is redone smaller, and the two half steps are kept (the more accurate
//!   answer). The step then grows or shrinks by 0.9 √(tol/error) (backward Euler's local error
//!   is O(Δt²)), by at most 2× and at least 0.2×.
//!
//! Free space only (the linearisation has no contact), noise-free only (noise needs its fixed
//! step).

use crate::error::SimError;
use crate::stability::{growth_rate, BeamModel};
use crate::stepper::Stepper;
use crate::system::State;
use serde::{Deserialize, Serialize};

/// Settings of [`advance_controlled`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepControl {
    /// Largest local error of a step (rad for angles, ℓ for positions). Default 1e-4.
    pub tol: f64,
    /// Largest σ₊Δt of a step. Default 0.2.
    pub growth: f64,
}

impl Default for StepControl {
    fn default() -> Self {
        Self { tol: 1e-4, growth: 0.2 }
    }
}

impl StepControl {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(SimError::InvalidParameter {
                name: "tol",
                value: self.tol,
                reason: "must be finite and > 0",
            });
        }
        if !(self.growth.is_finite() && self.growth > 0.0 && self.growth <= 1.0) {
            return Err(SimError::InvalidParameter {
                name: "growth",
                value: self.growth,
                reason: "must be in (0, 1]",
            });
        }
        Ok(())
    }
}

/// What [`advance_controlled`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct ControlStats {
    /// Steps kept.
    pub accepted: usize,
    /// Steps redone because their error estimate exceeded `tol`.
    pub rejected: usize,
    /// Steps shortened because σ₊Δt would have exceeded `growth`.
    pub growth_limited: usize,
    /// The largest σ₊ seen (1/T_o).
    pub max_growth_rate: f64,
    /// The smallest step taken (T_o).
    pub min_dt: f64,
}

impl ControlStats {
    /// Adds `other`'s counts.
    pub fn merge(&mut self, other: &ControlStats) {
        self.accepted += other.accepted;
        self.rejected += other.rejected;
        self.growth_limited += other.growth_limited;
        self.max_growth_rate = self.max_growth_rate.max(other.max_growth_rate);
        self.min_dt = if self.min_dt == 0.0 { other.min_dt } else { self.min_dt.min(other.min_dt) };
    }
}

/// The local error estimate: max-norm over the bodies' positions and angles and the beams' θ.
fn difference(a: &State, b: &State) -> f64 {
    let mut e = 0.0f64;
    for (p, q) in a.poses.iter().zip(&b.poses) {
        e = e.max((p.position - q.position).amax()).max((p.angle - q.angle).abs());
    }
    for (p, q) in a.beams.iter().zip(&b.beams) {
        for (x, y) in p.theta.iter().zip(&q.theta) {
            e = e.max((x - y).abs());
        }
    }
    e
}

/// Advances a noise-free system in free space to `t_end` with steps of at most `dt_max` under
/// `control` (see the module). `dt` carries the step size from call to call (start it at
/// `dt_max`; it is updated). Errors if the stepper has noise or a world, or if the step falls
/// below `dt_max`·2⁻⁴⁰.
pub fn advance_controlled(
    stepper: &mut Stepper,
    state: &mut State,
    t_end: f64,
    dt_max: f64,
    control: &StepControl,
    dt: &mut f64,
) -> Result<ControlStats, SimError> {
    advance_controlled_with(stepper, state, t_end, dt_max, control, dt, &mut |_| {})
}

/// [`advance_controlled`], calling `on_step` with the state after every kept step.
pub fn advance_controlled_with(
    stepper: &mut Stepper,
    state: &mut State,
    t_end: f64,
    dt_max: f64,
    control: &StepControl,
    dt: &mut f64,
    on_step: &mut dyn FnMut(&State),
) -> Result<ControlStats, SimError> {
    control.validate()?;
    if !(dt_max.is_finite() && dt_max > 0.0) {
        return Err(SimError::InvalidParameter {
            name: "dt_max",
            value: dt_max,
            reason: "must be finite and > 0",
        });
    }
    if stepper.has_noise() {
        return Err(SimError::InvalidParameter {
            name: "noise",
            value: 1.0,
            reason: "error control is for noise-free runs (noise is drawn per fixed step)",
        });
    }
    let mut stats = ControlStats::default();
    if !(dt.is_finite() && *dt > 0.0) {
        *dt = dt_max;
    }
    let reached = 1e-12 * t_end.abs() + 1e-9 * dt_max;
    // σ₊ at the end of the last step (the state's own n and shape need not be consistent with its
    // poses before a first step, so σ₊ is evaluated on the states the step produces).
    let mut sigma = 0.0f64;
    while t_end - state.time > reached {
        let remaining = t_end - state.time;
        let mut h = dt.min(dt_max);
        if sigma * h > control.growth {
            h = control.growth / sigma;
        }
        if remaining < h * (1.0 + 1e-3) {
            h = remaining;
        }
        if h < dt_max * 2f64.powi(-40) {
            return Err(SimError::InvalidParameter {
                name: "dt",
                value: h,
                reason: "error control shrank the step below dt_max·2⁻⁴⁰",
            });
        }
        let target = state.time + h;
        let mut full = state.clone();
        stepper.advance(&mut full, target, h)?;
        let mut halves = state.clone();
        stepper.advance(&mut halves, target, 0.5 * h)?;
        // The growth the step must resolve, on the state it reached.
        let reached_sigma = growth_rate(stepper, &halves, BeamModel::Drag)?;
        stats.max_growth_rate = stats.max_growth_rate.max(reached_sigma);
        if reached_sigma * h > control.growth * (1.0 + 1e-9) {
            stats.growth_limited += 1;
            sigma = reached_sigma;
            *dt = control.growth / reached_sigma;
            continue;
        }
        let error = difference(&full, &halves);
        let factor = if error > 0.0 { 0.9 * (control.tol / error).sqrt() } else { 2.0 };
        if error <= control.tol {
            *state = halves;
            on_step(state);
            sigma = reached_sigma;
            stats.accepted += 1;
            stats.min_dt = if stats.min_dt == 0.0 { h } else { stats.min_dt.min(h) };
            *dt = (h * factor.clamp(1.0, 2.0)).min(dt_max);
        } else {
            stats.rejected += 1;
            *dt = h * factor.clamp(0.2, 0.9);
        }
    }
    Ok(stats)
}

/// For a run whose step is fixed at `dt` (noise: its kicks are drawn per step, so it cannot be
/// error-controlled): the fastest growing mode of the microbots at `state` if backward Euler at
/// `dt` damps it away (σ₊Δt > 2, MODEL.md §10), `None` if the step resolves it. σ₊ is the
/// quasi-static rate (the beam drag's own snap of a nearly straight compressed beam, at a rate of
/// order 𝓕/η, is the regularisation's: a step longer than η/𝓕 integrates the quasi-static beam).
/// Free space only.
pub fn damped_growth(stepper: &Stepper, state: &State, dt: f64) -> Result<Option<f64>, SimError> {
    let sigma = growth_rate(stepper, state, BeamModel::QuasiStatic)?;
    Ok((sigma * dt > 2.0).then_some(sigma))
}
