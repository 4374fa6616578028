//! The progress bar of `sotc run`: drawn on a terminal's stderr once a run lasts over a second.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a run goes before its progress bar appears.
pub const SHOW_AFTER: Duration = Duration::from_secs(1);

/// The progress of a run in control cycles, drawn on stderr only when stderr is a terminal and
/// neither `NO_COLOR` nor `CI` is set, and only after [`SHOW_AFTER`] of wall-clock time, so
/// short runs, pipes and CI logs never see it.
pub struct Progress {
    /// The bar, hidden until it is shown.
    bar: ProgressBar,
    /// Whether the bar may ever be drawn.
    enabled: bool,
    /// Whether the bar is drawn now.
    shown: bool,
    /// When the run started.
    start: Instant,
}

impl Progress {
    /// A hidden bar for a run of `cycles` control cycles.
    pub fn new(cycles: u64) -> Self {
        Self::counting(
            cycles,
            "{bar:30} {pos}/{len} cycles, {eta} left (Ctrl-C stops)",
        )
    }

    /// A hidden bar of `total` steps drawn with the indicatif `template`.
    pub fn counting(total: u64, template: &str) -> Self {
        let enabled = std::io::stderr().is_terminal()
            && std::env::var_os("NO_COLOR").is_none()
            && std::env::var_os("CI").is_none();
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template(template) {
            bar.set_style(style);
        }
        Progress {
            bar,
            enabled,
            shown: false,
            start: Instant::now(),
        }
    }

    /// Records that `completed` cycles are done; shows the bar once the run is long enough.
    pub fn cycle(&mut self, completed: u64) {
        self.bar.set_position(completed);
        if self.enabled
            && !self.shown
            && completed.is_multiple_of(64)
            && self.start.elapsed() > SHOW_AFTER
        {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
