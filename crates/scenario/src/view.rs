//! One self-contained HTML file that plays the runs of an output folder (`bucklebot view DIR`).
//!
//! [`view_folder`] reads what [`crate::Scenario::run`] wrote into a folder — `summary.json`
//! (its `scene`: walls, discs at the start, capsules, clamps; its run reports: file names and
//! status), each run's trajectory CSV, frames CSV and discs CSV — decimates it to a budget of
//! numbers ([`ViewOptions::max_numbers`]), and inlines it with the viewer's script and style
//! into one HTML page: no network, opens from `file://`. The page draws the walls, the discs, the
//! beam, the microbots as capsules with their heading, the trace of the centre; it plays, pauses,
//! scrubs, steps frame by frame, changes speed, zooms (wheel) and pans (drag), switches between
//! the runs of the folder, and shows the time, V/V_f, ψ and whether a microbot touches a wall.
//!
//! The beam is drawn as it was at the last frame time at or before the shown time (the frames
//! file holds it only at frame times: a fine `[output] frame_interval` gives a smooth movie); the
//! microbots and the trace follow the trajectory's samples.

use crate::error::{Result, ScenarioError};
use crate::output::write_atomic;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The viewer's page, with `/*BUCKLEBOT_DATA*/null` where the data goes.
const TEMPLATE: &str = include_str!("viewer.html");
const PLACEHOLDER: &str = "/*BUCKLEBOT_DATA*/null";

/// How [`view_folder`] builds the page.
#[derive(Debug, Clone, Copy)]
pub struct ViewOptions {
    /// Largest count of numbers inlined over all runs (samples, beam points and disc positions
    /// together, each to 6 significant digits); longer runs are thinned uniformly in time, first
    /// and last sample kept. The default, 600 000, keeps a page under about 5 MB.
    pub max_numbers: usize,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self { max_numbers: 600_000 }
    }
}

/// One run as the page sees it.
#[derive(Debug, Default, Serialize)]
pub(crate) struct RunView {
    pub(crate) name: String,
    pub(crate) status: String,
    /// The run's own scene (its folder's `scene`) and units.
    pub(crate) scene: Value,
    pub(crate) length_unit: String,
    pub(crate) time_unit: String,
    /// Sample times.
    pub(crate) t: Vec<f64>,
    /// Per sample: x, y, angle of each microbot, then the centre x, y.
    pub(crate) poses: Vec<Vec<f64>>,
    /// Per sample: the bending angle ψ (of the first beam; NaN → null).
    pub(crate) psi: Vec<Option<f64>>,
    /// Per sample: V/V_f.
    pub(crate) v: Vec<Option<f64>>,
    /// Frame times and, per frame, each beam as x, y, x, y, …
    pub(crate) frame_t: Vec<f64>,
    pub(crate) beams: Vec<Vec<Vec<f64>>>,
    /// Disc frame times and, per frame, x, y of each disc.
    pub(crate) disc_t: Vec<f64>,
    pub(crate) discs: Vec<Vec<f64>>,
}

/// All the page's data.
#[derive(Debug, Serialize)]
pub(crate) struct ViewData {
    pub(crate) title: String,
    pub(crate) kind: String,
    /// The job's status (each run's scene, units and status are its own: [`RunView`]).
    pub(crate) status: String,
    pub(crate) runs: Vec<RunView>,
    /// Steps between kept samples / frames when the data was thinned (1: all kept).
    pub(crate) stride: usize,
}

fn input(path: &Path, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::Output { path: path.to_path_buf(), reason: reason.into() }
}

/// A CSV file of the folder: its header and rows of numbers (empty cells and `NaN` as NaN).
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

/// A CSV reader of `path` (rows of any length if `flexible`) and its header row, with errors that
/// name the file.
pub(crate) fn csv_with_header(
    path: &Path,
    flexible: bool,
) -> Result<(csv::Reader<std::fs::File>, Vec<String>)> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(flexible)
        .from_path(path)
        .map_err(|e| input(path, format!("cannot read: {e}")))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| input(path, format!("no header row: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    Ok((reader, header))
}

impl Table {
    fn read(path: &Path) -> Result<Self> {
        let (mut reader, header) = csv_with_header(path, false)?;
        let mut rows = Vec::new();
        for (line, record) in reader.records().enumerate() {
            let record = record.map_err(|e| input(path, format!("row {}: {e}", line + 2)))?;
            let row: Vec<f64> =
                record.iter().map(|cell| cell.trim().parse::<f64>().unwrap_or(f64::NAN)).collect();
            rows.push(row);
        }
        Ok(Self { header, rows })
    }

    /// The column whose name starts with `prefix` (and, if given, ends with a unit suffix).
    fn column(&self, prefix: &str) -> Option<usize> {
        self.header.iter().position(|h| h == prefix || h.starts_with(&format!("{prefix}_")))
    }
}

/// Reads `dir` and returns the viewer page (see the module).
pub fn view_html(dir: &Path, options: &ViewOptions) -> Result<String> {
    view_cases(&[(dir, "")], None, options)
}

/// The page of several output folders at once, one entry of its run menu per run of each, named
/// `label` (and the run number if the folder has several); `title` heads the page (default: the
/// first folder's scenario and path). Each run keeps its folder's scene and units.
pub fn view_cases(cases: &[(&Path, &str)], title: Option<&str>, options: &ViewOptions) -> Result<String> {
    let data = load(cases, title, options)?;
    let json = serde_json::to_string(&data)?;
    // Inside a <script> element nothing may close it.
    let json = json.replace("</", "<\\/");
    Ok(TEMPLATE.replacen(PLACEHOLDER, &json, 1))
}

/// An animated GIF of the cases (see [`crate::movie`]): one panel per run, side by side.
pub fn gif_of_cases(cases: &[(&Path, &str)], options: &crate::movie::GifOptions) -> Result<Vec<u8>> {
    let data = load(cases, None, &ViewOptions { max_numbers: usize::MAX })?;
    crate::movie::gif(&data, options)
}

/// Reads the cases into the page's data.
fn load(cases: &[(&Path, &str)], title: Option<&str>, options: &ViewOptions) -> Result<ViewData> {
    let mut runs = Vec::new();
    let mut first: Option<Value> = None;
    for &(dir, label) in cases {
        let summary_path = dir.join("summary.json");
        let text = std::fs::read_to_string(&summary_path).map_err(|e| {
            input(&summary_path, format!("not an output folder of bucklebot simulate (no summary.json: {e})"))
        })?;
        let summary: Value =
            serde_json::from_str(&text).map_err(|e| input(&summary_path, format!("not a summary: {e}")))?;
        let reports = summary["run_reports"].as_array().cloned().unwrap_or_default();
        if reports.is_empty() {
            return Err(input(
                &summary_path,
                "lists no runs (was the job interrupted before any run started?)",
            ));
        }
        let bodies = summary["bodies"].as_u64().unwrap_or(0) as usize;
        for report in &reports {
            let mut run = read_run(dir, report, bodies)?;
            run.scene = summary.get("scene").cloned().unwrap_or(Value::Null);
            run.length_unit = summary["length_unit"].as_str().unwrap_or("").to_string();
            run.time_unit = summary["time_unit"].as_str().unwrap_or("").to_string();
            if !label.is_empty() {
                run.name =
                    if reports.len() > 1 { format!("{label}, {}", run.name) } else { label.to_string() };
            }
            runs.push(run);
        }
        first.get_or_insert(summary);
    }
    let Some(summary) = first else {
        return Err(ScenarioError::Invalid("no output folder to view".into()));
    };
    let text_of = |key: &str| summary[key].as_str().unwrap_or("").to_string();
    let total: usize = runs.iter().map(numbers).sum();
    let stride = total.div_ceil(options.max_numbers.max(1)).max(1);
    if stride > 1 {
        for run in &mut runs {
            thin(run, stride);
        }
    }
    let data = ViewData {
        title: title
            .map_or_else(|| format!("{} — {}", text_of("scenario"), cases[0].0.display()), str::to_string),
        kind: text_of("kind"),
        status: text_of("status"),
        runs,
        stride,
    };
    Ok(data)
}

/// Writes the viewer of `dir` to `out` (default `DIR/view.html`) and returns its path: the run
/// player of a `simulate` folder (one with `summary.json`), or the page of a figure's folder of
/// `cargo xtask reproduce` (one with `meta.json` and no `summary.json`;
/// [`crate::figure_page`]).
pub fn view_folder(dir: &Path, out: Option<&Path>, options: &ViewOptions) -> Result<PathBuf> {
    let (summary, meta) = (dir.join("summary.json"), dir.join("meta.json"));
    let html = if !summary.exists() && meta.exists() {
        crate::figure_page::figure_html(dir)?
    } else if !summary.exists() {
        return Err(input(
            &summary,
            "not an output folder of bucklebot simulate (no summary.json) nor a figure's folder of \
             cargo xtask reproduce (no meta.json)",
        ));
    } else {
        view_html(dir, options)?
    };
    let path = out.map_or_else(|| dir.join("view.html"), Path::to_path_buf);
    write_atomic(&path, &html).map_err(|source| ScenarioError::Write { path: path.clone(), source })?;
    Ok(path)
}

/// Numbers one run puts in the page.
fn numbers(run: &RunView) -> usize {
    let poses: usize = run.poses.iter().map(Vec::len).sum::<usize>() + 3 * run.t.len();
    let beams: usize = run.beams.iter().flatten().map(Vec::len).sum::<usize>() + run.frame_t.len();
    let discs: usize = run.discs.iter().map(Vec::len).sum::<usize>() + run.disc_t.len();
    poses + beams + discs
}

/// Keeps every `stride`-th sample and frame, and the last.
fn thin(run: &mut RunView, stride: usize) {
    fn keep<T: Clone>(v: &mut Vec<T>, stride: usize) {
        let n = v.len();
        let kept: Vec<T> = v
            .iter()
            .enumerate()
            .filter(|(i, _)| i % stride == 0 || *i + 1 == n)
            .map(|(_, x)| x.clone())
            .collect();
        *v = kept;
    }
    keep(&mut run.t, stride);
    keep(&mut run.poses, stride);
    keep(&mut run.psi, stride);
    keep(&mut run.v, stride);
    keep(&mut run.frame_t, stride);
    keep(&mut run.beams, stride);
    keep(&mut run.disc_t, stride);
    keep(&mut run.discs, stride);
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(round(x))
}

/// `x` to 6 significant digits (a micrometre in a metre-sized room, 1e-5 rad): what a picture
/// needs, in about half the characters of a full f64.
fn round(x: f64) -> f64 {
    if x.is_finite() && x != 0.0 {
        format!("{x:.5e}").parse().unwrap_or(x)
    } else {
        x
    }
}

fn read_run(dir: &Path, report: &Value, bodies: usize) -> Result<RunView> {
    let run = report["run"].as_u64().unwrap_or(0);
    let mut view = RunView {
        name: format!("run {run}"),
        status: report["status"].as_str().unwrap_or("").to_string(),
        ..RunView::default()
    };
    let trajectory = report["trajectory"].as_str().unwrap_or("trajectory.csv");
    let path = dir.join(trajectory);
    let table = Table::read(&path)?;
    let missing =
        |what: &str| input(&path, format!("has no {what} column (header: {})", table.header.join(",")));
    let time = table.column("time").ok_or_else(|| missing("time"))?;
    let mut pose_columns = Vec::with_capacity(3 * bodies + 2);
    for i in 0..bodies {
        for name in [format!("x{i}"), format!("y{i}"), format!("angle{i}")] {
            pose_columns.push(table.column(&name).ok_or_else(|| missing(&name))?);
        }
    }
    pose_columns.push(table.column("com_x").ok_or_else(|| missing("com_x"))?);
    pose_columns.push(table.column("com_y").ok_or_else(|| missing("com_y"))?);
    let psi = table.column("psi").or_else(|| table.column("psi0"));
    let v = table.column("v_over_vf");
    for row in &table.rows {
        view.t.push(row[time]);
        view.poses.push(pose_columns.iter().map(|&c| round(row[c])).collect());
        view.psi.push(psi.and_then(|c| finite(row[c])));
        view.v.push(v.and_then(|c| finite(row[c])));
    }
    if let Some(frames) = report["frames_file"].as_str() {
        let path = dir.join(frames);
        if path.exists() {
            let (times, shapes) = grouped(&path, "beam")?;
            view.frame_t = times;
            view.beams = shapes;
        }
    }
    if let Some(discs) = report["discs_file"].as_str() {
        let path = dir.join(discs);
        if path.exists() {
            let (times, frames) = grouped(&path, "disc")?;
            view.disc_t = times;
            view.discs = frames.into_iter().map(|f| f.into_iter().flatten().collect()).collect();
        }
    }
    Ok(view)
}

/// A frames-like CSV (`frame,time,<item>,…,x,y,…`) grouped by frame and item: the frame times
/// and, per frame, per item, its points as x, y, x, y, …
#[allow(clippy::type_complexity)]
fn grouped(path: &Path, item: &str) -> Result<(Vec<f64>, Vec<Vec<Vec<f64>>>)> {
    let table = Table::read(path)?;
    let missing =
        |what: &str| input(path, format!("has no {what} column (header: {})", table.header.join(",")));
    let frame = table.column("frame").ok_or_else(|| missing("frame"))?;
    let time = table.column("time").ok_or_else(|| missing("time"))?;
    let which = table.column(item).ok_or_else(|| missing(item))?;
    let x = table.column("x").ok_or_else(|| missing("x"))?;
    let y = table.column("y").ok_or_else(|| missing("y"))?;
    let mut frames: BTreeMap<i64, (f64, BTreeMap<i64, Vec<f64>>)> = BTreeMap::new();
    for row in &table.rows {
        let entry = frames.entry(row[frame] as i64).or_insert_with(|| (row[time], BTreeMap::new()));
        let points = entry.1.entry(row[which] as i64).or_default();
        points.push(round(row[x]));
        points.push(round(row[y]));
    }
    let times = frames.values().map(|f| f.0).collect();
    let shapes = frames.into_values().map(|(_, items)| items.into_values().collect()).collect();
    Ok((times, shapes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{RunControl, Scenario};

    fn folder(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("bucklebot-view-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let scenario = Scenario::from_toml_str(text).unwrap();
        scenario.run(&dir, &RunControl::default()).unwrap();
        dir
    }

    fn data_of(html: &str) -> Value {
        let start = html.find("const DATA = ").expect("data statement") + "const DATA = ".len();
        let end = start + html[start..].find(";\n").expect("end of data");
        serde_json::from_str(&html[start..end].replace("<\\/", "</")).expect("data is JSON")
    }

    const CHAIN: &str = r#"
[system]
kind = "chain"
n = 3
[dimensionless]
force = 60
lambda = 0.3
[run]
duration = 0.2
noise = true
runs = 2
[output]
sample_interval = 0.01
frame_interval = 0.05
"#;

    #[test]
    fn every_run_sample_and_frame_reaches_the_page() {
        let dir = folder("chain", CHAIN);
        let html = view_html(&dir, &ViewOptions::default()).unwrap();
        assert!(!html.contains(PLACEHOLDER));
        let data = data_of(&html);
        let runs = data["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 2);
        for run in runs {
            // 0, 0.01, …, 0.2: 21 samples of 3 × 3 pose numbers and the centre.
            assert_eq!(run["t"].as_array().unwrap().len(), 21);
            assert_eq!(run["poses"][0].as_array().unwrap().len(), 11);
            // Frames at 0, 0.05, …, 0.2, two beams each.
            assert_eq!(run["frame_t"].as_array().unwrap().len(), 5);
            assert_eq!(run["beams"][0].as_array().unwrap().len(), 2);
        }
        assert_eq!(runs[0]["scene"]["microbots"].as_array().unwrap().len(), 3);
        assert_eq!(data["stride"], 1);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_budget_thins_uniformly_and_keeps_the_last_sample() {
        let dir = folder("thin", CHAIN);
        let html = view_html(&dir, &ViewOptions { max_numbers: 300 }).unwrap();
        let data = data_of(&html);
        let stride = data["stride"].as_u64().unwrap() as usize;
        assert!(stride > 1);
        let t = data["runs"][0]["t"].as_array().unwrap();
        assert_eq!(t.len(), 20 / stride + 1 + usize::from(20 % stride != 0));
        assert!((t.last().unwrap().as_f64().unwrap() - 0.2).abs() < 1e-12);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn the_gif_has_one_panel_per_run_and_its_frames_are_drawn() {
        let dir = folder("gif", CHAIN);
        let options = crate::movie::GifOptions { panel: 64, frames: 5, delay_cs: 10 };
        let bytes = gif_of_cases(&[(&dir, "chain")], &options).unwrap();
        let mut decoder = gif::DecodeOptions::new();
        decoder.set_color_output(gif::ColorOutput::Indexed);
        let mut decoder = decoder.read_info(bytes.as_slice()).unwrap();
        // Two runs side by side.
        assert_eq!((decoder.width(), decoder.height()), (128, 64));
        let mut frames = 0;
        while let Some(frame) = decoder.read_next_frame().unwrap() {
            frames += 1;
            assert_eq!(frame.delay, 10);
            // Not blank: beam (palette 3) and microbots (4) are drawn in every frame.
            assert!(frame.buffer.contains(&3) && frame.buffer.contains(&4), "frame {frames}");
        }
        assert_eq!(frames, 5);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_folder_without_a_summary_is_a_clear_error() {
        let dir = std::env::temp_dir().join(format!("bucklebot-view-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let message = view_html(&dir, &ViewOptions::default()).unwrap_err().to_string();
        assert!(message.contains("summary.json") && message.contains("bucklebot simulate"), "{message}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
