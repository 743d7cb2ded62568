//! `eells fit` and how closely the spline follows its data: PROBLEM.json's `smoothing`,
//! `weight` and per-sample `w`, `--smoothing`, a grid chosen from the data, and what
//! RESULT.json and stderr report about them.

use serde_json::{json, Value};

use crate::cli::{cli_line, fails_with, sphere_problem, stdout_json, Case, S};

/// Fifteen directions along a wavy path on S² (no exact curve through them): enough data for
/// GCV to choose a λ inside its range.
fn noisy_problem() -> Value {
    let data: Vec<Value> = (0..15)
        .map(|i| {
            let t = (i as f64 + 0.5) / 15.0;
            let a = 2.0 * t + 0.08 * (37.0 * t).sin();
            let z = 0.3 * (3.0 * t).sin() + 0.05 * (53.0 * t).cos();
            let y = [a.cos(), a.sin(), z];
            let n = y.iter().map(|v| v * v).sum::<f64>().sqrt();
            json!({"x": t, "y": [y[0] / n, y[1] / n, y[2] / n]})
        })
        .collect();
    json!({
        "domain": {"kind": "interval", "lo": 0.0, "hi": 1.0, "points": 61},
        "manifold": {"kind": "sphere", "dim": 2},
        "data": data,
        "eval": [0.0, 0.3, 0.55, 1.0]
    })
}

/// `sphere_problem` with `smoothing` in place of its weight.
fn with_smoothing(smoothing: Value) -> Value {
    let mut p = sphere_problem();
    p.as_object_mut().unwrap().remove("weight");
    p["smoothing"] = smoothing;
    p
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .flat_map(|row| row.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
        .collect()
}

/// The largest difference of two results' `eval`, relative to max(1, |value|).
fn eval_difference(a: &Value, b: &Value) -> f64 {
    let (a, b) = (numbers(&a["eval"]), numbers(&b["eval"]));
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs() / x.abs().max(1.0))
        .fold(0.0, f64::max)
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8(out.stderr.clone()).unwrap()
}

// ---------------------------------------------------------------------------------------------
// The forms of the smoothing.

#[test]
fn smoothing_forms_are_accepted() {
    for (smoothing, requested) in [
        (json!("interpolate"), json!("interpolate")),
        (json!("auto"), json!("auto")),
        (json!(1e-3), json!(1e-3)),
        (json!(" 1e-3 "), json!(1e-3)),
        (json!(2), json!(2.0)),
    ] {
        let r = stdout_json(&Case::json(&with_smoothing(smoothing.clone())).fit(&[]));
        let s = &r["smoothing"];
        assert_eq!(s["requested"], requested, "{smoothing}: {s}");
        assert!(s["lambda"].as_f64().unwrap() > 0.0, "{smoothing}: {s}");
        assert!(s["weight"].as_f64().unwrap() > 0.0, "{smoothing}: {s}");
        if smoothing == "interpolate" {
            assert!(s["max_residual"].as_f64().unwrap() <= 1e-8, "{s}");
        }
    }
    // neither weight nor smoothing: the library's default, GCV
    let mut p = sphere_problem();
    p.as_object_mut().unwrap().remove("weight");
    let r = stdout_json(&Case::json(&p).fit(&[]));
    assert_eq!(r["smoothing"]["requested"], "auto");
    // a raw weight C: nothing requested, C as given
    let r = stdout_json(&Case::json(&sphere_problem()).fit(&[]));
    assert_eq!(r["smoothing"]["requested"], Value::Null);
    assert_eq!(r["smoothing"]["weight"], 1e6);
    assert_eq!(r["smoothing"]["gcv"], Value::Null);
}

#[test]
fn the_flag_overrides_the_files_smoothing() {
    let case = Case::json(&with_smoothing(json!("auto")));
    let r = stdout_json(&case.fit(&["--smoothing", "interpolate"]));
    assert_eq!(r["smoothing"]["requested"], "interpolate");
    let r = stdout_json(&case.fit(&["--smoothing", "0.01"]));
    assert_eq!(r["smoothing"]["requested"], 0.01);
    assert!((r["smoothing"]["lambda"].as_f64().unwrap() / 0.01 - 1.0).abs() < 1e-12);
}

#[test]
fn bad_smoothing_is_one_error_line() {
    let bad =
        |smoothing: Value| fails_with(&Case::json(&with_smoothing(smoothing)), &[], "smoothing");
    assert_eq!(
        bad(json!("gcv")),
        "error: smoothing: must be \"interpolate\", \"auto\" or a positive number λ, got \"gcv\""
    );
    for value in [
        json!(0),
        json!(-1),
        json!("0"),
        json!("-1"),
        json!("nan"),
        json!("inf"),
    ] {
        let line = bad(value.clone());
        assert!(line.contains("positive"), "{value}: {line}");
    }
    for value in [json!(true), json!(null), json!([1e-3]), json!({})] {
        let line = bad(value.clone());
        assert!(line.contains("got"), "{value}: {line}");
    }
    // echoed input is cut, as everywhere
    let line = bad(json!("x".repeat(500)));
    assert!(line.chars().count() < 150, "{line}");
    assert!(line.ends_with("…\""), "{line}");
}

#[test]
fn bad_smoothing_flag_names_the_flag() {
    let case = Case::json(&with_smoothing(json!("auto")));
    for value in ["gcv", "0", "-1", "nan", ""] {
        let line = fails_with(&case, &["--smoothing", value], "--smoothing");
        assert!(line.contains("λ"), "{value}: {line}");
    }
}

/// The library refuses both a weight C and a smoothing; the command line passes its message on.
#[test]
fn weight_and_smoothing_together_are_refused() {
    use eells::{manifold::Sphere, Grid, Problem, Smoothing};
    let lib = Problem::new(Grid::interval(0.0, 1.0, 41).unwrap(), Sphere::new(2))
        .weight(1e6)
        .smoothing(Smoothing::Auto)
        .sample([0.25], [1.0, 0.0, 0.0])
        .fit()
        .unwrap_err()
        .to_string();
    assert_eq!(
        lib,
        "smoothing: give either a weight C or a smoothing, not both"
    );
    let mut p = sphere_problem();
    p["smoothing"] = json!("auto");
    let line = fails_with(&Case::json(&p), &[], "smoothing");
    assert_eq!(line, format!("error: {lib}"));
    // the flag against the file's weight: the same message, about the flag
    let case = Case::json(&sphere_problem());
    let line = fails_with(&case, &["--smoothing", "auto"], "--smoothing");
    assert_eq!(
        line,
        "error: --smoothing: give either a weight C or a smoothing, not both"
    );
}

// ---------------------------------------------------------------------------------------------
// Sample weights.

#[test]
fn bad_sample_weights_name_the_sample() {
    use eells::{manifold::Sphere, Grid, Problem};
    let lib = Problem::new(Grid::interval(0.0, 1.0, 41).unwrap(), Sphere::new(2))
        .weight(1e6)
        .sample([0.25], [1.0, 0.0, 0.0])
        .weighted_sample([0.5], [S, S, 0.0], -1.0)
        .fit()
        .unwrap_err();
    let mut p = sphere_problem();
    p["data"][1]["w"] = json!(-1);
    assert_eq!(cli_line(&p), format!("error: {lib}"));
    for w in [
        json!(-1),
        json!(-1e-300),
        json!("1"),
        json!(null),
        json!([1]),
    ] {
        let mut p = sphere_problem();
        p["data"][1]["w"] = w.clone();
        fails_with(&Case::json(&p), &[], "data[1].w");
    }
    let mut p = sphere_problem();
    for item in p["data"].as_array_mut().unwrap() {
        item["w"] = json!(0);
    }
    let line = fails_with(&Case::json(&p), &[], "data");
    assert!(line.contains("positive"), "{line}");
}

/// A sample of weight 0 is ignored: the same λ gives the same spline without it.
#[test]
fn weight_zero_ignores_a_sample() {
    let mut p = noisy_problem();
    p["smoothing"] = json!(1e-4);
    let without = stdout_json(&Case::json(&p).fit(&[]));
    p["data"]
        .as_array_mut()
        .unwrap()
        .push(json!({"x": 0.5, "y": [0, 0, -1], "w": 0}));
    let with = stdout_json(&Case::json(&p).fit(&[]));
    assert!(eval_difference(&with, &without) < 1e-9);
    // and a weight other than 1 moves the spline
    p["data"].as_array_mut().unwrap().pop();
    p["data"][3]["w"] = json!(2.5);
    let weighted = stdout_json(&Case::json(&p).fit(&[]));
    assert!(eval_difference(&weighted, &without) > 1e-6);
}

// ---------------------------------------------------------------------------------------------
// RESULT.json's reports.

/// The auto fit's λ, passed back, gives the same spline: λ is what a user can reuse.
#[test]
fn a_reused_lambda_reproduces_the_auto_fit() {
    let case = Case::json(&noisy_problem());
    let auto = stdout_json(&case.fit(&[]));
    let s = &auto["smoothing"];
    assert_eq!(s["requested"], "auto");
    let lambda = s["lambda"].as_f64().unwrap();
    assert!(lambda.is_finite() && lambda > 0.0, "{s}");
    let edf = s["edf"].as_f64().unwrap();
    assert!(edf > 2.0 && edf < 30.0, "{s}");
    assert!(s["gcv"].as_f64().unwrap() > 0.0, "{s}");
    assert!(s["fits"].as_u64().unwrap() > 1, "{s}");
    assert!(s["max_residual"].as_f64().unwrap() > 0.0, "{s}");
    let g = &auto["grid"];
    assert_eq!(g["points"], json!([61]));
    assert_eq!(g["from_data"], false);
    assert_eq!(g["discretisation_error"], Value::Null);
    assert_eq!(g["target"], Value::Null);
    assert_eq!(g["crowded_cells"], 0);
    assert_eq!(g["capped_by_memory"], false);
    assert!(auto["warnings"].is_array());

    let mut p = noisy_problem();
    p["smoothing"] = json!(lambda);
    let again = stdout_json(&Case::json(&p).fit(&[]));
    assert_eq!(again["smoothing"]["requested"], json!(lambda));
    assert_eq!(again["smoothing"]["fits"], 1);
    assert!(eval_difference(&again, &auto) <= 1e-6, "{again} vs {auto}");
    // the same through the flag (λ printed as text and read back)
    let flag = stdout_json(&case.fit(&["--smoothing", &lambda.to_string()]));
    assert!(eval_difference(&flag, &auto) <= 1e-6);
    // and the raw C the fit reports is the same weighting
    let mut p = noisy_problem();
    p["weight"] = s["weight"].clone();
    let raw = stdout_json(&Case::json(&p).fit(&[]));
    assert_eq!(raw["smoothing"]["requested"], Value::Null);
    assert!(eval_difference(&raw, &auto) <= 1e-6);
}

#[test]
fn points_left_out_are_chosen_from_the_data() {
    let mut p = noisy_problem();
    p["domain"].as_object_mut().unwrap().remove("points");
    p["smoothing"] = json!(1e-4);
    let r = stdout_json(&Case::json(&p).fit(&["--grid"]));
    let g = &r["grid"];
    assert_eq!(g["from_data"], true, "{g}");
    let n = g["points"][0].as_u64().unwrap();
    // at least 3 nodes per gap between the data (1/15 apart)
    assert!(n >= 46, "{g}");
    assert_eq!(g["shape"], g["points"]);
    assert_eq!(g["values"].as_array().unwrap().len() as u64, n);
    let (e, t) = (
        g["discretisation_error"].as_f64().unwrap(),
        g["target"].as_f64().unwrap(),
    );
    assert!(e.is_finite() && t > 0.0, "{g}");
    assert_eq!(r["eval"].as_array().unwrap().len(), 4);
    // the same λ on the given grid of 61 nodes gives nearly the same spline
    p["domain"]["points"] = json!(61);
    let given = stdout_json(&Case::json(&p).fit(&[]));
    assert_eq!(given["grid"]["from_data"], false);
    assert!(eval_difference(&r, &given) < 1e-2);

    // a circle domain has no bounds: `points` alone may be left out
    let circle = json!({
        "domain": {"kind": "circle"},
        "manifold": {"kind": "euclidean", "dim": 2},
        "smoothing": "interpolate",
        "data": [{"x": 0.0, "y": [1, 0]}, {"x": 0.25, "y": [0, 1]},
                 {"x": 0.5, "y": [-1, 0]}, {"x": 0.75, "y": [0, -1]}],
        "eval": [0.5]
    });
    let r = stdout_json(&Case::json(&circle).fit(&[]));
    assert_eq!(r["grid"]["from_data"], true);
    assert!(
        r["grid"]["points"][0].as_u64().unwrap() >= 12,
        "{}",
        r["grid"]
    );
    assert!(
        (r["eval"][0][0].as_f64().unwrap() + 1.0).abs() < 1e-6,
        "{r}"
    );
}

#[test]
fn a_grid_coarser_than_the_data_is_a_warning() {
    let problem = json!({
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 5},
        "manifold": {"kind": "euclidean", "dim": 1},
        "smoothing": 1e-3,
        "data": [{"x": 0.1, "y": 0}, {"x": 0.15, "y": 1}, {"x": 0.6, "y": 0.5}, {"x": 0.9, "y": 0}]
    });
    let case = Case::json(&problem);
    let target = case.path("result.json");
    let out = case.fit(&["--out", target.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&target).unwrap()).unwrap();
    assert_eq!(r["grid"]["crowded_cells"], 1, "{}", r["grid"]);
    let warnings: Vec<&str> = r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.starts_with("the grid is coarser than the data: 1 cell holds")),
        "{warnings:?}"
    );
    // every warning of RESULT.json is one `warning:` line on stderr, nothing else
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    let want: Vec<String> = warnings.iter().map(|w| format!("warning: {w}")).collect();
    assert_eq!(lines, want);
}

#[test]
fn non_convergence_is_a_warning_too() {
    let out = Case::json(&sphere_problem()).fit(&["--max-iterations", "0"]);
    let r = stdout_json(&out);
    assert_eq!(r["converged"], false);
    let err = stderr(&out);
    assert!(
        err.starts_with("warning: the fit did not converge: stopped by max_iterations"),
        "{err}"
    );
    assert_eq!(err.lines().count(), r["warnings"].as_array().unwrap().len());
}
