//! The smooth surface model against the shared check suite (every closed form against central
//! differences under the strict tolerances, the distance under the chordal contract) on a
//! closed mesh (an icosphere) and an open one (a curved patch), and its boundary.

use super::*;
use crate::manifold::testing::{
    check_boundary_points, check_jets, check_pairs_with, check_points_with, Rng, Tolerances,
};

/// The strict tolerances with the chordal distance contract; log(exp(v)) = v within κ²|v|³/2
/// (`log_of_exp` multiplies |v|³), κ ≤ 1.1 on the unit icosphere's surface and the patch.
fn chordal() -> Tolerances {
    Tolerances {
        chordal: true,
        log_of_exp: 0.7,
        // the fixed-step second differences' truncation on these meshes (measured up to
        // 2.1e-5 on the level-3 icosphere, whose curvature varies on the kernel's scale; its
        // ε² decay is checked in `second_derivatives_converge_at_second_order`)
        second_differences: 5e-5,
        ..Tolerances::default()
    }
}

fn sphere() -> SmoothMeshSurface {
    SmoothMeshSurface::new(TriangleMesh::icosphere(3)).unwrap()
}

/// A patch of the paraboloid z = 0.3 (x² − 0.5 y²) over [−1, 1]², n × n squares.
fn patch(n: usize) -> TriangleMesh {
    TriangleMesh::height_field([-1.0, -1.0], [1.0, 1.0], n, |x, y| {
        0.3 * (x * x - 0.5 * y * y)
    })
    .unwrap()
}

#[test]
fn icosphere_surface_passes_the_shared_suite() {
    let m = sphere();
    let on = |r: &mut Rng| {
        let u = r.unit_vector(3);
        m.closest_point([u[0], u[1], u[2]]).0.to_vec()
    };
    let tol = chordal();
    check_points_with(&m, &on, 30, &tol);
    // pairs up to 0.3 apart (the data term's regime and beyond)
    let near = |r: &mut Rng| {
        let x = on(r);
        let u = r.unit_vector(3);
        let t = r.range(0.0, 0.3);
        let y = m.closest_point([0, 1, 2].map(|i| x[i] + t * u[i])).0;
        (x, y.to_vec())
    };
    check_pairs_with(&m, &near, 30, &tol);
    check_jets(&m, &on, 10, &tol);
    assert_eq!(m.projection_failures(), 0);
    assert!(m.boundary().is_none());
}

#[test]
fn icosphere_surface_is_close_to_the_sphere_and_smooth() {
    // The level-3 icosphere (h ≈ 0.16) inscribed in the unit sphere: the mean of the vertex
    // tangent planes lies outside it by O(r²) (r ≈ 3h the support; measured 1.0 %), its
    // normals are radial to O(h²) and its curvature W ≈ −P, i.e. ⟨Π(u, u), x⟩ ≈ −1.
    let m = sphere();
    let mut rng = Rng::new(7);
    for _ in 0..200 {
        let u = rng.unit_vector(3);
        let (x, n) = m.closest_point([2.0 * u[0], 2.0 * u[1], 2.0 * u[2]]);
        let r = Vector3::from(x).norm();
        assert!((r - 1.0).abs() < 2e-2, "radius {r}");
        let radial = Vector3::from(x) / r;
        assert!(
            Vector3::from(n).dot(&radial) > 1.0 - 1e-3,
            "normal {n:?} at {x:?}"
        );
        let mut b = [0.0; 6];
        m.tangent_basis(&x, &mut b);
        let t = [b[0], b[2], b[4]];
        let mut pi = [0.0; 3];
        m.second_fundamental_form(&x, &t, &t, &mut pi);
        let k = Vector3::from(pi).dot(&radial);
        assert!((k + 1.0).abs() < 0.1, "normal curvature {k}");
    }
}

#[test]
fn open_patch_passes_the_shared_suite_and_holds_its_boundary() {
    let m = SmoothMeshSurface::new(patch(10)).unwrap();
    let tau = m
        .boundary_level()
        .expect("an open mesh has a boundary level");
    assert!(tau > 0.0);
    let inner = |r: &mut Rng| {
        let (a, b) = (r.range(-0.7, 0.7), r.range(-0.7, 0.7));
        m.closest_point([a, b, 0.3 * (a * a - 0.5 * b * b) + 0.05])
            .0
            .to_vec()
    };
    let tol = chordal();
    check_points_with(&m, &inner, 30, &tol);
    let near = |r: &mut Rng| {
        let x = inner(r);
        let y = m
            .closest_point([x[0] + r.range(-0.2, 0.2), x[1] + r.range(-0.2, 0.2), x[2]])
            .0;
        (x, y.to_vec())
    };
    check_pairs_with(&m, &near, 30, &tol);
    // points far outside the patch are clamped onto the boundary curve B = τ
    let outside = |r: &mut Rng| {
        let a = r.range(0.0, std::f64::consts::TAU);
        let (x, y) = (3.0 * a.cos(), 3.0 * a.sin());
        m.closest_point([x, y, 0.0]).0.to_vec()
    };
    check_boundary_points(&m, &outside, 30);
    let mut rng = Rng::new(5);
    for _ in 0..30 {
        let x = outside(&mut rng);
        let geo = m.geometry(&x);
        assert!(
            (geo.b - tau).abs() < 1e-12 * tau,
            "B = {} vs τ = {tau}",
            geo.b
        );
        // the boundary curve follows the square's edges within about one edge length (0.2)
        let edge = x[0].abs().max(x[1].abs());
        assert!((edge - 1.0).abs() < 0.2, "boundary point {x:?}");
        // Dπ beyond the boundary against central differences of π
        let z = [1.4 * x[0], 1.4 * x[1], x[2] + 0.1];
        let mut j = [0.0; 9];
        m.project_jacobian(&z, &mut j);
        let mut fd = [0.0; 9];
        let h = 1e-6;
        for c in 0..3 {
            let (mut zp, mut zm) = (z, z);
            zp[c] += h;
            zm[c] -= h;
            let (mut yp, mut ym) = ([0.0; 3], [0.0; 3]);
            m.project(&zp, &mut yp);
            m.project(&zm, &mut ym);
            (0..3).for_each(|r| fd[r * 3 + c] = (yp[r] - ym[r]) / (2.0 * h));
        }
        let err = j
            .iter()
            .zip(&fd)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "clamped Dπ off by {err}: {j:?} vs {fd:?}");
    }
    assert_eq!(m.projection_failures(), 0);
}

/// d²P and Π against differences of the closed-form dP and of the retraction at shrinking
/// steps: the error falls as ε² (truncation of a central difference), down to below 1e-7 — an
/// error in a closed form would stay at O(1). (The suite's fixed step 1e-4 leaves 1.7e-6 here and
/// the level-3 icosphere, up to 2.1e-5, as its curvature varies on the kernel's scale.)
#[test]
fn second_derivatives_converge_at_second_order() {
    let m = sphere();
    let mut rng = Rng::new(11);
    for _ in 0..5 {
        let x = m
            .closest_point({
                let u = rng.unit_vector(3);
                [u[0], u[1], u[2]]
            })
            .0;
        // tangent directions (d²P is defined for u, v ∈ T_xN)
        let geo = m.geometry(&x);
        let (u, v) = (
            geo.p * Vector3::from_vec(rng.unit_vector(3)),
            geo.p * Vector3::from_vec(rng.unit_vector(3)),
        );
        let (u, v) = (u.as_slice(), v.as_slice());
        let mut d2 = [0.0; 9];
        m.projector_second_derivative(&x, u, v, &mut d2);
        let err = |eps: f64| {
            let mut acc = [0.0; 9];
            for sgn in [1.0, -1.0] {
                let z: Vec<f64> = (0..3).map(|i| x[i] + sgn * eps * v[i]).collect();
                let mut j = [0.0; 9];
                m.project_jacobian(&z, &mut j);
                let uu: Vec<f64> = (0..3)
                    .map(|r| (0..3).map(|c| j[r * 3 + c] * u[c]).sum())
                    .collect();
                let mut y = [0.0; 3];
                m.project(&z, &mut y);
                let mut dp = [0.0; 9];
                m.projector_derivative(&y, &uu, &mut dp);
                (0..9).for_each(|k| acc[k] += sgn * dp[k] / (2.0 * eps));
            }
            (0..9).map(|k| (acc[k] - d2[k]).abs()).fold(0.0, f64::max)
        };
        let (coarse, fine) = (err(4e-4), err(1e-4));
        // ratio 16 for a second-order error; 10 leaves room for round-off (1e-16/ε ≈ 1e-12)
        assert!(coarse > 10.0 * fine && fine < 1e-5, "{coarse:e} → {fine:e}");
        assert!(err(2.5e-5) < 1e-6, "{}", err(2.5e-5));
    }
}
