//! N = S¹ with values as angles: a periodic hue-like signal crossing ±π without a jump.
//! Run: `cargo run --release -p eells --example circle_angles`.

use eells::{manifold::Circle, Grid, Problem};

fn main() -> Result<(), eells::Error> {
    // angles given in any range: 3.0 and −2.9 are 0.38 rad apart across ±π
    let data = [(0.1, 2.2), (0.3, 3.0), (0.5, -2.9), (0.7, -2.0), (0.9, 7.5)];
    let mut problem = Problem::new(Grid::interval(0.0, 1.0, 201)?, Circle::new()).weight(1e4);
    for (t, a) in data {
        problem = problem.sample([t], [a]);
    }
    let spline = problem.fit()?;
    for k in 0..=10 {
        let t = k as f64 / 10.0;
        println!("  θ({t:.1}) = {:+.4} rad", spline.eval(&[t])?[0]);
    }
    Ok(())
}
