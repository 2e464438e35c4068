//! Free-space ensembles of noisy runs (Fig. 2d): a single microbot, or a bucklebot on a physical
//! beam started from its noise-free steady arch, given a noisy burn-in and then sampled; and the
//! observables of an ensemble beyond its MSD (heading correlation, turn rate, the exponent over a
//! window, reorientation times).
//!
//! **Noise (MODEL.md section 8).** Each microbot is an active Brownian particle: a random torque
//! that gives a *free* microbot rotational diffusion D_r = 1/τ with τ = 1.3 s, the paper's
//! reorientation time (`MicrobotSpec::paper`), no bias, no translational noise. On a bucklebot
//! each microbot draws from its own stream `(seed, run, body)` and the beam resists its rotation.
//!
//! **Runs.** The single microbot is `bucklebot_microbot::abp::simulate_free` in SI (overdamped,
//! exact angle increments). A bucklebot is `bucklebot_sim::System::bucklebot` with
//! `BodyParams::from_groups`, stepped by the run driver at a fixed physical step (a step whose
//! Newton solve fails is split by the Brownian bridge of its kicks inside `Stepper::step`; such
//! steps are counted as `fallbacks`). Each run has its own stream, so an ensemble's result does not
//! depend on how its runs are spread over threads.
//!
//! **Unequal microbots and stronger noise** ([`Microbots`]). Fig. 2d's bucklebots are two
//! identical paper microbots. An ensemble may instead give each run's two microbots forces drawn
//! from a spread (the paper states F = 20 ± 3 mN and V_f = 154 ± 15 mm/s across its microbots;
//! with one drag coefficient a microbot's free speed is proportional to its force, so one factor
//! sets both), and may scale the microbots' rotational diffusion. The factors of run r come
//! from their own stream `(seed, r, SPREAD_STREAM + body)`, apart from the noise streams, so a
//! run's noise is the same with or without a spread.

use crate::error::{ExperimentError, Result};
use crate::paper::PhysicalBeam;
use bucklebot_elastica::{solve_steady, SteadyConfig, SteadyProblem};
use bucklebot_microbot::abp::simulate_free;
use bucklebot_microbot::noise::NoiseStream;
use bucklebot_microbot::observables::long_time_exponent;
use bucklebot_microbot::{MicrobotSpec, Pose};
use bucklebot_sim::driver::{drive, Outcome, Sample, Schedule, StepMode};
use bucklebot_sim::observables::{bending_angle, center_of_mass, orientation, wrap_angle};
use bucklebot_sim::release::release_state;
use bucklebot_sim::{BodyParams, State, Stepper, StepperConfig, System};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// The first stream id of the force factors (microbot b of run r draws from
/// `(seed, r, SPREAD_STREAM + b)`; the noise streams use ids 0 and 1).
pub const SPREAD_STREAM: u64 = 1 << 32;
/// A force factor is 1 + spread · z with the normal deviate z cut to ±[`SPREAD_CUT`] (so that no
/// factor is negative for spreads up to 1/3).
pub const SPREAD_CUT: f64 = 3.0;

/// How an ensemble's bucklebots depart from two identical paper microbots.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Microbots {
    /// Relative standard deviation of each microbot's propulsive force (and free speed) across
    /// runs: microbot b of a run pushes with 𝓕 (1 + spread · z_b), z_b a standard normal deviate
    /// cut to ±[`SPREAD_CUT`]. 0: identical microbots.
    pub force_spread: f64,
    /// Factor on each microbot's rotational diffusion D_r (1: the free microbot's calibrated
    /// value, D_r = 1/τ).
    pub noise_factor: f64,
    /// Each microbot's rotational drag over the paper's thin rod's (`BodyParams::rot_drag`; 1:
    /// the paper's Γ = γL²/12). A free microbot keeps its D_r, so the random torque grows as its
    /// square.
    pub rot_drag: f64,
}

impl Microbots {
    /// Two identical microbots with the calibrated noise (Fig. 2d).
    pub const IDENTICAL: Self = Self { force_spread: 0.0, noise_factor: 1.0, rot_drag: 1.0 };

    /// The force factors of run `run` of an ensemble seeded `seed`, one per microbot (all 1
    /// without a spread).
    pub fn force_factors(&self, seed: u64, run: usize, bodies: usize) -> Vec<f64> {
        (0..bodies)
            .map(|b| {
                if self.force_spread == 0.0 {
                    return 1.0;
                }
                let mut stream = NoiseStream::new(seed, run as u64, SPREAD_STREAM + b as u64);
                let z = stream.standard_normal().clamp(-SPREAD_CUT, SPREAD_CUT);
                1.0 + self.force_spread * z
            })
            .collect()
    }

    fn validate(&self) -> Result<()> {
        if !(self.force_spread.is_finite() && (0.0..=1.0 / SPREAD_CUT).contains(&self.force_spread)) {
            return Err(ExperimentError::InvalidSetting {
                name: "force_spread",
                value: self.force_spread,
                reason: "must be in [0, 1/3] (a factor 1 + spread · z with |z| <= 3 stays >= 0)",
            });
        }
        if !(self.noise_factor.is_finite() && self.noise_factor >= 0.0) {
            return Err(ExperimentError::InvalidSetting {
                name: "noise_factor",
                value: self.noise_factor,
                reason: "must be finite and >= 0",
            });
        }
        if !(self.rot_drag.is_finite() && self.rot_drag > 0.0) {
            return Err(ExperimentError::InvalidSetting {
                name: "rot_drag",
                value: self.rot_drag,
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }
}

/// Tilt of the noise-free release that gives the initial steady arch (rad).
pub const RELEASE_TILT: f64 = 0.05;
/// Alignment |e₀ + e₁|/2 below which a sample counts as "not an arch".
pub const LOW_ALIGNMENT: f64 = 0.5;
/// Clamp angle from the chord (rad) beyond which an S-shape is counted.
pub const S_SHAPE_ANGLE: f64 = 0.2;

/// How the runs of an ensemble are stepped and sampled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sampling {
    /// Time step, s.
    pub dt_s: f64,
    /// A sample every this many steps.
    pub sample_every: usize,
    /// Noisy burn-in before recording, s (bucklebots only).
    pub burn_in_s: f64,
}

impl Sampling {
    /// The time between two samples, s.
    pub fn sample_s(&self) -> f64 {
        self.dt_s * self.sample_every as f64
    }
}

/// What is simulated.
#[derive(Debug, Clone)]
pub enum Kind {
    /// A free microbot (SI).
    Single,
    /// A bucklebot on a physical beam, from its noise-free steady state.
    Bucklebot {
        /// The physical beam (its groups give 𝓕, λ, T_o).
        beam: PhysicalBeam,
        /// The noise-free steady state the runs start from ([`steady_state`]).
        steady: Box<State>,
        /// Its ψ (the steady solver's).
        psi_steady: f64,
        /// Its V/V_f.
        v_over_vf_steady: f64,
    },
}

/// An ensemble of independent noisy runs.
#[derive(Debug, Clone)]
pub struct Ensemble {
    /// Its name in the figure's files (e.g. "bucklebot 𝓕 = 40").
    pub label: String,
    /// Its role in the figure (e.g. "main", "inset").
    pub role: &'static str,
    /// What is simulated.
    pub kind: Kind,
    /// Number of independent runs.
    pub runs: usize,
    /// Length of each recorded trajectory, s (after the burn-in).
    pub duration_s: f64,
    /// Noise seed (run r of body b draws from the stream `(seed, r, b)`).
    pub seed: u64,
    /// The bucklebots' microbots ([`Microbots::IDENTICAL`] in Fig. 2d; the single microbot
    /// accepts only that).
    pub microbots: Microbots,
}

impl Ensemble {
    /// 𝓕 of a bucklebot ensemble, `None` for the single microbot.
    pub fn force(&self) -> Option<f64> {
        match &self.kind {
            Kind::Single => None,
            Kind::Bucklebot { beam, .. } => Some(beam.groups.force),
        }
    }
}

/// One recorded run.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Trajectory {
    /// Centre of mass, mm.
    pub positions_mm: Vec<Vector2<f64>>,
    /// Heading φ of the structure (rad).
    pub headings: Vec<f64>,
    /// Samples with |e₀ + e₁|/2 < [`LOW_ALIGNMENT`].
    pub low_alignment: usize,
    /// Of those, the samples with an S-shaped beam (both clamp angles on the same side of the
    /// chord by more than [`S_SHAPE_ANGLE`]; the arch has them on opposite sides).
    pub s_shape: usize,
    /// Steps whose Newton solve failed and that `Stepper::step` split by the Brownian bridge.
    pub fallbacks: usize,
    /// Steps taken (burn-in included).
    pub steps: usize,
    /// Each microbot's force over the ensemble's 𝓕 ([`Microbots::force_factors`]; empty for the
    /// single microbot).
    #[serde(default)]
    pub force_factors: Vec<f64>,
}

/// Lags (in samples of `sample_s` seconds) log-spaced over `range` seconds, `count` before
/// rounding, unique, from 1 to at most `max_lag` (Fig. 2d's MSD lags).
pub fn lags_in_samples(range: (f64, f64), count: usize, sample_s: f64, max_lag: usize) -> Vec<usize> {
    let mut lags: Vec<usize> = bucklebot_elastica::continuation::log_space(range.0, range.1, count)
        .into_iter()
        .map(|t| ((t / sample_s).round() as usize).clamp(1, max_lag.max(1)))
        .collect();
    lags.dedup();
    lags
}

/// The noise-free steady state of a bucklebot (𝓕, λ): a release from a small tilt, run for 40
/// ℓ/V_f; checked against the steady solver's first mode.
pub fn steady_state(force: f64, lambda: f64) -> Result<(State, f64, f64)> {
    let steady = solve_steady(&SteadyProblem::new(force, lambda), &SteadyConfig::default())?;
    let mut stepper =
        Stepper::new(System::bucklebot(BodyParams::new(force, lambda)), StepperConfig::default(), None)?;
    let mut state = release_state(&mut stepper, RELEASE_TILT)?;
    stepper.advance(&mut state, 40.0 / force, 0.02 / force)?;
    let psi = bending_angle(&state);
    if (psi - steady.psi).abs() > 1e-3 {
        return Err(ExperimentError::NotSteady { force, lambda, psi, psi_steady: steady.psi });
    }
    state.time = 0.0;
    Ok((state, steady.psi, steady.v_over_vf))
}

/// Runs run `run` of `ensemble` (noise streams `(ensemble.seed, run, body)`), sampled as `plan` says.
pub fn simulate(ensemble: &Ensemble, run: usize, plan: &Sampling, bot: &MicrobotSpec) -> Result<Trajectory> {
    let samples = (ensemble.duration_s / plan.sample_s()).round() as usize;
    let steps = samples * plan.sample_every;
    match &ensemble.kind {
        Kind::Single => {
            if ensemble.microbots != Microbots::IDENTICAL {
                return Err(ExperimentError::InvalidSetting {
                    name: "microbots",
                    value: ensemble.microbots.force_spread,
                    reason:
                        "a spread or a noise factor applies to bucklebot ensembles, not the single microbot",
                });
            }
            let mut noise = NoiseStream::new(ensemble.seed, run as u64, 0);
            let path = simulate_free(
                Pose::new(0.0, 0.0, 0.0),
                &bot.abp_params(),
                plan.dt_s,
                steps,
                plan.sample_every,
                &mut noise,
            )?;
            Ok(Trajectory {
                positions_mm: path.iter().map(|(_, p)| p.position * 1e3).collect(),
                headings: path.iter().map(|(_, p)| p.angle).collect(),
                low_alignment: 0,
                s_shape: 0,
                fallbacks: 0,
                steps,
                force_factors: Vec::new(),
            })
        }
        Kind::Bucklebot { beam, steady, .. } => {
            let g = &beam.groups;
            let config = StepperConfig::default();
            let bots = &ensemble.microbots;
            bots.validate()?;
            let mut body = BodyParams::from_groups(g);
            body.rot_diffusion *= bots.noise_factor;
            body.rot_drag = bots.rot_drag;
            let mut unequal = System::bucklebot(body);
            let factors = bots.force_factors(ensemble.seed, run, unequal.bodies.len());
            for (b, f) in unequal.bodies.iter_mut().zip(&factors) {
                b.force *= f;
            }
            let mut stepper = Stepper::new(unequal, config, Some((ensemble.seed, run as u64)))?;
            let mut state = (**steady).clone();
            let dt = plan.dt_s / g.t_overdamped_s;
            let l_mm = beam.length_m * 1e3;
            let burn_in = (plan.burn_in_s / plan.dt_s).round() as usize;
            let mut out = Trajectory::default();
            let fixed = |count: usize| Schedule::Steps {
                dt,
                mode: StepMode::Fixed,
                max_steps: Some(count),
                until: None,
            };
            let burn = drive::<()>(&mut stepper, &mut state, &fixed(burn_in), &mut [])?;
            if let Outcome::Failed(e) = burn.outcome {
                return Err(e.into());
            }
            let system = System::bucklebot(body);
            let record = |state: &State, out: &mut Trajectory| {
                out.positions_mm.push(center_of_mass(state) * l_mm);
                out.headings.push(orientation(state));
                let e = state.poses[0].heading() + state.poses[1].heading();
                if 0.5 * e.norm() < LOW_ALIGNMENT {
                    out.low_alignment += 1;
                    let chord = system.collar(1, &state.poses[1]) - system.collar(0, &state.poses[0]);
                    let phi = chord.y.atan2(chord.x);
                    let theta = &state.beams[0].theta;
                    let d0 = wrap_angle(theta[0] - phi);
                    let d1 = wrap_angle(theta[theta.len() - 1] - phi);
                    if d0 * d1 > 0.0 && d0.abs().min(d1.abs()) > S_SHAPE_ANGLE {
                        out.s_shape += 1;
                    }
                }
            };
            let mut sampler = |seen: &Sample<'_>| {
                if seen.step % plan.sample_every == 0 {
                    record(seen.state, &mut out);
                }
                ControlFlow::<()>::Continue(())
            };
            let run = drive(&mut stepper, &mut state, &fixed(steps), &mut [&mut sampler])?;
            if let Outcome::Failed(e) = run.outcome {
                return Err(e.into());
            }
            out.steps = burn_in + steps;
            out.fallbacks = stepper.bridged_steps();
            out.force_factors = factors;
            Ok(out)
        }
    }
}

/// Mean |φ(t + window) − φ(t)| / window over all runs and start times, φ unwrapped (rad/s).
pub fn mean_abs_turn_rate(trajectories: &[Trajectory], sample_s: f64, window_s: f64) -> f64 {
    let lag = ((window_s / sample_s).round() as usize).max(1);
    let (mut sum, mut count) = (0.0, 0usize);
    for traj in trajectories {
        let mut unwrapped = Vec::with_capacity(traj.headings.len());
        let mut acc = traj.headings.first().copied().unwrap_or(0.0);
        for (k, h) in traj.headings.iter().enumerate() {
            if k > 0 {
                acc += wrap_angle(h - traj.headings[k - 1]);
            }
            unwrapped.push(acc);
        }
        for w in unwrapped.windows(lag + 1) {
            sum += (w[lag] - w[0]).abs() / (lag as f64 * sample_s);
            count += 1;
        }
    }
    if count == 0 {
        f64::NAN
    } else {
        sum / count as f64
    }
}

/// ⟨cos(φ(i + lag) − φ(i))⟩ over all runs and starting samples.
pub fn heading_correlation(trajectories: &[Trajectory], lag: usize) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for traj in trajectories {
        let h = &traj.headings;
        if h.len() > lag {
            sum += h.iter().zip(&h[lag..]).map(|(a, b)| (b - a).cos()).sum::<f64>();
            count += h.len() - lag;
        }
    }
    if count == 0 {
        f64::NAN
    } else {
        sum / count as f64
    }
}

/// Least-squares slope of ln MSD against ln t over `window` (both ends included).
pub fn window_exponent(t: &[f64], m: &[f64], window: (f64, f64)) -> f64 {
    let keep: Vec<usize> = (0..t.len()).filter(|&i| t[i] <= window.1 * (1.0 + 1e-9)).collect();
    let tt: Vec<f64> = keep.iter().map(|&i| t[i]).collect();
    let mm: Vec<f64> = keep.iter().map(|&i| m[i]).collect();
    long_time_exponent(&tt, &mm, window.0 * (1.0 - 1e-9)).unwrap_or(f64::NAN)
}

/// The first lag at which the correlation drops below 1/e (log-linear interpolation).
pub fn one_over_e_time(t: &[f64], c: &[f64]) -> Option<f64> {
    let target = (-1.0f64).exp();
    for i in 1..t.len() {
        if c[i] < target && c[i - 1] >= target {
            let (a, b) = (c[i - 1].max(1e-12).ln(), c[i].max(1e-12).ln());
            let f = (target.ln() - a) / (b - a);
            return Some(t[i - 1] + f * (t[i] - t[i - 1]));
        }
    }
    None
}

/// τ from a one-parameter fit C(t) = e^{−t/τ} (least squares of ln C through the origin) over the
/// lags where C > 0.05.
pub fn reorientation_fit(t: &[f64], c: &[f64]) -> f64 {
    let (mut stt, mut stl) = (0.0, 0.0);
    for (&ti, &ci) in t.iter().zip(c) {
        if ci > 0.05 && ci.is_finite() {
            stt += ti * ti;
            stl += ti * ci.min(1.0).ln();
        }
    }
    if stl < 0.0 {
        -stt / stl
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lags_are_unique_and_bounded() {
        let lags = lags_in_samples((0.05, 60.0), 32, 0.01, 8000);
        assert_eq!(lags[0], 5);
        assert_eq!(lags.last().copied(), Some(6000));
        assert!(lags.windows(2).all(|w| w[0] < w[1]));
        assert!(lags_in_samples((0.05, 60.0), 32, 0.01, 100).iter().all(|&l| l <= 100));
    }

    #[test]
    fn force_factors_have_the_spread_asked_for_and_bad_settings_are_named() {
        assert_eq!(Microbots::IDENTICAL.force_factors(7, 3, 2), vec![1.0, 1.0]);
        let bots = Microbots { force_spread: 0.15, ..Microbots::IDENTICAL };
        let once = bots.force_factors(7, 3, 2);
        assert_eq!(once, bots.force_factors(7, 3, 2), "seeded");
        assert!((once[0] - once[1]).abs() > 1e-6, "each microbot its own factor: {once:?}");
        assert_ne!(once, bots.force_factors(7, 4, 2), "each run its own factors");
        // 8000 factors: mean 1 and standard deviation 0.15 within a few standard errors.
        let all: Vec<f64> = (0..4000).flat_map(|r| bots.force_factors(7, r, 2)).collect();
        let mean = all.iter().sum::<f64>() / all.len() as f64;
        let sd = (all.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / (all.len() - 1) as f64).sqrt();
        assert!((mean - 1.0).abs() < 0.01, "mean {mean}");
        assert!((sd / 0.15 - 1.0).abs() < 0.05, "sd {sd}");
        assert!(all.iter().all(|f| (1.0 - 0.15 * SPREAD_CUT..=1.0 + 0.15 * SPREAD_CUT).contains(f)));
        for (bad, name) in [
            (Microbots { force_spread: 0.5, ..Microbots::IDENTICAL }, "force_spread"),
            (Microbots { force_spread: f64::NAN, ..Microbots::IDENTICAL }, "force_spread"),
            (Microbots { force_spread: 0.1, noise_factor: -1.0, rot_drag: 1.0 }, "noise_factor"),
            (Microbots { rot_drag: 0.0, ..Microbots::IDENTICAL }, "rot_drag"),
        ] {
            match bad.validate() {
                Err(ExperimentError::InvalidSetting { name: got, .. }) => assert_eq!(got, name),
                other => panic!("{bad:?}: {other:?}"),
            }
        }
    }

    /// The factors reach the stepper: a run with a spread records its factors and goes elsewhere,
    /// drawing the factors changes nothing else, a stronger noise turns the bucklebot faster, and
    /// the single microbot refuses settings it would ignore.
    #[test]
    fn unequal_microbots_and_stronger_noise_change_the_run_and_identical_ones_do_not() -> Result<()> {
        let beam = crate::paper::beam_for_force(40.0)?;
        let (steady, psi, v) = steady_state(beam.groups.force, beam.groups.lambda)?;
        let ensemble = |microbots: Microbots| Ensemble {
            label: "test".into(),
            role: "main",
            kind: Kind::Bucklebot {
                beam,
                steady: Box::new(steady.clone()),
                psi_steady: psi,
                v_over_vf_steady: v,
            },
            runs: 1,
            duration_s: 1.0,
            seed: 5,
            microbots,
        };
        let plan = Sampling { dt_s: 5e-3, sample_every: 4, burn_in_s: 0.1 };
        let bot = crate::paper::microbot();
        let identical = simulate(&ensemble(Microbots::IDENTICAL), 0, &plan, &bot)?;
        assert_eq!(identical.force_factors, vec![1.0, 1.0]);
        // A spread so small that every factor rounds to 1 takes the spread's path (its factors are
        // drawn) and changes nothing else: the run is the identical pair's, bit for bit.
        let tiny =
            simulate(&ensemble(Microbots { force_spread: 1e-20, ..Microbots::IDENTICAL }), 0, &plan, &bot)?;
        assert_eq!(tiny.force_factors, vec![1.0, 1.0]);
        assert_eq!(tiny.positions_mm, identical.positions_mm);
        let spread = Microbots { force_spread: 0.3, ..Microbots::IDENTICAL };
        let unequal = simulate(&ensemble(spread), 0, &plan, &bot)?;
        assert_eq!(unequal.force_factors, spread.force_factors(5, 0, 2));
        assert_ne!(unequal.positions_mm, identical.positions_mm);
        let turn = |t: &Trajectory| mean_abs_turn_rate(std::slice::from_ref(t), plan.sample_s(), 0.2);
        let noisy =
            simulate(&ensemble(Microbots { noise_factor: 16.0, ..Microbots::IDENTICAL }), 0, &plan, &bot)?;
        assert!(turn(&noisy) > 2.0 * turn(&identical), "{} vs {}", turn(&noisy), turn(&identical));
        let single = Ensemble { kind: Kind::Single, ..ensemble(spread) };
        assert!(matches!(
            simulate(&single, 0, &plan, &bot),
            Err(ExperimentError::InvalidSetting { name: "microbots", .. })
        ));
        Ok(())
    }

    /// A trajectory turning at a steady rate `omega` (rad/s), sampled every `sample_s`.
    fn turning(omega: f64, sample_s: f64, samples: usize) -> Trajectory {
        Trajectory {
            headings: (0..samples).map(|k| wrap_angle(omega * k as f64 * sample_s)).collect(),
            ..Trajectory::default()
        }
    }

    #[test]
    fn a_steady_turn_gives_its_rate_and_a_cosine_correlation() {
        let (omega, sample_s) = (0.7, 0.01);
        // 3000 samples turn by 21 rad: the headings wrap several times, the unwrapped rate does not.
        let runs = [turning(omega, sample_s, 3000), turning(-omega, sample_s, 3000)];
        let rate = mean_abs_turn_rate(&runs, sample_s, 1.0);
        assert!((rate - omega).abs() < 1e-9, "rate {rate}");
        for lag in [1, 10, 250] {
            let c = heading_correlation(&runs, lag);
            let exact = (omega * lag as f64 * sample_s).cos();
            assert!((c - exact).abs() < 1e-9, "lag {lag}: {c} against {exact}");
        }
        // Too short a trajectory for the lag: no estimate.
        assert!(heading_correlation(&runs, 3000).is_nan());
        assert!(mean_abs_turn_rate(&runs, sample_s, 100.0).is_nan());
    }

    #[test]
    fn reorientation_times_of_an_exponential_are_exact() {
        let tau = 1.3;
        let t: Vec<f64> = (1..=40).map(|k| 0.1 * k as f64).collect();
        let c: Vec<f64> = t.iter().map(|x| (-x / tau).exp()).collect();
        let crossing = one_over_e_time(&t, &c).unwrap_or(f64::NAN);
        assert!((crossing - tau).abs() < 1e-12, "1/e time {crossing}");
        let fit = reorientation_fit(&t, &c);
        assert!((fit - tau).abs() < 1e-12, "fitted τ {fit}");
        // A correlation that never decays has no crossing and an infinite fitted time.
        let flat = vec![1.0; t.len()];
        assert!(one_over_e_time(&t, &flat).is_none());
        assert!(reorientation_fit(&t, &flat).is_infinite());
    }

    #[test]
    fn the_windowed_exponent_of_a_power_law_is_its_power() {
        let t: Vec<f64> = (1..=60).map(|k| 0.5 * k as f64).collect();
        let m: Vec<f64> = t.iter().map(|x| 3.0 * x.powf(1.7)).collect();
        let b = window_exponent(&t, &m, (5.0, 20.0));
        assert!((b - 1.7).abs() < 1e-12, "exponent {b}");
    }
}
