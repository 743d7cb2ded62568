//! The progress bar of long solves: a spinner on standard error with the stage, iteration and
//! objective, shown only when standard error is a terminal, only once a solve has run for a
//! second, and never with `--quiet`.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use eells::{Progress, Stage};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a solve runs silently before the spinner appears.
const SHOW_AFTER: Duration = Duration::from_secs(1);

/// A spinner, or nothing (quiet or not a terminal).
pub struct Spinner {
    bar: Option<(ProgressBar, Arc<Mutex<bool>>)>,
}

impl Spinner {
    /// A spinner for a solve, hidden if `quiet` or if standard error is not a terminal. It
    /// appears after `SHOW_AFTER` whether or not an iteration has been reported by then (the
    /// first report of a megapixel fit comes after its free solution: symbolic analysis and
    /// factorisation, several seconds), saying what runs and for how long.
    pub fn new(quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Spinner { bar: None };
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{spinner} {elapsed} {msg}").expect("valid template"),
        );
        bar.set_message("setting up the solve");
        // `finished` is set by `finish` under the lock, and the timer shows the bar under the
        // same lock only if it is not set, so a fit that ends within the second leaves nothing
        // on the terminal
        let finished = Arc::new(Mutex::new(false));
        let (timer_bar, timer_finished) = (bar.clone(), finished.clone());
        std::thread::spawn(move || {
            std::thread::sleep(SHOW_AFTER);
            let done = timer_finished.lock().unwrap_or_else(|e| e.into_inner());
            if !*done {
                timer_bar.set_draw_target(ProgressDrawTarget::stderr());
                timer_bar.enable_steady_tick(Duration::from_millis(120));
            }
        });
        Spinner {
            bar: Some((bar, finished)),
        }
    }

    /// The callback to give `Problem::on_progress`, if any.
    pub fn callback(&self) -> Option<impl Fn(&Progress) + Send + Sync + 'static> {
        let (bar, _) = self.bar.clone()?;
        Some(move |p: &Progress| {
            let stage = match p.stage {
                Stage::FreeSolution => "free solution",
                Stage::Gradual => "approaching N",
                Stage::Newton => "Newton",
            };
            let message = if p.stage == Stage::FreeSolution {
                format!("{stage}: component {} done", p.iteration)
            } else {
                format!(
                    "{stage}: iteration {}, objective {:.6e}, largest change {:.2e}",
                    p.iteration, p.objective, p.max_change
                )
            };
            bar.set_message(message);
        })
    }

    /// Remove the spinner.
    pub fn finish(self) {
        if let Some((bar, finished)) = self.bar {
            let mut done = finished.lock().unwrap_or_else(|e| e.into_inner());
            *done = true;
            bar.finish_and_clear();
        }
    }
}
