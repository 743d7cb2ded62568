//! Minimising the discrete objective (4): Algorithm 1 with an exact Riemannian Newton step.
//!
//! The objective over grid values Ψ_k ∈ N is
//!
//! f(Ψ) = Σ_t w_t |P(Ψ_{c_t}) r_t|² + C Σ_i d²(π(Σ_j s_ij Ψ_j), y_i),   r_t = Σ_j c_tj Ψ_j
//!
//! (see [`crate::energy`]). As in Algorithm 1 we start from the free (Euclidean, N = R^p)
//! solution projected onto N, and improve it by steps that stay on N: every node moves along
//! its tangent space, Ψ_j ← π(Ψ_j + t B_j ξ_j), with B_j an orthonormal tangent basis, so the
//! unknowns are dim N numbers per node and each linear system is symmetric positive definite
//! (no Lagrange multipliers, no ridge-regularised KKT system as in eq. 6).
//!
//! **Why not the paper's step.** Algorithm 1 freezes the tangent projector P within a step. The
//! energy's true derivative also contains the derivative of P(Ψ_c) with respect to Ψ_c, the
//! term ⟨r, dP\[u\] r⟩ = 2⟨r, Π(u, P r)⟩ with the second fundamental form Π (Appendix C). On
//! curved, non-geodesic data this term does not vanish, so the frozen scheme's fixed point is
//! not a stationary point of (4). Here the step is the Newton step of the exact second-order
//! expansion of f along the retraction. With u_j = B_j ξ_j, ρ = P r, and Ψ_j(ξ) = Ψ_j + u_j +
//! ½Π_j(u_j, u_j) + O(ξ³), one stencil term expands to
//!
//! w|P r|² + w[2 Σ_j c_j ⟨ρ, u_j⟩ + ⟨r, dP\[u_c\] r⟩]
//!   + w[|P δr|² + Σ_j c_j ⟨ρ, Π_j(u_j, u_j)⟩ + 2⟨r, dP\[u_c\] δr⟩ + ½⟨r, d²P\[u_c, u_c\] r⟩],
//!
//! δr = Σ_j c_j u_j, and the data terms expand with Dπ at the interpolated point, the
//! Riemannian Hessian of d², and the retraction's Π. Only the second derivative of π at the
//! (off-N, by O(h²)) interpolated point is left out of the data Hessian, which affects the rate,
//! not the fixed point. Where that Hessian is not positive definite (far from a minimum) the step
//! falls back to the Gauss–Newton model (its first quadratic term, and the identity for the
//! distance Hessian), which always is; both use the exact gradient, so every fixed point is a
//! stationary point of f — the tests check the tangent gradient by finite differences.
//!
//! **Regularisation.** A tiny multiple λ of the graph Laplacian of the step, λ Σ_edges |u_a −
//! u_b|² with λ = 1e-12 · mean diagonal, is added to every system: it makes the system definite
//! when the data leave directions free (a single marker, markers on one line of a rectangle) and
//! selects the smoothest step among equal ones (so a single marker gives a constant map, not
//! some other zero-energy geodesic map through it). The Laplacian's own null space, a step
//! that is the same vector at every node, is fixed by the data term, which needs at least one
//! datum. It damps only the *step*, not the objective,
//! so the iteration still converges to an exact stationary point.
//!
//! **Line search.** Backtracking (Armijo, factor ½) on the true objective after projecting back
//! onto N, as in step 6 of Algorithm 1 — or, for log-map terms on N with a parallel frame, along
//! the exponential map Ψ_j ← exp_{Ψ_j}(t B_j ξ_j): their objective is quadratic in chart
//! coordinates (the angle on S¹) away from wraps, so the Newton step lands where its model
//! says, while along the projection the angle moves by atan of the step, at most π/2 (both
//! retractions agree to second order, so the Newton matrix is the same). The iteration stops when the largest change of a grid
//! value in a full, undamped step is below the tolerance, or when, after two full Newton steps
//! whose changes fell by at least 100×, the quadratic model predicts the next change (K·change²,
//! K measured from the two steps) below a tenth of it. A small change from a step that the line
//! search or the damping cut says nothing about convergence: after [`STALL_STEPS`] of them in a
//! row the iteration stops as [`StopReason::Stalled`] (meshes, at kinks of the polyhedral
//! surface). When the search has to cut a step below ¼, the next system gets
//! a Levenberg–Marquardt damping μ·(mean diagonal)·I (μ from 1e-6, ×10 after a cut step or one
//! that achieved less than ¼ of the model's predicted decrease, ÷10 after a full step that
//! achieved more than ¾): far from the solution (keys nearly half a turn apart, whose projected free solution
//! jumps) the model is trusted only nearby, and damped steps get there in far fewer
//! iterations than ever shorter line-search steps. Damping too acts on the step only.

pub mod block_sparse;
pub mod export;
pub mod linear;
pub mod multigrid;
pub mod ordering;

pub use ordering::Ordering;

use crate::domain::Grid;
use crate::energy::{Terms, NO_CENTER};
use crate::error::{Error, Result};
use crate::manifold::Manifold;
use linear::{BlockPattern, Cholesky, SingleFactor};
pub use multigrid::{Interpolation, MultigridOptions};
use rayon::prelude::*;

/// Regulariser of the first step: with λ/|A| = 1e-8 a direction the objective leaves free is
/// resolved to about 1e-16 · 1e8 = 1e-8, while the bias it puts on the determined directions is
/// removed by the following steps, which use [`SolverOptions::ridge`].
const FIRST_STEP_RIDGE: f64 = 1e-8;

/// Magnification of the projection (RMS singular value of Dπ; 1/|z| on a sphere) beyond which
/// [`Init::Auto`] approaches N gradually.
pub const AUTO_HOMOTOPY_STRETCH: f64 = 2.0;

/// Energy terms below which assembly runs on one thread (about 3 000 grid nodes in 2-D).
const PARALLEL_ASSEMBLY_TERMS: usize = 10_000;

/// Stencils with fewer entries than this are assembled in closed form on spheres
/// (`Solver::sphere_term`, fixed-size scratch); 2-D stencils hold at most 9.
const SPHERE_TERM_MAX: usize = 16;

/// Most conjugate-gradient iterations of an inexact step preconditioned by the previous
/// factorisation before the matrix is factored afresh ([`FactorReuse::Always`]).
pub const REUSE_MAX_CG: usize = 8;

/// The same for [`FactorReuse::Auto`]. One iteration costs a product with A and a pair of
/// triangular solves; measured on this machine a pair of solves costs about 1/6 (2.7k nodes) to
/// 1/10 (1000², 221 M factor values) of a numeric factorisation, so 4 iterations stay below one
/// factorisation. After a coarse-to-fine start 1–3 iterations reach the forcing term.
pub const REUSE_AUTO_CG: usize = 4;

/// [`FactorReuse::Auto`] reuses factorisations on systems of at least this many unknowns: below
/// it the early Newton steps are large, the previous factor is a poor preconditioner (2.7k-node
/// square: 9 iterations per step) and a factorisation costs milliseconds. Not a limit where the
/// energy's blocks are constant (log-map terms, flat N): there successive matrices differ by
/// the data blocks only, and the kept factor is a near-exact preconditioner at every size.
/// Lowered from 20 000: the 14k-node hue image with the paper's embedded stencils then factors
/// once on its grid instead of three times (5 CG iterations in its 2 later systems), 108–118 →
/// 94–99 ms (fastest of 21 runs, three interleaved pairs, `ALWAYS=1 cargo run --release
/// --example profile_fit -- hue 133 100 266` against the default).
pub const REUSE_MIN_UNKNOWNS: usize = 10_000;

/// Consecutive cut (or damped) steps with a change below the tolerance after which the
/// iteration stops as [`StopReason::Stalled`]. Each such step still lowered the objective;
/// 5 gives a model that the damping has shrunk five times over (×10 each) the chance to
/// recover before the fit is reported as not converged.
pub const STALL_STEPS: usize = 5;

/// [`LinearSolver::Auto`] uses multigrid-preconditioned conjugate gradients on systems of at
/// least this many unknowns (where a hierarchy exists), a direct factorisation below; `None`:
/// always direct. Set by measurement (`eells bench --linear-solver direct|multigrid`, README
/// Performance section): multigrid was not faster at any measured size, so `Auto` never
/// selects it. Whole fit, CPU seconds, direct vs multigrid (default options): 1000² → S¹
/// 12.9–14.5 vs 13.9–14.3 (a tie), 1000² → S² 99 vs 104; two grids at 500² → S¹ 2.9 vs 3.2,
/// 300² → S² 3.1 vs 3.8. [`LinearSolver::Multigrid`] needs less memory (1000² → S¹ 1.8 vs
/// 2.6 GiB peak, 1000² → S² 4.4 vs 8.5 GiB). Measured again in the fifth session of
/// 2026-12-17, after the coarsest level was ordered by nested dissection and rounded to single
/// precision and the first system solved to [`AMBIENT_FORCING`]: on the smooth synthetic hue
/// field (`profile_fit hue 1000 1000 20000`, 2 interleaved runs each) multigrid is now faster,
/// 12.4–13.8 s against 18.8–19.6 s with log-map differences and 13.2–18.0 s against 16.0–18.2 s
/// with embedded ones; but on a photo it is not: the 512² astronaut upscaled to 1000²
/// (`eells compress --keep 0.025`, then `eells decompress`) took 47.8 s against 18.4 s with the
/// edge metric (`s1-edges`) and 45.5 s against 16.1 s without (`s1`). A photo's hue takes
/// many Newton steps, each of which the direct path solves with its one factorisation, so
/// `Auto` stays direct; multigrid is the choice for smooth fields and for memory.
pub const MULTIGRID_MIN_UNKNOWNS: Option<usize> = None;

/// [`LinearSolver::Auto`] solves the Newton systems with the ambient preconditioner
/// ([`LinearSolver::Ambient`]) on grids of at least this many nodes, where N has tangent
/// dimension ≥ 2 and no boundary. Set by measurement, see the README's Performance section.
pub const AMBIENT_MIN_NODES: usize = 150_000;

/// Most conjugate-gradient iterations of a multigrid-preconditioned Newton step. If the
/// forcing term is not met by then, the iterate is used anyway: every conjugate-gradient
/// iterate from zero is a descent direction (bᵀx_k = x_kᵀAx_k > 0), the line search decides.
pub const MULTIGRID_MAX_CG: usize = 60;

/// Smallest relative residual asked of an inexact Newton step. The step then carries a relative
/// error of about 1e-9, below the default tolerance (1e-10 on changes) for any step shorter
/// than 0.1, so the iteration still ends at the tolerance. It was 1e-12: on the 1000² → S²
/// square the second image-grid step reached 3.2e-10 in the 4 conjugate-gradient iterations
/// it may spend with the previous factorisation and was factored afresh (19 s of 67).
pub const MIN_FORCING: f64 = 1e-9;

/// Smallest relative residual asked of a multigrid-preconditioned step. Near the minimiser
/// the Eisenstat–Walker forcing term falls like the squared ratio of successive gradient
/// norms, tightest on the last system, whose step is only compared with the tolerance; inexact
/// Newton with η ≤ 1e-6 still gains six digits per step. Measured on the 300² → S² square
/// (two grids, hierarchy rebuilt per system): CG iterations per system 2, 10, 11, 4 with the
/// floor against 2, 11, 19, 4 without, the same 3 Newton steps.
pub const MULTIGRID_MIN_FORCING: f64 = 1e-6;

/// Smallest relative residual asked of a system on the ambient path
/// ([`LinearSolver::Ambient`]), and the one asked of a grid's first system there. Each order
/// of magnitude costs about two conjugate-gradient iterations. The first system is not solved
/// to [`FIRST_FORCING`] as elsewhere: from a coarse-to-fine start, one iteration removes the
/// interpolation's high-frequency error and meets 1e-3, but the smooth error is left for a
/// second full solve and one more assembly. Measured on the 1000² square → S² (fine grid):
/// CG iterations per system 1, 11, 12, 3 (4 assemblies) with 1e-3 first, 7, 12, 8 (3
/// assemblies) with 1e-6. The multigrid path ([`LinearSolver::Multigrid`]) solves a grid's
/// first system to it too, for the same reason: on the 1000² hue grid → S¹ with log-map
/// differences (`profile_fit hue 1000 1000 20000`, `SOLVER=multigrid LOGMAP=1`) CG iterations
/// per system 1, 8, 9 (3 assemblies, 13.6 s) with 1e-3 first, 4, 9 (2 assemblies, 11.7 s)
/// with 1e-6, the same objective to 12 digits.
pub const AMBIENT_FORCING: f64 = 1e-6;

/// Relative residual of an inexact step where no forcing term is available yet (the first step
/// on a grid, or a multigrid step after a damped one): the cap of [`forcing_term`].
const FIRST_FORCING: f64 = 1e-3;

/// How the Newton systems are solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearSolver {
    /// [`LinearSolver::Ambient`] from [`AMBIENT_MIN_NODES`] grid nodes where it applies,
    /// multigrid from [`MULTIGRID_MIN_UNKNOWNS`] unknowns (at present never, see there),
    /// direct otherwise (default).
    #[default]
    Auto,
    /// Sparse Cholesky factorisation (with [`FactorReuse`]).
    Direct,
    /// Conjugate gradients preconditioned with the ambient operator of the free solution's
    /// matrix (see [`Solver::precondition_with`]): one numeric factorisation of the *scalar*
    /// matrix per grid serves every Newton step, where the direct solver factors an m-block
    /// matrix of m³ times the flops. On N with tangent dimension ≥ 2 and no boundary; on
    /// other N it is [`LinearSolver::Direct`].
    Ambient,
    /// Conjugate gradients preconditioned by a geometric multigrid cycle
    /// ([`multigrid`]), inexact steps with Eisenstat–Walker forcing terms; falls back to the
    /// direct factorisation on grids that cannot be coarsened or have at most
    /// [`MultigridOptions::coarsest_unknowns`] unknowns. Applies to every grid of a
    /// coarse-to-fine solve.
    Multigrid(MultigridOptions),
}

/// Forcing term of an inexact Newton step (Eisenstat & Walker 1996, choice 2, γ = 0.9, α = 2):
/// η = 0.9 (‖g_k‖ / ‖g_{k−1}‖)², capped at 1e-3 so that the step stays close to the exact one
/// and floored at [`MIN_FORCING`]. η ~ ‖g_k‖ keeps the convergence quadratic.
fn forcing_term(gnorm: f64, last_gnorm: f64) -> f64 {
    let r = gnorm / last_gnorm;
    if r.is_finite() {
        (0.9 * r * r).clamp(MIN_FORCING, FIRST_FORCING)
    } else {
        FIRST_FORCING
    }
}

/// Loosest relative residual asked of an inexact step that quadratic convergence predicts to
/// be about the last one (see [`confirmation_forcing`]). CG iterates from zero underestimate
/// the step's length by a relative amount of about √κ·η; with η = 1e-2 and the clustered
/// spectra of the preconditioned systems that is a few per cent, so a step found below the
/// tolerance is below it.
pub const CONFIRMATION_FORCING: f64 = 1e-2;

/// The forcing term of a step whose change quadratic convergence predicts (`predicted`, the
/// K·change² of the stop rule in [`Solver::minimise`]) to be near the stop `threshold`
/// (tolerance × scale): such a system is mostly solved to find that its step is below the
/// tolerance, and then the iteration stops without taking the step, so its accuracy does not
/// reach the result. η = max(η_EW, min([`CONFIRMATION_FORCING`], 0.1·threshold/predicted))
/// keeps the step's error near a tenth of the tolerance if it is taken (Dembo & Steihaug:
/// do not oversolve); far from convergence 0.1·threshold/predicted is far below the
/// Eisenstat–Walker term η_EW, which then applies unchanged. Measured on the 1000² square →
/// S² (ambient path): the last system's CG iterations 12 → 2, the same result to the last
/// digit (the iterate before that step either way).
fn confirmation_forcing(forcing: f64, predicted: Option<f64>, threshold: f64) -> f64 {
    match predicted {
        Some(c) if c > 0.0 => forcing.max((0.1 * threshold / c).min(CONFIRMATION_FORCING)),
        _ => forcing,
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

impl Init {
    /// The gradual approach with the settings [`Init::Auto`] uses: 4 stages from μ₀ = 1e-4.
    pub const fn gradual() -> Self {
        Init::Homotopy {
            stages: 4,
            mu0: 1e-4,
        }
    }
}

/// How the iteration is started.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Init {
    /// On grids of more than [`crate::problem::COARSE_TO_FINE_NODES`] nodes (curved N; 10 000
    /// with a metric, [`crate::problem::COARSE_TO_FINE_NODES_WITH_METRIC`]): the
    /// solution of the same problem on a twice coarser grid, interpolated and projected
    /// (recursively, so the free solution is only ever computed on a small grid). Not on S¹
    /// with log-map differences and the direct solver from
    /// [`crate::problem::ONE_FACTORISATION_MIN_NODES`] nodes,
    /// where the free solution's factorisation serves every Newton step as well (see
    /// `problem.rs` for the measurements).
    /// Otherwise [`Init::FreeSolution`] when the projection onto N is well conditioned at every node of
    /// the free solution (RMS singular value of Dπ at most [`AUTO_HOMOTOPY_STRETCH`]),
    /// otherwise [`Init::Homotopy`] with 4 stages from μ₀ = 1e-4 (the default). A free solution
    /// near the medial axis of N (the centre of a sphere, a nearly singular matrix for SO(3) —
    /// keys almost half a turn apart) projects onto N with a jump that the Newton iteration
    /// needs many damped steps to undo; the gradual approach avoids it (179.9° keys: 5 Newton
    /// steps instead of 40). Values far *outside* a sphere project without harm and do not
    /// trigger it.
    #[default]
    Auto,
    /// The free solution (N replaced by R^p) projected onto N — step 1 of Algorithm 1.
    FreeSolution,
    /// The paper's gradual approach (end of Sec. 3.2): starting from the free solution, solve
    /// a sequence of unconstrained problems with a penalty μ Σ_k dist²(Ψ_k, N) whose weight
    /// grows by ×10 per stage from `mu0` (relative to the energy's scale) over `stages` stages,
    /// so Ψ moves to N gradually while keeping its energy low; then project and continue with
    /// Newton steps on N. For hard initialisations where the projection of the free solution
    /// folds the map.
    Homotopy {
        /// Number of penalty stages.
        stages: usize,
        /// First penalty weight, relative to the mean diagonal of the energy's matrix.
        mu0: f64,
    },
}

/// Tuning of the solver, with [`SolverOptions::default`] suitable for most problems.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Stop when the largest change of a grid value (in the embedding, relative to
    /// max(1, largest |y| entry)) in one iteration is below this, or is predicted to be in the
    /// next one under observed quadratic convergence (see the module docs). Default 1e-10.
    pub tolerance: f64,
    /// Stop after this many Newton iterations (reported as not converged). Default 100.
    pub max_iterations: usize,
    /// Step model, default exact Newton.
    pub step: StepModel,
    /// Initialisation, default [`Init::Auto`].
    pub init: Init,
    /// Relative weight of the step regulariser (see module docs). Default 1e-12.
    pub ridge: f64,
    /// Fill-reducing ordering of the sparse Cholesky factorisations. Default
    /// [`Ordering::Auto`].
    pub ordering: Ordering,
    /// Whether a Newton system may be solved inexactly with the previous factorisation as
    /// preconditioner. Default [`FactorReuse::Auto`].
    pub reuse_factorisation: FactorReuse,
    /// Direct factorisation or multigrid-preconditioned conjugate gradients. Default
    /// [`LinearSolver::Auto`].
    pub linear_solver: LinearSolver,
}

/// Inexact Newton steps: after a full undamped Newton step, the next system is solved by
/// conjugate gradients preconditioned with the previous Cholesky factor (Eisenstat–Walker
/// forcing terms), and factored afresh only if that does not converge within a few
/// iterations. Same fixed point and the same stop test as exact steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FactorReuse {
    /// On systems of at least [`REUSE_MIN_UNKNOWNS`] unknowns (any size with constant energy
    /// blocks: log-map terms, flat N), with at most [`REUSE_AUTO_CG`]
    /// iterations.
    #[default]
    Auto,
    /// Factor every system.
    Never,
    /// Whenever the previous step allows it, whatever the cost (for tests and comparisons).
    Always,
}

impl FactorReuse {
    /// Whether factorisations may be reused on systems of `unknowns` unknowns (by size alone;
    /// constant energy blocks widen `Auto`, see [`REUSE_MIN_UNKNOWNS`]).
    pub(crate) fn reuses(self, unknowns: usize) -> bool {
        self.reuses_from(unknowns, REUSE_MIN_UNKNOWNS)
    }

    /// The same rule with `auto_min` in place of [`REUSE_MIN_UNKNOWNS`] (for decisions that
    /// follow from reuse but were measured on their own, e.g. the coarse-start skip of
    /// [`crate::problem::ONE_FACTORISATION_MIN_NODES`]).
    pub(crate) fn reuses_from(self, size: usize, auto_min: usize) -> bool {
        match self {
            FactorReuse::Never => false,
            FactorReuse::Always => true,
            FactorReuse::Auto => size >= auto_min,
        }
    }
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            tolerance: 1e-10,
            max_iterations: 100,
            step: StepModel::Newton,
            init: Init::Auto,
            ridge: 1e-12,
            ordering: Ordering::Auto,
            reuse_factorisation: FactorReuse::Auto,
            linear_solver: LinearSolver::Auto,
        }
    }
}

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The largest change fell below the tolerance: converged.
    Tolerance,
    /// `max_iterations` reached before the tolerance.
    MaxIterations,
    /// No step along the Newton or Gauss–Newton direction lowered the objective, and the
    /// gradient was not yet negligible.
    LineSearchFailed,
    /// [`STALL_STEPS`] steps in a row were cut by the line search or damped and changed the
    /// grid values by less than the tolerance, while the gradient was not negligible: the
    /// iteration stalled (on a mesh: at kinks of the polyhedral surface), it did not converge.
    Stalled,
}

impl StopReason {
    /// Short name for reports: `tolerance`, `max_iterations`, `line_search`, `stalled`.
    pub fn as_str(&self) -> &'static str {
        match self {
            StopReason::Tolerance => "tolerance",
            StopReason::MaxIterations => "max_iterations",
            StopReason::LineSearchFailed => "line_search",
            StopReason::Stalled => "stalled",
        }
    }
}

/// Which part of a solve is running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The free (Euclidean) solution, component by component.
    FreeSolution,
    /// The gradual approach to N ([`Init::Homotopy`]).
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
    /// Objective after the iteration (NaN in [`Stage::Gradual`], whose stages solve a
    /// changing quadratic problem and do not evaluate the objective; [`Stage::FreeSolution`]:
    /// that component's objective).
    pub objective: f64,
    /// Largest change of a grid value in the iteration.
    pub max_change: f64,
}

/// The progress callback type.
pub type ProgressFn = std::sync::Arc<dyn Fn(&Progress) + Send + Sync>;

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

/// Where the time of the Newton iteration on the finest grid went (wall-clock seconds), and the
/// size of its linear systems. Coarser grids of the coarse-to-fine start are summarised in
/// [`Timings::coarse_seconds`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Timings {
    /// Block pattern and symbolic Cholesky analysis (once per problem).
    pub setup: f64,
    /// Gradient and Hessian assembly, step regulariser included, all steps.
    pub assembly: f64,
    /// Numeric Cholesky factorisations, all steps (see `factorisations`).
    pub factorisation: f64,
    /// Triangular solves, all steps.
    pub solve: f64,
    /// Line searches (objective evaluations along the step), all steps.
    pub line_search: f64,
    /// Everything before this grid's Newton iteration: coarser grids (coarse-to-fine start),
    /// the free solution and the gradual approach. During a coarse-to-fine start this grid's
    /// solver is built on a second thread (`setup`), with the ambient path's scalar factor
    /// (`setup` and `factorisation`) or the multigrid path's coarsest analysis (`setup`), so
    /// those seconds overlap these.
    pub coarse_seconds: f64,
    /// Scalar unknowns of one Newton system (tangent dimension × grid nodes).
    pub unknowns: usize,
    /// Stored values of its lower triangle.
    pub nnz: usize,
    /// Values of its Cholesky factor.
    pub factor_nnz: usize,
    /// Linear systems factored (Newton and Gauss–Newton attempts), including a factorisation
    /// of the free solution that the Newton iteration took over (S¹, see
    /// [`Init::Auto`]); its seconds are in `factorisation` and in `coarse_seconds` both.
    pub factorisations: usize,
    /// Steps solved inexactly by conjugate gradients preconditioned with an earlier factor.
    pub inexact_steps: usize,
    /// Conjugate-gradient iterations, all steps.
    pub cg_iterations: usize,
    /// Coarse levels of the multigrid hierarchy (0: the direct solver was used).
    pub multigrid_levels: usize,
    /// Unknowns of the multigrid's coarsest level (solved by Cholesky).
    pub multigrid_coarsest: usize,
    /// Multigrid setup (fine operator in rows, Galerkin products, smoother, coarsest
    /// factorisation), all steps; included in `factorisation`.
    pub multigrid_setup: f64,
    /// Conjugate-gradient iterations of every multigrid- or ambient-preconditioned system, in
    /// order.
    pub cg_per_step: Vec<usize>,
    /// Whether the Newton systems were solved with the ambient preconditioner
    /// ([`LinearSolver::Ambient`]); `factor_nnz` is then that of its scalar factor.
    pub ambient_preconditioner: bool,
}

impl Timings {
    /// `"multigrid"`, `"ambient"` or `"direct"`: how this grid's Newton systems were solved.
    pub fn linear_solver(&self) -> &'static str {
        if self.multigrid_levels > 0 {
            "multigrid"
        } else if self.ambient_preconditioner {
            "ambient"
        } else {
            "direct"
        }
    }
}

/// What the solver reports.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// Newton iterations on N (not counting the free solution).
    pub iterations: usize,
    /// Iterations of the free (Euclidean) solve that produced the initial guess.
    pub free_iterations: usize,
    /// Newton iterations spent on coarser grids (coarse-to-fine start of [`Init::Auto`]).
    pub coarse_iterations: usize,
    /// Eells or harmonic energy of the result.
    pub energy: f64,
    /// Σ_i d²(y_i, Ψ(x_i)) (without the weight C).
    pub misfit: f64,
    /// energy + C · misfit.
    pub objective: f64,
    /// Whether the tolerance was met.
    pub converged: bool,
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
    /// The report of independent component problems solved one after another: energies and
    /// misfits add up, iterations are the largest, converged if all converged.
    pub fn combine(reports: &[SolveReport]) -> SolveReport {
        let worst = reports
            .iter()
            .find(|r| !r.converged)
            .or(reports.first())
            .expect("at least one component");
        SolveReport {
            iterations: reports.iter().map(|r| r.iterations).max().unwrap_or(0),
            free_iterations: 0,
            coarse_iterations: 0,
            energy: reports.iter().map(|r| r.energy).sum(),
            misfit: reports.iter().map(|r| r.misfit).sum(),
            objective: reports.iter().map(|r| r.objective).sum(),
            converged: reports.iter().all(|r| r.converged),
            stop: worst.stop,
            gradient_norm: reports.iter().map(|r| r.gradient_norm).fold(0.0, f64::max),
            history: worst.history.clone(),
            timings: Timings {
                setup: reports.iter().map(|r| r.timings.setup).sum(),
                assembly: reports.iter().map(|r| r.timings.assembly).sum(),
                factorisation: reports.iter().map(|r| r.timings.factorisation).sum(),
                solve: reports.iter().map(|r| r.timings.solve).sum(),
                line_search: reports.iter().map(|r| r.timings.line_search).sum(),
                coarse_seconds: reports.iter().map(|r| r.timings.coarse_seconds).sum(),
                factorisations: reports.iter().map(|r| r.timings.factorisations).sum(),
                inexact_steps: reports.iter().map(|r| r.timings.inexact_steps).sum(),
                cg_iterations: reports.iter().map(|r| r.timings.cg_iterations).sum(),
                multigrid_setup: reports.iter().map(|r| r.timings.multigrid_setup).sum(),
                ..worst.timings.clone()
            },
        }
    }
}

/// The data term: for each datum its interpolation corners and weights, and its target on N.
#[derive(Debug, Clone)]
pub(crate) struct DataTerm {
    pub corners: usize,
    pub nodes: Vec<usize>,
    pub weights: Vec<f64>,
    /// Targets in the embedding, p per datum.
    pub y: Vec<f64>,
    pub c: f64,
}

impl DataTerm {
    pub fn len(&self) -> usize {
        self.nodes.len() / self.corners.max(1)
    }

    /// Interpolated (off-N) point z_i = Σ_j s_ij Ψ_j.
    fn interpolate(&self, i: usize, psi: &[f64], p: usize, z: &mut [f64]) {
        z.iter_mut().for_each(|v| *v = 0.0);
        let r = i * self.corners..(i + 1) * self.corners;
        for (&j, &s) in self.nodes[r.clone()].iter().zip(&self.weights[r]) {
            for a in 0..p {
                z[a] += s * psi[j * p + a];
            }
        }
    }

    /// Σ_i d²(π(z_i), y_i).
    pub fn misfit(&self, m: &dyn Manifold, psi: &[f64]) -> f64 {
        let p = m.ambient_dim();
        let mut z = vec![0.0; p];
        let mut q = vec![0.0; p];
        (0..self.len())
            .map(|i| {
                self.interpolate(i, psi, p, &mut z);
                m.project(&z, &mut q);
                m.dist2(&q, &self.y[i * p..(i + 1) * p])
            })
            .sum()
    }
}

/// Everything fixed for one problem: terms, data, pattern and symbolic factorisation.
pub(crate) struct Solver<'a> {
    manifold: &'a dyn Manifold,
    terms: &'a Terms,
    edges: &'a [(usize, usize)],
    data: &'a DataTerm,
    nodes: usize,
    pattern: BlockPattern,
    /// The direct solver (analysed on first use; not at all on the multigrid path).
    chol: Option<Cholesky>,
    /// Node elimination order for its analysis (`None`: AMD).
    order: Option<Vec<usize>>,
    /// The multigrid path: the grid hierarchy and the preconditioner of the current system.
    multigrid: Option<(multigrid::Shape, multigrid::Multigrid)>,
    /// Seconds of the last system's factorisation (or multigrid setup) and solve.
    last_seconds: (f64, f64),
    progress: Option<(ProgressFn, Stage)>,
    setup_seconds: f64,
    /// Whether the first system was exported already (see [`export`]).
    exported: bool,
    /// Whether the energy terms' Newton blocks do not depend on the iterate: every term is a
    /// log-map term ([`Differences::LogMap`](crate::energy::Differences::LogMap)) on N with a
    /// parallel frame ([`Manifold::parallel_transport`]), where the blocks are 2w c_α c_β I.
    constant_energy_hessian: bool,
    /// Those blocks (the pattern's values of the energy terms alone), assembled on the first
    /// Newton system and added to every later one instead of being assembled again.
    energy_hessian: Option<Vec<f64>>,
    /// Whether the current factorisation is that of a first system (iteration 0: the first
    /// step's ridge, no damping).
    first_system_factored: bool,
    /// Whether the next first system may be solved with the current factorisation without
    /// factoring it (set by [`Solver::set_data`] on flat N, see there).
    first_system_reusable: bool,
    /// Seconds of a factorisation taken over from another solver ([`Solver::adopt`]): the next
    /// [`Solver::minimise`] counts it in its timings and solves its first system with it as
    /// preconditioner before factoring.
    inherited_factorisation: Option<f64>,
    /// Seconds of the numeric factorisation currently held.
    factor_seconds: f64,
    /// Whether the Newton systems are solved on the ambient path ([`LinearSolver::Ambient`]).
    ambient_path: bool,
    /// The ambient preconditioner (see [`Solver::precondition_with`]): a factorisation of the
    /// scalar (free-solution) matrix, applied to each ambient component of the lifted residual,
    /// with the seconds of its analysis and factorisation while they are still to be counted
    /// in a report.
    ambient: Option<(SingleFactor, Option<(f64, f64)>)>,
}

/// The real line, the manifold of the ambient preconditioner's scalar system.
static SCALAR: crate::manifold::Euclidean = crate::manifold::Euclidean::new(1);

/// Whether `linear_solver` puts a grid of `nodes` nodes into N on the ambient path.
pub(crate) fn ambient_applies(
    linear_solver: LinearSolver,
    manifold: &dyn Manifold,
    nodes: usize,
) -> bool {
    let fits = manifold.dim() >= 2 && !manifold.has_boundary();
    match linear_solver {
        LinearSolver::Ambient => fits,
        LinearSolver::Auto => fits && nodes >= AMBIENT_MIN_NODES,
        _ => false,
    }
}

/// The block pattern of the Newton systems of `terms`, `data` and the regulariser's `edges` on
/// `nodes` nodes with m × m blocks.
fn newton_pattern(
    nodes: usize,
    m: usize,
    terms: &Terms,
    data: &DataTerm,
    edges: &[(usize, usize)],
) -> Result<BlockPattern> {
    BlockPattern::from_groups(nodes, m, |visit| {
        let mut g = Vec::with_capacity(16);
        for t in 0..terms.len() {
            g.clear();
            g.extend_from_slice(terms.stencil(t).0);
            if terms.center[t] != NO_CENTER && !g.contains(&terms.center[t]) {
                g.push(terms.center[t]);
            }
            visit(&g);
        }
        for i in 0..data.len() {
            visit(&data.nodes[i * data.corners..(i + 1) * data.corners]);
        }
        for &(a, b) in edges {
            visit(&[a, b]);
        }
    })
}

/// Whether the energy terms' Newton blocks do not depend on the iterate: on flat N (the energy
/// is quadratic), or where every term is a log-map term on N whose `parallel_transport` exists
/// (its contract, a parallel frame, is what makes their blocks 2w c_α c_β I).
fn energy_blocks_constant(terms: &Terms, manifold: &dyn Manifold) -> bool {
    !terms.is_empty()
        && (manifold.is_flat()
            || ((0..terms.len()).all(|t| terms.log_map(t, manifold))
                && crate::manifold::offers_parallel_transport(manifold)))
}

/// Which part of the local systems [`Solver::assemble`] computes for a set of terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    /// Nothing.
    Skip,
    /// The gradient only.
    Gradient,
    /// The gradient and the Newton blocks.
    Full,
}

/// Memory the solver may use: MemAvailable from /proc/meminfo, or 8 GiB if unknown.
pub fn available_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map(|kb| kb * 1024)
        .unwrap_or(8 << 30)
}

/// Rough peak-memory estimate of a solve before anything is allocated (bytes, saturating),
/// for a grid of `nodes` nodes in `grid_dim` dimensions, tangent dimension m and embedding
/// dimension p: the stencils and block pattern, plus the measured Cholesky fill of grid
/// bi-Laplacian systems with AMD ordering (about 90 m² log₂(N) values per node in 2-D,
/// N^{1/3} more in 3-D, little in 1-D; see the performance notes). This is the direct path's;
/// [`estimate_memory_for`] follows the linear solver.
pub fn estimate_memory(nodes: f64, grid_dim: usize, m: usize, p: usize) -> u64 {
    saturate(memory_bytes(nodes, grid_dim, (m, p), m, 1.0))
}

/// [`estimate_memory`] for the path `linear_solver` takes for `manifold` on that grid. On the
/// ambient path ([`LinearSolver::Ambient`]) the factor is the scalar matrix's (block size 1),
/// held in double precision and then converted to single precision in place
/// ([`Cholesky::into_single`]), beside the m-block pattern and values of the direct path. At
/// 1000² → S² this estimates 3.7 GiB for the ambient path (measured peak 2.8 GiB) and
/// 8.7 GiB for the direct one (measured 8.4 GiB).
pub fn estimate_memory_for(
    nodes: f64,
    grid_dim: usize,
    manifold: &dyn Manifold,
    linear_solver: LinearSolver,
) -> u64 {
    let (m, p) = (manifold.dim(), manifold.ambient_dim());
    // (a node count beyond usize only has to be refused)
    let count = if nodes < usize::MAX as f64 {
        nodes as usize
    } else {
        usize::MAX
    };
    if ambient_applies(linear_solver, manifold, count) {
        saturate(memory_bytes(nodes, grid_dim, (m, p), 1, 1.0))
    } else {
        estimate_memory(nodes, grid_dim, m, p)
    }
}

/// Bytes of the pattern and values of m-block systems plus `copies` times the Cholesky fill
/// of a `block`-block factor (see [`estimate_memory`]).
fn memory_bytes(
    nodes: f64,
    grid_dim: usize,
    (m, p): (usize, usize),
    block: usize,
    copies: f64,
) -> f64 {
    let n = nodes;
    let per_node_pattern = 25.0 * (m * m) as f64 * 16.0 + 200.0 + 40.0 * (p * p) as f64;
    let b2 = (block * block) as f64;
    let fill = match grid_dim {
        1 => 5.0 * b2 * 8.0,
        2 => 90.0 * b2 * n.log2().max(1.0),
        _ => 40.0 * b2 * n.powf(1.0 / 3.0) * n.log2().max(1.0),
    };
    n * (per_node_pattern + copies * fill)
}

fn saturate(bytes: f64) -> u64 {
    if bytes >= u64::MAX as f64 {
        u64::MAX
    } else {
        bytes as u64
    }
}

impl<'a> Solver<'a> {
    pub fn new(
        grid: &Grid,
        manifold: &'a dyn Manifold,
        terms: &'a Terms,
        edges: &'a [(usize, usize)],
        data: &'a DataTerm,
        ordering: Ordering,
        linear_solver: LinearSolver,
    ) -> Result<Self> {
        let m = manifold.dim();
        let available = available_memory();
        let estimate = estimate_memory_for(grid.len() as f64, grid.dim(), manifold, linear_solver);
        if estimate > available {
            return Err(Error::TooLarge {
                field: "domain.points".into(),
                needed_mib: estimate >> 20,
                available_mib: available >> 20,
            });
        }
        let clock = std::time::Instant::now();
        let nodes = grid.len();
        let pattern = newton_pattern(nodes, m, terms, data, edges)?;
        let order = ordering.node_order(grid);
        let ambient_path = ambient_applies(linear_solver, manifold, nodes);
        let mg_options = match linear_solver {
            LinearSolver::Direct | LinearSolver::Ambient => None,
            _ if ambient_path => None,
            LinearSolver::Multigrid(o) => Some(o),
            LinearSolver::Auto => MULTIGRID_MIN_UNKNOWNS
                .is_some_and(|min| nodes * m >= min)
                .then(MultigridOptions::default),
        };
        let multigrid = mg_options
            .map(|o| {
                (
                    multigrid::Shape::new(grid, m, &o, ordering),
                    multigrid::Multigrid::new(o),
                )
            })
            .filter(|(shape, _)| shape.coarse_levels() > 0);
        // (on the ambient path the m-block matrix is never factored: no analysis, no factor)
        let chol = if multigrid.is_none() && !ambient_path {
            Some(Cholesky::analyse(&pattern, available, order.as_deref())?)
        } else {
            None
        };
        Ok(Solver {
            chol,
            order,
            multigrid,
            setup_seconds: clock.elapsed().as_secs_f64(),
            ambient_path,
            ..Solver::bare(manifold, terms, edges, data, pattern)
        })
    }

    /// A solver with `pattern` and nothing analysed, factored or assembled yet (no node order,
    /// no multigrid, the direct path).
    fn bare(
        manifold: &'a dyn Manifold,
        terms: &'a Terms,
        edges: &'a [(usize, usize)],
        data: &'a DataTerm,
        pattern: BlockPattern,
    ) -> Self {
        Solver {
            manifold,
            terms,
            edges,
            data,
            nodes: pattern.nodes(),
            pattern,
            chol: None,
            order: None,
            multigrid: None,
            last_seconds: (0.0, 0.0),
            progress: None,
            setup_seconds: 0.0,
            exported: false,
            constant_energy_hessian: energy_blocks_constant(terms, manifold),
            energy_hessian: None,
            first_system_factored: false,
            first_system_reusable: false,
            inherited_factorisation: None,
            factor_seconds: 0.0,
            ambient_path: false,
            ambient: None,
        }
    }

    /// This solver's pattern, symbolic analysis, factorisation and energy blocks, for the same
    /// terms on another N with the same tangent dimension and the same data cells: the Newton
    /// solver on S¹ taking over the scalar solver of the free solution.
    ///
    /// With one tangent dimension the free solution's scalar system and the S¹ Newton system
    /// have the same pattern, and with log-map differences the same matrix wherever the data
    /// sit on grid nodes: the energy blocks are 2w c_α c_β in both, an on-node datum's block
    /// is 2C in both (the retraction's curvature is normal to N, the log's Hessian on S¹ is 1).
    /// The first Newton system is then solved by conjugate gradients preconditioned with the
    /// free solution's factorisation ([`FactorReuse`]; one iteration where the matrices agree,
    /// a few where off-node data make them differ), and the megapixel fit needs one symbolic
    /// analysis and one numeric factorisation in all. `None` (nothing kept) if the dimensions
    /// or the data cells differ.
    pub fn adopt(self, manifold: &'a dyn Manifold, data: &'a DataTerm) -> Option<Solver<'a>> {
        if manifold.dim() != self.manifold.dim()
            || data.nodes != self.data.nodes
            || data.corners != self.data.corners
        {
            return None;
        }
        let constant_energy_hessian = energy_blocks_constant(self.terms, manifold);
        // the energy blocks carry over where they are constant on both: for log-map terms
        // 2w c_α c_β I, for the embedded terms on flat N 2w c_α c_β I as well
        let energy_hessian = if constant_energy_hessian && self.constant_energy_hessian {
            self.energy_hessian
        } else {
            None
        };
        let inherited_factorisation = self
            .chol
            .as_ref()
            .is_some_and(Cholesky::is_valid)
            .then_some(self.factor_seconds);
        Some(Solver {
            manifold,
            data,
            constant_energy_hessian,
            energy_hessian,
            first_system_factored: false,
            first_system_reusable: false,
            inherited_factorisation,
            ..self
        })
    }

    /// Solve the Newton systems by conjugate gradients preconditioned with the ambient
    /// operator of `scalar` (the free solution's solver: same terms, same data cells, flat N),
    /// M⁻¹ = Bᵀ (I_p ⊗ A₀⁻¹) B, B the tangent bases: the residual is lifted to R^p at every
    /// node, each of its p components solved with the scalar factor A₀, and the result
    /// projected back.
    ///
    /// The Newton matrix in tangent coordinates is H = Bᵀ (A₀ ⊗ I_p) B + K: for the energy
    /// terms the blocks are 2w c_α c_β B_αᵀ P B_β (P the tangent projector of the term's
    /// centre, B_α ≈ P B_α for the stencil's nodes), for the data 2C s_α s_β B_αᵀ B_β, and K
    /// holds the curvature (Weingarten) terms, of lower differential order. Since
    /// (Bᵀ A₀⁻¹ B)(Bᵀ A₀ B) = I − Bᵀ A₀⁻¹ (I − BBᵀ) A₀ B and (I − BBᵀ) A₀ B only sees the
    /// commutator of the fourth-order A₀ with the tangent bundle (third order), the
    /// preconditioned operator is the identity plus an operator of order −1: a compact
    /// perturbation whose eigenvalues cluster, so the iteration count does not grow with the
    /// grid. Measured on the square → S² (1e-6 relative residual): 11–12 iterations per system
    /// at 150², 300², 500² and 1000² nodes with the factor in double precision, 12–14 with the
    /// single-precision one used now. M is independent of the tangent bases (no smooth
    /// frame is needed, and none exists on S²), symmetric positive definite, and costs one
    /// solve with p right-hand sides per iteration, which reads the scalar factor once
    /// ([`SingleFactor::solve_columns`]).
    ///
    /// `scalar` is the free solution's solver; without it (a coarse-to-fine start), the first
    /// [`Solver::minimise`] factors the scalar matrix itself. Nothing changes unless this
    /// solver is on the ambient path ([`LinearSolver::Ambient`]).
    pub fn precondition_with(&mut self, scalar: Solver<'a>) {
        if !self.ambient_path || !scalar.manifold.is_flat() || scalar.manifold.dim() != 1 {
            return;
        }
        // (its factorisation is counted in this solver's report as well, like an adopted one)
        let seconds = (0.0, scalar.factor_seconds);
        if let Some(chol) = scalar.chol.filter(Cholesky::is_valid) {
            self.ambient = Some((chol.into_single(), Some(seconds)));
        }
    }

    /// Everything of the first Newton system that does not depend on the iterate, computed
    /// ahead of [`Solver::minimise`] (which otherwise computes it itself), so that it may run
    /// on another thread while the start is being computed (`Problem::fit` overlaps it with
    /// the coarse-to-fine start): the ambient path's scalar factor
    /// ([`Solver::ensure_ambient_factor`]), or the multigrid path's analysis of its coarsest
    /// level ([`multigrid::Multigrid::analyse`], counted in this solver's setup seconds).
    pub(crate) fn prepare(&mut self, options: &SolverOptions) -> Result<()> {
        self.ensure_ambient_factor(options)?;
        if let Some((shape, mg)) = &mut self.multigrid {
            let clock = std::time::Instant::now();
            mg.analyse(shape, &self.pattern, self.manifold.ambient_dim())?;
            self.setup_seconds += clock.elapsed().as_secs_f64();
        }
        Ok(())
    }

    /// On the ambient path without its scalar factor yet: factor A₀ (see
    /// [`Solver::scalar_factor`]) and keep it in single precision, with its seconds for this
    /// solver's report; where A₀ is not positive definite, leave the ambient path (the m-block
    /// systems are then factored directly). A₀ does not depend on the iterate.
    fn ensure_ambient_factor(&mut self, options: &SolverOptions) -> Result<()> {
        if self.ambient_path && self.ambient.is_none() {
            match self.scalar_factor(options.ridge.max(FIRST_STEP_RIDGE))? {
                Some((chol, seconds)) => self.ambient = Some((chol.into_single(), Some(seconds))),
                None => self.ambient_path = false,
            }
        }
        Ok(())
    }

    /// The ambient preconditioner's factor of the scalar matrix A₀, with the seconds of its
    /// analysis and factorisation: the free solution's first system (N = R, the same terms,
    /// data cells and weights, C, and the first step's ridge) on this solver's node order.
    /// `None` if it is not positive definite (then the m-block systems are factored instead).
    fn scalar_factor(&self, ridge: f64) -> Result<Option<(Cholesky, (f64, f64))>> {
        let clock = std::time::Instant::now();
        let data = DataTerm {
            y: vec![0.0; self.data.len()],
            ..self.data.clone()
        };
        // (the Newton pattern's node blocks: the same terms, data cells and edges)
        let pattern = self.pattern.with_block_size(1)?;
        let chol = Cholesky::analyse(&pattern, available_memory(), self.order.as_deref())?;
        let mut scalar = Solver {
            chol: Some(chol),
            ..Solver::bare(&SCALAR, self.terms, self.edges, &data, pattern)
        };
        let psi = vec![0.0; self.nodes];
        let geo = Geometry::compute(&SCALAR, &psi, self.nodes, false);
        let mut values = vec![0.0; scalar.pattern.nnz()];
        let mut grad = vec![0.0; self.nodes];
        scalar.assemble_system(&psi, &geo, StepModel::Newton, &mut values, &mut grad);
        scalar.regularise(&geo, &mut values, (ridge, 0.0));
        let mut chol = scalar.chol.take().expect("analysed above");
        let ok = chol.factor(&scalar.pattern, &values);
        let factor = chol.last_seconds.0;
        let rest = clock.elapsed().as_secs_f64() - factor;
        Ok(ok.then_some((chol, (rest, factor))))
    }

    /// Report every iteration to `callback` as `stage`.
    pub fn set_progress(&mut self, callback: Option<ProgressFn>, stage: Stage) {
        self.progress = callback.map(|c| (c, stage));
    }

    /// Use another data term with the same interpolation cells (same pattern), e.g. another
    /// component of a Euclidean problem.
    ///
    /// On flat N (R^p) the Newton matrix depends neither on the iterate nor on the data values,
    /// only on the terms, the data's cells and weights, C and the step regulariser: the first
    /// system for the new data is then the one already factored if that was a first system too,
    /// and it is solved without factoring it again. This is what makes the free solution of a
    /// p-dimensional embedding cost one factorisation instead of p (SO(3): 1 instead of 9).
    pub fn set_data(&mut self, data: &'a DataTerm) {
        debug_assert_eq!(data.nodes, self.data.nodes);
        self.first_system_reusable = self.manifold.is_flat()
            && data.c == self.data.c
            && data.weights == self.data.weights
            && self.first_system_factored;
        self.data = data;
    }

    /// (energy, misfit) at grid values `psi`.
    pub fn evaluate(&self, psi: &[f64]) -> (f64, f64) {
        (
            self.terms.energy(self.manifold, psi),
            self.data.misfit(self.manifold, psi),
        )
    }

    fn objective(&self, psi: &[f64]) -> f64 {
        let (e, f) = self.evaluate(psi);
        e + self.data.c * f
    }

    /// Run Newton iterations from `psi` (on N), in place.
    pub fn minimise(
        &mut self,
        psi: &mut [f64],
        options: &SolverOptions,
        scale: f64,
    ) -> Result<SolveReport> {
        let man = self.manifold;
        let (p, m) = (man.ambient_dim(), man.dim());
        let n_nodes = self.nodes;
        let mut f0 = self.objective(psi);
        let f_start = f0;
        let mut history = Vec::new();
        let mut stop = StopReason::MaxIterations;
        let mut iterations = 0;
        let mut values = vec![0.0; self.pattern.nnz()];
        let mut grad = vec![0.0; n_nodes * m];
        let mut trial = vec![0.0; psi.len()];
        let mut z = vec![0.0; p];
        let mut damping = 0.0;
        let mut small_cut_steps = 0;
        // objective before the first step of the current run of small cut steps
        let mut streak_start = f64::INFINITY;
        let mut ratio = 1.0;
        // whether the last accepted step was a full undamped Newton step, and the gradient
        // norm at its start (for the forcing term of an inexact step)
        let mut last_full = false;
        let mut last_gnorm = f64::INFINITY;
        let mut last_change = f64::INFINITY;
        // the next step's change as predicted from quadratic convergence (see the stop below)
        let mut predicted_change: Option<f64> = None;
        let mut last_loosened = false;
        // the last iterate's tangent bases, which the next ones are turned towards where a
        // factorisation may be reused (see `Geometry::compute_aligned`; on smaller systems
        // nothing is reused, and the fits stay those of the manifold's own bases: on the
        // polyhedral face of Fig. 5, whose fits stall at kinks, the stall point depends on
        // round-off, 195 vs 230 in Eells energy at 21²)
        let align = m == 2 && options.reuse_factorisation.reuses(self.pattern.dim());
        let mut previous_basis: Option<Vec<f64>> = None;
        let mut timings = Timings {
            setup: self.setup_seconds,
            unknowns: self.pattern.dim(),
            nnz: self.pattern.nnz(),
            factor_nnz: self.chol.as_ref().map_or(0, Cholesky::factor_len),
            ..Timings::default()
        };
        // the ambient path's scalar factor (see `precondition_with`), counted once
        self.ensure_ambient_factor(options)?;
        if let (true, Some((chol, pending))) = (self.ambient_path, &mut self.ambient) {
            timings.ambient_preconditioner = true;
            timings.factor_nnz = chol.factor_len();
            if let Some((rest, factor)) = pending.take() {
                timings.setup += rest;
                timings.factorisations += 1;
                timings.factorisation += factor;
            }
        }
        // a factorisation taken over from the free solution is this iteration's (`adopt`)
        let inherited = self.inherited_factorisation.take();
        if let Some(seconds) = inherited {
            timings.factorisations += 1;
            timings.factorisation += seconds;
        }
        while iterations < options.max_iterations {
            let clock = std::time::Instant::now();
            let geo = Geometry::compute_aligned(
                man,
                psi,
                n_nodes,
                options.step == StepModel::Newton,
                previous_basis.as_deref(),
            );
            timings.assembly += clock.elapsed().as_secs_f64();
            let models: &[StepModel] = match options.step {
                StepModel::Newton => &[StepModel::Newton, StepModel::GaussNewton],
                s => std::slice::from_ref(match s {
                    StepModel::GaussNewton => &StepModel::GaussNewton,
                    _ => &StepModel::PaperFrozenProjector,
                }),
            };
            let mut accepted = None;
            let mut step_gradient = 0.0;
            let mut step_loosened = false;
            for &model in models {
                let clock = std::time::Instant::now();
                values.iter_mut().for_each(|v| *v = 0.0);
                grad.iter_mut().for_each(|v| *v = 0.0);
                self.assemble_system(psi, &geo, model, &mut values, &mut grad);
                self.constrain_boundary(&geo, &mut grad, Some(&mut values));
                let mut delta: Vec<f64> = grad.iter().map(|g| -g).collect();
                // The very first step decides the directions the objective leaves free (see
                // the module docs): a stronger regulariser there keeps round-off out of them.
                let ridge = if iterations == 0 {
                    options.ridge.max(FIRST_STEP_RIDGE)
                } else {
                    options.ridge
                };
                // Inexact step with the previous factor as preconditioner (see `REUSE_*`): only
                // after a full undamped step, where the matrix moved by O(step) only.
                let gnorm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
                step_gradient = grad.iter().fold(0.0f64, |a, g| a.max(g.abs()));
                // (a step solved to the loosened forcing of `confirmation_forcing`, and the
                // step after it, do not count towards the predicted quadratic stop: their
                // changes need not be quadratic in the last ones)
                let ew = forcing_term(gnorm, last_gnorm);
                let near = confirmation_forcing(ew, predicted_change, options.tolerance * scale);
                step_loosened = iterations > 0 && damping == 0.0 && near > ew;
                let reuse = (options.reuse_factorisation != FactorReuse::Never
                    && damping == 0.0
                    && ((iterations > 0 && last_full) || (iterations == 0 && inherited.is_some())))
                .then_some(if iterations == 0 { FIRST_FORCING } else { near });
                let forcing = if iterations > 0 && damping == 0.0 {
                    near
                } else if iterations == 0 && (self.ambient_path || self.multigrid.is_some()) {
                    AMBIENT_FORCING
                } else {
                    FIRST_FORCING
                };
                let factorisations = timings.factorisations;
                if iterations > 0 || options.reuse_factorisation == FactorReuse::Never {
                    self.first_system_reusable = false;
                }
                let solved = self.regularise_and_solve(
                    &geo,
                    &mut values,
                    &mut delta,
                    (ridge, damping),
                    reuse.map(|eta| (eta, options.reuse_factorisation == FactorReuse::Always)),
                    forcing,
                    &mut timings,
                )?;
                if timings.factorisations > factorisations {
                    self.first_system_factored = iterations == 0 && damping == 0.0;
                }
                last_gnorm = gnorm;
                let (factor_s, solve_s) = self.last_seconds;
                timings.assembly += clock.elapsed().as_secs_f64() - factor_s - solve_s;
                timings.factorisation += factor_s;
                timings.solve += solve_s;
                if !solved {
                    continue;
                }
                let slope: f64 = grad.iter().zip(&delta).map(|(g, d)| g * d).sum();
                if slope.is_nan() || slope >= 0.0 {
                    continue;
                }
                // ambient step u_j = B_j ξ_j
                let mut step = vec![0.0; psi.len()];
                for j in 0..n_nodes {
                    let b = geo.basis(j, p, m);
                    for i in 0..p {
                        step[j * p + i] = (0..m).map(|a| b[i * m + a] * delta[j * m + a]).sum();
                    }
                }
                let step_max = step.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                if step_max < options.tolerance * scale && damping == 0.0 {
                    // the model's step is below the tolerance: nothing left to do
                    accepted = Some((0.0, f0, 0.0, model == StepModel::Newton));
                    break;
                }
                // line search
                let clock = std::time::Instant::now();
                let negligible = -slope <= 1e-13 * f0.abs().max(1e-300);
                let mut t = 1.0;
                let mut found = None;
                for _ in 0..50 {
                    for j in 0..n_nodes {
                        for i in 0..p {
                            z[i] = t * step[j * p + i];
                        }
                        // along the exponential map where the energy is quadratic in the
                        // chart (log-map terms; on flat N the two coincide), see the module docs
                        if self.constant_energy_hessian {
                            man.exp(&psi[j * p..(j + 1) * p], &z, &mut trial[j * p..(j + 1) * p]);
                        } else {
                            for i in 0..p {
                                z[i] += psi[j * p + i];
                            }
                            man.project(&z, &mut trial[j * p..(j + 1) * p]);
                        }
                    }
                    let f = self.objective(&trial);
                    if f.is_finite() && (negligible || f <= f0 + 1e-4 * t * slope) {
                        found = Some((t, f));
                        break;
                    }
                    t *= 0.5;
                }
                timings.line_search += clock.elapsed().as_secs_f64();
                if let Some((t, f)) = found {
                    let change = psi
                        .iter()
                        .zip(&trial)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max);
                    // actual over predicted decrease; along the step the quadratic model is
                    // f0 + t gᵀδ (1 − t/2), since δᵀHδ = −gᵀδ for the Newton step
                    let predicted = -t * slope * (1.0 - 0.5 * t);
                    ratio = if negligible || predicted <= 0.0 {
                        1.0
                    } else {
                        (f0 - f) / predicted
                    };
                    accepted = Some((t, f, change, model == StepModel::Newton));
                    break;
                }
            }
            // Levenberg–Marquardt control of the step size: when the line search had to cut the
            // step, or the objective fell by much less than the quadratic model predicted, the
            // model is not trusted that far, so damp the next step; when a full step did what
            // the model said, relax the damping.
            let step_damping = damping;
            damping = match accepted {
                Some((t, ..)) if t > 0.0 && (t < 0.25 || ratio < 0.25) => {
                    (damping * 10.0).max(1e-6)
                }
                Some((t, ..)) if t >= 1.0 && ratio > 0.75 => {
                    if damping > 1e-9 {
                        damping * 0.1
                    } else {
                        0.0
                    }
                }
                _ => damping,
            };
            match accepted {
                Some((t, f, change, newton)) => {
                    if t == 0.0 {
                        stop = StopReason::Tolerance;
                        break;
                    }
                    psi.copy_from_slice(&trial);
                    let previous_f = f0;
                    f0 = f;
                    iterations += 1;
                    history.push(IterationLog {
                        objective: f,
                        step_length: t,
                        max_change: change,
                        newton,
                        gradient_norm: step_gradient,
                        ratio,
                    });
                    if let Some((callback, stage)) = &self.progress {
                        callback(&Progress {
                            stage: *stage,
                            iteration: iterations,
                            objective: f,
                            max_change: change,
                        });
                    }
                    // A change below the tolerance is convergence only from a full, undamped
                    // step: the step the model asked for was itself that small. After a step
                    // the line search or the damping cut, it only says that the step was cut
                    // (issue 5: on an open face mesh cut steps stopped fits as `converged`
                    // with gradient norms of 300), so the iteration goes on; after
                    // STALL_STEPS such steps in a row it stops as `Stalled`.
                    if change < options.tolerance * scale {
                        if t >= 1.0 && step_damping == 0.0 {
                            stop = StopReason::Tolerance;
                            break;
                        }
                        if small_cut_steps == 0 {
                            streak_start = previous_f;
                        }
                        small_cut_steps += 1;
                        if small_cut_steps >= STALL_STEPS {
                            stop = StopReason::Stalled;
                            break;
                        }
                    } else {
                        small_cut_steps = 0;
                    }
                    // Quadratic convergence observed over two full Newton steps: the next change
                    // is about K·change² with K = change / last_change². Stop when that
                    // prediction is below the tolerance (with a margin of 10) instead of
                    // spending one more step to measure it: the step just taken already reached
                    // the accuracy the tolerance asks for. Requires a clear contraction
                    // (change ≤ 1e-2 · last), so linear convergence never triggers it.
                    let full = t >= 1.0 && newton && damping == 0.0;
                    predicted_change = None;
                    let quadratic = !(step_loosened || last_loosened);
                    last_loosened = step_loosened;
                    if full && last_full && quadratic && change <= 1e-2 * last_change {
                        // K·change² = change · (change / last_change)² (it was written
                        // change · change / last_change², a factor 1/change stricter than this
                        // comment and the docs say; fixed in the third session of 2026-12-17)
                        let ratio = change / last_change;
                        let predicted = change * ratio * ratio;
                        if predicted < 0.1 * options.tolerance * scale {
                            stop = StopReason::Tolerance;
                            break;
                        }
                        predicted_change = Some(predicted);
                    }
                    last_full = full;
                    last_change = change;
                }
                None => {
                    // No descent possible: converged if the gradient is at round-off level.
                    stop = StopReason::LineSearchFailed;
                    break;
                }
            }
            if align {
                previous_basis = Some(geo.basis);
            }
        }
        let (energy, misfit) = self.evaluate(psi);
        let gradient_norm = self.gradient_norm(psi);
        // No progress possible, but converged all the same: the gradient at round-off level,
        // or the run of cut steps that ended the iteration lowered the objective by at most
        // 1e-12 of its value at the start (the scale of its round-off): an exact interpolant
        // whose objective is 1e-29, or on a piecewise smooth N (a mesh) a kink, where the
        // gradient need not vanish and the objective has stopped changing along every step
        // the model proposes (icospheres of levels 3 and 4 in the mesh refinement test; the
        // face mesh's stalls change it by 1e-7 relative and stay `Stalled`).
        let objective = (energy + self.data.c * misfit).max(1e-300);
        if matches!(stop, StopReason::LineSearchFailed | StopReason::Stalled)
            && (gradient_norm <= 1e-9 * objective
                || (small_cut_steps > 0 && streak_start - f0 <= 1e-12 * f_start.max(objective)))
        {
            stop = StopReason::Tolerance;
        }
        Ok(SolveReport {
            iterations,
            free_iterations: 0,
            coarse_iterations: 0,
            energy,
            misfit,
            objective: energy + self.data.c * misfit,
            converged: stop == StopReason::Tolerance,
            stop,
            gradient_norm,
            history,
            timings,
        })
    }

    /// Max-norm of the exact tangent gradient at `psi`.
    pub fn gradient_norm(&self, psi: &[f64]) -> f64 {
        self.gradient(psi).iter().fold(0.0, |a, g| a.max(g.abs()))
    }

    /// The exact tangent gradient (in the solver's tangent bases) at `psi`.
    pub fn gradient(&self, psi: &[f64]) -> Vec<f64> {
        let m = self.manifold.dim();
        let geo = Geometry::compute(self.manifold, psi, self.nodes, false);
        let mut grad = vec![0.0; self.nodes * m];
        self.assemble(
            psi,
            &geo,
            StepModel::GaussNewton,
            &mut [],
            &mut grad,
            (Part::Gradient, Part::Gradient),
        );
        self.constrain_boundary(&geo, &mut grad, None);
        grad
    }

    /// Bound constraints at ∂N (projected Newton, see [`Manifold::boundary_conormal`]): for
    /// every node on the boundary whose descent direction points outwards, ⟨g_j, a_j⟩ < 0
    /// with a_j = B_jᵀν_j its outward conormal in tangent coordinates, the outward part of the
    /// gradient is removed (it is the constraint's multiplier, not a residual) and, with
    /// `values`, a stiff spring K a_j a_jᵀ (K = 1e6 × the mean diagonal) on the node's block
    /// keeps the step's outward part at 1e-6 of the rest: δ_j ⟂ a_j, the node slides along ∂N.
    /// Nodes whose descent points inwards stay free, so the active set follows the iterate.
    fn constrain_boundary(&self, geo: &Geometry, grad: &mut [f64], values: Option<&mut [f64]>) {
        if geo.boundary.is_empty() {
            return;
        }
        let m = self.manifold.dim();
        let mut active = Vec::new();
        for (j, a) in &geo.boundary {
            let g = &mut grad[j * m..(j + 1) * m];
            let ga: f64 = g.iter().zip(a).map(|(g, a)| g * a).sum();
            if ga < 0.0 {
                g.iter_mut().zip(a).for_each(|(g, a)| *g -= ga * a);
                active.push((*j, a));
            }
        }
        if let Some(values) = values {
            let diag = self.pattern.diagonal(values);
            let mean = diag.iter().map(|d| d.abs()).sum::<f64>() / diag.len().max(1) as f64;
            let k = 1e6 * mean.max(1e-300);
            let mut blk = vec![0.0; m * m];
            for (j, a) in active {
                for r in 0..m {
                    for c in 0..m {
                        blk[r * m + c] = k * a[r] * a[c];
                    }
                }
                self.pattern.add_block(values, j, j, &blk);
            }
        }
    }

    /// Add the step regulariser and solve; false if the matrix is not positive definite.
    /// With `reuse = Some(η)` the system is first solved inexactly, to relative residual η, by
    /// conjugate gradients preconditioned with the previous factorisation; only if that does
    /// not converge within [`REUSE_MAX_CG`] iterations is the matrix factored afresh.
    /// On the multigrid path the system is always solved inexactly, to relative residual
    /// `forcing`, by conjugate gradients preconditioned with one multigrid cycle.
    #[allow(clippy::too_many_arguments)]
    fn regularise_and_solve(
        &mut self,
        geo: &Geometry,
        values: &mut [f64],
        rhs: &mut [f64],
        (ridge, damping): (f64, f64),
        reuse: Option<(f64, bool)>,
        forcing: f64,
        timings: &mut Timings,
    ) -> Result<bool> {
        self.regularise(geo, values, (ridge, damping));
        if !self.exported {
            self.exported = true;
            if let Some(dir) = export::export_dir() {
                let _ = export::write_system(&dir, self.pattern.symbolic(), values, rhs);
            }
        }
        self.last_seconds = (0.0, 0.0);
        if self.multigrid.is_some() {
            // keep the hierarchy only on one-dimensional tangent spaces (S¹): on S² the kept
            // transfers hold frames of an earlier iterate and CG needed 60 iterations where a
            // fresh hierarchy needed 11–19 (300² and 1000² squares, see `multigrid_solve`)
            let reuse = reuse.is_some() && self.manifold.dim() == 1;
            return self.multigrid_solve(geo, values, rhs, forcing, reuse, timings);
        }
        if self.ambient_path && self.ambient.is_some() {
            return Ok(self.ambient_solve(geo, values, rhs, forcing, timings));
        }
        let chol = match &mut self.chol {
            Some(c) => c,
            slot => slot.insert(Cholesky::analyse(
                &self.pattern,
                available_memory(),
                self.order.as_deref(),
            )?),
        };
        chol.last_seconds = (0.0, 0.0);
        if std::mem::take(&mut self.first_system_reusable) && chol.is_valid() {
            // flat N, new data, same matrix (see `set_data`)
            chol.solve(rhs);
            self.last_seconds = chol.last_seconds;
            return Ok(rhs.iter().all(|v| v.is_finite()));
        }
        // Auto: grids of at least REUSE_MIN_UNKNOWNS unknowns, at most REUSE_AUTO_CG
        // iterations (decided by size, not by measured times, so that results do not depend on
        // the machine's load); at every size where the energy's blocks are constant (log-map
        // terms, flat N): successive matrices then differ by the data blocks only, so the kept
        // factor is a near-exact preconditioner however large the steps (the 14k-node hue
        // image with log-map differences: 1 factorisation and 4 CG iterations on its grid
        // instead of 3 factorisations, 78–82 ms instead of 106–109 ms, interleaved runs)
        let unknowns = rhs.len();
        let reuse = reuse.and_then(|(eta, always)| {
            let cap = if always {
                REUSE_MAX_CG
            } else if unknowns >= REUSE_MIN_UNKNOWNS || self.constant_energy_hessian {
                REUSE_AUTO_CG
            } else {
                0
            };
            (chol.is_valid() && cap > 0).then_some((eta, cap))
        });
        if let Some((eta, affordable)) = reuse {
            let b = rhs.to_vec();
            let out = linear::pcg(&self.pattern, values, chol, rhs, eta, affordable);
            timings.cg_iterations += out.iterations;
            if out.converged && rhs.iter().all(|v| v.is_finite()) {
                timings.inexact_steps += 1;
                self.last_seconds = chol.last_seconds;
                return Ok(true);
            }
            rhs.copy_from_slice(&b);
        }
        timings.factorisations += 1;
        let solve_before = chol.last_seconds.1;
        let ok = chol.factor_solve(&self.pattern, values, rhs);
        chol.last_seconds.1 += solve_before;
        self.last_seconds = chol.last_seconds;
        self.factor_seconds = chol.last_seconds.0;
        Ok(ok)
    }

    /// Add the step regulariser (ridge λ|u_a − u_b|² over the grid's edges, λ = `ridge` × the
    /// mean diagonal) and the Levenberg–Marquardt `damping` (× the mean diagonal) to `values`.
    fn regularise(&self, geo: &Geometry, values: &mut [f64], (ridge, damping): (f64, f64)) {
        let (p, m) = (self.manifold.ambient_dim(), self.manifold.dim());
        let diag = self.pattern.diagonal(values);
        let mean = diag.iter().map(|d| d.abs()).sum::<f64>() / diag.len().max(1) as f64;
        let lambda = ridge * mean.max(1e-300);
        let mut blk = vec![0.0; m * m];
        let eye: Vec<f64> = (0..m * m)
            .map(|k| if k % (m + 1) == 0 { lambda } else { 0.0 })
            .collect();
        for &(a, b) in self.edges {
            // λ|u_a − u_b|²: +λI on both diagonals, −λ B_aᵀB_b off the diagonal
            self.pattern.add_block(values, a, a, &eye);
            self.pattern.add_block(values, b, b, &eye);
            let (hi, lo) = if a > b { (a, b) } else { (b, a) };
            let (bh, bl) = (geo.basis(hi, p, m), geo.basis(lo, p, m));
            for r in 0..m {
                for c in 0..m {
                    blk[r * m + c] =
                        -lambda * (0..p).map(|i| bh[i * m + r] * bl[i * m + c]).sum::<f64>();
                }
            }
            self.pattern.add_block(values, hi, lo, &blk);
        }
        if damping > 0.0 {
            self.pattern
                .add_diagonal(values, &vec![damping * mean; diag.len()]);
        }
    }

    /// The ambient path of [`Solver::regularise_and_solve`] (see [`Solver::precondition_with`]).
    fn ambient_solve(
        &mut self,
        geo: &Geometry,
        values: &[f64],
        rhs: &mut [f64],
        forcing: f64,
        timings: &mut Timings,
    ) -> bool {
        let (p, m) = (self.manifold.ambient_dim(), self.manifold.dim());
        let n = self.nodes;
        let forcing = forcing.max(AMBIENT_FORCING);
        let chol = &self.ambient.as_ref().expect("ambient path").0;
        let clock = std::time::Instant::now();
        let mut lifted = vec![0.0f32; n * p];
        let pattern = &self.pattern;
        let out = linear::pcg_with(
            |x, y| linear::sym_matvec(pattern, values, x, y),
            |z| {
                for j in 0..n {
                    let b = geo.basis(j, p, m);
                    for c in 0..p {
                        lifted[c * n + j] =
                            (0..m).map(|a| b[c * m + a] * z[j * m + a]).sum::<f64>() as f32;
                    }
                }
                chol.solve_columns(&mut lifted, p);
                for j in 0..n {
                    let b = geo.basis(j, p, m);
                    for a in 0..m {
                        z[j * m + a] = (0..p)
                            .map(|c| b[c * m + a] * f64::from(lifted[c * n + j]))
                            .sum();
                    }
                }
            },
            rhs,
            forcing,
            MULTIGRID_MAX_CG,
        );
        timings.cg_iterations += out.iterations;
        timings.cg_per_step.push(out.iterations);
        timings.inexact_steps += 1;
        self.last_seconds = (0.0, clock.elapsed().as_secs_f64());
        let finite = rhs.iter().all(|v| v.is_finite());
        finite && out.usable(MULTIGRID_MAX_CG)
    }

    /// The multigrid path of [`Solver::regularise_and_solve`]: build the hierarchy for this
    /// matrix (tangent bases of the current iterate for the prolongation) and solve by
    /// preconditioned conjugate gradients to relative residual `forcing` (at least
    /// [`MULTIGRID_MIN_FORCING`]). With `reuse` (after a full undamped step, as for
    /// [`FactorReuse`]) the previous hierarchy's transfers and coarse levels are kept and only
    /// the finest level (operator and smoother) is updated; if that does not reach the forcing
    /// term, the hierarchy is built afresh and the system solved again. `Ok(false)` if the
    /// matrix is not positive definite (a level's diagonal block or coarsest factorisation,
    /// or a conjugate-gradient curvature pᵀAp ≤ 0).
    fn multigrid_solve(
        &mut self,
        geo: &Geometry,
        values: &[f64],
        rhs: &mut [f64],
        forcing: f64,
        reuse: bool,
        timings: &mut Timings,
    ) -> Result<bool> {
        let (p, m) = (self.manifold.ambient_dim(), self.manifold.dim());
        let forcing = forcing.max(MULTIGRID_MIN_FORCING);
        let (shape, mg) = self.multigrid.as_mut().expect("multigrid path");
        let (mut setup, mut solve) = (0.0, 0.0);
        let clock = std::time::Instant::now();
        let fine = block_sparse::BlockCsr::from_lower(&self.pattern, values);
        let (mut fine, b) = if reuse && mg.is_set_up() {
            match mg.update_fine(fine) {
                Ok(()) => (None, Some(rhs.to_vec())),
                Err(fine) => (Some(fine), None),
            }
        } else {
            (Some(fine), None)
        };
        setup += clock.elapsed().as_secs_f64();
        let mut usable = false;
        for attempt in 0..2 {
            if let Some(a) = fine.take() {
                let clock = std::time::Instant::now();
                let ok = mg.setup(shape, a, p, |k| geo.basis(k, p, m))?;
                setup += clock.elapsed().as_secs_f64();
                timings.factorisations += 1;
                if !ok {
                    break;
                }
            }
            let clock = std::time::Instant::now();
            let mgr = &*mg;
            let out = linear::pcg_with(
                |x, y| mgr.fine().matvec(x, y),
                |z| mgr.precondition(z),
                rhs,
                forcing,
                MULTIGRID_MAX_CG,
            );
            solve += clock.elapsed().as_secs_f64();
            timings.cg_iterations += out.iterations;
            timings.cg_per_step.push(out.iterations);
            let finite = rhs.iter().all(|v| v.is_finite());
            if attempt == 0 && b.is_some() {
                if out.converged && finite {
                    usable = true;
                    break;
                }
                // the kept hierarchy is not good enough: build it for this matrix
                rhs.copy_from_slice(b.as_deref().expect("kept right-hand side"));
                fine = Some(mgr.fine().clone());
                continue;
            }
            // not converged: a positive-curvature failure (pᵀAp ≤ 0) leaves a residual ≥ the
            // last one; the cap leaves a descent direction that the line search can use
            usable = finite && out.usable(MULTIGRID_MAX_CG);
            break;
        }
        timings.multigrid_setup += setup;
        timings.multigrid_levels = shape.coarse_levels();
        timings.multigrid_coarsest = mg.coarsest_unknowns();
        timings.inexact_steps += 1;
        self.last_seconds = (setup, solve);
        Ok(usable)
    }

    /// Assemble the gradient and the Hessian model at `psi` (see the module docs).
    ///
    /// Terms and data are split into contiguous ranges assembled on rayon's threads, each into
    /// its own value and gradient arrays, which are then added: the system's pattern is fixed,
    /// so every thread scatters straight into the CSC value layout (no triplets, no sort).
    /// Assembly is a third of the CPU time on the large grids (perf profile of the 500² hue
    /// problem), so splitting it over the 2 cores is the one parallel part; its wall-clock gain
    /// could not be measured cleanly on the shared machine (load 7–9 during the session).
    /// Problems below [`PARALLEL_ASSEMBLY_TERMS`] terms stay sequential (thread start-up and
    /// the extra reduction would cost more than they save). `parts` says what to compute for
    /// the energy terms and for the data terms ([`Part`]); `values` is touched only by parts
    /// that are [`Part::Full`].
    fn assemble(
        &self,
        psi: &[f64],
        geo: &Geometry,
        model: StepModel,
        values: &mut [f64],
        grad: &mut [f64],
        parts: (Part, Part),
    ) {
        let count = |part: Part, n: usize| if part == Part::Skip { 0 } else { n };
        let (nt, nd) = (
            count(parts.0, self.terms.len()),
            count(parts.1, self.data.len()),
        );
        let hessian = (parts.0 == Part::Full, parts.1 == Part::Full);
        // chart coordinates of the nodes for log-map terms (one atan2 per node on S¹)
        let charts = if nt > 0 && self.constant_energy_hessian && !self.manifold.is_flat() {
            crate::energy::node_charts(self.manifold, psi)
        } else {
            None
        };
        let charts = charts.as_ref();
        let threads = rayon::current_num_threads().max(1);
        if threads == 1 || nt < PARALLEL_ASSEMBLY_TERMS {
            self.assemble_range(psi, geo, model, 0..nt, 0..nd, values, grad, hessian, charts);
            return;
        }
        let chunk = |k: usize, n: usize| k * n / threads..(k + 1) * n / threads;
        let chunks: Vec<(Vec<f64>, Vec<f64>)> = (1..threads)
            .into_par_iter()
            .map(|k| {
                let mut v = vec![
                    0.0;
                    if hessian.0 || hessian.1 {
                        values.len()
                    } else {
                        0
                    }
                ];
                let mut g = vec![0.0; grad.len()];
                self.assemble_range(
                    psi,
                    geo,
                    model,
                    chunk(k, nt),
                    chunk(k, nd),
                    &mut v,
                    &mut g,
                    hessian,
                    charts,
                );
                (v, g)
            })
            .collect();
        // (the first chunk on this thread while the others run would be better still; rayon's
        // join does that, but the collect above keeps the reduction order deterministic)
        self.assemble_range(
            psi,
            geo,
            model,
            chunk(0, nt),
            chunk(0, nd),
            values,
            grad,
            hessian,
            charts,
        );
        for (v, g) in chunks {
            values.iter_mut().zip(&v).for_each(|(a, b)| *a += b);
            grad.iter_mut().zip(&g).for_each(|(a, b)| *a += b);
        }
    }

    /// The gradient and the Newton matrix at `psi` (`values` and `grad` zero on entry). Where
    /// the energy terms' blocks do not depend on the iterate (`constant_energy_hessian`: the
    /// log-map terms on a circle, torus or product with R^p, blocks 2w c_α c_β I), they are
    /// assembled on the first call and copied on every later one; only their gradient and the
    /// data terms are assembled again. This halves the assembly of a megapixel hue fit, and
    /// the matrices of successive steps then differ only by the data terms' blocks (identical
    /// for data at grid nodes), so the previous factorisation solves the next system in one
    /// conjugate-gradient iteration ([`FactorReuse`]). On flat N the same holds for every term.
    /// The energy's gradient is still assembled term by term, not as the kept matrix times the
    /// values: a residual r = Σ_j c_j Ψ_j cancels before it is scaled, the product after (on a
    /// 401-node line that left 4e-7 of round-off in the gradient, steps of 1e-9, and the
    /// iteration never reached the tolerance 1e-10).
    fn assemble_system(
        &mut self,
        psi: &[f64],
        geo: &Geometry,
        model: StepModel,
        values: &mut [f64],
        grad: &mut [f64],
    ) {
        if !self.constant_energy_hessian {
            self.assemble(psi, geo, model, values, grad, (Part::Full, Part::Full));
            return;
        }
        match &self.energy_hessian {
            Some(energy) => {
                values.copy_from_slice(energy);
                self.assemble(psi, geo, model, values, grad, (Part::Gradient, Part::Full));
            }
            None => {
                self.assemble(psi, geo, model, values, grad, (Part::Full, Part::Skip));
                self.energy_hessian = Some(values.to_vec());
                self.assemble(psi, geo, model, values, grad, (Part::Skip, Part::Full));
            }
        }
    }

    /// [`Solver::assemble`] of the energy terms `terms` and the data `data` only.
    ///
    /// Compiled separately for the (p, m) = (2, 1) of S¹ ⊂ R², so that the small loops over
    /// ambient and tangent coordinates have constant bounds and are unrolled; one body serves
    /// every N (`P = M = 0`: the dimensions at run time). Measured on the 14k-node hue image
    /// (embedded stencils; least assembly time of 21 fits, six interleaved pairs): 37–50 ms →
    /// 34–44 ms, a mean gain of 12 % on a machine whose noise was as large. The same for
    /// S² ⊂ R³ gave nothing measurable (300² square: 0.54–0.68 s either way), so it is not
    /// compiled.
    #[allow(clippy::too_many_arguments)]
    fn assemble_range(
        &self,
        psi: &[f64],
        geo: &Geometry,
        model: StepModel,
        terms: std::ops::Range<usize>,
        data_range: std::ops::Range<usize>,
        values: &mut [f64],
        grad: &mut [f64],
        hessian: (bool, bool),
        charts: Option<&(Vec<f64>, Vec<f64>)>,
    ) {
        let man = self.manifold;
        let f = match (man.ambient_dim(), man.dim()) {
            (2, 1) => Self::assemble_range_in::<2, 1>,
            (3, 2) if man.is_unit_sphere() => Self::assemble_range_in::<3, 2>,
            _ => Self::assemble_range_in::<0, 0>,
        };
        f(
            self, psi, geo, model, terms, data_range, values, grad, hessian, charts,
        );
    }

    /// One embedded term w |P_k r|², r = Σ_α c_α Ψ_α, on the unit sphere S^m ⊂ R^(m+1)
    /// (p = `P`, m = `M`: the circle and S²), with its exact Newton blocks in closed form: the
    /// generic assembly's projector derivatives, cross terms and second fundamental form
    /// reduce to dot products, and each node pair gets one block instead of up to three.
    ///
    /// With P_k = I − x xᵀ (x = Ψ_k) the term is w (|r|² − g²), g = x·r. Along the
    /// retraction each Ψ_α moves with velocity B_α and acceleration −Ψ_α (II(u, v) = −⟨u, v⟩ Ψ
    /// on the sphere), and x with B_k and −x. Treating x as one more stencil position (at node
    /// k) and writing F_α = B_kᵀ B_α, ρ = P_k r, ρ_f = B_kᵀ r, χ_α = B_αᵀ x:
    ///
    /// * gradient: 2w c_α B_αᵀ ρ at α, −2w g ρ_f at k (from x);
    /// * block (α, β): 2w c_α c_β F_αᵀ F_β, plus −2w c_α (Ψ_α·ρ) I on α = β;
    /// * block (α, x): −2w c_α (χ_α ρ_fᵀ + g F_αᵀ);
    /// * block (x, x): 2w (g² I − ρ_f ρ_fᵀ),
    ///
    /// summed over the position pairs of each node pair. On S¹ (u = B_k the unit tangent,
    /// ρ_f = u·r) the term is w (Σ_α c_α sin(θ_α − θ_k))². Checked against central
    /// differences of the objective by `assembly_check` (circle and S², with and without a
    /// metric) and against the generic assembly by
    /// `closed_form_sphere_terms_match_the_generic_assembly`.
    #[allow(clippy::too_many_arguments)]
    fn sphere_term<const P: usize, const M: usize>(
        &self,
        psi: &[f64],
        geo: &Geometry,
        idx: &[usize],
        coef: &[f64],
        w: f64,
        center: usize,
        values: &mut [f64],
        grad: &mut [f64],
        hessian: bool,
    ) {
        // stencils hold at most 2·3 + 3 = 9 entries in 2-D (Christoffel terms included);
        // larger ones (3-D boxes) take the generic path, see `assemble_range_in`
        let s = idx.len();
        debug_assert!(s < SPHERE_TERM_MAX && P == M + 1 && M <= 2);
        let x = &psi[center * P..(center + 1) * P];
        let bk = geo.basis(center, P, M);
        let mut r = [0.0; P];
        for (&j, &c) in idx.iter().zip(coef) {
            for i in 0..P {
                r[i] += c * psi[j * P + i];
            }
        }
        let g: f64 = (0..P).map(|i| x[i] * r[i]).sum();
        let mut rho = [0.0; P];
        for i in 0..P {
            rho[i] = r[i] - g * x[i];
        }
        let mut rho_f = [0.0; M];
        for a in 0..M {
            rho_f[a] = (0..P).map(|i| bk[i * M + a] * r[i]).sum();
        }
        // per stencil position: F_α (M × M, [a][b] = B_k[:, a]·B_α[:, b]), χ_α, Ψ_α·ρ
        let mut frames = [[[0.0; M]; M]; SPHERE_TERM_MAX];
        let mut chi = [[0.0; M]; SPHERE_TERM_MAX];
        let mut psi_rho = [0.0; SPHERE_TERM_MAX];
        let ww = 2.0 * w;
        for (al, (&j, &c)) in idx.iter().zip(coef).enumerate() {
            let (bj, pj) = (geo.basis(j, P, M), &psi[j * P..(j + 1) * P]);
            for a in 0..M {
                for b in 0..M {
                    frames[al][a][b] = (0..P).map(|i| bk[i * M + a] * bj[i * M + b]).sum();
                }
                chi[al][a] = (0..P).map(|i| bj[i * M + a] * x[i]).sum();
                let gr: f64 = (0..P).map(|i| bj[i * M + a] * rho[i]).sum();
                grad[j * M + a] += ww * c * gr;
            }
            psi_rho[al] = (0..P).map(|i| pj[i] * rho[i]).sum();
        }
        for a in 0..M {
            grad[center * M + a] -= ww * g * rho_f[a];
        }
        if !hessian {
            return;
        }
        // position s is x (node k)
        let node = |al: usize| if al == s { center } else { idx[al] };
        let mut blk = [0.0; 4];
        let blk = &mut blk[..M * M];
        for al in 0..=s {
            let i = node(al);
            for be in 0..=s {
                let j = node(be);
                if j > i {
                    continue;
                }
                for a in 0..M {
                    for b in 0..M {
                        blk[a * M + b] = match (al == s, be == s) {
                            (false, false) => {
                                let ff: f64 =
                                    (0..M).map(|e| frames[al][e][a] * frames[be][e][b]).sum();
                                let diag = if al == be && a == b {
                                    -coef[al] * psi_rho[al]
                                } else {
                                    0.0
                                };
                                ww * (coef[al] * coef[be] * ff + diag)
                            }
                            (false, true) => {
                                -ww * coef[al] * (chi[al][a] * rho_f[b] + g * frames[al][b][a])
                            }
                            (true, false) => {
                                -ww * coef[be] * (chi[be][b] * rho_f[a] + g * frames[be][a][b])
                            }
                            (true, true) => {
                                let d = if a == b { g * g } else { 0.0 };
                                ww * (d - rho_f[a] * rho_f[b])
                            }
                        };
                    }
                }
                self.pattern.add_block_of::<M>(values, i, j, blk);
            }
        }
    }

    /// [`Solver::assemble_range`] with p = `P`, m = `M` known at compile time (0: at run time).
    #[allow(clippy::too_many_arguments)]
    fn assemble_range_in<const P: usize, const M: usize>(
        &self,
        psi: &[f64],
        geo: &Geometry,
        model: StepModel,
        terms: std::ops::Range<usize>,
        data_range: std::ops::Range<usize>,
        values: &mut [f64],
        grad: &mut [f64],
        (hessian_terms, hessian_data): (bool, bool),
        charts: Option<&(Vec<f64>, Vec<f64>)>,
    ) {
        let man = self.manifold;
        let (p, m) = if P > 0 {
            (P, M)
        } else {
            (man.ambient_dim(), man.dim())
        };
        let newton = model == StepModel::Newton && !man.is_flat();
        let frozen = model == StepModel::PaperFrozenProjector;
        // the Newton model's embedded terms on S¹ and S² in closed form (`Solver::sphere_term`)
        let sphere = P == M + 1 && M > 0 && newton && man.is_unit_sphere();
        let mut local = LocalSystem::default();
        let mut r = vec![0.0; p];
        let mut rho = vec![0.0; p];
        let mut last_center = NO_CENTER;
        let mut center_geo = CenterGeometry::default();
        let mut frames: Vec<f64> = Vec::new();
        let mut rho_f: Vec<f64> = Vec::new();
        let mut tv: Vec<f64> = vec![0.0; m * p];
        let mut lv = vec![0.0; p];
        // the energy terms' blocks go straight into `values` (see below): the local system
        // collects their gradient only
        local.hessian = false;
        let mut cross = vec![0.0; m * m];
        // energy terms
        let mut rf = vec![0.0; m];
        let mut blk = vec![0.0; m * m];
        for t in terms {
            let (idx, coef) = self.terms.stencil(t);
            let w = self.terms.weight[t];
            let center = self.terms.center[t];
            if man.is_flat() || self.terms.log_map(t, man) {
                // a term on R^p, or a log-map term, straight into `grad` and `values`. On R^p
                // the tangent coordinates are the embedding's, r = Σ_j c_j Ψ_j and the blocks
                // are 2w c_α c_β I. A log-map term's frames F_α =
                // B_kᵀ T_{α→k} B_α (flat N: the derivative of log_{Ψ_k}(Ψ_α) in the tangent
                // coordinates) are I, since the tangent basis of a manifold with a parallel
                // transport is a parallel frame (its contract, checked by the shared manifold
                // tests); F_k = I too (the coefficients sum to zero, so the centre's
                // derivative −Σ_{j≠k} c_j is its own coefficient). So its gradient is
                // 2w c_α ρ_f, ρ_f = B_kᵀ Σ_j c_j log_{Ψ_k}(Ψ_j), and its Newton blocks are
                // 2w c_α c_β I: exact (no projector, and the retraction's second-order part is
                // normal to the chart)
                if man.is_flat() {
                    rf.iter_mut().for_each(|v| *v = 0.0);
                    for (&j, &c) in idx.iter().zip(coef) {
                        for (a, v) in rf.iter_mut().enumerate() {
                            *v += c * psi[j * m + a];
                        }
                    }
                } else {
                    log_map_residual(man, psi, geo, center, idx, coef, charts, &mut lv, &mut rf);
                }
                for (&j, &c) in idx.iter().zip(coef) {
                    for (a, v) in rf.iter().enumerate() {
                        grad[j * m + a] += 2.0 * w * c * v;
                    }
                }
                if hessian_terms {
                    for (&i, &ci) in idx.iter().zip(coef) {
                        for (&j, &cj) in idx.iter().zip(coef) {
                            if i < j {
                                continue;
                            }
                            let v = 2.0 * w * ci * cj;
                            for (e, b) in blk.iter_mut().enumerate() {
                                *b = if e % (m + 1) == 0 { v } else { 0.0 };
                            }
                            self.pattern.add_block_of::<M>(values, i, j, &blk);
                        }
                    }
                }
                continue;
            }
            // embedded terms on curved N: r = Σ_j c_j Ψ_j (the others took the branch above)
            if sphere && center != NO_CENTER && idx.len() < SPHERE_TERM_MAX {
                self.sphere_term::<P, M>(
                    psi,
                    geo,
                    idx,
                    coef,
                    w,
                    center,
                    values,
                    grad,
                    hessian_terms,
                );
                continue;
            }
            local.reset(idx, center, m);
            r.iter_mut().for_each(|v| *v = 0.0);
            for (&j, &c) in idx.iter().zip(coef) {
                for i in 0..p {
                    r[i] += c * psi[j * p + i];
                }
            }
            let projected = center != NO_CENTER && !man.is_flat();
            if projected && center != last_center {
                center_geo.compute(
                    man,
                    &psi[center * p..(center + 1) * p],
                    geo.basis(center, p, m),
                    newton || !frozen,
                    newton,
                );
                last_center = center;
            }
            // Frame coordinates: with P = B_k B_kᵀ, |P δr|² = |B_kᵀ δr|², so a projected term
            // works in the centre's tangent coordinates (q = m rows), an unprojected one in the
            // embedding (q = p rows). F_α = B_kᵀ B_α or B_α (q × m), ρ_f = B_kᵀ r or r.
            let s = idx.len();
            let q = if projected { m } else { p };
            frames.clear();
            frames.resize(s * q * m, 0.0);
            rho_f.clear();
            rho_f.resize(q, 0.0);
            if projected {
                let bk = geo.basis(center, p, m);
                for a in 0..m {
                    rho_f[a] = (0..p).map(|i| bk[i * m + a] * r[i]).sum();
                }
                for i in 0..p {
                    rho[i] = (0..m).map(|a| bk[i * m + a] * rho_f[a]).sum();
                }
                for (al, &j) in idx.iter().enumerate() {
                    let bj = geo.basis(j, p, m);
                    let f = &mut frames[al * q * m..(al + 1) * q * m];
                    for a in 0..m {
                        for b in 0..m {
                            f[a * m + b] = (0..p).map(|i| bk[i * m + a] * bj[i * m + b]).sum();
                        }
                    }
                }
            } else {
                rho.copy_from_slice(&r);
                rho_f.copy_from_slice(&r);
                for (al, &j) in idx.iter().enumerate() {
                    frames[al * q * m..(al + 1) * q * m].copy_from_slice(geo.basis(j, p, m));
                }
            }
            // gradient 2w c_α F_αᵀ ρ_f (into the local gradient, scattered below) and the
            // Newton blocks, written straight into `values`: only blocks (i, j) with node i ≥ j
            // are stored, so a dense local Hessian (s² values to clear and copy per term, 784
            // on S²) is never formed. A node listed twice in a stencil contributes both
            // orders on its diagonal block, of which `add_block` takes the lower triangles.
            for al in 0..s {
                let fa = &frames[al * q * m..(al + 1) * q * m];
                for a in 0..m {
                    local.g[al * m + a] +=
                        2.0 * w * coef[al] * (0..q).map(|i| fa[i * m + a] * rho_f[i]).sum::<f64>();
                }
                if !hessian_terms {
                    continue;
                }
                // Gauss–Newton blocks 2w c_α c_β F_αᵀ F_β
                for be in 0..s {
                    if idx[be] > idx[al] {
                        continue;
                    }
                    let fb = &frames[be * q * m..(be + 1) * q * m];
                    let cc = 2.0 * w * coef[al] * coef[be];
                    for a in 0..m {
                        for b in 0..m {
                            let v: f64 = (0..q).map(|i| fa[i * m + a] * fb[i * m + b]).sum();
                            blk[a * m + b] = cc * v;
                        }
                    }
                    self.pattern
                        .add_block_of::<M>(values, idx[al], idx[be], &blk);
                }
            }
            if projected && !frozen {
                // gradient of the projector: w ⟨r, dP[b_a] r⟩ at the centre
                let lk = local.slot(center);
                center_geo.dp_times(&r, p, m, &mut tv);
                for a in 0..m {
                    local.g[lk * m + a] += w * (0..p).map(|i| tv[a * p + i] * r[i]).sum::<f64>();
                }
                if newton && hessian_terms {
                    // cross terms 2w c_α X_α in block (k, α) and its transpose in (α, k),
                    // X_α[a][b] = (dP_a r) · B_α[:, b] (a: the centre's, b: α's coordinate)
                    for (al, &j) in idx.iter().enumerate() {
                        let bj = geo.basis(j, p, m);
                        let cc = 2.0 * w * coef[al];
                        for a in 0..m {
                            for b in 0..m {
                                let x: f64 = (0..p).map(|i| tv[a * p + i] * bj[i * m + b]).sum();
                                cross[a * m + b] = cc * x;
                            }
                        }
                        for a in 0..m {
                            for b in 0..m {
                                blk[a * m + b] = match center.cmp(&j) {
                                    std::cmp::Ordering::Greater => cross[a * m + b],
                                    std::cmp::Ordering::Less => cross[b * m + a],
                                    std::cmp::Ordering::Equal => {
                                        cross[a * m + b] + cross[b * m + a]
                                    }
                                };
                            }
                        }
                        self.pattern
                            .add_block_of::<M>(values, center.max(j), center.min(j), &blk);
                    }
                    // w ⟨r, d²P[b_a, b_b] r⟩ (symmetric in a, b)
                    for a in 0..m {
                        for b in 0..m {
                            let d2 = center_geo.d2p(a, b, p, m);
                            let mut v = 0.0;
                            for i in 0..p {
                                let row: f64 = (0..p).map(|k| d2[i * p + k] * r[k]).sum();
                                v += r[i] * row;
                            }
                            blk[a * m + b] = w * v;
                        }
                    }
                    self.pattern.add_block_of::<M>(values, center, center, &blk);
                }
            }
            if newton && hessian_terms {
                // retraction: 2w c_α W_α(ρ) (symmetric, Π is)
                for (al, &j) in idx.iter().enumerate() {
                    let sff = geo.sff(j, p, m);
                    for a in 0..m {
                        for b in 0..m {
                            let v: f64 = (0..p).map(|i| rho[i] * sff[(a * m + b) * p + i]).sum();
                            blk[a * m + b] = 2.0 * w * coef[al] * v;
                        }
                    }
                    self.pattern.add_block_of::<M>(values, j, j, &blk);
                }
            }
            local.scatter(&self.pattern, values, grad, m);
        }
        // data terms
        local.hessian = hessian_data;
        let data = self.data;
        let mut zq = vec![0.0; p];
        let mut q = vec![0.0; p];
        let mut jac = vec![0.0; p * p];
        let mut bq = vec![0.0; p * m];
        let mut v = vec![0.0; p];
        let mut hq = vec![0.0; m * m];
        for i in data_range {
            let nodes = &data.nodes[i * data.corners..(i + 1) * data.corners];
            let ws = &data.weights[i * data.corners..(i + 1) * data.corners];
            let y = &data.y[i * p..(i + 1) * p];
            data.interpolate(i, psi, p, &mut zq);
            man.project(&zq, &mut q);
            man.project_jacobian(&zq, &mut jac);
            man.tangent_basis(&q, &mut bq);
            man.log(&q, y, &mut v);
            if model == StepModel::Newton {
                man.half_dist2_hessian(&q, y, &bq, &mut hq);
            } else {
                hq.iter_mut()
                    .enumerate()
                    .for_each(|(k, h)| *h = if k % (m + 1) == 0 { 1.0 } else { 0.0 });
            }
            // γ = Jᵀ(−2v)
            let gamma: Vec<f64> = (0..p)
                .map(|b| (0..p).map(|a| -2.0 * jac[a * p + b] * v[a]).sum())
                .collect();
            local.reset(nodes, NO_CENTER, m);
            // K_α = B_qᵀ J B_α
            let mut ks = vec![0.0; nodes.len() * m * m];
            for (al, &j) in nodes.iter().enumerate() {
                let bj = geo.basis(j, p, m);
                let la = local.slot(j);
                for a in 0..m {
                    local.g[la * m + a] +=
                        data.c * ws[al] * (0..p).map(|k| bj[k * m + a] * gamma[k]).sum::<f64>();
                }
                let jb: Vec<f64> = (0..p * m)
                    .map(|e| {
                        let (r0, c0) = (e / m, e % m);
                        (0..p).map(|k| jac[r0 * p + k] * bj[k * m + c0]).sum()
                    })
                    .collect();
                for a in 0..m {
                    for b in 0..m {
                        ks[al * m * m + a * m + b] =
                            (0..p).map(|k| bq[k * m + a] * jb[k * m + b]).sum();
                    }
                }
            }
            for al in 0..if local.hessian { nodes.len() } else { 0 } {
                let la = local.slot(nodes[al]);
                for be in 0..nodes.len() {
                    let lb = local.slot(nodes[be]);
                    let cc = 2.0 * data.c * ws[al] * ws[be];
                    if cc == 0.0 {
                        continue;
                    }
                    let ka = &ks[al * m * m..(al + 1) * m * m];
                    let kb = &ks[be * m * m..(be + 1) * m * m];
                    for a in 0..m {
                        for b in 0..m {
                            let mut s = 0.0;
                            for c in 0..m {
                                for d in 0..m {
                                    s += ka[c * m + a] * hq[c * m + d] * kb[d * m + b];
                                }
                            }
                            local.add(la, lb, a, b, cc * s);
                        }
                    }
                }
            }
            if newton {
                for (al, &j) in nodes.iter().enumerate() {
                    let la = local.slot(j);
                    let sff = geo.sff(j, p, m);
                    for a in 0..m {
                        for b in 0..m {
                            let val: f64 =
                                (0..p).map(|k| gamma[k] * sff[(a * m + b) * p + k]).sum();
                            local.add(la, la, a, b, data.c * ws[al] * val);
                        }
                    }
                }
            }
            local.scatter(&self.pattern, values, grad, m);
        }
    }
}

/// Per-node geometry at the current iterate: tangent bases and second fundamental forms.
struct Geometry {
    basis: Vec<f64>,
    sff: Vec<f64>,
    /// Nodes on ∂N with their outward unit conormal in tangent coordinates, a = Bᵀν / |Bᵀν|
    /// (empty unless [`Manifold::has_boundary`]).
    boundary: Vec<(usize, Vec<f64>)>,
}

impl Geometry {
    fn compute(man: &dyn Manifold, psi: &[f64], nodes: usize, with_sff: bool) -> Self {
        Self::compute_aligned(man, psi, nodes, with_sff, None)
    }

    /// [`Geometry::compute`] with every two-dimensional tangent basis turned towards the one
    /// in `previous` (the last iterate's, same layout): B ← B R with R the orthogonal polar
    /// factor of Bᵀ B_prev, the orthonormal basis of the new tangent plane closest to the old
    /// one. Any orthonormal basis gives the same Newton step, but the manifolds' own bases are
    /// not continuous functions of the point (the sphere's Householder basis switches with the
    /// largest coordinate; no continuous frame exists on S²), and a node whose basis switched
    /// between steps turns its rows of the Newton matrix, so that the previous factorisation is
    /// no preconditioner for the next system ([`FactorReuse`]). Only for m = 2 (S², surfaces):
    /// S¹, tori and products of them have parallel frames already, which the log-map
    /// assembly relies on, and SO(3)'s basis is continuous.
    fn compute_aligned(
        man: &dyn Manifold,
        psi: &[f64],
        nodes: usize,
        with_sff: bool,
        previous: Option<&[f64]>,
    ) -> Self {
        let (p, m) = (man.ambient_dim(), man.dim());
        let mut basis = vec![0.0; nodes * p * m];
        let previous = previous.filter(|b| m == 2 && b.len() == basis.len());
        // The conormal is asked right after the basis of the same point, so that a mesh's
        // closest-point cache answers it instead of a second BVH query per node.
        let with_boundary = man.has_boundary();
        let mut boundary = Vec::new();
        let mut nu = vec![0.0; p];
        for j in 0..nodes {
            let x = &psi[j * p..(j + 1) * p];
            let b = &mut basis[j * p * m..(j + 1) * p * m];
            man.tangent_basis(x, b);
            if let Some(prev) = previous {
                align_plane_basis(b, &prev[j * p * m..(j + 1) * p * m], p);
            }
            if with_boundary && man.boundary_conormal(x, &mut nu) {
                let mut a: Vec<f64> = (0..m)
                    .map(|c| (0..p).map(|i| b[i * m + c] * nu[i]).sum())
                    .collect();
                let len = a.iter().map(|v| v * v).sum::<f64>().sqrt();
                if len > 1e-6 {
                    a.iter_mut().for_each(|v| *v /= len);
                    boundary.push((j, a));
                }
            }
        }
        let mut sff = Vec::new();
        if with_sff && !man.is_flat() {
            sff = vec![0.0; nodes * m * m * p];
            let mut u = vec![0.0; p];
            let mut w = vec![0.0; p];
            let mut tmp = vec![0.0; p];
            for j in 0..nodes {
                let x = &psi[j * p..(j + 1) * p];
                let b = &basis[j * p * m..(j + 1) * p * m];
                for a in 0..m {
                    for c in a..m {
                        for i in 0..p {
                            u[i] = b[i * m + a];
                            w[i] = b[i * m + c];
                        }
                        let base = j * m * m * p;
                        man.second_fundamental_form(x, &u, &w, &mut tmp);
                        sff[base + (a * m + c) * p..base + (a * m + c + 1) * p]
                            .copy_from_slice(&tmp);
                        sff[base + (c * m + a) * p..base + (c * m + a + 1) * p]
                            .copy_from_slice(&tmp);
                    }
                }
            }
        }
        Geometry {
            basis,
            sff,
            boundary,
        }
    }

    fn basis(&self, j: usize, p: usize, m: usize) -> &[f64] {
        &self.basis[j * p * m..(j + 1) * p * m]
    }

    fn sff(&self, j: usize, p: usize, m: usize) -> &[f64] {
        &self.sff[j * m * m * p..(j + 1) * m * m * p]
    }
}

/// Turn the orthonormal basis `b` (p × 2, row-major) of a plane by the orthogonal 2 × 2 matrix
/// R closest to M = bᵀ `prev` (its polar factor), in place: b ← b R. For 2 × 2 matrices the
/// polar factor is (M + s·cof M) / √|det(M + s·cof M)| with s = sign(det M) (a rotation for
/// det M > 0, a reflection for det M < 0); if M is singular (the planes are perpendicular) `b`
/// is left as it is.
fn align_plane_basis(b: &mut [f64], prev: &[f64], p: usize) {
    let mut mm = [0.0; 4];
    for a in 0..2 {
        for c in 0..2 {
            mm[a * 2 + c] = (0..p).map(|i| b[i * 2 + a] * prev[i * 2 + c]).sum();
        }
    }
    let det = mm[0] * mm[3] - mm[1] * mm[2];
    if det.abs() < 1e-12 {
        return;
    }
    let s = det.signum();
    // cofactor matrix of [[a, b], [c, d]] is [[d, −c], [−b, a]]
    let r = [
        mm[0] + s * mm[3],
        mm[1] - s * mm[2],
        mm[2] - s * mm[1],
        mm[3] + s * mm[0],
    ];
    let norm = (r[0] * r[3] - r[1] * r[2]).abs().sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return;
    }
    let r = r.map(|v| v / norm);
    for i in 0..p {
        let (u, v) = (b[i * 2], b[i * 2 + 1]);
        b[i * 2] = u * r[0] + v * r[2];
        b[i * 2 + 1] = u * r[1] + v * r[3];
    }
}

/// Projector derivatives at one stencil centre: dP\[b_a\] and d²P\[b_a, b_b\], p × p each.
#[derive(Default)]
struct CenterGeometry {
    dp: Vec<f64>,
    d2p: Vec<f64>,
}

impl CenterGeometry {
    fn compute(&mut self, man: &dyn Manifold, x: &[f64], basis: &[f64], first: bool, second: bool) {
        let (p, m) = (man.ambient_dim(), man.dim());
        let col = |a: usize| -> Vec<f64> { (0..p).map(|i| basis[i * m + a]).collect() };
        if first {
            self.dp.resize(m * p * p, 0.0);
            for a in 0..m {
                man.projector_derivative(x, &col(a), &mut self.dp[a * p * p..(a + 1) * p * p]);
            }
        }
        if second {
            self.d2p.resize(m * m * p * p, 0.0);
            for a in 0..m {
                for b in a..m {
                    let off = (a * m + b) * p * p;
                    man.projector_second_derivative(
                        x,
                        &col(a),
                        &col(b),
                        &mut self.d2p[off..off + p * p],
                    );
                    if a != b {
                        let src: Vec<f64> = self.d2p[off..off + p * p].to_vec();
                        let off2 = (b * m + a) * p * p;
                        self.d2p[off2..off2 + p * p].copy_from_slice(&src);
                    }
                }
            }
        }
    }

    /// t_a = dP\[b_a\] r for every a (m × p), into `t`.
    fn dp_times(&self, r: &[f64], p: usize, m: usize, t: &mut [f64]) {
        for a in 0..m {
            let d = &self.dp[a * p * p..(a + 1) * p * p];
            for i in 0..p {
                t[a * p + i] = (0..p).map(|k| d[i * p + k] * r[k]).sum();
            }
        }
    }

    fn d2p(&self, a: usize, b: usize, p: usize, m: usize) -> &[f64] {
        let off = (a * m + b) * p * p;
        &self.d2p[off..off + p * p]
    }
}

/// ρ_f = B_kᵀ Σ_j c_j log_{Ψ_k}(Ψ_j) of a log-map term centred at k, in the frame at Ψ_k:
/// from the nodes' chart coordinates where N has a chart (Σ_j c_j wrap(φ_j − φ_k)), else from
/// the logarithms. `lv`: scratch of length p.
#[allow(clippy::too_many_arguments)]
fn log_map_residual(
    man: &dyn Manifold,
    psi: &[f64],
    geo: &Geometry,
    center: usize,
    idx: &[usize],
    coef: &[f64],
    charts: Option<&(Vec<f64>, Vec<f64>)>,
    lv: &mut [f64],
    rf: &mut [f64],
) {
    let (p, m) = (man.ambient_dim(), man.dim());
    rf.iter_mut().for_each(|v| *v = 0.0);
    if let Some((phi, period)) = charts {
        crate::energy::chart_residual((phi, period), center, idx, coef, rf);
        return;
    }
    let pk = &psi[center * p..(center + 1) * p];
    let bk = geo.basis(center, p, m);
    for (&j, &c) in idx.iter().zip(coef) {
        if j != center {
            man.log(pk, &psi[j * p..(j + 1) * p], lv);
            for (a, v) in rf.iter_mut().enumerate() {
                *v += c * (0..p).map(|i| bk[i * m + a] * lv[i]).sum::<f64>();
            }
        }
    }
}

/// Dense local gradient and Hessian over one stencil's nodes, scattered into the global system.
#[derive(Default)]
struct LocalSystem {
    /// Whether the Hessian is wanted (false: gradient only, `add` and the block scatter skip).
    hessian: bool,
    nodes: Vec<usize>,
    g: Vec<f64>,
    h: Vec<f64>,
    blk: Vec<f64>,
}

impl LocalSystem {
    fn reset(&mut self, idx: &[usize], center: usize, m: usize) {
        self.nodes.clear();
        self.nodes.extend_from_slice(idx);
        if center != NO_CENTER && !self.nodes.contains(&center) {
            self.nodes.push(center);
        }
        let s = self.nodes.len() * m;
        self.g.clear();
        self.g.resize(s, 0.0);
        self.h.clear();
        if self.hessian {
            self.h.resize(s * s, 0.0);
        }
    }

    fn slot(&self, node: usize) -> usize {
        self.nodes
            .iter()
            .position(|&n| n == node)
            .expect("node in stencil")
    }

    fn add(&mut self, la: usize, lb: usize, a: usize, b: usize, v: f64) {
        if !self.hessian {
            return;
        }
        let s = self.g.len();
        let m = s / self.nodes.len();
        self.h[(la * m + a) * s + lb * m + b] += v;
    }

    fn scatter(&mut self, pattern: &BlockPattern, values: &mut [f64], grad: &mut [f64], m: usize) {
        let s = self.g.len();
        let mut blk = std::mem::take(&mut self.blk);
        blk.resize(m * m, 0.0);
        for (la, &i) in self.nodes.iter().enumerate() {
            for a in 0..m {
                grad[i * m + a] += self.g[la * m + a];
            }
            if !self.hessian {
                continue;
            }
            for (lb, &j) in self.nodes.iter().enumerate() {
                if i < j {
                    continue;
                }
                for a in 0..m {
                    for b in 0..m {
                        blk[a * m + b] = self.h[(la * m + a) * s + lb * m + b];
                    }
                }
                if i == j {
                    // symmetrise the diagonal block
                    for a in 0..m {
                        for b in 0..a {
                            let v = 0.5 * (blk[a * m + b] + blk[b * m + a]);
                            blk[a * m + b] = v;
                            blk[b * m + a] = v;
                        }
                    }
                }
                pattern.add_block(values, i, j, &blk);
            }
        }
        self.blk = blk;
    }
}

#[cfg(test)]
mod assembly_check;
mod homotopy;
pub(crate) use homotopy::homotopy;

#[cfg(test)]
mod align_tests {
    use super::align_plane_basis;

    fn columns(b: &[f64]) -> ([f64; 3], [f64; 3]) {
        ([b[0], b[2], b[4]], [b[1], b[3], b[5]])
    }

    fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    /// The aligned basis spans the same plane, stays orthonormal, and equals the previous basis
    /// when that spans the same plane, whether the two differ by a rotation or a reflection; a
    /// tilted plane gets the basis closest to the previous one (compared with 3600 rotations
    /// of the fresh basis, the polar factor is at least as close as the best of them).
    #[test]
    fn plane_basis_turns_towards_the_previous_one() {
        // an orthonormal basis of the plane x + 2y + 2z = 0 (rows = coordinates, 2 columns)
        let u = [2.0 / 3.0, -2.0 / 3.0, 1.0 / 3.0];
        let v = [2.0 / 3.0, 1.0 / 3.0, -2.0 / 3.0];
        for (angle, flip) in [(0.3, false), (2.5, false), (-1.9, true), (3.1, true)] {
            let (c, s) = (f64::cos(angle), f64::sin(angle));
            let sign = if flip { -1.0 } else { 1.0 };
            let prev: Vec<f64> = (0..3)
                .flat_map(|i| [c * u[i] + s * v[i], sign * (-s * u[i] + c * v[i])])
                .collect();
            let mut b: Vec<f64> = (0..3).flat_map(|i| [u[i], v[i]]).collect();
            align_plane_basis(&mut b, &prev, 3);
            let err = b
                .iter()
                .zip(&prev)
                .map(|(a, p)| (a - p).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-14, "angle {angle} flip {flip}: {err:e}");
        }
        // previous basis of a tilted plane: the result is orthonormal, in the fresh plane, and
        // no rotation of the fresh basis is closer to the previous one
        let prev = [0.9, 0.1, -0.3, 0.8, 0.3, 0.55];
        let (p0, p1) = columns(&prev);
        let mut b: Vec<f64> = (0..3).flat_map(|i| [u[i], v[i]]).collect();
        align_plane_basis(&mut b, &prev, 3);
        let (b0, b1) = columns(&b);
        let normal = [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0];
        assert!((dot(&b0, &b0) - 1.0).abs() < 1e-14 && (dot(&b1, &b1) - 1.0).abs() < 1e-14);
        assert!(dot(&b0, &b1).abs() < 1e-14);
        assert!(dot(&b0, &normal).abs() < 1e-14 && dot(&b1, &normal).abs() < 1e-14);
        let fit = |x: &[f64; 3], y: &[f64; 3]| dot(x, &p0) + dot(y, &p1);
        let best = (0..3600)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 3600.0;
                let (c, s) = (t.cos(), t.sin());
                let x = [0, 1, 2].map(|i| c * u[i] + s * v[i]);
                let y = [0, 1, 2].map(|i| -s * u[i] + c * v[i]);
                fit(&x, &y).max(fit(&x, &y.map(|e| -e)))
            })
            .fold(f64::MIN, f64::max);
        assert!(fit(&b0, &b1) >= best - 1e-12, "{} < {best}", fit(&b0, &b1));
    }
}

#[cfg(test)]
mod memory_tests {
    use super::{estimate_memory, estimate_memory_for, LinearSolver};
    use crate::manifold::{Circle, Sphere};

    /// The estimate follows the path: on the ambient path of a 1000² → S² fit it stays above
    /// the measured peak (2.8 GiB) and well below the direct path's (8.4 GiB measured, so a
    /// machine that can hold the ambient fit is not refused for the direct one's factor); on
    /// S¹, where the ambient path does not apply, and with the direct solver, it is the direct
    /// estimate.
    #[test]
    fn the_estimate_follows_the_linear_solver() {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        let s2 = Sphere::new(2);
        let ambient = gib(estimate_memory_for(1e6, 2, &s2, LinearSolver::Auto));
        let direct = gib(estimate_memory_for(1e6, 2, &s2, LinearSolver::Direct));
        // above the measured peak (2.8 GiB), below the direct path's
        assert!(ambient > 2.8 && ambient < 6.0, "{ambient}");
        assert!(direct > 8.4, "{direct}");
        assert_eq!(
            estimate_memory_for(1e6, 2, &s2, LinearSolver::Direct),
            estimate_memory(1e6, 2, 2, 3)
        );
        let s1 = Circle::new();
        assert_eq!(
            estimate_memory_for(1e6, 2, &s1, LinearSolver::Ambient),
            estimate_memory(1e6, 2, 1, 2)
        );
    }
}

#[cfg(test)]
mod forcing_tests {
    use super::*;

    /// The confirmation forcing only loosens a system whose predicted change is near the stop
    /// threshold, never beyond [`CONFIRMATION_FORCING`], and never tightens the
    /// Eisenstat–Walker term.
    #[test]
    fn confirmation_forcing_loosens_only_near_the_threshold() {
        let ew = 1e-6;
        assert_eq!(confirmation_forcing(ew, None, 1e-10), ew);
        // far from convergence: 0.1 · 1e-10 / 1e-4 = 1e-7 < η_EW
        assert_eq!(confirmation_forcing(ew, Some(1e-4), 1e-10), ew);
        // predicted 1.4e-10 against 1e-10: 0.07, capped
        assert_eq!(
            confirmation_forcing(ew, Some(1.4e-10), 1e-10),
            CONFIRMATION_FORCING
        );
        // in between: a tenth of the threshold over the prediction
        let eta = confirmation_forcing(ew, Some(1e-7), 1e-10);
        assert!((eta - 1e-4).abs() < 1e-18, "{eta}");
        // a looser Eisenstat–Walker term stays
        assert_eq!(confirmation_forcing(1e-1, Some(1.4e-10), 1e-10), 1e-1);
        assert_eq!(confirmation_forcing(ew, Some(0.0), 1e-10), ew);
    }
}
