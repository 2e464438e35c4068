//! The stability diagram of the dynamic model (docs/STABILITY.md): over (𝓕, λ), the leading
//! eigenvalue of the bucklebot's steady state on mode 1 (the straight beam below onset, the arch
//! above) and on mode 2 (the symmetric three-half-wave shape, where it exists), the onset curves,
//! and the single tail's Hopf line; and, at λ = 0.3, the steady rigid rotation of unequal
//! microbots along 𝓕 (the evidence on the high-𝓕 regime of Fig. 2d).
//!
//! Every point is `stability::bucklebot_steady` (the elastica's steady state polished on the
//! stepper's discretisation) then `stability::spectrum` with the paper's quasi-static beam; the
//! rigid-body motions are removed. A point that fails is NaN, counted and its first error kept.
//!
//! Files: `stability.csv` (`force,lambda,mode,exists,stable,leading_re,leading_im`, rates in
//! 1/T_o), `tail_hopf.csv` (`lambda,critical_force,omega,critical_force_at_beam_drag,
//! omega_at_beam_drag,critical_force_closed_form,relative_difference`), `unequal.csv`
//! (`force,lambda,force_ratio,omega,radius,psi_0,psi_1,leading_re,stable`), `plot.svg`.

use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::{linspace, logspace, Result};
use crate::plot::{self, Axis, HeatMap, LegendPosition, Series, Style};
use crate::progress::Progress;
use bucklebot_analytic::{onset, tail};
use bucklebot_sim::stability::{bucklebot_steady, spectrum, steady_motion, tail_onset, BeamModel, Chord, Motion};
use bucklebot_sim::{BodyParams, State, Stepper, StepperConfig, System};
use plotters::style::RGBColor;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;
use std::time::Instant;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "figS-stability",
    description: "Stability diagram: leading eigenvalue of mode 1 and mode 2 over (𝓕, λ), the onset curves, the tail's Hopf line, unequal microbots' rotation along 𝓕",
    run,
    sharded: false,
};

/// Range of 𝓕 (log-spaced).
const FORCE_RANGE: (f64, f64) = (1.0, 1000.0);
/// Range of λ (linear; λ > 0: at λ = 0 the quasi-static bucklebot has only rigid motions).
const LAMBDA_RANGE: (f64, f64) = (0.05, 0.9);
/// A state counts as stable when every eigenvalue has Re σ < −MARGIN·max(1, 𝓕).
const MARGIN: f64 = 1e-8;
/// Force ratios of the unequal pairs (𝓕₁/𝓕₀): the paper's spread ±3 mN on 20 mN spans 0.74–1.35.
const RATIOS: [f64; 3] = [0.95, 0.85, 0.75];
/// λ of the unequal series (the paper's microbot on the 150 mm beam).
const UNEQUAL_LAMBDA: f64 = 0.3;

/// One point of `stability.csv`.
#[derive(Debug, Clone, Copy, Serialize)]
struct Point {
    force: f64,
    lambda: f64,
    mode: usize,
    /// Whether the mode has a steady state here (mode 2 only above its onset).
    exists: bool,
    stable: Option<bool>,
    leading_re: f64,
    leading_im: f64,
}

/// One row of `tail_hopf.csv`.
#[derive(Debug, Clone, Copy, Serialize)]
struct HopfRow {
    lambda: f64,
    critical_force: f64,
    omega: f64,
    critical_force_at_beam_drag: f64,
    omega_at_beam_drag: f64,
    critical_force_closed_form: f64,
    relative_difference: f64,
}

/// One row of `unequal.csv`.
#[derive(Debug, Clone, Copy, Serialize)]
struct UnequalRow {
    force: f64,
    lambda: f64,
    force_ratio: f64,
    omega: f64,
    radius: f64,
    psi_0: f64,
    psi_1: f64,
    leading_re: f64,
    stable: bool,
}

/// A steady state found on one λ row: (stepper, state, motion).
type Found = (Stepper, State, Motion);

/// Sign changes of θ − χ along the beam (χ: the chord's angle): 2j − 1 on mode j.
fn half_waves(stepper: &Stepper, state: &State) -> usize {
    Chord::of(stepper, state).half_waves(state)
}

/// The steady state of mode `mode` at (𝓕, λ): continued from the row's last one (Newton solves
/// from it in sub-steps of the force), or from the elastica's steady state when that fails or
/// lands on another mode; then its leading eigenvalue.
fn point(
    force: f64,
    lambda: f64,
    mode: usize,
    config: StepperConfig,
    last: &mut Option<Found>,
) -> std::result::Result<Point, String> {
    let buckled = onset::critical_force_mode(lambda, mode).map_err(|e| e.to_string())? < force;
    let on_mode = |f: &Found| !buckled || half_waves(&f.0, &f.1) == 2 * mode - 1;
    // Continuation from the row's last state in geometric sub-steps of at most 1.5 % (a grid step
    // of 15 % is too long for Newton on mode 2 at large 𝓕).
    let continued = last.as_ref().and_then(|(previous, state, motion)| {
        let from = previous.system().bodies[0].force;
        let steps = ((force / from).ln() / 1.015f64.ln()).ceil().max(1.0) as usize;
        let (mut s, mut m) = (state.clone(), *motion);
        let mut stepper = None;
        for k in 1..=steps {
            let f = from * (force / from).powf(k as f64 / steps as f64);
            let st = Stepper::new(System::bucklebot(BodyParams::new(f, lambda)), config, None).ok()?;
            (s, m) = steady_motion(&st, &s, m).ok()?;
            stepper = Some(st);
        }
        Some((stepper?, s, m)).filter(on_mode)
    });
    let found = match continued {
        Some(f) => f,
        None => bucklebot_steady(force, lambda, mode, 1.0, config).map_err(|e| e.to_string())?,
    };
    if !on_mode(&found) {
        return Err(format!("the steady state found is not on mode {mode} ({} sign changes of θ − χ)", half_waves(&found.0, &found.1)));
    }
    let s = spectrum(&found.0, &found.1, found.2, BeamModel::QuasiStatic).map_err(|e| e.to_string())?;
    let lead = s.leading_eigenvalue().ok_or("no eigenvalues")?;
    *last = Some(found);
    Ok(Point {
        force,
        lambda,
        mode,
        exists: true,
        stable: Some(s.is_stable(MARGIN * force.max(1.0))),
        leading_re: lead.re,
        leading_im: lead.im,
    })
}

/// The spectrum of modes 1 and 2 over the (𝓕, λ) grid, one continuation per λ row (rows in
/// parallel): the points (row by row, then by force, then mode), the failed points and the first
/// failure's message.
fn grid(forces: &[f64], lambdas: &[f64], config: StepperConfig) -> Result<(Vec<Point>, usize, Option<String>)> {
    let progress = Progress::new("figS-stability (λ rows)", lambdas.len());
    let rows: Vec<(Vec<Point>, usize, Option<String>)> = lambdas
        .par_iter()
        .map(|&lambda| -> Result<(Vec<Point>, usize, Option<String>)> {
            let mode2_onset = onset::critical_force_mode(lambda, 2)?;
            let mut points = Vec::new();
            let mut failures = 0;
            let mut first = None;
            let mut last: [Option<Found>; 2] = [None, None];
            for &force in forces {
                for mode in [1, 2] {
                    if mode == 2 && force <= mode2_onset * (1.0 + 1e-6) {
                        let none = f64::NAN;
                        points.push(Point { force, lambda, mode, exists: false, stable: None, leading_re: none, leading_im: none });
                        continue;
                    }
                    match point(force, lambda, mode, config, &mut last[mode - 1]) {
                        Ok(p) => points.push(p),
                        Err(e) => {
                            failures += 1;
                            first.get_or_insert_with(|| format!("λ = {lambda}, 𝓕 = {force}, mode {mode}: {e}"));
                            let none = f64::NAN;
                            points.push(Point { force, lambda, mode, exists: true, stable: None, leading_re: none, leading_im: none });
                        }
                    }
                }
            }
            progress.inc(1);
            Ok((points, failures, first))
        })
        .collect::<Result<Vec<_>>>()?;
    progress.finish();
    let points: Vec<Point> = rows.iter().flat_map(|r| r.0.iter().copied()).collect();
    let failures: usize = rows.iter().map(|r| r.1).sum();
    let first_failure = rows.iter().find_map(|r| r.2.clone());
    Ok((points, failures, first_failure))
}

/// The tail's Hopf line (quasi-static and with the beam drag) against the closed form.
fn hopf_line(quick: bool, config: StepperConfig) -> Result<Vec<HopfRow>> {
    let hopf_lambdas = linspace(LAMBDA_RANGE.0, LAMBDA_RANGE.1, if quick { 4 } else { 18 });
    let hopf: Vec<HopfRow> = hopf_lambdas
        .par_iter()
        .map(|&lambda| -> Result<HopfRow> {
            let quasi = tail_onset(lambda, config, BeamModel::QuasiStatic)?;
            let drag = tail_onset(lambda, config, BeamModel::Drag)?;
            let exact = tail::hopf(lambda)?;
            Ok(HopfRow {
                lambda,
                critical_force: quasi.critical_force,
                omega: quasi.omega,
                critical_force_at_beam_drag: drag.critical_force,
                omega_at_beam_drag: drag.omega,
                critical_force_closed_form: exact.force,
                relative_difference: (quasi.critical_force / exact.force - 1.0).abs(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(hopf)
}

/// The steady rigid rotation of unequal microbots along `forces` at λ = 0.3, and its stability.
fn unequal_rows(forces: &[f64], config: StepperConfig) -> Result<Vec<UnequalRow>> {
    let unequal: Vec<UnequalRow> = RATIOS
        .par_iter()
        .flat_map(|&ratio| forces.par_iter().map(move |&force| (ratio, force)))
        .map(|(ratio, force)| -> Result<UnequalRow> {
            let (stepper, state, motion) = bucklebot_steady(force, UNEQUAL_LAMBDA, 1, ratio, config)?;
            let s = spectrum(&stepper, &state, motion, BeamModel::QuasiStatic)?;
            let mid = 0.5 * (state.poses[0].position + state.poses[1].position);
            let chord = Chord::of(&stepper, &state);
            Ok(UnequalRow {
                force,
                lambda: UNEQUAL_LAMBDA,
                force_ratio: ratio,
                omega: motion.omega,
                radius: motion.radius(mid),
                psi_0: chord.psi_0,
                psi_1: chord.psi_1,
                leading_re: s.leading_eigenvalue().map_or(f64::NAN, |e| e.re),
                stable: s.is_stable(MARGIN * force),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(unequal)
}

/// `plot.svg`: the leading growth rate in units of V_f/ℓ (Re σ / 𝓕 in T_o units) for each mode,
/// with the onset curves and the tail's Hopf line.
fn plot(ctx: &Ctx, forces: &[f64], lambdas: &[f64], points: &[Point], hopf: &[HopfRow]) -> Result<()> {
    let (n_forces, n_lambdas) = (forces.len(), lambdas.len());
    let onset_curve = |mode: usize| -> Result<Vec<(f64, f64)>> {
        linspace(LAMBDA_RANGE.0, LAMBDA_RANGE.1, 120)
            .into_iter()
            .map(|l| onset::critical_force_mode(l, mode).map(|f| (f, l)).map_err(Into::into))
            .collect()
    };
    let hopf_line: Vec<(f64, f64)> = hopf.iter().map(|r| (r.critical_force, r.lambda)).collect();
    let overlay = vec![
        Series::new("onset of mode 1, f_c(λ)", onset_curve(1)?, Style::Line, RGBColor(240, 70, 40)),
        Series::new("onset of mode 2", onset_curve(2)?, Style::Dashed, RGBColor(240, 70, 40)),
        Series::new("tail's Hopf point (beating)", hopf_line, Style::Line, RGBColor(0, 200, 255)),
    ];
    let points_ref = points;
    let map = |mode: usize, title: &str| HeatMap {
        title: title.to_string(),
        x: Axis::log("𝓕 = Fℓ²/B", FORCE_RANGE.0, FORCE_RANGE.1),
        y: Axis::linear("λ = L/ℓ", LAMBDA_RANGE.0, LAMBDA_RANGE.1),
        x_centers: forces.to_vec(),
        y_centers: lambdas.to_vec(),
        // Points are stored row by row (λ), then by force, then mode 1 and 2.
        values: (0..n_lambdas)
            .flat_map(|i| {
                (0..n_forces).map(move |j| {
                    let p = &points_ref[(i * n_forces + j) * 2 + (mode - 1)];
                    (p.leading_re / p.force).clamp(-3.0, 3.0)
                })
            })
            .collect(),
        value_label: "Re σ₁ ℓ/V_f (leading eigenvalue per beam-travel time; < 0 stable)".to_string(),
        value_range: (-3.0, 3.0),
        overlay: overlay.clone(),
        legend: LegendPosition::LowerRight,
    };
    let svg = plot::heat_maps(
        &[
            map(1, "mode 1: straight beam below onset, arch above"),
            map(2, "mode 2 (symmetric, three half-waves); grey: no mode-2 state"),
        ],
        (1300, 540),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;

    Ok(())
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let config = StepperConfig::default();
    let (n_forces, n_lambdas) = if ctx.quick { (10, 4) } else { (48, 18) };
    let forces = logspace(FORCE_RANGE.0, FORCE_RANGE.1, n_forces);
    let lambdas = linspace(LAMBDA_RANGE.0, LAMBDA_RANGE.1, n_lambdas);
    let start = Instant::now();
    let (points, failures, first_failure) = grid(&forces, &lambdas, config)?;
    let grid_time_s = start.elapsed().as_secs_f64();
    ctx.out.write_csv("stability.csv", &points)?;
    // Counts: mode 1 stable everywhere (straight below onset, arch above)? Mode 2 anywhere?
    let count = |mode: usize, buckled: Option<bool>, stable: bool| {
        points
            .iter()
            .filter(|p| p.mode == mode && p.stable == Some(stable))
            .filter(|p| match buckled {
                None => true,
                Some(b) => onset::critical_force(p.lambda).map(|fc| (p.force > fc) == b).unwrap_or(false),
            })
            .count()
    };
    let mode1_straight = (count(1, Some(false), true), count(1, Some(false), false));
    let mode1_arch = (count(1, Some(true), true), count(1, Some(true), false));
    let mode2 = (count(2, None, true), count(2, None, false));

    let hopf = hopf_line(ctx.quick, config)?;
    ctx.out.write_csv("tail_hopf.csv", &hopf)?;
    let unequal_forces = logspace(20.0, 1000.0, if ctx.quick { 3 } else { 12 });
    let unequal = unequal_rows(&unequal_forces, config)?;
    ctx.out.write_csv("unequal.csv", &unequal)?;
    plot(ctx, &forces, &lambdas, &points, &hopf)?;
    let max_hopf_difference = hopf.iter().map(|r| r.relative_difference).fold(0.0f64, f64::max);
    let radius_at = |ratio: f64, pick: fn(&[UnequalRow]) -> Option<&UnequalRow>| {
        let rows: Vec<UnequalRow> =
            unequal.iter().copied().filter(|r| r.force_ratio.to_bits() == ratio.to_bits()).collect();
        pick(&rows).map_or(f64::NAN, |r| r.radius)
    };
    let comparison = vec![
        Comparison::new(
            "mode-1 arch stable for 10 < 𝓕 ≤ 1000 (grid points stable / unstable)",
            "the bucklebot slows and rotates past 𝓕 ≈ 600 (Fig. 2d); mechanism not given",
            None,
            mode1_arch.1 as f64,
            format!(
                "{} arch points stable, {} unstable: in the quasi-static model the symmetric arch of identical microbots \
                 does not lose stability up to 𝓕 = 1000, so the paper's high-𝓕 rotation is not a bifurcation of the arch",
                mode1_arch.0, mode1_arch.1
            ),
        ),
        Comparison::new(
            format!("turning radius R/ℓ of unequal microbots (𝓕₁/𝓕₀ = 0.85, λ = {UNEQUAL_LAMBDA}) at 𝓕 = 1000"),
            "≈ 100× less area covered at 𝓕 ≈ 1000 than at 𝓕 ≈ 40",
            None,
            radius_at(0.85, |r| r.last()),
            format!(
                "R/ℓ falls only from {:.2} at 𝓕 = {:.0} to {:.2} at 𝓕 = 1000: a force spread makes every bucklebot circle, \
                 with a radius nearly independent of 𝓕 in beam lengths, not a 100× change of area (docs/STABILITY.md)",
                radius_at(0.85, |r| r.first()),
                unequal_forces[0],
                radius_at(0.85, |r| r.last())
            ),
        ),
    ];

    Ok(FigureReport {
        parameters: json!({
            "forces": { "min": FORCE_RANGE.0, "max": FORCE_RANGE.1, "count": n_forces, "spacing": "log" },
            "lambdas": { "min": LAMBDA_RANGE.0, "max": LAMBDA_RANGE.1, "count": n_lambdas, "spacing": "linear" },
            "modes": [1, 2],
            "stable_margin": "Re σ < −1e-8·max(1, 𝓕) for every eigenvalue, rigid motions removed",
            "unequal": { "lambda": UNEQUAL_LAMBDA, "force_ratios": RATIOS, "forces": unequal_forces },
        }),
        solver: json!({
            "stepper": config,
            "beam": "quasi-static (η → 0: the beam's shape eliminated)",
            "method": "stability::bucklebot_steady then stability::spectrum (constraint reduction by SVD and projection, rigid motions removed, faer eigenvalues)",
            "threads": rayon::current_num_threads(),
        }),
        results: json!({
            "grid_time_s": grid_time_s,
            "grid_points": points.len(),
            "grid_failures": failures,
            "first_failure": first_failure,
            "mode1_straight_stable_unstable": [mode1_straight.0, mode1_straight.1],
            "mode1_arch_stable_unstable": [mode1_arch.0, mode1_arch.1],
            "mode2_stable_unstable": [mode2.0, mode2.1],
            "mode2_not_found": "grid_failures counts mode-2 points above the mode's onset where no symmetric mode-2 state is found: the continuation along the row (sub-steps of 1.5 %) and the elastica's cold solve both fail or leave the family. At λ = 0.3 the family's collar-to-collar chord reaches zero at 𝓕 = 306.35 (the microbots overlapping before) and goes on only with the collars crossed, which the half-wave check rejects (example mode2_branch, docs/STABILITY.md): not admissible states, not a stability result",
            "tail_hopf_max_relative_difference_to_closed_form": max_hopf_difference,
        }),
        comparison,
    })
}
