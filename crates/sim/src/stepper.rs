//! The implicit (backward Euler) time step of a coupled system, overdamped or inertial.
//!
//! Unknowns at the new time: for each beam θ on the Chebyshev nodes and n; for each body its
//! position x and angle ψ. One monolithic Newton solve per step (dense LU, `bucklebot_elastica::dense`) of
//!
//! ```text
//! ζ⁻²(x − x_old − Δt v_old)/Δt + x − x_old = Δt (𝓕 e_∥ + Σ R) + Δξ
//! (λ²/12)[ζ⁻²(ψ − ψ_old − Δt ω_old)/Δt + ψ − ψ_old] = Δt Σ ((λ/2) e_∥ × R + Q) + (λ²/12) Δψ_noise
//! θ'' − n_x sin θ + n_y cos θ = η (θ − θ_old) / Δt        (interior nodes)
//! ```
//!
//! (ζ⁻² = [`crate::BodyParams::inertia`], 0 for the overdamped form) with the clamps of MODEL.md §4 (R = n(0), Q = m(0) on the body at a beam start;
//! R = −n(1), Q = −m(1) on the body at a beam end) and the closure ∫e_t ds = r(1) − r(0).
//!
//! * **Small λ.** The rotational equation is implicit in ψ; at λ = 0 it becomes the constraint
//!   Q = 0 (pinned end) and the step stays well posed.
//! * **Snap-through.** η is a small, documented beam drag on the tangent angle (default 1e-4 in
//!   units of B·T_o/ℓ). It leaves steady states unchanged (θ̇ = 0 there) and makes the beam's
//!   shape a dynamic unknown, so that where the quasi-static branch folds the beam snaps over a
//!   time of order η instead of the solve failing.
//! * **Noise.** The random torque (λ²/12)Δψ_noise with Δψ_noise = ω_b Δt + √(2 D_r Δt) ξ gives a
//!   free microbot exactly the rotational diffusion D_r; translational kicks √(2 D_t Δt) ξ.
//!   With [`crate::BodyParams::noise_correlation`] τ_n > 0 the random part of Δψ_noise is instead the
//!   step's integral of an Ornstein–Uhlenbeck angular velocity (`correlated_rotation`).

use crate::contact::assemble::{ContactFrame, Scratch};
use crate::contact::chain::Chain;
use crate::contact::discs::{self, BotsAfter};
use crate::contact::guard;
use crate::contact::prims::{HeldSlips, Prim, Scene, Snapshot};
use crate::contact::{self, ContactLaws, Environment, JacAdd};
use crate::error::SimError;
use crate::layout::Layout;
use crate::system::{Anchor, BeamLink, State, System};
use bucklebot_contact::geometry::{Aabb, Capsule, Disc};
use bucklebot_contact::loads::Motion;
use bucklebot_elastica::cheb::Cheb;
use bucklebot_elastica::dense::{DenseLu, LuFactors, MatrixFill};
use bucklebot_elastica::newton::{newton_with, trial_point, NewtonOptions, NewtonScratch, NewtonSystem};
use bucklebot_elastica::SolverStats;
use bucklebot_microbot::noise::{NoiseStream, StreamPosition};
use bucklebot_microbot::Pose;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::f64::consts::PI;

/// Smallest friction regularization speed in a world, as a fraction of the fastest free speed
/// (see [`Stepper::with_environment`]).
pub const MIN_SLIP_FRACTION: f64 = 0.01;

/// Newton iteration limit per step for runs in a world ([`StepperConfig::for_contact`]): a
/// beam pinched in a slit or a corner can need far more updates than free motion, because
/// Newton's trust radius, depth filter and stick zone shorten most of its updates (each about
/// as often: [`Stepper::newton_limits`]; at 30 iterations, noisy bucklebots folded into a slit
/// 0.3–0.4 ℓ wide failed steps in `crates/sim/tests/suite/stress.rs`; at 100 those did not). The
/// median step is unaffected (4–5 iterations).
pub const CONTACT_MAX_ITER: usize = 100;

/// The trust radii (contact radii) of the last resort of [`Stepper::step`], tried in turn.
pub const OTHER_TRUST_RADII: &[f64] = &[1.0, 4.0];

/// The discs' positions and velocities at the end of a step.
type DiscMotion = (Vec<Vector2<f64>>, Vec<Vector2<f64>>);

/// Tuning knobs of the stepper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepperConfig {
    /// Chebyshev degree of each beam. Default 14 (a released bucklebot settles on the elastica
    /// steady ψ to about 2e-7, see `docs/SIMULATION.md`).
    pub degree: usize,
    /// Beam drag η on θ (units B·T_o/ℓ). Default 1e-4.
    pub beam_drag: f64,
    /// Newton tolerance on the update (max-norm; with the kept Jacobian, on the estimated
    /// distance to the solution). Default 1e-8, far below the O(Δt) error of the step.
    pub tol: f64,
    /// Newton iteration limit per step. Default 30 ([`CONTACT_MAX_ITER`] in a world).
    pub max_iter: usize,
    /// Modified Newton (keep the Jacobian within a step). Default true.
    pub reuse_jacobian: bool,
}

impl Default for StepperConfig {
    fn default() -> Self {
        Self { degree: 14, beam_drag: 1e-4, tol: 1e-8, max_iter: 30, reuse_jacobian: true }
    }
}

/// The Chebyshev degree that resolves a beam in contact for microbots of free force 𝓕:
/// N = max(14, ⌈(π/4)√(2𝓕)⌉), i.e. the nodes at mid-beam (spacing π/(2N)) at most two elastic
/// lengths √(B/F) apart at the structure's whole push 2𝓕 — the shortest bend a contact force of
/// that size can impose. Free-space runs keep the default 14 (a released bucklebot settles on the
/// elastica's steady state to 2·10⁻⁷ at 𝓕 ≤ 1000); in contact at 𝓕 ≈ 560 degree 14 lets a beam
/// pressed into a corner take shapes it cannot represent (kinks whose neighbouring points touch,
/// and failed steps), which degree 24 and above do not (docs/CONTACT.md, "Resolution").
pub fn contact_degree(force: f64) -> usize {
    let n = (0.25 * PI * (2.0 * force.max(0.0)).sqrt()).ceil();
    if n.is_finite() {
        (n as usize).clamp(14, 256)
    } else {
        14
    }
}

impl StepperConfig {
    /// The default knobs with the Chebyshev degree of [`contact_degree`] for microbots of free
    /// force `force` (𝓕) and [`CONTACT_MAX_ITER`] Newton iterations: for runs in a world.
    pub fn for_contact(force: f64) -> Self {
        Self { degree: contact_degree(force), max_iter: CONTACT_MAX_ITER, ..Self::default() }
    }

    /// Checks the knobs.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(4..=256).contains(&self.degree) {
            return Err(SimError::InvalidParameter {
                name: "degree",
                value: self.degree as f64,
                reason: "must be in 4..=256",
            });
        }
        if !(self.beam_drag.is_finite() && self.beam_drag >= 0.0) {
            return Err(SimError::InvalidParameter {
                name: "beam_drag",
                value: self.beam_drag,
                reason: "must be >= 0",
            });
        }
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(SimError::InvalidParameter { name: "tol", value: self.tol, reason: "must be > 0" });
        }
        if self.max_iter == 0 {
            return Err(SimError::InvalidParameter { name: "max_iter", value: 0.0, reason: "must be >= 1" });
        }
        Ok(())
    }
}

/// Random increments of one body over one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Kick {
    /// Translational kick Δξ (ℓ).
    pub dx: Vector2<f64>,
    /// Angle increment of the random torque and bias, Δψ_noise (rad).
    pub dpsi: f64,
}

/// Advances a [`System`] in time.
#[derive(Debug)]
pub struct Stepper {
    system: System,
    config: StepperConfig,
    cheb: Cheb,
    lu: DenseLu,
    scratch: NewtonScratch,
    x: Vec<f64>,
    /// The unknowns at the start of the step (kept buffer for the guess check).
    start: Vec<f64>,
    noise: Option<Vec<NoiseStream>>,
    /// Each body's random angular velocity where its noise is correlated
    /// ([`BodyParams::noise_correlation`] > 0): `None` until its first draw (white noise keeps
    /// `None`).
    noise_rates: Vec<Option<f64>>,
    kicks: Vec<Kick>,
    /// Deterministic part of each body's last velocity, (Δx − Δξ)/Δt and (Δψ − Δψ_noise)/Δt, and
    /// the time it was recorded at: the predictor of the next step (the raw velocity of a noisy
    /// step is dominated by its random kick and predicts badly).
    drift: Vec<(Vector2<f64>, f64)>,
    drift_time: f64,
    bridged: usize,
    /// Steps that only the last resort solved ([`Stepper::other_path_steps`]).
    other_paths: usize,
    /// Steps that only the last resort with friction held solved
    /// ([`Stepper::held_friction_steps`]).
    held_friction: usize,
    /// Whether the solves hold friction at `held_slips` (the last resort's last path).
    hold_friction: bool,
    /// The slips friction is held at in such a solve (from the step's predictor).
    held_slips: HeldSlips,
    /// Tests only: the default trust radius's solves fail (to reach the last resort), or every
    /// solve fails.
    #[cfg(test)]
    fail_default_path: bool,
    #[cfg(test)]
    fail_every_path: bool,
    /// Tests only: every solve with implicit friction fails (to reach the held-friction path).
    #[cfg(test)]
    fail_implicit_friction: bool,
    /// Tests only: the slips a held-friction solve uses instead of its predictor's.
    #[cfg(test)]
    held_override: Option<HeldSlips>,
    env: Option<Environment>,
    cum: Vec<f64>,
    layout: Layout,
    /// The contact chain of the beams (with an environment).
    chain: Option<Chain>,
    /// The configuration at the start of the step (with an environment).
    old_snap: Snapshot,
    old_discs: Vec<Disc>,
    old_disc_velocities: Vec<Vector2<f64>>,
    contact_scratch: RefCell<Scratch>,
    guard_scratch: RefCell<GuardScratch>,
    /// Whether the start state was checked for overlaps.
    start_checked: bool,
    /// Converged steps rejected as far roots ([`Stepper::far_roots`]).
    far_roots: usize,
    /// The step size of the last converged solve whose factorization the LU still holds (in a
    /// world: the next step's first update uses it).
    lu_dt: Option<f64>,

    /// Steps rejected by the contact checks (tunnelling guard, disc solve) and redone smaller.
    contact_rejections: usize,
    /// Accepted solves by their number of Newton iterations (index = iterations; a step split
    /// by its Brownian bridge counts each of its parts).
    iteration_counts: Vec<u64>,
    /// Statistics summed over all steps.
    pub stats: SolverStats,
    /// Steps taken (accepted).
    pub steps: usize,
}

impl Stepper {
    /// A stepper for `system`; with `noise = Some((seed, run))` each body `i` draws from the
    /// stream `(seed, run, i)`, so a run is reproducible whatever the thread it runs on.
    pub fn new(system: System, config: StepperConfig, noise: Option<(u64, u64)>) -> Result<Self, SimError> {
        system.validate()?;
        config.validate()?;
        let cheb = Cheb::new(config.degree, 0.0, 1.0);
        let m = system.beams.len() * (config.degree + 3) + 3 * system.bodies.len();
        let noise = noise.map(|(seed, run)| {
            (0..system.bodies.len()).map(|i| NoiseStream::new(seed, run, i as u64)).collect()
        });
        let k = system.bodies.len();
        let system_beams = system.beams.len();
        Ok(Self {
            system,
            config,
            lu: DenseLu::new(m),
            scratch: NewtonScratch::default(),
            x: vec![0.0; m],
            start: vec![0.0; m],
            noise,
            noise_rates: vec![None; k],
            kicks: vec![Kick::default(); k],
            drift: vec![(Vector2::zeros(), 0.0); k],
            drift_time: f64::NAN,
            bridged: 0,
            other_paths: 0,
            held_friction: 0,
            hold_friction: false,
            held_slips: HeldSlips::new(),
            #[cfg(test)]
            fail_default_path: false,
            #[cfg(test)]
            fail_every_path: false,
            #[cfg(test)]
            fail_implicit_friction: false,
            #[cfg(test)]
            held_override: None,
            cum: contact::cumulative_matrix(&cheb),
            layout: Layout::new(config.degree + 1, system_beams, k),
            cheb,
            env: None,
            chain: None,
            old_snap: Snapshot::default(),
            old_discs: Vec::new(),
            old_disc_velocities: Vec::new(),
            contact_scratch: RefCell::new(Scratch::default()),
            guard_scratch: RefCell::new(GuardScratch::default()),
            start_checked: false,
            far_roots: 0,
            lu_dt: None,
            contact_rejections: 0,
            iteration_counts: Vec::new(),
            stats: SolverStats::default(),
            steps: 0,
        })
    }

    /// The same stepper in a world: walls, movable discs, and contact of the microbots and the
    /// beams with them, with each other and with themselves (see [`crate::contact`]). States from
    /// [`Stepper::initial_state`] then carry the discs.
    ///
    /// Unless [`Environment::set_laws`] was called, the contact laws are sized for the system
    /// ([`ContactLaws::sized`]): the design force is the push of all its microbots Σ𝓕 (2𝓕 for
    /// a bucklebot), which a rigid contact carries at 1 % of the microbot width and a beam
    /// contact at half the beam's contact radius, both quadratic up to there.
    ///
    /// Friction's regularization speed v_ε is raised to at least [`MIN_SLIP_FRACTION`] of the
    /// fastest free speed 𝓕 of the system: sliding at the walls, at speeds of order 𝓕, feels the
    /// full Coulomb force either way, and a sharper regularization only makes the stick zone
    /// steeper for Newton.
    pub fn with_environment(mut self, mut env: Environment) -> Self {
        let fastest = self.system.bodies.iter().map(|b| b.force).fold(0.0, f64::max);
        let push: f64 = self.system.bodies.iter().map(|b| b.force).sum();
        let floor = MIN_SLIP_FRACTION * fastest;
        if env.world().params.slip_velocity < floor {
            env.set_slip_velocity(floor);
        }
        if !env.laws_are_set() {
            if let Ok(laws) = ContactLaws::sized(push, env.microbot_width, env.beam_radius) {
                env.set_laws(laws);
            }
        }
        self.chain = Some(Chain::new(&self.cheb, &self.cum, env.beam_radius));
        self.env = Some(env);
        self
    }

    /// The environment, if any.
    pub fn environment(&self) -> Option<&Environment> {
        self.env.as_ref()
    }

    /// Steps rejected by the contact checks (a wall cutting a body, beam or disc path, or a
    /// failed disc solve) and redone smaller.
    pub fn contact_rejections(&self) -> usize {
        self.contact_rejections
    }

    /// Accepted solves by their number of Newton iterations: entry k counts the solves that took
    /// k iterations (a step split by its Brownian bridge counts each of its parts).
    pub fn iteration_counts(&self) -> &[u64] {
        &self.iteration_counts
    }

    /// The median number of Newton iterations of the accepted solves (NaN before the first).
    pub fn median_iterations(&self) -> f64 {
        median_of_counts(&self.iteration_counts)
    }

    /// Converged steps rejected as far roots (a beam crumpled in one step) and redone smaller:
    /// see [`Stepper::step`] (not counted in [`Stepper::contact_rejections`]).
    pub fn far_roots(&self) -> usize {
        self.far_roots
    }

    /// Everything the stepper carries from one step to the next besides the [`State`]: the
    /// noise streams' positions, the drift predictor, the factorization a world's next step
    /// starts from, and the counters. [`Stepper::restore`] on a stepper built the same way
    /// (same system, configuration, noise id and environment) continues bit for bit as this
    /// one would: a run resumed from a checkpoint equals an uninterrupted one.
    pub fn checkpoint(&self) -> StepperCheckpoint {
        StepperCheckpoint {
            noise: self.noise.as_ref().map(|streams| streams.iter().map(NoiseStream::position).collect()),
            noise_rates: self.noise_rates.clone(),
            drift: self.drift.clone(),
            drift_time: self.drift_time,
            bridged: self.bridged,
            other_paths: self.other_paths,
            held_friction: self.held_friction,
            far_roots: self.far_roots,
            contact_rejections: self.contact_rejections,
            iteration_counts: self.iteration_counts.clone(),
            stats: self.stats,
            steps: self.steps,
            start_checked: self.start_checked,
            factorization: self.lu_dt.map(|dt| (dt, self.lu.factors())),
        }
    }

    /// Puts back what [`Stepper::checkpoint`] took. Errors, changing nothing, if the checkpoint
    /// does not fit this stepper (noise on one side only, another number of bodies, another
    /// order of the factorization).
    pub fn restore(&mut self, checkpoint: &StepperCheckpoint) -> Result<(), SimError> {
        let misfit =
            |reason: &'static str| SimError::InvalidParameter { name: "checkpoint", value: f64::NAN, reason };
        match (&self.noise, &checkpoint.noise) {
            (Some(streams), Some(positions)) if streams.len() == positions.len() => {}
            (None, None) => {}
            _ => return Err(misfit("its noise streams do not match the stepper's")),
        }
        if checkpoint.drift.len() != self.drift.len()
            || !(checkpoint.noise_rates.is_empty() || checkpoint.noise_rates.len() == self.noise_rates.len())
        {
            return Err(misfit("its number of bodies is not the stepper's"));
        }
        if let Some((_, factors)) = &checkpoint.factorization {
            if !self.lu.set_factors(factors) {
                return Err(misfit(
                    "its factorization is not of the stepper's order, or its permutation is not one",
                ));
            }
        }
        if let (Some(streams), Some(positions)) = (&mut self.noise, &checkpoint.noise) {
            for (stream, position) in streams.iter_mut().zip(positions) {
                stream.seek(position);
            }
        }
        self.noise_rates = if checkpoint.noise_rates.is_empty() {
            vec![None; self.noise_rates.len()]
        } else {
            checkpoint.noise_rates.clone()
        };
        self.drift.clone_from(&checkpoint.drift);
        self.drift_time = checkpoint.drift_time;
        self.bridged = checkpoint.bridged;
        self.other_paths = checkpoint.other_paths;
        self.held_friction = checkpoint.held_friction;
        self.far_roots = checkpoint.far_roots;
        self.contact_rejections = checkpoint.contact_rejections;
        self.iteration_counts.clone_from(&checkpoint.iteration_counts);
        self.stats = checkpoint.stats;
        self.steps = checkpoint.steps;
        self.start_checked = checkpoint.start_checked;
        self.lu_dt = checkpoint.factorization.as_ref().map(|(dt, _)| *dt);
        Ok(())
    }

    /// The beams' contact chains at `state` (points evenly spaced in arc length, as the contact
    /// model sees the beams; see [`crate::contact`]); empty without an environment.
    pub fn chain_points(&self, state: &State) -> Vec<Vec<Vector2<f64>>> {
        match (&self.env, &self.chain) {
            (Some(env), Some(chain)) => Snapshot::of_state(&self.system, env, chain, state).chains,
            _ => Vec::new(),
        }
    }

    /// Arc lengths of the contact chain's points (empty without an environment).
    pub fn chain_arc_lengths(&self) -> &[f64] {
        self.chain.as_ref().map_or(&[], |c| &c.s)
    }

    /// Checks `state` against the world: no microbot, beam or disc overlapping a wall, a disc,
    /// another microbot, or (for a beam) itself, beyond the depth its contact law reaches at its
    /// design force, and nothing lying across anything. The first step of a stepper checks its
    /// state this way. Without an environment, `Ok`.
    pub fn check_overlaps(&self, state: &State) -> Result<(), SimError> {
        let (Some(env), Some(chain)) = (&self.env, &self.chain) else { return Ok(()) };
        self.check_state(state)?;
        let snap = Snapshot::of_state(&self.system, env, chain, state);
        let discs = env.discs(state);
        let still = vec![Vector2::zeros(); discs.len()];
        let laws = env.laws();
        let scene = Scene {
            env,
            system: &self.system,
            chain,
            laws: &laws,
            old: &snap,
            discs: &discs,
            disc_velocities: &still,
            dt: 1.0,
            held: None,
        };
        let mut prims = Vec::new();
        scene.collect(&snap, &mut prims);
        // Discs against walls and each other (not primitives of the bots' solve). The first
        // overlap in the order (disc d, then its walls, then the discs e > d) is reported.
        let allowed = env.design_depth(false);
        let pair = first_disc_overlap(&discs, allowed);
        for (d, disc) in discs.iter().enumerate() {
            for (w, wall) in env.world().walls.iter().enumerate() {
                let depth = bucklebot_contact::geometry::disc_segment(disc, wall).depth;
                if depth > allowed {
                    return Err(SimError::Overlap {
                        what: format!("disc {d}"),
                        with: format!("wall {w}"),
                        depth,
                    });
                }
            }
            if let Some((_, e, depth)) = pair.filter(|p| p.0 == d) {
                return Err(SimError::Overlap {
                    what: format!("disc {d}"),
                    with: format!("disc {e}"),
                    depth,
                });
            }
        }
        guard::check_start(&scene, &snap, &prims).map_err(|(what, with, depth)| SimError::Overlap {
            what,
            with,
            depth,
        })
    }

    /// The system.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// The configuration.
    pub fn config(&self) -> &StepperConfig {
        &self.config
    }

    /// Arc lengths of the beam nodes.
    pub fn nodes(&self) -> &[f64] {
        &self.cheb.nodes
    }

    /// Chebyshev data of the beams (nodes, differentiation, quadrature).
    pub fn cheb(&self) -> &Cheb {
        &self.cheb
    }

    /// A state with the given poses and straight (linearly interpolated) beams, then relaxed:
    /// each beam is solved for equilibrium with the bodies held fixed.
    pub fn initial_state(&mut self, poses: Vec<Pose>) -> Result<State, SimError> {
        let mut state = State::with_poses(&self.system, poses, &self.cheb.nodes)?;
        if let Some(env) = &self.env {
            state.discs = env.world().discs.iter().map(|d| d.disc.center).collect();
            state.disc_velocities = vec![Vector2::zeros(); state.discs.len()];
        }
        Ok(state)
    }

    /// Draws this step's kicks (zero without noise).
    fn draw_kicks(&mut self, dt: f64) {
        for (i, kick) in self.kicks.iter_mut().enumerate() {
            let body = &self.system.bodies[i];
            *kick = match self.noise.as_mut() {
                Some(streams) => {
                    let s = &mut streams[i];
                    let random = if body.noise_correlation > 0.0 {
                        correlated_rotation(
                            &mut self.noise_rates[i],
                            s,
                            body.rot_diffusion,
                            body.noise_correlation,
                            dt,
                        )
                    } else {
                        (2.0 * body.rot_diffusion * dt).sqrt() * s.standard_normal()
                    };
                    let dpsi = body.bias_rate * dt + random;
                    let (a, b) = s.normal_pair();
                    let dx = (2.0 * body.trans_diffusion * dt).sqrt() * Vector2::new(a, b);
                    Kick { dx, dpsi }
                }
                None => Kick { dx: Vector2::zeros(), dpsi: body.bias_rate * dt },
            };
        }
    }

    /// One backward-Euler step of size `dt` (T_o), drawing fresh noise.
    ///
    /// If the Newton solve fails, the step is redone as two half steps whose kicks are the
    /// Brownian bridge of this step's kicks (the random part of each half is drawn conditioned on
    /// the whole: mean half the kick, variance D·Δt/2), recursively down to Δt·2⁻²⁰. The path of
    /// the noise is the same, only resolved more finely, and the extra normals come from the
    /// body's own stream, so the run stays reproducible.
    ///
    /// In a world, a step that fails at every split gets a last resort: the state and the
    /// stepper go back to the step's start (as its first, full-size attempt left the stepper:
    /// without the last step's factorization), and the step and its splits are tried again with
    /// other trust radii for Newton ([`OTHER_TRUST_RADII`], [`Stepper::other_path_steps`]), then
    /// once more with friction held at the slips of each solve's predictor, which is another
    /// system ([`Stepper::held_friction_steps`]). If those fail too, the state is put back where
    /// the default path gave up and the error says why the full step failed first, what the
    /// splits last met and that the resort failed.
    pub fn step(&mut self, state: &mut State, dt: f64) -> Result<SolverStats, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::InvalidParameter {
                name: "dt",
                value: dt,
                reason: "must be finite and > 0",
            });
        }
        self.check_state(state)?;
        self.check_start(state)?;
        self.draw_kicks(dt);
        // The common case takes no copy of the kicks; only a failed step is bridged.
        match self.solve_step(state, dt) {
            Ok(stats) => Ok(stats),
            Err(first) => {
                let kicks = self.kicks.clone();
                let start = self.env.is_some().then(|| (state.clone(), self.checkpoint()));
                let error = match self.bridge(state, dt, &kicks, 0) {
                    Ok(stats) => return Ok(stats),
                    Err(e) => e.with_first_failure(dt, &first),
                };
                let Some((start, before)) = start else { return Err(error) };
                // Where the default path gave up, for the error (a failed run's last state).
                let (failed, after) = (state.clone(), self.checkpoint());
                match self.other_paths(state, dt, &kicks, &start, &before) {
                    Some(stats) => Ok(stats),
                    None => {
                        state.clone_from(&failed);
                        self.restore_keeping_counts(&after);
                        Err(error.with_last_resort())
                    }
                }
            }
        }
    }

    /// [`Stepper::restore`] of this stepper's own checkpoint, keeping the counts of the attempts
    /// made since (splits, refused steps, far roots): what the last resort undoes.
    fn restore_keeping_counts(&mut self, checkpoint: &StepperCheckpoint) {
        let counts = (self.bridged, self.contact_rejections, self.far_roots);
        // A checkpoint of this stepper always fits it (same streams, bodies and order).
        if self.restore(checkpoint).is_err() {
            unreachable!("a checkpoint of this stepper did not fit it");
        }
        (self.bridged, self.contact_rejections, self.far_roots) = counts;
    }

    /// The last resort of a contact step that failed at full size and at every split: the
    /// same step and splits again from its start, with Newton's trust radius at each of
    /// [`OTHER_TRUST_RADII`] instead of [`guard::TRUST_RADII`]. In a wrapped or folded beam
    /// Newton's path is erratic: which trust radius reaches a root varies from step to step
    /// (docs/CONTACT.md, "Known failures"). There the root is the same system's, checked as
    /// every root is (guard, far roots); only the path to it differs. The last path solves
    /// another system: friction held at the slips of each solve's predictor (see
    /// [`Stepper::held_friction_steps`]), its root checked by the same guard (without the slip
    /// filter, which has nothing to hold) and far-root test. Each path starts from the
    /// state and stepper after the default path's first, full-size attempt, so without the last
    /// step's factorization (cold, from the predicted guess). `None` if every path fails; the
    /// caller then puts back where the default path gave up.
    fn other_paths(
        &mut self,
        state: &mut State,
        dt: f64,
        kicks: &[Kick],
        start: &State,
        before: &StepperCheckpoint,
    ) -> Option<SolverStats> {
        for &radii in OTHER_TRUST_RADII {
            // What the failed attempts did is undone (their counts are kept).
            self.restore_keeping_counts(before);
            state.clone_from(start);
            self.kicks.copy_from_slice(kicks);
            self.guard_scratch.borrow_mut().trust_radii = Some(radii);
            let result = match self.solve_step(state, dt) {
                Ok(stats) => Ok(stats),
                Err(_) => self.bridge(state, dt, kicks, 0),
            };
            self.guard_scratch.borrow_mut().trust_radii = None;
            if let Ok(stats) = result {
                self.other_paths += 1;
                return Some(stats);
            }
        }
        // The last path: friction held at the slips of each solve's predictor.
        self.restore_keeping_counts(before);
        state.clone_from(start);
        self.kicks.copy_from_slice(kicks);
        self.hold_friction = true;
        let result = match self.solve_step(state, dt) {
            Ok(stats) => Ok(stats),
            Err(_) => self.bridge(state, dt, kicks, 0),
        };
        self.hold_friction = false;
        let stats = result.ok()?;
        self.other_paths += 1;
        self.held_friction += 1;
        Some(stats)
    }

    /// The slips at which a solve with friction held evaluates each contact's friction: those of
    /// the move from the start of the step to Newton's first guess (the predictor: the bodies'
    /// last drift and this step's kicks; the start itself, so no friction, when the guard refused
    /// the prediction). Friction is then explicit in the slip velocity, and implicit in the
    /// normal force and the geometry.
    fn hold_slips_at_guess(&mut self, dt: f64) {
        #[cfg(test)]
        if let Some(held) = &self.held_override {
            self.held_slips.clone_from(held);
            return;
        }
        let mut held = std::mem::take(&mut self.held_slips);
        held.clear();
        let laws = self.env.as_ref().map(Environment::laws);
        if let Some((guess, scene)) = laws.as_ref().and_then(|laws| self.scene_at_x(laws, dt)) {
            let mut prims = Vec::new();
            scene.collect_swept(&self.old_snap, &guess, &mut prims);
            for prim in prims {
                let (_, slip, _) = scene.kinematics(&prim, &guess);
                held.insert(prim, slip);
            }
        }
        self.held_slips = held;
    }

    /// The overlap check of the first step (see [`Stepper::check_overlaps`]).
    fn check_start(&mut self, state: &State) -> Result<(), SimError> {
        if !self.start_checked {
            self.check_overlaps(state)?;
            self.start_checked = true;
        }
        Ok(())
    }

    /// Whether the stepper draws noise.
    pub fn has_noise(&self) -> bool {
        self.noise.is_some()
    }

    /// Steps that had to be split by the Brownian bridge (see [`Stepper::step`]).
    pub fn bridged_steps(&self) -> usize {
        self.bridged
    }

    /// Steps that failed at full size and at every split and that the last resort solved: the
    /// step again with another trust radius, or with friction held (see [`Stepper::step`]).
    pub fn other_path_steps(&self) -> usize {
        self.other_paths
    }

    /// Steps that failed at full size, at every split and at every other trust radius, and
    /// that the last resort's last path solved: friction held at the slips of each solve's
    /// predictor (explicit in the slip velocity; see [`point_segment_load_held`]). Counted in
    /// [`Stepper::other_path_steps`] too.
    ///
    /// Such a step's friction is not the implicit step's: a contact is held at the slip of the
    /// move to the predictor, so one that the predictor does not reach (or every one, when the
    /// guard refuses the predicted guess and the start is the guess) has no friction in that
    /// step, and a contact whose root slides against its held slip is pushed along its motion.
    /// It is the resort of a step no other path takes, counted so that a run shows how often.
    ///
    /// [`point_segment_load_held`]: bucklebot_contact::kernel::point_segment_load_held
    pub fn held_friction_steps(&self) -> usize {
        self.held_friction
    }

    /// What shortened the Newton updates of the contact steps so far, failed attempts included
    /// (see [`NewtonLimits`]; all zero without an environment).
    pub fn newton_limits(&self) -> NewtonLimits {
        self.guard_scratch.borrow().limits
    }

    fn step_bridged(
        &mut self,
        state: &mut State,
        dt: f64,
        kicks: &[Kick],
        depth: u32,
    ) -> Result<SolverStats, SimError> {
        self.kicks.copy_from_slice(kicks);
        match self.solve_step(state, dt) {
            Ok(stats) => Ok(stats),
            Err(failure) if depth >= 20 => Err(failure.into_error(state.time, dt)),
            Err(_) => self.bridge(state, dt, kicks, depth),
        }
    }

    /// Redoes a failed step of size `dt` with `kicks` as two half steps whose kicks are their
    /// Brownian bridge.
    fn bridge(
        &mut self,
        state: &mut State,
        dt: f64,
        kicks: &[Kick],
        depth: u32,
    ) -> Result<SolverStats, SimError> {
        self.bridged += 1;
        let (first, second) = self.split_kicks(kicks, dt);
        let mut stats = self.step_bridged(state, 0.5 * dt, &first, depth + 1)?;
        let more = self.step_bridged(state, 0.5 * dt, &second, depth + 1)?;
        stats.accumulate(&more);
        Ok(stats)
    }

    /// The Brownian bridge of `kicks` over `dt` at its midpoint.
    fn split_kicks(&mut self, kicks: &[Kick], dt: f64) -> (Vec<Kick>, Vec<Kick>) {
        let mut first = Vec::with_capacity(kicks.len());
        let mut second = Vec::with_capacity(kicks.len());
        for (i, kick) in kicks.iter().enumerate() {
            let body = self.system.bodies[i];
            let bias = body.bias_rate * dt;
            let random_psi = kick.dpsi - bias;
            let (z, a, b) = match self.noise.as_mut() {
                Some(streams) => {
                    let z = streams[i].standard_normal();
                    let (a, b) = streams[i].normal_pair();
                    (z, a, b)
                }
                None => (0.0, 0.0, 0.0),
            };
            // Correlated noise is smooth on the step's scale: each half takes half the rotation.
            let bridge =
                if body.noise_correlation > 0.0 { 0.0 } else { (0.5 * body.rot_diffusion * dt).sqrt() };
            let half_psi = 0.5 * random_psi + bridge * z;
            let half_dx = 0.5 * kick.dx + (0.5 * body.trans_diffusion * dt).sqrt() * Vector2::new(a, b);
            first.push(Kick { dx: half_dx, dpsi: 0.5 * bias + half_psi });
            second.push(Kick { dx: kick.dx - half_dx, dpsi: 0.5 * bias + random_psi - half_psi });
        }
        (first, second)
    }

    /// Advances a noise-free system to `t_end` with steps of at most `dt_max`, halving a step
    /// whose Newton solve fails (down to `dt_max · 2⁻²⁰`) and growing it back by 1.5× after easy
    /// steps. With noise the step is fixed at `dt_max` (the kicks are drawn per step).
    pub fn advance(&mut self, state: &mut State, t_end: f64, dt_max: f64) -> Result<(), SimError> {
        if !(dt_max.is_finite() && dt_max > 0.0) {
            return Err(SimError::InvalidParameter {
                name: "dt_max",
                value: dt_max,
                reason: "must be finite and > 0",
            });
        }
        self.check_state(state)?;
        self.check_start(state)?;
        let mut dt = dt_max;
        // An end within 1e-9 Δt_max is reached (no round-off sliver of a step), and a step that
        // would leave less than 1e-3 of itself is stretched to the end.
        let reached = 1e-12 * t_end.abs() + 1e-9 * dt_max;
        // The first failure of the current run of halvings: the smallest steps often fail for
        // reasons of their own (round-off at Δt·2⁻²⁰), so the error reports both.
        let mut first: Option<(f64, StepFailure)> = None;
        while t_end - state.time > reached {
            let remaining = t_end - state.time;
            let h = if remaining < dt * (1.0 + 1e-3) { remaining } else { dt };
            if self.noise.is_some() {
                self.step(state, h)?;
                continue;
            }
            self.draw_kicks(h);
            match self.solve_step(state, h) {
                Ok(stats) => {
                    first = None;
                    if stats.iterations <= 4 {
                        dt = (dt * 1.5).min(dt_max);
                    }
                }
                Err(failure) => {
                    dt = h * 0.5;
                    if dt < dt_max * 2f64.powi(-20) {
                        let error = failure.into_error(state.time, dt);
                        return Err(match &first {
                            Some((h0, f0)) => error.with_first_failure(*h0, f0),
                            None => error,
                        });
                    }
                    first.get_or_insert((h, failure));
                }
            }
        }
        Ok(())
    }

    /// Loads the unknowns from `state`; with `predict`, bodies are moved by their last drift
    /// velocity plus this step's kicks, and each beam's θ is shifted linearly in s so that it
    /// matches the predicted clamp angles.
    fn load_guess(&mut self, state: &State, dt: f64, predict: bool) {
        let layout = self.layout;
        let np = layout.np;
        let h = if predict { dt } else { 0.0 };
        let own = self.drift_time.to_bits() == state.time.to_bits();
        for (i, pose) in state.poses.iter().enumerate() {
            let o = layout.body(i);
            let (v, w) = if own { self.drift[i] } else { (state.velocities[i], state.angular_velocities[i]) };
            let kick = if predict { self.kicks[i] } else { Kick::default() };
            let guess = pose.position + h * v + kick.dx;
            self.x[o] = guess.x;
            self.x[o + 1] = guess.y;
            self.x[o + 2] = pose.angle + h * w;
        }
        for (b, beam) in state.beams.iter().enumerate() {
            let o = layout.beam(b);
            let link = self.system.beams[b];
            let shift = |anchor: Anchor, x: &[f64]| match anchor {
                Anchor::Body(i) => x[layout.body(i) + 2] - state.poses[i].angle,
                Anchor::Fixed { .. } => 0.0,
            };
            let (d0, d1) = (shift(link.start, &self.x), shift(link.end, &self.x));
            for (j, (t, s)) in beam.theta.iter().zip(&self.cheb.nodes).enumerate() {
                self.x[o + j] = t + (1.0 - s) * d0 + s * d1;
            }
            self.x[o + np] = beam.n.x;
            self.x[o + np + 1] = beam.n.y;
        }
    }

    fn run_newton(
        &mut self,
        state: &State,
        dt: f64,
        options: &NewtonOptions,
    ) -> Result<SolverStats, bucklebot_elastica::ElasticaError> {
        let laws = self.env.as_ref().map(|e| e.laws());
        // Newton needs the solution vector, the LU and its scratch mutably, the rest shared.
        let Stepper {
            system,
            config,
            cheb,
            lu,
            scratch,
            x,
            kicks,
            env,
            layout,
            chain,
            old_snap,
            old_discs,
            old_disc_velocities,
            contact_scratch,
            guard_scratch,
            hold_friction,
            held_slips,
            ..
        } = self;
        let frame = FrameParts {
            env: env.as_ref(),
            chain: chain.as_ref(),
            laws: laws.as_ref(),
            system,
            old_snap,
            discs: old_discs,
            disc_velocities: old_disc_velocities,
            layout: *layout,
            scratch: contact_scratch,
            held: hold_friction.then_some(&*held_slips),
        }
        .frame(dt);
        let ctx = StepContext::new(system, cheb, state, dt, config.beam_drag, kicks, frame);
        let mut sys = StepSystem { ctx, lu, guard: guard_scratch };
        newton_with(&mut sys, x, options, scratch)
    }

    /// Checks that `state` fits this stepper: one pose, velocity and angular velocity per body,
    /// one shape per beam with one θ per node, one position and velocity per disc of the
    /// environment, all finite (e.g. a state read back from a file).
    pub fn validate_state(&self, state: &State) -> Result<(), SimError> {
        self.check_state(state)?;
        let np = self.cheb.degree + 1;
        let k = self.system.bodies.len();
        let shaped = state.velocities.len() == k
            && state.angular_velocities.len() == k
            && state.beams.iter().all(|b| b.theta.len() == np);
        let finite = state.time.is_finite()
            && state
                .poses
                .iter()
                .all(|p| p.position.x.is_finite() && p.position.y.is_finite() && p.angle.is_finite())
            && state
                .beams
                .iter()
                .all(|b| b.theta.iter().all(|t| t.is_finite()) && b.n.x.is_finite() && b.n.y.is_finite())
            && state.discs.iter().all(|d| d.x.is_finite() && d.y.is_finite());
        if !(shaped && finite) {
            return Err(SimError::InvalidParameter {
                name: "state",
                value: state.time,
                reason: "must hold a finite velocity per body and one finite θ per node of each beam (the stepper's degree + 1)",
            });
        }
        Ok(())
    }

    /// A state that fits this stepper (discs of the environment).
    fn check_state(&self, state: &State) -> Result<(), SimError> {
        let nd = self.env.as_ref().map_or(0, |e| e.world().discs.len());
        if state.discs.len() != nd || state.disc_velocities.len() != nd {
            return Err(SimError::InvalidParameter {
                name: "state.discs",
                value: state.discs.len() as f64,
                reason: "must hold one position and velocity per disc of the environment (use Stepper::initial_state)",
            });
        }
        if state.poses.len() != self.system.bodies.len() || state.beams.len() != self.system.beams.len() {
            return Err(SimError::InvalidParameter {
                name: "state",
                value: state.poses.len() as f64,
                reason: "does not match the system (one pose per body, one shape per beam)",
            });
        }
        Ok(())
    }

    fn solve_step(&mut self, state: &mut State, dt: f64) -> Result<SolverStats, StepFailure> {
        #[cfg(test)]
        if self.fail_every_path
            || (self.fail_default_path && self.guard_scratch.borrow().trust_radii.is_none())
        {
            return Err(StepFailure::Contact("the test's refusal of the default path".into()));
        }
        #[cfg(test)]
        if self.fail_implicit_friction && !self.hold_friction {
            return Err(StepFailure::Contact("the test's refusal of implicit friction".into()));
        }
        self.begin_contact_step(state, dt);
        // In a world, a step of the same size as the last converged one starts from the start of
        // the step with the last solve's factorization: its first update is the linearized
        // response to this step's drive and kicks, contacts included (a far better predictor
        // than moving the bodies along their drift with the beam's shape shifted along).
        let warm = !self.hold_friction
            && self.env.is_some()
            && self.lu_dt.is_some_and(|h| h.to_bits() == dt.to_bits());
        {
            // A new attempt: new disc positions and Δt, so no move of the last one holds.
            let mut guard = self.guard_scratch.borrow_mut();
            guard.refused = None;
            guard.moved = false;
            guard.short_ready = false;
        }
        self.lu_dt = None;
        let options = NewtonOptions {
            tol: self.config.tol,
            max_iter: self.config.max_iter,
            trust: 0.1,
            // In contact the Jacobian changes too much within a step for a kept one to pay.
            reuse_jacobian: self.config.reuse_jacobian && self.env.is_none(),
            use_existing_factorization: warm,
            // In a world, stop on the estimated error: saves the confirming iteration of the
            // quadratic tail (about one in ten iterations of the contact figures). Free-space
            // steps keep stopping on the update's size, so their figures are unchanged.
            estimate_error: self.env.is_some(),
            round_off_floor: 0.0,
        };
        self.load_guess(state, dt, !warm);
        if self.env.is_some() && !warm {
            // A predicted guess that the guard would refuse is replaced by the start of the step.
            let mut start = std::mem::take(&mut self.start);
            std::mem::swap(&mut self.x, &mut start);
            self.load_guess(state, dt, false);
            std::mem::swap(&mut self.x, &mut start);
            let laws = self.env.as_ref().map(|e| e.laws());
            let ok = self.context(state, dt, laws.as_ref()).admissible(&start, &self.x, &self.guard_scratch);
            if !ok {
                self.x.copy_from_slice(&start);
            }
            self.start = start;
        }
        if self.hold_friction {
            self.hold_slips_at_guess(dt);
        }
        let stats = match self.run_newton(state, dt, &options) {
            Ok(stats) => stats,
            Err(_) if options.reuse_jacobian || self.env.is_some() => {
                // Retry with full Newton from the unpredicted state.
                self.load_guess(state, dt, false);
                self.run_newton(
                    state,
                    dt,
                    &NewtonOptions { reuse_jacobian: false, use_existing_factorization: false, ..options },
                )
                .map_err(|e| {
                    StepFailure::Newton(e, self.guard_scratch.borrow_mut().refused.take().unwrap_or_default())
                })?
            }
            Err(e) => {
                return Err(StepFailure::Newton(
                    e,
                    self.guard_scratch.borrow_mut().refused.take().unwrap_or_default(),
                ))
            }
        };
        let discs = if self.env.is_some() {
            match self.contact_step(state, dt) {
                Ok(d) => Some(d),
                Err(reason) => {
                    self.contact_rejections += 1;
                    return Err(StepFailure::Contact(reason));
                }
            }
        } else {
            None
        };
        if self.env.is_some() {
            if let Some(reason) = self.far_root(state, dt) {
                self.far_roots += 1;
                return Err(StepFailure::Contact(reason));
            }
        }
        self.accept(state, dt, discs, &stats);
        Ok(stats)
    }

    /// The contact frame of a new step from `state`: the start's snapshot and the discs where
    /// their last velocities take them (nothing without an environment).
    fn begin_contact_step(&mut self, state: &State, dt: f64) {
        if let (Some(env), Some(chain)) = (&self.env, &self.chain) {
            self.old_snap = Snapshot::of_state(&self.system, env, chain, state);
            // The bots see each disc where its last velocity takes it: a disc held at its old
            // position would stall a bot pushing it (the penalty force balances the drive and the
            // disc then moves by the penetration only). With the prediction a steady push runs at
            // 𝓕/(1 + γ_d).
            self.old_discs = env.discs(state);
            for (d, v) in self.old_discs.iter_mut().zip(&state.disc_velocities) {
                d.center += dt * v;
            }
            self.old_disc_velocities.clone_from(&state.disc_velocities);
        }
    }

    /// Writes the converged unknowns (and the discs' new positions and velocities) into `state`,
    /// advances its time, keeps the bodies' drift (for the next predictor) and, in a world, the
    /// step size whose factorization the next step may reuse, and counts the step and its
    /// iterations.
    fn accept(&mut self, state: &mut State, dt: f64, discs: Option<DiscMotion>, stats: &SolverStats) {
        if let Some((pos, vel)) = discs {
            state.discs = pos;
            state.disc_velocities = vel;
        }
        let layout = self.layout;
        for (b, beam) in state.beams.iter_mut().enumerate() {
            beam.theta.copy_from_slice(&self.x[layout.theta(b)]);
            let f = layout.force(b);
            beam.n = Vector2::new(self.x[f], self.x[f + 1]);
        }
        for (i, pose) in state.poses.iter_mut().enumerate() {
            let o = layout.body(i);
            let new_position = Vector2::new(self.x[o], self.x[o + 1]);
            state.velocities[i] = (new_position - pose.position) / dt;
            state.angular_velocities[i] = (self.x[o + 2] - pose.angle) / dt;
            let kick = self.kicks[i];
            self.drift[i] = (
                (new_position - pose.position - kick.dx) / dt,
                (self.x[o + 2] - pose.angle - kick.dpsi) / dt,
            );
            pose.position = new_position;
            pose.angle = self.x[o + 2];
        }
        state.time += dt;
        self.drift_time = state.time;
        // A held-friction solve's factorization lacks friction's velocity rows: the next step
        // starts cold rather than from it.
        if self.env.is_some() && !self.hold_friction {
            self.lu_dt = Some(dt);
        }
        self.steps += 1;
        self.stats.accumulate(stats);
        let n = stats.iterations;
        if self.iteration_counts.len() <= n {
            self.iteration_counts.resize(n + 1, 0);
        }
        self.iteration_counts[n] += 1;
    }

    /// Whether the converged unknowns are a far root of the step from `state`: a beam whose
    /// bending energy E = ½∫θ'² ds grew by more than the microbots can have put into it. The
    /// drive's power is at most Σᵢ 𝓕ᵢ|vᵢ| ≤ Σᵢ 𝓕ᵢ² (a microbot is never faster than free), so
    /// E may grow by at most 2Δt Σᵢ 𝓕ᵢ² + E/2 + 1 (B/ℓ units) — twice the drive's work, half the
    /// stored energy for the noise's torques at the clamps, and a floor for a straight beam. A
    /// crumpled beam found in one step (seen at 𝓕 ≈ 560 in a corridor: E from 7.9 to 397 in one
    /// step of 9·10⁻⁶ T_o, where the bound is 10) is a spurious root of the nonlinear system.
    fn far_root(&self, state: &State, dt: f64) -> Option<String> {
        let np = self.cheb.degree + 1;
        let power: f64 = self.system.bodies.iter().map(|b| b.force * b.force).sum();
        let energy = |theta: &[f64]| -> f64 {
            (0..np)
                .map(|i| {
                    let k = dot(self.cheb.d1_row(i), theta);
                    0.5 * self.cheb.weights[i] * k * k
                })
                .sum()
        };
        for (b, beam) in state.beams.iter().enumerate() {
            let o = self.layout.beam(b);
            let (before, after) = (energy(&beam.theta), energy(&self.x[o..o + np]));
            let bound = 2.0 * dt * power + 0.5 * before + 1.0;
            if after - before > bound {
                return Some(format!(
                    "far root: beam {b}'s bending energy jumped from {before:.3} to {after:.3} (bound {bound:.3})"
                ));
            }
        }
        None
    }

    /// The step's context for `state` and `dt` (outside Newton, which also needs `&mut self.lu`).
    fn context<'a>(&'a self, state: &'a State, dt: f64, laws: Option<&'a ContactLaws>) -> StepContext<'a> {
        StepContext::new(
            &self.system,
            &self.cheb,
            state,
            dt,
            self.config.beam_drag,
            &self.kicks,
            self.contact_frame(dt, laws),
        )
    }

    /// The contact terms' frame for a step of `dt` from the stored start of step.
    fn contact_frame<'a>(&'a self, dt: f64, laws: Option<&'a ContactLaws>) -> Option<ContactFrame<'a>> {
        FrameParts {
            env: self.env.as_ref(),
            chain: self.chain.as_ref(),
            laws,
            system: &self.system,
            old_snap: &self.old_snap,
            discs: &self.old_discs,
            disc_velocities: &self.old_disc_velocities,
            layout: self.layout,
            scratch: &self.contact_scratch,
            held: self.hold_friction.then_some(&self.held_slips),
        }
        .frame(dt)
    }

    /// The configuration of the unknowns `x` and the scene of a step of `dt` from the stored start
    /// of step, with implicit friction (`None` without an environment and chain).
    fn scene_at_x<'a>(&'a self, laws: &'a ContactLaws, dt: f64) -> Option<(Snapshot, Scene<'a>)> {
        let (Some(env), Some(chain)) = (&self.env, &self.chain) else { return None };
        let mut snap = Snapshot::default();
        snap.fill(&self.system, env, chain, &self.layout, &self.x);
        let scene = Scene {
            env,
            system: &self.system,
            chain,
            laws,
            old: &self.old_snap,
            discs: &self.old_discs,
            disc_velocities: &self.old_disc_velocities,
            dt,
            held: None,
        };
        Some((snap, scene))
    }

    /// After the bots' solve: the tunnelling guard over the whole step, the far-root test, then
    /// the discs' step.
    #[allow(clippy::type_complexity)]
    fn contact_step(&self, state: &State, dt: f64) -> Result<DiscMotion, String> {
        let Some(env) = &self.env else { return Ok((Vec::new(), Vec::new())) };
        let laws = env.laws();
        let Some((new_snap, scene)) = self.scene_at_x(&laws, dt) else { return Ok((Vec::new(), Vec::new())) };
        guard::check_crossings(&scene, &self.old_snap, &new_snap)?;
        if env.world().discs.is_empty() {
            return Ok((Vec::new(), Vec::new()));
        }
        let bots: Vec<(Capsule, Motion)> = new_snap
            .caps
            .iter()
            .zip(&state.poses)
            .map(|(c, pose)| (*c, Motion::new((c.center - pose.position) / dt, (c.angle - pose.angle) / dt)))
            .collect();
        let beams: Vec<(Vec<Vector2<f64>>, Vec<Vector2<f64>>)> = new_snap
            .chains
            .iter()
            .zip(&self.old_snap.chains)
            .map(|(new, old)| (new.clone(), new.iter().zip(old).map(|(p, q)| (p - q) / dt).collect()))
            .collect();
        let beam_boxes: Vec<Aabb> = new_snap
            .blocks
            .iter()
            .map(|blocks| blocks.iter().fold(blocks[0], |a, b| a.union(b)).inflate(env.beam_radius))
            .collect();
        let boxes: Vec<_> = bots.iter().map(|(c, _)| c.aabb()).collect();
        let inertia = self.system.bodies.iter().map(|b| b.inertia).fold(0.0, f64::max);
        discs::step_discs(
            env,
            state,
            &BotsAfter { capsules: &bots, boxes: &boxes, beams: &beams, beam_boxes: &beam_boxes },
            dt,
            inertia,
        )
    }

    /// The unknowns of `state` in the step's layout (beams' θ on the nodes and n, then each body's
    /// x, y, ψ): the vector q of [`Stepper::dynamics`].
    pub fn pack(&self, state: &State) -> Result<Vec<f64>, SimError> {
        self.check_state(state)?;
        let np = self.cheb.degree + 1;
        let mut q = vec![0.0; self.layout.len()];
        for (b, beam) in state.beams.iter().enumerate() {
            if beam.theta.len() != np {
                return Err(SimError::InvalidParameter {
                    name: "state.beams.theta",
                    value: beam.theta.len() as f64,
                    reason: "must hold θ on the stepper's degree + 1 nodes",
                });
            }
            let o = self.layout.beam(b);
            q[o..o + np].copy_from_slice(&beam.theta);
            q[o + np] = beam.n.x;
            q[o + np + 1] = beam.n.y;
        }
        for (i, pose) in state.poses.iter().enumerate() {
            let o = self.layout.body(i);
            q[o] = pose.position.x;
            q[o + 1] = pose.position.y;
            q[o + 2] = pose.angle;
        }
        Ok(q)
    }

    /// Writes the unknowns `q` ([`Stepper::pack`]'s layout) into `state`'s shapes and poses; the
    /// velocities and the time are left as they are.
    pub fn unpack(&self, q: &[f64], state: &mut State) -> Result<(), SimError> {
        self.check_state(state)?;
        if q.len() != self.layout.len() {
            return Err(SimError::InvalidParameter {
                name: "q",
                value: q.len() as f64,
                reason: "must hold one value per unknown of the step",
            });
        }
        let np = self.cheb.degree + 1;
        for (b, beam) in state.beams.iter_mut().enumerate() {
            let o = self.layout.beam(b);
            beam.theta.clear();
            beam.theta.extend_from_slice(&q[o..o + np]);
            beam.n = Vector2::new(q[o + np], q[o + np + 1]);
        }
        for (i, pose) in state.poses.iter_mut().enumerate() {
            let o = self.layout.body(i);
            pose.position = Vector2::new(q[o], q[o + 1]);
            pose.angle = q[o + 2];
        }
        Ok(())
    }

    /// The semi-discrete dynamics that [`Stepper::step`] integrates, P q̇ = G(q), at the
    /// unknowns `q` ([`Stepper::pack`]'s layout): the rows of the step's residual with the time
    /// step taken out (free space, overdamped, noise-free; the bias rate ω_b stays in G).
    ///
    /// * body rows: P = 1 on x and y and λ²/12 on ψ, G the drive plus the beams' loads (force,
    ///   and torque (λ/2) e_∥ × R + Q);
    /// * interior beam nodes: P = η (the beam drag), G = θ'' − n_x sin θ + n_y cos θ;
    /// * clamp angles and the beam closure ∫ e_t ds = r(1) − r(0) (the rows that fix n): P = 0,
    ///   G the constraint.
    ///
    /// Backward Euler on this system is exactly the step: P(q − q_old) = Δt G(q). `state` fixes
    /// the system's shape (it is not read otherwise). Errors in a world (contact is not part of
    /// the linearised model) and for microbots with inertia (a second-order system).
    pub fn dynamics(&self, state: &State, q: &[f64], with_jacobian: bool) -> Result<Dynamics, SimError> {
        if self.env.is_some() {
            return Err(SimError::InvalidParameter {
                name: "environment",
                value: 1.0,
                reason: "the semi-discrete dynamics are for free space (no walls, discs or contact)",
            });
        }
        if let Some(body) = self.system.bodies.iter().find(|b| b.inertia > 0.0) {
            return Err(SimError::InvalidParameter {
                name: "inertia",
                value: body.inertia,
                reason: "the semi-discrete dynamics P q̇ = G(q) are for overdamped microbots (inertia 0)",
            });
        }
        let old = self.pack(state)?;
        if q.len() != old.len() || q.iter().any(|v| !v.is_finite()) {
            return Err(SimError::InvalidParameter {
                name: "q",
                value: q.len() as f64,
                reason: "must hold one finite value per unknown of the step",
            });
        }
        let m = q.len();
        let kicks: Vec<Kick> =
            self.system.bodies.iter().map(|b| Kick { dx: Vector2::zeros(), dpsi: b.bias_rate }).collect();
        // One step of Δt = 1 from `state` to q: body rows r = P(q − q_old) − G, interior rows
        // r = G − η(q − q_old), constraint rows r = G.
        let ctx = StepContext::new(&self.system, &self.cheb, state, 1.0, self.config.beam_drag, &kicks, None);
        let mut r = vec![0.0; m];
        let mut jac = with_jacobian.then(|| vec![0.0; m * m]);
        match jac.as_deref_mut() {
            Some(a) => ctx.eval_dense(q, &mut r, a),
            None => ctx.residual_only(q, &mut r),
        }
        let mass = self.mass_diagonal();
        let kinds = self.row_kinds();
        let mut rate = vec![0.0; m];
        for row in 0..m {
            let moved = q[row] - old[row];
            rate[row] = match kinds[row] {
                RowKind::Body => mass[row] * moved - r[row],
                RowKind::Beam => r[row] + mass[row] * moved,
                RowKind::Constraint => r[row],
            };
        }
        let jacobian = jac.map(|mut a| {
            for row in 0..m {
                match kinds[row] {
                    RowKind::Body => {
                        for col in 0..m {
                            a[row + col * m] = -a[row + col * m];
                        }
                        a[row + row * m] += mass[row];
                    }
                    RowKind::Beam => a[row + row * m] += mass[row],
                    RowKind::Constraint => {}
                }
            }
            a
        });
        Ok(Dynamics { rate, jacobian: jacobian.unwrap_or_default(), mass })
    }

    /// The diagonal of P in [`Stepper::dynamics`].
    fn mass_diagonal(&self) -> Vec<f64> {
        let kinds = self.row_kinds();
        let mut mass: Vec<f64> =
            kinds.iter().map(|k| if *k == RowKind::Beam { self.config.beam_drag } else { 0.0 }).collect();
        for (i, body) in self.system.bodies.iter().enumerate() {
            let o = self.layout.body(i);
            mass[o] = 1.0;
            mass[o + 1] = 1.0;
            mass[o + 2] = body.rot_drag * (body.lambda * body.lambda / 12.0);
        }
        mass
    }

    /// What each row of the step's residual is ([`Stepper::dynamics`]).
    fn row_kinds(&self) -> Vec<RowKind> {
        let n = self.cheb.degree;
        let mut kinds = vec![RowKind::Constraint; self.layout.len()];
        for b in 0..self.system.beams.len() {
            let o = self.layout.beam(b);
            for k in kinds.iter_mut().skip(o + 1).take(n - 1) {
                *k = RowKind::Beam;
            }
        }
        for i in 0..self.system.bodies.len() {
            let o = self.layout.body(i);
            kinds[o..o + 3].fill(RowKind::Body);
        }
        kinds
    }

    /// End moments and forces of beam `b` in `state`: (n, m(0), m(1)).
    pub fn beam_loads(&self, state: &State, b: usize) -> (Vector2<f64>, f64, f64) {
        let theta = &state.beams[b].theta;
        let n = self.cheb.degree;
        (state.beams[b].n, dot(self.cheb.d1_row(0), theta), dot(self.cheb.d1_row(n), theta))
    }
}

/// The primitives of the move from `a` to `b`.
fn collect_both(scene: &Scene, a: &Snapshot, b: &Snapshot, prims: &mut Vec<Prim>) {
    scene.collect_swept(a, b, prims);
}

/// The stepper's parts a contact frame borrows.
struct FrameParts<'a> {
    env: Option<&'a Environment>,
    chain: Option<&'a Chain>,
    laws: Option<&'a ContactLaws>,
    system: &'a System,
    old_snap: &'a Snapshot,
    discs: &'a [Disc],
    disc_velocities: &'a [Vector2<f64>],
    layout: Layout,
    scratch: &'a RefCell<Scratch>,
    held: Option<&'a HeldSlips>,
}

impl<'a> FrameParts<'a> {
    fn frame(self, dt: f64) -> Option<ContactFrame<'a>> {
        let (Some(env), Some(chain), Some(laws)) = (self.env, self.chain, self.laws) else { return None };
        Some(ContactFrame {
            scene: Scene {
                env,
                system: self.system,
                chain,
                laws,
                old: self.old_snap,
                discs: self.discs,
                disc_velocities: self.disc_velocities,
                dt,
                held: self.held,
            },
            layout: self.layout,
            scratch: self.scratch,
        })
    }
}

/// The random rotation of one step of size `dt` when the random angular velocity ω is an
/// Ornstein–Uhlenbeck process of correlation time `tau` and stationary variance σ² = D_r/τ
/// (`rate`: ω at the step's start, drawn from the stationary law at the first step; left at
/// its end). ω at the end and the rotation ∫ω dt over the step are drawn from their exact joint
/// law given the start: ω₁ = aω₀ + …, a = e^{−Δt/τ}, Var ω₁ = σ²(1 − a²), E ∫ω = τ(1 − a)ω₀,
/// Var ∫ω = σ²τ²(2Δt/τ − 2(1 − a) − (1 − a)²), Cov = σ²τ(1 − a)². So the heading's variance
/// is exact at any step, 2D_r(t − τ(1 − e^{−t/τ})) from the stationary start, and 2D_r t for
/// t ≫ τ as with white noise.
fn correlated_rotation(rate: &mut Option<f64>, stream: &mut NoiseStream, d: f64, tau: f64, dt: f64) -> f64 {
    let var = d / tau;
    let start = match *rate {
        Some(w) => w,
        None => var.sqrt() * stream.standard_normal(),
    };
    let x = dt / tau;
    let e1 = -(-x).exp_m1();
    let a = 1.0 - e1;
    let var_w = var * e1 * (2.0 - e1);
    let cov = var * tau * e1 * e1;
    let var_i = var * tau * tau * integral_variance_factor(x);
    let (z1, z2) = (stream.standard_normal(), stream.standard_normal());
    let sw = var_w.sqrt();
    let end = a * start + sw * z1;
    let along = if sw > 0.0 { cov / sw } else { 0.0 };
    let rest = (var_i - along * along).max(0.0).sqrt();
    *rate = Some(end);
    tau * e1 * start + along * z1 + rest * z2
}

/// 2x − 2(1 − e^{−x}) − (1 − e^{−x})² = 2x − 3 + 4e^{−x} − e^{−2x}, the variance of an
/// Ornstein–Uhlenbeck step's integral over σ²τ² at x = Δt/τ, to a few units of the last place at
/// any x ≥ 0. The closed form cancels its terms of order x down to (2/3)x³, losing about ε/x²
/// of relative precision (all of it below x ≈ 10⁻⁸), so below x = ½ the series
/// Σ_{k≥3} (−x)^k (4 − 2^k)/k! is summed instead (alternating, each term under 3x/4 of the one
/// before in magnitude). Just above the switch the closed form is good to about 25 ε.
fn integral_variance_factor(x: f64) -> f64 {
    if x >= 0.5 {
        let e1 = -(-x).exp_m1();
        return 2.0 * x - 2.0 * e1 - e1 * e1;
    }
    // (−x)^k/k! and 2^k, from k = 3 on.
    let (mut power, mut two_k, mut sum) = (-x * x * x / 6.0, 8.0, 0.0);
    for k in 3..60 {
        let term = power * (4.0 - two_k);
        sum += term;
        if term.abs() <= 1e-17 * sum.abs() {
            break;
        }
        power *= -x / (k + 1) as f64;
        two_k *= 2.0;
    }
    sum
}

/// What a [`Stepper`] carries between steps ([`Stepper::checkpoint`]), serializable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepperCheckpoint {
    /// Each body's noise stream position (`None` without noise).
    pub noise: Option<Vec<StreamPosition>>,
    /// Each body's random angular velocity of correlated noise (`None` for white noise or
    /// before the first draw; empty in older checkpoints).
    #[serde(default)]
    pub noise_rates: Vec<Option<f64>>,
    /// Each body's deterministic velocity over the last step (the predictor).
    pub drift: Vec<(Vector2<f64>, f64)>,
    /// Time the drift was recorded at (T_o; NaN, `null` in JSON, before the first step).
    #[serde(deserialize_with = "nan_for_null")]
    pub drift_time: f64,
    /// Steps split by their Brownian bridge.
    pub bridged: usize,
    /// Steps that only the last resort solved (absent in older checkpoints).
    #[serde(default)]
    pub other_paths: usize,
    /// Of those, the steps solved with friction held (absent in older checkpoints).
    #[serde(default)]
    pub held_friction: usize,
    /// Converged steps rejected as far roots.
    pub far_roots: usize,
    /// Steps rejected by the contact checks.
    pub contact_rejections: usize,
    /// Accepted solves by Newton iterations.
    pub iteration_counts: Vec<u64>,
    /// Statistics summed over all steps.
    pub stats: SolverStats,
    /// Steps taken.
    pub steps: usize,
    /// Whether the start state was checked for overlaps.
    pub start_checked: bool,
    /// In a world: the step size and factorization the next step of that size starts from.
    pub factorization: Option<(f64, LuFactors)>,
}

/// Reads `null` (how JSON writes NaN) as NaN.
fn nan_for_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Why a step failed (before it is retried smaller).
#[derive(Debug)]
enum StepFailure {
    /// Newton failed; with what the guard last refused.
    Newton(bucklebot_elastica::ElasticaError, String),
    Contact(String),
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepFailure::Newton(e, detail) if detail.is_empty() => write!(f, "{e}"),
            StepFailure::Newton(e, detail) => write!(f, "{e} (the contact guard last refused: {detail})"),
            StepFailure::Contact(reason) => write!(f, "{reason}"),
        }
    }
}

impl SimError {
    /// A step's error once the last resort failed too.
    fn with_last_resort(self) -> SimError {
        self.with_note(format!(
            "the last resort, the step and its splits with Newton's trust radius at {OTHER_TRUST_RADII:?} contact radii and with friction held at the predictor's slips, failed too"
        ))
    }

    /// The error of a step that failed at every split, with why its full size failed first (the
    /// smallest splits often fail for reasons of their own, such as round-off at Δt·2⁻²⁰).
    fn with_first_failure(self, dt: f64, first: &StepFailure) -> SimError {
        self.with_note(format!("the full step (dt = {dt:e}) failed first: {first}"))
    }

    /// A step's error with `note` appended to what it says (its detail, or its reason).
    fn with_note(self, note: String) -> SimError {
        match self {
            SimError::StepFailed { time, dt, source, detail } => {
                let detail = if detail.is_empty() { note } else { format!("{detail}; {note}") };
                SimError::StepFailed { time, dt, source, detail }
            }
            SimError::ContactFailed { time, dt, reason } => {
                SimError::ContactFailed { time, dt, reason: format!("{reason}; {note}") }
            }
            other => other,
        }
    }
}

impl StepFailure {
    fn into_error(self, time: f64, dt: f64) -> SimError {
        match self {
            StepFailure::Newton(source, detail) => SimError::StepFailed {
                time,
                dt,
                source,
                detail: if detail.is_empty() {
                    detail
                } else {
                    format!("the contact guard last refused: {detail}")
                },
            },
            StepFailure::Contact(reason) => SimError::ContactFailed { time, dt, reason },
        }
    }
}

/// What shortened the Newton updates of a stepper's contact steps ([`Stepper::newton_limits`]),
/// over every attempt, failed ones and retries included: how often each of Newton's contact
/// rules ([`crate::contact`]'s guard and filters) set the fraction α of an update, and how often
/// a move was refused (an update then halved, or a predicted guess sent back to the start of the
/// step). A diagnostic for the steps that take many
/// iterations (a beam pinched in a slit): it says which rule to look at. The counts are the
/// stepper's since it was built: not part of a [`StepTally`] nor of a checkpoint.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NewtonLimits {
    /// Newton updates in contact steps.
    pub updates: u64,
    /// Updates shortened by the trust radius (no point moving more than `guard::TRUST_RADII`
    /// contact radii).
    pub trust: u64,
    /// Updates shortened so that no contact opens past its allowed depth.
    pub depth: u64,
    /// Updates shortened so that no sliding contact is thrown across the stick zone.
    pub slip: u64,
    /// Moves refused because they crossed something (the tunnelling guard).
    pub crossings: u64,
    /// Moves refused because they broke a filter (a contact too deep, a slip reversed).
    pub filters: u64,
}

impl NewtonLimits {
    /// Adds another stepper's counts to these (runs of one experiment).
    pub fn merge(&mut self, other: &NewtonLimits) {
        self.updates += other.updates;
        self.trust += other.trust;
        self.depth += other.depth;
        self.slip += other.slip;
        self.crossings += other.crossings;
        self.filters += other.filters;
    }
}

impl std::fmt::Display for NewtonLimits {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let share = |k: u64| 100.0 * k as f64 / self.updates.max(1) as f64;
        write!(
            f,
            "{} Newton updates, shortened by the trust radius {:.0} %, the depth filter {:.0} %, the stick \
             zone {:.0} %; moves refused {} times for a crossing, {} for a filter",
            self.updates,
            share(self.trust),
            share(self.depth),
            share(self.slip),
            self.crossings,
            self.filters
        )
    }
}

/// A stepper's work over one or more runs, to merge across runs and report (each contact
/// figure's `meta.json`; `simulate`'s `summary.json` writes the same counts per run under its
/// own names): accepted steps, Brownian-bridge splits,
/// rejections, and the histogram of Newton iterations per accepted solve.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StepTally {
    /// Accepted steps (the parts of split steps included).
    pub steps: usize,
    /// Steps split by the Brownian bridge ([`Stepper::bridged_steps`]).
    pub bridged: usize,
    /// Steps that only the last resort solved ([`Stepper::other_path_steps`]).
    #[serde(default)]
    pub other_paths: usize,
    /// Of those, the steps solved with friction held ([`Stepper::held_friction_steps`]).
    #[serde(default)]
    pub held_friction: usize,
    /// Steps refused by the tunnelling guard ([`Stepper::contact_rejections`]).
    pub contact_rejections: usize,
    /// Converged steps rejected as far roots ([`Stepper::far_roots`]).
    pub far_roots: usize,
    /// Entry k: accepted solves that took k Newton iterations.
    pub iteration_counts: Vec<u64>,
    /// Runs that ended on a solver error (set by the driver).
    pub failed_runs: usize,
    /// Runs tallied.
    pub runs: usize,
}

impl StepTally {
    /// The tally of one run so far.
    pub fn of(stepper: &Stepper) -> Self {
        Self {
            steps: stepper.steps,
            bridged: stepper.bridged_steps(),
            other_paths: stepper.other_path_steps(),
            held_friction: stepper.held_friction_steps(),
            contact_rejections: stepper.contact_rejections(),
            far_roots: stepper.far_roots(),
            iteration_counts: stepper.iteration_counts().to_vec(),
            failed_runs: 0,
            runs: 1,
        }
    }

    /// Adds another tally to this one.
    pub fn merge(&mut self, other: &StepTally) {
        self.steps += other.steps;
        self.bridged += other.bridged;
        self.other_paths += other.other_paths;
        self.held_friction += other.held_friction;
        self.contact_rejections += other.contact_rejections;
        self.far_roots += other.far_roots;
        self.failed_runs += other.failed_runs;
        self.runs += other.runs;
        if self.iteration_counts.len() < other.iteration_counts.len() {
            self.iteration_counts.resize(other.iteration_counts.len(), 0);
        }
        for (a, b) in self.iteration_counts.iter_mut().zip(&other.iteration_counts) {
            *a += b;
        }
    }

    /// Median Newton iterations per accepted solve (NaN for none).
    pub fn median_iterations(&self) -> f64 {
        median_of_counts(&self.iteration_counts)
    }

    /// Mean Newton iterations per accepted solve (NaN for none).
    pub fn mean_iterations(&self) -> f64 {
        let n: u64 = self.iteration_counts.iter().sum();
        let total: u64 = self.iteration_counts.iter().enumerate().map(|(k, c)| k as u64 * c).sum();
        total as f64 / n as f64
    }

    /// Split (bridged) steps over accepted steps (0 for none).
    pub fn split_fraction(&self) -> f64 {
        if self.steps == 0 {
            0.0
        } else {
            self.bridged as f64 / self.steps as f64
        }
    }

    /// The summary for a report: counts, median and mean iterations, split fraction, the
    /// histogram.
    pub fn report(&self) -> StepReport {
        let finite = |x: f64| x.is_finite().then_some(x);
        StepReport {
            runs: self.runs,
            failed_runs: self.failed_runs,
            steps: self.steps,
            median_newton_iterations: finite(self.median_iterations()),
            mean_newton_iterations: finite(self.mean_iterations()),
            split_steps: self.bridged,
            split_fraction: self.split_fraction(),
            contact_rejections: self.contact_rejections,
            far_roots: self.far_roots,
            newton_iteration_counts: self.iteration_counts.clone(),
            other_path_steps: self.other_paths,
            held_friction_steps: self.held_friction,
        }
    }
}

/// [`StepTally::report`]: what a figure's `meta.json` prints of its steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    /// Runs tallied.
    pub runs: usize,
    /// Runs that ended on a solver error.
    pub failed_runs: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Median Newton iterations per accepted solve.
    pub median_newton_iterations: Option<f64>,
    /// Mean Newton iterations per accepted solve.
    pub mean_newton_iterations: Option<f64>,
    /// Steps split by the Brownian bridge.
    pub split_steps: usize,
    /// `split_steps / steps`.
    pub split_fraction: f64,
    /// Steps refused by the tunnelling guard.
    pub contact_rejections: usize,
    /// Steps rejected as far roots.
    pub far_roots: usize,
    /// Entry k: accepted solves that took k Newton iterations.
    pub newton_iteration_counts: Vec<u64>,
    /// Steps that failed at every split and that the last resort (another trust radius, or
    /// friction held) solved.
    #[serde(default)]
    pub other_path_steps: usize,
    /// Of those, the steps solved with friction held at the predictor's slips
    /// ([`Stepper::held_friction_steps`]).
    #[serde(default)]
    pub held_friction_steps: usize,
}

/// The median of a histogram (entry k counts the value k); the mean of the two middle values for
/// an even total; NaN for an empty one.
pub fn median_of_counts(counts: &[u64]) -> f64 {
    let total: u64 = counts.iter().sum();
    if total == 0 {
        return f64::NAN;
    }
    let value_at = |rank: u64| -> f64 {
        let mut seen = 0;
        for (k, c) in counts.iter().enumerate() {
            seen += c;
            if seen > rank {
                return k as f64;
            }
        }
        (counts.len() - 1) as f64
    };
    if total % 2 == 1 {
        value_at(total / 2)
    } else {
        0.5 * (value_at(total / 2 - 1) + value_at(total / 2))
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The semi-discrete dynamics P q̇ = G(q) at one point ([`Stepper::dynamics`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Dynamics {
    /// G(q).
    pub rate: Vec<f64>,
    /// ∂G/∂q, column-major (entry (i, j) at `i + j·m`); empty unless asked for.
    pub jacobian: Vec<f64>,
    /// The diagonal of P (P is diagonal): 1 on body positions, λ²/12 on body angles, the beam
    /// drag η on interior θ nodes, 0 on the constraint rows.
    pub mass: Vec<f64>,
}

/// The role of one row of the step's residual.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RowKind {
    /// A body's x, y or ψ equation (r = P Δq − Δt G).
    Body,
    /// An interior node of a beam (r = G − η Δq/Δt).
    Beam,
    /// A clamp angle or the closure (r = G, no time derivative).
    Constraint,
}

/// What the step's residual reads.
struct StepContext<'a> {
    system: &'a System,
    cheb: &'a Cheb,
    old: &'a State,
    dt: f64,
    drag: f64,
    kicks: &'a [Kick],
    contact: Option<ContactFrame<'a>>,
}

/// The step's nonlinear system: the context and the Jacobian storage.
struct StepSystem<'a> {
    ctx: StepContext<'a>,
    lu: &'a mut DenseLu,
    guard: &'a RefCell<GuardScratch>,
}

/// Buffers of the Newton guard: the configurations before and after an update, and the
/// primitives after it.
#[derive(Debug, Default)]
struct GuardScratch {
    /// The last refusal of the guard (for the error of a step that fails).
    refused: Option<String>,
    from: Snapshot,
    /// The unknowns `from` was filled from (an update starts where the last one ended).
    from_x: Vec<f64>,
    to: Snapshot,
    prims: Vec<Prim>,
    /// The unknowns `to` was filled from.
    to_x: Vec<f64>,
    /// Whether `prims` hold the move from `from_x` to `to_x` in this step attempt (a full Newton
    /// update is first limited, then checked: the same move twice).
    moved: bool,
    /// A full update shortened to the trust radius (`StepContext::step_limit`): its unknowns
    /// (built as Newton builds its trial, [`trial_point`]), its end configuration and its
    /// primitives.
    short_x: Vec<f64>,
    short: Snapshot,
    short_prims: Vec<Prim>,
    /// Whether `short_*` hold the shortened move from `from_x` (until used, `from` changes or a
    /// new step attempt starts).
    short_ready: bool,
    /// What shortened Newton's updates so far.
    limits: NewtonLimits,
    /// The trust radius in contact radii, if not [`guard::TRUST_RADII`] (the last resort of
    /// [`Stepper::step`]).
    trust_radii: Option<f64>,
}

impl GuardScratch {
    /// Fills `from` for the unknowns `x` unless it already holds them.
    fn fill_from(&mut self, system: &System, frame: &ContactFrame, x: &[f64]) {
        if self.from_x.as_slice() != x {
            let scene = &frame.scene;
            self.from.fill(system, scene.env, scene.chain, &frame.layout, x);
            self.from_x.clear();
            self.from_x.extend_from_slice(x);
            self.moved = false;
            self.short_ready = false;
        }
    }

    /// Fills `from` and `to` for the move from `from` to `to`, unless they already hold it (the
    /// move's primitives are then not collected).
    fn fill_ends(&mut self, system: &System, frame: &ContactFrame, from: &[f64], to: &[f64]) {
        self.fill_from(system, frame, from);
        if self.to_x.as_slice() != to {
            let scene = &frame.scene;
            self.to.fill(system, scene.env, scene.chain, &frame.layout, to);
            self.to_x.clear();
            self.to_x.extend_from_slice(to);
            self.moved = false;
        }
    }

    /// Fills `from`, `to` and the move's primitives for the move from `from` to `to`, unless
    /// they already hold it.
    ///
    /// When the move is the trust-shortened one `step_limit` prepared (Newton's next trial after
    /// a trust-limited update), its end and primitives are taken from there instead of filled
    /// and collected again.
    fn fill_move(&mut self, system: &System, frame: &ContactFrame, from: &[f64], to: &[f64]) {
        self.fill_from(system, frame, from);
        if self.short_ready && self.to_x.as_slice() != to && self.short_x.as_slice() == to {
            std::mem::swap(&mut self.to, &mut self.short);
            std::mem::swap(&mut self.to_x, &mut self.short_x);
            std::mem::swap(&mut self.prims, &mut self.short_prims);
            self.short_ready = false;
            self.moved = true;
            return;
        }
        self.fill_ends(system, frame, from, to);
        if !self.moved {
            collect_both(&frame.scene, &self.from, &self.to, &mut self.prims);
            self.moved = true;
        }
    }
}

/// Column-major accumulator (zeroed by its maker) that ignores writes when no Jacobian is
/// wanted: the step's Jacobian below [`bucklebot_elastica::dense::SPARSE_MIN`] unknowns.
struct Jac<'a> {
    a: Option<&'a mut [f64]>,
    m: usize,
}

impl JacAdd for Jac<'_> {
    #[inline]
    fn add(&mut self, row: usize, col: usize, v: f64) {
        if let Some(a) = self.a.as_deref_mut() {
            a[row + col * self.m] += v;
        }
    }

    fn wanted(&self) -> bool {
        self.a.is_some()
    }
}

/// The step's Jacobian of a large system, filled through [`DenseLu::fill`] (which records the
/// entries written). A type of its own, so that the small systems' fill ([`Jac`]) pays no test
/// for the recording on each entry: it cost the disc room of scenarios/bucklebot-discs.toml
/// about 4 % (docs/PERFORMANCE.md, "Scaling").
struct TrackedJac<'a>(MatrixFill<'a>);

impl JacAdd for TrackedJac<'_> {
    #[inline]
    fn add(&mut self, row: usize, col: usize, v: f64) {
        self.0.add(row, col, v);
    }

    fn wanted(&self) -> bool {
        true
    }
}

impl<'a> StepContext<'a> {
    fn new(
        system: &'a System,
        cheb: &'a Cheb,
        old: &'a State,
        dt: f64,
        drag: f64,
        kicks: &'a [Kick],
        contact: Option<ContactFrame<'a>>,
    ) -> Self {
        Self { system, cheb, old, dt, drag, kicks, contact }
    }

    /// How far along the update from `from` to `to` Newton may go: the smallest of the trust
    /// radius's fraction ([`guard::trust_limit`]) and Newton's contact filters'
    /// ([`guard::filter_limit`]).
    ///
    /// When the trust radius shortens the update, the filters run over the primitives of the
    /// shortened move only (their depth and slip still interpolated along the full update, as
    /// without the trust radius). A full update that moves the beam by many contact radii sweeps
    /// its points' boxes over much of the beam and of the world (about 1200 candidate primitives
    /// per update against 17 in the disc room of scenarios/bucklebot-discs.toml, counted once
    /// with temporary counters: docs/PERFORMANCE.md); the ones left
    /// out do not come near over the move Newton may take, and every contact of `from` (the
    /// only ones the slip filter looks at) is in the shortened move's list.
    ///
    /// The shortened move is kept: when Newton's next trial is exactly it (α set by the trust
    /// radius), [`Self::admissible`] checks it without filling and sweeping it again.
    fn step_limit(&self, from: &[f64], dx: &[f64], to: &[f64], scratch: &RefCell<GuardScratch>) -> f64 {
        let Some(frame) = &self.contact else { return 1.0 };
        let scene = &frame.scene;
        let mut guard_buffers = scratch.borrow_mut();
        guard_buffers.fill_ends(self.system, frame, from, to);
        let radii = guard_buffers.trust_radii.unwrap_or(guard::TRUST_RADII);
        let trust = guard::trust_limit(scene, &guard_buffers.from, &guard_buffers.to, radii);
        let (depth, slip) = if trust < 1.0 {
            let GuardScratch { from: a, to: b, short_x, short, short_prims, short_ready, .. } =
                &mut *guard_buffers;
            short_x.resize(from.len(), 0.0);
            trial_point(from, dx, trust, short_x);
            short.fill(self.system, scene.env, scene.chain, &frame.layout, short_x);
            collect_both(scene, a, short, short_prims);
            *short_ready = true;
            guard::filter_limit(scene, a, b, short_prims)
        } else {
            guard_buffers.fill_move(self.system, frame, from, to);
            let GuardScratch { from: a, to: b, prims, .. } = &*guard_buffers;
            guard::filter_limit(scene, a, b, prims)
        };
        let alpha = depth.min(slip).min(trust);
        let limits = &mut guard_buffers.limits;
        limits.updates += 1;
        if alpha < 1.0 {
            // The smallest of the three set α (ties to the trust radius, then the depth).
            if trust <= depth.min(slip) {
                limits.trust += 1;
            } else if depth <= slip {
                limits.depth += 1;
            } else {
                limits.slip += 1;
            }
        }
        alpha
    }

    /// Whether moving the unknowns from `from` to `to` passes the contact guard: the tunnelling
    /// rules and Newton's filters ([`guard`]).
    fn admissible(&self, from: &[f64], to: &[f64], scratch: &RefCell<GuardScratch>) -> bool {
        let Some(frame) = &self.contact else { return true };
        let scene = &frame.scene;
        let mut guard_buffers = scratch.borrow_mut();
        guard_buffers.fill_move(self.system, frame, from, to);
        let GuardScratch { from: a, to: b, prims, .. } = &*guard_buffers;
        let verdict = match guard::check_crossings(scene, a, b) {
            Ok(()) => guard::check_filters(scene, a, b, prims).map_err(|reason| (reason, false)),
            Err(reason) => Err((reason, true)),
        };
        match verdict {
            Ok(()) => true,
            Err((reason, crossing)) => {
                let limits = &mut guard_buffers.limits;
                if crossing {
                    limits.crossings += 1;
                } else {
                    limits.filters += 1;
                }
                guard_buffers.refused = Some(reason);
                false
            }
        }
    }

    fn body_offset(&self, i: usize) -> usize {
        Layout::new(self.cheb.degree + 1, self.system.beams.len(), self.system.bodies.len()).body(i)
    }

    /// The residual at `x` into `r` and, if `j` wants it, its Jacobian into `j` (zeroed by
    /// whoever made it).
    fn eval(&self, x: &[f64], r: &mut [f64], j: &mut impl JacAdd) {
        self.body_rows(x, r, j);
        for (b, beam) in self.system.beams.iter().enumerate() {
            self.beam_rows(b, beam, x, r, j);
        }
        if let Some(frame) = &self.contact {
            frame.add_terms(x, r, j);
        }
    }

    /// The residual at `x` into `r` alone.
    fn residual_only(&self, x: &[f64], r: &mut [f64]) {
        self.eval(x, r, &mut Jac { a: None, m: r.len() });
    }

    /// The residual and its Jacobian into the column-major `jac`, zeroed here.
    fn eval_dense(&self, x: &[f64], r: &mut [f64], jac: &mut [f64]) {
        jac.fill(0.0);
        let m = r.len();
        self.eval(x, r, &mut Jac { a: Some(jac), m });
    }

    /// The microbots' rows: drive, drag, inertia and the noise's kicks.
    fn body_rows(&self, x: &[f64], r: &mut [f64], j: &mut impl JacAdd) {
        let dt = self.dt;
        for (i, body) in self.system.bodies.iter().enumerate() {
            let o = self.body_offset(i);
            let (s, c) = x[o + 2].sin_cos();
            let old = &self.old.poses[i];
            let kick = self.kicks[i];
            let rot = body.lambda * body.lambda / 12.0;
            // Inertia (ζ⁻²): backward Euler on the velocity, ζ⁻²((x − x_old)/Δt − v_old).
            let m = body.inertia;
            let v_old = self.old.velocities[i];
            let w_old = self.old.angular_velocities[i];
            let inertial_x = m * ((x[o] - old.position.x) / dt - v_old.x);
            let inertial_y = m * ((x[o + 1] - old.position.y) / dt - v_old.y);
            let inertial_psi = m * rot * ((x[o + 2] - old.angle) / dt - w_old);
            r[o] = inertial_x + x[o] - old.position.x - dt * body.force * c - kick.dx.x;
            r[o + 1] = inertial_y + x[o + 1] - old.position.y - dt * body.force * s - kick.dx.y;
            // The rotational drag c·(λ²/12) (BodyParams::rot_drag; the kick is an angle, the same
            // for any c).
            let drag = body.rot_drag * rot;
            r[o + 2] = inertial_psi + drag * (x[o + 2] - old.angle - kick.dpsi);
            j.add(o, o, 1.0 + m / dt);
            j.add(o, o + 2, dt * body.force * s);
            j.add(o + 1, o + 1, 1.0 + m / dt);
            j.add(o + 1, o + 2, -dt * body.force * c);
            j.add(o + 2, o + 2, rot * (body.rot_drag + m / dt));
        }
    }

    /// Beam `b`'s rows (clamp angles, interior collocation with the beam drag, closure) and its
    /// loads on the microbots it is clamped to.
    fn beam_rows(&self, b: usize, beam: &BeamLink, x: &[f64], r: &mut [f64], j: &mut impl JacAdd) {
        let dt = self.dt;
        let n_deg = self.cheb.degree;
        let np = n_deg + 1;
        let poses_angle = |i: usize| x[self.body_offset(i) + 2];
        let ob = b * (np + 2);
        let theta = &x[ob..ob + np];
        let (nx, ny) = (x[ob + np], x[ob + np + 1]);
        let theta_old = &self.old.beams[b].theta;
        // Clamp angles.
        match beam.start {
            Anchor::Body(a) => {
                r[ob] = theta[0] - poses_angle(a);
                j.add(ob, self.body_offset(a) + 2, -1.0);
            }
            Anchor::Fixed { angle, .. } => r[ob] = theta[0] - angle,
        }
        j.add(ob, ob, 1.0);
        match beam.end {
            Anchor::Body(e) => {
                r[ob + n_deg] = theta[n_deg] - (poses_angle(e) - PI);
                j.add(ob + n_deg, self.body_offset(e) + 2, -1.0);
            }
            Anchor::Fixed { angle, .. } => r[ob + n_deg] = theta[n_deg] - angle,
        }
        j.add(ob + n_deg, ob + n_deg, 1.0);
        // Interior collocation with beam drag.
        let drag = self.drag / dt;
        let mut sc = [(0.0, 0.0); 257];
        for (k, t) in theta.iter().enumerate() {
            sc[k] = t.sin_cos();
        }
        for i in 1..n_deg {
            let row = self.cheb.d2_row(i);
            let (s, c) = sc[i];
            r[ob + i] = dot(row, theta) - nx * s + ny * c - drag * (theta[i] - theta_old[i]);
            for (k, d) in row.iter().enumerate() {
                j.add(ob + i, ob + k, *d);
            }
            j.add(ob + i, ob + i, -nx * c - ny * s - drag);
            j.add(ob + i, ob + np, -s);
            j.add(ob + i, ob + np + 1, c);
        }
        // Closure ∫ e_t ds = r(1) − r(0).
        let (cx_row, cy_row) = (ob + np, ob + np + 1);
        let (mut cx, mut cy) = (0.0, 0.0);
        for k in 0..np {
            let (s, c) = sc[k];
            let w = self.cheb.weights[k];
            cx += w * c;
            cy += w * s;
            j.add(cx_row, ob + k, -w * s);
            j.add(cy_row, ob + k, w * c);
        }
        for (anchor, sign) in [(beam.end, -1.0), (beam.start, 1.0)] {
            match anchor {
                Anchor::Body(i) => {
                    let o = self.body_offset(i);
                    let half = 0.5 * self.system.bodies[i].lambda;
                    let (s, c) = x[o + 2].sin_cos();
                    cx += sign * (x[o] + half * c);
                    cy += sign * (x[o + 1] + half * s);
                    j.add(cx_row, o, sign);
                    j.add(cx_row, o + 2, -sign * half * s);
                    j.add(cy_row, o + 1, sign);
                    j.add(cy_row, o + 2, sign * half * c);
                }
                Anchor::Fixed { position, .. } => {
                    cx += sign * position.x;
                    cy += sign * position.y;
                }
            }
        }
        r[cx_row] = cx;
        r[cy_row] = cy;
        // Loads on the bodies: R = n, Q = m(0) at a start; R = −n, Q = −m(1) at an end.
        for (anchor, sign, node) in [(beam.start, 1.0, 0usize), (beam.end, -1.0, n_deg)] {
            let Anchor::Body(i) = anchor else { continue };
            let o = self.body_offset(i);
            let half = 0.5 * self.system.bodies[i].lambda;
            let (s, c) = x[o + 2].sin_cos();
            let (rx, ry) = (sign * nx, sign * ny);
            let d1 = self.cheb.d1_row(node);
            let q = sign * dot(d1, theta);
            r[o] -= dt * rx;
            r[o + 1] -= dt * ry;
            j.add(o, ob + np, -dt * sign);
            j.add(o + 1, ob + np + 1, -dt * sign);
            let torque = half * (c * ry - s * rx) + q;
            r[o + 2] -= dt * torque;
            j.add(o + 2, o + 2, -dt * half * (-s * ry - c * rx));
            j.add(o + 2, ob + np, -dt * half * (-s) * sign);
            j.add(o + 2, ob + np + 1, -dt * half * c * sign);
            for (k, d) in d1.iter().enumerate() {
                j.add(o + 2, ob + k, -dt * sign * d);
            }
        }
    }
}

impl NewtonSystem for StepSystem<'_> {
    fn size(&self) -> usize {
        self.ctx.system.beams.len() * (self.ctx.cheb.degree + 3) + 3 * self.ctx.system.bodies.len()
    }

    fn residual(&mut self, x: &[f64], r: &mut [f64]) {
        self.ctx.residual_only(x, r);
    }

    fn residual_and_factor(&mut self, x: &[f64], r: &mut [f64]) -> bool {
        if self.lu.is_sparse() {
            self.ctx.eval(x, r, &mut TrackedJac(self.lu.fill()));
        } else {
            self.ctx.eval_dense(x, r, self.lu.data_mut());
        }
        self.lu.factor()
    }

    fn solve(&mut self, rhs: &mut [f64]) -> bool {
        self.lu.solve(rhs)
    }

    fn admissible(&mut self, from: &[f64], to: &[f64]) -> bool {
        self.ctx.admissible(from, to, self.guard)
    }

    fn step_limit(&mut self, from: &[f64], dx: &[f64], to: &[f64]) -> f64 {
        self.ctx.step_limit(from, dx, to, self.guard)
    }

    fn step_norm(&self, dx: &[f64]) -> f64 {
        if self.ctx.contact.is_none() {
            return dx.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        }
        // Angles and lengths as they are, forces n relative to the structure's push Σ𝓕.
        let np = self.ctx.cheb.degree + 1;
        let push: f64 = self.ctx.system.bodies.iter().map(|b| b.force).sum::<f64>().max(1.0);
        let layout = Layout::new(np, self.ctx.system.beams.len(), self.ctx.system.bodies.len());
        dx.iter()
            .enumerate()
            .map(|(k, v)| if layout.is_force(k) { v.abs() / push } else { v.abs() })
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::{BeamLink, BodyParams};

    /// The variance of a correlated-noise step's rotation, 2x − 3 + 4e^{−x} − e^{−2x} (x = Δt/τ),
    /// to full precision where the closed form cancels: against its Taylor series at small x,
    /// continuous where the code switches from series to closed form, and the conditional
    /// variance left after the end rate is known (≈ x³/6, a difference of two terms ≈ x³) still
    /// accurate at Δt/τ = 10⁻⁶, where the closed form alone has lost about 10⁻³ of it.
    #[test]
    fn the_correlated_rotation_variance_is_exact_at_tiny_steps() {
        for x in [1e-9, 1e-6, 1e-3, 1e-2] {
            let taylor = x * x * x * (2.0 / 3.0 - x / 2.0 + 7.0 * x * x / 30.0 - x * x * x / 12.0);
            let f = integral_variance_factor(x);
            assert!((f / taylor - 1.0).abs() < 1e-13 + 0.1 * x.powi(4), "x = {x}: {f} against {taylor}");
        }
        let closed = |x: f64| {
            let e1 = -(-x).exp_m1();
            2.0 * x - 2.0 * e1 - e1 * e1
        };
        for x in [0.3, 0.4999999, 0.5, 1.0, 10.0] {
            let f = integral_variance_factor(x);
            assert!((f / closed(x) - 1.0).abs() < 1e-13, "x = {x}: {f} against {}", closed(x));
        }
        for x in [1e-6f64, 1e-5, 1e-4] {
            let e1 = -(-x).exp_m1();
            let rest = integral_variance_factor(x) - e1 * e1 * e1 / (2.0 - e1);
            assert!((rest / (x * x * x / 6.0) - 1.0).abs() < 1e-7, "x = {x}: {rest}");
        }
    }

    /// The sweep finds the pair an all-pairs scan finds first, with its depth, on random fields
    /// of discs (some overlapping), for allowed depths of both signs.
    #[test]
    fn the_disc_sweep_finds_the_first_overlap_of_the_all_pairs_scan() {
        use bucklebot_contact::geometry::{disc_disc, Disc};
        let mut rng = bucklebot_contact::rng::SplitMix64::new(7);
        for case in 0..300 {
            let n = 1 + case % 40;
            let discs: Vec<Disc> = (0..n)
                .map(|_| {
                    Disc::new(
                        Vector2::new(rng.uniform(0.0, 4.0), rng.uniform(0.0, 4.0)),
                        rng.uniform(0.05, 0.4),
                    )
                })
                .collect();
            let allowed = [0.0, 0.01, -0.05, 0.3][case % 4];
            let mut brute = None;
            'scan: for d in 0..n {
                for e in d + 1..n {
                    let depth = disc_disc(&discs[d], &discs[e]).depth;
                    if depth > allowed {
                        brute = Some((d, e, depth));
                        break 'scan;
                    }
                }
            }
            assert_eq!(first_disc_overlap(&discs, allowed), brute, "case {case}");
        }
    }

    /// The worst relative error |J − J_fd| / (1 + |J|) of the step's Jacobian at `x` against
    /// central differences of step `h`, with its entry (row, column).
    pub(super) fn jacobian_error(ctx: &StepContext, x: &[f64], h: f64) -> (f64, usize, usize) {
        jacobian_error_of(ctx, x, h, |_| {})
    }

    /// [`jacobian_error`] of the analytic Jacobian as `alter` leaves it (a test of the test).
    pub(super) fn jacobian_error_of(
        ctx: &StepContext,
        x: &[f64],
        h: f64,
        alter: impl Fn(&mut [f64]),
    ) -> (f64, usize, usize) {
        let m = x.len();
        let mut jac = vec![0.0; m * m];
        let mut r = vec![0.0; m];
        ctx.eval_dense(x, &mut r, &mut jac);
        alter(&mut jac);
        // Fourth-order central differences at h and h/2. Their difference estimates the
        // difference quotient's own error (truncation, round-off, and the O(h) error of a stencil
        // straddling a kink of the C¹ contact laws); an entry counts as wrong by what exceeds four
        // times that estimate. The same for the pairs (4h, 2h) and (2h, h), and an entry's error
        // is the smallest of the three: round-off grows as h shrinks, truncation as it grows, and
        // a stencil straddles a switch of the contact set (a primitive turning on, the closest
        // element changing, stick turning to slip) at some h and not at others, while a wrong
        // entry differs by the same amount at every h. The three pairs are taken at h and again
        // at h/3, and the entry's error is the smaller of the two: the proptest once found a
        // configuration (kept in proptest-regressions/stepper.txt) whose stencils straddled a
        // switch in all three pairs at h = 1e-5 (relative error 5.3e-5) and in none at 1e-4,
        // 3e-5, 3e-6 or 1e-6. (Five pairs at one base, 8h to h/4, hid an entry of a microbot's
        // row off by 3e-5 behind the widest stencil's noise; the two bases do not:
        // `the_jacobian_check_finds_a_wrong_entry`.)
        // Round-off alone: a residual of size |r| resolves differences down to ≈ ε|r|/h (the
        // barrier past its cutoff makes |r| large); 100 ε|r|/h is counted as noise too.
        let difference = |k: usize, h: f64, out: &mut (Vec<f64>, Vec<f64>)| {
            let mut rs = [vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]];
            for (j, shift) in [2.0, 1.0, -1.0, -2.0].iter().enumerate() {
                let mut xs = x.to_vec();
                xs[k] += shift * h;
                ctx.residual_only(&xs, &mut rs[j]);
            }
            out.0.clear();
            out.0.extend(
                (0..m).map(|i| (-rs[0][i] + 8.0 * rs[1][i] - 8.0 * rs[2][i] + rs[3][i]) / (12.0 * h)),
            );
            out.1.clear();
            out.1.extend(
                (0..m).map(|i| 100.0 * f64::EPSILON * rs.iter().map(|r| r[i].abs()).fold(0.0, f64::max) / h),
            );
        };
        let mut worst = (0.0, 0, 0);
        let mut d: [(Vec<f64>, Vec<f64>); 4] = Default::default();
        let mut e: [(Vec<f64>, Vec<f64>); 4] = Default::default();
        for k in 0..m {
            for (out, scale) in d.iter_mut().zip([4.0, 2.0, 1.0, 0.5]) {
                difference(k, scale * h, out);
            }
            // The same stencils at a second base step, h/3, each entry's error being the smaller
            // of the two.
            for (out, scale) in e.iter_mut().zip([4.0, 2.0, 1.0, 0.5]) {
                difference(k, scale * h / 3.0, out);
            }
            for i in 0..m {
                let exact = jac[i + k * m];
                let excess = |coarse: &(Vec<f64>, Vec<f64>), fine: &(Vec<f64>, Vec<f64>)| {
                    let noise = 4.0 * (coarse.0[i] - fine.0[i]).abs() + fine.1[i];
                    ((fine.0[i] - exact).abs() - noise).max(0.0) / (1.0 + exact.abs())
                };
                let at = |d: &[(Vec<f64>, Vec<f64>)]| {
                    d.windows(2).map(|w| excess(&w[0], &w[1])).fold(f64::INFINITY, f64::min)
                };
                let err = at(&d).min(at(&e));
                if err > worst.0 {
                    worst = (err, i, k);
                }
            }
        }
        worst
    }

    /// The analytic Jacobian of the step against central differences, for a bucklebot and a tail
    /// at a generic (non-equilibrium) point.
    #[test]
    fn jacobian_matches_central_differences() {
        let bucklebot = System::bucklebot(BodyParams::new(40.0, 0.3));
        let tail = System::tail(BodyParams::new(25.0, 0.2));
        let chain = System {
            bodies: vec![BodyParams { inertia: 0.3, ..BodyParams::new(10.0, 0.4) }; 3],
            beams: vec![
                BeamLink { start: Anchor::Body(0), end: Anchor::Body(1) },
                BeamLink { start: Anchor::Body(1), end: Anchor::Body(2) },
            ],
        };
        for system in [bucklebot, tail, chain] {
            let config = StepperConfig { degree: 8, beam_drag: 1e-2, ..Default::default() };
            let mut stepper = Stepper::new(system.clone(), config, None).expect("stepper");
            let poses: Vec<Pose> = (0..system.bodies.len())
                .map(|i| Pose {
                    position: Vector2::new(0.9 * i as f64, 0.1 * i as f64),
                    angle: 0.3 + 2.5 * i as f64,
                })
                .collect();
            let mut state = stepper.initial_state(poses).expect("state");
            state.velocities.iter_mut().for_each(|v| *v = Vector2::new(0.3, -0.2));
            state.angular_velocities.iter_mut().for_each(|w| *w = 0.7);
            let m = stepper.x.len();
            let x: Vec<f64> = (0..m).map(|k| 0.2 * ((k as f64) * 1.7).sin() + 0.05 * k as f64).collect();
            let kicks = vec![Kick { dx: Vector2::new(0.01, -0.02), dpsi: 0.03 }; system.bodies.len()];
            let ctx = StepContext {
                system: &system,
                cheb: &stepper.cheb,
                old: &state,
                dt: 0.01,
                drag: 1e-2,
                kicks: &kicks,
                contact: None,
            };
            let (worst, i, k) = jacobian_error(&ctx, &x, 1e-5);
            assert!(worst < 1e-5, "J[{i},{k}]: relative error {worst:e}");
            let _ = &mut stepper;
        }
    }
}

#[cfg(test)]
mod median_tests {
    use super::median_of_counts;

    #[test]
    #[allow(clippy::float_cmp)] // medians of integers are exact halves
    fn median_of_a_histogram() {
        assert!(median_of_counts(&[]).is_nan());
        assert!(median_of_counts(&[0, 0]).is_nan());
        // Values 1, 2, 2, 5: median 2.
        assert_eq!(median_of_counts(&[0, 1, 2, 0, 0, 1]), 2.0);
        // Values 1, 5: median 3.
        assert_eq!(median_of_counts(&[0, 1, 0, 0, 0, 1]), 3.0);
        // Value 4 alone.
        assert_eq!(median_of_counts(&[0, 0, 0, 0, 7]), 4.0);
    }
}

#[cfg(test)]
mod bridge_tests {
    use super::*;
    use crate::system::BodyParams;

    /// The Brownian bridge: the two halves add up to the whole kick exactly, and the random part
    /// of a half has mean half the whole and variance D·Δt/2 about it.
    #[test]
    fn split_kicks_is_the_brownian_bridge() {
        let body = BodyParams {
            rot_diffusion: 2.0,
            trans_diffusion: 0.5,
            bias_rate: 3.0,
            ..BodyParams::new(1.0, 1.0)
        };
        let mut stepper =
            Stepper::new(System::single(body), StepperConfig::default(), Some((5, 0))).expect("stepper");
        let dt = 0.01;
        let whole = vec![Kick { dx: Vector2::new(0.02, -0.01), dpsi: 0.05 }];
        let n = 20000;
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        for _ in 0..n {
            let (a, b) = stepper.split_kicks(&whole, dt);
            assert!((a[0].dpsi + b[0].dpsi - whole[0].dpsi).abs() < 1e-15);
            assert!((a[0].dx + b[0].dx - whole[0].dx).norm() < 1e-15);
            let deviation = (a[0].dpsi - 0.5 * 3.0 * dt) - 0.5 * (whole[0].dpsi - 3.0 * dt);
            sum += deviation;
            sum_sq += deviation * deviation;
        }
        let mean = sum / n as f64;
        let var = sum_sq / n as f64 - mean * mean;
        let expected = 0.5 * 2.0 * dt;
        assert!(mean.abs() < 4.0 * (expected / n as f64).sqrt(), "mean {mean}");
        assert!((var / expected - 1.0).abs() < 0.05, "variance {var} vs {expected}");
    }
}

/// The pair of discs `(d, e, depth)`, `d < e`, first in the order `(d, e)` whose overlap is
/// deeper than `allowed`, by a sweep along x over the discs' boxes (each widened by
/// `max(0, −allowed)`): `O(D log D)` plus the pairs whose boxes meet, where checking every pair
/// costs `O(D²)` (12.5 million pairs for 5000 discs).
fn first_disc_overlap(
    discs: &[bucklebot_contact::geometry::Disc],
    allowed: f64,
) -> Option<(usize, usize, f64)> {
    let margin = (-allowed).max(0.0);
    let lo = |d: &bucklebot_contact::geometry::Disc| d.center.x - d.radius - margin;
    let mut order: Vec<usize> = (0..discs.len()).collect();
    order.sort_by(|&a, &b| lo(&discs[a]).total_cmp(&lo(&discs[b])));
    let mut first: Option<(usize, usize, f64)> = None;
    for (k, &a) in order.iter().enumerate() {
        let da = &discs[a];
        let hi = da.center.x + da.radius + margin;
        for &b in &order[k + 1..] {
            let db = &discs[b];
            if lo(db) > hi {
                break;
            }
            if (da.center.y - db.center.y).abs() > da.radius + db.radius + 2.0 * margin {
                continue;
            }
            let depth = bucklebot_contact::geometry::disc_disc(da, db).depth;
            let (d, e) = (a.min(b), a.max(b));
            if depth > allowed && first.is_none_or(|(fd, fe, _)| (d, e) < (fd, fe)) {
                first = Some((d, e, depth));
            }
        }
    }
    first
}

#[cfg(test)]
mod contact_jacobian_tests {
    use super::*;
    use crate::system::{BeamLink, BodyParams};
    use bucklebot_contact::geometry::Segment;
    use bucklebot_contact::world::{DiscBody, LengthUnit};
    use bucklebot_contact::World;
    use proptest::prelude::*;

    /// The worst relative error of the step's Jacobian against central differences at the
    /// unknowns of `state` moved by `bump(k)` (k the unknown's index), in `world`; with the
    /// primitives active there.
    fn jacobian_case(
        system: &System,
        state_of: impl Fn(&mut Stepper) -> State,
        world: World,
        bump: impl Fn(usize) -> f64,
    ) -> (f64, usize, usize, Vec<Prim>) {
        jacobian_case_h(system, state_of, world, bump, 1e-5)
    }

    fn jacobian_case_h(
        system: &System,
        state_of: impl Fn(&mut Stepper) -> State,
        world: World,
        bump: impl Fn(usize) -> f64,
        h: f64,
    ) -> (f64, usize, usize, Vec<Prim>) {
        let config = StepperConfig { degree: 10, beam_drag: 1e-2, ..Default::default() };
        let env = Environment::with_shapes(world, 0.1, 0.01).expect("env");
        let mut stepper = Stepper::new(system.clone(), config, None).expect("stepper").with_environment(env);
        let mut state = state_of(&mut stepper);
        for (i, v) in state.velocities.iter_mut().enumerate() {
            *v = Vector2::new(0.3, -0.2 + 0.1 * i as f64);
        }
        if let Some(v) = state.disc_velocities.first_mut() {
            *v = Vector2::new(0.5, -0.3);
        }
        let dt = 0.01;
        let env = stepper.env.as_ref().expect("env");
        let chain = stepper.chain.as_ref().expect("chain");
        stepper.old_snap = Snapshot::of_state(system, env, chain, &state);
        stepper.old_discs = env.discs(&state);
        stepper.old_disc_velocities.clone_from(&state.disc_velocities);
        stepper.load_guess(&state, dt, false);
        let mut x = stepper.x.clone();
        for (k, v) in x.iter_mut().enumerate() {
            *v += bump(k);
        }
        let laws = stepper.env.as_ref().map(|e| e.laws());
        let ctx = stepper.context(&state, dt, laws.as_ref());
        let frame = ctx.contact.as_ref().expect("frame");
        let mut snap = Snapshot::default();
        snap.fill(system, frame.scene.env, frame.scene.chain, &frame.layout, &x);
        let mut prims = Vec::new();
        frame.scene.collect(&snap, &mut prims);
        let active: Vec<Prim> =
            prims.iter().copied().filter(|p| frame.scene.eval(p, &snap).is_some()).collect();
        // h = 1e-5 with the fourth-order stencil: truncation (∝ h⁴) and round-off (∝ 1/h) balance.
        let (worst, i, k) = super::tests::jacobian_error(&ctx, &x, h);
        (worst, i, k, active)
    }

    fn frictional(mut world: World) -> World {
        world.params.friction.beam_wall = 0.3;
        world.params.friction.beam_disc = 0.2;
        world.params.friction.beam_beam = 0.25;
        world.params.friction.beam_microbot = 0.15;
        world
    }

    /// Three microbots and two beams, beam 1 alongside beam 0 `gap` away, with walls, a wall end
    /// and discs placed against beam 0's chain and the microbots (depths in ℓ).
    fn two_beams(
        gap: f64,
        wall_depth: f64,
        vertex_depth: f64,
        force: f64,
        lambda: f64,
    ) -> (System, Vec<Pose>, World) {
        let body = BodyParams { inertia: 0.2, ..BodyParams::new(force, lambda) };
        let system = System {
            bodies: vec![body; 3],
            beams: vec![
                BeamLink { start: Anchor::Body(0), end: Anchor::Body(1) },
                BeamLink { start: Anchor::Body(2), end: Anchor::Body(1) },
            ],
        };
        let half = 0.5 * lambda;
        let poses = vec![
            Pose { position: Vector2::new(0.0, 0.0), angle: 0.05 },
            Pose { position: Vector2::new(1.0 + 2.0 * half, 0.05), angle: PI - 0.05 },
            Pose { position: Vector2::new(0.02, gap), angle: 0.03 },
        ];
        let config = StepperConfig { degree: 10, ..Default::default() };
        let mut probe = Stepper::new(system.clone(), config, None).expect("stepper").with_environment(
            Environment::with_shapes(World::new(LengthUnit::BeamLength), 0.1, 0.01).expect("env"),
        );
        let probe_state = probe.initial_state(poses.clone()).expect("state");
        let chain0 = probe.chain_points(&probe_state)[0].clone();
        let (p30, mid) = (chain0[30], 0.5 * (chain0[70] + chain0[71]));
        let b1 = poses[1].position;
        let mut world = World::new(LengthUnit::BeamLength).with_walls([
            Segment::new(
                p30 + Vector2::new(-0.1, wall_depth - 0.01),
                p30 + Vector2::new(0.1, wall_depth - 0.01),
            ),
            Segment::new(mid + Vector2::new(0.0, -0.3), mid + Vector2::new(0.0, vertex_depth - 0.01)),
            Segment::new(b1 + Vector2::new(0.0, -0.04), b1 + Vector2::new(0.5, -0.04)),
        ]);
        world.discs = vec![
            DiscBody { disc: Disc::new(chain0[55] + Vector2::new(0.0, 0.075), 0.07), drag: 0.5, mass: 0.0 },
            DiscBody { disc: Disc::new(Vector2::new(-0.05, -0.07), 0.03), drag: 0.5, mass: 0.0 },
        ];
        (system, poses, frictional(world))
    }

    /// A noisy frictional bucklebot pressed into a dead end for 500 steps: the stepper that took
    /// them, a second stepper of the same system (to restore onto), the state and the step.
    fn pressed_bucklebot() -> (Stepper, Stepper, State, f64) {
        use bucklebot_contact::generate::dead_end;
        let body = BodyParams::new(40.0, 0.3);
        let mut world = World::new(LengthUnit::BeamLength).with_walls(dead_end(0.45, 2.0).expect("walls"));
        world.params.friction.microbot_wall = 0.3;
        let env = Environment::for_lambda(frictional(world), body.lambda).expect("env");
        let config = StepperConfig::for_contact(body.force);
        let placed = crate::launch::settled_bucklebot(body, config, 30.0, Vector2::new(-1.0, 0.0), 0.0)
            .expect("settled");
        let build = || {
            Stepper::new(System::bucklebot(body), config, Some((3, 0)))
                .expect("stepper")
                .with_environment(env.clone())
        };
        let (mut plain, second) = (build(), build());
        let mut state = plain.adopt(placed);
        let dt = 0.01 / body.force;
        for _ in 0..500 {
            plain.step(&mut state, dt).expect("step");
        }
        (plain, second, state, dt)
    }

    /// The largest difference of two states' poses (position and angle) and beam angles.
    fn state_distance(a: &State, b: &State) -> f64 {
        let mut worst = 0.0_f64;
        for (p, q) in a.poses.iter().zip(&b.poses) {
            worst = worst.max((p.position - q.position).norm()).max((p.angle - q.angle).abs());
        }
        for (p, q) in a.beams.iter().zip(&b.beams) {
            worst = p.theta.iter().zip(&q.theta).fold(worst, |w, (x, y)| w.max((x - y).abs()));
        }
        worst
    }

    /// The last resort's mechanics, with the default path made to fail (a test hook): a pressed
    /// noisy bucklebot's step is taken by the first other trust radius and lands where a plain
    /// step at that radius lands; the count and the restored trust radius are right; and when
    /// every path fails, the state is where the default path left it and the error says the
    /// resort failed too.
    #[test]
    fn the_last_resort_takes_a_step_the_default_path_cannot() {
        let (plain, mut resort, state, dt) = pressed_bucklebot();
        // The reference: the same step at the resort's first trust radius, solved directly.
        let mut reference = state.clone();
        resort.restore(&plain.checkpoint()).expect("restore");
        resort.guard_scratch.borrow_mut().trust_radii = Some(OTHER_TRUST_RADII[0]);
        resort.step(&mut reference, dt).expect("step at the other radius");
        resort.guard_scratch.borrow_mut().trust_radii = None;
        // The resort, reached because every default-path solve fails.
        resort.restore(&plain.checkpoint()).expect("restore");
        resort.fail_default_path = true;
        let mut taken = state.clone();
        resort.step(&mut taken, dt).expect("the resort takes the step");
        assert_eq!(resort.other_path_steps(), 1);
        assert!(resort.guard_scratch.borrow().trust_radii.is_none(), "the trust radius was not put back");
        assert_eq!(
            resort.bridged_steps(),
            plain.bridged_steps() + 20,
            "the default path was not split to the bottom first"
        );
        // The same root (from another start: the resort's solve is cold, the reference's warm).
        let worst = state_distance(&taken, &reference);
        assert!(worst < 1e-7, "the resort's step is {worst:e} from the plain step at its trust radius");
        // Every path failing: the error names the resort, the state is the default path's.
        resort.restore(&plain.checkpoint()).expect("restore");
        resort.fail_every_path = true;
        let mut failed = state.clone();
        let before = failed.clone();
        let error = resort.step(&mut failed, dt).expect_err("no path can pass");
        println!("{error}");
        assert!(error.to_string().contains("the last resort"), "{error}");
        // Weak: with every solve refused no split advances, so this only checks that nothing
        // moved; a default path that gives up part way through its splits is not tested.
        assert_eq!(failed, before, "the state is not where the default path gave up (it took no step)");
    }

    /// The held-friction path of the last resort: reached when every solve with implicit
    /// friction fails (a test hook), it takes the step and is counted; and its system is the
    /// implicit one's where the slips agree: friction held at the slips of the implicit step's
    /// root has that root (the implicit solution is a fixed point of the held solve).
    #[test]
    fn held_friction_takes_a_step_and_has_the_implicit_root_at_its_slips() {
        let (plain, mut other, state, dt) = pressed_bucklebot();
        // The implicit step, and the slips of its root (the converged unknowns are still in x).
        let mut reference = state.clone();
        other.restore(&plain.checkpoint()).expect("restore");
        other.step(&mut reference, dt).expect("implicit step");
        other.hold_slips_at_guess(dt);
        let slips = other.held_slips.clone();
        let sliding = slips.values().filter(|u| u.abs() > 1e-3).count();
        assert!(sliding > 0, "no sliding contact to test friction on: {slips:?}");
        // The held path, reached because implicit friction always fails.
        other.restore(&plain.checkpoint()).expect("restore");
        other.fail_implicit_friction = true;
        let mut taken = state.clone();
        other.step(&mut taken, dt).expect("the held-friction path takes the step");
        assert_eq!((other.held_friction_steps(), other.other_path_steps()), (1, 1));
        assert!(!other.hold_friction, "friction was not made implicit again");
        assert!(taken.time > state.time);
        // Held at the implicit root's slips, the held solve lands on that root; held at zero slip
        // (no friction), far from it: the held slips reach the solve.
        let mut held_at = |held: HeldSlips| {
            other.restore(&plain.checkpoint()).expect("restore");
            other.fail_implicit_friction = false;
            other.held_override = Some(held);
            other.hold_friction = true;
            let mut fixed = state.clone();
            other.step(&mut fixed, dt).expect("held step");
            other.hold_friction = false;
            state_distance(&fixed, &reference)
        };
        let at_root = held_at(slips.clone());
        assert!(at_root < 1e-7, "friction held at the root's slips lands {at_root:e} from the root");
        let frictionless = held_at(slips.keys().map(|p| (*p, 0.0)).collect());
        assert!(frictionless > 1e-4, "friction held at zero slip lands only {frictionless:e} from the root");
    }

    /// The step's Jacobian with every kind of contact active — microbots on a wall, on a wall end,
    /// on each other and on a disc; chain points on a wall, on a disc, on microbots and on another
    /// beam's chain; a wall end on a chain element — against central differences, with friction
    /// on every pair.
    #[test]
    fn contact_jacobian_matches_central_differences() {
        let (system, poses, world) = two_beams(0.015, 0.003, 0.004, 40.0, 0.3);
        let np = 11;
        let bump = |k: usize| {
            let b = 0.003 * ((k as f64) * 1.3).sin();
            if k % (np + 2) >= np && k < 2 * (np + 2) {
                30.0 * b
            } else {
                b
            }
        };
        let (worst, i, k, active) =
            jacobian_case(&system, |st| st.initial_state(poses.clone()).expect("state"), world, bump);
        for kind in [
            "BodyEndWall",
            "VertexBody",
            "BodyEndBody",
            "DiscBody",
            "PointWall",
            "PointPoint",
            "PointBody",
            "PointDisc",
            "VertexPoint",
        ] {
            assert!(
                active.iter().any(|p| format!("{p:?}").starts_with(kind)),
                "no active {kind} among {} active primitives",
                active.len()
            );
        }
        println!(
            "{} active primitives; worst relative Jacobian error {worst:.2e} at J[{i},{k}]",
            active.len()
        );
        assert!(worst < 1e-5, "J[{i},{k}]: relative error {worst:e}");
    }

    /// A bucklebot's beam coiled on itself (θ growing by more than 2π along it, so that the chain
    /// passes 0.012–0.016 ℓ from its own earlier turn): self-contact of one beam, with friction,
    /// against central differences.
    #[test]
    fn self_contact_jacobian_matches_central_differences() {
        let system = System::bucklebot(BodyParams { inertia: 0.1, ..BodyParams::new(60.0, 0.2) });
        let cheb = Cheb::new(10, 0.0, 1.0);
        // A spiral: θ(s) = θ₀ + κ s with a radius shrinking along it by ~0.014 per turn.
        let kappa = 2.0 * PI / 0.62;
        let state_of = |st: &mut Stepper| {
            let poses = vec![
                Pose { position: Vector2::new(0.0, 0.0), angle: 0.0 },
                Pose { position: Vector2::new(0.5, 0.3), angle: 2.0 },
            ];
            let mut state = st.initial_state(poses).expect("state");
            for (t, s) in state.beams[0].theta.iter_mut().zip(&cheb.nodes) {
                *t = kappa * s + 2.2 * s * s;
            }
            state
        };
        let (worst, i, k, active) =
            jacobian_case(&system, state_of, frictional(World::new(LengthUnit::BeamLength)), |k| {
                1e-3 * ((k as f64) * 0.7).cos()
            });
        let own = active.iter().filter(|p| matches!(p, Prim::PointPoint { beam: 0, beam2: 0, .. })).count();
        println!(
            "{own} self-contacts among {} active primitives; worst error {worst:.2e} at J[{i},{k}]",
            active.len()
        );
        assert!(own > 0, "no self-contact in the coiled beam ({} active)", active.len());
        assert!(worst < 1e-5, "J[{i},{k}]: relative error {worst:e}");
    }

    /// The checker finds a wrong entry three times its tolerance: in the two-beam case with every
    /// kind of contact active (microbots on a wall, a wall end, each other and a disc), each of
    /// the microbots' rows against their own position and angle (the drive's dt·𝓕·sin ψ term,
    /// the drag, and the contacts' stiffness) in turn off by 3·10⁻⁵ relative is reported at its
    /// place, by at least 10⁻⁵; the unaltered Jacobian passes.
    #[test]
    fn the_jacobian_check_finds_a_wrong_entry() {
        let (system, poses, world) = two_beams(0.015, 0.003, 0.004, 40.0, 0.3);
        let config = StepperConfig { degree: 10, beam_drag: 1e-2, ..Default::default() };
        let env = Environment::with_shapes(world, 0.1, 0.01).expect("env");
        let mut stepper = Stepper::new(system.clone(), config, None).expect("stepper").with_environment(env);
        let state = stepper.initial_state(poses).expect("state");
        let dt = 0.01;
        let (env, chain) = (stepper.env.as_ref().expect("env"), stepper.chain.as_ref().expect("chain"));
        stepper.old_snap = Snapshot::of_state(&system, env, chain, &state);
        stepper.old_discs = env.discs(&state);
        stepper.old_disc_velocities.clone_from(&state.disc_velocities);
        stepper.load_guess(&state, dt, false);
        let x = stepper.x.clone();
        let laws = stepper.env.as_ref().map(|e| e.laws());
        let ctx = stepper.context(&state, dt, laws.as_ref());
        let m = x.len();
        let (clean, ..) = super::tests::jacobian_error(&ctx, &x, 1e-5);
        assert!(clean < 1e-5, "the unaltered Jacobian fails: {clean:e}");
        let mut entries = Vec::new();
        for i in 0..system.bodies.len() {
            let o = stepper.layout.body(i);
            entries.extend([(o, o), (o, o + 2), (o + 1, o + 1), (o + 1, o + 2), (o + 2, o + 2)]);
        }
        for (i, k) in entries {
            let (worst, wi, wk) = super::tests::jacobian_error_of(&ctx, &x, 1e-5, |jac| {
                let v = jac[i + k * m];
                jac[i + k * m] = v + 3e-5 * (1.0 + v.abs());
            });
            assert!(
                (wi, wk) == (i, k) && worst >= 1e-5,
                "J[{i},{k}] off by 3e-5: reported {worst:e} at J[{wi},{wk}]"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
        /// Over random gaps, depths, forces and λ, and random perturbations of every unknown, the
        /// contact Jacobian (walls, wall ends, discs, microbots, another beam) matches central
        /// differences.
        #[test]
        fn contact_jacobian_over_configurations(
            gap in 0.011f64..0.019,
            wall_depth in 0.0005f64..0.006,
            vertex_depth in 0.0005f64..0.006,
            force in 10.0f64..1000.0,
            lambda in 0.15f64..0.6,
            phase in 0.0f64..6.0,
        ) {
            let (system, poses, world) = two_beams(gap, wall_depth, vertex_depth, force, lambda);
            let (worst, i, k, active) = jacobian_case(
                &system,
                |st| st.initial_state(poses.clone()).expect("state"),
                world,
                |k| 0.002 * ((k as f64) * 1.7 + phase).sin(),
            );
            prop_assert!(!active.is_empty());
            prop_assert!(worst < 1e-5, "J[{},{}]: relative error {:e}", i, k, worst);
        }
    }
}
