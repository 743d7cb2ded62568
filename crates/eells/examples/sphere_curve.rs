//! A smooth curve on the sphere S² through six directions (Fig. 2 of the paper), compared with
//! the harmonic (piecewise geodesic) curve. Run: `cargo run --release -p eells --example sphere_curve`.

use eells::{manifold::Sphere, Energy, Grid, Problem};
use eells_apps::datasets::FIGURE2_MARKERS;

fn main() -> Result<(), eells::Error> {
    for energy in [Energy::Eells, Energy::Harmonic] {
        let mut problem = Problem::new(Grid::interval(0.0, 1.0, 201)?, Sphere::new(2))
            .energy(energy)
            .weight(1e4);
        for (t, y) in FIGURE2_MARKERS {
            problem = problem.sample([t], y);
        }
        let spline = problem.fit()?;
        let r = spline.report();
        println!(
            "{energy:?}: energy {:.4}, misfit {:.2e}, {} Newton iterations, converged {}",
            r.energy,
            r.misfit,
            r.iterations,
            r.converged()
        );
        for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let y = spline.eval(&[t])?;
            println!("  Ψ({t:.2}) = ({:+.4}, {:+.4}, {:+.4})", y[0], y[1], y[2]);
        }
    }
    Ok(())
}
