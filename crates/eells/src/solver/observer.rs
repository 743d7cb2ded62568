//! A look at the linear systems a fit solves, e.g. to time another sparse solver on exactly
//! the matrix eells factors (`eells bench --export-matrix`).

use std::sync::Arc;

/// The first Newton system of a grid's solver, regulariser included: the lower triangle of a
/// symmetric positive definite matrix in compressed sparse columns (0-based), and its
/// right-hand side. Every solver of a fit reports its first system once: each grid of a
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
}

/// The callback of [`crate::Problem::on_linear_system`].
pub(crate) type SystemObserver = Arc<dyn Fn(&LinearSystem<'_>) + Send + Sync>;
