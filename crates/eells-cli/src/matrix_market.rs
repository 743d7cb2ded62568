//! The Newton systems of a fit in MatrixMarket format, so that other sparse solvers (CHOLMOD
//! via `scripts/cholmod_compare.py`) can be timed on exactly the matrix eells factors
//! (`eells bench --export-matrix DIR`).

use std::io::Write;
use std::path::Path;

use eells::solver::LinearSystem;

/// Write `system` as `dir/system_<n>.mtx` (the lower triangle, declared `symmetric`),
/// `dir/system_<n>_rhs.mtx` (the right-hand side, a dense `array`) and, where the fit solved
/// it, `dir/system_<n>_solution.mtx` (eells's solution, a dense `array`), n its number of
/// unknowns.
pub fn write_system(dir: &Path, system: &LinearSystem<'_>) -> std::io::Result<()> {
    let n = system.unknowns;
    std::fs::create_dir_all(dir)?;
    let matrix = std::fs::File::create(dir.join(format!("system_{n}.mtx")))?;
    let mut out = std::io::BufWriter::new(matrix);
    writeln!(out, "%%MatrixMarket matrix coordinate real symmetric")?;
    writeln!(out, "% eells Newton system, lower triangle")?;
    writeln!(out, "{n} {n} {}", system.values.len())?;
    for j in 0..n {
        for k in system.col_ptr[j]..system.col_ptr[j + 1] {
            writeln!(
                out,
                "{} {} {:e}",
                system.row_idx[k] + 1,
                j + 1,
                system.values[k]
            )?;
        }
    }
    out.flush()?;
    write_vector(&dir.join(format!("system_{n}_rhs.mtx")), system.rhs)?;
    match system.solution {
        Some(x) => write_vector(&dir.join(format!("system_{n}_solution.mtx")), x),
        None => Ok(()),
    }
}

/// Write `v` as a dense MatrixMarket column (`array real general`, shortest round-trip digits).
fn write_vector(path: &Path, v: &[f64]) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "%%MatrixMarket matrix array real general")?;
    writeln!(out, "{} 1", v.len())?;
    for x in v {
        writeln!(out, "{x:e}")?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_readable_matrix_market_file() {
        // [[2, −1], [−1, 3]], lower triangle by columns
        let system = LinearSystem {
            unknowns: 2,
            col_ptr: &[0, 2, 3],
            row_idx: &[0, 1, 1],
            values: &[2.0, -1.0, 3.0],
            rhs: &[1.0, 0.5],
            solution: Some(&[0.7, 0.4]),
        };
        let dir = tempfile::tempdir().unwrap();
        write_system(dir.path(), &system).unwrap();
        let text = std::fs::read_to_string(dir.path().join("system_2.mtx")).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "%%MatrixMarket matrix coordinate real symmetric");
        assert_eq!(lines[2], "2 2 3");
        assert_eq!(&lines[3..], ["1 1 2e0", "2 1 -1e0", "2 2 3e0"]);
        let rhs = std::fs::read_to_string(dir.path().join("system_2_rhs.mtx")).unwrap();
        assert_eq!(
            rhs.lines().skip(1).collect::<Vec<_>>(),
            ["2 1", "1e0", "5e-1"]
        );
        let x = std::fs::read_to_string(dir.path().join("system_2_solution.mtx")).unwrap();
        assert_eq!(
            x.lines().skip(1).collect::<Vec<_>>(),
            ["2 1", "7e-1", "4e-1"]
        );
        // no solution, no file
        let dir = tempfile::tempdir().unwrap();
        let unsolved = LinearSystem {
            solution: None,
            ..system
        };
        write_system(dir.path(), &unsolved).unwrap();
        assert!(!dir.path().join("system_2_solution.mtx").exists());
    }
}
