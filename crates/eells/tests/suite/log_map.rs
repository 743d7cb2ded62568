//! Log-map (intrinsic) second differences on flat N (`Differences::LogMap`, see the module
//! docs of `eells::energy`): checked against the Euclidean spline of the lifted angles, against
//! the embedded discretisation under refinement. Curved N: see `jumps`.

use eells::manifold::{Circle, Euclidean, Sphere, Torus};
use eells::{Differences, Grid, Metric, Problem, SolveReport};

/// A smooth angle field on [0, 1]² that crosses ±π (so that wrapping matters): 2.4 to 4.4 rad.
fn angle(x: f64, y: f64) -> f64 {
    2.4 + 1.3 * x + 0.7 * y * y
}

/// Wrapped difference of two angles, in (−π, π].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r - t
    } else {
        r
    }
}

/// Sample positions on the nodes of every grid with 4k + 1 points per axis.
fn sample_points() -> Vec<[f64; 2]> {
    let mut pts = Vec::new();
    for &x in &[0.0, 0.25, 0.5, 0.75, 1.0] {
        for &y in &[0.0, 0.5, 1.0] {
            // a sparse, irregular subset
            if ((x * 4.0) as usize + (y * 2.0) as usize) % 2 == 0 {
                pts.push([x, y]);
            }
        }
    }
    pts
}

/// A bump of Ω across x = 0.6 (an "edge"), on the grid's nodes.
fn edge_metric(grid: &Grid) -> Metric {
    let omega = (0..grid.len())
        .map(|k| {
            let x = grid.node(k)[0];
            1.0 + 50.0 * (-((x - 0.6) / 0.1).powi(2)).exp()
        })
        .collect();
    Metric::from_values(omega).unwrap()
}

fn circle_fit(grid: &Grid, differences: Differences, metric: Option<Metric>) -> Vec<f64> {
    let mut problem = Problem::new(grid.clone(), Circle::new())
        .differences(differences)
        .weight(1e3);
    for p in sample_points() {
        // angles handed over wrapped into (−π, π]: the lift must come from the solver
        problem = problem.sample(p, [wrap(angle(p[0], p[1]))]);
    }
    if let Some(m) = metric {
        problem = problem.metric(m);
    }
    let spline = problem.fit().unwrap();
    assert!(spline.report().converged(), "{:?}", spline.report().stop);
    spline
        .grid_values()
        .chunks(2)
        .map(|z| z[1].atan2(z[0]))
        .collect()
}

/// On S¹ with samples on grid nodes, the data term is wrap(θ_k − y)² and the log-map energy is
/// the Euclidean stencil of the lifted angle: the S¹ spline is *exactly* the Euclidean spline of
/// the lifted sample angles (an independent, linear solve), wrapped — with and without a metric.
#[test]
fn circle_log_map_spline_is_the_euclidean_spline_of_lifted_angles() {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [17, 13]).unwrap();
    for with_metric in [false, true] {
        let metric = with_metric.then(|| edge_metric(&grid));
        let s1 = circle_fit(&grid, Differences::LogMap, metric.clone());
        let mut lifted = Problem::new(grid.clone(), Euclidean::new(1)).weight(1e3);
        for p in sample_points() {
            lifted = lifted.sample(p, [angle(p[0], p[1])]);
        }
        if let Some(m) = metric {
            lifted = lifted.metric(m);
        }
        let lifted = lifted.fit().unwrap();
        let d = s1
            .iter()
            .zip(lifted.grid_values())
            .map(|(a, b)| wrap(a - b).abs())
            .fold(0.0, f64::max);
        // both solved to the default tolerance 1e-10 (largest change per step); the Euclidean
        // solve is exact up to round-off; 1e-8 leaves room for the last Newton step's size
        assert!(d < 1e-8, "metric {with_metric}: max angle difference {d}");
    }
}

/// Both discretisations are consistent with eq. 1: their splines differ by O(h²), so the
/// difference at the samples' nodes falls by about 4× per halving of h (here ≥ 3×).
#[test]
fn log_map_and_embedded_differences_agree_under_refinement() {
    let mut last = f64::INFINITY;
    let mut diffs = Vec::new();
    for n in [9usize, 17, 33] {
        let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap();
        let a = circle_fit(&grid, Differences::LogMap, None);
        let b = circle_fit(&grid, Differences::Embedded, None);
        let d = a
            .iter()
            .zip(&b)
            .map(|(x, y)| wrap(x - y).abs())
            .fold(0.0, f64::max);
        diffs.push(d);
        assert!(d > 0.0, "the two discretisations differ");
        assert!(d < last / 3.0, "n={n}: difference {d} after {last}");
        last = d;
    }
    eprintln!("max differences at n = 9, 17, 33: {diffs:?}");
}

fn torus_report(differences: Differences) -> SolveReport {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [15, 15]).unwrap();
    let mut problem = Problem::new(grid, Torus::new(2))
        .differences(differences)
        .weight(1e3);
    for p in sample_points() {
        problem = problem.sample(p, [wrap(angle(p[0], p[1])), wrap(-angle(p[1], p[0]) + 0.5)]);
    }
    problem.fit().unwrap().report().clone()
}

/// Tori (products of circles) take the option too, and converge.
#[test]
fn torus_takes_log_map_differences() {
    let r = torus_report(Differences::LogMap);
    assert!(r.converged(), "{:?}", r.stop);
    // a quadratic energy and a nearly quadratic data term: a handful of Newton steps
    assert!(r.iterations <= 6, "{} iterations", r.iterations);
}

/// S¹ written as `Sphere::new(1)` (natural coordinates (cos θ, sin θ)) is the circle: it takes
/// log-map differences too, with the same parallel frame and chart, and gives the circle's
/// spline (same iterates up to round-off; 1e-10 leaves room for a different order of sums).
#[test]
fn log_map_on_the_one_sphere_is_the_circle() {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [17, 17]).unwrap();
    let circle = circle_fit(&grid, Differences::LogMap, Some(edge_metric(&grid)));
    let mut problem = Problem::new(grid.clone(), Sphere::new(1))
        .differences(Differences::LogMap)
        .weight(1e3)
        .metric(edge_metric(&grid));
    for p in sample_points() {
        let a = angle(p[0], p[1]);
        problem = problem.sample(p, [a.cos(), a.sin()]);
    }
    let spline = problem.fit().unwrap();
    assert!(spline.report().converged(), "{:?}", spline.report().stop);
    let sphere: Vec<f64> = spline
        .grid_values()
        .chunks(2)
        .map(|z| z[1].atan2(z[0]))
        .collect();
    let worst = circle
        .iter()
        .zip(&sphere)
        .map(|(a, b)| wrap(a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-10, "largest difference {worst:e}");
}
