//! Finite-difference check of the Newton systems that the assembly builds: the tangent
//! gradient and the Newton matrix against central differences of the objective along the
//! projection retraction, u ↦ f(π(Ψ_k + B_k u_k)). Every second-order retraction gives the
//! same second derivatives at u = 0, so this checks the Riemannian Hessian whichever retraction
//! the line search uses.
//!
//! * Log-map terms ([`Differences::LogMap`], frames through [`Manifold::parallel_frame`]):
//!   on the circle (and tori) the projection retraction moves the angle by atan(u) = u + O(u³),
//!   so the second derivatives along it are the Hessian in the lifted angles, which the
//!   assembled Gauss–Newton blocks of a log-map term must reproduce exactly (the energy is
//!   quadratic there).
//! * Embedded terms (the paper's stencils, [`Differences::Embedded`]) on curved N: the exact
//!   Riemannian Newton matrix of the module docs of [`super`], with the projector's first and
//!   second derivatives and the retraction's second fundamental form.

use super::assembly::EnergyBlocks;
use super::geometry::Geometry;
use super::linalg::sym_matvec;
use super::system::System;
use super::{DataTerm, StepModel};
use crate::energy::{Differences, Energy, Metric, Terms};
use crate::manifold::{Circle, Manifold, Torus};
use crate::Grid;

/// Grid values: angles that cross ±π (so the wrap of log is exercised), neighbours well
/// inside half a turn of each other (away from the cut locus of log).
fn values(grid: &Grid, man: &dyn Manifold, factors: usize, embed: Embed) -> Vec<f64> {
    let p = man.ambient_dim();
    let mut psi = vec![0.0; grid.len() * p];
    for k in 0..grid.len() {
        let x = grid.node(k);
        let angles: Vec<f64> = (0..factors)
            .map(|f| {
                let s = 1.0 + f as f64;
                2.6 + 1.6 * x[0] * s - 0.9 * x[1] * x[1] + 0.15 * (7.0 * k as f64 + s).sin()
            })
            .collect();
        man.from_natural(&embed(&angles), &mut psi[k * p..(k + 1) * p])
            .unwrap();
    }
    psi
}

/// The data term of a few scattered samples (bilinear corners).
fn data(grid: &Grid, man: &dyn Manifold, factors: usize, embed: Embed) -> DataTerm {
    let p = man.ambient_dim();
    let xs = [[0.13, 0.21], [0.77, 0.4], [0.5, 0.93], [0.31, 0.66]];
    let mut d = DataTerm {
        corners: 4,
        nodes: Vec::new(),
        weights: Vec::new(),
        y: vec![0.0; xs.len() * p],
        // unequal sample weights: the checks cover C·w_i in every term
        w: vec![1.0, 0.5, 2.0, 1.5],
        c: 7.0,
    };
    for (i, x) in xs.iter().enumerate() {
        let st = grid.locate(x).unwrap();
        d.nodes.extend_from_slice(&st.nodes);
        d.weights.extend_from_slice(&st.weights);
        let y: Vec<f64> = (0..factors).map(|f| -2.9 + 0.4 * (i + f) as f64).collect();
        man.from_natural(&embed(&y), &mut d.y[i * p..(i + 1) * p])
            .unwrap();
    }
    d
}

/// Natural coordinates of a point of N from `factors` angles.
type Embed = fn(&[f64]) -> Vec<f64>;

/// The angles themselves (circle, torus).
fn angles(a: &[f64]) -> Vec<f64> {
    a.to_vec()
}

/// A point of S² from longitude and latitude (latitudes kept inside ±1.3 rad by halving).
fn sphere_point(a: &[f64]) -> Vec<f64> {
    let (lon, lat) = (a[0], 0.5 * a[1]);
    vec![lon.cos() * lat.cos(), lon.sin() * lat.cos(), lat.sin()]
}

/// A rotation (row-major entries) R_z(a₀) R_y(a₁) R_x(a₂).
fn rotation(a: &[f64]) -> Vec<f64> {
    let (c0, s0, c1, s1, c2, s2) = (
        a[0].cos(),
        a[0].sin(),
        a[1].cos(),
        a[1].sin(),
        a[2].cos(),
        a[2].sin(),
    );
    let rz = [c0, -s0, 0.0, s0, c0, 0.0, 0.0, 0.0, 1.0];
    let ry = [c1, 0.0, s1, 0.0, 1.0, 0.0, -s1, 0.0, c1];
    let rx = [1.0, 0.0, 0.0, 0.0, c2, -s2, 0.0, s2, c2];
    let mul = |p: &[f64; 9], q: &[f64; 9]| {
        let mut r = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                r[i * 3 + j] = (0..3).map(|k| p[i * 3 + k] * q[k * 3 + j]).sum();
            }
        }
        r
    };
    mul(&mul(&rz, &ry), &rx).to_vec()
}

/// `psi` moved by the tangent coordinates `u` (m per node) with the projection retraction.
fn retract(man: &dyn Manifold, psi: &[f64], u: &[f64]) -> Vec<f64> {
    let (p, m) = (man.ambient_dim(), man.dim());
    let mut out = psi.to_vec();
    let mut b = vec![0.0; p * m];
    let mut z = vec![0.0; p];
    for k in 0..psi.len() / p {
        let x = &psi[k * p..(k + 1) * p];
        man.tangent_basis(x, &mut b);
        for i in 0..p {
            z[i] = x[i] + (0..m).map(|a| b[i * m + a] * u[k * m + a]).sum::<f64>();
        }
        man.project(&z, &mut out[k * p..(k + 1) * p]);
    }
    out
}

/// Largest deviations (gradient, Hessian) of the assembly from central differences, each
/// relative to the largest entry of the assembled quantity. With `warm`, the solver first
/// assembles the system at another iterate (every angle moved by up to 0.9 rad), so the
/// energy blocks checked are the ones it kept from there (`EnergyBlocks::assemble_system`).
fn check(man: &dyn Manifold, factors: usize, with_metric: bool, c: f64, warm: bool) -> (f64, f64) {
    check_with(
        man,
        factors,
        angles,
        with_metric,
        c,
        warm,
        Differences::LogMap,
    )
}

/// [`check`] with the given differences (embedded: no kept blocks, `warm` must be false) and
/// points built from `factors` angles by `embed`.
fn check_with(
    man: &dyn Manifold,
    factors: usize,
    embed: Embed,
    with_metric: bool,
    c: f64,
    warm: bool,
    differences: Differences,
) -> (f64, f64) {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [6, 5]).unwrap();
    let metric = with_metric.then(|| {
        let omega = (0..grid.len())
            .map(|k| {
                let x = grid.node(k);
                1.0 + 3.0 * (-((x[0] - 0.5) / 0.25).powi(2)).exp() + x[1]
            })
            .collect();
        Metric::from_values(omega).unwrap()
    });
    let terms = Terms::build_with_metric(&grid, Energy::Eells, metric.as_ref())
        .with_differences(differences);
    let mut data = data(&grid, man, factors, embed);
    data.c = c;
    let system = System::new(grid.len(), man, &terms, &[], &data).unwrap();
    assert_eq!(
        system.constant_energy,
        differences == Differences::LogMap && man.parallel_frame().is_some(),
        "{}",
        man.name()
    );
    let mut blocks = EnergyBlocks::default();
    let psi = values(&grid, man, factors, embed);
    let n = grid.len() * man.dim();
    let mut matrix = vec![0.0; system.pattern.nnz()];
    let mut grad = vec![0.0; n];
    if warm {
        let u: Vec<f64> = (0..n).map(|a| 0.9 * (1.7 * a as f64 + 0.3).sin()).collect();
        let other = retract(man, &psi, &u);
        let geo = Geometry::compute(man, &other, grid.len(), true);
        blocks.assemble_system(
            &system,
            &other,
            &geo,
            StepModel::Newton,
            &mut matrix,
            &mut grad,
        );
        assert!(blocks.is_kept());
        matrix.iter_mut().for_each(|v| *v = 0.0);
        grad.iter_mut().for_each(|v| *v = 0.0);
    }
    let geo = Geometry::compute(man, &psi, grid.len(), true);
    blocks.assemble_system(
        &system,
        &psi,
        &geo,
        StepModel::Newton,
        &mut matrix,
        &mut grad,
    );
    let f = |u: &[f64]| system.objective(&retract(man, &psi, u));

    // gradient: (f(h e_a) − f(−h e_a)) / 2h, truncation O(h²)
    let h = 1e-5;
    let mut u = vec![0.0; n];
    let gmax = grad.iter().fold(0.0f64, |a, g| a.max(g.abs()));
    let mut gerr = 0.0f64;
    for a in 0..n {
        u[a] = h;
        let fp = f(&u);
        u[a] = -h;
        let fm = f(&u);
        u[a] = 0.0;
        gerr = gerr.max(((fp - fm) / (2.0 * h) - grad[a]).abs());
    }

    // Hessian column by column from the assembled (symmetric, lower-stored) matrix, against
    // the four-point mixed difference with step h (truncation O(h²), round-off ε f / h²)
    let h = 1e-4;
    let mut e = vec![0.0; n];
    let mut col = vec![0.0; n];
    let mut herr = 0.0f64;
    let mut hmax = 0.0f64;
    for a in 0..n {
        e[a] = 1.0;
        sym_matvec(&system.pattern, &matrix, &e, &mut col);
        e[a] = 0.0;
        for b in 0..=a {
            let mut at = |sa: f64, sb: f64| {
                u[a] += sa * h;
                u[b] += sb * h;
                let v = f(&u);
                u.iter_mut().for_each(|x| *x = 0.0);
                v
            };
            let fd =
                (at(1.0, 1.0) - at(1.0, -1.0) - at(-1.0, 1.0) + at(-1.0, -1.0)) / (4.0 * h * h);
            herr = herr.max((fd - col[b]).abs());
            hmax = hmax.max(col[b].abs());
        }
    }
    (gerr / gmax, herr / hmax)
}

/// The circle with and without a metric (Christoffel first differences in the stencils), and
/// the 2-torus (two tangent directions per node, block frames): the assembled gradient (with
/// the data term, C = 7, and without it) and the assembled Newton matrix of the energy terms
/// (C = 0) match central differences of the objective. (The data term's Newton blocks leave
/// out the second derivative of π at the interpolated point z_i, a Gauss–Newton part of the
/// existing data model that does not depend on the differences: with C = 7 the matrix differs
/// from the differences by 2.5e-3 relative on this problem. It is not checked here.)
///
/// Tolerances: the gradient's central difference has truncation error h²/6 f''' ≈ 1e-10
/// relative at h = 1e-5 (measured 4e-11); the Hessian's four-point difference has round-off
/// about ε |f| / h² at h = 1e-4, ≈ 1e-8 relative to the largest entry (measured 3e-8).
/// 1e-6 leaves a margin of 30 over both; a wrong frame (a missing transport sign, F_k ≠ I)
/// is an O(1) error. The warm runs check the energy blocks that the solver kept from another
/// iterate: they are the Hessian here too (they would not be with a frame that is not
/// parallel, e.g. the Householder frame of S¹, whose sign flips between the two iterates).
#[test]
fn log_map_assembly_matches_finite_differences() {
    for (man, factors, with_metric, warm) in [
        (&Circle::new() as &dyn Manifold, 1, false, false),
        (&Circle::new(), 1, true, false),
        (&Circle::new(), 1, true, true),
        (&Torus::new(2), 2, true, false),
        (&Torus::new(2), 2, true, true),
    ] {
        let (g, _) = check(man, factors, with_metric, 7.0, warm);
        let (g0, h) = check(man, factors, with_metric, 0.0, warm);
        eprintln!(
            "{} metric {with_metric} warm {warm}: relative gradient error {g:.2e} (energy only \
             {g0:.2e}), energy Hessian {h:.2e}",
            man.name()
        );
        assert!(g < 1e-6 && g0 < 1e-6, "{}: gradient {g}, {g0}", man.name());
        assert!(h < 1e-6, "{}: Hessian {h}", man.name());
    }
}

/// The paper's embedded stencils on the 2-sphere, the circle and SO(3), with and without a
/// metric: the assembled gradient (C = 7 and C = 0) and the exact Newton matrix of the energy
/// terms (C = 0) — the projector's derivatives dP and d²P at each stencil's centre and the
/// retraction's Π at every node (Appendix C) — match central differences of the objective.
/// The values are those of the log-map check (angles 0.15–1.6 rad apart across the grid, so
/// the projector moves), placed on S² and SO(3) through the same angles. Same tolerances as
/// there: truncation and round-off of the differences are 1e-10 and 1e-8 relative, a missing
/// or mis-signed curvature term is an O(1e-2 … 1) error.
#[test]
fn embedded_assembly_matches_finite_differences() {
    use crate::manifold::{Sphere, SO3};
    let sphere = Sphere::new(2);
    let so3 = SO3::new();
    let cases: [(&dyn Manifold, usize, Embed, bool); 5] = [
        (&sphere, 2, sphere_point, false),
        (&sphere, 2, sphere_point, true),
        (&Circle::new(), 1, angles, false),
        (&Circle::new(), 1, angles, true),
        (&so3, 3, rotation, false),
    ];
    for (man, factors, embed, with_metric) in cases {
        let e = Differences::Embedded;
        let (g, _) = check_with(man, factors, embed, with_metric, 7.0, false, e);
        let (g0, h) = check_with(man, factors, embed, with_metric, 0.0, false, e);
        eprintln!(
            "{} metric {with_metric}: relative gradient error {g:.2e} (energy only {g0:.2e}), \
             energy Hessian {h:.2e}",
            man.name()
        );
        assert!(g < 1e-6 && g0 < 1e-6, "{}: gradient {g}, {g0}", man.name());
        assert!(h < 1e-6, "{}: Hessian {h}", man.name());
    }
}

/// A manifold that declares no known geometry ([`Manifold::known_geometry`]), so that the solver assembles
/// it through the generic projector-derivative code.
#[derive(Debug)]
struct Generic<T: Manifold>(T);

impl<T: Manifold> Manifold for Generic<T> {
    fn ambient_dim(&self) -> usize {
        self.0.ambient_dim()
    }
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn natural_dim(&self) -> usize {
        self.0.natural_dim()
    }
    fn name(&self) -> String {
        format!("{} (generic assembly)", self.0.name())
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        self.0.project(x, out)
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        self.0.tangent_basis(x, basis)
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        self.0.log(x, y, v)
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        self.0.from_natural(natural, out)
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        self.0.to_natural(x, out)
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.0.second_fundamental_form(x, u, v, out)
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.0.projector_derivative(x, u, out)
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.0.projector_second_derivative(x, u, v, out)
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        self.0.project_jacobian(z, out)
    }
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        self.0.half_dist2_hessian(x, y, basis, out)
    }
}

/// The closed-form embedded terms on S¹ and S² (the `sphere` kernel) against the generic
/// assembly of the same terms, entry by entry: the same matrix and gradient up to round-off
/// (each entry is a sum of a few dozen products of O(1) numbers, so 1e-12 of the largest
/// entry is some hundred ulps), with and without a metric, and with the data term.
#[test]
fn closed_form_sphere_terms_match_the_generic_assembly() {
    use crate::manifold::Sphere;
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [7, 6]).unwrap();
    let omega = (0..grid.len())
        .map(|k| {
            let x = grid.node(k);
            1.0 + 2.0 * (-((x[1] - 0.4) / 0.2).powi(2)).exp() + x[0]
        })
        .collect();
    let metric = Metric::from_values(omega).unwrap();
    let cases: [(&dyn Manifold, &dyn Manifold, usize, Embed); 2] = [
        (&Circle::new(), &Generic(Circle::new()), 1, angles),
        (&Sphere::new(2), &Generic(Sphere::new(2)), 2, sphere_point),
    ];
    for (closed, generic, factors, embed) in cases {
        for metric in [None, Some(&metric)] {
            let terms = Terms::build_with_metric(&grid, Energy::Eells, metric)
                .with_differences(Differences::Embedded);
            let assemble = |man: &dyn Manifold| {
                let data = data(&grid, man, factors, embed);
                let system = System::new(grid.len(), man, &terms, &[], &data).unwrap();
                let psi = values(&grid, man, factors, embed);
                let geo = Geometry::compute(man, &psi, grid.len(), true);
                let mut matrix = vec![0.0; system.pattern.nnz()];
                let mut grad = vec![0.0; grid.len() * man.dim()];
                EnergyBlocks::default().assemble_system(
                    &system,
                    &psi,
                    &geo,
                    StepModel::Newton,
                    &mut matrix,
                    &mut grad,
                );
                (matrix, grad)
            };
            let (m1, g1) = assemble(closed);
            let (m0, g0) = assemble(generic);
            let rel = |a: &[f64], b: &[f64]| {
                let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
                let err = a
                    .iter()
                    .zip(b)
                    .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
                err / scale
            };
            let (em, eg) = (rel(&m1, &m0), rel(&g1, &g0));
            let name = closed.name();
            eprintln!(
                "{name} metric {}: matrix {em:.1e}, gradient {eg:.1e}",
                metric.is_some()
            );
            assert!(
                em < 1e-12 && eg < 1e-12,
                "{name}: matrix {em:e}, gradient {eg:e}"
            );
            // the two paths differ somewhere, or this compared a path with itself
            assert!(m1 != m0 || g1 != g0, "{name}");
        }
    }
}

/// Log-map (intrinsic) terms on curved N, S² and SO(3), with and without a metric: the
/// assembled gradient (C = 7 and C = 0) and the exact Newton matrix of the energy terms
/// (C = 0) — Gauss–Newton blocks from the log's Jacobians in both arguments plus the Hessian of
/// r·log with the retraction's curvature (`assembly::intrinsic`) — match central differences
/// of the objective. Same values and tolerances as the embedded check; a missing second-order
/// part of log is an O(1e-2 … 1) error here (neighbours 0.15–1.6 rad apart).
#[test]
fn intrinsic_assembly_matches_finite_differences() {
    use crate::manifold::{Sphere, SO3};
    let sphere = Sphere::new(2);
    let so3 = SO3::new();
    let cases: [(&dyn Manifold, usize, Embed, bool); 4] = [
        (&sphere, 2, sphere_point, false),
        (&sphere, 2, sphere_point, true),
        (&so3, 3, rotation, false),
        (&so3, 3, rotation, true),
    ];
    for (man, factors, embed, metric) in cases {
        let run = |c| check_with(man, factors, embed, metric, c, false, Differences::LogMap);
        let (g, _) = run(7.0);
        let (g0, h) = run(0.0);
        eprintln!(
            "{} metric {metric}: relative gradient error {g:.2e} (energy only {g0:.2e}), \
             energy Hessian {h:.2e}",
            man.name()
        );
        assert!(g < 1e-6 && g0 < 1e-6, "{}: gradient {g}, {g0}", man.name());
        assert!(h < 1e-6, "{}: Hessian {h}", man.name());
    }
}
