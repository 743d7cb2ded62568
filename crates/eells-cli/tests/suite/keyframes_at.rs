//! `eells rotations --at TIMES.csv` and `eells sphere-curve --at`: values and analytic rates
//! at the times given, in their order; the same numbers whatever else is asked for; ω and α
//! against finite differences of the written rotations; bad time files refused.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/data")
        .join(name)
}

fn run(sub: &str, keys: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eells"))
        .arg(sub)
        .arg(keys)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// Run with `--at` times written to a file (one per line, no header); returns the rows and
/// stderr.
fn at(sub: &str, keys: &Path, times: &[String], extra: &[&str]) -> (Vec<Vec<f64>>, String) {
    let dir = tempfile::tempdir().unwrap();
    let (file, out) = (dir.path().join("at.csv"), dir.path().join("o.csv"));
    std::fs::write(&file, times.join("\n") + "\n").unwrap();
    let mut args = vec!["--at", file.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = run(sub, keys, &out, &args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    (rows(&out), err)
}

fn samples(sub: &str, keys: &Path, n: usize) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.csv");
    let o = run(sub, keys, &out, &["--samples", &n.to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let t = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    (t, rows(&out))
}

fn rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// Rows agree to 1e-9, the quaternion (columns 1..5) up to its sign.
fn same_row(a: &[f64], b: &[f64], quaternion: bool) {
    assert_eq!(a.len(), b.len());
    let sign = if quaternion && (1..5).map(|k| a[k] * b[k]).sum::<f64>() < 0.0 {
        -1.0
    } else {
        1.0
    };
    for k in 0..a.len() {
        let s = if quaternion && (1..5).contains(&k) {
            sign
        } else {
            1.0
        };
        assert!(
            (a[k] - s * b[k]).abs() <= 1e-9,
            "column {k}: {a:?} vs {b:?}"
        );
    }
}

type Q = [f64; 4];

fn qmul(a: Q, b: Q) -> Q {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// The world rotation vector of b a⁻¹ (the rotation from a to b in the spatial frame).
fn world_log(a: Q, b: Q) -> [f64; 3] {
    let mut d = qmul(b, [a[0], -a[1], -a[2], -a[3]]);
    if d[0] < 0.0 {
        d = d.map(|v| -v);
    }
    let s = (d[1] * d[1] + d[2] * d[2] + d[3] * d[3]).sqrt();
    let f = if s < 1e-300 {
        2.0
    } else {
        2.0 * s.atan2(d[0]) / s
    };
    [d[1] * f, d[2] * f, d[3] * f]
}

fn q(row: &[f64]) -> Q {
    [row[1], row[2], row[3], row[4]]
}

#[test]
fn a_value_does_not_depend_on_the_other_times_asked_for() {
    let keys = data("keys_open.csv");
    // the exact times of --samples 31 (as written), reused in --at
    let (t, sampled) = samples("rotations", &keys, 31);
    let pick = [22usize, 7, 13];
    let times: Vec<String> = pick.iter().map(|&k| t[k].clone()).collect();
    let (three, _) = at("rotations", &keys, &times, &[]);
    let (alone, _) = at("rotations", &keys, &times[2..], &[]);
    assert_eq!(three.len(), 3);
    same_row(&three[2], &alone[0], false);
    for (row, &k) in three.iter().zip(&pick) {
        same_row(row, &sampled[k], true);
    }
    // every --at row stands alone: canonical quaternion, w ≥ 0
    assert!(three.iter().all(|r| r[1] >= 0.0));
}

#[test]
fn omega_and_alpha_agree_with_finite_differences_of_the_written_rotations() {
    let keys = data("keys_open.csv");
    let h = 1e-4;
    for t0 in [0.3, 0.9, 1.7, 2.6] {
        let times: Vec<String> = [-2.0, -1.0, 0.0, 1.0, 2.0]
            .iter()
            .map(|k| format!("{}", t0 + k * h))
            .collect();
        let (r, _) = at("rotations", &keys, &times, &[]);
        let w = |k: usize| world_log(q(&r[k - 1]), q(&r[k + 1])).map(|v| v / (2.0 * h));
        let (wm, w0, wp) = (w(1), w(2), w(3));
        let alpha = ((0..3)
            .map(|i| ((wp[i] - wm[i]) / (2.0 * h)).powi(2))
            .sum::<f64>())
        .sqrt();
        let speed = (0..3).map(|i| w0[i] * w0[i]).sum::<f64>().sqrt();
        // central differences: O(h²) = 1e-8 truncation against third derivatives of a few
        // hundred rad/s³, round-off 1e-16/h for ω and 1e-16/h² = 1e-8 for α (the written
        // numbers round-trip exactly); so 1e-6 of the size, or 1e-6 absolute
        for i in 0..3 {
            assert!(
                (r[2][5 + i] - w0[i]).abs() < 1e-6 * (1.0 + speed),
                "t = {t0}: ω[{i}] {} vs {}",
                r[2][5 + i],
                w0[i]
            );
        }
        assert!(
            (r[2][8] - alpha).abs() < 1e-5 * (1.0 + alpha),
            "t = {t0}: α {} vs {alpha}",
            r[2][8]
        );
    }
}

#[test]
fn the_largest_angular_speed_no_longer_depends_on_the_number_of_samples() {
    let keys = data("keys_open.csv");
    let max_speed = |rows: &[Vec<f64>]| {
        rows.iter()
            .map(|r| (r[5] * r[5] + r[6] * r[6] + r[7] * r[7]).sqrt())
            .fold(0.0, f64::max)
    };
    let (_, coarse) = samples("rotations", &keys, 21);
    let (_, fine) = samples("rotations", &keys, 201);
    let (_, finer) = samples("rotations", &keys, 2001);
    // the coarse times are every tenth fine time: the same rows
    for (k, row) in coarse.iter().enumerate() {
        same_row(row, &fine[10 * k], true);
    }
    // the maximum over the samples converges to the curve's: O(h²) from below
    let (a, b) = (max_speed(&fine), max_speed(&finer));
    assert!(a <= b + 1e-12 && (b - a) < 1e-3 * b, "{a} {b}");
    assert!(max_speed(&coarse) <= b + 1e-12);
}

#[test]
fn times_beyond_the_keys_are_extrapolated_with_one_warning() {
    let keys = data("keys_open.csv");
    // keys span [0, 3]; the spline's domain is [-0.06, 3.06]
    let times: Vec<String> = ["1.5", "3.5", "4", "-1"].map(String::from).to_vec();
    let (r, err) = at("rotations", &keys, &times, &[]);
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("3 of 4 --at times outside the keys' range [0, 3] (from -1 to 4)"),
        "{err}"
    );
    // beyond the domain: the geodesic of the end velocity, constant ω, zero acceleration
    same_row(&r[1][5..8], &r[2][5..8], false);
    assert!(r[1][8] < 1e-9 && r[2][8] < 1e-9 && r[3][8] < 1e-9);
    assert!(world_log(q(&r[1]), q(&r[2])).iter().any(|v| v.abs() > 1e-3));
    // slerp holds the end keys instead, and says so
    let (r, err) = at("rotations", &keys, &times, &["--method", "slerp"]);
    assert!(err.contains("slerp holds the end keys"), "{err}");
    assert_eq!(r[1][5..9], [0.0; 4]);
    assert!((r[1][4] - 0.0).abs() < 1e-9 && (r[1][3] - 0.948984619).abs() < 1e-6);
}

#[test]
fn sphere_curve_takes_times_with_a_t_column() {
    let keys = data("sphere_points.csv");
    let dir = tempfile::tempdir().unwrap();
    let (file, out) = (dir.path().join("at.csv"), dir.path().join("o.csv"));
    std::fs::write(&file, "id,t\n1,0.5\n2,0.25\n3,0.5\n").unwrap();
    let o = run(
        "sphere-curve",
        &keys,
        &out,
        &["--at", file.to_str().unwrap()],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("t,x,y,z,wx,wy,wz,alpha\n"));
    let r = rows(&out);
    assert_eq!(r.iter().map(|r| r[0]).collect::<Vec<_>>(), [0.5, 0.25, 0.5]);
    same_row(&r[0], &r[2], false);
    // ω = x × ẋ is perpendicular to x
    let dot = r[1][1] * r[1][4] + r[1][2] * r[1][5] + r[1][3] * r[1][6];
    assert!(dot.abs() < 1e-12);
}

/// Run with a times file `text`; expect exit 2, one `error: <file><suffix>` line containing
/// `needle`, nothing written.
fn refused(text: &str, suffix: &str, needle: &str, extra: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let (file, out) = (dir.path().join("at.csv"), dir.path().join("o.csv"));
    std::fs::write(&file, text).unwrap();
    let mut args = vec!["--at", file.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = run("rotations", &data("keys_open.csv"), &out, &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let prefix = format!("error: {}{suffix}", file.display());
    assert!(err.starts_with(&prefix), "expected {prefix:?}, got {err}");
    assert!(err.contains(needle), "{needle:?} in {err}");
    assert!(!out.exists(), "no output");
}

#[test]
fn bad_time_files_are_refused_naming_the_line() {
    refused("", ": ", "no times (an empty file)", &[]);
    refused("t\n", ": ", "no times (an empty file)", &[]);
    refused("0.5\nNaN\n", ":2: ", "t: not a finite number", &[]);
    refused("t\n0.5\n\ninf\n", ":4: ", "t: not a finite number", &[]);
    refused("t\n0.5\nsoon\n", ":3: ", "t: not a number: \"soon\"", &[]);
    refused("time\n0.5\n", ":1: ", "the header has no column \"t\"", &[]);
    // --at and --samples together
    let dir = tempfile::tempdir().unwrap();
    let (file, out) = (dir.path().join("at.csv"), dir.path().join("o.csv"));
    std::fs::write(&file, "0.5\n").unwrap();
    let o = run(
        "rotations",
        &data("keys_open.csv"),
        &out,
        &["--at", file.to_str().unwrap(), "--samples", "10"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.starts_with("error: --at: cannot be used with --samples"),
        "{err}"
    );
    assert!(!out.exists());
    // a missing file
    let o = run(
        "rotations",
        &data("keys_open.csv"),
        &out,
        &["--at", dir.path().join("none.csv").to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("none.csv: cannot read"));
}
