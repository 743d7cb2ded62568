//! Every solving command takes `--max-iterations N` and `--tolerance T`, and says which stop
//! applied: `eells fit` in RESULT.json (`stop`, tested in cli.rs), `rotations` /
//! `sphere-curve` in `--report` (`solver.stop`), `ik` in report.json (`posture_model.stop`),
//! `compress --report` per method (`methods[].stop`), `colorize` and `decompress` on standard
//! output (`hue spline: K Newton iterations, stop: S (converged|not converged)`).
//!
//! One Newton iteration from the projected free solution cannot meet a tolerance of 1e-14 on
//! curved data (the first step changes values by far more), so `--max-iterations 1` must end
//! with `max_iterations`; the defaults must end with `tolerance`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::ok;
use serde_json::Value;

fn eells(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eells"))
        .args(args)
        .output()
        .unwrap()
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn examples(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/data")
        .join(name)
}

/// `--tolerance` must be positive: one error line naming the flag, status 2.
fn bad_tolerance_refused(args: &[&str]) {
    for t in ["0", "-0.001", "nan"] {
        let mut a = args.to_vec();
        a.extend(["--tolerance", t]);
        let out = eells(&a);
        assert_eq!(out.status.code(), Some(2), "{a:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!(
                "error: --tolerance: invalid value {t:?}: must be a positive finite number"
            )),
            "{err}"
        );
    }
}

#[test]
fn rotations_and_sphere_curve_report_the_stop() {
    let dir = tempfile::tempdir().unwrap();
    let (out, report) = (dir.path().join("o.csv"), dir.path().join("r.json"));
    for (cmd, keys) in [
        ("rotations", "keys_open.csv"),
        ("sphere-curve", "sphere_points.csv"),
    ] {
        let keys = examples(keys);
        let base = [cmd, s(&keys), "--out", s(&out), "--report", s(&report)];
        ok(&eells(&base));
        let r = json(&report);
        assert_eq!(r["solver"]["stop"], "tolerance", "{cmd}: {r}");
        assert_eq!(r["solver"]["converged"], true);
        assert_eq!(r["solver"]["max_iterations"], 100);

        let mut a = base.to_vec();
        a.extend(["--max-iterations", "1", "--tolerance", "1e-14"]);
        ok(&eells(&a));
        let r = json(&report);
        assert_eq!(r["solver"]["stop"], "max_iterations", "{cmd}: {r}");
        assert_eq!(r["solver"]["converged"], false);
        assert_eq!(r["solver"]["iterations"], 1);
        assert_eq!(r["solver"]["max_iterations"], 1);
        assert_eq!(r["solver"]["tolerance"], 1e-14);
        bad_tolerance_refused(&base);
    }
}

/// A 12 × 10 grey image: left half dark, right half light, and two hints of other hues.
fn small_image(dir: &Path) -> (PathBuf, PathBuf) {
    let img = image::GrayImage::from_fn(12, 10, |x, _| image::Luma([if x < 6 { 60 } else { 200 }]));
    let gray = dir.join("gray.png");
    img.save(&gray).unwrap();
    let hints = dir.join("hints.csv");
    std::fs::write(&hints, "x,y,hue\n1,1,350\n10,8,120\n3,8,30\n").unwrap();
    (gray, hints)
}

#[test]
fn colorize_prints_the_stop_and_takes_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let (gray, hints) = small_image(dir.path());
    let png = dir.path().join("out.png");
    let base = ["colorize", s(&gray), s(&hints), "--out", s(&png), "--quiet"];
    let line = ok(&eells(&base));
    assert!(line.starts_with("hue spline: "), "{line}");
    assert!(line.contains("stop: tolerance (converged)"), "{line}");
    let mut a = base.to_vec();
    a.extend(["--max-iterations", "1", "--tolerance", "1e-14"]);
    let lines = ok(&eells(&a));
    let lines: Vec<&str> = lines.lines().collect();
    assert_eq!(
        lines,
        [
            "hue spline: 1 Newton iteration, stop: max_iterations (not converged)",
            "saturation spline: 1 Newton iteration, stop: max_iterations (not converged)"
        ]
    );
    assert!(png.exists());
    bad_tolerance_refused(&base);
}

#[test]
fn compress_report_and_decompress_say_which_stop_applied() {
    let dir = tempfile::tempdir().unwrap();
    let img = image::RgbImage::from_fn(14, 11, |x, y| {
        image::Rgb([(18 * x) as u8, (20 * y) as u8, ((x * y) % 255) as u8])
    });
    let input = dir.path().join("in.png");
    img.save(&input).unwrap();
    let container = dir.path().join("in.eells");
    let args = [
        "compress",
        s(&input),
        "--keep",
        "0.2",
        "--out",
        s(&container),
    ];
    ok(&eells(&[&args[..], &["--quiet"]].concat()));

    let report = ok(&eells(&[
        "compress",
        s(&input),
        "--keep",
        "0.2",
        "--report",
        "--quiet",
        "--max-iterations",
        "1",
        "--tolerance",
        "1e-14",
    ]));
    let r: Value = serde_json::from_str(&report).unwrap();
    let method = |m: &str| {
        r["methods"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["method"] == m)
            .unwrap()
            .clone()
    };
    for m in ["s1", "s1-edges"] {
        assert_eq!(method(m)["stop"], "max_iterations", "{m}: {r}");
        assert_eq!(method(m)["converged"], false);
    }

    let png = dir.path().join("out.png");
    let base = ["decompress", s(&container), "--out", s(&png), "--quiet"];
    let line = ok(&eells(&base));
    assert!(line.contains("stop: tolerance (converged)"), "{line}");
    let line = ok(&eells(
        &[
            &base[..],
            &["--max-iterations", "1", "--tolerance", "1e-14"],
        ]
        .concat(),
    ));
    assert!(
        line.contains("stop: max_iterations (not converged)"),
        "{line}"
    );
    bad_tolerance_refused(&base);
}

#[test]
fn ik_reports_the_stop_of_the_posture_spline() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    ok(&eells(&[
        "ik",
        "--out",
        s(&out),
        "--max-iterations",
        "1",
        "--tolerance",
        "1e-14",
    ]));
    let r = json(&out.join("report.json"));
    let m = &r["posture_model"];
    assert_eq!(m["stop"], "max_iterations", "{m}");
    assert_eq!(m["converged"], false);
    assert_eq!(m["solver_iterations"], 1);
    assert_eq!(m["max_iterations"], 1);
    bad_tolerance_refused(&["ik", "--out", s(&out)]);
}
