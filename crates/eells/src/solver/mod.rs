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
//! **Line search, damping, stopping** (`newton`): backtracking on the true objective along
//! the retraction the fit plan chooses (the projection, or the exponential map where the energy
//! is quadratic in a chart); Levenberg–Marquardt damping of the next system after a cut or poor
//! step; convergence when a full undamped step changes the grid by less than the tolerance, or
//! is predicted to under observed quadratic convergence; a stall after five cut steps in a row.
//!
//! **Linear algebra** (`path`, `linalg`): each system is solved on one of three paths —
//! sparse Cholesky with the factorisation reused as the preconditioner of later steps, CG with
//! the ambient preconditioner built from the scalar free-solution factor, or CG with geometric
//! multigrid — chosen by [`LinearSolver`] and the thresholds of `tuning`.

mod assembly;
mod data;
mod geometry;
mod homotopy;
pub(crate) mod linalg;
pub(crate) mod memory;
pub(crate) mod newton;
mod observer;
mod options;
pub(crate) mod path;
mod report;
pub(crate) mod setup;
mod system;
pub(crate) mod tuning;

#[cfg(test)]
mod assembly_check;

pub(crate) use data::DataTerm;
pub(crate) use homotopy::{homotopy, Stages};
pub use linalg::Ordering;
pub use observer::LinearSystem;
pub(crate) use observer::SystemObserver;
pub use options::{
    AdvancedOptions, FactorReuse, Init, Interpolation, LinearSolver, MultigridOptions,
    SolverOptions, StepModel,
};
pub(crate) use report::ProgressFn;
pub use report::{IterationLog, LinearPath, Progress, SolveReport, Stage, StopReason, Timings};
