//! Profiling helper: one 2.7k-node square → S² fit repeated (used with perf/callgrind).
use eells::{manifold::Sphere, Grid, Problem};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(52);
    let s = 0.5f64.sqrt();
    let p = Problem::new(
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap(),
        Sphere::new(2),
    )
    .weight(1e4)
    .sample([0.25, 0.25], [s, -s, 0.0])
    .sample([0.75, 0.25], [s, s, 0.0])
    .sample([0.25, 0.75], [s, -0.5, 0.5])
    .sample([0.75, 0.75], [s, 0.5, 0.5]);
    let t = std::time::Instant::now();
    let sp = p.fit().unwrap();
    println!(
        "{n}x{n}: {:?} {} iterations",
        t.elapsed(),
        sp.report().iterations
    );
}
