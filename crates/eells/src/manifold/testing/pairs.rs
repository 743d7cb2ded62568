//! The two-point checks of [`check_pairs`], one function per group of checks, run in the order
//! below at every sampled pair (the order fixes which random numbers each group draws).

use super::super::Manifold;
use super::finite_differences::fd_half_dist2_hessian;
use super::linalg::{add, column, combine, coords, dot, max_abs, norm, scale};
use super::methods::{basis_of, exp, from_natural, hessian, log, project};
use super::report::{expect, expect_close};
use super::rng::{random_orthogonal, random_tangent, seed_for, Rng};
use super::{Pair, Tolerances, EXACT, ROUND};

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
        let pr = PairCase {
            m,
            index: case,
            x: &x,
            y: &y,
            s: norm(&x).max(norm(&y)).max(1.0),
            p,
            n,
        };
        check_parallel_frame(&pr);
        let dxy = check_distance(&pr, tol);
        let bx = basis_of(m, &x);
        let l = if tol.chordal {
            check_chordal_log(&pr, &bx, dxy)
        } else {
            check_log_length(&pr, dxy)
        };
        check_exp_of_log(&pr, &bx, &l, tol);
        if let Some(w) = &previous {
            check_triangle_inequality(&pr, w, dxy, tol);
        }
        previous = Some(y.clone());
        // derivatives of d² at a pair away from the cut locus
        let y1 = exp(m, &x, &scale(&l, 0.8));
        check_distance_gradient(&pr, &mut rng, &bx, &y1, tol);
        check_distance_hessian(&pr, &mut rng, &bx, &y1, tol);
        check_log_jet(&pr, &mut rng, &bx, &y1);
    }
}

/// A sampled pair x, y ∈ N and what every check at it shares.
struct PairCase<'a> {
    m: &'a dyn Manifold,
    index: usize,
    x: &'a [f64],
    y: &'a [f64],
    /// max(1, |x|, |y|): point-sized quantities are compared relative to it.
    s: f64,
    /// Ambient dimension p and dimension n of N.
    p: usize,
    n: usize,
}

impl PairCase<'_> {
    /// The failure context: which pair, x and y.
    fn at(&self) -> impl Fn() -> String + Copy + '_ {
        move || {
            format!(
                "  pair {}\n  x = {:?}\n  y = {:?}",
                self.index, self.x, self.y
            )
        }
    }

    /// The failure context at y' = exp_x(0.8 log_x y).
    fn at_near<'a>(&'a self, y1: &'a [f64]) -> impl Fn() -> String + Copy + 'a {
        let at = self.at();
        move || format!("{}\n  y' = exp_x(0.8 log_x y) = {y1:?}", at())
    }
}

/// Where a parallel frame is offered: the tangent basis is parallel (T B_y = B_x, column by
/// column), which the log-map assembly relies on, and log in the frame at x is the wrapped
/// chart difference (away from the cut locus).
fn check_parallel_frame(pr: &PairCase) {
    let (m, x, y, s, p, n, at) = (pr.m, pr.x, pr.y, pr.s, pr.p, pr.n, pr.at());
    let (mut bx, mut by) = (vec![0.0; p * n], vec![0.0; p * n]);
    m.tangent_basis(x, &mut bx);
    m.tangent_basis(y, &mut by);
    let (mut col, mut moved) = (vec![0.0; p], vec![0.0; p]);
    if let Some(frame) = m.parallel_frame() {
        for a in 0..n {
            (0..p).for_each(|i| col[i] = by[i * n + a]);
            frame.parallel_transport(x, y, &col, &mut moved);
            let err = (0..p)
                .map(|i| (moved[i] - bx[i * n + a]).abs())
                .fold(0.0, f64::max);
            expect(m, "parallel transport maps B_y to B_x", err, ROUND, at);
        }
    }
    let (mut cx, mut cy) = (vec![0.0; n], vec![0.0; n]);
    if let Some(frame) = m.parallel_frame() {
        frame.chart(x, &mut cx);
        frame.chart(y, &mut cy);
        let l = log(m, x, y);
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
}

/// Where log derivatives are offered ([`Manifold::log_derivatives`]), at (x, y'): ∂_x log u and
/// ∂_y log v against central differences along the geodesics exp_x(±h u), exp_y'(±h v)
/// (truncation h² ≈ 1e-10 relative), and the Hessian of a·log along (exp_x(t u), exp_y'(t v)),
/// (u, 0), (0, v) and (u, v) (which pin the xx, yy and xy blocks), against the three-point
/// second difference at h = 1e-4 (round-off ε|a·log|/h² ≈ 1e-8, truncation h² ≈ 1e-8): FD2
/// relative to the largest of |a|·(1, |log|) and the exact value.
fn check_log_jet(pr: &PairCase, rng: &mut Rng, bx: &[f64], y1: &[f64]) {
    let (m, x, p, n) = (pr.m, pr.x, pr.p, pr.n);
    let Some(ld) = m.log_derivatives() else {
        return;
    };
    let by = basis_of(m, y1);
    let u = random_tangent(rng, bx, p, n, 1.0);
    let v = random_tangent(rng, &by, p, n, 1.0);
    let a = rng.normal_vec(p);
    let mut jet = crate::manifold::LogJet::new(p);
    ld.log_jet(x, y1, &a, &mut jet);
    let at = pr.at_near(y1);
    let l0 = log(m, x, y1);
    let size = norm(&a).max(1.0) * norm(&l0).max(1.0);
    let h = 1e-5;
    let matvec = |j: &[f64], w: &[f64]| -> Vec<f64> {
        (0..p)
            .map(|i| (0..p).map(|k| j[i * p + k] * w[k]).sum())
            .collect()
    };
    let diff = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| (x - y) * s).collect()
    };
    let dx = diff(
        &log(m, &exp(m, x, &scale(&u, h)), y1),
        &log(m, &exp(m, x, &scale(&u, -h)), y1),
        0.5 / h,
    );
    let dy = diff(
        &log(m, x, &exp(m, y1, &scale(&v, h))),
        &log(m, x, &exp(m, y1, &scale(&v, -h))),
        0.5 / h,
    );
    for (name, fd, exact) in [
        ("∂_x log u", dx, matvec(&jet.jx, &u)),
        ("∂_y log v", dy, matvec(&jet.jy, &v)),
    ] {
        let err = max_abs(&diff(&fd, &exact, 1.0));
        expect(m, name, err, super::FD1 * size, || {
            format!(
                "{}
  finite difference {fd:?}
  jet {exact:?}",
                at()
            )
        });
    }
    check_tangent_log_jet(pr, ld, (&a, bx, &by), y1, &jet);
    let h = 1e-4;
    let zero = vec![0.0; p];
    for (du, dv) in [(&u, &zero), (&zero, &v), (&u, &v)] {
        let phi = |t: f64| {
            let xt = exp(m, x, &scale(du, t));
            let yt = exp(m, y1, &scale(dv, t));
            dot(&a, &log(m, &xt, &yt))
        };
        let fd = (phi(h) - 2.0 * phi(0.0) + phi(-h)) / (h * h);
        let w: Vec<f64> = du.iter().chain(dv.iter()).copied().collect();
        let exact: f64 = (0..2 * p)
            .map(|i| {
                w[i] * (0..2 * p)
                    .map(|k| jet.hess[i * 2 * p + k] * w[k])
                    .sum::<f64>()
            })
            .sum();
        expect(
            m,
            "the Hessian of a·log along both geodesics",
            (fd - exact).abs(),
            super::FD2 * size.max(exact.abs()),
            || {
                format!(
                    "{}
  finite difference {fd}, jet {exact}",
                    at()
                )
            },
        );
    }
}

/// d(x, x) = 0, log(x, x) = 0 and d²(x, y) = d²(y, x). Returns d²(x, y).
fn check_distance(pr: &PairCase, tol: &Tolerances) -> f64 {
    let (m, x, y, s, at) = (pr.m, pr.x, pr.y, pr.s, pr.at());
    let dxx = m.dist2(x, x).max(0.0).sqrt();
    expect(m, "d(x, x) = 0", dxx, EXACT * s, at);
    expect(m, "log(x, x) = 0", max_abs(&log(m, x, x)), EXACT * s, at);
    let dxy = m.dist2(x, y);
    let dyx = m.dist2(y, x);
    let big = dxy.max(1.0);
    expect(
        m,
        "dist2 symmetric",
        (dxy - dyx).abs(),
        tol.geodesic * big,
        || format!("{}\n  d²(x,y) = {dxy:e}, d²(y,x) = {dyx:e}", at()),
    );
    dxy
}

/// d²(x, y) (given as `dxy`) = |log_x(y)|². Returns log_x(y).
fn check_log_length(pr: &PairCase, dxy: f64) -> Vec<f64> {
    let (m, x, y, at) = (pr.m, pr.x, pr.y, pr.at());
    let big = dxy.max(1.0);
    let l = log(m, x, y);
    let ll = dot(&l, &l);
    expect(
        m,
        "dist2(x, y) = |log_x(y)|²",
        (ll - dxy).abs(),
        ROUND * big,
        || format!("{}\n  d² = {dxy:e}, |log|² = {ll:e}", at()),
    );
    l
}

/// The chordal contract ([`Tolerances::chordal`]): d²(x, y) (given as `dxy`) = |x − y|²,
/// log_x(y) = P_x(y − x) with P_x from the basis `bx`, hence |log| ≤ d. Returns log_x(y).
fn check_chordal_log(pr: &PairCase, bx: &[f64], dxy: f64) -> Vec<f64> {
    let (m, x, y, p, n, at) = (pr.m, pr.x, pr.y, pr.p, pr.n, pr.at());
    let chord = add(y, x, -1.0);
    let c2 = dot(&chord, &chord);
    expect(
        m,
        "chordal: dist2(x, y) = |x − y|²",
        (dxy - c2).abs(),
        EXACT * c2.max(1.0),
        || format!("{}\n  d² = {dxy:e}, |x − y|² = {c2:e}", at()),
    );
    let l = log(m, x, y);
    let want = combine(bx, p, n, &coords(bx, p, n, &chord));
    expect_close(
        m,
        "chordal: log_x(y) = P_x(y − x)",
        &l,
        &want,
        EXACT * norm(&chord).max(1.0),
        at,
    );
    l
}

/// log_x(y) = `l` is tangent at x (basis `bx`) and exp(x, l) = y (not for chordal distances,
/// see [`Tolerances::chordal`]).
fn check_exp_of_log(pr: &PairCase, bx: &[f64], l: &[f64], tol: &Tolerances) {
    let (m, x, y, s, p, n, at) = (pr.m, pr.x, pr.y, pr.s, pr.p, pr.n, pr.at());
    let lt = combine(bx, p, n, &coords(bx, p, n, l));
    expect_close(
        m,
        "log_x(y) tangent at x",
        &lt,
        l,
        EXACT * norm(l).max(1.0),
        at,
    );
    if tol.chordal {
        return;
    }
    expect_close(
        m,
        "exp(x, log(x, y)) = y",
        &exp(m, x, l),
        y,
        tol.geodesic * s,
        at,
    );
}

/// d(x, w) ≤ d(x, y) + d(y, w) with w the previous pair's y and `dxy` = d²(x, y).
fn check_triangle_inequality(pr: &PairCase, w: &[f64], dxy: f64, tol: &Tolerances) {
    let (m, x, y, s, at) = (pr.m, pr.x, pr.y, pr.s, pr.at());
    let (a, c, d) = (m.dist2(x, w).sqrt(), dxy.sqrt(), m.dist2(y, w).sqrt());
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

/// ∇_x d²(x, y') = −2 log_x(y') against central differences along π(x ± h b), for the basis
/// vectors b of `bx` and one random tangent direction (drawn from `rng`).
fn check_distance_gradient(pr: &PairCase, rng: &mut Rng, bx: &[f64], y1: &[f64], tol: &Tolerances) {
    let (m, x, p, n) = (pr.m, pr.x, pr.p, pr.n);
    let l1 = log(m, x, y1);
    let at1 = pr.at_near(y1);
    let d1 = m.dist2(x, y1).sqrt().max(1.0);
    for a in 0..=n {
        // the basis vectors, then one random direction
        let dir = if a < n {
            column(bx, p, n, a)
        } else {
            random_tangent(rng, bx, p, n, 1.0)
        };
        let h = 1e-5;
        let gp = m.dist2(&project(m, &add(x, &dir, h)), y1);
        let gm = m.dist2(&project(m, &add(x, &dir, -h)), y1);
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
}

/// The Hessian H of ½d²(·, y') at x in the basis `bx` is symmetric, agrees with second
/// differences along exp, is QᵀHQ in a rotated basis BQ (Q drawn from `rng`), and is the
/// identity for y' = x.
fn check_distance_hessian(pr: &PairCase, rng: &mut Rng, bx: &[f64], y1: &[f64], tol: &Tolerances) {
    let (m, x, p, n, at, at1) = (pr.m, pr.x, pr.p, pr.n, pr.at(), pr.at_near(y1));
    let hx = hessian(m, x, y1, bx);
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
    let hfd = fd_half_dist2_hessian(m, x, y1, bx, 2e-3);
    expect_close(
        m,
        "Hessian of ½d²(·,y) vs second differences along exp",
        &hx,
        &hfd,
        tol.hessian * hscale,
        at1,
    );
    // Basis independence: in the basis B Q the Hessian is Qᵀ H Q.
    let q = random_orthogonal(rng, n);
    let mut bq = vec![0.0; p * n];
    for i in 0..p {
        for c in 0..n {
            bq[i * n + c] = (0..n).map(|a| bx[i * n + a] * q[a * n + c]).sum();
        }
    }
    let hq = hessian(m, x, y1, &bq);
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
        &hessian(m, x, x, bx),
        &eye,
        ROUND,
        at,
    );
}

/// The tangent jet (the manifold's closed form where it has one) against the projection of the
/// ambient jet checked above: both are sums of the same terms in another order, so they agree
/// to round-off ([`ROUND`] relative to max(1, |a|)·max(1, |log|)·max(1, entries)).
fn check_tangent_log_jet(
    pr: &PairCase,
    ld: &dyn crate::manifold::LogDerivatives,
    (a, bx, by): (&[f64], &[f64], &[f64]),
    y1: &[f64],
    jet: &crate::manifold::LogJet,
) {
    let (m, x, p, n) = (pr.m, pr.x, pr.p, pr.n);
    let mut tangent = crate::manifold::TangentLogJet::new(p, n);
    ld.tangent_log_jet(x, y1, a, bx, by, &mut tangent);
    let mut projected = crate::manifold::TangentLogJet::new(p, n);
    projected.ambient = jet.clone();
    projected.project(bx, by);
    let at = pr.at_near(y1);
    for (name, got, want) in [
        ("tangent ∂_x log B_x", &tangent.fx, &projected.fx),
        ("tangent ∂_y log B_y", &tangent.fy, &projected.fy),
        ("tangent Hessian of a·log", &tangent.pair, &projected.pair),
    ] {
        let size = norm(a).max(1.0) * max_abs(want).max(1.0);
        let err = max_abs(&add(got, want, -1.0));
        expect(m, name, err, ROUND * size, || {
            format!("{}\n  tangent {got:?}\n  projected {want:?}", at())
        });
    }
}
