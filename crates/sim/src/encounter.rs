//! Encounters with a flat wall and with a slit (Fig. 3 of the paper): a single microbot or a
//! settled bucklebot is launched, stepped until the outcome is decided, and measured.
//!
//! Units: lengths in the beam length ℓ, times in **ℓ/V_f** (the time a free microbot takes to
//! travel one beam length, `T_o/𝓕`), speeds in V_f. The stepper itself runs in T_o.
//!
//! **Wall** ([`Launcher::wall`]). The wall is a straight wall of thickness `wall_thickness`
//! whose near face is the line `y = 0` (a closed rectangle `0 ≤ y ≤ wall_thickness`, long
//! enough never to be reached at its ends). The structure starts with its centre of mass (COM)
//! on `x = 0`, travelling along `(cos α, sin α)`, its nearest part `start_gap` from the wall:
//! α ∈ (0, π/2] is the approach angle between its heading and the wall, with the along-wall
//! direction `+x`. Definitions:
//!
//! * **in contact**: some part of the structure — a microbot's capsule or the beam's
//!   centreline with its contact radius — is within `contact_tolerance` of a wall;
//! * **first / last contact** t₀, t₁: the first and the last step in contact;
//! * **left**: after t₁ the COM has reached `leave_distance` from the wall, or `leave_time`
//!   has passed, without touching it again; the launch ends there ([`WallOutcome::Left`]);
//! * **residence time** τ_r = t₁ − t₀;
//! * **reflection angle** β: the angle between `+x` and the COM's displacement from t₁ to the
//!   moment it left, β = atan2(−Δy, Δx) ∈ (0, π) (β = α is a mirror reflection, β = π/2 leaves
//!   straight away from the wall);
//! * **following time**: after the first contact, the time, counted in sampling intervals of
//!   `sample` ℓ/V_f, during which the COM lies within `follow_band` of the wall at both ends of
//!   the interval and moves along it (`+x` or `−x`) faster than `follow_speed` V_f over the
//!   interval. A structure pinned at the wall (however long) accumulates none; one sliding
//!   along it accumulates about τ_r.
//! * **follow distance**: the COM's along-wall displacement between t₀ and t₁.
//!
//! A bucklebot whose bending angle stays below `fold_angle` in magnitude for `fold_time` has
//! lost its arch (its microbots face each other along their chord, jammed at the wall or
//! spinning in place): [`WallOutcome::Folded`]. A launch undecided `max_contact` ℓ/V_f after t₀
//! ends as [`WallOutcome::Stuck`] (τ_r is then the censored time so far), one that never touches
//! within `max_approach` as [`WallOutcome::Missed`], and one whose step fails, or in which a
//! part of the structure got inside a wall (a numerical leak, see `Launcher::leaked`), as
//! [`WallOutcome::Failed`] (data, not an error of the call).
//!
//! **Slit** ([`Launcher::slit`]). Two walls of thickness `wall_thickness` on
//! `0 ≤ y ≤ wall_thickness` with a clear gap δ centred at `x = 0` (a
//! [`bucklebot_contact::geometry::Slit`]); the structure starts with its COM on `x = offset`,
//! heading `+y` straight at the gap, its nearest part `start_gap` below the near face `y = 0`.
//! It has **passed** when no part (capsules and beam) is left below the far face
//! `y = wall_thickness` (by more than `contact_tolerance`; a structure through the slit and
//! sliding along the far side of the wall has passed); it has **bounced** when, after touching,
//! its COM is on the near side (`y < 0`) farther than `leave_distance` from the gap's centre; it
//! is **stuck** if neither happens within `max_contact` ℓ/V_f of the first contact.
//!
//! Noise: with `noise = Some((seed, run))` the stepper draws each microbot's kicks from the
//! stream `(seed, run, body)` and takes fixed steps of `dt`; without, it advances noise-free
//! (adaptive, steps of at most `dt`).

use crate::contact::Environment;
use crate::driver::{drive, Outcome, Sample, Schedule, StepMode};
use crate::error::SimError;
use crate::launch::settled_bucklebot;
use crate::observables::{bending_angle, center_of_mass};
use crate::stepper::{StepTally, Stepper, StepperConfig};
use crate::system::{BodyParams, State, System};
use bucklebot_contact::geometry::{capsule_segment, point_segment, Polygon, Segment, Slit, Vec2};
use bucklebot_contact::world::LengthUnit;
use bucklebot_contact::World;
use bucklebot_microbot::Pose;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::ops::ControlFlow;

/// What is launched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Structure {
    /// One free microbot.
    Single,
    /// Two microbots joined by the beam, settled on their steady arch before the launch.
    Bucklebot,
}

/// Knobs of a launch (lengths in ℓ, times in ℓ/V_f, speeds in V_f).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EncounterConfig {
    /// Time step (the fixed step with noise, the largest step without). Default 0.002: wall
    /// launches at 𝓕 ≈ 60 give the same τ_r and β at 0.001, while 0.004 shortens τ_r by about a
    /// third (`docs/CONTACT.md`, "Walls and slits").
    pub dt: f64,
    /// Clearance between the structure's nearest part and the wall line at the launch (the COM
    /// starts [`Launcher::reach`] + `start_gap` from it). Default 0.1.
    pub start_gap: f64,
    /// COM distance from the wall (slit: from the gap's centre) at which the structure has
    /// left (bounced). Default 1.0.
    pub leave_distance: f64,
    /// Time without contact after which a structure that touched the wall has left it, even if
    /// its COM is still nearer than `leave_distance` (a departure almost parallel to the wall).
    /// Default 2.
    pub leave_time: f64,
    /// |ψ| below which a bucklebot counts as folded (rad). Default 0.3.
    pub fold_angle: f64,
    /// How long |ψ| must stay below `fold_angle` for the launch to end as folded. Default 1.
    pub fold_time: f64,
    /// Longest approach before the first contact. Default 10.
    pub max_approach: f64,
    /// Longest time after the first contact. Default 40.
    pub max_contact: f64,
    /// Gap below which a part counts as touching a wall. Default 1e-3.
    pub contact_tolerance: f64,
    /// Sampling interval of the following time. Default 0.05.
    pub sample: f64,
    /// Along-wall COM speed above which a sampled interval in the band counts as following.
    /// Default 0.25.
    pub follow_speed: f64,
    /// Half-width of the band along the wall in which the COM must stay for an interval to
    /// count as following (ℓ). Default 0.5.
    pub follow_band: f64,
    /// Thickness of the walls (ℓ): the wall (each side of a slit) is a closed rectangle from
    /// `y = 0` to `y = wall_thickness`; 0 (the default) makes it a single two-sided segment, which
    /// the stepper's contact holds on both sides (the beam's whole contact chain, the collars
    /// included, is guarded against crossing it).
    pub wall_thickness: f64,
    /// Microbot–wall friction coefficient μ (the world's
    /// `params.friction.microbot_wall`). Default [`DEFAULT_MICROBOT_WALL`].
    pub microbot_wall: f64,
    /// Regularization speed v_ε of the friction law, in V_f (the world's
    /// `params.slip_velocity` is v_ε·𝓕 in ℓ/T_o). Default 1e-3, the contact law's advice
    /// (`bucklebot_contact::law`: about 10⁻³ of the typical speed).
    pub slip_velocity: f64,
    /// Noise-free settling of a bucklebot in free space before its launch. Default 30.
    pub settle: f64,
    /// The stepper's knobs.
    pub stepper: StepperConfig,
}

/// Default μ of [`EncounterConfig::microbot_wall`]: the contact crate's default
/// (`FrictionTable::default().microbot_wall`).
pub const DEFAULT_MICROBOT_WALL: f64 = 0.5;

impl Default for EncounterConfig {
    fn default() -> Self {
        Self {
            dt: 0.002,
            start_gap: 0.1,
            leave_distance: 1.0,
            leave_time: 2.0,
            fold_angle: 0.3,
            fold_time: 1.0,
            max_approach: 10.0,
            max_contact: 40.0,
            contact_tolerance: 1e-3,
            sample: 0.05,
            follow_speed: 0.25,
            follow_band: 0.5,
            wall_thickness: 0.0,
            microbot_wall: DEFAULT_MICROBOT_WALL,
            slip_velocity: 1e-3,
            settle: 30.0,
            stepper: StepperConfig::default(),
        }
    }
}

fn invalid(name: &'static str, value: f64, reason: &'static str) -> SimError {
    SimError::InvalidParameter { name, value, reason }
}

impl EncounterConfig {
    /// Checks the knobs.
    pub fn validate(&self) -> Result<(), SimError> {
        for (name, value) in [
            ("dt", self.dt),
            ("start_gap", self.start_gap),
            ("leave_distance", self.leave_distance),
            ("leave_time", self.leave_time),
            ("fold_angle", self.fold_angle),
            ("fold_time", self.fold_time),
            ("max_approach", self.max_approach),
            ("max_contact", self.max_contact),
            ("contact_tolerance", self.contact_tolerance),
            ("sample", self.sample),
            ("settle", self.settle),
            ("slip_velocity", self.slip_velocity),
            ("follow_band", self.follow_band),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(name, value, "must be finite and > 0"));
            }
        }
        for (name, value) in [
            ("follow_speed", self.follow_speed),
            ("microbot_wall", self.microbot_wall),
            ("wall_thickness", self.wall_thickness),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(invalid(name, value, "must be finite and >= 0"));
            }
        }
        if self.sample < self.dt {
            return Err(invalid("sample", self.sample, "must be at least one step dt"));
        }
        self.stepper.validate()
    }
}

/// How a wall launch ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum WallOutcome {
    /// Touched the wall, then left it (the COM reached `leave_distance`, or `leave_time`
    /// passed without contact).
    Left,
    /// Still in contact `max_contact` after the first contact.
    Stuck,
    /// Never touched within `max_approach`.
    Missed,
    /// The bucklebot lost its arch: |ψ| stayed below `fold_angle` for `fold_time` (the two
    /// microbots face each other along their chord, jammed or spinning).
    Folded,
    /// A step failed (see [`WallEncounter::failure`]).
    Failed,
}

/// The measurements of one wall launch (see the module docs for the definitions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WallEncounter {
    /// How it ended.
    pub outcome: WallOutcome,
    /// The step failure, for [`WallOutcome::Failed`].
    pub failure: Option<String>,
    /// Approach angle α (rad).
    pub alpha: f64,
    /// Time of the first contact since the launch (ℓ/V_f).
    pub first_contact: Option<f64>,
    /// τ_r = last − first contact (ℓ/V_f); for `Stuck` the (censored) time in contact so far.
    pub residence_time: Option<f64>,
    /// Reflection angle β (rad), for `Left`.
    pub beta: Option<f64>,
    /// Following time (ℓ/V_f).
    pub following_time: f64,
    /// Along-wall COM displacement between the first and the last contact (ℓ, `+x` positive).
    pub follow_distance: f64,
    /// Smallest bending angle ψ over the launch (bucklebot; NaN for a single microbot).
    pub min_bending_angle: f64,
    /// Bending angle ψ at the end of the launch (bucklebot; NaN for a single microbot).
    pub final_bending_angle: f64,
    /// Simulated time (ℓ/V_f).
    pub duration: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Steps redone by the stepper's contact checks.
    pub contact_rejections: usize,
    /// Steps the stepper split by the Brownian bridge after a failed Newton solve.
    pub bridged_steps: usize,
    /// Newton iterations over the launch.
    pub newton_iterations: usize,
    /// Entry k: accepted solves of the launch that took k Newton iterations.
    #[serde(default)]
    pub newton_iteration_counts: Vec<u64>,
    /// Steps rejected as far roots.
    #[serde(default)]
    pub far_roots: usize,
    /// Steps that only the stepper's last resort solved ([`crate::Stepper::other_path_steps`]).
    #[serde(default)]
    pub other_path_steps: usize,
    /// Of those, the steps solved with friction held ([`crate::Stepper::held_friction_steps`]).
    #[serde(default)]
    pub held_friction_steps: usize,
}

/// How a slit launch ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SlitOutcome {
    /// Every part got beyond the wall line.
    Passed,
    /// Touched, then the COM got `leave_distance` from the gap on the near side.
    Bounced,
    /// Neither within `max_contact` of the first contact (or within `max_approach` without
    /// touching).
    Stuck,
    /// The bucklebot lost its arch (see [`WallOutcome::Folded`]).
    Folded,
    /// A step failed (see [`SlitEncounter::failure`]).
    Failed,
}

/// The measurements of one slit launch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlitEncounter {
    /// How it ended.
    pub outcome: SlitOutcome,
    /// The step failure, for [`SlitOutcome::Failed`].
    pub failure: Option<String>,
    /// Clear opening δ (ℓ).
    pub gap: f64,
    /// Whether any part touched a wall.
    pub touched: bool,
    /// Time of the first contact since the launch (ℓ/V_f).
    pub first_contact: Option<f64>,
    /// Time at which the outcome was decided (ℓ/V_f).
    pub duration: f64,
    /// Smallest bending angle ψ over the launch (bucklebot; NaN for a single microbot).
    pub min_bending_angle: f64,
    /// Bending angle ψ at the end of the launch (bucklebot; NaN for a single microbot).
    pub final_bending_angle: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Steps redone by the stepper's contact checks.
    pub contact_rejections: usize,
    /// Steps the stepper split by the Brownian bridge after a failed Newton solve.
    pub bridged_steps: usize,
    /// Newton iterations over the launch.
    pub newton_iterations: usize,
    /// Entry k: accepted solves of the launch that took k Newton iterations.
    #[serde(default)]
    pub newton_iteration_counts: Vec<u64>,
    /// Steps rejected as far roots.
    #[serde(default)]
    pub far_roots: usize,
    /// Steps that only the stepper's last resort solved ([`crate::Stepper::other_path_steps`]).
    #[serde(default)]
    pub other_path_steps: usize,
    /// Of those, the steps solved with friction held ([`crate::Stepper::held_friction_steps`]).
    #[serde(default)]
    pub held_friction_steps: usize,
}

macro_rules! tally_of {
    ($t:ty, $failed:path) => {
        impl $t {
            /// The launch's steps as a [`StepTally`] (one run; failed if the outcome is `Failed`).
            pub fn tally(&self) -> StepTally {
                StepTally {
                    steps: self.steps,
                    bridged: self.bridged_steps,
                    contact_rejections: self.contact_rejections,
                    far_roots: self.far_roots,
                    other_paths: self.other_path_steps,
                    held_friction: self.held_friction_steps,
                    iteration_counts: self.newton_iteration_counts.clone(),
                    failed_runs: usize::from(self.outcome == $failed),
                    runs: 1,
                }
            }
        }
    };
}
tally_of!(WallEncounter, WallOutcome::Failed);
tally_of!(SlitEncounter, SlitOutcome::Failed);

/// Launches one kind of structure of given microbots, again and again.
#[derive(Debug, Clone)]
pub struct Launcher {
    structure: Structure,
    body: BodyParams,
    config: EncounterConfig,
    /// The structure at rest at the origin (COM), heading `+y`, time 0.
    template: State,
}

/// Margin beyond a slit's edges (ℓ) within which a point in the wall's slab is not counted as
/// a leak (see `Launcher::leaked`).
const END_MARGIN: f64 = 0.05;

/// Distance from `p` to the nearest wall (∞ without walls).
fn com_distance(walls: &[Segment], p: Vec2) -> f64 {
    walls.iter().map(|w| point_segment(p, w).distance).fold(f64::INFINITY, f64::min)
}

/// Which problem a run solves: when is it decided.
#[derive(Clone, Copy)]
enum Task {
    Wall,
    /// A slit of this opening.
    Slit(f64),
}

/// What a run records.
struct Record {
    first_contact: Option<f64>,
    last_contact: Option<f64>,
    com_first: Vec2,
    com_last: Vec2,
    following: f64,
    min_psi: f64,
    final_psi: f64,
    failure: Option<String>,
    decided: Decision,
    duration: f64,
}

/// What a run cost.
struct Cost {
    /// The launch's steps, splits, refusals, far roots and iteration histogram.
    tally: StepTally,
    /// Newton iterations over the launch (accepted solves).
    iterations: usize,
}

impl Cost {
    /// What `stepper`'s launch cost so far.
    fn of(stepper: &Stepper) -> Self {
        Cost { tally: StepTally::of(stepper), iterations: stepper.stats.iterations }
    }
}

/// A launch's state at one step, as its decision sees it: the time (ℓ/V_f), the centre of mass,
/// whether it touches a wall, and how long it has been folded (ℓ/V_f).
#[derive(Debug, Clone, Copy)]
struct Now {
    t: f64,
    com: Vec2,
    touching: bool,
    folded_for: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Decision {
    Running,
    Left(Vec2),
    Passed,
    Bounced,
    Stuck,
    Missed,
    Folded,
    Failed,
}

impl Launcher {
    /// A launcher of `structure` made of microbots `body` (with their noise parameters; the
    /// settling before a bucklebot's launch is noise-free).
    ///
    /// The stepper runs at least at the contact degree of the microbots' 𝓕
    /// ([`crate::contact_degree`]): a lower `config.stepper.degree` is raised to it.
    pub fn new(
        structure: Structure,
        body: BodyParams,
        mut config: EncounterConfig,
    ) -> Result<Self, SimError> {
        config.validate()?;
        config.stepper.degree = config.stepper.degree.max(crate::stepper::contact_degree(body.force));
        config.stepper.max_iter = config.stepper.max_iter.max(crate::stepper::CONTACT_MAX_ITER);
        if !(body.force.is_finite() && body.force > 0.0) {
            return Err(invalid("force", body.force, "must be > 0 (it sets the time unit ℓ/V_f)"));
        }
        if !(body.lambda.is_finite() && body.lambda > 0.0) {
            return Err(invalid("lambda", body.lambda, "must be > 0 for a contact shape"));
        }
        let template = match structure {
            Structure::Single => {
                let mut st = Stepper::new(System::single(body), config.stepper, None)?;
                st.initial_state(vec![Pose { position: Vec2::zeros(), angle: FRAC_PI_2 }])?
            }
            Structure::Bucklebot => {
                settled_bucklebot(body, config.stepper, config.settle, Vec2::zeros(), FRAC_PI_2)?
            }
        };
        Ok(Self { structure, body, config, template })
    }

    /// The system launched.
    pub fn system(&self) -> System {
        match self.structure {
            Structure::Single => System::single(self.body),
            Structure::Bucklebot => System::bucklebot(self.body),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &EncounterConfig {
        &self.config
    }

    /// The structure before its launch: COM at the origin, heading `+y`, at rest in free space.
    pub fn template(&self) -> &State {
        &self.template
    }

    /// How far the structure reaches from its COM along the direction at angle `direction` when
    /// it heads at angle `heading` (ℓ): the largest extent of its capsules and beam (with their
    /// contact radii). A launch at a wall with normal `direction` starts its COM this far plus
    /// `start_gap` from the wall.
    pub fn reach(&self, heading: f64, direction: f64) -> Result<f64, SimError> {
        let env = Environment::for_lambda(World::new(LengthUnit::BeamLength), self.body.lambda)?;
        let system = self.system();
        let placed = self.template.transformed(Vec2::zeros(), heading - FRAC_PI_2, Vec2::zeros());
        let n = Vec2::new(direction.cos(), direction.sin());
        let mut reach = f64::NEG_INFINITY;
        for (body, pose) in system.bodies.iter().zip(&placed.poses) {
            let cap = env.capsule(body, pose);
            reach = reach.max(cap.rear().dot(&n).max(cap.front().dot(&n)) + cap.radius);
        }
        if !system.beams.is_empty() {
            let st = Stepper::new(system.clone(), self.config.stepper, None)?;
            for p in crate::observables::beam_shape(&st, &placed, 0, 41) {
                reach = reach.max(Vec2::new(p.x, p.y).dot(&n) + env.beam_radius);
            }
        }
        Ok(reach)
    }

    /// The world of a wall launch, in ℓ: the wall `0 ≤ y ≤ wall_thickness` (its near face the
    /// line `y = 0`), `|x| ≤` the farthest the structure can travel plus a margin.
    pub fn wall_world(&self) -> Result<World, SimError> {
        let c = &self.config;
        let reach = 2.0 * (c.max_approach + c.max_contact) + 10.0;
        let walls = if c.wall_thickness > 0.0 {
            Polygon::rectangle(Vec2::new(-reach, 0.0), Vec2::new(reach, c.wall_thickness))
                .map_err(|source| SimError::Contact {
                    what: "the encounter's wall (wall_thickness)",
                    source,
                })?
                .segments()
        } else {
            vec![Segment::new(Vec2::new(-reach, 0.0), Vec2::new(reach, 0.0))]
        };
        Ok(self.world_of(walls))
    }

    /// The world of a slit launch of opening `gap` (ℓ): two walls of `wall_thickness` on
    /// `0 ≤ y ≤ wall_thickness`, the clear opening `|x| < gap/2` between them.
    pub fn slit_world(&self, gap: f64) -> Result<World, SimError> {
        if !(gap.is_finite() && gap > 0.0) {
            return Err(invalid("gap", gap, "must be finite and > 0"));
        }
        let half_span = gap + 4.0 * (self.config.leave_distance + 1.0);
        let t = self.config.wall_thickness;
        let slit = Slit {
            y_wall: 0.5 * t,
            gap_center_x: 0.0,
            gap,
            x_min: -half_span,
            x_max: half_span,
            thickness: t,
        };
        let walls = slit.walls().map_err(|source| SimError::Contact { what: "the slit (gap)", source })?;
        Ok(self.world_of(walls))
    }

    fn world_of(&self, walls: Vec<Segment>) -> World {
        let mut world = World::new(LengthUnit::BeamLength).with_walls(walls);
        world.params.friction.microbot_wall = self.config.microbot_wall;
        world.params.slip_velocity = self.config.slip_velocity * self.body.force;
        world
    }

    /// Launches the structure at the wall `y = 0` with approach angle `alpha` ∈ (0, π/2].
    pub fn wall(&self, alpha: f64, noise: Option<(u64, u64)>) -> Result<WallEncounter, SimError> {
        self.wall_observed(alpha, noise, &mut |_, _| {})
    }

    /// [`Launcher::wall`], calling `observer` with the stepper and the state after every step
    /// (e.g. to record a time-lapse).
    pub fn wall_observed(
        &self,
        alpha: f64,
        noise: Option<(u64, u64)>,
        observer: &mut dyn FnMut(&Stepper, &State),
    ) -> Result<WallEncounter, SimError> {
        if !(alpha.is_finite() && alpha > 0.0 && alpha <= FRAC_PI_2 + 1e-12) {
            return Err(invalid("alpha", alpha, "the approach angle must lie in (0, π/2]"));
        }
        let start = Vec2::new(0.0, -(self.reach(alpha, FRAC_PI_2)? + self.config.start_gap));
        let (rec, cost) = self.run(self.wall_world()?, start, alpha, noise, Task::Wall, observer)?;
        let outcome = match rec.decided {
            Decision::Left(_) => WallOutcome::Left,
            Decision::Missed => WallOutcome::Missed,
            Decision::Folded => WallOutcome::Folded,
            Decision::Failed => WallOutcome::Failed,
            _ => WallOutcome::Stuck,
        };
        let beta = match rec.decided {
            Decision::Left(at) => {
                let d = at - rec.com_last;
                Some((-d.y).atan2(d.x))
            }
            _ => None,
        };
        let residence_time = rec.first_contact.zip(rec.last_contact).map(|(a, b)| b - a);
        Ok(WallEncounter {
            outcome,
            failure: rec.failure,
            alpha,
            first_contact: rec.first_contact,
            residence_time,
            beta,
            following_time: rec.following,
            follow_distance: if rec.first_contact.is_some() { rec.com_last.x - rec.com_first.x } else { 0.0 },
            min_bending_angle: rec.min_psi,
            final_bending_angle: rec.final_psi,
            duration: rec.duration,
            steps: cost.tally.steps,
            contact_rejections: cost.tally.contact_rejections,
            bridged_steps: cost.tally.bridged,
            newton_iterations: cost.iterations,
            newton_iteration_counts: cost.tally.iteration_counts,
            far_roots: cost.tally.far_roots,
            other_path_steps: cost.tally.other_paths,
            held_friction_steps: cost.tally.held_friction,
        })
    }

    /// Launches the structure straight (`+y`) at a slit of opening `gap` (ℓ) centred at `x = 0`,
    /// from `x = offset`.
    pub fn slit(&self, gap: f64, offset: f64, noise: Option<(u64, u64)>) -> Result<SlitEncounter, SimError> {
        self.slit_observed(gap, offset, noise, &mut |_, _| {})
    }

    /// [`Launcher::slit`], calling `observer` with the stepper and the state after every step.
    pub fn slit_observed(
        &self,
        gap: f64,
        offset: f64,
        noise: Option<(u64, u64)>,
        observer: &mut dyn FnMut(&Stepper, &State),
    ) -> Result<SlitEncounter, SimError> {
        if !offset.is_finite() {
            return Err(invalid("offset", offset, "must be finite"));
        }
        let world = self.slit_world(gap)?;
        let start = Vec2::new(offset, -(self.reach(FRAC_PI_2, FRAC_PI_2)? + self.config.start_gap));
        let (rec, cost) = self.run(world, start, FRAC_PI_2, noise, Task::Slit(gap), observer)?;
        let outcome = match rec.decided {
            Decision::Passed => SlitOutcome::Passed,
            Decision::Bounced => SlitOutcome::Bounced,
            Decision::Folded => SlitOutcome::Folded,
            Decision::Failed => SlitOutcome::Failed,
            _ => SlitOutcome::Stuck,
        };
        Ok(SlitEncounter {
            outcome,
            failure: rec.failure,
            gap,
            touched: rec.first_contact.is_some(),
            first_contact: rec.first_contact,
            duration: rec.duration,
            min_bending_angle: rec.min_psi,
            final_bending_angle: rec.final_psi,
            steps: cost.tally.steps,
            contact_rejections: cost.tally.contact_rejections,
            bridged_steps: cost.tally.bridged,
            newton_iterations: cost.iterations,
            newton_iteration_counts: cost.tally.iteration_counts,
            far_roots: cost.tally.far_roots,
            other_path_steps: cost.tally.other_paths,
            held_friction_steps: cost.tally.held_friction,
        })
    }

    /// What the launch's state `now` decides, given the record so far (`beyond` says whether
    /// the structure is past a slit's line).
    fn decision(&self, task: Task, rec: &Record, now: &Now, beyond: impl Fn() -> bool) -> Decision {
        let c = &self.config;
        let Now { t, com, touching, folded_for } = *now;
        let quiet = rec.last_contact.map_or(0.0, |t1| t - t1);
        match (task, rec.first_contact) {
            _ if folded_for >= c.fold_time => Decision::Folded,
            (Task::Slit(_), _) if beyond() => Decision::Passed,
            (Task::Wall, None) if t >= c.max_approach => Decision::Missed,
            (Task::Slit(_), None) if t >= c.max_approach => Decision::Stuck,
            (_, None) => Decision::Running,
            (Task::Wall, Some(_)) if !touching && (-com.y >= c.leave_distance || quiet >= c.leave_time) => {
                Decision::Left(com)
            }
            (Task::Slit(_), Some(_)) if !touching && com.y < 0.0 && com.norm() >= c.leave_distance => {
                Decision::Bounced
            }
            (_, Some(t0)) if t - t0 >= c.max_contact => Decision::Stuck,
            _ => Decision::Running,
        }
    }

    fn run(
        &self,
        world: World,
        start: Vec2,
        heading: f64,
        noise: Option<(u64, u64)>,
        task: Task,
        observer: &mut dyn FnMut(&Stepper, &State),
    ) -> Result<(Record, Cost), SimError> {
        let gap = match task {
            Task::Wall => None,
            Task::Slit(g) => Some(g),
        };
        let c = &self.config;
        let system = self.system();
        let env = Environment::for_lambda(world, self.body.lambda)?;
        let mut stepper = Stepper::new(system.clone(), c.stepper, noise)?.with_environment(env);
        let placed = self.template.transformed(Vec2::zeros(), heading - FRAC_PI_2, start);
        let mut state = stepper.adopt(placed);
        let unit = 1.0 / self.body.force; // ℓ/V_f in T_o
        let dt = c.dt * unit;
        let per_sample = ((c.sample / c.dt).round() as usize).max(1);
        let sample = per_sample as f64 * c.dt;
        let bucklebot = system.beams.len() == 1;
        let mut rec = Record {
            first_contact: None,
            last_contact: None,
            com_first: Vec2::zeros(),
            com_last: Vec2::zeros(),
            following: 0.0,
            min_psi: if bucklebot { bending_angle(&state) } else { f64::NAN },
            final_psi: f64::NAN,
            failure: None,
            decided: Decision::Running,
            duration: 0.0,
        };
        let walls: Vec<Segment> = stepper.environment().map(|e| e.world().walls.clone()).unwrap_or_default();
        let mut sampled = (center_of_mass(&state), false);
        // End times of the sampled intervals that count as following (kept up to the last contact).
        let mut following: Vec<f64> = Vec::new();
        let mut folded_for = 0.0;
        let mut decide = |seen: &Sample<'_>| {
            let (k, stepper, state) = (seen.step, seen.stepper, seen.state);
            if k == 0 {
                return ControlFlow::Continue(());
            }
            let t = k as f64 * c.dt;
            rec.duration = t;
            observer(stepper, state);
            if let Some(reason) = self.leaked(stepper, state, gap) {
                rec.failure = Some(reason);
                return ControlFlow::Break(Decision::Failed);
            }
            let com = center_of_mass(state);
            if bucklebot {
                rec.final_psi = bending_angle(state);
                rec.min_psi = rec.min_psi.min(rec.final_psi);
            }
            let touching = self.touching(stepper, state);
            if touching {
                if rec.first_contact.is_none() {
                    rec.first_contact = Some(t);
                    rec.com_first = com;
                }
                rec.last_contact = Some(t);
                rec.com_last = com;
            }
            if k % per_sample == 0 {
                let in_band = com_distance(&walls, com) <= c.follow_band;
                let along = (com.x - sampled.0.x).abs();
                if in_band && sampled.1 && rec.first_contact.is_some() && along > c.follow_speed * sample {
                    following.push(t);
                }
                sampled = (com, in_band);
            }
            if bucklebot && rec.final_psi.abs() < c.fold_angle {
                folded_for += c.dt;
            } else {
                folded_for = 0.0;
            }
            let now = Now { t, com, touching, folded_for };
            match self.decision(task, &rec, &now, || self.beyond_line(stepper, state)) {
                Decision::Running => ControlFlow::Continue(()),
                decided => ControlFlow::Break(decided),
            }
        };
        // Noisy launches take fixed steps (their kicks are drawn per step); noise-free ones
        // halve a step that fails. Every launch is decided by t = max_approach + max_contact
        // (first contact by max_approach, stuck max_contact after it): the schedule ends two
        // steps past that, and a launch that got there undecided counts as stuck.
        let last = ((c.max_approach + c.max_contact) / c.dt).ceil() as usize + 2;
        let schedule = Schedule::Steps { dt, mode: StepMode::Auto, max_steps: Some(last), until: None };
        let driven = drive(&mut stepper, &mut state, &schedule, &mut [&mut decide])?;
        match driven.outcome {
            Outcome::Stopped(decided) => rec.decided = decided,
            Outcome::Finished => rec.decided = Decision::Stuck,
            Outcome::Failed(e) => {
                rec.duration = (driven.steps + 1) as f64 * c.dt;
                rec.failure = Some(e.to_string());
                rec.decided = Decision::Failed;
            }
        }
        let until = rec.last_contact.map_or(f64::NEG_INFINITY, |t1| t1 + sample);
        rec.following = following.iter().filter(|&&t| t <= until + 1e-9).count() as f64 * sample;
        Ok((rec, Cost::of(&stepper)))
    }

    /// Whether a capsule or the beam (with its contact radius) is within the contact tolerance
    /// of a wall.
    fn touching(&self, stepper: &Stepper, state: &State) -> bool {
        let Some(env) = stepper.environment() else { return false };
        let tol = self.config.contact_tolerance;
        let walls = &env.world().walls;
        let system = stepper.system();
        for (body, pose) in system.bodies.iter().zip(&state.poses) {
            let cap = env.capsule(body, pose);
            if walls.iter().any(|w| capsule_segment(&cap, w).gap() <= tol) {
                return true;
            }
        }
        if system.beams.is_empty() {
            return false;
        }
        let nodes = crate::observables::beam_shape(stepper, state, 0, 41);
        nodes.iter().any(|p| {
            let q = Vec2::new(p.x, p.y);
            walls.iter().any(|w| point_segment(q, w).distance - env.beam_radius <= tol)
        })
    }

    /// A part of the structure through a wall: its centre line (each microbot's core from its
    /// rear to its collar, and the beam's contact chain) goes from one side of the wall's slab
    /// (`y < 0` or `y > wall_thickness`; for a zero-thickness wall, the wall's line) to the
    /// other, and does so away from a slit's gap (`|x| > gap/2 +` [`END_MARGIN`] where it enters
    /// or leaves the slab). The physics forbids it, and the stepper's tunnelling guard too: this
    /// is a check that can only fail on a bug, and a launch that fails it counts as failed.
    fn leaked(&self, stepper: &Stepper, state: &State, gap: Option<f64>) -> Option<String> {
        let t = self.config.wall_thickness;
        let env = stepper.environment()?;
        let system = stepper.system();
        // One connected centre line: core 0 from its rear to its front end, the beam's contact
        // chain from collar to collar, then the last core from its front end to its rear. (The
        // capsule's round front, between the core's end and the collar, penetrates a wall by the
        // contact law's depth when pressed on it; the core and the chain never reach it.)
        let core = |i: usize, reversed: bool| -> Vec<Vec2> {
            let cap = env.capsule(&system.bodies[i], &state.poses[i]);
            let (rear, front) = (cap.rear(), cap.front());
            (0..=4)
                .map(|k| {
                    let f = k as f64 / 4.0;
                    if reversed {
                        front + (rear - front) * f
                    } else {
                        rear + (front - rear) * f
                    }
                })
                .collect()
        };
        let mut chain = core(0, false);
        if let Some(beam) = stepper.chain_points(state).first() {
            chain.extend(beam.iter().copied());
            chain.extend(core(system.bodies.len() - 1, true));
        }
        let half = gap.map_or(0.0, |g| 0.5 * g + END_MARGIN);
        let away = |p: &Vec2| gap.is_none() || p.x.abs() > half;
        // Side of each point: −1 below the slab, +1 above it, 0 inside.
        let side = |p: &Vec2| {
            if p.y < 0.0 {
                -1
            } else if p.y > t {
                1
            } else {
                0
            }
        };
        let mut last: Option<(i32, usize)> = None; // the last point outside the slab
        for (k, p) in chain.iter().enumerate() {
            let sk = side(p);
            if sk == 0 {
                continue;
            }
            if let Some((sl, kl)) = last {
                let entry = chain[kl];
                if sl != sk && away(&entry) && away(p) {
                    return Some(format!(
                        "the structure went through a wall between ({:.3}, {:.3}) and ({:.3}, {:.3}) \
                         (centre-line points {kl} and {k} of {})",
                        entry.x,
                        entry.y,
                        p.x,
                        p.y,
                        chain.len()
                    ));
                }
            }
            last = Some((sk, k));
        }
        None
    }

    /// Whether every part of the structure lies beyond the wall's far face `y = wall_thickness`:
    /// no capsule point and no beam point (with its contact radius) below it by more than
    /// `contact_tolerance` (a structure through the slit and sliding along the far side of the
    /// wall has passed).
    fn beyond_line(&self, stepper: &Stepper, state: &State) -> bool {
        let Some(env) = stepper.environment() else { return false };
        let tol = self.config.contact_tolerance;
        let far = self.config.wall_thickness;
        let system = stepper.system();
        for (body, pose) in system.bodies.iter().zip(&state.poses) {
            let cap = env.capsule(body, pose);
            if cap.rear().y.min(cap.front().y) - cap.radius < far - tol {
                return false;
            }
        }
        if system.beams.is_empty() {
            return true;
        }
        crate::observables::beam_shape(stepper, state, 0, 41)
            .iter()
            .all(|p| p.y - env.beam_radius >= far - tol)
    }
}
