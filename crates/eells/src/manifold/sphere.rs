//! The unit sphere S^n ⊂ R^(n+1).
//!
//! * projection π(x) = x / |x| (Sec. 3.3); the centre x = 0, the one point with no closest
//!   point, maps to e₀ = (1, 0, …, 0);
//! * tangent space T_xS^n = x^⊥, projector P = I − x xᵀ; the basis is the last n columns of
//!   the Householder reflection that maps e_k to ±x (k = argmax |x_k|, for stability);
//! * distance d(x, y) = θ = atan2(|y − (x·y) x|, x·y) (stable near 0 and π, unlike acos);
//!   log_x(y) = θ (y − (x·y) x) / |y − (x·y) x|. For antipodal y = −x every direction is a
//!   minimising geodesic: log returns π times the first tangent basis vector;
//! * curvature: Π(u, v) = −(u·v) x, dP[u] = −(u xᵀ + x uᵀ),
//!   d²P[u, v] = −(u vᵀ + v uᵀ) + 2 (u·v) x xᵀ, Dπ(z) = (I − ẑ ẑᵀ) / |z|;
//! * Riemannian Hessian of ½d²(·, y): e eᵀ + θ cot θ (P − e eᵀ), e = log_x(y)/θ.

use super::{check_finite, norm, Manifold};

/// The unit sphere S^n in R^(n+1); values are unit vectors of n + 1 numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sphere {
    n: usize,
}

/// How far from unit length a user value may be before it is rejected (it is then normalised).
pub const UNIT_TOLERANCE: f64 = 1e-6;

impl Sphere {
    /// S^n (n ≥ 1): the unit sphere in R^(n+1).
    pub fn new(n: usize) -> Self {
        Sphere { n }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// θ cot θ, with its Taylor series near 0.
fn theta_cot_theta(t: f64) -> f64 {
    if t.abs() < 1e-4 {
        1.0 - t * t / 3.0
    } else {
        t * t.cos() / t.sin()
    }
}

impl Manifold for Sphere {
    fn ambient_dim(&self) -> usize {
        self.n + 1
    }
    fn dim(&self) -> usize {
        self.n
    }
    fn natural_dim(&self) -> usize {
        self.n + 1
    }
    fn name(&self) -> String {
        format!("sphere S^{}", self.n)
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        let r = norm(x);
        if r > 1e-300 && r.is_finite() {
            for (o, v) in out.iter_mut().zip(x) {
                *o = v / r;
            }
        } else {
            out.iter_mut().for_each(|o| *o = 0.0);
            out[0] = 1.0;
        }
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        let (p, n) = (self.n + 1, self.n);
        // Householder H = I − 2 w wᵀ / wᵀw, w = x + s e_k, s = sign(x_k): H e_k = −s x.
        let k = (0..p)
            .max_by(|&a, &b| x[a].abs().total_cmp(&x[b].abs()))
            .unwrap_or(0);
        let s = if x[k] >= 0.0 { 1.0 } else { -1.0 };
        let mut w = x.to_vec();
        w[k] += s;
        let ww = dot(&w, &w);
        let mut col = 0;
        for j in 0..p {
            if j == k {
                continue;
            }
            for i in 0..p {
                let h = if i == j { 1.0 } else { 0.0 } - 2.0 * w[i] * w[j] / ww;
                basis[i * n + col] = h;
            }
            col += 1;
        }
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        let c = dot(x, y);
        for i in 0..x.len() {
            v[i] = y[i] - c * x[i];
        }
        let s = norm(v);
        let theta = s.atan2(c);
        if s > 1e-300 {
            v.iter_mut().for_each(|a| *a *= theta / s);
        } else if c < 0.0 {
            // Antipodal: pick the first tangent basis vector.
            let n = self.n;
            let mut basis = vec![0.0; (n + 1) * n];
            self.tangent_basis(x, &mut basis);
            for i in 0..=n {
                v[i] = std::f64::consts::PI * basis[i * n];
            }
        }
    }
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let t = norm(v);
        let sinc = if t < 1e-8 { 1.0 - t * t / 6.0 } else { t.sin() / t };
        for i in 0..x.len() {
            out[i] = t.cos() * x[i] + sinc * v[i];
        }
        let r = norm(out);
        out.iter_mut().for_each(|o| *o /= r);
    }
    fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
        let c = dot(x, y);
        let s: f64 = x
            .iter()
            .zip(y)
            .map(|(a, b)| (b - c * a) * (b - c * a))
            .sum::<f64>()
            .sqrt();
        let t = s.atan2(c);
        t * t
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        check_finite(natural)?;
        let r = norm(natural);
        if r == 0.0 {
            return Err("is the zero vector, not a point of the sphere".into());
        }
        if (r - 1.0).abs() > UNIT_TOLERANCE {
            return Err(format!(
                "is not a unit vector (norm {r}, allowed 1 ± {UNIT_TOLERANCE})"
            ));
        }
        self.project(natural, out);
        Ok(())
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let c = dot(u, v);
        for i in 0..x.len() {
            out[i] = -c * x[i];
        }
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let p = x.len();
        for i in 0..p {
            for j in 0..p {
                out[i * p + j] = -(u[i] * x[j] + x[i] * u[j]);
            }
        }
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let p = x.len();
        let c = 2.0 * dot(u, v);
        for i in 0..p {
            for j in 0..p {
                out[i * p + j] = -(u[i] * v[j] + v[i] * u[j]) + c * x[i] * x[j];
            }
        }
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        let p = z.len();
        let r = norm(z).max(1e-300);
        for i in 0..p {
            for j in 0..p {
                let d = if i == j { 1.0 } else { 0.0 };
                out[i * p + j] = (d - z[i] * z[j] / (r * r)) / r;
            }
        }
    }
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        let (p, n) = (self.n + 1, self.n);
        let mut v = vec![0.0; p];
        self.log(x, y, &mut v);
        let t = norm(v.as_slice());
        let c = theta_cot_theta(t);
        // e in basis coordinates
        let mut e = vec![0.0; n];
        if t > 0.0 {
            for a in 0..n {
                e[a] = (0..p).map(|i| basis[i * n + a] * v[i]).sum::<f64>() / t;
            }
        }
        for a in 0..n {
            for b in 0..n {
                let d = if a == b { 1.0 } else { 0.0 };
                out[a * n + b] = e[a] * e[b] + c * (d - e[a] * e[b]);
            }
        }
    }
}
