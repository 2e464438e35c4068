//! Fig. 2d: mean squared displacement versus time for a single microbot and for noisy bucklebots
//! at 𝓕 ≈ 40 and 𝓕 ≈ 1000, and (inset) the long-time MSD exponent versus 𝓕.
//!
//! **Noise (MODEL.md section 8).** Each microbot is an active Brownian particle: a random torque
//! that gives a *free* microbot rotational diffusion D_r = 1/τ with τ = 1.3 s, the paper's
//! reorientation time (`MicrobotSpec::paper`; this reading of τ is our calibration), no bias, no
//! translational noise. On a bucklebot each microbot draws from its own stream `(seed, run, body)`
//! and the beam resists its rotation.
//!
//! **Runs.** `bucklebot_experiments::ensembles` (the runs, and the observables beyond the MSD);
//! this figure chooses the ensembles, analyses them, writes the files and draws the plot. The single microbot is `bucklebot_microbot::abp::simulate_free` in SI (overdamped,
//! exact angle increments). A bucklebot is `bucklebot_sim::System::bucklebot` with
//! `BodyParams::from_groups`, on the physical beam [`paper::beam_for_force`] picks for the target
//! 𝓕 (≈ 40: the 0.191 mm shim, ℓ = 152 mm, λ = 0.296; ≈ 1000: the 0.102 mm shim, ℓ = 297 mm,
//! λ = 0.152), started from its noise-free steady arch (a deterministic release), given a noisy
//! burn-in, then stepped with `Stepper::step` at a fixed physical step (a step whose Newton solve
//! fails is split by the Brownian bridge of its kicks inside `Stepper::step`; such steps are
//! counted as `fallbacks`). Runs are independent tasks on rayon, each with its own stream, so the result does
//! not depend on the number of threads.
//!
//! **Observables.** The centre of mass (mean of the two microbot centres, as the paper tracks the
//! mid-point of the markers), sampled every few steps; the MSD is averaged over runs and starting
//! times (`bucklebot_microbot::observables::msd`); the long-time exponent is the least-squares
//! slope of ln MSD against ln t over a fixed window [5τ, 30 s] (the paper's "beyond 5τ"), with an
//! error bar from the scatter of the per-run exponents. The heading autocorrelation
//! ⟨cos(φ(t₀+t) − φ(t₀))⟩ (φ the direction of the summed microbot headings) gives a reorientation
//! time, and the fraction of samples with |e₀ + e₁|/2 < 1/2 (microbots far from parallel, e.g. the
//! S-shaped second mode) tells whether the arch is lost.
//!
//! Files: `msd.csv` (every curve, long format), `exponents.csv` (one row per ensemble),
//! `plot.svg` (MSD, inset exponent versus 𝓕, heading autocorrelation).

use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::{logspace, Result};
use crate::paper;
use crate::plot::{self, Axis, LegendPosition, Panel, Series, Style, PALETTE, REFERENCE};
use bucklebot_analytic::fit::power_law;
use bucklebot_microbot::abp::msd_closed_form;
use bucklebot_microbot::observables::{local_exponent, msd};
use bucklebot_microbot::MicrobotSpec;
use bucklebot_sim::StepperConfig;
use bucklebot_experiments::ensembles::{
    heading_correlation, lags_in_samples, mean_abs_turn_rate, one_over_e_time, reorientation_fit, simulate, steady_state, window_exponent,
    Ensemble, Kind, Microbots, Sampling, Trajectory, LOW_ALIGNMENT, RELEASE_TILT,
};
use nalgebra::Vector2;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;
use std::time::Instant;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig2d",
    description: "MSD versus time of a single noisy microbot and of bucklebots at 𝓕 ≈ 40 and 1000; inset: long-time MSD exponent versus 𝓕",
    run,
    sharded: true,
};

/// Seed of the figure's noise streams (ensemble k uses `SEED + k`, run r its stream `(.., r, body)`).
const SEED: u64 = 0x2d00;
/// Target 𝓕 of the two bucklebot curves.
const MAIN_FORCES: [f64; 2] = [40.0, 1000.0];
/// Sizes of the computation.
#[derive(Debug, Clone, Serialize)]
struct Plan {
    /// Time step, s.
    dt_s: f64,
    /// A sample every this many steps.
    sample_every: usize,
    /// Noisy burn-in before recording, s.
    burn_in_s: f64,
    /// Length of the recorded trajectories of the three main curves, s.
    main_duration_s: f64,
    /// Runs per bucklebot main curve.
    main_runs: usize,
    /// Runs of the single microbot.
    single_runs: usize,
    /// Range of the lags, s (log-spaced).
    lag_range_s: (f64, f64),
    /// Number of lags (before rounding to whole samples and removing duplicates).
    lags: usize,
    /// Target 𝓕 of the inset.
    inset_forces: Vec<f64>,
    /// Runs per inset point.
    inset_runs: usize,
    /// Length of the inset trajectories, s.
    inset_duration_s: f64,
    /// Fit window of the long-time exponent, s.
    window_s: (f64, f64),
}

impl Plan {
    fn new(quick: bool, tau: f64) -> Self {
        if quick {
            Self {
                dt_s: 5e-3,
                sample_every: 4,
                burn_in_s: 1.0,
                main_duration_s: 12.0,
                main_runs: 4,
                single_runs: 16,
                lag_range_s: (0.05, 6.0),
                lags: 16,
                inset_forces: vec![10.0, 100.0, 1000.0],
                inset_runs: 2,
                inset_duration_s: 12.0,
                window_s: (1.0, 6.0),
            }
        } else {
            Self {
                dt_s: 2e-3,
                sample_every: 5,
                burn_in_s: 2.0,
                main_duration_s: 72.0,
                main_runs: 64,
                single_runs: 200,
                lag_range_s: (0.05, 60.0),
                lags: 32,
                inset_forces: logspace(10.0, 2000.0, 10),
                inset_runs: 10,
                inset_duration_s: 40.0,
                window_s: (5.0 * tau, 30.0),
            }
        }
    }

    fn sampling(&self) -> Sampling {
        Sampling { dt_s: self.dt_s, sample_every: self.sample_every, burn_in_s: self.burn_in_s }
    }

    fn sample_s(&self) -> f64 {
        self.sampling().sample_s()
    }
}

/// One row of `msd.csv`.
#[derive(Debug, Clone, Serialize)]
struct MsdRow {
    curve: String,
    role: &'static str,
    force: Option<f64>,
    lag_s: f64,
    msd_mm2: f64,
    msd_stderr_mm2: f64,
    local_exponent: f64,
    heading_correlation: f64,
    /// Single microbot: the active-Brownian closed form; bucklebot: the noise-free ballistic
    /// (V_ss t)² with V_ss = V_f sin ψ_ss.
    reference_mm2: f64,
    samples: usize,
}

/// One row of `exponents.csv`.
#[derive(Debug, Clone, Serialize)]
struct ExponentRow {
    curve: String,
    role: &'static str,
    force: Option<f64>,
    lambda: Option<f64>,
    thickness_mm: Option<f64>,
    length_mm: Option<f64>,
    runs: usize,
    duration_s: f64,
    exponent: f64,
    exponent_stderr: f64,
    window_lo_s: f64,
    window_hi_s: f64,
    v_over_vf_mean: f64,
    v_over_vf_steady: Option<f64>,
    low_alignment_fraction: f64,
    s_shape_fraction: f64,
    reorientation_time_1e_s: Option<f64>,
    reorientation_time_fit_s: f64,
    msd_at_max_lag_mm2: f64,
    max_lag_s: f64,
    fallbacks: usize,
    /// Mean |φ(t + 1 s) − φ(t)| / 1 s of the heading φ (unwrapped), rad/s: a steady rotation at ω
    /// gives |ω|, a diffusing heading √(4D/π s) (the "mean |ω|" of the 𝓕 ≈ 1000 curve).
    mean_abs_turn_rate_rad_s: f64,
}

/// An analysed ensemble.
struct Curve {
    t: Vec<f64>,
    points: Vec<bucklebot_microbot::observables::MsdPoint>,
    exponents: Vec<f64>,
    correlation: Vec<f64>,
    row: ExponentRow,
}


fn analyse(ensemble: &Ensemble, trajectories: &[Trajectory], plan: &Plan, bot: &MicrobotSpec) -> Result<Curve> {
    let sample_s = plan.sample_s();
    let n = trajectories.iter().map(|t| t.positions_mm.len()).min().unwrap_or(0);
    let lags = lags_in_samples(plan.lag_range_s, plan.lags, sample_s, n.saturating_sub(1));
    let positions: Vec<Vec<Vector2<f64>>> = trajectories.iter().map(|t| t.positions_mm.clone()).collect();
    let points = msd(&positions, &lags);
    let t: Vec<f64> = lags.iter().map(|&k| k as f64 * sample_s).collect();
    let m: Vec<f64> = points.iter().map(|p| p.msd).collect();
    let exponents = local_exponent(&t, &m)?;
    let correlation: Vec<f64> = lags.iter().map(|&k| heading_correlation(trajectories, k)).collect();
    let exponent = window_exponent(&t, &m, plan.window_s);
    let per_run: Vec<f64> = positions
        .iter()
        .map(|p| {
            let mm: Vec<f64> = msd(std::slice::from_ref(p), &lags).iter().map(|q| q.msd).collect();
            window_exponent(&t, &mm, plan.window_s)
        })
        .filter(|e| e.is_finite())
        .collect();
    let exponent_stderr = if per_run.len() > 1 {
        let mean = per_run.iter().sum::<f64>() / per_run.len() as f64;
        let var = per_run.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (per_run.len() - 1) as f64;
        (var / per_run.len() as f64).sqrt()
    } else {
        f64::NAN
    };
    let (mut speed_sum, mut speed_count) = (0.0, 0usize);
    for traj in trajectories {
        for w in traj.positions_mm.windows(2) {
            speed_sum += (w[1] - w[0]).norm() / sample_s;
            speed_count += 1;
        }
    }
    let v_f_mm_s = bot.free_speed_m_s * 1e3;
    let samples_total: usize = trajectories.iter().map(|t| t.headings.len()).sum();
    let low: usize = trajectories.iter().map(|t| t.low_alignment).sum();
    let (beam, v_ss) = match &ensemble.kind {
        Kind::Single => (None, None),
        Kind::Bucklebot { beam, v_over_vf_steady, .. } => (Some(beam), Some(*v_over_vf_steady)),
    };
    let row = ExponentRow {
        curve: ensemble.label.clone(),
        role: ensemble.role,
        force: ensemble.force(),
        lambda: beam.map(|b| b.groups.lambda),
        thickness_mm: beam.map(|b| b.thickness_m * 1e3),
        length_mm: beam.map(|b| b.length_m * 1e3),
        runs: trajectories.len(),
        duration_s: ensemble.duration_s,
        exponent,
        exponent_stderr,
        window_lo_s: plan.window_s.0,
        window_hi_s: plan.window_s.1,
        v_over_vf_mean: speed_sum / speed_count.max(1) as f64 / v_f_mm_s,
        v_over_vf_steady: v_ss,
        low_alignment_fraction: low as f64 / samples_total.max(1) as f64,
        s_shape_fraction: trajectories.iter().map(|t| t.s_shape).sum::<usize>() as f64 / samples_total.max(1) as f64,
        reorientation_time_1e_s: one_over_e_time(&t, &correlation),
        reorientation_time_fit_s: reorientation_fit(&t, &correlation),
        msd_at_max_lag_mm2: m.last().copied().unwrap_or(f64::NAN),
        max_lag_s: t.last().copied().unwrap_or(f64::NAN),
        fallbacks: trajectories.iter().map(|t| t.fallbacks).sum(),
        mean_abs_turn_rate_rad_s: mean_abs_turn_rate(trajectories, sample_s, 1.0),
    };
    Ok(Curve { t, points, exponents, correlation, row })
}

/// The ensembles: the single microbot, the two main bucklebots, the inset; and the time their
/// setup took (the bucklebots' steady states).
fn ensembles(plan: &Plan) -> Result<(Vec<Ensemble>, f64)> {
    let setup_start = Instant::now();
    let mut ensembles = vec![Ensemble {
        label: "single microbot".into(),
        role: "main",
        kind: Kind::Single,
        runs: plan.single_runs,
        duration_s: plan.main_duration_s,
        seed: SEED,
        microbots: Microbots::IDENTICAL,
    }];
    let targets: Vec<(f64, &'static str)> = MAIN_FORCES
        .iter()
        .map(|&f| (f, "main"))
        .chain(plan.inset_forces.iter().map(|&f| (f, "inset")))
        .collect();
    let bucklebots = targets
        .par_iter()
        .map(|&(target, role)| -> Result<Ensemble> {
            let beam = paper::beam_for_force(target)?;
            let g = beam.groups;
            let (steady, psi, v) = steady_state(g.force, g.lambda)?;
            let (runs, duration_s) =
                if role == "main" { (plan.main_runs, plan.main_duration_s) } else { (plan.inset_runs, plan.inset_duration_s) };
            Ok(Ensemble {
                label: format!("bucklebot 𝓕 = {:.0}", g.force),
                role,
                kind: Kind::Bucklebot { beam, steady: Box::new(steady), psi_steady: psi, v_over_vf_steady: v },
                runs,
                duration_s,
                seed: 0,
                microbots: Microbots::IDENTICAL,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    ensembles.extend(bucklebots);
    for (k, e) in ensembles.iter_mut().enumerate() {
        e.seed = SEED + k as u64;
    }
    let setup_s = setup_start.elapsed().as_secs_f64();

    Ok((ensembles, setup_s))
}

/// The trajectories of every ensemble's runs, in run order, and what it cost.
struct Runs {
    by_ensemble: Vec<Vec<(usize, Trajectory)>>,
    bucklebot_steps: usize,
    simulation_s: f64,
}

/// All runs of all ensembles as one parallel job, longest first.
fn simulate_all(ctx: &Ctx, ensembles: &[Ensemble], plan: &Plan, bot: &MicrobotSpec) -> Result<Runs> {
    let mut tasks: Vec<(usize, usize)> =
        ensembles.iter().enumerate().flat_map(|(k, e)| (0..e.runs).map(move |r| (k, r))).collect();
    let cost = |k: usize| match ensembles[k].kind {
        Kind::Single => 0.0,
        Kind::Bucklebot { .. } => ensembles[k].duration_s,
    };
    tasks.sort_by(|a, b| cost(b.0).total_cmp(&cost(a.0)));
    let sim_start = Instant::now();
    let results: Vec<((usize, usize), Trajectory)> = ctx.runs("fig2d runs", &tasks, |&(k, r), progress| {
        let traj =
            simulate(&ensembles[k], r, &plan.sampling(), bot).map_err(|e| format!("{} run {r}: {e}", ensembles[k].label))?;
        progress.inc(1);
        Ok(((k, r), traj))
    })?;
    let simulation_s = sim_start.elapsed().as_secs_f64();
    let mut by_ensemble: Vec<Vec<(usize, Trajectory)>> = vec![Vec::new(); ensembles.len()];
    for ((k, r), traj) in results {
        by_ensemble[k].push((r, traj));
    }
    let bucklebot_steps: usize = by_ensemble
        .iter()
        .zip(ensembles)
        .filter(|(_, e)| matches!(e.kind, Kind::Bucklebot { .. }))
        .flat_map(|(runs, _)| runs.iter().map(|(_, t)| t.steps))
        .sum();

    Ok(Runs { by_ensemble, bucklebot_steps, simulation_s })
}

/// Every ensemble analysed (in the ensembles' order), `msd.csv` and `exponents.csv`; the
/// exponent rows and the time the analysis took.
fn analyse_all(
    ctx: &Ctx,
    ensembles: &[Ensemble],
    runs: &mut Runs,
    plan: &Plan,
    bot: &MicrobotSpec,
) -> Result<(Vec<Curve>, Vec<ExponentRow>, f64)> {
    let analysis_start = Instant::now();
    let curves = ensembles
        .par_iter()
        .zip(runs.by_ensemble.par_iter_mut())
        .map(|(e, runs)| {
            runs.sort_by_key(|(r, _)| *r);
            let trajectories: Vec<Trajectory> = runs.drain(..).map(|(_, t)| t).collect();
            analyse(e, &trajectories, plan, bot)
        })
        .collect::<Result<Vec<_>>>()?;
    let analysis_s = analysis_start.elapsed().as_secs_f64();

    // msd.csv and exponents.csv.
    let mut msd_rows = Vec::new();
    for (e, c) in ensembles.iter().zip(&curves) {
        for (i, p) in c.points.iter().enumerate() {
            let t = c.t[i];
            let reference = match &e.kind {
                Kind::Single => msd_closed_form(t, bot.free_speed_m_s, bot.rot_diffusion_per_s, 0.0) * 1e6,
                Kind::Bucklebot { v_over_vf_steady, .. } => (v_over_vf_steady * bot.free_speed_m_s * 1e3 * t).powi(2),
            };
            msd_rows.push(MsdRow {
                curve: e.label.clone(),
                role: e.role,
                force: e.force(),
                lag_s: t,
                msd_mm2: p.msd,
                msd_stderr_mm2: p.stderr,
                local_exponent: c.exponents[i],
                heading_correlation: c.correlation[i],
                reference_mm2: reference,
                samples: p.samples,
            });
        }
    }
    ctx.out.write_csv("msd.csv", &msd_rows)?;
    let rows: Vec<ExponentRow> = curves.iter().map(|c| c.row.clone()).collect();
    ctx.out.write_csv("exponents.csv", &rows)?;

    Ok((curves, rows, analysis_s))
}

/// The single microbot against its closed form: its exponents over the paper's window τ–10τ
/// (simulated and closed form) and over the whole range, and how far its MSD is from the closed
/// form (relative, at most and up to τ; in standard errors beyond τ).
struct SingleCheck {
    closed: Vec<f64>,
    window: (f64, f64),
    exponent_paper_window: f64,
    closed_exponent_paper_window: f64,
    max_rel_error: f64,
    short_rel: f64,
    long_sigma: f64,
    whole_range_fit: f64,
}

fn single_check(single: &Curve, bot: &MicrobotSpec, tau: f64) -> SingleCheck {
    let closed: Vec<f64> =
        single.t.iter().map(|&t| msd_closed_form(t, bot.free_speed_m_s, bot.rot_diffusion_per_s, 0.0) * 1e6).collect();
    let single_window = (tau, 10.0 * tau);
    let single_msd: Vec<f64> = single.points.iter().map(|p| p.msd).collect();
    let single_exponent_paper_window = window_exponent(&single.t, &single_msd, single_window);
    let closed_exponent_paper_window = window_exponent(&single.t, &closed, single_window);
    let single_max_rel_error = single
        .points
        .iter()
        .zip(&closed)
        .map(|(p, c)| (p.msd - c).abs() / c)
        .fold(0.0f64, f64::max);
    // Short lags: the scheme's weak error (relative, below D_r Δt/2) shows against a tiny
    // statistical error; long lags: statistics.
    let single_short_rel = single
        .points
        .iter()
        .zip(&closed)
        .zip(&single.t)
        .filter(|(_, &t)| t <= tau)
        .map(|((p, c), _)| (p.msd - c).abs() / c)
        .fold(0.0f64, f64::max);
    let single_long_sigma = single
        .points
        .iter()
        .zip(&closed)
        .zip(&single.t)
        .filter(|((p, _), &t)| t > tau && p.stderr > 0.0)
        .map(|((p, c), _)| (p.msd - c).abs() / p.stderr)
        .fold(0.0f64, f64::max);
    // A power law over the whole lag range, for reference.
    let whole_range_fit = power_law(&single.t, &single_msd).map(|(_, b)| b).unwrap_or(f64::NAN);

    SingleCheck {
        closed,
        window: single_window,
        exponent_paper_window: single_exponent_paper_window,
        closed_exponent_paper_window,
        max_rel_error: single_max_rel_error,
        short_rel: single_short_rel,
        long_sigma: single_long_sigma,
        whole_range_fit,
    }
}

/// The three panels: MSD, the inset's exponents, the heading autocorrelation.
fn plot(ctx: &Ctx, plan: &Plan, curves: &[Curve], check: &SingleCheck, tau: f64) -> Result<()> {
    let (single, main40, main1000) = (&curves[0], &curves[1], &curves[2]);
    let inset: Vec<&Curve> = curves.iter().filter(|c| c.row.role == "inset").collect();
    let closed = &check.closed;
    let (t_lo, t_hi) = (plan.lag_range_s.0 * 0.8, plan.lag_range_s.1 * 1.25);
    let msd_max = curves.iter().flat_map(|c| c.points.iter().map(|p| p.msd)).fold(0.0f64, f64::max) * 3.0;
    let msd_min = curves.iter().flat_map(|c| c.points.iter().map(|p| p.msd)).filter(|v| *v > 0.0).fold(f64::INFINITY, f64::min) / 3.0;
    let curve_points = |c: &Curve| -> Vec<(f64, f64)> { c.t.iter().zip(&c.points).map(|(&t, p)| (t, p.msd)).collect() };
    let mut msd_series = vec![
        Series::new("single microbot", curve_points(single), Style::Points, PALETTE[0]),
        Series::new(
            format!("single, closed form (D_r = 1/{tau} s)"),
            single.t.iter().copied().zip(closed.iter().copied()).collect(),
            Style::Line,
            PALETTE[0],
        ),
    ];
    for (i, c) in [main40, main1000].iter().enumerate() {
        let f = c.row.force.unwrap_or(f64::NAN);
        msd_series.push(Series::new(format!("bucklebot 𝓕 = {f:.0}"), curve_points(c), Style::Points, PALETTE[1 + i]));
    }
    // Guides: t² through the 𝓕 ≈ 40 curve at its first lag, t¹ through the single microbot's last.
    if let (Some(p), Some(&t0)) = (main40.points.first(), main40.t.first()) {
        let a = p.msd / (t0 * t0);
        msd_series.push(Series::new("∝ t²", vec![(t_lo, a * t_lo * t_lo), (t_hi, a * t_hi * t_hi)], Style::Dashed, REFERENCE));
    }
    if let (Some(p), Some(&t1)) = (single.points.last(), single.t.last()) {
        let a = p.msd / t1;
        msd_series.push(Series::new("∝ t", vec![(1.0, a), (t_hi, a * t_hi)], Style::Dashed, PALETTE[4]));
    }
    let mut inset_series = vec![Series::new(
        "inset ensembles",
        inset.iter().filter_map(|c| c.row.force.map(|f| (f, c.row.exponent))).collect(),
        Style::Points,
        PALETTE[2],
    )];
    inset_series.push(Series::new(
        "main curves",
        [main40, main1000].iter().filter_map(|c| c.row.force.map(|f| (f, c.row.exponent))).collect(),
        Style::Points,
        PALETTE[1],
    ));
    for c in inset.iter().chain([main40, main1000].iter()) {
        if let (Some(f), true) = (c.row.force, c.row.exponent_stderr.is_finite()) {
            let (e, s) = (c.row.exponent, c.row.exponent_stderr);
            inset_series.push(Series {
                label: None,
                points: vec![(f, e - s), (f, e + s)],
                style: Style::Line,
                color: if c.row.role == "inset" { PALETTE[2] } else { PALETTE[1] },
            });
        }
    }
    let (f_lo, f_hi) = (5.0, 4000.0);
    inset_series.push(Series::new("paper: ballistic, 2 (10 < 𝓕 < 600)", vec![(10.0, 2.0), (600.0, 2.0)], Style::Line, REFERENCE));
    inset_series.push(Series::new("paper: single microbot, 1.4", vec![(f_lo, 1.4), (f_hi, 1.4)], Style::Line, PALETTE[5]));
    inset_series.push(Series::new(
        format!("single microbot, {:.2}", single.row.exponent),
        vec![(f_lo, single.row.exponent), (f_hi, single.row.exponent)],
        Style::Dashed,
        PALETTE[0],
    ));
    let mut corr_series = Vec::new();
    for (i, c) in [single, main40, main1000].iter().enumerate() {
        let label = match c.row.force {
            None => "single microbot".to_string(),
            Some(f) => format!("bucklebot 𝓕 = {f:.0}"),
        };
        corr_series.push(Series::new(label, c.t.iter().copied().zip(c.correlation.iter().copied()).collect(), Style::Line, PALETTE[i]));
    }
    corr_series.push(Series::new(
        "e^(−t/τ), τ = 1.3 s (paper's τ)",
        logspace(t_lo, t_hi, 60).into_iter().map(|t| (t, (-t / tau).exp())).collect(),
        Style::Dashed,
        REFERENCE,
    ));
    let svg = plot::line_panels(
        &[
            Panel {
                title: "(d) mean squared displacement".into(),
                x: Axis::log("t (s)", t_lo, t_hi),
                y: Axis::log("MSD (mm²)", msd_min, msd_max),
                series: msd_series,
                legend: LegendPosition::UpperLeft,
            },
            Panel {
                title: format!("inset: MSD exponent over {:.1}–{:.0} s", plan.window_s.0, plan.window_s.1),
                x: Axis::log("𝓕 = Fℓ²/B", f_lo, f_hi),
                y: Axis::linear("exponent", 0.8, 2.2),
                series: inset_series,
                legend: LegendPosition::LowerLeft,
            },
            Panel {
                title: "heading autocorrelation".into(),
                x: Axis::log("t (s)", t_lo, t_hi),
                y: Axis::linear("⟨cos Δφ⟩", -0.1, 1.05),
                series: corr_series,
                legend: LegendPosition::LowerLeft,
            },
        ],
        (1650, 520),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;

    Ok(())
}

/// The single microbot against the paper: its reorientation time and its MSD exponent.
fn single_comparisons(plan: &Plan, single: &Curve, check: &SingleCheck, bot: &MicrobotSpec) -> Vec<Comparison> {
    let mut comparison = Vec::new();
    comparison.push(Comparison::new(
        "single microbot reorientation time τ, s (fit of ⟨cos Δψ⟩ = e^(−t/τ))",
        "τ ≈ 1.3 s",
        Some(1.3),
        single.row.reorientation_time_fit_s,
        format!(
            "agrees by construction: the noise is calibrated as D_r = 1/τ with the paper's τ (the \
             simulated heading correlation recovers it; 1/e time {})",
            single.row.reorientation_time_1e_s.map_or("not reached".to_string(), |t| format!("{t:.2} s"))
        ),
    ));
    comparison.push(Comparison::new(
        format!("single microbot MSD exponent over τ–10τ ({:.1}–{:.0} s)", check.window.0, check.window.1),
        "long-term MSD ∝ t^1.4",
        Some(1.4),
        check.exponent_paper_window,
        format!(
            "an active Brownian particle has no single exponent: its local exponent falls from 2 \
             (t ≪ τ) to 1 (t ≫ τ). Over τ–10τ the slope is {:.2} (closed form {:.2}), close to \
             the paper's 1.4; over the bucklebots' window {:.1}–{:.0} s it is {:.2}, over the whole \
             range {:.2}. The simulated MSD matches the closed form: within {:.2} % up to τ (the \
             scheme's known weak bias, D_r Δt/3 = {:.2} % at long lags, plus statistics) and \
             within {:.1} standard errors beyond (at most {:.0} % at the longest lags, where few independent displacements remain)",
            check.exponent_paper_window,
            check.closed_exponent_paper_window,
            plan.window_s.0,
            plan.window_s.1,
            single.row.exponent,
            check.whole_range_fit,
            100.0 * check.short_rel,
            100.0 / 3.0 * bot.rot_diffusion_per_s * plan.dt_s,
            check.long_sigma,
            100.0 * check.max_rel_error
        ),
    ));
    comparison
}

/// The comparison with the paper.
fn comparison(plan: &Plan, curves: &[Curve], check: &SingleCheck, bot: &MicrobotSpec, ratio: f64) -> Vec<Comparison> {
    let (single, main40, main1000) = (&curves[0], &curves[1], &curves[2]);
    let mut comparison = single_comparisons(plan, single, check, bot);
    let inset: Vec<&Curve> = curves.iter().filter(|c| c.row.role == "inset").collect();
    let in_range: Vec<&ExponentRow> =
        inset.iter().map(|c| &c.row).filter(|r| r.force.is_some_and(|f| f > 10.0 && f < 600.0)).collect();
    let (in_min, in_max) = in_range.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
        (lo.min(r.exponent), hi.max(r.exponent))
    });
    let r40 = &main40.row;
    comparison.push(Comparison::new(
        format!("bucklebot 𝓕 = {:.1} MSD exponent over {:.1}–{:.0} s (beyond 5τ)", r40.force.unwrap_or(f64::NAN), plan.window_s.0, plan.window_s.1),
        "ballistic, MSD ∝ t² beyond 5τ",
        Some(2.0),
        r40.exponent,
        format!(
            "{}: the arch's heading barely decorrelates (⟨cos Δφ⟩ = {:.3} at {:.0} s; fitted reorientation \
             time {:.0} s ≫ τ), the mean speed is {:.3} V_f (steady {:.3}) and the arch is never lost \
             (low-alignment fraction {:.1e}); exponent ± {:.3}",
            if (r40.exponent - 2.0).abs() < 0.05 { "agrees" } else { "differs" },
            main40.correlation.last().copied().unwrap_or(f64::NAN),
            r40.max_lag_s,
            r40.reorientation_time_fit_s,
            r40.v_over_vf_mean,
            r40.v_over_vf_steady.unwrap_or(f64::NAN),
            r40.low_alignment_fraction,
            r40.exponent_stderr
        ),
    ));
    comparison.push(Comparison::new(
        "smallest inset MSD exponent for 10 < 𝓕 < 600",
        "exponent ≈ 2 for 10 < 𝓕 < 600",
        Some(2.0),
        in_min,
        format!(
            "{}: over the {} inset points in 10 < 𝓕 < 600 the exponent is {:.3}–{:.3} (runs of {:.0} s, \
             {} per point; exponents.csv)",
            if in_min > 1.9 { "agrees" } else { "partly: the lowest points fall below 1.9" },
            in_range.len(),
            in_min,
            in_max,
            plan.inset_duration_s,
            plan.inset_runs
        ),
    ));
    let r1000 = &main1000.row;
    let trend: Vec<String> = inset
        .iter()
        .map(|c| &c.row)
        .filter(|r| r.force.is_some_and(|f| f >= 300.0))
        .map(|r| {
            format!(
                "𝓕 = {:.0}: {:.2} ± {:.2} (arch lost {:.1} %, S-shaped {:.1} %)",
                r.force.unwrap_or(f64::NAN),
                r.exponent,
                r.exponent_stderr,
                100.0 * r.low_alignment_fraction,
                100.0 * r.s_shape_fraction
            )
        })
        .collect();
    let verdict = if ratio > 30.0 {
        "agrees in order of magnitude"
    } else if ratio > 1.5 {
        "the direction agrees, the size does not: our model covers less area at high 𝓕, but only by this factor, not 100×"
    } else {
        "does not reproduce the drop"
    };
    comparison.push(Comparison::new(
        format!(
            "MSD ratio 𝓕 = {:.0} / 𝓕 = {:.0} at the longest lag ({:.0} s)",
            r40.force.unwrap_or(f64::NAN),
            r1000.force.unwrap_or(f64::NAN),
            r40.max_lag_s
        ),
        "𝓕 ≈ 1000 covers two orders of magnitude less area",
        Some(100.0),
        ratio,
        format!(
            "{verdict}. What we see is the mechanism the paper names, much weakened: on soft beams the \
             microbots' random torques turn the whole structure (fitted reorientation time {:.1} s at \
             𝓕 = {:.0} vs {:.0} s at 𝓕 = {:.0}) and now and then push the beam out of the arch into \
             the S-shape, whose microbots push against each other (arch lost in {:.2} % of the \
             samples, S-shaped {:.2} %); the mean speed stays {:.3} V_f and the exponent falls only \
             to {:.2} ± {:.2}. Inset from 𝓕 = 300: {}. The paper's bucklebots past 𝓕 ≈ 600 sit in the \
             second and higher modes and rotate while translating slowly; in our model the first-mode \
             arch is a stable steady state at every 𝓕 and the calibrated noise (D_r = 1/1.3 s, the \
             free microbot's) leaves it only briefly. The sweep in docs/STABILITY.md (example \
             spread_sweep) rules out the microbots' spread (it lowers the ratio, and at the paper's \
             ±15 % the 𝓕 ≈ 40 bucklebot is no longer ballistic) and finds the ratio near 100 with the \
             microbots' D_r about 8 times the calibrated one (8 times the random torque's variance), \
             which the paper does not give; a rotational drag 2.8 times the paper's, which would \
             carry that torque with the free microbot's D_r kept, gives only about 14",
            r1000.reorientation_time_fit_s,
            r1000.force.unwrap_or(f64::NAN),
            r40.reorientation_time_fit_s,
            r40.force.unwrap_or(f64::NAN),
            100.0 * r1000.low_alignment_fraction,
            100.0 * r1000.s_shape_fraction,
            r1000.v_over_vf_mean,
            r1000.exponent,
            r1000.exponent_stderr,
            if trend.is_empty() { "no points".to_string() } else { trend.join("; ") }
        ),
    ));
    comparison.push(Comparison::new(
        format!("bucklebot 𝓕 = {:.0} MSD exponent over {:.1}–{:.0} s", r1000.force.unwrap_or(f64::NAN), plan.window_s.0, plan.window_s.1),
        "past 𝓕 ≈ 600: slower, rotating, far from ballistic (exponent read from the inset below 2)",
        None,
        r1000.exponent,
        format!(
            "below 2 as in the paper ({:.2} ± {:.2}), but the paper's number is not printed; see the \
             MSD ratio entry for why the drop is weaker",
            r1000.exponent, r1000.exponent_stderr
        ),
    ));

    comparison
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let bot = paper::microbot();
    let tau = 1.0 / bot.rot_diffusion_per_s;
    let plan = Plan::new(ctx.quick, tau);
    let (ensembles, setup_s) = ensembles(&plan)?;
    let mut runs = simulate_all(ctx, &ensembles, &plan, &bot)?;
    let (curves, rows, analysis_s) = analyse_all(ctx, &ensembles, &mut runs, &plan, &bot)?;
    let (simulation_s, bucklebot_steps) = (runs.simulation_s, runs.bucklebot_steps);
    let check = single_check(&curves[0], &bot, tau);
    let main40 = &curves[1];
    let main1000 = &curves[2];
    let ratio = main40.row.msd_at_max_lag_mm2 / main1000.row.msd_at_max_lag_mm2;
    let inset: Vec<&Curve> = curves.iter().filter(|c| c.row.role == "inset").collect();
    let in_range: Vec<&ExponentRow> =
        inset.iter().map(|c| &c.row).filter(|r| r.force.is_some_and(|f| f > 10.0 && f < 600.0)).collect();
    let (in_min, in_max) = in_range.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
        (lo.min(r.exponent), hi.max(r.exponent))
    });

    plot(ctx, &plan, &curves, &check, tau)?;
    let comparison = comparison(&plan, &curves, &check, &bot, ratio);
    let sample_s = plan.sample_s();
    let beams: Vec<serde_json::Value> = ensembles
        .iter()
        .filter_map(|e| match &e.kind {
            Kind::Bucklebot { beam, psi_steady, v_over_vf_steady, .. } => Some(json!({
                "curve": e.label, "role": e.role, "beam": beam,
                "psi_steady": psi_steady, "v_over_vf_steady": v_over_vf_steady,
                "dt_t_o": plan.dt_s / beam.groups.t_overdamped_s,
                "dt_l_over_vf": plan.dt_s / beam.travel_time_s,
                "beam_drag_time_s": StepperConfig::default().beam_drag * beam.groups.t_overdamped_s,
            })),
            Kind::Single => None,
        })
        .collect();
    let total_steps: usize = bucklebot_steps;
    Ok(FigureReport {
        parameters: json!({
            "microbot": bot,
            "plan": plan,
            "sample_interval_s": sample_s,
            "main_forces_target": MAIN_FORCES,
            "seed": SEED,
            "ensembles": ensembles.iter().map(|e| json!({ "curve": e.label, "role": e.role, "runs": e.runs, "duration_s": e.duration_s, "seed": e.seed, "force": e.force() })).collect::<Vec<_>>(),
            "beams": beams,
            "beam_choice": "paper::beam_for_force: of the paper's three shims the one giving λ = L/ℓ closest to 0.3, ℓ rounded to a whole mm",
            "noise": {
                "model": "active Brownian microbots: a random torque giving a free microbot rotational diffusion D_r exactly; no bias (ω_b = 0), no translational noise",
                "calibration": "D_r = 1/τ with τ = 1.3 s, the paper's single-microbot reorientation time (MicrobotSpec::paper); on the bucklebot D_r T_o enters as BodyParams::rot_diffusion (BodyParams::from_groups)",
                "rot_diffusion_per_s": bot.rot_diffusion_per_s,
                "streams": "NoiseStream (seed, run, body): ensemble k uses seed SEED + k",
            },
            "single_microbot": "bucklebot_microbot::abp::simulate_free in SI (overdamped ABP), not System::single",
            "center_of_mass": "mean of the two microbot centres (the paper tracks the mid-point of the markers)",
            "initial_state": format!("the noise-free steady arch (release from tilt {RELEASE_TILT} rad, 40 ℓ/V_f), then a noisy burn-in of {} s", plan.burn_in_s),
            "exponent": "least-squares slope of ln MSD vs ln t over the window (lags in it); error: standard error of the per-run slopes",
            "reorientation_time": "fit of ⟨cos Δφ⟩ = e^(−t/τ) over lags with ⟨cos Δφ⟩ > 0.05 (least squares of ln C through the origin); also the first 1/e crossing",
            "low_alignment": LOW_ALIGNMENT,
        }),
        solver: json!({
            "stepper_config": StepperConfig::default(),
            "method": "Stepper::step (backward Euler, monolithic Newton) at a fixed physical step with fresh noise per step; a failed Newton solve is split by the Brownian bridge of the step's kicks (Stepper::bridged_steps, reported as fallbacks)",
            "dt_s": plan.dt_s,
            "dt_choice": "2 ms (checked once during development, not recomputed here): 1 ms gives the same MSD at 𝓕 ≈ 1000 within the statistical error (64 runs × 20 s: MSD(10 s) 1.43 ± 0.04 vs 1.41 ± 0.04 m², same heading correlation); 𝓕 ≈ 40 is insensitive even at 5 ms",
            "threads": rayon::current_num_threads(),
            "build_profile": super::build_profile(),
        }),
        results: json!({
            "curves": rows,
            "single_exponent_tau_to_10tau": check.exponent_paper_window,
            "single_exponent_tau_to_10tau_closed_form": check.closed_exponent_paper_window,
            "single_exponent_whole_range": check.whole_range_fit,
            "single_max_relative_error_vs_closed_form": check.max_rel_error,
            "single_max_relative_error_up_to_tau": check.short_rel,
            "single_max_deviation_in_stderr_beyond_tau": check.long_sigma,
            "msd_ratio_40_over_1000_at_max_lag": ratio,
            "mean_abs_turn_rate_rad_s": { "f40": main40.row.mean_abs_turn_rate_rad_s, "f1000": main1000.row.mean_abs_turn_rate_rad_s },
            "inset_exponent_range_10_to_600": [in_min, in_max],
            "bucklebot_steps": total_steps,
            "fallbacks": rows.iter().map(|r| r.fallbacks).sum::<usize>(),
            "setup_time_s": setup_s,
            "simulation_time_s": simulation_s,
            "analysis_time_s": analysis_s,
            "microseconds_per_bucklebot_step_per_thread": simulation_s * rayon::current_num_threads() as f64 / total_steps.max(1) as f64 * 1e6,
        }),
        comparison,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reorientation_of_an_exponential() {
        let t: Vec<f64> = logspace(0.05, 20.0, 30);
        let c: Vec<f64> = t.iter().map(|&x| (-x / 1.3).exp()).collect();
        assert!((reorientation_fit(&t, &c) - 1.3).abs() < 1e-12);
        let e = one_over_e_time(&t, &c).unwrap_or(f64::NAN);
        assert!((e - 1.3).abs() < 1e-9, "{e}");
        assert!(one_over_e_time(&t, &vec![1.0; t.len()]).is_none());
    }

    #[test]
    fn window_exponent_of_a_power_law() {
        let t: Vec<f64> = logspace(0.05, 60.0, 30);
        let m: Vec<f64> = t.iter().map(|&x| 3.0 * x.powf(1.7)).collect();
        assert!((window_exponent(&t, &m, (6.5, 30.0)) - 1.7).abs() < 1e-12);
        assert!(window_exponent(&t, &m, (100.0, 200.0)).is_nan());
    }
}
