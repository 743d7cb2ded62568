//! Sparse linear algebra of the Newton systems: the block pattern, sparse and banded Cholesky
//! (and their single-precision copies), conjugate gradients, fill-reducing orderings, block CSR products and
//! geometric multigrid.

mod banded;
pub(crate) mod block_sparse;
mod cg;
mod cholesky;
pub(crate) mod multigrid;
pub(crate) mod ordering;
mod pattern;

pub(crate) use cg::{pcg, pcg_with, sym_matvec};
pub(crate) use cholesky::{Cholesky, SingleFactor};
pub(crate) use ordering::NodeOrder;
pub use ordering::Ordering;
pub(crate) use pattern::BlockPattern;

/// Wall-clock seconds of a numeric factorisation (or multigrid setup) and of the solves with it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Seconds {
    /// Numeric factorisation or preconditioner setup.
    pub factor: f64,
    /// Triangular solves or conjugate gradients.
    pub solve: f64,
}
