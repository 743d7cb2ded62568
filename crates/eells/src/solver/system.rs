//! The fixed parts of one grid's Newton systems: N, the energy's terms, the data, the grid's
//! edges for the step regulariser, and the block pattern they give.

use super::data::DataTerm;
use super::linalg::BlockPattern;
use crate::energy::Terms;
use crate::error::Result;
use crate::manifold::Manifold;

/// Everything a Newton system of one grid is assembled from; the pattern is built once.
pub(crate) struct System<'a> {
    /// The manifold N.
    pub manifold: &'a dyn Manifold,
    /// The energy's stencil terms.
    pub terms: &'a Terms,
    /// Node pairs of the grid's edges (the step regulariser's graph Laplacian).
    pub edges: &'a [(usize, usize)],
    /// The data term.
    pub data: &'a DataTerm,
    /// Lower-triangular block pattern of the systems (m × m blocks).
    pub pattern: BlockPattern,
    /// Whether the energy terms' Newton blocks do not depend on the iterate (see
    /// [`energy_blocks_constant`]).
    pub constant_energy: bool,
}

impl<'a> System<'a> {
    /// The system of `terms`, `data` and the regulariser's `edges` on `nodes` grid nodes into N.
    pub fn new(
        nodes: usize,
        manifold: &'a dyn Manifold,
        terms: &'a Terms,
        edges: &'a [(usize, usize)],
        data: &'a DataTerm,
    ) -> Result<Self> {
        let pattern = newton_pattern(nodes, manifold.dim(), terms, data, edges)?;
        Ok(Self::with_pattern(manifold, terms, edges, data, pattern))
    }

    /// The same with a pattern built already (it must be that of `terms`, `data` and `edges`).
    pub fn with_pattern(
        manifold: &'a dyn Manifold,
        terms: &'a Terms,
        edges: &'a [(usize, usize)],
        data: &'a DataTerm,
        pattern: BlockPattern,
    ) -> Self {
        System {
            manifold,
            terms,
            edges,
            data,
            constant_energy: energy_blocks_constant(terms, manifold),
            pattern,
        }
    }

    /// Grid nodes.
    pub fn nodes(&self) -> usize {
        self.pattern.nodes()
    }

    /// (ambient dimension p, tangent dimension m) of N.
    pub fn dims(&self) -> (usize, usize) {
        (self.manifold.ambient_dim(), self.manifold.dim())
    }

    /// Eells or harmonic energy of grid values `psi`.
    pub fn energy(&self, psi: &[f64]) -> f64 {
        self.terms.energy(self.manifold, psi)
    }

    /// The objective energy + C · misfit of grid values `psi`.
    pub fn objective(&self, psi: &[f64]) -> f64 {
        self.energy(psi) + self.data.c * self.data.misfit(self.manifold, psi)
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
            terms.group(t, &mut g);
            visit(&g);
        }
        for i in 0..data.len() {
            visit(data.corners_of(i));
        }
        for &(a, b) in edges {
            visit(&[a, b]);
        }
    })
}

/// Whether the energy terms' Newton blocks do not depend on the iterate: on affine N (the
/// energy is quadratic), or where every term is a log-map term on N with a parallel frame (its
/// contract is what makes their blocks 2w c_α c_β I).
pub(crate) fn energy_blocks_constant(terms: &Terms, manifold: &dyn Manifold) -> bool {
    !terms.is_empty()
        && (manifold.is_affine()
            || (terms.all_log_map(manifold) && manifold.parallel_frame().is_some()))
}
