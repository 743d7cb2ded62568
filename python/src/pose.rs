//! The compiled side of `eells.PoseSpline`: poses (position, rotation) as one spline into the
//! product manifold N = R³ × SO(3) ⊂ R³ × R⁹ through the library's generic path
//! ([`Problem`] on [`Product`]`(Euclidean(3), SO3)`), with the choices of the rotation spline:
//! the keys' own time axis, the domain [t₀ − e·T, t_last + e·T] (T the keys' span, e the
//! extension, default [`DEFAULT_EXTENSION`]) or the circle t ∈ [0, 1) for a closed motion, a
//! grid chosen from the keys unless `nodes` is given, interpolation unless a smoothing or a
//! weight is given. One data term weighs both factors: d² = |Δp|² + 2θ² (SO(3)'s Frobenius
//! distance), so a λ or C smooths positions in their unit against rotations in radians.
//!
//! Values and derivatives are the library's C² evaluator ([`Spline::eval`],
//! [`Spline::derivative`]): position p, velocity ṗ, acceleration p̈, and from the rotation
//! factor R, Ṙ, R̈ the angular velocity ω_body = vee(RᵀṘ) (ω_world = R ω_body) and angular
//! acceleration ω̇_body = vee(skew(RᵀR̈)) (ω̇_world = R ω̇_body, since RᵀṘ is skew).

use std::sync::Arc;

use eells::manifold::{Euclidean, Manifold, Product, SO3};
use eells::{Grid, Problem, Spline};
use eells_apps::rotations::{canonical_quaternion, Frame, Rotation3, UnitQuaternion, MIN_NODES};
use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::keys::{self, Normalised};
use crate::rotations::{weights_or_ones, FitArgs};
use crate::{guarded, FittedSpline};

/// vee of the skew part of `m`: (m₃₂ − m₂₃, m₁₃ − m₃₁, m₂₁ − m₁₂)/2.
fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) / 2.0
}

/// A fitted pose spline.
#[pyclass(module = "eells._eells", name = "PoseFit", frozen)]
pub struct PoseFit {
    spline: Arc<Spline>,
    times: Vec<f64>,
    domain: (f64, f64),
    input_warnings: Vec<String>,
}

/// Fit pose keys: `times` (n,), `positions` (n, 3), `rotations` (n, 4) quaternions
/// (w, x, y, z) or (n, 9) row-major matrices, `weights` (n,) or None.
#[pyfunction]
#[pyo3(signature = (times, positions, rotations, weights, args))]
pub fn fit_pose(
    py: Python<'_>,
    times: PyReadonlyArray1<'_, f64>,
    positions: PyReadonlyArray2<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    weights: Option<PyReadonlyArray1<'_, f64>>,
    args: FitArgs,
) -> PyResult<PoseFit> {
    let t = times.as_array().to_vec();
    let ps = crate::rows(&positions);
    let rs = crate::rows(&rotations);
    let w = weights_or_ones(&weights, t.len());
    guarded(py, move || {
        let mut seen = Normalised::new(args.strict());
        let mut poses = Vec::with_capacity(t.len());
        for (i, (p, r)) in ps.iter().zip(&rs).enumerate() {
            let p = keys::position(i, p)?;
            let q = match r.len() {
                4 => keys::quaternion(i, r, &mut seen)?,
                _ => keys::matrix(i, r, &mut seen)?,
            };
            poses.push((p, canonical_quaternion(&q)));
        }
        let keys = keys::check(&t, poses, &w, args.closed, &keys::poses_differ)?;
        let settings = args.settings()?;
        // `extend` and `nodes` are checked by the Python wrapper with the CLI's messages
        let domain = settings.domain(&keys.times, args.closed);
        let points = settings.nodes.unwrap_or(MIN_NODES);
        let grid = if args.closed {
            Grid::circle(points)
        } else {
            Grid::interval(domain.0, domain.1, points)
        }
        .map_err(|e| e.map_field(|_| eells::error::Field::Input("nodes".into())))?;
        let manifold: Arc<dyn Manifold> = Arc::new(Product::pair(Euclidean::new(3), SO3));
        let mut problem = settings.weighting.apply(
            Problem::with_shared(grid, manifold)
                .energy(settings.energy)
                .options(settings.options),
        );
        if settings.nodes.is_none() {
            problem = problem.grid_from_data();
        }
        if let Some(d) = settings.differences {
            problem = problem.differences(d);
        }
        for ((t, (p, q)), w) in keys.times.iter().zip(&keys.values).zip(&keys.weights) {
            let mut y: Vec<f64> = p.iter().copied().collect();
            y.extend(SO3::from_rotation(&q.to_rotation_matrix()));
            problem = problem.weighted_sample([*t], y, *w);
        }
        let spline = problem.fit().map_err(|e| {
            e.map_field(|f| match f {
                eells::error::Field::Sample { index, .. } => {
                    eells::error::Field::Input(format!("times[{index}]"))
                }
                other => other,
            })
        })?;
        Ok(PoseFit {
            spline: Arc::new(spline),
            times: keys.times,
            domain,
            input_warnings: seen.warning().into_iter().collect(),
        })
    })
}

/// Position, rotation (canonical quaternion w, x, y, z), velocity, angular velocity (body),
/// acceleration, angular acceleration (body) at time t; world-frame vectors are R times the
/// body ones.
type PoseSample = ([f64; 3], [f64; 4], [f64; 3], [f64; 3], [f64; 3], [f64; 3]);

fn pose_at(spline: &Spline, t: f64, world: bool) -> eells::Result<PoseSample> {
    let y = spline.eval(&[t])?;
    let d1 = spline.derivative(&[t], &[1])?;
    let d2 = spline.derivative(&[t], &[2])?;
    let r = SO3::matrix(&y[3..12]);
    let w_body = vee(&(r.transpose() * SO3::matrix(&d1[3..12])));
    let a_body = vee(&(r.transpose() * SO3::matrix(&d2[3..12])));
    let (w, a) = if world {
        (r * w_body, r * a_body)
    } else {
        (w_body, a_body)
    };
    let rot = Rotation3::from_matrix_unchecked(r);
    let q = canonical_quaternion(&UnitQuaternion::from_rotation_matrix(&rot));
    let v3 = |v: &[f64]| [v[0], v[1], v[2]];
    Ok((
        v3(&y[..3]),
        [q.w, q.i, q.j, q.k],
        v3(&d1[..3]),
        [w.x, w.y, w.z],
        v3(&d2[..3]),
        [a.x, a.y, a.z],
    ))
}

#[pymethods]
impl PoseFit {
    /// At the times `t` (m,): positions (m, 3), rotations (m, 4) as canonical quaternions
    /// (w, x, y, z), velocities (m, 3), angular velocities (m, 3), accelerations (m, 3) and
    /// angular accelerations (m, 3), the angular ones in `frame` ("world" or "body").
    #[allow(clippy::type_complexity)]
    fn at<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        frame: String,
    ) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        let ts = t.as_array().to_vec();
        let m = ts.len();
        let spline = Arc::clone(&self.spline);
        let world = crate::rotations::frame_of(&frame).map_err(crate::to_py)? == Frame::World;
        let columns = crate::rotations::sample_columns(py, ts, |t| {
            let s = pose_at(&spline, t, world)?;
            Ok([
                s.0.to_vec(),
                s.1.to_vec(),
                s.2.to_vec(),
                s.3.to_vec(),
                s.4.to_vec(),
                s.5.to_vec(),
            ])
        })?;
        columns
            .into_iter()
            .enumerate()
            .map(|(k, c)| crate::rotations::array(py, m, if k == 1 { 4 } else { 3 }, c))
            .collect()
    }

    #[getter]
    fn times(&self) -> Vec<f64> {
        self.times.clone()
    }
    #[getter]
    fn domain(&self) -> (f64, f64) {
        self.domain
    }
    #[getter]
    fn spline(&self) -> FittedSpline {
        FittedSpline::of(&self.spline)
    }
    #[getter]
    fn warnings(&self) -> Vec<String> {
        let mut w = self.input_warnings.clone();
        w.extend(self.spline.warnings());
        w
    }
}
