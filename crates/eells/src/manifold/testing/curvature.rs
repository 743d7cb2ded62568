//! The curvature checks of [`check_points`](super::check_points): Π, dP and d²P at x, each
//! against its own identities, its finite-difference default and a direct finite difference.

use super::finite_differences::{
    fd_projector_derivative, fd_projector_second_derivative, fd_second_fundamental_form,
};
use super::linalg::{add, column, coords, mat_vec, max_abs, norm, scale, transpose};
use super::methods::{d2p, dp, exp, jacobian, project, projector, sff};
use super::points::Case;
use super::report::{expect, expect_close};
use super::rng::{random_tangent, Rng};
use super::{Tolerances, EXACT};

/// Π, dP and d²P at x along two pairs of random tangent vectors u, v (lengths in [0.5, 2),
/// drawn from `rng`).
pub(super) fn check_curvature(pt: &Case, rng: &mut Rng, b: &[f64], tol: &Tolerances) {
    let (p, n) = (pt.p, pt.n);
    for _ in 0..2 {
        let lu = rng.range(0.5, 2.0);
        let lv = rng.range(0.5, 2.0);
        let u = random_tangent(rng, b, p, n, lu);
        let v = random_tangent(rng, b, p, n, lv);
        let d = Directions {
            pt,
            u: &u,
            v: &v,
            lu,
            lv,
        };
        check_second_fundamental_form(&d, b, tol);
        check_projector_derivative(&d, b, tol);
        check_projector_second_derivative(&d, tol);
    }
}

/// Two tangent vectors u, v at the point of a [`Case`] and their lengths.
struct Directions<'a, 'b> {
    pt: &'a Case<'b>,
    u: &'a [f64],
    v: &'a [f64],
    lu: f64,
    lv: f64,
}

impl Directions<'_, '_> {
    /// The failure context: the case, u and v.
    fn at(&self) -> impl Fn() -> String + Copy + '_ {
        let at = self.pt.at();
        move || format!("{}\n  u = {:?}\n  v = {:?}", at(), self.u, self.v)
    }
}

/// Π(u, v) is symmetric and normal, and (where P comes from the points of N) agrees with the
/// finite-difference default and with the polarised geodesic acceleration of exp.
fn check_second_fundamental_form(d: &Directions, b: &[f64], tol: &Tolerances) {
    let (m, x, s, p, n) = (d.pt.m, d.pt.x, d.pt.s, d.pt.p, d.pt.n);
    let (u, v, uv, atuv) = (d.u, d.v, d.lu * d.lv, d.at());
    let h = sff(m, x, u, v);
    expect_close(
        m,
        "Π symmetric: Π(u,v) = Π(v,u)",
        &sff(m, x, v, u),
        &h,
        EXACT * uv * s,
        atuv,
    );
    expect(
        m,
        "Π(u,v) normal: BᵀΠ = 0",
        max_abs(&coords(b, p, n, &h)),
        EXACT * uv * s,
        atuv,
    );
    if tol.tangents_from_positions {
        let hfd = fd_second_fundamental_form(m, x, u, v);
        expect_close(
            m,
            "Π vs finite-difference default",
            &h,
            &hfd,
            tol.second_differences * uv * s,
            atuv,
        );
        let accel = |w: &[f64]| -> Vec<f64> {
            let eps = 1e-4 / norm(w);
            let f = exp(m, x, &scale(w, eps));
            let g = exp(m, x, &scale(w, -eps));
            (0..p)
                .map(|i| (f[i] - 2.0 * x[i] + g[i]) / (eps * eps))
                .collect()
        };
        let ap = accel(&add(u, v, 1.0));
        let am = accel(&add(u, v, -1.0));
        let hgeo: Vec<f64> = ap.iter().zip(&am).map(|(a, c)| (a - c) / 4.0).collect();
        expect_close(
            m,
            "Π vs geodesic acceleration of exp (polarised)",
            &h,
            &hgeo,
            tol.second_differences * uv * s,
            atuv,
        );
    }
}

/// `dP[u]` is a symmetric matrix, is built from Π (where P comes from the points of N, which
/// also compares it with the finite-difference default) and agrees with the central
/// difference of P(π(x ± εu)).
fn check_projector_derivative(d: &Directions, b: &[f64], tol: &Tolerances) {
    let (m, x, s, p, n) = (d.pt.m, d.pt.x, d.pt.s, d.pt.p, d.pt.n);
    let (u, lu, atuv) = (d.u, d.lu, d.at());
    let dpu = dp(m, x, u);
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
            let ba = column(b, p, n, a);
            let ha = sff(m, x, u, &ba);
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
            &fd_projector_derivative(m, x, u),
            tol.second_differences * lu * s,
            atuv,
        );
    }
    let eps = 1e-5 / lu;
    let pf = projector(m, &project(m, &add(x, u, eps)));
    let pb = projector(m, &project(m, &add(x, u, -eps)));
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
}

/// `d²P[u, v]` is symmetric in u, v and as a matrix, and agrees with the finite-difference
/// default and with the central difference of the closed-form dP along π(x ± εv), u
/// transported by Dπ(x ± εv).
fn check_projector_second_derivative(d: &Directions, tol: &Tolerances) {
    let (m, x, s, p) = (d.pt.m, d.pt.x, d.pt.s, d.pt.p);
    let (u, v, lv, uv, atuv) = (d.u, d.v, d.lv, d.lu * d.lv, d.at());
    let d2 = d2p(m, x, u, v);
    expect_close(
        m,
        "d²P[u,v] symmetric in u, v",
        &d2p(m, x, v, u),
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
    let d2fd = fd_projector_second_derivative(m, x, u, v);
    expect_close(
        m,
        "d²P[u,v] vs finite-difference default",
        &d2,
        &d2fd,
        tol.second_differences * uv * s,
        atuv,
    );
    let eps = 1e-5 / lv;
    let zf = add(x, v, eps);
    let zb = add(x, v, -eps);
    let uf = mat_vec(&jacobian(m, &zf), p, u);
    let ub = mat_vec(&jacobian(m, &zb), p, u);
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
