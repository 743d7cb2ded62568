//! The free solution (N replaced by R^p), and the Newton iteration on N that starts from it.
//!
//! The free problem's energy and data term do not couple the p components (the paper's remark
//! at the end of Sec. 3.2): it is p scalar problems with one matrix, far cheaper than one
//! p-block system (p = 9 for SO(3)), and on affine N it is the answer. On curved N it is only a
//! starting guess, solved exactly once, moved to N gradually where its projection would be
//! ill-conditioned, then projected.

use super::jumps::project_start;
use super::plan::{retraction, FitPlan, Gradual, Handover, Start};
use super::Fit;
use crate::error::{Error, Result};
use crate::manifold::{Euclidean, Manifold};
use crate::solver::setup::Solver;
use crate::solver::{homotopy, DataTerm, Progress, SolveReport, SolverOptions, Stage, Stages};

/// The real line, the manifold of each component of the free solution.
pub(super) static SCALAR: Euclidean = Euclidean::new(1);

impl Fit<'_> {
    /// The fit from the free solution: the free solution itself on affine N, else the Newton
    /// iteration on N from it (`plan.start` is [`Start::FreeIsSolution`] or [`Start::Free`]).
    pub(super) fn fit_from_free_solution(&self, plan: &FitPlan) -> Result<(Vec<f64>, SolveReport)> {
        let clock = std::time::Instant::now();
        let man = self.manifold();
        let p = man.ambient_dim();
        let components: Vec<DataTerm> = (0..p)
            .map(|c| {
                self.data
                    .with_targets(self.data.y.iter().skip(c).step_by(p).copied().collect())
            })
            .collect();
        let (mut values, free_report, free) = self.free_solution(&components)?;
        let Start::Free { handover, gradual } = plan.start else {
            // affine N: the free solution is the spline
            let free_iterations = free_report.iterations;
            let report = SolveReport {
                free_iterations,
                ..free_report
            };
            return Ok((values, report));
        };
        let free_seconds = clock.elapsed().as_secs_f64();
        let mut solver = match handover {
            Handover::AmbientPreconditioner => {
                let mut s = self.newton_solver(plan)?;
                s.precondition_with(free);
                s
            }
            Handover::Nothing => self.newton_solver(plan)?,
            Handover::Factorisation => match free.adopt(man, &self.data, plan.retraction) {
                Some(mut s) => {
                    s.set_progress(self.problem.progress.clone(), Stage::Newton);
                    s
                }
                None => self.newton_solver(plan)?,
            },
        };
        if let Some(stages) = self.gradual_stages(gradual, &values) {
            let progress = self.problem.progress.as_ref();
            let grid = &self.problem.grid;
            homotopy(
                grid,
                man,
                self.terms(),
                &self.data,
                &mut values,
                stages,
                progress,
            )?;
        }
        project_start(man, &self.problem.grid, &mut values);
        let mut report = solver.minimise(&mut values, self.options(), self.scale)?;
        report.timings.coarse_seconds = free_seconds;
        report.free_iterations = free_report.iterations;
        Ok((values, report))
    }

    /// The free solution of the data `components` (one scalar problem each, one solver): the
    /// grid values (p per node), the combined report and the solver, whose factorisation the
    /// Newton iteration may take over. On curved N one exact solve of each quadratic problem
    /// suffices; on affine N each is refined to the tolerance.
    fn free_solution<'s>(
        &'s self,
        components: &'s [DataTerm],
    ) -> Result<(Vec<f64>, SolveReport, Solver<'s>)> {
        let man = self.manifold();
        let (nodes, p) = (self.problem.grid.len(), man.ambient_dim());
        let o = self.options();
        let mut options = SolverOptions {
            max_iterations: if man.is_affine() {
                o.max_iterations.max(1)
            } else {
                1
            },
            ..*o
        };
        options.advanced.step = crate::solver::StepModel::Newton;
        let problem = self.problem;
        let free_retraction =
            retraction(&problem.grid, &SCALAR, problem.energy, problem.differences);
        let mut free = self.solver(&SCALAR, &components[0], free_retraction)?;
        let mut values = vec![0.0; nodes * p];
        let mut column = vec![0.0; nodes];
        let mut reports = Vec::with_capacity(p);
        for (c, comp) in components.iter().enumerate() {
            free.set_data(comp);
            column.iter_mut().for_each(|v| *v = 0.0);
            let r = free.minimise(&mut column, &options, self.scale)?;
            for (k, v) in column.iter().enumerate() {
                values[k * p + c] = *v;
            }
            if let Some(callback) = &problem.progress {
                callback(&Progress {
                    stage: Stage::FreeSolution,
                    iteration: c + 1,
                    objective: r.objective,
                    max_change: r.history.last().map_or(0.0, |h| h.max_change),
                });
            }
            reports.push(r);
        }
        let report = SolveReport::combine(&reports)
            .ok_or_else(|| Error::Numerical("a manifold without coordinates".into()))?;
        Ok((values, report, free))
    }

    /// The stages of the gradual approach, if it runs on the free solution `values`.
    fn gradual_stages(&self, gradual: Gradual, values: &[f64]) -> Option<Stages> {
        match gradual {
            Gradual::Never => None,
            Gradual::Always { stages, mu0 } => Some(Stages { count: stages, mu0 }),
            Gradual::IfStretched {
                stretch,
                stages,
                mu0,
            } => (projection_stretch(self.manifold(), values) > stretch)
                .then_some(Stages { count: stages, mu0 }),
        }
    }
}

/// How much the projection magnifies near `values` (p per node): the largest RMS singular value
/// of Dπ over the nodes (1/|z| on a sphere).
fn projection_stretch(man: &dyn Manifold, values: &[f64]) -> f64 {
    let p = man.ambient_dim();
    let n = man.dim() as f64;
    let mut jac = vec![0.0; p * p];
    values
        .chunks(p)
        .map(|x| {
            man.project_jacobian(x, &mut jac);
            (jac.iter().map(|v| v * v).sum::<f64>() / n).sqrt()
        })
        .fold(0.0, f64::max)
}
