//! Every threshold of the solver and of the fit plan, in one place.
//!
//! Each constant states what it bounds and one line of why; the measurements behind the values
//! and the alternatives that were tried are in `docs/decisions/` (named per constant below).

// --- Newton iteration ([`super::newton`]) --------------------------------------------------

/// Relative step regulariser of a grid's first system: a direction the objective leaves free is
/// resolved to about 1e-16 / 1e-8, while the bias on the determined directions is removed by
/// the later steps, which use [`super::AdvancedOptions::ridge`].
pub(crate) const FIRST_STEP_RIDGE: f64 = 1e-8;

/// Consecutive cut (or damped) steps with a change below the tolerance after which the
/// iteration stops as stalled: five ×10 damping increases give the model a chance to recover
/// (docs/decisions/0015-stall-detection.md).
pub(crate) const STALL_STEPS: usize = 5;

/// Halvings of the line search before a step is given up (2⁻⁵⁰: far below round-off).
pub(crate) const LINE_SEARCH_HALVINGS: usize = 50;

/// Sufficient-decrease constant of the Armijo line search.
pub(crate) const ARMIJO: f64 = 1e-4;

/// A slope below this fraction of |f| is round-off: any finite trial point is accepted.
pub(crate) const NEGLIGIBLE_SLOPE: f64 = 1e-13;

/// Smallest Levenberg–Marquardt damping μ (× the mean diagonal) once damping starts; it grows
/// ×10 per cut step and falls ÷10 per good full step, to zero below [`DAMPING_OFF`].
pub(crate) const DAMPING_START: f64 = 1e-6;

/// Damping below which a good full step switches it off.
pub(crate) const DAMPING_OFF: f64 = 1e-9;

/// Contraction of two successive full Newton steps that counts as quadratic convergence for
/// the predicted stop (linear convergence never reaches it).
pub(crate) const QUADRATIC_CONTRACTION: f64 = 1e-2;

/// The predicted next change must be below this fraction of the tolerance to stop early
/// (docs/decisions/0006-predicted-quadratic-stop.md).
pub(crate) const PREDICTED_STOP_MARGIN: f64 = 0.1;

/// A failed or stalled iteration whose gradient is below this fraction of the objective has
/// converged to round-off.
pub(crate) const ROUND_OFF_GRADIENT: f64 = 1e-9;
/// On a quadratic objective, a full Newton step at least this large relative to the full step
/// before made no progress: the iterative refinement of the linear solve is at its round-off
/// floor (a slow contraction, κ·ε near 1, still converges and is not stopped).
pub(crate) const ROUND_OFF_CONTRACTION: f64 = 1.0;

/// A stalled run of cut steps that lowered the objective by at most this fraction has reached
/// a point where the objective no longer changes along any proposed step (a kink of a mesh).
pub(crate) const ROUND_OFF_DECREASE: f64 = 1e-12;

/// Stiffness of the bound constraint at ∂N, × the mean diagonal: keeps the outward part of a
/// boundary node's step at 1e-6 of the rest.
pub(crate) const BOUNDARY_STIFFNESS: f64 = 1e6;

// --- Inexact steps and forcing terms ([`super::newton::forcing`]) ---------------------------

/// Relative residual of an inexact step where no forcing term is available yet (a grid's first
/// step, a step after a damped one): the cap of the Eisenstat–Walker term.
pub(crate) const FIRST_FORCING: f64 = 1e-3;

/// Smallest relative residual asked of an inexact step: its error then stays below the default
/// tolerance for any step shorter than 0.1 (docs/decisions/0005-forcing-terms.md).
pub(crate) const MIN_FORCING: f64 = 1e-9;

/// Smallest relative residual asked of a multigrid-preconditioned step (inexact Newton with
/// η ≤ 1e-6 still gains six digits per step; docs/decisions/0005-forcing-terms.md).
pub(crate) const MULTIGRID_MIN_FORCING: f64 = 1e-6;

/// Smallest relative residual on the ambient path, and the one asked of a grid's first system
/// on the ambient and multigrid paths: from a coarse start one solve to it removes the smooth
/// interpolation error too (docs/decisions/0005-forcing-terms.md).
pub(crate) const AMBIENT_FORCING: f64 = 1e-6;

/// Loosest relative residual of a step that quadratic convergence predicts to be about the
/// last one: it is mostly only compared with the tolerance (docs/decisions/0005-forcing-terms.md).
pub(crate) const CONFIRMATION_FORCING: f64 = 1e-2;

// --- Factorisation reuse ([`super::FactorReuse`]) -------------------------------------------

/// Most CG iterations of a step preconditioned by the previous factorisation before the matrix
/// is factored afresh, with [`super::FactorReuse::Always`].
pub(crate) const REUSE_MAX_CG: usize = 8;

/// The same for [`super::FactorReuse::Auto`]: four iterations cost less than one numeric
/// factorisation at every measured size (docs/decisions/0004-factorisation-reuse-as-preconditioner.md).
pub(crate) const REUSE_AUTO_CG: usize = 4;

/// [`super::FactorReuse::Auto`] reuses factorisations on systems of at least this many
/// unknowns (any size where the energy's blocks are constant): below it early steps are large
/// and a factorisation costs milliseconds (docs/decisions/0004-factorisation-reuse-as-preconditioner.md).
pub(crate) const REUSE_MIN_UNKNOWNS: usize = 10_000;

// --- Linear paths ([`super::LinearSolver`]) -------------------------------------------------

/// [`super::LinearSolver::Auto`] takes the multigrid path from this many unknowns; `None`: never,
/// since the direct path was as fast or faster on every measured class, photos by far
/// (docs/decisions/0008-multigrid-not-chosen-by-auto.md).
pub(crate) const MULTIGRID_MIN_UNKNOWNS: Option<usize> = None;

/// [`super::LinearSolver::Auto`] takes the ambient path on grids of at least this many nodes
/// (N of tangent dimension ≥ 2 without boundary; docs/decisions/0007-ambient-preconditioner.md).
pub(crate) const AMBIENT_MIN_NODES: usize = 150_000;

/// Most CG iterations of a multigrid- or ambient-preconditioned step; a capped iterate from zero
/// is still a descent direction, which the line search judges.
pub(crate) const MULTIGRID_MAX_CG: usize = 60;

/// Default coarsest multigrid level (unknowns): two grids on the megapixel problems, the
/// fastest measured setting (docs/decisions/0008-multigrid-not-chosen-by-auto.md).
pub(crate) const COARSEST_UNKNOWNS: usize = 500_000;

/// Most unknowns of the coarsest multigrid level on a box: a 3-D factorisation costs O(N²)
/// flops and O(N^{4/3}) memory against O(N^{3/2}) and O(N log N) in 2-D, so a box's coarsest
/// level is kept small (32³ → S²: 9 800 coarsest unknowns, 7.8 CPU s against 15.6 with the
/// direct solve of 65 536; docs/decisions/0033-volumes.md).
pub(crate) const COARSEST_UNKNOWNS_BOX: usize = 10_000;

// --- Assembly ([`super::assembly`]) ---------------------------------------------------------

/// Energy terms below which assembly runs on one thread (about 3 000 nodes in 2-D): thread
/// start-up and the extra reduction would cost more than they save.
pub(crate) const PARALLEL_ASSEMBLY_TERMS: usize = 10_000;

/// Stencils with fewer entries than this are assembled in closed form on unit spheres (fixed-size
/// scratch; 2-D stencils hold at most 9 entries, 3-D ones take the generic path).
pub(crate) const SPHERE_TERM_MAX: usize = 16;

// --- Fit plan ([`crate::problem`]) ----------------------------------------------------------

/// Magnification of the projection (RMS singular value of Dπ; 1/|z| on a sphere) beyond which
/// the automatic start approaches N gradually (docs/decisions/0014-gradual-approach.md).
pub(crate) const AUTO_HOMOTOPY_STRETCH: f64 = 2.0;

/// Grids with more nodes than this start from the solution on a twice coarser grid (curved N):
/// from 500 nodes this leaves 2–3 Newton steps on the fine grid and is cheaper
/// (docs/decisions/0002-coarse-to-fine-start.md).
pub(crate) const COARSE_TO_FINE_NODES: usize = 500;

/// The same with a metric on M: a resampled edge metric blurs its edges, so such problems start
/// coarse only where a free solution would be too expensive (docs/decisions/0002-coarse-to-fine-start.md).
pub(crate) const COARSE_TO_FINE_NODES_WITH_METRIC: usize = 10_000;

/// A coarser grid is used only with at least this many nodes per datum: a grid that does not
/// resolve the data aliases them (docs/decisions/0002-coarse-to-fine-start.md).
pub(crate) const COARSE_NODES_PER_DATUM: usize = 4;

/// Tolerance of the coarser grids: their solution is only a start, off by the discretisation
/// error anyway.
pub(crate) const COARSE_TOLERANCE: f64 = 1e-6;

/// With log-map differences, at most this many Newton steps per coarser grid: a coarse grid that
/// resolves neither the hue's jumps nor the edge metric converges slowly and the fine grid does
/// not need it to (docs/decisions/0002-coarse-to-fine-start.md).
pub(crate) const COARSE_MAX_ITERATIONS: usize = 10;

/// The automatic start skips the coarse grid on S¹ with log-map differences and the direct
/// solver from this many nodes, where the free solution's factorisation serves every Newton step
/// (docs/decisions/0003-one-factorisation-on-s1-log-map.md).
pub(crate) const ONE_FACTORISATION_MIN_NODES: usize = 20_000;

// --- Gradual approach ([`super::homotopy`]) ---------------------------------------------------

/// Quadratic steps per penalty stage of the gradual approach.
pub(crate) const HOMOTOPY_STEPS_PER_STAGE: usize = 3;

/// Stages of the automatic gradual approach.
pub(crate) const HOMOTOPY_STAGES: usize = 4;

/// First penalty weight of the automatic gradual approach, relative to the energy's diagonal.
pub(crate) const HOMOTOPY_MU0: f64 = 1e-4;
