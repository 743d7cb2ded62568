//! `eells fit` on a box: a direction field into S² through scattered data, its values and
//! first derivatives against the closed form of the geodesic the data lie on.

use serde_json::{json, Value};
use std::process::Command;

/// The field ψ(x) = (cos θ, sin θ, 0) with θ = 1.2 x₀ − 0.3: a geodesic of S² in x₀, constant
/// in x₁ and x₂, whose Eells energy is zero, so the interpolating spline is this field.
fn field(x: &[f64]) -> ([f64; 3], [f64; 3]) {
    let (a, t) = (1.2, 1.2 * x[0] - 0.3);
    ([t.cos(), t.sin(), 0.0], [-a * t.sin(), a * t.cos(), 0.0])
}

#[test]
fn fit_direction_field_in_a_box() {
    // five data in general position fix the affine angle θ(x) (four would do)
    let sites = [
        [0.1, 0.1, 0.1],
        [0.9, 0.2, 0.3],
        [0.2, 0.8, 0.4],
        [0.3, 0.3, 0.9],
        [0.7, 0.6, 0.5],
    ];
    let data: Vec<Value> = sites
        .iter()
        .map(|x| json!({"x": x, "y": field(x).0}))
        .collect();
    let eval = [[0.35, 0.5, 0.5], [0.75, 0.1, 0.9], [0.05, 0.95, 0.3]];
    let problem = json!({
        "domain": {"kind": "cuboid", "lo": [0, 0, 0], "hi": [1, 1, 1], "points": [11, 4, 4]},
        "manifold": {"kind": "sphere", "dim": 2},
        "smoothing": "interpolate",
        "data": data,
        "eval": eval,
        "derivatives": 1,
    });
    let dir = tempfile::tempdir().unwrap();
    let (file, out) = (dir.path().join("p.json"), dir.path().join("r.json"));
    std::fs::write(&file, problem.to_string()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_eells"))
        .args(["fit", "--quiet", "--out"])
        .arg(&out)
        .arg(&file)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let num = |v: &Value| v.as_f64().unwrap();
    for (i, x) in eval.iter().enumerate() {
        let (value, d0) = field(x);
        let first = &r["derivatives"]["first"][i];
        for c in 0..3 {
            // the discrete spline on h = 0.1 along x₀ (aθ·h = 0.12 rad) and its cubic
            // evaluator: measured 4e-5 in the values, 3e-4 in the derivative near x₀ = 0
            assert!((num(&r["eval"][i][c]) - value[c]).abs() < 1e-4, "{r}");
            assert!((num(&first[0][c]) - d0[c]).abs() < 2e-3, "{r}");
            // nothing varies across x₁ and x₂: zero up to rounding
            assert!(num(&first[1][c]).abs() < 1e-12 && num(&first[2][c]).abs() < 1e-12);
        }
    }
}
