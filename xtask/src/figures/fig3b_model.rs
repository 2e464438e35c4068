//! Fig. 3b, model lines: the single-tail model's time for ψ to go from α to π versus 𝓕 for
//! α ∈ {π/6, π/3, 4π/9} (MODEL.md section 7, SI Section G), the power law τ_r ∝ 𝓕^b it follows,
//! and the onset and period of the tail's self-oscillation.
//!
//! **Model.** `bucklebot_sim::tail`: a beam clamped at the origin along +x, one microbot in the
//! terminal collar; ψ = π is the straight beam with the microbot pushing toward the clamp (a
//! follower load). Initial shape for ψ(0) = α: the circular arc θ(s) = (α − π)s (the sim's
//! choice: the shape under a pure end moment with that tip angle). `tail::time_to_pi` gives the
//! first time |ψ − π| < [`TOLERANCE`] (or ψ crosses π); `None` (ψ never reaches π within the run)
//! is recorded as missing.
//!
//! **Which λ.** The main grid holds λ = L/ℓ = 0.3: the paper's microbot (L = 45 mm) on the
//! 150 mm beam of our Fig. 2b–c experiments ([`paper::experimental_lambda`]). A second,
//! *physical* series holds the shim instead (the 0.191 mm one, B fixed) and varies its length ℓ,
//! so that 𝓕 = Fℓ²/B and λ = L/ℓ change together, as they do when one cuts beams of different
//! lengths.
//!
//! **Which time unit carries τ_r ∝ √𝓕.** The model's natural units are T_o = γℓ³/B and
//! ℓ/V_f = γℓ/F = T_o/𝓕 (the time a free microbot takes to travel one beam length). The paper
//! measures τ_r in seconds with the microbot fixed (F, γ) and 𝓕 varied through the beam. If τ_r
//! is a power 𝓕^b in ℓ/V_f units, then in seconds τ_r = (ℓ/V_f)·𝓕^b with
//! * B fixed, ℓ varied (ℓ ∝ √𝓕): τ_r (in s) ∝ 𝓕^(b + 1/2);
//! * ℓ fixed, B varied: τ_r (in s) ∝ 𝓕^b;
//!
//! and in T_o units the exponent is b − 1 (T_o ∝ 𝓕 ℓ/V_f). We fit all three: the ℓ/V_f and T_o
//! exponents on the λ = 0.3 grid, and the exponent in seconds directly on the physical series.
//! The model gives b ≈ 0 in ℓ/V_f units (the tail swings back in about two beam-travel times
//! whatever 𝓕), so the paper's √𝓕 is the law in seconds for beams of different lengths cut from
//! one shim.
//!
//! **Self-oscillation.** The onset is the Hopf point of the straight tail: where the leading
//! eigenvalue pair of its linearised dynamics (the paper's quasi-static beam) crosses Re σ = 0
//! (`tail::critical_force`, docs/STABILITY.md; the value with the stepper's beam drag is reported
//! beside it). Periods and amplitudes at multiples of the onset come from simulations
//! (`tail::stability`, from the straight tail perturbed by ε = [`EPSILON`], runs of [`DURATION`]
//! ℓ/V_f).
//!
//! Files: `time_to_pi.csv`, `fits.csv`, `stability.csv`, `plot.svg` (τ versus 𝓕 in ℓ/V_f, in
//! seconds on the physical series, in T_o), `stability.svg` (period and amplitude versus 𝓕).

use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::{logspace, Result};
use crate::paper;
use crate::plot::{self, Axis, LegendPosition, Panel, Series, Style, PALETTE, REFERENCE};
use crate::progress::Progress;
use bucklebot_analytic::fit::power_law;
use bucklebot_sim::stability::BeamModel;
use bucklebot_sim::tail::{self, stability, time_to_pi, TailOptions};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig3b-model",
    description: "Single-tail model: time for ψ to go from α to π versus 𝓕 (α = π/6, π/3, 4π/9), τ_r ∝ 𝓕^b fits in T_o, ℓ/V_f and seconds, onset and period of self-oscillation",
    run,
    sharded: false,
};

/// The approach angles α and their labels (fig3ab's, `bucklebot_experiments::walls::ALPHAS`).
pub(crate) const ALPHAS: [(f64, &str); 3] = bucklebot_experiments::walls::ALPHAS;
/// Range of 𝓕 (log-spaced).
const FORCE_RANGE: (f64, f64) = (10.0, 1000.0);
/// |ψ − π| below which ψ has reached π.
pub(crate) const TOLERANCE: f64 = 1e-3;
/// Perturbation of the straight tail in the stability runs (rad).
const EPSILON: f64 = 1e-3;
/// Shim of the physical series (B fixed, ℓ varied), m.
const PHYSICAL_THICKNESS_M: f64 = 0.191e-3;
/// Largest step of the tail runs, in units of ℓ/V_f (half the sim's default).
const DT: f64 = 0.005;
/// Length of the tail runs, in units of ℓ/V_f.
const DURATION: f64 = 200.0;

/// Which series a point belongs to.
const GRID: &str = "lambda 0.3";
/// The physical series' name.
const PHYSICAL: &str = "fixed shim 0.191 mm";

/// One row of `time_to_pi.csv`.
#[derive(Debug, Clone, Serialize)]
struct TimeRow {
    series: &'static str,
    alpha: f64,
    alpha_label: &'static str,
    force: f64,
    lambda: f64,
    length_mm: f64,
    /// Time from α to π in T_o = γℓ³/B (empty if ψ never reached π).
    time_t_o: Option<f64>,
    /// The same in ℓ/V_f = T_o/𝓕.
    time_l_over_vf: Option<f64>,
    /// The same in seconds (λ = 0.3 grid: on the 150 mm beam, B varied).
    time_s: Option<f64>,
    /// Whether the straight tail self-oscillates at this (𝓕, λ).
    oscillating: bool,
}

/// One row of `fits.csv`: τ = a 𝓕^b.
#[derive(Debug, Clone, Serialize)]
struct FitRow {
    series: &'static str,
    alpha_label: &'static str,
    unit: &'static str,
    points: &'static str,
    count: usize,
    exponent: f64,
    prefactor: f64,
}

/// One row of `stability.csv`.
#[derive(Debug, Clone, Serialize)]
struct StabilityRow {
    force: f64,
    force_over_onset: f64,
    lambda: f64,
    oscillating: bool,
    /// `tail::stability`'s growth: peak |ψ − π| over the last quarter of the run over ε.
    growth: f64,
    amplitude: f64,
    period_t_o: Option<f64>,
    period_l_over_vf: Option<f64>,
    /// On the 150 mm beam (ℓ/V_f = 0.974 s).
    period_s: Option<f64>,
}

/// The tail runs' options: [`DT`] and [`DURATION`]; quick mode twice the step and half the run.
pub(crate) fn options(quick: bool) -> TailOptions {
    if quick {
        TailOptions { dt: 2.0 * DT, duration: 0.5 * DURATION, ..TailOptions::default() }
    } else {
        TailOptions { dt: DT, duration: DURATION, ..TailOptions::default() }
    }
}

/// Whether the straight tail, perturbed by [`EPSILON`], self-oscillates at (𝓕, λ):
/// `tail::stability`'s growth (peak |ψ − π| over the last quarter of the run over ε) above 1.
fn oscillates(force: f64, lambda: f64, options: &TailOptions) -> Result<bool> {
    Ok(stability(force, lambda, EPSILON, options)?.growth > 1.0)
}

/// Power-law fit of the rows' times in `unit`, or NaN when fewer than two points.
fn fit(rows: &[&TimeRow], unit: fn(&TimeRow) -> Option<f64>) -> (usize, f64, f64) {
    let (x, y): (Vec<f64>, Vec<f64>) = rows.iter().filter_map(|r| unit(r).map(|t| (r.force, t))).unzip();
    match power_law(&x, &y) {
        Ok((a, b)) => (x.len(), b, a),
        Err(_) => (x.len(), f64::NAN, f64::NAN),
    }
}

/// The two series of the figure: the λ = 0.3 grid on the 150 mm beam, and one shim with ℓ
/// varied; and the onset they are compared with.
struct TailSeries {
    forces: Vec<f64>,
    lambda: f64,
    grid_length_m: f64,
    grid_travel_s: f64,
    f_c: f64,
    physical: Vec<paper::PhysicalBeam>,
    physical_oscillating: Vec<bool>,
}

/// Time from α to π, every (series, α, 𝓕) in parallel, and `time_to_pi.csv`.
fn tail_times(ctx: &Ctx, sets: &TailSeries, opts: &TailOptions) -> Result<Vec<TimeRow>> {
    let TailSeries { forces, lambda, grid_length_m, grid_travel_s, f_c, physical, physical_oscillating } = sets;
    let (lambda, grid_length_m, grid_travel_s, f_c) = (*lambda, *grid_length_m, *grid_travel_s, *f_c);
    struct Task {
        series: &'static str,
        alpha: (f64, &'static str),
        force: f64,
        lambda: f64,
        length_m: f64,
        t_o_s: f64,
        oscillating: bool,
    }
    let mut tasks = Vec::new();
    for &alpha in &ALPHAS {
        for &force in forces {
            tasks.push(Task {
                series: GRID,
                alpha,
                force,
                lambda,
                length_m: grid_length_m,
                t_o_s: force * grid_travel_s,
                oscillating: force > f_c,
            });
        }
        for (beam, &osc) in physical.iter().zip(physical_oscillating) {
            tasks.push(Task {
                series: PHYSICAL,
                alpha,
                force: beam.groups.force,
                lambda: beam.groups.lambda,
                length_m: beam.length_m,
                t_o_s: beam.groups.t_overdamped_s,
                oscillating: osc,
            });
        }
    }
    let progress = Progress::new("fig3b-model tail runs", tasks.len());
    let rows: Vec<TimeRow> = tasks
        .par_iter()
        .map(|task| -> Result<TimeRow> {
            let t = time_to_pi(task.force, task.lambda, task.alpha.0, TOLERANCE, opts)
                .map_err(|e| format!("{} α = {} 𝓕 = {}: {e}", task.series, task.alpha.1, task.force))?;
            progress.inc(1);
            Ok(TimeRow {
                series: task.series,
                alpha: task.alpha.0,
                alpha_label: task.alpha.1,
                force: task.force,
                lambda: task.lambda,
                length_mm: task.length_m * 1e3,
                time_t_o: t,
                time_l_over_vf: t.map(|t| t * task.force),
                time_s: t.map(|t| t * task.t_o_s),
                oscillating: task.oscillating,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    progress.finish();
    ctx.out.write_csv("time_to_pi.csv", &rows)?;
    Ok(rows)
}

/// The fits τ = a 𝓕^b per α, series and unit, over the oscillating points and over all.
fn fits(rows: &[TimeRow]) -> Vec<FitRow> {
    let mut fits = Vec::new();
    type Unit = (&'static str, fn(&TimeRow) -> Option<f64>);
    let grid_units: [Unit; 2] = [("T_o", |r| r.time_t_o), ("l/V_f", |r| r.time_l_over_vf)];
    let physical_units: [Unit; 3] =
        [("s", |r| r.time_s), ("l/V_f", |r| r.time_l_over_vf), ("T_o", |r| r.time_t_o)];
    for &(_, label) in &ALPHAS {
        for (series, units) in [(GRID, &grid_units[..]), (PHYSICAL, &physical_units[..])] {
            let all: Vec<&TimeRow> = rows.iter().filter(|r| r.series == series && r.alpha_label == label).collect();
            let osc: Vec<&TimeRow> = all.iter().copied().filter(|r| r.oscillating).collect();
            for &(unit, get) in units {
                for (points, subset) in [("oscillating", &osc), ("all", &all)] {
                    let (count, exponent, prefactor) = fit(subset, get);
                    fits.push(FitRow { series, alpha_label: label, unit, points, count, exponent, prefactor });
                }
            }
        }
    }
    fits
}

/// b of the fit over the oscillating points of `series` at α `label` in `unit` (NaN without it).
fn exponent_of(fits: &[FitRow], series: &str, label: &str, unit: &str) -> f64 {
    fits.iter()
        .find(|f| f.series == series && f.alpha_label == label && f.unit == unit && f.points == "oscillating")
        .map_or(f64::NAN, |f| f.exponent)
}

/// τ_r grows as α falls: at how many forces (both series) is τ(π/6) > τ(π/3) > τ(4π/9), of those
/// with all three times.
fn ordering(rows: &[TimeRow]) -> (usize, usize) {
    let mut ordered = 0usize;
    let mut compared = 0usize;
    for series in [GRID, PHYSICAL] {
        let series_forces: Vec<f64> =
            rows.iter().filter(|r| r.series == series && r.alpha_label == ALPHAS[0].1).map(|r| r.force).collect();
        for f in series_forces {
            let times: Vec<Option<f64>> = ALPHAS
                .iter()
                .map(|&(_, l)| {
                    rows.iter().find(|r| r.series == series && r.alpha_label == l && r.force.to_bits() == f.to_bits()).and_then(|r| r.time_t_o)
                })
                .collect();
            if let [Some(a), Some(b), Some(c)] = times[..] {
                compared += 1;
                if a > b && b > c {
                    ordered += 1;
                }
            }
        }
    }

    (ordered, compared)
}

/// The tail's stability at multiples of the onset.
fn stability_rows(multiples: &[f64], f_c: f64, lambda: f64, grid_travel_s: f64, opts: &TailOptions) -> Result<Vec<StabilityRow>> {
    let stability_rows: Vec<StabilityRow> = multiples
        .par_iter()
        .map(|&m| -> Result<StabilityRow> {
            let force = m * f_c;
            let s = stability(force, lambda, EPSILON, opts)?;
            Ok(StabilityRow {
                force,
                force_over_onset: m,
                lambda,
                oscillating: s.growth > 1.0,
                growth: s.growth,
                amplitude: s.amplitude,
                period_t_o: s.period,
                period_l_over_vf: s.period.map(|p| p * force),
                period_s: s.period.map(|p| p * force * grid_travel_s),
            })
        })
        .collect::<Result<Vec<_>>>()?;

    Ok(stability_rows)
}

/// `plot.svg`: the time from α to π in ℓ/V_f, in seconds (one shim) and in T_o.
fn plot_times(ctx: &Ctx, rows: &[TimeRow], f_c: f64, lambda: f64) -> Result<()> {
    let series_points = |series: &str, label: &str, unit: fn(&TimeRow) -> Option<f64>| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.series == series && r.alpha_label == label)
            .map(|r| (r.force, unit(r).unwrap_or(f64::NAN)))
            .collect()
    };
    let force_axis = || Axis::log("𝓕 = Fℓ²/B", FORCE_RANGE.0 * 0.8, FORCE_RANGE.1 * 1.25);
    let onset_line = |lo: f64, hi: f64| {
        Series::new(format!("oscillation onset 𝓕_c = {f_c:.2} (λ = 0.3)"), vec![(f_c, lo), (f_c, hi)], Style::Dashed, REFERENCE)
    };
    let range_of = |unit: fn(&TimeRow) -> Option<f64>, series: &str| {
        let v: Vec<f64> = rows.iter().filter(|r| r.series == series).filter_map(unit).filter(|v| *v > 0.0).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi.is_finite() { (lo / 2.0, hi * 2.0) } else { (0.1, 10.0) }
    };
    let panel = |title: String, series: &str, unit: fn(&TimeRow) -> Option<f64>, y_label: &str, guide: Option<(f64, &str)>| {
        let (lo, hi) = range_of(unit, series);
        let mut s: Vec<Series> = ALPHAS
            .iter()
            .enumerate()
            .map(|(i, &(_, l))| Series::new(format!("α = {l}"), series_points(series, l, unit), Style::Line, PALETTE[i]))
            .collect();
        if series == GRID {
            s.push(onset_line(lo, hi));
        }
        if let Some((b, label)) = guide {
            // Through the α = π/3 curve at the largest force.
            if let Some(&(f1, t1)) = series_points(series, ALPHAS[1].1, unit).iter().rev().find(|p| p.1.is_finite()) {
                let g = |f: f64| t1 * (f / f1).powf(b);
                s.push(Series::new(label, vec![(FORCE_RANGE.0, g(FORCE_RANGE.0)), (FORCE_RANGE.1, g(FORCE_RANGE.1))], Style::Dashed, PALETTE[4]));
            }
        }
        Panel { title, x: force_axis(), y: Axis::log(y_label, lo, hi), series: s, legend: LegendPosition::UpperLeft }
    };
    let svg = plot::line_panels(
        &[
            panel(format!("time from α to π, λ = {lambda}"), GRID, |r| r.time_l_over_vf, "τ (ℓ/V_f)", None),
            panel(
                format!("in seconds, one shim ({} mm), ℓ varied", PHYSICAL_THICKNESS_M * 1e3),
                PHYSICAL,
                |r| r.time_s,
                "τ (s)",
                Some((0.5, "paper: τ_r ∝ √𝓕")),
            ),
            // The curves fall from the upper left: the legend goes below them.
            Panel {
                legend: LegendPosition::LowerLeft,
                ..panel(format!("in T_o = γℓ³/B, λ = {lambda}"), GRID, |r| r.time_t_o, "τ (T_o)", Some((-1.0, "∝ 𝓕⁻¹")))
            },
        ],
        (1650, 520),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;
    Ok(())
}

/// `stability.svg`: the period and the amplitude of the self-oscillation.
fn plot_stability(ctx: &Ctx, stability_rows: &[StabilityRow], multiples: &[f64], f_c: f64, lambda: f64) -> Result<()> {
    let osc: Vec<&StabilityRow> = stability_rows.iter().filter(|r| r.period_l_over_vf.is_some() && r.oscillating).collect();
    let stab_axis = || Axis::log("𝓕 = Fℓ²/B", f_c * 0.4, f_c * multiples.last().copied().unwrap_or(10.0) * 1.5);
    let period_max = osc.iter().filter_map(|r| r.period_l_over_vf).fold(1.0f64, f64::max) * 1.5;
    let stab_svg = plot::line_panels(
        &[
            Panel {
                title: format!("tail self-oscillation period, λ = {lambda}"),
                x: stab_axis(),
                y: Axis::linear("period (ℓ/V_f)", 0.0, period_max),
                series: vec![
                    Series::new(
                        "period",
                        osc.iter().map(|r| (r.force, r.period_l_over_vf.unwrap_or(f64::NAN))).collect(),
                        Style::Points,
                        PALETTE[0],
                    ),
                    Series::new(format!("onset 𝓕_c = {f_c:.2}"), vec![(f_c, 0.0), (f_c, period_max)], Style::Dashed, REFERENCE),
                ],
                legend: LegendPosition::UpperLeft,
            },
            Panel {
                title: "amplitude of |ψ − π| (peak over the run)".into(),
                x: stab_axis(),
                y: Axis::linear("amplitude (rad)", 0.0, 4.0),
                series: vec![
                    Series::new(
                        "peak |ψ − π|",
                        stability_rows.iter().map(|r| (r.force, r.amplitude)).collect(),
                        Style::Points,
                        PALETTE[1],
                    ),
                    Series::new(format!("onset 𝓕_c = {f_c:.2}"), vec![(f_c, 0.0), (f_c, 4.0)], Style::Dashed, REFERENCE),
                ],
                legend: LegendPosition::UpperLeft,
            },
        ],
        (1200, 460),
    )?;
    ctx.out.write_svg("stability.svg", &stab_svg)?;

    Ok(())
}

/// The comparison with the paper.
fn comparison(sets: &TailSeries, fits: &[FitRow], stability_rows: &[StabilityRow], (ordered, compared): (usize, usize)) -> Vec<Comparison> {
    let TailSeries { lambda, f_c, physical, physical_oscillating, .. } = sets;
    let (lambda, f_c) = (*lambda, *f_c);
    let osc: Vec<&StabilityRow> = stability_rows.iter().filter(|r| r.period_l_over_vf.is_some() && r.oscillating).collect();
    let mut comparison = Vec::new();
    let physical_lambdas: Vec<f64> =
        physical.iter().zip(physical_oscillating).filter(|(_, &o)| o).map(|(b, _)| b.groups.lambda).collect();
    let lambda_span = (
        physical_lambdas.iter().copied().fold(f64::INFINITY, f64::min),
        physical_lambdas.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    for &(_, label) in &ALPHAS {
        let b_s = exponent_of(fits, PHYSICAL, label, "s");
        let b_p = exponent_of(fits, PHYSICAL, label, "l/V_f");
        let b_u = exponent_of(fits, GRID, label, "l/V_f");
        let b_o = exponent_of(fits, GRID, label, "T_o");
        comparison.push(Comparison::new(
            format!("τ_r ∝ 𝓕^b at α = {label}: b for τ_r in seconds, one shim, ℓ varied (oscillating points)"),
            "τ_r ∝ √𝓕",
            Some(0.5),
            b_s,
            format!(
                "{}: with the microbot and the shim fixed, 𝓕 grows as ℓ², the time unit ℓ/V_f as √𝓕, \
                 and the model's time in that unit barely depends on 𝓕 (b = {b_u:.3} in ℓ/V_f at fixed \
                 λ = 0.3, i.e. b = {b_o:.3} in T_o), so τ_r ∝ √𝓕 is the law in seconds for beams of \
                 different lengths: {:.3} if λ could be held at 0.3. On the real shim λ = L/ℓ falls \
                 from {:.2} to {:.2} along the series, which shortens the swing at large 𝓕 (b = {b_p:.3} \
                 in ℓ/V_f) and gives {b_s:.3}. With ℓ fixed and B varied the exponent in seconds would \
                 be {b_u:.3}",
                if (b_s - 0.5).abs() < 0.05 {
                    "agrees"
                } else if (b_s - 0.5).abs() < 0.15 {
                    "close"
                } else {
                    "differs"
                },
                b_u + 0.5,
                lambda_span.1,
                lambda_span.0,
            ),
        ));
    }
    comparison.push(Comparison::new(
        "fraction of forces with τ(π/6) > τ(π/3) > τ(4π/9)",
        "τ_r increases as α decreases",
        Some(1.0),
        if compared > 0 { ordered as f64 / compared as f64 } else { f64::NAN },
        format!("{ordered} of {compared} forces (both series) are ordered as the paper finds"),
    ));
    comparison.push(Comparison::new(
        format!("onset of the tail's self-oscillation 𝓕_c at λ = {lambda}"),
        "not given (MODEL.md section 7: report the onset found)",
        None,
        f_c,
        format!(
            "our number: below it the perturbed straight tail relaxes, above it a limit cycle grows \
             (periods in stability.csv, e.g. {}); the model's lines are meaningful as oscillations only \
             above it, and the fits use those points. For comparison Beck's column (follower load on a \
             clamped-free beam with distributed mass) flutters at 20.05",
            osc.iter()
                .take(3)
                .map(|r| format!("{:.2} ℓ/V_f at 𝓕 = {:.1}", r.period_l_over_vf.unwrap_or(f64::NAN), r.force))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ));

    comparison
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let bot = paper::microbot();
    let lambda = paper::experimental_lambda();
    let grid_length_m = paper::EXPERIMENTAL_BEAM_LENGTH_M;
    let grid_travel_s = grid_length_m / bot.free_speed_m_s;
    let n_forces = if ctx.quick { 5 } else { 16 };
    let forces = logspace(FORCE_RANGE.0, FORCE_RANGE.1, n_forces);
    let opts = options(ctx.quick);

    // Onset of self-oscillation at λ = 0.3.
    let onset_start = std::time::Instant::now();
    let f_c = tail::critical_force(lambda, &opts)?;
    let onset = bucklebot_sim::stability::tail_onset(lambda, opts.stepper, BeamModel::QuasiStatic)?;
    let onset_drag = bucklebot_sim::stability::tail_onset(lambda, opts.stepper, BeamModel::Drag)?;
    let onset_time_s = onset_start.elapsed().as_secs_f64();

    // The physical series: one shim, ℓ = √(𝓕B/F), λ = L/ℓ.
    let physical = forces
        .iter()
        .map(|&f| paper::beam_of(PHYSICAL_THICKNESS_M, paper::length_for_force(f, PHYSICAL_THICKNESS_M)?))
        .collect::<bucklebot_experiments::Result<Vec<_>>>()?;
    let physical_oscillating: Vec<bool> =
        physical.par_iter().map(|b| oscillates(b.groups.force, b.groups.lambda, &opts)).collect::<Result<_>>()?;

    let sets = TailSeries { forces, lambda, grid_length_m, grid_travel_s, f_c, physical, physical_oscillating };
    let rows = tail_times(ctx, &sets, &opts)?;
    let missing: Vec<String> = rows
        .iter()
        .filter(|r| r.time_t_o.is_none())
        .map(|r| format!("{} α = {} 𝓕 = {:.1}", r.series, r.alpha_label, r.force))
        .collect();

    let fits = fits(&rows);
    ctx.out.write_csv("fits.csv", &fits)?;
    let (ordered, compared) = ordering(&rows);
    let multiples: &[f64] =
        if ctx.quick { &[0.8, 1.5, 3.0] } else { &[0.5, 0.9, 1.05, 1.25, 1.5, 2.0, 3.0, 5.0, 10.0, 30.0, 60.0] };
    let stability_rows = stability_rows(multiples, f_c, lambda, grid_travel_s, &opts)?;
    ctx.out.write_csv("stability.csv", &stability_rows)?;
    plot_times(ctx, &rows, f_c, lambda)?;
    plot_stability(ctx, &stability_rows, multiples, f_c, lambda)?;
    let comparison = comparison(&sets, &fits, &stability_rows, (ordered, compared));
    let TailSeries { physical, physical_oscillating, .. } = &sets;
    Ok(FigureReport {
        parameters: json!({
            "lambda": lambda,
            "lambda_choice": "λ = L/ℓ = 0.3: the paper's microbot (L = 45 mm) on the 150 mm beam of our Fig. 2b–c experiments (paper::EXPERIMENTAL_BEAM_LENGTH_M)",
            "alphas": ALPHAS.iter().map(|&(a, l)| json!({ "alpha": a, "label": l })).collect::<Vec<_>>(),
            "forces": { "min": FORCE_RANGE.0, "max": FORCE_RANGE.1, "count": n_forces, "spacing": "log" },
            "tolerance": TOLERANCE,
            "epsilon": EPSILON,
            "physical_series": {
                "thickness_m": PHYSICAL_THICKNESS_M,
                "rule": "ℓ = √(𝓕B/F) for each 𝓕 of the grid, λ = L/ℓ",
                "beams": physical,
            },
            "grid_beam_length_m": grid_length_m,
            "grid_l_over_vf_s": grid_travel_s,
            "initial_shape": "circular arc θ(s) = (α − π)s with tip angle ψ(0) = α (tail::initial_state)",
            "units": {
                "T_o": "γℓ³/B",
                "l/V_f": "γℓ/F = T_o/𝓕",
                "s (λ = 0.3 grid)": "on the 150 mm beam, i.e. B varied at fixed ℓ",
                "s (physical series)": "T_o of each beam of the fixed shim",
            },
            "stability_multiples_of_onset": multiples,
        }),
        solver: json!({
            "tail_options": opts,
            "onset_method": "tail::critical_force: the Hopf point of the straight tail, where the leading eigenvalue of the linearised dynamics (quasi-static beam) crosses Re σ = 0 (stability::tail_onset, relative 1e-12; docs/STABILITY.md)",
            "stepper": "Stepper::advance (backward Euler, adaptive down from dt)",
        }),
        results: json!({
            "onset_force": f_c,
            "onset_omega_rad_per_t_o": onset.omega,
            "onset_force_at_beam_drag": onset_drag.critical_force,
            "onset_time_s": onset_time_s,
            "exponents": ALPHAS.iter().map(|&(_, l)| json!({
                "alpha": l,
                "lambda_0_3_t_o": exponent_of(&fits, GRID, l, "T_o"),
                "lambda_0_3_l_over_vf": exponent_of(&fits, GRID, l, "l/V_f"),
                "lambda_0_3_seconds_fixed_length": exponent_of(&fits, GRID, l, "l/V_f"),
                "lambda_0_3_seconds_fixed_stiffness_if_lambda_held": exponent_of(&fits, GRID, l, "l/V_f") + 0.5,
                "physical_seconds": exponent_of(&fits, PHYSICAL, l, "s"),
                "physical_l_over_vf": exponent_of(&fits, PHYSICAL, l, "l/V_f"),
                "physical_t_o": exponent_of(&fits, PHYSICAL, l, "T_o"),
            })).collect::<Vec<_>>(),
            "fits": fits,
            "missing_points": missing,
            "missing_count": missing.len(),
            "ordered_forces": ordered,
            "compared_forces": compared,
            "stability": stability_rows,
            "physical_oscillating": physical_oscillating,
        }),
        comparison,
    })
}
