//! The shared driver of the maze and path figures (Figs. 1, 4a, 4b): one noisy microbot or
//! bucklebot sent into a world of walls (a `worlds/*.toml` file, in mm), stepped until its
//! outcome is decided, with the centre's path, its arc length and a few frames recorded.
//!
//! **Robots.** Both are the paper's microbots (`paper::microbot`) in the dimensionless units of a
//! physical beam ([`PhysicalBeam`]): lengths in ℓ, time in T_o, noise D_r T_o from
//! `BodyParams::from_groups` (D_r = 1/τ, τ = 1.3 s: a random torque that gives a free microbot
//! exactly D_r). A bucklebot starts from its noise-free steady arch
//! (`bucklebot_sim::launch::settled_bucklebot`) placed with its centre at the start and
//! travelling along the given heading; a single microbot starts at rest at the start, pointing
//! along it. Contact: `Environment::for_lambda` (capsules L × W with W = L/3, beam contact radius
//! 0.01 ℓ) and the world file's contact parameters (microbot–wall friction μ = 0.5 by default).
//!
//! **Steps.** `Stepper::step` at a fixed step `dt` (a fraction of ℓ/V_f). The stepper holds
//! every contact itself — the beam against walls, discs, the microbots' bodies and itself — and
//! splits a step it cannot solve by the Brownian bridge of its kicks, so the noise path is the
//! same however finely a step is resolved. The arena adds one check that can only fail on a
//! bug: after every step the beam's contact chain must not cross itself; if it does, or if a step
//! fails even at the stepper's smallest split, the run ends as [`Outcome::SolverFailed`] with
//! the reason (a failed run is a bug to fix, and is reported as such, never counted as a result).

use crate::error::{ExperimentError, Result};
use crate::paper::PhysicalBeam;
pub use crate::stats::{mean_sd, median};
use bucklebot_contact::geometry::{Segment, Vec2};
use bucklebot_contact::World;
use bucklebot_microbot::Pose;
use bucklebot_sim::driver::{drive, Outcome as DriveOutcome, Sample, Schedule, StepMode};
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::observables::{beam_shape, center_of_mass};
use bucklebot_sim::{BodyParams, Environment, State, StepTally, Stepper, StepperConfig, System};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// Points on the beam's centreline for the frames.
const BEAM_POINTS: usize = 41;
/// Duration (ℓ/V_f) of the noise-free settling of a bucklebot before it is placed.
const SETTLE_TRAVEL: f64 = 30.0;

/// What is sent into the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Kind {
    /// One microbot (no beam).
    Single,
    /// Two microbots joined by the beam.
    Bucklebot,
}

/// A robot: its kind and the physical beam whose ℓ and T_o set the units (for a single
/// microbot the beam only sets the units; its physics does not depend on ℓ).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Robot {
    /// Single microbot or bucklebot.
    pub kind: Kind,
    /// The physical beam (ℓ, shim, 𝓕, λ, T_o).
    pub beam: PhysicalBeam,
}

impl Robot {
    /// ℓ in mm.
    pub fn ell_mm(&self) -> f64 {
        self.beam.length_m * 1e3
    }

    /// The dimensionless noisy microbot.
    pub fn body(&self) -> BodyParams {
        BodyParams::from_groups(&self.beam.groups)
    }

    fn system(&self) -> System {
        match self.kind {
            Kind::Single => System::single(self.body()),
            Kind::Bucklebot => System::bucklebot(self.body()),
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Outcome {
    /// The figure's goal was reached (exited the maze, back at the entrance).
    Done,
    /// The time cap was reached first.
    TimeCap,
    /// A step failed even at the stepper's smallest split, or the beam crossed itself (a bug:
    /// see the module docs).
    SolverFailed(String),
}

impl Outcome {
    /// A short label for CSV files.
    pub fn label(&self) -> &'static str {
        match self {
            Outcome::Done => "done",
            Outcome::TimeCap => "time_cap",
            Outcome::SolverFailed(_) => "solver_failed",
        }
    }
}

/// What the stop rule sees after each step.
#[derive(Debug, Clone, Copy)]
pub struct Probe {
    /// Time since the start, s.
    pub time_s: f64,
    /// Centre (mean of the microbot centres), mm.
    pub center_mm: Vec2,
    /// Arc length of the centre's path so far, mm.
    pub travelled_mm: f64,
}

/// One recorded frame (mm).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Frame {
    /// Time, s.
    pub time_s: f64,
    /// Microbot poses (positions in mm).
    pub poses: Vec<Pose>,
    /// Beam centreline (mm), empty for a single microbot.
    pub beam: Vec<Vec2>,
}

/// One run's settings.
#[derive(Debug, Clone)]
pub struct RunSpec<'a> {
    /// The world, in mm.
    pub world_mm: &'a World,
    /// What is sent.
    pub robot: Robot,
    /// Start of the centre, mm.
    pub start_mm: Vec2,
    /// Initial heading (direction of travel), rad.
    pub heading: f64,
    /// Noise seed and run number (streams `(seed, run, body)`).
    pub seed: u64,
    /// Run number.
    pub run: u64,
    /// Time step in units of ℓ/V_f.
    pub dt_travel: f64,
    /// Time cap, s.
    pub cap_s: f64,
    /// Record the centre every this many steps.
    pub sample_every: usize,
    /// Record a frame every this many seconds (`None`: no frames).
    pub frame_every_s: Option<f64>,
}

/// A finished run (serde: xtask keeps it as the record of a sharded stage).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Time at the end, s.
    pub time_s: f64,
    /// Arc length of the centre's path, mm (every step).
    pub travelled_mm: f64,
    /// Centre samples (t s, x mm, y mm).
    pub path: Vec<(f64, f64, f64)>,
    /// Frames.
    pub frames: Vec<Frame>,
    /// Steps accepted by the stepper (sub-steps included).
    pub steps: usize,
    /// Steps undone and redone by this driver: always 0 since the stepper holds beam contact
    /// itself (kept for the `redone_steps` column of the figures' CSV files).
    pub redone: usize,
    /// Steps the stepper's tunnelling guard rejected and redid smaller.
    pub contact_rejections: usize,
    /// Steps the stepper split by the Brownian bridge.
    pub bridged: usize,
    /// Wall-clock time of the run, s (not part of the data: machine-dependent).
    pub wall_s: f64,
    /// The stepper's work (for the figure's `meta.json`).
    pub tally: StepTally,
}

/// Whether the polyline `pts` crosses itself (two non-adjacent segments meet), by exact
/// orientation tests with a bounding-box filter.
pub fn crosses_itself(pts: &[Vec2]) -> bool {
    let m = pts.len();
    if m < 4 {
        return false;
    }
    let orient = |a: Vec2, b: Vec2, c: Vec2| (b - a).perp(&(c - a));
    for i in 0..m - 1 {
        let (a, b) = (pts[i], pts[i + 1]);
        let (ax0, ax1) = (a.x.min(b.x), a.x.max(b.x));
        let (ay0, ay1) = (a.y.min(b.y), a.y.max(b.y));
        for j in i + 2..m - 1 {
            let (c, d) = (pts[j], pts[j + 1]);
            if c.x.max(d.x) < ax0 || c.x.min(d.x) > ax1 || c.y.max(d.y) < ay0 || c.y.min(d.y) > ay1 {
                continue;
            }
            let (d1, d2) = (orient(c, d, a), orient(c, d, b));
            let (d3, d4) = (orient(a, b, c), orient(a, b, d));
            if d1 * d2 <= 0.0 && d3 * d4 <= 0.0 {
                // Collinear disjoint pieces pass the sign test with zeros: check the overlap.
                if d1 == 0.0 && d2 == 0.0 && d3 == 0.0 && d4 == 0.0 {
                    let seg = Segment::new(a, b);
                    if bucklebot_contact::geometry::segment_segment(&seg, &Segment::new(c, d)).distance > 0.0
                    {
                        continue;
                    }
                }
                return true;
            }
        }
    }
    false
}

/// The beam's centreline (ℓ), `BEAM_POINTS` points; empty without a beam.
fn centreline(stepper: &Stepper, state: &State) -> Vec<Vec2> {
    if state.beams.is_empty() {
        return Vec::new();
    }
    beam_shape(stepper, state, 0, BEAM_POINTS).iter().map(|p| Vec2::new(p.x, p.y)).collect()
}

/// Whether the beam of `state`, as the contact model sees it (its contact chain), crosses itself.
pub fn beam_tangled(stepper: &Stepper, state: &State) -> bool {
    stepper.chain_points(state).iter().any(|chain| crosses_itself(chain))
}

/// The paper's thinnest shim (0.102 mm), used by the maze and path figures: 𝓕 is set by the beam
/// length, ℓ = √(𝓕B/F) rounded to a millimetre, as in the paper's Fig. 2b inset.
pub const THIN_SHIM_M: f64 = 0.102e-3;

/// The bucklebot beam for `force` on [`THIN_SHIM_M`] (ℓ rounded to a whole mm).
pub fn beam_on_thin_shim(force: f64) -> Result<PhysicalBeam> {
    let length = (crate::paper::length_for_force(force, THIN_SHIM_M)? * 1e3).round() * 1e-3;
    crate::paper::beam_of(THIN_SHIM_M, length)
}

/// The world in beam lengths with the robot's contact shapes.
pub fn environment(world_mm: &World, robot: &Robot) -> Result<Environment> {
    let world = world_mm.in_beam_lengths(robot.ell_mm())?;
    Ok(Environment::for_lambda(world, robot.beam.groups.lambda)?)
}

/// Runs `spec` until `done` says the goal is reached, the cap is hit, or a guard gives up.
pub fn run(spec: &RunSpec, done: &mut dyn FnMut(&Probe) -> bool) -> Result<RunResult> {
    let robot = spec.robot;
    let ell = robot.ell_mm();
    let t_o = robot.beam.groups.t_overdamped_s;
    let force = robot.beam.groups.force;
    for (name, value) in [("dt_travel", spec.dt_travel), ("cap_s", spec.cap_s)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(ExperimentError::InvalidSetting { name, value, reason: "must be finite and > 0" });
        }
    }
    let clock = std::time::Instant::now();
    let env = environment(spec.world_mm, &robot)?;
    let config = StepperConfig::for_contact(force);
    let mut stepper =
        Stepper::new(robot.system(), config, Some((spec.seed, spec.run)))?.with_environment(env);
    let start = spec.start_mm / ell;
    let mut state = match robot.kind {
        Kind::Bucklebot => {
            let placed = settled_bucklebot(robot.body(), config, SETTLE_TRAVEL, start, spec.heading)?;
            stepper.adopt(placed)
        }
        Kind::Single => stepper.initial_state(vec![Pose { position: start, angle: spec.heading }])?,
    };
    let dt = spec.dt_travel / force; // T_o
    let cap = spec.cap_s / t_o;
    let redone = 0usize;
    let mut travelled = 0.0;
    let mut last = center_of_mass(&state) * ell;
    let mut path = vec![(0.0, last.x, last.y)];
    let mut frames = Vec::new();
    let mut next_frame = 0.0;
    let record = |stepper: &Stepper, state: &State, frames: &mut Vec<Frame>| {
        frames.push(Frame {
            time_s: state.time * t_o,
            poses: state.poses.iter().map(|p| Pose { position: p.position * ell, angle: p.angle }).collect(),
            beam: centreline(stepper, state).into_iter().map(|p| p * ell).collect(),
        });
    };
    let mut watch = |seen: &Sample<'_>| {
        let (k, stepper, state) = (seen.step, seen.stepper, seen.state);
        if k == 0 {
            if let Some(every) = spec.frame_every_s {
                record(stepper, state, &mut frames);
                next_frame += every;
            }
            return ControlFlow::Continue(());
        }
        if beam_tangled(stepper, state) {
            return ControlFlow::Break(Outcome::SolverFailed(format!(
                "the beam crossed itself at t = {} T_o (a bug: the stepper holds self-contact)",
                state.time
            )));
        }
        let c = center_of_mass(state) * ell;
        travelled += (c - last).norm();
        last = c;
        let time_s = state.time * t_o;
        if k % spec.sample_every.max(1) == 0 {
            path.push((time_s, c.x, c.y));
        }
        if let Some(every) = spec.frame_every_s {
            if time_s >= next_frame {
                record(stepper, state, &mut frames);
                next_frame += every;
            }
        }
        match done(&Probe { time_s, center_mm: c, travelled_mm: travelled }) {
            true => ControlFlow::Break(Outcome::Done),
            false => ControlFlow::Continue(()),
        }
    };
    let schedule = Schedule::Steps { dt, mode: StepMode::Fixed, max_steps: None, until: Some(cap) };
    let driven = drive(&mut stepper, &mut state, &schedule, &mut [&mut watch])?;
    let outcome = match driven.outcome {
        DriveOutcome::Stopped(outcome) => outcome,
        DriveOutcome::Finished => Outcome::TimeCap,
        DriveOutcome::Failed(e) => Outcome::SolverFailed(e.to_string()),
    };
    let end = center_of_mass(&state) * ell;
    if path.last().is_none_or(|p| p.0 < state.time * t_o) {
        path.push((state.time * t_o, end.x, end.y));
    }
    if spec.frame_every_s.is_some() {
        record(&stepper, &state, &mut frames);
    }
    let failed = matches!(outcome, Outcome::SolverFailed(_));
    Ok(RunResult {
        outcome,
        time_s: state.time * t_o,
        travelled_mm: travelled,
        path,
        frames,
        steps: stepper.steps,
        redone,
        contact_rejections: stepper.contact_rejections(),
        bridged: stepper.bridged_steps(),
        wall_s: clock.elapsed().as_secs_f64(),
        tally: StepTally { failed_runs: usize::from(failed), ..StepTally::of(&stepper) },
    })
}

/// Outer size of the robot's noise-free steady state, mm: (width across the direction of travel,
/// depth along it), over the microbot capsules (L × W, W = L/3) and the beam. For a single
/// microbot (L, W) up to orientation: (W, L).
pub fn steady_size_mm(robot: &Robot) -> Result<(f64, f64)> {
    let spec = crate::paper::microbot();
    let (l_mm, w_mm) = (spec.length_m * 1e3, spec.width_m * 1e3);
    if robot.kind == Kind::Single {
        return Ok((w_mm, l_mm));
    }
    let ell = robot.ell_mm();
    let quiet = BodyParams { rot_diffusion: 0.0, ..robot.body() };
    let state = settled_bucklebot(quiet, StepperConfig::default(), SETTLE_TRAVEL, Vec2::zeros(), 0.0)?;
    let stepper = Stepper::new(System::bucklebot(quiet), StepperConfig::default(), None)?;
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for pose in &state.poses {
        let e = pose.heading();
        let half_core = 0.5 * (l_mm - w_mm) / ell;
        for p in [pose.position - half_core * e, pose.position + half_core * e] {
            let r = 0.5 * w_mm / ell;
            x0 = x0.min(p.x - r);
            x1 = x1.max(p.x + r);
            y0 = y0.min(p.y - r);
            y1 = y1.max(p.y + r);
        }
    }
    for p in centreline(&stepper, &state) {
        x0 = x0.min(p.x);
        x1 = x1.max(p.x);
        y0 = y0.min(p.y);
        y1 = y1.max(p.y);
    }
    // Travelling along +x: the width is the y extent.
    Ok(((y1 - y0) * ell, (x1 - x0) * ell))
}

/// The probing protocol of Fig. 4 for a path whose entrance is the line x = 0 (inside: x > 0): a
/// robot started outside enters (its centre crosses x = 0, within the path's mouth if one is set
/// by [`Trip::with_mouth`]), comes within `reach` of the closed end, and is back when its centre
/// is at x ≤ 0 again. A robot that never enters and has moved [`Trip::AWAY_MM`] farther out than
/// its start gives up.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Trip {
    /// The closed end's centre point, mm.
    pub end: Vec2,
    /// Distance from `end` that counts as having reached it, mm.
    pub reach: f64,
    start_x: f64,
    /// The mouth's extent in y, mm: only a crossing there counts as entering.
    #[serde(default)]
    mouth: Option<(f64, f64)>,
    /// The centre's x at the last probe, mm (a crossing of the mouth goes from x ≤ 0 to x > 0).
    #[serde(default)]
    last_x: Option<f64>,
    /// (time s, travelled mm) when the centre first crossed x = 0 inward.
    pub entered: Option<(f64, f64)>,
    /// Whether the centre came within `reach` of the end.
    pub reached: bool,
    /// (time s, travelled mm) when it was back at x ≤ 0 after entering.
    pub back: Option<(f64, f64)>,
    /// It moved away from the entrance without entering.
    pub gave_up: bool,
    /// Time the centre spent within `reach` of the end, s (a bucklebot pressed into the closed
    /// end dwells there until noise turns it).
    pub end_dwell_s: f64,
    last_time_s: Option<f64>,
}

impl Trip {
    /// How far out (beyond the start) a robot that has not entered may wander, mm.
    pub const AWAY_MM: f64 = 100.0;

    /// A trip to `end` from a start at `start_x` (mm, ≤ 0).
    pub fn new(end: Vec2, reach: f64, start_x: f64) -> Self {
        Self {
            end,
            reach,
            start_x,
            mouth: None,
            last_x: None,
            entered: None,
            reached: false,
            back: None,
            gave_up: false,
            end_dwell_s: 0.0,
            last_time_s: None,
        }
    }

    /// Only a centre crossing x = 0 inward (from x ≤ 0 at the last probe to x > 0) with its y in
    /// `[y_min, y_max]` (mm), the path's mouth, enters: a robot that turns aside at the entrance
    /// and roams beside or behind the path (x > 0, outside its walls) has not entered it.
    /// (Without a mouth any centre at x > 0 counts, the rule before this one.)
    pub fn with_mouth(mut self, y_min: f64, y_max: f64) -> Self {
        self.mouth = Some((y_min, y_max));
        self
    }

    /// Updates with a probe; `true` when the trip is over (back, or gave up).
    pub fn update(&mut self, p: &Probe) -> bool {
        let (x, y) = (p.center_mm.x, p.center_mm.y);
        let since = p.time_s - self.last_time_s.unwrap_or(p.time_s);
        self.last_time_s = Some(p.time_s);
        let last_x = self.last_x.replace(x).unwrap_or(self.start_x);
        let in_mouth = self.mouth.is_none_or(|(lo, hi)| last_x <= 0.0 && (lo..=hi).contains(&y));
        match self.entered {
            None if x > 0.0 && in_mouth => self.entered = Some((p.time_s, p.travelled_mm)),
            None => {
                self.gave_up = x < self.start_x - Self::AWAY_MM;
                return self.gave_up;
            }
            Some(_) => {}
        }
        if (p.center_mm - self.end).norm() <= self.reach {
            self.reached = true;
            self.end_dwell_s += since;
        }
        if x <= 0.0 {
            self.back = Some((p.time_s, p.travelled_mm));
            return true;
        }
        false
    }

    /// Arc length from entering to being back (or to `total_mm` at the end of the run), mm.
    pub fn inside_mm(&self, total_mm: f64) -> f64 {
        let start = self.entered.map_or(total_mm, |e| e.1);
        self.back.map_or(total_mm, |b| b.1) - start
    }

    /// Time from entering to being back, s.
    pub fn inside_s(&self) -> Option<f64> {
        match (self.entered, self.back) {
            (Some(a), Some(b)) => Some(b.0 - a.0),
            _ => None,
        }
    }

    /// The run's label for a run that ended with `outcome`: the trip's own ([`Trip::label`]) when
    /// the stop rule ended it, "did_not_enter" for a run that reached the cap without entering
    /// (it roamed outside), else the outcome's ("time_cap", "solver_failed").
    pub fn outcome_label(&self, outcome: &Outcome) -> &'static str {
        match outcome {
            Outcome::Done => self.label(),
            Outcome::TimeCap if self.entered.is_none() => "did_not_enter",
            other => other.label(),
        }
    }

    /// The trip's own outcome when the run ended `Done`: "back", "left_early", "did_not_enter".
    pub fn label(&self) -> &'static str {
        match (self.entered.is_some(), self.reached, self.back.is_some()) {
            (false, _, _) => "did_not_enter",
            (true, true, true) => "back",
            (true, false, true) => "left_early",
            _ => "inside",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds a trip the centres `path` (mm), one per second, with the arc length as travelled.
    fn walk(mut trip: Trip, path: &[(f64, f64)]) -> Trip {
        let mut travelled = 0.0;
        for (k, w) in path.windows(2).enumerate() {
            travelled += (Vec2::new(w[1].0, w[1].1) - Vec2::new(w[0].0, w[0].1)).norm();
            let probe = Probe {
                time_s: (k + 1) as f64,
                center_mm: Vec2::new(w[1].0, w[1].1),
                travelled_mm: travelled,
            };
            if trip.update(&probe) {
                break;
            }
        }
        trip
    }

    /// A dead end along y = 0 from x = 0 to 800 mm, mouth |y| ≤ 60 mm: a robot that goes in to
    /// the end and out is back; one that turns aside at the entrance and roams beside the path
    /// (x > 0, y = 200 mm) has not entered, unless no mouth is set (every crossing of x = 0
    /// enters, the rule before `with_mouth`).
    #[test]
    fn a_trip_enters_only_through_the_mouth() {
        let trip = || Trip::new(Vec2::new(800.0, 0.0), 150.0, -50.0);
        let probe_in = [(-50.0, 0.0), (10.0, 0.0), (400.0, 0.0), (700.0, 0.0), (300.0, 0.0), (-5.0, 0.0)];
        let back = walk(trip().with_mouth(-60.0, 60.0), &probe_in);
        assert_eq!(back.label(), "back");
        assert_eq!(back.inside_s(), Some(4.0));
        let aside = [(-50.0, 0.0), (-20.0, 100.0), (30.0, 200.0), (600.0, 200.0), (900.0, 300.0)];
        let roamed = walk(trip().with_mouth(-60.0, 60.0), &aside);
        assert_eq!(roamed.label(), "did_not_enter");
        assert!(roamed.entered.is_none() && !roamed.gave_up);
        assert_eq!(walk(trip(), &aside).label(), "inside");
        // Around the path and across its axis behind the closed end (x = 900 mm, y = 0): no
        // crossing of the mouth either.
        let behind = [(-50.0, 0.0), (30.0, 200.0), (900.0, 100.0), (900.0, 0.0), (900.0, -100.0)];
        assert_eq!(walk(trip().with_mouth(-60.0, 60.0), &behind).label(), "did_not_enter");
        assert_eq!(roamed.outcome_label(&Outcome::TimeCap), "did_not_enter");
        assert_eq!(walk(trip(), &aside).outcome_label(&Outcome::TimeCap), "time_cap");
        assert_eq!(back.outcome_label(&Outcome::Done), "back");
    }

    #[test]
    fn self_crossing_polylines() {
        let v = |x: f64, y: f64| Vec2::new(x, y);
        let arch: Vec<Vec2> = (0..=20)
            .map(|k| {
                let a = std::f64::consts::PI * k as f64 / 20.0;
                v(a.cos(), a.sin())
            })
            .collect();
        assert!(!crosses_itself(&arch));
        let looped = vec![v(0.0, 0.0), v(2.0, 0.0), v(2.0, 1.0), v(1.0, 1.0), v(1.0, -1.0)];
        assert!(crosses_itself(&looped));
        // Touching counts; collinear but apart does not.
        let touch = vec![v(0.0, 0.0), v(2.0, 0.0), v(2.0, 1.0), v(1.0, 1.0), v(1.0, 0.0)];
        assert!(crosses_itself(&touch));
        let apart = vec![v(0.0, 0.0), v(1.0, 0.0), v(1.5, 1.0), v(2.0, 0.0), v(3.0, 0.0)];
        assert!(!crosses_itself(&apart));
    }
}
