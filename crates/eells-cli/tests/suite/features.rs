//! One test per command-line cell of the feature table in docs/features.md (named there):
//! `eells fit` on PROBLEM.json with every domain, manifold (products and meshes included), the
//! metric of Appendix D and the options, each against an independent reference (an affine map
//! or geodesic the spline must reproduce, a closed-form value, the mesh itself); then the
//! error lines of every wrong shape of the new fields.

use std::f64::consts::PI;

use serde_json::{json, Value};

use crate::cli::{cli_line, fails_with, stdout_json, Case};

/// The `eval` rows of a successful fit of `problem` (written in its own directory).
fn eval_of(case: &Case) -> Vec<Vec<f64>> {
    let v = stdout_json(&case.fit(&[]));
    assert_eq!(v["converged"], json!(true), "{v}");
    rows(&v["eval"])
}

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

fn fit(problem: Value) -> Vec<Vec<f64>> {
    eval_of(&Case::json(&problem))
}

/// The largest difference (NaN anywhere fails: `f64::max` would skip it).
fn max_gap(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "{a:?} vs {b:?}");
    assert!(a.iter().chain(b).all(|x| x.is_finite()), "{a:?} vs {b:?}");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn angle_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
}

/// `{"x": x, "y": y}` for each datum.
fn data(points: &[(Value, Value)]) -> Value {
    Value::Array(
        points
            .iter()
            .map(|(x, y)| json!({"x": x, "y": y}))
            .collect(),
    )
}

fn interval(points: usize) -> Value {
    json!({"kind": "interval", "lo": 0.0, "hi": 1.0, "points": points})
}

/// An interpolating problem on the unit interval.
fn on_interval(manifold: Value, samples: &[(f64, Vec<f64>)], eval: &[f64]) -> Value {
    let d: Vec<(Value, Value)> = samples.iter().map(|(x, y)| (json!(x), json!(y))).collect();
    json!({
        "domain": interval(41),
        "manifold": manifold,
        "smoothing": "interpolate",
        "data": data(&d),
        "eval": eval,
    })
}

// ---------------------------------------------------------------------------------------------
// Domains: affine data in R¹ come back exactly.

#[test]
fn fit_interval_domain() {
    let f = |x: f64| 2.0 * x - 0.5;
    let p = on_interval(
        json!({"kind": "euclidean", "dim": 1}),
        &[
            (0.1, vec![f(0.1)]),
            (0.45, vec![f(0.45)]),
            (0.8, vec![f(0.8)]),
        ],
        &[0.0, 0.33, 1.0],
    );
    for (v, x) in fit(p).iter().zip([0.0, 0.33, 1.0]) {
        assert!((v[0] - f(x)).abs() < 1e-8);
    }
}

#[test]
fn fit_rectangle_domain() {
    let f = |x: f64, y: f64| 1.0 + x - 2.0 * y;
    let sites = [(0.2, 0.1), (1.8, 0.2), (1.0, 0.9), (0.5, 0.6)];
    let d: Vec<(Value, Value)> = sites
        .iter()
        .map(|&(x, y)| (json!([x, y]), json!(f(x, y))))
        .collect();
    let p = json!({
        "domain": {"kind": "rectangle", "lo": [0, 0], "hi": [2, 1], "points": [9, 7]},
        "manifold": {"kind": "euclidean", "dim": 1},
        "smoothing": "interpolate",
        "data": data(&d),
        "eval": [[1.3, 0.45], [2.0, 1.0]],
    });
    let v = fit(p);
    assert!((v[0][0] - f(1.3, 0.45)).abs() < 1e-7 && (v[1][0] - f(2.0, 1.0)).abs() < 1e-7);
}

#[test]
fn fit_circle_domain() {
    // cos 2πt at the quarters: on the periodic domain the spline is symmetric under t → 1 − t
    let d: Vec<(Value, Value)> = (0..4)
        .map(|k| {
            let t = k as f64 / 4.0;
            (json!(t), json!((2.0 * PI * t).cos()))
        })
        .collect();
    let p = json!({
        "domain": {"kind": "circle", "points": 40},
        "manifold": {"kind": "euclidean", "dim": 1},
        "smoothing": "interpolate",
        "data": data(&d),
        "eval": [0.1, 0.9, 0.3, 0.7],
    });
    let v = fit(p);
    assert!((v[0][0] - v[1][0]).abs() < 1e-8 && (v[2][0] - v[3][0]).abs() < 1e-8);
}

#[test]
fn fit_cuboid_domain() {
    let f = |x: &[f64; 3]| 0.5 + x[0] - x[1] + 2.0 * x[2];
    let sites = [
        [0.1, 0.1, 0.1],
        [0.9, 0.2, 0.3],
        [0.2, 0.8, 0.4],
        [0.3, 0.3, 0.9],
        [0.7, 0.6, 0.5],
    ];
    let d: Vec<(Value, Value)> = sites.iter().map(|x| (json!(x), json!(f(x)))).collect();
    let p = json!({
        "domain": {"kind": "cuboid", "lo": [0, 0, 0], "hi": [1, 1, 1], "points": [5, 5, 5]},
        "manifold": {"kind": "euclidean", "dim": 1},
        "smoothing": "interpolate",
        "data": data(&d),
        "eval": [[0.5, 0.5, 0.5], [0.95, 0.05, 0.6]],
    });
    let v = fit(p);
    assert!((v[0][0] - f(&[0.5, 0.5, 0.5])).abs() < 1e-7);
    assert!((v[1][0] - f(&[0.95, 0.05, 0.6])).abs() < 1e-7);
}

// ---------------------------------------------------------------------------------------------
// Manifolds: geodesic data give the geodesic, extrapolation included (at grid nodes).

#[test]
fn fit_euclidean_manifold() {
    let f = |x: f64| vec![1.0 - x, 3.0 * x, 0.25];
    let p = on_interval(
        json!({"kind": "euclidean", "dim": 3}),
        &[(0.25, f(0.25)), (0.5, f(0.5)), (0.75, f(0.75))],
        &[0.9],
    );
    assert!(max_gap(&fit(p)[0], &f(0.9)) < 1e-8);
}

#[test]
fn fit_sphere_manifold() {
    let at = |x: f64| {
        let a = (x - 0.25) * PI;
        vec![a.cos(), a.sin(), 0.0]
    };
    let p = on_interval(
        json!({"kind": "sphere", "dim": 2}),
        &[(0.25, at(0.25)), (0.5, at(0.5)), (0.75, at(0.75))],
        &[0.0, 1.0],
    );
    let v = fit(p);
    assert!(max_gap(&v[0], &at(0.0)) < 1e-6 && max_gap(&v[1], &at(1.0)) < 1e-6);
}

#[test]
fn fit_circle_manifold() {
    // through ±π, 1.2 rad between data (less than π: no ambiguity)
    let theta = |x: f64| 1.0 + 6.0 * x;
    let samples: Vec<(f64, Vec<f64>)> = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
        .iter()
        .map(|&x| (x, vec![theta(x)]))
        .collect();
    let p = on_interval(json!({"kind": "circle"}), &samples, &[0.4, 0.8]);
    let v = fit(p);
    assert!(angle_gap(v[0][0], theta(0.4)) < 1e-6 && angle_gap(v[1][0], theta(0.8)) < 1e-6);
}

#[test]
fn fit_torus_manifold() {
    let theta = |x: f64| vec![2.0 - 7.0 * x, 0.5 + 4.0 * x];
    let samples: Vec<(f64, Vec<f64>)> = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
        .iter()
        .map(|&x| (x, theta(x)))
        .collect();
    let p = on_interval(json!({"kind": "torus", "dim": 2}), &samples, &[0.7]);
    let v = &fit(p)[0];
    let want = theta(0.7);
    assert!(angle_gap(v[0], want[0]) < 1e-6 && angle_gap(v[1], want[1]) < 1e-6);
}

/// exp(x ω̂) row-major (Rodrigues), a one-parameter subgroup of SO(3).
fn subgroup(x: f64) -> Vec<f64> {
    let w = [0.6 * x, -x, 1.6 * x];
    let t = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if t == 0.0 {
        return vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    }
    let k = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
    let (a, b) = (t.sin() / t, (1.0 - t.cos()) / (t * t));
    let mut r = vec![0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            let k2: f64 = (0..3).map(|l| k[i][l] * k[l][j]).sum();
            r[3 * i + j] = f64::from(u8::from(i == j)) + a * k[i][j] + b * k2;
        }
    }
    r
}

#[test]
fn fit_so3_manifold() {
    let samples: Vec<(f64, Vec<f64>)> = [0.2, 0.5, 0.8].iter().map(|&x| (x, subgroup(x))).collect();
    let p = on_interval(json!({"kind": "so3"}), &samples, &[0.0, 1.0]);
    let v = fit(p);
    assert!(max_gap(&v[0], &subgroup(0.0)) < 1e-6 && max_gap(&v[1], &subgroup(1.0)) < 1e-6);
}

#[test]
fn fit_product_manifold() {
    // (S² × R¹) × S¹, nested: natural coordinates concatenated, 3 + 1 + 1 numbers
    let at = |x: f64| {
        let a = 2.0 * x;
        vec![a.cos(), a.sin(), 0.0, 1.0 - 3.0 * x, 0.5 + 6.0 * x]
    };
    let manifold = json!({"kind": "product", "factors": [
        {"kind": "product", "factors": [{"kind": "sphere", "dim": 2}, {"kind": "euclidean", "dim": 1}]},
        {"kind": "circle"}
    ]});
    let samples: Vec<(f64, Vec<f64>)> = [0.25, 0.5, 0.75].iter().map(|&x| (x, at(x))).collect();
    let v = &fit(on_interval(manifold, &samples, &[0.95]))[0];
    let want = at(0.95);
    assert_eq!(v.len(), 5);
    assert!(max_gap(&v[..4], &want[..4]) < 1e-6 && angle_gap(v[4], want[4]) < 1e-6);
}

/// An icosphere as OBJ text.
fn icosphere_obj() -> String {
    let ico = eells::TriangleMesh::icosphere(2);
    let mut obj = String::new();
    for v in ico.vertices() {
        obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for t in ico.triangles() {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    obj
}

#[test]
fn fit_mesh_manifold() {
    // the mesh path is relative to the problem file's directory, not the working directory
    let markers = [
        ([0.0, 0.0], [1.0, -0.3, 0.2]),
        ([1.0, 0.0], [0.6, 0.6, 0.1]),
        ([0.0, 1.0], [0.7, -0.2, 0.8]),
        ([1.0, 1.0], [0.3, 0.4, 0.9]),
    ];
    let surface = eells::manifold::MeshSurface::new(
        eells::TriangleMesh::parse_obj(&icosphere_obj()).unwrap(),
    )
    .unwrap();
    let d: Vec<(Value, Value)> = markers
        .iter()
        .map(|(x, y)| (json!(x), json!(surface.closest_point(*y).position)))
        .collect();
    let p = json!({
        "domain": {"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [7, 7]},
        "manifold": {"kind": "mesh", "path": "ico.obj", "model": "flat"},
        "weight": 1e4,
        // a piecewise flat surface: 1e-4 (far below the markers' 0.05), as in the library test
        "solver": {"tolerance": 1e-4},
        "data": data(&d),
        "eval": [[0.5, 0.5], [0.0, 0.0], [0.3, 0.8]],
    });
    let case = Case::json(&p);
    std::fs::write(case.path("ico.obj"), icosphere_obj()).unwrap();
    let v = eval_of(&case);
    // values at the nodes lie on the mesh; between nodes they are projected onto it
    for row in &v {
        let on = surface.closest_point([row[0], row[1], row[2]]).position;
        assert!(max_gap(row, &on) < 1e-9, "{row:?} is off the mesh");
    }
    let corner = surface.closest_point(markers[0].1).position;
    assert!(max_gap(&v[1], &corner) < 0.05);

    // the default model, the smooth surface through the vertex tangent planes, with the
    // markers on it: Newton meets the solver's own tolerance and the values lie on that
    // surface (the CLI built the smooth model, not the triangles)
    use eells::manifold::Manifold;
    let smooth = eells::manifold::SmoothMeshSurface::new(
        eells::TriangleMesh::parse_obj(&icosphere_obj()).unwrap(),
    )
    .unwrap();
    let on_smooth = |y: &[f64]| {
        let mut out = [0.0; 3];
        smooth.project(y, &mut out);
        out
    };
    let d: Vec<(Value, Value)> = markers
        .iter()
        .map(|(x, y)| (json!(x), json!(on_smooth(y))))
        .collect();
    let mut p = p;
    p["manifold"] = json!({"kind": "mesh", "path": "ico.obj"});
    p["solver"] = json!({});
    p["data"] = data(&d);
    let case = Case::json(&p);
    std::fs::write(case.path("ico.obj"), icosphere_obj()).unwrap();
    let r = stdout_json(&case.fit(&[]));
    assert_eq!(r["converged"], true, "{r}");
    let rows: Vec<Vec<f64>> = r["eval"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| {
            row.as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_f64().unwrap())
                .collect()
        })
        .collect();
    for row in &rows {
        assert!(
            max_gap(row, &on_smooth(row)) < 1e-9,
            "{row:?} is off the surface"
        );
    }
    assert!(max_gap(&rows[1], &on_smooth(&markers[0].1)) < 0.05);

    // an unknown model is refused with the known ones
    p["manifold"]["model"] = json!("round");
    let line = cli_line(&p);
    assert_eq!(
        line,
        "error: manifold.model: unknown value \"round\" (expected one of: smooth, flat)"
    );
}

// ---------------------------------------------------------------------------------------------
// The metric of Appendix D.

fn noisy(metric: Option<Value>, weight: f64) -> Value {
    let ys = [0.1, 0.9, 0.4, 1.2, 0.3, 0.8];
    let d: Vec<(Value, Value)> = ys
        .iter()
        .enumerate()
        .map(|(i, y)| (json!((i as f64 + 0.5) / 6.0), json!(y)))
        .collect();
    let mut p = json!({
        "domain": interval(31),
        "manifold": {"kind": "euclidean", "dim": 1},
        "weight": weight,
        "data": data(&d),
        "eval": [0.1, 0.37, 0.5, 0.93],
    });
    if let Some(m) = metric {
        p["metric"] = m;
    }
    p
}

#[test]
fn fit_metric_values() {
    // constant Ω = 4 with C = 10 is the uniform spline with C·Ω^(3/2) = 80 (eells::energy::metric)
    let with = fit(noisy(Some(json!({"values": vec![4.0; 31]})), 10.0));
    let uniform = fit(noisy(None, 80.0));
    let plain = fit(noisy(None, 10.0));
    let flat = |v: &Vec<Vec<f64>>| v.iter().flatten().copied().collect::<Vec<_>>();
    // 1e-9: the same linear system solved twice, and 17 significant digits in RESULT.json
    assert!(max_gap(&flat(&with), &flat(&uniform)) < 1e-9);
    assert!(max_gap(&flat(&with), &flat(&plain)) > 1e-2);
}

/// The 12 × 6 step image (dark columns 0–5, bright 6–11) and an R¹ spline 0 at column 1 and 1
/// at column 10; the values at columns 3 and 8 of row 2.
fn across_edge(metric: Option<Value>) -> Vec<f64> {
    let mut d = Vec::new();
    for j in 0..6 {
        d.push((json!([1, j]), json!(0.0)));
        d.push((json!([10, j]), json!(1.0)));
    }
    let mut p = json!({
        "domain": {"kind": "rectangle", "lo": [0, 0], "hi": [11, 5], "points": [12, 6]},
        "manifold": {"kind": "euclidean", "dim": 1},
        "weight": 100.0,
        "data": data(&d),
        "eval": [[3, 2], [8, 2]],
    });
    if let Some(m) = metric {
        p["metric"] = m;
    }
    let case = Case::json(&p);
    let img = image::GrayImage::from_fn(12, 6, |x, _| image::Luma([if x >= 6 { 255 } else { 0 }]));
    img.save(case.path("step.png")).unwrap();
    eval_of(&case).into_iter().map(|r| r[0]).collect()
}

#[test]
fn fit_metric_edge_image() {
    let uniform = across_edge(None);
    let edges = across_edge(Some(json!({"edge_image": "step.png"})));
    assert!(uniform[0] > 0.1 && uniform[1] < 0.9, "{uniform:?}");
    assert!(edges[0] < 0.5 * uniform[0], "{edges:?}");
    assert!(1.0 - edges[1] < 0.5 * (1.0 - uniform[1]), "{edges:?}");
    // the defaults are those of `colorize`: spelling them out changes nothing
    let explicit = across_edge(Some(
        json!({"edge_image": "step.png", "edge_gain": 1e5, "edge_blur": 1.0}),
    ));
    assert_eq!(explicit, edges);
}

// ---------------------------------------------------------------------------------------------
// Options.

fn peak(energy: &str) -> f64 {
    let mut p = on_interval(
        json!({"kind": "euclidean", "dim": 1}),
        &[(0.0, vec![0.0]), (0.5, vec![1.0]), (1.0, vec![0.0])],
        &[0.25],
    );
    p["energy"] = json!(energy);
    fit(p)[0][0]
}

#[test]
fn fit_energy() {
    // piecewise linear (harmonic) and the natural cubic (Eells): 1/2 and 11/16 at 1/4
    assert!((peak("harmonic") - 0.5).abs() < 1e-6);
    assert!((peak("eells") - 11.0 / 16.0).abs() < 5e-3);
}

#[test]
fn fit_differences() {
    let theta = |x: f64| vec![3.0 - 8.0 * x, -1.0 + 5.0 * x];
    let samples: Vec<(f64, Vec<f64>)> = [0.0, 0.25, 0.5, 0.75, 1.0]
        .iter()
        .map(|&x| (x, theta(x)))
        .collect();
    for d in ["log-map", "embedded"] {
        let mut p = on_interval(json!({"kind": "torus", "dim": 2}), &samples, &[0.6]);
        p["differences"] = json!(d);
        let out = stdout_json(&Case::json(&p).fit(&[]));
        let v = &rows(&out["eval"])[0];
        assert!(angle_gap(v[0], theta(0.6)[0]) < 1e-6, "{d}");
        assert!(angle_gap(v[1], theta(0.6)[1]) < 1e-6, "{d}");
        if d == "log-map" {
            assert!(out["iterations"].as_u64().unwrap() <= 3, "{out}");
        }
    }
}

#[test]
fn fit_smoothing_forms() {
    let with = |s: Value| {
        let mut p = noisy(None, 1.0);
        p.as_object_mut().unwrap().remove("weight");
        if !s.is_null() {
            p["smoothing"] = s;
        }
        stdout_json(&Case::json(&p).fit(&[]))
    };
    let exact = with(json!("interpolate"));
    assert!(exact["smoothing"]["max_residual"].as_f64().unwrap() < 1e-8);
    let (tight, loose) = (with(json!(1e-6)), with(json!("1e-2")));
    assert!(tight["misfit"].as_f64().unwrap() < loose["misfit"].as_f64().unwrap());
    // the weight C a λ chose reproduces that fit
    let c = loose["smoothing"]["weight"].as_f64().unwrap();
    let again = stdout_json(&Case::json(&noisy(None, c)).fit(&[]));
    let (a, b) = (rows(&again["eval"]), rows(&loose["eval"]));
    assert!(max_gap(&a.concat(), &b.concat()) < 1e-9);
    let auto = with(Value::Null);
    let edf = auto["smoothing"]["edf"].as_f64().unwrap();
    // between the straight line's 2 (less a little on the grid) and interpolation's 6
    assert!(
        auto["smoothing"]["gcv"].is_number() && edf > 1.5 && edf < 6.0,
        "{edf}"
    );
}

#[test]
fn fit_sample_weights() {
    let base = noisy(None, 50.0);
    let mut ignored = base.clone();
    ignored["data"]
        .as_array_mut()
        .unwrap()
        .push(json!({"x": 0.6, "y": 40.0, "w": 0}));
    let (a, b) = (fit(base), fit(ignored));
    assert!(max_gap(&a.concat(), &b.concat()) < 1e-12);
}

#[test]
fn fit_grid_from_data() {
    let xs = [0.0, 0.1, 0.35, 0.6, 1.0];
    let d: Vec<(Value, Value)> = xs
        .iter()
        .map(|&x: &f64| (json!(x), json!([(2.5 * x).cos(), (2.5 * x).sin(), 0.0])))
        .collect();
    let p = json!({
        "domain": {"kind": "interval", "lo": 0.0, "hi": 1.0},
        "manifold": {"kind": "sphere", "dim": 2},
        "smoothing": "interpolate",
        "data": data(&d),
    });
    let out = stdout_json(&Case::json(&p).fit(&[]));
    let g = &out["grid"];
    assert_eq!(g["from_data"], json!(true));
    assert!(g["points"][0].as_u64().unwrap() > 12, "{g}");
    assert!(g["discretisation_error"].as_f64().unwrap() <= g["target"].as_f64().unwrap());
}

// ---------------------------------------------------------------------------------------------
// Wrong shapes of products, meshes and metrics: one `error:` line naming the field, exit 2.

fn sphere_with(edit: impl FnOnce(&mut Value)) -> Case {
    let mut p = on_interval(
        json!({"kind": "sphere", "dim": 2}),
        &[(0.5, vec![1.0, 0.0, 0.0])],
        &[],
    );
    edit(&mut p);
    Case::json(&p)
}

fn refused(edit: impl FnOnce(&mut Value), prefix: &str) -> String {
    fails_with(&sphere_with(edit), &[], prefix)
}

#[test]
fn product_shapes_are_checked() {
    let product = |factors: Value| {
        move |p: &mut Value| {
            p["manifold"] = json!({"kind": "product", "factors": factors});
        }
    };
    let e = refused(
        |p| p["manifold"] = json!({"kind": "product"}),
        "manifold.factors",
    );
    assert!(e.ends_with("manifold.factors: missing"), "{e}");
    let e = refused(product(json!({"kind": "circle"})), "manifold.factors");
    assert!(e.ends_with("expected an array, got an object"), "{e}");
    let e = refused(product(json!([])), "manifold.factors");
    assert!(e.ends_with("needs at least one factor"), "{e}");
    let e = refused(
        product(json!([{"kind": "circle"}, {"kind": "sphear"}])),
        "manifold.factors[1].kind",
    );
    assert!(e.contains("unknown kind \"sphear\" (expected one of: euclidean, sphere, circle, torus, so3, product, mesh)"), "{e}");
    let e = refused(
        product(json!([{"kind": "sphere", "dim": 0}])),
        "manifold.factors[0].dim",
    );
    assert!(e.ends_with("must be at least 1, got 0"), "{e}");
    refused(
        product(json!([{"kind": "circle", "dim": 2}])),
        "manifold.factors[0]",
    );
    let mut deep = json!({"kind": "circle"});
    for _ in 0..9 {
        deep = json!({"kind": "product", "factors": [deep]});
    }
    let depth = format!("manifold{}", ".factors[0]".repeat(8));
    let e = refused(|p| p["manifold"] = deep, &depth);
    assert!(e.ends_with("products nest at most 8 deep"), "{e}");
    // S² × S¹ takes 3 + 1 numbers per value
    let e = refused(
        product(json!([{"kind": "sphere", "dim": 2}, {"kind": "circle"}])),
        "data[0].y",
    );
    assert!(e.contains('4') && e.contains('3'), "{e}");
}

#[test]
fn mesh_shapes_are_checked() {
    let mesh = |path: Value| {
        move |p: &mut Value| {
            p["manifold"] = json!({"kind": "mesh", "path": path});
        }
    };
    let e = refused(|p| p["manifold"] = json!({"kind": "mesh"}), "manifold.path");
    assert!(e.ends_with("missing"), "{e}");
    let e = refused(mesh(json!(3)), "manifold.path");
    assert!(e.ends_with("expected a string, got the number 3"), "{e}");
    let e = refused(mesh(json!("")), "manifold.path");
    assert!(
        e.ends_with("expected a file name, got the empty string"),
        "{e}"
    );
    let e = refused(
        |p| p["manifold"] = json!({"kind": "mesh", "path": "m.obj", "dim": 2}),
        "manifold",
    );
    assert!(e.ends_with("unknown field \"dim\""), "{e}");
    // a missing file is named with the directory it was looked for in
    let case = sphere_with(mesh(json!("missing.obj")));
    let e = fails_with(&case, &[], "manifold.path");
    let want = case.path("missing.obj").display().to_string();
    assert!(e.contains(&want), "{e}");
    let case = sphere_with(mesh(json!("bad.obj")));
    std::fs::write(case.path("bad.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    let e = fails_with(&case, &[], "manifold.path");
    assert!(e.contains("bad.obj") && e.contains("line 2"), "{e}");
    let e = refused(mesh(json!("surface.stl")), "manifold.path");
    assert!(e.contains("unknown mesh format"), "{e}");
}

#[test]
fn metric_shapes_are_checked() {
    let metric = |m: Value| move |p: &mut Value| p["metric"] = m;
    let e = refused(metric(json!([1, 2])), "metric");
    assert!(e.ends_with("expected an object, got an array"), "{e}");
    let e = refused(metric(json!({})), "metric");
    assert!(
        e.ends_with("expected exactly one of \"values\" and \"edge_image\""),
        "{e}"
    );
    let both = json!({"values": [1], "edge_image": "a.png"});
    refused(metric(both), "metric");
    let e = refused(metric(json!({"values": [1], "edge_gain": 2})), "metric");
    assert!(e.ends_with("\"edge_gain\" needs \"edge_image\""), "{e}");
    let e = refused(metric(json!({"values": [1, 2]})), "metric.values");
    assert!(
        e.ends_with("expected one value per grid node (41), got 2"),
        "{e}"
    );
    let mut values = vec![json!(1.0); 41];
    values[7] = json!(-1.0);
    let e = refused(metric(json!({"values": values})), "metric.values[7]");
    assert!(e.ends_with("must be positive, got -1"), "{e}");
    let e = refused(metric(json!({"values": [1, "a"]})), "metric.values[1]");
    assert!(
        e.ends_with("expected a number, got the string \"a\""),
        "{e}"
    );
    let e = refused(
        metric(json!({"edge_image": "none.png"})),
        "metric.edge_image",
    );
    assert!(e.contains("none.png: cannot read"), "{e}");
    let e = refused(metric(json!({"colour": 1})), "metric");
    assert!(e.ends_with("unknown field \"colour\""), "{e}");
}

#[test]
fn edge_images_must_match_the_grid() {
    let with_image = |domain: Value, extra: Value| {
        let mut p = json!({
            "domain": domain,
            "manifold": {"kind": "euclidean", "dim": 1},
            "data": [{"x": [1, 1], "y": 0.5}],
            "metric": {"edge_image": "img.png"},
        });
        for (k, v) in extra.as_object().unwrap() {
            p["metric"][k] = v.clone();
        }
        let case = Case::json(&p);
        image::GrayImage::new(5, 4)
            .save(case.path("img.png"))
            .unwrap();
        case
    };
    let rect =
        |points: Value| json!({"kind": "rectangle", "lo": [0, 0], "hi": [4, 3], "points": points});
    let case = with_image(rect(json!([4, 5])), json!({}));
    let e = fails_with(&case, &[], "metric.edge_image");
    assert!(e.ends_with("the image is 5×4 pixels, so the domain needs points [5, 4] (one node per pixel), got [4, 5]"), "{e}");
    let case = with_image(rect(json!([5, 4])), json!({"edge_gain": -1}));
    let e = fails_with(&case, &[], "metric.edge_gain");
    assert!(
        e.ends_with("must be a non-negative finite number, got -1"),
        "{e}"
    );
    let case = with_image(rect(json!([5, 4])), json!({"edge_blur": 1000}));
    fails_with(&case, &[], "metric.edge_blur");
    // a metric is per node: the grid cannot be chosen from the data
    let case = with_image(
        json!({"kind": "rectangle", "lo": [0, 0], "hi": [4, 3]}),
        json!({}),
    );
    let e = fails_with(&case, &[], "metric");
    assert!(
        e.ends_with("is given per grid node, so the domain needs its node counts (points)"),
        "{e}"
    );
}
