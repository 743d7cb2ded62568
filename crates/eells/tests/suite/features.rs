//! One test per library cell of the feature table in docs/features.md (named there), each
//! asserting a property with an independent reference: an affine map or a geodesic the spline
//! must reproduce, a closed-form scaling law, a known natural cubic spline value. The last
//! test checks that every cell of the table names a test that exists.

use std::f64::consts::PI;
use std::path::Path;

use eells::manifold::{Circle, Euclidean, Product, Sphere, Torus, SO3};
use eells::{Differences, Energy, Grid, Metric, Problem, Smoothing, Spline};
use nalgebra::{Rotation3, Vector3};

/// The distance of two angles on the circle.
fn angle_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
}

/// The largest difference (NaN anywhere fails: `f64::max` would skip it).
fn max_gap(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    assert!(a.iter().chain(b).all(|x| x.is_finite()), "{a:?} vs {b:?}");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn interval(points: usize) -> Grid {
    Grid::interval(0.0, 1.0, points).unwrap()
}

/// Fit `problem` through its data (the default in these tests: exact references).
fn through(problem: Problem) -> Spline {
    problem.smoothing(Smoothing::Interpolate).fit().unwrap()
}

// ---------------------------------------------------------------------------------------------
// Domains: affine data in R¹ are reproduced exactly (zero energy, zero misfit), and the
// multilinear interpolation between nodes is exact for affine maps.

#[test]
fn feature_interval_domain() {
    let f = |x: f64| 2.0 * x - 0.5;
    let mut p = Problem::new(interval(21), Euclidean::new(1));
    for x in [0.1, 0.45, 0.8] {
        p = p.sample([x], [f(x)]);
    }
    let s = through(p);
    for x in [0.0, 0.33, 1.0] {
        assert!((s.eval(&[x]).unwrap()[0] - f(x)).abs() < 1e-8);
    }
}

#[test]
fn feature_rectangle_domain() {
    let f = |x: f64, y: f64| 1.0 + x - 2.0 * y;
    let grid = Grid::rectangle([0.0, 0.0], [2.0, 1.0], [9, 7]).unwrap();
    let mut p = Problem::new(grid, Euclidean::new(1));
    for (x, y) in [(0.2, 0.1), (1.8, 0.2), (1.0, 0.9), (0.5, 0.6)] {
        p = p.sample([x, y], [f(x, y)]);
    }
    let s = through(p);
    for (x, y) in [(0.0, 0.0), (1.3, 0.45), (2.0, 1.0)] {
        assert!((s.eval(&[x, y]).unwrap()[0] - f(x, y)).abs() < 1e-7);
    }
}

#[test]
fn feature_circle_domain() {
    // data of cos 2πt at t = 0, 1/4, 1/2, 3/4: symmetric under t → 1 − t only on the
    // periodic domain (on [0, 1] the end t = 1 is free), so the spline must be too
    let mut p = Problem::new(Grid::circle(40).unwrap(), Euclidean::new(1));
    for k in 0..4 {
        let t = k as f64 / 4.0;
        p = p.sample([t], [(2.0 * PI * t).cos()]);
    }
    let s = through(p);
    for t in [0.1, 0.125, 0.3] {
        let (a, b) = (s.eval(&[t]).unwrap()[0], s.eval(&[1.0 - t]).unwrap()[0]);
        assert!((a - b).abs() < 1e-8, "{t}: {a} vs {b}");
    }
    // and it wraps: just below 1 it is close to its value at 0 (= 1, a datum)
    assert!((s.eval(&[0.999]).unwrap()[0] - 1.0).abs() < 1e-3);
}

#[test]
fn feature_cuboid_domain() {
    let f = |x: &[f64]| 0.5 + x[0] - x[1] + 2.0 * x[2];
    let grid = Grid::cuboid([0.0; 3], [1.0; 3], [5, 5, 5]).unwrap();
    let mut p = Problem::new(grid, Euclidean::new(1));
    for x in [
        [0.1, 0.1, 0.1],
        [0.9, 0.2, 0.3],
        [0.2, 0.8, 0.4],
        [0.3, 0.3, 0.9],
        [0.7, 0.6, 0.5],
    ] {
        p = p.sample(x, [f(&x)]);
    }
    let s = through(p);
    for x in [[0.5, 0.5, 0.5], [0.0, 1.0, 0.0], [0.95, 0.05, 0.6]] {
        assert!((s.eval(&x).unwrap()[0] - f(&x)).abs() < 1e-7);
    }
}

// ---------------------------------------------------------------------------------------------
// Manifolds: geodesic data give exactly the geodesic, extrapolation included (natural
// boundary conditions, eq. 2). Evaluated at grid nodes, where no interpolation enters.

#[test]
fn feature_euclidean_manifold() {
    let f = |x: f64| [1.0 - x, 3.0 * x, 0.25];
    let mut p = Problem::new(interval(41), Euclidean::new(3));
    for x in [0.25, 0.5, 0.75] {
        p = p.sample([x], f(x));
    }
    let s = through(p);
    assert!(max_gap(&s.eval(&[0.9]).unwrap(), &f(0.9)) < 1e-8);
}

#[test]
fn feature_sphere_manifold() {
    let at = |x: f64| {
        let a = (x - 0.25) * PI;
        [a.cos(), a.sin(), 0.0]
    };
    let mut p = Problem::new(interval(41), Sphere::new(2));
    for x in [0.25, 0.5, 0.75] {
        p = p.sample([x], at(x));
    }
    let s = through(p);
    for x in [0.0, 0.9, 1.0] {
        assert!(max_gap(&s.eval(&[x]).unwrap(), &at(x)) < 1e-6, "{x}");
    }
}

#[test]
fn feature_circle_manifold() {
    // 6 rad per unit: through ±π and on (1.2 rad between data, less than π: no ambiguity)
    let theta = |x: f64| 1.0 + 6.0 * x;
    let mut p = Problem::new(interval(51), Circle::new());
    for x in [0.0, 0.2, 0.4, 0.6, 0.8, 1.0] {
        p = p.sample([x], [theta(x)]);
    }
    let s = through(p);
    for x in [0.1, 0.4, 0.8] {
        assert!(angle_gap(s.eval(&[x]).unwrap()[0], theta(x)) < 1e-6, "{x}");
    }
}

#[test]
fn feature_torus_manifold() {
    let theta = |x: f64| [2.0 - 7.0 * x, 0.5 + 4.0 * x];
    let mut p = Problem::new(interval(51), Torus::new(2));
    for x in [0.0, 0.2, 0.4, 0.6, 0.8, 1.0] {
        p = p.sample([x], theta(x));
    }
    let s = through(p);
    let v = s.eval(&[0.7]).unwrap();
    let want = theta(0.7);
    assert!(angle_gap(v[0], want[0]) < 1e-6 && angle_gap(v[1], want[1]) < 1e-6);
}

/// exp(x ω̂) row-major, a one-parameter subgroup of SO(3).
fn subgroup(x: f64) -> [f64; 9] {
    let r = Rotation3::from_scaled_axis(Vector3::new(0.6, -1.0, 1.6) * x);
    let m = r.matrix();
    std::array::from_fn(|k| m[(k / 3, k % 3)])
}

#[test]
fn feature_so3_manifold() {
    let mut p = Problem::new(interval(41), SO3::new());
    for x in [0.2, 0.5, 0.8] {
        p = p.sample([x], subgroup(x));
    }
    let s = through(p);
    for x in [0.0, 0.65, 1.0] {
        assert!(max_gap(&s.eval(&[x]).unwrap(), &subgroup(x)) < 1e-6, "{x}");
    }
}

#[test]
fn feature_product_manifold() {
    // S² × R¹: a great circle and an affine map, natural coordinates concatenated (3 + 1)
    let at = |x: f64| {
        let a = 2.0 * x;
        [a.cos(), a.sin(), 0.0, 1.0 - 3.0 * x]
    };
    let manifold = Product::pair(Sphere::new(2), Euclidean::new(1));
    let mut p = Problem::new(interval(41), manifold);
    for x in [0.25, 0.5, 0.75] {
        p = p.sample([x], at(x));
    }
    let s = through(p);
    assert_eq!(s.manifold().natural_dim(), 4);
    assert!(max_gap(&s.eval(&[0.95]).unwrap(), &at(0.95)) < 1e-6);
}

#[cfg(feature = "mesh")]
#[test]
fn feature_mesh_manifold() {
    use eells::manifold::MeshSurface;
    use eells::TriangleMesh;
    // an icosphere read back from OBJ text, as a file would be, and four markers on it
    let ico = TriangleMesh::icosphere(2);
    let mut obj = String::new();
    for v in ico.vertices() {
        obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    for t in ico.triangles() {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let surface =
        std::sync::Arc::new(MeshSurface::new(TriangleMesh::parse_obj(&obj).unwrap()).unwrap());
    let snap = |d: [f64; 3]| surface.closest_point(d).position;
    let markers = [
        ([0.0, 0.0], snap([1.0, -0.3, 0.2])),
        ([1.0, 0.0], snap([0.6, 0.6, 0.1])),
        ([0.0, 1.0], snap([0.7, -0.2, 0.8])),
        ([1.0, 1.0], snap([0.3, 0.4, 0.9])),
    ];
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [7, 7]).unwrap();
    let shared: std::sync::Arc<dyn eells::Manifold> = surface.clone();
    // the surface is piecewise flat: the objective is not smooth enough for the default 1e-10
    // (the line search stops at changes of 1e-5); 1e-4 is far below the markers' 0.05
    let options = eells::SolverOptions {
        tolerance: 1e-4,
        ..Default::default()
    };
    let mut p = Problem::with_shared(grid, shared)
        .weight(1e4)
        .options(options);
    for (x, y) in markers {
        p = p.sample(x, y);
    }
    let s = p.fit().unwrap();
    assert!(s.report().converged(), "{:?}", s.report());
    // every grid value lies on the mesh, and the corners near their markers
    for v in s.grid_values_natural() {
        let on = surface.closest_point([v[0], v[1], v[2]]).position;
        assert!(max_gap(&v, &on) < 1e-9, "{v:?} is off the mesh");
    }
    for (x, y) in markers {
        assert!(max_gap(&s.eval(&x).unwrap(), &y) < 0.05);
    }
}

// ---------------------------------------------------------------------------------------------
// The metric of Appendix D.

/// Six noisy values on [0, 1] (a smoothing problem: the weight matters).
fn noisy(p: Problem) -> Problem {
    let ys = [0.1, 0.9, 0.4, 1.2, 0.3, 0.8];
    ys.iter()
        .enumerate()
        .fold(p, |p, (i, &y)| p.sample([(i as f64 + 0.5) / 6.0], [y]))
}

#[test]
fn feature_metric_values() {
    // constant Ω on an interval: the spline for (Ω, C) is the uniform one for C·Ω^(3/2)
    // (crate::energy::metric, "Constant Ω"), an exact identity of the discrete energies
    let (omega, c) = (4.0, 10.0);
    let n = 31;
    let with = noisy(Problem::new(interval(n), Euclidean::new(1)))
        .metric(Metric::from_values(vec![omega; n]).unwrap())
        .weight(c)
        .fit()
        .unwrap();
    let uniform = noisy(Problem::new(interval(n), Euclidean::new(1)))
        .weight(c * omega.powf(1.5))
        .fit()
        .unwrap();
    let plain = noisy(Problem::new(interval(n), Euclidean::new(1)))
        .weight(c)
        .fit()
        .unwrap();
    // 1e-9: two solves of the same linear system, round-off only
    assert!(max_gap(with.grid_values(), uniform.grid_values()) < 1e-9);
    assert!(max_gap(with.grid_values(), plain.grid_values()) > 1e-2);
}

/// A 12 × 6 image, dark in columns 0–5 and bright in 6–11, and a spline in R¹ that is 0 at
/// column 1 and 1 at column 10: the values at columns `cols`, on row 2.
fn across_edge(metric: Option<Metric>, cols: [usize; 2]) -> [f64; 2] {
    let grid = Grid::rectangle([0.0, 0.0], [11.0, 5.0], [12, 6]).unwrap();
    let mut p = Problem::new(grid, Euclidean::new(1)).weight(100.0);
    if let Some(m) = metric {
        p = p.metric(m);
    }
    for j in 0..6 {
        p = p
            .sample([1.0, j as f64], [0.0])
            .sample([10.0, j as f64], [1.0]);
    }
    let s = p.fit().unwrap();
    cols.map(|i| s.eval(&[i as f64, 2.0]).unwrap()[0])
}

#[test]
fn feature_metric_edge_image() {
    let image: Vec<f64> = (0..72)
        .map(|k| if k % 12 >= 6 { 1.0 } else { 0.0 })
        .collect();
    let edges = Metric::from_gradients(
        12,
        6,
        &[&image],
        Metric::DEFAULT_EDGE_GAIN,
        Metric::DEFAULT_EDGE_BLUR,
    )
    .unwrap();
    let [l0, r0] = across_edge(None, [3, 8]);
    let [l1, r1] = across_edge(Some(edges), [3, 8]);
    // uniform: a ramp (about 2/9 and 7/9); edges: flat on each side, the change at the edge
    assert!(l0 > 0.1 && r0 < 0.9, "{l0} {r0}");
    assert!(l1 < 0.5 * l0 && 1.0 - r1 < 0.5 * (1.0 - r0), "{l1} {r1}");
}

// ---------------------------------------------------------------------------------------------
// Options.

/// Three values on [0, 1] whose natural cubic spline is known in closed form.
fn peak(energy: Energy) -> f64 {
    let p = Problem::new(interval(41), Euclidean::new(1))
        .energy(energy)
        .sample([0.0], [0.0])
        .sample([0.5], [1.0])
        .sample([1.0], [0.0]);
    through(p).eval(&[0.25]).unwrap()[0]
}

#[test]
fn feature_energy() {
    // harmonic: piecewise linear, exactly 1/2 at a node; Eells: the natural cubic through
    // (0, 0), (1/2, 1), (1, 0), which is 11/16 at 1/4 (second-order discretisation: h² ≈ 6e-4)
    assert!((peak(Energy::Harmonic) - 0.5).abs() < 1e-6);
    assert!((peak(Energy::Eells) - 11.0 / 16.0).abs() < 5e-3);
}

#[test]
fn feature_differences() {
    let theta = |x: f64| [3.0 - 8.0 * x, -1.0 + 5.0 * x];
    let fit = |d| {
        let mut p = Problem::new(interval(41), Torus::new(2)).differences(d);
        for x in [0.0, 0.25, 0.5, 0.75, 1.0] {
            p = p.sample([x], theta(x));
        }
        through(p)
    };
    let log = fit(Differences::LogMap);
    let embedded = fit(Differences::Embedded);
    for s in [&log, &embedded] {
        let v = s.eval(&[0.6]).unwrap();
        assert!(angle_gap(v[0], theta(0.6)[0]) < 1e-6);
        assert!(angle_gap(v[1], theta(0.6)[1]) < 1e-6);
    }
    // on a flat manifold the log-map energy is quadratic in the lifted angles
    assert!(log.report().iterations <= 3, "{}", log.report().iterations);
}

#[test]
fn feature_smoothing_forms() {
    let fit = |s: Option<Smoothing>, c: Option<f64>| {
        let mut p = noisy(Problem::new(interval(41), Euclidean::new(1)));
        if let Some(s) = s {
            p = p.smoothing(s);
        }
        if let Some(c) = c {
            p = p.weight(c);
        }
        p.fit().unwrap()
    };
    let exact = fit(Some(Smoothing::Interpolate), None);
    assert!(exact.smoothing().max_residual < 1e-8);
    let (tight, loose) = (
        fit(Some(Smoothing::Lambda(1e-6)), None),
        fit(Some(Smoothing::Lambda(1e-2)), None),
    );
    assert!(tight.report().misfit < loose.report().misfit);
    // a λ is a weight C: refitting with the C it chose gives the same spline
    let again = fit(None, Some(loose.smoothing().weight));
    assert!(max_gap(again.grid_values(), loose.grid_values()) < 1e-9);
    let auto = fit(None, None);
    let edf = auto.smoothing().edf;
    // between the straight line's 2 (less a little on the grid) and interpolation's 6
    assert!(
        auto.smoothing().gcv.is_some() && edf > 1.5 && edf < 6.0,
        "{edf}"
    );
}

#[test]
fn feature_sample_weights() {
    // a datum of weight 0 is ignored: the spline is the one without it
    let base = noisy(Problem::new(interval(41), Euclidean::new(1))).weight(50.0);
    let without = base.clone().fit().unwrap();
    let with = base.weighted_sample([0.6], [40.0], 0.0).fit().unwrap();
    assert!(max_gap(with.grid_values(), without.grid_values()) < 1e-12);
    let heavy = noisy(Problem::new(interval(41), Euclidean::new(1)))
        .weight(50.0)
        .weighted_sample([0.6], [40.0], 1.0)
        .fit()
        .unwrap();
    assert!(heavy.eval(&[0.6]).unwrap()[0] > 5.0);
}

#[test]
fn feature_grid_from_data() {
    let xs = [0.0, 0.1, 0.35, 0.6, 1.0];
    let mut p = Problem::new(interval(2), Sphere::new(2)).grid_from_data();
    for &x in &xs {
        let a: f64 = 2.5 * x;
        p = p.sample([x], [a.cos(), a.sin(), 0.0]);
    }
    let s = p.smoothing(Smoothing::Interpolate).fit().unwrap();
    let report = s.grid_report();
    assert!(report.from_data);
    // at least 3 nodes per gap between data, and the estimated error within its target
    assert!(report.points[0] > 3 * (xs.len() - 1), "{:?}", report.points);
    assert!(report.discretisation_error.unwrap() <= report.target.unwrap());
}

// ---------------------------------------------------------------------------------------------
// The table itself.

/// Every cell of docs/features.md names a test (in backticks) that exists: a library cell a
/// `fn` in crates/eells/tests/suite, a CLI cell one in crates/eells-cli/tests/suite, a Python
/// cell a `def` in python/tests (a cell may name several, and say what work adds it).
#[test]
fn feature_table_names_tests_that_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let table = std::fs::read_to_string(root.join("docs/features.md")).unwrap();
    let sources = |dir: &str, ext: &str| -> String {
        let mut all = String::new();
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == ext) {
                all += &std::fs::read_to_string(p).unwrap();
            }
        }
        all
    };
    let columns = [
        (sources("crates/eells/tests/suite", "rs"), "fn "),
        (sources("crates/eells-cli/tests/suite", "rs"), "fn "),
        (sources("python/tests", "py"), "def "),
    ];
    let mut rows = 0;
    for line in table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.contains("---"))
    {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 5 || cells[1] == "feature" {
            continue;
        }
        rows += 1;
        for (cell, (source, def)) in cells[2..5].iter().zip(&columns) {
            // `API · `test`, `test``: the tests are the names after the last " · "
            let tests = cell.rsplit(" · ").next().unwrap_or("");
            let names: Vec<&str> = if cell.contains(" · ") {
                tests.split('`').skip(1).step_by(2).collect()
            } else {
                Vec::new()
            };
            assert!(!names.is_empty(), "{}: a cell without a test", cells[1]);
            for name in names {
                let name = name.trim_end_matches("()");
                assert!(
                    source.contains(&format!("{def}{name}(")),
                    "{}: no test {name}",
                    cells[1]
                );
            }
        }
    }
    assert!(rows >= 18, "{rows} rows");
}

/// A fit stopped by its iteration cap is not converged and says so in its warnings, with the
/// stop, the Newton steps and the gradient norm (the line every front end prints).
#[test]
fn feature_not_converged_warns() {
    let s = Problem::new(
        Grid::interval(0.0, 1.0, 41).unwrap(),
        eells::manifold::Sphere::new(2),
    )
    .weight(1e4)
    .sample([0.1], [1.0, 0.0, 0.0])
    .sample([0.5], [0.0, 1.0, 0.0])
    .sample([0.9], [0.0, 0.0, 1.0])
    .options(eells::SolverOptions {
        max_iterations: 1,
        ..Default::default()
    })
    .fit()
    .unwrap();
    assert!(!s.report().converged());
    let w = s.warnings();
    let line = w
        .iter()
        .find(|l| l.starts_with("the fit did not converge"))
        .unwrap_or_else(|| panic!("{w:?}"));
    assert!(
        line.contains("stopped by max_iterations after 1 Newton steps, gradient norm"),
        "{line}"
    );
}
