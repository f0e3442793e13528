//! Progress on stderr: a bar while a person watches, nothing in a pipe.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar over `total` frames, drawn only when stderr is a terminal
/// and the run is not quiet.
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A bar for `total` frames.
    pub fn new(total: u64, quiet: bool) -> Self {
        Progress::counting(total, quiet, "frames")
    }

    /// A bar for `total` items called `unit` ("cases").
    pub fn counting(total: u64, quiet: bool, unit: &str) -> Self {
        let bar = if quiet || !std::io::stderr().is_terminal() {
            ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden())
        } else {
            let bar = ProgressBar::new(total);
            bar.set_style(
                ProgressStyle::with_template(&format!(
                    "{{bar:40.cyan/blue}} {{pos}}/{{len}} {unit}  {{per_sec:.1}}  {{eta}} left"
                ))
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar.enable_steady_tick(Duration::from_millis(200));
            bar
        };
        Progress { bar }
    }

    /// One more item done.
    pub fn inc(&self) {
        self.bar.inc(1);
    }

    /// Remove the bar before the summary is printed.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
