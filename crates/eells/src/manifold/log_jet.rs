//! The derivatives of log in both arguments ([`LogDerivatives`]) in closed form on the unit
//! spheres and SO(3), through one smooth extension of log to the ambient space each:
//!
//! * **S^n**: log_x(y) = f(c) (y − c x), c = x·y = cos θ, f(c) = θ / sin θ. With a fixed
//!   a ∈ R^p, α = a·y, β = a·x and h = α − c β, g = a·log = f(c) h is a function of (c, α, β),
//!   and c, α, β are bilinear or linear in (x, y), so the chain rule gives
//!   ∂_x L = f′ d yᵀ − f (x yᵀ + c I), ∂_y L = f′ d xᵀ + f (I − x xᵀ) (d = y − c x) and
//!   D²g = g_cc ∇c∇cᵀ + f′ (∇c∇αᵀ + ∇α∇cᵀ) − (c f′ + f)(∇c∇βᵀ + ∇β∇cᵀ) + g_c ∇²c with
//!   g_c = f′ h − f β, g_cc = f″ h − 2 f′ β, ∇c = (y; x), ∇α = (0; a), ∇β = (a; 0) and
//!   ∇²c = [[0, I], [I, 0]].
//! * **SO(3)** (Frobenius metric, see [`super::SO3`]): log_X(Y) = X Log(XᵀY) = f̂(τ) D with
//!   D = Y − X Yᵀ X, τ = X:Y = tr(XᵀY) = 1 + 2 cos θ and f̂(τ) = θ / (2 sin θ) = f(c)/2
//!   (c = (τ − 1)/2, so f̂′ = f′/4, f̂″ = f″/8). With h = A:D,
//!   ∂_X L[U] = f̂′ (Y:U) D − f̂ (U Yᵀ X + X Yᵀ U), ∂_Y L[V] = f̂′ (X:V) D + f̂ (V − X Vᵀ X), and
//!   D²g = f̂″ h ∇τ∇τᵀ + f̂′ (∇τ∇hᵀ + ∇h∇τᵀ) + f̂′ h ∇²τ − f̂ ∇²β, β = A:(X Yᵀ X), whose
//!   second derivative along (X + sU₁ + tU₂, Y + sV₁ + tV₂) is
//!   A:(U₁V₂ᵀX + U₂V₁ᵀX + U₁YᵀU₂ + U₂YᵀU₁ + XV₁ᵀU₂ + XV₂ᵀU₁).
//!
//! Both add the curves' normal accelerations: d²/dt² g = D²g[(u, v), (u, v)] + ∇g·(Π_x(u, u),
//! Π_y(v, v)), with Π_x(u, u) = −|u|² x on S^n and Π_X(U, U) = X (XᵀU)² on SO(3).
//!
//! f, f′ = (c f − 1)/(1 − c²) and f″ = (f + 3 c f′)/(1 − c²) (derivatives in c) lose digits
//! as θ → 0, where their Taylor series in θ take over. At the cut locus (θ → π) they grow like
//! 1/(π − θ): θ is capped at π − [`CUT_LOCUS_MARGIN`], so the jet stays finite (and very
//! steep) on exactly antipodal pairs, where log itself is not differentiable.

use super::{Euclidean, LogDerivatives, LogJet, Manifold, Sphere, SO3};

/// How far below π the angle is capped in the derivatives (see the module docs).
pub(crate) const CUT_LOCUS_MARGIN: f64 = 1e-6;

/// Below this angle the series of f, f′, f″ are used (their truncation after θ⁸ is below
/// 1e-13 there, while the closed forms lose up to ε/θ⁴ ≈ 1e-12 of f″ at θ = 0.1).
const SERIES_ANGLE: f64 = 0.1;

/// (f, f′, f″) of f(c) = θ / sin θ at c = cos θ, θ ∈ [0, π), derivatives in c.
pub(crate) fn theta_over_sin(theta: f64) -> (f64, f64, f64) {
    let t = theta.min(std::f64::consts::PI - CUT_LOCUS_MARGIN);
    if t < SERIES_ANGLE {
        let t2 = t * t;
        let f = 1.0 + t2 * (1.0 / 6.0 + t2 * (7.0 / 360.0 + t2 * (31.0 / 15120.0)));
        let f1 = -(1.0 / 3.0 + t2 * (2.0 / 15.0 + t2 * (2.0 / 63.0 + t2 * (4.0 / 675.0))));
        let f2 = 4.0 / 15.0 + t2 * (6.0 / 35.0 + t2 * (13.0 / 210.0 + t2 * (1153.0 / 69300.0)));
        return (f, f1, f2);
    }
    let (s, c) = t.sin_cos();
    let f = t / s;
    let f1 = (t * c - s) / (s * s * s);
    let f2 = (f + 3.0 * c * f1) / (s * s);
    (f, f1, f2)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Adds the symmetric rank-two update s (u vᵀ + v uᵀ) to the n × n matrix `h`.
fn add_sym(h: &mut [f64], n: usize, s: f64, u: &[f64], v: &[f64]) {
    for i in 0..n {
        for j in 0..n {
            h[i * n + j] += s * (u[i] * v[j] + v[i] * u[j]);
        }
    }
}

impl LogDerivatives for Sphere {
    fn log_jet(&self, x: &[f64], y: &[f64], a: &[f64], out: &mut LogJet) {
        let p = x.len();
        let c = dot(x, y);
        let d: Vec<f64> = (0..p).map(|i| y[i] - c * x[i]).collect();
        let theta = dot(&d, &d).sqrt().atan2(c);
        let (f, f1, f2) = theta_over_sin(theta);
        let (alpha, beta) = (dot(a, y), dot(a, x));
        let h = alpha - c * beta;
        for i in 0..p {
            for j in 0..p {
                let id = if i == j { 1.0 } else { 0.0 };
                out.jx[i * p + j] = f1 * d[i] * y[j] - f * (x[i] * y[j] + c * id);
                out.jy[i * p + j] = f1 * d[i] * x[j] + f * (id - x[i] * x[j]);
            }
        }
        let q = 2 * p;
        let (gc, gcc) = (f1 * h - f * beta, f2 * h - 2.0 * f1 * beta);
        let grad_c: Vec<f64> = y.iter().chain(x).copied().collect();
        let grad_alpha: Vec<f64> = std::iter::repeat_n(0.0, p)
            .chain(a.iter().copied())
            .collect();
        let grad_beta: Vec<f64> = a
            .iter()
            .copied()
            .chain(std::iter::repeat_n(0.0, p))
            .collect();
        let hess = &mut out.hess;
        hess.iter_mut().for_each(|v| *v = 0.0);
        add_sym(hess, q, 0.5 * gcc, &grad_c, &grad_c);
        add_sym(hess, q, f1, &grad_c, &grad_alpha);
        add_sym(hess, q, -(c * f1 + f), &grad_c, &grad_beta);
        // g_c ∇²c, and the normal accelerations: ∇_x g·x = f′ h c − 2 f β c,
        // ∇_y g·y = f′ h c + f h
        let (gx_x, gy_y) = (f1 * h * c - 2.0 * f * beta * c, f1 * h * c + f * h);
        for i in 0..p {
            hess[i * q + p + i] += gc;
            hess[(p + i) * q + i] += gc;
            hess[i * q + i] -= gx_x;
            hess[(p + i) * q + p + i] -= gy_y;
        }
    }
}

/// A 3 × 3 matrix of SO(3)'s row-major storage.
type M3 = nalgebra::Matrix3<f64>;

fn m3(v: &[f64]) -> M3 {
    M3::from_row_slice(v)
}

/// Frobenius inner product A:B.
fn frob(a: &M3, b: &M3) -> f64 {
    a.component_mul(b).sum()
}

/// The unit direction e_i of R^9 × R^9 as a pair of matrices (U, V).
fn unit(i: usize) -> (M3, M3) {
    let mut e = M3::zeros();
    e[((i % 9) / 3, i % 3)] = 1.0;
    if i < 9 {
        (e, M3::zeros())
    } else {
        (M3::zeros(), e)
    }
}

impl LogDerivatives for SO3 {
    fn log_jet(&self, x: &[f64], y: &[f64], a: &[f64], out: &mut LogJet) {
        let (xm, ym, am) = (m3(x), m3(y), m3(a));
        let mut l = [0.0; 9];
        self.log(x, y, &mut l);
        // θ = |log| / √2 (Frobenius metric), accurate at 0 and π unlike acos of the trace
        let theta = dot(&l, &l).sqrt() / std::f64::consts::SQRT_2;
        let (f, f1, f2) = theta_over_sin(theta);
        let (f, f1, f2) = (0.5 * f, 0.25 * f1, 0.125 * f2);
        let d = ym - xm * ym.transpose() * xm;
        let h = frob(&am, &d);
        let yx = ym.transpose() * xm;
        let xy = xm * ym.transpose();
        for col in 0..9 {
            let (e, _) = unit(col);
            let jx = d * (f1 * frob(&ym, &e)) - (e * yx + xy * e) * f;
            let jy = d * (f1 * frob(&xm, &e)) + (e - xm * e.transpose() * xm) * f;
            for row in 0..9 {
                out.jx[row * 9 + col] = jx[(row / 3, row % 3)];
                out.jy[row * 9 + col] = jy[(row / 3, row % 3)];
            }
        }
        // ∇h = (−(A Xᵀ Y + Y Xᵀ A); A − X Aᵀ X), ∇g = f̂′ h ∇τ + f̂ ∇h
        let hx = -(am * xm.transpose() * ym + ym * xm.transpose() * am);
        let hy = am - xm * am.transpose() * xm;
        let (gx, gy) = (ym * (f1 * h) + hx * f, xm * (f1 * h) + hy * f);
        let omega = |base: &M3, u: &M3| base.transpose() * u;
        for i in 0..18 {
            let (u1, v1) = unit(i);
            for j in 0..=i {
                let (u2, v2) = unit(j);
                let dtau = |u: &M3, v: &M3| frob(&ym, u) + frob(&xm, v);
                let dh = |u: &M3, v: &M3| frob(&hx, u) + frob(&hy, v);
                let (t1, t2) = (dtau(&u1, &v1), dtau(&u2, &v2));
                let d2tau = frob(&u1, &v2) + frob(&u2, &v1);
                let d2beta = frob(
                    &am,
                    &(u1 * v2.transpose() * xm
                        + u2 * v1.transpose() * xm
                        + u1 * ym.transpose() * u2
                        + u2 * ym.transpose() * u1
                        + xm * v1.transpose() * u2
                        + xm * v2.transpose() * u1),
                );
                // ∇g·Π with Π_X(U₁, U₂) = X (Ω₁Ω₂ + Ω₂Ω₁)/2, Ω = XᵀU
                let sff = |g: &M3, base: &M3, p: &M3, q: &M3| {
                    let (o1, o2) = (omega(base, p), omega(base, q));
                    0.5 * frob(g, &(base * (o1 * o2 + o2 * o1)))
                };
                let v = f2 * h * t1 * t2
                    + f1 * (t1 * dh(&u2, &v2) + dh(&u1, &v1) * t2)
                    + f1 * h * d2tau
                    - f * d2beta
                    + sff(&gx, &xm, &u1, &u2)
                    + sff(&gy, &ym, &v1, &v2);
                out.hess[i * 18 + j] = v;
                out.hess[j * 18 + i] = v;
            }
        }
    }
}

/// R^p: log_x(y) = y − x, so ∂_x L = −I, ∂_y L = I and no second derivative.
impl LogDerivatives for Euclidean {
    fn log_jet(&self, x: &[f64], _y: &[f64], _a: &[f64], out: &mut LogJet) {
        let p = x.len();
        for i in 0..p {
            for j in 0..p {
                let id = if i == j { 1.0 } else { 0.0 };
                out.jx[i * p + j] = -id;
                out.jy[i * p + j] = id;
            }
        }
        out.hess.iter_mut().for_each(|v| *v = 0.0);
    }
}
