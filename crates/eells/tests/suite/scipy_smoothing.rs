//! 1-D Euclidean splines against scipy's natural cubic smoothing spline.
//!
//! `scripts/scipy_fixtures.py` fits `scipy.interpolate.make_smoothing_spline(x, y, lam=1/C)`
//! (the minimiser of ∫ f''² + C Σ (y_i − f(x_i))², our objective divided by C) and extends it
//! linearly beyond the data, as natural boundary conditions require. Our grid solution is a
//! second-order finite-difference discretisation, so it must converge to scipy's at rate h²:
//! the test measures the error over five grid halvings (201 … 3201 nodes), the observed order
//! (least-squares slope), and bounds the error at the finest grid.

use eells::{manifold::Euclidean, Grid, Problem};
use serde::Deserialize;

#[derive(Deserialize)]
#[allow(dead_code)]
struct Fixture {
    cases: Vec<Case>,
}

#[derive(Deserialize)]
#[allow(dead_code)]
struct Case {
    name: String,
    lo: f64,
    hi: f64,
    weight: f64,
    dim: usize,
    x: Vec<f64>,
    y: Vec<Vec<f64>>,
    eval_x: Vec<f64>,
    eval_y: Vec<Vec<f64>>,
    energy: f64,
    misfit: f64,
}

fn fixture() -> Fixture {
    let text = include_str!("../fixtures/smoothing_spline_1d.json");
    serde_json::from_str(text).expect("fixture parses")
}

/// Max abs error over the fixture's eval points, relative to the data's range, plus the
/// relative errors of energy and misfit.
fn errors(case: &Case, points: usize) -> (f64, f64, f64) {
    let grid = Grid::interval(case.lo, case.hi, points).unwrap();
    let mut problem = Problem::new(grid, Euclidean::new(case.dim)).weight(case.weight);
    for (x, y) in case.x.iter().zip(&case.y) {
        problem = problem.sample([*x], y);
    }
    let spline = problem.fit().unwrap();
    assert!(spline.report().converged(), "{}: not converged", case.name);
    let range = case
        .eval_y
        .iter()
        .flatten()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    let mut err = 0.0f64;
    for (x, y) in case.eval_x.iter().zip(&case.eval_y) {
        let v = spline.eval(&[*x]).unwrap();
        for (a, b) in v.iter().zip(y) {
            err = err.max((a - b).abs() / range);
        }
    }
    let r = spline.report();
    (
        err,
        (r.energy - case.energy).abs() / case.energy,
        (r.misfit - case.misfit).abs() / case.misfit,
    )
}

#[test]
fn euclidean_1d_splines_converge_to_scipy_at_second_order() {
    // The error has a part that oscillates with the data's positions inside their grid cells,
    // so single halvings can stall; the least-squares slope over four halvings is the order.
    // From about 3201 nodes on, round-off sets a floor: grid values carry a relative error of
    // 1e-16, so second differences carry 1e-16/h², and the weakly determined tilt of the
    // smoothest case (C = 10) is only fixed to ~2e-7. The order is therefore measured on
    // 201…1601 nodes and the absolute bounds are checked at 3201.
    let sizes = [201usize, 401, 801, 1601, 3201];
    for case in fixture().cases {
        let runs: Vec<(f64, f64, f64)> = sizes.iter().map(|&n| errors(&case, n)).collect();
        let xs: Vec<f64> = sizes[..4].iter().map(|&n| -((n - 1) as f64).ln()).collect();
        let ys: Vec<f64> = runs[..4].iter().map(|r| r.0.ln()).collect();
        let (mx, my) = (xs.iter().sum::<f64>() / 4.0, ys.iter().sum::<f64>() / 4.0);
        let order = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx) * (x - mx)).sum::<f64>();
        let (e, en, mi) = runs[4];
        println!(
            "{:14} errors {:?}, order {order:.2}, energy {en:.1e}, misfit {mi:.1e}",
            case.name,
            runs.iter()
                .map(|r| format!("{:.1e}", r.0))
                .collect::<Vec<_>>()
        );
        // second order with a position-dependent oscillation: measured 1.70 … 2.3; a first-order
        // scheme (e.g. k-nearest-neighbour data weights) gives about 1
        assert!(order > 1.6, "{}: observed order {order}", case.name);
        // at h = (hi − lo)/3200 second order leaves at most a few 1e-6 of the data's range
        assert!(
            e < 2e-5,
            "{}: max relative error {e} at 3201 points",
            case.name
        );
        // energy and misfit are sums over the grid of the discrete solution; measured worst
        // cases at 3201 nodes: energy 3.3e-4 (wide_domain), misfit 5e-5
        assert!(en < 1e-3, "{}: energy relative error {en}", case.name);
        assert!(mi < 1e-4, "{}: misfit relative error {mi}", case.name);
    }
}
