//! Time eells' numeric Cholesky factorisation + solve on a system exported by
//! `eells bench --export-matrix` (the counterpart of `scripts/cholmod_compare.py`):
//!
//! `cargo run --release -p eells --example factor_system -- DIR/system_250000.mtx 500 500 [REPEAT]`
//!
//! NX NY give the grid (for the nested-dissection ordering eells uses on rectangles; the block
//! size is unknowns / (NX·NY)). Prints the median and fastest wall-clock factorisation, its
//! median CPU time (user + system from /proc/self/stat) and the solve time.
use eells::solver::linear::{BlockPattern, Cholesky};
use eells::solver::Ordering;
use eells::Grid;
use std::time::Instant;

fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap();
    let f: Vec<&str> = s.rsplit_once(')').unwrap().1.split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let (nx, ny): (usize, usize) = (a[1].parse().unwrap(), a[2].parse().unwrap());
    let repeat: usize = a.get(3).map(|r| r.parse().unwrap()).unwrap_or(3);
    let text = std::fs::read_to_string(&a[0]).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('%'));
    let dims: Vec<usize> = lines
        .next()
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    let n = dims[0];
    let nodes = nx * ny;
    let m = n / nodes;
    let entries: Vec<(usize, usize, f64)> = lines
        .map(|l| {
            let mut it = l.split(' ');
            let i: usize = it.next().unwrap().parse().unwrap();
            let j: usize = it.next().unwrap().parse().unwrap();
            (i - 1, j - 1, it.next().unwrap().parse().unwrap())
        })
        .collect();
    let pattern = BlockPattern::new(
        nodes,
        m,
        entries.iter().map(|&(i, j, _)| vec![i / m, j / m]),
    )
    .unwrap();
    assert_eq!(
        pattern.nnz(),
        entries.len(),
        "pattern differs from the file's"
    );
    // the file lists the lower triangle column by column, as the pattern stores it
    let values: Vec<f64> = entries.iter().map(|e| e.2).collect();
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [nx, ny]).unwrap();
    let order = Ordering::Auto.node_order(&grid);
    let t = Instant::now();
    let mut chol = Cholesky::analyse(&pattern, u64::MAX, order.as_deref()).unwrap();
    let analyse = t.elapsed().as_secs_f64();
    let (mut wall, mut cpus) = (Vec::new(), Vec::new());
    let mut rhs = vec![1.0; n];
    for _ in 0..repeat {
        let (t, c) = (Instant::now(), cpu());
        assert!(chol.factor(&pattern, &values));
        wall.push(t.elapsed().as_secs_f64());
        cpus.push(cpu() - c);
    }
    let t = Instant::now();
    chol.solve(&mut rhs);
    let solve = t.elapsed().as_secs_f64();
    wall.sort_by(f64::total_cmp);
    cpus.sort_by(f64::total_cmp);
    println!(
        "n {n} nnz(A) {} nnz(L) {} analyse {analyse:.3} factor median {:.3} min {:.3} cpu {:.3} solve {solve:.3}",
        values.len(),
        chol.factor_len(),
        wall[wall.len() / 2],
        wall[0],
        cpus[cpus.len() / 2]
    );
}
