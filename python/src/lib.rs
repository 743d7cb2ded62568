//! `eells._eells`: the compiled core of the Python package `eells`.
//!
//! This module is deliberately thin. The pure-Python package (`python/eells/`) checks the
//! *types* of the arguments, turns them into contiguous float64 arrays and reshapes results;
//! everything else — the grid, the manifolds, the data checks, the solver — is the Rust
//! library `eells`, called exactly as the CLI calls it, so every `ValueError` carries the
//! library's (and the CLI's) `field: message` text.
//!
//! Every entry point runs with the GIL released ([`Python::detach`]) and inside
//! [`std::panic::catch_unwind`], so that a bug in the library surfaces as a `RuntimeError`
//! rather than as pyo3's `PanicException` (a `BaseException` that `except Exception` misses).

mod evaluate;
mod keys;
mod pose;
mod rotations;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use eells::error::Field;
use eells::spec::{DomainKind, DomainSpec, ManifoldKind, ManifoldSpec, MetricSpec, SurfaceModel};
use eells::{
    Differences, Energy, Error, Grid, Init, InputTolerance, Problem, Sample, Smoothing,
    SolverOptions, Spline,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The library's error as a Python exception: invalid input → `ValueError`, everything else
/// → `RuntimeError`; the text is the library's `Display`, exactly what the CLI prints.
fn to_py(e: Error) -> PyErr {
    match e {
        Error::Invalid { .. } | Error::TooLarge { .. } => PyValueError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// Run `f` without the GIL, turning a panic into a `RuntimeError`.
fn guarded<T: Send>(py: Python<'_>, f: impl FnOnce() -> eells::Result<T> + Send) -> PyResult<T> {
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match outcome {
        Ok(result) => result.map_err(to_py),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in eells (please report): {what}"
            )))
        }
    }
}

/// The grid of a domain spec (`kind`, per-axis `lo`, `hi`, `points`): the library's spec,
/// so the checks and messages are the CLI's (`domain.points[1]: …`).
fn grid(kind: &str, lo: &[f64], hi: &[f64], points: &[usize]) -> eells::Result<Grid> {
    DomainKind::parse(kind)
        .and_then(|kind| DomainSpec::from_axes(kind, lo, hi, points))
        .and_then(|spec| spec.build())
}

/// The library's manifold spec of the package's nested tuples: `(kind, dim)` (`dim` ignored
/// by circle and so3), `("product", (factor, …))`, `("mesh", path, model)` or
/// `("triangles", vertices (n, 3), faces (m, 3) as uint32, model)`. The library checks and builds
/// it, so the checks and messages are the CLI's (`manifold.factors[1].dim: …`).
fn manifold_spec(spec: &Bound<'_, PyAny>) -> PyResult<ManifoldSpec> {
    let tuple = spec.cast::<PyTuple>()?;
    let kind: String = tuple.get_item(0)?.extract()?;
    let payload = tuple.get_item(1)?;
    Ok(match kind.as_str() {
        "product" => ManifoldSpec::Product(
            payload
                .try_iter()?
                .map(|f| manifold_spec(&f?))
                .collect::<PyResult<Vec<_>>>()?,
        ),
        "mesh" => ManifoldSpec::Mesh {
            path: payload.extract::<String>()?.into(),
            model: surface_model(&tuple.get_item(2)?)?,
        },
        "triangles" => {
            let vertices: PyReadonlyArray2<'_, f64> = payload.extract()?;
            let faces: PyReadonlyArray2<'_, u32> = tuple.get_item(2)?.extract()?;
            ManifoldSpec::Triangles {
                vertices: triples(vertices.as_array()),
                triangles: triples(faces.as_array()),
                model: surface_model(&tuple.get_item(3)?)?,
            }
        }
        other => {
            let kind = ManifoldKind::parse(other).map_err(to_py)?;
            ManifoldSpec::with_dim(kind, payload.extract()?).map_err(to_py)?
        }
    })
}

/// A mesh's surface model by name (`"smooth"` or `"flat"`; the package checks the name).
fn surface_model(name: &Bound<'_, PyAny>) -> PyResult<SurfaceModel> {
    let name: String = name.extract()?;
    SurfaceModel::parse(&name)
        .ok_or_else(|| to_py(unknown_value("manifold.model", &name, &SurfaceModel::NAMES)))
}

/// The rows of an (n, 3) array (the package checks the shape).
fn triples<T: Copy>(a: numpy::ndarray::ArrayView2<'_, T>) -> Vec<[T; 3]> {
    a.outer_iter().map(|r| [r[0], r[1], r[2]]).collect()
}

/// The library's metric spec of the package's tuples: `("values", Ω (nodes,))` in the
/// library's node order, or `("edges", width, height, (channel, …), edge_gain, edge_blur)`
/// with each channel row-major (width·height,).
fn metric_spec(spec: &Bound<'_, PyAny>) -> PyResult<MetricSpec> {
    let tuple = spec.cast::<PyTuple>()?;
    let kind: String = tuple.get_item(0)?.extract()?;
    if kind == "values" {
        let values: PyReadonlyArray1<'_, f64> = tuple.get_item(1)?.extract()?;
        return Ok(MetricSpec::Values(values.as_array().to_vec()));
    }
    let channels = tuple
        .get_item(3)?
        .try_iter()?
        .map(|c| -> PyResult<Vec<f64>> {
            let channel: PyReadonlyArray1<'_, f64> = c?.extract()?;
            Ok(channel.as_array().to_vec())
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(MetricSpec::Edges {
        width: tuple.get_item(1)?.extract()?,
        height: tuple.get_item(2)?.extract()?,
        channels,
        edge_gain: tuple.get_item(4)?.extract()?,
        edge_blur: tuple.get_item(5)?.extract()?,
    })
}

fn unknown_value(path: &str, value: &str, known: &[&str]) -> Error {
    Error::invalid(
        Field::Input(path.into()),
        format!(
            "unknown value {value:?} (expected one of: {})",
            known.join(", ")
        ),
    )
}

/// Rows of a 2-D array as vectors.
fn rows(a: &PyReadonlyArray2<'_, f64>) -> Vec<Vec<f64>> {
    a.as_array().outer_iter().map(|r| r.to_vec()).collect()
}

/// `x[i, j]` for flat index `k` of an array with leading shape `shape` (`x` if scalar).
fn indexed(name: &str, shape: &[usize], mut k: usize) -> String {
    if shape.is_empty() {
        return name.to_string();
    }
    let mut idx = vec![0; shape.len()];
    for a in (0..shape.len()).rev() {
        idx[a] = k % shape[a].max(1);
        k /= shape[a].max(1);
    }
    let parts: Vec<String> = idx.iter().map(|i| i.to_string()).collect();
    format!("{name}[{}]", parts.join(", "))
}

/// Check a domain spec (used by the Python constructors, so that errors appear early).
#[pyfunction]
fn check_domain(
    py: Python<'_>,
    kind: String,
    lo: Vec<f64>,
    hi: Vec<f64>,
    points: Vec<usize>,
) -> PyResult<()> {
    guarded(py, move || grid(&kind, &lo, &hi, &points).map(|_| ()))
}

/// Check a manifold spec (the nested tuples of [`manifold_spec`]) and return
/// (natural_dim, name).
#[pyfunction]
fn check_manifold(py: Python<'_>, spec: Bound<'_, PyAny>) -> PyResult<(usize, String)> {
    let spec = manifold_spec(&spec)?;
    guarded(py, move || {
        let m = spec.build()?;
        Ok((m.natural_dim(), m.name()))
    })
}

/// A fitted spline (the library's [`Spline`]).
#[pyclass(module = "eells._eells", name = "FittedSpline", frozen)]
struct FittedSpline {
    spline: Arc<Spline>,
}

impl FittedSpline {
    /// A Python handle on a copy of `spline` (its reports and values).
    fn of(spline: &Spline) -> Self {
        FittedSpline {
            spline: Arc::new(spline.clone()),
        }
    }
}

/// How closely to follow the data, as Python gives it: the library's spelling
/// (`"interpolate"`, `"auto"`, `"1e-3"`) or a number λ.
#[derive(FromPyObject, Clone)]
enum SmoothingArg {
    Text(String),
    Lambda(f64),
}

impl SmoothingArg {
    /// The library's smoothing, checked by the library (so the message is the CLI's).
    fn parse(self) -> eells::Result<Smoothing> {
        match self {
            SmoothingArg::Text(text) => text.parse(),
            SmoothingArg::Lambda(l) => {
                let s = Smoothing::Lambda(l);
                s.validate()?;
                Ok(s)
            }
        }
    }
}

/// Fit a spline. `x` is (n, d), `y` is (n, k) in natural coordinates, `w` (n,) the sample
/// weights (1 if `None`). `smoothing` and `weight` are passed to the library as given
/// (neither: its default, GCV); `grid_from_data` asks the library to choose the node counts
/// (the domain's own counts are then ignored).
#[pyfunction]
#[pyo3(signature = (
    domain, manifold, x, y, w, smoothing, weight, grid_from_data,
    energy, max_iterations, tolerance, init, differences, metric = None, strict = false
))]
// one parameter per keyword of `eells.Spline`, which calls this private function
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    domain: (String, Vec<f64>, Vec<f64>, Vec<usize>),
    manifold: Bound<'_, PyAny>,
    x: PyReadonlyArray2<'_, f64>,
    y: PyReadonlyArray2<'_, f64>,
    w: Option<PyReadonlyArray1<'_, f64>>,
    smoothing: Option<SmoothingArg>,
    weight: Option<f64>,
    grid_from_data: bool,
    energy: String,
    max_iterations: usize,
    tolerance: f64,
    init: String,
    differences: Option<String>,
    metric: Option<Bound<'_, PyAny>>,
    strict: bool,
) -> PyResult<FittedSpline> {
    let manifold = manifold_spec(&manifold)?;
    let metric = metric.map(|m| metric_spec(&m)).transpose()?;
    let xs = rows(&x);
    let ys = rows(&y);
    let ws: Vec<f64> = match &w {
        Some(w) => w.as_array().to_vec(),
        None => vec![1.0; xs.len()],
    };
    if ws.len() != xs.len() || ys.len() != xs.len() {
        // the wrapper checks the shapes with its own messages; this only guards the zip
        return Err(PyValueError::new_err(format!(
            "x, y, w: expected as many values each, got {}, {}, {}",
            xs.len(),
            ys.len(),
            ws.len()
        )));
    }
    let spline = guarded(py, move || {
        let (kind, lo, hi, points) = domain;
        let grid = grid(&kind, &lo, &hi, &points)?;
        let man = manifold.build()?;
        Problem::with_shared(grid.clone(), man.clone()).check_memory()?;
        let mut problem = Problem::with_shared(grid, man).energy(energy_of(&energy)?);
        if let Some(d) = &differences {
            problem = problem.differences(differences_of(d)?);
        }
        let mut problem = problem
            .options(options_of(max_iterations, tolerance, &init)?)
            .input_tolerance(InputTolerance::strict(strict));
        if let Some(s) = smoothing {
            problem = problem.smoothing(s.parse()?);
        }
        if let Some(c) = weight {
            problem = problem.weight(c);
        }
        if grid_from_data {
            problem = problem.grid_from_data();
        }
        if let Some(m) = metric {
            problem = m.apply(problem)?;
        }
        let samples = xs
            .into_iter()
            .zip(ys)
            .zip(ws)
            .map(|((x, y), w)| Sample { x, y, w });
        problem.samples(samples).fit()
    })?;
    Ok(FittedSpline {
        spline: Arc::new(spline),
    })
}

fn energy_of(name: &str) -> eells::Result<Energy> {
    match name {
        "eells" => Ok(Energy::Eells),
        "harmonic" => Ok(Energy::Harmonic),
        other => Err(unknown_value("energy", other, &["eells", "harmonic"])),
    }
}

/// The library's differences named `name` (`"embedded"`, `"log-map"`), with the CLI's message.
pub(crate) fn differences_of(name: &str) -> eells::Result<Differences> {
    match name {
        "embedded" => Ok(Differences::Embedded),
        "log-map" => Ok(Differences::LogMap),
        other => Err(unknown_value(
            "differences",
            other,
            &["embedded", "log-map"],
        )),
    }
}

/// The solver options of the Python keywords, with the CLI's messages under their names.
fn options_of(max_iterations: usize, tolerance: f64, init: &str) -> eells::Result<SolverOptions> {
    // the CLI's check_tolerance message, under the Python argument's name
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(Error::invalid(
            Field::Tolerance,
            format!("must be a positive finite number, got {tolerance}"),
        ));
    }
    let init = match init {
        "auto" => Init::Auto,
        "free" => Init::FreeSolution,
        "homotopy" => Init::gradual(),
        other => return Err(unknown_value("init", other, &["auto", "free", "homotopy"])),
    };
    Ok(SolverOptions {
        max_iterations,
        tolerance,
        init,
        ..SolverOptions::default()
    })
}

#[pymethods]
impl FittedSpline {
    /// Values at the points `x` ((m, d)), in natural coordinates ((m, k)): the library's C²
    /// evaluator [`Spline::eval`]. `shape` is the caller's leading shape, used only to name a
    /// bad point (`x[2, 5]`).
    fn eval<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        shape: Vec<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        evaluate::at_points(py, &self.spline, &x, &shape, |s, x| s.eval(x))
    }

    /// The partial derivative ∂^ν (`nu`: one order per domain axis, |ν| = 1 or 2) at the
    /// points `x` ((m, d)), in natural coordinates ((m, k)): [`Spline::derivative`].
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        nu: Vec<usize>,
        shape: Vec<usize>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        evaluate::at_points(py, &self.spline, &x, &shape, move |s, x| {
            s.derivative(x, &nu)
        })
    }

    /// Grid values in natural coordinates, (nodes, k), first grid axis fastest.
    fn grid_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let spline = Arc::clone(&self.spline);
        let k = spline.manifold().natural_dim();
        let flat = guarded(py, move || {
            Ok(spline
                .grid_values_natural()
                .into_iter()
                .flatten()
                .collect::<Vec<f64>>())
        })?;
        let n = flat.len() / k.max(1);
        let a = Array2::from_shape_vec((n, k), flat)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    }

    /// Node counts per grid axis.
    #[getter]
    fn shape(&self) -> Vec<usize> {
        self.spline.grid().shape()
    }
    #[getter]
    fn energy(&self) -> f64 {
        self.spline.report().energy
    }
    #[getter]
    fn misfit(&self) -> f64 {
        self.spline.report().misfit
    }
    #[getter]
    fn objective(&self) -> f64 {
        self.spline.report().objective
    }
    #[getter]
    fn iterations(&self) -> usize {
        self.spline.report().iterations
    }
    #[getter]
    fn free_iterations(&self) -> usize {
        self.spline.report().free_iterations
    }
    #[getter]
    fn converged(&self) -> bool {
        self.spline.report().converged()
    }
    #[getter]
    fn stop(&self) -> &'static str {
        self.spline.report().stop.as_str()
    }
    #[getter]
    fn gradient_norm(&self) -> f64 {
        self.spline.report().gradient_norm
    }
    /// The library's `SmoothingReport` as a dict (`requested`: None for a raw weight C,
    /// `"auto"`, `"interpolate"` or the λ given).
    #[getter]
    fn smoothing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.spline.smoothing();
        let d = PyDict::new(py);
        match s.requested {
            None => d.set_item("requested", py.None())?,
            Some(Smoothing::Lambda(l)) => d.set_item("requested", l)?,
            Some(other) => d.set_item("requested", other.to_string())?,
        }
        d.set_item("lambda", s.lambda)?;
        d.set_item("weight", s.weight)?;
        d.set_item("edf", s.edf)?;
        d.set_item("gcv", s.gcv)?;
        d.set_item("fits", s.fits)?;
        d.set_item("max_residual", s.max_residual)?;
        d.set_item("trace_estimated", s.trace_estimated)?;
        d.set_item("at_search_limit", s.at_search_limit)?;
        Ok(d)
    }
    /// The library's `GridReport` as a dict.
    #[getter]
    fn grid_report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.spline.grid_report();
        let d = PyDict::new(py);
        d.set_item("points", g.points.clone())?;
        d.set_item("from_data", g.from_data)?;
        d.set_item("discretisation_error", g.discretisation_error)?;
        d.set_item("target", g.target)?;
        d.set_item("crowded_cells", g.crowded_cells)?;
        d.set_item("capped_by_memory", g.capped_by_memory)?;
        Ok(d)
    }
    /// The library's `InputReport` as a dict (RESULT.json's `input`).
    #[getter]
    fn input_report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = self.spline.input_report();
        let d = PyDict::new(py);
        d.set_item("strict", r.tolerance == InputTolerance::Strict)?;
        d.set_item("values", r.values)?;
        d.set_item("normalised", r.normalised)?;
        d.set_item("largest_deviation", r.largest_deviation)?;
        Ok(d)
    }
    /// What the user should know about the fit, one line each (the CLI's `warning:` lines).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.spline.warnings()
    }
}

/// Panics on purpose inside the guard, for the test that no panic reaches Python.
#[pyfunction]
fn _panic_for_tests(py: Python<'_>) -> PyResult<()> {
    guarded(py, || -> eells::Result<()> {
        panic!("deliberate test panic")
    })
}

#[pymodule]
fn _eells(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<FittedSpline>()?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(check_domain, m)?)?;
    m.add_function(wrap_pyfunction!(check_manifold, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    m.add_class::<rotations::RotationFit>()?;
    m.add_class::<rotations::SphereFit>()?;
    m.add_class::<pose::PoseFit>()?;
    m.add_function(wrap_pyfunction!(rotations::fit_rotations, m)?)?;
    m.add_function(wrap_pyfunction!(rotations::fit_sphere, m)?)?;
    m.add_function(wrap_pyfunction!(pose::fit_pose, m)?)?;
    Ok(())
}
