//! The Newton iteration on N (Algorithm 1 with the exact Riemannian step): assemble, solve,
//! search along the retraction, decide whether to stop. Its parts are small units: the line
//! search, the damping, the stop rule, the forcing terms and the boundary constraints.

mod boundary;
mod damping;
mod forcing;
mod line_search;
mod stopping;

pub(crate) use line_search::Retraction;

use damping::Damping;
use forcing::{confirmation_forcing, forcing_term};
use line_search::{backtrack, decrease_ratio};
use stopping::{StepRecord, StopRule};

use super::assembly::Shifts;
use super::geometry::Geometry;
use super::observer::LinearSystem;
use super::path::Request;
use super::setup::Solver;
use super::tuning::{AMBIENT_FORCING, FIRST_FORCING, FIRST_STEP_RIDGE};
use super::{
    FactorReuse, IterationLog, Progress, SolveReport, SolverOptions, StepModel, StopReason, Timings,
};
use crate::error::Result;

/// The iteration's state between steps.
struct Iteration<'o> {
    options: &'o SolverOptions,
    timings: Timings,
    buf: Buffers,
    /// What the last system solved recorded.
    record: SystemRecord,
    /// Objective at the current iterate, and at the start.
    f0: f64,
    f_start: f64,
    iterations: usize,
    history: Vec<IterationLog>,
    damping: Damping,
    stop: StopRule,
    /// Achieved over predicted decrease of the last step that found one.
    ratio: f64,
    /// Gradient 2-norm at the start of the last system (for the forcing term).
    last_gnorm: f64,
    /// Whether the first system may take an adopted factorisation as preconditioner.
    inherited: bool,
}

/// What one attempt at a step gave.
enum Attempt {
    /// The model's step is below the tolerance: converged, nothing taken.
    Converged,
    /// A step was taken to `trial`.
    Step(Taken),
    /// No model gave a descent step that the line search accepted.
    Failed,
}

/// An accepted step.
struct Taken {
    t: f64,
    objective: f64,
    change: f64,
    newton: bool,
}

/// What the iteration records of the last system solved.
#[derive(Default)]
struct SystemRecord {
    /// Max-norm of the tangent gradient.
    gradient: f64,
    /// Whether it was solved to the loosened confirmation forcing.
    loosened: bool,
}

/// Working arrays of the iteration.
struct Buffers {
    values: Vec<f64>,
    grad: Vec<f64>,
    trial: Vec<f64>,
}

impl Solver<'_> {
    /// Run Newton iterations from `psi` (on N), in place; `scale` is max(1, largest |y|).
    pub fn minimise(
        &mut self,
        psi: &mut [f64],
        options: &SolverOptions,
        scale: f64,
    ) -> Result<SolveReport> {
        let mut timings = self.start_timings(options)?;
        let inherited = self.path.direct_mut().and_then(|d| d.take_inherited());
        if let Some(seconds) = inherited {
            timings.factorisations += 1;
            timings.factorisation += seconds;
        }
        let f0 = self.system.objective(psi);
        let buf = Buffers {
            values: vec![0.0; self.system.pattern.nnz()],
            grad: vec![0.0; self.system.nodes() * self.system.manifold.dim()],
            trial: vec![0.0; psi.len()],
        };
        let mut it = Iteration {
            options,
            timings,
            buf,
            record: SystemRecord::default(),
            f0,
            f_start: f0,
            iterations: 0,
            history: Vec::new(),
            damping: Damping::default(),
            stop: StopRule::new(options.tolerance * scale)
                .for_quadratic(self.system.manifold.is_affine()),
            ratio: 1.0,
            last_gnorm: f64::INFINITY,
            inherited: inherited.is_some(),
        };
        let (_, m) = self.system.dims();
        // the last iterate's tangent bases, which the next ones are turned towards where a
        // factorisation may be reused (see `Geometry::compute_aligned`)
        let align = m == 2
            && options
                .advanced
                .reuse_factorisation
                .reuses(self.system.pattern.dim());
        let mut previous_basis: Option<Vec<f64>> = None;
        let mut stop = StopReason::MaxIterations;
        while it.iterations < options.max_iterations {
            let clock = std::time::Instant::now();
            let geo = Geometry::compute_aligned(
                self.system.manifold,
                psi,
                self.system.nodes(),
                options.advanced.step == StepModel::Newton,
                previous_basis.as_deref(),
            );
            it.timings.assembly += clock.elapsed().as_secs_f64();
            it.record = SystemRecord::default();
            let attempt = self.attempt(psi, &geo, &mut it)?;
            if let Some(s) = self.accept(attempt, psi, &mut it) {
                stop = s;
                break;
            }
            if align {
                previous_basis = Some(geo.basis);
            }
        }
        Ok(self.report(psi, stop, it))
    }

    /// The timings at the start of a minimisation: setup, the system's size, and the factors
    /// computed before it (the ambient path's scalar factor, counted once).
    fn start_timings(&mut self, options: &SolverOptions) -> Result<Timings> {
        self.ensure_ambient_factor(options.advanced.ridge.max(FIRST_STEP_RIDGE))?;
        let mut timings = Timings {
            setup: self.setup_seconds,
            unknowns: self.system.pattern.dim(),
            nnz: self.system.pattern.nnz(),
            factor_nnz: self.path.direct_mut().map_or(0, |d| d.factor_len()),
            banded: self.path.direct_mut().is_some_and(|d| d.is_banded()),
            linear_path: self.path.kind(),
            ..Timings::default()
        };
        if let super::path::SystemPath::Ambient(ambient) = &mut self.path {
            timings.factor_nnz = ambient.factor_len();
            timings.banded = ambient.is_banded();
            if let Some(pending) = ambient.take_pending() {
                timings.setup += pending.setup;
                timings.factorisations += 1;
                timings.factorisation += pending.factorisation;
            }
        }
        Ok(timings)
    }

    /// One step: assemble and solve the Newton system (falling back to Gauss–Newton where it
    /// is not positive definite or gives no descent), then search along it.
    fn attempt(&mut self, psi: &[f64], geo: &Geometry, it: &mut Iteration) -> Result<Attempt> {
        let models: &[StepModel] = match it.options.advanced.step {
            StepModel::Newton => &[StepModel::Newton, StepModel::GaussNewton],
            StepModel::GaussNewton => &[StepModel::GaussNewton],
            StepModel::PaperFrozenProjector => &[StepModel::PaperFrozenProjector],
        };
        for &model in models {
            let Some(delta) = self.solve_system(psi, geo, model, it)? else {
                continue;
            };
            let slope: f64 = it.buf.grad.iter().zip(&delta).map(|(g, d)| g * d).sum();
            if slope.is_nan() || slope >= 0.0 {
                continue;
            }
            let step = ambient_step(geo, &delta, self.system.dims(), psi.len());
            let step_max = step.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if step_max < it.stop.threshold() && it.damping.is_off() {
                return Ok(Attempt::Converged);
            }
            let clock = std::time::Instant::now();
            let trial = &mut it.buf.trial;
            let found = backtrack(it.f0, slope, |t| {
                let (man, retraction) = (self.system.manifold, self.retraction);
                retraction.apply(man, psi, &step, t, trial);
                self.system.objective(trial)
            });
            it.timings.line_search += clock.elapsed().as_secs_f64();
            if let Some((t, f)) = found {
                let change = psi
                    .iter()
                    .zip(&it.buf.trial)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                it.ratio = decrease_ratio(it.f0, f, t, slope);
                return Ok(Attempt::Step(Taken {
                    t,
                    objective: f,
                    change,
                    newton: model == StepModel::Newton,
                }));
            }
        }
        Ok(Attempt::Failed)
    }

    /// Assemble the system of `model` at `psi`, regularise it and solve for the step δ in
    /// tangent coordinates; `None` if it is not positive definite. Leaves the gradient in
    /// `buf.grad`.
    fn solve_system(
        &mut self,
        psi: &[f64],
        geo: &Geometry,
        model: StepModel,
        it: &mut Iteration,
    ) -> Result<Option<Vec<f64>>> {
        let clock = std::time::Instant::now();
        let options = it.options;
        let request = self.request(psi, geo, model, it);
        let buf = &mut it.buf;
        let mut delta: Vec<f64> = buf.grad.iter().map(|g| -g).collect();
        // The very first step decides the directions the objective leaves free: a stronger
        // regulariser there keeps round-off out of them.
        let ridge = if it.iterations == 0 {
            options.advanced.ridge.max(FIRST_STEP_RIDGE)
        } else {
            options.advanced.ridge
        };
        let shifts = Shifts {
            ridge,
            damping: it.damping.value(),
        };
        self.system.regularise(geo, &mut buf.values, shifts);
        let observed_rhs = self.observer.is_some().then(|| delta.clone());
        let outcome = self.path.solve(
            &self.system,
            geo,
            &buf.values,
            &mut delta,
            request,
            &mut it.timings,
        )?;
        if let Some(rhs) = observed_rhs {
            self.observe(&buf.values, &rhs, outcome.solved.then_some(&delta[..]));
        }
        let seconds = outcome.seconds;
        let timings = &mut it.timings;
        timings.assembly += clock.elapsed().as_secs_f64() - seconds.factor - seconds.solve;
        timings.factorisation += seconds.factor;
        timings.solve += seconds.solve;
        Ok(outcome.solved.then_some(delta))
    }

    /// Assemble the gradient (into `it.buf.grad`) and the matrix (into `it.buf.values`) of
    /// `model` at `psi`, with the boundary constraints; then decide how accurately the system is
    /// solved and whether the held factorisation may serve as its preconditioner (only after a
    /// full undamped step, where the matrix moved by O(step)). Records the gradient's norms.
    fn request(
        &mut self,
        psi: &[f64],
        geo: &Geometry,
        model: StepModel,
        it: &mut Iteration,
    ) -> Request {
        let buf = &mut it.buf;
        buf.values.iter_mut().for_each(|v| *v = 0.0);
        buf.grad.iter_mut().for_each(|v| *v = 0.0);
        self.energy_blocks.assemble_system(
            &self.system,
            psi,
            geo,
            model,
            &mut buf.values,
            &mut buf.grad,
        );
        self.system
            .constrain_boundary(geo, &mut buf.grad, Some(&mut buf.values));
        let (grad, record, options) = (&buf.grad, &mut it.record, it.options);
        let gnorm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
        record.gradient = grad.iter().fold(0.0f64, |a, g| a.max(g.abs()));
        let first = it.iterations == 0;
        let undamped = it.damping.is_off();
        let ew = forcing_term(gnorm, it.last_gnorm);
        let near = confirmation_forcing(ew, it.stop.predicted(), it.stop.threshold());
        record.loosened = !first && undamped && near > ew;
        it.last_gnorm = gnorm;
        let reuse_option = options.advanced.reuse_factorisation;
        let reuse = (reuse_option != FactorReuse::Never
            && undamped
            && ((!first && it.stop.last_full()) || (first && it.inherited)))
            .then_some(if first { FIRST_FORCING } else { near });
        let forcing = if !first && undamped {
            near
        } else if first && self.path.is_krylov() {
            AMBIENT_FORCING
        } else {
            FIRST_FORCING
        };
        Request {
            reuse,
            reuse_always: reuse_option == FactorReuse::Always,
            forcing,
            first_undamped: first && undamped,
            keep_first: first && reuse_option != FactorReuse::Never,
        }
    }

    /// Hand the first system and its solution to the observer, once.
    fn observe(&mut self, values: &[f64], rhs: &[f64], solution: Option<&[f64]>) {
        if let Some(observer) = self.observer.take() {
            let symbolic = self.system.pattern.symbolic();
            observer(&LinearSystem {
                unknowns: symbolic.nrows(),
                col_ptr: symbolic.col_ptr(),
                row_idx: symbolic.row_idx(),
                values,
                rhs,
                solution,
            });
        }
    }

    /// Take an attempt's step into `psi` and update the damping and the stop rule; `Some` if
    /// the iteration stops.
    fn accept(&self, attempt: Attempt, psi: &mut [f64], it: &mut Iteration) -> Option<StopReason> {
        let step_damped = !it.damping.is_off();
        let taken = match attempt {
            Attempt::Converged => return Some(StopReason::Tolerance),
            Attempt::Failed => return Some(StopReason::LineSearchFailed),
            Attempt::Step(taken) => taken,
        };
        it.damping.update(taken.t, it.ratio);
        psi.copy_from_slice(&it.buf.trial);
        let previous_objective = it.f0;
        it.f0 = taken.objective;
        it.iterations += 1;
        it.history.push(IterationLog {
            objective: taken.objective,
            step_length: taken.t,
            max_change: taken.change,
            newton: taken.newton,
            gradient_norm: it.record.gradient,
            ratio: it.ratio,
        });
        if let Some((callback, stage)) = &self.progress {
            callback(&Progress {
                stage: *stage,
                iteration: it.iterations,
                objective: taken.objective,
                max_change: taken.change,
            });
        }
        it.stop.after_step(StepRecord {
            t: taken.t,
            change: taken.change,
            newton: taken.newton,
            damped: step_damped,
            next_damped: !it.damping.is_off(),
            loosened: it.record.loosened,
            previous_objective,
        })
    }

    /// The report at the final iterate.
    fn report(&self, psi: &[f64], stop: StopReason, it: Iteration) -> SolveReport {
        let (energy, misfit) = self.evaluate(psi);
        let gradient_norm = self.gradient_norm(psi);
        let objective = energy + self.system.data.c * misfit;
        let stop = it
            .stop
            .finalise(stop, gradient_norm, objective, it.f_start, it.f0);
        SolveReport {
            iterations: it.iterations,
            free_iterations: 0,
            coarse_iterations: 0,
            energy,
            misfit,
            objective,
            stop,
            gradient_norm,
            history: it.history,
            timings: it.timings,
        }
    }
}

/// The ambient step u_j = B_j δ_j of tangent coordinates δ (m per node), p per node.
fn ambient_step(geo: &Geometry, delta: &[f64], (p, m): (usize, usize), len: usize) -> Vec<f64> {
    let mut step = vec![0.0; len];
    for (j, u) in step.chunks_mut(p).enumerate() {
        let b = geo.basis(j, p, m);
        for (i, ui) in u.iter_mut().enumerate() {
            *ui = (0..m).map(|a| b[i * m + a] * delta[j * m + a]).sum();
        }
    }
    step
}

#[cfg(test)]
mod tests {
    use crate::solver::LinearPath;

    #[test]
    fn linear_paths_have_report_names() {
        assert_eq!(LinearPath::Direct.as_str(), "direct");
        assert_eq!(LinearPath::Ambient.as_str(), "ambient");
        assert_eq!(LinearPath::Multigrid.as_str(), "multigrid");
    }
}
