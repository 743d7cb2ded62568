//! Forgiving input and the non-convergence warning, command by command (decision 0025).
//!
//! Values off N within 1e-2 (| |q| − 1 |, max |RᵀR − I|, | |y| − 1 |) are normalised with one
//! `warning: N of M keys normalised, largest deviation D` line and an `input` object in the
//! command's JSON; further off, a matrix of determinant −1, or anything beyond 1e-6 under
//! `--strict` (`"strict": true`) is one `error:` line, exit 2, nothing written. The expected
//! counts and deviations are computed here from the files' text, independently of the CLI.
//!
//! A fit stopped by `--max-iterations 1` prints exactly one `warning: the fit did not
//! converge: stopped by max_iterations after 1 Newton steps, gradient norm G` line per fit
//! and still exits 0 with its outputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::{json, Value};

const NOT_CONVERGED: &str =
    "warning: the fit did not converge: stopped by max_iterations after 1 Newton steps, gradient norm ";

fn eells(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eells"))
        .args(args)
        .output()
        .unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn examples(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/data")
        .join(name)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Success; returns stderr.
fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "status {:?}: {}",
        out.status,
        stderr(out)
    );
    stderr(out)
}

/// Exit 2 with one `error: AT: …` line containing `needle`.
fn refused(out: &Output, at: &str, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with(&format!("error: {at}: ")), "{at}: {err}");
    assert!(err.contains(needle), "{needle}: {err}");
}

fn json_file(p: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// The first `keys` data rows of an example file (its comment and header kept), and for each
/// row its line number and the numbers after `t`.
fn head(name: &str, keys: usize) -> (String, Vec<(usize, Vec<f64>)>) {
    let text = std::fs::read_to_string(examples(name)).unwrap();
    let lines: Vec<&str> = text.lines().take(2 + keys).collect();
    let rows = lines[2..]
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let v = l.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
            (i + 3, v)
        })
        .collect();
    (lines.join("\n") + "\n", rows)
}

/// | |q| − 1 | of four numbers.
fn unit_deviation(q: &[f64]) -> f64 {
    (q.iter().map(|a| a * a).sum::<f64>().sqrt() - 1.0).abs()
}

/// max |RᵀR − I| of nine row-major numbers.
fn orthonormal_deviation(r: &[f64]) -> f64 {
    let mut d: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let rtr: f64 = (0..3).map(|k| r[3 * k + i] * r[3 * k + j]).sum();
            d = d.max((rtr - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    d
}

/// (normalised, largest deviation, first line beyond 1e-6) of the rows.
fn expected(rows: &[(usize, Vec<f64>)], dev: fn(&[f64]) -> f64) -> (usize, f64, usize) {
    let d: Vec<f64> = rows.iter().map(|(_, v)| dev(v)).collect();
    let first = rows[d.iter().position(|&x| x > 1e-6).unwrap()].0;
    let n = d.iter().filter(|&&x| x > 1e-6).count();
    (n, d.iter().cloned().fold(0.0, f64::max), first)
}

#[test]
fn a_recordings_quaternions_are_normalised_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let (text, rows) = head("imu_quaternions.csv", 12);
    let keys = dir.path().join("keys.csv");
    std::fs::write(&keys, text).unwrap();
    let (n, largest, first) = expected(&rows, unit_deviation);
    assert!(
        n > 6 && largest > 1e-4,
        "the recording drifts: {n}, {largest}"
    );
    let (out, report) = (dir.path().join("o.csv"), dir.path().join("r.json"));
    let err = ok(&eells(&[
        "rotations",
        s(&keys),
        "--out",
        s(&out),
        "--report",
        s(&report),
    ]));
    let line = format!("warning: {n} of 12 keys normalised, largest deviation {largest:.1e}");
    assert_eq!(err.lines().next(), Some(line.as_str()), "{err}");
    assert_eq!(err.lines().filter(|l| l.contains("normalised")).count(), 1);
    let input = &json_file(&report)["input"];
    assert_eq!(input["values"], 12);
    assert_eq!(input["normalised"], n);
    assert_eq!(input["strict"], false);
    // the same numbers, summed in another order: equal to round-off
    assert!((input["largest_deviation"].as_f64().unwrap() - largest).abs() < 1e-15);
    assert!(out.exists());

    std::fs::remove_file(&out).unwrap();
    let strict = eells(&["rotations", s(&keys), "--out", s(&out), "--strict"]);
    refused(
        &strict,
        &format!("{}:{first}", keys.display()),
        "quaternion is not of unit length (|q| = ",
    );
    assert!(stderr(&strict).contains("allowed 1 ± 1e-6 with strict, 1 ± 1e-2 without"));
    assert!(!out.exists());
}

/// A real recording nobody here made (examples/data/ngimu_quaternions.csv: an x-io NGIMU, 499
/// quaternions with 7 significant digits, from scikit-kinematics): every key is off unit
/// length by more than 1e-6 (largest 1.69e-3, computed with numpy when the file was added),
/// so the default normalises all of them with one warning, the spline passes through the
/// normalised keys, and `--strict` refuses the first.
#[test]
fn a_real_imu_recording_interpolates_with_one_warning() {
    let dir = tempfile::tempdir().unwrap();
    let keys = examples("ngimu_quaternions.csv");
    let text = std::fs::read_to_string(&keys).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 499);
    // evaluate at every 7th key's time: the spline passes through the normalised keys
    let picked: Vec<&Vec<f64>> = rows.iter().step_by(7).collect();
    let at = dir.path().join("at.csv");
    let times: String = picked.iter().map(|r| format!("{}\n", r[0])).collect();
    std::fs::write(&at, format!("t\n{times}")).unwrap();
    let out = dir.path().join("o.csv");
    let err = ok(&eells(&[
        "rotations",
        s(&keys),
        "--at",
        s(&at),
        "--out",
        s(&out),
    ]));
    assert_eq!(
        err.lines().next(),
        Some("warning: 499 of 499 keys normalised, largest deviation 1.7e-3"),
        "{err}"
    );
    let written = std::fs::read_to_string(&out).unwrap();
    let mut worst = 0.0f64;
    for (line, key) in written.lines().skip(1).zip(&picked) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let n = key[1..5].iter().map(|a| a * a).sum::<f64>().sqrt();
        let dot: f64 = (0..4).map(|k| v[1 + k] * key[1 + k]).sum();
        let sign = dot.signum();
        let miss = (0..4)
            .map(|k| (v[1 + k] - sign * key[1 + k] / n).powi(2))
            .sum::<f64>()
            .sqrt();
        worst = worst.max(miss);
    }
    // interpolation to the library's tolerance, 1e-8 relative in R⁹: |ΔR|_F = 2√2 |Δq| for
    // small differences, so |Δq| ≤ 3.5e-9 (measured 1.4e-12)
    assert!(worst < 3.5e-9, "worst key miss |Δq| = {worst:e}");
    assert_eq!(written.lines().count(), picked.len() + 1);

    std::fs::remove_file(&out).unwrap();
    let strict = eells(&["rotations", s(&keys), "--out", s(&out), "--strict"]);
    refused(
        &strict,
        &format!("{}:6", keys.display()),
        "quaternion is not of unit length",
    );
    assert!(!out.exists());
}

#[test]
fn matrices_written_with_six_decimals_pass_unless_strict() {
    let dir = tempfile::tempdir().unwrap();
    let (text, rows) = head("imu_matrices.csv", 20);
    let keys = dir.path().join("keys.csv");
    std::fs::write(&keys, text).unwrap();
    let (n, largest, first) = expected(&rows, orthonormal_deviation);
    // six decimals leave about 1e-6: just beyond the strict rule
    assert!(largest > 1e-6 && largest < 3e-6, "{largest:e}");
    let out = dir.path().join("o.csv");
    let err = ok(&eells(&[
        "rotations",
        s(&keys),
        "--out",
        s(&out),
        "--method",
        "slerp",
    ]));
    assert_eq!(
        err.trim_end(),
        format!("warning: {n} of 20 keys normalised, largest deviation {largest:.1e}")
    );
    let strict = eells(&["rotations", s(&keys), "--out", s(&out), "--strict"]);
    refused(
        &strict,
        &format!("{}:{first}", keys.display()),
        "rotation matrix is not orthonormal (max |RᵀR − I| = ",
    );
}

#[test]
fn beyond_the_tolerance_and_reflections_are_errors_in_both_modes() {
    let dir = tempfile::tempdir().unwrap();
    let keys = dir.path().join("keys.csv");
    let out = dir.path().join("o.csv");
    for strict in [false, true] {
        let extra: &[&str] = if strict { &["--strict"] } else { &[] };
        let run = |csv: &str, sub: &str| {
            std::fs::write(&keys, csv).unwrap();
            eells(&[&[sub, s(&keys), "--out", s(&out)], extra].concat())
        };
        let at = |line: usize| format!("{}:{line}", keys.display());
        let o = run("t,w,x,y,z\n0,1,0,0,0\n1,1.02,0,0,0\n", "rotations");
        refused(
            &o,
            &at(3),
            "quaternion is not of unit length (|q| = 1.02, allowed 1 ± ",
        );
        let o = run(
            "t,r00,r01,r02,r10,r11,r12,r20,r21,r22\n0,1,0,0,0,1,0,0,0,1\n1,1,0,0,0,1,0,0,0,-1\n",
            "rotations",
        );
        refused(
            &o,
            &at(3),
            "rotation matrix has determinant -1: a reflection",
        );
        let o = run("t,x,y,z\n0,1,0,0\n1,0,1.03,0\n", "sphere-curve");
        refused(
            &o,
            &at(3),
            "point is not of unit length (|y| = 1.03, allowed 1 ± ",
        );
        assert!(!out.exists());
    }
    // within 1e-2 on S²: normalised by default, refused under --strict
    std::fs::write(&keys, "t,x,y,z\n0,1,0,0\n1,0,1.005,0\n2,0,0,1\n").unwrap();
    let base = [
        "sphere-curve",
        s(&keys),
        "--out",
        s(&out),
        "--method",
        "slerp",
    ];
    let err = ok(&eells(&base));
    assert_eq!(
        err.trim_end(),
        "warning: 1 of 3 keys normalised, largest deviation 5.0e-3"
    );
    refused(
        &eells(&[&base[..], &["--strict"]].concat()),
        &format!("{}:3", keys.display()),
        "allowed 1 ± 1e-6 with strict",
    );
}

/// An SO(3) problem whose data are off by `deviations` (scaled rotations about z).
fn so3_problem(deviations: &[f64], extra: Value) -> Value {
    let data: Vec<Value> = deviations
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let (c, sn) = ((0.4 * i as f64).cos(), (0.4 * i as f64).sin());
            // (1 + e) R has RᵀR − I = (2e + e²) I
            let e = (1.0 + d).sqrt() - 1.0;
            let k = 1.0 + e;
            json!({"x": [i as f64 / 4.0], "y": [k * c, -k * sn, 0, k * sn, k * c, 0, 0, 0, k]})
        })
        .collect();
    let mut p = json!({
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 21},
        "manifold": {"kind": "so3"},
        "smoothing": "interpolate",
        "data": data,
    });
    for (k, v) in extra.as_object().unwrap() {
        p[k] = v.clone();
    }
    p
}

#[test]
fn fit_normalises_the_data_and_says_so_unless_strict() {
    let dir = tempfile::tempdir().unwrap();
    let problem = dir.path().join("p.json");
    let result = dir.path().join("r.json");
    let devs = [0.0, 3e-3, 1e-7, 1.7e-3, 0.0];
    std::fs::write(&problem, so3_problem(&devs, json!({})).to_string()).unwrap();
    let err = ok(&eells(&["fit", s(&problem), "--out", s(&result)]));
    let r = json_file(&result);
    let input = &r["input"];
    assert_eq!(input["values"], 5);
    assert_eq!(input["normalised"], 2);
    assert_eq!(input["strict"], false);
    // (1 + e)² − 1 = d up to the rounding of the written numbers
    assert!((input["largest_deviation"].as_f64().unwrap() - 3e-3).abs() < 1e-12);
    let line = "2 of 5 data values normalised onto SO(3), largest deviation 3.0e-3";
    assert_eq!(
        err.lines().next(),
        Some(format!("warning: {line}").as_str())
    );
    assert_eq!(r["warnings"][0], line);

    for (extra, flag) in [
        (json!({"strict": true}), None),
        (json!({}), Some("--strict")),
    ] {
        std::fs::write(&problem, so3_problem(&devs, extra).to_string()).unwrap();
        std::fs::remove_file(&result).ok();
        let mut args = vec!["fit", s(&problem), "--out", s(&result)];
        args.extend(flag);
        refused(
            &eells(&args),
            "data[1].y",
            "is not orthonormal (max |RᵀR − I| = ",
        );
        assert!(!result.exists());
    }
    std::fs::write(
        &problem,
        so3_problem(&devs, json!({"strict": "yes"})).to_string(),
    )
    .unwrap();
    refused(
        &eells(&["fit", s(&problem)]),
        "strict",
        "expected true or false, got the string \"yes\"",
    );
    // beyond 1e-2: the error names the tolerance and strict
    std::fs::write(&problem, so3_problem(&[0.0, 0.05], json!({})).to_string()).unwrap();
    refused(
        &eells(&["fit", s(&problem)]),
        "data[1].y",
        "allowed 1e-2, or 1e-6 with strict)",
    );
}

#[test]
fn map_surface_says_how_far_it_snapped_the_markers() {
    let dir = tempfile::tempdir().unwrap();
    let markers = dir.path().join("m.csv");
    let r = 1.004;
    std::fs::write(
        &markers,
        format!("u,v,x,y,z\n0.2,0.2,1,0,0\n0.8,0.2,0,{r},0\n0.2,0.8,0,0,1\n0.8,0.8,0,0.6,0.8\n"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let base = [
        "map-surface",
        "--mesh",
        "sphere",
        "--markers",
        s(&markers),
        "--grid",
        "9",
    ];
    let base = [&base[..], &["--size", "64", "--quiet", "--out", s(&out)]].concat();
    let err = ok(&eells(&base));
    assert_eq!(
        err.trim_end(),
        "warning: 1 of 4 markers snapped onto the surface, largest deviation 4.0e-3"
    );
    let input = &json_file(&out.join("report.json"))["input"];
    assert_eq!(
        (input["values"].clone(), input["normalised"].clone()),
        (json!(4), json!(1))
    );
    assert!((input["largest_deviation"].as_f64().unwrap() - 4e-3).abs() < 1e-15);
    std::fs::remove_dir_all(&out).unwrap();
    refused(
        &eells(&[&base[..], &["--strict"]].concat()),
        &format!("{}:3", markers.display()),
        "the target is 4.000e-3 off the surface",
    );
    assert!(!out.exists());
}

/// Exactly `fits` non-convergence lines on stderr, the first unprefixed.
fn not_converged(err: &str, fits: usize) {
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("did not converge"))
        .collect();
    assert_eq!(lines.len(), fits, "{err}");
    assert!(lines[0].starts_with(NOT_CONVERGED), "{err}");
    let g: f64 = lines[0][NOT_CONVERGED.len()..].parse().unwrap();
    assert!(g.is_finite() && g > 0.0, "{err}");
    assert!(err.lines().all(|l| l.starts_with("warning: ")), "{err}");
}

const ONE: [&str; 4] = ["--max-iterations", "1", "--tolerance", "1e-14"];

#[test]
fn every_fitting_command_warns_when_it_did_not_converge() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);

    let problem = p("p.json");
    std::fs::write(&problem, so3_problem(&[0.0; 5], json!({})).to_string()).unwrap();
    let err = ok(&eells(
        &[&["fit", s(&problem), "--out", s(&p("r.json"))], &ONE[..]].concat(),
    ));
    not_converged(&err, 1);
    let r = json_file(&p("r.json"));
    assert_eq!(
        (r["converged"].clone(), r["stop"].clone()),
        (json!(false), json!("max_iterations"))
    );

    for (cmd, keys) in [
        ("rotations", "keys_open.csv"),
        ("sphere-curve", "sphere_points.csv"),
    ] {
        let out = p(&format!("{cmd}.csv"));
        let keys = examples(keys);
        not_converged(
            &ok(&eells(
                &[&[cmd, s(&keys), "--out", s(&out)], &ONE[..]].concat(),
            )),
            1,
        );
        assert!(out.exists(), "{cmd}");
    }

    let markers = examples("sphere_markers.csv");
    let out = p("map");
    let args = [
        "map-surface",
        "--mesh",
        "sphere",
        "--markers",
        s(&markers),
        "--grid",
        "9",
    ];
    let args = [
        &args[..],
        &["--size", "64", "-q", "--out", s(&out)],
        &ONE[..],
    ]
    .concat();
    not_converged(&ok(&eells(&args)), 1);
    assert!(out.join("report.json").exists());

    let img = image::GrayImage::from_fn(12, 10, |x, _| image::Luma([if x < 6 { 60 } else { 200 }]));
    let gray = p("gray.png");
    img.save(&gray).unwrap();
    let hints = p("hints.csv");
    std::fs::write(&hints, "x,y,hue\n1,1,350\n10,8,120\n3,8,30\n").unwrap();
    let png = p("colour.png");
    let args = ["colorize", s(&gray), s(&hints), "--out", s(&png), "--quiet"];
    // two fits: the hue, then the saturation (its line after its name)
    let err = ok(&eells(&[&args[..], &ONE[..]].concat()));
    not_converged(&err, 2);
    assert!(
        err.lines()
            .any(|l| l.starts_with("warning: saturation spline: the fit did not converge")),
        "{err}"
    );
    assert!(png.exists());

    let rgb = image::RgbImage::from_fn(14, 11, |x, y| {
        image::Rgb([(18 * x) as u8, (20 * y) as u8, ((x * y) % 255) as u8])
    });
    let input = p("in.png");
    rgb.save(&input).unwrap();
    let container = p("in.eells");
    ok(&eells(&[
        "compress",
        s(&input),
        "--keep",
        "0.2",
        "--out",
        s(&container),
        "--quiet",
    ]));
    let decoded = p("out.png");
    let args = ["decompress", s(&container), "--out", s(&decoded), "--quiet"];
    not_converged(&ok(&eells(&[&args[..], &ONE[..]].concat())), 1);
    assert!(decoded.exists());
    // the comparison fits each of the six methods: one line each, after its name
    let args = [
        "compress",
        s(&input),
        "--keep",
        "0.2",
        "--report",
        "--quiet",
    ];
    let err = ok(&eells(&[&args[..], &ONE[..]].concat()));
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("did not converge"))
        .collect();
    assert_eq!(lines.len(), 6, "{err}");
    let methods = [
        "real",
        "cossin",
        "s1",
        "s1-edges",
        "s1-chroma",
        "chroma-vector",
    ];
    for (line, m) in lines.iter().zip(methods) {
        let prefix = format!("warning: {m}: the fit did not converge: stopped by max_iterations");
        assert!(line.starts_with(&prefix), "{err}");
    }

    let out = p("ik");
    let err = ok(&eells(&[&["ik", "--out", s(&out)], &ONE[..]].concat()));
    assert!(
        err.lines().next().unwrap().starts_with(NOT_CONVERGED),
        "{err}"
    );
    assert!(out.join("report.json").exists());
}
