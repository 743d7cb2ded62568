//! Profiling helper: the 14k-node hue problem of the benchmark (133 × 100 grid → S¹).
use eells::{manifold::Sphere, Grid, Problem};
fn main() {
    let (w, h) = (133usize, 100usize);
    let mut p = Problem::new(
        Grid::rectangle([0.0, 0.0], [1.0, 0.75], [w, h]).unwrap(),
        Sphere::new(1),
    )
    .weight(1e3);
    let mut state = 12345u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..(w * h) / 50 {
        let (x, y) = (next(), 0.75 * next());
        let angle = 6.0 * x + 2.0 * (3.0 * y).sin();
        p = p.sample([x, y], [angle.cos(), angle.sin()]);
    }
    for init in [eells::Init::Auto, eells::Init::FreeSolution] {
        let q = p.clone().options(eells::SolverOptions {
            init,
            ..Default::default()
        });
        let t = std::time::Instant::now();
        let s = q.fit().unwrap();
        println!(
            "{init:?}: {:?} {} iterations, objective {}",
            t.elapsed(),
            s.report().iterations,
            s.report().objective
        );
    }
}
