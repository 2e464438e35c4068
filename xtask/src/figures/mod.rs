//! The registry of reproducible figures.
//!
//! Each figure is one module exporting `pub const FIGURE: Figure`; `registry!` declares the
//! modules and lists them in [`FIGURES`], in the order of the default run. Adding a figure is one
//! new file and its module name in the `registry!` line below.
//!
//! A figure's `run` writes its data (CSV) and plots (SVG) into [`Ctx::out`] and returns a
//! [`FigureReport`]; the runner adds what every figure shares (git state, timing) and writes
//! `meta.json` last, so a folder with a `meta.json` is complete.

use crate::output::{FigureDir, Result};
use crate::progress::Progress;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The file in which a shard keeps the records of its runs (postcard, see [`Ctx::runs`]).
pub const RUNS_FILE: &str = "runs.postcard";

/// How a figure's sharded stage ([`Ctx::runs`]) is computed.
#[derive(Debug, Default)]
pub enum Mode {
    /// Every run, here (the default).
    #[default]
    Whole,
    /// Only the runs `j` with `j % count == index`: their records are written to [`RUNS_FILE`]
    /// and the figure stops there ([`ShardDone`]); `cargo xtask merge` finishes it.
    Shard {
        /// This shard, `0..count`.
        index: usize,
        /// The number of shards.
        count: usize,
    },
    /// The contents of every shard's [`RUNS_FILE`] (any order): the runs' records are read from
    /// them instead of being computed, and the figure goes on from there as in a whole run.
    Merge(Vec<Vec<u8>>),
}

/// What a figure's `run` gets.
#[derive(Debug)]
pub struct Ctx {
    /// Small grids for tests and CI (the whole quick run takes seconds).
    pub quick: bool,
    /// The figure's output folder, `OUT/<id>/`.
    pub out: FigureDir,
    /// Whole, one shard, or the merge of the shards.
    pub mode: Mode,
    /// How many times [`Ctx::runs`] was called (a sharded figure has exactly one such stage).
    stages: AtomicUsize,
}

/// What a shard's [`RUNS_FILE`] holds: the number of tasks of the stage (the same in every
/// shard), the shard, and the records of its tasks with their index.
#[derive(Serialize, serde::Deserialize)]
struct ShardRecords<R> {
    tasks: usize,
    index: usize,
    count: usize,
    records: Vec<(usize, R)>,
}

/// The "error" with which a figure's sharded stage stops the figure in [`Mode::Shard`], once
/// its share of the records is written: not a failure (the runner reports the shard done).
#[derive(Debug)]
pub struct ShardDone {
    /// Records written.
    pub records: usize,
    /// Tasks of the whole stage.
    pub tasks: usize,
}

impl std::fmt::Display for ShardDone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "shard done: {} of {} runs", self.records, self.tasks)
    }
}

impl std::error::Error for ShardDone {}

impl Ctx {
    /// The context of one figure's run into `out`.
    pub fn new(quick: bool, out: FigureDir, mode: Mode) -> Self {
        Self { quick, out, mode, stages: AtomicUsize::new(0) }
    }

    /// How many sharded stages ([`Ctx::runs`]) the figure went through.
    pub fn stages(&self) -> usize {
        self.stages.load(Ordering::Relaxed)
    }

    /// The figure's sharded stage: `run(task, progress)` for every task, in parallel (rayon),
    /// the records returned in the order of `tasks`; `run` reports each task's outcome to the
    /// progress bar labelled `label` ([`Progress::done`]). A task's result may depend only on
    /// the task (seeds fixed by run index, never by thread or shard), so that
    ///
    /// - in [`Mode::Shard`] the shard computes the tasks `j % count == index`, writes their
    ///   records to [`RUNS_FILE`] and stops the figure with [`ShardDone`];
    /// - in [`Mode::Merge`] the records come from the shards' files (every task exactly once,
    ///   else an error naming what is missing), and the figure goes on as in a whole run, so its
    ///   files are byte for byte those of a whole run.
    ///
    /// The records cross the file in postcard (serde, f64 bit for bit, NaN included).
    pub fn runs<T, R, F>(&self, label: &str, tasks: &[T], run: F) -> Result<Vec<R>>
    where
        T: Sync,
        R: Serialize + DeserializeOwned + Send,
        F: Fn(&T, &Progress) -> Result<R> + Sync,
    {
        self.stages.fetch_add(1, Ordering::Relaxed);
        match &self.mode {
            Mode::Whole => {
                let progress = Progress::new(label, tasks.len());
                let records = tasks.par_iter().map(|t| run(t, &progress)).collect::<Result<Vec<_>>>()?;
                progress.finish();
                Ok(records)
            }
            &Mode::Shard { index, count } => {
                let mine: Vec<usize> = (index..tasks.len()).step_by(count.max(1)).collect();
                let progress = Progress::new(format!("{label} (shard {index}/{count})"), mine.len());
                let records = mine
                    .par_iter()
                    .map(|&j| Ok((j, run(&tasks[j], &progress)?)))
                    .collect::<Result<Vec<_>>>()?;
                progress.finish();
                let file = ShardRecords { tasks: tasks.len(), index, count, records };
                let bytes = postcard::to_stdvec(&file)
                    .map_err(|e| format!("{label}: cannot encode the records: {e}"))?;
                self.out.write(RUNS_FILE, &bytes)?;
                Err(Box::new(ShardDone { records: file.records.len(), tasks: tasks.len() }))
            }
            Mode::Merge(shards) => {
                let mut slots: Vec<Option<R>> = (0..tasks.len()).map(|_| None).collect();
                let mut seen = Vec::new();
                for bytes in shards {
                    let file: ShardRecords<R> = postcard::from_bytes(bytes)
                        .map_err(|e| format!("{label}: a shard's {RUNS_FILE} cannot be read: {e}"))?;
                    if file.tasks != tasks.len() {
                        return Err(format!(
                            "{label}: shard {}/{} has {} tasks, this merge {}",
                            file.index,
                            file.count,
                            file.tasks,
                            tasks.len()
                        )
                        .into());
                    }
                    seen.push((file.index, file.count));
                    for (j, record) in file.records {
                        match slots.get_mut(j) {
                            Some(slot @ None) => *slot = Some(record),
                            Some(Some(_)) => return Err(format!("{label}: run {j} is in two shards").into()),
                            None => {
                                return Err(format!(
                                    "{label}: run {j} of shard {}/{} is out of range",
                                    file.index, file.count
                                )
                                .into())
                            }
                        }
                    }
                }
                let missing: Vec<usize> =
                    slots.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(j, _)| j).collect();
                if let Some(first) = missing.first() {
                    seen.sort_unstable();
                    return Err(format!(
                        "{label}: {} of {} runs are in no shard (first: run {first}; shards read: {seen:?})",
                        missing.len(),
                        tasks.len()
                    )
                    .into());
                }
                Ok(slots.into_iter().flatten().collect())
            }
        }
    }
}

/// A reproducible figure.
#[derive(Debug, Clone, Copy)]
pub struct Figure {
    /// Identifier on the command line and name of the output folder, e.g. `"fig2bc"`.
    pub id: &'static str,
    /// One-line description (`--list`, `meta.json`).
    pub description: &'static str,
    /// Computes, writes data and plots, and reports.
    pub run: fn(&Ctx) -> Result<FigureReport>,
    /// Whether the figure's runs go through one sharded stage ([`Ctx::runs`]): such a figure is
    /// split across the shards of `reproduce --shard`; any other is computed whole by shard 0.
    pub sharded: bool,
}

/// One of our numbers set beside the paper's (MODEL.md section 9).
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// What is compared.
    pub quantity: String,
    /// The paper's statement, as it gives it (e.g. "≈ π²").
    pub paper: String,
    /// The paper's number where it gives one.
    pub paper_value: Option<f64>,
    /// Our number.
    pub ours: f64,
    /// Where and why they differ (or that they agree).
    pub note: String,
}

/// The steps of a figure's runs, merged ([`bucklebot_sim::StepTally`]), for its `meta.json`:
/// median Newton iterations per step, split steps, failed runs.
pub fn step_report(tallies: impl IntoIterator<Item = bucklebot_sim::StepTally>) -> bucklebot_sim::StepReport {
    let mut all = bucklebot_sim::StepTally::default();
    for t in tallies {
        all.merge(&t);
    }
    all.report()
}

impl Comparison {
    /// A comparison entry.
    pub fn new(
        quantity: impl Into<String>,
        paper: impl Into<String>,
        paper_value: Option<f64>,
        ours: f64,
        note: impl Into<String>,
    ) -> Self {
        Self { quantity: quantity.into(), paper: paper.into(), paper_value, ours, note: note.into() }
    }
}

/// What a figure reports for its `meta.json`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct FigureReport {
    /// The parameters used (grids, constants, choices).
    pub parameters: serde_json::Value,
    /// Solver settings.
    pub solver: serde_json::Value,
    /// Figure-specific results (errors, onset forces, timings of parts).
    pub results: serde_json::Value,
    /// Our numbers beside the paper's.
    pub comparison: Vec<Comparison>,
}

/// The build profile a figure ran in, for its `meta.json` (`"debug"` or `"release"`).
pub fn build_profile() -> &'static str {
    if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    }
}

/// The `solver` object of an arena figure's `meta.json` (fig1, fig4a, fig4b): the stepper's
/// settings, the runs' merged step report, how the runs step, the threads and the build profile.
pub fn arena_solver(
    stepper_config: impl Serialize,
    step_report: &bucklebot_sim::StepReport,
    method: &str,
) -> serde_json::Value {
    serde_json::json!({
        "stepper_config": stepper_config,
        "step_report": step_report,
        "method": method,
        "threads": rayon::current_num_threads(),
        "build_profile": build_profile(),
    })
}

/// Declares the figure modules and the table [`FIGURES`] (in this order).
macro_rules! registry {
    ($($module:ident),* $(,)?) => {
        $(pub mod $module;)*
        /// Every figure, in the order of the default run, then the movies.
        pub const FIGURES: &[Figure] = &[$($module::FIGURE,)* movies::S1, movies::S2, movies::S3, movies::S4];
    };
}

pub mod arena;
pub mod movies;

registry![fig2a, fig2bc, fig2d, fig3b_model, fig_s, fig_stability, fig3ab, fig3d, fig1, fig4a, fig4b, fig4cd];

/// The figure with identifier `id`.
pub fn find(id: &str) -> Option<&'static Figure> {
    FIGURES.iter().find(|f| f.id == id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_and_described() {
        for (i, a) in FIGURES.iter().enumerate() {
            assert!(!a.description.is_empty() && !a.description.contains('\n'));
            assert!(FIGURES[i + 1..].iter().all(|b| b.id != a.id), "duplicate {}", a.id);
            assert!(find(a.id).is_some());
        }
        assert!(find("nope").is_none());
    }
}
