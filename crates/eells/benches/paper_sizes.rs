//! The problem sizes of the paper's Sec. 4.5 table, end to end through the public API.
//!
//! | paper problem | here |
//! |---|---|
//! | line, 105 points | [0, 1] → S², 105 nodes, 6 markers (Fig. 2) |
//! | Lena 118 / 726 / 2.7k | [0, 1]² → S², 11², 27², 52² nodes, 4 markers (Fig. 4) |
//! | flower 14k | 133 × 100 image grid → S¹ (hue), 2 % of the pixels as data (Fig. 7) |
//!
//! Run: `cargo bench -p eells --bench paper_sizes`. Besides criterion's timings it prints the
//! Newton iterations of each case and the time per iteration (median / (iterations + 1 free
//! solve)).

use criterion::{criterion_group, criterion_main, Criterion};
use eells::datasets::{square_markers, FIGURE2_MARKERS};
use eells::{manifold::Sphere, Grid, Problem};
use std::time::Instant;

fn line() -> Problem {
    let mut p = Problem::new(Grid::interval(0.0, 1.0, 105).unwrap(), Sphere::new(2)).weight(1e4);
    for (t, y) in FIGURE2_MARKERS {
        p = p.sample([t], y);
    }
    p
}

fn square(n: usize) -> Problem {
    let mut p = Problem::new(
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap(),
        Sphere::new(2),
    )
    .weight(1e4);
    for (x, y) in square_markers() {
        p = p.sample(x, y);
    }
    p
}

/// A smooth hue field with a wrap through red, sampled at 2 % of a 133 × 100 grid.
fn hue() -> Problem {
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
    p
}

fn bench(c: &mut Criterion) {
    let cases: Vec<(&str, Problem)> = vec![
        ("line_105_S2", line()),
        ("square_118_S2", square(11)),
        ("square_726_S2", square(27)),
        ("square_2.7k_S2", square(52)),
        ("hue_14k_S1", hue()),
    ];
    let mut group = c.benchmark_group("paper_sizes");
    group.sample_size(10);
    for (name, problem) in &cases {
        let t = Instant::now();
        let s = problem.fit().unwrap();
        let dt = t.elapsed().as_secs_f64();
        let r = s.report();
        println!(
            "{name}: {} nodes, {} Newton iterations (+{} free), converged {}, one run {:.4} s, {:.4} s per iteration",
            problem.grid().len(),
            r.iterations,
            r.free_iterations,
            r.converged,
            dt,
            dt / (r.iterations + r.free_iterations) as f64
        );
        group.bench_function(*name, |b| b.iter(|| problem.fit().unwrap()));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
