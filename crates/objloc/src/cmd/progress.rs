//! What the CLI says on standard error while it works: progress bars for anything that runs
//! longer than a second, and one-line notes. Both are silent under `--quiet`, and bars also
//! when standard error is not a terminal (logs and CI stay clean).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

static QUIET: AtomicBool = AtomicBool::new(false);

/// Set once from the global `--quiet` flag.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether `--quiet` was given.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A bar of `len` steps labelled `what`; hidden under `--quiet` or without a terminal.
pub fn bar(len: usize, what: &str) -> ProgressBar {
    if quiet() || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg:<28} [{bar:32.cyan/blue}] {pos}/{len} {elapsed_precise} (eta {eta})",
    ) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}

/// A line on standard error, unless `--quiet`.
pub fn note(line: impl std::fmt::Display) {
    if !quiet() {
        eprintln!("{line}");
    }
}

/// A bar that library calls drive through [`objloc_core::progress::Progress`]; hidden like
/// [`bar`]. Cleared when dropped.
pub struct Bar(ProgressBar);

impl Bar {
    /// A bar that learns its length from the library's `start`.
    pub fn new() -> Self {
        Bar(bar(0, ""))
    }
}

impl Default for Bar {
    fn default() -> Self {
        Self::new()
    }
}

impl objloc_core::progress::Progress for Bar {
    fn start(&self, total: usize, what: &str) {
        self.0.set_length(total as u64);
        self.0.set_position(0);
        self.0.set_message(what.to_string());
    }
    fn advance(&self, n: usize) {
        self.0.inc(n as u64);
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}
