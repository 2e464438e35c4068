//! Command-line syntax (clap derive) and the one-line rendering of clap's errors.

use clap::error::ErrorKind;
use clap::{Args, Parser, Subcommand};
use std::ffi::OsString;
use std::process::ExitCode;

/// Steady states, onset forces, force sweeps, the release of a bucklebot (two microbots joined
/// by an elastic beam) and scenario simulations. Dimensionless: force 𝓕 = Fℓ²/B, lambda λ = L/ℓ,
/// time in T_o = γℓ³/B unless a physical beam is given.
#[derive(Debug, Parser)]
#[command(name = "bucklebot", version)]
pub struct Cli {
    /// What to compute.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// One steady, translating state: tilt ψ, speed V/V_f = sin ψ, width w.
    Steady(SteadyArgs),
    /// The onset force f_c(λ) (analytic, and the solver's discrete value).
    Critical(CriticalArgs),
    /// CSV `force,psi,v_over_vf,width` over log-spaced forces, solved by continuation.
    Sweep(SweepArgs),
    /// The noise-free release of a bucklebot from a slightly tilted straight beam to its steady
    /// arch (Fig. 2a): final and steady ψ and V/V_f, time to steady state.
    Release(ReleaseArgs),
    /// Runs a scenario file (TOML; see docs/SCENARIOS.md) and writes a trajectory CSV, beam
    /// shapes at frame times and summary.json.
    Simulate(SimulateArgs),
    /// Assembles the shards of one job (`simulate FILE --shard I/N` into each folder) into one
    /// output folder, as the whole job would have written it (docs/CLUSTER.md).
    Merge(MergeArgs),
    /// Linear stability of a steady state of the dynamic model (docs/STABILITY.md): whether it
    /// is stable, its eigenvalues (largest real part first) and its leading mode.
    Stability(StabilityArgs),
    /// Writes one self-contained HTML file (no network) that plays the runs of a `simulate`
    /// output folder: beam, microbots, walls, discs, the trace; play, scrub, zoom, pan.
    View(ViewArgs),
    /// The onset of the single tail's beating (a Hopf bifurcation) from the eigenvalues of the
    /// straight tail: critical force and beating frequency.
    TailOnset(TailOnsetArgs),
}

/// Which beam the linear stability sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BeamArg {
    /// The paper's quasi-static beam (the limit of zero beam drag).
    QuasiStatic,
    /// The stepper's beam drag η (its regularisation of snap-through).
    Drag,
}

/// Arguments of `bucklebot stability`.
#[derive(Debug, Args)]
pub struct StabilityArgs {
    /// Elasto-active number 𝓕 = Fℓ²/B of microbot 0 (> 0).
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub force: f64,
    /// Microbot-to-beam length ratio λ = L/ℓ (>= 0).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda: f64,
    /// Mode of the symmetric family (1: single arch) the steady state is taken from.
    #[arg(long, value_name = "K", default_value_t = 1, allow_negative_numbers = true)]
    pub mode: i64,
    /// Force of microbot 1 over microbot 0's (> 0); unequal microbots turn.
    #[arg(long, value_name = "R", default_value_t = 1.0, allow_negative_numbers = true)]
    pub force_ratio: f64,
    /// The beam model of the linearisation.
    #[arg(long, value_enum, default_value_t = BeamArg::QuasiStatic)]
    pub beam: BeamArg,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `bucklebot tail-onset`.
#[derive(Debug, Args)]
pub struct TailOnsetArgs {
    /// Microbot-to-beam length ratio λ = L/ℓ (> 0).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `bucklebot steady`.
#[derive(Debug, Args)]
pub struct SteadyArgs {
    /// Elasto-active number 𝓕 = Fℓ²/B (>= 0).
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub force: f64,
    /// Microbot-to-beam length ratio λ = L/ℓ (>= 0).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda: f64,
    /// Mode of the symmetric family (1: single arch).
    #[arg(long, value_name = "K", default_value_t = 1, allow_negative_numbers = true)]
    pub mode: i64,
    /// Force of microbot 1 over microbot 0's (> 0). Unequal microbots do not translate but turn
    /// rigidly: the output then adds `omega` and `radius` (from the stepper's discretisation).
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub force_ratio: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `bucklebot critical`.
#[derive(Debug, Args)]
pub struct CriticalArgs {
    /// Microbot-to-beam length ratio λ = L/ℓ (>= 0).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda: f64,
    /// Mode of the symmetric family (1: single arch).
    #[arg(long, value_name = "K", default_value_t = 1, allow_negative_numbers = true)]
    pub mode: i64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `bucklebot sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Microbot-to-beam length ratio λ = L/ℓ (>= 0).
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda: f64,
    /// First force 𝓕 (> 0).
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub from: f64,
    /// Last force 𝓕 (> 0).
    #[arg(long, value_name = "B", allow_negative_numbers = true)]
    pub to: f64,
    /// Number of log-spaced forces (>= 2).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub points: i64,
    /// Mode of the symmetric family (1: single arch).
    #[arg(long, value_name = "K", default_value_t = 1, allow_negative_numbers = true)]
    pub mode: i64,
}

/// Arguments of `bucklebot release`.
#[derive(Debug, Args)]
pub struct ReleaseArgs {
    /// Elasto-active number 𝓕 = Fℓ²/B (> 0). Optional with a physical beam, which fixes 𝓕 for
    /// the paper's microbot; if given too, it must agree with it within 1 %.
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub force: Option<f64>,
    /// Microbot-to-beam length ratio λ = L/ℓ (>= 0). Optional with a physical beam (λ = 45 mm/ℓ);
    /// if given too, it must agree within 1 %.
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda: Option<f64>,
    /// Initial tilt of each microbot from the straight beam, rad (|tilt| < 0.5).
    #[arg(long, value_name = "A", default_value_t = 0.02, allow_negative_numbers = true)]
    pub tilt: f64,
    /// Duration in units of ℓ/V_f = T_o/𝓕 (the time a free microbot takes to travel one beam
    /// length).
    #[arg(long, value_name = "D", default_value_t = 60.0, allow_negative_numbers = true)]
    pub duration: f64,
    /// Largest time step in units of ℓ/V_f.
    #[arg(long, value_name = "DT", default_value_t = 0.02, allow_negative_numbers = true)]
    pub dt: f64,
    /// Physical beam: polyester shim thickness t in mm (E = 2 GPa, width 10 mm), with the paper's
    /// microbot (Hexbug Nano). Needs --beam-length-mm.
    #[arg(long, value_name = "T", requires = "beam_length_mm", allow_negative_numbers = true)]
    pub beam_thickness_mm: Option<f64>,
    /// Physical beam: length ℓ in mm. Needs --beam-thickness-mm.
    #[arg(long, value_name = "ELL", requires = "beam_thickness_mm", allow_negative_numbers = true)]
    pub beam_length_mm: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `bucklebot simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The scenario file (TOML).
    #[arg(value_name = "FILE.toml")]
    pub file: std::path::PathBuf,
    /// Output directory (created if missing; refused if it holds files, unless --overwrite).
    /// Default: out/<name of the scenario file without .toml>.
    #[arg(long, value_name = "DIR")]
    pub out: Option<std::path::PathBuf>,
    /// Use a non-empty output directory: the files an earlier run of this scenario's output
    /// names wrote there (any number of runs) are deleted first; other files stay.
    #[arg(long, conflicts_with = "resume")]
    pub overwrite: bool,
    /// Go on with the interrupted (or killed) job in DIR, from each run's last checkpoint: the
    /// finished files equal an uninterrupted run's. Give the same scenario, --duration and --seed.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub resume: Option<std::path::PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Also write every frame as VTK PolyData for ParaView (`DIR/vtk/run<k>_<frame>.vtp` and a
    /// `run<k>.pvd` time series), as `[output] vtk = true` does.
    #[arg(long)]
    pub vtk: bool,
    /// Override `[run] duration` (same unit as the file: s when physical, T_o when dimensionless).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Override `[run] seed`.
    #[arg(long, value_name = "SEED")]
    pub seed: Option<u64>,
    /// Seconds of wall time between progress lines.
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0, allow_negative_numbers = true)]
    pub progress_interval: f64,
    /// Only the I-th of N disjoint parts of the runs (runs k with k % N == I; 0 <= I < N), for a
    /// job array; `bucklebot merge` assembles the N folders. Seeds follow the run number, so the
    /// merge equals the whole job. A resumed shard keeps its shard.
    #[arg(long, value_name = "I/N", value_parser = bucklebot_scenario::Shard::parse, conflicts_with = "resume")]
    pub shard: Option<bucklebot_scenario::Shard>,
}

/// Arguments of `bucklebot merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The scenario file the shards ran (TOML), with the same --duration and --seed.
    #[arg(value_name = "FILE.toml")]
    pub file: std::path::PathBuf,
    /// The shards' output folders, any order, each shard exactly once.
    #[arg(value_name = "SHARD_DIR", required = true)]
    pub shards: Vec<std::path::PathBuf>,
    /// Output directory (created if missing; refused if it holds files, unless --overwrite).
    #[arg(long, value_name = "DIR")]
    pub out: std::path::PathBuf,
    /// Use a non-empty output directory (this scenario's old output files are deleted first).
    #[arg(long)]
    pub overwrite: bool,
    /// Override `[run] duration`, as given to the shards.
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Override `[run] seed`, as given to the shards.
    #[arg(long, value_name = "SEED")]
    pub seed: Option<u64>,
    /// The shards were run with --vtk.
    #[arg(long)]
    pub vtk: bool,
}

/// Arguments of `bucklebot view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// An output folder of `bucklebot simulate` (holds summary.json: the page plays its runs), or
    /// a figure's folder of `cargo xtask reproduce` (holds meta.json: the page shows its plots,
    /// its comparison with the paper and its data files).
    #[arg(value_name = "DIR")]
    pub dir: std::path::PathBuf,
    /// The HTML file to write (default: DIR/view.html).
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
    /// Largest count of numbers put in the page (longer runs are thinned uniformly in time).
    #[arg(long, value_name = "N", default_value_t = 600_000)]
    pub max_numbers: usize,
}

/// Why parsing did not give a command.
#[derive(Debug)]
pub enum Parsed {
    /// `--help` or `--version` was printed: exit with this status.
    Exit(ExitCode),
    /// A usage error, already rendered as one line (without the `error: ` prefix).
    Usage(String),
}

/// Parses the process arguments; clap's usage errors come back as one line.
pub fn parse<I, T>(args: I) -> Result<Command, Parsed>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    match Cli::try_parse_from(args) {
        Ok(cli) => Ok(cli.command),
        Err(err) => match err.kind() {
            ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                // Help and version go to stdout with status 0.
                let code = if err.print().is_ok() { ExitCode::SUCCESS } else { ExitCode::FAILURE };
                Err(Parsed::Exit(code))
            }
            ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand | ErrorKind::MissingSubcommand => {
                Err(Parsed::Usage(
                    "a subcommand is required: steady, critical, sweep, release, simulate, view, stability or tail-onset (see bucklebot --help)".into(),
                ))
            }
            _ => Err(Parsed::Usage(one_line(&err.to_string()))),
        },
    }
}

/// Clap's first paragraph (the error itself, without the tips and usage that follow a blank
/// line) joined into one line, without its `error: ` prefix.
fn one_line(message: &str) -> String {
    let paragraph: Vec<&str> =
        message.lines().map(str::trim).skip_while(|l| l.is_empty()).take_while(|l| !l.is_empty()).collect();
    let line = paragraph.join(" ");
    let line = line.strip_prefix("error:").map(str::trim).unwrap_or(&line);
    if line.is_empty() {
        "invalid arguments (see bucklebot --help)".to_string()
    } else {
        format!("{line} (see bucklebot --help)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn negative_numbers_are_values() {
        let parsed = parse(["bucklebot", "steady", "--force", "-1", "--lambda", "0"]);
        assert!(matches!(parsed, Ok(Command::Steady(SteadyArgs { force, .. })) if force < 0.0));
    }

    #[test]
    fn usage_errors_are_one_line() {
        match parse(["bucklebot", "steady", "--force", "1", "--lambda", "0", "--bogus"]) {
            Err(Parsed::Usage(line)) => {
                assert!(!line.contains('\n') && line.contains("--bogus"), "{line}");
                assert!(!line.starts_with("error"), "{line}");
            }
            other => panic!("expected a usage error, got {other:?}"),
        }
    }
}
