//! `eells bench`: the table's shape, the JSON rows, the matrix export, and its errors.

use crate::eells;
use std::process::Command;

#[test]
fn quick_bench_prints_the_table_and_the_growth_exponent() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("rows.json");
    let out = eells()
        .args(["bench", "--quick", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();
    let header: Vec<&str> = lines[0].split_whitespace().collect();
    assert_eq!(
        header,
        [
            "case", "points", "unknowns", "nnz", "steps", "fits", "seconds", "cpu", "coarse",
            "setup", "assembly", "factor", "solve", "search", "peak", "MiB", "linear", "cg"
        ]
    );
    let rows: Vec<Vec<&str>> = lines[1..]
        .iter()
        .take_while(|l| !l.starts_with("growth"))
        .filter(|l| !l.starts_with("  multigrid:"))
        .map(|l| l.split_whitespace().collect())
        .collect();
    let names: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(
        names,
        [
            "line_105_S2",
            "square_118_S2",
            "square_726_S2",
            "square_2.7k_S2",
            "line_105_S2_logmap",
            "square_2.7k_S2_logmap",
            "hue_14k_S1",
            "hue_14k_S1_logmap",
            "hue_50x50_S1",
            "hue_100x100_S1",
            "hue_150x150_S1",
            "volume_12x12x12_S2",
            "volume_12x12x12_SO3"
        ]
    );
    for r in &rows {
        assert_eq!(r.len(), 17, "{r:?}");
        // the default linear solver is the direct one at these sizes (boxes: up to 10 000
        // unknowns)
        assert_eq!(r[15], "direct", "{r:?}");
        // one fit each: a given weight, a given grid
        assert_eq!(r[5], "1", "{r:?}");
        let points: usize = r[1].parse().unwrap();
        let unknowns: usize = r[2].parse().unwrap();
        // S¹ (1 per node), S² (2), SO(3) (3)
        assert!((1..=3).any(|m| unknowns == m * points), "{r:?}");
        // converged (no "!") within the paper's budget of steps
        let steps: usize = r[4]
            .parse()
            .unwrap_or_else(|_| panic!("not converged: {r:?}"));
        assert!(steps <= 4, "{r:?}");
        for v in &r[6..15] {
            let x: f64 = v.parse().unwrap();
            assert!(x.is_finite() && x >= 0.0, "{r:?}");
        }
        r[16]
            .parse::<usize>()
            .unwrap_or_else(|_| panic!("CG iterations: {r:?}"));
        assert!(
            r[14].parse::<f64>().unwrap() > 0.0,
            "peak memory read: {r:?}"
        );
    }
    assert_eq!(rows[0][1], "105");
    assert_eq!(rows[6][1], "13300");
    assert!(
        stdout.contains("growth exponent (time ~ points^k, hue series 2500..22500 points): k = ")
    );
    assert!(stdout.contains("peak memory growth (MiB ~ points^k): k = "));
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), 13);
    assert_eq!(rows[1]["unknowns"], 242);
}

#[test]
fn export_matrix_writes_matrix_market_systems() {
    let dir = tempfile::tempdir().unwrap();
    let out = eells()
        .args(["bench", "--quick", "--only", "line_105", "--export-matrix"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // the free solution's scalar system (105 unknowns) and the Newton system on S² (210)
    let case = dir.path().join("line_105_S2");
    let text = std::fs::read_to_string(case.join("system_210.mtx")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("%%MatrixMarket matrix coordinate real symmetric")
    );
    let size = lines.find(|l| !l.starts_with('%')).unwrap();
    let dims: Vec<usize> = size.split(' ').map(|v| v.parse().unwrap()).collect();
    assert_eq!(&dims[..2], [210, 210]);
    assert_eq!(text.lines().count(), 3 + dims[2]);
    assert!(case.join("system_210_rhs.mtx").exists());
    assert!(case.join("system_105.mtx").exists());
}

#[test]
fn unknown_case_is_one_line_error() {
    let out = eells()
        .args(["bench", "--only", "no-such-case"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "error: --only: matches no case\n"
    );
}

/// `--reference` solves every exported system again (CHOLMOD, or scipy's splu with a warning)
/// and prints, per system, the residual and the difference from eells's solution, which the
/// direct path makes a rounding error; skipped where python3 has no scipy.
#[test]
fn reference_solves_the_same_systems_to_the_same_solutions() {
    let python = std::env::var("EELLS_REFERENCE_PYTHON").unwrap_or_else(|_| "python3".into());
    let has_scipy = Command::new(&python)
        .args(["-c", "import scipy.sparse.linalg, scipy.io"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_scipy {
        eprintln!("skipped: {python} has no scipy");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("rows.json");
    let out = eells()
        .args([
            "bench",
            "--quick",
            "--only",
            "square_118",
            "--reference",
            "--json",
        ])
        .arg(&json)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("  reference"))
        .collect();
    // the coarse grid's system and the 11 × 11 grid's (2 unknowns per node)
    assert_eq!(lines.len(), 2, "{stdout}");
    assert!(
        lines[1].contains("n = 242") && lines[1].contains("eells"),
        "{stdout}"
    );
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let reference = rows[0]["reference"].as_array().unwrap();
    assert_eq!(reference.len(), 2);
    for r in reference {
        // a factorisation of a well-conditioned SPD system of a few hundred unknowns: both
        // solutions are exact to a few hundred rounding errors
        assert!(r["residual"].as_f64().unwrap() < 1e-10, "{r}");
        assert!(r["difference"].as_f64().unwrap() < 1e-10, "{r}");
    }
}

#[test]
fn differences_replaces_every_cases_own() {
    // `hue_14k_S1` and `hue_14k_S1_logmap` differ only in their differences: under either
    // `--differences` they are the same problem, so their Newton and CG counts agree, and the
    // two settings do not (the embedded stencil's coarse solve takes another CG count)
    let dir = tempfile::tempdir().unwrap();
    let mut counts = Vec::new();
    for d in ["embedded", "log-map"] {
        let json = dir.path().join(format!("{d}.json"));
        let out = eells()
            .args([
                "bench",
                "--quick",
                "--only",
                "hue_14k",
                "--differences",
                d,
                "--json",
            ])
            .arg(&json)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rows: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let key = |r: &serde_json::Value| {
            ["steps", "coarse_steps", "cg_iterations", "nnz"].map(|k| r[k].as_u64().unwrap())
        };
        assert_eq!(rows.as_array().unwrap().len(), 2, "{rows}");
        assert_eq!(key(&rows[0]), key(&rows[1]), "{d}: {rows}");
        counts.push(key(&rows[0]));
    }
    assert_ne!(counts[0], counts[1]);
    let out = eells()
        .args(["bench", "--quick", "--differences", "intrinsic"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--differences"));
}
