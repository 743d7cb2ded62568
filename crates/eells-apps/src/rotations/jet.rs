//! Second-order jets: a value with its first and second derivative in t, for the exact
//! derivatives of the baselines (SQUAD is a composition of slerps whose parameters depend on
//! t), and the conversion of an embedded curve's derivatives into tangent coordinates.
//!
//! Unit quaternions q(t): with q⁻¹ = q̄, the body angular velocity is ω = 2 Im(q̄ q̇) (from
//! Ṙ = R\[ω\]× and q̇ = ½ q ω), and ω̇ = 2 Im(q̄ q̈), because d/dt(q̄ q̇) = q̄̇ q̇ + q̄ q̈ and
//! q̄̇ q̇ = |q̇|² is real.

use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::{Matrix3, Vector3};

/// (f, f′, f″) at one t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct J {
    pub v: f64,
    pub d: f64,
    pub dd: f64,
}

impl J {
    pub(crate) fn constant(v: f64) -> J {
        J { v, d: 0.0, dd: 0.0 }
    }

    fn recip(self) -> J {
        let r = 1.0 / self.v;
        J {
            v: r,
            d: -self.d * r * r,
            dd: (2.0 * self.d * self.d - self.v * self.dd) * r * r * r,
        }
    }

    fn sqrt(self) -> J {
        let r = self.v.sqrt();
        J {
            v: r,
            d: self.d / (2.0 * r),
            dd: self.dd / (2.0 * r) - self.d * self.d / (4.0 * r * r * r),
        }
    }

    fn sin(self) -> J {
        let (s, c) = self.v.sin_cos();
        J {
            v: s,
            d: c * self.d,
            dd: -s * self.d * self.d + c * self.dd,
        }
    }

    fn cos(self) -> J {
        let (s, c) = self.v.sin_cos();
        J {
            v: c,
            d: -s * self.d,
            dd: -c * self.d * self.d - s * self.dd,
        }
    }

    /// atan2(y, x): θ′ = N/D with N = x y′ − y x′, D = x² + y², θ″ = (N′D − N D′)/D².
    fn atan2(y: J, x: J) -> J {
        let n = x.v * y.d - y.v * x.d;
        let dn = x.v * y.dd - y.v * x.dd;
        let den = x.v * x.v + y.v * y.v;
        let dden = 2.0 * (x.v * x.d + y.v * y.d);
        J {
            v: y.v.atan2(x.v),
            d: n / den,
            dd: (dn * den - n * dden) / (den * den),
        }
    }
}

impl Add for J {
    type Output = J;
    fn add(self, o: J) -> J {
        J {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
}

impl Sub for J {
    type Output = J;
    fn sub(self, o: J) -> J {
        self + (-o)
    }
}

impl Neg for J {
    type Output = J;
    fn neg(self) -> J {
        J {
            v: -self.v,
            d: -self.d,
            dd: -self.dd,
        }
    }
}

impl Mul for J {
    type Output = J;
    fn mul(self, o: J) -> J {
        J {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}

impl Mul<f64> for J {
    type Output = J;
    fn mul(self, s: f64) -> J {
        J {
            v: self.v * s,
            d: self.d * s,
            dd: self.dd * s,
        }
    }
}

/// A quaternion of jets, (w, x, y, z).
pub(crate) type QJ = [J; 4];

pub(crate) fn qconst(q: &nalgebra::Quaternion<f64>) -> QJ {
    [q.w, q.i, q.j, q.k].map(J::constant)
}

pub(crate) fn qmul(a: &QJ, b: &QJ) -> QJ {
    let [aw, ax, ay, az] = *a;
    let [bw, bx, by, bz] = *b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]
}

pub(crate) fn qconj(a: &QJ) -> QJ {
    [a[0], -a[1], -a[2], -a[3]]
}

/// The dot product of the values (the sign tests of the baselines).
pub(crate) fn qdot_value(a: &QJ, b: &QJ) -> f64 {
    (0..4).map(|k| a[k].v * b[k].v).sum()
}

/// Quaternion log (cos φ, sin φ n) ↦ φ n of a unit quaternion with w > 0 near the identity;
/// φ/s = atan2(s, w)/s, by its series (1 − u²/3 + u⁴/5 − u⁶/7)/w in u² = s²/w² below s = 1e-4
/// (truncation below 1e-32).
fn qlog(q: &QJ) -> [J; 3] {
    let s2 = q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    let f = if s2.v > 1e-8 || q[0].v <= 0.0 {
        let s = s2.sqrt();
        J::atan2(s, q[0]) * s.recip()
    } else {
        let iw = q[0].recip();
        let u2 = s2 * iw * iw;
        let one = J::constant(1.0);
        (one - u2 * (1.0 / 3.0) + u2 * u2 * 0.2 - u2 * u2 * u2 * (1.0 / 7.0)) * iw
    };
    [q[1] * f, q[2] * f, q[3] * f]
}

/// Quaternion exp of φ n: (cos φ, sinc φ · φ n), by series in φ² below φ = 1e-4.
fn qexp(v: &[J; 3]) -> QJ {
    let p2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let one = J::constant(1.0);
    let (c, sinc) = if p2.v > 1e-8 {
        let p = p2.sqrt();
        (p.cos(), p.sin() * p.recip())
    } else {
        (
            one - p2 * 0.5 + p2 * p2 * (1.0 / 24.0),
            one - p2 * (1.0 / 6.0) + p2 * p2 * (1.0 / 120.0),
        )
    };
    [c, v[0] * sinc, v[1] * sinc, v[2] * sinc]
}

/// a (a⁻¹ b)^h.
pub(crate) fn slerp(a: &QJ, b: &QJ, h: J) -> QJ {
    let l = qlog(&qmul(&qconj(a), b));
    qmul(a, &qexp(&l.map(|c| c * h)))
}

/// (q, ω_body, ω̇_body) of a unit-quaternion jet (module docs).
pub(crate) fn body_rates(q: &QJ) -> (nalgebra::Quaternion<f64>, Vector3<f64>, Vector3<f64>) {
    let value = nalgebra::Quaternion::new(q[0].v, q[1].v, q[2].v, q[3].v);
    let conj = value.conjugate();
    let d = nalgebra::Quaternion::new(q[0].d, q[1].d, q[2].d, q[3].d);
    let dd = nalgebra::Quaternion::new(q[0].dd, q[1].dd, q[2].dd, q[3].dd);
    let w = (conj * d).imag() * 2.0;
    let a = (conj * dd).imag() * 2.0;
    (value, w, a)
}

fn vee(k: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(k[(2, 1)], k[(0, 2)], k[(1, 0)])
}

fn skew(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m - m.transpose()) * 0.5
}

fn sym(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}

/// The rotation R = polar(Z) of a curve Z(t) of invertible 3×3 matrices near SO(3), with its
/// body angular velocity ω (Rᵀ Ṙ = \[ω\]×) and acceleration ω̇, from Z, Ż, Z̈.
///
/// With Z = R S (S symmetric positive) and Ω = \[ω\]×: Rᵀ Ż = Ω S + Ṡ, whose skew part is
/// (Ω S + S Ω)/2 = \[A ω\]×/2 with A = (tr S) I − S (positive definite). So
/// ω = 2 A⁻¹ vee(skew(Rᵀ Ż)) and Ṡ = sym(Rᵀ Ż − Ω S). Differentiating again,
/// Rᵀ Z̈ = (Ω̇ + Ω²) S + 2 Ω Ṡ + S̈, so ω̇ = 2 A⁻¹ vee(skew(Rᵀ Z̈ − Ω² S − 2 Ω Ṡ)). On SO(3)
/// itself (S = I) this is ω = vee(Rᵀ Ṙ), ω̇ = vee(skew(Rᵀ R̈)).
pub(crate) fn polar_rates(
    r: &Matrix3<f64>,
    z: &Matrix3<f64>,
    dz: &Matrix3<f64>,
    ddz: &Matrix3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let s = sym(&(r.transpose() * z));
    let a = Matrix3::identity() * s.trace() - s;
    let inv = a.try_inverse().unwrap_or_else(Matrix3::zeros);
    let m1 = r.transpose() * dz;
    let w = inv * vee(&skew(&m1)) * 2.0;
    let om = w.cross_matrix();
    let ds = sym(&(m1 - om * s));
    let m2 = r.transpose() * ddz - om * om * s - om * ds * 2.0;
    let dw = inv * vee(&skew(&m2)) * 2.0;
    (w, dw)
}

/// The direction x = z/|z| of a curve z(t) in R³ ∖ 0 with ẋ and the covariant acceleration
/// D_t ẋ = P ẍ (P = I − x xᵀ): from z = r x, P z̈ = 2 ṙ ẋ + r P ẍ with ṙ = x · ż.
pub(crate) fn sphere_rates(
    z: &Vector3<f64>,
    dz: &Vector3<f64>,
    ddz: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let r = z.norm();
    let x = z / r;
    let dr = x.dot(dz);
    let v = (dz - x * dr) / r;
    let pz = ddz - x * x.dot(ddz);
    (x, v, (pz - v * (2.0 * dr)) / r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Quaternion, Rotation3, UnitQuaternion};

    /// A smooth non-geodesic rotation curve, R(t) = exp(t a) exp(t² b).
    fn curve(t: f64) -> Rotation3<f64> {
        Rotation3::from_scaled_axis(Vector3::new(0.3, -0.7, 1.1) * t)
            * Rotation3::from_scaled_axis(Vector3::new(0.5, 0.2, -0.4) * (t * t))
    }

    /// Body rates by central differences of the log map (through quaternions, accurate to
    /// 1e-12 rad near the identity). Step 1e-3: truncation O(h²) ≈ 1e-6 times third
    /// derivatives of order 1, round-off 1e-12/h² ≈ 1e-6 in the acceleration.
    fn fd(t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let h = 1e-3;
        let r = curve(t);
        let log = |m: Rotation3<f64>| UnitQuaternion::from_rotation_matrix(&m).scaled_axis();
        let up = log(r.transpose() * curve(t + h));
        let um = log(r.transpose() * curve(t - h));
        ((up - um) / (2.0 * h), (up + um) / (h * h))
    }

    #[test]
    fn quaternion_jets_give_the_body_rates() {
        // q(t) = exp(t a/2) · exp(t² b/2) through the jet operations
        let t = 0.4;
        let tj = J {
            v: t,
            d: 1.0,
            dd: 0.0,
        };
        let half = |v: Vector3<f64>, s: J| [s * (0.5 * v.x), s * (0.5 * v.y), s * (0.5 * v.z)];
        let q = qmul(
            &qexp(&half(Vector3::new(0.3, -0.7, 1.1), tj)),
            &qexp(&half(Vector3::new(0.5, 0.2, -0.4), tj * tj)),
        );
        let (value, w, a) = body_rates(&q);
        let want = UnitQuaternion::from_rotation_matrix(&curve(t));
        assert!(UnitQuaternion::new_unchecked(value).angle_to(&want) < 1e-12);
        let (fw, fa) = fd(t);
        assert!((w - fw).norm() < 1e-5, "{w} {fw}");
        assert!((a - fa).norm() < 1e-5, "{a} {fa}");
        // the log of the jet inverts its exp, also on the series branch
        for scale in [1.0, 1e-6] {
            let v = half(Vector3::new(0.3, -0.7, 1.1) * scale, tj);
            let back = qlog(&qexp(&v));
            for k in 0..3 {
                assert!((back[k].v - v[k].v).abs() < 1e-15);
                assert!((back[k].d - v[k].d).abs() < 1e-12);
                assert!(back[k].dd.abs() < 1e-12);
            }
        }
        let _ = Quaternion::<f64>::identity();
    }

    #[test]
    fn polar_rates_match_differences_of_the_projected_curve() {
        // Z(t) = R(t) S(t) with S symmetric positive: polar(Z) = R
        let s = |t: f64| {
            Matrix3::new(
                1.2,
                0.1 * t,
                0.0,
                0.1 * t,
                0.9,
                0.05,
                0.0,
                0.05,
                1.0 + 0.3 * t * t,
            )
        };
        let z = |t: f64| curve(t).into_inner() * s(t);
        let t = 0.7;
        let h = 1e-4;
        let dz = (z(t + h) - z(t - h)) / (2.0 * h);
        let ddz = (z(t + h) - z(t) * 2.0 + z(t - h)) / (h * h);
        let (w, a) = polar_rates(&curve(t).into_inner(), &z(t), &dz, &ddz);
        let (fw, fa) = fd(t);
        // Ż and Z̈ here are O(h²) ≈ 1e-8 differences; the reference is fd's (1e-6)
        assert!((w - fw).norm() < 1e-5, "{w} {fw}");
        assert!((a - fa).norm() < 1e-5, "{a} {fa}");
    }

    #[test]
    fn sphere_rates_match_the_normalised_curve() {
        let z = |t: f64| Vector3::new(t.cos(), 2.0 * t.sin(), 0.5 + t * t);
        let x = |t: f64| z(t).normalize();
        let t = 0.3;
        let h = 1e-4;
        let dz = (z(t + h) - z(t - h)) / (2.0 * h);
        let ddz = (z(t + h) - z(t) * 2.0 + z(t - h)) / (h * h);
        let (p, v, a) = sphere_rates(&z(t), &dz, &ddz);
        let fv = (x(t + h) - x(t - h)) / (2.0 * h);
        let fa = (x(t + h) - x(t) * 2.0 + x(t - h)) / (h * h);
        let fa = fa - p * p.dot(&fa);
        assert!(
            (v - fv).norm() < 1e-6 && (a - fa).norm() < 1e-5,
            "{v} {fv} {a} {fa}"
        );
    }
}
