//! `eells rotations` and `eells sphere-curve` driven as a user would: CSV keys in, CSV samples
//! out; malformed keys give exit status 2 and one `error: FILE:LINE: …` line, no output file.

use crate::eells;
use std::path::{Path, PathBuf};
use std::process::Output;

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
    fails("rotations", &csv, 3, "unit length", &["--strict"]);
    let csv = format!("{HEADER}0,1,0,0,0\n0.5,1.011,0,0,0\n");
    fails("rotations", &csv, 3, "unit length", &[]);
    // within the strict tolerance: normalised and accepted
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

/// The rows of an output CSV (header skipped).
fn rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// The rotation angle between unit quaternions (w, x, y, z), accurate near 0.
fn angle(a: &[f64], b: &[f64]) -> f64 {
    // b⁻¹ a: its vector part has length sin(θ/2), its scalar part ±cos(θ/2)
    let (w, v) = (
        b[0] * a[0] + b[1] * a[1] + b[2] * a[2] + b[3] * a[3],
        [
            b[0] * a[1] - b[1] * a[0] - b[2] * a[3] + b[3] * a[2],
            b[0] * a[2] + b[1] * a[3] - b[2] * a[0] - b[3] * a[1],
            b[0] * a[3] - b[1] * a[2] + b[2] * a[1] - b[3] * a[0],
        ],
    );
    2.0 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
        .sqrt()
        .atan2(w.abs())
}

/// The keys of a `t,w,x,y,z` file.
fn keys_of(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// Run, expect success; returns stderr.
fn ok(sub: &str, keys: &Path, out: &Path, extra: &[&str]) -> String {
    let o = run(sub, keys, out, extra);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    err
}

#[test]
fn by_default_the_rotations_pass_through_every_key() {
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("o.csv"), dir.path().join("r.json"));
    let keys = data("keys_open.csv");
    // keys at t = 0, 0.5, 1.2, 2, 3: 31 samples over [0, 3] include every key time
    let err = ok(
        "rotations",
        &keys,
        &out,
        &["--samples", "31", "--report", report.to_str().unwrap()],
    );
    // (the harmonic comparison, piecewise geodesic, may miss its discretisation target)
    let own: Vec<&str> = err
        .lines()
        .filter(|l| !l.contains("(comparison)"))
        .collect();
    assert!(own.is_empty(), "{err}");
    let samples = rows(&out);
    for key in keys_of(&keys) {
        let s = samples
            .iter()
            .find(|s| (s[0] - key[0]).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no sample at t = {}", key[0]));
        let e = angle(&s[1..5], &key[1..5]);
        assert!(e <= 1e-8, "t = {}: {e} rad from the key", key[0]);
    }
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["smoothing"]["requested"], "interpolate");
    assert!(r["smoothing"]["max_residual"].as_f64().unwrap() <= 1e-8);
    assert!(r["metrics"]["max_key_error_deg"].as_f64().unwrap() < 1e-6);
    assert_eq!(r["warnings"], serde_json::json!([]));
    assert_eq!(r["grid"]["from_data"], true);
    // the domain: the keys' range and 2 % of it on either side
    assert_eq!(r["extend"], 0.02);
    let domain: Vec<f64> = serde_json::from_value(r["domain"].clone()).unwrap();
    assert!((domain[0] + 0.06).abs() < 1e-12 && (domain[1] - 3.06).abs() < 1e-12);
}

#[test]
fn the_time_unit_does_not_matter() {
    let dir = tempfile::tempdir().unwrap();
    let seconds = data("keys_open.csv");
    let ms = dir.path().join("ms.csv");
    let mut text = String::from("t,w,x,y,z\n");
    for k in keys_of(&seconds) {
        text += &format!("{},{},{},{},{}\n", 1000.0 * k[0], k[1], k[2], k[3], k[4]);
    }
    std::fs::write(&ms, text).unwrap();
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    for extra in [&["--smoothing", "1e-4"][..], &["--extend", "0.2"][..]] {
        ok("rotations", &seconds, &a, extra);
        ok("rotations", &ms, &b, extra);
        let (a, b) = (rows(&a), rows(&b));
        assert_eq!(a.len(), b.len());
        for (p, q) in a.iter().zip(&b) {
            assert!((1000.0 * p[0] - q[0]).abs() < 1e-9 * q[0].abs().max(1.0));
            let e = angle(&p[1..5], &q[1..5]);
            assert!(e <= 1e-6, "{extra:?} at t = {}: {e} rad", p[0]);
            // angular velocity per second is 1000 times that per millisecond
            for c in 5..8 {
                assert!(
                    (p[c] - 1000.0 * q[c]).abs() < 1e-4 * (1.0 + p[c].abs()),
                    "{p:?} {q:?}"
                );
            }
        }
    }
}

#[test]
fn sphere_curve_passes_through_its_points_and_takes_weights() {
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("o.csv"), dir.path().join("r.json"));
    // points at t = 0.1, 0.25, …, 0.9: 17 samples over [0.1, 0.9] include every one
    let points = data("sphere_points.csv");
    ok(
        "sphere-curve",
        &points,
        &out,
        &["--samples", "17", "--report", report.to_str().unwrap()],
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert!(r["smoothing"]["max_residual"].as_f64().unwrap() <= 1e-8);
    let plain = rows(&out);
    let keys = keys_of(&points);
    for key in &keys {
        let s = plain.iter().find(|s| (s[0] - key[0]).abs() < 1e-9).unwrap();
        let d: f64 = (1..4).map(|c| (s[c] - key[c]).powi(2)).sum::<f64>().sqrt();
        assert!(d <= 1e-8, "t = {}: {d}", key[0]);
    }
    // a `w` column: weight 0 ignores a point
    let weighted = dir.path().join("w.csv");
    let mut text = String::from("t,x,y,z,w\n");
    for k in &keys {
        text += &format!("{},{},{},{},1\n", k[0], k[1], k[2], k[3]);
        if k[0] == 0.4 {
            text += "0.5,0,0,-1,0\n";
        }
    }
    std::fs::write(&weighted, text).unwrap();
    let w_out = dir.path().join("w_out.csv");
    ok("sphere-curve", &weighted, &w_out, &["--samples", "17"]);
    for (p, q) in plain.iter().zip(&rows(&w_out)) {
        let d: f64 = (1..4).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>().sqrt();
        assert!(d < 1e-9, "t = {}: {d}", p[0]);
    }
}

/// Run with the flags `extra` on a good keys file; expect exit status 2, exactly one line
/// `error: <message>` and no output file.
fn flag_fails(sub: &str, keys: &Path, extra: &[&str], message: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let o = run(sub, keys, &out, extra);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(err.trim_end(), format!("error: {message}"));
    assert!(o.stdout.is_empty());
    assert!(!out.exists(), "no output");
}

#[test]
fn bad_smoothing_nodes_and_weights_are_refused() {
    for (sub, keys) in [
        ("rotations", data("keys_open.csv")),
        ("sphere-curve", data("sphere_points.csv")),
    ] {
        flag_fails(
            sub,
            &keys,
            &["--weight", "1e6", "--smoothing", "1e-4"],
            "smoothing: give either a weight C or a smoothing, not both",
        );
        flag_fails(
            sub,
            &keys,
            &["--smoothing", "gcv"],
            "smoothing: must be \"interpolate\", \"auto\" or a positive number λ, got \"gcv\"",
        );
        flag_fails(
            sub,
            &keys,
            &["--smoothing", "0"],
            "smoothing: λ must be a positive finite number, got 0",
        );
        flag_fails(
            sub,
            &keys,
            &["--nodes", "2"],
            "--nodes: must be at least 3, got 2",
        );
        flag_fails(
            sub,
            &keys,
            &["--extend", "-0.1"],
            "--extend: invalid value \"-0.1\": must be a finite number ≥ 0",
        );
    }
    // a negative weight, named with its line
    let csv = "t,w,x,y,z,weight\n0,1,0,0,0,1\n1,0,1,0,0,-1\n";
    fails(
        "rotations",
        csv,
        3,
        "weight: a weight must be a finite number ≥ 0, got -1",
        &[],
    );
    fails(
        "sphere-curve",
        "t,x,y,z,w\n0,1,0,0,1\n1,0,1,0,-1\n",
        3,
        "w: a weight must be a finite number ≥ 0, got -1",
        &[],
    );
    fails(
        "sphere-curve",
        "t,x,y,z,w,weight\n0,1,0,0,1,1\n1,0,1,0,1,1\n",
        1,
        "both a \"w\" and a \"weight\" column",
        &[],
    );
}

#[test]
fn warnings_are_printed_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("o.csv"), dir.path().join("r.json"));
    let err = ok(
        "rotations",
        &data("keys_open.csv"),
        &out,
        &[
            "--max-iterations",
            "1",
            "--tolerance",
            "1e-14",
            "--report",
            report.to_str().unwrap(),
        ],
    );
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("warning: the fit did not converge: stopped by max_iterations"),
        "{err}"
    );
    assert!(err.lines().all(|l| l.starts_with("warning: ")), "{err}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let listed = r["warnings"].as_array().unwrap();
    assert!(!listed.is_empty());
    assert_eq!(format!("warning: {}", listed[0].as_str().unwrap()), first);
    assert!(out.exists());
}

/// `--differences`: log-map by default, `embedded` for the paper's stencils; both give the
/// same spline to O(h²) on the README's closed loop (a given λ, one fit each; interpolating,
/// 3.5e-5 rad at the samples: above 1e-7, so the flag does change the stencils, below 1e-3 rad,
/// the scale of h² here), and an unknown value is an error with exit status 2.
#[test]
fn differences_flag_chooses_the_stencils() {
    let dir = tempfile::tempdir().unwrap();
    let keys = data("keys_closed.csv");
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    let lambda = ["--closed", "--smoothing", "1e-8"];
    ok("rotations", &keys, &a, &lambda);
    ok(
        "rotations",
        &keys,
        &b,
        &[&lambda[..], &["--differences", "embedded"]].concat(),
    );
    let gap = rows(&a)
        .iter()
        .zip(rows(&b))
        .map(|(x, y)| angle(&x[1..5], &y[1..5]))
        .fold(0.0, f64::max);
    assert!(gap > 1e-7 && gap < 1e-3, "{gap}");
    let bad = run(
        "rotations",
        &keys,
        &a,
        &["--closed", "--differences", "chord"],
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--differences"));
}
