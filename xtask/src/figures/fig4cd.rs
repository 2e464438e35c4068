//! Fig. 4c–d: "storing" a room. A bucklebot at 𝓕 ≈ 380 and, for contrast, two free microbots
//! among the 50 movable discs of `worlds/room_50_discs.toml` (600 × 600 mm, discs of radius
//! 12.5 mm); the number N(t) of single discs plus clusters, its coagulation fit
//! N(t) = N₀/(1 + t/τ_c) and the stored fraction 1 − N∞/N₀.
//!
//! **Runs.** The bucklebot is `System::bucklebot` on the beam [`crate::paper::beam_for_force`] picks for
//! 𝓕 ≈ 380 (the 0.102 mm shim, ℓ = 183 mm, λ = 0.246), settled on its noise-free arch
//! (`launch::settled_bucklebot`) and placed at the room's centre (inside the discs' 80 mm
//! keep-out circle) with a heading drawn from the run's seed. The two microbots are the same
//! microbots without a beam (`System { bodies: [b, b], beams: [] }`, the same groups and time
//! unit), placed 30 mm either side of the centre along a random direction with independent random
//! headings. Both are noisy (D_r = 1/1.3 s per microbot, `BodyParams::from_groups`), stepped with
//! `Stepper::step` at a fixed physical step of 5 ms; run r of curve k draws from the noise streams
//! `(SEED + k, r, body)` and its initial conditions from SplitMix64(SEED + 64 k + r), so the
//! figure does not depend on the number of threads (runs are independent rayon tasks). The beam
//! has the contact degree of its 𝓕 (`bucklebot_sim::contact_degree`: 22). A run whose step fails even when split down to
//! Δt·2⁻²⁰ stops there; its samples up to then are kept, the ensemble mean at a time averages the
//! runs that reached it, and `meta.json` lists the failures.
//!
//! **Discs.** [`DISC_DRAG`] and [`DISC_MASS`] (see there): overdamped discs with half the
//! microbot's drag, not calibrated on the paper. The world file's own `drag`/`mass` are replaced
//! by these (relative to the microbot's γ and M; with overdamped microbots the stepper treats the
//! discs as overdamped whatever their mass). The bots see a disc where its last velocity takes it (the stepper's
//! prediction), so a pushed disc moves with its pusher at 𝓕/(1 + γ_d).
//!
//! **Clusters and fit** (`bucklebot_sim::clusters`): two discs belong to one cluster when the gap
//! between their surfaces is below [`CLUSTER_GAP_MM`]; N counts the connected components. The
//! ensemble mean N̄(t) is fitted by least squares over the whole run with N(t) = N₀/(1 + t/τ_c)
//! (N₀ free). **N∞ is the late-time mean**: the mean of N̄ over the last quarter of the run
//! ([`LATE_FRACTION`]); the stored fraction is 1 − N∞/N(0) with N(0) = 50, the measured initial
//! count. The saturating form N∞ + (N₀ − N∞)/(1 + t/τ) is fitted too and its N∞ reported beside.
//! Each run is fitted alone as well (spread of τ_c and of the stored fraction).
//!
//! **Checks and diagnostics** (`results` of `meta.json`): the deepest overlap any disc has with a
//! disc, wall, microbot or beam node, and with the beam's chord between nodes, at the samples;
//! how far a disc's edge gets beyond the walls; the bots' mean speed and the fraction of samples
//! with a microbot at a wall; steps, split steps, contact rejections and the wall time per
//! physical second. **Spacing** (`results.cluster_spacing`, and a comparison): at the end of
//! each bucklebot run, over its clusters of two or more discs, the gap (edge to edge) and the
//! centroid distance to the nearest other such cluster, against the steady width w of the
//! bucklebot (the paper: "the distance between these assemblies is about w").
//!
//! Files: `n_t.csv` (every run, every sample), `mean.csv` (ensemble mean, spread and both fits),
//! `fits.csv` (one row per curve and per run), `plot.svg` (N(t) and fits), `scene.svg` (the room
//! at the end of the first bucklebot run and of the first microbot run, clusters coloured).

use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::{workspace_root, Result};
use crate::plot::{self, Axis, LegendPosition, Panel, Scene, Series, Shape, Style, PALETTE, REFERENCE};
use bucklebot_experiments::rooms::fig4cd::{
    CLUSTER_GAP_MM, DISC_DRAG, DISC_MASS, DT_S, LATE_FRACTION, MICROBOT_OFFSET_MM, SAMPLE_EVERY, SEED, TARGET_FORCE,
};
use bucklebot_experiments::stats::mean_sd;
use bucklebot_experiments::rooms::{cluster_spacing_mm, fit_series, load_setup, simulate, Kind, Record, RoomPlan, Sample, Setup};
use bucklebot_sim::clusters::{fit_coagulation, fit_saturating};
use bucklebot_sim::observables::beam_shape;
use bucklebot_sim::{Stepper, System};
use nalgebra::Vector2;
use serde::Serialize;
use serde_json::json;
use std::f64::consts::PI;
use std::time::Instant;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig4cd",
    description: "storing a room: clusters N(t) of 50 movable discs pushed by a bucklebot (𝓕 ≈ 380) and by two microbots, coagulation fit and stored fraction",
    run,
    sharded: true,
};

/// Sizes of the computation.
#[derive(Debug, Clone, Serialize)]
struct Plan {
    /// Time step, s.
    dt_s: f64,
    /// Simulated time per run, s.
    duration_s: f64,
    /// Runs per curve.
    runs: usize,
    /// A sample every this many steps.
    sample_every: usize,
}

impl Plan {
    fn new(quick: bool) -> Self {
        if quick {
            Self { dt_s: DT_S, duration_s: 3.0, runs: 1, sample_every: 20 }
        } else {
            Self { dt_s: DT_S, duration_s: 120.0, runs: 5, sample_every: SAMPLE_EVERY }
        }
    }

    fn sample_s(&self) -> f64 {
        self.dt_s * self.sample_every as f64
    }

    fn room(&self) -> RoomPlan {
        RoomPlan { dt_s: self.dt_s, sample_every: self.sample_every, ..bucklebot_experiments::rooms::fig4cd::plan(self.duration_s) }
    }
}

/// One row of `mean.csv`.
#[derive(Debug, Clone, Serialize)]
struct MeanRow {
    curve: &'static str,
    t_s: f64,
    n_mean: f64,
    n_sd: f64,
    runs: usize,
    fit: f64,
    saturating_fit: f64,
}

/// One row of `fits.csv`: the ensemble mean (`run` empty) or one run.
#[derive(Debug, Clone, Serialize)]
struct FitRow {
    curve: &'static str,
    run: Option<usize>,
    n_initial: f64,
    n0_fit: f64,
    tau_c_s: f64,
    fit_rms: f64,
    n_inf_late_mean: f64,
    stored_fraction: f64,
    saturating_n0: f64,
    saturating_n_inf: f64,
    saturating_tau_s: f64,
    saturating_rms: f64,
    final_largest_cluster: usize,
}

/// The analysis of one curve.
struct Curve {
    kind: Kind,
    rows: Vec<MeanRow>,
    mean: FitRow,
    per_run: Vec<FitRow>,
    tau_runs_sd: f64,
    stored_runs_sd: f64,
}

fn fit_row(kind: Kind, run: Option<usize>, t: &[f64], n: &[f64], largest: usize) -> Result<FitRow> {
    let fit = fit_series(t, n)?;
    let sat = fit_saturating(t, n)?;
    Ok(FitRow {
        curve: kind.label(),
        run,
        n_initial: fit.n_initial,
        n0_fit: fit.coagulation.n0,
        tau_c_s: fit.coagulation.tau,
        fit_rms: fit.coagulation.rms,
        n_inf_late_mean: fit.n_inf_late_mean,
        stored_fraction: fit.stored_fraction,
        saturating_n0: sat.n0,
        saturating_n_inf: sat.n_inf,
        saturating_tau_s: sat.tau,
        saturating_rms: sat.rms,
        final_largest_cluster: largest,
    })
}


fn analyse(kind: Kind, records: &[&Record], plan: &Plan) -> Result<Curve> {
    // Sample k of every run that reached it (a failed run stops early).
    let m = plan.room().samples() + 1;
    let mut t = Vec::with_capacity(m);
    let mut mean = Vec::with_capacity(m);
    let mut spread = Vec::with_capacity(m);
    let mut counts = Vec::with_capacity(m);
    for k in 0..m {
        let v: Vec<f64> = records.iter().filter_map(|r| r.samples.get(k)).map(|s| s.n as f64).collect();
        if v.is_empty() {
            break;
        }
        t.push(k as f64 * plan.sample_s());
        mean.push(v.iter().sum::<f64>() / v.len() as f64);
        spread.push(mean_sd(&v).1);
        counts.push(v.len());
    }
    let largest = records.first().map_or(0, |r| r.clusters.largest());
    let mean_fit = fit_row(kind, None, &t, &mean, largest)?;
    let pure = fit_coagulation(&t, &mean)?;
    let sat = fit_saturating(&t, &mean)?;
    let mut per_run = Vec::new();
    for (r, rec) in records.iter().enumerate() {
        let tr: Vec<f64> = rec.samples.iter().map(|s| s.t_s).collect();
        let n: Vec<f64> = rec.samples.iter().map(|s| s.n as f64).collect();
        if tr.len() >= 3 {
            per_run.push(fit_row(kind, Some(r), &tr, &n, rec.clusters.largest())?);
        }
    }
    let rows = (0..t.len())
        .map(|k| MeanRow {
            curve: kind.label(),
            t_s: t[k],
            n_mean: mean[k],
            n_sd: spread[k],
            runs: counts[k],
            fit: pure.eval(t[k]),
            saturating_fit: sat.eval(t[k]),
        })
        .collect();
    let taus: Vec<f64> = per_run.iter().map(|f| f.tau_c_s).filter(|x| x.is_finite()).collect();
    let stored: Vec<f64> = per_run.iter().map(|f| f.stored_fraction).collect();
    Ok(Curve { kind, rows, mean: mean_fit, per_run, tau_runs_sd: mean_sd(&taus).1, stored_runs_sd: mean_sd(&stored).1 })
}

/// Fraction of the samples at which a microbot touches a wall.
fn wall_fraction(records: &[&Record]) -> f64 {
    let (at, all) = records.iter().flat_map(|r| &r.samples).fold((0usize, 0usize), |(a, n), s| (a + s.at_wall as usize, n + 1));
    at as f64 / all.max(1) as f64
}

/// Mean speed of the microbots' centre over the samples, mm/s.
fn mean_speed(records: &[&Record], sample_s: f64) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for r in records {
        for w in r.samples.windows(2) {
            sum += ((w[1].x_mm - w[0].x_mm).powi(2) + (w[1].y_mm - w[0].y_mm).powi(2)).sqrt() / sample_s;
            count += 1;
        }
    }
    sum / count.max(1) as f64
}

/// A disc as a polygon (mm, drawing coordinates).
fn circle(center: Vector2<f64>, radius: f64) -> Vec<(f64, f64)> {
    (0..24)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / 24.0;
            (center.x + radius * a.cos(), center.y + radius * a.sin())
        })
        .collect()
}

/// The room at the end of a run: walls, discs (clusters in colour, single discs grey), the bots.
fn scene_shapes(setup: &Setup, stepper_system: &System, record: &Record, offset_x: f64) -> Result<Vec<Shape>> {
    let mut shapes = Vec::new();
    let l = setup.l_mm;
    let shift = |p: Vector2<f64>| (p.x * l + offset_x, p.y * l);
    for w in &setup.env.world().walls {
        shapes.push(Shape::Line { points: vec![shift(w.a), shift(w.b)], color: REFERENCE, width: 2 });
    }
    let discs = setup.env.discs(&record.final_state);
    let mut cluster_index = vec![usize::MAX; record.clusters.count()];
    let mut next = 0;
    for (d, &label) in discs.iter().zip(&record.clusters.labels) {
        let (color, opacity) = if record.clusters.sizes[label] > 1 {
            if cluster_index[label] == usize::MAX {
                cluster_index[label] = next;
                next += 1;
            }
            (PALETTE[2 + cluster_index[label] % 4], 0.6)
        } else {
            (plotters::style::RGBColor(150, 150, 150), 0.25)
        };
        let pts = circle(d.center * l, d.radius * l).into_iter().map(|(x, y)| (x + offset_x, y)).collect();
        shapes.push(Shape::Polygon { points: pts, color, opacity });
    }
    let width = setup.env.microbot_width;
    for (body, pose) in stepper_system.bodies.iter().zip(&record.final_state.poses) {
        let cap = setup.env.capsule(body, pose);
        let e = cap.direction();
        let n = Vector2::new(-e.y, e.x);
        let half = cap.half_length + cap.radius;
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(a, b)| shift(pose.position + a * half * e + b * 0.5 * width * n))
            .collect();
        shapes.push(Shape::Polygon { points: corners, color: PALETTE[0], opacity: 0.5 });
        shapes.push(Shape::Line { points: vec![shift(pose.position), shift(cap.front())], color: PALETTE[0], width: 3 });
    }
    Ok(shapes)
}

/// The records of one kind of robot, in run order.
fn of_kind(records: &[(Kind, Record)], kind: Kind) -> Vec<&Record> {
    records.iter().filter(|(k, _)| *k == kind).map(|(_, r)| r).collect()
}

/// `plot.svg`: N(t), the ensemble mean ± sd, our fits and the paper's.
fn plot_n(ctx: &Ctx, plan: &Plan, curves: &[Curve]) -> Result<()> {
    let mut series = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let color = PALETTE[i];
        let f = &c.mean;
        series.push(Series::new(
            format!("{} (mean of {} runs)", c.kind.label(), c.per_run.len()),
            c.rows.iter().map(|r| (r.t_s, r.n_mean)).collect(),
            Style::Line,
            color,
        ));
        if c.per_run.len() > 1 {
            for sign in [-1.0, 1.0] {
                series.push(Series {
                    label: None,
                    points: c.rows.iter().map(|r| (r.t_s, r.n_mean + sign * r.n_sd)).collect(),
                    style: Style::Dashed,
                    color,
                });
            }
        }
        series.push(Series::new(
            format!(
                "{}: N₀/(1 + t/τ_c), N₀ = {:.1}, {}",
                c.kind.label(),
                f.n0_fit,
                if f.tau_c_s.is_finite() { format!("τ_c = {:.1} s", f.tau_c_s) } else { "τ_c = ∞ (no decay)".into() }
            ),
            c.rows.iter().map(|r| (r.t_s, r.fit)).collect(),
            Style::Dashed,
            color,
        ));
        // The paper's fit of the same form: N₀ = 50 discs, τ = 23.3 s (bucklebot), 49 s (two
        // microbots).
        let paper_tau = if c.kind == Kind::Bucklebot { 23.3 } else { 49.0 };
        series.push(Series::new(
            format!("paper, {}: 50/(1 + t/{paper_tau} s)", c.kind.label()),
            c.rows.iter().map(|r| (r.t_s, 50.0 / (1.0 + r.t_s / paper_tau))).collect(),
            Style::Line,
            // The robot's colour, halfway to white.
            plotters::style::RGBColor(color.0 / 2 + 128, color.1 / 2 + 128, color.2 / 2 + 128),
        ));
        series.push(Series::new(
            format!("{}: N∞ = {:.1} (last {:.0} %), stored {:.0} %", c.kind.label(), f.n_inf_late_mean, 100.0 * LATE_FRACTION, 100.0 * f.stored_fraction),
            vec![(plan.duration_s * (1.0 - LATE_FRACTION), f.n_inf_late_mean), (plan.duration_s, f.n_inf_late_mean)],
            Style::Points,
            color,
        ));
    }
    let svg = plot::line_panels(
        &[Panel {
            title: format!(
                "(d) number of single discs and clusters, 50 discs in a 600 mm room (gap < {CLUSTER_GAP_MM} mm; ± sd dashed)"
            ),
            x: Axis::linear("t (s)", 0.0, plan.duration_s),
            y: Axis::linear("N", 0.0, 52.0),
            series,
            legend: LegendPosition::LowerLeft,
        }],
        (1000, 600),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;

    Ok(())
}

/// `scene.svg`: the end of the first run of each curve, side by side.
fn scene(ctx: &Ctx, setup: &Setup, plan: &Plan, records: &[(Kind, Record)]) -> Result<()> {
    let g = setup.beam.groups;
    let first = |kind: Kind| records.iter().find(|(k, _)| *k == kind).map(|(_, r)| r);
    let mut shapes = Vec::new();
    let room_w = setup.room_mm.1.x - setup.room_mm.0.x;
    if let Some(r) = first(Kind::Bucklebot) {
        shapes.extend(scene_shapes(setup, &System::bucklebot(setup.body), r, 0.0)?);
        let bstepper = Stepper::new(System::bucklebot(setup.body), setup.stepper_config(), None)?;
        let beam: Vec<(f64, f64)> = beam_shape(&bstepper, &r.final_state, 0, 41)
            .iter()
            .map(|p| (p.x * setup.l_mm, p.y * setup.l_mm))
            .collect();
        shapes.push(Shape::Line { points: beam, color: PALETTE[1], width: 2 });
    }
    if let Some(r) = first(Kind::TwoMicrobots) {
        let system = System { bodies: vec![setup.body; 2], beams: Vec::new() };
        shapes.extend(scene_shapes(setup, &system, r, 1.15 * room_w)?);
    }
    let scene = plot::scene(
        &Scene {
            title: format!(
                "(c) after {:.0} s, run 0: bucklebot 𝓕 = {:.0} (left), two microbots (right); clusters in colour, single discs grey",
                plan.duration_s, g.force
            ),
            shapes,
            scale_bar: Some((50.0, "50 mm".into())),
            colour_bar: None,
        },
        (1200, 600),
    )?;
    ctx.out.write_svg("scene.svg", &scene)?;

    Ok(())
}

/// The spacing of the bucklebot's assemblies at the end of its runs, against its steady width.
struct Spacing {
    /// Runs with two or more clusters of ≥ 2 discs.
    runs: usize,
    /// Mean edge-to-edge gap and centroid distance to the nearest other cluster, mm.
    gap_mm: f64,
    centre_mm: f64,
    /// The noise-free steady width, mm.
    steady_width_mm: f64,
}

fn spacing(setup: &Setup, records: &[(Kind, Record)]) -> Result<Spacing> {
    let spacings: Vec<(f64, f64)> = of_kind(records, Kind::Bucklebot).iter().filter_map(|r| cluster_spacing_mm(setup, r)).collect();
    let steady_width_mm = super::arena::steady_size_mm(&super::arena::Robot { kind: super::arena::Kind::Bucklebot, beam: setup.beam })?.0;
    let gap_mm = spacings.iter().map(|s| s.0).sum::<f64>() / spacings.len().max(1) as f64;
    let centre_mm = spacings.iter().map(|s| s.1).sum::<f64>() / spacings.len().max(1) as f64;
    Ok(Spacing { runs: spacings.len(), gap_mm, centre_mm, steady_width_mm })
}

/// The comparison with the paper.
fn comparison(quick: bool, plan: &Plan, setup: &Setup, curves: &[Curve], records: &[(Kind, Record)], sp: &Spacing) -> Vec<Comparison> {
    let of = |kind: Kind| of_kind(records, kind);
    let Spacing { gap_mm: spacing_gap_mm, centre_mm: spacing_centre_mm, steady_width_mm, .. } = *sp;
    let (bb, mb) = (&curves[0], &curves[1]);
    let failed: usize = records.iter().filter(|(_, r)| r.failure.is_some()).count();
    let quick_note = format!(
        "{}{}",
        if failed > 0 { format!("; {failed} run(s) stopped early on a failed step, their samples kept up to then (results.*.failed_runs)") } else { String::new() },
        if quick { " (quick mode: a few seconds, one run — not comparable)" } else { "" }
    );
    let motion = |kind: Kind| {
        let recs = of(kind);
        format!(
            "the {} moved at {:.0} mm/s on average (centre of the microbots) with a microbot at a wall in {:.0} % of the samples",
            kind.label(),
            mean_speed(&recs, plan.sample_s()),
            100.0 * wall_fraction(&recs)
        )
    };
    let stored_note = |c: &Curve, paper: f64| {
        format!(
            "{}: N∞ = {:.1} is the mean of N̄ over the last {:.0} % of {:.0} s runs (runs' stored fractions ± {:.2} sd); the saturating fit gives N∞ = {:.1} (τ = {:.1} s). {}. Discs: drag {DISC_DRAG} γ, overdamped, cluster gap {CLUSTER_GAP_MM} mm; not calibrated on the paper{quick_note}",
            if (c.mean.stored_fraction - paper).abs() < 0.1 { "agrees within 0.1" } else { "differs" },
            c.mean.n_inf_late_mean,
            100.0 * LATE_FRACTION,
            plan.duration_s,
            c.stored_runs_sd,
            c.mean.saturating_n_inf,
            c.mean.saturating_tau_s,
            motion(c.kind)
        )
    };
    let friction = setup.env.world().params.friction;
    let tau_note = |c: &Curve, paper: f64| {
        format!(
            "{}: least squares of N₀/(1 + t/τ_c) on the mean of {} runs over [0, {:.0} s] (N₀ = {:.1} fitted; runs' τ_c ± {:.1} s sd); the paper's fit window is not stated. Our bots gather much more slowly than the paper's; what the model sets by default and may matter: friction beam–disc μ = {:.2} and microbot–disc μ = {:.2} (docs/CONTACT.md), so discs can slide off the convex front of the arch instead of being carried; discs stop the moment they are let go (overdamped); the paper's criterion for 'connected' is not stated{quick_note}",
            if (c.mean.tau_c_s / paper - 1.0).abs() < 0.3 { "agrees within 30 %" } else { "differs" },
            c.per_run.len(),
            plan.duration_s,
            c.mean.n0_fit,
            c.tau_runs_sd,
            friction.beam_disc,
            friction.microbot_disc
        )
    };
    let mut comparison = vec![
        Comparison::new("stored fraction 1 − N∞/N₀, bucklebot 𝓕 ≈ 380", "76 %", Some(0.76), bb.mean.stored_fraction, stored_note(bb, 0.76)),
        Comparison::new("stored fraction 1 − N∞/N₀, two microbots", "38 %", Some(0.38), mb.mean.stored_fraction, stored_note(mb, 0.38)),
        Comparison::new("coagulation time τ_c, bucklebot, s", "τ = 23.3 s", Some(23.3), bb.mean.tau_c_s, tau_note(bb, 23.3)),
        Comparison::new("coagulation time τ_c, two microbots, s", "τ = 49 s", Some(49.0), mb.mean.tau_c_s, tau_note(mb, 49.0)),
        Comparison::new(
            "τ_c(two microbots) / τ_c(bucklebot)",
            "49 / 23.3 ≈ 2.1: the bucklebot gathers faster",
            Some(49.0 / 23.3),
            mb.mean.tau_c_s / bb.mean.tau_c_s,
            format!(
                "{}: ratio of the two fitted τ_c above{quick_note}",
                if mb.mean.tau_c_s > bb.mean.tau_c_s { "the order agrees (the bucklebot gathers faster)" } else { "the order differs" }
            ),
        ),
    ];
    if sp.runs > 0 {
        comparison.push(Comparison::new(
            "distance between the bucklebot's assemblies over its steady width w",
            "the distance between these assemblies is about w, the bucklebot width",
            Some(1.0),
            spacing_gap_mm / steady_width_mm,
            format!(
                "at the end of {} of {} bucklebot runs with two or more clusters of ≥ 2 discs: gap (edge to edge) to the nearest \
                 other cluster {:.0} mm on average, centroid distance {:.0} mm ({:.2} w), w = {:.0} mm (the noise-free steady \
                 width, microbots included); the paper does not say which distance it means{quick_note}",
                sp.runs,
                plan.runs,
                spacing_gap_mm,
                spacing_centre_mm,
                spacing_centre_mm / steady_width_mm,
                steady_width_mm
            ),
        ));
    }

    comparison
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let plan = Plan::new(ctx.quick);
    let setup = load_setup(
        &workspace_root().join("worlds/room_50_discs.toml"),
        TARGET_FORCE,
        DISC_DRAG,
        DISC_MASS,
        CLUSTER_GAP_MM,
    )?;
    let g = setup.beam.groups;
    let kinds = [Kind::Bucklebot, Kind::TwoMicrobots];
    let tasks: Vec<(Kind, usize)> = kinds.iter().flat_map(|&k| (0..plan.runs).map(move |r| (k, r))).collect();
    let start = Instant::now();
    let results: Vec<Record> = ctx.runs("fig4cd runs", &tasks, |&(k, r), progress| {
        let record = simulate(&setup, k, r, &plan.room())?;
        progress.done(if record.failure.is_some() { "failed" } else { "done" });
        Ok(record)
    })?;
    let simulation_s = start.elapsed().as_secs_f64();
    let records: Vec<(Kind, Record)> = tasks.iter().map(|&(k, _)| k).zip(results).collect();
    let of = |kind: Kind| of_kind(&records, kind);
    let mut curves = Vec::new();
    for kind in kinds {
        curves.push(analyse(kind, &of(kind), &plan)?);
    }
    let samples: Vec<&Sample> = records.iter().flat_map(|(_, r)| r.samples.iter()).collect();
    ctx.out.write_csv("n_t.csv", &samples)?;
    let mean_rows: Vec<&MeanRow> = curves.iter().flat_map(|c| c.rows.iter()).collect();
    ctx.out.write_csv("mean.csv", &mean_rows)?;
    let fit_rows: Vec<&FitRow> = curves.iter().flat_map(|c| std::iter::once(&c.mean).chain(c.per_run.iter())).collect();
    ctx.out.write_csv("fits.csv", &fit_rows)?;

    plot_n(ctx, &plan, &curves)?;
    scene(ctx, &setup, &plan, &records)?;
    let sp = spacing(&setup, &records)?;
    let comparison = comparison(ctx.quick, &plan, &setup, &curves, &records, &sp);
    let Spacing { gap_mm: spacing_gap_mm, centre_mm: spacing_centre_mm, steady_width_mm, .. } = sp;
    let all: Vec<&Record> = records.iter().map(|(_, r)| r).collect();
    let per_curve = |kind: Kind| {
        let recs = of(kind);
        let wall: f64 = recs.iter().map(|r| r.wall_s).sum();
        json!({
            "runs": recs.len(),
            "steps": recs.iter().map(|r| r.steps).sum::<usize>(),
            "bridged_steps": recs.iter().map(|r| r.bridged).sum::<usize>(),
            "contact_rejections": recs.iter().map(|r| r.rejections).sum::<usize>(),
            "wall_ms_per_physical_second": 1e3 * wall / recs.iter().map(|r| r.simulated_s).sum::<f64>().max(1e-12),
            "failed_runs": recs.iter().filter_map(|r| r.failure.as_ref().map(|f| format!("{}: {f}", r.samples.first().map_or(0, |s| s.run)))).collect::<Vec<_>>(),
            "max_overlap_mm": recs.iter().map(|r| r.max_overlap_mm).fold(0.0, f64::max),
            "max_beam_chord_overlap_mm": recs.iter().map(|r| r.max_chord_mm).fold(0.0, f64::max),
            "max_disc_outside_room_mm": recs.iter().map(|r| r.max_outside_mm).fold(f64::MIN, f64::max),
            "wall_contact_fraction": wall_fraction(&recs),
            "mean_speed_mm_s": mean_speed(&recs, plan.sample_s()),
        })
    };
    Ok(FigureReport {
        parameters: json!({
            "plan": plan,
            "sample_interval_s": plan.sample_s(),
            "seed": SEED,
            "world": "worlds/room_50_discs.toml",
            "discs": setup.env.world().discs.len(),
            "disc_radius_mm": setup.env.world().discs.first().map(|d| d.disc.radius * setup.l_mm),
            "disc_drag_over_microbot_drag": DISC_DRAG,
            "disc_mass_over_microbot_mass": DISC_MASS,
            "cluster_gap_mm": CLUSTER_GAP_MM,
            "late_fraction": LATE_FRACTION,
            "n_inf": "mean of the ensemble-mean N over the last LATE_FRACTION of the run; stored fraction = 1 − N∞/N(0)",
            "fit": "least squares on N of N₀/(1 + t/τ_c) over the whole run, N₀ and τ_c free (bucklebot_sim::clusters::fit_coagulation); also N∞ + (N₀ − N∞)/(1 + t/τ) (fit_saturating)",
            "beam": setup.beam,
            "target_force": TARGET_FORCE,
            "microbot_offset_mm": MICROBOT_OFFSET_MM,
            "initial_conditions": "bucklebot: settled noise-free arch at the room's centre, heading uniform in (−π, π]; microbots: ±30 mm from the centre along a uniform direction, independent uniform headings (SplitMix64(SEED + 64k + r))",
            "noise": "D_r = 1/1.3 s per microbot (BodyParams::from_groups), streams (SEED + k, r, body)",
            "contact": setup.env.world().params,
        }),
        solver: json!({
            "stepper_config": setup.stepper_config(),
            "step_report": super::step_report(records.iter().map(|(_, r)| r.tally.clone())),
            "method": "Stepper::step (backward Euler, monolithic Newton for the bots, then the discs' implicit solve) at a fixed physical step; failed steps split by the Brownian bridge",
            "dt_s": plan.dt_s,
            "dt_t_o": plan.dt_s / g.t_overdamped_s,
            "threads": rayon::current_num_threads(),
            "build_profile": super::build_profile(),
        }),
        results: json!({
            "fits": fit_rows,
            "cluster_spacing": {
                "bucklebot_runs_with_two_clusters": sp.runs,
                "nearest_gap_mm": spacing_gap_mm,
                "nearest_centroid_distance_mm": spacing_centre_mm,
                "steady_width_mm": steady_width_mm,
                "definition": "clusters of ≥ 2 discs at the end of each bucklebot run: mean over clusters of the edge-to-edge gap (and centroid distance) to the nearest other such cluster, then the mean over runs",
            },
            "bucklebot": per_curve(Kind::Bucklebot),
            "two_microbots": per_curve(Kind::TwoMicrobots),
            "simulation_time_s": simulation_s,
            "max_overlap_mm": all.iter().map(|r| r.max_overlap_mm).fold(0.0, f64::max),
            "max_disc_outside_room_mm": all.iter().map(|r| r.max_outside_mm).fold(f64::MIN, f64::max),
        }),
        comparison,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn late_mean_and_stored_fraction() {
        let t: Vec<f64> = (0..=100).map(f64::from).collect();
        let n: Vec<f64> = t.iter().map(|&x| 12.0 + 38.0 / (1.0 + x / 10.0)).collect();
        let row = fit_row(Kind::Bucklebot, None, &t, &n, 7).expect("fit");
        // N(0) = 50 and the late mean over t ∈ [75, 100].
        let late: Vec<f64> = n[75..].to_vec();
        let expect = late.iter().sum::<f64>() / late.len() as f64;
        assert!((row.n_inf_late_mean - expect).abs() < 1e-12);
        assert!((row.stored_fraction - (1.0 - expect / 50.0)).abs() < 1e-12);
        assert!((row.saturating_n_inf - 12.0).abs() < 1e-4 && (row.saturating_tau_s - 10.0).abs() < 1e-4);
        assert_eq!(row.final_largest_cluster, 7);
    }

    #[test]
    fn plan_samples_cover_the_run() {
        for quick in [true, false] {
            let p = Plan::new(quick);
            assert!((p.room().samples() as f64 * p.sample_s() - p.duration_s).abs() < 1e-9);
        }
    }
}
