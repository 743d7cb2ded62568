//! The triangle-mesh surface: reading and validating meshes, closest points and tangent planes
//! against the analytic sphere, polyhedral geodesics against great circles, the shared
//! manifold suite on a fine icosphere, and a spline into a flat mesh against the Euclidean one.

use eells::manifold::testing::Rng;
use eells::manifold::{Euclidean, Manifold, MeshSurface};
use eells::{Grid, Problem, TriangleMesh};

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

/// A random unit vector: a point of the cube [−1, 1]³ in the shell 0.1 < r ≤ 1, normalised.
fn unit(rng: &mut Rng) -> [f64; 3] {
    loop {
        let p = [0; 3].map(|_| 2.0 * rng.uniform() - 1.0);
        let r = norm(&p);
        if r > 0.1 && r <= 1.0 {
            return p.map(|c| c / r);
        }
    }
}

/// Largest circumradius of the triangles: each face of a mesh inscribed in the unit sphere
/// has its circumcircle on the sphere, so its plane is √(1 − R_c²) from the centre and its
/// points are within the angle asin R_c of its circumcentre's direction.
fn largest_circumradius(m: &TriangleMesh) -> f64 {
    (0..m.triangles().len())
        .map(|t| {
            let [a, b, c] = m.corners(t);
            let d = |p: [f64; 3], q: [f64; 3]| norm(&[p[0] - q[0], p[1] - q[1], p[2] - q[2]]);
            let n = m.face_normal(t);
            let (la, lb, lc) = (d(b, c), d(c, a), d(a, b));
            let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let area2 = dot(
                &n,
                &[
                    e1[1] * e2[2] - e1[2] * e2[1],
                    e1[2] * e2[0] - e1[0] * e2[2],
                    e1[0] * e2[1] - e1[1] * e2[0],
                ],
            );
            la * lb * lc / (2.0 * area2)
        })
        .fold(0.0, f64::max)
}

#[test]
fn projection_and_tangent_planes_agree_with_the_analytic_sphere_within_the_resolution() {
    // The icosphere is inscribed in the unit sphere. With R_c its largest circumradius
    // (≈ h/√3) and ρ = asin R_c:
    // * the closest point x of z lies on a face, so 1 − |x| ≤ 1 − √(1 − R_c²) ≈ R_c²/2 — the
    //   chord error, O(h²);
    // * x and z/|z| both lie in (the cone over) one face's cap or adjacent ones: their
    //   directions differ by at most 2ρ, and by O(h²) + |r − 1|·ρ in fact (z − x is along
    //   the face normal, which is within ρ of radial);
    // * the smoothed normal at x is normalise(Σ λ_i n_i) with Σ λ_i v_i = x, so it is x/|x|
    //   up to the error of the vertex normals n_i against v_i; angle-weighted normals are
    //   first-order accurate on irregular meshes (second order only on symmetric stars), so
    //   the tangent plane leans O(h) out of the sphere's: bound R_c/4 (measured ≈ R_c/18), and
    //   the lean must shrink with h.
    let mut leans = Vec::new();
    for level in [3, 4, 5] {
        let s = sphere(level);
        let rc = largest_circumradius(s.mesh());
        let rho = rc.asin();
        let gap = 1.0 - (1.0 - rc * rc).sqrt();
        let mut rng = Rng::new(level as u64);
        let (mut worst_radius, mut worst_dir, mut worst_normal) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..2000 {
            let u = unit(&mut rng);
            let r = 0.8 + 0.4 * rng.uniform();
            let p = s.closest_point(u.map(|c| r * c));
            let x = p.position;
            let rx = norm(&x);
            assert!(
                rx <= 1.0 + 1e-15 && rx >= 1.0 - gap,
                "|x| = {rx}, gap {gap}"
            );
            worst_radius = worst_radius.max(1.0 - rx);
            let dir = (dot(&x, &u) / rx).clamp(-1.0, 1.0).acos();
            assert!(dir <= (r - 1.0).abs() * rho + gap, "direction off by {dir}");
            worst_dir = worst_dir.max(dir);
            let mut b = [0.0; 6];
            s.tangent_basis(&x, &mut b);
            let c0 = [b[0], b[2], b[4]];
            let c1 = [b[1], b[3], b[5]];
            assert!((dot(&c0, &c0) - 1.0).abs() < 1e-14 && dot(&c0, &c1).abs() < 1e-14);
            let off = (dot(&c0, &x).abs()).max(dot(&c1, &x).abs()) / rx;
            assert!(off <= rc / 4.0, "tangent plane leans {off} (R_c = {rc})");
            worst_normal = worst_normal.max(off);
        }
        eprintln!(
            "level {level}: R_c {rc:.4}: radial gap {worst_radius:.2e} (bound {gap:.2e}), \
             direction {worst_dir:.2e}, tangent lean {worst_normal:.2e} (bound {:.2e})",
            rc / 4.0
        );
        leans.push(worst_normal);
    }
    assert!(
        leans[1] < 0.7 * leans[0] && leans[2] < 0.7 * leans[1],
        "{leans:?}"
    );
}

#[test]
fn geodesic_error_against_great_circles_shrinks_like_h_squared() {
    // Independent reference: the great-circle distance on the sphere the icosphere approximates.
    let mut rng = Rng::new(11);
    let pairs: Vec<([f64; 3], [f64; 3])> =
        (0..12).map(|_| (unit(&mut rng), unit(&mut rng))).collect();
    let mut errors = Vec::new();
    for level in [3, 4, 5] {
        let s = sphere(level);
        let worst = pairs
            .iter()
            .map(|&(a, b)| {
                let want = great_circle(a, b);
                (s.geodesic_distance(a, b) - want).abs() / want
            })
            .fold(0.0, f64::max);
        errors.push(worst);
    }
    eprintln!("worst relative errors at levels 3, 4, 5: {errors:?}");
    // each level halves h: the error (chord effect, O(h²)) should drop by about 4;
    // 2.5 allows the pair-dependent constant to vary
    assert!(
        errors[0] > 2.5 * errors[1] && errors[1] > 2.5 * errors[2],
        "{errors:?}"
    );
    assert!(errors[1] < 1e-2, "{errors:?}");
}

#[test]
fn long_geodesics_are_symmetric_and_exp_inverts_log() {
    let s = sphere(4);
    let mut rng = Rng::new(5);
    for _ in 0..20 {
        let a = s.closest_point(unit(&mut rng)).position;
        let b = s.closest_point(unit(&mut rng)).position;
        let (dab, dba) = (s.dist2(&a, &b).sqrt(), s.dist2(&b, &a).sqrt());
        // exact polyhedral geodesics: the same straight line in both directions (round-off);
        // a refined-Dijkstra fallback is symmetric by construction (computed from one end)
        assert!(
            (dab - dba).abs() <= 1e-9 * dab,
            "d(a,b) = {dab}, d(b,a) = {dba}"
        );
        let mut v = [0.0; 3];
        s.log(&a, &b, &mut v);
        assert!((norm(&v) - dab).abs() < 1e-12);
        let mut e = [0.0; 3];
        s.exp(&a, &v, &mut e);
        let miss = norm(&[e[0] - b[0], e[1] - b[1], e[2] - b[2]]);
        // exact shots land on b to round-off; the fallback path's direction is that of its
        // first chord, which can be off by O(h²)·d
        assert!(
            miss < 1e-2 * dab,
            "exp(a, log(a, b)) misses b by {miss} (d = {dab})"
        );
    }
}

#[test]
fn small_distances_are_exact_unfoldings() {
    // Two points in adjacent triangles of a folded pair: the geodesic is the straight line in
    // the unfolding, computed here by hand. Triangles (0,1,2) in z = 0 and (1,3,2) folded up
    // about the edge 1–2 (the y axis at x = 1).
    let fold = 0.7f64;
    let v = vec![
        [0.0, 0.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0 + fold.cos(), 0.0, fold.sin()],
    ];
    let m = MeshSurface::new(TriangleMesh::new(v, vec![[0, 1, 2], [1, 3, 2]]).unwrap()).unwrap();
    let a = [0.5, 0.2, 0.0];
    let t = 0.6;
    let b = [1.0 + t * fold.cos(), -0.1, t * fold.sin()];
    // unfolded, b lies at (1 + t, −0.1, 0)
    let want = ((0.5 + t).powi(2) + 0.3f64.powi(2)).sqrt();
    let got = m.geodesic_distance(a, b);
    assert!((got - want).abs() < 1e-14, "{got} vs {want}");
    // and the log points along the unfolded line, projected to the smoothed tangent plane
    let mut l = [0.0; 3];
    m.log(&a, &b, &mut l);
    assert!((norm(&l) - want).abs() < 1e-14);
    assert!(l[1] < 0.0 && l[0] > 0.0);
    let mut e = [0.0; 3];
    m.exp(&a, &l, &mut e);
    assert!(norm(&[e[0] - b[0], e[1] - b[1], e[2] - b[2]]) < 1e-14);
}

/// A flat square [lo, hi]² at z = 0, n × n cells, each split along a diagonal.
fn flat_square(lo: f64, hi: f64, n: usize) -> TriangleMesh {
    TriangleMesh::height_field([lo, lo], [hi, hi], n, |_, _| 0.0).unwrap()
}

#[test]
fn a_map_into_a_plane_mesh_equals_the_euclidean_thin_plate_spline() {
    // On a flat mesh every normal is e_z: T_xN is the plane, the Eells energy is the plane's
    // thin-plate energy and geodesics are straight lines, so the fit must be the Euclidean
    // thin-plate spline of the same data (which stays in z = 0). Markers are inside [0, 1]²;
    // the mesh reaches to [−3, 4]² so that nothing is clipped at its boundary.
    let markers: [([f64; 2], [f64; 3]); 5] = [
        ([0.2, 0.2], [0.1, 0.3, 0.0]),
        ([0.8, 0.2], [0.9, 0.1, 0.0]),
        ([0.8, 0.8], [1.2, 0.9, 0.0]),
        ([0.2, 0.8], [0.0, 1.0, 0.0]),
        ([0.5, 0.5], [0.6, 0.45, 0.0]),
    ];
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [17, 17]).unwrap();
    let fit = |m: Box<dyn Fn() -> Problem>| {
        let mut p = m();
        for (x, y) in markers {
            p = p.sample(x, y);
        }
        p.weight(1e3).fit().unwrap()
    };
    let mesh = MeshSurface::new(flat_square(-3.0, 4.0, 14)).unwrap();
    let mesh = std::sync::Arc::new(mesh);
    let g1 = grid.clone();
    let on_mesh = fit(Box::new(move || {
        Problem::with_shared(g1.clone(), mesh.clone() as std::sync::Arc<dyn Manifold>)
    }));
    let g2 = grid.clone();
    let flat = fit(Box::new(move || {
        Problem::new(g2.clone(), Euclidean::new(3))
    }));
    assert!(on_mesh.report().converged(), "{:?}", on_mesh.report());
    let diff = on_mesh
        .grid_values()
        .iter()
        .zip(flat.grid_values())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // both solve the same strictly convex quadratic problem to the solver tolerance 1e-10
    assert!(diff < 1e-8, "mesh vs Euclidean spline differ by {diff}");
    // and the fit is not trivial: the markers were matched closely
    let y = on_mesh.eval(&[0.5, 0.5]).unwrap();
    assert!(
        (y[0] - 0.6).abs() < 0.05 && (y[1] - 0.45).abs() < 0.05,
        "{y:?}"
    );
}

#[test]
fn a_map_onto_the_sphere_mesh_approaches_the_map_onto_the_sphere_as_the_mesh_is_refined() {
    // Fig. 4's problem (square → S², 4 markers 90° apart) on icospheres of levels 3, 4, 5 and
    // on the analytic sphere: the mesh's geometry differs from the sphere's by O(h) in the
    // tangent planes and O(h²) in positions, so the splines must approach the sphere's one.
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [13, 13]).unwrap();
    // the embedded stencils on both (a mesh has no others; the sphere's default, log-map,
    // differs from them by O(h²) on this grid, more than the mesh's finest level's error)
    let fit = |m: std::sync::Arc<dyn Manifold>| {
        let mut p = Problem::with_shared(grid.clone(), m.clone())
            .differences(eells::Differences::Embedded)
            .weight(1e4);
        for (x, y) in eells_apps::datasets::square_markers() {
            let mut q = [0.0; 3];
            m.project(&y, &mut q);
            p = p.sample(x, q);
        }
        p.fit().unwrap()
    };
    let exact = fit(std::sync::Arc::new(eells::manifold::Sphere::new(2)));
    let mut errors = Vec::new();
    for level in [3, 4, 5] {
        let spline = fit(std::sync::Arc::new(sphere(level)));
        assert!(
            spline.report().converged(),
            "level {level}: {:?}",
            spline.report().stop
        );
        let err = spline
            .grid_values()
            .chunks(3)
            .zip(exact.grid_values().chunks(3))
            .map(|(a, b)| great_circle([a[0], a[1], a[2]], [b[0], b[1], b[2]]))
            .fold(0.0, f64::max);
        errors.push(err);
    }
    eprintln!("max angle to the sphere's spline at levels 3, 4, 5: {errors:?}");
    assert!(
        errors[0] > 1.5 * errors[1] && errors[1] > 1.5 * errors[2],
        "{errors:?}"
    );
    // measured 7.6e-4, 3.8e-4, 1.9e-4 rad: first order, as the tangent planes are
    assert!(errors[2] < 1e-3, "{errors:?}");
}

#[test]
fn a_map_pushed_over_the_boundary_of_an_open_mesh_is_the_constrained_minimiser() {
    // The mesh is the flat patch [0, 1]² (an open mesh); the markers' affine extrapolation,
    // u ↦ 0.5 + 1.8 (u − 0.5), leaves it by 0.4 on every side, so the projection clamps the
    // outer grid nodes onto the boundary. On a flat convex patch the problem is a convex
    // quadratic with bound constraints 0 ≤ x, y ≤ 1 (thin-plate energy of the plane, straight
    // geodesics), so the fit must be its unique minimiser: no feasible point may have a lower
    // objective. Without the bound-constraint handling the clamped nodes kept an outward
    // gradient no move could reduce and the line search failed at a far higher objective.
    let mesh = std::sync::Arc::new(MeshSurface::new(flat_square(0.0, 1.0, 8)).unwrap());
    assert!(mesh.boundary().is_some());
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [13, 13]).unwrap();
    let target = |u: f64| 0.5 + 1.8 * (u - 0.5);
    let mut p = Problem::with_shared(grid.clone(), mesh.clone() as std::sync::Arc<dyn Manifold>)
        .weight(1e3);
    for (u, v) in [(0.3, 0.3), (0.7, 0.3), (0.7, 0.7), (0.3, 0.7)] {
        p = p.sample([u, v], [target(u), target(v), 0.0]);
    }
    let spline = p.fit().unwrap();
    let report = spline.report();
    assert!(report.converged(), "{report:?}");
    let values = spline.grid_values().to_vec();
    // feasible and non-trivial: on the patch, with nodes held on its boundary
    let on_boundary = values
        .chunks(3)
        .filter(|q| q[..2].iter().any(|&c| !(1e-9..=1.0 - 1e-9).contains(&c)))
        .count();
    assert!(
        values
            .chunks(3)
            .all(|q| q[2].abs() < 1e-12
                && q[..2].iter().all(|&c| (-1e-12..=1.0 + 1e-12).contains(&c)))
    );
    assert!(on_boundary >= 12, "{on_boundary} nodes on the boundary");
    let f = |v: &[f64]| {
        let o = p.objective(v).unwrap();
        o.energy + 1e3 * o.misfit
    };
    let best = f(&values);
    // the KKT gradient (the outward part at held nodes removed) vanishes
    assert!(
        report.gradient_norm < 1e-6 * best,
        "gradient {} at objective {best}",
        report.gradient_norm
    );
    // feasible perturbations: every node moved in the plane by up to ε and clamped onto the
    // patch, for ε from 1e-4 to 1e-1, and the clamped affine map itself
    let clamp = |c: f64| c.clamp(0.0, 1.0);
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut trials = Vec::new();
    for eps in [1e-4, 1e-3, 1e-2, 1e-1] {
        for _ in 0..50 {
            let t: Vec<f64> = values
                .chunks(3)
                .flat_map(|q| {
                    [
                        clamp(q[0] + eps * uniform()),
                        clamp(q[1] + eps * uniform()),
                        0.0,
                    ]
                })
                .collect();
            trials.push(t);
        }
    }
    trials.push(
        (0..grid.len())
            .flat_map(|k| {
                let x = grid.node(k);
                [clamp(target(x[0])), clamp(target(x[1])), 0.0]
            })
            .collect(),
    );
    for t in &trials {
        // round-off of an objective of ~1e1 summed over ~1e3 terms: 1e-12 relative
        assert!(f(t) >= best * (1.0 - 1e-12), "{} < {best}", f(t));
    }
}
