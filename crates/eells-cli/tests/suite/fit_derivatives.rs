//! `eells fit` with `"derivatives"` / `--derivatives`: the partial derivatives at the `eval`
//! points, against the closed form of a natural cubic spline on R¹.

use serde_json::{json, Value};
use std::process::Command;

fn fit(problem: &Value, extra: &[&str]) -> (Option<i32>, Value, String) {
    let dir = tempfile::tempdir().unwrap();
    let (file, out) = (dir.path().join("p.json"), dir.path().join("r.json"));
    std::fs::write(&file, problem.to_string()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_eells"))
        .arg("fit")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    let result = std::fs::read_to_string(&out)
        .map(|t| serde_json::from_str(&t).unwrap())
        .unwrap_or(Value::Null);
    (
        o.status.code(),
        result,
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Data (0, 0), (1, 1), (2, 0): the natural cubic spline is S(x) = 1.5x − 0.5x³ on [0, 1],
/// symmetric about x = 1 (S'(1) = 0, S''(0) = 0), so S' = 1.5 − 1.5x², S'' = −3x there, and
/// beyond the ends the line of the end slope (S'' = 0).
fn problem(points: usize, derivatives: Option<usize>) -> Value {
    let mut p = json!({
        "domain": {"kind": "interval", "lo": -0.5, "hi": 2.5, "points": points},
        "manifold": {"kind": "euclidean", "dim": 1},
        "smoothing": "interpolate",
        "data": [{"x": 0.0, "y": [0.0]}, {"x": 1.0, "y": [1.0]}, {"x": 2.0, "y": [0.0]}],
        "eval": [0.25, 0.6, 1.4, 2.2, -0.3],
    });
    if let Some(d) = derivatives {
        p["derivatives"] = json!(d);
    }
    p
}

fn closed_form(x: f64) -> (f64, f64) {
    let s = if x > 1.0 { 2.0 - x } else { x };
    let sign = if x > 1.0 { -1.0 } else { 1.0 };
    if s < 0.0 {
        // beyond an end: the end slope S'(0) = 1.5 (mirrored on the right), no curvature
        (sign * 1.5, 0.0)
    } else {
        (sign * (1.5 - 1.5 * s * s), -3.0 * s)
    }
}

fn errors(r: &Value) -> (f64, f64) {
    let d = &r["derivatives"];
    let (mut e1, mut e2) = (0.0f64, 0.0f64);
    for (i, x) in [0.25, 0.6, 1.4, 2.2, -0.3].iter().enumerate() {
        let (d1, d2) = closed_form(*x);
        e1 = e1.max((d["first"][i][0][0].as_f64().unwrap() - d1).abs());
        e2 = e2.max((d["second"][i][0][0].as_f64().unwrap() - d2).abs());
    }
    (e1, e2)
}

#[test]
fn derivatives_converge_to_the_natural_cubic_spline() {
    let (code, coarse, err) = fit(&problem(61, Some(2)), &[]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(coarse["derivatives"]["order"], 2);
    assert_eq!(coarse["derivatives"]["pairs"], json!([[0, 0]]));
    let (_, fine, _) = fit(&problem(241, Some(2)), &[]);
    let (c1, c2) = errors(&coarse);
    let (f1, f2) = errors(&fine);
    // the discrete spline converges at O(h²) to the continuous one: four times the nodes,
    // about 16 times smaller errors (at least 8: allow for the kink of S'' at x = 1 between
    // nodes); on the fine grid (h = 0.0125) they are below 1e-3
    assert!(f1 < 1e-3 && f2 < 1e-2, "fine: {f1} {f2}");
    assert!(
        f1 < c1 / 8.0 && f2 < c2 / 4.0,
        "coarse {c1} {c2}, fine {f1} {f2}"
    );
}

#[test]
fn the_flag_overrides_the_file_and_bad_orders_are_refused() {
    let (code, r, _) = fit(&problem(61, Some(2)), &["--derivatives", "1"]);
    assert_eq!(code, Some(0));
    assert_eq!(r["derivatives"]["order"], 1);
    assert_eq!(r["derivatives"]["second"], json!([]));
    assert_eq!(r["derivatives"]["first"].as_array().unwrap().len(), 5);
    let (_, r, _) = fit(&problem(61, None), &[]);
    assert!(r.get("derivatives").is_none(), "none unless asked for");
    let (_, r, _) = fit(&problem(61, None), &["--derivatives", "0"]);
    assert!(r.get("derivatives").is_none());
    let (code, r, err) = fit(&problem(61, Some(3)), &[]);
    assert_eq!(code, Some(2));
    assert_eq!(r, Value::Null);
    assert!(
        err.starts_with("error: derivatives: must be 0, 1 or 2, got 3"),
        "{err}"
    );
    let (code, _, err) = fit(&problem(61, None), &["--derivatives", "5"]);
    assert_eq!(code, Some(2));
    assert!(
        err.starts_with("error: --derivatives: invalid value"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1);
}
