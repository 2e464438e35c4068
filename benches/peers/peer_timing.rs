//! Timing program for the scipy comparison (`bash benches/peers/steady_vs_scipy.sh`).
//!
//! Prints one JSON object on stdout. For each solver configuration (the default one, and a
//! lighter one, [`LIGHT`], whose accuracy is of the order of scipy's at tol 1e-6), for each single
//! solve of the catalogue (forces [`PEER_FORCES`] at each λ of [`PEER_LAMBDAS`]) and for each
//! 1000-point sweep of [`SWEEP_CASES`]: the median wall time of our solver and its answer (ψ, w).
//! At λ = 0 it adds the exact elliptic answer of `bucklebot_analytic::pinned` (the peer script
//! recomputes every reference itself, with scipy, so that both solvers are judged alike), and
//! the initial tilt our cold start begins from, so that the peer can be given the same guess.
//!
//! Usage: `peer_timing [--batches N]` (default 15 batches; single solves run 200 calls a batch,
//! a sweep one call a batch).

use bucklebot_analytic::{onset, pinned};
use bucklebot_benches::{exact, median_seconds, PEER_FORCES, PEER_LAMBDAS, SWEEP_CASES};
use bucklebot_elastica::{solve_steady, sweep, ElasticaError, SteadyConfig, SteadyProblem};
use serde::Serialize;
use std::f64::consts::PI;
use std::process::ExitCode;

/// A lighter configuration: degree 14, Newton step tolerance 1e-9 (error ≈ 3e-10 at λ = 0), the
/// smallest degree whose error stays below that of scipy at tol 1e-6 (about 1e-9).
const LIGHT: SteadyConfig = SteadyConfig { degree: 14, tol: 1e-9, max_iter: 40 };

/// One single solve.
#[derive(Debug, Serialize)]
struct Solve {
    force: f64,
    lambda: f64,
    /// Median wall time of one cold solve (s).
    median_s: f64,
    psi: f64,
    width: f64,
    iterations: usize,
    /// Exact (ψ, w) at λ = 0 from `bucklebot_analytic::pinned`, `null` otherwise.
    psi_exact: Option<f64>,
    width_exact: Option<f64>,
    /// Onset force f_c(λ) and the tilt our cold start begins from, ψ_pinned(𝓕 π² / f_c).
    critical_force: f64,
    psi_guess: f64,
}

/// One continuation sweep.
#[derive(Debug, Serialize)]
struct Sweep {
    lambda: f64,
    points: usize,
    /// Median wall time of the whole sweep (s).
    median_s: f64,
    /// Newton iterations summed over the sweep.
    iterations: usize,
    critical_force: f64,
    psi_guess_first: f64,
    forces: Vec<f64>,
    psi: Vec<f64>,
    width: Vec<f64>,
}

/// All cases for one configuration.
#[derive(Debug, Serialize)]
struct Config {
    name: &'static str,
    degree: usize,
    tol: f64,
    solves: Vec<Solve>,
    sweeps: Vec<Sweep>,
}

#[derive(Debug, Serialize)]
struct Report {
    solver: &'static str,
    batches: usize,
    configs: Vec<Config>,
}

fn main() -> ExitCode {
    let batches = match parse_batches() {
        Ok(b) => b,
        Err(message) => {
            eprintln!("peer_timing: error: {message}");
            return ExitCode::from(2);
        }
    };
    let report = [("default", SteadyConfig::default()), ("light", LIGHT)]
        .into_iter()
        .map(|(name, config)| measure(name, config, batches))
        .collect::<Result<Vec<_>, _>>()
        .map(|configs| Report {
            solver: "bucklebot-elastica steady (Chebyshev collocation, half beam, dense Newton)",
            batches,
            configs,
        });
    match report.and_then(|r| serde_json::to_string(&r).map_err(|e| e.to_string())) {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("peer_timing: error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn parse_batches() -> Result<usize, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => Ok(15),
        [flag, n] if flag == "--batches" => match n.parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(format!("--batches needs an integer >= 1, got {n:?}")),
        },
        _ => Err("usage: peer_timing [--batches N]".into()),
    }
}

/// f_c(λ) and the cold-start tilt of the solver, ψ_pinned(𝓕 π² / f_c(λ)).
fn guess(force: f64, lambda: f64) -> Result<(f64, f64), String> {
    let fc = onset::critical_force(lambda).map_err(|e| e.to_string())?;
    let psi = pinned::psi_from_force(force * PI * PI / fc, 1).unwrap_or(0.0);
    Ok((fc, psi))
}

fn err(e: ElasticaError) -> String {
    e.to_string()
}

fn measure(name: &'static str, config: SteadyConfig, batches: usize) -> Result<Config, String> {
    let mut solves = Vec::new();
    for &lambda in PEER_LAMBDAS {
        for &force in PEER_FORCES {
            let problem = SteadyProblem::new(force, lambda);
            let state = solve_steady(&problem, &config).map_err(err)?;
            let median_s = median_seconds(batches, 200, || solve_steady(&problem, &config));
            let exact = exact(force, lambda);
            let (critical_force, psi_guess) = guess(force, lambda)?;
            solves.push(Solve {
                force,
                lambda,
                median_s,
                psi: state.psi,
                width: state.width,
                iterations: state.stats.iterations,
                psi_exact: exact.map(|e| e.psi),
                width_exact: exact.map(|e| e.width),
                critical_force,
                psi_guess,
            });
        }
    }
    let mut sweeps = Vec::new();
    for case in SWEEP_CASES {
        let forces = case.forces();
        let states = sweep(case.lambda, &forces, 1, &config).map_err(err)?;
        let median_s = median_seconds(batches, 1, || sweep(case.lambda, &forces, 1, &config));
        let (critical_force, psi_guess_first) = guess(forces[0], case.lambda)?;
        sweeps.push(Sweep {
            lambda: case.lambda,
            points: forces.len(),
            median_s,
            iterations: states.iter().map(|s| s.stats.iterations).sum(),
            critical_force,
            psi_guess_first,
            psi: states.iter().map(|s| s.psi).collect(),
            width: states.iter().map(|s| s.width).collect(),
            forces,
        });
    }
    Ok(Config { name, degree: config.degree, tol: config.tol, solves, sweeps })
}
