//! A spline problem — domain, manifold, energy, data, weight — and its solution.
//!
//! [`Problem`] collects the inputs; [`Problem::fit`] validates them, makes a fit plan
//! (`plan`: how to start, which solver takes over from which — decided before anything is
//! solved), runs it (`coarse`: the coarse-to-fine start; `free`: the free solution and the
//! Newton iteration from it) and returns a [`Spline`].

mod coarse;
mod free;
mod gcv;
mod grid_choice;
mod interpolate;
mod jumps;
mod plan;
mod seams;
pub mod smoothing;
mod spline;

use std::sync::{Arc, OnceLock};

pub use grid_choice::GridReport;
pub use smoothing::{Smoothing, SmoothingReport, INTERPOLATION_TOLERANCE};
pub use spline::Spline;

use crate::domain::Grid;
use crate::energy::{Differences, Energy, Metric, Terms};
use crate::error::{Error, Field, ManifoldPart, Result, SamplePart};
use crate::manifold::{check_natural_len, InputReport, InputTolerance, Manifold};
use crate::solver::memory;
use crate::solver::newton::Retraction;
use crate::solver::setup::{
    estimate_memory, estimate_memory_of, Solver, SolverSetup, SystemInputs,
};
use crate::solver::{
    DataTerm, LinearSystem, Progress, ProgressFn, SolveReport, SolverOptions, SystemObserver,
};
use plan::{FitPlan, PlanInput, Start};

/// One datum (x_i, y_i, w_i): a point of M, a value on N in natural coordinates, and the
/// sample's weight in the data term C Σ_i w_i d²(y_i, Ψ(x_i)).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Point of the domain (one coordinate per axis).
    pub x: Vec<f64>,
    /// Value in the manifold's natural coordinates.
    pub y: Vec<f64>,
    /// Weight w_i ≥ 0 (1 unless given; 0 ignores the sample).
    pub w: f64,
}

impl Sample {
    /// A sample of weight 1.
    pub fn new(x: impl AsRef<[f64]>, y: impl AsRef<[f64]>) -> Self {
        Sample {
            x: x.as_ref().to_vec(),
            y: y.as_ref().to_vec(),
            w: 1.0,
        }
    }

    /// The same sample with weight `w`.
    pub fn weighted(self, w: f64) -> Self {
        Sample { w, ..self }
    }
}

/// How the data term is weighted: a raw C of eq. (3), or a [`Smoothing`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Request {
    Weight(f64),
    Smoothing(Smoothing),
}

/// The two parts of the objective (3) of some grid values, and the weight that combines them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// The Eells or harmonic energy S(Ψ).
    pub energy: f64,
    /// Σ_i w_i d²(y_i, Ψ(x_i)), without the weight C.
    pub misfit: f64,
    /// The data weight C.
    pub weight: f64,
}

impl Objective {
    /// S(Ψ) + C Σ_i w_i d²(y_i, Ψ(x_i)).
    pub fn value(&self) -> f64 {
        self.energy + self.weight * self.misfit
    }
}

/// A manifold-valued thin-plate spline problem, eq. (3): minimise
/// S(Ψ) + C Σ_i w_i d²(y_i, Ψ(x_i)), with C given directly ([`Problem::weight`]) or through a
/// [`Smoothing`] (default [`Smoothing::Auto`]).
///
/// ```
/// use eells::{Grid, Problem, Smoothing, manifold::Sphere};
/// let spline = Problem::new(Grid::interval(0.0, 1.0, 101)?, Sphere::new(2))
///     .smoothing(Smoothing::Interpolate)
///     .sample([0.2], [1.0, 0.0, 0.0])
///     .sample([0.5], [0.0, 1.0, 0.0])
///     .sample([0.8], [0.0, 0.0, 1.0])
///     .fit()?;
/// let y = spline.eval(&[0.5])?;
/// assert!((y[1] - 1.0).abs() < 1e-8);
/// assert!(spline.report().converged());
/// # Ok::<(), eells::Error>(())
/// ```
#[derive(Clone)]
pub struct Problem {
    grid: Grid,
    manifold: Arc<dyn Manifold>,
    energy: Energy,
    metric: Option<Arc<Metric>>,
    differences: Differences,
    weight: Option<f64>,
    smoothing: Option<Smoothing>,
    nodes_from_data: bool,
    samples: Vec<Sample>,
    input_tolerance: InputTolerance,
    options: SolverOptions,
    progress: Option<ProgressFn>,
    observer: Option<SystemObserver>,
}

impl std::fmt::Debug for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("grid", &self.grid)
            .field("manifold", &self.manifold)
            .field("energy", &self.energy)
            .field("weight", &self.weight)
            .field("smoothing", &self.smoothing)
            .field("nodes_from_data", &self.nodes_from_data)
            .field("samples", &self.samples.len())
            .field("input_tolerance", &self.input_tolerance)
            .field("options", &self.options)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl Problem {
    /// A problem on `grid` with values in `manifold`, Eells energy, smoothing chosen by GCV.
    pub fn new(grid: Grid, manifold: impl Manifold + 'static) -> Self {
        Self::with_shared(grid, Arc::new(manifold))
    }

    /// Same as [`Problem::new`] for a manifold already behind an `Arc` (e.g. chosen at run time).
    pub fn with_shared(grid: Grid, manifold: Arc<dyn Manifold>) -> Self {
        let differences = Differences::for_manifold(manifold.as_ref());
        Problem {
            grid,
            manifold,
            energy: Energy::Eells,
            metric: None,
            differences,
            weight: None,
            smoothing: None,
            nodes_from_data: false,
            samples: Vec::new(),
            input_tolerance: InputTolerance::default(),
            options: SolverOptions::default(),
            progress: None,
            observer: None,
        }
    }

    /// Call `callback` after every iteration of the solve (free solution, gradual approach,
    /// Newton), e.g. to drive a progress bar. It runs on the solving thread.
    pub fn on_progress(mut self, callback: impl Fn(&Progress) + Send + Sync + 'static) -> Self {
        self.progress = Some(Arc::new(callback));
        self
    }

    /// Call `callback` with the first linear system of every solver of the fit (each grid of a
    /// coarse-to-fine start, the free solution's scalar system included), e.g. to export the
    /// matrices for another sparse solver.
    pub fn on_linear_system(
        mut self,
        callback: impl Fn(&LinearSystem<'_>) + Send + Sync + 'static,
    ) -> Self {
        self.observer = Some(Arc::new(callback));
        self
    }

    /// Choose the energy (default [`Energy::Eells`]).
    pub fn energy(mut self, energy: Energy) -> Self {
        self.energy = energy;
        self
    }

    /// Use the conformal metric Ω·δ on the domain (Appendix D; default: the Euclidean metric).
    /// It needs one value per grid node, checked by [`Problem::fit`]. See
    /// [`crate::energy::metric`] for the derivation and how a constant Ω rescales C.
    pub fn metric(mut self, metric: Metric) -> Self {
        self.metric = Some(Arc::new(metric));
        self
    }

    /// How stencils combine values on N (default [`Differences::for_manifold`]: log-map on
    /// S^n (n ≥ 2), SO(3) and products containing them, the paper's embedded stencils
    /// elsewhere). [`Differences::LogMap`] (intrinsic second differences, see
    /// [`crate::energy`]) sees jumps between neighbours that the embedded stencil misses; on
    /// flat N (circle, tori) its energy is quadratic in the lifted values and Newton needs a
    /// few steps. [`Differences::Embedded`] reproduces the paper. [`Problem::fit`] refuses
    /// it on N with neither a parallel frame nor log derivatives (a mesh surface).
    pub fn differences(mut self, differences: Differences) -> Self {
        self.differences = differences;
        self
    }

    /// Set the raw data weight C of eq. (3) (checked by [`Problem::fit`]: finite and positive;
    /// not together with [`Problem::smoothing`]). Its meaning depends on the units of M and
    /// on the number of data; [`Smoothing::Lambda`] is the scale-free form.
    pub fn weight(mut self, c: f64) -> Self {
        self.weight = Some(c);
        self
    }

    /// How closely to follow the data (default [`Smoothing::Auto`]; not together with
    /// [`Problem::weight`]).
    pub fn smoothing(mut self, smoothing: Smoothing) -> Self {
        self.smoothing = Some(smoothing);
        self
    }

    /// Keep the grid's bounds and periodicity but choose its node counts from the data (see
    /// [`GridReport`]): at least 3 nodes per gap between consecutive distinct data in 1-D, and
    /// on every domain enough that the discretisation error, estimated against a twice coarser
    /// grid, is below 1e-3 of the data's spread or the fit's residual, within the memory
    /// available.
    pub fn grid_from_data(mut self) -> Self {
        self.nodes_from_data = true;
        self
    }

    /// Whether the node counts are chosen from the data ([`Problem::grid_from_data`]).
    pub fn chooses_grid_from_data(&self) -> bool {
        self.nodes_from_data
    }

    /// Add one datum of weight 1.
    pub fn sample(mut self, x: impl AsRef<[f64]>, y: impl AsRef<[f64]>) -> Self {
        self.samples.push(Sample::new(x, y));
        self
    }

    /// Add one datum of weight `w` (checked by [`Problem::fit`]: finite and ≥ 0).
    pub fn weighted_sample(mut self, x: impl AsRef<[f64]>, y: impl AsRef<[f64]>, w: f64) -> Self {
        self.samples.push(Sample::new(x, y).weighted(w));
        self
    }

    /// Add many data pairs.
    pub fn samples(mut self, samples: impl IntoIterator<Item = Sample>) -> Self {
        self.samples.extend(samples);
        self
    }

    /// How far off N a datum's value may be (default [`InputTolerance::Forgiving`]: within
    /// 1e-2 by the manifold's own measure, projected onto N and reported by
    /// [`Spline::input_report`] and [`Spline::warnings`]; [`InputTolerance::Strict`]: 1e-6).
    pub fn input_tolerance(mut self, tolerance: InputTolerance) -> Self {
        self.input_tolerance = tolerance;
        self
    }

    /// Solver settings.
    pub fn options(mut self, options: SolverOptions) -> Self {
        self.options = options;
        self
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The manifold.
    pub fn manifold(&self) -> &dyn Manifold {
        self.manifold.as_ref()
    }

    /// The two parts of the objective at grid values in the embedding (node-major, p per node,
    /// first axis fastest), e.g. to verify a solution independently. It needs a weight C or a
    /// λ (a fitted spline's C is [`SmoothingReport::weight`]).
    pub fn objective(&self, values: &[f64]) -> Result<Objective> {
        let p = self.manifold.ambient_dim();
        if values.len() != self.grid.len() * p {
            return Err(Error::invalid(
                Field::Values,
                format!(
                    "expected {} numbers, got {}",
                    self.grid.len() * p,
                    values.len()
                ),
            ));
        }
        let mut data = self.data_term()?;
        data.c = match self.request()? {
            Request::Weight(c) => c,
            Request::Smoothing(Smoothing::Lambda(l)) => self.scale(&data).weight_of(l),
            Request::Smoothing(other) => {
                return Err(Error::invalid(
                    Field::Smoothing,
                    format!(
                        "the objective needs a weight C or a λ, not {other:?}; a fitted \
                         spline reports its C in smoothing().weight"
                    ),
                ))
            }
        };
        self.check_terms()?;
        Ok(Objective {
            energy: self.build_terms().energy(self.manifold.as_ref(), values),
            misfit: data.misfit(self.manifold.as_ref(), values),
            weight: data.c,
        })
    }

    /// Estimated peak memory of [`Problem::fit`] in bytes.
    pub fn estimated_memory(&self) -> u64 {
        estimate_memory(
            &self.grid,
            self.manifold.as_ref(),
            self.options.advanced.linear_solver,
        )
    }

    /// Refuse, before anything is allocated, a problem whose estimated peak memory exceeds the
    /// available memory (`MemAvailable`): [`Error::TooLarge`], blaming the manifold (`manifold.dim`)
    /// where even the smallest grid of this shape would not fit, the grid (`domain.points`)
    /// otherwise.
    pub fn check_memory(&self) -> Result<()> {
        let available = memory::available();
        memory::ensure_fits(self.estimated_memory(), available).map_err(|e| {
            let d = self.grid.dim();
            let smallest = estimate_memory_of(
                (1u64 << d) as f64,
                d,
                self.manifold.as_ref(),
                self.options.advanced.linear_solver,
            );
            match e {
                Error::TooLarge {
                    needed_mib,
                    available_mib,
                    ..
                } if smallest > available => Error::TooLarge {
                    field: Field::Manifold(ManifoldPart::Dim),
                    needed_mib,
                    available_mib,
                },
                other => other,
            }
        })
    }

    /// Solve: Algorithm 1 (a start — the projected free solution, a coarser grid's solution, or
    /// the gradual approach — then Riemannian Newton steps on N), with the data weight the
    /// smoothing asks for: one fit for a weight or a λ, refits with moved targets for
    /// interpolation, a search over λ for GCV; on a grid chosen from the data if asked.
    pub fn fit(&self) -> Result<Spline> {
        if self.nodes_from_data && self.metric.is_some() {
            return Err(metric_needs_points());
        }
        let request = self.request()?;
        if self.nodes_from_data {
            return grid_choice::fit_on_data_grid(self, request);
        }
        self.fit_on_grid(request, None)
    }

    /// The fit on this problem's grid, from `warm` (grid values on N) if given.
    fn fit_on_grid(&self, request: Request, warm: Option<Vec<f64>>) -> Result<Spline> {
        let mut fit = self.validate()?;
        let plan = plan::plan(PlanInput {
            grid: &self.grid,
            manifold: self.manifold.as_ref(),
            energy: self.energy,
            differences: self.differences,
            metric: self.metric.is_some(),
            samples: self.samples.len(),
            options: &self.options,
        });
        let scale = self.scale(&fit.data);
        let (values, report, smoothing) = match request {
            Request::Weight(c) => fit.at_weight(c, &plan, warm, request)?,
            Request::Smoothing(Smoothing::Lambda(l)) => {
                fit.at_weight(scale.weight_of(l), &plan, warm, request)?
            }
            Request::Smoothing(Smoothing::Interpolate) => fit.interpolate(&plan, warm)?,
            Request::Smoothing(Smoothing::Auto) => fit.gcv(&plan, warm, &scale)?,
        };
        let smoothing = SmoothingReport {
            lambda: scale.lambda_of(smoothing.weight),
            ..smoothing
        };
        self.finish(values, report, smoothing, fit.crowded_cells())
    }

    /// The weighting asked for: a raw C or a smoothing (default GCV), not both.
    fn request(&self) -> Result<Request> {
        match (self.weight, self.smoothing) {
            (Some(_), Some(_)) => Err(Error::invalid(
                Field::Smoothing,
                "give either a weight C or a smoothing, not both",
            )),
            (Some(c), None) if !(c.is_finite() && c > 0.0) => Err(Error::invalid(
                Field::Weight,
                format!(
                    "must be a positive finite number, got {}",
                    crate::domain::show(c)
                ),
            )),
            (Some(c), None) => Ok(Request::Weight(c)),
            (None, s) => {
                let s = s.unwrap_or(Smoothing::Auto);
                s.validate()?;
                Ok(Request::Smoothing(s))
            }
        }
    }

    /// C ↔ λ for this problem's data (those of positive weight).
    fn scale(&self, data: &DataTerm) -> smoothing::Scale {
        let (d, order) = (self.grid.dim(), self.energy_order());
        let points: Vec<f64> = self
            .samples
            .iter()
            .zip(&data.w)
            .filter(|(_, &w)| w > 0.0)
            .flat_map(|(s, _)| s.x.iter().copied().take(d))
            .collect();
        smoothing::Scale::new(&self.grid, &points, order, data.w.iter().sum())
    }

    /// The order k of the energy: the derivatives it squares.
    fn energy_order(&self) -> usize {
        match self.energy {
            Energy::Eells => 2,
            Energy::Harmonic => 1,
        }
    }

    /// Check everything a fit needs and build the data term; nothing large is allocated.
    fn validate(&self) -> Result<Fit<'_>> {
        if self.manifold.dim() == 0 {
            return Err(Error::invalid(
                Field::Manifold(ManifoldPart::Dim),
                "must be at least 1",
            ));
        }
        self.check_memory()?;
        let data = self.data_term()?;
        self.options.validate()?;
        self.check_terms()?;
        let scale = data.y.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        Ok(Fit {
            problem: self,
            data,
            scale,
            terms: OnceLock::new(),
            edges: OnceLock::new(),
        })
    }

    /// The energy's terms on this grid, with the metric if one is set (checked by
    /// [`Problem::check_terms`]).
    fn build_terms(&self) -> Terms {
        Terms::build_with_metric(&self.grid, self.energy, self.metric.as_deref())
            .with_differences(self.differences)
    }

    /// A metric not given per grid node, log-map differences on N without a parallel frame.
    fn check_terms(&self) -> Result<()> {
        if let Some(m) = &self.metric {
            if m.len() != self.grid.len() {
                return Err(Error::invalid(
                    Field::Metric(None),
                    format!(
                        "needs one value per grid node ({}), got {}",
                        self.grid.len(),
                        m.len()
                    ),
                ));
            }
        }
        let man = self.manifold.as_ref();
        if self.differences == Differences::LogMap
            && !man.is_affine()
            && man.parallel_frame().is_none()
            && man.log_derivatives().is_none()
        {
            return Err(Error::invalid(
                Field::Differences,
                format!(
                    "log-map differences need the derivatives of log on N (spheres, circles, \
                     tori, SO(3), R^n and products of them); {} has none",
                    man.name()
                ),
            ));
        }
        Ok(())
    }

    /// Check the samples and build the data term (targets embedded in R^p, C = 1 until a fit
    /// sets it).
    fn data_term(&self) -> Result<DataTerm> {
        if self.samples.is_empty() {
            return Err(Error::invalid(Field::Data, "needs at least one data point"));
        }
        let man = self.manifold.as_ref();
        let p = man.ambient_dim();
        let corners = 1usize << self.grid.dim();
        let n = self.samples.len();
        let mut data = DataTerm {
            corners,
            nodes: Vec::with_capacity(n * corners),
            weights: Vec::with_capacity(n * corners),
            y: vec![0.0; n * p],
            w: Vec::with_capacity(n),
            c: 1.0,
        };
        for (i, s) in self.samples.iter().enumerate() {
            let field = |part| Field::Sample { index: i, part };
            if !(s.w.is_finite() && s.w >= 0.0) {
                return Err(Error::invalid(
                    field(SamplePart::W),
                    format!(
                        "must be a finite number ≥ 0, got {}",
                        crate::domain::show(s.w)
                    ),
                ));
            }
            let st = self.grid.locate(&s.x).map_err(|e| {
                e.map_field(|f| match f {
                    Field::Point { axis } => field(SamplePart::X { axis }),
                    other => other,
                })
            })?;
            data.nodes.extend_from_slice(&st.nodes);
            data.weights.extend_from_slice(&st.weights);
            data.w.push(s.w);
            check_natural_len(man, &s.y)
                .map_err(|msg| Error::invalid(field(SamplePart::Y), msg))?;
            man.from_natural_within(&s.y, self.input_tolerance, &mut data.y[i * p..(i + 1) * p])
                .map_err(|msg| Error::invalid(field(SamplePart::Y), msg))?;
            check_magnitude(&data.y[i * p..(i + 1) * p])
                .map_err(|msg| Error::invalid(field(SamplePart::Y), msg))?;
        }
        if !data.w.iter().any(|&w| w > 0.0) {
            return Err(Error::invalid(
                Field::Data,
                "every sample has weight 0: at least one must be positive",
            ));
        }
        Ok(data)
    }

    /// What converting the data's values onto N did (the values were checked by
    /// [`Problem::data_term`]; a value that fails counts as not normalised).
    fn input_report(&self) -> InputReport {
        let man = self.manifold.as_ref();
        let mut y = vec![0.0; man.ambient_dim()];
        let mut report = InputReport::new(self.input_tolerance);
        for s in &self.samples {
            let d = man.from_natural_within(&s.y, self.input_tolerance, &mut y);
            report.add(d.unwrap_or(0.0));
        }
        report
    }

    /// The spline of a finished fit; non-finite values are a numerical failure, never a result.
    fn finish(
        &self,
        values: Vec<f64>,
        report: SolveReport,
        smoothing: SmoothingReport,
        crowded_cells: usize,
    ) -> Result<Spline> {
        let mut report = report;
        report.stop = jumps::resolved_stop(
            self.manifold(),
            &self.grid,
            &values,
            self.metric.as_deref(),
            report.stop,
        );
        if values.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(
                "the iteration produced non-finite values".into(),
            ));
        }
        if !(report.energy.is_finite() && report.misfit.is_finite() && report.objective.is_finite())
        {
            // the grid values are finite, so the data or the weight are too large to square
            return Err(Error::invalid(
                Field::Data,
                format!(
                    "the objective overflowed (energy {}, misfit {}): the data values or the \
                     weight are too large; rescale them",
                    report.energy, report.misfit
                ),
            ));
        }
        Ok(Spline::new(
            self.clone(),
            values,
            report,
            smoothing,
            GridReport::given(&self.grid, crowded_cells),
            self.input_report(),
        ))
    }
}

/// The largest magnitude of a data value's coordinate: squared differences of such values,
/// summed over millions of data and multiplied by the weights in use, stay far below
/// `f64::MAX` ≈ 1.8e308 (e.g. 10⁶ · (2e150)² = 4e306), so the objective cannot overflow.
pub const MAX_VALUE_MAGNITUDE: f64 = 1e150;

/// `Err(message)` if a coordinate of `y` exceeds [`MAX_VALUE_MAGNITUDE`] in magnitude.
fn check_magnitude(y: &[f64]) -> std::result::Result<(), String> {
    match y.iter().find(|v| v.abs() > MAX_VALUE_MAGNITUDE) {
        Some(v) => Err(format!(
            "{} is too large: values must be at most {MAX_VALUE_MAGNITUDE:e} in magnitude, \
             so that their squared distances do not overflow (rescale the data)",
            crate::domain::show(*v)
        )),
        None => Ok(()),
    }
}

/// A validated problem during its fit: the data term, the scale of the values, and the terms
/// and edges, built where first needed (on a coarse-to-fine start by the fine grid's solver on
/// the second thread, while the coarse grid is being solved).
struct Fit<'p> {
    problem: &'p Problem,
    data: DataTerm,
    /// max(1, largest |y| entry): the tolerance is relative to it.
    scale: f64,
    terms: OnceLock<Terms>,
    edges: OnceLock<Vec<(usize, usize)>>,
}

impl<'p> Fit<'p> {
    /// The fit at the current C, from `warm` (grid values) if given: on curved N the Newton
    /// iteration from it, on affine N the free solution (exact whatever the start).
    fn solve(&self, plan: &FitPlan, warm: Option<Vec<f64>>) -> Result<(Vec<f64>, SolveReport)> {
        match (&plan.start, warm) {
            (Start::FreeIsSolution, _) => self.fit_from_free_solution(plan),
            (_, Some(mut values)) => {
                project_onto(self.manifold(), &mut values);
                let mut solver = self.newton_solver(plan)?;
                let report = solver.minimise(&mut values, self.options(), self.scale)?;
                Ok((values, report))
            }
            (Start::CoarseToFine { grid }, None) => self.coarse_to_fine(grid, plan),
            (Start::Free { .. }, None) => self.fit_from_free_solution(plan),
        }
    }

    /// The fit at weight `c`, with its edf.
    fn at_weight(
        &mut self,
        c: f64,
        plan: &FitPlan,
        warm: Option<Vec<f64>>,
        requested: Request,
    ) -> Result<(Vec<f64>, SolveReport, SmoothingReport)> {
        self.data.c = c;
        let (values, report) = self.solve(plan, warm)?;
        let trace = self.hat_trace(&gcv::Probes::for_data(&self.data))?;
        let max_residual = self.max_residual(&values);
        Ok((
            values,
            report,
            SmoothingReport {
                requested: match requested {
                    Request::Smoothing(s) => Some(s),
                    Request::Weight(_) => None,
                },
                lambda: 0.0,
                weight: c,
                edf: self.manifold().dim() as f64 * trace.value,
                gcv: None,
                fits: 1,
                max_residual,
                trace_estimated: trace.estimated,
                at_search_limit: false,
            },
        ))
    }

    /// h^(d−2k)/w̄: the data weight at which a datum is held as stiffly as a one-node bump of
    /// the energy costs (h the geometric mean of the grid spacings, w̄ the mean positive
    /// sample weight).
    fn node_stiffness(&self) -> f64 {
        let grid = &self.problem.grid;
        let d = grid.dim();
        let h = (grid.axes().iter().map(|a| a.spacing().ln()).sum::<f64>() / d as f64).exp();
        h.powi(d as i32 - 2 * self.problem.energy_order() as i32) / self.data.mean_active_weight()
    }

    /// Largest distance of the spline from a datum of positive weight, relative to
    /// max(1, |y_i|).
    fn max_residual(&self, values: &[f64]) -> f64 {
        self.max_residual_to(values, &self.data.y)
    }

    /// [`Fit::max_residual`] to `targets` (p per datum).
    fn max_residual_to(&self, values: &[f64], targets: &[f64]) -> f64 {
        let man = self.manifold();
        let p = man.ambient_dim();
        let (mut z, mut q) = (vec![0.0; p], vec![0.0; p]);
        self.data
            .active()
            .map(|i| {
                let y = &targets[i * p..(i + 1) * p];
                self.data.interpolate(i, values, p, &mut z);
                man.project(&z, &mut q);
                let size = y.iter().fold(1.0f64, |a, v| a.max(v.abs()));
                man.dist2(&q, y).sqrt() / size
            })
            .fold(0.0, f64::max)
    }

    /// Grid cells holding two or more distinct data points of positive weight: there the
    /// grid is coarser than the data.
    fn crowded_cells(&self) -> usize {
        grid_choice::crowded_cells(&self.problem.grid, &self.problem.samples)
    }

    fn terms(&self) -> &Terms {
        self.terms.get_or_init(|| self.problem.build_terms())
    }

    fn edges(&self) -> &[(usize, usize)] {
        self.edges.get_or_init(|| grid_edges(&self.problem.grid))
    }

    fn manifold(&self) -> &'p dyn Manifold {
        self.problem.manifold.as_ref()
    }

    fn options(&self) -> &SolverOptions {
        &self.problem.options
    }

    /// The linear algebra and the retraction of a solver in this fit.
    fn setup(&self, retraction: Retraction) -> SolverSetup {
        SolverSetup {
            linear_solver: self.options().advanced.linear_solver,
            ordering: self.options().advanced.ordering,
            retraction,
        }
    }

    /// A Newton solver on N for `data` (this problem's data, or one component of it).
    fn solver<'s>(
        &'s self,
        manifold: &'s dyn Manifold,
        data: &'s DataTerm,
        retraction: Retraction,
    ) -> Result<Solver<'s>> {
        let inputs = SystemInputs {
            manifold,
            terms: self.terms(),
            edges: self.edges(),
            data,
        };
        let mut solver = Solver::new(&self.problem.grid, inputs, self.setup(retraction))?;
        solver.set_observer(self.problem.observer.clone());
        Ok(solver)
    }

    /// The Newton solver on N for the problem's data, reporting progress.
    fn newton_solver(&self, plan: &FitPlan) -> Result<Solver<'_>> {
        let mut solver = self.solver(self.manifold(), &self.data, plan.retraction)?;
        solver.set_progress(self.problem.progress.clone(), crate::Stage::Newton);
        Ok(solver)
    }
}

/// Replace every node's value (p per node) by its projection onto N.
fn project_onto(man: &dyn Manifold, values: &mut [f64]) {
    let mut q = vec![0.0; man.ambient_dim()];
    for z in values.chunks_mut(man.ambient_dim()) {
        man.project(z, &mut q);
        z.copy_from_slice(&q);
    }
}

/// Node pairs of the grid's edges, for the step regulariser: each node with its successor
/// along every axis (wrapping on periodic axes, which have at least 3 nodes), in the order of
/// the harmonic energy's first-difference terms, without building them.
fn grid_edges(grid: &Grid) -> Vec<(usize, usize)> {
    let axes = grid.axes();
    let strides = grid.strides();
    let mut edges = Vec::with_capacity(grid.len() * axes.len());
    let mut mi = vec![0usize; axes.len()];
    for k in 0..grid.len() {
        for (a, axis) in axes.iter().enumerate() {
            if !axis.periodic && mi[a] + 1 == axis.points {
                continue;
            }
            let next = k - mi[a] * strides[a] + (mi[a] + 1) % axis.points * strides[a];
            edges.push((k, next));
        }
        for (a, i) in mi.iter_mut().enumerate() {
            *i += 1;
            if *i < axes[a].points {
                break;
            }
            *i = 0;
        }
    }
    edges
}

/// The error of a metric on a grid chosen from the data: a metric is given per node.
pub(crate) fn metric_needs_points() -> Error {
    Error::invalid(
        Field::Metric(None),
        "is given per grid node, so the domain needs its node counts (points)",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The edges enumerated directly are the node pairs of the harmonic energy's terms, in
    /// their order, on every kind of grid (the definition `grid_edges` replaced).
    #[test]
    fn grid_edges_are_the_harmonic_terms_node_pairs() {
        let axis = |points, periodic| crate::domain::Axis {
            lo: 0.0,
            hi: 1.0,
            points,
            periodic,
        };
        let grids = [
            Grid::interval(0.0, 1.0, 7).unwrap(),
            Grid::circle(9).unwrap(),
            Grid::rectangle([0.0, 0.0], [1.0, 2.0], [5, 4]).unwrap(),
            Grid::cuboid([0.0; 3], [1.0; 3], [4, 3, 5]).unwrap(),
            // a torus, and a mixed box: periodic, interval, periodic (3 nodes: the shortest)
            Grid::new(vec![axis(8, true), axis(6, true)]).unwrap(),
            Grid::new(vec![axis(4, true), axis(5, false), axis(3, true)]).unwrap(),
        ];
        for grid in grids {
            let t = Terms::build(&grid, Energy::Harmonic);
            let expected: Vec<(usize, usize)> = (0..t.len())
                .map(|k| {
                    let (idx, _) = t.stencil(k);
                    (idx[0], idx[1])
                })
                .collect();
            assert_eq!(grid_edges(&grid), expected, "{:?}", grid.shape());
        }
    }
}
