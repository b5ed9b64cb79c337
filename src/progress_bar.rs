//! Progress bars for the command line (feature `cli`): a [`Monitor`] that shows the stages
//! of one analysis, and a counter for runs over many meshes. Both draw on stderr, and only
//! when stderr is a terminal; otherwise they are hidden and cost nothing.

use crate::progress::Monitor;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

fn bar(len: u64, template: &str) -> ProgressBar {
    let bar = if std::io::stderr().is_terminal() { ProgressBar::new(len) } else { ProgressBar::hidden() };
    if let Ok(style) = ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    bar
}

/// A bar counting `len` meshes, with the time elapsed and the ETA; its message is the
/// mesh last finished. Print beside it with [`ProgressBar::suspend`] (a hidden bar's
/// `println` prints nothing).
pub fn counter(len: usize) -> ProgressBar {
    bar(len as u64, "{bar:40} {pos}/{len} meshes, {elapsed} elapsed, ETA {eta} {msg}")
}

/// The stages of one analysis as a bar: the fraction done and the stage's name.
#[derive(Debug)]
pub struct StageBar(ProgressBar);

impl StageBar {
    /// A bar at 0 %.
    pub fn new() -> Self {
        let bar = bar(1000, "{bar:40} {percent:>3}% {msg}, {elapsed} elapsed");
        bar.set_message("starting");
        StageBar(bar)
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Default for StageBar {
    fn default() -> Self {
        Self::new()
    }
}

impl Monitor for StageBar {
    fn report(&self, fraction: f32, stage: &str) {
        self.0.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
        self.0.set_message(stage.replace('_', " "));
    }
    fn is_cancelled(&self) -> bool {
        false
    }
}
