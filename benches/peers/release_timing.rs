//! Timing program for the PyElastica comparison (`bash benches/peers/release_vs_pyelastica.sh`).
//!
//! Runs the noise-free release of a bucklebot (Fig. 2a, `bucklebot_sim::release`) from the
//! model's release state for a fixed duration and prints one JSON object on stdout: for each
//! configuration (the default one and lighter ones), the median wall time of the whole release
//! run, the ψ and width w it ends on, and the exact steady state (`solve_steady`, round-off
//! accurate) that both solvers are judged against.
//!
//! Usage: `release_timing [--force F] [--lambda L] [--duration D] [--batches N]` (defaults 40,
//! 0.3, 6 ℓ/V_f, 9 batches of one run).

use bucklebot_benches::median_seconds;
use bucklebot_elastica::{solve_steady, SteadyConfig, SteadyProblem};
use bucklebot_sim::control::StepControl;
use bucklebot_sim::release::{release, ReleaseOptions, ReleaseRun};
use bucklebot_sim::stepper::StepperConfig;
use bucklebot_sim::{BodyParams, System};
use serde::Serialize;
use std::process::ExitCode;

/// One configuration of ours.
#[derive(Debug, Serialize)]
struct Config {
    name: &'static str,
    degree: usize,
    /// Largest step (ℓ/V_f).
    dt: f64,
    /// Local error tolerance of the step control.
    control_tol: f64,
    steps: usize,
    median_s: f64,
    psi: f64,
    width: f64,
    /// Time (ℓ/V_f) after which |ψ − ψ_ss| ≤ settle ψ_ss.
    time_to_steady: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Report {
    solver: &'static str,
    force: f64,
    lambda: f64,
    /// Duration of every run (ℓ/V_f).
    duration: f64,
    settle: f64,
    batches: usize,
    psi_steady: f64,
    width_steady: f64,
    configs: Vec<Config>,
}

struct Args {
    force: f64,
    lambda: f64,
    duration: f64,
    batches: usize,
}

fn parse() -> Result<Args, String> {
    let mut args = Args { force: 40.0, lambda: 0.3, duration: 6.0, batches: 9 };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let number = |v: &str| v.parse::<f64>().map_err(|_| format!("{flag} needs a number, got {v:?}"));
        match flag.as_str() {
            "--force" => args.force = number(&value)?,
            "--lambda" => args.lambda = number(&value)?,
            "--duration" => args.duration = number(&value)?,
            "--batches" => {
                args.batches = value
                    .parse::<usize>()
                    .ok()
                    .filter(|n| *n >= 1)
                    .ok_or_else(|| format!("--batches needs an integer >= 1, got {value:?}"))?
            }
            _ => {
                return Err(
                    "usage: release_timing [--force F] [--lambda L] [--duration D] [--batches N]".into()
                )
            }
        }
    }
    Ok(args)
}

/// The width of the structure at the end of a run: the chord between the collars (ℓ).
fn width(run: &ReleaseRun, lambda: f64) -> f64 {
    let system = System::bucklebot(BodyParams::new(run.force, lambda));
    (system.collar(1, &run.state.poses[1]) - system.collar(0, &run.state.poses[0])).norm()
}

fn main() -> ExitCode {
    match run() {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("release_timing: error: {message}");
            ExitCode::from(2)
        }
    }
}

fn run() -> Result<String, String> {
    let args = parse()?;
    let steady = solve_steady(&SteadyProblem::new(args.force, args.lambda), &SteadyConfig::default())
        .map_err(|e| e.to_string())?;
    // The default release, and lighter ones: a coarser beam and a looser step control.
    let cases: [(&'static str, usize, f64); 3] =
        [("default", 14, 1e-4), ("light", 10, 1e-3), ("lighter", 8, 1e-2)];
    let mut configs = Vec::new();
    for (name, degree, tol) in cases {
        let options = ReleaseOptions {
            duration: args.duration,
            stepper: StepperConfig { degree, ..StepperConfig::default() },
            control: Some(StepControl { tol, ..StepControl::default() }),
            ..ReleaseOptions::default()
        };
        let run = release(args.force, args.lambda, &options).map_err(|e| e.to_string())?;
        let median_s = median_seconds(args.batches, 1, || release(args.force, args.lambda, &options));
        configs.push(Config {
            name,
            degree,
            dt: options.dt,
            control_tol: tol,
            steps: run.steps,
            median_s,
            psi: run.psi,
            width: width(&run, args.lambda),
            time_to_steady: run.time_to_steady.map(|t| t * args.force),
        });
    }
    let report = Report {
        solver: "bucklebot-sim release (backward Euler, Chebyshev beam, error- and growth-controlled step)",
        force: args.force,
        lambda: args.lambda,
        duration: args.duration,
        settle: ReleaseOptions::default().settle,
        batches: args.batches,
        psi_steady: steady.psi,
        width_steady: steady.width,
        configs,
    };
    serde_json::to_string(&report).map_err(|e| e.to_string())
}
