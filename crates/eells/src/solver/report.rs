//! What a solve reports: why it stopped, its history, where the time went.

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The largest change fell below the tolerance (or was predicted to): converged.
    Tolerance,
    /// `max_iterations` reached before the tolerance.
    MaxIterations,
    /// No step along the Newton or Gauss–Newton direction lowered the objective, and the
    /// gradient was not yet negligible.
    LineSearchFailed,
    /// Five steps in a row were cut by the line search or damped and changed the grid values by
    /// less than the tolerance, while the gradient was not negligible: the iteration stalled (on
    /// a mesh: at kinks of the polyhedral surface), it did not converge.
    Stalled,
    /// Newton met the tolerance, but neighbouring grid values of a curve (a 1-D domain) are
    /// more than a quarter turn apart ([`crate::Manifold::turn`]): a jump the grid does not
    /// resolve, whose energy the discretisation cannot be trusted with. Not converged: refine
    /// the grid.
    Unresolved,
}

impl StopReason {
    /// Short name for reports: `tolerance`, `max_iterations`, `line_search`, `stalled`,
    /// `unresolved`.
    pub fn as_str(&self) -> &'static str {
        match self {
            StopReason::Tolerance => "tolerance",
            StopReason::MaxIterations => "max_iterations",
            StopReason::LineSearchFailed => "line_search",
            StopReason::Stalled => "stalled",
            StopReason::Unresolved => "unresolved",
        }
    }

    /// Whether this stop means convergence.
    pub fn is_converged(&self) -> bool {
        *self == StopReason::Tolerance
    }
}

/// Which part of a solve is running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The free (Euclidean) solution, component by component.
    FreeSolution,
    /// The gradual approach to N ([`super::Init::Homotopy`]).
    Gradual,
    /// Newton iterations on N.
    Newton,
}

/// A progress report, passed to the callback of [`crate::Problem::on_progress`] after every
/// iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// What is running.
    pub stage: Stage,
    /// Iterations of this stage done so far ([`Stage::FreeSolution`]: components done, one
    /// report per component of the embedding).
    pub iteration: usize,
    /// Objective after the iteration (NaN in [`Stage::Gradual`], whose stages solve a changing
    /// quadratic problem and do not evaluate the objective; [`Stage::FreeSolution`]: that
    /// component's objective).
    pub objective: f64,
    /// Largest change of a grid value in the iteration.
    pub max_change: f64,
}

/// The progress callback type.
pub(crate) type ProgressFn = std::sync::Arc<dyn Fn(&Progress) + Send + Sync>;

/// One Newton iteration's record.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationLog {
    /// Objective after the step.
    pub objective: f64,
    /// Step length t chosen by the line search.
    pub step_length: f64,
    /// Largest change of a grid value.
    pub max_change: f64,
    /// Whether the exact Newton model was used (false: Gauss–Newton fallback).
    pub newton: bool,
    /// Max-norm of the tangent gradient at the start of the step.
    pub gradient_norm: f64,
    /// Achieved over predicted decrease of the step (1 where the decrease is negligible).
    pub ratio: f64,
}

/// How a grid's Newton systems were solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearPath {
    /// Sparse Cholesky factorisations, reused as CG preconditioners where that pays.
    #[default]
    Direct,
    /// Conjugate gradients preconditioned with the scalar factor of the free solution's matrix.
    Ambient,
    /// Conjugate gradients preconditioned with a geometric multigrid cycle.
    Multigrid,
}

impl LinearPath {
    /// `"direct"`, `"ambient"` or `"multigrid"`.
    pub fn as_str(&self) -> &'static str {
        match self {
            LinearPath::Direct => "direct",
            LinearPath::Ambient => "ambient",
            LinearPath::Multigrid => "multigrid",
        }
    }
}

/// Where the time of the Newton iteration on the finest grid went (wall-clock seconds), and the
/// size of its linear systems. Coarser grids of a coarse-to-fine start are summarised in
/// [`Timings::coarse_seconds`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Timings {
    /// Block pattern and symbolic Cholesky analysis (once per problem).
    pub setup: f64,
    /// Gradient and Hessian assembly, step regulariser included, all steps.
    pub assembly: f64,
    /// Numeric Cholesky factorisations, all steps (see `factorisations`).
    pub factorisation: f64,
    /// Triangular solves and conjugate gradients, all steps.
    pub solve: f64,
    /// Line searches (objective evaluations along the step), all steps.
    pub line_search: f64,
    /// Everything before this grid's Newton iteration: coarser grids, the free solution and the
    /// gradual approach. During a coarse-to-fine start this grid's solver is built on a second
    /// thread (`setup`, and on the ambient path its scalar factor), so those seconds overlap.
    pub coarse_seconds: f64,
    /// Scalar unknowns of one Newton system (tangent dimension × grid nodes).
    pub unknowns: usize,
    /// Stored values of its lower triangle.
    pub nnz: usize,
    /// Values of its Cholesky factor (on the ambient path: of the scalar factor; of the band's
    /// storage where it is banded).
    pub factor_nnz: usize,
    /// Whether that factor is banded (natural or folded node order, no symbolic analysis: the
    /// default on intervals and circles, see [`crate::solver::Ordering::Auto`]) rather than sparse.
    pub banded: bool,
    /// Linear systems factored (Newton and Gauss–Newton attempts), including a factorisation of
    /// the free solution that the Newton iteration took over (S¹ with log-map differences); its
    /// seconds are in `factorisation` and in `coarse_seconds` both.
    pub factorisations: usize,
    /// Steps solved inexactly by conjugate gradients.
    pub inexact_steps: usize,
    /// Conjugate-gradient iterations, all steps.
    pub cg_iterations: usize,
    /// Coarse levels of the multigrid hierarchy (0 off the multigrid path).
    pub multigrid_levels: usize,
    /// Unknowns of the multigrid's coarsest level (solved by Cholesky).
    pub multigrid_coarsest: usize,
    /// Multigrid setup (fine operator, Galerkin products, smoother, coarsest factorisation), all
    /// steps; included in `factorisation`.
    pub multigrid_setup: f64,
    /// Conjugate-gradient iterations of every multigrid- or ambient-preconditioned system, in
    /// order.
    pub cg_per_step: Vec<usize>,
    /// How this grid's Newton systems were solved.
    pub linear_path: LinearPath,
}

/// What the solver reports.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// Newton iterations on N (not counting the free solution).
    pub iterations: usize,
    /// Iterations of the free (Euclidean) solve that produced the initial guess.
    pub free_iterations: usize,
    /// Newton iterations spent on coarser grids (coarse-to-fine start).
    pub coarse_iterations: usize,
    /// Eells or harmonic energy of the result.
    pub energy: f64,
    /// Σ_i w_i d²(y_i, Ψ(x_i)) (without the weight C).
    pub misfit: f64,
    /// energy + C · misfit.
    pub objective: f64,
    /// Which stop applied.
    pub stop: StopReason,
    /// Max-norm of the tangent gradient at the result.
    pub gradient_norm: f64,
    /// Per-iteration history.
    pub history: Vec<IterationLog>,
    /// Where the time went.
    pub timings: Timings,
}

impl SolveReport {
    /// Whether the tolerance was met (the stop is [`StopReason::Tolerance`]).
    pub fn converged(&self) -> bool {
        self.stop.is_converged()
    }

    /// The report of independent component problems solved one after another: energies and
    /// misfits add up, iterations are the largest, the stop is the first non-converged one's.
    /// `None` for no reports.
    pub(crate) fn combine(reports: &[SolveReport]) -> Option<SolveReport> {
        let worst = reports
            .iter()
            .find(|r| !r.converged())
            .or(reports.first())?;
        let sum = |f: fn(&SolveReport) -> f64| reports.iter().map(f).sum::<f64>();
        let count = |f: fn(&SolveReport) -> usize| reports.iter().map(f).sum::<usize>();
        Some(SolveReport {
            iterations: reports.iter().map(|r| r.iterations).max().unwrap_or(0),
            free_iterations: 0,
            coarse_iterations: 0,
            energy: sum(|r| r.energy),
            misfit: sum(|r| r.misfit),
            objective: sum(|r| r.objective),
            stop: worst.stop,
            gradient_norm: reports.iter().map(|r| r.gradient_norm).fold(0.0, f64::max),
            history: worst.history.clone(),
            timings: Timings {
                setup: sum(|r| r.timings.setup),
                assembly: sum(|r| r.timings.assembly),
                factorisation: sum(|r| r.timings.factorisation),
                solve: sum(|r| r.timings.solve),
                line_search: sum(|r| r.timings.line_search),
                coarse_seconds: sum(|r| r.timings.coarse_seconds),
                factorisations: count(|r| r.timings.factorisations),
                inexact_steps: count(|r| r.timings.inexact_steps),
                cg_iterations: count(|r| r.timings.cg_iterations),
                multigrid_setup: sum(|r| r.timings.multigrid_setup),
                ..worst.timings.clone()
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(stop: StopReason, energy: f64, iterations: usize) -> SolveReport {
        SolveReport {
            iterations,
            free_iterations: 0,
            coarse_iterations: 0,
            energy,
            misfit: 1.0,
            objective: energy + 1.0,
            stop,
            gradient_norm: energy,
            history: Vec::new(),
            timings: Timings {
                factorisations: 1,
                ..Timings::default()
            },
        }
    }

    #[test]
    fn converged_is_the_tolerance_stop() {
        assert!(report(StopReason::Tolerance, 0.0, 1).converged());
        for stop in [
            StopReason::MaxIterations,
            StopReason::LineSearchFailed,
            StopReason::Stalled,
        ] {
            assert!(!report(stop, 0.0, 1).converged());
        }
    }

    #[test]
    fn combined_components_add_up_and_keep_the_failure() {
        let parts = [
            report(StopReason::Tolerance, 1.0, 2),
            report(StopReason::Stalled, 2.0, 5),
            report(StopReason::Tolerance, 3.0, 1),
        ];
        let all = SolveReport::combine(&parts).unwrap();
        assert_eq!(all.energy, 6.0);
        assert_eq!(all.misfit, 3.0);
        assert_eq!(all.iterations, 5);
        assert_eq!(all.gradient_norm, 3.0);
        assert_eq!(all.stop, StopReason::Stalled);
        assert_eq!(all.timings.factorisations, 3);
        assert!(SolveReport::combine(&[]).is_none());
    }
}
