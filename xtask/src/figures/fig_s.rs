//! SI Section E: the state diagram of the steady bucklebot, ψ and V/V_f over the (𝓕, λ) plane,
//! with the onset curve λ = 2 cot(√f_c/2)/√f_c drawn on top (MODEL.md section 5).
//!
//! Each λ row is one continuation in 𝓕 (`Continuation::step`, as `sweep` does, but a failed
//! point is recorded as NaN and the continuation restarts instead of losing the row); rows run in
//! parallel with rayon. The grid's solve time alone (no onset solves, no files, no plotting) is
//! measured and reported.
//!
//! Files: `state_diagram.csv` (long format `force,lambda,psi,v_over_vf,width`), `onset.csv`
//! (`lambda,critical_force_analytic,critical_force_discrete,relative_difference`), `plot.svg`.

use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::{linspace, logspace, Result};
use crate::plot::{self, Axis, HeatMap, LegendPosition, Series, Style};
use crate::progress::Progress;
use bucklebot_analytic::onset;
use bucklebot_elastica::{onset_force, Continuation, SteadyConfig};
use plotters::style::RGBColor;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;
use std::f64::consts::{FRAC_PI_2, PI};
use std::time::Instant;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "figS",
    description: "State diagram: ψ and V/V_f over (𝓕, λ) with the onset curve f_c(λ) (SI Section E)",
    run,
    sharded: false,
};

/// Range of 𝓕 (log-spaced).
const FORCE_RANGE: (f64, f64) = (1.0, 1000.0);
/// Range of λ (linear).
const LAMBDA_RANGE: (f64, f64) = (0.0, 2.0);
/// The grid-solve time we aim at, s (release build, 2 cores).
const TARGET_GRID_SOLVE_S: f64 = 2.0;
/// MODEL.md section 5's check values of the onset curve, (λ, f_c).
const ONSET_CHECKS: [(f64, f64); 4] = [(0.0, PI * PI), (0.1, 8.1667), (0.3, 5.9531), (1.0, 2.9607)];

/// One grid point (dimensionless); NaN where the solver failed.
#[derive(Debug, Clone, Copy, Serialize)]
struct GridRow {
    force: f64,
    lambda: f64,
    psi: f64,
    v_over_vf: f64,
    width: f64,
}

/// One row of `onset.csv`.
#[derive(Debug, Clone, Serialize)]
struct OnsetRow {
    lambda: f64,
    critical_force_analytic: f64,
    critical_force_discrete: f64,
    relative_difference: f64,
}

/// A solved λ row and its cost.
struct Row {
    points: Vec<GridRow>,
    buckled: Vec<bool>,
    newton_iterations: usize,
    cold_starts: usize,
    failures: usize,
    first_error: Option<String>,
}

/// Solves one λ row by continuation in 𝓕; a failed point becomes NaN and restarts the
/// continuation.
fn solve_row(lambda: f64, forces: &[f64], config: &SteadyConfig) -> Result<Row> {
    let mut continuation = Continuation::new(lambda, 1, *config)?;
    let mut row = Row {
        points: Vec::with_capacity(forces.len()),
        buckled: Vec::with_capacity(forces.len()),
        newton_iterations: 0,
        cold_starts: 0,
        failures: 0,
        first_error: None,
    };
    for &force in forces {
        match continuation.step(force) {
            Ok(state) => {
                row.points.push(GridRow {
                    force,
                    lambda,
                    psi: state.psi,
                    v_over_vf: state.v_over_vf,
                    width: state.width,
                });
                row.buckled.push(state.buckled);
            }
            Err(err) => {
                row.failures += 1;
                row.first_error.get_or_insert_with(|| format!("λ = {lambda}, 𝓕 = {force}: {err}"));
                row.points.push(GridRow { force, lambda, psi: f64::NAN, v_over_vf: f64::NAN, width: f64::NAN });
                row.buckled.push(false);
                row.newton_iterations += continuation.stats.iterations;
                row.cold_starts += continuation.cold_starts;
                continuation = Continuation::new(lambda, 1, *config)?;
            }
        }
    }
    row.newton_iterations += continuation.stats.iterations;
    row.cold_starts += continuation.cold_starts;
    Ok(row)
}

/// `plot.svg`: ψ and V/V_f over the (𝓕, λ) grid, with the onset curve (analytic and of the
/// discrete solver) and the paper's large-λ law.
fn plot(ctx: &Ctx, forces: &[f64], lambdas: &[f64], grid: &[GridRow], onset_rows: &[OnsetRow]) -> Result<()> {
    let onset_curve: Vec<(f64, f64)> = linspace(LAMBDA_RANGE.0, LAMBDA_RANGE.1, 200)
        .into_iter()
        .map(|l| onset::critical_force(l).map(|f| (f, l)))
        .collect::<std::result::Result<_, _>>()?;
    let stride = (onset_rows.len() / 12).max(1);
    let discrete_points: Vec<(f64, f64)> =
        onset_rows.iter().step_by(stride).map(|r| (r.critical_force_discrete, r.lambda)).collect();
    let overlay = vec![
        Series::new("paper: onset 𝓕 = f_c(λ) (SI, corrected)", onset_curve, Style::Line, RGBColor(240, 70, 40)),
        Series::new("onset, discrete solver", discrete_points, Style::Points, RGBColor(0, 200, 255)),
        // The paper's large-λ law (its leading term only: the comparison in meta.json says how far).
        Series::new(
            "paper: f_c ≈ 4/λ (large λ)",
            linspace(0.5, LAMBDA_RANGE.1, 60).into_iter().map(|l| (4.0 / l, l)).collect(),
            Style::Dashed,
            RGBColor(0, 0, 0),
        ),
    ];
    let map = |title: &str, label: &str, range: (f64, f64), value: fn(&GridRow) -> f64| HeatMap {
        title: title.to_string(),
        x: Axis::log("𝓕 = Fℓ²/B", FORCE_RANGE.0, FORCE_RANGE.1),
        y: Axis::linear("λ = L/ℓ", LAMBDA_RANGE.0, LAMBDA_RANGE.1),
        x_centers: forces.to_vec(),
        y_centers: lambdas.to_vec(),
        values: grid.iter().map(value).collect(),
        value_label: label.to_string(),
        value_range: range,
        overlay: overlay.clone(),
        legend: LegendPosition::LowerRight,
    };
    let svg = plot::heat_maps(
        &[
            map("tilt ψ of the steady bucklebot", "ψ (rad)", (0.0, FRAC_PI_2), |r| r.psi),
            map("speed V/V_f = sin ψ", "V/V_f", (0.0, 1.0), |r| r.v_over_vf),
        ],
        (1300, 540),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;

    Ok(())
}

/// The comparison with the paper (SI Section E; MODEL.md section 5 check values).
fn comparison(config: &SteadyConfig) -> Result<Vec<Comparison>> {
    let mut comparison = Vec::new();
    for (lambda, paper_fc) in ONSET_CHECKS {
        let ours = onset_force(lambda, 1, config)?;
        let rel = (ours - paper_fc).abs() / paper_fc;
        comparison.push(Comparison::new(
            format!("onset force f_c at λ = {lambda} (discrete solver)"),
            "λ = 2 cot(√f_c/2)/√f_c (SI Section E, with the misprint cot √(f_c/2) corrected)",
            Some(paper_fc),
            ours,
            if rel < 1e-4 {
                format!("agrees (relative difference {rel:.1e}, within the check value's 5 digits)")
            } else {
                format!("differs by {:.2} %", 100.0 * rel)
            },
        ));
    }
    let lambda_max = LAMBDA_RANGE.1;
    let fc_max = onset_force(lambda_max, 1, config)?;
    comparison.push(Comparison::new(
        format!("onset force f_c at λ = {lambda_max} (discrete solver)"),
        "f_c ≈ 4/λ for large λ",
        Some(4.0 / lambda_max),
        fc_max,
        format!(
            "4/λ is only the leading term: at λ = {lambda_max} it is {:.1} % off, while 4/(λ + 1/3) = {:.4} \
             is within {:.2} %",
            100.0 * (fc_max - 4.0 / lambda_max).abs() / fc_max,
            4.0 / (lambda_max + 1.0 / 3.0),
            100.0 * (fc_max - 4.0 / (lambda_max + 1.0 / 3.0)).abs() / fc_max
        ),
    ));

    Ok(comparison)
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let config = SteadyConfig::default();
    let (n_forces, n_lambdas) = if ctx.quick { (40, 10) } else { (200, 100) };
    let forces = logspace(FORCE_RANGE.0, FORCE_RANGE.1, n_forces);
    let lambdas = linspace(LAMBDA_RANGE.0, LAMBDA_RANGE.1, n_lambdas);

    // The grid, timed alone.
    let progress = Progress::new("figS grid (λ rows)", n_lambdas);
    let start = Instant::now();
    let rows: Vec<Row> = lambdas
        .par_iter()
        .map(|&lambda| {
            let row = solve_row(lambda, &forces, &config);
            progress.inc(1);
            row
        })
        .collect::<Result<Vec<_>>>()?;
    let grid_solve_time_s = start.elapsed().as_secs_f64();
    progress.finish();

    let failures: usize = rows.iter().map(|r| r.failures).sum();
    let first_error = rows.iter().find_map(|r| r.first_error.clone());
    let newton_iterations: usize = rows.iter().map(|r| r.newton_iterations).sum();
    let cold_starts: usize = rows.iter().map(|r| r.cold_starts).sum();
    let grid: Vec<GridRow> = rows.iter().flat_map(|r| r.points.iter().copied()).collect();
    ctx.out.write_csv("state_diagram.csv", &grid)?;

    // Onset curve: analytic (SI Section E) and discrete (the solver's own q = 0 point).
    let onset_start = Instant::now();
    let onset_rows = lambdas
        .par_iter()
        .map(|&lambda| -> Result<OnsetRow> {
            let analytic = onset::critical_force(lambda)?;
            let discrete = onset_force(lambda, 1, &config)?;
            Ok(OnsetRow {
                lambda,
                critical_force_analytic: analytic,
                critical_force_discrete: discrete,
                relative_difference: (discrete - analytic).abs() / analytic,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let onset_time_s = onset_start.elapsed().as_secs_f64();
    ctx.out.write_csv("onset.csv", &onset_rows)?;
    let max_onset_relative_difference = onset_rows.iter().map(|r| r.relative_difference).fold(0.0f64, f64::max);

    // Does every row switch from straight to buckled where the analytic curve says?
    let mut onset_mismatches = 0usize;
    for (row, onset_row) in rows.iter().zip(&onset_rows) {
        let fc = onset_row.critical_force_analytic;
        for (point, &buckled) in row.points.iter().zip(&row.buckled) {
            let expected = point.force > fc;
            let near = (point.force - fc).abs() <= 1e-8 * fc;
            if point.psi.is_finite() && buckled != expected && !near {
                onset_mismatches += 1;
            }
        }
    }

    plot(ctx, &forces, &lambdas, &grid, &onset_rows)?;
    let comparison = comparison(&config)?;

    Ok(FigureReport {
        parameters: json!({
            "forces": { "min": FORCE_RANGE.0, "max": FORCE_RANGE.1, "count": n_forces, "spacing": "log" },
            "lambdas": { "min": LAMBDA_RANGE.0, "max": LAMBDA_RANGE.1, "count": n_lambdas, "spacing": "linear" },
            "mode": 1,
        }),
        solver: json!({
            "steady_config": config,
            "method": "bucklebot_elastica steady solver (Chebyshev collocation on the half beam, Newton, dense LU)",
            "grid": "one continuation in 𝓕 per λ row (Continuation::step; restarted after a failed point), rows in parallel with rayon",
            "threads": rayon::current_num_threads(),
            "build_profile": super::build_profile(),
        }),
        results: json!({
            "grid_solve_time_s": grid_solve_time_s,
            "grid_solve_target_s": TARGET_GRID_SOLVE_S,
            "grid_solve_within_target": grid_solve_time_s <= TARGET_GRID_SOLVE_S,
            "grid_points": grid.len(),
            "grid_failures": failures,
            "first_failure": first_error,
            "grid_newton_iterations": newton_iterations,
            "grid_cold_starts": cold_starts,
            "onset_solve_time_s": onset_time_s,
            "max_onset_relative_difference": max_onset_relative_difference,
            "grid_points_disagreeing_with_analytic_onset": onset_mismatches,
        }),
        comparison,
    })
}
