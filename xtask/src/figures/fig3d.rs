//! Fig. 3c–d, full simulations: passage of a noisy bucklebot through a slit of clear opening δ,
//! success over ten launches per cell of a (δ/ℓ, 𝓕) grid, with the equilibrium width w/ℓ of the
//! free bucklebot and the smallest passable slit δ_min/ℓ = π/√𝓕 (SI Section F).
//!
//! **Launches** (`bucklebot_sim::encounter`, definitions in its module docs and in
//! `docs/CONTACT.md`, "Walls and slits"). For each target 𝓕 the physical beam is
//! [`paper::beam_for_force`], the microbots `BodyParams::from_groups` (rotational noise of the
//! paper's microbot); the settled bucklebot starts centred on the gap, heading straight at it
//! (+y) with its nearest part [`EncounterConfig::start_gap`] = 0.1 ℓ below the wall `y = 0`,
//! as the paper sends its robots "straight onto the slit". The launches of a cell differ only by their noise streams
//! `(SEED, launch)`. A launch has **passed** when every part of the structure (both capsules
//! and the beam) is beyond the wall line; it **bounced** when, after touching, its centre of
//! mass is back on the near side 1 ℓ from the gap's centre; it is **stuck** if neither happens
//! within [`MAX_CONTACT`] ℓ/V_f of the first contact (counted as not passed); **folded** if the
//! bucklebot lost its arch (not passed); **failed** if a step did not converge (left out of the
//! rate and counted).
//!
//! **Curves.** w/ℓ is the collar-to-collar width of the steady bucklebot of each beam
//! (`bucklebot_elastica::solve_steady` at its 𝓕 and λ); δ_min/ℓ = π/√𝓕 is
//! `bucklebot_analytic::slit::min_slit_width` (the paper's eq. hinge_hinge3 misprints it as
//! π²/𝓕, MODEL.md §6).
//!
//! Files: `passage.csv` (per cell), `launches.csv` (every launch), `curves.csv`, `plot.svg`
//! (success rate, stuck fraction and failed fraction as heat maps with both curves).

use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::{linspace, logspace, Result};
use crate::paper::{self, PhysicalBeam};
use crate::plot::{self, Axis, HeatMap, LegendPosition, Series, Style, PALETTE, REFERENCE};
use bucklebot_analytic::slit::min_slit_width;
use bucklebot_elastica::{solve_steady, SteadyConfig, SteadyProblem};
use bucklebot_experiments::stats::median;
use bucklebot_sim::encounter::{EncounterConfig, Launcher, SlitEncounter, SlitOutcome, Structure};
use bucklebot_sim::BodyParams;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;
use std::time::Instant;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig3d",
    description: "Bucklebot through a slit (full noisy simulations): passage success over 10 launches per cell of (δ/ℓ, 𝓕), with the equilibrium width w/ℓ and δ_min/ℓ = π/√𝓕",
    run,
    sharded: true,
};

/// Seed of the noise streams (launch k draws from `(SEED, k)`).
const SEED: u64 = 0x3d00;
/// Range of the target 𝓕 (log-spaced).
const FORCE_RANGE: (f64, f64) = (10.0, 600.0);
/// Range of δ/ℓ (evenly spaced).
const GAP_RANGE: (f64, f64) = (0.1, 1.0);
/// Time step, ℓ/V_f: twice the encounter default, which the passage rates allow (20 launches at
/// 𝓕 ≈ 28, 77, 215 near the boundary pass 17/18, 16, 10 times at 0.004 and 20, 14, 11 times at
/// 0.002; `docs/CONTACT.md`), while the walls' residence times need 0.002.
const DT: f64 = 0.004;
/// Longest time at the slit after the first contact, ℓ/V_f.
const MAX_CONTACT: f64 = 6.0;

/// Sizes of the computation.
#[derive(Debug, Clone, Serialize)]
struct Plan {
    forces: Vec<f64>,
    gaps: Vec<f64>,
    launches: usize,
    curve_forces: Vec<f64>,
}

impl Plan {
    fn new(quick: bool) -> Self {
        if quick {
            Self {
                forces: vec![20.0, 200.0],
                gaps: vec![0.2, 0.9],
                launches: 1,
                curve_forces: logspace(10.0, 600.0, 5),
            }
        } else {
            Self {
                forces: logspace(FORCE_RANGE.0, FORCE_RANGE.1, 5),
                gaps: linspace(GAP_RANGE.0, GAP_RANGE.1, 10),
                launches: 10,
                curve_forces: logspace(FORCE_RANGE.0, FORCE_RANGE.1, 24),
            }
        }
    }
}

/// One row of `launches.csv`.
#[derive(Debug, Clone, Serialize)]
struct LaunchRow {
    force: f64,
    lambda: f64,
    length_mm: f64,
    gap: f64,
    gap_mm: f64,
    run: u64,
    outcome: SlitOutcome,
    touched: bool,
    first_contact_l_over_vf: Option<f64>,
    duration_l_over_vf: f64,
    min_bending_angle: f64,
    steps: usize,
    failure: Option<String>,
}

/// One row of `passage.csv`.
#[derive(Debug, Clone, Serialize)]
struct Cell {
    force: f64,
    lambda: f64,
    length_mm: f64,
    gap: f64,
    gap_mm: f64,
    width: f64,
    delta_min: f64,
    launches: usize,
    passed: usize,
    bounced: usize,
    stuck: usize,
    folded: usize,
    failed: usize,
    /// passed / (launches − failed).
    success: f64,
    /// Mean time to pass (ℓ/V_f) over the launches that passed.
    passage_time_l_over_vf: f64,
}

/// One row of `curves.csv`.
#[derive(Debug, Clone, Serialize)]
struct CurveRow {
    force: f64,
    lambda: f64,
    length_mm: f64,
    width: f64,
    delta_min: f64,
}

/// The steady bucklebot's collar-to-collar width w/ℓ on `beam`.
fn width_of(beam: &PhysicalBeam) -> Result<f64> {
    let g = &beam.groups;
    let steady = solve_steady(&SteadyProblem::new(g.force, g.lambda), &SteadyConfig::default())
        .map_err(|e| format!("steady width at 𝓕 = {:.1}, λ = {:.3}: {e}", g.force, g.lambda))?;
    Ok(steady.width)
}

/// The beams, their launchers and widths, `curves.csv` (w/ℓ and δ_min/ℓ on a finer grid of 𝓕),
/// and the setup time.
struct Setup {
    beams: Vec<PhysicalBeam>,
    launchers: Vec<Launcher>,
    widths: Vec<f64>,
    curves: Vec<CurveRow>,
    setup_s: f64,
}

fn setup(ctx: &Ctx, plan: &Plan, config: EncounterConfig) -> Result<Setup> {
    let setup_start = Instant::now();
    let beams: Vec<PhysicalBeam> =
        plan.forces.iter().map(|&f| paper::beam_for_force(f)).collect::<bucklebot_experiments::Result<_>>()?;
    let launchers: Vec<Launcher> = beams
        .par_iter()
        .map(|b| {
            Launcher::new(Structure::Bucklebot, BodyParams::from_groups(&b.groups), config)
                .map_err(|e| format!("launcher at 𝓕 = {:.1}: {e}", b.groups.force).into())
        })
        .collect::<Result<Vec<_>>>()?;
    let widths: Vec<f64> = beams.iter().map(width_of).collect::<Result<_>>()?;
    let curves: Vec<CurveRow> = plan
        .curve_forces
        .iter()
        .map(|&f| -> Result<CurveRow> {
            let b = paper::beam_for_force(f)?;
            Ok(CurveRow {
                force: b.groups.force,
                lambda: b.groups.lambda,
                length_mm: b.length_m * 1e3,
                width: width_of(&b)?,
                delta_min: min_slit_width(b.groups.force)?,
            })
        })
        .collect::<Result<_>>()?;
    ctx.out.write_csv("curves.csv", &curves)?;
    let setup_s = setup_start.elapsed().as_secs_f64();

    Ok(Setup { beams, launchers, widths, curves, setup_s })
}

/// Every launch, one parallel job (run numbers follow the grid order), and `launches.csv`:
/// the tasks (beam, gap, run), their encounters and rows, and the time they took.
struct Launches {
    tasks: Vec<(usize, usize, u64)>,
    results: Vec<SlitEncounter>,
    rows: Vec<LaunchRow>,
    simulation_s: f64,
}

fn launch(ctx: &Ctx, plan: &Plan, setup: &Setup) -> Result<Launches> {
    let Setup { beams, launchers, .. } = setup;
    let mut tasks: Vec<(usize, usize, u64)> = Vec::new();
    for k in 0..beams.len() {
        for g in 0..plan.gaps.len() {
            for _ in 0..plan.launches {
                tasks.push((k, g, tasks.len() as u64));
            }
        }
    }
    let sim_start = Instant::now();
    let results: Vec<SlitEncounter> = ctx.runs("fig3d launches", &tasks, |&(k, g, run), progress| {
        let e = launchers[k]
            .slit(plan.gaps[g], 0.0, Some((SEED, run)))
            .map_err(|e| format!("launch {run} (δ = {}): {e}", plan.gaps[g]))?;
        progress.done(&format!("{:?}", e.outcome).to_lowercase());
        Ok(e)
    })?;
    let simulation_s = sim_start.elapsed().as_secs_f64();

    let rows: Vec<LaunchRow> = tasks
        .iter()
        .zip(&results)
        .map(|(&(k, g, run), e)| LaunchRow {
            force: beams[k].groups.force,
            lambda: beams[k].groups.lambda,
            length_mm: beams[k].length_m * 1e3,
            gap: plan.gaps[g],
            gap_mm: plan.gaps[g] * beams[k].length_m * 1e3,
            run,
            outcome: e.outcome,
            touched: e.touched,
            first_contact_l_over_vf: e.first_contact,
            duration_l_over_vf: e.duration,
            min_bending_angle: e.min_bending_angle,
            steps: e.steps,
            failure: e.failure.clone(),
        })
        .collect();
    ctx.out.write_csv("launches.csv", &rows)?;

    Ok(Launches { tasks, results, rows, simulation_s })
}

/// One cell of `passage.csv` per (𝓕, δ).
fn cells(plan: &Plan, setup: &Setup, launches: &Launches) -> Result<Vec<Cell>> {
    let Setup { beams, widths, .. } = setup;
    let Launches { tasks, rows, .. } = launches;
    let mut cells = Vec::new();
    for (k, beam) in beams.iter().enumerate() {
        let delta_min = min_slit_width(beam.groups.force)?;
        for (g, &gap) in plan.gaps.iter().enumerate() {
            let mine: Vec<&LaunchRow> = tasks
                .iter()
                .zip(rows)
                .filter(|((kk, gg, _), _)| *kk == k && *gg == g)
                .map(|(_, r)| r)
                .collect();
            let count = |o: SlitOutcome| mine.iter().filter(|r| r.outcome == o).count();
            let (passed, failed) = (count(SlitOutcome::Passed), count(SlitOutcome::Failed));
            let valid = mine.len() - failed;
            let times: Vec<f64> = mine
                .iter()
                .filter(|r| r.outcome == SlitOutcome::Passed)
                .map(|r| r.duration_l_over_vf)
                .collect();
            cells.push(Cell {
                force: beam.groups.force,
                lambda: beam.groups.lambda,
                length_mm: beam.length_m * 1e3,
                gap,
                gap_mm: gap * beam.length_m * 1e3,
                width: widths[k],
                delta_min,
                launches: mine.len(),
                passed,
                bounced: count(SlitOutcome::Bounced),
                stuck: count(SlitOutcome::Stuck),
                folded: count(SlitOutcome::Folded),
                failed,
                success: if valid > 0 { passed as f64 / valid as f64 } else { f64::NAN },
                passage_time_l_over_vf: if times.is_empty() {
                    f64::NAN
                } else {
                    times.iter().sum::<f64>() / times.len() as f64
                },
            });
        }
    }

    Ok(cells)
}

/// Passage rates over the regions of the (δ, 𝓕) plane, the boundary per force and its median
/// ratio to π/√𝓕, and the outcome totals.
struct Regions {
    /// (rate, valid launches, cells) for δ > w/ℓ, π/√𝓕 ≤ δ ≤ w/ℓ, δ < π/√𝓕.
    above_w: (f64, usize, usize),
    between: (f64, usize, usize),
    below_min: (f64, usize, usize),
    boundaries: Vec<serde_json::Value>,
    ratio_median: f64,
    totals: serde_json::Value,
}

fn regions(beams: &[PhysicalBeam], cells: &[Cell], rows: &[LaunchRow]) -> Regions {
    // Region statistics.
    let rate = |pred: &dyn Fn(&Cell) -> bool| -> (f64, usize, usize) {
        let (mut p, mut v, mut n) = (0usize, 0usize, 0usize);
        for c in cells.iter().filter(|c| pred(c)) {
            p += c.passed;
            v += c.launches - c.failed;
            n += 1;
        }
        (if v > 0 { p as f64 / v as f64 } else { f64::NAN }, v, n)
    };
    let above_w = rate(&|c| c.gap > c.width);
    let between = rate(&|c| c.gap <= c.width && c.gap >= c.delta_min);
    let below_min = rate(&|c| c.gap < c.delta_min);
    // Per force: the smallest δ from which every larger δ of the grid passes at least half the time.
    let boundaries: Vec<serde_json::Value> = beams
        .iter()
        .map(|b| {
            let f = b.groups.force;
            let col: Vec<&Cell> = cells.iter().filter(|c| c.force.to_bits() == f.to_bits()).collect();
            let mut edge = f64::NAN;
            for c in col.iter().rev() {
                if c.success >= 0.5 {
                    edge = c.gap;
                } else {
                    break;
                }
            }
            let dmin = min_slit_width(f).unwrap_or(f64::NAN);
            json!({ "force": f, "lambda": b.groups.lambda, "boundary_gap": edge, "delta_min": dmin, "ratio": edge / dmin,
                    "width": col.first().map_or(f64::NAN, |c| c.width) })
        })
        .collect();
    let ratios: Vec<f64> =
        boundaries.iter().filter_map(|b| b["ratio"].as_f64()).filter(|r| r.is_finite()).collect();
    let ratio_median = median(&ratios);
    let totals = json!({
        "launches": rows.len(),
        "passed": rows.iter().filter(|r| r.outcome == SlitOutcome::Passed).count(),
        "bounced": rows.iter().filter(|r| r.outcome == SlitOutcome::Bounced).count(),
        "stuck": rows.iter().filter(|r| r.outcome == SlitOutcome::Stuck).count(),
        "folded": rows.iter().filter(|r| r.outcome == SlitOutcome::Folded).count(),
        "failed": rows.iter().filter(|r| r.outcome == SlitOutcome::Failed).count(),
    });

    Regions { above_w, between, below_min, boundaries, ratio_median, totals }
}

/// `plot.svg`: heat maps over (δ/ℓ, 𝓕) of success, stuck and failed fractions, with both curves.
fn plot(ctx: &Ctx, plan: &Plan, setup: &Setup, cells: &[Cell]) -> Result<()> {
    let Setup { beams, curves, .. } = setup;
    let forces: Vec<f64> = beams.iter().map(|b| b.groups.force).collect();
    let (f_lo, f_hi) = if forces.len() > 1 {
        let r = (forces[1] / forces[0]).sqrt();
        (forces[0] / r, forces[forces.len() - 1] * r)
    } else {
        (forces[0] / 2.0, forces[0] * 2.0)
    };
    let dg = if plan.gaps.len() > 1 { plan.gaps[1] - plan.gaps[0] } else { 0.1 };
    let (g_lo, g_hi) = (plan.gaps[0] - 0.5 * dg, plan.gaps[plan.gaps.len() - 1] + 0.5 * dg);
    let overlay = || {
        vec![
            Series::new(
                "w/ℓ, equilibrium width",
                curves.iter().map(|c| (c.width, c.force)).collect(),
                Style::Dashed,
                PALETTE[1],
            ),
            Series::new(
                "paper: δ_min/ℓ = π/√𝓕",
                curves.iter().map(|c| (c.delta_min, c.force)).collect(),
                Style::Line,
                REFERENCE,
            ),
        ]
    };
    let values_of = |f: &dyn Fn(&Cell) -> f64| -> Vec<f64> {
        // Row-major with 𝓕 as the row.
        let mut v = Vec::with_capacity(cells.len());
        for k in 0..beams.len() {
            for g in 0..plan.gaps.len() {
                v.push(f(&cells[k * plan.gaps.len() + g]));
            }
        }
        v
    };
    let map = |title: &str, label: &str, values: Vec<f64>| HeatMap {
        title: title.into(),
        x: Axis::linear("δ/ℓ", g_lo, g_hi),
        y: Axis::log("𝓕 = Fℓ²/B", f_lo, f_hi),
        x_centers: plan.gaps.clone(),
        y_centers: forces.clone(),
        values,
        value_label: label.into(),
        value_range: (0.0, 1.0),
        overlay: overlay(),
        legend: LegendPosition::UpperRight,
    };
    let svg = plot::heat_maps(
        &[
            map(
                &format!("(d) passage success over {} launches", plan.launches),
                "success rate",
                values_of(&|c| c.success),
            ),
            map(
                &format!("still at the slit after {MAX_CONTACT} ℓ/V_f"),
                "stuck fraction",
                values_of(&|c| c.stuck as f64 / c.launches.max(1) as f64),
            ),
            map(
                "failed steps (left out of the rate)",
                "failed fraction",
                values_of(&|c| c.failed as f64 / c.launches.max(1) as f64),
            ),
        ],
        (2100, 560),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;

    Ok(())
}

/// The comparison with the paper.
fn comparison(regions: &Regions) -> Vec<Comparison> {
    let Regions { above_w, between, below_min, boundaries, ratio_median, .. } = regions;
    let ratio_median = *ratio_median;
    let mut comparison = Vec::new();
    comparison.push(Comparison::new(
        "passage success in the cells with δ > w/ℓ",
        "all trials above the equilibrium width pass (100 %)",
        Some(1.0),
        above_w.0,
        format!(
            "{} over {} cells ({} valid launches); a bucklebot wider than the slit's opening only by its \
             microbots' bodies (W = λ/3 wide, their rear ends splayed outward) can still touch the edges",
            if above_w.0 >= 0.95 { "agrees" } else { "differs" },
            above_w.2,
            above_w.1
        ),
    ));
    comparison.push(Comparison::new(
        "median over forces of (smallest δ/ℓ from which every wider slit passes ≥ 50 %) / (π/√𝓕)",
        "success down to δ/ℓ = π/√𝓕 (the smallest slit the microbots can bend the beam into)",
        Some(1.0),
        ratio_median,
        format!(
            "{}: per force {}",
            if (ratio_median - 1.0).abs() < 0.3 { "close" } else { "differs" },
            boundaries
                .iter()
                .map(|b| format!(
                    "𝓕 = {:.0}: {:.2} vs {:.2}",
                    b["force"].as_f64().unwrap_or(f64::NAN),
                    b["boundary_gap"].as_f64().unwrap_or(f64::NAN),
                    b["delta_min"].as_f64().unwrap_or(f64::NAN)
                ))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ));
    comparison.push(Comparison::new(
        "passage success in the cells with π/√𝓕 ≤ δ ≤ w/ℓ",
        "a sizable region below w/ℓ also sees significant success",
        None,
        between.0,
        format!("over {} cells ({} valid launches): narrower than the free bucklebot but wide enough for the buckled strut", between.2, between.1),
    ));
    comparison.push(Comparison::new(
        "passage success in the cells with δ < π/√𝓕",
        "predicted to bounce off (shaded region)",
        Some(0.0),
        below_min.0,
        format!(
            "{} over {} cells ({} valid launches)",
            if below_min.0 <= 0.05 { "agrees" } else { "differs" },
            below_min.2,
            below_min.1
        ),
    ));

    comparison
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let plan = Plan::new(ctx.quick);
    let config = EncounterConfig { max_contact: MAX_CONTACT, dt: DT, ..EncounterConfig::default() };
    let setup = setup(ctx, &plan, config)?;
    let launches = launch(ctx, &plan, &setup)?;
    let cells = cells(&plan, &setup, &launches)?;
    ctx.out.write_csv("passage.csv", &cells)?;
    let regions = regions(&setup.beams, &cells, &launches.rows);
    plot(ctx, &plan, &setup, &cells)?;
    let comparison = comparison(&regions);
    let Setup { beams, widths, setup_s, .. } = &setup;
    let Launches { results, rows, simulation_s, .. } = &launches;
    let Regions { above_w, between, below_min, boundaries, ratio_median, totals } = &regions;
    Ok(FigureReport {
        parameters: json!({
            "plan": plan,
            "seed": SEED,
            "encounter_config": config,
            "launch": "centre of mass 1 ℓ below the wall, on the gap's axis, heading straight at it; launches differ by their noise streams",
            "beams": beams,
            "beam_choice": "paper::beam_for_force: of the paper's three shims the one giving λ = L/ℓ closest to 0.3, ℓ rounded to a whole mm",
            "noise": "BodyParams::from_groups: rotational diffusion D_r = 1/τ (τ = 1.3 s) of the paper's microbot",
            "success": "passed / (launches − failed); stuck and folded launches count as not passed",
            "width": "collar-to-collar width of the steady bucklebot (elastica solve_steady at the beam's 𝓕 and λ)",
            "definitions": "bucklebot_sim::encounter module docs; docs/CONTACT.md, Walls and slits",
        }),
        solver: json!({
            "stepper_config": config.stepper,
            "step_report": super::step_report(results.iter().map(|e| e.tally())),
            "dt_l_over_vf": config.dt,
            "method": "Stepper::step (backward Euler, fixed step, fresh noise per step) with the slit as contact environment",
            "threads": rayon::current_num_threads(),
            "build_profile": super::build_profile(),
        }),
        results: json!({
            "success_above_width": above_w.0,
            "success_between": between.0,
            "success_below_delta_min": below_min.0,
            "boundary_ratio_median": ratio_median,
            "boundaries": boundaries,
            "outcomes": totals,
            "widths": widths,
            "steps": rows.iter().map(|r| r.steps).sum::<usize>(),
            "setup_time_s": setup_s,
            "simulation_time_s": simulation_s,
        }),
        comparison,
    })
}
