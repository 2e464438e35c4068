//! Fig. 1b–c: a single noisy microbot in a maze stays trapped; a bucklebot solves it.
//!
//! **Maze.** The shipped `worlds/maze.toml` (8 × 6 cells of 50 mm) is narrower than any
//! bucklebot: its corridors are 50 mm, and the bucklebot chosen here is [`FORCE`] ≈ 160 on the
//! 0.102 mm shim (ℓ = 119 mm), 87 mm wide at rest (`arena::steady_size_mm`; at ψ → π/2 the
//! collars are about ½ℓ apart, plus a microbot width), and it could only squeeze through 50 mm
//! over short constrictions (δ_min = π ℓ/√𝓕 ≈ 30 mm is the beam's own limit; the microbots' bodies
//! add to it). The figure therefore runs `worlds/maze_bucklebot.toml`, a 5 × 4 perfect maze of
//! 120 mm cells (600 × 480 mm, the paper's scale of 50 mm scale bars): the start is the
//! bottom-left cell, closed on the left so that the only way out is the exit on the right of the
//! top row; a 12-cell solution with 9 turns and an 8-cell dead-end pocket entered from the second
//! cell. The figure checks both mazes against the bucklebot: `results.maze_check`.
//!
//! **Runs.** Each robot starts with its centre at the centre of the start cell, heading +x (into
//! the maze): the bucklebot on its noise-free steady arch (it fits in a cell), the single
//! microbot at rest; both with each microbot's random torque (D_r = 1/τ, τ = 1.3 s; see
//! [`super::arena`]). A run ends when the centre has *exited* (crossed the exit line, the maze's
//! right side in the top row), at the cap ("did not exit within T"), or when the arena's guards
//! give up (tangled beam, failed step). Time to exit is counted from the start.
//!
//! Files: `exits.csv` (one row per run), `plot.svg` (the maze with the centre paths of a
//! bucklebot and of a single microbot, coloured by time), `times.svg` (exit times per run).

use super::arena::{self, Kind, Outcome, Robot, RunSpec};
use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::Result;
use crate::paper::PhysicalBeam;
use crate::plot::{self, Axis, LegendPosition, Panel, Scene, Series, Shape, Style, PALETTE, REFERENCE};
use bucklebot_contact::file::WorldFile;
use bucklebot_contact::geometry::Vec2;
use bucklebot_contact::World;
use bucklebot_contact::maze::Maze;
use serde::Serialize;
use serde_json::json;
use std::collections::BTreeSet;
use std::time::Instant;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig1",
    description: "time to exit a maze of 120 mm corridors: noisy single microbots versus a bucklebot (𝓕 ≈ 160)",
    run,
    sharded: true,
};

/// Seed of the noise streams (robot k uses SEED + k).
const SEED: u64 = 0x1c00;
/// Target 𝓕 of the bucklebot.
pub const FORCE: f64 = 160.0;
/// Slack below the exit's lower edge for a centre crossing the exit line, mm (the centre of a
/// robot sliding out along the exit's lower wall stays above it by half its width).
const EXIT_SLACK_MM: f64 = 1.0;
/// The paper's time for the bucklebot to solve its maze, s.
const PAPER_EXIT_S: f64 = 25.0;
/// Step, in units of ℓ/V_f.
const DT_TRAVEL: f64 = 0.005;

#[derive(Debug, Clone, Serialize)]
struct Plan {
    bucklebot_runs: usize,
    single_runs: usize,
    bucklebot_cap_s: f64,
    single_cap_s: f64,
}

/// One row of `exits.csv`.
#[derive(Debug, Clone, Serialize)]
struct ExitRow {
    robot: &'static str,
    run: usize,
    outcome: &'static str,
    exit_time_s: Option<f64>,
    time_s: f64,
    travelled_mm: f64,
    cells_visited: usize,
    steps: usize,
    redone_steps: usize,
    contact_rejections: usize,
    bridged_steps: usize,
    detail: String,
}

/// The maze of a world file: its layout, cell size and origin.
fn maze_of(name: &str) -> Result<(Maze, f64, Vec2)> {
    let path = crate::output::workspace_root().join("worlds").join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let file = WorldFile::from_toml_str(&text)?;
    let spec = file.mazes.first().ok_or_else(|| format!("{}: no [[maze]]", path.display()))?;
    Ok((Maze::parse(&spec.layout)?, spec.cell, Vec2::new(spec.origin[0], spec.origin[1])))
}

/// One maze run: (robot, run), the result, the exit label, the cells the centre visited.
type MazeRun = ((usize, usize), arena::RunResult, String, BTreeSet<(i64, i64)>);

/// Summary of one robot's runs.
#[derive(Debug, Clone, Serialize)]
struct Summary {
    robot: &'static str,
    runs: usize,
    exited: usize,
    escaped_elsewhere: usize,
    time_cap: usize,
    tangled: usize,
    solver_failed: usize,
    exit_mean_s: f64,
    exit_sd_s: f64,
    exit_median_s: f64,
    exit_min_s: f64,
    exit_max_s: f64,
    cells_visited_mean: f64,
    cap_s: f64,
}

/// The runs of each robot (bucklebot, single microbot), in run order: the run, its result, its
/// exit label and the number of maze cells it visited.
type ByRobot = Vec<Vec<(usize, arena::RunResult, &'static str, usize)>>;

/// The maze, the robots and the checks that the bucklebot fits.
struct Setup {
    world: World,
    maze: Maze,
    /// Cell size (the corridor of a maze of zero-thickness walls), mm.
    cell: f64,
    /// The maze's lower-left corner, mm.
    origin: Vec2,
    maze_w: f64,
    maze_h: f64,
    /// Cells of the solution path from the entrance to the exit.
    solution_cells: usize,
    beam: PhysicalBeam,
    bucklebot: Robot,
    /// The bucklebot's steady width and depth, mm.
    width_mm: f64,
    /// The corridor of the shipped worlds/maze.toml, mm.
    shipped_cell: f64,
    maze_check: serde_json::Value,
    /// (name, robot, runs, time cap s).
    robots: [(&'static str, Robot, usize, f64); 2],
}

fn setup(plan: &Plan) -> Result<Setup> {
    let world = arena::shipped_world("maze_bucklebot")?;
    let (maze, cell, origin) = maze_of("maze_bucklebot")?;
    let (maze_w, maze_h) = (maze.cols as f64 * cell, maze.rows as f64 * cell);
    let solution = maze
        .path((maze.rows - 1, 0), (0, maze.cols - 1))
        .ok_or("maze_bucklebot: the exit cannot be reached from the entrance")?;
    let reachable = maze.reachable((maze.rows - 1, 0));
    let beam = arena::beam_on_thin_shim(FORCE)?;
    let bucklebot = Robot { kind: Kind::Bucklebot, beam };
    let single = Robot { kind: Kind::Single, beam };
    let (width_mm, depth_mm) = arena::steady_size_mm(&bucklebot)?;
    let (shipped, shipped_cell, _) = maze_of("maze")?;
    // Smallest corridor of a maze of zero-thickness walls: the cell size.
    let maze_check = json!({
        "bucklebot_steady_width_mm": width_mm,
        "bucklebot_steady_depth_mm": depth_mm,
        "beam_limit_delta_min_mm": std::f64::consts::PI / beam.groups.force.sqrt() * beam.length_m * 1e3,
        "shipped_maze": { "file": "worlds/maze.toml", "cells": [shipped.cols, shipped.rows], "corridor_mm": shipped_cell,
                          "fits": shipped_cell >= width_mm },
        "used_maze": { "file": "worlds/maze_bucklebot.toml", "cells": [maze.cols, maze.rows], "corridor_mm": cell,
                       "fits": cell >= width_mm, "solution_cells": solution.len(), "reachable_cells": reachable,
                       "solution_length_mm": solution.len() as f64 * cell },
    });
    if cell < width_mm {
        return Err(format!("maze_bucklebot.toml: corridors of {cell} mm are narrower than the bucklebot ({width_mm:.0} mm)").into());
    }
    if depth_mm >= cell {
        return Err(format!("the bucklebot ({depth_mm:.0} mm deep) does not fit in a {cell} mm start cell").into());
    }
    let robots: [(&'static str, Robot, usize, f64); 2] = [
        ("bucklebot", bucklebot, plan.bucklebot_runs, plan.bucklebot_cap_s),
        ("single microbot", single, plan.single_runs, plan.single_cap_s),
    ];
    Ok(Setup {
        world,
        maze,
        cell,
        origin,
        maze_w,
        maze_h,
        solution_cells: solution.len(),
        beam,
        bucklebot,
        width_mm,
        shipped_cell,
        maze_check,
        robots,
    })
}

/// Every run of both robots, and the time they took.
fn simulate(ctx: &Ctx, setup: &Setup) -> Result<(ByRobot, f64)> {
    let Setup { world, robots, .. } = setup;
    let (cell, origin, maze_w, maze_h) = (setup.cell, setup.origin, setup.maze_w, setup.maze_h);
    let tasks: Vec<(usize, usize)> = (0..2).flat_map(|k| (0..robots[k].2).map(move |r| (k, r))).collect();
    let sim = Instant::now();
    let start = origin + Vec2::new(0.5 * cell, 0.5 * cell); // centre of the start cell
    let results = ctx.runs("fig1 runs", &tasks, |&(k, r), progress| -> Result<MazeRun> {
            let (_, robot, _, cap_s) = robots[k];
            let spec = RunSpec {
                world_mm: world,
                robot,
                start_mm: start,
                heading: 0.0,
                seed: SEED + k as u64,
                run: r as u64,
                dt_travel: DT_TRAVEL,
                cap_s,
                sample_every: 4,
                frame_every_s: (k == 0).then_some(2.0),
            };
            let mut label = "";
            let mut cells = BTreeSet::new();
            let result = arena::run(&spec, &mut |p| {
                let c = p.center_mm - origin;
                if c.x >= 0.0 && c.x < maze_w && c.y >= 0.0 && c.y < maze_h {
                    cells.insert(((c.y / cell).floor() as i64, (c.x / cell).floor() as i64));
                    return false;
                }
                // Outside the maze: past the exit line (the only opening), or — were a wall
                // crossed — anywhere else.
                label = if c.x > maze_w && c.y > maze_h - cell - EXIT_SLACK_MM { "exited" } else { "escaped_elsewhere" };
                true
            })
            .map_err(|e| format!("{} run {r}: {e}", robots[k].0))?;
            progress.done(arena::progress_label(&result, label));
            Ok(((k, r), result, label.to_string(), cells))
        })?;
    let simulation_s = sim.elapsed().as_secs_f64();
    let mut by_robot: ByRobot = vec![Vec::new(), Vec::new()];
    for ((k, r), res, label, cells) in results {
        let label = ["exited", "escaped_elsewhere"].into_iter().find(|l| *l == label).unwrap_or("");
        by_robot[k].push((r, res, label, cells.len()));
    }
    for runs in &mut by_robot {
        runs.sort_by_key(|r| r.0);
    }

    Ok((by_robot, simulation_s))
}

/// The rows of `exits.csv` and the per-robot summaries.
fn tabulate(setup: &Setup, by_robot: &ByRobot) -> (Vec<ExitRow>, Vec<Summary>) {
    let robots = &setup.robots;
    let mut rows = Vec::new();
    let mut summaries = Vec::new();
    for (k, (name, _, _, cap_s)) in robots.iter().enumerate() {
        let mut times = Vec::new();
        let mut counts = [0usize; 5];
        let mut visited = Vec::new();
        for (r, res, label, cells) in &by_robot[k] {
            let outcome = match &res.outcome {
                Outcome::Done => *label,
                other => other.label(),
            };
            let slot = ["exited", "escaped_elsewhere", "time_cap", "tangled", "solver_failed"]
                .iter()
                .position(|s| *s == outcome)
                .unwrap_or(4);
            counts[slot] += 1;
            let exit = (outcome == "exited").then_some(res.time_s);
            if let Some(t) = exit {
                times.push(t);
            }
            visited.push(*cells as f64);
            rows.push(ExitRow {
                robot: name,
                run: *r,
                outcome,
                exit_time_s: exit,
                time_s: res.time_s,
                travelled_mm: res.travelled_mm,
                cells_visited: *cells,
                steps: res.steps,
                redone_steps: res.redone,
                contact_rejections: res.contact_rejections,
                bridged_steps: res.bridged,
                detail: match &res.outcome {
                    Outcome::SolverFailed(e) => e.clone(),
                    _ => String::new(),
                },
            });
        }
        let (mean, sd) = arena::mean_sd(&times);
        summaries.push(Summary {
            robot: name,
            runs: by_robot[k].len(),
            exited: counts[0],
            escaped_elsewhere: counts[1],
            time_cap: counts[2],
            tangled: counts[3],
            solver_failed: counts[4],
            exit_mean_s: mean,
            exit_sd_s: sd,
            exit_median_s: arena::median(&times),
            exit_min_s: times.iter().copied().fold(f64::NAN, f64::min),
            exit_max_s: times.iter().copied().fold(f64::NAN, f64::max),
            cells_visited_mean: arena::mean_sd(&visited).0,
            cap_s: *cap_s,
        });
    }
    (rows, summaries)
}

/// `plot.svg`: the maze scene, bucklebot (left) and single microbot (right, shifted).
fn scene(ctx: &Ctx, setup: &Setup, by_robot: &ByRobot, summaries: &[Summary]) -> Result<()> {
    let Setup { world, beam, .. } = setup;
    let (cell, maze_w) = (setup.cell, setup.maze_w);
    let shift = Vec2::new(maze_w + 2.5 * cell, 0.0);
    let mut shapes = Vec::new();
    let (l_mm, w_mm) = {
        let m = crate::paper::microbot();
        (m.length_m * 1e3, m.width_m * 1e3)
    };
    // Shown: the first bucklebot run that exited (else run 0) and single-microbot run 0.
    let shown: Vec<Option<&(usize, arena::RunResult, &'static str, usize)>> = vec![
        by_robot[0].iter().find(|r| r.2 == "exited" && r.1.outcome == Outcome::Done).or(by_robot[0].first()),
        by_robot[1].first(),
    ];
    let t_max = shown.iter().flatten().map(|r| r.1.time_s).fold(1e-9, f64::max);
    for (k, run) in shown.iter().enumerate() {
        let off = if k == 0 { Vec2::zeros() } else { shift };
        for w in &world.walls {
            shapes.push(Shape::Line {
                points: vec![(w.a.x + off.x, w.a.y + off.y), (w.b.x + off.x, w.b.y + off.y)],
                color: REFERENCE,
                width: 3,
            });
        }
        if let Some((_, res, _, _)) = run {
            let path: Vec<(f64, f64, f64)> = res.path.iter().map(|p| (p.0, p.1 + off.x, p.2 + off.y)).collect();
            shapes.extend(arena::path_shapes(&path, t_max, 2));
            for f in &res.frames {
                shapes.extend(arena::frame_shapes(f, l_mm, w_mm, t_max));
            }
        }
    }
    let shown_run = |k: usize| shown[k].map_or("none".to_string(), |r| format!("run {}", r.0));
    let describe = |s: &Summary| match s.exited {
        0 => format!("{}: none of {} exited within {:.0} s", s.robot, s.runs, s.cap_s),
        n => format!("{}: {n}/{} exited, median {:.1} s", s.robot, s.runs, s.exit_median_s),
    };
    let scene = plot::scene(
        &Scene {
            title: format!("(c) bucklebot 𝓕 = {:.0}, {} (left, frames every 2 s) · (b) single microbot, {} (right) — {}; {}",
                beam.groups.force, shown_run(0), shown_run(1), describe(&summaries[0]), describe(&summaries[1])),
            shapes,
            scale_bar: Some((50.0, "50 mm".to_string())),
            colour_bar: Some(("t (s)".to_string(), (0.0, t_max))),
        },
        (1300, 560),
    )?;
    ctx.out.write_svg("plot.svg", &scene)?;

    Ok(())
}

/// `times.svg`: the exit time of every run; runs that did not exit are drawn at their cap.
fn times_plot(ctx: &Ctx, setup: &Setup, rows: &[ExitRow], summaries: &[Summary]) -> Result<()> {
    let robots = &setup.robots;
    let mut series = Vec::new();
    for (k, s) in summaries.iter().enumerate() {
        let exited: Vec<(f64, f64)> = rows.iter().filter(|r| r.robot == s.robot).filter_map(|r| r.exit_time_s.map(|t| (r.run as f64, t))).collect();
        let not: Vec<(f64, f64)> = rows.iter().filter(|r| r.robot == s.robot && r.exit_time_s.is_none()).map(|r| (r.run as f64, r.time_s)).collect();
        series.push(Series::new(format!("{}: exited", s.robot), exited, Style::Points, PALETTE[k]));
        series.push(Series::new(format!("{}: not exited (at its end time)", s.robot), not, Style::Points, PALETTE[k + 4]));
    }
    let last_run = robots.iter().map(|r| r.2).max().unwrap_or(1) as f64 - 0.5;
    series.push(Series::new("paper: bucklebot ≈ 25 s", vec![(-0.5, PAPER_EXIT_S), (last_run, PAPER_EXIT_S)], Style::Dashed, REFERENCE));
    // Headroom above the data for the legend.
    let y_max = rows.iter().map(|r| r.time_s).fold(PAPER_EXIT_S, f64::max) * 1.45;
    let times = plot::line_panels(
        &[Panel {
            title: "time to exit the maze (runs that did not exit: where they ended)".into(),
            x: Axis::integers("run", -0.5, last_run),
            y: Axis::linear("t (s)", 0.0, y_max),
            series,
            legend: LegendPosition::UpperRight,
        }],
        (800, 480),
    )?;
    ctx.out.write_svg("times.svg", &times)?;

    Ok(())
}

/// The comparison with the paper.
fn comparison(setup: &Setup, rows: &[ExitRow], summaries: &[Summary]) -> Result<Vec<Comparison>> {
    let (b, m) = (&summaries[0], &summaries[1]);
    let Setup { maze, beam, .. } = setup;
    let (cell, width_mm, shipped_cell) = (setup.cell, setup.width_mm, setup.shipped_cell);
    // Median exit time over all runs, a run that did not exit counting as later than any exit
    // (infinite when half or more did not exit: "trapped").
    let censored_median = |robot: &str| {
        let mut t: Vec<f64> =
            rows.iter().filter(|r| r.robot == robot).map(|r| r.exit_time_s.unwrap_or(f64::INFINITY)).collect();
        t.sort_by(f64::total_cmp);
        let n = t.len();
        if n == 0 {
            f64::NAN
        } else {
            0.5 * (t[(n - 1) / 2] + t[n / 2])
        }
    };
    let (b_median, m_median) = (censored_median(b.robot), censored_median(m.robot));
    let mut comparison = vec![
        Comparison::new(
            "bucklebot: median time to exit the maze, s",
            "a bucklebot navigates the maze within 25 seconds",
            Some(PAPER_EXIT_S),
            b.exit_median_s,
            format!(
                "{} of {} bucklebots (𝓕 = {:.0}, ℓ = {:.0} mm, {:.0} mm wide) exited, in {:.1}–{:.1} s (mean {:.1} ± {:.1}); \
                 {} hit the {:.0} s cap, {} tangled, {} failed. Our maze is our own design (the \
                 paper gives no layout): a 12-cell solution of {:.2} m takes {:.1} s at the steady speed, the rest is spent at \
                 walls and in the dead-end pocket",
                b.exited, b.runs, beam.groups.force, beam.length_m * 1e3, width_mm, b.exit_min_s, b.exit_max_s,
                b.exit_mean_s, b.exit_sd_s, b.time_cap, b.cap_s, b.tangled, b.solver_failed,
                setup.solution_cells as f64 * cell / 1e3,
                setup.solution_cells as f64 * cell / (crate::paper::microbot().free_speed_m_s * 1e3 * steady_v(beam)?),
            ),
        ),
        Comparison::new(
            "single microbot: fraction that exited the same maze within the cap",
            "individual microbots remain trapped in a confined space for prolonged periods",
            Some(0.0),
            m.exited as f64 / m.runs.max(1) as f64,
            format!(
                "{} of {} single microbots exited within {:.0} s (median {:.1} s of those), {} were still inside at the \
                 cap; they visited {:.1} of the maze's {} cells on average (the bucklebots {:.1})",
                m.exited, m.runs, m.cap_s, m.exit_median_s, m.time_cap, m.cells_visited_mean,
                maze.rows * maze.cols, b.cells_visited_mean
            ),
        ),
        Comparison::new(
            "corridor of the shipped maze.toml over the bucklebot's steady width",
            "scale bars of 50 mm (the paper gives no maze dimensions)",
            None,
            shipped_cell / width_mm,
            format!(
                "the shipped maze's 50 mm corridors are {:.2} of the bucklebot's {:.0} mm width, too narrow to pass; \
                 maze_bucklebot.toml has {:.0} mm corridors ({:.2} of the width)",
                shipped_cell / width_mm, width_mm, cell, cell / width_mm
            ),
        ),
    ];
    comparison.push(Comparison::new(
        "bucklebots that exited the maze, fraction",
        "a bucklebot manages to solve a maze efficiently",
        Some(1.0),
        b.exited as f64 / b.runs.max(1) as f64,
        format!(
            "{} of {} within {:.0} s; the others were still inside at the cap (corridors of 120 mm ≈ 1.0 ℓ: how the \
             model's bucklebot dwells at the closed end of such a corridor is in docs/CONTACT.md, \"Dwell at a closed end\")",
            b.exited, b.runs, b.cap_s
        ),
    ));
    comparison.push(Comparison::new(
        "single microbot's median exit time over the bucklebot's (runs that did not exit count as later than any exit)",
        "individual microbots remain trapped in a confined space for prolonged periods; the bucklebot solves the maze",
        None,
        m_median / b_median,
        format!(
            "medians over all runs: single microbot {} s, bucklebot {} s (caps {:.0} s and {:.0} s; infinite when half or more \
             did not exit)",
            if m_median.is_finite() { format!("{m_median:.1}") } else { "∞".into() },
            if b_median.is_finite() { format!("{b_median:.1}") } else { "∞".into() },
            m.cap_s,
            b.cap_s
        ),
    ));
    Ok(comparison)
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let plan = if ctx.quick {
        Plan { bucklebot_runs: 1, single_runs: 1, bucklebot_cap_s: 1.0, single_cap_s: 2.0 }
    } else {
        Plan { bucklebot_runs: 8, single_runs: 8, bucklebot_cap_s: 90.0, single_cap_s: 180.0 }
    };
    let setup = setup(&plan)?;
    let (by_robot, simulation_s) = simulate(ctx, &setup)?;
    let tally = super::step_report(by_robot.iter().flatten().map(|r| r.1.tally.clone()));
    let (rows, summaries) = tabulate(&setup, &by_robot);
    ctx.out.write_csv("exits.csv", &rows)?;
    let robots = &setup.robots;
    let wall_times: Vec<serde_json::Value> = robots
        .iter()
        .zip(&by_robot)
        .map(|(r, runs)| json!({ "robot": r.0, "sum_s": runs.iter().map(|x| x.1.wall_s).sum::<f64>(),
            "max_s": runs.iter().map(|x| x.1.wall_s).fold(0.0, f64::max) }))
        .collect();

    scene(ctx, &setup, &by_robot, &summaries)?;
    times_plot(ctx, &setup, &rows, &summaries)?;
    let comparison = comparison(&setup, &rows, &summaries)?;
    let Setup { world, maze, cell, origin, beam, bucklebot, maze_check, .. } = &setup;
    let (cell, origin) = (*cell, *origin);
    Ok(FigureReport {
        parameters: json!({
            "plan": plan,
            "world": "worlds/maze_bucklebot.toml",
            "maze": { "cols": maze.cols, "rows": maze.rows, "cell_mm": cell, "origin_mm": [origin.x, origin.y],
                      "entrance": "left of the bottom row", "exit": "right of the top row" },
            "beam": beam,
            "start": "centre of the start cell (bottom left, closed on the left), heading +x",
            "exit": "the centre crosses the exit line (x = maze width, in the top row)",
            "dt_l_over_vf": DT_TRAVEL,
            "seed": SEED,
            "noise": "each microbot: random torque giving a free microbot D_r = 1/τ, τ = 1.3 s (BodyParams::from_groups)",
            "friction_microbot_wall": world.params.friction.microbot_wall,
        }),
        solver: super::arena_solver(
            bucklebot_sim::StepperConfig::for_contact(bucklebot.beam.groups.force),
            &tally,
            "as fig4a (arena: Stepper::step with contact of the beam with walls, microbots and itself; a run whose step fails is reported as failed)",
        ),
        results: json!({
            "maze_check": maze_check,
            "summary": summaries,
            "simulation_time_s": simulation_s,
            "steps": rows.iter().map(|r| r.steps).sum::<usize>(),
            "redone_steps": rows.iter().map(|r| r.redone_steps).sum::<usize>(),
            "run_wall_time_s": wall_times,
        }),
        comparison,
    })
}

/// Steady V/V_f of the bucklebot on `beam` (elastica's first mode).
fn steady_v(beam: &PhysicalBeam) -> Result<f64> {
    let s = bucklebot_elastica::solve_steady(
        &bucklebot_elastica::SteadyProblem::new(beam.groups.force, beam.groups.lambda),
        &bucklebot_elastica::SteadyConfig::default(),
    )?;
    Ok(s.v_over_vf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_maze_is_perfect_and_solvable() -> Result<()> {
        let (maze, cell, _) = maze_of("maze_bucklebot")?;
        assert_eq!((maze.rows, maze.cols), (4, 5));
        assert!(cell >= 120.0);
        assert_eq!(maze.reachable((3, 0)), 20);
        let path = maze.path((3, 0), (0, 4)).ok_or("no path")?;
        assert_eq!(path.len(), 12);
        // Only the exit is open in the outer wall.
        assert!(!maze.vertical[0][5]);
        assert!((0..4).all(|r| maze.vertical[r][0]) && (1..4).all(|r| maze.vertical[r][5]));
        assert!(maze.horizontal[0].iter().chain(&maze.horizontal[4]).all(|&w| w));
        Ok(())
    }
}
