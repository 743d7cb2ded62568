//! The `eells` binary, driven as other tools drive it: PROBLEM.json in, RESULT.json out,
//! and for invalid input exit status 2 with exactly one `error: <path>: …` line.

use std::path::PathBuf;
use std::process::{Output, Stdio};

use crate::eells;
use serde_json::{json, Value};

pub(crate) const S: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A temporary directory holding `problem.json`.
pub(crate) struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    pub(crate) fn new(problem: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("problem.json"), problem).unwrap();
        Case { dir }
    }
    pub(crate) fn json(problem: &Value) -> Self {
        Self::new(&problem.to_string())
    }
    pub(crate) fn problem(&self) -> PathBuf {
        self.dir.path().join("problem.json")
    }
    pub(crate) fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
    pub(crate) fn fit(&self, extra: &[&str]) -> Output {
        eells()
            .arg("fit")
            .arg(self.problem())
            .args(extra)
            .output()
            .unwrap()
    }
    pub(crate) fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(self.dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

pub(crate) fn stdout_json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "status {:?}, stderr {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

/// Three directions on a great circle at x = 0.25, 0.5, 0.75 (with a scalar x and a list x).
pub(crate) fn sphere_problem() -> Value {
    json!({
        "domain": {"kind": "interval", "lo": 0.0, "hi": 1.0, "points": 41},
        "manifold": {"kind": "sphere", "dim": 2},
        "weight": 1e6,
        "data": [
            {"x": 0.25, "y": [1, 0, 0]},
            {"x": [0.5], "y": [S, S, 0]},
            {"x": [0.75], "y": [0, 1, 0]}
        ],
        "eval": [[0.0], [0.5], 1.0]
    })
}

fn norm(v: &Value) -> f64 {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap().powi(2))
        .sum::<f64>()
        .sqrt()
}

// ---------------------------------------------------------------------------------------------
// Success.

#[test]
fn interval_sphere_problem_fits_to_stdout() {
    let case = Case::json(&sphere_problem());
    let out = case.fit(&[]);
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = stdout_json(&out);
    assert_eq!(r["converged"], true);
    assert_eq!(r["stop"], "tolerance");
    let eval = r["eval"].as_array().unwrap();
    assert_eq!(eval.len(), 3);
    for y in eval {
        assert_eq!(y.as_array().unwrap().len(), 3);
        assert!((norm(y) - 1.0).abs() < 1e-12, "{y}");
    }
    // the great circle, continued geodesically: x = 1 is at angle 135°
    let end = &eval[2];
    assert!((end[0].as_f64().unwrap() + S).abs() < 1e-3, "{end}");
    assert!((end[1].as_f64().unwrap() - S).abs() < 1e-3, "{end}");
    for key in ["energy", "misfit", "gradient_norm", "seconds"] {
        assert!(r[key].as_f64().unwrap().is_finite(), "{key}");
    }
    for key in ["iterations", "free_iterations"] {
        assert!(r[key].as_u64().is_some(), "{key}");
    }
    assert!(r["grid"].get("values").is_none(), "{}", r["grid"]);
    assert_eq!(r["grid"]["points"], json!([41]));
    assert_eq!(r["warnings"], json!([]));
    assert_eq!(case.files(), ["problem.json"]);
}

#[test]
fn out_writes_the_file_and_nothing_else() {
    let case = Case::json(&sphere_problem());
    let target = case.path("result.json");
    let out = case.fit(&["--out", target.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty() && out.stderr.is_empty());
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&target).unwrap()).unwrap();
    assert_eq!(r["converged"], true);
    assert_eq!(r["eval"].as_array().unwrap().len(), 3);
    assert_eq!(case.files(), ["problem.json", "result.json"]);
}

#[test]
fn grid_gives_shape_and_one_value_per_node() {
    let case = Case::json(&json!({
        "domain": {"kind": "rectangle", "lo": [0, 0], "hi": [1, 2], "points": [6, 5]},
        "manifold": {"kind": "sphere", "dim": 2},
        "weight": 1000,
        "data": [
            {"x": [0.2, 0.2], "y": [1, 0, 0]},
            {"x": [0.8, 0.4], "y": [0, 1, 0]},
            {"x": [0.5, 1.8], "y": [0, 0, 1]}
        ]
    }));
    let r = stdout_json(&case.fit(&["--grid"]));
    assert_eq!(r["grid"]["shape"], json!([6, 5]));
    let values = r["grid"]["values"].as_array().unwrap();
    assert_eq!(values.len(), 30);
    for v in values {
        assert!((norm(v) - 1.0).abs() < 1e-12, "{v}");
    }
    assert_eq!(r["eval"], json!([]));
}

#[test]
fn cuboid_domain_has_three_axes_first_fastest() {
    // values rising along the third axis only: the spline is that linear function
    let case = Case::json(&json!({
        "domain": {"kind": "cuboid", "lo": [0, 0, 0], "hi": [1, 2, 3], "points": [3, 4, 5]},
        "manifold": {"kind": "euclidean", "dim": 1},
        "weight": 1e6,
        "data": [
            {"x": [0.5, 1, 0], "y": 0}, {"x": [0.5, 1, 3], "y": 1},
            {"x": [0, 0, 1.5], "y": 0.5}, {"x": [1, 0, 1.5], "y": 0.5}, {"x": [0, 2, 1.5], "y": 0.5}
        ],
        "eval": [[1, 2, 2.25]]
    }));
    let r = stdout_json(&case.fit(&["--grid"]));
    assert_eq!(r["grid"]["shape"], json!([3, 4, 5]));
    let values = r["grid"]["values"].as_array().unwrap();
    assert_eq!(values.len(), 60);
    // node (i, j, k) is i + 3 (j + 4 k); its value is k / 4
    for (n, v) in values.iter().enumerate() {
        let k = (n / 12) as f64;
        assert!(
            (v[0].as_f64().unwrap() - k / 4.0).abs() < 1e-3,
            "node {n}: {v}"
        );
    }
    assert!(
        (r["eval"][0][0].as_f64().unwrap() - 0.75).abs() < 1e-3,
        "{r}"
    );
}

#[test]
fn euclidean_with_scalar_values_and_grid_values_match_eval() {
    let case = Case::json(&json!({
        "domain": {"kind": "interval", "lo": -1, "hi": 1, "points": 5},
        "manifold": {"kind": "euclidean", "dim": 1},
        "energy": "harmonic",
        "weight": 1000,
        "data": [{"x": -1, "y": 2.0}, {"x": 1, "y": [4.0]}],
        "eval": [-1, 0.5]
    }));
    let r = stdout_json(&case.fit(&["--grid"]));
    let nodes = r["grid"]["values"].as_array().unwrap();
    assert_eq!(nodes.len(), 5);
    assert_eq!(r["eval"][0], nodes[0]);
    // the harmonic (first-order) spline between two points is the straight line
    let mid = r["eval"][1][0].as_f64().unwrap();
    assert!((mid - 3.5).abs() < 0.01, "{mid}");
}

#[test]
fn non_convergence_is_not_an_error() {
    let case = Case::json(&sphere_problem());
    let r = stdout_json(&case.fit(&["--max-iterations", "0"]));
    assert_eq!(r["converged"], false);
    assert_eq!(r["stop"], "max_iterations");
    assert_eq!(r["iterations"], 0);
}

#[test]
fn flags_override_the_solver_section() {
    let mut p = sphere_problem();
    p["solver"] = json!({"max_iterations": 0, "tolerance": 1e-9, "init": "free"});
    let case = Case::json(&p);
    assert_eq!(stdout_json(&case.fit(&[]))["converged"], false);
    let r = stdout_json(&case.fit(&["--max-iterations", "50", "--tolerance", "1e-8"]));
    assert_eq!(r["converged"], true);
}

#[test]
fn homotopy_init_reaches_the_same_spline() {
    let free = stdout_json(&Case::json(&sphere_problem()).fit(&[]));
    let mut p = sphere_problem();
    p["solver"] = json!({"init": "homotopy"});
    let r = stdout_json(&Case::json(&p).fit(&[]));
    assert_eq!(r["converged"], true);
    for (a, b) in r["eval"]
        .as_array()
        .unwrap()
        .iter()
        .zip(free["eval"].as_array().unwrap())
    {
        for (x, y) in a.as_array().unwrap().iter().zip(b.as_array().unwrap()) {
            assert!(
                (x.as_f64().unwrap() - y.as_f64().unwrap()).abs() < 1e-6,
                "{a} vs {b}"
            );
        }
    }
}

#[test]
fn circle_domain_and_stdin() {
    use std::io::Write;
    let problem = json!({
        "domain": {"kind": "circle", "points": 16},
        "manifold": {"kind": "euclidean", "dim": 2},
        "weight": 1e6,
        "data": [{"x": 0.0, "y": [1, 0]}, {"x": 0.5, "y": [-1, 0]}],
        "eval": [[0.0], [1.0]]
    });
    let mut child = eells()
        .args(["fit", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(problem.to_string().as_bytes())
        .unwrap();
    let r = stdout_json(&child.wait_with_output().unwrap());
    // t = 1 is t = 0 on the periodic domain
    let (a, b) = (
        r["eval"][0][0].as_f64().unwrap(),
        r["eval"][1][0].as_f64().unwrap(),
    );
    assert!(
        (a - b).abs() < 1e-12 && (a - 1.0).abs() < 0.01,
        "{}",
        r["eval"]
    );
}

// ---------------------------------------------------------------------------------------------
// Invalid input: status 2, one line `error: <path>: …`, nothing on stdout, no result file.

/// Run `fit PROBLEM --out result.json` and check the error contract; returns the line.
pub(crate) fn fails_with(case: &Case, extra: &[&str], prefix: &str) -> String {
    let target = case.path("result.json");
    let before = case.files();
    let out = eells()
        .arg("fit")
        .arg(case.problem())
        .arg("--out")
        .arg(&target)
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(
        out.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "stderr: {stderr:?}");
    assert!(stderr.ends_with('\n'));
    let expected = format!("error: {prefix}:");
    assert!(
        lines[0].starts_with(&expected),
        "expected {expected:?}, got {:?}",
        lines[0]
    );
    assert!(
        !lines[0].contains("panicked") && !lines[0].contains("internal"),
        "{}",
        lines[0]
    );
    assert!(!target.exists(), "result file written");
    assert_eq!(case.files(), before, "stray files");
    lines[0].to_string()
}

/// The error line for `problem` after `edit`.
fn invalid(edit: impl FnOnce(&mut Value), prefix: &str) -> String {
    let mut p = sphere_problem();
    edit(&mut p);
    fails_with(&Case::json(&p), &[], prefix)
}

#[test]
fn unreadable_file() {
    let case = Case::json(&sphere_problem());
    std::fs::remove_file(case.problem()).unwrap();
    let line = fails_with(&case, &[], &case.problem().display().to_string());
    assert!(line.contains("cannot read"), "{line}");
}

#[test]
fn malformed_json_reports_line_and_column() {
    let case = Case::new("{\n  \"domain\": {\"kind\": \"interval\",,\n}");
    let path = case.problem().display().to_string();
    let line = fails_with(&case, &[], &format!("{path}:2:33"));
    assert!(line.ends_with(":2:33: key must be a string"), "{line}");
}

#[test]
fn nan_token_is_a_syntax_error_with_position() {
    let text = sphere_problem().to_string().replace("1000000.0", "NaN");
    assert!(text.contains("NaN"));
    let case = Case::new(&text);
    let path = case.problem().display().to_string();
    let col = text.find("NaN").unwrap() + 1;
    fails_with(&case, &[], &format!("{path}:1:{col}"));
}

#[test]
fn huge_number_that_would_be_infinite() {
    let text = sphere_problem().to_string().replace("1000000.0", "1e400");
    let case = Case::new(&text);
    let path = case.problem().display().to_string();
    let line = fails_with(&case, &[], &format!("{path}:1"));
    assert!(line.ends_with("number out of range"), "{line}");
}

#[test]
fn wrong_number_of_values() {
    invalid(|p| p["data"][1]["y"] = json!([S, S]), "data[1].y");
}

#[test]
fn wrong_number_of_coordinates() {
    invalid(|p| p["data"][2]["x"] = json!([0.5, 0.5]), "data[2].x");
    invalid(|p| p["eval"][1] = json!([]), "eval[1]");
    let line = invalid(
        |p| {
            p["domain"] =
                json!({"kind": "rectangle", "lo": [0, 0, 0], "hi": [1, 1], "points": [4, 4]})
        },
        "domain.lo",
    );
    assert!(line.ends_with("expected 2 numbers, got 3"), "{line}");
}

#[test]
fn value_not_on_the_manifold() {
    let line = invalid(|p| p["data"][0]["y"] = json!([1, 0, 0.2]), "data[0].y");
    assert!(line.contains("unit"), "{line}");
    // within 1e-2 of unit length: refused only when strict
    let line = invalid(
        |p| {
            p["data"][0]["y"] = json!([1, 0, 0.01]);
            p["strict"] = json!(true);
        },
        "data[0].y",
    );
    assert!(line.contains("allowed 1 ± 1e-6 with strict"), "{line}");
}

#[test]
fn data_point_outside_the_domain() {
    invalid(|p| p["data"][1]["x"] = json!(1.5), "data[1].x");
}

#[test]
fn eval_point_outside_the_domain() {
    // a rectangle has no continuation (an interval's is tested below)
    let mut p = sphere_problem();
    p["domain"] = json!({"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [4, 4]});
    p["data"] = json!([{"x": [0.5, 0.5], "y": [1, 0, 0]}]);
    p["eval"] = json!([[0.5, 0.5], [0.5, 2.0]]);
    let line = fails_with(&Case::json(&p), &[], "eval[1][1]");
    assert!(line.contains("outside the domain"), "{line}");
}

#[test]
fn fewer_than_two_points_per_axis() {
    invalid(|p| p["domain"]["points"] = json!(1), "domain.points");
    invalid(
        |p| {
            p["domain"] = json!({"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [4, 1]})
        },
        "domain.points[1]",
    );
    invalid(
        |p| p["domain"] = json!({"kind": "circle", "points": 2}),
        "domain.points",
    );
}

#[test]
fn unknown_kind() {
    let line = invalid(|p| p["manifold"]["kind"] = json!("sphear"), "manifold.kind");
    assert_eq!(
        line,
        "error: manifold.kind: unknown kind \"sphear\" (expected one of: euclidean, sphere, circle, torus, so3, product, mesh)"
    );
    invalid(|p| p["domain"]["kind"] = json!("box"), "domain.kind");
    invalid(|p| p["energy"] = json!("bending"), "energy");
    invalid(|p| p["solver"] = json!({"init": "random"}), "solver.init");
    let line = invalid(|p| p["differences"] = json!("intrinsic"), "differences");
    assert_eq!(
        line,
        "error: differences: unknown value \"intrinsic\" (expected one of: embedded, log-map)"
    );
}

#[test]
fn log_map_differences_give_the_same_circle_spline() {
    // angles rising 1 rad per unit through ±π (the wrap): with log-map stencils the spline is
    // the Euclidean spline of the lifted angle, linear here, so both discretisations, which
    // agree on a geodesic, give the same values; log-map converges in a few steps
    let problem = |differences: &str| {
        json!({
            "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 41},
            "manifold": {"kind": "circle"},
            "differences": differences,
            "weight": 1e6,
            "data": [{"x": 0.25, "y": 2.9}, {"x": 0.5, "y": 3.15}, {"x": 0.75, "y": -2.883185307179586}],
            "eval": [0.0, 1.0]
        })
    };
    let log_map = stdout_json(&Case::json(&problem("log-map")).fit(&[]));
    let embedded = stdout_json(&Case::json(&problem("embedded")).fit(&[]));
    assert_eq!(log_map["converged"], true, "{log_map}");
    assert_eq!(embedded["converged"], true, "{embedded}");
    assert!(log_map["iterations"].as_u64().unwrap() <= 5, "{log_map}");
    for i in 0..2 {
        let (a, b) = (
            log_map["eval"][i][0].as_f64().unwrap(),
            embedded["eval"][i][0].as_f64().unwrap(),
        );
        // the geodesic continued: 2.65 at 0 and 3.65 − 2π at 1
        let want = [2.65, 3.65 - std::f64::consts::TAU][i];
        assert!(
            (a - want).abs() < 1e-3 && (b - want).abs() < 1e-3,
            "{a} {b} vs {want}"
        );
    }
}

#[test]
fn unknown_field() {
    let line = invalid(
        |p| {
            let d = p["domain"].as_object_mut().unwrap();
            let n = d.remove("points").unwrap();
            d.insert("pionts".into(), n);
        },
        "domain",
    );
    assert_eq!(line, "error: domain: unknown field \"pionts\"");
    invalid(|p| p["data"][0]["z"] = json!(1), "data[0]");
    invalid(|p| p["manifold"]["radius"] = json!(1), "manifold");
    invalid(|p| p["solver"] = json!({"tol": 1}), "solver");
    let mut p = sphere_problem();
    p["wieght"] = json!(1);
    let case = Case::json(&p);
    let line = fails_with(&case, &[], &case.problem().display().to_string());
    assert!(line.ends_with("unknown field \"wieght\""), "{line}");
}

#[test]
fn missing_field() {
    // (`points` may be left out: the fit then chooses them, see fit_smoothing.rs)
    let line = invalid(
        |p| drop(p["domain"].as_object_mut().unwrap().remove("hi")),
        "domain.hi",
    );
    assert_eq!(line, "error: domain.hi: missing");
    invalid(
        |p| drop(p.as_object_mut().unwrap().remove("domain")),
        "domain",
    );
    invalid(|p| drop(p.as_object_mut().unwrap().remove("data")), "data");
    invalid(
        |p| drop(p["data"][1].as_object_mut().unwrap().remove("y")),
        "data[1].y",
    );
    invalid(
        |p| drop(p["manifold"].as_object_mut().unwrap().remove("dim")),
        "manifold.dim",
    );
}

#[test]
fn wrong_types() {
    let line = invalid(|p| p["domain"]["lo"] = json!("0"), "domain.lo");
    assert!(
        line.ends_with("expected a number, got the string \"0\""),
        "{line}"
    );
    invalid(|p| p["domain"]["points"] = json!(20.5), "domain.points");
    invalid(|p| p["domain"]["points"] = json!(-3), "domain.points");
    invalid(|p| p["data"][0]["y"][2] = json!(null), "data[0].y[2]");
    invalid(|p| p["data"] = json!({}), "data");
    invalid(|p| p["weight"] = json!("big"), "weight");
    let case = Case::new("[1, 2]");
    fails_with(&case, &[], &case.problem().display().to_string());
}

#[test]
fn negative_weight() {
    let line = invalid(|p| p["weight"] = json!(-1.0), "weight");
    assert!(line.contains("positive"), "{line}");
    invalid(|p| p["weight"] = json!(0), "weight");
}

#[test]
fn dimension_zero() {
    let line = invalid(
        |p| p["manifold"] = json!({"kind": "sphere", "dim": 0}),
        "manifold.dim",
    );
    assert!(line.ends_with("must be at least 1, got 0"), "{line}");
    invalid(
        |p| p["manifold"] = json!({"kind": "euclidean", "dim": 0}),
        "manifold.dim",
    );
}

#[test]
fn overflowing_data_are_refused() {
    // (1e308)² overflows: an error, never a result with "misfit": null
    let line = invalid(
        |p| {
            p["manifold"] = json!({"kind": "euclidean", "dim": 1});
            p["data"] = json!([{"x": 0.25, "y": [1e308]}, {"x": 0.75, "y": [-1e308]}]);
        },
        "data[0].y",
    );
    assert!(line.contains("too large"), "{line}");
    // values that pass but whose weighted squares overflow: the objective is checked
    let line = invalid(
        |p| {
            p["manifold"] = json!({"kind": "euclidean", "dim": 1});
            p["weight"] = json!(1e300);
            p["data"] = json!([{"x": 0.25, "y": [1e100]}, {"x": 0.75, "y": [-1e100]}]);
        },
        "data",
    );
    assert!(line.contains("overflowed"), "{line}");
}

#[test]
fn empty_data() {
    invalid(|p| p["data"] = json!([]), "data");
}

#[test]
fn grid_too_large_for_memory() {
    // 2·10^9 nodes would need terabytes: refused before anything is allocated.
    let line = invalid(
        |p| {
            p["domain"] =
                json!({"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [40000, 40000]})
        },
        "domain.points",
    );
    assert!(line.contains("problem too large"), "{line}");
    let line = invalid(
        |p| p["domain"]["points"] = json!(2147483648u64),
        "domain.points",
    );
    assert!(line.contains("problem too large"), "{line}");
}

#[test]
fn absurd_point_counts() {
    invalid(|p| p["domain"]["points"] = json!(1e300), "domain.points");
    invalid(|p| p["domain"]["points"] = json!(u64::MAX), "domain.points");
    invalid(
        |p| p["domain"] = json!({"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [4294967296u64, 4294967296u64]}),
        "domain.points",
    );
    invalid(|p| p["manifold"]["dim"] = json!(1e12), "manifold.dim");
}

#[test]
fn invalid_tolerance() {
    invalid(
        |p| p["solver"] = json!({"tolerance": -1}),
        "solver.tolerance",
    );
    let case = Case::json(&sphere_problem());
    fails_with(&case, &["--tolerance", "nan"], "--tolerance");
    fails_with(&case, &["--tolerance", "0"], "--tolerance");
    fails_with(&case, &["--max-iterations", "-1"], "--max-iterations");
}

#[test]
fn out_into_a_missing_directory() {
    let case = Case::json(&sphere_problem());
    let target = case.path("no/such/dir/result.json");
    let out = case.fit(&["--out", target.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1);
    assert!(
        stderr.starts_with(&format!("error: {}: cannot write", target.display())),
        "{stderr}"
    );
    assert!(out.stdout.is_empty());
    assert_eq!(case.files(), ["problem.json"]);
}

#[test]
fn failure_leaves_an_existing_result_untouched() {
    let case = Case::json(&sphere_problem());
    let target = case.path("result.json");
    std::fs::write(&target, "old").unwrap();
    let mut p = sphere_problem();
    p["weight"] = json!(-1);
    std::fs::write(case.problem(), p.to_string()).unwrap();
    let out = case.fit(&["--out", target.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "old");
    assert_eq!(case.files(), ["problem.json", "result.json"]);
}

#[test]
fn command_line_errors_are_one_line_too() {
    for args in [
        &["fit"][..],
        &["fit", "a.json", "--bogus"],
        &[],
        &["frobnicate"],
    ] {
        let out = eells().args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: "), "{stderr}");
    }
    let help = eells().arg("--help").output().unwrap();
    assert!(help.status.success());
    assert!(String::from_utf8(help.stdout).unwrap().contains("fit"));
}

// ---------------------------------------------------------------------------------------------
// The CLI passes the library's messages through unchanged.

pub(crate) fn cli_line(p: &Value) -> String {
    let out = Case::json(p).fit(&[]);
    assert_eq!(out.status.code(), Some(2));
    String::from_utf8(out.stderr)
        .unwrap()
        .trim_end()
        .to_string()
}

#[test]
fn messages_are_the_librarys() {
    use eells::{manifold::Sphere, Grid, Problem};
    let grid = || Grid::interval(0.0, 1.0, 41).unwrap();
    let base = || {
        Problem::new(grid(), Sphere::new(2))
            .weight(1e6)
            .sample([0.25], [1.0, 0.0, 0.0])
    };

    // a value off the sphere
    let lib = base().sample([0.5], [S, S, 0.2]).fit().unwrap_err();
    let mut p = sphere_problem();
    p["data"] = json!([{"x": 0.25, "y": [1, 0, 0]}, {"x": 0.5, "y": [S, S, 0.2]}]);
    assert_eq!(cli_line(&p), format!("error: {lib}"));

    // a data point outside the domain
    let lib = base().sample([1.5], [0.0, 1.0, 0.0]).fit().unwrap_err();
    p["data"] = json!([{"x": 0.25, "y": [1, 0, 0]}, {"x": 1.5, "y": [0, 1, 0]}]);
    assert_eq!(cli_line(&p), format!("error: {lib}"));

    // a value of the wrong length
    let lib = base().sample([0.5], [1.0, 0.0]).fit().unwrap_err();
    p["data"] = json!([{"x": 0.25, "y": [1, 0, 0]}, {"x": 0.5, "y": [1, 0]}]);
    assert_eq!(cli_line(&p), format!("error: {lib}"));

    // a negative weight
    let lib = base().weight(-2.0).fit().unwrap_err();
    let mut p = sphere_problem();
    p["weight"] = json!(-2.0);
    assert_eq!(cli_line(&p), format!("error: {lib}"));

    // too few points, and an empty rectangle
    let lib = Grid::interval(0.0, 1.0, 1).unwrap_err();
    let mut p = sphere_problem();
    p["domain"]["points"] = json!(1);
    assert_eq!(cli_line(&p), format!("error: {lib}"));
    let lib = Grid::rectangle([0.0, 0.0], [1.0, 0.0], [4, 4]).unwrap_err();
    p["domain"] = json!({"kind": "rectangle", "lo": [0, 0], "hi": [1, 0], "points": [4, 4]});
    assert_eq!(cli_line(&p), format!("error: {lib}"));

    // an eval point outside a rectangle, as the library's evaluator reports it
    let rect = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [5, 5]).unwrap();
    let e = rect.check_evaluable(&[0.5, 2.0]).unwrap_err();
    let lib = eells_cli::problem_file::at_point(e, "eval[1]");
    let p = json!({
        "domain": {"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [5, 5]},
        "manifold": {"kind": "euclidean", "dim": 1},
        "weight": 1.0,
        "data": [{"x": [0.5, 0.5], "y": 1.0}],
        "eval": [[0.5, 0.5], [0.5, 2.0]]
    });
    assert_eq!(cli_line(&p), format!("error: {lib}"));
}

/// Beyond an interval's ends `eval` gives the library's geodesic continuation, as
/// `Spline::eval` and Python do: on S² the points at 1, 1.25 and 1.5 (past the domain
/// [0, 1]) lie on one great circle, equally spaced.
#[test]
fn eval_beyond_an_interval_continues_geodesically() {
    let mut p = sphere_problem();
    p["eval"] = json!([1.0, 1.25, 1.5, -1.0]);
    let r = stdout_json(&Case::json(&p).fit(&[]));
    let at = |i: usize| -> Vec<f64> {
        let v = r["eval"][i].as_array().unwrap();
        v.iter().map(|c| c.as_f64().unwrap()).collect()
    };
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let (a, b, c) = (at(0), at(1), at(2));
    for v in [&a, &b, &c, &at(3)] {
        assert!((dot(v, v) - 1.0).abs() < 1e-12, "{v:?}");
    }
    // equal angles a→b and b→c, and b in the plane of a and c (a great circle); the bounds
    // are round-off of the closed-form geodesic, far below the π/4 steps of the data's speed
    let (ab, bc) = (dot(&a, &b).acos(), dot(&b, &c).acos());
    assert!(ab > 0.05 && (ab - bc).abs() < 1e-9, "{ab} {bc}");
    let n = [
        a[1] * c[2] - a[2] * c[1],
        a[2] * c[0] - a[0] * c[2],
        a[0] * c[1] - a[1] * c[0],
    ];
    assert!(dot(&n, &b).abs() < 1e-9 * dot(&n, &n).sqrt());
}

// ---------------------------------------------------------------------------------------------
// The other manifolds: circle (one angle), torus (k angles), so3 (nine numbers row-major).

#[test]
fn circle_values_are_angles() {
    let case = Case::json(&json!({
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 41},
        "manifold": {"kind": "circle"},
        "weight": 1e6,
        "data": [{"x": 0.25, "y": 0.5}, {"x": 0.5, "y": [1.0]}, {"x": 0.75, "y": 1.5}],
        "eval": [0.5, 1.0]
    }));
    let r = stdout_json(&case.fit(&["--grid"]));
    assert_eq!(r["converged"], true);
    // constant angular speed: a geodesic of S^1, continued beyond the data
    let at = |i: usize| r["eval"][i].as_array().unwrap();
    assert_eq!(at(0).len(), 1);
    assert!(
        (at(0)[0].as_f64().unwrap() - 1.0).abs() < 1e-3,
        "{}",
        r["eval"]
    );
    assert!(
        (at(1)[0].as_f64().unwrap() - 2.0).abs() < 1e-3,
        "{}",
        r["eval"]
    );
    assert_eq!(r["grid"]["values"][0].as_array().unwrap().len(), 1);
}

#[test]
fn circle_takes_the_short_way_round() {
    // 3.0 and −3.0 are 0.28 apart through π, not 6 through 0.
    let case = Case::json(&json!({
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 21},
        "manifold": {"kind": "circle"},
        "weight": 1e6,
        "data": [{"x": 0.0, "y": 3.0}, {"x": 1.0, "y": -3.0}],
        "eval": [0.5]
    }));
    let r = stdout_json(&case.fit(&[]));
    let a = r["eval"][0][0].as_f64().unwrap();
    assert!((a.abs() - std::f64::consts::PI).abs() < 1e-3, "{a}");
}

#[test]
fn torus_values_are_k_angles() {
    let case = Case::json(&json!({
        "domain": {"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [6, 6]},
        "manifold": {"kind": "torus", "dim": 3},
        "weight": 1000,
        "data": [
            {"x": [0.2, 0.2], "y": [0, 1, 2]},
            {"x": [0.8, 0.8], "y": [0.5, 1.5, 2.5]}
        ],
        "eval": [[0.5, 0.5]]
    }));
    let r = stdout_json(&case.fit(&["--grid"]));
    assert_eq!(r["converged"], true);
    assert_eq!(r["eval"][0].as_array().unwrap().len(), 3);
    assert_eq!(r["grid"]["values"].as_array().unwrap().len(), 36);
    assert_eq!(r["grid"]["values"][7].as_array().unwrap().len(), 3);
}

/// Rotation by `a` about the z axis, row-major.
fn rot_z(a: f64) -> Value {
    let (c, s) = (a.cos(), a.sin());
    json!([c, -s, 0, s, c, 0, 0, 0, 1])
}

#[test]
fn so3_values_are_rotation_matrices() {
    let case = Case::json(&json!({
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 21},
        "manifold": {"kind": "so3"},
        "weight": 1e6,
        "data": [{"x": 0.0, "y": rot_z(0.0)}, {"x": 0.5, "y": rot_z(0.4)}, {"x": 1.0, "y": rot_z(0.8)}],
        "eval": [0.25]
    }));
    let r = stdout_json(&case.fit(&[]));
    assert_eq!(r["converged"], true);
    let m: Vec<f64> = r["eval"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(m.len(), 9);
    // orthonormal rows, and the rotation by 0.2 about z
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| m[3 * i + k] * m[3 * j + k]).sum();
            assert!((d - f64::from(u8::from(i == j))).abs() < 1e-9, "{m:?}");
        }
    }
    let want = rot_z(0.2);
    for (a, b) in m.iter().zip(want.as_array().unwrap()) {
        assert!((a - b.as_f64().unwrap()).abs() < 1e-3, "{m:?}");
    }
}

#[test]
fn invalid_values_on_the_other_manifolds() {
    let mut p = json!({
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 11},
        "manifold": {"kind": "so3"},
        "data": [{"x": 0.0, "y": rot_z(0.0)}, {"x": 0.5, "y": [1, 0, 0, 0, 1, 0, 0, 0, -1]}]
    });
    let line = fails_with(&Case::json(&p), &[], "data[1].y");
    assert!(line.contains("reflection"), "{line}");
    p["data"][1]["y"] = json!([1, 0, 0, 0, 1, 0, 0, 0.1, 1]);
    fails_with(&Case::json(&p), &[], "data[1].y");
    p["data"][1]["y"] = json!([1, 0, 0]);
    fails_with(&Case::json(&p), &[], "data[1].y");
    p["manifold"] = json!({"kind": "circle", "dim": 1});
    assert_eq!(
        fails_with(&Case::json(&p), &[], "manifold"),
        "error: manifold: unknown field \"dim\""
    );
    p["manifold"] = json!({"kind": "torus", "dim": 0});
    fails_with(&Case::json(&p), &[], "manifold.dim");
    p["manifold"] = json!({"kind": "torus"});
    fails_with(&Case::json(&p), &[], "manifold.dim");
    p["manifold"] = json!({"kind": "circle"});
    p["data"] = json!([{"x": 0.0, "y": [0.1, 0.2]}]);
    fails_with(&Case::json(&p), &[], "data[0].y");
}

#[test]
fn messages_of_the_other_manifolds_are_the_librarys() {
    use eells::manifold::SO3;
    use eells::{Grid, Problem};
    let bad = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.1, 1.0];
    let lib = Problem::new(Grid::interval(0.0, 1.0, 11).unwrap(), SO3::new())
        .sample([0.0], [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
        .sample([0.5], bad)
        .fit()
        .unwrap_err();
    let p = json!({
        "domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 11},
        "manifold": {"kind": "so3"},
        "data": [{"x": 0.0, "y": rot_z(0.0)}, {"x": 0.5, "y": bad}]
    });
    assert_eq!(cli_line(&p), format!("error: {lib}"));
}
