//! N = SO(3): smooth orientation keyframe interpolation with nalgebra types at the boundary.
//! Distances use the metric of the embedding in R⁹: d² = ‖log(R₁ᵀR₂)‖²_F = 2θ².
//! Run: `cargo run --release -p eells --example so3_keyframes`.

use eells::{manifold::SO3, Grid, Problem};
use nalgebra::{Rotation3, Vector3};

fn main() -> Result<(), eells::Error> {
    let keys = [
        (0.0, Rotation3::identity()),
        (
            0.3,
            Rotation3::from_scaled_axis(Vector3::new(0.0, 0.0, 1.2)),
        ),
        (
            0.6,
            Rotation3::from_scaled_axis(Vector3::new(1.0, 0.5, 1.0)),
        ),
        (
            1.0,
            Rotation3::from_scaled_axis(Vector3::new(0.0, 2.5, 0.0)),
        ),
    ];
    let mut problem = Problem::new(Grid::interval(0.0, 1.0, 201)?, SO3::new()).weight(1e5);
    for (t, r) in &keys {
        problem = problem.sample([*t], SO3::from_rotation(r));
    }
    let spline = problem.fit()?;
    for (t, r) in &keys {
        let fitted = spline.eval(&[*t])?;
        println!(
            "key t = {t:.1}: fitted within {:.4}°",
            SO3::rotation_angle_degrees(&fitted, &SO3::from_rotation(r))
        );
    }
    for k in 0..=5 {
        let t = k as f64 / 5.0;
        let r = SO3::to_rotation(&spline.eval(&[t])?);
        let (axis, angle) = r
            .axis_angle()
            .map(|(a, g)| (a.into_inner(), g))
            .unwrap_or((Vector3::z(), 0.0));
        println!(
            "  R({t:.1}): {:6.2}° about ({:+.3}, {:+.3}, {:+.3})",
            angle.to_degrees(),
            axis.x,
            axis.y,
            axis.z
        );
    }
    Ok(())
}
