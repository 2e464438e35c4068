//! Running a scenario ([`Scenario::run`]): writes, in the output folder,
//!
//! * the trajectory CSV (one row per sample time: time, each body's x, y, angle, the center of
//!   mass, the bending angle of each beam where it applies, V/V_f), in s and mm when the scenario
//!   is physical, T_o and ℓ when dimensionless, with the unit in each column name;
//! * the frames CSV (beam centerlines at the frame times: frame, time, beam, s, x, y, θ);
//! * the discs CSV (disc centres at the frame times), with a world that has discs;
//! * `summary.json` (parameters, groups, T_o, steps, wall time, seed, status and `interrupted`),
//!   written at the start with `"status": "running"` and rewritten at the end.
//!
//! Rows reach the files in blocks of whole lines ([`crate::output::RowWriter`]). Setting
//! [`RunControl::stop`] stops every run at its next check (every [`CHUNK_STEPS`] steps of `dt`),
//! writes what is pending and marks the summary `interrupted`, with each run's time reached.
//! Several runs go in parallel on rayon's pool; each draws from its own streams (seed, run) and
//! writes its own files, so the files do not depend on the number of threads.

use crate::error::{Result, ScenarioError};
use crate::file::{output_files, run_file_name, Initial, Kind, Plan, Units};
use crate::output::{number, write_atomic, RowWriter};
use crate::vtk::{self, VtkWriter};
use crate::{Placed, Scenario};
use bucklebot_elastica::BeamSpec;
use bucklebot_microbot::{Groups, MicrobotSpec, Pose};
use bucklebot_sim::control::ControlStats;
use bucklebot_sim::driver::{drive, Observer, Outcome, Sample, Schedule};
use bucklebot_sim::observables::{beam_shape, center_of_mass, center_velocity, wrap_angle};
use bucklebot_sim::{release, tail, BodyParams, SimError, State, Stepper, StepperCheckpoint, StepperConfig};
use nalgebra::Vector2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Steps of `dt` between two checks of [`RunControl::stop`] and progress reports.
pub const CHUNK_STEPS: f64 = 16.0;

/// What [`Scenario::run`] does with an output folder that already holds files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Existing {
    /// Refuse it (the default): old files beside new ones would mix two jobs.
    #[default]
    Refuse,
    /// Delete the files an earlier job with this scenario's output names wrote (any number of
    /// runs), then run; other files are left alone.
    Overwrite,
}

/// One of N disjoint parts of a job's runs: the runs k with `k % count == index` (`simulate
/// --shard I/N`). A run's seed, files and results depend on its number only, so the shards of a
/// job, merged by [`Scenario::merge`], are the job.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This part, `0..count`.
    pub index: usize,
    /// The number of parts (≥ 1).
    pub count: usize,
}

impl Shard {
    /// Shard `index` of `count`; `None` unless `index < count`.
    pub fn new(index: usize, count: usize) -> Option<Self> {
        (index < count).then_some(Self { index, count })
    }

    /// Parses `I/N` (0 ≤ I < N).
    pub fn parse(text: &str) -> std::result::Result<Self, String> {
        let bad = || format!("a shard is I/N with 0 <= I < N (e.g. 0/4), not {text:?}");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (i, n) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        Self::new(i, n).ok_or_else(bad)
    }

    /// Whether run `run` is in this shard.
    pub fn has(&self, run: usize) -> bool {
        run % self.count == self.index
    }

    /// The runs of a job of `runs` runs in `shard` (all of them without one).
    fn runs(shard: Option<Self>, runs: usize) -> Vec<usize> {
        (0..runs).filter(|&k| shard.is_none_or(|s| s.has(k))).collect()
    }
}

/// How a job is watched and stopped.
#[derive(Default)]
pub struct RunControl<'a> {
    /// When set (e.g. by a signal handler), every run stops at its next check; the files stay
    /// valid and the summary says `interrupted`.
    pub stop: Option<&'a AtomicBool>,
    /// Called from a run's thread after every chunk of steps with the run's number and the
    /// fraction of its duration done (1 when it ends, however it ends).
    pub progress: Option<&'a (dyn Fn(usize, f64) + Sync)>,
    /// A non-empty output folder.
    pub existing: Existing,
    /// Only this part of the job's runs ([`Shard`]); a resumed job keeps the shard it was
    /// started with.
    pub shard: Option<Shard>,
}

impl std::fmt::Debug for RunControl<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunControl")
            .field("stop", &self.stop)
            .field("progress", &self.progress.map(|_| "Fn(usize, f64)"))
            .field("existing", &self.existing)
            .field("shard", &self.shard)
            .finish()
    }
}

impl RunControl<'_> {
    fn stopped(&self) -> bool {
        self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }

    fn report(&self, run: usize, fraction: f64) {
        if let Some(f) = self.progress {
            f(run, fraction);
        }
    }
}

/// Reads `null` (how serde_json writes NaN) as NaN.
fn nan_for_null<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The state of a job or of one run (in summary.json, lower case).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Started, not ended (the summary written at the start).
    Running,
    /// Reached the end of its duration.
    Finished,
    /// Stopped by [`RunControl::stop`]; its files are valid up to its `time_reached`.
    Interrupted,
    /// A step failed (the error says why); its files are valid up to its `time_reached`.
    Failed,
}

impl Scenario {
    /// Runs the scenario into `dir` (created if missing). Bad parameters and a start inside an
    /// obstacle are found before any file is written; a non-empty `dir` is refused unless
    /// `control.existing` is [`Existing::Overwrite`]. Returns the summary also written as
    /// summary.json: a run that failed or was interrupted is `Ok` with that status (see
    /// [`Summary::failure`]); `Err` means the job could not start or its summary could not be
    /// written. Every run writes a checkpoint every `[output] checkpoint_interval` and when it
    /// is stopped, from which [`Scenario::resume`] goes on; the checkpoints are deleted once every
    /// run has finished.
    pub fn run(&self, dir: &Path, control: &RunControl) -> Result<Summary> {
        self.check_start()?;
        prepare_folder(&self.plan, dir, control.existing)?;
        let runs = Shard::runs(control.shard, self.plan.runs);
        self.run_job(dir, control, control.shard, runs.into_iter().map(|k| (k, None)).collect())
    }

    /// Goes on with a job that [`Scenario::run`] started in `dir` and that was interrupted (or
    /// killed: then from each run's last periodic checkpoint, and from the start for a run that
    /// has none). The finished files are byte for byte those of an uninterrupted run (the wall
    /// time in summary.json excepted). Refused if `dir` holds no summary of this scenario, if the
    /// job already finished, or if a checkpoint belongs to another scenario (or another duration
    /// or seed).
    pub fn resume(&self, dir: &Path, control: &RunControl) -> Result<Summary> {
        let plan = &self.plan;
        let output = |path: &Path, reason: String| ScenarioError::Output { path: path.to_path_buf(), reason };
        let summary_path = dir.join(&plan.summary_file);
        let text = std::fs::read_to_string(&summary_path)
            .map_err(|e| output(&summary_path, format!("nothing to resume: {e}")))?;
        let old: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| output(&summary_path, format!("not a summary: {e}")))?;
        if old["status"].as_str() == Some("finished") {
            return Err(output(&summary_path, "the job already finished: nothing to resume".into()));
        }
        let fingerprint = plan.fingerprint();
        let another = "is of another scenario (or of another duration or seed): resume with the scenario, duration and seed that started the job";
        if old["fingerprint"].as_str().is_some_and(|f| f != fingerprint) {
            return Err(output(&summary_path, another.into()));
        }
        let shard = match &old["shard"] {
            serde_json::Value::Null => None,
            value => {
                let pair: Option<(usize, usize)> = serde_json::from_value(value.clone()).ok();
                let shard = pair.and_then(|(i, n)| Shard::new(i, n));
                Some(shard.ok_or_else(|| output(&summary_path, format!("its shard {value} is not I/N")))?)
            }
        };
        if control.shard.is_some() && control.shard != shard {
            return Err(output(
                &summary_path,
                format!(
                    "is {}, not the shard asked for: resume without --shard (the job keeps its own)",
                    shard.map_or("a whole job".to_string(), |s| format!("shard {}/{}", s.index, s.count))
                ),
            ));
        }
        let mut resume = Vec::with_capacity(plan.runs);
        for run in Shard::runs(shard, plan.runs) {
            let path = dir.join(run_file_name(&plan.checkpoint_file, run, plan.runs));
            let checkpoint = match std::fs::read_to_string(&path) {
                Ok(text) => {
                    let c: RunCheckpoint = serde_json::from_str(&text)
                        .map_err(|e| output(&path, format!("not a checkpoint of this version: {e}")))?;
                    if c.plan != fingerprint || c.run != run {
                        return Err(output(&path, another.into()));
                    }
                    if c.version != env!("CARGO_PKG_VERSION") {
                        return Err(output(
                            &path,
                            format!(
                                "was written by version {}; this is {}",
                                c.version,
                                env!("CARGO_PKG_VERSION")
                            ),
                        ));
                    }
                    self.check_checkpoint(dir, &path, &c)?;
                    Some(c)
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
                Err(e) => return Err(output(&path, format!("cannot read the checkpoint: {e}"))),
            };
            resume.push((run, checkpoint));
        }
        self.check_start()?;
        self.run_job(dir, control, shard, resume)
    }

    /// Whether a run's checkpoint can be gone on from, before anything is written: its state fits
    /// the system, its stepper record fits a stepper of this scenario, and its files are there,
    /// at least as long as it says.
    fn check_checkpoint(&self, dir: &Path, path: &Path, c: &RunCheckpoint) -> Result<()> {
        let refuse = |reason: String| ScenarioError::Output { path: path.to_path_buf(), reason };
        if c.ended {
            return Ok(());
        }
        let mut stepper = new_stepper(&self.plan, c.run, self.world.as_ref()).map_err(setup)?;
        let state = c.state.as_ref().ok_or_else(|| refuse("holds no state to go on from".into()))?;
        stepper
            .validate_state(state)
            .map_err(|e| refuse(format!("its state does not fit the scenario: {e}")))?;
        stepper
            .restore(&c.stepper)
            .map_err(|e| refuse(format!("does not fit the scenario's stepper: {e}")))?;
        let files = [Some(&c.report.trajectory), c.report.frames_file.as_ref(), c.report.discs_file.as_ref()];
        for (file, bytes) in files.iter().zip(c.bytes) {
            if let (Some(name), Some(bytes)) = (file, bytes) {
                let len = std::fs::metadata(dir.join(name)).map(|m| m.len()).unwrap_or(0);
                if len < bytes {
                    return Err(refuse(format!(
                        "{name} has {len} bytes, fewer than the {bytes} the checkpoint wrote"
                    )));
                }
            }
        }
        Ok(())
    }

    /// One stepper and initial state up front, so that a bad parameter is an input error before
    /// any file is written.
    fn check_start(&self) -> Result<()> {
        let world = self.world.as_ref();
        let mut probe = new_stepper(&self.plan, 0, world).map_err(setup)?;
        let start = initial_state(&self.plan, &mut probe, world).map_err(setup)?;
        if world.is_some() {
            probe.check_overlaps(&start).map_err(|source| ScenarioError::Setup {
                context: format!("{}: [world]", self.name),
                source: Box::new(source),
                hint: " (lengths in ℓ; move [world] center or rotation)".into(),
            })?;
        }
        Ok(())
    }

    fn run_job(
        &self,
        dir: &Path,
        control: &RunControl,
        shard: Option<Shard>,
        resume: Vec<(usize, Option<RunCheckpoint>)>,
    ) -> Result<Summary> {
        let started = Instant::now();
        let plan = &self.plan;
        let job = Job { plan, dir, control, world: self.world.as_ref(), fingerprint: plan.fingerprint() };
        let summary_path = dir.join(&plan.summary_file);
        let mut summary = Summary::new(plan, &self.name);
        summary.scene = Scene::of(plan, self.world.as_ref());
        summary.shard = shard.map(|s| [s.index, s.count]);
        write_summary(&summary_path, &summary)?;
        let runs: Vec<usize> = resume.iter().map(|(k, _)| *k).collect();
        let reports: Vec<RunReport> = if resume.len() == 1 {
            resume.into_iter().map(|(k, r)| run_one(&job, k, r)).collect()
        } else {
            resume.into_par_iter().map(|(k, r)| run_one(&job, k, r)).collect()
        };
        summary.conclude(reports);
        summary.wall_time_s = started.elapsed().as_secs_f64();
        write_summary(&summary_path, &summary)?;
        if summary.status == Status::Finished {
            // Once the summary says so: a kill in between leaves checkpoints of ended runs, which
            // a resume would refuse as finished anyway. Best effort: a checkpoint that cannot be
            // removed is harmless.
            for run in runs {
                let _ = std::fs::remove_file(job.checkpoint_path(run));
            }
        }
        Ok(summary)
    }

    /// Assembles the shards of one job (`simulate --shard I/N` into each of `shards`, any
    /// order) into `dir`, as the whole job would have written it: every run's files copied, and
    /// one summary.json whose runs are those of the shards in run order. The files are byte for
    /// byte those of the whole job; in summary.json only `wall_time_s` (here the shards' wall
    /// times summed) and `threads` may differ. Refused unless the folders are the N shards of a
    /// job of this scenario (same fingerprint), each exactly once, each ended (finished or
    /// failed: an interrupted shard is resumed first); `dir` as in [`Scenario::run`].
    pub fn merge(&self, shards: &[std::path::PathBuf], dir: &Path, existing: Existing) -> Result<Summary> {
        let plan = &self.plan;
        let output = |path: &Path, reason: String| ScenarioError::Output { path: path.to_path_buf(), reason };
        let mut parts = Vec::with_capacity(shards.len());
        for folder in shards {
            let path = folder.join(&plan.summary_file);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| output(&path, format!("not a shard of a job: {e}")))?;
            let value: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| output(&path, format!("not a summary: {e}")))?;
            if value["fingerprint"].as_str() != Some(plan.fingerprint().as_str()) {
                return Err(output(&path, "is of another scenario (or of another duration or seed)".into()));
            }
            let shard: Option<(usize, usize)> = serde_json::from_value(value["shard"].clone()).ok();
            let Some(shard) = shard.and_then(|(i, n)| Shard::new(i, n)) else {
                return Err(output(&path, "is not a shard (made without simulate --shard I/N)".into()));
            };
            match value["status"].as_str() {
                Some("finished" | "failed") => {}
                other => {
                    return Err(output(
                        &path,
                        format!(
                            "shard {}/{} is {}: resume it first",
                            shard.index,
                            shard.count,
                            other.unwrap_or("?")
                        ),
                    ))
                }
            }
            let reports: Vec<RunReport> = serde_json::from_value(value["run_reports"].clone())
                .map_err(|e| output(&path, format!("its run reports cannot be read: {e}")))?;
            let wall = value["wall_time_s"].as_f64().unwrap_or(0.0);
            // The scenario as the shard names it (the path it was given, which the merge's own
            // may spell differently).
            let name = value["scenario"].as_str().unwrap_or(&self.name).to_string();
            parts.push((shard, folder, reports, wall, name));
        }
        if parts.is_empty() {
            return Err(output(dir, "no shard folders given to merge".into()));
        }
        parts.sort_by_key(|(s, ..)| s.index);
        let count = parts.first().map_or(0, |(s, ..)| s.count);
        let indices: Vec<(usize, usize)> = parts.iter().map(|(s, ..)| (s.index, s.count)).collect();
        if indices != (0..count).map(|i| (i, count)).collect::<Vec<_>>() {
            return Err(output(
                dir,
                format!("shards {indices:?} (index, count) given: a merge needs each of 0..{count} of one job exactly once"),
            ));
        }
        let mut reports: Vec<RunReport> = Vec::with_capacity(plan.runs);
        for (shard, folder, shard_reports, ..) in &parts {
            let runs: Vec<usize> = shard_reports.iter().map(|r| r.run).collect();
            if runs != Shard::runs(Some(*shard), plan.runs) {
                return Err(output(
                    folder,
                    format!(
                        "shard {}/{} holds runs {runs:?}, not its share of {} runs",
                        shard.index, shard.count, plan.runs
                    ),
                ));
            }
            reports.extend(shard_reports.iter().map(RunReport::clone_without_failure));
        }
        reports.sort_by_key(|r| r.run);
        prepare_folder(plan, dir, existing)?;
        for (_, folder, shard_reports, ..) in &parts {
            for r in shard_reports {
                for name in
                    [Some(&r.trajectory), r.frames_file.as_ref(), r.discs_file.as_ref()].into_iter().flatten()
                {
                    copy_file(&folder.join(name), &dir.join(name))?;
                }
                // A job that did not finish keeps its runs' checkpoints (those of ended runs).
                let checkpoint = run_file_name(&plan.checkpoint_file, r.run, plan.runs);
                if folder.join(&checkpoint).is_file() {
                    copy_file(&folder.join(&checkpoint), &dir.join(&checkpoint))?;
                }
            }
            let vtk_dir = folder.join(vtk::FOLDER);
            if vtk_dir.is_dir() {
                let target = dir.join(vtk::FOLDER);
                std::fs::create_dir_all(&target)
                    .map_err(|e| output(&target, format!("cannot create: {e}")))?;
                for entry in
                    std::fs::read_dir(&vtk_dir).map_err(|e| output(&vtk_dir, format!("cannot list: {e}")))?
                {
                    let entry = entry.map_err(|e| output(&vtk_dir, format!("cannot list: {e}")))?;
                    let to = target.join(entry.file_name());
                    if to.exists() {
                        return Err(output(&to, "is in two shards".into()));
                    }
                    copy_file(&entry.path(), &to)?;
                }
            }
        }
        let mut summary = Summary::new(plan, &parts[0].4);
        summary.scene = Scene::of(plan, self.world.as_ref());
        summary.conclude(reports);
        summary.wall_time_s = parts.iter().map(|p| p.3).sum();
        write_summary(&dir.join(&plan.summary_file), &summary)?;
        Ok(summary)
    }
}

/// Copies one output file of a shard.
fn copy_file(from: &Path, to: &Path) -> Result<()> {
    std::fs::copy(from, to).map(|_| ()).map_err(|e| ScenarioError::Output {
        path: from.to_path_buf(),
        reason: format!("cannot copy it to {}: {e}", to.display()),
    })
}

impl Summary {
    /// Takes the runs' reports (in run order): the job's status (failed if a run failed, else
    /// interrupted if one was, else finished), its first error and its steps.
    fn conclude(&mut self, reports: Vec<RunReport>) {
        let failed = reports.iter().any(|r| r.status == Status::Failed);
        let was_interrupted = reports.iter().any(|r| r.status == Status::Interrupted);
        self.status = if failed {
            Status::Failed
        } else if was_interrupted {
            Status::Interrupted
        } else {
            Status::Finished
        };
        self.interrupted = was_interrupted;
        self.error = reports.iter().find_map(|r| r.error.clone());
        self.steps = reports.iter().map(|r| r.steps).sum();
        self.run_reports = reports;
    }
}

/// A simulator error while the job is set up.
fn setup(source: SimError) -> ScenarioError {
    ScenarioError::Setup { context: String::new(), source: Box::new(source), hint: String::new() }
}

/// Makes `dir` ready: created if missing (an input error if it cannot be), refused if it holds
/// files unless `existing` says to overwrite, in which case this scenario's output files (of
/// any number of runs) are deleted first.
fn prepare_folder(plan: &Plan, dir: &Path, existing: Existing) -> Result<()> {
    let output = |reason: String| ScenarioError::Output { path: dir.to_path_buf(), reason };
    if dir.exists() && !dir.is_dir() {
        return Err(output("is not a folder".into()));
    }
    std::fs::create_dir_all(dir).map_err(|e| output(format!("cannot create the output folder: {e}")))?;
    let entries: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| output(format!("cannot list the output folder: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    match existing {
        Existing::Refuse => {
            let mut shown: Vec<&str> = entries.iter().map(String::as_str).collect();
            shown.sort_unstable();
            let more =
                if shown.len() > 3 { format!(", … ({} in all)", shown.len()) } else { String::new() };
            shown.truncate(3);
            Err(output(format!(
                "the output folder is not empty ({}{more}); choose an empty or new folder, or overwrite it (bucklebot simulate --overwrite)",
                shown.join(", ")
            )))
        }
        Existing::Overwrite => {
            for name in entries.iter().filter(|name| owned(plan, name)) {
                let path = dir.join(name);
                let removed =
                    if path.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
                removed.map_err(|e| ScenarioError::Output {
                    path: path.clone(),
                    reason: format!("cannot remove the old output file: {e}"),
                })?;
            }
            Ok(())
        }
    }
}

/// Whether `name` is one of the files a job with `plan`'s output names writes, with any number
/// of runs: `trajectory.csv` or `trajectory_run<k>.csv`, likewise frames and discs, the summary
/// and its temporary file, and the `vtk` folder.
fn owned(plan: &Plan, name: &str) -> bool {
    if name == vtk::FOLDER {
        return true;
    }
    let single = Plan { runs: 1, ..plan.clone() };
    if output_files(&single).iter().any(|(n, _)| n == name) {
        return true;
    }
    let files = [&plan.trajectory_file, &plan.frames_file, &plan.discs_file, &plan.checkpoint_file];
    let name = name
        .strip_suffix(".tmp")
        .filter(|_| {
            name.starts_with(
                &plan.checkpoint_file
                    [..plan.checkpoint_file.rfind('.').unwrap_or(plan.checkpoint_file.len())],
            )
        })
        .unwrap_or(name);
    files.iter().any(|file| {
        let (stem, ext) = match file.rfind('.') {
            Some(i) if i > 0 => (&file[..i], &file[i..]),
            _ => (file.as_str(), ""),
        };
        name.strip_prefix(stem)
            .and_then(|rest| rest.strip_prefix("_run"))
            .and_then(|rest| rest.strip_suffix(ext))
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
    })
}

fn write_summary(path: &Path, summary: &Summary) -> Result<()> {
    let text = serde_json::to_string_pretty(summary)?;
    write_atomic(path, &(text + "\n"))
        .map_err(|source| ScenarioError::Write { path: path.to_path_buf(), source })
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

fn trajectory_row(plan: &Plan, state: &State, time_user: f64) -> Vec<String> {
    let ls = plan.units.length_scale();
    let mut row = vec![number(time_user)];
    for pose in &state.poses {
        row.extend([number(pose.position.x * ls), number(pose.position.y * ls), number(pose.angle)]);
    }
    let com = center_of_mass(state);
    row.extend([number(com.x * ls), number(com.y * ls)]);
    match plan.kind {
        Kind::Bucklebot | Kind::Chain => {
            row.extend((0..plan.beams()).map(|k| number(bending_angle(state, k, k + 1))));
        }
        Kind::Single | Kind::Tail => {}
    }
    let v = if plan.body.force > 0.0 { center_velocity(state).norm() / plan.body.force } else { 0.0 };
    row.push(number(v));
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
#[derive(Debug, Serialize, Deserialize)]
pub struct RunReport {
    /// The run's number (its noise streams are (seed, run)).
    pub run: usize,
    /// finished | interrupted | failed.
    pub status: Status,
    /// Steps taken.
    pub steps: usize,
    /// Noisy steps whose Newton solve failed and that were redone as two half steps.
    pub retried_steps: usize,
    /// Newton iterations over all steps.
    pub newton_iterations: usize,
    /// Time of the last trajectory row (or frame) written, in the scenario's unit.
    pub time_reached: f64,
    /// Trajectory rows written.
    pub rows: usize,
    /// Frames written.
    pub frames: usize,
    /// Steps the contact checks rejected and redid smaller (with a `[world]`).
    pub contact_rejections: usize,
    /// Converged steps rejected as far roots (a beam crumpled in one step) and redone smaller.
    pub far_roots: usize,
    /// Steps that failed at every split and that the stepper's last resort, another trust radius
    /// for Newton or friction held, solved (`Stepper::other_path_steps`; with a `[world]`).
    #[serde(default)]
    pub other_path_steps: usize,
    /// Of those, the steps solved with friction held at the predictor's slips
    /// (`Stepper::held_friction_steps`).
    #[serde(default)]
    pub held_friction_steps: usize,
    /// Fraction of the steps that were split (`retried_steps / steps`).
    pub split_fraction: f64,
    /// Median Newton iterations of the accepted solves (NaN, `null` in JSON, for none).
    #[serde(deserialize_with = "nan_for_null")]
    pub median_newton_iterations: f64,
    /// Accepted solves by Newton iterations (entry k: solves that took k iterations).
    pub newton_iteration_counts: Vec<u64>,
    /// For a failed run: the state where the stepper gave up (dimensionless: lengths in ℓ, time
    /// in T_o), to reproduce it; after splits, possibly part way through the step.
    pub last_state: Option<State>,
    /// The trajectory file's name.
    pub trajectory: String,
    /// The frames file's name, if frames are written.
    pub frames_file: Option<String>,
    /// The discs file's name, if discs are written.
    pub discs_file: Option<String>,
    /// Why the run failed.
    pub error: Option<String>,
    /// For a failed run: whether its failure is the input's (exit status 2) rather than the
    /// solver's (1), kept for a resumed job.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_is_input: Option<bool>,
    /// What the error and growth control of the step did (noise-free runs in free space).
    pub control: Option<ControlStats>,
    /// Time (scenario's unit) the run ended at because its centre of mass left `[run]
    /// stop_outside`; `null` if it did not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_outside: Option<f64>,
    /// The failure itself, with its cause.
    #[serde(skip)]
    pub failure: Option<ScenarioError>,
}

impl Summary {
    /// The first failed run's error, if a run failed.
    pub fn failure(&self) -> Option<&ScenarioError> {
        self.run_reports.iter().find_map(|r| r.failure.as_ref())
    }
}

/// Runs number `run` of the plan and writes its files; never panics, reports its failure.
/// With `resume`, the run goes on from that checkpoint (or, if it had ended, keeps its report).
fn run_one(job: &Job, run: usize, resume: Option<RunCheckpoint>) -> RunReport {
    let plan = job.plan;
    if let Some(ended) = resume.as_ref().filter(|c| c.ended) {
        job.control.report(run, 1.0);
        return ended.report.clone_without_failure();
    }
    let has_discs = job.world.is_some_and(|w| !w.env.world().discs.is_empty());
    let frames = !plan.frame_times.is_empty();
    let mut report = RunReport {
        run,
        status: Status::Finished,
        steps: 0,
        retried_steps: 0,
        newton_iterations: 0,
        time_reached: 0.0,
        rows: 0,
        frames: 0,
        contact_rejections: 0,
        far_roots: 0,
        other_path_steps: 0,
        held_friction_steps: 0,
        split_fraction: 0.0,
        median_newton_iterations: f64::NAN,
        newton_iteration_counts: Vec::new(),
        last_state: None,
        trajectory: run_file_name(&plan.trajectory_file, run, plan.runs),
        frames_file: (plan.beams() > 0 && frames).then(|| run_file_name(&plan.frames_file, run, plan.runs)),
        discs_file: (has_discs && frames).then(|| run_file_name(&plan.discs_file, run, plan.runs)),
        error: None,
        error_is_input: None,
        control: None,
        stopped_outside: None,
        failure: None,
    };
    let mut stepper = None;
    let mut cursor = Cursor { next_event: 0, step: plan.dt, next_checkpoint: plan.checkpoint_interval };
    let mut set_up = false;
    let result = execute(job, run, &mut report, &mut stepper, &mut cursor, resume, &mut set_up);
    if let Some(stepper) = &stepper {
        report.take_stats(stepper);
    }
    if let Err(failure) = result {
        let failure = match (failure, plan.units.t_overdamped_s()) {
            // The simulator's messages give times in T_o.
            (ScenarioError::Run { source, .. }, Some(t_o)) => {
                ScenarioError::Run { source, note: format!(" (times in T_o = {} s)", number(t_o)) }
            }
            (other, _) => other,
        };
        report.status = Status::Failed;
        report.error = Some(failure.to_string());
        report.error_is_input = Some(failure.is_input());
        report.failure = Some(failure);
    } else if report.time_reached < plan.duration_user * (1.0 - 1e-12) && report.stopped_outside.is_none() {
        report.status = Status::Interrupted;
    }
    if report.status != Status::Interrupted && set_up {
        // The run ended: a resumed job keeps its report as it is. (A run that could not even be
        // set up keeps the checkpoint it had.)
        if let Some(stepper) = &stepper {
            let _ = job.save_ended(run, &report, stepper, &cursor);
        }
    }
    job.control.report(run, 1.0);
    report
}

impl RunReport {
    fn take_stats(&mut self, stepper: &Stepper) {
        self.contact_rejections = stepper.contact_rejections();
        self.far_roots = stepper.far_roots();
        self.other_path_steps = stepper.other_path_steps();
        self.held_friction_steps = stepper.held_friction_steps();
        self.steps = stepper.steps;
        self.newton_iterations = stepper.stats.iterations;
        self.median_newton_iterations = stepper.median_iterations();
        self.newton_iteration_counts = stepper.iteration_counts().to_vec();
        self.split_fraction =
            if stepper.steps > 0 { stepper.bridged_steps() as f64 / stepper.steps as f64 } else { 0.0 };
    }

    /// The report without its `failure` (kept as `error`, its text): what a checkpoint holds.
    fn clone_without_failure(&self) -> Self {
        Self {
            run: self.run,
            status: self.status,
            steps: self.steps,
            retried_steps: self.retried_steps,
            newton_iterations: self.newton_iterations,
            time_reached: self.time_reached,
            rows: self.rows,
            frames: self.frames,
            contact_rejections: self.contact_rejections,
            far_roots: self.far_roots,
            other_path_steps: self.other_path_steps,
            held_friction_steps: self.held_friction_steps,
            split_fraction: self.split_fraction,
            median_newton_iterations: self.median_newton_iterations,
            newton_iteration_counts: self.newton_iteration_counts.clone(),
            last_state: self.last_state.clone(),
            trajectory: self.trajectory.clone(),
            frames_file: self.frames_file.clone(),
            discs_file: self.discs_file.clone(),
            error: self.error.clone(),
            error_is_input: self.error_is_input,
            control: self.control,
            stopped_outside: self.stopped_outside,
            failure: None,
        }
    }
}

/// Where a run stands in its event list.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct Cursor {
    /// Index of the next event to reach.
    next_event: usize,
    /// The controlled step's size, carried from chunk to chunk.
    step: f64,
    /// Time (T_o) from which the next periodic checkpoint is written.
    next_checkpoint: f64,
}

/// A run's checkpoint file (JSON): everything needed to go on exactly as the run would have.
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct RunCheckpoint {
    /// The crate version that wrote it.
    version: String,
    /// Fingerprint of the plan ([`Plan::fingerprint`]): another scenario's checkpoint is refused.
    plan: String,
    run: usize,
    /// The run ended (finished or failed): `report` is final.
    ended: bool,
    cursor: Cursor,
    /// The state (`None` once the run ended).
    state: Option<State>,
    stepper: StepperCheckpoint,
    report: RunReport,
    /// Bytes of the trajectory, frames and discs files on disk at the checkpoint.
    bytes: [Option<u64>; 3],
}

/// What every run of a job shares.
struct Job<'a> {
    plan: &'a Plan,
    dir: &'a Path,
    control: &'a RunControl<'a>,
    world: Option<&'a Placed>,
    fingerprint: String,
}

impl Job<'_> {
    fn checkpoint_path(&self, run: usize) -> std::path::PathBuf {
        self.dir.join(run_file_name(&self.plan.checkpoint_file, run, self.plan.runs))
    }

    /// Writes run `run`'s checkpoint (atomically: the old one or the new one, never half).
    fn save(&self, checkpoint: &RunCheckpoint) -> Result<()> {
        let path = self.checkpoint_path(checkpoint.run);
        let text = serde_json::to_string(checkpoint)?;
        write_atomic(&path, &text).map_err(|source| ScenarioError::Write { path, source })
    }

    fn save_running(
        &self,
        report: &mut RunReport,
        stepper: &Stepper,
        state: &State,
        cursor: &Cursor,
        writers: &mut Writers,
    ) -> Result<()> {
        let bytes = writers.flush_all()?;
        report.take_stats(stepper);
        report.rows = writers.trajectory.rows;
        let checkpoint = RunCheckpoint {
            version: env!("CARGO_PKG_VERSION").to_string(),
            plan: self.fingerprint.clone(),
            run: report.run,
            ended: false,
            cursor: *cursor,
            state: Some(state.clone()),
            stepper: stepper.checkpoint(),
            report: report.clone_without_failure(),
            bytes,
        };
        self.save(&checkpoint)
    }

    fn save_ended(&self, run: usize, report: &RunReport, stepper: &Stepper, cursor: &Cursor) -> Result<()> {
        let checkpoint = RunCheckpoint {
            version: env!("CARGO_PKG_VERSION").to_string(),
            plan: self.fingerprint.clone(),
            run,
            ended: true,
            cursor: *cursor,
            state: None,
            stepper: stepper.checkpoint(),
            report: report.clone_without_failure(),
            bytes: [None; 3],
        };
        self.save(&checkpoint)
    }
}

/// Advances one run through its events, writing as it goes; whatever happens, what was
/// computed reaches the files.
fn execute(
    job: &Job,
    run: usize,
    report: &mut RunReport,
    stepper_slot: &mut Option<Stepper>,
    cursor: &mut Cursor,
    resume: Option<RunCheckpoint>,
    set_up: &mut bool,
) -> Result<()> {
    let (plan, world) = (job.plan, job.world);
    let stepper = stepper_slot.insert(new_stepper(plan, run, world).map_err(setup)?);
    let (mut state, mut writers) = match resume {
        Some(checkpoint) => {
            stepper.restore(&checkpoint.stepper).map_err(|source| ScenarioError::Output {
                path: job.checkpoint_path(run),
                reason: format!("does not fit the scenario's stepper: {source}"),
            })?;
            let old = checkpoint.report;
            (report.rows, report.frames, report.time_reached) = (old.rows, old.frames, old.time_reached);
            (report.retried_steps, report.control) = (old.retried_steps, old.control);
            *cursor = checkpoint.cursor;
            let state = checkpoint.state.ok_or_else(|| ScenarioError::Output {
                path: job.checkpoint_path(run),
                reason: "holds no state to go on from".into(),
            })?;
            (state, Writers::reopen(plan, job.dir, report, checkpoint.bytes)?)
        }
        None => {
            (initial_state(plan, stepper, world).map_err(setup)?, Writers::create(plan, job.dir, report)?)
        }
    };
    *set_up = true;
    let outcome = advance_through_events(job, run, report, stepper, &mut state, &mut writers, cursor);
    if outcome.is_err() && report.last_state.is_none() {
        report.last_state = Some(state);
    }
    let rows = writers.finish();
    report.rows = match rows {
        Ok(rows) => rows,
        Err(e) => return outcome.and(Err(e)),
    };
    outcome
}

fn advance_through_events(
    job: &Job,
    run: usize,
    report: &mut RunReport,
    stepper: &mut Stepper,
    state: &mut State,
    writers: &mut Writers,
    cursor: &mut Cursor,
) -> Result<()> {
    let plan = job.plan;
    let events = events(plan);
    let first = cursor.next_event.min(events.len());
    let times: Vec<f64> = events[first..].iter().map(|e| e.time).collect();
    let schedule = Schedule::Times {
        times: &times,
        dt: plan.dt,
        chunk: CHUNK_STEPS * plan.dt,
        control: plan.control,
        control_step: cursor.step,
    };
    let mut writer = EventWriter { job, run, report, writers, cursor, events: &events[first..] };
    let driven = drive(stepper, state, &schedule, &mut [&mut writer]).map_err(setup)?;
    match driven.outcome {
        Outcome::Stopped(result) => result,
        Outcome::Finished => Ok(()),
        Outcome::Failed(source) => {
            if plan.noise && plan.control.is_none() {
                report.retried_steps = stepper.bridged_steps();
            }
            Err(ScenarioError::Run { source: Box::new(source), note: String::new() })
        }
    }
}

/// The scenario runner's observer: after each chunk the step statistics, the growth check of
/// noisy free runs, progress, flushing, periodic checkpoints and the stop request; at each event
/// its rows and the `stop_outside` check. It stops the run with `Ok` (stopped or outside) or the
/// error.
struct EventWriter<'a> {
    job: &'a Job<'a>,
    run: usize,
    report: &'a mut RunReport,
    writers: &'a mut Writers,
    cursor: &'a mut Cursor,
    /// The events still to reach (the schedule's times).
    events: &'a [Event],
}

impl EventWriter<'_> {
    /// After a chunk; `Ok(true)` stops the run (a stop was requested; the checkpoint is written).
    fn chunk_done(
        &mut self,
        stepper: &Stepper,
        state: &State,
        control: Option<(ControlStats, f64)>,
    ) -> Result<bool> {
        let plan = self.job.plan;
        match control {
            Some((stats, step)) => {
                self.report.control.get_or_insert_with(ControlStats::default).merge(&stats);
                self.cursor.step = step;
            }
            // Failed noisy steps are split by the stepper into two half steps whose kicks are
            // the Brownian bridge of the whole step's kicks (`Stepper::step`).
            None if plan.noise => self.report.retried_steps = stepper.bridged_steps(),
            None => {}
        }
        if plan.noise && self.job.world.is_none() {
            check_growth(plan, stepper, state)?;
        }
        self.job.control.report(self.run, (state.time / plan.duration).clamp(0.0, 1.0));
        self.writers.maybe_flush()?;
        let periodic = state.time >= self.cursor.next_checkpoint;
        if periodic {
            // The first multiple of the interval after now (no loop: any interval ≥ dt).
            self.cursor.next_checkpoint =
                ((state.time / plan.checkpoint_interval).floor() + 1.0) * plan.checkpoint_interval;
        }
        let stopped = self.job.control.stopped();
        // One checkpoint of this state, whether it is due, asked for by a stop, or both.
        if periodic || stopped {
            self.job.save_running(self.report, stepper, state, self.cursor, self.writers)?;
        }
        Ok(stopped)
    }

    /// At event `i` of [`EventWriter::events`]; `Ok(true)` stops the run (it left `stop_outside`).
    fn event_reached(&mut self, stepper: &Stepper, state: &State, i: usize) -> Result<bool> {
        let plan = self.job.plan;
        let event = &self.events[i];
        if !(state.time.is_finite() && state.poses.iter().all(|p| p.position.x.is_finite())) {
            return Err(ScenarioError::NonFinite { time: state.time });
        }
        self.writers.write(plan, stepper, state, event)?;
        if event.frame.is_some() {
            self.report.frames += 1;
        }
        self.report.time_reached = event.time_user;
        self.cursor.next_event += 1;
        if let Some(b) = &plan.stop_outside {
            let c = center_of_mass(state);
            if event.sample && !(b.min[0] <= c.x && c.x <= b.max[0] && b.min[1] <= c.y && c.y <= b.max[1]) {
                self.report.stopped_outside = Some(event.time_user);
                return Ok(true);
            }
        }
        Ok(false)
    }
}

impl Observer<Result<()>> for EventWriter<'_> {
    fn observe(&mut self, seen: &Sample<'_>) -> ControlFlow<Result<()>> {
        let done = match seen.at {
            None => self.chunk_done(seen.stepper, seen.state, seen.control),
            Some(i) => self.event_reached(seen.stepper, seen.state, i),
        };
        match done {
            Ok(false) => ControlFlow::Continue(()),
            Ok(true) => ControlFlow::Break(Ok(())),
            Err(e) => ControlFlow::Break(Err(e)),
        }
    }
}

/// The open files of one run.
struct Writers {
    trajectory: RowWriter,
    frames: Option<RowWriter>,
    discs: Option<RowWriter>,
    vtk: Option<VtkWriter>,
}

fn write_error(path: &Path) -> impl FnOnce(std::io::Error) -> ScenarioError + '_ {
    move |source| ScenarioError::Write { path: path.to_path_buf(), source }
}

impl Writers {
    fn create(plan: &Plan, dir: &Path, report: &RunReport) -> Result<Self> {
        let (tu, lu) = (plan.units.time_unit(), plan.units.length_unit());
        let open = |name: &str, header: &str| {
            let path = dir.join(name);
            RowWriter::create(&path, header.split(',')).map_err(write_error(&path))
        };
        Ok(Self {
            discs: match &report.discs_file {
                Some(name) => Some(open(name, &format!("frame,time_{tu},disc,x_{lu},y_{lu}"))?),
                None => None,
            },
            trajectory: open(&report.trajectory, &trajectory_header(plan))?,
            frames: match &report.frames_file {
                Some(name) => Some(open(name, &frames_header(plan))?),
                None => None,
            },
            vtk: vtk_writer(plan, dir, report)?,
        })
    }

    /// Opens the files again where a checkpoint left them (`bytes`: trajectory, frames, discs).
    fn reopen(plan: &Plan, dir: &Path, report: &RunReport, bytes: [Option<u64>; 3]) -> Result<Self> {
        let open = |name: &Option<String>, bytes: Option<u64>, rows: usize| -> Result<Option<RowWriter>> {
            match (name, bytes) {
                (Some(name), Some(bytes)) => {
                    let path = dir.join(name);
                    RowWriter::reopen(&path, bytes, rows).map(Some).map_err(|e| ScenarioError::Output {
                        path,
                        reason: format!("cannot go on with it: {e}"),
                    })
                }
                (None, None) => Ok(None),
                _ => Err(ScenarioError::Output {
                    path: dir.to_path_buf(),
                    reason: "the checkpoint's files are not the scenario's".into(),
                }),
            }
        };
        let trajectory = open(&Some(report.trajectory.clone()), bytes[0], report.rows)?;
        Ok(Self {
            trajectory: trajectory.ok_or_else(|| ScenarioError::Output {
                path: dir.join(&report.trajectory),
                reason: "the checkpoint has no length for it".into(),
            })?,
            frames: open(&report.frames_file, bytes[1], 0)?,
            discs: open(&report.discs_file, bytes[2], 0)?,
            vtk: vtk_writer(plan, dir, report)?,
        })
    }

    /// Writes every pending row and returns the files' lengths (trajectory, frames, discs).
    fn flush_all(&mut self) -> Result<[Option<u64>; 3]> {
        let mut flush = |w: &mut RowWriter| w.flush_all().map_err(write_error(w.path()));
        Ok([
            Some(flush(&mut self.trajectory)?),
            self.frames.as_mut().map(&mut flush).transpose()?,
            self.discs.as_mut().map(&mut flush).transpose()?,
        ])
    }

    fn all(&mut self) -> impl Iterator<Item = &mut RowWriter> {
        std::iter::once(&mut self.trajectory).chain(self.frames.as_mut()).chain(self.discs.as_mut())
    }

    fn maybe_flush(&mut self) -> Result<()> {
        self.all().try_for_each(|w| w.maybe_flush().map_err(write_error(w.path())))
    }

    /// Writes what is due at `event`: a trajectory row, a frame of every beam, the discs.
    fn write(&mut self, plan: &Plan, stepper: &Stepper, state: &State, event: &Event) -> Result<()> {
        let ls = plan.units.length_scale();
        let row = |w: &mut RowWriter, fields: &[String]| w.row(fields).map_err(write_error(w.path()));
        if event.sample {
            row(&mut self.trajectory, &trajectory_row(plan, state, event.time_user))?;
        }
        let Some(f) = event.frame else { return Ok(()) };
        let t = number(event.time_user);
        if let Some(w) = self.frames.as_mut() {
            for b in 0..plan.beams() {
                for p in beam_shape(stepper, state, b, plan.frame_points) {
                    let (s, x, y) = (number(p.s * ls), number(p.x * ls), number(p.y * ls));
                    row(w, &[f.to_string(), t.clone(), b.to_string(), s, x, y, number(p.theta)])?;
                }
            }
        }
        if let Some(w) = self.discs.as_mut() {
            for (k, p) in state.discs.iter().enumerate() {
                row(w, &[f.to_string(), t.clone(), k.to_string(), number(p.x * ls), number(p.y * ls)])?;
            }
        }
        if let Some(v) = self.vtk.as_mut() {
            v.write(f, &vtk_frame(plan, stepper, state, event.time_user))?;
        }
        Ok(())
    }

    /// Writes what is pending and closes the files; returns the trajectory's rows.
    fn finish(self) -> Result<usize> {
        if let Some(v) = &self.vtk {
            v.finish()?;
        }
        let path = self.trajectory.path().to_path_buf();
        let rows = self.trajectory.finish().map_err(write_error(&path))?;
        for writer in [self.frames, self.discs].into_iter().flatten() {
            let path = writer.path().to_path_buf();
            writer.finish().map_err(write_error(&path))?;
        }
        Ok(rows)
    }
}

/// The VTK writer of a run with `[output] vtk`, knowing the frames it already wrote (on resume).
fn vtk_writer(plan: &Plan, dir: &Path, report: &RunReport) -> Result<Option<VtkWriter>> {
    if !plan.vtk {
        return Ok(None);
    }
    let written: Vec<(usize, f64)> =
        plan.frame_times_user.iter().copied().enumerate().take(report.frames).collect();
    VtkWriter::new(dir, report.run, &format!("bucklebot run {}", report.run), &written).map(Some)
}

/// One frame for the VTK files, in the output's units.
fn vtk_frame(plan: &Plan, stepper: &Stepper, state: &State, time: f64) -> vtk::Frame {
    let (ls, fs) = (plan.units.length_scale(), plan.units.force_scale());
    let beams = (0..plan.beams())
        .map(|b| {
            let shape = beam_shape(stepper, state, b, plan.frame_points);
            let n = state.beams[b].n * fs;
            vtk::BeamFrame {
                points: shape.iter().map(|p| [p.x * ls, p.y * ls]).collect(),
                theta: shape.iter().map(|p| p.theta).collect(),
                s: shape.iter().map(|p| p.s * ls).collect(),
                n: [n.x, n.y],
            }
        })
        .collect();
    let microbots = state
        .poses
        .iter()
        .zip(&plan.body_params)
        .map(|(p, body)| [p.position.x * ls, p.position.y * ls, p.angle, body.lambda / 6.0 * ls])
        .collect();
    let radii: Vec<f64> = stepper
        .environment()
        .map(|e| e.world().discs.iter().map(|d| d.disc.radius).collect())
        .unwrap_or_default();
    let discs = state
        .discs
        .iter()
        .zip(radii.iter().chain(std::iter::repeat(&0.0)))
        .map(|(p, r)| [p.x * ls, p.y * ls, r * ls])
        .collect();
    vtk::Frame { time, beams, microbots, discs }
}

/// Refuses a noisy run in free space whose fixed step damps the fastest growing mode of the
/// microbots at `state` away (`control::damped_growth`), so that the run would show a stable
/// state that is not: an input error, the input asks for a step the physics does not allow.
fn check_growth(plan: &Plan, stepper: &Stepper, state: &State) -> Result<()> {
    let damped = bucklebot_sim::control::damped_growth(stepper, state, plan.dt)
        .map_err(|source| ScenarioError::Run { source: Box::new(source), note: String::new() })?;
    if let Some(sigma) = damped {
        let ts = plan.units.time_scale();
        let unit = plan.units.time_label();
        return Err(ScenarioError::StepTooLong(format!(
            "[run] dt = {} {unit} is too long: at t = {} {unit} a mode grows at σ = {:.4e} per {unit} and backward Euler damps it away once σ·dt > 2; use dt <= {:.3e} {unit} (σ·dt <= 0.2, docs/STABILITY.md)",
            number(plan.dt * ts),
            number(state.time * ts),
            sigma / ts,
            0.2 / sigma * ts,
        )));
    }
    Ok(())
}

/// summary.json.
#[derive(Debug, Serialize)]
pub struct Summary {
    /// running | finished | interrupted | failed.
    pub status: Status,
    /// Whether a run was stopped before its end.
    pub interrupted: bool,
    /// The first failed run's error.
    pub error: Option<String>,
    /// The scenario's name (its path).
    pub scenario: String,
    /// single | bucklebot | tail | chain.
    pub kind: &'static str,
    /// Number of microbots.
    pub bodies: usize,
    /// Number of beams.
    pub beams: usize,
    /// physical | dimensionless.
    pub units: &'static str,
    /// Unit of every time in the outputs (and of the durations below): s or To (T_o).
    pub time_unit: &'static str,
    /// Unit of every length in the outputs: mm or ell (ℓ).
    pub length_unit: &'static str,
    /// T_o = γℓ³/B (s), physical only.
    pub t_overdamped_s: Option<f64>,
    /// The microbot, dimensionless (time in T_o, length in ℓ).
    pub params: BodyParams,
    /// Each microbot's dimensionless parameters after `[system] force_ratio` and `[[microbot]]`.
    pub microbots: Vec<BodyParams>,
    /// The dimensionless groups of a physical scenario.
    pub groups: Option<Groups>,
    /// The microbot of a physical scenario (SI).
    pub microbot: Option<MicrobotSpec>,
    /// The beam of a physical scenario (SI).
    pub beam: Option<BeamSpec>,
    /// B = E b t³/12 of a physical beam (N m²).
    pub bending_stiffness_nm2: Option<f64>,
    /// Whether the microbots have inertia.
    pub inertial: bool,
    /// Duration, in the scenario's time unit.
    pub duration: f64,
    /// Largest step, in the scenario's time unit.
    pub dt: f64,
    /// Time between trajectory rows, in the scenario's time unit.
    pub sample_interval: f64,
    /// Frame times, in the scenario's time unit.
    pub frame_times: Vec<f64>,
    /// Duration (T_o).
    pub duration_to: f64,
    /// Largest step (T_o).
    pub dt_to: f64,
    /// Time between trajectory rows (T_o).
    pub sample_interval_to: f64,
    /// Whether the microbots are noisy.
    pub noise: bool,
    /// The seed of every run's noise streams (seed, run).
    pub seed: u64,
    /// Number of runs.
    pub runs: usize,
    /// The initial configuration.
    pub initial: Initial,
    /// The stepper's settings.
    pub stepper: StepperConfig,
    /// Threads the runs shared.
    pub threads: usize,
    /// Wall time of the job (s).
    pub wall_time_s: f64,
    /// Steps over all runs.
    pub steps: usize,
    /// The plan's fingerprint ([`Plan::fingerprint`]): `--resume` refuses another scenario's
    /// folder.
    pub fingerprint: String,
    /// What each run did.
    pub run_reports: Vec<RunReport>,
    /// What a viewer draws besides the runs' files (`bucklebot view`).
    pub scene: Scene,
    /// `[index, count]` of a shard's summary (`simulate --shard`): its `run_reports` are its
    /// runs only. Absent for a whole job (or a merged one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<[usize; 2]>,
}

/// The fixed parts of a job's picture, in the output's length unit (summary.json's `scene`):
/// the world's walls, its discs at the start, each microbot's contact capsule and the beam ends
/// clamped to the ground. With the trajectory, frames and discs files it is all `bucklebot view`
/// needs to draw a run.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct Scene {
    /// Wall segments `[x_a, y_a, x_b, y_b]` (zero thickness).
    pub walls: Vec<[f64; 4]>,
    /// Discs at the start `[x, y, radius]`.
    pub discs: Vec<[f64; 3]>,
    /// Each microbot's capsule `[length, width]` (L = λℓ, W = L/3, as the contact model sees it).
    pub microbots: Vec<[f64; 2]>,
    /// Beam ends clamped to the ground `[x, y, angle]` (the tail's clamp).
    pub anchors: Vec<[f64; 3]>,
}

impl Scene {
    /// The scene of `plan` in `world`.
    fn of(plan: &Plan, world: Option<&Placed>) -> Self {
        let l = plan.units.length_scale();
        let system = plan.system();
        let (walls, discs) = match world {
            Some(w) => {
                let world = w.env.world();
                (
                    world.walls.iter().map(|s| [s.a.x * l, s.a.y * l, s.b.x * l, s.b.y * l]).collect(),
                    world
                        .discs
                        .iter()
                        .map(|d| [d.disc.center.x * l, d.disc.center.y * l, d.disc.radius * l])
                        .collect(),
                )
            }
            None => (Vec::new(), Vec::new()),
        };
        let anchors = system
            .beams
            .iter()
            .flat_map(|b| [b.start, b.end])
            .filter_map(|a| match a {
                bucklebot_sim::Anchor::Fixed { position, angle } => {
                    Some([position.x * l, position.y * l, angle])
                }
                bucklebot_sim::Anchor::Body(_) => None,
            })
            .collect();
        let microbots = system.bodies.iter().map(|b| [b.lambda * l, b.lambda / 3.0 * l]).collect();
        Self { walls, discs, microbots, anchors }
    }
}

impl Summary {
    /// The summary written at the start of a job (`running`).
    pub fn new(plan: &Plan, scenario: &str) -> Self {
        let ts = plan.units.time_scale();
        let (groups, microbot, beam, b, inertial) = match &plan.units {
            Units::Dimensionless => (None, None, None, None, plan.body.inertia > 0.0),
            Units::Physical { microbot, beam, bending_stiffness_nm2, groups, inertial } => {
                (Some(*groups), Some(*microbot), Some(*beam), Some(*bending_stiffness_nm2), *inertial)
            }
        };
        Self {
            status: Status::Running,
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
            fingerprint: plan.fingerprint(),
            run_reports: Vec::new(),
            scene: Scene::default(),
            shard: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file::run_file_name;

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
