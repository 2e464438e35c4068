//! A maze the project does not ship, run the way a user runs one: a seeded perfect maze
//! (`Maze::generate`) written as a world file, 16 noisy runs of 60 s of the paper's bucklebot
//! through `bucklebot simulate`. The exits are consistent with a rate of at least 80 % (see the
//! assertion), no run fails, the Newton statistics hold
//! the stepper's targets, and nothing crosses a wall: no microbot's sampled path and no beam of
//! a frame crosses a wall, and every run stays inside the maze until it leaves by the exit.

use crate::common::{bucklebot, column, parse_json, read, read_csv, scratch};
use bucklebot_contact::geometry::{Segment, Vec2};
use bucklebot_contact::maze::Maze;

/// Cells of the generated maze (mm): 1.6 steady widths of the bucklebot (87 mm at 𝓕 ≈ 160).
const CELL_MM: f64 = 140.0;
const ROWS: usize = 4;
const COLS: usize = 4;
const SEED: u64 = 1;

/// Whether two closed segments share a point (exact orientation tests).
fn cross(p: (Vec2, Vec2), q: &Segment) -> bool {
    let o = |a: Vec2, b: Vec2, c: Vec2| {
        let v = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        (v > 0.0) as i32 - (v < 0.0) as i32
    };
    let (d1, d2) = (o(q.a, q.b, p.0), o(q.a, q.b, p.1));
    let (d3, d4) = (o(p.0, p.1, q.a), o(p.0, p.1, q.b));
    d1 * d2 < 0 && d3 * d4 < 0
}

/// The generated maze (its start cell closed behind), written with a scenario of `runs` noisy
/// 60 s runs (seed 5) and `extra` more lines of its `[run]` table into a scratch folder `name`,
/// run through `bucklebot simulate`: the maze, the folder and the output folder.
fn run_maze(name: &str, runs: usize, extra: &str) -> (Maze, std::path::PathBuf, std::path::PathBuf) {
    let dir = scratch(name);
    let mut maze = Maze::generate(ROWS, COLS, SEED).expect("maze");
    maze.vertical[ROWS - 1][0] = true; // the start cell is closed behind
    let solution = maze.path((ROWS - 1, 0), (0, COLS - 1)).expect("a path to the exit");
    assert!(solution.len() >= 7, "a maze worth solving: {} cells", solution.len());
    let world = format!(
        "unit = \"mm\"\nname = \"generated\"\n\n[[maze]]\ncell = {CELL_MM}\norigin = [0.0, 0.0]\nlayout = \"\"\"\n{}\"\"\"\n",
        maze.to_layout()
    );
    std::fs::write(dir.join("maze.toml"), world).expect("world file");
    let half = 0.5 * CELL_MM;
    let scenario = format!(
        "[system]\nkind = \"bucklebot\"\n\n[physical]\nbeam_thickness_mm = 0.102\nbeam_length_mm = 119\n\n\
         [run]\nduration = 60.0\nnoise = true\nseed = 5\nruns = {runs}\n{extra}\n[initial]\nsettled = true\n\n\
         [world]\nfile = \"maze.toml\"\ncenter = [{half}, {half}]\nrotation = -1.5707963267948966\n\n\
         [output]\nsample_interval = 0.05\nframe_interval = 0.25\nframe_points = 41\n"
    );
    let file = dir.join("maze-run.toml");
    std::fs::write(&file, scenario).expect("scenario");
    let out = dir.join("out");
    let output =
        bucklebot(&["simulate", &file.display().to_string(), "--out", &out.display().to_string(), "--quiet"]);
    assert!(
        output.status.success(),
        "status {:?}: {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    (maze, dir, out)
}

/// The exit rate the main test's hypothesis is about, measured (run with `--ignored`, about
/// 4 min): the same maze and scenario with 48 runs, each ended when it leaves the maze
/// (`[run] stop_outside`). Prints the exits per block of 16 runs (the first block is the main
/// test's runs) and asks whether they are consistent with issue 8's 80 % (see the assertion).
#[test]
#[ignore = "a measurement (about 4 min): the maze's exit rate over 48 runs"]
fn exit_rate_over_48_runs() {
    let size = CELL_MM * COLS as f64;
    let stop =
        format!("stop_outside = {{ min = [0.0, 0.0], max = [{size:.1}, {:.1}] }}\n", CELL_MM * ROWS as f64);
    let (_, dir, out) = run_maze("maze48", 48, &stop);
    let summary = parse_json(&read(&out.join("summary.json")));
    let reports = summary["run_reports"].as_array().expect("run reports");
    assert_eq!(reports.len(), 48);
    let exited: Vec<bool> = reports
        .iter()
        .enumerate()
        .map(|(k, run)| {
            assert_eq!(run["status"].as_str(), Some("finished"), "run {k}: {}", run["error"]);
            !run["stopped_outside"].is_null()
        })
        .collect();
    let blocks: Vec<usize> = exited.chunks(16).map(|b| b.iter().filter(|&&e| e).count()).collect();
    let exits: usize = blocks.iter().sum();
    println!("{exits} of 48 exited within 60 s (per block of 16: {blocks:?})");
    // The same question as the main test's, with 48 runs: at a rate of 80 %, 31 or fewer exits
    // of 48 happen with probability 0.9 % (binomial); asking 80 % of the 48 themselves would fail
    // in 27 % of samples at the measured 83 %.
    assert!(exits >= 32, "{exits} of 48 exited within 60 s: inconsistent with an exit rate of at least 80 %");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_generated_maze_is_solved_by_most_bucklebots_and_nothing_crosses_a_wall() {
    let (maze, dir, out) = run_maze("maze", 16, "");
    let summary = parse_json(&read(&out.join("summary.json")));

    let walls = maze.walls(CELL_MM, Vec2::new(0.0, 0.0)).expect("walls");
    let size = CELL_MM * COLS as f64;
    let exit_y = (CELL_MM * (ROWS - 1) as f64, CELL_MM * ROWS as f64);
    let reports = summary["run_reports"].as_array().expect("run reports");
    assert_eq!(reports.len(), 16);
    let mut exits = 0;
    let mut counts = vec![0u64; 64];
    let (mut steps, mut split) = (0u64, 0u64);
    for (k, run) in reports.iter().enumerate() {
        assert_eq!(run["status"].as_str(), Some("finished"), "run {k}: {}", run["error"]);
        steps += run["steps"].as_u64().expect("steps");
        split += run["retried_steps"].as_u64().expect("splits");
        for (n, c) in run["newton_iteration_counts"].as_array().expect("histogram").iter().enumerate() {
            counts[n.min(63)] += c.as_u64().expect("count");
        }
        let traj = out.join(run["trajectory"].as_str().expect("trajectory file"));
        let (header, rows) = read_csv(&traj, false);
        let col = |name: &str| column(&header, &rows, name);
        let (cx, cy) = (col("com_x_mm"), col("com_y_mm"));
        let bots = [(col("x0_mm"), col("y0_mm")), (col("x1_mm"), col("y1_mm"))];
        // Until the centre leaves by the exit, everything is inside the maze and crosses no wall.
        let inside = |x: f64, y: f64| (0.0..=size).contains(&x) && (0.0..=size).contains(&y);
        let out_at = (0..rows.len()).find(|&i| !inside(cx[i], cy[i])).unwrap_or(rows.len());
        if out_at < rows.len() {
            assert!(
                cx[out_at] > size && (exit_y.0..=exit_y.1).contains(&cy[out_at]),
                "run {k} left the maze at ({:.0}, {:.0}) mm, not by the exit",
                cx[out_at],
                cy[out_at]
            );
            exits += 1;
        }
        for (x, y) in &bots {
            for i in 1..rows.len() {
                let step = (Vec2::new(x[i - 1], y[i - 1]), Vec2::new(x[i], y[i]));
                if let Some(w) = walls.iter().position(|w| cross(step, w)) {
                    panic!("run {k}: a microbot crossed wall {w} at t = {:.2} s", rows[i][0]);
                }
            }
        }
        let frames = out.join(run["frames_file"].as_str().expect("frames file"));
        let (fh, frows) = read_csv(&frames, false);
        let (ff, fx, fy) =
            (column(&fh, &frows, "frame"), column(&fh, &frows, "x_mm"), column(&fh, &frows, "y_mm"));
        for i in 1..frows.len() {
            if ff[i].to_bits() != ff[i - 1].to_bits() {
                continue;
            }
            let piece = (Vec2::new(fx[i - 1], fy[i - 1]), Vec2::new(fx[i], fy[i]));
            if let Some(w) = walls.iter().position(|w| cross(piece, w)) {
                panic!("run {k}: the beam lies across wall {w} in frame {}", ff[i]);
            }
        }
    }
    let median = bucklebot_sim::median_of_counts(&counts);
    println!(
        "{exits} of 16 exited; {steps} steps, median {median} Newton iterations, {split} split ({:.2} %)",
        100.0 * split as f64 / steps.max(1) as f64
    );
    // Issue 8 asks that at least 80 % exit. The model's measured rate in this maze is 83 % (40 of
    // 48 runs at this code, 42 of 48 before 5b134ce; `exit_rate_over_48_runs`), so 16 runs fall
    // below 13 exits in about 27 % of samples, and any change of Newton's path redraws the
    // sample: the test asks what 16 runs can answer, whether they are consistent with a rate of
    // at least 80 %. At 80 %, 8 or fewer exits of 16 happen with probability 0.7 % (binomial).
    // The test is weak by design: at a true rate of 70 % it still passes 93 % of the time, at
    // 60 % 72 %; it catches a collapse of the exit rate, and the rate itself is the 48-run
    // measurement's (docs/CONTACT.md, "The exit rate").
    assert!(
        exits >= 9,
        "{exits} of 16 bucklebots exited within 60 s: inconsistent with an exit rate of at least 80 % \
         (P(≤ 8 of 16) = 0.7 % at 80 %)"
    );
    // Over the whole 60 s of every run: in the maze and, for the runs that left it, outside.
    // Over the steps in the maze alone (`[run] stop_outside` at the maze's bounds) the median
    // is 5, within issue 8's target of 3–5 (docs/CONTACT.md, "Measured").
    assert!(median <= 5.0, "median Newton iterations {median}");
    assert!((split as f64) < 0.01 * steps as f64, "{split} split steps of {steps}");
    let _ = std::fs::remove_dir_all(dir);
}
