//! The unit sphere S^n ⊂ R^(n+1).
//!
//! * projection π(x) = x / |x| (Sec. 3.3); the centre x = 0, the one point with no closest
//!   point, maps to e₀ = (1, 0, …, 0);
//! * tangent space T_xS^n = x^⊥, projector P = I − x xᵀ; the basis is the last n columns of
//!   the Householder reflection that maps e_k to ±x (k = argmax |x_k|, for stability); on S¹
//!   the global frame (−x₁, x₀), which is parallel, so S¹ also offers the parallel transport
//!   and the angle chart that the log-map differences need;
//! * distance d(x, y) = θ = atan2(|y − (x·y) x|, x·y) (stable near 0 and π, unlike acos);
//!   log_x(y) = θ (y − (x·y) x) / |y − (x·y) x|. For antipodal y = −x every direction is a
//!   minimising geodesic: log returns π times the first tangent basis vector;
//! * curvature: Π(u, v) = −(u·v) x, dP[u] = −(u xᵀ + x uᵀ),
//!   d²P[u, v] = −(u vᵀ + v uᵀ) + 2 (u·v) x xᵀ, Dπ(z) = (I − ẑ ẑᵀ) / |z|;
//! * Riemannian Hessian of ½d²(·, y): e eᵀ + θ cot θ (P − e eᵀ), e = log_x(y)/θ;
//! * jet of π along z(t): with r = |z|, y = z/r, z = r y differentiates to ż = ṙ y + r ẏ and
//!   z̈ = r̈ y + 2 ṙ ẏ + r ÿ, so ṙ = y·ż, ẏ = (ż − ṙ y)/r, r̈ = ẏ·ż + y·z̈ and
//!   ÿ = (z̈ − r̈ y − 2 ṙ ẏ)/r;
//! * geodesics: with w = |v|, exp_x(t v) = cos(wt) x + sin(wt) v/w, velocity
//!   −w sin(wt) x + cos(wt) v, acceleration −w² exp_x(t v).

use super::{
    check_finite, norm, InputTolerance, Jet, KnownGeometry, LogDerivatives, Manifold, ParallelFrame,
};

/// The unit sphere S^n in R^(n+1); values are unit vectors of n + 1 numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sphere {
    n: usize,
}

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

/// The parallel frame of S¹ (the sphere offers it for n = 1 only, see
/// [`Manifold::parallel_frame`]): the frame (−x₁, x₀) and the angle as chart.
impl ParallelFrame for Sphere {
    /// The rotation by the angle from y to x, under which the frame (−x₁, x₀) is parallel.
    fn parallel_transport(&self, x: &[f64], y: &[f64], v: &[f64], out: &mut [f64]) {
        debug_assert_eq!(self.n, 1);
        // rotation by the angle φ from y to x: cos φ = y·x, sin φ = y₀x₁ − y₁x₀
        let (c, s) = (y[0] * x[0] + y[1] * x[1], y[0] * x[1] - y[1] * x[0]);
        out[0] = c * v[0] - s * v[1];
        out[1] = s * v[0] + c * v[1];
    }
    /// The angle atan2(x₁, x₀), period 2π (the frame (−x₁, x₀) points along it).
    fn chart(&self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(self.n, 1);
        out[0] = x[1].atan2(x[0]);
    }
    fn chart_period(&self, _a: usize) -> f64 {
        std::f64::consts::TAU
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
    fn known_geometry(&self) -> KnownGeometry {
        KnownGeometry::UnitSphere
    }
    /// The geodesic distance.
    fn turn(&self, x: &[f64], y: &[f64]) -> f64 {
        self.dist2(x, y).max(0.0).sqrt()
    }
    /// In closed form (see the `log_jet` module).
    fn log_derivatives(&self) -> Option<&dyn LogDerivatives> {
        Some(self)
    }
    /// On S¹ only, which is flat; S^n for n ≥ 2 is curved and has no parallel frame.
    fn parallel_frame(&self) -> Option<&dyn ParallelFrame> {
        (self.n == 1).then_some(self as &dyn ParallelFrame)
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
    /// On S¹ the global frame (−x₁, x₀): the circle is parallelizable, and a frame that is a
    /// continuous function of the point keeps the Newton matrix in tangent coordinates a
    /// continuous function of the iterate. The Householder frame below flips its sign where
    /// the largest coordinate changes, which on a hue image flipped the rows of thousands of
    /// nodes per Newton step, so the previous factorisation was no preconditioner for the next
    /// system (the full-size rocket's fine grid: conjugate gradients with it left 2–67 % of the
    /// residual after 4 iterations, 5 factorisations in 5 steps). On S^n, n ≥ 2, no
    /// continuous frame exists (hairy ball theorem); there the Householder reflection of the
    /// largest coordinate axis keeps the basis well conditioned.
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        let (p, n) = (self.n + 1, self.n);
        if n == 1 {
            basis[0] = -x[1];
            basis[1] = x[0];
            return;
        }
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
        let sinc = if t < 1e-8 {
            1.0 - t * t / 6.0
        } else {
            t.sin() / t
        };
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
        self.from_natural_within(natural, InputTolerance::Strict, out)
            .map(drop)
    }
    /// The deviation is | |x| − 1 |.
    fn from_natural_within(
        &self,
        natural: &[f64],
        tolerance: InputTolerance,
        out: &mut [f64],
    ) -> Result<f64, String> {
        check_finite(natural)?;
        let r = norm(natural);
        if r == 0.0 {
            return Err("is the zero vector, not a point of the sphere".into());
        }
        let deviation = (r - 1.0).abs();
        if !tolerance.accepts(deviation) {
            return Err(format!(
                "is not a unit vector (norm {r}, {})",
                tolerance.allowed("1 ± ")
            ));
        }
        self.project(natural, out);
        Ok(deviation)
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
    fn project_jet(&self, z: &Jet) -> Jet {
        let r = norm(&z.point);
        if !(r > 1e-300 && r.is_finite()) {
            let mut y = vec![0.0; z.point.len()];
            self.project(&z.point, &mut y);
            return Jet::at_rest(y);
        }
        let y: Vec<f64> = z.point.iter().map(|v| v / r).collect();
        let dr = dot(&y, &z.velocity);
        let dy: Vec<f64> = (0..y.len())
            .map(|i| (z.velocity[i] - dr * y[i]) / r)
            .collect();
        let ddr = dot(&dy, &z.velocity) + dot(&y, &z.acceleration);
        let ddy = (0..y.len())
            .map(|i| (z.acceleration[i] - ddr * y[i] - 2.0 * dr * dy[i]) / r)
            .collect();
        Jet::new(y, dy, ddy)
    }
    fn geodesic_jet(&self, x: &[f64], v: &[f64], t: f64) -> Jet {
        let w = norm(v);
        let (c, s) = ((w * t).cos(), (w * t).sin());
        // sin(wt)/w, stable as w → 0
        let sinc = if w * t.abs() < 1e-8 { t } else { s / w };
        let point: Vec<f64> = x.iter().zip(v).map(|(x, v)| c * x + sinc * v).collect();
        let velocity = x.iter().zip(v).map(|(x, v)| -w * s * x + c * v).collect();
        let acceleration = point.iter().map(|y| -w * w * y).collect();
        Jet::new(point, velocity, acceleration)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::testing::{check_manifold, check_pairs, Rng};

    fn sample(n: usize) -> impl Fn(&mut Rng) -> Vec<f64> {
        move |r: &mut Rng| r.unit_vector(n + 1)
    }

    #[test]
    fn s1_passes_the_shared_suite() {
        check_manifold(&Sphere::new(1), &sample(1), 30);
    }

    #[test]
    fn s2_passes_the_shared_suite() {
        check_manifold(&Sphere::new(2), &sample(2), 30);
    }

    #[test]
    fn s5_passes_the_shared_suite() {
        check_manifold(&Sphere::new(5), &sample(5), 20);
    }

    #[test]
    fn s2_passes_the_pair_checks_near_antipodal() {
        // y at angle 179°–179.999° from x: the value checks run at the pair itself.
        let m = Sphere::new(2);
        check_pairs(
            &m,
            &|r: &mut Rng| {
                let x = r.unit_vector(3);
                let mut b = vec![0.0; 6];
                m.tangent_basis(&x, &mut b);
                let c = r.unit_vector(2);
                let t = (179.0 + 0.999 * r.uniform()).to_radians();
                let y = (0..3)
                    .map(|i| t.cos() * x[i] + t.sin() * (b[i * 2] * c[0] + b[i * 2 + 1] * c[1]))
                    .collect();
                (x, y)
            },
            20,
        );
    }

    #[test]
    fn rejects_the_zero_vector_and_non_unit_vectors() {
        let m = Sphere::new(2);
        let mut out = [0.0; 3];
        assert_eq!(
            m.from_natural(&[0.0, 0.0, 0.0], &mut out).unwrap_err(),
            "is the zero vector, not a point of the sphere"
        );
        let e = m.from_natural(&[0.0, 1.02, 0.0], &mut out).unwrap_err();
        assert!(e.starts_with("is not a unit vector (norm 1.02"), "{e}");
        assert!(m.from_natural(&[0.0, 0.0, 0.99], &mut out).is_err());
        assert!(m.from_natural(&[f64::NAN, 0.0, 1.0], &mut out).is_err());
        // within 1e-6: accepted and normalised exactly
        m.from_natural(&[0.0, 0.0, 1.0 + 5e-7], &mut out).unwrap();
        assert_eq!(out, [0.0, 0.0, 1.0]);
    }

    #[test]
    fn antipodal_log_is_deterministic_and_of_length_pi() {
        let m = Sphere::new(2);
        let x = [0.0, 0.0, 1.0];
        let y = [0.0, 0.0, -1.0];
        let mut v = [0.0; 3];
        m.log(&x, &y, &mut v);
        assert!((norm(&v) - std::f64::consts::PI).abs() < 1e-15);
        assert!(dot(&v, &x).abs() < 1e-15);
        let mut e = [0.0; 3];
        m.exp(&x, &v, &mut e);
        assert!(e.iter().zip(&y).all(|(a, b)| (a - b).abs() < 1e-15));
    }
}
