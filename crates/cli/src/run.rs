//! The subcommands: validate the input, call the solvers, format the output as text.
//!
//! `steady`, `critical` and `sweep` live here; `release` in [`crate::release`] and `simulate` in
//! [`crate::simulate`].

use crate::args::{Command, CriticalArgs, SteadyArgs, SweepArgs};
use bucklebot_analytic::{onset, AnalyticError};
use bucklebot_elastica::{
    onset_force, solve_steady, sweep, ElasticaError, SteadyConfig, SteadyProblem, SteadyState,
};
use serde::Serialize;
use std::fmt::Write;

/// How a command failed, which fixes the exit status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// Bad input: exit status 2.
    Usage,
    /// A solver (or the output) failed: exit status 1.
    Solver,
    /// Stopped by SIGINT/SIGTERM after writing what it had: exit status 130 (128 + SIGINT).
    Interrupted,
}

impl Failure {
    /// The process exit status.
    pub fn status(self) -> u8 {
        match self {
            Failure::Usage => 2,
            Failure::Solver => 1,
            Failure::Interrupted => 130,
        }
    }
}

/// A failure message (one line) and its kind.
pub type Error = (String, Failure);

/// The largest `--points` accepted by `sweep`.
const MAX_POINTS: i64 = 10_000_000;

/// Runs `command` and returns what to print on stdout.
pub fn run(command: &Command) -> Result<String, Error> {
    match command {
        Command::Steady(args) => steady(args),
        Command::Critical(args) => critical(args),
        Command::Sweep(args) => sweep_csv(args),
        Command::Release(args) => crate::release::release(args),
        Command::Simulate(args) => crate::simulate::simulate(args),
        Command::Merge(args) => crate::simulate::merge(args),
        Command::View(args) => view(args),
        Command::Stability(args) => crate::stability::stability(args),
        Command::TailOnset(args) => crate::stability::tail_onset(args),
    }
}

/// `bucklebot view`: writes the page and prints its path.
fn view(args: &crate::args::ViewArgs) -> Result<String, Error> {
    use bucklebot_scenario::view::{view_folder, ViewOptions};
    if args.max_numbers == 0 {
        return Err(("--max-numbers must be > 0".into(), Failure::Usage));
    }
    let options = ViewOptions { max_numbers: args.max_numbers };
    match view_folder(&args.dir, args.out.as_deref(), &options) {
        Ok(path) => Ok(format!("{}\n", path.display())),
        Err(e) => {
            let kind = if e.is_input() { Failure::Usage } else { Failure::Solver };
            Err((e.to_string(), kind))
        }
    }
}

/// `bucklebot steady` as JSON: the state and the solver's work.
#[derive(Debug, Serialize)]
struct SteadyOutput {
    force: f64,
    lambda: f64,
    mode: usize,
    psi: f64,
    v_over_vf: f64,
    width: f64,
    buckled: bool,
    end_moment: f64,
    axial_force: f64,
    iterations: usize,
    residual: f64,
    /// 1 if Newton stopped at the rounding floor rather than at its tolerance
    /// (`SolverStats::round_off_stops`).
    round_off_stops: usize,
}

impl From<&SteadyState> for SteadyOutput {
    fn from(s: &SteadyState) -> Self {
        Self {
            force: s.force,
            lambda: s.lambda,
            mode: s.mode,
            psi: s.psi,
            v_over_vf: s.v_over_vf,
            width: s.width,
            buckled: s.buckled,
            end_moment: s.end_moment,
            axial_force: s.axial_force,
            iterations: s.stats.iterations,
            residual: s.stats.residual,
            round_off_stops: s.stats.round_off_stops,
        }
    }
}

fn steady(args: &SteadyArgs) -> Result<String, Error> {
    let force = non_negative("force", args.force)?;
    let lambda = non_negative("lambda", args.lambda)?;
    let mode = mode(args.mode)?;
    if let Some(ratio) = args.force_ratio {
        // Exactly 1 keeps today's output (the elastica's steady state).
        if ratio.to_bits() != 1f64.to_bits() {
            return crate::stability::unequal_steady(force, lambda, mode, ratio, args.json);
        }
    }
    let problem = SteadyProblem::new(force, lambda).with_mode(mode);
    let state = solve_steady(&problem, &SteadyConfig::default()).map_err(elastica)?;
    let out = SteadyOutput::from(&state);
    if args.json {
        return json(&out);
    }
    let mut text = String::new();
    let _ = writeln!(text, "force      𝓕 = {}", out.force);
    let _ = writeln!(text, "lambda     λ = {}", out.lambda);
    let _ =
        writeln!(text, "mode         = {}{}", out.mode, if out.buckled { "" } else { " (straight beam)" });
    let _ = writeln!(text, "tilt       ψ = {:.12} rad ({:.6}°)", out.psi, out.psi.to_degrees());
    let _ = writeln!(text, "speed  V/V_f = {:.12}", out.v_over_vf);
    let _ = writeln!(text, "width    w/ℓ = {:.12}", out.width);
    let floor =
        if out.round_off_stops > 0 { ", stopped at its rounding floor above the tolerance" } else { "" };
    let _ = writeln!(text, "Newton: {} iterations, residual {:.1e}{floor}", out.iterations, out.residual);
    Ok(text)
}

/// `bucklebot critical` as JSON.
#[derive(Debug, Serialize)]
struct CriticalOutput {
    lambda: f64,
    mode: usize,
    /// Analytic onset force f_c(λ) of the mode.
    critical_force: f64,
    /// The steady solver's discrete onset force.
    critical_force_discrete: f64,
}

fn critical(args: &CriticalArgs) -> Result<String, Error> {
    let lambda = non_negative("lambda", args.lambda)?;
    let mode = mode(args.mode)?;
    let analytic = onset::critical_force_mode(lambda, mode).map_err(analytic)?;
    let discrete = onset_force(lambda, mode, &SteadyConfig::default()).map_err(elastica)?;
    let out = CriticalOutput { lambda, mode, critical_force: analytic, critical_force_discrete: discrete };
    if args.json {
        return json(&out);
    }
    let mut text = String::new();
    let _ = writeln!(text, "lambda λ = {lambda}, mode {mode}");
    let _ = writeln!(text, "critical force f_c = {analytic:.12} (analytic)");
    let _ = writeln!(text, "critical force f_c = {discrete:.12} (discrete solver)");
    Ok(text)
}

fn sweep_csv(args: &SweepArgs) -> Result<String, Error> {
    let lambda = non_negative("lambda", args.lambda)?;
    let from = positive("from", args.from)?;
    let to = positive("to", args.to)?;
    if !(2..=MAX_POINTS).contains(&args.points) {
        return Err(usage(format!("points must be in 2..={MAX_POINTS} (got {})", args.points)));
    }
    let mode = mode(args.mode)?;
    let forces = log_space(from, to, usize::try_from(args.points).unwrap_or(2));
    let states = sweep(lambda, &forces, mode, &SteadyConfig::default()).map_err(elastica)?;
    let mut text = String::from("force,psi,v_over_vf,width\n");
    for s in &states {
        let _ = writeln!(
            text,
            "{},{},{},{}",
            number(s.force),
            number(s.psi),
            number(s.v_over_vf),
            number(s.width)
        );
    }
    Ok(text)
}

use bucklebot_elastica::continuation::log_space;

pub(crate) use bucklebot_scenario::output::number;

pub(crate) fn json<T: Serialize>(value: &T) -> Result<String, Error> {
    serde_json::to_string(value)
        .map(|s| s + "\n")
        .map_err(|e| (format!("cannot format JSON: {e}"), Failure::Solver))
}

pub(crate) fn usage(message: String) -> Error {
    (message, Failure::Usage)
}

pub(crate) fn non_negative(name: &str, value: f64) -> Result<f64, Error> {
    if !value.is_finite() {
        Err(usage(format!("{name} must be finite (got {value})")))
    } else if value < 0.0 {
        Err(usage(format!("{name} must be >= 0 (got {value})")))
    } else {
        Ok(value)
    }
}

pub(crate) fn positive(name: &str, value: f64) -> Result<f64, Error> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(usage(format!("{name} must be finite and > 0 (got {value})")))
    }
}

pub(crate) fn mode(value: i64) -> Result<usize, Error> {
    match usize::try_from(value) {
        Ok(m) if (1..=1000).contains(&m) => Ok(m),
        _ => Err(usage(format!("mode must be in 1..=1000 (got {value})"))),
    }
}

/// Parameter errors are the user's (status 2); the others are the solver's (status 1).
fn elastica(e: ElasticaError) -> Error {
    let kind = match e {
        ElasticaError::InvalidParameter { .. } => Failure::Usage,
        _ => Failure::Solver,
    };
    (format!("solver failed: {e}"), kind)
}

/// Simulation errors: a parameter out of its domain is the user's (status 2, named without the
/// "solver failed" prefix); a failed step is the solver's (status 1).
pub(crate) fn sim(e: bucklebot_sim::SimError) -> Error {
    use bucklebot_sim::SimError;
    match e {
        SimError::InvalidParameter { .. } => (e.to_string(), Failure::Usage),
        SimError::Elastica(ElasticaError::InvalidParameter { .. }) => (e.to_string(), Failure::Usage),
        SimError::Microbot(_) | SimError::Contact { .. } => (e.to_string(), Failure::Usage),
        _ => (format!("solver failed: {e}"), Failure::Solver),
    }
}

fn analytic(e: AnalyticError) -> Error {
    let kind = match e {
        AnalyticError::InvalidParameter { .. } => Failure::Usage,
        _ => Failure::Solver,
    };
    (format!("onset force: {e}"), kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_space_has_exact_endpoints_and_equal_ratios() {
        let f = log_space(10.0, 1000.0, 5);
        assert_eq!(f.len(), 5);
        assert!((f[0] - 10.0).abs() == 0.0 && (f[4] - 1000.0).abs() == 0.0);
        for w in f.windows(2) {
            assert!((w[1] / w[0] - 10f64.sqrt()).abs() < 1e-12);
        }
    }

    #[test]
    fn numbers_round_trip() {
        for x in [0.0, 1.5, 1e-7, 123456.789, 3e20, -2.5e-9] {
            let parsed: f64 = number(x).parse().unwrap_or(f64::NAN);
            assert!((parsed - x).abs() <= 0.0, "{x} -> {}", number(x));
        }
    }
}
