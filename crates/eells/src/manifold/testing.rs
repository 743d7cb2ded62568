//! The one shared check suite every manifold passes (compiled in tests, or with the crate
//! feature `testing` for downstream manifolds).
//!
//! [`check_manifold`] draws points from a user sampler (natural coordinates, converted with
//! [`Manifold::from_natural`]) and checks every method of the trait against its definition in
//! the module docs of [`crate::manifold`]:
//!
//! * **exact identities** (a point of N is its own projection, BᵀB = I, symmetry of Π, dP,
//!   d²P and the Hessian, dP built from Π, Dπ(x) = P(x) on N): tolerance [`EXACT`] = 1e-12
//!   relative — the identities hold in exact arithmetic, and a few ulps of round-off per
//!   operation on a dozen terms stay below 1e-13;
//! * **round trips** through the transcendental functions (exp∘log, log∘exp, |log|² = d²,
//!   natural coordinates): [`ROUND`] = 1e-10 relative (absolute 1e-13 for tiny vectors);
//! * **first differences** (central, step 1e-5, or 1e-6 for Dπ like the default): truncation
//!   h²|f'''|/6 ≲ 1e-10 and round-off 1e-16/h ≲ 1e-10, tolerance [`FD1`] = 1e-7;
//! * **second differences** (the trait's own finite-difference defaults, step 1e-4, and a
//!   Richardson-extrapolated second difference for the Hessian): truncation ≲ 1e-8 and
//!   round-off 1e-16/h² ≈ 1e-8, tolerance [`FD2`] = 1e-6.
//!
//! A wrong closed form is off by O(1) (a sign, a factor 2, a missing term), so none of these
//! tolerances can hide one; the tests in this file check that deliberately broken manifolds
//! fail. Tolerances are relative to `s = max(1, |x|)` for point-sized quantities and to the
//! sizes of the tangent vectors involved.
//!
//! The trait's finite-difference defaults are hidden by the overrides, so this module
//! re-implements them ([`fd_second_fundamental_form`], [`fd_projector_derivative`],
//! [`fd_projector_second_derivative`], [`fd_project_jacobian`]) — a test below checks that the
//! copies agree bit for bit with the defaults — and compares each closed form both with its
//! default and with an independent direct finite difference:
//!
//! * Π with the geodesic acceleration (exp(x, εw) − 2x + exp(x, −εw))/ε², polarised;
//! * dP with the central difference of P(π(x ± εu));
//! * d²P with the central difference of the closed-form dP along π(x ± εv), transporting u
//!   by Dπ(x ± εv) (∂_s π(x + su + tv) = Dπ(x + tv)u);
//! * Dπ at points off N with central differences of π (that *is* the default);
//! * the Hessian of ½d²(·, y) with second differences of ½d²(exp_x(tBc), y).
//!
//! Derivatives of d² are only checked at y' = exp_x(0.8 log_x y), which keeps y' away from the
//! cut locus of x (where d² is not smooth) on the built-in manifolds; the value checks
//! (symmetry, exp∘log, triangle inequality) use the sampled pair itself.
//!
//! The random numbers come from [`Rng`], a SplitMix64 generator, so the library needs no
//! `rand` dependency and every run checks the same points.

use super::{tangent_projector, KnownGeometry, Manifold};

/// Two points in natural coordinates, as drawn by the sampler of [`check_pairs`].
pub type Pair = (Vec<f64>, Vec<f64>);

/// Exact identities up to round-off (see the module docs).
pub const EXACT: f64 = 1e-12;
/// Round trips through exp, log, atan2 and friends.
pub const ROUND: f64 = 1e-10;
/// Comparisons with central first differences.
pub const FD1: f64 = 1e-7;
/// Comparisons with second differences (the trait's defaults).
pub const FD2: f64 = 1e-6;

/// A tiny deterministic random number generator (SplitMix64, Steele et al. 2014).
#[derive(Debug, Clone)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// Generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Rng { state: seed }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// `n` independent standard normals.
    pub fn normal_vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.normal()).collect()
    }

    /// Uniformly distributed unit vector in R^n (n ≥ 1).
    pub fn unit_vector(&mut self, n: usize) -> Vec<f64> {
        loop {
            let v = self.normal_vec(n);
            let r = norm(&v);
            if r > 1e-3 {
                return v.iter().map(|a| a / r).collect();
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Small dense helpers (row-major).

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "length mismatch in a comparison");
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

fn add(a: &[f64], b: &[f64], t: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + t * y).collect()
}

fn scale(a: &[f64], t: f64) -> Vec<f64> {
    a.iter().map(|x| t * x).collect()
}

fn column(basis: &[f64], p: usize, n: usize, a: usize) -> Vec<f64> {
    (0..p).map(|i| basis[i * n + a]).collect()
}

/// B c for a p × n basis.
fn combine(basis: &[f64], p: usize, n: usize, c: &[f64]) -> Vec<f64> {
    (0..p)
        .map(|i| (0..n).map(|a| basis[i * n + a] * c[a]).sum())
        .collect()
}

/// Bᵀ v.
fn coords(basis: &[f64], p: usize, n: usize, v: &[f64]) -> Vec<f64> {
    (0..n)
        .map(|a| (0..p).map(|i| basis[i * n + a] * v[i]).sum())
        .collect()
}

fn mat_vec(a: &[f64], p: usize, v: &[f64]) -> Vec<f64> {
    (0..p).map(|i| dot(&a[i * p..(i + 1) * p], v)).collect()
}

fn mat_mul(a: &[f64], b: &[f64], p: usize) -> Vec<f64> {
    let mut out = vec![0.0; p * p];
    for i in 0..p {
        for k in 0..p {
            let aik = a[i * p + k];
            for j in 0..p {
                out[i * p + j] += aik * b[k * p + j];
            }
        }
    }
    out
}

fn transpose(a: &[f64], p: usize) -> Vec<f64> {
    let mut out = vec![0.0; p * p];
    for i in 0..p {
        for j in 0..p {
            out[j * p + i] = a[i * p + j];
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Thin wrappers over the trait returning vectors.

fn basis_of(m: &dyn Manifold, x: &[f64]) -> Vec<f64> {
    let mut b = vec![0.0; m.ambient_dim() * m.dim()];
    m.tangent_basis(x, &mut b);
    b
}

fn project(m: &dyn Manifold, z: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; m.ambient_dim()];
    m.project(z, &mut y);
    y
}

fn exp(m: &dyn Manifold, x: &[f64], v: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; m.ambient_dim()];
    m.exp(x, v, &mut y);
    y
}

fn log(m: &dyn Manifold, x: &[f64], y: &[f64]) -> Vec<f64> {
    let mut v = vec![0.0; m.ambient_dim()];
    m.log(x, y, &mut v);
    v
}

fn projector(m: &dyn Manifold, x: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let mut out = vec![0.0; p * p];
    tangent_projector(m, x, &mut out);
    out
}

fn sff(m: &dyn Manifold, x: &[f64], u: &[f64], v: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; m.ambient_dim()];
    m.second_fundamental_form(x, u, v, &mut out);
    out
}

fn dp(m: &dyn Manifold, x: &[f64], u: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let mut out = vec![0.0; p * p];
    m.projector_derivative(x, u, &mut out);
    out
}

fn d2p(m: &dyn Manifold, x: &[f64], u: &[f64], v: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let mut out = vec![0.0; p * p];
    m.projector_second_derivative(x, u, v, &mut out);
    out
}

fn jacobian(m: &dyn Manifold, z: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let mut out = vec![0.0; p * p];
    m.project_jacobian(z, &mut out);
    out
}

fn hessian(m: &dyn Manifold, x: &[f64], y: &[f64], basis: &[f64]) -> Vec<f64> {
    let n = m.dim();
    let mut out = vec![0.0; n * n];
    m.half_dist2_hessian(x, y, basis, &mut out);
    out
}

fn from_natural(m: &dyn Manifold, natural: &[f64]) -> Vec<f64> {
    assert_eq!(
        natural.len(),
        m.natural_dim(),
        "{}: sampler returned {} natural coordinates, natural_dim() is {}",
        m.name(),
        natural.len(),
        m.natural_dim()
    );
    let mut x = vec![0.0; m.ambient_dim()];
    if let Err(e) = m.from_natural(natural, &mut x) {
        panic!(
            "{}: from_natural rejected a sampled value {natural:?}: {e}",
            m.name()
        );
    }
    assert!(
        x.iter().all(|v| v.is_finite()),
        "{}: from_natural({natural:?}) gave non-finite {x:?}",
        m.name()
    );
    x
}

fn to_natural(m: &dyn Manifold, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; m.natural_dim()];
    m.to_natural(x, &mut out);
    out
}

/// Random tangent vector at x (basis `b`) of length `len`.
fn random_tangent(rng: &mut Rng, b: &[f64], p: usize, n: usize, len: f64) -> Vec<f64> {
    let c = rng.unit_vector(n);
    scale(&combine(b, p, n, &c), len)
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

// ---------------------------------------------------------------------------------------------
// Failure reporting.

/// Panic unless `err ≤ tol`, naming the manifold, the check and the numbers.
#[track_caller]
fn expect(m: &dyn Manifold, check: &str, err: f64, tol: f64, context: impl FnOnce() -> String) {
    if err.is_nan() || err > tol {
        panic!(
            "{}: {check}: error {err:.3e} exceeds tolerance {tol:.1e}\n{}",
            m.name(),
            context()
        );
    }
}

/// Compare two arrays entrywise: max |got − want| ≤ tol.
#[track_caller]
fn expect_close(
    m: &dyn Manifold,
    check: &str,
    got: &[f64],
    want: &[f64],
    tol: f64,
    context: impl FnOnce() -> String,
) {
    let err = max_diff(got, want);
    expect(m, check, err, tol, || {
        format!("{}\n  got  = {got:?}\n  want = {want:?}", context())
    });
}

// ---------------------------------------------------------------------------------------------
// Re-implementations of the trait's finite-difference defaults.

const CORNERS: [(f64, f64, f64); 4] = [
    (1.0, 1.0, 1.0),
    (1.0, -1.0, -1.0),
    (-1.0, 1.0, -1.0),
    (-1.0, -1.0, 1.0),
];

/// Copy of the default [`Manifold::second_fundamental_form`]: central second differences of
/// π with step 1e-4 / max(|u|, |v|), tangential part removed.
pub fn fd_second_fundamental_form(m: &dyn Manifold, x: &[f64], u: &[f64], v: &[f64]) -> Vec<f64> {
    let (p, n) = (m.ambient_dim(), m.dim());
    let sc = norm(u).max(norm(v)).max(1e-300);
    let eps = 1e-4 / sc;
    let mut acc = vec![0.0; p];
    let mut z = vec![0.0; p];
    let mut y = vec![0.0; p];
    for (ss, tt, sign) in CORNERS {
        for i in 0..p {
            z[i] = x[i] + eps * (ss * u[i] + tt * v[i]);
        }
        m.project(&z, &mut y);
        for i in 0..p {
            acc[i] += sign * y[i];
        }
    }
    let mut out: Vec<f64> = acc.iter().map(|a| a / (4.0 * eps * eps)).collect();
    let b = basis_of(m, x);
    for a in 0..n {
        let c: f64 = (0..p).map(|i| b[i * n + a] * out[i]).sum();
        for i in 0..p {
            out[i] -= c * b[i * n + a];
        }
    }
    out
}

/// Copy of the default [`Manifold::projector_derivative`] built on
/// [`fd_second_fundamental_form`]: Σ_a Π(u, b_a) b_aᵀ + b_a Π(u, b_a)ᵀ.
pub fn fd_projector_derivative(m: &dyn Manifold, x: &[f64], u: &[f64]) -> Vec<f64> {
    let (p, n) = (m.ambient_dim(), m.dim());
    let basis = basis_of(m, x);
    let mut out = vec![0.0; p * p];
    for a in 0..n {
        let b = column(&basis, p, n, a);
        let h = fd_second_fundamental_form(m, x, u, &b);
        for i in 0..p {
            for j in 0..p {
                out[i * p + j] += h[i] * b[j] + b[i] * h[j];
            }
        }
    }
    out
}

/// Copy of the default [`Manifold::projector_second_derivative`]: four-point central
/// differences of P(π(x + εsu + εtv)), step 1e-4 / max(|u|, |v|).
pub fn fd_projector_second_derivative(
    m: &dyn Manifold,
    x: &[f64],
    u: &[f64],
    v: &[f64],
) -> Vec<f64> {
    let p = m.ambient_dim();
    let sc = norm(u).max(norm(v)).max(1e-300);
    let eps = 1e-4 / sc;
    let mut out = vec![0.0; p * p];
    let mut z = vec![0.0; p];
    let mut y = vec![0.0; p];
    let mut proj = vec![0.0; p * p];
    for (ss, tt, sign) in CORNERS {
        for i in 0..p {
            z[i] = x[i] + eps * (ss * u[i] + tt * v[i]);
        }
        m.project(&z, &mut y);
        tangent_projector(m, &y, &mut proj);
        for (o, q) in out.iter_mut().zip(&proj) {
            *o += sign * q;
        }
    }
    out.iter_mut().for_each(|o| *o /= 4.0 * eps * eps);
    out
}

/// Copy of the default [`Manifold::project_jacobian`]: central differences of π with step
/// 1e-6 · max(|z|, 1).
pub fn fd_project_jacobian(m: &dyn Manifold, z: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let eps = 1e-6 * norm(z).max(1.0);
    let mut out = vec![0.0; p * p];
    let mut zp = z.to_vec();
    let mut yp = vec![0.0; p];
    let mut ym = vec![0.0; p];
    for j in 0..p {
        zp[j] = z[j] + eps;
        m.project(&zp, &mut yp);
        zp[j] = z[j] - eps;
        m.project(&zp, &mut ym);
        zp[j] = z[j];
        for i in 0..p {
            out[i * p + j] = (yp[i] - ym[i]) / (2.0 * eps);
        }
    }
    out
}

/// The Hessian of f = ½d²(·, y) at x in `basis` (n × n) from second differences of
/// t ↦ f(exp_x(t B c)), Richardson-extrapolated from steps h and h/2 (error O(h⁴)), diagonal
/// entries from c = e_a and off-diagonal ones by polarisation with c = e_a ± e_b.
pub fn fd_half_dist2_hessian(
    m: &dyn Manifold,
    x: &[f64],
    y: &[f64],
    basis: &[f64],
    h: f64,
) -> Vec<f64> {
    let (p, n) = (m.ambient_dim(), m.dim());
    let f = |c: &[f64], t: f64| -> f64 {
        let v = scale(&combine(basis, p, n, c), t);
        0.5 * m.dist2(&exp(m, x, &v), y)
    };
    let f0 = f(&vec![0.0; n], 0.0);
    let second = |c: &[f64], h: f64| (f(c, h) - 2.0 * f0 + f(c, -h)) / (h * h);
    let q = |c: &[f64]| (4.0 * second(c, h / 2.0) - second(c, h)) / 3.0;
    let mut out = vec![0.0; n * n];
    let unit = |a: usize| -> Vec<f64> { (0..n).map(|i| if i == a { 1.0 } else { 0.0 }).collect() };
    for a in 0..n {
        out[a * n + a] = q(&unit(a));
        for b in 0..a {
            let plus = add(&unit(a), &unit(b), 1.0);
            let minus = add(&unit(a), &unit(b), -1.0);
            let hab = (q(&plus) - q(&minus)) / 4.0;
            out[a * n + b] = hab;
            out[b * n + a] = hab;
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// The suite.

/// Seed derived from the manifold's name (FNV-1a), so different manifolds see different
/// points but every run the same ones.
fn seed_for(m: &dyn Manifold, salt: u64) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ salt;
    for b in m.name().bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// Run every check on `cases` sampled points and `cases` sampled pairs of points.
///
/// `sample` returns a point in natural coordinates (it must be accepted by
/// [`Manifold::from_natural`]). Panics with a message naming the manifold, the check and the
/// numbers on the first failure.
pub fn check_manifold(m: &dyn Manifold, sample: &dyn Fn(&mut Rng) -> Vec<f64>, cases: usize) {
    check_manifold_with(m, sample, cases, &Tolerances::default());
}

/// [`check_manifold`] with relaxed [`Tolerances`], for discretised manifolds (a mesh).
pub fn check_manifold_with(
    m: &dyn Manifold,
    sample: &dyn Fn(&mut Rng) -> Vec<f64>,
    cases: usize,
    tol: &Tolerances,
) {
    check_points_with(m, sample, cases, tol);
    check_pairs_with(m, &|rng: &mut Rng| (sample(rng), sample(rng)), cases, tol);
}

/// Tolerances of the checks that a *discretised* manifold can only meet up to its resolution.
///
/// [`Tolerances::default`] is the strict set of the module docs, which every smooth
/// manifold meets; the exact identities (BᵀB = I, symmetries, π idempotent and nearest,
/// |log|² = d², log tangent, …) are never relaxed. A triangle mesh with smoothed tangent
/// planes (`MeshSurface`) relaxes these, with the reasons in its own tests:
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    /// The checks that tie π to the tangent basis — z − π(z) normal at π(z), Dπ(x) = P(x),
    /// (π(x+εb) − π(x−εb))/2ε = b, Dπ(z) maps into T_π(z)N. `None`: the strict defaults
    /// (EXACT for the first, FD1 for the others).
    pub tangent: Option<f64>,
    /// Whether the tangent projector P is the one of the points of N (true for every smooth
    /// submanifold). Only then are Π compared with second differences of π and of exp and dP
    /// with Π; a mesh whose tangent planes come from smoothed normals sets it to false.
    pub tangents_from_positions: bool,
    /// log(exp(v)) = v, relative to |v|. Default [`ROUND`]. (On a polyhedron the straightest
    /// geodesic exp(v) need not be the shortest path back: another one may pass a vertex on
    /// the other side.)
    pub log_of_exp: f64,
    /// Relative tolerance of the other geodesic identities: d symmetric, exp(log(y)) = y.
    /// Default [`ROUND`].
    pub geodesic: f64,
    /// The triangle inequality d(x,w) ≤ d(x,y) + d(y,w), relative. Default [`EXACT`].
    pub triangle_inequality: f64,
    /// ∇d² = −2 log against central differences. Default [`FD1`].
    pub gradient: f64,
    /// The Hessian of ½d² against second differences. Default [`FD2`].
    pub hessian: f64,
    /// dP and d²P against central differences of P and dP. Default [`FD1`].
    pub projector: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            tangent: None,
            tangents_from_positions: true,
            log_of_exp: ROUND,
            geodesic: ROUND,
            triangle_inequality: EXACT,
            gradient: FD1,
            hessian: FD2,
            projector: FD1,
        }
    }
}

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
        let s = norm(&x).max(1.0);
        let at = || format!("  case {case}, natural = {natural:?}\n  x = {x:?}");

        // --- points of N are fixed by the projection -------------------------------------
        expect(
            m,
            "from_natural lands on N (distance_from)",
            m.distance_from(&x),
            EXACT * s,
            at,
        );
        expect_close(
            m,
            "projection fixes points of N",
            &project(m, &x),
            &x,
            EXACT * s,
            at,
        );

        // --- natural coordinates --------------------------------------------------------
        let nat = to_natural(m, &x);
        let x2 = from_natural(m, &nat);
        expect_close(
            m,
            "from_natural(to_natural(x)) = x",
            &x2,
            &x,
            ROUND * s,
            || format!("{}\n  to_natural(x) = {nat:?}", at()),
        );

        // --- tangent basis ----------------------------------------------------------------
        let b = basis_of(m, &x);
        if m.known_geometry() == KnownGeometry::Affine {
            // the solver drops every curvature term and treats the energy as quadratic
            assert_eq!(p, n, "{}: an affine N needs p = m", m.name());
            let z: Vec<f64> = (0..p).map(|i| x[i] + 0.37 * (i + 1) as f64).collect();
            expect_close(m, "affine: π(z) = z", &project(m, &z), &z, EXACT * s, at);
        }
        if m.known_geometry() == KnownGeometry::UnitSphere {
            // the closed-form assembly of the embedded stencils relies on exactly this
            assert_eq!(p, n + 1, "{}: a unit sphere needs p = m + 1", m.name());
            expect(m, "unit sphere: |x| = 1", (norm(&x) - 1.0).abs(), ROUND, at);
            let mut z: Vec<f64> = x.iter().map(|v| 3.0 * v).collect();
            for a in 0..n {
                for (zi, bi) in z.iter_mut().zip(column(&b, p, n, a)) {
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
        if let Some(boundary) = m.boundary() {
            check_conormal(m, boundary, &x, &b, s, at);
        }
        expect_close(
            m,
            "tangent basis is deterministic",
            &basis_of(m, &x),
            &b,
            0.0,
            at,
        );
        let mut gram = vec![0.0; n * n];
        for a in 0..n {
            for c in 0..n {
                gram[a * n + c] = dot(&column(&b, p, n, a), &column(&b, p, n, c));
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
        let jx = jacobian(m, &x);
        let px = projector(m, &x);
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
            let ba = column(&b, p, n, a);
            let eps = 1e-5;
            let fwd = project(m, &add(&x, &ba, eps));
            let bwd = project(m, &add(&x, &ba, -eps));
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

        // --- projection of points near N ---------------------------------------------------
        let z = off_manifold_point(m, &mut rng, &x);
        let y = project(m, &z);
        let sz = norm(&z).max(1.0);
        let atz = || format!("{}\n  z = {z:?}\n  π(z) = {y:?}", at());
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
        let mut competitors: Vec<Vec<f64>> = vec![x.clone()];
        for _ in 0..4 {
            competitors.push(from_natural(m, &sample(&mut rng)));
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

        // --- Dπ off N ---------------------------------------------------------------------
        let jz = jacobian(m, &z);
        let jfd = fd_project_jacobian(m, &z);
        let jscale = max_abs(&jfd).max(1.0);
        expect_close(
            m,
            "Dπ(z) off N vs finite differences (default)",
            &jz,
            &jfd,
            FD1 * jscale,
            atz,
        );
        let pj = mat_mul(&projector(m, &y), &jz, p);
        expect_close(
            m,
            "Dπ(z) maps into T_π(z)N",
            &pj,
            &jz,
            tol.tangent.unwrap_or(FD1) * jscale,
            atz,
        );

        // --- exp / log near x ---------------------------------------------------------------
        expect_close(
            m,
            "exp(x, 0) = x",
            &exp(m, &x, &vec![0.0; p]),
            &x,
            EXACT * s,
            at,
        );
        for len in [1e-7, 1e-3, 0.3, 1.0] {
            let v = random_tangent(&mut rng, &b, p, n, len);
            let e = exp(m, &x, &v);
            expect(
                m,
                "exp(x, v) lies on N",
                m.distance_from(&e),
                EXACT * s,
                || format!("{}\n  v = {v:?}\n  exp = {e:?}", at()),
            );
            let back = log(m, &x, &e);
            expect_close(
                m,
                "log(x, exp(x, v)) = v",
                &back,
                &v,
                tol.log_of_exp * len + 1e-13 * s,
                || format!("{}\n  |v| = {len:e}\n  exp = {e:?}", at()),
            );
        }

        // --- curvature: Π, dP, d²P ----------------------------------------------------------
        for _ in 0..2 {
            let lu = rng.range(0.5, 2.0);
            let lv = rng.range(0.5, 2.0);
            let u = random_tangent(&mut rng, &b, p, n, lu);
            let v = random_tangent(&mut rng, &b, p, n, lv);
            let uv = lu * lv;
            let atuv = || format!("{}\n  u = {u:?}\n  v = {v:?}", at());

            // Π
            let h = sff(m, &x, &u, &v);
            expect_close(
                m,
                "Π symmetric: Π(u,v) = Π(v,u)",
                &sff(m, &x, &v, &u),
                &h,
                EXACT * uv * s,
                atuv,
            );
            expect(
                m,
                "Π(u,v) normal: BᵀΠ = 0",
                max_abs(&coords(&b, p, n, &h)),
                EXACT * uv * s,
                atuv,
            );
            if tol.tangents_from_positions {
                let hfd = fd_second_fundamental_form(m, &x, &u, &v);
                expect_close(
                    m,
                    "Π vs finite-difference default",
                    &h,
                    &hfd,
                    FD2 * uv * s,
                    atuv,
                );
                let accel = |w: &[f64]| -> Vec<f64> {
                    let eps = 1e-4 / norm(w);
                    let f = exp(m, &x, &scale(w, eps));
                    let g = exp(m, &x, &scale(w, -eps));
                    (0..p)
                        .map(|i| (f[i] - 2.0 * x[i] + g[i]) / (eps * eps))
                        .collect()
                };
                let ap = accel(&add(&u, &v, 1.0));
                let am = accel(&add(&u, &v, -1.0));
                let hgeo: Vec<f64> = ap.iter().zip(&am).map(|(a, c)| (a - c) / 4.0).collect();
                expect_close(
                    m,
                    "Π vs geodesic acceleration of exp (polarised)",
                    &h,
                    &hgeo,
                    FD2 * uv * s,
                    atuv,
                );
            }

            // dP
            let dpu = dp(m, &x, &u);
            expect_close(
                m,
                "dP[u] symmetric matrix",
                &transpose(&dpu, p),
                &dpu,
                EXACT * lu,
                atuv,
            );
            if tol.tangents_from_positions {
                let mut from_pi = vec![0.0; p * p];
                for a in 0..n {
                    let ba = column(&b, p, n, a);
                    let ha = sff(m, &x, &u, &ba);
                    for i in 0..p {
                        for j in 0..p {
                            from_pi[i * p + j] += ha[i] * ba[j] + ba[i] * ha[j];
                        }
                    }
                }
                expect_close(
                    m,
                    "dP[u] = Σ Π(u,b)bᵀ + bΠ(u,b)ᵀ (closed-form Π)",
                    &dpu,
                    &from_pi,
                    EXACT * lu * s,
                    atuv,
                );
                expect_close(
                    m,
                    "dP[u] vs finite-difference default",
                    &dpu,
                    &fd_projector_derivative(m, &x, &u),
                    FD2 * lu * s,
                    atuv,
                );
            }
            let eps = 1e-5 / lu;
            let pf = projector(m, &project(m, &add(&x, &u, eps)));
            let pb = projector(m, &project(m, &add(&x, &u, -eps)));
            let dpd: Vec<f64> = pf
                .iter()
                .zip(&pb)
                .map(|(a, c)| (a - c) / (2.0 * eps))
                .collect();
            expect_close(
                m,
                "dP[u] vs central difference of P(π(x ± εu))",
                &dpu,
                &dpd,
                tol.projector * lu,
                atuv,
            );

            // d²P
            let d2 = d2p(m, &x, &u, &v);
            expect_close(
                m,
                "d²P[u,v] symmetric in u, v",
                &d2p(m, &x, &v, &u),
                &d2,
                EXACT * uv * s,
                atuv,
            );
            expect_close(
                m,
                "d²P[u,v] symmetric matrix",
                &transpose(&d2, p),
                &d2,
                EXACT * uv * s,
                atuv,
            );
            let d2fd = fd_projector_second_derivative(m, &x, &u, &v);
            expect_close(
                m,
                "d²P[u,v] vs finite-difference default",
                &d2,
                &d2fd,
                FD2 * uv * s,
                atuv,
            );
            let eps = 1e-5 / lv;
            let zf = add(&x, &v, eps);
            let zb = add(&x, &v, -eps);
            let uf = mat_vec(&jacobian(m, &zf), p, &u);
            let ub = mat_vec(&jacobian(m, &zb), p, &u);
            let df = dp(m, &project(m, &zf), &uf);
            let db = dp(m, &project(m, &zb), &ub);
            let d2d: Vec<f64> = df
                .iter()
                .zip(&db)
                .map(|(a, c)| (a - c) / (2.0 * eps))
                .collect();
            expect_close(
                m,
                "d²P[u,v] vs central difference of dP along π(x ± εv)",
                &d2,
                &d2d,
                tol.projector * uv * s,
                atuv,
            );
        }
    }
}

/// The declared boundary at points of ∂N drawn by `sample` (natural coordinates): at every one
/// the conormal exists and is a unit tangent vector pointing out of N (see [`check_points`] for
/// the checks at points inside N, which also check the conormal wherever one is reported).
pub fn check_boundary_points(
    m: &dyn Manifold,
    sample: &dyn Fn(&mut Rng) -> Vec<f64>,
    cases: usize,
) {
    let boundary = m
        .boundary()
        .unwrap_or_else(|| panic!("{}: declares no boundary", m.name()));
    let mut rng = Rng::new(seed_for(m, 3));
    let mut nu = vec![0.0; m.ambient_dim()];
    for case in 0..cases {
        let natural = sample(&mut rng);
        let x = from_natural(m, &natural);
        let at = || format!("  boundary case {case}, natural = {natural:?}\n  x = {x:?}");
        assert!(
            boundary.boundary_conormal(&x, &mut nu),
            "{}: no conormal on the boundary\n{}",
            m.name(),
            at()
        );
        let s = norm(&x).max(1.0);
        check_conormal(m, boundary, &x, &basis_of(m, &x), s, at);
    }
}

/// Where x lies on ∂N, the conormal is a unit tangent vector pointing out of N: a small move
/// along it is clamped back onto ∂N (it moves x by less than half its length), a move against
/// it stays on N (it moves x by more).
fn check_conormal(
    m: &dyn Manifold,
    boundary: &dyn super::Boundary,
    x: &[f64],
    b: &[f64],
    s: f64,
    at: impl Fn() -> String,
) {
    let (p, n) = (m.ambient_dim(), m.dim());
    let mut nu = vec![0.0; p];
    if !boundary.boundary_conormal(x, &mut nu) {
        return;
    }
    expect(m, "boundary: |ν| = 1", (norm(&nu) - 1.0).abs(), ROUND, &at);
    let tangent = combine(b, p, n, &coords(b, p, n, &nu));
    expect_close(m, "boundary: ν tangent", &tangent, &nu, ROUND, &at);
    let eps = 1e-6 * s;
    let out = norm(&add(&project(m, &add(x, &nu, eps)), x, -1.0));
    let inward = norm(&add(&project(m, &add(x, &nu, -eps)), x, -1.0));
    expect(
        m,
        "boundary: ν points out of N",
        (out / eps - 0.5).max(0.0),
        0.0,
        &at,
    );
    expect(
        m,
        "boundary: −ν points into N",
        (0.5 - inward / eps).max(0.0),
        0.0,
        &at,
    );
}

/// The two-point checks on `cases` pairs from `pair` (natural coordinates): dist2 symmetric,
/// zero on the diagonal, equal to |log|², triangle inequality, exp(x, log(x, y)) = y, and at
/// y' = exp_x(0.8 log_x y): the gradient −2 log and the Hessian of ½d² against finite
/// differences, the Hessian's symmetry and basis independence, and its value I at y = x.
pub fn check_pairs(m: &dyn Manifold, pair: &dyn Fn(&mut Rng) -> Pair, cases: usize) {
    check_pairs_with(m, pair, cases, &Tolerances::default());
}

/// [`check_pairs`] with relaxed [`Tolerances`].
pub fn check_pairs_with(
    m: &dyn Manifold,
    pair: &dyn Fn(&mut Rng) -> Pair,
    cases: usize,
    tol: &Tolerances,
) {
    let mut rng = Rng::new(seed_for(m, 2));
    let (p, n) = (m.ambient_dim(), m.dim());
    let mut previous: Option<Vec<f64>> = None;
    for case in 0..cases {
        let (nx, ny) = pair(&mut rng);
        let x = from_natural(m, &nx);
        let y = from_natural(m, &ny);
        let s = norm(&x).max(norm(&y)).max(1.0);
        let at = || format!("  pair {case}\n  x = {x:?}\n  y = {y:?}");

        // --- parallel transport, where offered: the tangent basis is a parallel frame -------
        // (T B_y = B_x, column by column), which the log-map assembly relies on
        let (mut bx, mut by) = (vec![0.0; p * n], vec![0.0; p * n]);
        m.tangent_basis(&x, &mut bx);
        m.tangent_basis(&y, &mut by);
        let (mut col, mut moved) = (vec![0.0; p], vec![0.0; p]);
        if let Some(frame) = m.parallel_frame() {
            for a in 0..n {
                (0..p).for_each(|i| col[i] = by[i * n + a]);
                frame.parallel_transport(&x, &y, &col, &mut moved);
                let err = (0..p)
                    .map(|i| (moved[i] - bx[i * n + a]).abs())
                    .fold(0.0, f64::max);
                expect(m, "parallel transport maps B_y to B_x", err, ROUND, at);
            }
        }

        // --- the chart of the log-map differences, where offered: log in the frame at x is
        // the wrapped chart difference (away from the cut locus)
        let (mut cx, mut cy) = (vec![0.0; n], vec![0.0; n]);
        if let Some(frame) = m.parallel_frame() {
            frame.chart(&x, &mut cx);
            frame.chart(&y, &mut cy);
            let l = log(m, &x, &y);
            for a in 0..n {
                let period = frame.chart_period(a);
                let d = crate::energy::wrap(cy[a] - cx[a], period);
                if period > 0.0 && d.abs() > 0.5 * period - 1e-6 {
                    continue;
                }
                let la: f64 = (0..p).map(|i| bx[i * n + a] * l[i]).sum();
                expect(
                    m,
                    "log in the frame = wrapped chart difference",
                    (la - d).abs(),
                    ROUND * s,
                    at,
                );
            }
        }

        // --- the distance ------------------------------------------------------------------
        let dxx = m.dist2(&x, &x).max(0.0).sqrt();
        expect(m, "d(x, x) = 0", dxx, EXACT * s, at);
        expect(m, "log(x, x) = 0", max_abs(&log(m, &x, &x)), EXACT * s, at);
        let dxy = m.dist2(&x, &y);
        let dyx = m.dist2(&y, &x);
        let big = dxy.max(1.0);
        expect(
            m,
            "dist2 symmetric",
            (dxy - dyx).abs(),
            tol.geodesic * big,
            || format!("{}\n  d²(x,y) = {dxy:e}, d²(y,x) = {dyx:e}", at()),
        );
        let l = log(m, &x, &y);
        let ll = dot(&l, &l);
        expect(
            m,
            "dist2(x, y) = |log_x(y)|²",
            (ll - dxy).abs(),
            ROUND * big,
            || format!("{}\n  d² = {dxy:e}, |log|² = {ll:e}", at()),
        );
        let bx = basis_of(m, &x);
        let lt = combine(&bx, p, n, &coords(&bx, p, n, &l));
        expect_close(
            m,
            "log_x(y) tangent at x",
            &lt,
            &l,
            EXACT * norm(&l).max(1.0),
            at,
        );
        expect_close(
            m,
            "exp(x, log(x, y)) = y",
            &exp(m, &x, &l),
            &y,
            tol.geodesic * s,
            at,
        );
        if let Some(w) = &previous {
            let (a, c, d) = (m.dist2(&x, w).sqrt(), dxy.sqrt(), m.dist2(&y, w).sqrt());
            expect(
                m,
                "triangle inequality d(x,w) ≤ d(x,y) + d(y,w)",
                a - c - d,
                tol.triangle_inequality * s,
                || {
                    format!(
                        "{}\n  w = {w:?}\n  d(x,w) = {a}, d(x,y) = {c}, d(y,w) = {d}",
                        at()
                    )
                },
            );
        }
        previous = Some(y.clone());

        // --- derivatives of d² at a pair away from the cut locus ----------------------------
        let y1 = exp(m, &x, &scale(&l, 0.8));
        let l1 = log(m, &x, &y1);
        let at1 = || format!("{}\n  y' = exp_x(0.8 log_x y) = {y1:?}", at());
        let d1 = m.dist2(&x, &y1).sqrt().max(1.0);
        for a in 0..=n {
            // the basis vectors, then one random direction
            let dir = if a < n {
                column(&bx, p, n, a)
            } else {
                random_tangent(&mut rng, &bx, p, n, 1.0)
            };
            let h = 1e-5;
            let gp = m.dist2(&project(m, &add(&x, &dir, h)), &y1);
            let gm = m.dist2(&project(m, &add(&x, &dir, -h)), &y1);
            let fd = (gp - gm) / (2.0 * h);
            let exact = -2.0 * dot(&l1, &dir);
            expect(
                m,
                "∇_x d²(x,y) = −2 log_x(y) vs finite differences along π(x ± h b)",
                (fd - exact).abs(),
                tol.gradient * d1,
                || {
                    format!(
                        "{}\n  direction {dir:?}\n  finite difference {fd}, −2⟨log, b⟩ = {exact}",
                        at1()
                    )
                },
            );
        }
        let hx = hessian(m, &x, &y1, &bx);
        let hscale = max_abs(&hx).max(1.0);
        let hxt: Vec<f64> = (0..n * n).map(|k| hx[(k % n) * n + k / n]).collect();
        expect_close(
            m,
            "Hessian of ½d² symmetric",
            &hxt,
            &hx,
            EXACT * hscale,
            at1,
        );
        let hfd = fd_half_dist2_hessian(m, &x, &y1, &bx, 2e-3);
        expect_close(
            m,
            "Hessian of ½d²(·,y) vs second differences along exp",
            &hx,
            &hfd,
            tol.hessian * hscale,
            at1,
        );
        // Basis independence: in the basis B Q the Hessian is Qᵀ H Q.
        let q = random_orthogonal(&mut rng, n);
        let mut bq = vec![0.0; p * n];
        for i in 0..p {
            for c in 0..n {
                bq[i * n + c] = (0..n).map(|a| bx[i * n + a] * q[a * n + c]).sum();
            }
        }
        let hq = hessian(m, &x, &y1, &bq);
        let mut want = vec![0.0; n * n];
        for a in 0..n {
            for c in 0..n {
                want[a * n + c] = (0..n)
                    .flat_map(|i| (0..n).map(move |j| (i, j)))
                    .map(|(i, j)| q[i * n + a] * hx[i * n + j] * q[j * n + c])
                    .sum();
            }
        }
        expect_close(
            m,
            "Hessian in the rotated basis BQ is QᵀHQ",
            &hq,
            &want,
            EXACT * hscale * n as f64,
            at1,
        );
        let eye: Vec<f64> = (0..n * n)
            .map(|i| if i % (n + 1) == 0 { 1.0 } else { 0.0 })
            .collect();
        expect_close(
            m,
            "Hessian of ½d²(·, x) at x is the identity",
            &hessian(m, &x, &x, &bx),
            &eye,
            ROUND,
            at,
        );
    }
}

/// A uniformly distributed random rotation (from a uniform unit quaternion), as nine
/// row-major entries.
pub fn random_rotation(rng: &mut Rng) -> Vec<f64> {
    let q = rng.unit_vector(4);
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    vec![
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

/// A random n × n orthogonal matrix (Gram–Schmidt on a Gaussian matrix), row-major.
fn random_orthogonal(rng: &mut Rng, n: usize) -> Vec<f64> {
    let mut cols: Vec<Vec<f64>> = Vec::new();
    while cols.len() < n {
        let mut v = rng.normal_vec(n);
        for c in &cols {
            let d = dot(&v, c);
            v = add(&v, c, -d);
        }
        let r = norm(&v);
        if r > 1e-3 {
            cols.push(scale(&v, 1.0 / r));
        }
    }
    let mut q = vec![0.0; n * n];
    for (c, col) in cols.iter().enumerate() {
        for i in 0..n {
            q[i * n + c] = col[i];
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::{Euclidean, Sphere};

    /// Forwards only the required methods, so every other method is the trait default.
    #[derive(Debug)]
    struct Defaults<M>(M);

    impl<M: Manifold> Manifold for Defaults<M> {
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
            format!("defaults of {}", self.0.name())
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
    }

    #[test]
    fn rng_is_deterministic_and_uniform() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        let mean: f64 = (0..10_000).map(|_| a.uniform()).sum::<f64>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
        let var: f64 = (0..10_000).map(|_| a.normal().powi(2)).sum::<f64>() / 10_000.0;
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
    }

    #[test]
    fn reimplemented_defaults_match_the_trait_defaults_exactly() {
        let m = Defaults(Sphere::new(3));
        let mut rng = Rng::new(3);
        for _ in 0..5 {
            let x = project(&m, &rng.normal_vec(4));
            let b = basis_of(&m, &x);
            let u = random_tangent(&mut rng, &b, 4, 3, 1.3);
            let v = random_tangent(&mut rng, &b, 4, 3, 0.7);
            let z = add(&x, &rng.normal_vec(4), 0.2);
            assert_eq!(
                sff(&m, &x, &u, &v),
                fd_second_fundamental_form(&m, &x, &u, &v)
            );
            assert_eq!(dp(&m, &x, &u), fd_projector_derivative(&m, &x, &u));
            assert_eq!(
                d2p(&m, &x, &u, &v),
                fd_projector_second_derivative(&m, &x, &u, &v)
            );
            assert_eq!(jacobian(&m, &z), fd_project_jacobian(&m, &z));
        }
    }

    #[test]
    fn point_checks_pass_for_euclidean_defaults() {
        // The flat case: every default is exact (identity Hessian included).
        let m = Defaults(Euclidean::new(3));
        check_manifold(&m, &|r: &mut Rng| r.normal_vec(3), 10);
    }

    /// A sphere with one deliberately wrong closed form, to show the suite fails.
    #[derive(Debug)]
    struct Broken(Sphere, u8);

    impl Manifold for Broken {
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
            format!("broken({}) {}", self.1, self.0.name())
        }
        fn project(&self, x: &[f64], out: &mut [f64]) {
            self.0.project(x, out)
        }
        fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
            self.0.tangent_basis(x, basis)
        }
        fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
            self.0.log(x, y, v);
            if self.1 == 0 {
                v.iter_mut().for_each(|a| *a *= 1.0 + 1e-6);
            }
        }
        fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
            self.0.exp(x, v, out)
        }
        fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
            self.0.dist2(x, y)
        }
        fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
            self.0.from_natural(natural, out)
        }
        fn to_natural(&self, x: &[f64], out: &mut [f64]) {
            self.0.to_natural(x, out)
        }
        fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
            self.0.second_fundamental_form(x, u, v, out);
            if self.1 == 1 {
                out.iter_mut().for_each(|a| *a *= 1.001);
            }
        }
        fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
            self.0.projector_derivative(x, u, out)
        }
        fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
            self.0.projector_second_derivative(x, u, v, out);
            if self.1 == 2 {
                // drop the 2 (u·v) x xᵀ term
                let p = x.len();
                let c = 2.0 * dot(u, v);
                for i in 0..p {
                    for j in 0..p {
                        out[i * p + j] -= c * x[i] * x[j];
                    }
                }
            }
        }
        fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
            self.0.project_jacobian(z, out);
            if self.1 == 3 {
                // the Jacobian at |z| = 1, i.e. P(π(z)) without the 1/|z|
                let r = norm(z);
                out.iter_mut().for_each(|a| *a *= r);
            }
        }
        fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
            if self.1 == 4 {
                // the Gauss–Newton default
                let n = self.dim();
                out.iter_mut().for_each(|o| *o = 0.0);
                (0..n).for_each(|a| out[a * n + a] = 1.0);
            } else {
                self.0.half_dist2_hessian(x, y, basis, out)
            }
        }
    }

    fn run_broken(flaw: u8) {
        let m = Broken(Sphere::new(2), flaw);
        check_manifold(&m, &|r: &mut Rng| r.unit_vector(3), 10);
    }

    #[test]
    fn unbroken_sphere_passes() {
        run_broken(99);
    }

    #[test]
    #[should_panic(expected = "log(x, exp(x, v)) = v")]
    fn detects_log_off_by_1e6_relative() {
        run_broken(0);
    }

    #[test]
    #[should_panic(expected = "Π vs finite-difference default")]
    fn detects_second_fundamental_form_off_by_1e3_relative() {
        run_broken(1);
    }

    #[test]
    #[should_panic(expected = "d²P[u,v] vs finite-difference default")]
    fn detects_missing_term_in_projector_second_derivative() {
        run_broken(2);
    }

    #[test]
    #[should_panic(expected = "Dπ(z) off N vs finite differences")]
    fn detects_wrong_projection_jacobian_off_the_manifold() {
        run_broken(3);
    }

    #[test]
    #[should_panic(expected = "Hessian of ½d²(·,y) vs second differences")]
    fn detects_gauss_newton_hessian_on_a_curved_manifold() {
        run_broken(4);
    }
}
