//! The noise-free release of a bucklebot from a straight beam (Fig. 2a).
//!
//! Initial state: collar 0 at the origin, the microbots facing each other along x, each tilted by
//! `tilt` towards +y (ψ₀ = tilt, ψ₁ = π − tilt, which selects the up-buckled branch; a perfectly
//! straight start is an unstable equilibrium that never buckles without noise), and the beam's θ
//! linear from tilt to −tilt with the collars at its ends. The run is noise-free; its step is
//! error- and growth-controlled ([`crate::control::advance_controlled`]) with `dt` as the largest
//! step, so any `dt` ends on the arch.

use crate::control::{advance_controlled_with, ControlStats, StepControl};
use crate::error::SimError;
use crate::observables::{beam_shape, bending_angle, center_of_mass, center_velocity, BeamPoint};
use crate::stepper::{Stepper, StepperConfig};
use crate::system::{BodyParams, State, System};
use bucklebot_elastica::{solve_steady, SteadyConfig, SteadyProblem};
use bucklebot_microbot::Pose;
use nalgebra::Vector2;
use serde::Serialize;
use std::f64::consts::PI;

/// Options of [`release`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReleaseOptions {
    /// Initial tilt of each microbot (rad). Default 0.02.
    pub tilt: f64,
    /// Duration in units of ℓ/V_f = T_o/𝓕 (the time a free microbot takes to travel one beam
    /// length). Default 60.
    pub duration: f64,
    /// Largest step, in units of ℓ/V_f. Default 0.02.
    pub dt: f64,
    /// Times (T_o) at which to record a frame (poses and beam shape).
    pub frame_times: Vec<f64>,
    /// Settling criterion: the time to steady state is the first time after which
    /// |ψ − ψ_ss| ≤ `settle` · max(ψ_ss, tilt) for the rest of the run. Default 0.01.
    pub settle: f64,
    /// Stepper settings.
    pub stepper: StepperConfig,
    /// Error and growth control of the step ([`crate::control`]); `None` steps at `dt` (halved
    /// only where Newton fails), which above σ₊Δt ≈ 2 can damp the buckling away and end on the
    /// straight beam. Default on.
    pub control: Option<StepControl>,
}

impl Default for ReleaseOptions {
    fn default() -> Self {
        Self {
            tilt: 0.02,
            duration: 60.0,
            dt: 0.02,
            frame_times: Vec::new(),
            settle: 0.01,
            stepper: StepperConfig::default(),
            control: Some(StepControl::default()),
        }
    }
}

/// A recorded frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    /// Time (T_o).
    pub time: f64,
    /// Body poses.
    pub poses: Vec<Pose>,
    /// Beam centerline (41 points).
    pub beam: Vec<BeamPoint>,
}

/// One sample of the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time (T_o).
    pub time: f64,
    /// Bending angle ψ.
    pub psi: f64,
    /// Center-of-mass speed over the last step divided by 𝓕 (= V/V_f).
    pub v_over_vf: f64,
    /// Center of mass.
    pub com: Vector2<f64>,
}

/// Result of [`release`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReleaseRun {
    /// 𝓕.
    pub force: f64,
    /// λ.
    pub lambda: f64,
    /// ψ at the end of the run.
    pub psi: f64,
    /// V/V_f at the end of the run.
    pub v_over_vf: f64,
    /// The steady ψ of `bucklebot_elastica` at (𝓕, λ).
    pub psi_steady: f64,
    /// The steady V/V_f.
    pub v_over_vf_steady: f64,
    /// Time to steady state (T_o), `None` if not settled within the run.
    pub time_to_steady: Option<f64>,
    /// Every accepted step's sample.
    pub samples: Vec<Sample>,
    /// Frames at the requested times.
    pub frames: Vec<Frame>,
    /// Steps taken.
    pub steps: usize,
    /// What the step control did (zero counts without it).
    pub control: ControlStats,
    /// The state at the end of the run (to continue from it, e.g. with noise).
    pub state: State,
}

/// The initial straight-ish state of the release.
pub fn release_state(stepper: &mut Stepper, tilt: f64) -> Result<State, SimError> {
    let lambda = stepper.system().bodies[0].lambda;
    // Collars at the ends of a beam with θ linear from tilt to −tilt.
    let chord = if tilt.abs() < 1e-12 { 1.0 } else { (tilt.sin() / tilt).abs() };
    let half = 0.5 * lambda;
    let p0 = Pose { position: -half * Vector2::new(tilt.cos(), tilt.sin()), angle: tilt };
    let a1 = PI - tilt;
    let p1 = Pose { position: Vector2::new(chord, 0.0) - half * Vector2::new(a1.cos(), a1.sin()), angle: a1 };
    stepper.initial_state(vec![p0, p1])
}

/// Releases a noise-free bucklebot (𝓕, λ) and runs it to (near) steady state.
pub fn release(force: f64, lambda: f64, options: &ReleaseOptions) -> Result<ReleaseRun, SimError> {
    for (name, value) in [("duration", options.duration), ("dt", options.dt), ("settle", options.settle)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(SimError::InvalidParameter { name, value, reason: "must be finite and > 0" });
        }
    }
    if !(options.tilt.is_finite() && options.tilt.abs() < 0.5) {
        return Err(SimError::InvalidParameter {
            name: "tilt",
            value: options.tilt,
            reason: "must be in (−0.5, 0.5)",
        });
    }
    let steady = solve_steady(&SteadyProblem::new(force, lambda), &SteadyConfig::default())?;
    let system = System::bucklebot(BodyParams::new(force, lambda));
    let mut stepper = Stepper::new(system, options.stepper, None)?;
    let mut state = release_state(&mut stepper, options.tilt)?;
    let unit = 1.0 / force.max(1e-12);
    let t_end = options.duration * unit;
    let dt = options.dt * unit;
    let mut frame_times: Vec<f64> =
        options.frame_times.iter().copied().filter(|t| *t >= 0.0 && *t <= t_end).collect();
    frame_times.sort_by(f64::total_cmp);
    let mut frames = Vec::new();
    let mut samples = vec![sample(&state, force)];
    let mut next_frame = 0;
    let mut control_stats = ControlStats::default();
    let mut step = dt;
    while t_end - state.time > 1e-12 * t_end + 1e-9 * dt {
        while next_frame < frame_times.len()
            && frame_times[next_frame] <= state.time + 1e-12 * t_end + 1e-9 * dt
        {
            frames.push(Frame {
                time: state.time,
                poses: state.poses.clone(),
                beam: beam_shape(&stepper, &state, 0, 41),
            });
            next_frame += 1;
        }
        let target = frame_times.get(next_frame).copied().unwrap_or(t_end).min(t_end).min(state.time + dt);
        match &options.control {
            Some(control) => {
                // Every kept step is a sample (a large dt is a maximum: the steps below it are
                // what resolves the buckling).
                let mut record = |s: &State| samples.push(sample(s, force));
                let stats = advance_controlled_with(
                    &mut stepper,
                    &mut state,
                    target,
                    dt,
                    control,
                    &mut step,
                    &mut record,
                )?;
                control_stats.merge(&stats);
            }
            None => {
                stepper.advance(&mut state, target, dt)?;
                samples.push(sample(&state, force));
            }
        }
    }
    while next_frame < frame_times.len() {
        frames.push(Frame {
            time: state.time,
            poses: state.poses.clone(),
            beam: beam_shape(&stepper, &state, 0, 41),
        });
        next_frame += 1;
    }
    let last = samples[samples.len() - 1];
    let scale = steady.psi.max(options.tilt.abs());
    let settled_from = samples.iter().rposition(|s| (s.psi - steady.psi).abs() > options.settle * scale);
    let time_to_steady = match settled_from {
        None => Some(0.0),
        Some(k) if k + 1 < samples.len() => Some(samples[k + 1].time),
        Some(_) => None,
    };
    Ok(ReleaseRun {
        force,
        lambda,
        psi: last.psi,
        v_over_vf: last.v_over_vf,
        psi_steady: steady.psi,
        v_over_vf_steady: steady.v_over_vf,
        time_to_steady,
        samples,
        frames,
        steps: stepper.steps,
        control: control_stats,
        state,
    })
}

fn sample(state: &State, force: f64) -> Sample {
    Sample {
        time: state.time,
        psi: bending_angle(state),
        v_over_vf: center_velocity(state).norm() / force.max(1e-300),
        com: center_of_mass(state),
    }
}
