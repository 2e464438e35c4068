//! Rooms of movable discs (Fig. 4c–d): a bucklebot, or two free microbots, among the discs of a
//! walled room, run with noise for a fixed time while the discs' clusters are sampled.
//!
//! The discs are overdamped (or light) rigid discs moved by contact only (`bucklebot_sim`'s disc
//! step); clusters are discs closer than a gap (`bucklebot_sim::clusters`). Each run draws its noise
//! from `(seed + kind, run, body)` and its initial heading(s) from SplitMix64(seed + 64 kind + run),
//! so a run's result depends on its index, not on the thread or shard that made it.

use crate::error::{ExperimentError, Result};
use crate::paper::{self, PhysicalBeam};
use bucklebot_contact::rng::SplitMix64;
use bucklebot_contact::World;
use bucklebot_microbot::Pose;
use bucklebot_sim::clusters::{clusters, disc_overlaps, fit_coagulation, Clusters, CoagulationFit};
use bucklebot_sim::driver::{self, drive, Outcome, Schedule, StepMode};
use bucklebot_sim::launch::settled_bucklebot;
use bucklebot_sim::observables::center_of_mass;
use bucklebot_sim::{BodyParams, Environment, State, StepTally, Stepper, StepperConfig, System};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::ops::ControlFlow;
use std::path::Path;
use std::time::Instant;

/// The two curves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Kind {
    /// A bucklebot.
    Bucklebot,
    /// Two free microbots.
    TwoMicrobots,
}

impl Kind {
    /// Its name in the files.
    pub fn label(self) -> &'static str {
        match self {
            Kind::Bucklebot => "bucklebot",
            Kind::TwoMicrobots => "two microbots",
        }
    }

    /// Its index in the seeds.
    pub fn index(self) -> u64 {
        match self {
            Kind::Bucklebot => 0,
            Kind::TwoMicrobots => 1,
        }
    }
}

/// What every run shares.
pub struct Setup {
    /// The bucklebot's beam (its groups give 𝓕, λ, T_o).
    pub beam: PhysicalBeam,
    /// The noisy microbot.
    pub body: BodyParams,
    /// The room and its discs, in beam lengths, with the robots' contact shapes.
    pub env: Environment,
    /// The room's walls' bounding box, mm.
    pub room_mm: (Vector2<f64>, Vector2<f64>),
    /// The cluster gap, ℓ.
    pub gap: f64,
    /// ℓ, mm.
    pub l_mm: f64,
    /// The target 𝓕 (it sets the stepper's contact degree).
    pub force: f64,
}

/// One sample of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Sample {
    /// The robot (`Kind::label`).
    pub curve: String,
    /// Run number.
    pub run: usize,
    /// Time, s.
    pub t_s: f64,
    /// Single discs and clusters.
    pub n: usize,
    /// Discs in the largest cluster.
    pub largest: usize,
    /// Discs in clusters of two or more.
    pub clustered: usize,
    /// Deepest overlap of a disc with anything, mm.
    pub max_overlap_mm: f64,
    /// Whether a microbot touches a wall.
    pub at_wall: bool,
    /// Mean of the microbot centres, mm.
    pub x_mm: f64,
    /// Mean of the microbot centres, mm.
    pub y_mm: f64,
}

/// One run (serde: the record of the sharded stage, `Ctx::runs`).
#[derive(Serialize, Deserialize)]
pub struct Record {
    /// The samples, every `sample_every` steps from the start.
    pub samples: Vec<Sample>,
    /// The state at the end.
    pub final_state: State,
    /// The clusters at the end.
    pub clusters: Clusters,
    /// Deepest overlap over the samples (as the contact model sees the shapes), mm.
    pub max_overlap_mm: f64,
    /// Deepest overlap of a disc with the beam's chord between nodes over the samples, mm.
    pub max_chord_mm: f64,
    /// Largest distance of a disc's edge beyond the room's walls over the samples, mm (≤ 0: inside).
    pub max_outside_mm: f64,
    /// Steps accepted (split parts included).
    pub steps: usize,
    /// Steps split by the Brownian bridge.
    pub bridged: usize,
    /// Steps refused by the tunnelling guard and redone smaller.
    pub rejections: usize,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
    /// Physical time simulated, s (less than the plan's if the run failed).
    pub simulated_s: f64,
    /// Why the run stopped early: a step failed even split down to Δt·2⁻²⁰ (the samples up to
    /// then are kept).
    pub failure: Option<String>,
    /// The stepper's work.
    pub tally: StepTally,
}

/// The room of `world` (a world file in mm) for the bucklebot of target 𝓕 `force`, its discs given
/// `disc_drag` (over the microbot's drag) and `disc_mass` (over its mass), discs closer than
/// `cluster_gap_mm` counted as one cluster.
pub fn load_setup(
    world: &Path,
    force: f64,
    disc_drag: f64,
    disc_mass: f64,
    cluster_gap_mm: f64,
) -> Result<Setup> {
    let beam = paper::beam_for_force(force)?;
    let g = &beam.groups;
    let l_mm = beam.length_m * 1e3;
    let file = World::from_file(world)?;
    let room_mm = file
        .bounds()
        .map(|b| (b.min, b.max))
        .ok_or_else(|| ExperimentError::NoWalls(world.display().to_string()))?;
    let mut world = file.in_beam_lengths(l_mm)?;
    for d in &mut world.discs {
        d.drag = disc_drag;
        d.mass = disc_mass;
    }
    let env = Environment::for_lambda(world, g.lambda)?;
    Ok(Setup {
        beam,
        body: BodyParams::from_groups(g),
        env,
        room_mm,
        gap: cluster_gap_mm / l_mm,
        l_mm,
        force,
    })
}

impl Setup {
    /// The stepper settings of every run: the default with the contact degree of the target 𝓕.
    pub fn stepper_config(&self) -> StepperConfig {
        StepperConfig::for_contact(self.force)
    }
}

/// Disc clusters of a state.
pub fn state_clusters(setup: &Setup, state: &State) -> Result<Clusters> {
    Ok(clusters(&setup.env.discs(state), setup.gap)?)
}

/// Largest distance of a disc's edge beyond the room, mm (negative: all inside).
pub fn outside_mm(setup: &Setup, state: &State) -> f64 {
    let (lo, hi) = setup.room_mm;
    setup
        .env
        .discs(state)
        .iter()
        .map(|d| {
            let (c, r) = (d.center * setup.l_mm, d.radius * setup.l_mm);
            [lo.x - (c.x - r), (c.x + r) - hi.x, lo.y - (c.y - r), (c.y + r) - hi.y]
                .into_iter()
                .fold(f64::MIN, f64::max)
        })
        .fold(f64::MIN, f64::max)
}

/// Distance between the assemblies at the end of a run (the paper: "about w, the bucklebot
/// width"): over the clusters of two or more discs, the mean of each one's gap (edge to edge,
/// closest discs) to the nearest other such cluster, and the mean distance between their
/// centroids, mm; `None` with fewer than two such clusters.
pub fn cluster_spacing_mm(setup: &Setup, rec: &Record) -> Option<(f64, f64)> {
    let discs = setup.env.discs(&rec.final_state);
    let big: Vec<usize> = (0..rec.clusters.count()).filter(|&c| rec.clusters.sizes[c] >= 2).collect();
    if big.len() < 2 {
        return None;
    }
    let members =
        |c: usize| discs.iter().zip(&rec.clusters.labels).filter(move |(_, &l)| l == c).map(|(d, _)| d);
    let centroids: Vec<Vector2<f64>> = big
        .iter()
        .map(|&c| {
            let (sum, n) = members(c).fold((Vector2::zeros(), 0.0), |(s, n), d| (s + d.center, n + 1.0));
            sum / n
        })
        .collect();
    let (mut gaps, mut centres) = (0.0, 0.0);
    for (i, &a) in big.iter().enumerate() {
        let (mut gap, mut centre) = (f64::INFINITY, f64::INFINITY);
        for (j, &b) in big.iter().enumerate().filter(|&(j, _)| j != i) {
            for da in members(a) {
                for db in members(b) {
                    gap = gap.min((da.center - db.center).norm() - da.radius - db.radius);
                }
            }
            centre = centre.min((centroids[i] - centroids[j]).norm());
        }
        gaps += gap;
        centres += centre;
    }
    let n = big.len() as f64;
    Some((gaps / n * setup.l_mm, centres / n * setup.l_mm))
}

/// The settings of the paper's Fig. 4c–d as `cargo xtask reproduce fig4cd` runs them (the figure
/// and the `room_sweep` example take them from here).
pub mod fig4cd {
    /// Seed of the figure (noise streams and initial conditions).
    pub const SEED: u64 = 0x4cd0;
    /// Target 𝓕 of the bucklebot (the paper's Fig. 4c–d).
    pub const TARGET_FORCE: f64 = 380.0;
    /// Two discs are in one cluster when their surfaces are closer than this, mm (our choice: a
    /// sixth of a disc radius, well above the penalty contact's penetration, ≪ the 5 mm initial
    /// spacing).
    pub const CLUSTER_GAP_MM: f64 = 2.0;
    /// Disc–floor drag in units of the microbot drag γ = F/V_f (**our choice**, the world file's
    /// default): a microbot pushing one disc alone moves at V_f/(1 + 0.5) ≈ 2/3 V_f.
    pub const DISC_DRAG: f64 = 0.5;
    /// Disc mass in units of the microbot mass M (**our choice**: 0, overdamped). Sliding on the
    /// floor a light cylinder stops within v/(μg) ≈ 50 ms (v ≈ 150 mm/s, μ ≈ 0.3), a few steps;
    /// an overdamped disc at rest is also exactly at rest in the stepper (no active-set cost).
    pub const DISC_MASS: f64 = 0.0;
    /// N∞ is the mean of N̄(t) over this last fraction of the run ([`super::late_mean`]).
    pub const LATE_FRACTION: f64 = 0.25;
    /// Distance of each microbot from the room's centre at the start, mm.
    pub const MICROBOT_OFFSET_MM: f64 = 30.0;
    /// Time step, s.
    pub const DT_S: f64 = 5e-3;
    /// A sample every this many steps (full mode).
    pub const SAMPLE_EVERY: usize = 40;

    /// The figure's plan for runs of `duration_s` (full mode: 120 s).
    pub fn plan(duration_s: f64) -> super::RoomPlan {
        super::RoomPlan {
            dt_s: DT_S,
            duration_s,
            sample_every: SAMPLE_EVERY,
            seed: SEED,
            microbot_offset_mm: MICROBOT_OFFSET_MM,
        }
    }
}

/// The mean of `n` over the samples whose time is in the last `fraction` of the series (from
/// `(1 − fraction)·t_last` on, with a tolerance of 1e-9 for the sample at the boundary): fig4cd's
/// late-time level N∞ (NaN for an empty series).
pub fn late_mean(t: &[f64], n: &[f64], fraction: f64) -> f64 {
    let late_from = t.last().copied().unwrap_or(0.0) * (1.0 - fraction);
    let late: Vec<f64> =
        t.iter().zip(n).filter(|(ti, _)| **ti >= late_from - 1e-9).map(|(_, v)| *v).collect();
    if late.is_empty() {
        return f64::NAN;
    }
    late.iter().sum::<f64>() / late.len() as f64
}

/// Fig. 4d's numbers of one N(t) series (times in any unit, the fit's τ_c in the same): the
/// coagulation fit N₀/(1 + t/τ_c) over the whole series, N(0), the late-time level N∞ (the mean
/// over the last [`fig4cd::LATE_FRACTION`], [`late_mean`]) and the stored fraction 1 − N∞/N(0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeriesFit {
    /// The coagulation fit.
    pub coagulation: CoagulationFit,
    /// N at the first sample (NaN for an empty series).
    pub n_initial: f64,
    /// N∞, the late-time mean.
    pub n_inf_late_mean: f64,
    /// 1 − N∞/N(0).
    pub stored_fraction: f64,
}

/// The [`SeriesFit`] of the series (t, n): fig4cd's per-curve and per-run numbers, and
/// `room_sweep`'s.
pub fn fit_series(t: &[f64], n: &[f64]) -> Result<SeriesFit> {
    let coagulation = fit_coagulation(t, n)?;
    let n_inf_late_mean = late_mean(t, n, fig4cd::LATE_FRACTION);
    let n_initial = n.first().copied().unwrap_or(f64::NAN);
    Ok(SeriesFit {
        coagulation,
        n_initial,
        n_inf_late_mean,
        stored_fraction: 1.0 - n_inf_late_mean / n_initial,
    })
}

/// How a room is run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RoomPlan {
    /// Time step, s.
    pub dt_s: f64,
    /// Simulated time per run, s.
    pub duration_s: f64,
    /// A sample every this many steps.
    pub sample_every: usize,
    /// Seed of the noise streams `(seed + kind, run, body)` and of the initial conditions
    /// (SplitMix64(seed + 64 kind + run)).
    pub seed: u64,
    /// Distance of each free microbot from the room's centre at the start, mm.
    pub microbot_offset_mm: f64,
}

impl RoomPlan {
    /// The time between two samples, s.
    pub fn sample_s(&self) -> f64 {
        self.dt_s * self.sample_every as f64
    }

    /// The samples of a run.
    pub fn samples(&self) -> usize {
        (self.duration_s / self.sample_s()).round() as usize
    }
}

/// Run `run` of `kind` in the room: the robot starts at the room's centre (a bucklebot settled on
/// its arch, a random heading; two microbots apart by twice the offset, random headings), stepped
/// at `plan.dt_s` with its noise, sampled every `plan.sample_every` steps. A step that fails even
/// split ends the run early, its samples kept (`Record::failure`).
pub fn simulate(setup: &Setup, kind: Kind, run: usize, plan: &RoomPlan) -> Result<Record> {
    let g = &setup.beam.groups;
    let config = setup.stepper_config();
    let center_mm = 0.5 * (setup.room_mm.0 + setup.room_mm.1);
    let center = center_mm / setup.l_mm;
    let mut rng = SplitMix64::new(plan.seed + 64 * kind.index() + run as u64);
    let noise = Some((plan.seed + kind.index(), run as u64));
    let (mut stepper, mut state) = match kind {
        Kind::Bucklebot => {
            let heading = rng.uniform(-PI, PI);
            let settled = settled_bucklebot(setup.body, config, 30.0, center, heading)?;
            let stepper = Stepper::new(System::bucklebot(setup.body), config, noise)?
                .with_environment(setup.env.clone());
            let state = stepper.adopt(settled);
            (stepper, state)
        }
        Kind::TwoMicrobots => {
            let system = System { bodies: vec![setup.body; 2], beams: Vec::new() };
            let mut stepper = Stepper::new(system, config, noise)?.with_environment(setup.env.clone());
            let axis = rng.uniform(-PI, PI);
            let offset = plan.microbot_offset_mm / setup.l_mm * Vector2::new(axis.cos(), axis.sin());
            let poses = vec![
                Pose { position: center + offset, angle: rng.uniform(-PI, PI) },
                Pose { position: center - offset, angle: rng.uniform(-PI, PI) },
            ];
            let state = stepper.initial_state(poses)?;
            (stepper, state)
        }
    };
    let dt = plan.dt_s / g.t_overdamped_s;
    let start = Instant::now();
    let mut samples = Vec::with_capacity(plan.samples() + 1);
    let (mut max_overlap_mm, mut max_outside_mm, mut max_chord_mm) = (0.0f64, f64::MIN, 0.0f64);
    let mut record = |state: &State, stepper: &Stepper, k: usize| -> Result<()> {
        let c = state_clusters(setup, state)?;
        let o = disc_overlaps(stepper, state);
        let overlap = o.max() * setup.l_mm;
        max_overlap_mm = max_overlap_mm.max(overlap);
        max_chord_mm = max_chord_mm.max(o.disc_beam_chord * setup.l_mm);
        max_outside_mm = max_outside_mm.max(outside_mm(setup, state));
        let system = stepper.system();
        let at_wall = system.bodies.iter().zip(&state.poses).any(|(b, p)| setup.env.touches_wall(b, p));
        let com = center_of_mass(state) * setup.l_mm;
        samples.push(Sample {
            curve: kind.label().to_string(),
            run,
            t_s: k as f64 * plan.sample_s(),
            n: c.count(),
            largest: c.largest(),
            clustered: c.clustered(),
            max_overlap_mm: overlap,
            at_wall,
            x_mm: com.x,
            y_mm: com.y,
        });
        Ok(())
    };
    let mut sampler = |seen: &driver::Sample<'_>| match seen.step % plan.sample_every {
        0 => match record(seen.state, seen.stepper, seen.step / plan.sample_every) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => ControlFlow::Break(e),
        },
        _ => ControlFlow::Continue(()),
    };
    let steps = plan.samples() * plan.sample_every;
    let schedule = Schedule::Steps { dt, mode: StepMode::Fixed, max_steps: Some(steps), until: None };
    let driven = drive(&mut stepper, &mut state, &schedule, &mut [&mut sampler])?;
    let failure = match driven.outcome {
        Outcome::Stopped(e) => return Err(e),
        Outcome::Finished => None,
        Outcome::Failed(e) => Some(format!("failed at t = {:.3} s: {e}", state.time * g.t_overdamped_s)),
    };
    let wall_s = start.elapsed().as_secs_f64();
    let simulated_s = state.time * g.t_overdamped_s;
    let clusters = state_clusters(setup, &state)?;
    Ok(Record {
        samples,
        clusters,
        max_overlap_mm,
        max_chord_mm,
        max_outside_mm,
        steps: stepper.steps,
        bridged: stepper.bridged_steps(),
        rejections: stepper.contact_rejections(),
        wall_s,
        simulated_s,
        tally: driven.tally,
        failure,
        final_state: state,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on failure
mod tests {
    use super::*;

    #[test]
    fn late_mean_takes_the_last_fraction_with_its_boundary_sample() {
        let t: Vec<f64> = (0..=8).map(f64::from).collect();
        let n: Vec<f64> = t.iter().map(|x| 10.0 * x).collect();
        // The last quarter of t ∈ [0, 8] is t ≥ 6: samples 6, 7, 8.
        assert!((late_mean(&t, &n, 0.25) - 70.0).abs() < 1e-12);
        assert!((late_mean(&t, &n, 1.0) - 40.0).abs() < 1e-12);
        assert!(late_mean(&[], &[], 0.25).is_nan());
        let plan = fig4cd::plan(120.0);
        assert_eq!(plan.samples(), 600);
    }

    fn shipped(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../worlds").join(name)
    }

    #[test]
    fn a_short_room_run_samples_every_step_it_should() {
        let setup = load_setup(&shipped("room_50_discs.toml"), 380.0, 0.5, 0.0, 2.0).unwrap();
        let plan =
            RoomPlan { dt_s: 5e-3, duration_s: 0.2, sample_every: 10, seed: 7, microbot_offset_mm: 30.0 };
        for kind in [Kind::Bucklebot, Kind::TwoMicrobots] {
            let record = simulate(&setup, kind, 0, &plan).unwrap();
            assert!(record.failure.is_none(), "{:?}", record.failure);
            // The start and every tenth step: 0, 0.05, …, 0.2 s.
            assert_eq!(record.samples.len(), plan.samples() + 1);
            assert!((record.simulated_s - plan.duration_s).abs() < 1e-9, "{}", record.simulated_s);
            let times: Vec<f64> = record.samples.iter().map(|s| s.t_s).collect();
            assert!(times.windows(2).all(|w| (w[1] - w[0] - plan.sample_s()).abs() < 1e-12), "{times:?}");
            // 50 discs, none lost; the robot has not had time to touch them much.
            assert!(record.samples.iter().all(|s| s.n >= 1 && s.n <= 50));
            assert!(record.max_outside_mm <= 0.0, "a disc left the room by {} mm", record.max_outside_mm);
        }
    }

    #[test]
    fn an_empty_world_is_refused_by_name() {
        let dir = std::env::temp_dir().join(format!("bucklebot-rooms-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("open.toml");
        std::fs::write(&path, "unit = \"mm\"\n").unwrap();
        let err = load_setup(&path, 380.0, 0.5, 0.0, 2.0).err().map(|e| e.to_string()).unwrap_or_default();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(err.contains("open.toml") && err.contains("no walls"), "{err}");
    }
}
