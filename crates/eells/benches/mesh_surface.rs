//! The mesh manifold on the Stanford bunny (69 451 triangles, `../shared/data/meshes/bunny.obj`
//! beside the repository, or `$EELLS_MESH_DIR/bunny.obj`): closest point, geodesic distance
//! (short: a fitted point near its marker; long: across the bunny) and a 50 × 50 grid fitted to 5
//! markers (Fig. 1's problem size).
//!
//! Run: `cargo bench -p eells --bench mesh_surface`. Prints a note and does nothing when the
//! mesh is absent.

use std::path::PathBuf;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use eells::manifold::{Manifold, MeshSurface};
use eells::{Grid, Problem, TriangleMesh};

fn bunny() -> Option<Arc<MeshSurface>> {
    let dir = std::env::var_os("EELLS_MESH_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/meshes")
        });
    let mesh = TriangleMesh::read(&dir.join("bunny.obj")).ok()?;
    Some(Arc::new(MeshSurface::new(mesh).ok()?))
}

/// Deterministic points in the bounding box, enlarged by 20 %.
fn points(s: &MeshSurface, n: usize) -> Vec<[f64; 3]> {
    let (lo, hi) = s.mesh().bounding_box();
    let mut state = 7u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| [0, 1, 2].map(|k| lo[k] + (hi[k] - lo[k]) * (1.4 * next() - 0.2)))
        .collect()
}

/// The square's 5 markers on the bunny's flank: the closest points of a square of points
/// 4 cm apart (and its centre) in front of its right side (z = max + 5 cm); the grid then
/// covers about 8 cm of the 15 cm bunny.
pub fn bunny_problem(s: Arc<MeshSurface>, n: usize) -> Problem {
    let (lo, hi) = s.mesh().bounding_box();
    let c = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]) - 0.02,
        hi[2] + 0.05,
    ];
    let markers = [
        ([0.25, 0.25], [-0.02, -0.02]),
        ([0.75, 0.25], [0.02, -0.02]),
        ([0.75, 0.75], [0.02, 0.02]),
        ([0.25, 0.75], [-0.02, 0.02]),
        ([0.5, 0.5], [0.0, 0.0]),
    ];
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap();
    let mut p = Problem::with_shared(grid, s.clone() as Arc<dyn Manifold>).weight(1e4);
    for (uv, d) in markers {
        let y = s.closest_point([c[0] + d[0], c[1] + d[1], c[2]]).position;
        p = p.sample(uv, y);
    }
    p
}

fn bench(c: &mut Criterion) {
    let Some(s) = bunny() else {
        eprintln!("bunny.obj not found (set EELLS_MESH_DIR): nothing to measure");
        return;
    };
    let h = s.mean_edge_length();
    let pts = points(&s, 1000);
    let mut i = 0;
    c.bench_function("bunny closest_point", |b| {
        b.iter(|| {
            i = (i + 1) % pts.len();
            s.closest_point(pts[i])
        })
    });
    // short pairs: 1–3 mean edge lengths apart, the data term's regime
    let on: Vec<[f64; 3]> = pts.iter().map(|p| s.closest_point(*p).position).collect();
    let short: Vec<([f64; 3], [f64; 3])> = on
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let t = h * (1.0 + 2.0 * (k % 7) as f64 / 6.0);
            let d = [0.6 * t, -0.5 * t, 0.62 * t];
            (
                *a,
                s.closest_point([a[0] + d[0], a[1] + d[1], a[2] + d[2]])
                    .position,
            )
        })
        .collect();
    c.bench_function("bunny geodesic_distance short (1-3 h)", |b| {
        b.iter(|| {
            i = (i + 1) % short.len();
            s.geodesic_distance(short[i].0, short[i].1)
        })
    });
    let long: Vec<([f64; 3], [f64; 3])> = (0..on.len() / 2)
        .map(|k| (on[2 * k], on[2 * k + 1]))
        .collect();
    let mut group = c.benchmark_group("bunny long");
    group.sample_size(20);
    group.bench_function("geodesic_distance long (random pairs)", |b| {
        b.iter(|| {
            i = (i + 1) % long.len();
            s.geodesic_distance(long[i].0, long[i].1)
        })
    });
    group.finish();
    let mut group = c.benchmark_group("bunny fit");
    group.sample_size(10);
    let problem = bunny_problem(s.clone(), 50);
    let spline = problem.fit().unwrap();
    eprintln!(
        "50 x 50 onto the bunny: {} Newton iterations, converged {}",
        spline.report().iterations,
        spline.report().converged()
    );
    group.bench_function("50x50 grid, 5 markers", |b| {
        b.iter(|| problem.fit().unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
