//! Profiling helper: a square → S² fit with 4 markers (`profile_square N [amd|nd]`), used with
//! perf and to compare orderings.
use eells::{manifold::Sphere, solver::Ordering, Grid, Problem, SolverOptions};
fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(52);
    let ordering = match args.next().as_deref() {
        Some("amd") => Ordering::Amd,
        _ => Ordering::NestedDissection,
    };
    let s = 0.5f64.sqrt();
    let p = Problem::new(
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap(),
        Sphere::new(2),
    )
    .weight(1e4)
    .sample([0.25, 0.25], [s, -s, 0.0])
    .sample([0.75, 0.25], [s, s, 0.0])
    .sample([0.25, 0.75], [s, -0.5, 0.5])
    .sample([0.75, 0.75], [s, 0.5, 0.5])
    .options(SolverOptions {
        ordering,
        ..Default::default()
    });
    let t = std::time::Instant::now();
    let sp = p.fit().unwrap();
    println!(
        "{n}x{n} {ordering:?}: {:?} {} iterations, objective {:.12}",
        t.elapsed(),
        sp.report().iterations,
        sp.report().objective
    );
}
