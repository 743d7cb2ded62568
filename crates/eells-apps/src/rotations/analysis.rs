//! Derivatives by finite differences through the log map, and the comparison metrics.
//!
//! For a curve x(t) on N and a base point x = x(t), u(s) = log_x x(t + s) are normal
//! coordinates centred at x (three numbers: the body-frame rotation vector on SO(3), the
//! ambient tangent vector on S²). In normal coordinates the Christoffel symbols vanish at the
//! centre, so ordinary difference quotients of u give the velocity ẋ and the *covariant*
//! acceleration D_t ẋ at x:
//!
//! * central: v = (u(h) − u(−h)) / 2h, a = (u(h) + u(−h)) / h²  (u(0) = 0), both O(h²);
//! * one-sided (for the limits at a key from either side), second order:
//!   v± = ±(4 u(±δ) − u(±2δ)) / 2δ, a± = (−5 u(±δ) + 4 u(±2δ) − u(±3δ)) / δ².

use nalgebra::Vector3;

use super::Geometry;

pub(crate) type CurveFn<'a> = &'a dyn Fn(f64) -> Vec<f64>;

/// Velocity and covariant acceleration (tangent coordinates at x(t)) by central differences.
pub(crate) fn central<G: Geometry>(
    f: CurveFn,
    t: f64,
    h: f64,
) -> (Vec<f64>, Vector3<f64>, Vector3<f64>) {
    let x = f(t);
    let up = G::log(&x, &f(t + h));
    let um = G::log(&x, &f(t - h));
    let v = (up - um) / (2.0 * h);
    let a = (up + um) / (h * h);
    (x, v, a)
}

/// One-sided velocity and acceleration at t from the side `dir` (+1 after, −1 before).
pub(crate) fn one_sided<G: Geometry>(
    f: CurveFn,
    t: f64,
    d: f64,
    dir: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let x = f(t);
    let u: Vec<Vector3<f64>> = (1..=3)
        .map(|k| G::log(&x, &f(t + dir * k as f64 * d)))
        .collect();
    let v = (u[0] * 4.0 - u[1]) * dir / (2.0 * d);
    let a = (u[0] * -5.0 + u[1] * 4.0 - u[2]) / (d * d);
    (v, a)
}

/// The comparison numbers of one interpolated curve (all angles in radians, times in the
/// keys' own unit t, except the keyframe error in degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Largest jump |ω(t_i+) − ω(t_i−)| of the angular velocity at a key (rad per unit t),
    /// from second-order one-sided differences; over the interior keys of an open motion and
    /// all keys of a closed one. 0 for a C¹ motion, O(1) for piecewise slerp.
    pub max_velocity_jump: f64,
    /// Largest jump of the covariant (angular) acceleration at a key (rad per unit t²), same
    /// keys. 0 for a C² motion; meaningful only where the velocity is continuous (a piecewise
    /// slerp is geodesic on both sides of a key, so its acceleration jump is 0 while its
    /// velocity jumps).
    pub max_acceleration_jump: f64,
    /// ∫ |D_t ẋ|² dt over the keys' range (open) or the period (closed), by central second
    /// differences at `INTEGRAL_STEPS` equal steps. A velocity jump Δv at a key contributes
    /// about |Δv|²/h, so for piecewise slerp this number grows without bound with the
    /// resolution: the true integral is infinite.
    pub integral_squared_acceleration: f64,
    /// Mean angular speed over the same range (rad per unit t), for scale.
    pub mean_speed: f64,
    /// Largest angle between the curve at a key time and the key (degrees), over the keys of
    /// positive weight.
    pub max_key_error_deg: f64,
    /// Behaviour beyond the first and last key (open motions with an extension only).
    pub extrapolation: Option<Extrapolation>,
}

/// How the curve continues beyond the first and last key, over a margin of
/// `EXTRAPOLATION_MARGIN` times the keys' time span on each side, or the whole extension of
/// the domain where that is shorter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extrapolation {
    /// The margin, in units of t.
    pub margin: f64,
    /// Largest angle (degrees, over both ends) between the curve at the end of the margin and
    /// the geodesic continuation x(t_end) exp(±margin · ẋ(t_end)) of its own velocity at the
    /// end key: 0 for geodesic extrapolation.
    pub deviation_deg: f64,
    /// Smallest ratio (over both ends) of the mean angular speed across the margin to the
    /// speed at the end key: 1 = continues at the same speed, 0 = stops (holds the key).
    pub speed_ratio: f64,
}

/// Number of equal steps of the acceleration integral.
pub const INTEGRAL_STEPS: usize = 2000;
/// Longest margin beyond the end keys for [`Extrapolation`], as a fraction of the keys' span.
pub const EXTRAPOLATION_MARGIN: f64 = 0.1;

/// Everything the metrics need to know about a curve.
pub(crate) struct Subject<'a> {
    pub f: CurveFn<'a>,
    pub times: &'a [f64],
    pub keys: &'a [Vec<f64>],
    pub weights: &'a [f64],
    pub closed: bool,
    /// How far the curve is defined beyond either end key (units of t).
    pub extension: f64,
}

pub(crate) fn metrics<G: Geometry>(s: &Subject) -> Metrics {
    let n = s.times.len();
    let (t0, t1) = if s.closed {
        (0.0, 1.0)
    } else {
        (s.times[0], s.times[n - 1])
    };
    let span = t1 - t0;
    // one-sided step: small against the span and against the shortest gap between keys
    let mut gap = f64::INFINITY;
    for i in 1..n {
        gap = gap.min(s.times[i] - s.times[i - 1]);
    }
    if s.closed {
        gap = gap.min(s.times[0] + 1.0 - s.times[n - 1]);
    }
    let d = (1e-3 * span).min(0.1 * gap);
    let inner: Vec<usize> = if s.closed {
        (0..n).collect()
    } else {
        (1..n.saturating_sub(1)).collect()
    };
    let (mut vj, mut aj) = (0.0f64, 0.0f64);
    for &i in &inner {
        let (vp, ap) = one_sided::<G>(s.f, s.times[i], d, 1.0);
        let (vm, am) = one_sided::<G>(s.f, s.times[i], d, -1.0);
        vj = vj.max((vp - vm).norm());
        aj = aj.max((ap - am).norm());
    }
    let h = span / INTEGRAL_STEPS as f64;
    let (mut integral, mut speed) = (0.0, 0.0);
    for k in 0..=INTEGRAL_STEPS {
        // trapezoidal on an open range, plain sum on the period
        let w = if !s.closed && (k == 0 || k == INTEGRAL_STEPS) {
            0.5
        } else if s.closed && k == INTEGRAL_STEPS {
            0.0
        } else {
            1.0
        };
        if w == 0.0 {
            continue;
        }
        let t = t0 + k as f64 * h;
        let (_, v, a) = central::<G>(s.f, t, h);
        integral += w * h * a.norm().powi(2);
        speed += w * h * v.norm();
    }
    let key_err = s
        .times
        .iter()
        .zip(s.keys)
        .zip(s.weights)
        .filter(|(_, &w)| w > 0.0)
        .map(|((&t, y), _)| G::log(&(s.f)(t), y).norm().to_degrees())
        .fold(0.0, f64::max);
    let extrapolation = (!s.closed && s.extension > 0.0).then(|| {
        let m = (EXTRAPOLATION_MARGIN * span).min(s.extension);
        let mut dev = 0.0f64;
        let mut ratio = f64::INFINITY;
        for (t, dir) in [(t0, -1.0), (t1, 1.0)] {
            let x = (s.f)(t);
            // velocity at the key from the inside
            let (v, _) = one_sided::<G>(s.f, t, d, -dir);
            let predicted = G::exp(&x, v * (dir * m));
            let actual = (s.f)(t + dir * m);
            dev = dev.max(G::log(&actual, &predicted).norm().to_degrees());
            let moved = G::log(&x, &actual).norm() / m;
            let sv = v.norm();
            ratio = ratio.min(if sv > 1e-12 { moved / sv } else { 1.0 });
        }
        Extrapolation {
            margin: m,
            deviation_deg: dev,
            speed_ratio: ratio,
        }
    });
    Metrics {
        max_velocity_jump: vj,
        max_acceleration_jump: aj,
        integral_squared_acceleration: integral,
        mean_speed: speed / span,
        max_key_error_deg: key_err,
        extrapolation,
    }
}
