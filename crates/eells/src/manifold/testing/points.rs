//! The single-point checks of [`check_points`], one function per group of checks, run in the
//! order below at every sampled point (the order fixes which random numbers each group draws).

use super::super::{KnownGeometry, Manifold};
use super::boundary::check_conormal;
use super::curvature::check_curvature;
use super::finite_differences::fd_project_jacobian;
use super::linalg::{add, column, coords, dot, mat_mul, mat_vec, max_abs, norm, scale};
use super::methods::{basis_of, exp, from_natural, jacobian, log, project, projector, to_natural};
use super::report::{expect, expect_close};
use super::rng::{random_tangent, seed_for, Rng};
use super::{Tolerances, EXACT, FD1, ROUND};

/// The single-point checks: projection, tangent basis, natural coordinates, exp/log near x,
/// and every curvature method (Π, dP, d²P, Dπ on and off N) against the finite-difference
/// defaults and direct finite differences.
pub fn check_points(m: &dyn Manifold, sample: &dyn Fn(&mut Rng) -> Vec<f64>, cases: usize) {
    check_points_with(m, sample, cases, &Tolerances::default());
}

/// [`check_points`] with relaxed [`Tolerances`].
pub fn check_points_with(
    m: &dyn Manifold,
    sample: &dyn Fn(&mut Rng) -> Vec<f64>,
    cases: usize,
    tol: &Tolerances,
) {
    let mut rng = Rng::new(seed_for(m, 1));
    let (p, n) = (m.ambient_dim(), m.dim());
    assert!(
        n <= p,
        "{}: dim() = {n} exceeds ambient_dim() = {p}",
        m.name()
    );
    for case in 0..cases {
        let natural = sample(&mut rng);
        let x = from_natural(m, &natural);
        assert_eq!(x.len(), p);
        let pt = Case {
            m,
            index: case,
            natural: &natural,
            x: &x,
            s: norm(&x).max(1.0),
            p,
            n,
        };
        check_on_manifold(&pt);
        check_natural_coordinates(&pt);
        let b = basis_of(m, &x);
        check_known_geometry(&pt, &b);
        if let Some(boundary) = m.boundary() {
            check_conormal(m, boundary, &x, &b, pt.s, pt.at());
        }
        check_tangent_basis(&pt, &b, tol);
        let (z, y) = check_projection_near(&pt, &mut rng, sample, tol);
        check_jacobian_off(&pt, &z, &y, tol);
        check_exp_log(&pt, &mut rng, &b, tol);
        check_curvature(&pt, &mut rng, &b, tol);
    }
}

/// A sampled point x ∈ N and what every check at it shares.
pub(super) struct Case<'a> {
    pub(super) m: &'a dyn Manifold,
    index: usize,
    natural: &'a [f64],
    pub(super) x: &'a [f64],
    /// max(1, |x|): point-sized quantities are compared relative to it.
    pub(super) s: f64,
    /// Ambient dimension p and dimension n of N.
    pub(super) p: usize,
    pub(super) n: usize,
}

impl Case<'_> {
    /// The failure context: which case, its natural coordinates and x.
    pub(super) fn at(&self) -> impl Fn() -> String + Copy + '_ {
        move || {
            format!(
                "  case {}, natural = {:?}\n  x = {:?}",
                self.index, self.natural, self.x
            )
        }
    }
}

/// Points of N are fixed by the projection.
fn check_on_manifold(pt: &Case) {
    let (m, x, s, at) = (pt.m, pt.x, pt.s, pt.at());
    expect(
        m,
        "from_natural lands on N (distance_from)",
        m.distance_from(x),
        EXACT * s,
        at,
    );
    expect_close(
        m,
        "projection fixes points of N",
        &project(m, x),
        x,
        EXACT * s,
        at,
    );
}

/// Natural coordinates convert back to the same point.
fn check_natural_coordinates(pt: &Case) {
    let (m, x, s, at) = (pt.m, pt.x, pt.s, pt.at());
    let nat = to_natural(m, x);
    let x2 = from_natural(m, &nat);
    expect_close(
        m,
        "from_natural(to_natural(x)) = x",
        &x2,
        x,
        ROUND * s,
        || format!("{}\n  to_natural(x) = {nat:?}", at()),
    );
}

/// The geometry a manifold declares through [`Manifold::known_geometry`] is the one it has.
fn check_known_geometry(pt: &Case, b: &[f64]) {
    let (m, x, s, at) = (pt.m, pt.x, pt.s, pt.at());
    let (p, n) = (pt.p, pt.n);
    if m.known_geometry() == KnownGeometry::Affine {
        // the solver drops every curvature term and treats the energy as quadratic
        assert_eq!(p, n, "{}: an affine N needs p = m", m.name());
        let z: Vec<f64> = (0..p).map(|i| x[i] + 0.37 * (i + 1) as f64).collect();
        expect_close(m, "affine: π(z) = z", &project(m, &z), &z, EXACT * s, at);
    }
    if m.known_geometry() == KnownGeometry::UnitSphere {
        // the closed-form assembly of the embedded stencils relies on exactly this
        assert_eq!(p, n + 1, "{}: a unit sphere needs p = m + 1", m.name());
        expect(m, "unit sphere: |x| = 1", (norm(x) - 1.0).abs(), ROUND, at);
        let mut z: Vec<f64> = x.iter().map(|v| 3.0 * v).collect();
        for a in 0..n {
            for (zi, bi) in z.iter_mut().zip(column(b, p, n, a)) {
                *zi += (0.5 - 0.3 * a as f64) * bi;
            }
        }
        let nz = norm(&z);
        let unit: Vec<f64> = z.iter().map(|v| v / nz).collect();
        expect_close(
            m,
            "unit sphere: projection z/|z|",
            &project(m, &z),
            &unit,
            ROUND,
            at,
        );
    }
}

/// The tangent basis `b` at x is deterministic and orthonormal, spans the range of Dπ(x) and
/// has columns along which π moves to first order.
fn check_tangent_basis(pt: &Case, b: &[f64], tol: &Tolerances) {
    let (m, x, at) = (pt.m, pt.x, pt.at());
    let (p, n) = (pt.p, pt.n);
    expect_close(
        m,
        "tangent basis is deterministic",
        &basis_of(m, x),
        b,
        0.0,
        at,
    );
    let mut gram = vec![0.0; n * n];
    for a in 0..n {
        for c in 0..n {
            gram[a * n + c] = dot(&column(b, p, n, a), &column(b, p, n, c));
        }
    }
    let eye: Vec<f64> = (0..n * n)
        .map(|i| if i % (n + 1) == 0 { 1.0 } else { 0.0 })
        .collect();
    expect_close(
        m,
        "tangent basis orthonormal (BᵀB = I)",
        &gram,
        &eye,
        EXACT,
        at,
    );
    let jx = jacobian(m, x);
    let px = projector(m, x);
    // Dπ may be the finite-difference default (accurate to ~1e-9): FD1.
    expect_close(
        m,
        "Dπ(x) = P(x) = BBᵀ on N",
        &jx,
        &px,
        tol.tangent.unwrap_or(FD1),
        at,
    );
    for a in 0..n {
        let ba = column(b, p, n, a);
        let eps = 1e-5;
        let fwd = project(m, &add(x, &ba, eps));
        let bwd = project(m, &add(x, &ba, -eps));
        // π(x + εb) − x − εb = O(ε²) ⇔ the central difference of π along b is b.
        let deriv: Vec<f64> = fwd
            .iter()
            .zip(&bwd)
            .map(|(f, g)| (f - g) / (2.0 * eps))
            .collect();
        expect_close(
            m,
            "basis vector tangent: (π(x+εb) − π(x−εb))/2ε = b",
            &deriv,
            &ba,
            tol.tangent.unwrap_or(FD1),
            || format!("{}\n  basis column {a}", at()),
        );
    }
}

/// The failure context of a point z off N near x and its projection y = π(z).
fn near_at<'a>(pt: &'a Case, z: &'a [f64], y: &'a [f64]) -> impl Fn() -> String + Copy + 'a {
    let at = pt.at();
    move || format!("{}\n  z = {z:?}\n  π(z) = {y:?}", at())
}

/// The projection of a point z near N (drawn from `rng`) lies on N, is idempotent, leaves a
/// normal residual and is nearer to z than other points of N (four more drawn by `sample`, and
/// short geodesic steps from π(z)). Returns z and π(z).
fn check_projection_near(
    pt: &Case,
    rng: &mut Rng,
    sample: &dyn Fn(&mut Rng) -> Vec<f64>,
    tol: &Tolerances,
) -> (Vec<f64>, Vec<f64>) {
    let (m, x) = (pt.m, pt.x);
    let (p, n) = (pt.p, pt.n);
    let z = off_manifold_point(m, rng, x);
    let y = project(m, &z);
    let sz = norm(&z).max(1.0);
    let atz = near_at(pt, &z, &y);
    expect(m, "π(z) lies on N", m.distance_from(&y), EXACT * sz, atz);
    expect_close(
        m,
        "π idempotent: π(π(z)) = π(z)",
        &project(m, &y),
        &y,
        EXACT * sz,
        atz,
    );
    let by = basis_of(m, &y);
    let r: Vec<f64> = z.iter().zip(&y).map(|(a, c)| a - c).collect();
    let tang = coords(&by, p, n, &r);
    expect(
        m,
        "z − π(z) normal at π(z) (first-order optimality)",
        max_abs(&tang),
        tol.tangent.unwrap_or(EXACT) * sz,
        atz,
    );
    let d0 = dot(&r, &r);
    let mut competitors: Vec<Vec<f64>> = vec![x.to_vec()];
    for _ in 0..4 {
        competitors.push(from_natural(m, &sample(rng)));
    }
    for a in 0..n {
        for t in [1e-3, -1e-3] {
            competitors.push(exp(m, &y, &scale(&column(&by, p, n, a), t)));
        }
    }
    for w in &competitors {
        let dw: f64 = z.iter().zip(w).map(|(a, c)| (a - c) * (a - c)).sum();
        // |z − w|² − |z − π(z)|² ≥ 0; round-off in the squares is ~1e-16 s².
        expect(
            m,
            "π(z) is the nearest point of N",
            (d0 - dw).max(0.0),
            EXACT * sz * sz,
            || {
                format!(
                    "{}\n  competitor w = {w:?}\n  |z−π(z)|² = {d0:e}, |z−w|² = {dw:e}",
                    atz()
                )
            },
        );
    }
    (z, y)
}

/// Dπ at the point z off N (projecting to y) agrees with central differences of π and maps
/// into the tangent space at y.
fn check_jacobian_off(pt: &Case, z: &[f64], y: &[f64], tol: &Tolerances) {
    let (m, p) = (pt.m, pt.p);
    let atz = near_at(pt, z, y);
    let jz = jacobian(m, z);
    let jfd = fd_project_jacobian(m, z);
    let jscale = max_abs(&jfd).max(1.0);
    expect_close(
        m,
        "Dπ(z) off N vs finite differences (default)",
        &jz,
        &jfd,
        FD1 * jscale,
        atz,
    );
    let pj = mat_mul(&projector(m, y), &jz, p);
    expect_close(
        m,
        "Dπ(z) maps into T_π(z)N",
        &pj,
        &jz,
        tol.tangent.unwrap_or(FD1) * jscale,
        atz,
    );
}

/// exp(x, 0) = x, and for random tangent vectors v of four lengths (drawn from `rng`),
/// exp(x, v) lies on N and log(x, exp(x, v)) = v.
fn check_exp_log(pt: &Case, rng: &mut Rng, b: &[f64], tol: &Tolerances) {
    let (m, x, s, at) = (pt.m, pt.x, pt.s, pt.at());
    let (p, n) = (pt.p, pt.n);
    expect_close(
        m,
        "exp(x, 0) = x",
        &exp(m, x, &vec![0.0; p]),
        x,
        EXACT * s,
        at,
    );
    for len in [1e-7, 1e-3, 0.3, 1.0] {
        let v = random_tangent(rng, b, p, n, len);
        let e = exp(m, x, &v);
        expect(
            m,
            "exp(x, v) lies on N",
            m.distance_from(&e),
            EXACT * s,
            || format!("{}\n  v = {v:?}\n  exp = {e:?}", at()),
        );
        let back = log(m, x, &e);
        // chordal: log(exp(v)) = P(π(x + v) − x) = v + O(κ²|v|³) (the normal part of π is
        // removed by P, its tangential part is third order)
        let allowed = if tol.chordal { len * len } else { 1.0 } * tol.log_of_exp * len;
        expect_close(
            m,
            "log(x, exp(x, v)) = v",
            &back,
            &v,
            allowed + 1e-13 * s,
            || format!("{}\n  |v| = {len:e}\n  exp = {e:?}", at()),
        );
    }
}

/// A point off N near x: a normal offset of length 0.25 plus noise of length 0.05 (well
/// inside the reach of every built-in manifold, whose curvature radii are ≥ 1).
fn off_manifold_point(m: &dyn Manifold, rng: &mut Rng, x: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let g = rng.normal_vec(p);
    let pg = mat_vec(&projector(m, x), p, &g);
    let nrm: Vec<f64> = g.iter().zip(&pg).map(|(a, b)| a - b).collect();
    let nn = norm(&nrm);
    let mut z = x.to_vec();
    if nn > 1e-6 * norm(&g) {
        z = add(&z, &nrm, 0.25 / nn);
    }
    let noise = rng.unit_vector(p);
    add(&z, &noise, 0.05)
}
