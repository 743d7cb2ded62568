//! `eells rotations` and `eells sphere-curve` driven as a user would: CSV keys in, CSV samples
//! out; malformed keys give exit status 2 and one `error: FILE:LINE: …` line, no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn eells() -> Command {
    Command::new(env!("CARGO_BIN_EXE_eells"))
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/data")
        .join(name)
}

fn run(sub: &str, keys: &Path, out: &Path, extra: &[&str]) -> Output {
    eells()
        .arg(sub)
        .arg(keys)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// Write `csv` as keys.csv, run, expect failure with one line starting with
/// `error: <path>:<line>:` and containing `needle`, and no output file.
fn fails(sub: &str, csv: &str, line: usize, needle: &str, extra: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let keys = dir.path().join("keys.csv");
    std::fs::write(&keys, csv).unwrap();
    let out = dir.path().join("out.csv");
    let o = run(sub, &keys, &out, extra);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let prefix = format!("error: {}:{line}: ", keys.display());
    assert!(err.starts_with(&prefix), "expected {prefix:?}, got {err}");
    assert!(err.contains(needle), "expected {needle:?} in {err}");
    assert!(o.stdout.is_empty());
    assert!(!out.exists(), "no partial output");
}

const HEADER: &str = "t,w,x,y,z\n";

#[test]
fn missing_column() {
    fails(
        "rotations",
        "t,w,x,y\n0,1,0,0\n",
        1,
        "missing column \"z\"",
        &[],
    );
    fails(
        "rotations",
        "# comment\nt,r00,r01\n0,1,0\n",
        2,
        "missing column",
        &[],
    );
    fails(
        "sphere-curve",
        "t,x,y\n0,1,0\n",
        1,
        "missing column \"z\"",
        &[],
    );
}

#[test]
fn non_unit_quaternion() {
    let csv = format!("{HEADER}0,1,0,0,0\n0.5,1.00001,0,0,0\n");
    fails("rotations", &csv, 3, "unit length", &[]);
    // within the tolerance: normalised and accepted
    let dir = tempfile::tempdir().unwrap();
    let keys = dir.path().join("k.csv");
    std::fs::write(&keys, format!("{HEADER}0,1,0,0,0\n1,1.0000005,0,0,0\n")).unwrap();
    let o = run(
        "rotations",
        &keys,
        &dir.path().join("o.csv"),
        &["--method", "slerp"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn non_rotation_matrix_and_non_unit_point() {
    let csv = "t,r00,r01,r02,r10,r11,r12,r20,r21,r22\n0,1,0,0,0,1,0,0,0,1\n1,1,0,0,0,1,0,0,0,-1\n";
    fails("rotations", csv, 3, "reflection", &[]);
    fails(
        "sphere-curve",
        "t,x,y,z\n0,1,0,0\n1,0,2,0\n",
        3,
        "unit length",
        &[],
    );
}

#[test]
fn unsorted_time() {
    let csv = format!("{HEADER}0,1,0,0,0\n0.6,0,1,0,0\n0.4,0,0,1,0\n");
    fails("rotations", &csv, 4, "sorted", &[]);
}

#[test]
fn repeated_time_with_a_different_rotation() {
    let csv = format!("{HEADER}0,1,0,0,0\n0.5,0,1,0,0\n0.5,0,0,1,0\n");
    fails("rotations", &csv, 4, "repeats line 3", &[]);
    // the same rotation twice (even as -q) is one key
    let dir = tempfile::tempdir().unwrap();
    let keys = dir.path().join("k.csv");
    std::fs::write(
        &keys,
        format!("{HEADER}0,1,0,0,0\n0.5,0,1,0,0\n0.5,0,-1,0,0\n1,0,0,1,0\n"),
    )
    .unwrap();
    let o = run(
        "rotations",
        &keys,
        &dir.path().join("o.csv"),
        &["--method", "squad"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn nan_and_garbage_values() {
    fails(
        "rotations",
        &format!("{HEADER}0,1,0,0,0\n0.5,NaN,0,0,1\n"),
        3,
        "w: not a finite number",
        &[],
    );
    fails(
        "rotations",
        &format!("{HEADER}0,1,0,0,0\n0.5,1,zero,0,0\n"),
        3,
        "x: not a number",
        &[],
    );
    fails(
        "rotations",
        &format!("{HEADER}0,1,0,0,0\n0.5,1,0,0\n"),
        3,
        "expected 5 values",
        &[],
    );
}

#[test]
fn closed_motion_times_must_be_in_the_period() {
    let csv = format!("{HEADER}0,1,0,0,0\n0.5,0,1,0,0\n1,0,0,1,0\n");
    fails("rotations", &csv, 4, "outside [0, 1)", &["--closed"]);
}

#[test]
fn rotations_writes_samples_report_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let (out, report, png) = (
        dir.path().join("path.csv"),
        dir.path().join("report.json"),
        dir.path().join("motion.png"),
    );
    let o = run(
        "rotations",
        &data("keys_closed.csv"),
        &out,
        &["--closed", "--samples", "40", "--nodes", "120", "--report"],
    );
    // --report needs a value
    assert_eq!(o.status.code(), Some(2));
    let o = eells()
        .arg("rotations")
        .arg(data("keys_closed.csv"))
        .arg("--out")
        .arg(&out)
        .args(["--closed", "--samples", "40", "--nodes", "120"])
        .arg("--report")
        .arg(&report)
        .arg("--figure")
        .arg(&png)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,w,x,y,z,wx,wy,wz,alpha"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 40);
    for r in &rows {
        let q = (r[1] * r[1] + r[2] * r[2] + r[3] * r[3] + r[4] * r[4]).sqrt();
        assert!((q - 1.0).abs() < 1e-9 && r.len() == 9);
    }
    // quaternion signs are continuous along the samples
    for w in rows.windows(2) {
        let dot: f64 = (1..5).map(|c| w[0][c] * w[1][c]).sum();
        assert!(dot > 0.0);
    }
    let rep: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(rep["motion"], "closed");
    let methods: Vec<&str> = rep["comparison"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(methods, ["eells", "harmonic", "slerp", "squad", "embed"]);
    let jump = |i: usize| rep["comparison"][i]["max_velocity_jump"].as_f64().unwrap();
    assert!(
        jump(0) < 0.1 * jump(2),
        "Eells {} vs slerp {}",
        jump(0),
        jump(2)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("| squad |"));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn sphere_curve_writes_samples() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("curve.csv");
    let o = run(
        "sphere-curve",
        &data("sphere_points.csv"),
        &out,
        &["--samples", "11", "--nodes", "101"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("t,x,y,z,wx,wy,wz,alpha\n"));
    assert_eq!(text.lines().count(), 12);
    let o = run(
        "sphere-curve",
        &data("sphere_points.csv"),
        &out,
        &["--method", "squad"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).starts_with("error: --method: "));
}
