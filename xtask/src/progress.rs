//! A minimal, thread-safe progress bar on stderr for long grids.
//!
//! It draws only when stderr is a terminal (a log file or CI gets the figure start/end lines
//! only), at most ten times a second. Written here rather than taken from `indicatif` to keep the
//! xtask's dependencies few.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Progress of `total` work items.
#[derive(Debug)]
pub struct Progress {
    label: String,
    total: usize,
    done: AtomicUsize,
    start: Instant,
    last_draw: Mutex<Option<Instant>>,
    enabled: bool,
}

impl Progress {
    /// A bar labelled `label` for `total` items (hidden unless stderr is a terminal).
    pub fn new(label: impl Into<String>, total: usize) -> Self {
        Self {
            label: label.into(),
            total,
            done: AtomicUsize::new(0),
            start: Instant::now(),
            last_draw: Mutex::new(None),
            enabled: std::io::stderr().is_terminal(),
        }
    }

    /// Marks `n` more items done.
    pub fn inc(&self, n: usize) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        if !self.enabled {
            return;
        }
        let Ok(mut last) = self.last_draw.lock() else { return };
        let now = Instant::now();
        if last.is_some_and(|t| now - t < Duration::from_millis(100)) && done < self.total {
            return;
        }
        *last = Some(now);
        self.draw(done);
    }

    fn draw(&self, done: usize) {
        const WIDTH: usize = 30;
        let fraction = if self.total == 0 { 1.0 } else { (done as f64 / self.total as f64).min(1.0) };
        let filled = (fraction * WIDTH as f64).round() as usize;
        let bar: String = "#".repeat(filled) + &"-".repeat(WIDTH - filled);
        let _ = write!(
            std::io::stderr(),
            "\r  {} [{bar}] {done}/{} ({:.1} s)",
            self.label,
            self.total,
            self.start.elapsed().as_secs_f64()
        );
    }

    /// Ends the bar (moves to a new line if it was drawn).
    pub fn finish(&self) {
        if self.enabled {
            self.draw(self.done.load(Ordering::Relaxed));
            let _ = writeln!(std::io::stderr());
        }
    }
}
