//! `bucklebot simulate FILE.toml`: runs a scenario ([`crate::scenario`]) and writes, in the
//! output directory,
//!
//! * the trajectory CSV (one row per sample time: time, each body's x, y, angle, the center of
//!   mass, the bending angle of each beam where it applies, V/V_f), in s and mm when the scenario
//!   is physical, T_o and ℓ when dimensionless, with the unit in each column name;
//! * the frames CSV (beam centerlines at the frame times: frame, time, beam, s, x, y, θ);
//! * `summary.json` (parameters, groups, T_o, steps, wall time, seed, status and `interrupted`),
//!   written at the start with `"status": "running"` and rewritten at the end.
//!
//! Rows reach the files in blocks of whole lines ([`crate::output::RowWriter`]); SIGINT or
//! SIGTERM stops every run at its next check (every 16 steps of `dt`), writes what is pending,
//! marks the summary `interrupted` and exits with status 130. Several runs go in parallel on
//! rayon's pool; each draws from its own streams (seed, run) and writes its own files, so the
//! files do not depend on the number of threads.

use crate::args::SimulateArgs;
use crate::output::{write_atomic, RowWriter};
use crate::run::{number, sim, usage, Error, Failure};
use crate::scenario::{self, Initial, Kind, Overrides, Plan, Units};
use bucklebot_contact::world::LengthUnit;
use bucklebot_contact::World;
use bucklebot_elastica::BeamSpec;
use bucklebot_microbot::{Groups, MicrobotSpec, Pose};
use bucklebot_sim::control::{advance_controlled, ControlStats};
use bucklebot_sim::observables::{beam_shape, center_of_mass, center_velocity, wrap_angle};
use bucklebot_sim::{release, tail, BodyParams, Environment, SimError, State, Stepper, StepperConfig};
use nalgebra::Vector2;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Once;
use std::time::{Duration, Instant};

/// Set by the SIGINT/SIGTERM handler; every run polls it.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

/// Steps of `dt` between two polls of the interrupt flag and progress updates.
const CHUNK_STEPS: f64 = 16.0;

/// Installs the handler once: the first signal asks the runs to stop cleanly, a second one
/// exits at once with status 130.
fn install_interrupt_handler() {
    HANDLER.call_once(|| {
        // Without a handler (another one is installed) the default action applies: the files are
        // then still valid up to their last block.
        let _ = ctrlc::set_handler(|| {
            if INTERRUPTED.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    });
}

fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// Runs `bucklebot simulate`.
pub fn simulate(args: &SimulateArgs) -> Result<String, Error> {
    let started = Instant::now();
    let name = args.file.display().to_string();
    let text = std::fs::read_to_string(&args.file).map_err(|e| usage(format!("cannot read {name}: {e}")))?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(usage(format!("--duration must be finite and > 0 (got {d})")));
        }
    }
    if !(args.progress_interval.is_finite() && args.progress_interval > 0.0) {
        return Err(usage(format!(
            "--progress-interval must be finite and > 0 (got {})",
            args.progress_interval
        )));
    }
    let plan = scenario::parse(&name, &text, Overrides { duration: args.duration, seed: args.seed })?;
    let world = load_world(&plan, &args.file, &name)?;
    let world = world.as_ref();
    // Builds one stepper and initial state up front, so that a bad parameter is a usage error
    // before any file is written.
    let mut probe = new_stepper(&plan, 0, world).map_err(sim)?;
    let start = initial_state(&plan, &mut probe, world).map_err(sim)?;
    if world.is_some() {
        check_start(&probe, &start, &name)?;
    }
    drop(probe);
    let out_dir = match &args.out {
        Some(dir) => dir.clone(),
        None => {
            let stem = args.file.file_stem().map(|s| s.to_string_lossy().into_owned());
            PathBuf::from("out").join(stem.unwrap_or_else(|| "scenario".into()))
        }
    };
    std::fs::create_dir_all(&out_dir).map_err(|e| io_error(&out_dir, &e))?;
    install_interrupt_handler();

    let summary_path = out_dir.join(&plan.summary_file);
    let mut summary = Summary::new(&plan, &name);
    write_summary(&summary_path, &summary)?;

    let progress: Vec<AtomicU64> = (0..plan.runs).map(|_| AtomicU64::new(0)).collect();
    let done = AtomicBool::new(false);
    let reports: Vec<RunReport> = std::thread::scope(|scope| {
        if !args.quiet {
            let (progress, done, plan) = (&progress, &done, &plan);
            let every = Duration::from_secs_f64(args.progress_interval);
            scope.spawn(move || report_progress(plan, progress, done, started, every));
        }
        let reports = if plan.runs == 1 {
            vec![run_one(&plan, 0, &out_dir, &progress[0], world)]
        } else {
            (0..plan.runs).into_par_iter().map(|k| run_one(&plan, k, &out_dir, &progress[k], world)).collect()
        };
        done.store(true, Ordering::SeqCst);
        reports
    });

    let failure = reports.iter().find_map(|r| r.failure.clone());
    let was_interrupted = reports.iter().any(|r| r.status == "interrupted");
    summary.status = if failure.is_some() {
        "failed"
    } else if was_interrupted {
        "interrupted"
    } else {
        "finished"
    };
    summary.interrupted = was_interrupted;
    summary.error = failure.as_ref().map(|(m, _)| m.clone());
    summary.wall_time_s = started.elapsed().as_secs_f64();
    summary.steps = reports.iter().map(|r| r.steps).sum();
    summary.run_reports = reports;
    write_summary(&summary_path, &summary)?;

    if let Some((message, kind)) = failure {
        return Err((format!("{message} (files kept in {})", out_dir.display()), kind));
    }
    if was_interrupted {
        let reached = summary.run_reports.iter().map(|r| r.time_reached).fold(f64::INFINITY, f64::min);
        return Err((
            format!(
                "interrupted at t = {} {}; files in {} are valid up to there ({} says \"interrupted\": true)",
                number(reached),
                plan.units.time_label(),
                out_dir.display(),
                plan.summary_file
            ),
            Failure::Interrupted,
        ));
    }
    Ok(stdout_text(&plan, &summary, &out_dir))
}

fn io_error(path: &Path, e: &std::io::Error) -> Error {
    (format!("cannot write {}: {e}", path.display()), Failure::Solver)
}

fn write_summary(path: &Path, summary: &Summary) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(summary)
        .map_err(|e| (format!("cannot format the summary: {e}"), Failure::Solver))?;
    write_atomic(path, &(text + "\n")).map_err(|e| io_error(path, &e))
}

/// The plan's world, loaded and in beam lengths, with the start of the structure (ℓ).
#[derive(Debug)]
struct Placed {
    env: Environment,
    center: Vector2<f64>,
    rotation: f64,
}

/// Loads `[world] file` (relative to the scenario's folder) and converts it to beam lengths: a
/// world in mm needs a physical scenario (its beam length).
fn load_world(plan: &Plan, scenario: &Path, name: &str) -> Result<Option<Placed>, Error> {
    let Some(w) = &plan.world else { return Ok(None) };
    let folder = scenario.parent().unwrap_or_else(|| Path::new("."));
    let path = folder.join(&w.file);
    let world = World::from_file(&path)
        .map_err(|e| usage(format!("{name}: [world] file {}: {e}", path.display())))?;
    let scale = match (world.unit, &plan.units) {
        (LengthUnit::BeamLength, _) => 1.0,
        (LengthUnit::Millimetre, Units::Physical { .. }) => plan.units.length_scale(),
        (LengthUnit::Millimetre, Units::Dimensionless) => {
            return Err(usage(format!(
                "{name}: [world] {} is in mm; a [dimensionless] scenario needs a world with unit = \"beam_length\" (or use [physical])",
                path.display()
            )))
        }
    };
    let world = world
        .in_beam_lengths(scale)
        .map_err(|e| usage(format!("{name}: [world] file {}: {e}", path.display())))?;
    let env = Environment::for_lambda(world, plan.body.lambda)
        .map_err(|e| usage(format!("{name}: [world]: {e}")))?;
    Ok(Some(Placed { env, center: Vector2::new(w.center[0], w.center[1]) / scale, rotation: w.rotation }))
}

/// Nothing may start inside anything: every microbot and the beam are checked against the walls,
/// the discs, each other and (the beam) itself, as the stepper's contact model sees them.
fn check_start(stepper: &Stepper, state: &State, name: &str) -> Result<(), Error> {
    stepper
        .check_overlaps(state)
        .map_err(|e| usage(format!("{name}: [world]: {e} (lengths in ℓ; move [world] center or rotation)")))
}

fn new_stepper(plan: &Plan, run: usize, world: Option<&Placed>) -> Result<Stepper, SimError> {
    let noise = plan.noise.then_some((plan.seed, run as u64));
    let stepper = Stepper::new(plan.system(), plan.stepper, noise)?;
    Ok(match world {
        Some(w) => stepper.with_environment(w.env.clone()),
        None => stepper,
    })
}

/// The initial state of the plan's system, placed in the world if there is one.
fn initial_state(plan: &Plan, stepper: &mut Stepper, world: Option<&Placed>) -> Result<State, SimError> {
    let state = base_state(plan, stepper)?;
    Ok(match world {
        Some(w) => {
            let com = center_of_mass(&state);
            stepper.adopt(state.transformed(com, w.rotation, w.center - com))
        }
        None => state,
    })
}

/// The initial state of the plan's system, in free space.
fn base_state(plan: &Plan, stepper: &mut Stepper) -> Result<State, SimError> {
    match (plan.kind, plan.initial) {
        (Kind::Bucklebot, Initial::Tilt(tilt)) => release::release_state(stepper, tilt),
        (Kind::Bucklebot, Initial::Settled) => {
            // The noise-free steady arch (30 ℓ/V_f of free travel from a release), travelling +y.
            let quiet = BodyParams { rot_diffusion: 0.0, trans_diffusion: 0.0, ..plan.body };
            let settled = bucklebot_sim::launch::settled_bucklebot(
                quiet,
                *stepper.config(),
                30.0,
                Vector2::zeros(),
                0.5 * PI,
            )?;
            Ok(stepper.adopt(settled))
        }
        (Kind::Tail, Initial::Alpha(alpha)) => tail::initial_state(stepper, alpha),
        (Kind::Chain, Initial::Tilt(tilt)) => {
            let poses = chain_poses(plan.bodies, plan.body.lambda, tilt);
            stepper.initial_state(poses)
        }
        (_, Initial::Angle(angle)) => {
            stepper.initial_state(vec![Pose { position: Vector2::zeros(), angle }; plan.bodies])
        }
        _ => Err(SimError::InvalidParameter {
            name: "initial",
            value: f64::NAN,
            reason: "does not match the kind of system",
        }),
    }
}

/// Poses of an `n`-chain: beam k joins the collars of microbots k and k + 1 (the sim clamps
/// both ends of a beam in the front collars). The end microbots are tilted by `tilt` from the
/// chain's axis (ψ₀ = tilt, ψ_{n−1} = π − tilt, as the bucklebot release), the middle ones face
/// +y (ψ = π/2), and every beam is the circular arc θ(s) linear between its clamp angles (the
/// shape `Stepper::initial_state` gives), so the collars sit exactly at the arcs' ends. For
/// n = 2 this is the bucklebot release state.
pub fn chain_poses(n: usize, lambda: f64, tilt: f64) -> Vec<Pose> {
    let angles: Vec<f64> = (0..n)
        .map(|k| match k {
            0 => tilt,
            k if k + 1 == n => PI - tilt,
            _ => 0.5 * PI,
        })
        .collect();
    let heading = |a: f64| Vector2::new(a.cos(), a.sin());
    let mut collar = Vector2::zeros();
    let mut poses = Vec::with_capacity(n);
    for k in 0..n {
        if k > 0 {
            let (a, b) = (angles[k - 1], angles[k] - PI);
            let turn = b - a;
            collar += if turn.abs() < 1e-12 {
                heading(a)
            } else {
                Vector2::new((b.sin() - a.sin()) / turn, (a.cos() - b.cos()) / turn)
            };
        }
        poses.push(Pose { position: collar - 0.5 * lambda * heading(angles[k]), angle: angles[k] });
    }
    poses
}

/// `name` for run `run` of `runs`: unchanged for one run, else `stem_run<k>.ext`.
fn run_file_name(name: &str, run: usize, runs: usize) -> String {
    if runs == 1 {
        return name.to_string();
    }
    match name.rfind('.') {
        Some(i) if i > 0 => format!("{}_run{run}{}", &name[..i], &name[i..]),
        _ => format!("{name}_run{run}"),
    }
}

/// Bending angle of beam `b` of the plan (between the bodies it joins): the mean angle of the
/// two clamps from the chord of the body centers, as `observables::bending_angle`.
fn bending_angle(state: &State, a: usize, b: usize) -> f64 {
    let (p, q) = (&state.poses[a], &state.poses[b]);
    let chord = q.position - p.position;
    let phi = chord.y.atan2(chord.x);
    0.5 * (wrap_angle(p.angle - phi) + wrap_angle(PI - (q.angle - phi)))
}

/// The trajectory header.
fn trajectory_header(plan: &Plan) -> String {
    let (tu, lu) = (plan.units.time_unit(), plan.units.length_unit());
    let mut h = format!("time_{tu}");
    for i in 0..plan.bodies {
        let _ = write!(h, ",x{i}_{lu},y{i}_{lu},angle{i}_rad");
    }
    let _ = write!(h, ",com_x_{lu},com_y_{lu}");
    match plan.kind {
        Kind::Bucklebot => h.push_str(",psi_rad"),
        Kind::Chain => {
            for k in 0..plan.beams() {
                let _ = write!(h, ",psi{k}_rad");
            }
        }
        Kind::Single | Kind::Tail => {}
    }
    h.push_str(",v_over_vf");
    h
}

fn trajectory_row(plan: &Plan, state: &State, time_user: f64) -> String {
    let ls = plan.units.length_scale();
    let mut row = number(time_user);
    for pose in &state.poses {
        let _ = write!(
            row,
            ",{},{},{}",
            number(pose.position.x * ls),
            number(pose.position.y * ls),
            number(pose.angle)
        );
    }
    let com = center_of_mass(state);
    let _ = write!(row, ",{},{}", number(com.x * ls), number(com.y * ls));
    match plan.kind {
        Kind::Bucklebot | Kind::Chain => {
            for k in 0..plan.beams() {
                let _ = write!(row, ",{}", number(bending_angle(state, k, k + 1)));
            }
        }
        Kind::Single | Kind::Tail => {}
    }
    let v = if plan.body.force > 0.0 { center_velocity(state).norm() / plan.body.force } else { 0.0 };
    let _ = write!(row, ",{}", number(v));
    row
}

fn frames_header(plan: &Plan) -> String {
    let (tu, lu) = (plan.units.time_unit(), plan.units.length_unit());
    format!("frame,time_{tu},beam,s_{lu},x_{lu},y_{lu},theta_rad")
}

/// One point in time where the run stops to write.
#[derive(Debug, Clone, Copy)]
struct Event {
    /// T_o.
    time: f64,
    /// The same in the scenario's unit, as written in the files.
    time_user: f64,
    /// Write a trajectory row.
    sample: bool,
    /// Write this frame.
    frame: Option<usize>,
}

/// Sample times k·Δ (k ≥ 0, and the end of the run) merged with the frame times, computed in
/// the scenario's unit (so that the files show 0.01 s, not 0.009999…) and converted to T_o.
fn events(plan: &Plan) -> Vec<Event> {
    let ts = plan.units.time_scale();
    let (duration, every) = (plan.duration_user, plan.sample_interval_user);
    let tol = 1e-9 * plan.dt.min(plan.sample_interval) * ts;
    let event = |time_user: f64, sample: bool, frame: Option<usize>| Event {
        time: if time_user >= duration { plan.duration } else { time_user / ts },
        time_user,
        sample,
        frame,
    };
    let count = (duration / every * (1.0 + 1e-12)).floor() as usize;
    let mut events: Vec<Event> =
        (0..=count).map(|k| event((k as f64 * every).min(duration), true, None)).collect();
    if events.last().is_some_and(|e| duration - e.time_user > tol) {
        events.push(event(duration, true, None));
    }
    for (f, &time_user) in plan.frame_times_user.iter().enumerate() {
        match events.iter_mut().find(|e| (e.time_user - time_user).abs() <= tol && e.frame.is_none()) {
            Some(e) => e.frame = Some(f),
            None => events.push(event(time_user, false, Some(f))),
        }
    }
    events.sort_by(|a, b| a.time.total_cmp(&b.time));
    events
}

/// What one run did (in summary.json).
#[derive(Debug, Clone, Serialize)]
struct RunReport {
    run: usize,
    /// finished | interrupted | failed.
    status: &'static str,
    steps: usize,
    /// Noisy steps whose Newton solve failed and that were redone as two half steps.
    retried_steps: usize,
    newton_iterations: usize,
    /// Time of the last trajectory row (or frame) written, in the scenario's unit.
    time_reached: f64,
    rows: usize,
    frames: usize,
    /// Steps the contact checks rejected and redid smaller (with a `[world]`).
    contact_rejections: usize,
    /// Converged steps rejected as far roots (a beam crumpled in one step) and redone smaller.
    far_roots: usize,
    /// Fraction of the steps that were split (`retried_steps / steps`).
    split_fraction: f64,
    /// Median Newton iterations of the accepted solves.
    median_newton_iterations: f64,
    /// Accepted solves by Newton iterations (entry k: solves that took k iterations).
    newton_iteration_counts: Vec<u64>,
    /// For a failed run: the state where the stepper gave up (dimensionless: lengths in ℓ, time
    /// in T_o), to reproduce it; after splits, possibly part way through the step.
    last_state: Option<State>,
    trajectory: String,
    frames_file: Option<String>,
    discs_file: Option<String>,
    error: Option<String>,
    /// What the error and growth control of the step did (noise-free runs in free space).
    control: Option<ControlStats>,
    #[serde(skip)]
    failure: Option<Error>,
}

/// Runs number `run` of the plan and writes its files; never panics, reports its failure.
fn run_one(plan: &Plan, run: usize, dir: &Path, progress: &AtomicU64, world: Option<&Placed>) -> RunReport {
    let trajectory = run_file_name(&plan.trajectory_file, run, plan.runs);
    let frames_file = (plan.beams() > 0 && !plan.frame_times.is_empty())
        .then(|| run_file_name(&plan.frames_file, run, plan.runs));
    let discs_file = (world.is_some_and(|w| !w.env.world().discs.is_empty()) && !plan.frame_times.is_empty())
        .then(|| run_file_name(&plan.discs_file, run, plan.runs));
    let mut report = RunReport {
        run,
        status: "finished",
        steps: 0,
        retried_steps: 0,
        newton_iterations: 0,
        time_reached: 0.0,
        rows: 0,
        frames: 0,
        contact_rejections: 0,
        far_roots: 0,
        split_fraction: 0.0,
        median_newton_iterations: f64::NAN,
        newton_iteration_counts: Vec::new(),
        last_state: None,
        trajectory: trajectory.clone(),
        frames_file: frames_file.clone(),
        discs_file: discs_file.clone(),
        error: None,
        control: None,
        failure: None,
    };
    let mut stepper = None;
    let files =
        RunFiles { trajectory: &trajectory, frames: frames_file.as_deref(), discs: discs_file.as_deref() };
    let result = execute(plan, run, dir, files, progress, &mut report, &mut stepper, world);
    if let Some(stepper) = &stepper {
        report.contact_rejections = stepper.contact_rejections();
        report.far_roots = stepper.far_roots();
        report.steps = stepper.steps;
        report.newton_iterations = stepper.stats.iterations;
        report.median_newton_iterations = stepper.median_iterations();
        report.newton_iteration_counts = stepper.iteration_counts().to_vec();
        report.split_fraction =
            if stepper.steps > 0 { stepper.bridged_steps() as f64 / stepper.steps as f64 } else { 0.0 };
    }
    if let Err(mut failure) = result {
        if let Some(t_o) = plan.units.t_overdamped_s() {
            // The simulator's messages give times in T_o.
            failure.0.push_str(&format!(" (times in T_o = {} s)", number(t_o)));
        }
        report.status = "failed";
        report.error = Some(failure.0.clone());
        report.failure = Some(failure);
    } else if interrupted() && report.time_reached < plan.duration_user * (1.0 - 1e-12) {
        report.status = "interrupted";
    }
    progress.store(1f64.to_bits(), Ordering::Relaxed);
    report
}

/// The files of one run.
#[derive(Debug, Clone, Copy)]
struct RunFiles<'a> {
    trajectory: &'a str,
    frames: Option<&'a str>,
    discs: Option<&'a str>,
}

#[allow(clippy::too_many_arguments)]
fn execute(
    plan: &Plan,
    run: usize,
    dir: &Path,
    files: RunFiles,
    progress: &AtomicU64,
    report: &mut RunReport,
    stepper_slot: &mut Option<Stepper>,
    world: Option<&Placed>,
) -> Result<(), Error> {
    let (trajectory, frames_file) = (files.trajectory, files.frames);
    let stepper = stepper_slot.insert(new_stepper(plan, run, world).map_err(sim)?);
    let mut state = initial_state(plan, stepper, world).map_err(sim)?;
    let mut discs = match files.discs {
        Some(name) => {
            let path = dir.join(name);
            let (tu, lu) = (plan.units.time_unit(), plan.units.length_unit());
            let header = format!("frame,time_{tu},disc,x_{lu},y_{lu}");
            Some(RowWriter::create(&path, &header).map_err(|e| io_error(&path, &e))?)
        }
        None => None,
    };
    let path = dir.join(trajectory);
    let mut traj = RowWriter::create(&path, &trajectory_header(plan)).map_err(|e| io_error(&path, &e))?;
    let mut frames = match frames_file {
        Some(name) => {
            let path = dir.join(name);
            Some(RowWriter::create(&path, &frames_header(plan)).map_err(|e| io_error(&path, &e))?)
        }
        None => None,
    };
    let ls = plan.units.length_scale();
    let chunk = CHUNK_STEPS * plan.dt;
    let mut outcome = Ok(());
    // The controlled step's size, carried from chunk to chunk.
    let mut step = plan.dt;
    'events: for event in events(plan) {
        while state.time < event.time - 1e-12 * event.time.abs() {
            if interrupted() {
                break 'events;
            }
            let to = (state.time + chunk).min(event.time);
            let advanced = match (&plan.control, plan.noise) {
                (Some(control), _) => {
                    advance_controlled(stepper, &mut state, to, plan.dt, control, &mut step).map(|stats| {
                        report.control.get_or_insert_with(ControlStats::default).merge(&stats);
                    })
                }
                (None, true) => advance_noisy(stepper, &mut state, to, plan.dt, &mut report.retried_steps),
                (None, false) => stepper.advance(&mut state, to, plan.dt),
            }
            .map_err(sim)
            .and_then(|()| {
                if plan.noise && world.is_none() {
                    check_growth(plan, stepper, &state)
                } else {
                    Ok(())
                }
            });
            if let Err(e) = advanced {
                outcome = Err(e);
                report.last_state = Some(state.clone());
                break 'events;
            }
            progress.store((state.time / plan.duration).clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
            let flushed = traj
                .maybe_flush()
                .and_then(|()| frames.as_mut().map_or(Ok(()), RowWriter::maybe_flush))
                .and_then(|()| discs.as_mut().map_or(Ok(()), RowWriter::maybe_flush));
            if let Err(e) = flushed {
                outcome = Err(io_error(traj.path(), &e));
                break 'events;
            }
        }
        // The stepper stops within 1e-12 (relative) of the target: label the state with it.
        state.time = event.time;
        let row = state.time.is_finite() && state.poses.iter().all(|p| p.position.x.is_finite());
        if !row {
            outcome =
                Err((format!("the state became non-finite at t = {} T_o", state.time), Failure::Solver));
            break;
        }
        if event.sample {
            if let Err(e) = traj.row(&trajectory_row(plan, &state, event.time_user)) {
                outcome = Err(io_error(traj.path(), &e));
                break;
            }
        }
        if let (Some(f), Some(writer)) = (event.frame, frames.as_mut()) {
            for b in 0..plan.beams() {
                for p in beam_shape(stepper, &state, b, plan.frame_points) {
                    let line = format!(
                        "{f},{},{b},{},{},{},{}",
                        number(event.time_user),
                        number(p.s * ls),
                        number(p.x * ls),
                        number(p.y * ls),
                        number(p.theta)
                    );
                    if let Err(e) = writer.row(&line) {
                        outcome = Err(io_error(writer.path(), &e));
                        break 'events;
                    }
                }
            }
            report.frames += 1;
        }
        if let (Some(f), Some(writer)) = (event.frame, discs.as_mut()) {
            for (k, p) in state.discs.iter().enumerate() {
                let line =
                    format!("{f},{},{k},{},{}", number(event.time_user), number(p.x * ls), number(p.y * ls));
                if let Err(e) = writer.row(&line) {
                    outcome = Err(io_error(writer.path(), &e));
                    break 'events;
                }
            }
        }
        report.time_reached = event.time_user;
    }
    // Whatever happened, what was computed reaches the files.
    let rows = traj.finish().map_err(|e| io_error(&dir.join(trajectory), &e));
    report.rows = match rows {
        Ok(rows) => rows,
        Err(e) => return outcome.and(Err(e)),
    };
    for writer in [frames, discs].into_iter().flatten() {
        let path = writer.path().to_path_buf();
        if let Err(e) = writer.finish() {
            return outcome.and(Err(io_error(&path, &e)));
        }
    }
    outcome
}

/// Refuses a noisy run in free space whose fixed step damps the fastest growing mode of the
/// microbots at `state` away (`control::damped_growth`), so that the run would show a stable
/// state that is not. Status 2: the input asks for a step the physics does not allow.
fn check_growth(plan: &Plan, stepper: &Stepper, state: &State) -> Result<(), Error> {
    let damped = bucklebot_sim::control::damped_growth(stepper, state, plan.dt).map_err(sim)?;
    if let Some(sigma) = damped {
        let ts = plan.units.time_scale();
        let unit = plan.units.time_label();
        return Err(usage(format!(
            "[run] dt = {} {unit} is too long: at t = {} {unit} a mode grows at σ = {:.4e} per {unit} and backward Euler damps it away once σ·dt > 2; use dt <= {:.3e} {unit} (σ·dt <= 0.2, docs/STABILITY.md)",
            number(plan.dt * ts),
            number(state.time * ts),
            sigma / ts,
            0.2 / sigma * ts,
        )));
    }
    Ok(())
}

/// Advances a noisy run to `to` in fixed steps of `dt`. A step whose Newton solve fails (the beam
/// meeting a fold, e.g. a snap-through) is split by the stepper itself into two half steps whose
/// kicks are the Brownian bridge of the whole step's kicks (`Stepper::step`): the same noise path,
/// resolved more finely, reproducibly. `retried` is set to the number of such splits so far.
fn advance_noisy(
    stepper: &mut Stepper,
    state: &mut State,
    to: f64,
    dt: f64,
    retried: &mut usize,
) -> Result<(), SimError> {
    let result = stepper.advance(state, to, dt);
    *retried = stepper.bridged_steps();
    result
}

/// Prints a progress line every `every` until `done`.
fn report_progress(
    plan: &Plan,
    progress: &[AtomicU64],
    done: &AtomicBool,
    started: Instant,
    every: Duration,
) {
    let mut next = started + every;
    while !done.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(50).min(every));
        if Instant::now() < next || done.load(Ordering::SeqCst) {
            continue;
        }
        next += every;
        let total: f64 = progress.iter().map(|p| f64::from_bits(p.load(Ordering::Relaxed))).sum::<f64>()
            / progress.len().max(1) as f64;
        let elapsed = started.elapsed().as_secs_f64();
        let eta = if total > 0.0 { format!("{:.1} s", elapsed * (1.0 - total) / total) } else { "?".into() };
        let at = if plan.runs == 1 {
            let short = |x: f64| format!("{:.4}", x).trim_end_matches('0').trim_end_matches('.').to_string();
            format!(
                " (t = {} of {} {})",
                short(total * plan.duration_user),
                short(plan.duration_user),
                plan.units.time_label()
            )
        } else {
            format!(" ({} runs)", plan.runs)
        };
        eprintln!("bucklebot: simulate: {:.1} % done{at}, elapsed {elapsed:.1} s, ETA {eta}", 100.0 * total);
    }
}

/// summary.json.
#[derive(Debug, Serialize)]
struct Summary {
    /// running | finished | interrupted | failed.
    status: &'static str,
    interrupted: bool,
    error: Option<String>,
    scenario: String,
    kind: &'static str,
    bodies: usize,
    beams: usize,
    /// physical | dimensionless.
    units: &'static str,
    /// Unit of every time in the outputs (and of the durations below): s or To (T_o).
    time_unit: &'static str,
    /// Unit of every length in the outputs: mm or ell (ℓ).
    length_unit: &'static str,
    /// T_o = γℓ³/B (s), physical only.
    t_overdamped_s: Option<f64>,
    /// The microbot, dimensionless (time in T_o, length in ℓ).
    params: BodyParams,
    /// Each microbot's dimensionless parameters after `[system] force_ratio` and `[[microbot]]`.
    microbots: Vec<BodyParams>,
    groups: Option<Groups>,
    microbot: Option<MicrobotSpec>,
    beam: Option<BeamSpec>,
    bending_stiffness_nm2: Option<f64>,
    inertial: bool,
    duration: f64,
    dt: f64,
    sample_interval: f64,
    frame_times: Vec<f64>,
    /// The same three in T_o.
    duration_to: f64,
    dt_to: f64,
    sample_interval_to: f64,
    noise: bool,
    seed: u64,
    runs: usize,
    initial: Initial,
    stepper: StepperConfig,
    threads: usize,
    wall_time_s: f64,
    /// Steps over all runs.
    steps: usize,
    run_reports: Vec<RunReport>,
}

impl Summary {
    fn new(plan: &Plan, scenario: &str) -> Self {
        let ts = plan.units.time_scale();
        let (groups, microbot, beam, b, inertial) = match &plan.units {
            Units::Dimensionless => (None, None, None, None, plan.body.inertia > 0.0),
            Units::Physical { microbot, beam, bending_stiffness_nm2, groups, inertial } => {
                (Some(*groups), Some(*microbot), Some(*beam), Some(*bending_stiffness_nm2), *inertial)
            }
        };
        Self {
            status: "running",
            interrupted: false,
            error: None,
            scenario: scenario.to_string(),
            kind: plan.kind.name(),
            bodies: plan.bodies,
            beams: plan.beams(),
            units: match plan.units {
                Units::Dimensionless => "dimensionless",
                Units::Physical { .. } => "physical",
            },
            time_unit: plan.units.time_unit(),
            length_unit: plan.units.length_unit(),
            t_overdamped_s: plan.units.t_overdamped_s(),
            params: plan.body,
            microbots: plan.body_params.clone(),
            groups,
            microbot,
            beam,
            bending_stiffness_nm2: b,
            inertial,
            duration: plan.duration_user,
            dt: plan.dt * ts,
            sample_interval: plan.sample_interval_user,
            frame_times: plan.frame_times_user.clone(),
            duration_to: plan.duration,
            dt_to: plan.dt,
            sample_interval_to: plan.sample_interval,
            noise: plan.noise,
            seed: plan.seed,
            runs: plan.runs,
            initial: plan.initial,
            stepper: plan.stepper,
            threads: if plan.runs > 1 { rayon::current_num_threads() } else { 1 },
            wall_time_s: 0.0,
            steps: 0,
            run_reports: Vec::new(),
        }
    }
}

fn stdout_text(plan: &Plan, summary: &Summary, dir: &Path) -> String {
    let mut text = String::new();
    let _ = writeln!(
        text,
        "scenario {} ({}, {} microbot{}, {} beam{}, {})",
        summary.scenario,
        summary.kind,
        plan.bodies,
        if plan.bodies == 1 { "" } else { "s" },
        plan.beams(),
        if plan.beams() == 1 { "" } else { "s" },
        summary.units
    );
    let b = &plan.body;
    let _ = write!(text, "groups   𝓕 = {:.6}, λ = {:.6}", b.force, b.lambda);
    if let Some(g) = &summary.groups {
        let _ = write!(text, ", ζ = {:.4}, T_o = γℓ³/B = {:.6} s", g.zeta, g.t_overdamped_s);
    }
    let _ = writeln!(text);
    let tu = plan.units.time_label();
    for r in &summary.run_reports {
        let _ = writeln!(
            text,
            "run {}    {} steps{} to t = {} {tu}: {} rows in {}{}",
            r.run,
            r.steps,
            if r.retried_steps > 0 {
                format!(" ({} failed noisy steps redone as half steps)", r.retried_steps)
            } else {
                String::new()
            },
            number(r.time_reached),
            r.rows,
            dir.join(&r.trajectory).display(),
            r.frames_file
                .as_ref()
                .map(|f| format!(", {} frames in {}", r.frames, dir.join(f).display()))
                .unwrap_or_default()
        );
    }
    let _ = writeln!(
        text,
        "summary  {} (wall time {:.2} s)",
        dir.join(&plan.summary_file).display(),
        summary.wall_time_s
    );
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_files_get_the_run_before_the_extension() {
        assert_eq!(run_file_name("trajectory.csv", 0, 1), "trajectory.csv");
        assert_eq!(run_file_name("trajectory.csv", 3, 4), "trajectory_run3.csv");
        assert_eq!(run_file_name("traj", 1, 2), "traj_run1");
        assert_eq!(run_file_name(".hidden", 1, 2), ".hidden_run1");
    }

    #[test]
    fn chain_of_two_is_the_release_state_and_collars_close() {
        let poses = chain_poses(2, 0.3, 0.02);
        let mut stepper = match Stepper::new(
            bucklebot_sim::System::bucklebot(BodyParams::new(40.0, 0.3)),
            StepperConfig::default(),
            None,
        ) {
            Ok(s) => s,
            Err(e) => panic!("{e}"),
        };
        let state = match release::release_state(&mut stepper, 0.02) {
            Ok(s) => s,
            Err(e) => panic!("{e}"),
        };
        for (p, q) in poses.iter().zip(&state.poses) {
            assert!((p.position - q.position).norm() < 1e-12 && (p.angle - q.angle).abs() < 1e-15);
        }
        // A 4-chain: the closure ∫ e_t ds = r(1) − r(0) holds for each arc.
        let poses = chain_poses(4, 0.2, 0.1);
        for k in 0..3 {
            let (a, b) = (poses[k].angle, poses[k + 1].angle - PI);
            let n = 20_000;
            let mut chord = Vector2::zeros();
            for j in 0..n {
                let t = a + (b - a) * (j as f64 + 0.5) / n as f64;
                chord += Vector2::new(t.cos(), t.sin()) / n as f64;
            }
            let collar = |p: &Pose| p.position + 0.1 * Vector2::new(p.angle.cos(), p.angle.sin());
            assert!((collar(&poses[k + 1]) - collar(&poses[k]) - chord).norm() < 1e-8);
        }
    }
}
