//! `eells colorize`, `eells compress` and `eells decompress` as a user runs them.

use crate::{eells, ok};
use std::path::{Path, PathBuf};
use std::process::Output;

fn flower() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/flower_133x100.png")
}

/// Exit status 2 and exactly one `error:` line, returned.
fn fails(out: &Output) -> String {
    assert_eq!(
        out.status.code(),
        Some(2),
        "stdout {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// The comparison on the 133×100 flower. This crop's petals are orange (H ≈ 0.07), away from
/// the wrap at 0, so R is not far behind here (the paper's flower, 0.144 → 0.042, is not this
/// image); what the test pins is that the edge metric helps the S¹ spline, and the sizes.
#[test]
fn report_on_flower_edge_metric_helps() {
    let out = eells()
        .args(["compress", "--report", "--keep", "0.025", "--seed", "1"])
        .arg(flower())
        .output()
        .unwrap();
    let report: serde_json::Value = serde_json::from_str(&ok(&out)).unwrap();
    let rmse = |m: &str| {
        report["methods"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["method"] == m)
            .unwrap()["rmse"]
            .as_f64()
            .unwrap()
    };
    eprintln!("{report}");
    assert!(rmse("s1-edges") < 0.9 * rmse("s1"), "{report}");
    for m in [
        "real",
        "cossin",
        "s1",
        "s1-edges",
        "s1-chroma",
        "chroma-vector",
    ] {
        assert!(rmse(m) < 0.05, "{m}: {report}");
    }
    // the chroma vector is `decompress`'s default because it wins the table (docs/colour.md):
    // here 0.0329 against 0.0348 (cossin) and 0.0379 (s1-edges); a 3 % margin is far above
    // the run-to-run spread (the fits are deterministic) and below the measured 5 %
    let best_other = ["real", "cossin", "s1", "s1-edges", "s1-chroma"]
        .map(rmse)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert!(rmse("chroma-vector") < 0.97 * best_other, "{report}");
    // the smallest JPEG as good as the default method: quality and bytes, and its RMSE
    let j = &report["bytes"]["jpeg_matching"];
    assert_eq!(j["target_rmse"].as_f64().unwrap(), rmse("chroma-vector"));
    assert!(j["rmse"].as_f64().unwrap() <= rmse("chroma-vector"), "{j}");
    let q = j["quality"].as_u64().unwrap();
    assert!((1..=100).contains(&q), "{j}");
    assert!(j["bytes"].as_u64().unwrap() < report["bytes"]["container"].as_u64().unwrap());
    assert_eq!(report["rmse_true_hue"], 0.0);
    assert!(report["bytes"]["container"].as_u64().unwrap() > 0);
    assert_eq!(report["samples"], 333);
    // log-map differences (the default): the S¹ fits converge in a few Newton steps (measured
    // 4 and 5; with the embedded stencils 29 and 77, other photos at the 100-step cap)
    assert_eq!(report["differences"], "log-map");
    for r in report["methods"].as_array().unwrap() {
        assert_eq!(r["stop"], "tolerance", "{r}");
        assert!(r["iterations"].as_u64().unwrap() <= 8, "{r}");
    }
}

/// `--differences embedded` still gives the paper's discretisation, and `decompress` and
/// `colorize` take the flag.
#[test]
fn differences_flag_selects_the_stencils() {
    let out = eells()
        .args([
            "compress",
            "--report",
            "--differences",
            "embedded",
            "--quiet",
        ])
        .arg(flower())
        .output()
        .unwrap();
    let report: serde_json::Value = serde_json::from_str(&ok(&out)).unwrap();
    assert_eq!(report["differences"], "embedded");
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let file = dir.join("f.eells");
    ok(&eells()
        .args(["compress", "--out"])
        .arg(&file)
        .arg(flower())
        .output()
        .unwrap());
    for d in ["log-map", "embedded"] {
        let out = eells()
            .args([
                "decompress",
                "--method",
                "s1",
                "--quiet",
                "--differences",
                d,
                "--out",
            ])
            .arg(dir.join(format!("{d}.png")))
            .arg(&file)
            .output()
            .unwrap();
        assert!(ok(&out).contains("converged"), "{d}");
    }
    let err = fails(
        &eells()
            .args(["decompress", "--differences", "chord", "--out"])
            .arg(dir.join("x.png"))
            .arg(&file)
            .output()
            .unwrap(),
    );
    assert!(err.contains("chord"), "{err}");
}

#[test]
fn compress_decompress_round_trip_and_corruption() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f.eells");
    ok(&eells()
        .arg("compress")
        .arg(flower())
        .arg("--out")
        .arg(&file)
        .output()
        .unwrap());
    let png = dir.path().join("f.png");
    ok(&eells()
        .arg("decompress")
        .arg(&file)
        .arg("--out")
        .arg(&png)
        .args(["--method", "s1"])
        .output()
        .unwrap());
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (133, 100));

    let bytes = std::fs::read(&file).unwrap();
    let bad = dir.path().join("bad.eells");
    let out_png = dir.path().join("bad.png");
    let decompress = |content: &[u8]| {
        std::fs::write(&bad, content).unwrap();
        eells()
            .arg("decompress")
            .arg(&bad)
            .arg("--out")
            .arg(&out_png)
            .output()
            .unwrap()
    };
    let e = fails(&decompress(&bytes[..bytes.len() / 2]));
    assert!(e.contains("bad.eells: truncated"), "{e}");
    let mut flipped = bytes.clone();
    flipped[200] ^= 0x10;
    let e = fails(&decompress(&flipped));
    assert!(e.contains("corrupt S/V section"), "{e}");
    let e = fails(&decompress(b"hello"));
    assert!(e.contains("magic"), "{e}");
    assert!(!out_png.exists(), "no partial output");
}

/// `decompress` without `--method` is `--method chroma-vector`, byte for byte, and every
/// method name parses.
#[test]
fn decompress_default_is_the_chroma_vector() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f.eells");
    ok(&eells()
        .arg("compress")
        .arg(flower())
        .arg("--out")
        .arg(&file)
        .output()
        .unwrap());
    let decompress = |name: &str, method: &[&str]| {
        let png = dir.path().join(format!("{name}.png"));
        ok(&eells()
            .arg("decompress")
            .arg(&file)
            .args(["--quiet", "--out"])
            .arg(&png)
            .args(method)
            .output()
            .unwrap());
        std::fs::read(&png).unwrap()
    };
    let default = decompress("default", &[]);
    for m in [
        "real",
        "cossin",
        "s1",
        "s1-edges",
        "s1-chroma",
        "chroma-vector",
    ] {
        let out = decompress(m, &["--method", m]);
        assert_eq!(out == default, m == "chroma-vector", "{m}");
    }
    let e = fails(
        &eells()
            .arg("decompress")
            .arg(&file)
            .args(["--method", "chroma", "--out"])
            .arg(dir.path().join("x.png"))
            .output()
            .unwrap(),
    );
    assert!(e.contains("--method") && e.contains("\"chroma\""), "{e}");
}

/// HSV of pixel (x, y) of an RGB image, H in turns.
fn hsv_at(img: &image::RgbImage, x: u32, y: u32) -> (f64, f64, f64) {
    let [r, g, b] = img.get_pixel(x, y).0.map(|c| c as f64 / 255.0);
    let max = r.max(g).max(b);
    let d = max - r.min(g).min(b);
    let h = if d == 0.0 {
        0.0
    } else if max == r {
        ((g - b) / d).rem_euclid(6.0) / 6.0
    } else if max == g {
        ((b - r) / d + 2.0) / 6.0
    } else {
        ((r - g) / d + 4.0) / 6.0
    };
    (h, if max > 0.0 { d / max } else { 0.0 }, max)
}

/// A white hint keeps its region white: the saturation spline is 0 there and the hue is red
/// where the red hint is; the output's luma is the grey input (`--value luma`); and
/// `--saturation one` is the paper's S = 1, which turns the white region red.
#[test]
fn colorize_keeps_a_white_hint_white() {
    let dir = tempfile::tempdir().unwrap();
    let gray = dir.path().join("g.png");
    // a dark left half and a light right half: the edge between them
    let img =
        image::GrayImage::from_fn(32, 20, |x, _| image::Luma([if x < 16 { 70 } else { 200 }]));
    img.save(&gray).unwrap();
    let hints = dir.path().join("h.png");
    let hint = image::RgbaImage::from_fn(32, 20, |x, y| match (x, y) {
        (3..=6, 8..=11) => image::Rgba([200, 20, 20, 255]),
        (24..=27, 8..=11) => image::Rgba([250, 250, 250, 255]),
        _ => image::Rgba([0, 0, 0, 0]),
    });
    hint.save(&hints).unwrap();
    let out = dir.path().join("o.png");
    let colorize = |extra: &[&str]| {
        ok(&eells()
            .arg("colorize")
            .arg(&gray)
            .arg(&hints)
            .arg("--out")
            .arg(&out)
            .args(["--quiet"])
            .args(extra)
            .output()
            .unwrap());
        image::open(&out).unwrap().to_rgb8()
    };
    let rgb = colorize(&[]);
    let (h, s, _) = hsv_at(&rgb, 5, 10);
    // red hint S = 0.9: the spline passes within 0.1 of it (C = 100 does not interpolate)
    assert!(
        s > 0.8 && !(0.02..=0.98).contains(&h),
        "red stays red: h {h} s {s}"
    );
    for (x, y) in [(25, 9), (30, 2), (20, 18)] {
        let (_, s, _) = hsv_at(&rgb, x, y);
        // 8-bit rounding of a grey gives S ≤ 1/200; the spline's S there is ~0 (the white
        // hint's S = 0 across the light half, the edge holding the red back)
        assert!(s < 0.05, "white stays white at ({x}, {y}): s {s}");
    }
    for (x, y) in [(5, 10), (25, 9), (10, 2)] {
        let [r, g, b] = rgb.get_pixel(x, y).0.map(|c| c as f64);
        let luma = 0.2126 * r + 0.7152 * g + 0.0722 * b;
        let want = img.get_pixel(x, y).0[0] as f64;
        // 8-bit rounding of each channel: at most 0.5 in luma
        assert!(
            (luma - want).abs() <= 0.6,
            "luma {luma} vs {want} at ({x}, {y})"
        );
    }
    let one = colorize(&["--saturation", "one"]);
    let (_, s, _) = hsv_at(&one, 25, 9);
    assert!(s > 0.99, "S = 1 everywhere: {s}");
}

#[test]
fn colorize_csv_hints_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    let gray = dir.path().join("g.png");
    let img =
        image::GrayImage::from_fn(24, 16, |x, _| image::Luma([if x < 12 { 40 } else { 220 }]));
    img.save(&gray).unwrap();
    let hints = dir.path().join("h.csv");
    std::fs::write(&hints, "x,y,hue\n3,8,0\n20,8,240\n").unwrap();
    let out = dir.path().join("o.png");
    ok(&eells()
        .arg("colorize")
        .arg(&gray)
        .arg(&hints)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap());
    let rgb = image::open(&out).unwrap().to_rgb8();
    let left = rgb.get_pixel(2, 2).0;
    let right = rgb.get_pixel(22, 2).0;
    assert!(left[0] > left[2], "left is reddish: {left:?}");
    assert!(right[2] > right[0], "right is bluish: {right:?}");

    std::fs::write(&hints, "1,2,30\n99,2,30\n").unwrap();
    let e = fails(
        &eells()
            .arg("colorize")
            .arg(&gray)
            .arg(&hints)
            .arg("--out")
            .arg(dir.path().join("x.png"))
            .output()
            .unwrap(),
    );
    assert!(e.contains("h.csv:2: pixel (99, 2) is outside"), "{e}");
    assert!(!dir.path().join("x.png").exists());
    // a fourth field is the saturation: 0 is a white (grey) hint
    std::fs::write(&hints, "3,8,0,1\n20,8,240,0\n").unwrap();
    ok(&eells()
        .arg("colorize")
        .arg(&gray)
        .arg(&hints)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap());
    let rgb = image::open(&out).unwrap().to_rgb8();
    let (_, s, _) = hsv_at(&rgb, 20, 8);
    assert!(s < 0.05, "the S = 0 hint is grey: {s}");
    for (text, message) in [
        ("3,8,0,1.5\n", "h.csv:1: saturation 1.5 is outside [0, 1]"),
        (
            "3,8,0,1,2\n",
            "h.csv:1: expected 3 or 4 fields x,y,hue[,saturation], got 5",
        ),
    ] {
        std::fs::write(&hints, text).unwrap();
        let e = fails(
            &eells()
                .arg("colorize")
                .arg(&gray)
                .arg(&hints)
                .arg("--out")
                .arg(dir.path().join("x.png"))
                .output()
                .unwrap(),
        );
        assert!(e.contains(message), "{e}");
    }
}

/// `--smoothing` and `--weight` on the hue commands: the default stays the raw C = 100, both
/// at once or a bad smoothing is one error line and no output, a smoothing is reported.
#[test]
fn smoothing_and_weight_flags() {
    let dir = tempfile::tempdir().unwrap();
    let gray = dir.path().join("g.png");
    let img =
        image::GrayImage::from_fn(24, 16, |x, _| image::Luma([if x < 12 { 40 } else { 220 }]));
    img.save(&gray).unwrap();
    let hints = dir.path().join("h.csv");
    std::fs::write(&hints, "x,y,hue\n3,8,0\n20,8,240\n5,3,20\n").unwrap();
    let out = dir.path().join("o.png");
    let colorize = |extra: &[&str]| {
        eells()
            .arg("colorize")
            .arg(&gray)
            .arg(&hints)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    for (extra, message) in [
        (
            &["--weight", "100", "--smoothing", "auto"][..],
            "error: smoothing: give either a weight C or a smoothing, not both\n",
        ),
        (
            &["--smoothing", "much"][..],
            "error: smoothing: must be \"interpolate\", \"auto\" or a positive number λ, got \"much\"\n",
        ),
    ] {
        assert_eq!(fails(&colorize(extra)), message);
        assert!(!out.exists());
    }
    // the default is the former one: the same picture as --weight 100
    ok(&colorize(&[]));
    let default = std::fs::read(&out).unwrap();
    ok(&colorize(&["--weight", "100"]));
    assert_eq!(std::fs::read(&out).unwrap(), default);
    let o = colorize(&["--smoothing", "interpolate"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stderr)
        .lines()
        .all(|l| l.starts_with("warning: ")));

    // compress --report: the weighting asked for and each fit's smoothing and warnings
    let report = |extra: &[&str]| -> serde_json::Value {
        let o = eells()
            .args(["compress", "--report", "--keep", "0.05", "--quiet"])
            .args(extra)
            .arg(&gray)
            .output()
            .unwrap();
        serde_json::from_str(&ok(&o)).unwrap()
    };
    let r = report(&[]);
    assert_eq!(r["weight"], 100.0);
    assert_eq!(r["smoothing"], serde_json::Value::Null);
    for m in r["methods"].as_array().unwrap() {
        assert_eq!(m["smoothing"]["weight"], 100.0, "{m}");
        assert_eq!(m["smoothing"]["requested"], serde_json::Value::Null);
        assert!(m["warnings"].is_array());
    }
    let r = report(&["--smoothing", "1e-3"]);
    assert_eq!(r["weight"], serde_json::Value::Null);
    assert_eq!(r["smoothing"], 1e-3);
    for m in r["methods"].as_array().unwrap() {
        assert_eq!(m["smoothing"]["requested"], 1e-3, "{m}");
    }
}
