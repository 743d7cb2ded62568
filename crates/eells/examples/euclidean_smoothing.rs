//! N = R¹: the natural cubic smoothing spline, with its linear extension beyond the data.
//! Run: `cargo run --release -p eells --example euclidean_smoothing`.

use eells::{manifold::Euclidean, Grid, Problem};

fn main() -> Result<(), eells::Error> {
    let xs = [0.15, 0.3, 0.42, 0.55, 0.71, 0.85];
    let mut problem = Problem::new(Grid::interval(0.0, 1.0, 401)?, Euclidean::new(1)).weight(1e3);
    for x in xs {
        problem = problem.sample([x], [(2.0 * std::f64::consts::PI * x).sin()]);
    }
    let spline = problem.fit()?;
    println!(
        "energy ∫f''² = {:.4}, misfit = {:.3e}",
        spline.report().energy,
        spline.report().misfit
    );
    for x in [0.0, 0.05, 0.1, 0.5, 0.9, 0.95, 1.0] {
        println!("  f({x:.2}) = {:+.5}", spline.eval(&[x])?[0]);
    }
    // beyond the data the spline is a straight line: equal differences
    let d1 = spline.eval(&[0.05])?[0] - spline.eval(&[0.0])?[0];
    let d2 = spline.eval(&[0.1])?[0] - spline.eval(&[0.05])?[0];
    println!("linear extension: {d1:.6} vs {d2:.6}");
    Ok(())
}
