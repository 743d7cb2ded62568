//! A fitted spline: grid values on N, the solver's report, and evaluation anywhere in M.

use super::Problem;
use crate::domain::Grid;
use crate::error::Result;
use crate::manifold::Manifold;
use crate::solver::SolveReport;

/// A fitted spline: grid values on N, the solver's report, and evaluation anywhere in M.
#[derive(Debug, Clone)]
pub struct Spline {
    problem: Problem,
    values: Vec<f64>,
    report: SolveReport,
}

impl Spline {
    /// The spline of `problem` with grid `values` (p per node, on N) and the solver's `report`.
    pub(super) fn new(problem: Problem, values: Vec<f64>, report: SolveReport) -> Self {
        Spline {
            problem,
            values,
            report,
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
