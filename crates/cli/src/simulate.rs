//! `bucklebot simulate FILE.toml`: loads the scenario with [`bucklebot_scenario::Scenario`],
//! runs it into the output folder and prints where the files went. The files, their columns
//! and summary.json are the scenario crate's (docs/SCENARIOS.md).
//!
//! SIGINT or SIGTERM, however many times it comes, stops every run at its next check (every
//! 16 steps of `dt`); what was computed is written with a checkpoint per run, summary.json says
//! `"interrupted"` with each run's time reached, and the exit status is 130. `--resume DIR`
//! goes on from the checkpoints.

use crate::args::{MergeArgs, SimulateArgs};
use crate::run::{usage, Error, Failure};
use bucklebot_scenario::output::number;
use bucklebot_scenario::{Existing, Overrides, RunControl, Scenario, ScenarioError, Status, Summary};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Once;
use std::time::{Duration, Instant};

/// Set by the SIGINT/SIGTERM handler; every run polls it.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

/// Installs the handler once. Every signal only asks the runs to stop at their next check, so
/// that a second signal (`timeout` sends two) still leaves a complete summary.json.
fn install_interrupt_handler() {
    HANDLER.call_once(|| {
        // Without a handler (another one is installed) the default action applies: the files are
        // then still valid up to their last block.
        let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    });
}

/// A scenario error as the CLI reports it: the user's input is status 2, the rest 1.
pub(crate) fn scenario_error(e: &ScenarioError) -> Error {
    let kind = if e.is_input() { Failure::Usage } else { Failure::Solver };
    (e.to_string(), kind)
}

/// Runs `bucklebot simulate`.
pub fn simulate(args: &SimulateArgs) -> Result<String, Error> {
    let started = Instant::now();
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
    let overrides = Overrides { duration: args.duration, seed: args.seed, vtk: args.vtk };
    let scenario = Scenario::from_path_with(&args.file, overrides).map_err(|e| scenario_error(&e))?;
    let plan = scenario.plan();
    let out_dir = match (&args.out, &args.resume) {
        (Some(dir), _) | (None, Some(dir)) => dir.clone(),
        (None, None) => {
            let stem = args.file.file_stem().map(|s| s.to_string_lossy().into_owned());
            PathBuf::from("out").join(stem.unwrap_or_else(|| "scenario".into()))
        }
    };
    install_interrupt_handler();
    // Progress of the runs of this job (of its shard: the others stay at 0 and are not counted).
    let progress: Vec<AtomicU64> = (0..plan.runs).map(|_| AtomicU64::new(0)).collect();
    let mine = match args.shard {
        Some(s) => (0..plan.runs).filter(|&k| s.has(k)).count(),
        None => plan.runs,
    };
    let report = |run: usize, fraction: f64| progress[run].store(fraction.to_bits(), Ordering::Relaxed);
    let control = RunControl {
        stop: Some(&INTERRUPTED),
        progress: Some(&report),
        existing: if args.overwrite { Existing::Overwrite } else { Existing::Refuse },
        shard: args.shard,
    };
    let done = AtomicBool::new(false);
    let summary = std::thread::scope(|scope| {
        if !args.quiet {
            let every = Duration::from_secs_f64(args.progress_interval);
            let (progress, done, scenario) = (&progress, &done, &scenario);
            scope.spawn(move || report_progress(scenario, progress, mine, done, started, every));
        }
        let summary = match args.resume {
            Some(_) => scenario.resume(&out_dir, &control),
            None => scenario.run(&out_dir, &control),
        };
        done.store(true, Ordering::SeqCst);
        summary
    })
    .map_err(|e| scenario_error(&e))?;

    if summary.status == Status::Failed {
        // A run that failed before a resume keeps its error's text only (kind: the solver's).
        let (message, kind) = match summary.failure() {
            Some(failure) => scenario_error(failure),
            None => {
                let input =
                    summary.run_reports.iter().find(|r| r.error.is_some()).and_then(|r| r.error_is_input);
                let kind = if input == Some(true) { Failure::Usage } else { Failure::Solver };
                (summary.error.clone().unwrap_or_default(), kind)
            }
        };
        return Err((format!("{message} (files kept in {})", out_dir.display()), kind));
    }
    if summary.status == Status::Interrupted {
        return Err((interrupted_text(&scenario, &summary, &out_dir, args), Failure::Interrupted));
    }
    Ok(stdout_text(&scenario, &summary, &out_dir))
}

/// Where each run stopped, and the command that goes on from there.
fn interrupted_text(scenario: &Scenario, summary: &Summary, dir: &Path, args: &SimulateArgs) -> String {
    let plan = scenario.plan();
    let times: Vec<String> = summary.run_reports.iter().map(|r| number(r.time_reached)).collect();
    let reached = if times.len() == 1 {
        format!("at t = {} {}", times[0], plan.units.time_label())
    } else {
        format!("with runs 0..{} at t = {} {}", times.len() - 1, times.join(", "), plan.units.time_label())
    };
    let mut again = format!("bucklebot simulate {} --resume {}", args.file.display(), dir.display());
    if let Some(d) = args.duration {
        again.push_str(&format!(" --duration {d}"));
    }
    if let Some(seed) = args.seed {
        again.push_str(&format!(" --seed {seed}"));
    }
    format!(
        "interrupted {reached}; files in {} are valid up to there ({} says \"interrupted\": true); go on with: {again}",
        dir.display(),
        plan.summary_file
    )
}

/// Prints a progress line every `every` until `done`.
fn report_progress(
    scenario: &Scenario,
    progress: &[AtomicU64],
    runs: usize,
    done: &AtomicBool,
    started: Instant,
    every: Duration,
) {
    let plan = scenario.plan();
    let mut next = started + every;
    while !done.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(50).min(every));
        if Instant::now() < next || done.load(Ordering::SeqCst) {
            continue;
        }
        next += every;
        let total: f64 = progress.iter().map(|p| f64::from_bits(p.load(Ordering::Relaxed))).sum::<f64>()
            / runs.max(1) as f64;
        let elapsed = started.elapsed().as_secs_f64();
        let eta = if total > 0.0 { format!("{:.1} s", elapsed * (1.0 - total) / total) } else { "?".into() };
        let at = if runs == 1 {
            let short = |x: f64| format!("{:.4}", x).trim_end_matches('0').trim_end_matches('.').to_string();
            format!(
                " (t = {} of {} {})",
                short(total * plan.duration_user),
                short(plan.duration_user),
                plan.units.time_label()
            )
        } else {
            format!(" ({runs} runs)")
        };
        eprintln!("bucklebot: simulate: {:.1} % done{at}, elapsed {elapsed:.1} s, ETA {eta}", 100.0 * total);
    }
}

fn stdout_text(scenario: &Scenario, summary: &Summary, dir: &Path) -> String {
    let plan = scenario.plan();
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

/// Runs `bucklebot merge`: the shards of one job into one folder.
pub fn merge(args: &MergeArgs) -> Result<String, Error> {
    let overrides = Overrides { duration: args.duration, seed: args.seed, vtk: args.vtk };
    let scenario = Scenario::from_path_with(&args.file, overrides).map_err(|e| scenario_error(&e))?;
    let existing = if args.overwrite { Existing::Overwrite } else { Existing::Refuse };
    let summary = scenario.merge(&args.shards, &args.out, existing).map_err(|e| scenario_error(&e))?;
    let text = stdout_text(&scenario, &summary, &args.out);
    if summary.status == Status::Failed {
        let message = summary.error.clone().unwrap_or_default();
        return Err((
            format!("merged; a run had failed: {message} (files in {})", args.out.display()),
            Failure::Solver,
        ));
    }
    Ok(format!("merged {} shards\n{text}", args.shards.len()))
}
