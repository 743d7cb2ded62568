//! Keyframe interpolation of orientations (SO(3)) and directions (S²), Sec. 4.1 of the paper,
//! with the usual baselines side by side.
//!
//! Keys are (time, value) pairs: [`RotationKeys`] takes nalgebra [`UnitQuaternion`]s or
//! [`Rotation3`]s (q and −q name the same rotation and give bit-identical results: keys are
//! stored as rotations, quaternion signs chosen canonically), [`SphereKeys`] unit vectors.
//! A [`Motion`] is open (an interval of time) or closed (periodic over t ∈ [0, 1), the circle
//! domain [`Grid::circle`]). A [`Method`] turns keys into a curve:
//!
//! | method | what | smoothness |
//! |---|---|---|
//! | [`Method::Eells`] | the manifold-valued spline of eq. (3) on N = SO(3) ⊂ R⁹ or S² ⊂ R³ with [`Settings::energy`] (Eells: C², geodesic beyond the end keys; harmonic: piecewise geodesic) | C² |
//! | [`Method::Slerp`] | piecewise geodesic between consecutive keys (quaternion slerp); holds the end keys | C⁰ |
//! | [`Method::Squad`] | Shoemake's spherical quadrangle interpolation (rotations only); holds the end keys | C¹ for equally spaced keys, C⁰ otherwise |
//! | [`Method::Embed`] | the same spline in the flat embedding R⁹ (R³), then the closest-point projection | C² but not intrinsic |
//!
//! Curves from the grid-based methods (Eells, Embed) are the library's C² evaluator
//! ([`eells::Spline::eval_embedded`], with [`eells::Spline::derivative_embedded`] for the
//! rates; Embed's flat spline is then projected onto N, its rates by the chain rule), so an
//! interpolating curve passes through its keys to the library's
//! [`eells::INTERPOLATION_TOLERANCE`].
//!
//! **Time.** Keys use any time unit, and the curve lives on the keys' own time axis: an
//! open motion is solved on [t_first − e·T, t_last + e·T], T = t_last − t_first and
//! e = [`Settings::extend`] (default [`DEFAULT_EXTENSION`]), so that it is defined a little
//! beyond either end key (where the Eells spline continues geodesically). Nothing is rescaled:
//! a raw weight C ([`Weighting::Weight`]) means what eq. (3) says for this time axis, and the
//! scale-free [`Smoothing`] (default: interpolation) gives the same curve in seconds or in
//! milliseconds. A closed motion uses t ∈ [0, 1) directly, with period 1.
//!
//! **Grid.** [`Settings::nodes`] nodes, or (default) as many as the keys need
//! ([`eells::Problem::grid_from_data`]: at least 3 per gap between keys, refined until the
//! discretisation error is small against the keys' spread).
//!
//! **Weights.** Keys may carry weights w ≥ 0 ([`RotationKeys::weighted`]), the sample
//! weights of the data term (0 ignores a key); they matter to the spline methods only.
//!
//! **Evaluation** ([`RotationPath::at`], [`SpherePath::at`]) gives the value and its exact
//! derivatives at any time, independent of any other time asked for: the angular velocity ω
//! in radians per unit t — in the **world (spatial) frame**, Ṙ = \[ω\]×R, by default, or the
//! body frame Ṙ = R\[ω\]× ([`Frame`]) — and the angular acceleration ω̇ in radians per unit
//! t² in the same frame (ω̇_world = R ω̇_body, and |ω̇| = |D_t Ṙ|, the covariant acceleration,
//! in either frame for SO(3)'s bi-invariant metric). On S²: ẋ, ω = x × ẋ and D_t ẋ. All
//! angles here are rotation angles θ, not the √2 θ of SO(3)'s Frobenius distance (see
//! [`eells::manifold::SO3`]). Times are never clamped: beyond [`RotationPath::domain`] the
//! spline methods continue along the geodesic of the end velocity; slerp and SQUAD hold the
//! end keys (zero velocity) before the first and after the last key. The comparison
//! [`Metrics`] are finite differences of the values (see the `analysis` source), so they
//! measure every method the same way.
//!
//! ```
//! use eells_apps::rotations::{
//!     interpolate_rotations, Frame, KeyframePath, Method, Motion, RotationKeys, Settings,
//! };
//! use nalgebra::{UnitQuaternion, Vector3};
//! let keys = RotationKeys::new([
//!     (0.0, UnitQuaternion::identity()),
//!     (0.3, UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, 1.2))),
//!     (0.6, UnitQuaternion::from_scaled_axis(Vector3::new(1.0, 0.5, 1.0))),
//!     (1.0, UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 2.5, 0.0))),
//! ])?;
//! let path = interpolate_rotations(&keys, Motion::Open, Method::Eells, &Settings::default())?;
//! let m = path.metrics();
//! assert!(m.max_key_error_deg < 1e-6 && m.max_velocity_jump < 0.05 * m.mean_speed);
//! let q: UnitQuaternion<f64> = path.quaternion(0.45)?;
//! let s = path.at(1.2, Frame::World)?; // beyond the last key: geodesic, constant ω
//! assert!(s.angular_acceleration.norm() < 1e-9);
//! # let _ = q;
//! # Ok::<(), eells::Error>(())
//! ```

mod analysis;
mod curve;
mod jet;
mod so3;
mod sphere;

use std::sync::Arc;

pub use analysis::{Extrapolation, Metrics, EXTRAPOLATION_MARGIN, INTEGRAL_STEPS};
pub use nalgebra::{Rotation3, UnitQuaternion, Vector3};
pub use so3::{
    canonical_quaternion, interpolate_rotations, RotationKeys, RotationPath, RotationSample,
};
pub use sphere::{interpolate_sphere, SphereKeys, SpherePath, SphereSample, UNIT_TOLERANCE};

pub use curve::KeyframePath;
pub(crate) use curve::{Curve, Eval};

pub use crate::Weighting;
pub use eells::Smoothing;

use eells::manifold::{Euclidean, Manifold};
use eells::{Differences, Energy, Error, Grid, Problem, Result, SolverOptions, Spline};

/// Default extension e of an open motion's domain beyond the end keys, as a fraction of the
/// keys' span: on a few hundred recorded keys it reaches a few key intervals, where the
/// extrapolation beats holding the last key, without more Newton steps or a much larger grid;
/// 0.1 and 0.25 cost up to 12 and 125 times the time, and with a fixed λ many more Newton
/// steps (docs/decisions/0021-keyframe-extension.md).
pub const DEFAULT_EXTENSION: f64 = 0.02;

/// Fewest grid nodes [`Settings::nodes`] may ask for.
pub const MIN_NODES: usize = 3;

/// An open motion (over an interval of time) or a closed, periodic one (t ∈ [0, 1)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Motion {
    /// From the first key to the last (and a margin beyond, see the module docs).
    #[default]
    Open,
    /// Periodic with period 1; key times in [0, 1).
    Closed,
}

/// How keys become a curve (see the table in the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The manifold-valued spline (energy from [`Settings::energy`]).
    #[default]
    Eells,
    /// Piecewise slerp (geodesic pieces).
    Slerp,
    /// Shoemake's SQUAD (rotations only).
    Squad,
    /// Spline in the flat embedding, then projected.
    Embed,
}

impl Method {
    /// All methods, in table order.
    pub const ALL: [Method; 4] = [Method::Eells, Method::Slerp, Method::Squad, Method::Embed];

    /// Lower-case name (`eells`, `slerp`, `squad`, `embed`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Eells => "eells",
            Method::Slerp => "slerp",
            Method::Squad => "squad",
            Method::Embed => "embed",
        }
    }
}

/// Which frame angular velocities are expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Frame {
    /// Spatial / world frame: Ṙ = \[ω\]× R (for S² curves: ω = x × ẋ).
    #[default]
    World,
    /// Body frame: Ṙ = R \[ω\]× (ω_world = R ω_body). For S² curves the same as world.
    Body,
}

/// Settings of the grid-based methods ([`Method::Eells`], [`Method::Embed`]); the extension
/// applies to every method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Energy of the spline (Eells: smooth; harmonic: piecewise geodesic).
    pub energy: Energy,
    /// How closely the curve follows the keys (default: through every key).
    pub weighting: Weighting,
    /// Grid nodes (over the extended domain of an open motion, over the period of a closed
    /// one), at least [`MIN_NODES`]; `None` (default): chosen from the keys.
    pub nodes: Option<usize>,
    /// The extension e of an open motion's domain on either side, as a fraction of the keys'
    /// span (finite, ≥ 0; default [`DEFAULT_EXTENSION`]; ignored by closed motions).
    pub extend: f64,
    /// Stencils of the spline on S² or SO(3) (`None`, the default: the library's,
    /// [`eells::Differences::for_manifold`], log-map); [`Method::Embed`] fits in R^p, where
    /// both are the same.
    pub differences: Option<Differences>,
    /// Solver settings.
    pub options: SolverOptions,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            energy: Energy::Eells,
            weighting: Weighting::Smoothing(Smoothing::Interpolate),
            nodes: None,
            extend: DEFAULT_EXTENSION,
            differences: None,
            options: SolverOptions::default(),
        }
    }
}

impl Settings {
    /// Check the node count and the extension.
    pub(crate) fn check(&self) -> Result<()> {
        if let Some(n) = self.nodes {
            if n < MIN_NODES {
                return Err(Error::invalid(
                    crate::input("settings.nodes"),
                    format!("must be at least {MIN_NODES}, got {n}"),
                ));
            }
        }
        if !(self.extend.is_finite() && self.extend >= 0.0) {
            return Err(Error::invalid(
                crate::input("settings.extend"),
                format!(
                    "must be a finite number ≥ 0, got {}",
                    eells::spec::show(self.extend)
                ),
            ));
        }
        Ok(())
    }

    /// The domain of a motion with key times `times`: the keys' range extended by e·T on
    /// either side (open), [0, 1) (closed).
    pub fn domain(&self, times: &[f64], closed: bool) -> (f64, f64) {
        if closed {
            return (0.0, 1.0);
        }
        let (a, b) = (times[0], times[times.len() - 1]);
        let m = self.extend * (b - a);
        (a - m, b + m)
    }
}

/// The manifold-specific operations the shared code needs (tangent coordinates are three
/// numbers: the body rotation vector on SO(3), the ambient tangent vector on S²).
pub(crate) trait Geometry {
    /// Embedding dimension.
    const P: usize;
    /// log_a(b) in tangent coordinates at a.
    fn log(a: &[f64], b: &[f64]) -> Vector3<f64>;
    /// exp_a(v).
    fn exp(a: &[f64], v: Vector3<f64>) -> Vec<f64>;
    /// Closest point of N.
    fn project(z: &[f64]) -> Vec<f64>;
    /// The manifold for the solver.
    fn manifold() -> Arc<dyn Manifold>;
    /// The jet of the projected curve π(z(t)) from the embedded z, ż, z̈ (z on or near N).
    fn rates(z: &[f64], dz: &[f64], ddz: &[f64]) -> Jet;
}

/// A point of a curve with its velocity and covariant acceleration D_t ẋ in tangent
/// coordinates at the point (SO(3): the body angular velocity ω and its rate ω̇; S²: ẋ and
/// D_t ẋ in R³).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Jet {
    pub x: Vec<f64>,
    pub v: Vector3<f64>,
    pub a: Vector3<f64>,
}

/// Check key times: finite, at least two keys, strictly increasing (repeats of the same value
/// are dropped by the callers before this), and in [0, 1) for a closed motion.
pub(crate) fn check_times(times: &[f64], closed: bool) -> Result<()> {
    if times.len() < 2 {
        return Err(Error::invalid(
            crate::input("keys"),
            format!("need at least two keys, got {}", times.len()),
        ));
    }
    for (i, &t) in times.iter().enumerate() {
        if !t.is_finite() {
            return Err(Error::invalid(
                crate::input(format!("keys[{i}].t")),
                "is not a finite number",
            ));
        }
        if i > 0 && t <= times[i - 1] {
            return Err(Error::invalid(
                crate::input(format!("keys[{i}].t")),
                format!("times must increase ({t} after {})", times[i - 1]),
            ));
        }
        if closed && !(0.0..1.0).contains(&t) {
            return Err(Error::invalid(
                crate::input(format!("keys[{i}].t")),
                format!("a closed motion needs times in [0, 1), got {t}"),
            ));
        }
    }
    Ok(())
}

/// Check key weights: finite and ≥ 0.
pub(crate) fn check_weight(i: usize, w: f64) -> Result<()> {
    if w.is_finite() && w >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            crate::input(format!("keys[{i}].w")),
            format!("must be a finite number ≥ 0, got {}", eells::spec::show(w)),
        ))
    }
}

/// Fit the spline (on N, or on the flat embedding for `flat`) on the motion's own time axis
/// and return its C² evaluator ([`Spline::eval_embedded`] and its derivatives) and the spline.
pub(crate) fn fit_grid<G: Geometry>(
    keys: (&[f64], &[Vec<f64>], &[f64]),
    closed: bool,
    flat: bool,
    settings: &Settings,
) -> Result<(Eval, Spline)> {
    let (times, values, weights) = keys;
    let (lo, hi) = settings.domain(times, closed);
    let points = settings.nodes.unwrap_or(MIN_NODES);
    let grid = if closed {
        Grid::circle(points)
    } else {
        Grid::interval(lo, hi, points)
    }
    .map_err(|e| e.map_field(|_| crate::input("settings.nodes")))?;
    let manifold: Arc<dyn Manifold> = if flat {
        Arc::new(Euclidean::new(G::P))
    } else {
        G::manifold()
    };
    let mut problem = Problem::with_shared(grid, manifold)
        .energy(settings.energy)
        .options(settings.options);
    if let (Some(d), false) = (settings.differences, flat) {
        problem = problem.differences(d);
    }
    let mut problem = settings.weighting.apply(problem);
    if settings.nodes.is_none() {
        problem = problem.grid_from_data();
    }
    for ((t, y), w) in times.iter().zip(values).zip(weights) {
        problem = problem.weighted_sample([*t], y, *w);
    }
    // the data are the keys: `data[3].w` is `keys[3].w`
    let spline = problem.fit().map_err(|e| {
        e.map_field(|f| match f {
            eells::error::Field::Sample { .. } => {
                crate::input(f.to_string().replacen("data", "keys", 1))
            }
            other => other,
        })
    })?;
    // the library's C² evaluator and its analytic derivatives; beyond an interval's ends its
    // geodesic continuation, periodic on the circle
    let curve = spline.clone();
    let f: Eval = Arc::new(move |t: f64| {
        let z = curve.eval_embedded(&[t])?;
        let dz = curve.derivative_embedded(&[t], &[1])?;
        let ddz = curve.derivative_embedded(&[t], &[2])?;
        Ok(G::rates(&z, &dz, &ddz))
    });
    Ok((f, spline))
}

/// Where a time falls among the keys (see [`segment`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segment {
    /// The segment [t_i, t_{i+1}] (closed: i + 1 taken mod n).
    pub i: usize,
    /// The fraction h ∈ [0, 1] of the way through it.
    pub h: f64,
    /// Its length t_{i+1} − t_i (closed, last segment: t_0 + 1 − t_{n−1}).
    pub length: f64,
    /// The time is before the first or after the last key of an open motion (h clamped).
    pub held: bool,
}

/// The segment containing t: the one that starts at or before t (so a key time belongs to the
/// segment it starts; the last key of an open motion to the last segment). Open: t outside
/// the keys' range is held at the end key (`held`). Closed: periodic, the last segment wraps
/// from t_{n−1} to t_0 + 1.
pub(crate) fn segment(times: &[f64], closed: bool, t: f64) -> Segment {
    let n = times.len();
    if closed {
        let mut t = t.rem_euclid(1.0);
        if t < times[0] {
            t += 1.0;
        }
        let i = times.partition_point(|&x| x <= t).saturating_sub(1);
        let end = if i + 1 < n {
            times[i + 1]
        } else {
            times[0] + 1.0
        };
        let length = end - times[i];
        Segment {
            i,
            h: ((t - times[i]) / length).clamp(0.0, 1.0),
            length,
            held: false,
        }
    } else {
        let held = t < times[0] || t > times[n - 1];
        let t = t.clamp(times[0], times[n - 1]);
        let i = times
            .partition_point(|&x| x <= t)
            .saturating_sub(1)
            .min(n - 2);
        let length = times[i + 1] - times[i];
        Segment {
            i,
            h: ((t - times[i]) / length).clamp(0.0, 1.0),
            length,
            held,
        }
    }
}
