//! Export of Newton systems in MatrixMarket format, so that other sparse solvers (CHOLMOD via
//! `scripts/cholmod_compare.py`) can be timed on exactly the matrix eells factors.
//!
//! Set the environment variable `EELLS_EXPORT_SYSTEM` to a directory: the first linear system
//! factored by every solver (one per grid level of a coarse-to-fine solve, the free solution's
//! scalar system included) is written there as `system_<n>.mtx` (the lower triangle, declared
//! `symmetric`) and `system_<n>_rhs.mtx` (the right-hand side, a dense `array`), n being the
//! number of unknowns. Nothing is written when the variable is unset, and write errors are
//! ignored: the export is a measurement aid that never changes a solve.

use std::io::Write;
use std::path::{Path, PathBuf};

use faer::sparse::SymbolicSparseColMat;

/// The directory named by `EELLS_EXPORT_SYSTEM`, if set and not empty.
pub fn export_dir() -> Option<PathBuf> {
    std::env::var_os("EELLS_EXPORT_SYSTEM")
        .filter(|s| !s.is_empty())
        .map(PathBuf::from)
}

/// Write the lower-triangular CSC matrix (`symbolic`, `values`) and `rhs` as
/// `dir/system_<n>.mtx` and `dir/system_<n>_rhs.mtx`.
pub fn write_system(
    dir: &Path,
    symbolic: &SymbolicSparseColMat<usize>,
    values: &[f64],
    rhs: &[f64],
) -> std::io::Result<()> {
    let n = symbolic.nrows();
    std::fs::create_dir_all(dir)?;
    let mut out =
        std::io::BufWriter::new(std::fs::File::create(dir.join(format!("system_{n}.mtx")))?);
    writeln!(out, "%%MatrixMarket matrix coordinate real symmetric")?;
    writeln!(out, "% eells Newton system, lower triangle")?;
    writeln!(out, "{n} {n} {}", values.len())?;
    let (cp, ri) = (symbolic.col_ptr(), symbolic.row_idx());
    for j in 0..n {
        for k in cp[j]..cp[j + 1] {
            writeln!(out, "{} {} {:e}", ri[k] + 1, j + 1, values[k])?;
        }
    }
    out.flush()?;
    let mut out = std::io::BufWriter::new(std::fs::File::create(
        dir.join(format!("system_{n}_rhs.mtx")),
    )?);
    writeln!(out, "%%MatrixMarket matrix array real general")?;
    writeln!(out, "{n} 1")?;
    for v in rhs {
        writeln!(out, "{v:e}")?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::linear::BlockPattern;

    #[test]
    fn writes_a_readable_matrix_market_file() {
        let p = BlockPattern::new(2, 1, [vec![0, 1]].into_iter()).unwrap();
        let dir = std::env::temp_dir().join(format!("eells-export-{}", std::process::id()));
        write_system(&dir, p.symbolic(), &[2.0, -1.0, 3.0], &[1.0, 0.5]).unwrap();
        let text = std::fs::read_to_string(dir.join("system_2.mtx")).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "%%MatrixMarket matrix coordinate real symmetric");
        assert_eq!(lines[2], "2 2 3");
        assert_eq!(&lines[3..], ["1 1 2e0", "2 1 -1e0", "2 2 3e0"]);
        let rhs = std::fs::read_to_string(dir.join("system_2_rhs.mtx")).unwrap();
        assert_eq!(
            rhs.lines().skip(1).collect::<Vec<_>>(),
            ["2 1", "1e0", "5e-1"]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
