//! The progress bar of long solves: a spinner on standard error with the stage, iteration and
//! objective, shown only when standard error is a terminal, only once a solve has run for a
//! second, and never with `--quiet`.

use std::io::IsTerminal;
use std::sync::Arc;
use std::time::{Duration, Instant};

use eells::{Progress, Stage};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a solve runs silently before the spinner appears.
const SHOW_AFTER: Duration = Duration::from_secs(1);

/// A spinner, or nothing (quiet or not a terminal).
pub struct Spinner {
    bar: Option<(ProgressBar, Instant)>,
}

impl Spinner {
    /// A spinner for a solve, hidden if `quiet` or if standard error is not a terminal.
    pub fn new(quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Spinner { bar: None };
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {elapsed} {msg}").expect("valid template"),
        );
        Spinner {
            bar: Some((bar, Instant::now())),
        }
    }

    /// The callback to give `Problem::on_progress`, if any.
    pub fn callback(&self) -> Option<impl Fn(&Progress) + Send + Sync + 'static> {
        let (bar, start) = self.bar.clone()?;
        let shown = Arc::new(std::sync::atomic::AtomicBool::new(false));
        Some(move |p: &Progress| {
            if !shown.load(std::sync::atomic::Ordering::Relaxed) && start.elapsed() >= SHOW_AFTER {
                bar.set_draw_target(ProgressDrawTarget::stderr());
                bar.enable_steady_tick(Duration::from_millis(120));
                shown.store(true, std::sync::atomic::Ordering::Relaxed);
            }
            let stage = match p.stage {
                Stage::FreeSolution => "free solution",
                Stage::Gradual => "approaching N",
                Stage::Newton => "Newton",
            };
            bar.set_message(format!(
                "{stage}: iteration {}, objective {:.6e}, largest change {:.2e}",
                p.iteration, p.objective, p.max_change
            ));
        })
    }

    /// Remove the spinner.
    pub fn finish(self) {
        if let Some((bar, _)) = self.bar {
            bar.finish_and_clear();
        }
    }
}
