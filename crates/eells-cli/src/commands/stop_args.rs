//! `--max-iterations` and `--tolerance`: the two stops of every solving command (`eells fit`
//! has its own pair, overriding the problem file's `solver` section).

use eells::{SolveReport, SolverOptions};

/// The solver's two stops, flattened into a command's arguments.
#[derive(Debug, Clone, Copy, Default, clap::Args)]
pub struct StopArgs {
    /// Maximum number of Newton iterations (default 100); reaching it is reported as
    /// `stop: max_iterations`, not an error.
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// Convergence tolerance: the largest change of a grid value in one iteration, a
    /// positive number (the command's default otherwise).
    #[arg(long, value_name = "T", value_parser = parse_tolerance, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
}

impl StopArgs {
    /// `options` with the given stops.
    pub fn apply(&self, mut options: SolverOptions) -> SolverOptions {
        if let Some(n) = self.max_iterations {
            options.max_iterations = n;
        }
        if let Some(t) = self.tolerance {
            options.tolerance = t;
        }
        options
    }
}

/// A positive finite tolerance.
pub fn parse_tolerance(s: &str) -> Result<f64, String> {
    let t: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if t.is_finite() && t > 0.0 {
        Ok(t)
    } else {
        Err("must be a positive finite number".into())
    }
}

/// One line saying how a solve ended, e.g. `12 Newton iterations, stop: tolerance (converged)`.
pub fn describe_stop(r: &SolveReport) -> String {
    format!(
        "{} Newton iteration{}, stop: {} ({})",
        r.iterations,
        if r.iterations == 1 { "" } else { "s" },
        r.stop.as_str(),
        if r.converged() {
            "converged"
        } else {
            "not converged"
        }
    )
}
