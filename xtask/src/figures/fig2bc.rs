//! Fig. 2b–c: the steady speed V/V_f = sin ψ and tilt ψ of the translating bucklebot versus the
//! elasto-active number 𝓕 = Fℓ²/B (MODEL.md section 5), and, in the inset, the dimensional speed
//! V = V_f sin ψ and ψ versus beam length ℓ for the paper's three shim thicknesses.
//!
//! Main panels: 𝓕 log-spaced from 1 to 1000, solved by continuation in 𝓕 (which crosses the onset
//! by itself) at λ = 0 and at the experimental λ = 0.3 ([`paper::experimental_lambda`], our
//! choice ℓ = 150 mm). At λ = 0 the exact elliptic solution (`pinned::steady`) is written beside
//! the numerical one and the largest differences over 𝓕 ≥ 11 go to `meta.json` (just above onset
//! ψ is ill-conditioned in 𝓕, dψ/d𝓕 ∝ 1/ψ, hence the cut).
//!
//! Inset: for each thickness t, B = E b t³/12 (`BeamSpec::polyester`), 𝓕 = Fℓ²/B and λ = L/ℓ both
//! change with ℓ, so each point is its own problem, solved from a cold start by `solve_steady`
//! (falling back to a continuation in 𝓕 at that λ from below onset if the cold start fails); every
//! tenth point is re-solved by continuation as a cross-check.
//!
//! Files: `main.csv`, `onset.csv`, `inset.csv`, `plot.svg` (main panels), `inset.svg`.

use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::{linspace, logspace, Result};
use crate::paper;
use crate::plot::{self, Axis, LegendPosition, Panel, Series, Style, PALETTE, REFERENCE};
use bucklebot_analytic::{onset, pinned};
use bucklebot_elastica::{beam, onset_force, solve_steady, BeamSpec, Continuation};
use bucklebot_elastica::{SteadyConfig, SteadyProblem, SteadyState};
use bucklebot_microbot::MicrobotSpec;
use serde::Serialize;
use serde_json::json;
use std::f64::consts::{FRAC_PI_2, PI};

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig2bc",
    description: "V/V_f and ψ versus 𝓕 (λ = 0 with the exact elliptic solution, λ = 0.3) and versus ℓ for three thicknesses",
    run,
    sharded: false,
};

/// Range of 𝓕 in the main panels.
const FORCE_RANGE: (f64, f64) = (1.0, 1000.0);
/// Range of the beam length ℓ in the inset, m.
const LENGTH_RANGE_M: (f64, f64) = (20.0e-3, 300.0e-3);
/// The λ = 0 errors against the exact solution are taken over 𝓕 ≥ this.
const ERROR_FROM_FORCE: f64 = 11.0;
/// The paper's "plateau from 𝓕 ≈ 50".
const PLATEAU_FORCE: f64 = 50.0;
/// Every this many inset points is cross-checked by continuation.
const CROSS_CHECK_EVERY: usize = 10;

/// One row of `main.csv` (dimensionless; the `_exact` columns only at λ = 0).
#[derive(Debug, Clone, Serialize)]
struct MainRow {
    lambda: f64,
    force: f64,
    psi: f64,
    v_over_vf: f64,
    width: f64,
    buckled: bool,
    newton_iterations: usize,
    psi_exact: Option<f64>,
    v_over_vf_exact: Option<f64>,
    width_exact: Option<f64>,
}

/// One row of `onset.csv`.
#[derive(Debug, Clone, Serialize)]
struct OnsetRow {
    lambda: f64,
    critical_force_analytic: f64,
    critical_force_discrete: f64,
    relative_difference: f64,
}

/// One row of `inset.csv` (SI columns say their unit; `force`, `lambda`, `psi`, `v_over_vf`,
/// `width` are dimensionless).
#[derive(Debug, Clone, Serialize)]
struct InsetRow {
    thickness_mm: f64,
    length_mm: f64,
    bending_stiffness_n_m2: f64,
    force: f64,
    lambda: f64,
    psi: f64,
    v_over_vf: f64,
    speed_mm_s: f64,
    width: f64,
    buckled: bool,
    method: &'static str,
}

/// A sweep of one λ by continuation, with its cost.
struct Sweep {
    lambda: f64,
    states: Vec<SteadyState>,
    newton_iterations: usize,
    cold_starts: usize,
}

fn sweep(lambda: f64, forces: &[f64], config: &SteadyConfig) -> Result<Sweep> {
    let mut continuation = Continuation::new(lambda, 1, *config)?;
    let states = forces
        .iter()
        .map(|&f| continuation.step(f).map_err(|e| format!("λ = {lambda}, 𝓕 = {f}: {e}")))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    Ok(Sweep {
        lambda,
        states,
        newton_iterations: continuation.stats.iterations,
        cold_starts: continuation.cold_starts,
    })
}

/// The steady state at (𝓕, λ) by continuation in 𝓕 at fixed λ, from below onset up to `force`.
fn by_continuation(force: f64, lambda: f64, config: &SteadyConfig) -> Result<SteadyState> {
    let fc = onset::critical_force(lambda)?;
    let start = 0.9 * fc;
    if force <= start {
        return Ok(solve_steady(&SteadyProblem::new(force, lambda), config)?);
    }
    let forces = logspace(start, force, 60);
    let mut continuation = Continuation::new(lambda, 1, *config)?;
    let mut last = None;
    for f in forces {
        last = Some(continuation.step(f)?);
    }
    last.ok_or_else(|| "empty continuation".into())
}

/// The inset point (𝓕, λ): cold start, continuation if that fails. Returns the method used.
fn inset_point(force: f64, lambda: f64, config: &SteadyConfig) -> Result<(SteadyState, &'static str)> {
    match solve_steady(&SteadyProblem::new(force, lambda), config) {
        Ok(state) => Ok((state, "solve_steady")),
        Err(_) => Ok((by_continuation(force, lambda, config)?, "continuation")),
    }
}

/// Beam length ℓ_c (m) at which a beam of thickness `thickness_m` starts to buckle:
/// F ℓ²/B = f_c(L/ℓ), by bisection (the left side grows with ℓ, the right side too but slower).
fn onset_length_m(thickness_m: f64) -> Result<f64> {
    let b = BeamSpec::polyester(thickness_m, 1.0)?.bending_stiffness();
    let bot = paper::microbot();
    let g = |l: f64| -> Result<f64> {
        Ok(bot.active_force_n * l * l / b - onset::critical_force(bot.length_m / l)?)
    };
    let (mut lo, mut hi) = (1e-4, 10.0);
    if g(lo)? > 0.0 || g(hi)? < 0.0 {
        return Err(format!("no onset length in [{lo}, {hi}] m for t = {thickness_m} m").into());
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid)? > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-14 * hi {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The λ = 0 sweep's largest errors against the exact elliptic solution: |Δψ| and |Δw| from
/// [`ERROR_FROM_FORCE`] on, and |Δψ| over all forces.
struct ExactErrors {
    psi: f64,
    width: f64,
    psi_all: f64,
}

/// The rows of `main.csv`, one list per sweep, with the exact solution beside the λ = 0 sweep.
fn main_rows(sweeps: &[Sweep], n_forces: usize) -> Result<(Vec<Vec<MainRow>>, ExactErrors)> {
    let mut rows_by_sweep: Vec<Vec<MainRow>> = Vec::with_capacity(sweeps.len());
    let (mut max_psi_error, mut max_width_error, mut max_psi_error_all) = (0.0f64, 0.0f64, 0.0f64);
    for sweep in sweeps {
        let mut rows = Vec::with_capacity(n_forces);
        for state in &sweep.states {
            let exact = if sweep.lambda == 0.0 { Some(pinned::steady(state.force, 1)?) } else { None };
            if let Some(exact) = &exact {
                let dpsi = (state.psi - exact.psi).abs();
                max_psi_error_all = max_psi_error_all.max(dpsi);
                if state.force >= ERROR_FROM_FORCE {
                    max_psi_error = max_psi_error.max(dpsi);
                    max_width_error = max_width_error.max((state.width - exact.width).abs());
                }
            }
            rows.push(MainRow {
                lambda: sweep.lambda,
                force: state.force,
                psi: state.psi,
                v_over_vf: state.v_over_vf,
                width: state.width,
                buckled: state.buckled,
                newton_iterations: state.stats.iterations,
                psi_exact: exact.map(|e| e.psi),
                v_over_vf_exact: exact.map(|e| e.v_over_vf),
                width_exact: exact.map(|e| e.width),
            });
        }
        rows_by_sweep.push(rows);
    }
    Ok((rows_by_sweep, ExactErrors { psi: max_psi_error, width: max_width_error, psi_all: max_psi_error_all }))
}

/// Onset forces (analytic and of the discrete solver), and where each sweep actually left the
/// straight beam.
fn onsets(sweeps: &[Sweep], config: &SteadyConfig) -> Result<(Vec<OnsetRow>, Vec<serde_json::Value>)> {
    let mut onset_rows = Vec::new();
    let mut sweep_onsets = Vec::new();
    for sweep in sweeps {
        let analytic = onset::critical_force(sweep.lambda)?;
        let discrete = onset_force(sweep.lambda, 1, config)?;
        onset_rows.push(OnsetRow {
            lambda: sweep.lambda,
            critical_force_analytic: analytic,
            critical_force_discrete: discrete,
            relative_difference: (discrete - analytic).abs() / analytic,
        });
        let first = sweep.states.iter().position(|s| s.buckled);
        let consistent = first.is_some_and(|i| {
            sweep.states[i].force > analytic
                && sweep.states[..i].iter().all(|s| !s.buckled && s.force <= analytic * (1.0 + 1e-9))
                && sweep.states[i..].iter().all(|s| s.buckled)
        });
        sweep_onsets.push(json!({
            "lambda": sweep.lambda,
            "last_straight_force": first.and_then(|i| i.checked_sub(1)).map(|i| sweep.states[i].force),
            "first_buckled_force": first.map(|i| sweep.states[i].force),
            "brackets_analytic_onset": consistent,
            "newton_iterations": sweep.newton_iterations,
            "cold_starts": sweep.cold_starts,
        }));
    }
    Ok((onset_rows, sweep_onsets))
}

/// The inset: V and ψ versus ℓ for the three thicknesses, with its cross-checks.
struct Inset {
    rows: Vec<InsetRow>,
    cross_check_max_dpsi: f64,
    cross_checks: usize,
    onset_lengths: Vec<serde_json::Value>,
}

fn inset(bot: &MicrobotSpec, n_lengths: usize, config: &SteadyConfig) -> Result<Inset> {
    let lengths = linspace(LENGTH_RANGE_M.0, LENGTH_RANGE_M.1, n_lengths);
    let mut inset = Vec::with_capacity(3 * n_lengths);
    let mut cross_check_max_dpsi = 0.0f64;
    let mut cross_checks = 0usize;
    let mut onset_lengths = Vec::new();
    for &thickness in &beam::PAPER_THICKNESSES_M {
        for (i, &length) in lengths.iter().enumerate() {
            let spec = BeamSpec::polyester(thickness, length)?;
            let force = spec.elasto_active_number(bot.active_force_n);
            let lambda = bot.length_m / length;
            let (state, method) = inset_point(force, lambda, config)
                .map_err(|e| format!("inset t = {thickness} m, ℓ = {length} m: {e}"))?;
            if i % CROSS_CHECK_EVERY == 0 {
                let check = by_continuation(force, lambda, config)?;
                cross_check_max_dpsi = cross_check_max_dpsi.max((check.psi - state.psi).abs());
                cross_checks += 1;
            }
            inset.push(InsetRow {
                thickness_mm: thickness * 1e3,
                length_mm: length * 1e3,
                bending_stiffness_n_m2: spec.bending_stiffness(),
                force,
                lambda,
                psi: state.psi,
                v_over_vf: state.v_over_vf,
                speed_mm_s: bot.free_speed_m_s * 1e3 * state.v_over_vf,
                width: state.width,
                buckled: state.buckled,
                method,
            });
        }
        onset_lengths.push(json!({
            "thickness_mm": thickness * 1e3,
            "onset_length_mm": onset_length_m(thickness)? * 1e3,
            "bending_stiffness_n_m2": BeamSpec::polyester(thickness, 1.0)?.bending_stiffness(),
        }));
    }
    Ok(Inset { rows: inset, cross_check_max_dpsi, cross_checks, onset_lengths })
}

/// `plot.svg`: speed and tilt versus 𝓕 for each λ, the exact λ = 0 points and the paper's marks.
fn plot_main(ctx: &Ctx, lambdas: &[f64], rows_by_sweep: &[Vec<MainRow>]) -> Result<()> {
    // (`rows_by_sweep[0]` is λ = 0, the one with the exact solution.)
    let by_lambda = |index: usize, value: fn(&MainRow) -> f64| -> Vec<(f64, f64)> {
        rows_by_sweep[index].iter().map(|r| (r.force, value(r))).collect()
    };
    let exact_points = |value: fn(&MainRow) -> Option<f64>| -> Vec<(f64, f64)> {
        let exact = &rows_by_sweep[0];
        let stride = (exact.len() / 40).max(1);
        exact.iter().step_by(stride).filter_map(|r| value(r).map(|v| (r.force, v))).collect()
    };
    let lambda_label = |l: f64| format!("λ = {l}");
    let force_axis = || Axis::log("𝓕 = Fℓ²/B", FORCE_RANGE.0, FORCE_RANGE.1);
    let mut speed_series: Vec<Series> = lambdas
        .iter()
        .enumerate()
        .map(|(i, &l)| Series::new(lambda_label(l), by_lambda(i, |r| r.v_over_vf), Style::Line, PALETTE[i]))
        .collect();
    speed_series.push(Series::new(
        "λ = 0, exact (elliptic)",
        exact_points(|r| r.v_over_vf_exact),
        Style::Points,
        REFERENCE,
    ));
    let mut psi_series: Vec<Series> = lambdas
        .iter()
        .enumerate()
        .map(|(i, &l)| Series::new(lambda_label(l), by_lambda(i, |r| r.psi), Style::Line, PALETTE[i]))
        .collect();
    psi_series.push(Series::new("λ = 0, exact (elliptic)", exact_points(|r| r.psi_exact), Style::Points, REFERENCE));
    // The paper: buckling from 𝓕_c ≈ π² (λ = 0), ψ → π/2 at high force.
    let onset = |y_max: f64| {
        let pi2 = std::f64::consts::PI * std::f64::consts::PI;
        Series::new("paper: 𝓕_c ≈ π²", vec![(pi2, 0.0), (pi2, y_max)], Style::Dashed, PALETTE[5])
    };
    speed_series.push(onset(1.05));
    psi_series.push(onset(1.7));
    psi_series.push(Series::new(
        "paper: ψ → π/2",
        vec![(FORCE_RANGE.0, FRAC_PI_2), (FORCE_RANGE.1, FRAC_PI_2)],
        Style::Dashed,
        REFERENCE,
    ));
    let main_svg = plot::line_panels(
        &[
            Panel {
                title: "(b) speed of the steady bucklebot".into(),
                x: force_axis(),
                y: Axis::linear("V/V_f", 0.0, 1.05),
                series: speed_series,
                legend: LegendPosition::LowerRight,
            },
            Panel {
                title: "(c) tilt of the microbots".into(),
                x: force_axis(),
                y: Axis::linear("ψ (rad)", 0.0, 1.7),
                series: psi_series,
                legend: LegendPosition::LowerRight,
            },
        ],
        (1200, 480),
    )?;
    ctx.out.write_svg("plot.svg", &main_svg)?;

    Ok(())
}

/// `inset.svg`: speed and tilt versus the beam length for the three shims.
fn plot_inset(ctx: &Ctx, bot: &MicrobotSpec, inset: &[InsetRow]) -> Result<()> {
    let length_axis = || Axis::linear("ℓ (mm)", LENGTH_RANGE_M.0 * 1e3, LENGTH_RANGE_M.1 * 1e3);
    let inset_series = |value: fn(&InsetRow) -> f64| -> Vec<Series> {
        beam::PAPER_THICKNESSES_M
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let points = inset
                    .iter()
                    .filter(|r| (r.thickness_mm - t * 1e3).abs() < 1e-12)
                    .map(|r| (r.length_mm, value(r)))
                    .collect();
                Series::new(format!("t = {:.3} mm", t * 1e3), points, Style::Line, PALETTE[i])
            })
            .collect()
    };
    let free_speed_mm_s = bot.free_speed_m_s * 1e3;
    let mut speed = inset_series(|r| r.speed_mm_s);
    speed.push(Series::new(
        format!("V_f = {free_speed_mm_s} mm/s"),
        vec![(LENGTH_RANGE_M.0 * 1e3, free_speed_mm_s), (LENGTH_RANGE_M.1 * 1e3, free_speed_mm_s)],
        Style::Dashed,
        REFERENCE,
    ));
    let inset_svg = plot::line_panels(
        &[
            Panel {
                title: "inset: speed versus beam length".into(),
                x: length_axis(),
                y: Axis::linear("V (mm/s)", 0.0, 165.0),
                series: speed,
                legend: LegendPosition::LowerRight,
            },
            Panel {
                title: "inset: tilt versus beam length".into(),
                x: length_axis(),
                y: Axis::linear("ψ (rad)", 0.0, 1.7),
                series: inset_series(|r| r.psi),
                legend: LegendPosition::LowerRight,
            },
        ],
        (1200, 480),
    )?;
    ctx.out.write_svg("inset.svg", &inset_svg)?;

    Ok(())
}

/// The comparison with the paper.
fn comparison(onset_rows: &[OnsetRow], plateau: &[SteadyState], top: &[SteadyState]) -> Vec<Comparison> {
    let pi2 = PI * PI;
    let mut comparison = Vec::new();
    for row in onset_rows {
        let ours = row.critical_force_discrete;
        let note = if row.lambda == 0.0 {
            format!("agrees: relative difference to π² {:.1e}", (ours - pi2).abs() / pi2)
        } else {
            format!(
                "the paper's theory curve is λ ≃ 0; finite microbots (λ = {}) buckle earlier, at \
                 f_c = {:.4} = {:.3} π² (SI Section E onset, analytic {:.4})",
                row.lambda,
                ours,
                ours / pi2,
                row.critical_force_analytic
            )
        };
        comparison.push(Comparison::new(
            format!("onset force 𝓕_c at λ = {} (discrete solver)", row.lambda),
            "≈ π²",
            Some(pi2),
            ours,
            note,
        ));
    }
    for state in plateau {
        comparison.push(Comparison::new(
            format!("V/V_f at 𝓕 = {PLATEAU_FORCE}, λ = {}", state.lambda),
            "plateau from 𝓕 ≈ 50",
            None,
            state.v_over_vf,
            format!(
                "agrees: already within {:.1} % of the plateau V/V_f = 1 at 𝓕 = 50 (ψ = {:.3} rad)",
                100.0 * (1.0 - state.v_over_vf),
                state.psi
            ),
        ));
    }
    for state in top {
        comparison.push(Comparison::new(
            format!("ψ at 𝓕 = {}, λ = {}", FORCE_RANGE.1, state.lambda),
            "ψ → π/2",
            Some(FRAC_PI_2),
            state.psi,
            format!(
                "agrees: {:.3} rad ({:.1}°) short of π/2 at 𝓕 = 1000, approaching it only as 𝓕 → ∞ \
                 (V/V_f = {:.5})",
                FRAC_PI_2 - state.psi,
                (FRAC_PI_2 - state.psi).to_degrees(),
                state.v_over_vf
            ),
        ));
    }

    comparison
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let config = SteadyConfig::default();
    let (n_forces, n_lengths) = if ctx.quick { (60, 30) } else { (400, 200) };
    let bot = paper::microbot();
    let lambdas = [0.0, paper::experimental_lambda()];
    let forces = logspace(FORCE_RANGE.0, FORCE_RANGE.1, n_forces);

    // Main panels: continuation in 𝓕 for each λ.
    let sweeps = lambdas.iter().map(|&l| sweep(l, &forces, &config)).collect::<Result<Vec<_>>>()?;
    let (rows_by_sweep, errors) = main_rows(&sweeps, n_forces)?;
    let ExactErrors { psi: max_psi_error, width: max_width_error, psi_all: max_psi_error_all } = errors;
    let rows: Vec<MainRow> = rows_by_sweep.concat();
    ctx.out.write_csv("main.csv", &rows)?;
    let (onset_rows, sweep_onsets) = onsets(&sweeps, &config)?;
    ctx.out.write_csv("onset.csv", &onset_rows)?;

    // The paper's landmarks, solved exactly at those forces.
    let at = |force: f64, lambda: f64| solve_steady(&SteadyProblem::new(force, lambda), &config);
    let plateau: Vec<SteadyState> =
        lambdas.iter().map(|&l| at(PLATEAU_FORCE, l)).collect::<std::result::Result<_, _>>()?;
    let top: Vec<SteadyState> =
        lambdas.iter().map(|&l| at(FORCE_RANGE.1, l)).collect::<std::result::Result<_, _>>()?;

    let Inset { rows: inset, cross_check_max_dpsi, cross_checks, onset_lengths } = inset(&bot, n_lengths, &config)?;
    ctx.out.write_csv("inset.csv", &inset)?;
    let continuation_fallbacks = inset.iter().filter(|r| r.method == "continuation").count();
    plot_main(ctx, &lambdas, &rows_by_sweep)?;
    plot_inset(ctx, &bot, &inset)?;
    let comparison = comparison(&onset_rows, &plateau, &top);
    Ok(FigureReport {
        parameters: json!({
            "forces": { "min": FORCE_RANGE.0, "max": FORCE_RANGE.1, "count": n_forces, "spacing": "log" },
            "lambdas": lambdas,
            "experimental_lambda": {
                "value": paper::experimental_lambda(),
                "choice": "λ = L/ℓ with ℓ = 150 mm (our choice; the paper gives λ ≈ 0.1–0.9 overall)",
                "beam_length_m": paper::EXPERIMENTAL_BEAM_LENGTH_M,
            },
            "mode": 1,
            "inset": {
                "lengths_m": { "min": LENGTH_RANGE_M.0, "max": LENGTH_RANGE_M.1, "count": n_lengths, "spacing": "linear" },
                "thicknesses_m": beam::PAPER_THICKNESSES_M,
                "beam_width_m": beam::BEAM_WIDTH_M,
                "youngs_modulus_pa": beam::YOUNGS_MODULUS_PA,
                "active_force_n": bot.active_force_n,
                "microbot_length_m": bot.length_m,
                "free_speed_m_s": bot.free_speed_m_s,
                "force": "𝓕 = Fℓ²/B, B = E b t³/12",
                "lambda": "λ = L/ℓ",
            },
            "error_from_force": ERROR_FROM_FORCE,
        }),
        solver: json!({
            "steady_config": config,
            "method": "bucklebot_elastica steady solver (Chebyshev collocation on the half beam, Newton, dense LU)",
            "main_panels": "continuation in 𝓕 (Continuation::step), crossing the onset by itself",
            "inset": "solve_steady from a cold start per point, continuation in 𝓕 at that λ as fallback; every 10th point cross-checked by continuation",
        }),
        results: json!({
            "lambda0_max_abs_psi_error": max_psi_error,
            "lambda0_max_abs_width_error": max_width_error,
            "lambda0_error_force_range": [ERROR_FROM_FORCE, FORCE_RANGE.1],
            "lambda0_max_abs_psi_error_all_forces": max_psi_error_all,
            "onset": onset_rows,
            "sweeps": sweep_onsets,
            "at_plateau_force": plateau.iter().map(|s| json!({ "lambda": s.lambda, "force": s.force, "psi": s.psi, "v_over_vf": s.v_over_vf, "width": s.width })).collect::<Vec<_>>(),
            "at_max_force": top.iter().map(|s| json!({ "lambda": s.lambda, "force": s.force, "psi": s.psi, "v_over_vf": s.v_over_vf, "width": s.width })).collect::<Vec<_>>(),
            "inset_onset_lengths": onset_lengths,
            "inset_cross_checks": cross_checks,
            "inset_cross_check_max_abs_psi_difference": cross_check_max_dpsi,
            "inset_continuation_fallbacks": continuation_fallbacks,
        }),
        comparison,
    })
}
