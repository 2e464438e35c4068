//! The run driver: the one loop that steps a system, shows every state it reaches to observers
//! (samplers, frame writers, stop conditions), and ends on an [`Outcome`].
//!
//! Every run of the project goes through [`drive`]: the figures' arena runs (maze, paths),
//! the wall and slit encounters, the high-𝓕 ensembles, the disc rooms and the scenario runner.
//! What differs between them is only what they watch and when they stop, so that is what they
//! pass in:
//!
//! * a [`Schedule`]: fixed steps of Δt ([`Schedule::Steps`], taken with [`Stepper::step`] or
//!   [`Stepper::advance`], see [`StepMode`]), or a list of times the state must be seen at
//!   exactly ([`Schedule::Times`], the scenario runner's sample and frame times), reached in
//!   chunks with plain or error-controlled steps;
//! * observers ([`Observer`], any `FnMut(&Sample) -> ControlFlow<B>`), called in the order
//!   given with each [`Sample`]; the first that returns `ControlFlow::Break(b)` ends the run as
//!   [`Outcome::Stopped`]`(b)` (`b` is the caller's own reason: "exited", "returned", "left the
//!   wall", an I/O error…). The observers after it do not see that sample.
//!
//! **Failure policy.** A step is retried by the stepper itself: a noisy step whose Newton solve
//! fails is split by the Brownian bridge of its kicks, a noise-free one is halved, both down to
//! Δt·2⁻²⁰, and far roots and tunnelling are rejected and redone smaller. A step that fails
//! even so ends the run as [`Outcome::Failed`] with the error, the state left at the last
//! accepted step; the caller records it and goes on with its other runs. The statistics of the
//! run's steps are in [`Driven::tally`] (one [`StepTally`] type for every run).
//!
//! # Example
//! ```
//! use bucklebot_sim::driver::{drive, Outcome, Schedule, StepMode};
//! use bucklebot_sim::observables::center_of_mass;
//! use bucklebot_sim::{BodyParams, Stepper, StepperConfig, System};
//! use bucklebot_microbot::Pose;
//! use std::ops::ControlFlow;
//!
//! // A single noisy microbot at 𝓕 = 40, stopped once it is 1 ℓ from where it started.
//! let system = System::single(BodyParams::new(40.0, 0.3));
//! let mut stepper = Stepper::new(system, StepperConfig::default(), Some((7, 0)))?;
//! let mut state = stepper.initial_state(vec![Pose::new(0.0, 0.0, 0.0)])?;
//! let schedule = Schedule::Steps { dt: 1e-3, mode: StepMode::Fixed, max_steps: Some(10_000), until: None };
//! let mut far = |s: &bucklebot_sim::driver::Sample<'_>| {
//!     if center_of_mass(s.state).norm() > 1.0 { ControlFlow::Break(s.state.time) } else { ControlFlow::Continue(()) }
//! };
//! let run = drive(&mut stepper, &mut state, &schedule, &mut [&mut far])?;
//! match run.outcome {
//!     Outcome::Stopped(t) => assert!(t > 0.0 && run.steps < 10_000),
//!     other => panic!("a free microbot at 𝓕 = 40 goes 1 ℓ in 10 T_o: {other:?}"),
//! }
//! # Ok::<(), bucklebot_sim::SimError>(())
//! ```

use crate::control::{advance_controlled, ControlStats, StepControl};
use crate::error::SimError;
use crate::stepper::{StepTally, Stepper};
use crate::system::State;
use std::ops::ControlFlow;

/// How [`Schedule::Steps`] takes one step of Δt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepMode {
    /// [`Stepper::step`]: one backward-Euler step of Δt (with noise, a failed step is split by
    /// the Brownian bridge of its kicks).
    Fixed,
    /// [`Stepper::advance`] to t + Δt: a failed noise-free step is halved and grown back.
    Advance,
    /// `Fixed` if the stepper draws noise, `Advance` if not.
    Auto,
}

/// When the driver steps and when it shows the state to the observers.
#[derive(Debug, Clone, Copy)]
pub enum Schedule<'a> {
    /// Steps of `dt` (T_o). The observers see the initial state (`Sample::step` 0) and the state
    /// after every step. The run ends as [`Outcome::Finished`] after `max_steps` steps, or once
    /// the time reaches `until` (T_o, within a relative 1e-12; checked before each step).
    Steps {
        /// Step (T_o).
        dt: f64,
        /// How a step is taken.
        mode: StepMode,
        /// Largest number of steps.
        max_steps: Option<usize>,
        /// Time (T_o) at which the run ends.
        until: Option<f64>,
    },
    /// Through `times` (ascending, T_o), each reached exactly: the driver advances with steps of
    /// at most `dt` ([`Stepper::advance`], or [`advance_controlled`] with `control`) in chunks
    /// of at most `chunk`, shows the state after every chunk (`Sample::at` = `None`), and at each
    /// time, with the state's clock set to it (`Sample::at` = its index). The run ends as
    /// [`Outcome::Finished`] after the last time.
    Times {
        /// The times to reach (T_o), ascending.
        times: &'a [f64],
        /// Largest step (T_o).
        dt: f64,
        /// Largest advance between two looks at the state (T_o).
        chunk: f64,
        /// Error and growth control of the noise-free steps (`None`: plain steps).
        control: Option<StepControl>,
        /// The controlled step size to start from (T_o; carried from run to run on resume).
        control_step: f64,
    },
}

/// One state as the observers see it.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// The stepper (its statistics, environment and contact chain).
    pub stepper: &'a Stepper,
    /// The state reached.
    pub state: &'a State,
    /// Steps (for [`Schedule::Steps`]) or chunks (for [`Schedule::Times`]) taken by the driver
    /// so far; 0 for the initial state.
    pub step: usize,
    /// For [`Schedule::Times`]: the index of the time the state is at, `None` after a chunk.
    pub at: Option<usize>,
    /// For controlled [`Schedule::Times`] after a chunk: that chunk's [`ControlStats`] and the
    /// step size carried to the next.
    pub control: Option<(ControlStats, f64)>,
}

/// Something that watches a run: a sampler, a frame writer, a stop condition.
pub trait Observer<B> {
    /// Sees one state; `ControlFlow::Break(b)` ends the run as [`Outcome::Stopped`]`(b)`.
    fn observe(&mut self, sample: &Sample<'_>) -> ControlFlow<B>;
}

impl<B, F: FnMut(&Sample<'_>) -> ControlFlow<B>> Observer<B> for F {
    fn observe(&mut self, sample: &Sample<'_>) -> ControlFlow<B> {
        self(sample)
    }
}

/// How a run ended.
#[derive(Debug)]
pub enum Outcome<B> {
    /// An observer stopped it with its reason.
    Stopped(B),
    /// It reached the end of its [`Schedule`].
    Finished,
    /// A step failed even after the stepper's retries; the state is the last accepted one.
    Failed(SimError),
}

impl<B> Outcome<B> {
    /// Whether the run failed.
    pub fn is_failed(&self) -> bool {
        matches!(self, Outcome::Failed(_))
    }
}

/// A driven run.
#[derive(Debug)]
pub struct Driven<B> {
    /// How it ended.
    pub outcome: Outcome<B>,
    /// Steps (or chunks, for [`Schedule::Times`]) the driver completed.
    pub steps: usize,
    /// The stepper's work over its life (one run; `failed_runs` is 1 if the outcome is
    /// [`Outcome::Failed`]).
    pub tally: StepTally,
}

fn invalid(name: &'static str, value: f64, reason: &'static str) -> SimError {
    SimError::InvalidParameter { name, value, reason }
}

fn positive(name: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(name, value, "must be finite and > 0"))
    }
}

impl Schedule<'_> {
    /// Checks the schedule: positive finite steps and chunk, finite ascending times.
    pub fn validate(&self) -> Result<(), SimError> {
        match *self {
            Schedule::Steps { dt, until, .. } => {
                positive("dt", dt)?;
                match until {
                    Some(t) if t.is_nan() => Err(invalid("until", t, "must not be NaN")),
                    _ => Ok(()),
                }
            }
            Schedule::Times { times, dt, chunk, control, .. } => {
                positive("dt", dt)?;
                positive("chunk", chunk)?;
                if let Some(c) = control {
                    c.validate()?;
                }
                if let Some(&t) = times.iter().find(|t| !t.is_finite()) {
                    return Err(invalid("times", t, "must be finite"));
                }
                match times.windows(2).find(|w| w[1] < w[0]) {
                    Some(w) => Err(invalid("times", w[1], "must be ascending")),
                    None => Ok(()),
                }
            }
        }
    }
}

/// Shows `sample` to each observer in turn; the first break wins.
fn show<B>(observers: &mut [&mut dyn Observer<B>], sample: &Sample<'_>) -> ControlFlow<B> {
    for observer in observers.iter_mut() {
        observer.observe(sample)?;
    }
    ControlFlow::Continue(())
}

/// Runs `state` on `stepper` through `schedule`, showing every state it reaches to `observers`
/// (see the module). `Err` only for an invalid schedule; a step that fails ends the run as
/// [`Outcome::Failed`].
pub fn drive<B>(
    stepper: &mut Stepper,
    state: &mut State,
    schedule: &Schedule<'_>,
    observers: &mut [&mut dyn Observer<B>],
) -> Result<Driven<B>, SimError> {
    schedule.validate()?;
    let (outcome, steps) = match *schedule {
        Schedule::Steps { dt, mode, max_steps, until } => {
            run_steps(stepper, state, dt, mode, max_steps, until, observers)
        }
        Schedule::Times { times, dt, chunk, control, control_step } => {
            run_times(stepper, state, times, dt, chunk, control, control_step, observers)
        }
    };
    let tally = StepTally { failed_runs: usize::from(outcome.is_failed()), ..StepTally::of(stepper) };
    Ok(Driven { outcome, steps, tally })
}

fn run_steps<B>(
    stepper: &mut Stepper,
    state: &mut State,
    dt: f64,
    mode: StepMode,
    max_steps: Option<usize>,
    until: Option<f64>,
    observers: &mut [&mut dyn Observer<B>],
) -> (Outcome<B>, usize) {
    let fixed = match mode {
        StepMode::Fixed => true,
        StepMode::Advance => false,
        StepMode::Auto => stepper.has_noise(),
    };
    let mut k = 0usize;
    let sample = Sample { stepper, state, step: 0, at: None, control: None };
    if let ControlFlow::Break(b) = show(observers, &sample) {
        return (Outcome::Stopped(b), 0);
    }
    loop {
        if max_steps.is_some_and(|n| k >= n) || until.is_some_and(|t| state.time >= t * (1.0 - 1e-12)) {
            return (Outcome::Finished, k);
        }
        let result = if fixed {
            stepper.step(state, dt).map(|_| ())
        } else {
            let t_end = state.time + dt;
            stepper.advance(state, t_end, dt)
        };
        if let Err(e) = result {
            return (Outcome::Failed(e), k);
        }
        k += 1;
        let sample = Sample { stepper, state, step: k, at: None, control: None };
        if let ControlFlow::Break(b) = show(observers, &sample) {
            return (Outcome::Stopped(b), k);
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn run_times<B>(
    stepper: &mut Stepper,
    state: &mut State,
    times: &[f64],
    dt: f64,
    chunk: f64,
    control: Option<StepControl>,
    mut control_step: f64,
    observers: &mut [&mut dyn Observer<B>],
) -> (Outcome<B>, usize) {
    let mut chunks = 0usize;
    for (i, &target) in times.iter().enumerate() {
        while state.time < target - 1e-12 * target.abs() {
            let to = (state.time + chunk).min(target);
            let result = match &control {
                Some(c) => advance_controlled(stepper, state, to, dt, c, &mut control_step).map(Some),
                None => stepper.advance(state, to, dt).map(|()| None),
            };
            let stats = match result {
                Ok(stats) => stats,
                Err(e) => return (Outcome::Failed(e), chunks),
            };
            chunks += 1;
            let control = stats.map(|s| (s, control_step));
            let sample = Sample { stepper, state, step: chunks, at: None, control };
            if let ControlFlow::Break(b) = show(observers, &sample) {
                return (Outcome::Stopped(b), chunks);
            }
        }
        // The stepper stops within 1e-12 (relative) of the target: label the state with it.
        state.time = target;
        let sample = Sample { stepper, state, step: chunks, at: Some(i), control: None };
        if let ControlFlow::Break(b) = show(observers, &sample) {
            return (Outcome::Stopped(b), chunks);
        }
    }
    (Outcome::Finished, chunks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::{BodyParams, System};
    use crate::StepperConfig;
    use bucklebot_microbot::Pose;
    use proptest::prelude::*;

    fn single(noise: bool) -> (Stepper, State) {
        let system = System::single(BodyParams::new(40.0, 0.3));
        let mut stepper = Stepper::new(system, StepperConfig::default(), noise.then_some((3, 1))).unwrap();
        let state = stepper.initial_state(vec![Pose::new(0.0, 0.0, 0.0)]).unwrap();
        (stepper, state)
    }

    #[test]
    fn bad_schedules_are_errors_that_name_the_value() {
        let (mut stepper, mut state) = single(false);
        let bad = [
            Schedule::Steps { dt: 0.0, mode: StepMode::Fixed, max_steps: None, until: Some(1.0) },
            Schedule::Steps { dt: 1e-3, mode: StepMode::Fixed, max_steps: None, until: Some(f64::NAN) },
            Schedule::Times {
                times: &[0.0, 1.0],
                dt: f64::NAN,
                chunk: 1.0,
                control: None,
                control_step: 0.0,
            },
            Schedule::Times { times: &[1.0, 0.5], dt: 1e-3, chunk: 1.0, control: None, control_step: 0.0 },
            Schedule::Times {
                times: &[0.0, f64::INFINITY],
                dt: 1e-3,
                chunk: 1.0,
                control: None,
                control_step: 0.0,
            },
        ];
        for (schedule, name) in bad.iter().zip(["dt", "until", "dt", "times", "times"]) {
            let mut never = |_: &Sample<'_>| ControlFlow::<()>::Continue(());
            match drive(&mut stepper, &mut state, schedule, &mut [&mut never]) {
                Err(SimError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{schedule:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn a_failed_step_ends_the_run_as_failed_with_the_last_accepted_state() {
        let (mut stepper, mut state) = single(false);
        let schedule = Schedule::Steps { dt: 1e-3, mode: StepMode::Fixed, max_steps: Some(10), until: None };
        let mut seen = Vec::new();
        let mut poison = |s: &Sample<'_>| {
            seen.push(s.step);
            ControlFlow::<()>::Continue(())
        };
        state.poses[0].position.x = f64::NAN;
        let run = drive(&mut stepper, &mut state, &schedule, &mut [&mut poison]).unwrap();
        assert!(run.outcome.is_failed(), "{:?}", run.outcome);
        assert_eq!((run.steps, run.tally.failed_runs, seen), (0, 1, vec![0]));
    }

    /// A step whose Newton solve cannot converge (one iteration allowed, a bucklebot released
    /// from a tilted straight beam with a long step): the stepper's retries fail too, the run
    /// ends as `Failed` with a Newton error, and the state is the last accepted one (here the
    /// start, untouched).
    #[test]
    fn a_step_newton_cannot_solve_ends_the_run_as_failed_at_the_last_accepted_state() {
        let config = StepperConfig { max_iter: 1, ..StepperConfig::default() };
        let mut stepper = Stepper::new(System::bucklebot(BodyParams::new(40.0, 0.3)), config, None).unwrap();
        let mut state = crate::release::release_state(&mut stepper, 0.3).unwrap();
        let start = state.clone();
        let schedule = Schedule::Steps { dt: 0.05, mode: StepMode::Fixed, max_steps: Some(10), until: None };
        let run = drive::<()>(&mut stepper, &mut state, &schedule, &mut []).unwrap();
        let Outcome::Failed(error) = &run.outcome else { panic!("{:?}", run.outcome) };
        assert!(!matches!(error, SimError::InvalidParameter { .. }), "{error}");
        assert_eq!((run.steps, run.tally.failed_runs), (0, 1));
        assert_eq!(state, start);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// Fixed steps: every observer sees step 0, 1, …, n once and in order, an observer that
        /// breaks at step `stop` ends the run there (the ones after it never see that step),
        /// and the clock advances by Δt per step.
        #[test]
        fn steps_are_seen_once_in_order(n in 1usize..40, stop in 0usize..60, noise in any::<bool>(), auto in any::<bool>()) {
            let (mut stepper, mut state) = single(noise);
            let mode = if auto { StepMode::Auto } else { StepMode::Fixed };
            let dt = 2e-3;
            let schedule = Schedule::Steps { dt, mode, max_steps: Some(n), until: None };
            let (mut first, mut second) = (Vec::new(), Vec::new());
            let mut a = |s: &Sample<'_>| {
                first.push((s.step, s.state.time));
                if s.step == stop { ControlFlow::Break(s.step) } else { ControlFlow::Continue(()) }
            };
            let mut b = |s: &Sample<'_>| {
                second.push(s.step);
                ControlFlow::Continue(())
            };
            let run = drive(&mut stepper, &mut state, &schedule, &mut [&mut a, &mut b]).unwrap();
            let last = stop.min(n);
            prop_assert_eq!(first.iter().map(|p| p.0).collect::<Vec<_>>(), (0..=last).collect::<Vec<_>>());
            let expected: Vec<usize> = if stop <= n { (0..stop).collect() } else { (0..=n).collect() };
            prop_assert_eq!(second, expected);
            for &(k, t) in &first {
                prop_assert!((t - k as f64 * dt).abs() < 1e-12, "step {} at t = {}", k, t);
            }
            match run.outcome {
                Outcome::Stopped(k) => prop_assert!(k == stop && stop <= n),
                Outcome::Finished => prop_assert!(stop > n),
                Outcome::Failed(e) => prop_assert!(false, "{}", e),
            }
            prop_assert_eq!(run.steps, last);
        }

        /// Times: each time is seen exactly once, in order, with the state's clock equal to it,
        /// and the chunks between never pass the next time nor exceed the chunk length.
        #[test]
        fn times_are_reached_exactly(gaps in proptest::collection::vec(0.0f64..0.05, 1..8), chunk in 0.003f64..0.03) {
            let (mut stepper, mut state) = single(true);
            let mut times = Vec::new();
            let mut t = 0.0;
            for g in gaps {
                t += g;
                times.push(t);
            }
            let schedule = Schedule::Times { times: &times, dt: 1e-3, chunk, control: None, control_step: 0.0 };
            let mut seen = Vec::new();
            let mut last = 0.0f64;
            let mut ok = true;
            let mut watch = |s: &Sample<'_>| {
                let next = seen.len();
                match s.at {
                    Some(i) => {
                        ok &= i == next && s.state.time.to_bits() == times[i].to_bits();
                        seen.push(i);
                    }
                    None => ok &= s.state.time <= times[next] * (1.0 + 1e-12) && s.state.time - last <= chunk * (1.0 + 1e-9) + 1e-12,
                }
                last = s.state.time;
                ControlFlow::<()>::Continue(())
            };
            let run = drive(&mut stepper, &mut state, &schedule, &mut [&mut watch]).unwrap();
            prop_assert!(matches!(run.outcome, Outcome::Finished));
            prop_assert!(ok);
            prop_assert_eq!(seen, (0..times.len()).collect::<Vec<_>>());
        }
    }
}
