//! A fitted spline: grid values on N, the solver's report, and evaluation anywhere in M.

use super::{GridReport, Problem, SmoothingReport, INTERPOLATION_TOLERANCE};
use crate::domain::Grid;
use crate::error::Result;
use crate::manifold::{short_name, InputReport, Manifold};
use crate::solver::SolveReport;

/// A fitted spline: grid values on N, the solver's report, and evaluation anywhere in M.
#[derive(Debug, Clone)]
pub struct Spline {
    problem: Problem,
    values: Vec<f64>,
    report: SolveReport,
    smoothing: SmoothingReport,
    grid_report: GridReport,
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

    /// Value at a point of M in natural coordinates: π of the multilinear interpolant.
    pub fn eval(&self, x: &[f64]) -> Result<Vec<f64>> {
        let y = self.eval_embedded(x)?;
        let mut out = vec![0.0; self.manifold().natural_dim()];
        self.manifold().to_natural(&y, &mut out);
        Ok(out)
    }

    /// Value at a point of M as a point of N ⊂ R^p.
    pub fn eval_embedded(&self, x: &[f64]) -> Result<Vec<f64>> {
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
        if !r.converged() {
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
