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
use serde::Serialize;

/// What a figure's `run` gets.
#[derive(Debug)]
pub struct Ctx {
    /// Small grids for tests and CI (the whole quick run takes seconds).
    pub quick: bool,
    /// The figure's output folder, `OUT/<id>/`.
    pub out: FigureDir,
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
