//! The maze and path figures' arena (Figs. 1, 4a, 4b): the runs are
//! `bucklebot_experiments::arena` (re-exported here); what is left is the figures' own: the
//! scene shapes of a run, the progress bar's word for a run's outcome, and the shipped worlds.

pub use bucklebot_experiments::arena::*;

use crate::output::Result;
use crate::plot::{self, Shape};
use bucklebot_contact::geometry::Vec2;
use bucklebot_contact::World;

/// The word a progress bar counts a run under: `failed` for a failed run, else `label` (the
/// figure's own outcome), or the arena's outcome (`time_cap`) when `label` is empty.
pub fn progress_label<'a>(result: &RunResult, label: &'a str) -> &'a str {
    match (&result.outcome, label) {
        (Outcome::SolverFailed(_), _) => "failed",
        (outcome, "") => outcome.label(),
        (_, label) => label,
    }
}

/// The world's walls as black lines of a scene (mm).
pub fn wall_shapes(world_mm: &World) -> Vec<Shape> {
    world_mm
        .walls
        .iter()
        .map(|w| Shape::Line {
            points: vec![(w.a.x, w.a.y), (w.b.x, w.b.y)],
            color: plot::REFERENCE,
            width: 3,
        })
        .collect()
}

/// A path (t, x, y) drawn in short pieces coloured by time over `t_max` (viridis).
pub fn path_shapes(path: &[(f64, f64, f64)], t_max: f64, width: u32) -> Vec<Shape> {
    let mut out = Vec::new();
    let piece = 12usize;
    let mut i = 0;
    while i + 1 < path.len() {
        let j = (i + piece).min(path.len() - 1);
        let t = 0.5 * (path[i].0 + path[j].0);
        out.push(Shape::Line {
            points: path[i..=j].iter().map(|p| (p.1, p.2)).collect(),
            color: plot::viridis(t / t_max.max(1e-12)),
            width,
        });
        i = j;
    }
    out
}

/// A frame's microbots (rounded to rectangles L × W) and beam, coloured by time.
pub fn frame_shapes(frame: &Frame, length_mm: f64, width_mm: f64, t_max: f64) -> Vec<Shape> {
    let color = plot::viridis(frame.time_s / t_max.max(1e-12));
    let mut out = Vec::new();
    for pose in &frame.poses {
        let e = pose.heading();
        let n = Vec2::new(-e.y, e.x);
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(a, b)| {
                let p = pose.position + a * 0.5 * length_mm * e + b * 0.5 * width_mm * n;
                (p.x, p.y)
            })
            .collect();
        out.push(Shape::Polygon { points: corners, color, opacity: 0.25 });
    }
    if !frame.beam.is_empty() {
        out.push(Shape::Line { points: frame.beam.iter().map(|p| (p.x, p.y)).collect(), color, width: 1 });
    }
    out
}

/// Loads `worlds/<name>.toml` of the workspace (mm).
pub fn shipped_world(name: &str) -> Result<World> {
    let path = crate::output::workspace_root().join("worlds").join(format!("{name}.toml"));
    World::from_file(&path).map_err(|e| format!("{}: {e}", path.display()).into())
}

/// The clear width of a corridor along x, mm: the y extent of the world's horizontal walls whose
/// |y| is below `max_abs_y` (fig4a's dead end: all of them; fig4b: the short path's two walls).
pub fn corridor_width(world: &World, max_abs_y: f64) -> f64 {
    let ys: Vec<f64> = world
        .walls
        .iter()
        .filter(|w| (w.a.y - w.b.y).abs() < 1e-9 && w.a.y.abs() < max_abs_y)
        .map(|w| w.a.y)
        .collect();
    ys.iter().copied().fold(f64::NEG_INFINITY, f64::max) - ys.iter().copied().fold(f64::INFINITY, f64::min)
}
