//! The compiled side of `eells.RotationSpline` and `eells.SphereSpline`: the keys checked as
//! the CLI checks them ([`crate::keys`]), then exactly the CLI's path,
//! `eells_apps::rotations::{interpolate_rotations, interpolate_sphere}` with the same
//! [`Settings`] (defaults included: interpolation, a grid chosen from the keys, the domain
//! extended by [`DEFAULT_EXTENSION`] of the keys' span), so that a Python spline and
//! `eells rotations` / `eells sphere-curve` on the same keys give the same numbers.
//! Values and derivatives come from the paths' analytic `at(t, …)`.

use eells::{Energy, Error, SolverOptions};
use eells_apps::rotations::{
    canonical_quaternion, interpolate_rotations, interpolate_sphere, Frame, KeyframePath, Method,
    Motion, RotationKeys, RotationPath, Settings, SphereKeys, SpherePath, DEFAULT_EXTENSION,
};
use eells_apps::Weighting;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::keys::{self, Normalised};
use crate::{energy_of, guarded, options_of, unknown_value, FittedSpline, SmoothingArg};

/// The keyword arguments the keyframe classes share, as Python passes them (a dict with
/// these keys, checked for type by `eells.transform`).
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct FitArgs {
    smoothing: Option<SmoothingArg>,
    weight: Option<f64>,
    nodes: Option<usize>,
    extend: Option<f64>,
    pub closed: bool,
    energy: String,
    method: String,
    max_iterations: usize,
    tolerance: f64,
    strict: bool,
    differences: Option<String>,
}

impl FitArgs {
    /// The CLI's settings: `--smoothing` (default interpolate) or `--weight`, `--nodes`,
    /// `--extend` (default [`DEFAULT_EXTENSION`]), `--energy`, `--differences` (default the
    /// library's for the manifold), the stops.
    pub fn settings(&self) -> eells::Result<Settings> {
        let weighting = match (&self.weight, &self.smoothing) {
            (Some(_), Some(_)) => {
                return Err(Error::invalid(
                    eells::error::Field::Smoothing,
                    "give either a weight C or a smoothing, not both",
                ))
            }
            (Some(c), None) => {
                if !(c.is_finite() && *c > 0.0) {
                    return Err(Error::invalid(
                        eells::error::Field::Weight,
                        format!(
                            "must be a positive finite number, got {}",
                            eells::spec::show(*c)
                        ),
                    ));
                }
                Weighting::Weight(*c)
            }
            (None, Some(s)) => Weighting::Smoothing(s.clone().parse()?),
            (None, None) => Weighting::Smoothing(eells::Smoothing::Interpolate),
        };
        let energy: Energy = energy_of(&self.energy)?;
        // the CLI's default options (SolverOptions::default()) with the two stops given
        let options: SolverOptions = options_of(self.max_iterations, self.tolerance, "auto")?;
        Ok(Settings {
            energy,
            weighting,
            nodes: self.nodes,
            extend: self.extend.unwrap_or(DEFAULT_EXTENSION),
            differences: self
                .differences
                .as_deref()
                .map(crate::differences_of)
                .transpose()?,
            options,
        })
    }

    pub fn motion(&self) -> Motion {
        if self.closed {
            Motion::Closed
        } else {
            Motion::Open
        }
    }

    fn method(&self, rotations: bool) -> eells::Result<Method> {
        let known: &[&str] = if rotations {
            &["eells", "slerp", "squad", "embed"]
        } else {
            &["eells", "slerp", "embed"]
        };
        Method::ALL
            .into_iter()
            .find(|m| m.name() == self.method && known.contains(&m.name()))
            .ok_or_else(|| unknown_value("method", &self.method, known))
    }

    pub fn strict(&self) -> bool {
        self.strict
    }
}

/// The weights of `n` keys (1 each unless given).
pub fn weights_or_ones(w: &Option<PyReadonlyArray1<'_, f64>>, n: usize) -> Vec<f64> {
    match w {
        Some(w) => w.as_array().to_vec(),
        None => vec![1.0; n],
    }
}

/// A (rows, cols) array of row-major values.
pub fn array<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    flat: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols), flat)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

pub(crate) fn frame_of(name: &str) -> eells::Result<Frame> {
    match name {
        "world" => Ok(Frame::World),
        "body" => Ok(Frame::Body),
        other => Err(unknown_value("frame", other, &["world", "body"])),
    }
}

/// A fitted rotation path (the CLI's `eells rotations`).
#[pyclass(module = "eells._eells", name = "RotationFit", frozen)]
pub struct RotationFit {
    path: RotationPath,
    times: Vec<f64>,
    input_warnings: Vec<String>,
}

/// Fit rotation keys. `times` is (n,), `rotations` (n, 4) quaternions (w, x, y, z) or (n, 9)
/// row-major matrices, `weights` (n,) or None.
#[pyfunction]
#[pyo3(signature = (times, rotations, weights, args))]
pub fn fit_rotations(
    py: Python<'_>,
    times: PyReadonlyArray1<'_, f64>,
    rotations: PyReadonlyArray2<'_, f64>,
    weights: Option<PyReadonlyArray1<'_, f64>>,
    args: FitArgs,
) -> PyResult<RotationFit> {
    let t = times.as_array().to_vec();
    let rows: Vec<Vec<f64>> = crate::rows(&rotations);
    let w = weights_or_ones(&weights, t.len());
    guarded(py, move || {
        let mut seen = Normalised::new(args.strict());
        let quats = rows
            .iter()
            .enumerate()
            .map(|(i, r)| match r.len() {
                4 => keys::quaternion(i, r, &mut seen),
                _ => keys::matrix(i, r, &mut seen),
            })
            .collect::<eells::Result<Vec<_>>>()?;
        let keys = keys::check(&t, quats, &w, args.closed, &keys::rotations_differ)?;
        let settings = args.settings()?;
        let method = args.method(true)?;
        let rk = RotationKeys::weighted(
            keys.times
                .iter()
                .zip(&keys.values)
                .zip(&keys.weights)
                .map(|((t, q), w)| (*t, *q, *w)),
        )?;
        let path = interpolate_rotations(&rk, args.motion(), method, &settings)?;
        Ok(RotationFit {
            path,
            times: keys.times,
            input_warnings: seen.warning().into_iter().collect(),
        })
    })
}

/// Evaluate `sample` at every time of `ts` without the GIL, appending its `N` pieces to `N`
/// flat columns (row-major, one row per time); a failing time is named `t[i]`.
pub fn sample_columns<const N: usize>(
    py: Python<'_>,
    ts: Vec<f64>,
    sample: impl Fn(f64) -> eells::Result<[Vec<f64>; N]> + Send,
) -> PyResult<[Vec<f64>; N]> {
    guarded(py, move || {
        let mut cols: [Vec<f64>; N] = std::array::from_fn(|_| Vec::new());
        for (i, &t) in ts.iter().enumerate() {
            let pieces = sample(t)
                .map_err(|e| e.map_field(|_| eells::error::Field::Input(format!("t[{i}]"))))?;
            for (c, piece) in cols.iter_mut().zip(pieces) {
                c.extend(piece);
            }
        }
        Ok(cols)
    })
}

/// The `#[pymethods]` of a keyframe fit class whose `path` is a [`KeyframePath`] and which
/// keeps the merged key `times` and its `input_warnings`: the class's own methods, then the
/// getters all of them share.
macro_rules! keyframe_fit_methods {
    ($class:ty { $($own:tt)* }) => {
        #[pymethods]
        impl $class {
            $($own)*

            /// Key times after merging repeats (n,).
            #[getter]
            fn times(&self) -> Vec<f64> {
                self.times.clone()
            }
            /// Where the path is defined: (lo, hi).
            #[getter]
            fn domain(&self) -> (f64, f64) {
                self.path.domain()
            }
            /// The fitted spline with its reports (spline methods only).
            #[getter]
            fn spline(&self) -> Option<FittedSpline> {
                self.path.spline().map(FittedSpline::of)
            }
            /// The input's warning (keys normalised), then the spline's.
            #[getter]
            fn warnings(&self) -> Vec<String> {
                let mut w = self.input_warnings.clone();
                w.extend(self.path.warnings());
                w
            }
        }
    };
}

keyframe_fit_methods!(RotationFit {
    /// Rotations (m, 4) as canonical quaternions (w, x, y, z; w ≥ 0), angular velocity (m, 3)
    /// and angular acceleration (m, 3) in `frame` ("world" or "body") at the times `t` (m,).
    #[allow(clippy::type_complexity)]
    fn at<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
        frame: String,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let ts = t.as_array().to_vec();
        let m = ts.len();
        let path = &self.path;
        let frame = frame_of(&frame).map_err(crate::to_py)?;
        let [q, w, a] = sample_columns(py, ts, |t| {
            let s = path.at(t, frame)?;
            let c = canonical_quaternion(&s.rotation);
            Ok([
                vec![c.w, c.i, c.j, c.k],
                s.angular_velocity.iter().copied().collect(),
                s.angular_acceleration.iter().copied().collect(),
            ])
        })?;
        Ok((
            array(py, m, 4, q)?,
            array(py, m, 3, w)?,
            array(py, m, 3, a)?,
        ))
    }
});

/// A fitted curve on S² (the CLI's `eells sphere-curve`).
#[pyclass(module = "eells._eells", name = "SphereFit", frozen)]
pub struct SphereFit {
    path: SpherePath,
    times: Vec<f64>,
    input_warnings: Vec<String>,
}

/// Fit direction keys: `times` (n,), `points` (n, 3) unit vectors, `weights` (n,) or None.
#[pyfunction]
#[pyo3(signature = (times, points, weights, args))]
pub fn fit_sphere(
    py: Python<'_>,
    times: PyReadonlyArray1<'_, f64>,
    points: PyReadonlyArray2<'_, f64>,
    weights: Option<PyReadonlyArray1<'_, f64>>,
    args: FitArgs,
) -> PyResult<SphereFit> {
    let t = times.as_array().to_vec();
    let rows: Vec<Vec<f64>> = crate::rows(&points);
    let w = weights_or_ones(&weights, t.len());
    guarded(py, move || {
        let mut seen = Normalised::new(args.strict());
        let points = rows
            .iter()
            .enumerate()
            .map(|(i, p)| keys::unit_vector("points", i, p, &mut seen))
            .collect::<eells::Result<Vec<_>>>()?;
        let keys = keys::check(&t, points, &w, args.closed, &keys::directions_differ)?;
        let settings = args.settings()?;
        let method = args.method(false)?;
        let sk = SphereKeys::weighted(
            keys.times
                .iter()
                .zip(&keys.values)
                .zip(&keys.weights)
                .map(|((t, p), w)| (*t, *p, *w)),
        )?;
        let path = interpolate_sphere(&sk, args.motion(), method, &settings)?;
        Ok(SphereFit {
            path,
            times: keys.times,
            input_warnings: seen.warning().into_iter().collect(),
        })
    })
}

keyframe_fit_methods!(SphereFit {
    /// Points (m, 3), velocities ẋ (m, 3) and covariant accelerations D_t ẋ (m, 3) at the
    /// times `t` (m,).
    #[allow(clippy::type_complexity)]
    fn at<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let ts = t.as_array().to_vec();
        let m = ts.len();
        let path = &self.path;
        let [x, v, a] = sample_columns(py, ts, |t| {
            let s = path.at(t)?;
            Ok([
                s.point.iter().copied().collect(),
                s.velocity.iter().copied().collect(),
                s.acceleration.iter().copied().collect(),
            ])
        })?;
        Ok((
            array(py, m, 3, x)?,
            array(py, m, 3, v)?,
            array(py, m, 3, a)?,
        ))
    }
});
