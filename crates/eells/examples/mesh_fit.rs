//! Fit the unit square onto a mesh through markers (as `eells map-surface` does) and print the
//! solver's history: `cargo run --release -p eells --example mesh_fit -- MESH MARKERS.csv N`.
//! Environment: TOL=T (absolute tolerance; default 1e-5 of the bounding-box diagonal, relative
//! to max(1, largest |target coordinate|), the CLI's default), FREE=1 (`Init::FreeSolution`).
use eells::manifold::{Manifold, MeshSurface};
use std::sync::Arc;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    // `ico:L`: the icosphere of level L
    let mesh = match a[0].strip_prefix("ico:") {
        Some(level) => eells::TriangleMesh::icosphere(level.parse().expect("a level")),
        None => eells::TriangleMesh::read(std::path::Path::new(&a[0])).expect("a mesh"),
    };
    let n: usize = a[2].parse().expect("a grid size");
    let (lo, hi) = mesh.bounding_box();
    let diag = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
    let m: Arc<dyn Manifold> = Arc::new(MeshSurface::new(mesh).expect("a valid mesh"));
    let grid = eells::Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap();
    let mut p = eells::Problem::with_shared(grid, m.clone()).weight(1e4);
    let mut scale = 1.0f64;
    // `square`: the four markers of Fig. 4
    let text: String = if a[1] == "square" {
        eells_apps::datasets::square_markers()
            .iter()
            .map(|(x, y)| format!("{},{},{},{},{}\n", x[0], x[1], y[0], y[1], y[2]))
            .collect()
    } else {
        std::fs::read_to_string(&a[1]).expect("markers")
    };
    for line in text.lines() {
        let f: Vec<f64> = line
            .split(',')
            .take(5)
            .filter_map(|s| s.trim().parse().ok())
            .collect();
        if f.len() == 5 {
            let mut q = [0.0; 3];
            m.project(&f[2..5], &mut q);
            scale = q.iter().fold(scale, |s, v| s.max(v.abs()));
            p = p.sample([f[0], f[1]], q);
        }
    }
    let tolerance = std::env::var("TOL")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(1e-5 * diag / scale);
    let mut options = eells::SolverOptions {
        tolerance,
        ..Default::default()
    };
    if std::env::var_os("FREE").is_some() {
        options.init = eells::Init::FreeSolution;
    }
    let clock = std::time::Instant::now();
    let s = p.options(options).fit().expect("a fit");
    let r = s.report();
    for (k, h) in r.history.iter().enumerate() {
        println!(
            "{k:3} f {:.6e} t {:.3e} change {:.3e} newton {}",
            h.objective, h.step_length, h.max_change, h.newton
        );
    }
    println!(
        "stop {:?} converged {} iterations {} (+{} coarse) energy {:.5e} misfit {:.3e} |g| {:.3e} tol {tolerance:.3e} {:.2} s",
        r.stop,
        r.converged(),
        r.iterations,
        r.coarse_iterations,
        r.energy,
        r.misfit,
        r.gradient_norm,
        clock.elapsed().as_secs_f64()
    );
}
