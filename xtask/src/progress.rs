//! Progress of a figure's runs on stderr (indicatif), with the tally of their outcomes.
//!
//! The bar is drawn only when stderr is a terminal (a log file or CI gets the figure's start and
//! `done` lines only); its message counts the outcomes reported so far, e.g. `exited 5 · time_cap
//! 1 · failed 0`, so a failing figure shows it while it runs.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::collections::BTreeMap;
use std::sync::Mutex;

/// Progress of `total` work items.
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
    outcomes: Mutex<BTreeMap<String, usize>>,
}

impl Progress {
    /// A bar labelled `label` for `total` items (hidden unless stderr is a terminal).
    pub fn new(label: impl Into<String>, total: usize) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template(
            "  {prefix} [{bar:30}] {pos}/{len} ({elapsed_precise}, eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("#>-");
        bar.set_style(style);
        bar.set_prefix(label.into());
        Self { bar, outcomes: Mutex::new(BTreeMap::new()) }
    }

    /// Marks `n` more items done.
    pub fn inc(&self, n: usize) {
        self.bar.inc(n as u64);
    }

    /// Marks one item done with its outcome (`exited`, `time_cap`, `failed`, …), counted in the
    /// bar's message.
    pub fn done(&self, outcome: &str) {
        if let Ok(mut outcomes) = self.outcomes.lock() {
            *outcomes.entry(outcome.to_string()).or_default() += 1;
            let message: Vec<String> = outcomes.iter().map(|(k, v)| format!("{k} {v}")).collect();
            self.bar.set_message(message.join(" · "));
        }
        self.bar.inc(1);
    }

    /// Ends the bar (left on screen with its final counts).
    pub fn finish(&self) {
        self.bar.finish();
    }
}
