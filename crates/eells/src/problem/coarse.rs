//! The coarse-to-fine start: the same problem solved on a coarser grid, interpolated onto this
//! grid and projected; the Newton iteration here then needs only a couple of steps, and no free
//! solution is computed on the fine grid. The fine grid's solver is built on a second thread
//! meanwhile, with everything of its first system that does not depend on the iterate.

use std::sync::Arc;

use super::plan::FitPlan;
use super::{project_onto, Fit, Problem};
use crate::domain::Grid;
use crate::energy::{Differences, Metric};
use crate::error::{Error, Field, Result};
use crate::solver::tuning::{COARSE_MAX_ITERATIONS, COARSE_TOLERANCE, FIRST_STEP_RIDGE};
use crate::solver::{SolveReport, SolverOptions};

impl Fit<'_> {
    /// The fit from the solution on `coarse_grid` (the plan's coarser grid).
    pub(super) fn coarse_to_fine(
        &self,
        coarse_grid: &Grid,
        plan: &FitPlan,
    ) -> Result<(Vec<f64>, SolveReport)> {
        let clock = std::time::Instant::now();
        let coarse = self.coarse_problem(coarse_grid)?;
        let ridge = self.options().advanced.ridge.max(FIRST_STEP_RIDGE);
        let (start, fit_seconds, solver) = std::thread::scope(|scope| {
            let solver = scope.spawn(|| {
                let mut solver = self.newton_solver(plan)?;
                solver.prepare(ridge)?;
                Ok::<_, Error>(solver)
            });
            let start = coarse.fit();
            let seconds = clock.elapsed().as_secs_f64();
            let solver = solver
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (start, seconds, solver)
        });
        let start = start?;
        let mut solver = solver?;
        let interpolation = std::time::Instant::now();
        // π of the multilinear interpolant at every node (the coarse spline's value there)
        let grid = &self.problem.grid;
        let p = self.manifold().ambient_dim();
        let mut values = vec![0.0; grid.len() * p];
        start
            .grid()
            .interpolate_onto(start.grid_values(), p, grid, &mut values)?;
        project_onto(self.manifold(), &mut values);
        let coarse_seconds = fit_seconds + interpolation.elapsed().as_secs_f64();
        let mut report = solver.minimise(&mut values, self.options(), self.scale)?;
        report.timings.coarse_seconds = coarse_seconds;
        let r = start.report();
        report.free_iterations = r.free_iterations;
        report.coarse_iterations = r.coarse_iterations + r.iterations;
        Ok((values, report))
    }

    /// The problem on `coarse_grid`: a metric given per fine node is carried over by
    /// interpolating Ω; the coarse solution only starts this grid's iteration and differs from
    /// its minimiser by the discretisation error anyway, so it is solved to
    /// [`COARSE_TOLERANCE`] (and, with log-map differences, in at most
    /// [`COARSE_MAX_ITERATIONS`] steps).
    fn coarse_problem(&self, coarse_grid: &Grid) -> Result<Problem> {
        let problem = self.problem;
        let metric = match &problem.metric {
            Some(m) => Some(Arc::new(interpolate_metric(m, &problem.grid, coarse_grid)?)),
            None => None,
        };
        let o = &problem.options;
        Ok(Problem {
            grid: coarse_grid.clone(),
            metric,
            // the weight this fit resolved its smoothing to, on the same data
            weight: Some(self.data.c),
            smoothing: None,
            nodes_from_data: false,
            options: SolverOptions {
                tolerance: o.tolerance.max(COARSE_TOLERANCE),
                max_iterations: if problem.differences == Differences::LogMap {
                    o.max_iterations.min(COARSE_MAX_ITERATIONS)
                } else {
                    o.max_iterations
                },
                ..*o
            },
            ..problem.clone()
        })
    }
}

/// The metric `metric` of `grid` interpolated at the nodes of `coarse`.
fn interpolate_metric(metric: &Metric, grid: &Grid, coarse: &Grid) -> Result<Metric> {
    let omega = metric.values();
    let mut coarse_omega = Vec::with_capacity(coarse.len());
    for k in 0..coarse.len() {
        let st = grid
            .locate(&coarse.node(k))
            .map_err(|e| e.map_field(|_| Field::Metric(None)))?;
        coarse_omega.push(
            st.nodes
                .iter()
                .zip(&st.weights)
                .map(|(&j, &w)| w * omega[j])
                .sum(),
        );
    }
    Metric::from_values(coarse_omega)
}
