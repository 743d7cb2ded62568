//! What a user may set about a solve: [`SolverOptions`] (stopping and the start) and its
//! [`AdvancedOptions`] (the step model, the linear algebra), validated once by
//! [`SolverOptions::validate`].

use super::tuning::{COARSEST_UNKNOWNS, HOMOTOPY_MU0, HOMOTOPY_STAGES, REUSE_MIN_UNKNOWNS};
use super::Ordering;
use crate::error::{Error, Field, Result};

/// Tuning of the solver; [`SolverOptions::default`] suits most problems.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Stop when the largest change of a grid value in one full Newton step (in the embedding,
    /// relative to max(1, largest |y| entry)) is below this, or is predicted to be in the next
    /// one under observed quadratic convergence. Default 1e-10.
    pub tolerance: f64,
    /// Stop after this many Newton iterations (reported as not converged). Default 100.
    pub max_iterations: usize,
    /// How the iteration is started. Default [`Init::Auto`].
    pub init: Init,
    /// The step model and the linear algebra; the defaults are what the benchmarks chose.
    pub advanced: AdvancedOptions,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            tolerance: 1e-10,
            max_iterations: 100,
            init: Init::Auto,
            advanced: AdvancedOptions::default(),
        }
    }
}

impl SolverOptions {
    /// Check every setting: a positive finite tolerance, a finite non-negative ridge, and a
    /// gradual approach with at least one stage from a positive finite weight.
    pub fn validate(&self) -> Result<()> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(Error::invalid(
                Field::Tolerance,
                "must be a positive number",
            ));
        }
        if !(self.advanced.ridge.is_finite() && self.advanced.ridge >= 0.0) {
            return Err(Error::invalid(
                Field::Ridge,
                "must be a non-negative number",
            ));
        }
        if let Init::Homotopy { mu0, .. } = self.init {
            if !(mu0.is_finite() && mu0 > 0.0) {
                return Err(Error::invalid(
                    Field::HomotopyWeight,
                    "must be a positive number",
                ));
            }
        }
        Ok(())
    }
}

/// Settings for experiments and comparisons. `#[non_exhaustive]`: start from
/// [`AdvancedOptions::default`] and change fields.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct AdvancedOptions {
    /// Step model, default exact Newton.
    pub step: StepModel,
    /// Relative weight of the step regulariser λ Σ_edges |u_a − u_b|² (λ = ridge × the mean
    /// diagonal). Default 1e-12.
    pub ridge: f64,
    /// Fill-reducing ordering of the sparse Cholesky factorisations. Default [`Ordering::Auto`].
    pub ordering: Ordering,
    /// Whether a Newton system may be solved inexactly with the previous factorisation as
    /// preconditioner. Default [`FactorReuse::Auto`].
    pub reuse_factorisation: FactorReuse,
    /// How the Newton systems are solved. Default [`LinearSolver::Auto`].
    pub linear_solver: LinearSolver,
}

impl Default for AdvancedOptions {
    fn default() -> Self {
        AdvancedOptions {
            step: StepModel::Newton,
            ridge: 1e-12,
            ordering: Ordering::Auto,
            reuse_factorisation: FactorReuse::Auto,
            linear_solver: LinearSolver::Auto,
        }
    }
}

impl AdvancedOptions {
    /// The same with step model `step`.
    pub fn with_step(self, step: StepModel) -> Self {
        AdvancedOptions { step, ..self }
    }

    /// The same with the step regulariser's relative weight `ridge`.
    pub fn with_ridge(self, ridge: f64) -> Self {
        AdvancedOptions { ridge, ..self }
    }

    /// The same with the fill-reducing `ordering`.
    pub fn with_ordering(self, ordering: Ordering) -> Self {
        AdvancedOptions { ordering, ..self }
    }

    /// The same with the factorisation reuse `reuse`.
    pub fn with_reuse_factorisation(self, reuse: FactorReuse) -> Self {
        AdvancedOptions {
            reuse_factorisation: reuse,
            ..self
        }
    }

    /// The same with the linear solver `linear_solver`.
    pub fn with_linear_solver(self, linear_solver: LinearSolver) -> Self {
        AdvancedOptions {
            linear_solver,
            ..self
        }
    }
}

/// How the Newton systems are built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StepModel {
    /// Exact Riemannian Newton step, Gauss–Newton where it is not positive definite (default).
    #[default]
    Newton,
    /// Gauss–Newton model with the exact gradient (linear convergence, same fixed point).
    GaussNewton,
    /// The paper's Algorithm 1 taken literally: tangent projector frozen within a step, so the
    /// gradient misses the dP term. Converges to a point that is **not** a minimiser on curved
    /// data; offered for comparison only.
    PaperFrozenProjector,
}

/// How the iteration is started.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Init {
    /// Chosen by the fit plan (default): on large grids into curved N the solution on a twice
    /// coarser grid, interpolated and projected (recursively); otherwise the projected free
    /// solution, or the gradual approach where that projection is ill-conditioned somewhere
    /// (values near the centre of a sphere, nearly singular matrices for SO(3)), which would
    /// otherwise fold the map. The rules and thresholds are those of `FitPlan`
    /// (`crate::problem`), documented in docs/decisions/.
    #[default]
    Auto,
    /// The free solution (N replaced by R^p) projected onto N — step 1 of Algorithm 1.
    FreeSolution,
    /// The paper's gradual approach (end of Sec. 3.2): from the free solution, a sequence of
    /// unconstrained problems with a penalty μ Σ_k dist²(Ψ_k, N) whose weight grows ×10 per
    /// stage from `mu0` (relative to the energy's scale), so Ψ moves to N gradually while
    /// keeping its energy low; then projection and Newton steps on N.
    Homotopy {
        /// Number of penalty stages.
        stages: usize,
        /// First penalty weight, relative to the mean diagonal of the energy's matrix.
        mu0: f64,
    },
}

impl Init {
    /// The gradual approach with the settings [`Init::Auto`] uses: 4 stages from μ₀ = 1e-4.
    pub const fn gradual() -> Self {
        Init::Homotopy {
            stages: HOMOTOPY_STAGES,
            mu0: HOMOTOPY_MU0,
        }
    }
}

/// Inexact Newton steps: after a full undamped Newton step, the next system is solved by
/// conjugate gradients preconditioned with the previous Cholesky factor (Eisenstat–Walker
/// forcing terms), and factored afresh only if that does not converge within a few iterations.
/// Same fixed point and the same stop test as exact steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FactorReuse {
    /// On systems of at least 10 000 unknowns, and at every size where the energy's blocks are
    /// constant (log-map terms, flat N), with at most 4 iterations (default).
    #[default]
    Auto,
    /// Factor every system.
    Never,
    /// Whenever the previous step allows it, whatever the cost (for tests and comparisons).
    Always,
}

impl FactorReuse {
    /// Whether factorisations may be reused on systems of `unknowns` unknowns (by size alone;
    /// constant energy blocks widen `Auto`).
    pub(crate) fn reuses(self, unknowns: usize) -> bool {
        self.reuses_from(unknowns, REUSE_MIN_UNKNOWNS)
    }

    /// The same rule with `auto_min` in place of the default size, for decisions that follow
    /// from reuse but were measured on their own (the coarse-start skip on S¹).
    pub(crate) fn reuses_from(self, size: usize, auto_min: usize) -> bool {
        match self {
            FactorReuse::Never => false,
            FactorReuse::Always => true,
            FactorReuse::Auto => size >= auto_min,
        }
    }
}

/// How the Newton systems are solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearSolver {
    /// The fit plan's choice (default): on boxes of more than 10 000 unknowns the multigrid
    /// path (a 3-D factorisation costs N² flops); else the ambient path on 2-D and 3-D grids of
    /// at least 150 000 nodes into N of tangent dimension ≥ 2 without boundary, direct
    /// otherwise (banded on intervals and circles; multigrid not on rectangles: it lost on
    /// photos, docs/decisions/).
    #[default]
    Auto,
    /// Sparse Cholesky factorisation (with [`FactorReuse`]).
    Direct,
    /// Conjugate gradients preconditioned with the ambient operator of the free solution's
    /// scalar matrix: one factorisation of the *scalar* matrix per grid serves every Newton step,
    /// where the direct path factors an m-block matrix of m³ times the flops. On N of tangent
    /// dimension ≥ 2 without boundary; elsewhere [`LinearSolver::Direct`].
    Ambient,
    /// Conjugate gradients preconditioned by a geometric multigrid cycle, inexact steps with
    /// Eisenstat–Walker forcing terms; direct on grids that cannot be coarsened or have at most
    /// [`MultigridOptions::coarsest_unknowns`] unknowns. Applies to every grid of a
    /// coarse-to-fine solve.
    Multigrid(MultigridOptions),
}

/// Interpolation of the multigrid prolongation along each axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Linear between the two neighbouring coarse nodes (order 2; default).
    #[default]
    Linear,
    /// Cubic Lagrange on the four nearest coarse nodes (order 4).
    Cubic,
}

/// Settings of the multigrid preconditioner ([`LinearSolver::Multigrid`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MultigridOptions {
    /// Coarsen until a level has at most this many unknowns (then solve it by Cholesky).
    /// Default 500 000: two grids on megapixel problems. On boxes at most 10 000, whatever is
    /// set: a 3-D factorisation costs O(N²) flops, so only a small coarsest level pays.
    pub coarsest_unknowns: usize,
    /// Gauss–Seidel sweeps before and after each coarse correction. Default 2.
    pub sweeps: usize,
    /// Coarse corrections per level: 1 is a V-cycle (default), 2 a W-cycle.
    pub cycle_index: usize,
    /// Interpolation order of the prolongation. Default linear.
    pub interpolation: Interpolation,
}

impl Default for MultigridOptions {
    fn default() -> Self {
        MultigridOptions {
            coarsest_unknowns: COARSEST_UNKNOWNS,
            sweeps: 2,
            cycle_index: 1,
            interpolation: Interpolation::Linear,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_setting() {
        let ok = SolverOptions::default();
        assert!(ok.validate().is_ok());
        for (options, field) in [
            (
                SolverOptions {
                    tolerance: 0.0,
                    ..ok
                },
                "tolerance",
            ),
            (
                SolverOptions {
                    tolerance: f64::NAN,
                    ..ok
                },
                "tolerance",
            ),
            (
                SolverOptions {
                    init: Init::Homotopy {
                        stages: 2,
                        mu0: -1.0,
                    },
                    ..ok
                },
                "init.mu0",
            ),
        ] {
            match options.validate() {
                Err(Error::Invalid { field: f, .. }) => assert_eq!(f.to_string(), field),
                other => panic!("{other:?}"),
            }
        }
        let mut bad_ridge = ok;
        bad_ridge.advanced.ridge = -1.0;
        assert!(bad_ridge.validate().is_err());
    }

    #[test]
    fn reuse_follows_size_only_for_auto() {
        assert!(!FactorReuse::Auto.reuses(REUSE_MIN_UNKNOWNS - 1));
        assert!(FactorReuse::Auto.reuses(REUSE_MIN_UNKNOWNS));
        assert!(FactorReuse::Always.reuses(1));
        assert!(!FactorReuse::Never.reuses(usize::MAX));
    }
}
