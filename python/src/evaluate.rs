//! Values and derivatives of a fitted spline at many points, for `eells.Spline.__call__`.

use std::sync::Arc;

use eells::error::Field;
use eells::Spline;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::{guarded, indexed, rows};

/// `f(spline, x)` (k numbers) at every row of `x`, as an (m, k) array; a bad point's field
/// is named by its index in the caller's leading `shape` (`x[2, 5]`, `x[3][1]` for axis 1).
pub fn at_points<'py>(
    py: Python<'py>,
    spline: &Arc<Spline>,
    x: &PyReadonlyArray2<'py, f64>,
    shape: &[usize],
    f: impl Fn(&Spline, &[f64]) -> eells::Result<Vec<f64>> + Send,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let xs = rows(x);
    let spline = Arc::clone(spline);
    let k = spline.manifold().natural_dim();
    let m = xs.len();
    let flat = guarded(py, move || {
        let mut out = Vec::with_capacity(m * k);
        for (i, x) in xs.iter().enumerate() {
            let v = f(&spline, x).map_err(|e| {
                e.map_field(|field| match field {
                    Field::Point { axis } => {
                        let a = axis.map(|a| format!("[{a}]")).unwrap_or_default();
                        Field::Input(format!("{}{a}", indexed("x", shape, i)))
                    }
                    other => other,
                })
            })?;
            out.extend_from_slice(&v);
        }
        Ok(out)
    })?;
    let a =
        Array2::from_shape_vec((m, k), flat).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}
