//! Shared definitions of the bucklebot benchmarks: the catalogue of cases that the criterion
//! binary (`benches/solvers.rs`) and the peer-timing program (`peers/peer_timing.rs`) both use,
//! paired with their exact answers where one exists (λ = 0: the pinned elastica).
//!
//! | item | what |
//! |---|---|
//! | [`STEADY_CASES`] | single steady solves (𝓕, λ) for `steady/cold` |
//! | [`SWEEP_CASES`] | 1000-point continuation sweeps for `steady/sweep_1000` |
//! | [`ONSET_LAMBDAS`] | λ values for `steady/onset` |
//! | [`PEER_FORCES`], [`PEER_LAMBDAS`] | the single solves compared with scipy |
//! | [`log_space`], [`median_seconds`], [`exact`] | helpers |
//! | [`DiscRoom`] | a noisy bucklebot among the 50 discs of `worlds/room_50_discs.toml` (Fig. 4c–d) for `sim/disc_room` |
//!
//! All quantities are dimensionless: 𝓕 = Fℓ²/B, λ = L/ℓ.

use bucklebot_analytic::pinned::{self, PinnedSteady};
use std::time::Instant;

/// One steady solve: force 𝓕, length ratio λ, first mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyCase {
    /// Benchmark id (ASCII, used as criterion's directory name).
    pub name: &'static str,
    /// 𝓕 = Fℓ²/B.
    pub force: f64,
    /// λ = L/ℓ.
    pub lambda: f64,
}

/// The single solves of `steady/cold`: near onset, the paper's plateau and its high-force end.
pub const STEADY_CASES: &[SteadyCase] = &[
    SteadyCase { name: "F20_lambda0", force: 20.0, lambda: 0.0 },
    SteadyCase { name: "F100_lambda0.3", force: 100.0, lambda: 0.3 },
    SteadyCase { name: "F1000_lambda1", force: 1000.0, lambda: 1.0 },
];

/// A continuation sweep over log-spaced forces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepCase {
    /// Benchmark id.
    pub name: &'static str,
    /// λ = L/ℓ.
    pub lambda: f64,
    /// First force 𝓕.
    pub from: f64,
    /// Last force 𝓕.
    pub to: f64,
    /// Number of forces.
    pub points: usize,
}

impl SweepCase {
    /// The forces of the sweep, in order.
    pub fn forces(&self) -> Vec<f64> {
        log_space(self.from, self.to, self.points)
    }
}

/// The sweeps of `steady/sweep_1000`: 1000 forces log-spaced from 10 to 1000.
pub const SWEEP_CASES: &[SweepCase] = &[
    SweepCase { name: "lambda0", lambda: 0.0, from: 10.0, to: 1000.0, points: 1000 },
    SweepCase { name: "lambda0.3", lambda: 0.3, from: 10.0, to: 1000.0, points: 1000 },
];

/// λ values of `steady/onset` (discrete onset force).
pub const ONSET_LAMBDAS: &[f64] = &[0.0, 0.3, 1.0];

/// Forces of the single solves compared with scipy (each at every λ of [`PEER_LAMBDAS`]).
pub const PEER_FORCES: &[f64] = &[12.0, 20.0, 50.0, 100.0, 300.0, 1000.0];

/// λ values of the scipy comparison (λ = 0 has the exact elliptic solution).
pub const PEER_LAMBDAS: &[f64] = &[0.0, 0.3];

pub use bucklebot_elastica::continuation::log_space;

/// The exact first-mode steady state at λ = 0 (`None` for λ ≠ 0, where no closed form exists,
/// or below onset, where the beam is straight and [`pinned::steady`] gives ψ = 0).
pub fn exact(force: f64, lambda: f64) -> Option<PinnedSteady> {
    if lambda == 0.0 {
        pinned::steady(force, 1).ok()
    } else {
        None
    }
}

/// Median wall time in seconds of one call of `f`, over `batches` batches of `per_batch`
/// calls each (the time of a batch divided by `per_batch`). One untimed call warms caches.
pub fn median_seconds<T>(batches: usize, per_batch: usize, mut f: impl FnMut() -> T) -> f64 {
    let per_batch = per_batch.max(1);
    std::hint::black_box(f());
    let times: Vec<f64> = (0..batches.max(1))
        .map(|_| {
            let start = Instant::now();
            for _ in 0..per_batch {
                std::hint::black_box(f());
            }
            start.elapsed().as_secs_f64() / per_batch as f64
        })
        .collect();
    bucklebot_experiments::stats::median(&times)
}

/// The paper's microbots (`MicrobotSpec::paper()`, D_r = 1/1.3 s) on a polyester beam of the
/// middle thickness (0.191 mm, width 10 mm) whose length gives 𝓕 = `force`: the dimensionless
/// microbot and the groups (T_o etc.).
pub fn paper_bucklebot(force: f64) -> (bucklebot_sim::BodyParams, bucklebot_microbot::Groups) {
    let spec = bucklebot_microbot::MicrobotSpec::paper();
    let thickness = bucklebot_elastica::beam::PAPER_THICKNESSES_M[1];
    let b = bucklebot_elastica::beam::YOUNGS_MODULUS_PA
        * bucklebot_elastica::beam::BEAM_WIDTH_M
        * thickness.powi(3)
        / 12.0;
    let length = (force * b / spec.active_force_n).sqrt();
    let groups = spec.groups(length, b).unwrap_or_else(|e| panic!("paper groups: {e}"));
    (bucklebot_sim::BodyParams::from_groups(&groups), groups)
}

/// Target 𝓕 of the disc-room case (the paper's Fig. 4c–d bucklebot).
pub const DISC_ROOM_FORCE: f64 = 380.0;
/// Physical time step of the disc-room case, s (the step of `xtask reproduce fig4cd`).
pub const DISC_ROOM_DT_S: f64 = 5e-3;

/// A noisy bucklebot of the paper's microbots among the 50 movable discs of
/// `worlds/room_50_discs.toml` (600 × 600 mm), set up as `xtask reproduce fig4cd` does: the
/// thinnest shim (0.102 mm) with ℓ = √(𝓕B/F) rounded to a mm (the shim `paper::beam_for_force`
/// picks at 𝓕 ≈ 380), the contact degree of 𝓕 (`bucklebot_sim::contact_degree`), discs with the drag and mass given here,
/// the bucklebot settled on its arch and started at the room's centre.
#[derive(Debug)]
pub struct DiscRoom {
    /// The stepper (noise stream `(seed, 0)`), in the room.
    pub stepper: bucklebot_sim::Stepper,
    /// The state.
    pub state: bucklebot_sim::State,
    /// Time step, T_o.
    pub dt: f64,
    /// The groups (T_o in seconds etc.).
    pub groups: bucklebot_microbot::Groups,
}

impl DiscRoom {
    /// The case at `force` with disc drag `disc_drag` (in units of the microbot drag γ) and disc
    /// mass `disc_mass` (in units of the microbot mass M, converted to the stepper's γT_o by
    /// ζ⁻²), noise seed `seed`, heading `heading` (rad).
    pub fn new(
        force: f64,
        disc_drag: f64,
        disc_mass: f64,
        seed: u64,
        heading: f64,
    ) -> Result<Self, Box<dyn std::error::Error>> {
        let spec = bucklebot_microbot::MicrobotSpec::paper();
        let thickness = bucklebot_elastica::beam::PAPER_THICKNESSES_M[0];
        let b = bucklebot_elastica::beam::YOUNGS_MODULUS_PA
            * bucklebot_elastica::beam::BEAM_WIDTH_M
            * thickness.powi(3)
            / 12.0;
        let length_mm = ((force * b / spec.active_force_n).sqrt() * 1e3).round();
        let groups = spec.groups(length_mm * 1e-3, b)?;
        let world = bucklebot_contact::paper::room_50_discs()?.in_beam_lengths(length_mm)?;
        let config = bucklebot_sim::StepperConfig::for_contact(groups.force);
        Self::in_world(groups, world, config, disc_drag, disc_mass, seed, heading)
    }

    /// The case with the groups, world (beam lengths) and stepper settings given (the discs'
    /// drag and mass are set as in [`DiscRoom::new`]).
    #[allow(clippy::too_many_arguments)]
    pub fn in_world(
        groups: bucklebot_microbot::Groups,
        mut world: bucklebot_contact::World,
        config: bucklebot_sim::StepperConfig,
        disc_drag: f64,
        disc_mass: f64,
        seed: u64,
        heading: f64,
    ) -> Result<Self, Box<dyn std::error::Error>> {
        let body = bucklebot_sim::BodyParams::from_groups(&groups);
        let length_mm = groups.beam_length_m * 1e3;
        let mass = disc_mass / (groups.zeta * groups.zeta);
        for d in &mut world.discs {
            d.drag = disc_drag;
            d.mass = mass;
        }
        let env = bucklebot_sim::Environment::for_lambda(world, groups.lambda)?;
        let center = nalgebra::Vector2::new(300.0, 300.0) / length_mm;
        let settled = bucklebot_sim::launch::settled_bucklebot(body, config, 30.0, center, heading)?;
        let stepper =
            bucklebot_sim::Stepper::new(bucklebot_sim::System::bucklebot(body), config, Some((seed, 0)))?
                .with_environment(env);
        let state = stepper.adopt(settled);
        Ok(Self { stepper, state, dt: DISC_ROOM_DT_S / groups.t_overdamped_s, groups })
    }

    /// The default case ([`DISC_ROOM_FORCE`], disc drag 0.5 γ, overdamped discs, heading 0.3)
    /// with noise seed `seed`, run for `warm_up_s` seconds; if a step fails, the next seed is
    /// tried (up to 20 seeds). Returns the room and the seed used.
    pub fn warmed(seed: u64, warm_up_s: f64) -> Result<(Self, u64), Box<dyn std::error::Error>> {
        let mut last = String::new();
        for s in seed..seed + 20 {
            let mut room = Self::new(DISC_ROOM_FORCE, 0.5, 0.0, s, 0.3)?;
            match room.run(warm_up_s) {
                Ok(()) => return Ok((room, s)),
                Err(e) => last = e.to_string(),
            }
        }
        Err(format!("20 seeds from {seed} failed during the warm-up; last: {last}").into())
    }

    /// Advances by `seconds` of physical time in fixed noisy steps.
    pub fn run(&mut self, seconds: f64) -> Result<(), bucklebot_sim::SimError> {
        let steps = (seconds / (self.groups.t_overdamped_s * self.dt)).round() as usize;
        for _ in 0..steps {
            self.stepper.step(&mut self.state, self.dt)?;
        }
        Ok(())
    }
}
