//! The conformal input metric Ω·δ of Appendix D: scaling, reparametrisation and edges.

use eells::manifold::{Circle, Sphere};
use eells::{Grid, Metric, Problem};

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// A constant Ω on a rectangle multiplies every Eells term by Ω^{m/2−2} = Ω^{-1}: the spline
/// for (Ω, C) is exactly the uniform spline for C·Ω, and the energy is Ω^{-1} times as large.
#[test]
fn constant_metric_on_rectangle_rescales_the_weight() {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 0.8], [17, 13]).unwrap();
    let omega = 3.5;
    let c = 200.0;
    let base = |weight: f64| {
        Problem::new(grid.clone(), Sphere::new(2))
            .weight(weight)
            .sample([0.2, 0.2], [1.0, 0.0, 0.0])
            .sample([0.8, 0.3], [0.0, 1.0, 0.0])
            .sample([0.5, 0.7], [0.0, 0.0, 1.0])
            .sample([0.3, 0.6], [0.6, 0.0, 0.8])
    };
    let metric = Metric::from_values(vec![omega; grid.len()]).unwrap();
    let with = base(c).metric(metric).fit().unwrap();
    let without = base(c * omega).fit().unwrap();
    let d = max_diff(with.grid_values(), without.grid_values());
    assert!(d < 1e-8, "max difference {d}");
    let e_with = base(c)
        .metric(Metric::from_values(vec![omega; grid.len()]).unwrap())
        .objective(without.grid_values())
        .unwrap()
        .energy;
    let e_without = base(c).objective(without.grid_values()).unwrap().energy;
    assert!((e_with * omega - e_without).abs() < 1e-12 * e_without.max(1.0));
}

/// On an interval (m = 1) the factor is Ω^{1/2−2}: Ω constant ⇔ C·Ω^{3/2}.
#[test]
fn constant_metric_on_interval_rescales_the_weight() {
    let grid = Grid::interval(0.0, 1.0, 81).unwrap();
    let omega: f64 = 2.0;
    let base = |weight: f64| {
        Problem::new(grid.clone(), Circle::new())
            .weight(weight)
            .sample([0.1], [0.0])
            .sample([0.4], [2.0])
            .sample([0.9], [-2.5])
    };
    let with = base(50.0)
        .metric(Metric::from_values(vec![omega; grid.len()]).unwrap())
        .fit()
        .unwrap();
    let without = base(50.0 * omega.powf(1.5)).fit().unwrap();
    let d = max_diff(with.grid_values(), without.grid_values());
    assert!(d < 1e-8, "max difference {d}");
}

/// A 1-D metric Ω(x) = (1 + x)² on [0, 1] makes arc length s = x + x²/2 ∈ [0, 1.5]: the spline
/// equals the uniform spline on [0, 1.5] with the data moved to s(x_i), at corresponding
/// points, up to the discretisation error (which shrinks with refinement).
#[test]
fn interval_metric_is_arc_length_reparametrisation() {
    let s = |x: f64| x + 0.5 * x * x;
    let xs = [0.1, 0.35, 0.6, 0.85];
    let ys = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.6, 0.8],
        [-0.6, 0.0, 0.8],
    ];
    let c = 1e3;
    let mut errors = Vec::new();
    for n in [101usize, 201, 401] {
        let grid = Grid::interval(0.0, 1.0, n).unwrap();
        let omega: Vec<f64> = (0..n).map(|k| (1.0 + grid.node(k)[0]).powi(2)).collect();
        let mut warped = Problem::new(grid, Sphere::new(2))
            .weight(c)
            .metric(Metric::from_values(omega).unwrap());
        let m = (1.5 * (n - 1) as f64).round() as usize + 1;
        let mut uniform =
            Problem::new(Grid::interval(0.0, 1.5, m).unwrap(), Sphere::new(2)).weight(c);
        for (x, y) in xs.iter().zip(&ys) {
            warped = warped.sample([*x], y);
            uniform = uniform.sample([s(*x)], y);
        }
        let (a, b) = (warped.fit().unwrap(), uniform.fit().unwrap());
        let mut err = 0.0f64;
        for i in 0..=100 {
            let x = i as f64 / 100.0;
            let ya = a.eval(&[x]).unwrap();
            let yb = b.eval(&[s(x).min(1.5)]).unwrap();
            err = err.max(max_diff(&ya, &yb));
        }
        errors.push(err);
    }
    eprintln!("max difference at corresponding points, n = 101, 201, 401: {errors:?}");
    // the two discretisations converge to the same continuous spline
    assert!(errors[2] < 1e-4, "{errors:?}");
    assert!(
        errors[2] < 0.2 * errors[0],
        "no O(h²) convergence: {errors:?}"
    );
}

/// A large Ω on a band across the domain makes the band long in the metric: the spline can
/// change its value across it and stays flat on both sides.
#[test]
fn large_metric_across_a_band_lets_the_spline_jump() {
    let n = 41;
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap();
    let band = |x: f64| (x - 0.5).abs() < 0.06;
    let omega: Vec<f64> = (0..grid.len())
        .map(|k| if band(grid.node(k)[0]) { 400.0 } else { 1.0 })
        .collect();
    let fit = |metric: Option<&Vec<f64>>| {
        let mut p = Problem::new(grid.clone(), Circle::new()).weight(1e4);
        for y in [0.2, 0.5, 0.8] {
            p = p.sample([0.2, y], [0.0]).sample([0.8, y], [1.5]);
        }
        if let Some(o) = metric {
            p = p.metric(Metric::from_values(o.clone()).unwrap());
        }
        p.fit().unwrap()
    };
    let jump = |spline: &eells::Spline| {
        // change of the hue across the band relative to the change between the data columns
        let h = |x: f64| spline.eval(&[x, 0.5]).unwrap()[0];
        (h(0.575) - h(0.425)) / (h(0.8) - h(0.2))
    };
    let (uniform, edged) = (jump(&fit(None)), jump(&fit(Some(&omega))));
    eprintln!("relative jump across the band: uniform {uniform:.3}, metric {edged:.3}");
    assert!(uniform < 0.45, "uniform {uniform}");
    assert!(edged > 0.9, "metric {edged}");
}

#[test]
fn metric_of_the_wrong_length_is_an_error() {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [5, 4]).unwrap();
    let err = Problem::new(grid, Circle::new())
        .sample([0.5, 0.5], [1.0])
        .metric(Metric::from_values(vec![1.0; 19]).unwrap())
        .fit()
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("metric: needs one value per grid node (20), got 19"),
        "{err}"
    );
}
