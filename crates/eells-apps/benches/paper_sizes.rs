//! The problem sizes of the paper's Sec. 4.5 table, end to end through the public API.
//!
//! | paper problem | here |
//! |---|---|
//! | line, 105 points | [0, 1] → S², 105 nodes, 6 markers (Fig. 2) |
//! | Lena 118 / 726 / 2.7k | [0, 1]² → S², 11², 27², 52² nodes, 4 markers (Fig. 4) |
//! | flower 14k | 133 × 100 image grid → S¹ (hue), 2 % of the pixels as data (Fig. 7) |
//!
//! Run: `cargo bench -p eells-apps --bench paper_sizes`. Besides criterion's timings it prints the
//! Newton iterations of each case (on its grid, on the coarser grids of the coarse-to-fine
//! start, and of the free solution) and the time per iteration. The same problems, with the
//! solver's time split and peak memory, and the megapixel grids: `eells bench`.

use criterion::{criterion_group, criterion_main, Criterion};
use eells::Problem;
use eells_apps::datasets::problems::{hue, line, square};
use std::time::Instant;

fn bench(c: &mut Criterion) {
    let cases: Vec<(&str, Problem)> = vec![
        ("line_105_S2", line(105)),
        ("square_118_S2", square(11)),
        ("square_726_S2", square(27)),
        ("square_2.7k_S2", square(52)),
        ("hue_14k_S1", hue(133, 100, 266)),
    ];
    let mut group = c.benchmark_group("paper_sizes");
    group.sample_size(10);
    for (name, problem) in &cases {
        let t = Instant::now();
        let s = problem.fit().unwrap();
        let dt = t.elapsed().as_secs_f64();
        let r = s.report();
        println!(
            "{name}: {} nodes, {} Newton iterations (+{} on coarser grids, +{} free), converged {}, one run {:.4} s, {:.4} s per iteration",
            problem.grid().len(),
            r.iterations,
            r.coarse_iterations,
            r.free_iterations,
            r.converged(),
            dt,
            dt / (r.iterations + r.coarse_iterations + r.free_iterations) as f64
        );
        group.bench_function(*name, |b| b.iter(|| problem.fit().unwrap()));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
