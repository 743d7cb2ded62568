//! `eells bench --reference`: the same Newton systems solved by CHOLMOD next to eells, in one
//! run. Every case's first system of every grid level is exported (as `--export-matrix` does,
//! with eells's solution), then `scripts/cholmod_compare.py` (embedded in the binary, run by
//! the interpreter in `$EELLS_REFERENCE_PYTHON`, default `python3`) factors and solves each
//! with scikit-sparse's CHOLMOD — scipy's `splu` where scikit-sparse is missing, with a
//! warning — and reports its times and the relative difference of the two solutions.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::{Deserialize, Serialize};

use super::CliError;

/// The reference script, written next to the exported systems and run from there.
const SCRIPT: &str = include_str!("../../../../scripts/cholmod_compare.py");

/// The interpreter's environment variable.
const PYTHON_VAR: &str = "EELLS_REFERENCE_PYTHON";

/// One system solved by the reference (a line of the script's `--json` output).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(super) struct ReferenceRow {
    /// Unknowns of the system.
    pub n: usize,
    /// `cholmod`, or `splu` (the fallback).
    pub solver: String,
    /// Stored values of the lower triangle, diagonal included.
    pub nnz: usize,
    /// Symbolic analysis, median numeric factorisation, and solve seconds.
    pub analyse: f64,
    pub factor: f64,
    /// Median CPU seconds of a factorisation.
    pub factor_cpu: f64,
    pub solve: f64,
    /// ‖A x − b‖ / ‖b‖ of the reference's solution x.
    pub residual: f64,
    /// ‖x − x_eells‖ / ‖x‖, where eells solved the system.
    pub difference: Option<f64>,
}

/// Where the systems of a `--reference` run go: the `--export-matrix` directory if one is
/// given (kept), else a fresh directory under the system's temporary directory (removed by
/// [`Exports::finish`]).
pub(super) struct Exports {
    pub dir: PathBuf,
    temporary: bool,
}

impl Exports {
    /// The directory for `export_matrix` (the user's) or a temporary one.
    pub fn new(export_matrix: Option<&Path>) -> Result<Self, CliError> {
        if let Some(dir) = export_matrix {
            return Ok(Exports {
                dir: dir.to_path_buf(),
                temporary: false,
            });
        }
        let dir = std::env::temp_dir().join(format!("eells-reference-{}", std::process::id()));
        std::fs::create_dir_all(&dir)
            .map_err(|e| CliError::new(dir.display(), format!("cannot create: {e}")))?;
        Ok(Exports {
            dir,
            temporary: true,
        })
    }

    /// Remove the temporary directory (a user's directory stays).
    pub fn finish(self) {
        if self.temporary {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Run the reference on the systems of one case, exported to `case_dir`, smallest first.
pub(super) fn solve_case(case_dir: &Path) -> Result<Vec<ReferenceRow>, CliError> {
    let mut systems: Vec<(usize, PathBuf)> = std::fs::read_dir(case_dir)
        .map_err(|e| CliError::new(case_dir.display(), format!("cannot read: {e}")))?
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            let n = path
                .file_name()?
                .to_str()?
                .strip_prefix("system_")?
                .strip_suffix(".mtx")?
                .parse::<usize>()
                .ok()?;
            Some((n, path))
        })
        .collect();
    systems.sort();
    if systems.is_empty() {
        return Ok(Vec::new());
    }
    let script = case_dir.join("cholmod_compare.py");
    std::fs::write(&script, SCRIPT)
        .map_err(|e| CliError::new(script.display(), format!("cannot write: {e}")))?;
    let python = std::env::var_os(PYTHON_VAR).unwrap_or_else(|| "python3".into());
    let out = Command::new(&python)
        .arg(&script)
        .arg("--json")
        .args(systems.iter().map(|(_, p)| p))
        .output()
        .map_err(|e| {
            CliError::new(
                "--reference",
                format!(
                    "cannot run {} (set {PYTHON_VAR}): {e}",
                    python.to_string_lossy()
                ),
            )
        })?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        let last = stderr.lines().rev().find(|l| !l.trim().is_empty());
        return Err(CliError::new(
            "--reference",
            format!(
                "the reference script failed: {}",
                last.unwrap_or("no message")
            ),
        ));
    }
    for line in stderr.lines().filter(|l| l.starts_with("warning:")) {
        eprintln!("{line}");
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            serde_json::from_str(l)
                .map_err(|e| CliError::new("--reference", format!("unreadable script output: {e}")))
        })
        .collect()
}

/// The lines printed under a case's row: one per system, the reference's times against eells's
/// per-factorisation and per-step times on the finest grid (its largest system).
pub(super) fn format_rows(rows: &[ReferenceRow], eells_factor: f64, eells_solve: f64) -> String {
    let finest = rows.iter().map(|r| r.n).max().unwrap_or(0);
    rows.iter()
        .map(|r| {
            let eells = if r.n == finest {
                format!(", eells {eells_factor:.3} s factor, {eells_solve:.3} s solve")
            } else {
                String::new()
            };
            let difference = r
                .difference
                .map_or_else(|| "-".to_string(), |d| format!("{d:.1e}"));
            format!(
                "  reference {} n = {}: analyse {:.3} s, factor {:.3} s (cpu {:.3}), solve {:.3} s, residual {:.1e}, |x - x_eells|/|x| = {}{}",
                r.solver, r.n, r.analyse, r.factor, r.factor_cpu, r.solve, r.residual, difference, eells
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}
