//! Fig. 4a: travelled length over path length in a closed dead-end path, versus 𝓕, for noisy
//! bucklebots, with the single-microbot benchmark and its spread.
//!
//! **World.** `worlds/dead_end.toml`: a corridor 120 mm wide along y = 0, open at x = 0 and
//! closed at x = L_p = 800 mm.
//!
//! **Runs.** A robot starts outside the path on its axis, its front [`START_GAP_MM`] short of the
//! entrance, heading in (+x): a bucklebot on its noise-free steady arch (one wider than the path
//! squeezes in through the entrance), a single microbot at rest. Noise: each microbot's random
//! torque with D_r = 1/τ, τ = 1.3 s (see [`super::arena`]). The protocol is [`arena::Trip`]: the
//! run ends when the centre, having entered (crossed x = 0 inward through the path's mouth,
//! `Trip::with_mouth`), is back at x ≤ 0, or at the cap, or when the arena's guards give up (a
//! run that reaches the cap without entering, having turned aside at the mouth, is
//! `did_not_enter`). The paper's protocol ("sent into a closed path … navigate to
//! the closed end, bounce back, and reappear") counts a probe only if the robot went to the end:
//! a run is `back` if its centre came within [`END_REACH_MM`] of the closed end before it was
//! back; one back without that is `left_early` and left out of the ratio (counted in
//! `summary.csv`, with `did_not_enter`, `time_cap`, `tangled`, `solver_failed`).
//!
//! **Definitions.** Travelled length: arc length of the centre's path (mean of the microbot
//! centres, every step) from entering (x = 0) until back at x = 0. Path length: the round trip
//! 2 L_p = 1600 mm (the paper divides by "the length of the path" and finds → 1 for good probes,
//! so its reference is the necessary round trip). A centre cannot touch the end wall (a
//! bucklebot's centre stops about half its depth short), so even a perfect probe scores a little
//! below 1; `ideal_ratio` in `summary.csv` is 2 (L_p − d)/2 L_p with d the robot's half depth.
//!
//! **Beams.** All bucklebots are on the paper's thinnest shim (0.102 mm); 𝓕 is varied by the
//! length, ℓ = √(𝓕B/F) rounded to a millimetre (𝓕 ≈ 80–640: ℓ ≈ 84–238 mm, λ ≈ 0.54–0.19). Their
//! steady width grows with ℓ and is given beside the path's 120 mm (`summary.csv`): the widest
//! squeeze into the path.
//!
//! Files: `runs.csv` (one row per run), `summary.csv` (one row per robot), `paths.csv` (every
//! run's centre path: robot, run, t_s, x_mm, y_mm), `plot.svg` (ratio
//! versus 𝓕 with the benchmark), `scene.svg` (paths of one bucklebot and one single microbot).

use super::arena::{self, Kind, Outcome, Robot, RunSpec, Trip};
use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::{logspace, Result};
use crate::paper::PhysicalBeam;
use crate::plot::{self, Axis, LegendPosition, Panel, Scene, Series, Shape, Style, PALETTE, REFERENCE};
use bucklebot_contact::geometry::Vec2;
use bucklebot_contact::World;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;
use std::time::Instant;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig4a",
    description: "travelled length over path length in a closed dead-end path (120 × 800 mm) versus 𝓕 for noisy bucklebots, and the single-microbot benchmark",
    run,
    sharded: true,
};

/// Seed of the noise streams (robot k uses SEED + k, run r its streams (.., r, body)).
const SEED: u64 = 0x4a00;
/// Length of the path, mm (`dead_end.toml`).
pub const PATH_LENGTH_MM: f64 = 800.0;
/// Gap between the robot's front (half its steady depth ahead of its centre) and the entrance
/// at the start, mm: robots start outside the path, on its axis.
pub const START_GAP_MM: f64 = 10.0;
/// The centre "reached the end" when it came this close to the closed end, mm.
pub const END_REACH_MM: f64 = 150.0;
/// Step, in units of ℓ/V_f.
const DT_TRAVEL: f64 = 0.005;

/// Sizes of the computation.
#[derive(Debug, Clone, Serialize)]
struct Plan {
    forces: Vec<f64>,
    bucklebot_runs: usize,
    single_runs: usize,
    bucklebot_cap_s: f64,
    single_cap_s: f64,
}

impl Plan {
    fn new(quick: bool) -> Self {
        if quick {
            Self { forces: vec![160.0], bucklebot_runs: 1, single_runs: 2, bucklebot_cap_s: 1.0, single_cap_s: 3.0 }
        } else {
            Self {
                forces: logspace(80.0, 640.0, 4),
                bucklebot_runs: 8,
                single_runs: 16,
                bucklebot_cap_s: 150.0,
                single_cap_s: 150.0,
            }
        }
    }
}

/// One row of `paths.csv`: a sample of a run's centre path.
#[derive(Debug, Clone, Serialize)]
struct PathRow {
    robot: String,
    run: usize,
    t_s: f64,
    x_mm: f64,
    y_mm: f64,
}

/// `paths.csv` keeps one of this many of the arena's path samples.
const PATH_THINNING: usize = 12;

/// One row of `runs.csv`.
#[derive(Debug, Clone, Serialize)]
struct RunRow {
    robot: String,
    kind: Kind,
    force: f64,
    lambda: f64,
    thickness_mm: f64,
    length_mm: f64,
    run: usize,
    outcome: &'static str,
    reached_end: bool,
    time_s: f64,
    inside_time_s: Option<f64>,
    travelled_mm: f64,
    ratio: f64,
    steps: usize,
    redone_steps: usize,
    contact_rejections: usize,
    bridged_steps: usize,
    detail: String,
    /// Time the centre spent within END_REACH_MM of the closed end, s.
    end_dwell_s: f64,
}

/// One row of `summary.csv`.
#[derive(Debug, Clone, Serialize)]
struct SummaryRow {
    robot: String,
    kind: Kind,
    force: f64,
    lambda: f64,
    thickness_mm: f64,
    length_mm: f64,
    steady_width_mm: f64,
    steady_depth_mm: f64,
    corridor_width_mm: f64,
    runs: usize,
    completed: usize,
    left_early: usize,
    did_not_enter: usize,
    time_cap: usize,
    tangled: usize,
    solver_failed: usize,
    ratio_mean: f64,
    ratio_sd: f64,
    ratio_relative_spread: f64,
    return_time_mean_s: f64,
    ideal_ratio: f64,
}

/// The robots sent into the dead end: the single microbot (in the units of the 𝓕 ≈ 160 beam;
/// its physics does not depend on them) and one bucklebot per 𝓕, all on the thinnest shim; their
/// steady sizes (mm).
fn robots(plan: &Plan) -> Result<(Robots, Vec<(f64, f64)>)> {
    let mut robots: Robots =
        vec![("single microbot".to_string(), Robot { kind: Kind::Single, beam: arena::beam_on_thin_shim(160.0)? })];
    for &f in &plan.forces {
        let beam = arena::beam_on_thin_shim(f)?;
        robots.push((format!("bucklebot 𝓕 = {:.0}", beam.groups.force), Robot { kind: Kind::Bucklebot, beam }));
    }
    let sizes: Vec<(f64, f64)> =
        robots.par_iter().map(|(_, r)| arena::steady_size_mm(r)).collect::<bucklebot_experiments::Result<Vec<_>>>()?;
    Ok((robots, sizes))
}

/// The robots by label.
type Robots = Vec<(String, Robot)>;

/// The runs of each robot, in run order, with their trips.
type ByRobot = Vec<Vec<(usize, arena::RunResult, Trip)>>;

/// Every run of every robot (bucklebots first, the long jobs, highest 𝓕 first), by robot in run
/// order, and the time they took.
fn simulate(
    ctx: &Ctx,
    plan: &Plan,
    world: &World,
    robots: &[(String, Robot)],
    sizes: &[(f64, f64)],
    width: f64,
) -> Result<(ByRobot, f64)> {
    let mut tasks: Vec<(usize, usize)> = Vec::new();
    for (k, (_, r)) in robots.iter().enumerate() {
        let n = if r.kind == Kind::Single { plan.single_runs } else { plan.bucklebot_runs };
        tasks.extend((0..n).map(|i| (k, i)));
    }
    // Bucklebots first (the long jobs), highest 𝓕 first.
    tasks.sort_by_key(|t| std::cmp::Reverse(t.0));
    let sim = Instant::now();
    let results = ctx.runs("fig4a runs", &tasks, |&(k, i), progress| -> Result<((usize, usize), arena::RunResult, Trip)> {
            let robot = robots[k].1;
            let cap_s = if robot.kind == Kind::Single { plan.single_cap_s } else { plan.bucklebot_cap_s };
            let start_x = -(0.5 * sizes[k].1 + START_GAP_MM);
            let spec = RunSpec {
                world_mm: world,
                robot,
                start_mm: Vec2::new(start_x, 0.0),
                heading: 0.0,
                seed: SEED + k as u64,
                run: i as u64,
                dt_travel: DT_TRAVEL,
                cap_s,
                sample_every: 4,
                frame_every_s: None,
            };
            let mut trip = Trip::new(Vec2::new(PATH_LENGTH_MM, 0.0), END_REACH_MM, start_x)
                .with_mouth(-0.5 * width, 0.5 * width);
            let result = arena::run(&spec, &mut |p| trip.update(p)).map_err(|e| format!("{} run {i}: {e}", robots[k].0))?;
            progress.done(arena::progress_label(&result, trip.outcome_label(&result.outcome)));
            Ok(((k, i), result, trip))
        })?;
    let simulation_s = sim.elapsed().as_secs_f64();

    let mut by_robot: ByRobot = vec![Vec::new(); robots.len()];
    for ((k, i), r, trip) in results {
        by_robot[k].push((i, r, trip));
    }
    for runs in &mut by_robot {
        runs.sort_by_key(|r| r.0);
    }
    Ok((by_robot, simulation_s))
}

/// The rows of `runs.csv` and `summary.csv`.
fn tabulate(robots: &[(String, Robot)], sizes: &[(f64, f64)], by_robot: &ByRobot, width: f64) -> (Vec<RunRow>, Vec<SummaryRow>) {
    let round_trip = 2.0 * PATH_LENGTH_MM;
    let mut rows = Vec::new();
    let mut summary = Vec::new();
    for (k, (label, robot)) in robots.iter().enumerate() {
        let b: &PhysicalBeam = &robot.beam;
        let mut ratios = Vec::new();
        let mut times = Vec::new();
        let (mut left_early, mut not_entered, mut cap, mut tangled, mut failed) = (0, 0, 0, 0, 0);
        for (i, r, trip) in &by_robot[k] {
            let label = trip.outcome_label(&r.outcome);
            match label {
                "left_early" => left_early += 1,
                "did_not_enter" => not_entered += 1,
                "time_cap" => cap += 1,
                "tangled" => tangled += 1,
                "solver_failed" => failed += 1,
                _ => {}
            }
            let inside = trip.inside_mm(r.travelled_mm);
            let ratio = inside / round_trip;
            if label == "back" {
                ratios.push(ratio);
                times.push(trip.inside_s().unwrap_or(f64::NAN));
            }
            rows.push(RunRow {
                robot: robots[k].0.clone(),
                kind: robot.kind,
                force: b.groups.force,
                lambda: b.groups.lambda,
                thickness_mm: b.thickness_m * 1e3,
                length_mm: b.length_m * 1e3,
                run: *i,
                outcome: label,
                reached_end: trip.reached,
                time_s: r.time_s,
                inside_time_s: trip.inside_s(),
                travelled_mm: inside,
                ratio,
                steps: r.steps,
                redone_steps: r.redone,
                contact_rejections: r.contact_rejections,
                bridged_steps: r.bridged,
                detail: match &r.outcome {
                    Outcome::SolverFailed(e) => e.clone(),
                    _ => String::new(),
                },
                end_dwell_s: trip.end_dwell_s,
            });
        }
        let (mean, sd) = arena::mean_sd(&ratios);
        let (width_mm, depth_mm) = sizes[k];
        summary.push(SummaryRow {
            robot: label.clone(),
            kind: robot.kind,
            force: b.groups.force,
            lambda: b.groups.lambda,
            thickness_mm: b.thickness_m * 1e3,
            length_mm: b.length_m * 1e3,
            steady_width_mm: width_mm,
            steady_depth_mm: depth_mm,
            corridor_width_mm: width,
            runs: by_robot[k].len(),
            completed: ratios.len(),
            left_early,
            did_not_enter: not_entered,
            time_cap: cap,
            tangled,
            solver_failed: failed,
            ratio_mean: mean,
            ratio_sd: sd,
            ratio_relative_spread: sd / mean,
            return_time_mean_s: arena::mean_sd(&times).0,
            ideal_ratio: 2.0 * (PATH_LENGTH_MM - 0.5 * depth_mm) / round_trip,
        });
    }
    (rows, summary)
}

/// `paths.csv`: every run's centre path, thinned (one sample in PATH_THINNING of the arena's).
fn write_paths(ctx: &Ctx, robots: &[(String, Robot)], by_robot: &ByRobot) -> Result<()> {
    let mut paths = Vec::new();
    for (k, runs) in by_robot.iter().enumerate() {
        for (i, r, _) in runs {
            for p in r.path.iter().step_by(PATH_THINNING) {
                paths.push(PathRow { robot: robots[k].0.clone(), run: *i, t_s: p.0, x_mm: p.1, y_mm: p.2 });
            }
        }
    }
    ctx.out.write_csv("paths.csv", &paths)?;
    Ok(())
}

/// `plot.svg`: the travelled length over the path length versus 𝓕.
fn plot(ctx: &Ctx, summary: &[SummaryRow], width: f64) -> Result<()> {
    let single = &summary[0];
    let bots: Vec<&SummaryRow> = summary.iter().filter(|s| s.kind == Kind::Bucklebot).collect();
    let (f_lo, f_hi) = (10.0, 1000.0);
    let mut series = vec![Series::new(
        "bucklebots (mean ± sd of completed runs)",
        bots.iter().filter(|s| s.ratio_mean.is_finite()).map(|s| (s.force, s.ratio_mean)).collect(),
        Style::Points,
        PALETTE[1],
    )];
    for s in bots.iter().filter(|s| s.ratio_sd.is_finite()) {
        series.push(Series {
            label: None,
            points: vec![(s.force, s.ratio_mean - s.ratio_sd), (s.force, s.ratio_mean + s.ratio_sd)],
            style: Style::Line,
            color: PALETTE[1],
        });
    }
    series.push(Series::new(
        "ideal: the shortest trip at each 𝓕",
        bots.iter().filter(|s| s.ratio_mean.is_finite()).map(|s| (s.force, s.ideal_ratio)).collect(),
        Style::Points,
        REFERENCE,
    ));
    if single.ratio_mean.is_finite() {
        series.push(Series::new(
            format!("single microbot {:.2} (± sd dashed)", single.ratio_mean),
            vec![(f_lo, single.ratio_mean), (f_hi, single.ratio_mean)],
            Style::Line,
            PALETTE[0],
        ));
        if single.ratio_sd.is_finite() {
            for sign in [-1.0, 1.0] {
                let y = single.ratio_mean + sign * single.ratio_sd;
                series.push(Series { label: None, points: vec![(f_lo, y), (f_hi, y)], style: Style::Dashed, color: PALETTE[0] });
            }
        }
    }
    series.push(Series::new(
        "paper: single ≈ 4 (spread ≈ 100 %); optimum 1",
        vec![(f_lo, 4.0), (f_hi, 4.0)],
        Style::Dashed,
        REFERENCE,
    ));
    series.push(Series { label: None, points: vec![(f_lo, 1.0), (f_hi, 1.0)], style: Style::Dashed, color: REFERENCE });
    let y_max = summary
        .iter()
        .map(|s| if s.ratio_sd.is_finite() { s.ratio_mean + s.ratio_sd } else { s.ratio_mean })
        .filter(|v| v.is_finite())
        .fold(5.0_f64, f64::max)
        * 1.05;
    let outcome_text: Vec<String> = bots
        .iter()
        .map(|s| format!("𝓕 {:.0}: {}/{}", s.force, s.completed, s.runs))
        .collect();
    let svg = plot::line_panels(
        &[Panel {
            title: format!(
                "(a) dead end {:.0} × {PATH_LENGTH_MM:.0} mm: travelled / 2L_p; back: {}",
                width,
                outcome_text.join(", ")
            ),
            x: Axis::log("𝓕 = Fℓ²/B", f_lo, f_hi),
            y: Axis::linear("travelled length / path length", 0.0, y_max),
            series,
            legend: LegendPosition::UpperRight,
        }],
        (1000, 560),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;

    Ok(())
}

/// `scene.svg`: the path of the first completed (else first) run of the single microbot and of
/// the highest-𝓕 bucklebot.
fn scene(ctx: &Ctx, world: &World, robots: &[(String, Robot)], by_robot: &ByRobot, width: f64) -> Result<()> {
    let pick = |k: usize| {
        by_robot[k].iter().find(|r| r.1.outcome == Outcome::Done && r.2.label() == "back").or_else(|| by_robot[k].first())
    };
    let mut shapes = arena::wall_shapes(world);
    let mut t_max: f64 = 1e-9;
    let chosen: Vec<(usize, &arena::RunResult)> =
        [0, robots.len() - 1].iter().filter_map(|&k| pick(k).map(|r| (k, &r.1))).collect();
    for (_, r) in &chosen {
        t_max = t_max.max(r.time_s);
    }
    for (k, r) in &chosen {
        // The single microbot below the corridor (shifted by 1.5 widths), the bucklebot in it.
        let shift = if *k == 0 { -1.5 * width } else { 0.0 };
        let path: Vec<(f64, f64, f64)> = r.path.iter().map(|p| (p.0, p.1, p.2 + shift)).collect();
        if *k == 0 {
            for w in &world.walls {
                shapes.push(Shape::Line {
                    points: vec![(w.a.x, w.a.y + shift), (w.b.x, w.b.y + shift)],
                    color: REFERENCE,
                    width: 3,
                });
            }
        }
        shapes.extend(arena::path_shapes(&path, t_max, 2));
    }
    let scene = plot::scene(
        &Scene {
            title: format!(
                "centre paths coloured by time: top {}, bottom the single microbot",
                robots[robots.len() - 1].0
            ),
            shapes,
            scale_bar: Some((50.0, "50 mm".to_string())),
            colour_bar: Some(("t (s)".to_string(), (0.0, t_max))),
        },
        (1100, 420),
    )?;
    ctx.out.write_svg("scene.svg", &scene)?;

    Ok(())
}

/// The comparison with the paper.
fn comparison(plan: &Plan, summary: &[SummaryRow]) -> Vec<Comparison> {
    let single = &summary[0];
    let bots: Vec<&SummaryRow> = summary.iter().filter(|s| s.kind == Kind::Bucklebot).collect();
    let mut comparison = Vec::new();
    comparison.push(Comparison::new(
        "single microbot: travelled length / path length (mean of completed runs)",
        "nearly 4 times more than necessary",
        Some(4.0),
        single.ratio_mean,
        format!(
            "{} of {} single microbots reached the end and came back within {:.0} s ({} left before \
             reaching the end, {} hit the cap); the mean over those is {:.2} ± {:.2}. A noisy walker \
             (D_r = 1/1.3 s) slowed at the walls by friction μ = 0.5{}",
            single.completed,
            single.runs,
            plan.single_cap_s,
            single.left_early,
            single.time_cap,
            single.ratio_mean,
            single.ratio_sd,
            if (single.ratio_mean - 4.0).abs() < 1.0 { "; agrees within 1" } else { "; differs from the paper's 4" }
        ),
    ));
    comparison.push(Comparison::new(
        "single microbot: relative spread sd/mean of the ratio",
        "nearly 100 % variability between trials",
        Some(1.0),
        single.ratio_relative_spread,
        format!("over {} completed runs (summary.csv)", single.completed),
    ));
    let best = bots.last().copied();
    if let Some(b) = best {
        let all_failed = bots.iter().map(|s| s.tangled + s.solver_failed).sum::<usize>();
        let all_cap = bots.iter().map(|s| s.time_cap).sum::<usize>();
        let all_outside = bots.iter().map(|s| s.did_not_enter).sum::<usize>();
        let all_completed = bots.iter().map(|s| s.completed).sum::<usize>();
        let all_runs = bots.iter().map(|s| s.runs).sum::<usize>();
        comparison.push(Comparison::new(
            format!("bucklebot 𝓕 = {:.0}: travelled length / path length", b.force),
            "bucklebots converge to the optimal path (→ 1) as 𝓕 increases, with little variability",
            Some(1.0),
            b.ratio_mean,
            format!(
                "{} of {} runs came back (ideal for this robot {:.2}, its centre stopping {:.0} mm short of the \
                 end); trend over 𝓕: {}. The 𝓕 ≈ 80–160 bucklebots, about as wide as the path, often dwell at \
                 the closed end, both microbots nose-first in its corners, held by the wall friction \
                 (docs/CONTACT.md, \"Dwell at a closed end\"; `end_dwell_s` in runs.csv)",
                b.completed,
                b.runs,
                b.ideal_ratio,
                0.5 * b.steady_depth_mm,
                bots.iter()
                    .map(|s| format!("𝓕 {:.0}: {:.2} ± {:.2} ({}/{})", s.force, s.ratio_mean, s.ratio_sd, s.completed, s.runs))
                    .collect::<Vec<_>>()
                    .join("; "),
            ),
        ));
        comparison.push(Comparison::new(
            "bucklebot runs that went to the end and came back, fraction",
            "a bucklebot sent into the closed path navigates to the closed end, bounces back and reappears",
            Some(1.0),
            all_completed as f64 / all_runs.max(1) as f64,
            format!(
                "{all_completed} of {all_runs} bucklebot runs over all 𝓕 came back having reached the end; {all_outside} did \
                 not enter the path, {all_cap} hit the {:.0} s cap inside, {all_failed} failed a step",
                plan.bucklebot_cap_s
            ),
        ));
    }
    comparison
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let plan = Plan::new(ctx.quick);
    let world = arena::shipped_world("dead_end")?;
    let width = arena::corridor_width(&world, f64::INFINITY);
    let bounds = world.bounds().ok_or("dead_end has no walls")?;
    if (bounds.max.x - PATH_LENGTH_MM).abs() > 1e-9 {
        return Err(format!("dead_end.toml: closed end at x = {} mm, expected {PATH_LENGTH_MM}", bounds.max.x).into());
    }
    let setup = Instant::now();
    let (robots, sizes) = robots(&plan)?;
    let setup_s = setup.elapsed().as_secs_f64();
    let (by_robot, simulation_s) = simulate(ctx, &plan, &world, &robots, &sizes, width)?;
    let tally = super::step_report(by_robot.iter().flatten().map(|r| r.1.tally.clone()));
    let (rows, summary) = tabulate(&robots, &sizes, &by_robot, width);
    ctx.out.write_csv("runs.csv", &rows)?;
    write_paths(ctx, &robots, &by_robot)?;
    let wall_times: Vec<serde_json::Value> = robots
        .iter()
        .zip(&by_robot)
        .map(|((label, _), runs)| json!({ "robot": label, "sum_s": runs.iter().map(|r| r.1.wall_s).sum::<f64>(),
            "max_s": runs.iter().map(|r| r.1.wall_s).fold(0.0, f64::max) }))
        .collect();
    ctx.out.write_csv("summary.csv", &summary)?;
    plot(ctx, &summary, width)?;
    scene(ctx, &world, &robots, &by_robot, width)?;
    let comparison = comparison(&plan, &summary);
    Ok(FigureReport {
        parameters: json!({
            "plan": plan,
            "world": "worlds/dead_end.toml",
            "corridor_width_mm": width,
            "path_length_mm": PATH_LENGTH_MM,
            "start": "outside the entrance on the axis, the front START_GAP_MM short of x = 0", "start_gap_mm": START_GAP_MM, "shim_mm": arena::THIN_SHIM_M * 1e3,
            "end_reach_mm": END_REACH_MM,
            "dt_l_over_vf": DT_TRAVEL,
            "seed": SEED,
            "robots": robots.iter().zip(&sizes).map(|((label, r), s)| json!({
                "robot": label, "kind": r.kind, "beam": r.beam, "steady_width_mm": s.0, "steady_depth_mm": s.1,
            })).collect::<Vec<_>>(),
            "definitions": {
                "travelled_length": "arc length of the centre's path (mean of the microbot centres, every step) from the start until x ≤ 0",
                "path_length": "round trip 2 L_p = 1600 mm",
                "completed": "reached the end (centre within end_reach_mm of the closed end) and came back to x ≤ 0",
            },
            "noise": "each microbot: random torque giving a free microbot D_r = 1/τ, τ = 1.3 s (BodyParams::from_groups)",
            "friction_microbot_wall": world.params.friction.microbot_wall,
        }),
        solver: super::arena_solver(
            "StepperConfig::for_contact(𝓕) (the beam's degree raised to contact_degree(𝓕))",
            &tally,
            "Stepper::step at a fixed step: contact of the beam with walls, microbots and itself in the step, the stepper's tunnelling guard and Brownian-bridge splitting of steps it cannot solve; the arena checks that the beam never crosses itself",
        ),
        results: json!({
            "summary": summary,
            "setup_time_s": setup_s,
            "simulation_time_s": simulation_s,
            "steps": rows.iter().map(|r| r.steps).sum::<usize>(),
            "redone_steps": rows.iter().map(|r| r.redone_steps).sum::<usize>(),
            "run_wall_time_s": wall_times,
        }),
        comparison,
    })
}
