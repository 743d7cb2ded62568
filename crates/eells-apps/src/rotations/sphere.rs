//! Direction keyframes on S² ⊂ R³: the Eells spline and the baselines (slerp, R³ + project).

use std::sync::Arc;

use nalgebra::Vector3;

use super::{
    check_times, check_weight, Curve, Eval, Frame, Geometry, Jet, KeyframePath, Method, Metrics,
    Motion, Settings,
};
use eells::manifold::{Manifold, Sphere};
use eells::{Error, Result};

pub(crate) struct S2Geom;

impl Geometry for S2Geom {
    const P: usize = 3;
    fn log(a: &[f64], b: &[f64]) -> Vector3<f64> {
        let mut v = Vector3::zeros();
        Sphere::new(2).log(a, b, v.as_mut_slice());
        v
    }
    fn exp(a: &[f64], v: Vector3<f64>) -> Vec<f64> {
        let mut out = vec![0.0; 3];
        Sphere::new(2).exp(a, v.as_slice(), &mut out);
        out
    }
    fn project(z: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; 3];
        Sphere::new(2).project(z, &mut out);
        out
    }
    fn manifold() -> Arc<dyn Manifold> {
        Arc::new(Sphere::new(2))
    }
    fn rates(z: &[f64], dz: &[f64], ddz: &[f64]) -> Jet {
        let v3 = |s: &[f64]| Vector3::new(s[0], s[1], s[2]);
        let (x, v, a) = super::jet::sphere_rates(&v3(z), &v3(dz), &v3(ddz));
        Jet {
            x: vec![x.x, x.y, x.z],
            v,
            a,
        }
    }
}

/// The great circle x(s) = cos(sθ) x₀ + sin(sθ) n through x₀ with velocity v (θ = |v|,
/// n = v/θ) and its velocity θ (−sin(sθ) x₀ + cos(sθ) n), at s.
fn great_circle(x0: &Vector3<f64>, v: &Vector3<f64>, s: f64) -> (Vector3<f64>, Vector3<f64>) {
    let theta = v.norm();
    if theta == 0.0 {
        return (*x0, Vector3::zeros());
    }
    let n = v / theta;
    let (sn, cs) = (s * theta).sin_cos();
    ((x0 * cs + n * sn).normalize(), (n * cs - x0 * sn) * theta)
}

/// Validated direction keyframes (unit vectors; times strictly increasing).
#[derive(Debug, Clone, PartialEq)]
pub struct SphereKeys {
    times: Vec<f64>,
    points: Vec<Vector3<f64>>,
    weights: Vec<f64>,
}

/// How far from unit length a key may be before it is rejected (it is normalised otherwise).
pub const UNIT_TOLERANCE: f64 = 1e-6;

impl SphereKeys {
    /// Keys from (time, direction) pairs sorted by time. Directions must have length within
    /// [`UNIT_TOLERANCE`] of 1 (and are then normalised); a time given twice with the same
    /// direction is one key, with different directions an error; times must increase.
    pub fn new(keys: impl IntoIterator<Item = (f64, Vector3<f64>)>) -> Result<Self> {
        Self::weighted(keys.into_iter().map(|(t, p)| (t, p, 1.0)))
    }

    /// Keys from (time, direction, weight) triples, as [`SphereKeys::new`]; weights are
    /// finite and ≥ 0 (`keys[i].w` otherwise), and a key given twice has the sum of its
    /// weights.
    pub fn weighted(keys: impl IntoIterator<Item = (f64, Vector3<f64>, f64)>) -> Result<Self> {
        let mut times: Vec<f64> = Vec::new();
        let mut points: Vec<Vector3<f64>> = Vec::new();
        let mut weights: Vec<f64> = Vec::new();
        for (i, (t, p, w)) in keys.into_iter().enumerate() {
            check_weight(i, w)?;
            let len = p.norm();
            if !len.is_finite() || (len - 1.0).abs() > UNIT_TOLERANCE {
                return Err(Error::invalid(
                    crate::input(format!("keys[{i}].y")),
                    format!("is not a unit vector (length {len}, allowed 1 ± {UNIT_TOLERANCE:e})"),
                ));
            }
            let p = p / len;
            if let (Some(&last), Some(prev)) = (times.last(), points.last()) {
                if t == last {
                    let angle = prev.angle(&p);
                    if angle > 1e-9 {
                        return Err(Error::invalid(
                            crate::input(format!("keys[{i}].t")),
                            format!(
                                "time {t} repeats with a different direction ({:.6}° apart)",
                                angle.to_degrees()
                            ),
                        ));
                    }
                    *weights.last_mut().expect("a key before") += w;
                    continue;
                }
            }
            times.push(t);
            points.push(p);
            weights.push(w);
        }
        check_times(&times, false)?;
        Ok(SphereKeys {
            times,
            points,
            weights,
        })
    }

    /// Key times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Key directions (unit vectors).
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// Key weights (1 unless given).
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }
}

/// Piecewise slerp: on segment i the great circle from key i to key i + 1 at constant speed
/// (covariant acceleration 0); at keys and beyond the ends as the rotations' slerp
/// ([`super::RotationPath::at`]).
fn slerp_curve(times: Vec<f64>, points: Vec<Vec<f64>>, closed: bool) -> Eval {
    Arc::new(move |t| {
        let n = points.len();
        let seg = super::segment(&times, closed, t);
        let a = &points[seg.i];
        let v = S2Geom::log(a, &points[(seg.i + 1) % n]);
        let x0 = Vector3::new(a[0], a[1], a[2]);
        let (x, dx) = great_circle(&x0, &(v / seg.length), seg.h * seg.length);
        Ok(Jet {
            x: vec![x.x, x.y, x.z],
            v: if seg.held { Vector3::zeros() } else { dx },
            a: Vector3::zeros(),
        })
    })
}

/// Interpolate direction keys with `method` ([`Method::Squad`] is for rotations only; see
/// [`super::interpolate_rotations`] for the settings).
pub fn interpolate_sphere(
    keys: &SphereKeys,
    motion: Motion,
    method: Method,
    settings: &Settings,
) -> Result<SpherePath> {
    let closed = motion == Motion::Closed;
    check_times(&keys.times, closed)?;
    settings.check()?;
    let embedded: Vec<Vec<f64>> = keys.points.iter().map(|p| vec![p.x, p.y, p.z]).collect();
    if method == Method::Squad {
        return Err(Error::invalid(
            crate::input("method"),
            "squad interpolates rotations (quaternions); for S² use eells, slerp or embed",
        ));
    }
    let times = keys.times.clone();
    let data = (times.clone(), embedded.clone(), keys.weights.clone());
    let curve = Curve::fit::<S2Geom>(data, closed, method, settings, || {
        slerp_curve(times, embedded, closed)
    })?;
    Ok(SpherePath { curve, method })
}

/// One sample of a curve on S².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereSample {
    /// Time.
    pub t: f64,
    /// The direction x.
    pub point: Vector3<f64>,
    /// Its velocity ẋ (tangent at x; |ẋ| in rad per unit t).
    pub velocity: Vector3<f64>,
    /// Angular velocity ω = x × ẋ (rad per unit t; |ω| = |ẋ|).
    pub angular_velocity: Vector3<f64>,
    /// The covariant acceleration D_t ẋ = ẍ − (x · ẍ) x (tangent at x; rad per unit t²).
    pub acceleration: Vector3<f64>,
}

/// A curve on S² as a function of time.
#[derive(Debug, Clone)]
pub struct SpherePath {
    curve: Curve,
    method: Method,
}

impl SpherePath {
    /// The direction, its velocity and covariant acceleration at time t (finite; `t`
    /// otherwise), as [`super::RotationPath::at`]: the spline methods extrapolate along the
    /// great circle of the end velocity beyond [`SpherePath::domain`]; slerp holds the end
    /// keys (ẋ = 0) and takes at a key the segment that starts there.
    pub fn at(&self, t: f64) -> Result<SphereSample> {
        let j = self.curve.at(t)?;
        let p = Vector3::new(j.x[0], j.x[1], j.x[2]);
        Ok(SphereSample {
            t,
            point: p,
            velocity: j.v,
            angular_velocity: p.cross(&j.v),
            acceleration: j.a,
        })
    }

    /// The direction at time t (see [`SpherePath::at`]).
    pub fn point(&self, t: f64) -> Result<Vector3<f64>> {
        Ok(self.at(t)?.point)
    }

    /// Samples as in [`super::RotationPath::sample`], each [`SpherePath::at`] its time (the
    /// frame does not matter on S²).
    pub fn sample(&self, lo: f64, hi: f64, n: usize, _frame: Frame) -> Result<Vec<SphereSample>> {
        self.curve
            .sample_times(lo, hi, n)?
            .into_iter()
            .map(|t| self.at(t))
            .collect()
    }
}

#[allow(private_interfaces)] // sealed, see `Fitted`
impl super::curve::sealed::Fitted for SpherePath {
    fn curve(&self) -> &Curve {
        &self.curve
    }
    fn made_by(&self) -> Method {
        self.method
    }
    fn measure(&self) -> Metrics {
        self.curve.metrics::<S2Geom>()
    }
}

impl KeyframePath for SpherePath {}
