//! A product keeps its factors' boundary: a fit into (open mesh) × R is constrained as the
//! fit into the mesh alone.

use std::sync::Arc;

use eells::manifold::{Euclidean, Manifold, MeshSurface, Product};
use eells::{Grid, Problem, TriangleMesh};

/// The flat patch [0, 1]² as a mesh of 2n² triangles: an open mesh, boundary on all four sides.
fn patch(n: usize) -> TriangleMesh {
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            v.push([i as f64 / n as f64, j as f64 / n as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut f = Vec::new();
    for j in 0..n {
        for i in 0..n {
            f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriangleMesh::new(v, f).unwrap()
}

fn product(factors: Vec<Box<dyn Manifold>>) -> Product {
    Product::new(factors)
}

/// A map pushed over the patch's boundary, as the first factor of patch × R: the product's
/// fit is the patch's own fit in the first factor (the product decouples), so the boundary
/// constraint acts through the product. Before products forwarded their factors' boundary, the
/// clamped nodes kept an outward gradient no move could reduce and the fit did not converge.
#[test]
fn a_product_with_an_open_mesh_keeps_its_boundary_constraint() {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [13, 13]).unwrap();
    let target = |u: f64| 0.5 + 1.8 * (u - 0.5);
    let markers = [(0.3, 0.3), (0.7, 0.3), (0.7, 0.7), (0.3, 0.7)];
    let mesh: Arc<dyn Manifold> = Arc::new(MeshSurface::new(patch(8)).unwrap());
    let mut alone = Problem::with_shared(grid.clone(), mesh).weight(1e3);
    let both: Arc<dyn Manifold> = Arc::new(product(vec![
        Box::new(MeshSurface::new(patch(8)).unwrap()),
        Box::new(Euclidean::new(1)),
    ]));
    let mut paired = Problem::with_shared(grid.clone(), both).weight(1e3);
    for (k, (u, v)) in markers.into_iter().enumerate() {
        alone = alone.sample([u, v], [target(u), target(v), 0.0]);
        paired = paired.sample([u, v], [target(u), target(v), 0.0, k as f64]);
    }
    let (alone, paired) = (alone.fit().unwrap(), paired.fit().unwrap());
    assert!(alone.report().converged(), "{:?}", alone.report());
    assert!(paired.report().converged(), "{:?}", paired.report());
    let mut held = 0;
    for (a, b) in alone
        .grid_values()
        .chunks(3)
        .zip(paired.grid_values().chunks(4))
    {
        // the tolerance of both fits (1e-10 relative to the data's scale, 3) and round-off
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-8, "{a:?} vs {b:?}");
        }
        assert!(b[..2].iter().all(|&c| (-1e-12..=1.0 + 1e-12).contains(&c)));
        held += usize::from(b[..2].iter().any(|&c| !(1e-9..=1.0 - 1e-9).contains(&c)));
    }
    assert!(held >= 12, "{held} nodes on the boundary");
}
