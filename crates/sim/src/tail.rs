//! The single tail (MODEL.md §7, SI Section G): a beam clamped at the origin along +x, one
//! microbot at s = 1 in the terminal-end collar. ψ = π is the straight beam with the microbot
//! pushing toward the clamp (a follower load).
//!
//! * Initial shape for ψ(0) = α (the paper does not give one): the circular arc
//!   θ(s) = (α − π) s, the shape of the beam under a pure end moment with that tip angle; the
//!   microbot sits with its collar at the arc's tip.
//! * [`time_to_pi`]: the time for ψ to go from α to π (first crossing of |ψ − π| < `tolerance`,
//!   ψ unwrapped from its start), Fig. 3b's model lines.
//! * [`stability`]: from the straight state perturbed by ε, the amplitude of |ψ − π| at the end of
//!   the run relative to ε and the oscillation period from its zero crossings; [`critical_force`]
//!   bisects the onset of self-oscillation (growth > 1 within the run's duration, so the bracket
//!   is resolved only as finely as the duration lets a slowly growing mode show).
//! * [`critical_force`]: the onset from the eigenvalues of the linearised tail (the Hopf point,
//!   [`crate::stability::tail_onset`]); [`critical_force_by_simulation`] is the bisection on
//!   simulated growth, biased high at small λ by backward Euler's damping.

use crate::error::SimError;
use crate::stepper::{Stepper, StepperConfig};
use crate::system::{BodyParams, State, System};
use bucklebot_microbot::Pose;
use nalgebra::Vector2;
use serde::Serialize;
use std::f64::consts::PI;

/// Options of the tail runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TailOptions {
    /// Largest step in units of ℓ/V_f = T_o/𝓕. Default 0.01.
    pub dt: f64,
    /// Longest run in units of ℓ/V_f. Default 200.
    pub duration: f64,
    /// Stepper settings.
    pub stepper: StepperConfig,
}

impl Default for TailOptions {
    fn default() -> Self {
        Self { dt: 0.01, duration: 200.0, stepper: StepperConfig::default() }
    }
}

/// The tail's initial state with tip angle ψ = `alpha` on the circular arc θ = (α − π)s.
pub fn initial_state(stepper: &mut Stepper, alpha: f64) -> Result<State, SimError> {
    let lambda = stepper.system().bodies[0].lambda;
    let kappa = alpha - PI;
    let tip = if kappa.abs() < 1e-12 {
        Vector2::new(1.0, 0.0)
    } else {
        Vector2::new(kappa.sin() / kappa, (1.0 - kappa.cos()) / kappa)
    };
    let pose = Pose { position: tip - 0.5 * lambda * Vector2::new(alpha.cos(), alpha.sin()), angle: alpha };
    let mut state = stepper.initial_state(vec![pose])?;
    let nodes = stepper.nodes().to_vec();
    state.beams[0].theta = nodes.iter().map(|s| kappa * s).collect();
    Ok(state)
}

fn stepper_for(force: f64, lambda: f64, options: &TailOptions) -> Result<Stepper, SimError> {
    Stepper::new(System::tail(BodyParams::new(force, lambda)), options.stepper, None)
}

/// The time (T_o) for ψ to go from α to π, or `None` if it does not within the run.
pub fn time_to_pi(
    force: f64,
    lambda: f64,
    alpha: f64,
    tolerance: f64,
    options: &TailOptions,
) -> Result<Option<f64>, SimError> {
    let mut stepper = stepper_for(force, lambda, options)?;
    let mut state = initial_state(&mut stepper, alpha)?;
    let unit = 1.0 / force.max(1e-12);
    let (dt, t_end) = (options.dt * unit, options.duration * unit);
    let mut last = state.poses[0].angle - PI;
    while state.time < t_end {
        let target = state.time + dt;
        stepper.advance(&mut state, target, dt)?;
        let gap = state.poses[0].angle - PI;
        if gap.abs() < tolerance || gap.signum() != last.signum() {
            // Linear interpolation of the crossing inside the last step.
            let frac = if (gap - last).abs() > 0.0 { last / (last - gap) } else { 1.0 };
            return Ok(Some(state.time - dt * (1.0 - frac.clamp(0.0, 1.0))));
        }
        last = gap;
    }
    Ok(None)
}

/// The outcome of a stability run from the perturbed straight state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stability {
    /// 𝓕.
    pub force: f64,
    /// max |ψ − π| over the last quarter of the run divided by the initial perturbation ε:
    /// ≪ 1 when the straight tail is stable, ≫ 1 on a self-oscillation (limit cycle).
    pub growth: f64,
    /// Mean period of ψ − π between upward zero crossings (T_o), if at least two were seen.
    pub period: Option<f64>,
    /// Peak |ψ − π| over the run.
    pub amplitude: f64,
}

/// Runs the straight tail perturbed by ψ = π + `epsilon` for `options.duration`.
pub fn stability(
    force: f64,
    lambda: f64,
    epsilon: f64,
    options: &TailOptions,
) -> Result<Stability, SimError> {
    let mut stepper = stepper_for(force, lambda, options)?;
    let mut state = initial_state(&mut stepper, PI + epsilon)?;
    let unit = 1.0 / force.max(1e-12);
    let (dt, t_end) = (options.dt * unit, options.duration * unit);
    let mut series = vec![(0.0, epsilon)];
    while state.time < t_end {
        let target = state.time + dt;
        stepper.advance(&mut state, target, dt)?;
        series.push((state.time, state.poses[0].angle - PI));
    }
    let quarter = series.len() / 4;
    let peak = |part: &[(f64, f64)]| part.iter().fold(0.0f64, |a, p| a.max(p.1.abs()));
    let growth = peak(&series[series.len() - quarter..]) / epsilon.abs().max(1e-300);
    let crossings: Vec<f64> = series
        .windows(2)
        .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * (-w[0].1) / (w[1].1 - w[0].1))
        .collect();
    let period = if crossings.len() >= 2 {
        Some((crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64)
    } else {
        None
    };
    Ok(Stability { force, growth, period, amplitude: peak(&series) })
}

/// The onset of the tail's self-oscillation: the Hopf point of the straight tail from the
/// eigenvalues of its linearised dynamics with the paper's quasi-static beam
/// ([`crate::stability::tail_onset`], to a relative 1e-12; it agrees with the closed form of
/// `bucklebot_analytic::tail::hopf` to ~1e-11 at the default degree 14).
pub fn critical_force(lambda: f64, options: &TailOptions) -> Result<f64, SimError> {
    Ok(crate::stability::tail_onset(lambda, options.stepper, crate::stability::BeamModel::QuasiStatic)?
        .critical_force)
}

/// Bisects the force in `[low, high]` where the simulated straight tail starts to self-oscillate
/// (growth > 1 within `options.duration`), to a relative width `rel_tol`. Errors if the bracket
/// does not straddle it. Biased high where the oscillation is fast (small λ): backward Euler
/// damps a mode growing at σ ± iω unless ωΔt ≪ 1, so the run sees decay where the linear system
/// grows (at λ = 0.05 this gives 113.5 against the eigenvalues' 19.21). Kept as the
/// simulation-side check of [`critical_force`].
pub fn critical_force_by_simulation(
    lambda: f64,
    low: f64,
    high: f64,
    rel_tol: f64,
    options: &TailOptions,
) -> Result<f64, SimError> {
    let grows = |f: f64| stability(f, lambda, 1e-3, options).map(|s| s.growth > 1.0);
    let (mut lo, mut hi) = (low, high);
    if grows(lo)? || !grows(hi)? {
        return Err(SimError::InvalidParameter {
            name: "bracket",
            value: lo,
            reason: "the straight tail must be stable at `low` and oscillate at `high`",
        });
    }
    while (hi - lo) > rel_tol * hi {
        let mid = 0.5 * (lo + hi);
        if grows(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}
