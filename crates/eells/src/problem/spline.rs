//! A fitted spline: grid values on N, the solver's report, and evaluation anywhere in M.
//!
//! What users evaluate is the **C² evaluator** ([`Spline::eval`], [`Spline::derivative`]): the
//! closest-point projection onto N of the tensor-product cubic spline through the grid values
//! (natural on interval axes, periodic on periodic ones), corrected in 1-D so that an
//! interpolating fit meets its data, and continued along a geodesic beyond an interval's
//! ends (see `docs/evaluation.md` and decision 0023). The multilinear interpolant that the
//! fit's data term measures stays available as [`Spline::eval_multilinear`].

use std::sync::{Arc, OnceLock};

use super::{GridReport, Problem, Smoothing, SmoothingReport, INTERPOLATION_TOLERANCE};
use crate::domain::Grid;
use crate::error::Result;
use crate::interpolant::Interpolant;
use crate::manifold::{short_name, InputReport, Manifold};
use crate::solver::SolveReport;

/// A fitted spline: grid values on N, the solver's report, and evaluation anywhere in M.
///
/// ```
/// use eells::{Grid, Problem, Smoothing, manifold::Sphere};
/// let spline = Problem::new(Grid::interval(0.0, 1.0, 101)?, Sphere::new(2))
///     .smoothing(Smoothing::Interpolate)
///     .sample([0.2], [1.0, 0.0, 0.0])
///     .sample([0.5], [0.0, 1.0, 0.0])
///     .sample([0.8], [0.0, 0.0, 1.0])
///     .fit()?;
/// // the value, the velocity and the acceleration (in R^3) at t = 0.4
/// let y = spline.eval(&[0.4])?;
/// let v = spline.derivative(&[0.4], &[1])?;
/// let a = spline.derivative(&[0.4], &[2])?;
/// // the velocity is tangent: y · v = 0
/// assert!((y[0] * v[0] + y[1] * v[1] + y[2] * v[2]).abs() < 1e-9);
/// // beyond the domain's end the curve continues along a great circle
/// let far = spline.eval(&[1.3])?;
/// assert!((far.iter().map(|c| c * c).sum::<f64>() - 1.0).abs() < 1e-12);
/// # let _ = a;
/// # Ok::<(), eells::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Spline {
    problem: Problem,
    values: Vec<f64>,
    report: SolveReport,
    smoothing: SmoothingReport,
    grid_report: GridReport,
    /// The C² evaluator, built on first use.
    interpolant: OnceLock<Arc<Interpolant>>,
    /// Largest distance of the C² evaluator from Ψ at the data, built on first use.
    deviation: OnceLock<f64>,
    input: InputReport,
}

impl Spline {
    /// The spline of `problem` with grid `values` (p per node, on N) and the solver's `report`.
    pub(super) fn new(
        problem: Problem,
        values: Vec<f64>,
        report: SolveReport,
        smoothing: SmoothingReport,
        grid_report: GridReport,
        input: InputReport,
    ) -> Self {
        Spline {
            problem,
            values,
            report,
            smoothing,
            grid_report,
            interpolant: OnceLock::new(),
            deviation: OnceLock::new(),
            input,
        }
    }

    /// The same spline with other smoothing and grid reports.
    pub(super) fn with_reports(self, smoothing: SmoothingReport, grid_report: GridReport) -> Self {
        Spline {
            smoothing,
            grid_report,
            ..self
        }
    }

    /// Value at a point of M in natural coordinates, from the C² evaluator (see the module
    /// docs): inside the domain π of the cubic through the grid values; on an interval also
    /// beyond its ends (geodesic continuation); periodic axes wrap.
    ///
    /// Errors ([`crate::error::Field::Point`]): `x` of the wrong length, a non-finite coordinate, a
    /// point outside a rectangle or box.
    pub fn eval(&self, x: &[f64]) -> Result<Vec<f64>> {
        let y = self.eval_embedded(x)?;
        Ok(self.natural(&y))
    }

    /// [`Spline::eval`] as a point of N ⊂ R^p.
    pub fn eval_embedded(&self, x: &[f64]) -> Result<Vec<f64>> {
        self.interpolant().value(self.manifold(), x)
    }

    /// The partial derivative ∂^ν of the C² evaluator at x, in natural coordinates: the
    /// embedding's for R^p, spheres, SO(3) (nine matrix entries) and meshes, angle rates
    /// dθ/dx for circles and tori, the factors' side by side for products. `nu` has one entry
    /// per domain axis, of total order 1 or 2 (`[1]` the velocity, `[2]` the acceleration on
    /// an interval; `[1, 1]` the mixed second partial on a rectangle).
    ///
    /// Second derivatives are those of the curve in R^p (for a curve on N they have a normal
    /// part; its covariant acceleration is their tangential part). Beyond an interval's ends
    /// they are the geodesic continuation's. Errors: those of [`Spline::eval`], and
    /// [`crate::error::Field::Derivative`] for a `nu` of the wrong length or order.
    pub fn derivative(&self, x: &[f64], nu: &[usize]) -> Result<Vec<f64>> {
        self.interpolant().derivative(self.manifold(), x, nu, true)
    }

    /// [`Spline::derivative`] in the embedding R^p (tangent vectors at the value for first
    /// derivatives).
    pub fn derivative_embedded(&self, x: &[f64], nu: &[usize]) -> Result<Vec<f64>> {
        self.interpolant().derivative(self.manifold(), x, nu, false)
    }

    /// Value at a point of M in natural coordinates from the multilinear interpolant
    /// Ψ = π(z_lin) of the grid values: what the fit's data term measures (eq. 3), continuous
    /// but with velocity kinks at every node. Defined on the domain only (periodic axes accept
    /// [lo, hi]).
    pub fn eval_multilinear(&self, x: &[f64]) -> Result<Vec<f64>> {
        let y = self.eval_multilinear_embedded(x)?;
        Ok(self.natural(&y))
    }

    /// [`Spline::eval_multilinear`] as a point of N ⊂ R^p.
    pub fn eval_multilinear_embedded(&self, x: &[f64]) -> Result<Vec<f64>> {
        let st = self.problem.grid.locate(x)?;
        let p = self.manifold().ambient_dim();
        let mut z = vec![0.0; p];
        for (&j, &s) in st.nodes.iter().zip(&st.weights) {
            for a in 0..p {
                z[a] += s * self.values[j * p + a];
            }
        }
        let mut y = vec![0.0; p];
        self.manifold().project(&z, &mut y);
        Ok(y)
    }

    /// Largest distance, relative to max(1, |y_i|), of the C² evaluator from the multilinear
    /// interpolant Ψ at the data points (weight > 0). In 1-D an interpolating fit is corrected
    /// to meet Ψ there (round-off); elsewhere this is the O(h²) gap between the cubic and the
    /// multilinear interpolant, which [`Spline::evaluator_warning`] reports for an
    /// interpolating fit when it exceeds [`INTERPOLATION_TOLERANCE`].
    pub fn evaluator_deviation(&self) -> f64 {
        *self.deviation.get_or_init(|| {
            let m = self.manifold();
            let mut worst: f64 = 0.0;
            for s in self.problem.samples.iter().filter(|s| s.w > 0.0) {
                let (Ok(a), Ok(b)) = (
                    self.eval_embedded(&s.x),
                    self.eval_multilinear_embedded(&s.x),
                ) else {
                    continue;
                };
                let d = m.dist2(&a, &b).max(0.0).sqrt();
                let scale = crate::manifold::norm(&s.y).max(1.0);
                worst = worst.max(d / scale);
            }
            worst
        })
    }

    /// What a caller of [`Spline::eval`] should know that [`Spline::warnings`] does not say,
    /// one line: an interpolating fit on a rectangle or box whose C² evaluator passes the data
    /// only within [`Spline::evaluator_deviation`] > [`INTERPOLATION_TOLERANCE`]. (The fit
    /// itself, its grid values and [`Spline::eval_multilinear`], meet the data; applications
    /// that use those need not report it, and `warnings()` does not.)
    pub fn evaluator_warning(&self) -> Option<String> {
        if self.smoothing.requested != Some(Smoothing::Interpolate) || self.grid().dim() == 1 {
            return None;
        }
        let d = self.evaluator_deviation();
        (d > INTERPOLATION_TOLERANCE).then(|| {
            format!(
                "the C² evaluator (eval) passes the data within {d:.3e} (relative), more than \
                 {INTERPOLATION_TOLERANCE:.0e}: on rectangles and boxes it is the cubic through \
                 the grid values, the fit's own values at the data are eval_multilinear (use \
                 more nodes to bring the two closer)"
            )
        })
    }

    /// The C² evaluator, built on first use.
    fn interpolant(&self) -> &Interpolant {
        self.interpolant.get_or_init(|| {
            let interpolating = self.smoothing.requested == Some(Smoothing::Interpolate);
            let keys: Vec<f64> = if interpolating && self.grid().dim() == 1 {
                let samples = self.problem.samples.iter().filter(|s| s.w > 0.0);
                samples.map(|s| s.x[0]).collect()
            } else {
                Vec::new()
            };
            Arc::new(Interpolant::new(
                self.grid(),
                &self.values,
                self.manifold().ambient_dim(),
                &keys,
            ))
        })
    }

    /// A point of N in natural coordinates.
    fn natural(&self, y: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.manifold().natural_dim()];
        self.manifold().to_natural(y, &mut out);
        out
    }

    /// Grid values in the embedding, node-major (p per node, first axis fastest).
    pub fn grid_values(&self) -> &[f64] {
        &self.values
    }

    /// Grid values in natural coordinates, one vector per node (first axis fastest).
    pub fn grid_values_natural(&self) -> Vec<Vec<f64>> {
        let (p, d) = (self.manifold().ambient_dim(), self.manifold().natural_dim());
        self.values
            .chunks(p)
            .map(|x| {
                let mut out = vec![0.0; d];
                self.manifold().to_natural(x, &mut out);
                out
            })
            .collect()
    }

    /// The solver's report (iterations, energy, misfit, convergence, history).
    pub fn report(&self) -> &SolveReport {
        &self.report
    }

    /// What the fit chose for the smoothing (λ, C, edf, GCV score, fits).
    pub fn smoothing(&self) -> SmoothingReport {
        self.smoothing
    }

    /// How the grid was chosen and how well it resolves the data.
    pub fn grid_report(&self) -> &GridReport {
        &self.grid_report
    }

    /// What converting the data's values onto N did: how many there were, how many were
    /// normalised (further off N than [`crate::manifold::InputTolerance::STRICT`]) and the
    /// largest deviation, in the manifold's own measure.
    pub fn input_report(&self) -> InputReport {
        self.input
    }

    /// The warning of an [`crate::StopReason::Unresolved`] fit: the widest turn between
    /// neighbouring grid values and where.
    fn unresolved_warning(&self) -> String {
        let grid = &self.problem.grid;
        let metric = self.problem.metric.as_deref();
        let (turn, (a, b)) =
            super::seams::jump_clusters(self.manifold(), grid, &self.values, metric)
                .seam
                .unwrap_or((0.0, (0, 0)));
        let at = |k: usize| {
            let x = grid.node(k);
            let parts: Vec<String> = x.iter().map(|v| format!("{v:.4}")).collect();
            parts.join(", ")
        };
        let along = if grid.dim() > 1 { " along a seam" } else { "" };
        // the embedded stencil does not charge a jump to the antipode: say what does
        let man = self.manifold();
        let hint = if self.problem.differences == crate::Differences::Embedded
            && !man.is_affine()
            && (man.log_derivatives().is_some() || man.parallel_frame().is_some())
        {
            ", or use log-map differences, which charge such a jump"
        } else {
            ""
        };
        format!(
            "the fit is unresolved: neighbouring grid values turn by {:.1}° (more than a quarter \
             turn) between nodes at ({}) and ({}){along}; the grid does not resolve the map \
             there: refine the grid, or add data between{hint}",
            turn.to_degrees(),
            at(a),
            at(b)
        )
    }

    /// What a user should know about this fit, one line each (the command line prints them as
    /// `warning:` lines, Python raises them as warnings): data values normalised onto N
    /// (`499 of 499 data values normalised onto SO(3), largest deviation 1.7e-3`), a fit that
    /// did not converge, an
    /// interpolation that missed its tolerance, GCV at the end of its range, a grid coarser
    /// than the data or than its discretisation target.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let onto = format!(
            "data values normalised onto {}",
            short_name(&self.manifold().name())
        );
        out.extend(self.input.summary(&onto));
        let r = &self.report;
        if r.stop == crate::StopReason::Unresolved {
            out.push(self.unresolved_warning());
        } else if !r.converged() {
            out.push(format!(
                "the fit did not converge: stopped by {} after {} Newton steps, gradient norm {:.3e}",
                r.stop.as_str(),
                r.iterations,
                r.gradient_norm
            ));
        }
        let s = &self.smoothing;
        if s.requested == Some(super::Smoothing::Interpolate)
            && s.max_residual > INTERPOLATION_TOLERANCE
        {
            let cause = match self.grid_report.crowded_cells {
                0 => "the refits stopped getting closer (see the solver's stop)".to_string(),
                n => format!("the grid is too coarse for the data ({n} crowded cells)"),
            };
            out.push(format!(
                "interpolation missed a datum by {:.3e} (relative), more than {:.0e}: {cause}",
                s.max_residual, INTERPOLATION_TOLERANCE
            ));
        }

        if s.at_search_limit {
            out.push(format!(
                "GCV chose λ = {:.3e} at the end of its search range: the data may be too few, \
                 noise-free or correlated for GCV; give a smoothing λ",
                s.lambda
            ));
        }
        let g = &self.grid_report;
        if g.crowded_cells > 0 {
            out.push(format!(
                "the grid is coarser than the data: {} {} two or more distinct data points \
                 (use more nodes)",
                g.crowded_cells,
                if g.crowded_cells == 1 {
                    "cell holds"
                } else {
                    "cells hold"
                }
            ));
        }
        if let (Some(e), Some(t)) = (g.discretisation_error, g.target) {
            if e > t {
                out.push(format!(
                    "discretisation error {e:.3e} above its target {t:.3e}{}",
                    if g.capped_by_memory {
                        " (grid limited by the memory available)"
                    } else {
                        ""
                    }
                ));
            }
        }
        out
    }

    /// The problem this spline solves.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.problem.grid
    }

    /// The manifold.
    pub fn manifold(&self) -> &dyn Manifold {
        self.problem.manifold.as_ref()
    }
}
