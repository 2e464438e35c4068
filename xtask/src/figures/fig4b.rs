//! Fig. 4b: probing two closed paths — the time a noisy bucklebot at 𝓕 ≈ 560 takes to go to the
//! closed end of a short and of a long path and reappear at the start.
//!
//! **World.** `worlds/closed_paths.toml`: two corridors 120 mm wide opening on x = 0, the short
//! one straight along y = 0 to x = 1000 mm, the long one L-shaped from y = 300 mm: 900 mm along
//! +x, then 900 mm up (+y), 1800 mm along its centreline; both closed at the far end.
//!
//! **Runs.** The bucklebot of `paper::beam_for_force(560)` (0.102 mm shim, ℓ = 223 mm) starts on
//! its noise-free steady arch outside the path, on its axis, its front [`START_GAP_MM`] short of
//! the entrance, heading in (+x), with the microbots' noise (D_r = 1/τ, τ = 1.3 s, see
//! [`super::arena`]). The protocol is [`arena::Trip`]: the *return time* runs from the centre
//! entering (crossing x = 0 inward through the path's mouth) to its being back at x ≤ 0, having
//! come within [`END_REACH_MM`] of the closed end. A run ends there, at the cap, or when the
//! arena's guards give up (tangled beam, failed step), and is reported as such. The reference `ideal_return_s` is the centre's
//! shortest round trip (to half the robot's depth from the end wall, along the centreline) at the
//! steady speed V_f sin ψ.
//!
//! Files: `runs.csv`, `summary.csv`, `plot.svg` (return times per path), `scene.svg` (paths and
//! frames of one run per path).

use super::arena::{self, Kind, Outcome, Robot, RunSpec, Trip};
use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::Result;
use crate::paper::{self, PhysicalBeam};
use crate::plot::{self, Axis, LegendPosition, Panel, Scene, Series, Style, PALETTE, REFERENCE};
use bucklebot_contact::geometry::Vec2;
use bucklebot_contact::World;
use serde::Serialize;
use serde_json::json;
use std::time::Instant;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig4b",
    description: "return time of a noisy bucklebot (𝓕 ≈ 560) probing a short (1 m) and a long (1.8 m, L-shaped) closed path",
    run,
    sharded: true,
};

/// Seed of the noise streams (path p uses SEED + p).
const SEED: u64 = 0x4b00;
/// Target 𝓕 of the paper's probing experiment.
pub const FORCE: f64 = 560.0;
/// Gap between the bucklebot's front and the entrance at the start (outside, on the axis), mm.
pub const START_GAP_MM: f64 = 10.0;
/// "Reached the end": the centre within this distance of the closed end, mm.
pub const END_REACH_MM: f64 = 150.0;
/// Step, in units of ℓ/V_f.
const DT_TRAVEL: f64 = 0.005;
/// The paper's return times (short, long), s.
const PAPER_S: [f64; 2] = [14.0, 25.0];

/// A closed path of the world.
#[derive(Debug, Clone, Serialize)]
struct Path {
    name: &'static str,
    /// Centreline, mm (entrance first).
    centerline: Vec<[f64; 2]>,
    length_mm: f64,
}

impl Path {
    fn entrance(&self) -> Vec2 {
        Vec2::new(self.centerline[0][0], self.centerline[0][1])
    }
    fn end(&self) -> Vec2 {
        let p = self.centerline[self.centerline.len() - 1];
        Vec2::new(p[0], p[1])
    }
}

/// The two paths of `closed_paths.toml` (checked against the world's walls).
fn paths(world: &bucklebot_contact::World) -> Result<[Path; 2]> {
    let short = Path { name: "short", centerline: vec![[0.0, 0.0], [1000.0, 0.0]], length_mm: 1000.0 };
    let long = Path {
        name: "long",
        centerline: vec![[0.0, 300.0], [900.0, 300.0], [900.0, 1200.0]],
        length_mm: 1800.0,
    };
    // The end walls must be where the centrelines end: a wall segment across each end point.
    for p in [&short, &long] {
        let e = p.end();
        let across = world.walls.iter().any(|w| {
            bucklebot_contact::geometry::point_segment(e, w).distance < 1e-6 && (w.a - w.b).norm() > 100.0
        });
        if !across {
            return Err(format!("closed_paths.toml: no end wall across the {} path's end {e:?}", p.name).into());
        }
    }
    Ok([short, long])
}

#[derive(Debug, Clone, Serialize)]
struct Plan {
    runs: usize,
    cap_s: f64,
}

/// One row of `runs.csv`.
#[derive(Debug, Clone, Serialize)]
struct RunRow {
    path: &'static str,
    path_length_mm: f64,
    run: usize,
    outcome: &'static str,
    reached_end: bool,
    time_s: f64,
    return_time_s: Option<f64>,
    travelled_mm: f64,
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
    path: &'static str,
    path_length_mm: f64,
    runs: usize,
    returned: usize,
    time_cap: usize,
    tangled: usize,
    solver_failed: usize,
    return_mean_s: f64,
    return_sd_s: f64,
    return_min_s: f64,
    return_max_s: f64,
    ideal_return_s: f64,
    paper_s: f64,
    /// Runs that came back without reaching the end (appended column).
    left_early: usize,
    /// Runs that never entered the path (appended column).
    did_not_enter: usize,
}

/// The short path's long walls lie within this |y| of its axis (mm), the long path's beyond it.
const SHORT_PATH_WALLS_MM: f64 = 200.0;

/// The runs on each path (short, long), in run order, with their trips.
type ByPath = Vec<Vec<(usize, arena::RunResult, Trip)>>;

/// The world, its two paths and the bucklebot sent into them.
struct Setup {
    world: World,
    paths: [Path; 2],
    beam: PhysicalBeam,
    robot: Robot,
    /// The bucklebot's steady width and depth, mm.
    width_mm: f64,
    depth_mm: f64,
    /// Its steady speed V_f sin ψ, mm/s.
    speed_mm_s: f64,
}

fn setup() -> Result<Setup> {
    let world = arena::shipped_world("closed_paths")?;
    let paths = paths(&world)?;
    let beam = paper::beam_for_force(FORCE)?;
    let robot = Robot { kind: Kind::Bucklebot, beam };
    let (width_mm, depth_mm) = arena::steady_size_mm(&robot)?;
    let steady = bucklebot_elastica::solve_steady(
        &bucklebot_elastica::SteadyProblem::new(beam.groups.force, beam.groups.lambda),
        &bucklebot_elastica::SteadyConfig::default(),
    )?;
    let speed_mm_s = paper::microbot().free_speed_m_s * 1e3 * steady.v_over_vf;

    Ok(Setup { world, paths, beam, robot, width_mm, depth_mm, speed_mm_s })
}

/// Every run on both paths (the long path first), and the time they took.
fn simulate(ctx: &Ctx, plan: &Plan, setup: &Setup) -> Result<(ByPath, f64)> {
    let Setup { world, paths, robot, depth_mm, .. } = setup;
    let (robot, depth_mm) = (*robot, *depth_mm);
    let path_width = arena::corridor_width(world, SHORT_PATH_WALLS_MM);
    let tasks: Vec<(usize, usize)> = (0..2).flat_map(|p| (0..plan.runs).map(move |r| (p, r))).rev().collect();
    let sim = Instant::now();
    let results = ctx.runs("fig4b runs", &tasks, |&(p, r), progress| -> Result<((usize, usize), arena::RunResult, Trip)> {
            let path = &paths[p];
            let start_x = -(0.5 * depth_mm + START_GAP_MM);
            let spec = RunSpec {
                world_mm: world,
                robot,
                start_mm: path.entrance() + Vec2::new(start_x, 0.0),
                heading: 0.0,
                seed: SEED + p as u64,
                run: r as u64,
                dt_travel: DT_TRAVEL,
                cap_s: plan.cap_s,
                sample_every: 4,
                frame_every_s: Some(2.0),
            };
            // Both corridors are as wide as the short one (`closed_paths.toml`).
            let mouth = (path.entrance().y - 0.5 * path_width, path.entrance().y + 0.5 * path_width);
            let mut trip = Trip::new(path.end(), END_REACH_MM, start_x).with_mouth(mouth.0, mouth.1);
            let result = arena::run(&spec, &mut |probe| trip.update(probe))
                .map_err(|e| format!("{} path run {r}: {e}", path.name))?;
            progress.done(arena::progress_label(&result, trip.outcome_label(&result.outcome)));
            Ok(((p, r), result, trip))
        })?;
    let simulation_s = sim.elapsed().as_secs_f64();
    let mut by_path: ByPath = vec![Vec::new(), Vec::new()];
    for ((p, r), res, trip) in results {
        by_path[p].push((r, res, trip));
    }
    for runs in &mut by_path {
        runs.sort_by_key(|r| r.0);
    }
    Ok((by_path, simulation_s))
}

/// The rows of `runs.csv` and `summary.csv`.
fn tabulate(setup: &Setup, by_path: &ByPath) -> (Vec<RunRow>, Vec<SummaryRow>) {
    let Setup { paths, depth_mm, speed_mm_s, .. } = setup;
    let (depth_mm, speed_mm_s) = (*depth_mm, *speed_mm_s);
    let mut rows = Vec::new();
    let mut summary = Vec::new();
    for (p, path) in paths.iter().enumerate() {
        let mut times = Vec::new();
        let (mut cap, mut tangled, mut failed, mut left_early, mut not_entered) = (0, 0, 0, 0, 0);
        for (r, res, trip) in &by_path[p] {
            let label = trip.outcome_label(&res.outcome);
            match label {
                "time_cap" => cap += 1,
                "left_early" => left_early += 1,
                "did_not_enter" => not_entered += 1,
                "tangled" => tangled += 1,
                "solver_failed" => failed += 1,
                _ => {}
            }
            let back = if label == "back" { trip.inside_s() } else { None };
            if let Some(t) = back {
                times.push(t);
            }
            rows.push(RunRow {
                path: path.name,
                path_length_mm: path.length_mm,
                run: *r,
                outcome: label,
                reached_end: trip.reached,
                time_s: res.time_s,
                return_time_s: back,
                travelled_mm: trip.inside_mm(res.travelled_mm),
                steps: res.steps,
                redone_steps: res.redone,
                contact_rejections: res.contact_rejections,
                bridged_steps: res.bridged,
                detail: match &res.outcome {
                    Outcome::SolverFailed(e) => e.clone(),
                    _ => String::new(),
                },
                end_dwell_s: trip.end_dwell_s,
            });
        }
        let (mean, sd) = arena::mean_sd(&times);
        let ideal = 2.0 * (path.length_mm - 0.5 * depth_mm) / speed_mm_s;
        summary.push(SummaryRow {
            path: path.name,
            path_length_mm: path.length_mm,
            runs: by_path[p].len(),
            returned: times.len(),
            time_cap: cap,
            tangled,
            solver_failed: failed,
            return_mean_s: mean,
            return_sd_s: sd,
            return_min_s: times.iter().copied().fold(f64::NAN, f64::min),
            return_max_s: times.iter().copied().fold(f64::NAN, f64::max),
            ideal_return_s: ideal,
            paper_s: PAPER_S[p],
            left_early,
            did_not_enter: not_entered,
        });
    }
    (rows, summary)
}

/// `plot.svg`: return times per path (each run a point), the paper's and the ideal times.
fn plot(ctx: &Ctx, beam: &PhysicalBeam, rows: &[RunRow], summary: &[SummaryRow]) -> Result<()> {
    let mut series = Vec::new();
    for (p, s) in summary.iter().enumerate() {
        let x = s.path_length_mm;
        let pts: Vec<(f64, f64)> = rows.iter().filter(|r| r.path == s.path).filter_map(|r| r.return_time_s.map(|t| (x, t))).collect();
        series.push(Series::new(format!("{} path: runs back ({}/{})", s.path, s.returned, s.runs), pts, Style::Points, PALETTE[p]));
    }
    series.push(Series::new(
        "paper (14 s, 25 s)",
        summary.iter().map(|s| (s.path_length_mm, s.paper_s)).collect(),
        Style::Dashed,
        REFERENCE,
    ));
    series.push(Series::new(
        "shortest round trip at V_f sin ψ",
        summary.iter().map(|s| (s.path_length_mm, s.ideal_return_s)).collect(),
        Style::Line,
        PALETTE[3],
    ));
    let t_max = rows.iter().filter_map(|r| r.return_time_s).fold(30.0_f64, f64::max) * 1.1;
    let svg = plot::line_panels(
        &[Panel {
            title: format!("(b) probing closed paths at 𝓕 = {:.0} (ℓ = {:.0} mm): return time", beam.groups.force, beam.length_m * 1e3),
            x: Axis::linear("path length along the centreline (mm)", 800.0, 2000.0),
            y: Axis::linear("time back at the start (s)", 0.0, t_max),
            series,
            legend: LegendPosition::UpperLeft,
        }],
        (900, 560),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;

    Ok(())
}

/// `scene.svg`: on each path the first run that came back (else run 0), centre path and frames.
fn scene(ctx: &Ctx, setup: &Setup, by_path: &ByPath) -> Result<()> {
    let Setup { world, paths, .. } = setup;
    let shown: Vec<&(usize, arena::RunResult, Trip)> = by_path
        .iter()
        .filter_map(|runs| runs.iter().find(|r| r.2.label() == "back" && r.1.outcome == Outcome::Done).or(runs.first()))
        .collect();
    let mut shapes = arena::wall_shapes(world);
    let t_scene = shown.iter().map(|r| r.1.time_s).fold(1e-9, f64::max);
    let (l_mm, w_mm) = {
        let m = paper::microbot();
        (m.length_m * 1e3, m.width_m * 1e3)
    };
    for (_, res, _) in &shown {
        shapes.extend(arena::path_shapes(&res.path, t_scene, 2));
        for f in &res.frames {
            shapes.extend(arena::frame_shapes(f, l_mm, w_mm, t_scene));
        }
    }
    let caption: Vec<String> = shown
        .iter()
        .zip(paths)
        .map(|((r, res, trip), p)| {
            let label = if res.outcome == Outcome::Done { trip.label() } else { res.outcome.label() }.replace('_', " ");
            format!("{} path run {r} ({label})", p.name)
        })
        .collect();
    let scene = plot::scene(
        &Scene {
            title: format!("{}: centre path and frames every 2 s, coloured by time", caption.join(", ")),
            shapes,
            scale_bar: Some((50.0, "50 mm".to_string())),
            colour_bar: Some(("t (s)".to_string(), (0.0, t_scene))),
        },
        (800, 800),
    )?;
    ctx.out.write_svg("scene.svg", &scene)?;

    Ok(())
}

/// The comparison with the paper.
fn comparison(plan: &Plan, setup: &Setup, summary: &[SummaryRow]) -> Vec<Comparison> {
    let Setup { world, width_mm, speed_mm_s, .. } = setup;
    let (width_mm, speed_mm_s) = (*width_mm, *speed_mm_s);
    let mut comparison = Vec::new();
    for s in summary {
        comparison.push(Comparison::new(
            format!("return time, {} path ({:.0} mm), s", s.path, s.path_length_mm),
            format!("the bucklebot reappears at the start after {:.0} s", s.paper_s),
            Some(s.paper_s),
            s.return_mean_s,
            format!(
                "{} of {} runs came back (mean {:.1} ± {:.1} s, range {:.1}–{:.1} s); {} hit the {:.0} s cap, {} tangled, {} failed. \
                 The shortest round trip of the centre at the steady speed {:.0} mm/s takes {:.1} s; the rest is the turn at the \
                 closed end{}. Our bucklebot is {:.0} mm wide at rest in a {:.0} mm path",
                s.returned,
                s.runs,
                s.return_mean_s,
                s.return_sd_s,
                s.return_min_s,
                s.return_max_s,
                s.time_cap,
                plan.cap_s,
                s.tangled,
                s.solver_failed,
                speed_mm_s,
                s.ideal_return_s,
                if s.path == "long" { " and at the corner" } else { "" },
                width_mm,
                arena::corridor_width(world, SHORT_PATH_WALLS_MM)
            ),
        ));
    }
    if summary.iter().all(|s| s.return_mean_s.is_finite()) {
        comparison.push(Comparison::new(
            "ratio of the return times, long / short",
            "25 s / 14 s ≈ 1.8: the two paths are told apart",
            Some(PAPER_S[1] / PAPER_S[0]),
            summary[1].return_mean_s / summary[0].return_mean_s,
            format!(
                "path lengths 1800/1000; the shortest round trips give {:.2}",
                summary[1].ideal_return_s / summary[0].ideal_return_s
            ),
        ));
    }
    for s in summary {
        comparison.push(Comparison::new(
            format!("return time over the shortest round trip at the steady speed, {} path", s.path),
            "(the paper gives no path lengths: ours are a stated choice, so its return times are not cited as agreement)",
            None,
            s.return_mean_s / s.ideal_return_s,
            format!("mean return {:.1} s over the ideal there-and-back {:.1} s", s.return_mean_s, s.ideal_return_s),
        ));
    }
    if summary.iter().all(|s| s.return_mean_s.is_finite()) && summary.len() == 2 {
        let times = summary[1].return_mean_s / summary[0].return_mean_s;
        let lengths = summary[1].path_length_mm / summary[0].path_length_mm;
        comparison.push(Comparison::new(
            "ratio of the return times over the ratio of the path lengths, long / short",
            "a bucklebot tells the two paths apart by its return time",
            Some(1.0),
            times / lengths,
            format!(
                "return times {times:.2}, path lengths {lengths:.2} ({:.0}/{:.0} mm)",
                summary[1].path_length_mm, summary[0].path_length_mm
            ),
        ));
    }
    comparison
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let plan = if ctx.quick { Plan { runs: 1, cap_s: 0.5 } } else { Plan { runs: 16, cap_s: 60.0 } };
    let setup = setup()?;
    let (by_path, simulation_s) = simulate(ctx, &plan, &setup)?;
    let tally = super::step_report(by_path.iter().flatten().map(|r| r.1.tally.clone()));
    let (rows, summary) = tabulate(&setup, &by_path);
    ctx.out.write_csv("runs.csv", &rows)?;
    let Setup { paths, beam, width_mm, depth_mm, speed_mm_s, .. } = &setup;
    let wall_times: Vec<serde_json::Value> = paths
        .iter()
        .zip(&by_path)
        .map(|(p, runs)| json!({ "path": p.name, "sum_s": runs.iter().map(|r| r.1.wall_s).sum::<f64>(),
            "max_s": runs.iter().map(|r| r.1.wall_s).fold(0.0, f64::max) }))
        .collect();
    ctx.out.write_csv("summary.csv", &summary)?;
    plot(ctx, beam, &rows, &summary)?;
    scene(ctx, &setup, &by_path)?;
    let comparison = comparison(&plan, &setup, &summary);
    Ok(FigureReport {
        parameters: json!({
            "plan": plan,
            "world": "worlds/closed_paths.toml",
            "paths": paths,
            "beam": beam,
            "steady_width_mm": width_mm,
            "steady_depth_mm": depth_mm,
            "steady_speed_mm_s": speed_mm_s,
            "start": "outside the entrance on the path axis, front START_GAP_MM short of x = 0", "start_gap_mm": START_GAP_MM,
            "end_reach_mm": END_REACH_MM,
            "dt_l_over_vf": DT_TRAVEL,
            "seed": SEED,
            "noise": "each microbot: random torque giving a free microbot D_r = 1/τ, τ = 1.3 s (BodyParams::from_groups)",
            "return_time": "from the centre entering (crossing x = 0 inward through the path's mouth) to its being back at x ≤ 0, having come within end_reach_mm of the closed end (arena::Trip)",
        }),
        solver: super::arena_solver(
            "StepperConfig::for_contact(𝓕) (the beam's degree raised to contact_degree(𝓕))",
            &tally,
            "as fig4a (arena: Stepper::step with contact of the beam with walls, microbots and itself; a run whose step fails is reported as failed)",
        ),
        results: json!({
            "summary": summary,
            "simulation_time_s": simulation_s,
            "steps": rows.iter().map(|r| r.steps).sum::<usize>(),
            "redone_steps": rows.iter().map(|r| r.redone_steps).sum::<usize>(),
            "run_wall_time_s": wall_times,
        }),
        comparison,
    })
}

