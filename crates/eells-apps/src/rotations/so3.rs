//! Rotation keyframes: the Eells spline on SO(3) ⊂ R⁹ and the baselines.

use std::sync::Arc;

use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};

use super::jet::{self, J};
use super::{
    check_times, check_weight, segment, Curve, Eval, Frame, Geometry, Jet, KeyframePath, Method,
    Metrics, Motion, Settings,
};
use eells::manifold::{Manifold, SO3};
use eells::{Error, Result};

/// The representative of ±q with w > 0 (ties broken by the first non-zero of x, y, z), with
/// signed zeros cleared: q and −q map to bit-identical quaternions.
pub fn canonical_quaternion(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let c = [q.w, q.i, q.j, q.k];
    let negate = c.iter().find(|v| **v != 0.0).is_some_and(|v| *v < 0.0);
    let s = if negate { -1.0 } else { 1.0 };
    // + 0.0 turns −0.0 into +0.0
    UnitQuaternion::new_unchecked(Quaternion::new(
        s * c[0] + 0.0,
        s * c[1] + 0.0,
        s * c[2] + 0.0,
        s * c[3] + 0.0,
    ))
}

/// q · p in (w, x, y, z) order: the sign tests of the baselines below see the sequential sum.
fn qdot(a: &Quaternion<f64>, b: &Quaternion<f64>) -> f64 {
    a.w * b.w + a.i * b.i + a.j * b.j + a.k * b.k
}

/// b or −b, whichever is nearer a (the shortest arc from a).
fn align(b: Quaternion<f64>, a: &Quaternion<f64>) -> Quaternion<f64> {
    if qdot(a, &b) < 0.0 {
        -b
    } else {
        b
    }
}

/// Quaternion log of a unit quaternion: (cos φ, sin φ n) ↦ φ n (φ ∈ [0, π]).
fn qlog(q: &Quaternion<f64>) -> Vector3<f64> {
    let v = q.imag();
    let s = v.norm();
    if s < 1e-300 {
        return Vector3::zeros();
    }
    v * (s.atan2(q.w) / s)
}

/// Quaternion exp of a pure quaternion φ n: (cos φ, sin φ n), with sin φ/φ stable at 0.
fn qexp(v: &Vector3<f64>) -> Quaternion<f64> {
    let phi = v.norm();
    let sinc = if phi < 1e-8 {
        1.0 - phi * phi / 6.0
    } else {
        phi.sin() / phi
    };
    Quaternion::from_parts(phi.cos(), v * sinc)
}

/// a (a⁻¹ b)^h without sign flipping (callers align b first where they want the short arc).
fn slerp_raw(a: &Quaternion<f64>, b: &Quaternion<f64>, h: f64) -> Quaternion<f64> {
    a * qexp(&(qlog(&(a.conjugate() * b)) * h))
}

fn quat_to_embedded(q: &Quaternion<f64>) -> Vec<f64> {
    let u = UnitQuaternion::new_normalize(*q);
    SO3::from_rotation(&u.to_rotation_matrix()).to_vec()
}

pub(crate) struct So3Geom;

impl Geometry for So3Geom {
    const P: usize = 9;
    fn log(a: &[f64], b: &[f64]) -> Vector3<f64> {
        let relative = SO3::matrix(a).tr_mul(&SO3::matrix(b));
        Vector3::from(SO3::scaled_axis(&SO3::entries(&relative)))
    }
    fn exp(a: &[f64], v: Vector3<f64>) -> Vec<f64> {
        let step = SO3::matrix(&SO3::from_scaled_axis(v.into()));
        SO3::entries(&(SO3::matrix(a) * step)).to_vec()
    }
    fn project(z: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; 9];
        SO3.project(z, &mut out);
        out
    }
    fn manifold() -> Arc<dyn Manifold> {
        Arc::new(SO3)
    }
    fn rates(z: &[f64], dz: &[f64], ddz: &[f64]) -> Jet {
        let x = Self::project(z);
        let (v, a) = jet::polar_rates(
            &SO3::matrix(&x),
            &SO3::matrix(z),
            &SO3::matrix(dz),
            &SO3::matrix(ddz),
        );
        Jet { x, v, a }
    }
}

/// A quaternion curve's jet as a [`Jet`] (body rates).
fn quat_jet(q: &jet::QJ) -> Jet {
    let (value, v, a) = jet::body_rates(q);
    Jet {
        x: quat_to_embedded(&value),
        v,
        a,
    }
}

/// The time parameter h of a segment as a jet in t (constant where the end key is held).
fn fraction(s: &super::Segment) -> J {
    J {
        v: s.h,
        d: if s.held { 0.0 } else { 1.0 / s.length },
        dd: 0.0,
    }
}

/// Validated rotation keyframes (times strictly increasing; see [`RotationKeys::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RotationKeys {
    times: Vec<f64>,
    quats: Vec<UnitQuaternion<f64>>,
    weights: Vec<f64>,
}

impl RotationKeys {
    /// Keys from (time, unit quaternion) pairs, sorted by time. Each quaternion is replaced by
    /// its [`canonical_quaternion`], so q and −q are the same key. A time given twice with the
    /// same rotation (within 1e-9 rad) is one key; with different rotations it is an error, as
    /// are unsorted or non-finite times, fewer than two keys and non-finite quaternions.
    pub fn new(keys: impl IntoIterator<Item = (f64, UnitQuaternion<f64>)>) -> Result<Self> {
        Self::weighted(keys.into_iter().map(|(t, q)| (t, q, 1.0)))
    }

    /// Keys from (time, unit quaternion, weight) triples, as [`RotationKeys::new`]; weights
    /// are finite and ≥ 0 (`keys[i].w` otherwise), and a key given twice has the sum of its
    /// weights.
    pub fn weighted(
        keys: impl IntoIterator<Item = (f64, UnitQuaternion<f64>, f64)>,
    ) -> Result<Self> {
        let mut times: Vec<f64> = Vec::new();
        let mut quats: Vec<UnitQuaternion<f64>> = Vec::new();
        let mut weights: Vec<f64> = Vec::new();
        for (i, (t, q, w)) in keys.into_iter().enumerate() {
            check_weight(i, w)?;
            if q.coords.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    crate::input(format!("keys[{i}].q")),
                    "is not finite",
                ));
            }
            let q = canonical_quaternion(&q);
            if let (Some(&last), Some(prev)) = (times.last(), quats.last()) {
                if t == last {
                    let angle = prev.angle_to(&q);
                    if angle > 1e-9 {
                        return Err(Error::invalid(
                            crate::input(format!("keys[{i}].t")),
                            format!(
                                "time {t} repeats with a different rotation ({:.6}° apart)",
                                angle.to_degrees()
                            ),
                        ));
                    }
                    *weights.last_mut().expect("a key before") += w;
                    continue;
                }
            }
            times.push(t);
            quats.push(q);
            weights.push(w);
        }
        check_times(&times, false)?;
        Ok(RotationKeys {
            times,
            quats,
            weights,
        })
    }

    /// Keys from (time, rotation matrix) pairs (see [`RotationKeys::new`]).
    pub fn from_rotations(keys: impl IntoIterator<Item = (f64, Rotation3<f64>)>) -> Result<Self> {
        Self::new(
            keys.into_iter()
                .map(|(t, r)| (t, UnitQuaternion::from_rotation_matrix(&r))),
        )
    }

    /// Key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Key rotations (canonical quaternions).
    pub fn quaternions(&self) -> &[UnitQuaternion<f64>] {
        &self.quats
    }

    /// Key weights (1 unless given).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Number of keys.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Never true (at least two keys).
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    fn embedded(&self) -> Vec<Vec<f64>> {
        self.quats
            .iter()
            .map(|q| quat_to_embedded(q.quaternion()))
            .collect()
    }
}

/// Piecewise slerp R(t) = R_i exp(h ξ_i), h = (t − t_i)/(t_{i+1} − t_i), ξ_i the body rotation
/// vector from key i to key i + 1: ω = ξ_i/(t_{i+1} − t_i) (body frame), ω̇ = 0 on each
/// segment; at a key the segment it starts (the last key: the segment it ends); held end keys
/// have ω = 0.
fn slerp_curve(times: Vec<f64>, q: Vec<Quaternion<f64>>, closed: bool) -> Eval {
    Arc::new(move |t| {
        let n = q.len();
        let seg = segment(&times, closed, t);
        let a = &q[seg.i];
        let b = align(q[(seg.i + 1) % n], a);
        let xi = qlog(&(a.conjugate() * b)) * 2.0;
        Ok(Jet {
            x: quat_to_embedded(&slerp_raw(a, &b, seg.h)),
            v: if seg.held {
                Vector3::zeros()
            } else {
                xi / seg.length
            },
            a: Vector3::zeros(),
        })
    })
}

/// Shoemake's inner control point s_i = q_i exp(−(log(q_i⁻¹q_{i+1}) + log(q_i⁻¹q_{i−1}))/4),
/// neighbours aligned to q_i; s_i = q_i at the ends of an open motion.
fn squad_control(q: &[Quaternion<f64>], i: usize, closed: bool) -> Quaternion<f64> {
    let n = q.len();
    let (prev, next) = if closed {
        ((i + n - 1) % n, (i + 1) % n)
    } else if i == 0 || i + 1 == n {
        return q[i];
    } else {
        (i - 1, i + 1)
    };
    let a = &q[i];
    let lp = qlog(&(a.conjugate() * align(q[prev], a)));
    let ln = qlog(&(a.conjugate() * align(q[next], a)));
    a * qexp(&(-(lp + ln) / 4.0))
}

/// SQUAD on segment i: slerp(slerp(q_i, q_{i+1}, h), slerp(s_i, s_{i+1}, h), 2h(1 − h)),
/// evaluated on jets in t for its exact rates; at keys and beyond the ends as [`slerp_curve`].
fn squad_curve(times: Vec<f64>, q: Vec<Quaternion<f64>>, closed: bool) -> Eval {
    let n = q.len();
    let s: Vec<Quaternion<f64>> = (0..n).map(|i| squad_control(&q, i, closed)).collect();
    Arc::new(move |t| {
        let seg = segment(&times, closed, t);
        let (i, j) = (seg.i, (seg.i + 1) % n);
        let a = &q[i];
        // align the far key and carry its control point along (s_j belongs to ±q_j alike)
        let (b, sb) = if qdot(a, &q[j]) < 0.0 {
            (-q[j], -s[j])
        } else {
            (q[j], s[j])
        };
        let sa = &s[i];
        let sb = align(sb, sa);
        let h = fraction(&seg);
        let u = h * (J::constant(1.0) - h) * 2.0;
        let outer = jet::slerp(&jet::qconst(a), &jet::qconst(&b), h);
        let inner = jet::slerp(&jet::qconst(sa), &jet::qconst(&sb), h);
        let inner = if jet::qdot_value(&outer, &inner) < 0.0 {
            inner.map(|c| -c)
        } else {
            inner
        };
        Ok(quat_jet(&jet::slerp(&outer, &inner, u)))
    })
}

/// Interpolate rotation keys with `method` (the settings' energy, weighting and nodes matter
/// only for Eells and Embed; slerp and SQUAD pass through every key whatever its weight).
pub fn interpolate_rotations(
    keys: &RotationKeys,
    motion: Motion,
    method: Method,
    settings: &Settings,
) -> Result<RotationPath> {
    let closed = motion == Motion::Closed;
    check_times(&keys.times, closed)?;
    settings.check()?;
    let q: Vec<Quaternion<f64>> = keys.quats.iter().map(|q| q.into_inner()).collect();
    let times = keys.times.clone();
    let data = (times.clone(), keys.embedded(), keys.weights.clone());
    let curve = Curve::fit::<So3Geom>(data, closed, method, settings, || match method {
        Method::Squad => squad_curve(times, q, closed),
        _ => slerp_curve(times, q, closed),
    })?;
    Ok(RotationPath { curve, method })
}

/// One sample of a rotation path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationSample {
    /// Time.
    pub t: f64,
    /// Orientation: canonical ([`canonical_quaternion`]) from [`RotationPath::at`]; along a
    /// [`RotationPath::sample`] sequence signs are continuous instead (each sample's
    /// quaternion has a non-negative dot product with the previous one; the first is
    /// canonical).
    pub rotation: UnitQuaternion<f64>,
    /// Angular velocity ω (rad per unit t) in the requested frame: Ṙ = \[ω\]× R (world) or
    /// Ṙ = R \[ω\]× (body), ω_world = R ω_body.
    pub angular_velocity: Vector3<f64>,
    /// Angular acceleration ω̇ (rad per unit t²) in the same frame: ω̇_world = R ω̇_body (the
    /// term Ṙ ω_body = ω_world × ω_world vanishes), so |ω̇| is the same in both frames and is
    /// the size of the covariant acceleration D_t Ṙ.
    pub angular_acceleration: Vector3<f64>,
}

/// A rotation as a function of time.
#[derive(Debug, Clone)]
pub struct RotationPath {
    curve: Curve,
    method: Method,
}

impl RotationPath {
    /// The rotation, angular velocity and angular acceleration at time t (finite; `t`
    /// otherwise), all exact for the curve evaluated, independent of any other time asked for.
    ///
    /// * Eells and Embed: the spline's C² evaluator and its analytic derivatives; beyond
    ///   [`RotationPath::domain`] the geodesic continuation of the end rotation along its end
    ///   angular velocity (constant ω, ω̇ = 0).
    /// * Slerp: constant ω on each segment between keys and ω̇ = 0; at a key time the
    ///   segment that starts there (the last key: the segment that ends there), so ω jumps
    ///   at the keys.
    /// * SQUAD: the exact derivatives of Shoemake's formula; at keys as slerp.
    /// * Both baselines hold the end keys of an open motion: before the first and after the
    ///   last key the rotation is the end key with ω = ω̇ = 0.
    ///
    /// Closed motions are periodic in t with period 1.
    pub fn at(&self, t: f64, frame: Frame) -> Result<RotationSample> {
        let j = self.curve.at(t)?;
        let r = SO3::to_rotation(&j.x);
        let q = canonical_quaternion(&UnitQuaternion::from_rotation_matrix(&r));
        let (w, a) = match frame {
            Frame::Body => (j.v, j.a),
            Frame::World => (r * j.v, r * j.a),
        };
        Ok(RotationSample {
            t,
            rotation: q,
            angular_velocity: w,
            angular_acceleration: a,
        })
    }

    /// The rotation at time t (see [`RotationPath::at`]).
    pub fn rotation(&self, t: f64) -> Result<Rotation3<f64>> {
        Ok(SO3::to_rotation(&self.curve.at(t)?.x))
    }

    /// The rotation at time t as a canonical unit quaternion.
    pub fn quaternion(&self, t: f64) -> Result<UnitQuaternion<f64>> {
        Ok(self.at(t, Frame::World)?.rotation)
    }

    /// `n` equally spaced samples over [lo, hi] (finite; open: both ends included; closed:
    /// t_k = lo + k (hi − lo)/n, k < n), each [`RotationPath::at`] its time, with quaternion
    /// signs made continuous along the sequence.
    pub fn sample(&self, lo: f64, hi: f64, n: usize, frame: Frame) -> Result<Vec<RotationSample>> {
        let mut prev: Option<UnitQuaternion<f64>> = None;
        self.curve
            .sample_times(lo, hi, n)?
            .into_iter()
            .map(|t| {
                let mut s = self.at(t, frame)?;
                if let Some(p) = prev {
                    if s.rotation.coords.dot(&p.coords) < 0.0 {
                        s.rotation = UnitQuaternion::new_unchecked(-s.rotation.into_inner());
                    }
                }
                prev = Some(s.rotation);
                Ok(s)
            })
            .collect()
    }
}

#[allow(private_interfaces)] // sealed, see `Fitted`
impl super::curve::sealed::Fitted for RotationPath {
    fn curve(&self) -> &Curve {
        &self.curve
    }
    fn made_by(&self) -> Method {
        self.method
    }
    fn measure(&self) -> Metrics {
        self.curve.metrics::<So3Geom>()
    }
}

impl KeyframePath for RotationPath {}
