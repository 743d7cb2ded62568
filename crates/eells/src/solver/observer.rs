//! A look at the linear systems a fit solves, e.g. to time another sparse solver on exactly
//! the matrix eells factors (`eells bench --export-matrix`).

use std::sync::Arc;

/// The first Newton system of a grid's solver, regulariser included: the lower triangle of a
/// symmetric positive definite matrix in compressed sparse columns (0-based), its right-hand
/// side, and the solution the fit's linear path found for it (handed over after the solve). Every solver of a fit reports its first system once: each grid of a
/// coarse-to-fine start, the free solution's scalar system included.
#[derive(Debug, Clone, Copy)]
pub struct LinearSystem<'s> {
    /// Number of unknowns n (tangent dimension × grid nodes).
    pub unknowns: usize,
    /// Column pointers, length n + 1.
    pub col_ptr: &'s [usize],
    /// Row index of every stored value (row ≥ column).
    pub row_idx: &'s [usize],
    /// Stored values, parallel to `row_idx`.
    pub values: &'s [f64],
    /// Right-hand side, length n.
    pub rhs: &'s [f64],
    /// The fit's solution of the system, length n, to its path's accuracy (exact up to
    /// rounding on the direct path, to the forcing term on a Krylov path); `None` where the
    /// path found the matrix not positive definite.
    pub solution: Option<&'s [f64]>,
}

/// The callback of [`crate::Problem::on_linear_system`].
pub(crate) type SystemObserver = Arc<dyn Fn(&LinearSystem<'_>) + Send + Sync>;
