//! N = (S¹)³: joint angles of a three-link arm over a 2-D task space (Sec. 4.2), where one
//! joint turns through ±π between the left and right half of the workspace.
//! Run: `cargo run --release -p eells --example torus_postures`.

use eells::{manifold::Torus, Grid, Problem};
use std::f64::consts::PI;

fn main() -> Result<(), eells::Error> {
    let grid = Grid::rectangle([-1.0, 0.0], [1.0, 1.0], [41, 21])?;
    let mut problem = Problem::new(grid, Torus::new(3)).weight(1e3);
    // postures bent to the right for x > 0, to the left for x < 0
    for (x, y) in [
        (-0.8, 0.3),
        (-0.4, 0.7),
        (-0.2, 0.2),
        (0.2, 0.2),
        (0.4, 0.7),
        (0.8, 0.3),
    ] {
        let side = if x > 0.0 { 1.0 } else { -1.0 };
        let base = if x > 0.0 { 3.0 } else { -3.0 }; // 3.0 and −3.0: 0.28 rad apart across ±π
        problem = problem.sample([x, y], [base - 0.2 * y, side * (1.2 - y), side * 0.6]);
    }
    let spline = problem.fit()?;
    let r = spline.report();
    println!(
        "energy {:.3}, misfit {:.2e}, {} iterations, converged {}",
        r.energy,
        r.misfit,
        r.iterations,
        r.converged()
    );
    for x in [-0.8, -0.4, -0.1, 0.0, 0.1, 0.4, 0.8] {
        let q = spline.eval(&[x, 0.5])?;
        println!(
            "  q({x:+.1}, 0.5) = ({:+.3}, {:+.3}, {:+.3})  [first joint {:+.1}°]",
            q[0],
            q[1],
            q[2],
            q[0] * 180.0 / PI
        );
    }
    Ok(())
}
