//! Progress of a study on the terminal (indicatif): cases done, failures, rate, time left.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// When a study shows its progress bar (on stderr, so that stdout stays the study's own).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A bar once the study has run for [`Progress::DELAY`], if stdout is a terminal; nothing
    /// when stdout is redirected (a batch job, a pipe, a test).
    Auto,
    /// Never.
    Quiet,
    /// From the start, whatever stdout is (for a terminal that indicatif can still draw on
    /// through stderr).
    Always,
}

impl Progress {
    /// How long a study runs before [`Progress::Auto`] shows its bar: a short study stays
    /// silent.
    pub const DELAY: Duration = Duration::from_secs(2);
}

/// The bar of one run, updated by every worker thread.
pub(crate) struct Meter {
    bar: Option<ProgressBar>,
    start: Instant,
    failures: AtomicU64,
    shown: AtomicBool,
    delay: Duration,
}

impl Meter {
    pub(crate) fn new(mode: Progress, total: u64) -> Self {
        let (bar, delay) = match mode {
            Progress::Quiet => (None, Duration::ZERO),
            Progress::Auto if !std::io::stdout().is_terminal() => (None, Duration::ZERO),
            Progress::Auto => (Some(new_bar(total)), Progress::DELAY),
            Progress::Always => (Some(new_bar(total)), Duration::ZERO),
        };
        Self {
            bar,
            start: Instant::now(),
            failures: AtomicU64::new(0),
            shown: AtomicBool::new(false),
            delay,
        }
    }

    pub(crate) fn case_done(&self, failed: bool) {
        let Some(bar) = &self.bar else { return };
        if failed {
            let n = self.failures.fetch_add(1, Ordering::Relaxed) + 1;
            bar.set_message(format!("{n} failed"));
        }
        bar.inc(1);
        if self.start.elapsed() >= self.delay
            && self
                .shown
                .compare_exchange(false, true, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
        {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    pub(crate) fn finish(&self) {
        if let Some(bar) = &self.bar {
            if self.shown.load(Ordering::Relaxed) {
                bar.finish();
            } else {
                bar.finish_and_clear();
            }
        }
    }
}

fn new_bar(total: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    // The template is a constant: a failure to parse it is a bug here, and then the default
    // style still shows the count.
    if let Ok(style) = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:30}] {pos}/{len} cases, {msg}, {per_sec}, {eta} left",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message("0 failed");
    bar
}
