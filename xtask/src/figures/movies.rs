//! The paper's supplementary movies as the model sees them (`movie-s1` … `movie-s4`).
//!
//! Each movie runs one or more scenarios through the scenario library (`bucklebot_scenario`,
//! the runner behind `bucklebot simulate`) into `OUT/<movie>/runs/<case>/` (trajectory, frames,
//! discs, summary.json: the movie's data) and writes `movie.html`, one self-contained page that
//! plays every case (`bucklebot_scenario::view::view_cases`; pick the case in its run menu),
//! `movie.gif`, every case side by side, each playing its whole run over the GIF's 120 frames
//! (`bucklebot_scenario::view::gif_of_cases`), and `cases.csv`, one row per case (how far it
//! got, its steps and splits).
//!
//! | movie | paper (Movies S1–S4) | cases |
//! |---|---|---|
//! | `movie-s1` | release and steady motion at several 𝓕 | noise-free releases at 𝓕 = 20, 60, 200 (λ = 0.3) |
//! | `movie-s2` | a bucklebot at a wall and through a slit | the 𝓕 ≈ 113 bucklebot of `scenarios/bucklebot-noisy.toml` launched at the wall of `worlds/slit.toml` at α = π/3 from 300 mm left of its gap, and straight at its 60 mm gap |
//! | `movie-s3` | the maze: bucklebot against a single microbot | both from the start cell of `worlds/maze_bucklebot.toml` (the bucklebot of Fig. 1, ℓ = 119 mm) |
//! | `movie-s4` | closed paths, disc gathering | the bucklebot of Fig. 4b (ℓ = 223 mm) into the short path of `worlds/closed_paths.toml`, and `scenarios/bucklebot-discs.toml`'s room |
//!
//! `--quick` runs each case for a few percent of its duration (tests, CI). The runs are noisy
//! where the paper's are (fixed seeds), so a movie shows one realisation, not a statistic: the
//! figures (fig1, fig3ab, fig3d, fig4a–d) give the statistics.

use super::arena::{self, Kind, Robot};
use super::{Ctx, Figure, FigureReport};
use crate::output::{workspace_root, Result};
use bucklebot_scenario::movie::GifOptions;
use bucklebot_scenario::view::{gif_of_cases, view_cases, ViewOptions};
use bucklebot_scenario::{Existing, Overrides, RunControl, Scenario};
use serde::Serialize;
use serde_json::json;
use std::path::{Path, PathBuf};

/// One scenario of a movie.
struct Case {
    /// Folder name and menu label.
    name: &'static str,
    /// The scenario (TOML); `[world] file` is relative to `worlds/`.
    toml: String,
    /// Duration in the scenario's time unit, and the quick one.
    duration: f64,
    quick_duration: f64,
}

/// One row of `cases.csv`.
#[derive(Debug, Serialize)]
struct CaseRow {
    case: &'static str,
    status: String,
    time_reached: f64,
    time_unit: String,
    steps: usize,
    split_steps: usize,
    frames: usize,
}

/// A physical bucklebot scenario on the 0.102 mm shim of length `length_mm`, settled and placed
/// at `center` (mm) travelling along `heading` (rad), in `world` (a file of worlds/), noisy.
fn placed(
    kind: &str,
    length_mm: f64,
    world: &str,
    center: [f64; 2],
    heading: f64,
    seed: u64,
    frame: f64,
) -> String {
    let initial = match kind {
        "single" => format!("angle = {heading}"),
        _ => "settled = true".to_string(),
    };
    // The settled bucklebot travels +y; a single microbot is turned by its own angle.
    let rotation = if kind == "single" { 0.0 } else { heading - std::f64::consts::FRAC_PI_2 };
    format!(
        r#"
[system]
kind = "{kind}"
[physical]
beam_thickness_mm = 0.102
beam_length_mm = {length_mm}
[run]
duration = 1.0
dt = 0.002
noise = true
seed = {seed}
[initial]
{initial}
[world]
file = "{world}"
center = [{}, {}]
rotation = {rotation}
[output]
sample_interval = 0.02
frame_interval = {frame}
"#,
        center[0], center[1]
    )
}

fn run_movie(ctx: &Ctx, movie: &str, cases: &[Case]) -> Result<FigureReport> {
    let worlds = workspace_root().join("worlds");
    let runs = ctx.out.path().join("runs");
    let mut rows = Vec::new();
    let mut dirs: Vec<(PathBuf, &'static str)> = Vec::new();
    for case in cases {
        let duration = if ctx.quick { case.quick_duration } else { case.duration };
        let overrides = Overrides { duration: Some(duration), seed: None, vtk: false };
        let scenario =
            Scenario::from_toml_str_with(&format!("{movie}/{}", case.name), &case.toml, &worlds, overrides)
                .map_err(|e| format!("{movie} {}: {e}", case.name))?;
        let dir = runs.join(case.name);
        let control = RunControl { existing: Existing::Overwrite, ..RunControl::default() };
        let summary = scenario.run(&dir, &control).map_err(|e| format!("{movie} {}: {e}", case.name))?;
        if let Some(failure) = summary.failure() {
            return Err(format!("{movie} {}: a run failed (a bug): {failure}", case.name).into());
        }
        for report in &summary.run_reports {
            rows.push(CaseRow {
                case: case.name,
                status: format!("{:?}", report.status).to_lowercase(),
                time_reached: report.time_reached,
                time_unit: summary.time_unit.to_string(),
                steps: report.steps,
                split_steps: report.retried_steps,
                frames: report.frames,
            });
        }
        dirs.push((dir, case.name));
    }
    let refs: Vec<(&Path, &str)> = dirs.iter().map(|(d, n)| (d.as_path(), *n)).collect();
    let html = view_cases(
        &refs,
        Some(&format!("bucklebot {movie} (as the model sees it)")),
        &ViewOptions::default(),
    )
    .map_err(|e| format!("{movie}: the viewer: {e}"))?;
    ctx.out.write("movie.html", html.as_bytes())?;
    let gif_options = if ctx.quick {
        GifOptions { panel: 96, frames: 6, ..GifOptions::default() }
    } else {
        GifOptions::default()
    };
    let gif = gif_of_cases(&refs, &gif_options).map_err(|e| format!("{movie}: the GIF: {e}"))?;
    ctx.out.write("movie.gif", &gif)?;
    ctx.out.write_csv("cases.csv", &rows)?;
    Ok(FigureReport {
        parameters: json!({
            "cases": cases.iter().map(|c| json!({"name": c.name, "scenario": c.toml, "duration": c.duration, "quick_duration": c.quick_duration})).collect::<Vec<_>>(),
        }),
        solver: json!({ "runner": "bucklebot_scenario::Scenario::run (the run driver of bucklebot simulate)" }),
        results: json!({ "cases": rows }),
        comparison: Vec::new(),
    })
}

fn release(force: f64) -> String {
    format!(
        r#"
[system]
kind = "bucklebot"
[dimensionless]
force = {force}
lambda = 0.3
[run]
duration = 1.0
[initial]
tilt = 0.05
[output]
sample_interval = {}
frame_interval = {}
"#,
        0.1 / force,
        0.25 / force
    )
}

fn s1(ctx: &Ctx) -> Result<FigureReport> {
    let case = |name, force: f64| Case {
        name,
        toml: release(force),
        duration: 40.0 / force,
        quick_duration: 4.0 / force,
    };
    run_movie(ctx, "movie-s1", &[case("F20", 20.0), case("F60", 60.0), case("F200", 200.0)])
}

fn s2(ctx: &Ctx) -> Result<FigureReport> {
    let wall =
        placed("bucklebot", 100.0, "slit.toml", [-300.0, -150.0], std::f64::consts::FRAC_PI_3, 21, 0.05);
    let slit = placed("bucklebot", 100.0, "slit.toml", [0.0, -150.0], std::f64::consts::FRAC_PI_2, 22, 0.05);
    run_movie(
        ctx,
        "movie-s2",
        &[
            Case { name: "wall", toml: wall, duration: 8.0, quick_duration: 0.2 },
            Case { name: "slit", toml: slit, duration: 5.0, quick_duration: 0.2 },
        ],
    )
}

fn s3(ctx: &Ctx) -> Result<FigureReport> {
    // The start cell's centre (the maze's lower-left cell of 120 mm), heading +x as in fig1.
    let bucklebot = placed("bucklebot", 119.0, "maze_bucklebot.toml", [60.0, 60.0], 0.0, 31, 0.1);
    let single = placed("single", 119.0, "maze_bucklebot.toml", [60.0, 60.0], 0.0, 32, 0.1);
    run_movie(
        ctx,
        "movie-s3",
        &[
            Case { name: "bucklebot", toml: bucklebot, duration: 30.0, quick_duration: 0.2 },
            Case { name: "single_microbot", toml: single, duration: 30.0, quick_duration: 0.2 },
        ],
    )
}

fn s4(ctx: &Ctx) -> Result<FigureReport> {
    // Fig. 4b's bucklebot and start: on the short path's axis, its front START_GAP_MM short of
    // the entrance (x = 0), heading in (+x).
    let robot = Robot { kind: Kind::Bucklebot, beam: crate::paper::beam_for_force(super::fig4b::FORCE)? };
    let (_, depth_mm) = arena::steady_size_mm(&robot)?;
    let start_x = -(0.5 * depth_mm + super::fig4b::START_GAP_MM);
    let path = placed("bucklebot", robot.ell_mm(), "closed_paths.toml", [start_x, 0.0], 0.0, 41, 0.1);
    let room = std::fs::read_to_string(workspace_root().join("scenarios/bucklebot-discs.toml"))
        .map_err(|e| format!("movie-s4: scenarios/bucklebot-discs.toml: {e}"))?
        .replace("\"../worlds/room_50_discs.toml\"", "\"room_50_discs.toml\"")
        .replace("frame_interval = 1.0", "frame_interval = 0.1");
    run_movie(
        ctx,
        "movie-s4",
        &[
            Case { name: "closed_path", toml: path, duration: 16.0, quick_duration: 0.2 },
            Case { name: "disc_room", toml: room, duration: 20.0, quick_duration: 0.2 },
        ],
    )
}

/// Movie S1.
pub const S1: Figure = Figure {
    id: "movie-s1",
    description: "Movie S1 as the model sees it: noise-free releases of bucklebots at 𝓕 = 20, 60, 200 to their steady motion (movie.html)",
    run: s1,
    sharded: false,
};
/// Movie S2.
pub const S2: Figure = Figure {
    id: "movie-s2",
    description: "Movie S2 as the model sees it: a noisy bucklebot launched at a wall (α = π/3, 300 mm from its gap) and straight at a 60 mm slit (movie.html)",
    run: s2,
    sharded: false,
};
/// Movie S3.
pub const S3: Figure = Figure {
    id: "movie-s3",
    description:
        "Movie S3 as the model sees it: a bucklebot and a single microbot in the maze of Fig. 1 (movie.html)",
    run: s3,
    sharded: false,
};
/// Movie S4.
pub const S4: Figure = Figure {
    id: "movie-s4",
    description: "Movie S4 as the model sees it: a bucklebot probing a closed path, and gathering discs in the room of Fig. 4c (movie.html)",
    run: s4,
    sharded: false,
};
