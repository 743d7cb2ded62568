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

use super::{Euclidean, LogDerivatives, LogJet, Manifold, Sphere, TangentLogJet, SO3};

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
        let So3Jet {
            f,
            f1,
            f2,
            d,
            h,
            hx,
            hy,
            gx,
            gy,
        } = So3Jet::at(self, x, y, &xm, &ym, &am);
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

    /// In closed form on the three tangent directions (`so3_tangent_jet`); any other shape
    /// of basis falls back to the projection.
    fn tangent_log_jet(
        &self,
        x: &[f64],
        y: &[f64],
        a: &[f64],
        bx: &[f64],
        by: &[f64],
        out: &mut TangentLogJet,
    ) {
        if bx.len() == 27 && by.len() == 27 && out.fx.len() == 27 && out.pair.len() == 36 {
            so3_tangent_jet(self, x, y, a, bx, by, out);
        } else {
            self.log_jet(x, y, a, &mut out.ambient);
            out.project(bx, by);
        }
    }
}

/// The scalars and matrices of SO(3)'s jet at (X, Y) for A that both forms share: f̂, f̂′, f̂″,
/// D = Y − X Yᵀ X, h = A:D, ∂h = (hx; hy) and ∇g = (gx; gy) (see the module docs).
struct So3Jet {
    f: f64,
    f1: f64,
    f2: f64,
    d: M3,
    h: f64,
    hx: M3,
    hy: M3,
    gx: M3,
    gy: M3,
}

impl So3Jet {
    fn at(so3: &SO3, x: &[f64], y: &[f64], xm: &M3, ym: &M3, am: &M3) -> So3Jet {
        let mut l = [0.0; 9];
        so3.log(x, y, &mut l);
        // θ = |log| / √2 (Frobenius metric), accurate at 0 and π unlike acos of the trace
        let theta = dot(&l, &l).sqrt() / std::f64::consts::SQRT_2;
        let (f, f1, f2) = theta_over_sin(theta);
        let (f, f1, f2) = (0.5 * f, 0.25 * f1, 0.125 * f2);
        let d = ym - xm * ym.transpose() * xm;
        let h = frob(am, &d);
        let hx = -(am * xm.transpose() * ym + ym * xm.transpose() * am);
        let hy = am - xm * am.transpose() * xm;
        let (gx, gy) = (ym * (f1 * h) + hx * f, xm * (f1 * h) + hy * f);
        So3Jet {
            f,
            f1,
            f2,
            d,
            h,
            hx,
            hy,
            gx,
            gy,
        }
    }
}

/// The columns of a 9 × 3 tangent basis (row-major) as matrices.
fn columns(b: &[f64]) -> [M3; 3] {
    std::array::from_fn(|c| M3::from_fn(|r, s| b[(3 * r + s) * 3 + c]))
}

/// The entries of a matrix into column `c` of a 9 × 3 row-major array.
fn set_column(out: &mut [f64], c: usize, v: &M3) {
    for i in 0..9 {
        out[i * 3 + c] = v[(i / 3, i % 3)];
    }
}

/// The jet's formulas of the module docs evaluated on the three tangent directions U_a = B_x e_a
/// and V_b = B_y e_b instead of the 18 ambient ones. With τ_w, h_w the first derivatives of τ
/// and h along a direction w, every entry is
/// f̂″ h τ_w τ_w' + f̂′ (τ_w h_w' + h_w τ_w') + f̂′ h ∂²τ − f̂ ∂²β + ∇g·Π, and by pairs:
///
/// * (U_a, U_b): ∂²τ = 0, ∂²β = A:(U_a Yᵀ U_b + U_b Yᵀ U_a), ∇g·Π = ½ gx:(X(Ω_aΩ_b + Ω_bΩ_a)),
///   Ω = XᵀU;
/// * (V_a, V_b): ∂²τ = ∂²β = 0 (β is linear in Y), ∇g·Π = ½ gy:(Y(Ω'_aΩ'_b + Ω'_bΩ'_a)),
///   Ω' = YᵀV;
/// * (U_a, V_b): ∂²τ = U_a:V_b, ∂²β = A:(U_a V_bᵀ X + X V_bᵀ U_a) = V_b:(X Aᵀ U_a + U_a Aᵀ X),
///   no normal acceleration.
fn so3_tangent_jet(
    so3: &SO3,
    x: &[f64],
    y: &[f64],
    a: &[f64],
    bx: &[f64],
    by: &[f64],
    out: &mut TangentLogJet,
) {
    let (xm, ym, am) = (m3(x), m3(y), m3(a));
    let j = So3Jet::at(so3, x, y, &xm, &ym, &am);
    let (us, vs) = (columns(bx), columns(by));
    let (yx, xy) = (ym.transpose() * xm, xm * ym.transpose());
    for c in 0..3 {
        let (u, v) = (&us[c], &vs[c]);
        let fx = j.d * (j.f1 * frob(&ym, u)) - (u * yx + xy * u) * j.f;
        let fy = j.d * (j.f1 * frob(&xm, v)) + (v - xm * v.transpose() * xm) * j.f;
        set_column(&mut out.fx, c, &fx);
        set_column(&mut out.fy, c, &fy);
    }
    // first derivatives of τ and h along the six directions, x's first
    let tau: [f64; 6] = std::array::from_fn(|i| {
        if i < 3 {
            frob(&ym, &us[i])
        } else {
            frob(&xm, &vs[i - 3])
        }
    });
    let dh: [f64; 6] = std::array::from_fn(|i| {
        if i < 3 {
            frob(&j.hx, &us[i])
        } else {
            frob(&j.hy, &vs[i - 3])
        }
    });
    let first = |i: usize, k: usize| {
        j.f2 * j.h * tau[i] * tau[k] + j.f1 * (tau[i] * dh[k] + dh[i] * tau[k])
    };
    let omega_x: [M3; 3] = std::array::from_fn(|c| xm.transpose() * us[c]);
    let omega_y: [M3; 3] = std::array::from_fn(|c| ym.transpose() * vs[c]);
    let (gxt, gyt) = (xm.transpose() * j.gx, ym.transpose() * j.gy);
    // A:(U_a Yᵀ U_b) = (U_aᵀ A):(Yᵀ U_b)
    let ua: [M3; 3] = std::array::from_fn(|c| us[c].transpose() * am);
    let yu: [M3; 3] = std::array::from_fn(|c| ym.transpose() * us[c]);
    let (xat, atx) = (xm * am.transpose(), am.transpose() * xm);
    let pair = &mut out.pair;
    for a in 0..3 {
        for b in 0..=a {
            let d2beta = frob(&ua[a], &yu[b]) + frob(&ua[b], &yu[a]);
            let sff_x = 0.5
                * (frob(&gxt, &(omega_x[a] * omega_x[b])) + frob(&gxt, &(omega_x[b] * omega_x[a])));
            let xx = first(a, b) - j.f * d2beta + sff_x;
            let sff_y = 0.5
                * (frob(&gyt, &(omega_y[a] * omega_y[b])) + frob(&gyt, &(omega_y[b] * omega_y[a])));
            let yy = first(3 + a, 3 + b) + sff_y;
            for (r, c, v) in [(a, b, xx), (3 + a, 3 + b, yy)] {
                pair[r * 6 + c] = v;
                pair[c * 6 + r] = v;
            }
        }
        let w = xat * us[a] + us[a] * atx;
        for b in 0..3 {
            let v = first(a, 3 + b) + j.f1 * j.h * frob(&us[a], &vs[b]) - j.f * frob(&vs[b], &w);
            pair[a * 6 + 3 + b] = v;
            pair[(3 + b) * 6 + a] = v;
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
