//! N = R³ × SO(3): rigid-body poses (position and orientation) along a path.
//! Run: `cargo run --release -p eells --example product_poses`.

use eells::{
    manifold::{Euclidean, Product, SO3},
    Grid, Problem,
};
use nalgebra::{Rotation3, Vector3};

fn main() -> Result<(), eells::Error> {
    let keys = [
        (0.1, [0.0, 0.0, 0.0], Vector3::new(0.0, 0.0, 0.0)),
        (0.4, [1.0, 0.5, 0.0], Vector3::new(0.0, 0.0, 1.5)),
        (0.7, [2.0, 0.0, 0.5], Vector3::new(0.8, 0.0, 2.5)),
        (0.9, [2.5, -0.5, 1.0], Vector3::new(1.2, 0.3, 3.0)),
    ];
    let pose = Product::pair(Euclidean::new(3), SO3::new());
    let mut problem = Problem::new(Grid::interval(0.0, 1.0, 101)?, pose).weight(1e4);
    for (t, p, w) in &keys {
        let r = SO3::from_rotation(&Rotation3::from_scaled_axis(*w));
        problem = problem.sample([*t], [p.as_slice(), &r].concat());
    }
    let spline = problem.fit()?;
    println!(
        "{} (12 numbers per pose: position, then the rotation matrix row by row)",
        spline.manifold().name()
    );
    for k in 0..=5 {
        let t = k as f64 / 5.0;
        let v = spline.eval(&[t])?;
        let angle = SO3::to_rotation(&v[3..]).angle().to_degrees();
        println!(
            "  t = {t:.1}: position ({:+.3}, {:+.3}, {:+.3}), rotation angle {angle:6.2}°",
            v[0], v[1], v[2]
        );
    }
    Ok(())
}
