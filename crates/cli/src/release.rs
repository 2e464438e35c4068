//! `bucklebot release`: the noise-free release of a bucklebot from a slightly tilted straight
//! beam (Fig. 2a), through `bucklebot_sim::release::release`.
//!
//! Dimensionless by default (𝓕, λ given). With a physical beam (`--beam-thickness-mm`,
//! `--beam-length-mm`: a polyester shim of the project's width, see `bucklebot_elastica::beam`)
//! and the paper's microbot ([`MicrobotSpec::paper`]) the groups 𝓕 = Fℓ²/B, λ = L/ℓ and the time
//! unit T_o = γℓ³/B follow from the beam; `--force`/`--lambda` may then be left out, and when
//! given must agree with the beam's within [`AGREEMENT`].

use crate::args::ReleaseArgs;
use crate::run::{json, non_negative, positive, sim, usage, Error, Failure};
use bucklebot_elastica::BeamSpec;
use bucklebot_microbot::{Groups, MicrobotSpec};
use bucklebot_sim::release::{release as run_release, ReleaseOptions};
use serde::Serialize;
use std::fmt::Write;

/// Largest relative disagreement between a given --force/--lambda and the physical beam's.
pub const AGREEMENT: f64 = 0.01;

/// The physical beam of a release, and what it implies.
#[derive(Debug, Serialize)]
struct PhysicalOutput {
    /// Beam thickness t (mm).
    beam_thickness_mm: f64,
    /// Beam length ℓ (mm).
    beam_length_mm: f64,
    /// Beam width b (mm).
    beam_width_mm: f64,
    /// Young's modulus E (Pa).
    youngs_modulus_pa: f64,
    /// Bending stiffness B = E b t³/12 (N·m²).
    bending_stiffness_nm2: f64,
    /// The groups of the paper's microbot on that beam.
    groups: Groups,
}

/// `bucklebot release --json`.
#[derive(Debug, Serialize)]
struct ReleaseOutput {
    force: f64,
    lambda: f64,
    tilt: f64,
    /// Duration and largest step in ℓ/V_f = T_o/𝓕.
    duration: f64,
    dt: f64,
    /// ψ and V/V_f at the end of the run.
    psi: f64,
    v_over_vf: f64,
    psi_steady: f64,
    v_over_vf_steady: f64,
    /// Whether ψ settled within 1 % of ψ_steady (sim's criterion) before the end of the run.
    settled: bool,
    /// Time to steady state in T_o (null if not settled).
    time_to_steady: Option<f64>,
    /// The same in ℓ/V_f (T_o·𝓕).
    time_to_steady_l_over_vf: Option<f64>,
    /// The same in seconds (physical beam only).
    time_to_steady_s: Option<f64>,
    /// T_o = γℓ³/B in seconds (physical beam only).
    t_overdamped_s: Option<f64>,
    steps: usize,
    physical: Option<PhysicalOutput>,
}

/// Runs `bucklebot release`.
pub fn release(args: &ReleaseArgs) -> Result<String, Error> {
    let physical = match (args.beam_thickness_mm, args.beam_length_mm) {
        (Some(t), Some(l)) => Some(physical_beam(t, l)?),
        (None, None) => None,
        _ => return Err(usage("--beam-thickness-mm and --beam-length-mm go together".into())),
    };
    let (force, lambda) = match &physical {
        Some(p) => {
            (agree("force", args.force, p.groups.force)?, agree("lambda", args.lambda, p.groups.lambda)?)
        }
        None => {
            let force = args.force.ok_or_else(|| {
                usage(
                    "--force is required without a physical beam (--beam-thickness-mm, --beam-length-mm)"
                        .into(),
                )
            })?;
            let lambda = args.lambda.ok_or_else(|| {
                usage(
                    "--lambda is required without a physical beam (--beam-thickness-mm, --beam-length-mm)"
                        .into(),
                )
            })?;
            (positive("force", force)?, non_negative("lambda", lambda)?)
        }
    };
    let duration = positive("duration", args.duration)?;
    let dt = positive("dt", args.dt)?;
    if !args.tilt.is_finite() {
        return Err(usage(format!("tilt must be finite (got {})", args.tilt)));
    }
    if duration / dt > 1e8 {
        return Err(usage(format!("duration/dt = {:e} steps is too many (at most 1e8)", duration / dt)));
    }
    let options = ReleaseOptions { tilt: args.tilt, duration, dt, ..ReleaseOptions::default() };
    let run = run_release(force, lambda, &options).map_err(sim)?;
    let t_o = physical.as_ref().map(|p| p.groups.t_overdamped_s);
    let out = ReleaseOutput {
        force,
        lambda,
        tilt: args.tilt,
        duration,
        dt,
        psi: run.psi,
        v_over_vf: run.v_over_vf,
        psi_steady: run.psi_steady,
        v_over_vf_steady: run.v_over_vf_steady,
        settled: run.time_to_steady.is_some(),
        time_to_steady: run.time_to_steady,
        time_to_steady_l_over_vf: run.time_to_steady.map(|t| t * force),
        time_to_steady_s: run.time_to_steady.zip(t_o).map(|(t, s)| t * s),
        t_overdamped_s: t_o,
        steps: run.steps,
        physical,
    };
    if !(out.psi.is_finite() && out.v_over_vf.is_finite()) {
        return Err(("the release run returned a non-finite state".into(), Failure::Solver));
    }
    if args.json {
        return json(&out);
    }
    Ok(text(&out))
}

fn text(out: &ReleaseOutput) -> String {
    let mut text = String::new();
    if let Some(p) = &out.physical {
        let _ = writeln!(
            text,
            "beam         t = {} mm, ℓ = {} mm, b = {} mm, E = {:e} Pa: B = {:.6e} N·m²",
            p.beam_thickness_mm,
            p.beam_length_mm,
            p.beam_width_mm,
            p.youngs_modulus_pa,
            p.bending_stiffness_nm2
        );
        let _ = writeln!(
            text,
            "microbot     paper (Hexbug Nano): ζ = {:.4}, T_o = γℓ³/B = {:.6} s",
            p.groups.zeta, p.groups.t_overdamped_s
        );
    }
    let _ = writeln!(text, "force      𝓕 = {}", out.force);
    let _ = writeln!(text, "lambda     λ = {}", out.lambda);
    let _ = writeln!(
        text,
        "run          = {} ℓ/V_f from tilt {} rad, {} steps",
        out.duration, out.tilt, out.steps
    );
    let _ = writeln!(text, "tilt       ψ = {:.9} rad (steady {:.9})", out.psi, out.psi_steady);
    let _ = writeln!(text, "speed  V/V_f = {:.9} (steady {:.9})", out.v_over_vf, out.v_over_vf_steady);
    match (out.time_to_steady, out.time_to_steady_s) {
        (Some(t), Some(s)) => {
            let _ = writeln!(text, "time to steady = {t:.6} T_o = {s:.6} s");
        }
        (Some(t), None) => {
            let _ = writeln!(text, "time to steady = {t:.6} T_o = {:.6} ℓ/V_f", t * out.force);
        }
        _ => {
            let _ = writeln!(text, "time to steady: not settled within the run (try a longer --duration)");
        }
    }
    text
}

/// The paper's microbot on a polyester beam of thickness `t_mm` and length `l_mm`.
fn physical_beam(t_mm: f64, l_mm: f64) -> Result<PhysicalOutput, Error> {
    let t_mm = positive("beam-thickness-mm", t_mm)?;
    let l_mm = positive("beam-length-mm", l_mm)?;
    let beam =
        BeamSpec::polyester(t_mm * 1e-3, l_mm * 1e-3).map_err(|e| usage(format!("invalid beam: {e}")))?;
    let b = beam.bending_stiffness();
    let groups =
        MicrobotSpec::paper().groups(beam.length_m, b).map_err(|e| usage(format!("invalid beam: {e}")))?;
    Ok(PhysicalOutput {
        beam_thickness_mm: t_mm,
        beam_length_mm: l_mm,
        beam_width_mm: beam.width_m * 1e3,
        youngs_modulus_pa: beam.youngs_modulus_pa,
        bending_stiffness_nm2: b,
        groups,
    })
}

/// The beam's value of `name`, checked against the user's within [`AGREEMENT`].
fn agree(name: &str, given: Option<f64>, beam: f64) -> Result<f64, Error> {
    match given {
        None => Ok(beam),
        Some(g) if g.is_finite() && (g - beam).abs() <= AGREEMENT * beam.abs() => Ok(beam),
        Some(g) => Err(usage(format!(
            "--{name} {g} disagrees with the physical beam's {name} = {beam:.6} (paper microbot) by more than {} %; leave --{name} out to use the beam's",
            AGREEMENT * 100.0
        ))),
    }
}
