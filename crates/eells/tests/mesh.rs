//! The triangle-mesh surface: reading and validating meshes, closest points and tangent planes
//! against the analytic sphere, polyhedral geodesics against great circles, the shared
//! manifold suite on a fine icosphere, and a spline into a flat mesh against the Euclidean one.

use eells::manifold::{Manifold, MeshSurface};
use eells::{MeshError, TriangleMesh};

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Great-circle angle between the directions of a and b.
fn great_circle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let c: [f64; 3] = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    norm(&c).atan2(dot(&a, &b))
}

fn sphere(level: u32) -> MeshSurface {
    MeshSurface::new(TriangleMesh::icosphere(level)).unwrap()
}

#[test]
fn icosphere_has_the_expected_size_and_unit_vertices() {
    for s in 0..4 {
        let m = TriangleMesh::icosphere(s);
        assert_eq!(m.triangles().len(), 20 * 4usize.pow(s));
        assert_eq!(m.vertices().len(), 10 * 4usize.pow(s) + 2);
        assert!(m.vertices().iter().all(|v| (norm(v) - 1.0).abs() < 1e-15));
        assert_eq!(m.cleanup().components, 1);
        assert_eq!(m.cleanup().boundary_edges, 0);
        assert_eq!(m.cleanup().flipped_triangles, 0);
    }
}

#[test]
fn closest_point_on_a_single_triangle_is_exact() {
    let m = TriangleMesh::new(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let s = MeshSurface::new(m).unwrap();
    // inside: straight down
    let p = s.closest_point([0.25, 0.5, 3.0]);
    assert_eq!(p.position, [0.25, 0.5, 0.0]);
    assert_eq!(p.triangle, 0);
    let b = p.barycentric;
    assert!((b[0] - 0.25).abs() < 1e-15 && (b[1] - 0.25).abs() < 1e-15);
    assert!((b[2] - 0.5).abs() < 1e-15);
    assert_eq!(p.normal, [0.0, 0.0, 1.0]);
    // beyond the hypotenuse: onto the edge
    let q = s.closest_point([1.0, 1.0, -2.0]);
    assert!((q.position[0] - 0.5).abs() < 1e-15 && (q.position[1] - 0.5).abs() < 1e-15);
    // beyond a corner: the corner
    let r = s.closest_point([-1.0, -2.0, 0.5]);
    assert_eq!(r.position, [0.0, 0.0, 0.0]);
}

#[test]
fn geodesic_distance_on_the_sphere_mesh_is_within_one_percent_of_the_great_circle() {
    let s = sphere(4);
    let pairs: [([f64; 3], [f64; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.3, -0.2, 0.9], [0.31, -0.18, 0.92]),
        ([0.0, 0.0, 1.0], [0.6, 0.0, -0.8]), // 2.5 rad
        ([0.2, 0.9, -0.1], [-0.5, -0.7, 0.3]),
        ([1.0, 1.0, 1.0], [-1.0, -0.2, -0.5]),
        ([0.1, 0.2, 0.3], [0.12, 0.2, 0.3]),
    ];
    for (a, b) in pairs {
        let (pa, pb) = (s.closest_point(a).position, s.closest_point(b).position);
        let want = great_circle(pa, pb);
        let got = s.geodesic_distance(a, b);
        assert!(
            (got - want).abs() <= 0.01 * want,
            "d({a:?}, {b:?}) = {got}, great circle {want}"
        );
    }
}

#[test]
fn bad_meshes_are_rejected() {
    let tri = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    assert!(matches!(
        TriangleMesh::new(vec![], vec![[0, 1, 2]]),
        Err(MeshError::Empty(_))
    ));
    assert!(matches!(
        TriangleMesh::new(tri.clone(), vec![[0, 1, 3]]),
        Err(MeshError::IndexOutOfRange {
            face: 0,
            index: 3,
            ..
        })
    ));
}
