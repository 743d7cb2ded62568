//! Re-implementations of the trait's finite-difference defaults, which the closed forms of
//! every manifold hide, and a Richardson second difference for the Hessian of ½d².

use super::super::{tangent_projector, Manifold};
use super::linalg::{add, column, combine, norm, scale};
use super::methods::{basis_of, exp};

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
