//! Fill-reducing orderings for the grid systems.
//!
//! faer's default ordering is AMD. On regular grids a geometric **nested dissection** does
//! better (George 1973; the sparse-solver notes measured METIS' nested dissection at 2–3× less
//! factorisation time than AMD on 700² and 1000² grids): split the box across its longest axis
//! by a separator thick enough to disconnect the halves, order both halves recursively, the
//! separator last. Our stencils couple nodes up to two steps apart along an axis (second
//! differences, mixed differences, the data term's cells), so the separator is two layers thick.
//! The ordering is computed once on the node graph and expanded to blocks of m unknowns, so the
//! scalar free solution, the gradual approach and the Newton systems all share it.

use crate::domain::Grid;

/// Which fill-reducing ordering the factorisations use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ordering {
    /// Nested dissection on rectangles and boxes; on intervals and circles the natural (or
    /// folded) node order with a banded factorisation; AMD otherwise (periodic 2-D and 3-D).
    #[default]
    Auto,
    /// faer's approximate minimum degree on the scalar matrix, with the sparse factorisation
    /// (also on 1-D grids).
    Amd,
    /// Geometric nested dissection of the grid (falls back to [`Ordering::Auto`]'s choice
    /// where it does not apply).
    NestedDissection,
}

impl Ordering {
    /// The node elimination order to use.
    pub(crate) fn node_order(self, grid: &Grid) -> NodeOrder {
        match self {
            Ordering::Amd => NodeOrder::Amd,
            Ordering::Auto | Ordering::NestedDissection => {
                nested_dissection(grid).map_or(NodeOrder::Auto, NodeOrder::Given)
            }
        }
    }
}

/// How a factorisation orders its unknowns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum NodeOrder {
    /// A band where the pattern is one in its natural or folded node order (1-D grids, see
    /// [`super::banded`]), else AMD.
    Auto,
    /// faer's AMD, with the sparse factorisation.
    Amd,
    /// This node elimination order (`order[new] = old`), with the sparse factorisation.
    Given(Vec<usize>),
}

impl NodeOrder {
    /// The given order, if one is.
    pub(crate) fn given(&self) -> Option<&[usize]> {
        match self {
            NodeOrder::Given(order) => Some(order),
            _ => None,
        }
    }
}

/// Boxes with at most this many nodes are not split further (ordered naturally).
const LEAF_NODES: usize = 64;

/// Nested-dissection elimination order of the grid's nodes (`order[new] = old`), or `None`
/// for grids where it does not apply (a periodic axis, or a 1-D grid, which is banded anyway).
pub(crate) fn nested_dissection(grid: &Grid) -> Option<Vec<usize>> {
    let periodic: Vec<bool> = grid.axes().iter().map(|a| a.periodic).collect();
    nested_dissection_of_shape(&grid.shape(), &periodic)
}

/// [`nested_dissection`] of a grid given by its nodes per axis (first axis fastest in the
/// node numbering) and which axes are periodic: the same order for any grid of that shape.
/// Also used for the coarsest multigrid level, a grid of the coarsened shape whose Galerkin
/// operator couples nodes up to two coarse steps apart (linear interpolation, the fine
/// stencils' two steps), so the two-layer separators disconnect its halves too.
pub(crate) fn nested_dissection_of_shape(shape: &[usize], periodic: &[bool]) -> Option<Vec<usize>> {
    if shape.len() < 2 || periodic.iter().any(|&p| p) {
        return None;
    }
    let strides = crate::domain::shape_strides(shape);
    let len: usize = shape.iter().product();
    let mut order = Vec::with_capacity(len);
    let lo = vec![0usize; shape.len()];
    dissect(&lo, shape, &strides, &mut order);
    debug_assert_eq!(order.len(), len);
    Some(order)
}

/// Order the box [lo, hi) (per axis).
fn dissect(lo: &[usize], hi: &[usize], strides: &[usize], order: &mut Vec<usize>) {
    let extent: Vec<usize> = lo.iter().zip(hi).map(|(a, b)| b - a).collect();
    let size: usize = extent.iter().product();
    if size == 0 {
        return;
    }
    let axis = (0..extent.len()).max_by_key(|&a| extent[a]).unwrap_or(0);
    if size <= LEAF_NODES || extent[axis] < 5 {
        emit(lo, hi, strides, order);
        return;
    }
    // separator: the two middle layers along `axis`
    let mid = lo[axis] + extent[axis] / 2 - 1;
    let mut left_hi = hi.to_vec();
    left_hi[axis] = mid;
    let mut right_lo = lo.to_vec();
    right_lo[axis] = mid + 2;
    let mut sep_lo = lo.to_vec();
    sep_lo[axis] = mid;
    let mut sep_hi = hi.to_vec();
    sep_hi[axis] = mid + 2;
    dissect(lo, &left_hi, strides, order);
    dissect(&right_lo, hi, strides, order);
    emit(&sep_lo, &sep_hi, strides, order);
}

/// Append the nodes of the box [lo, hi) in natural order (first axis fastest).
fn emit(lo: &[usize], hi: &[usize], strides: &[usize], order: &mut Vec<usize>) {
    let d = lo.len();
    let mut idx = lo.to_vec();
    if lo.iter().zip(hi).any(|(a, b)| a >= b) {
        return;
    }
    loop {
        order.push(idx.iter().zip(strides).map(|(i, s)| i * s).sum());
        let mut a = 0;
        loop {
            idx[a] += 1;
            if idx[a] < hi[a] {
                break;
            }
            idx[a] = lo[a];
            a += 1;
            if a == d {
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_dissection_is_a_permutation() {
        for shape in [[7usize, 5], [40, 33], [3, 100]] {
            let g = Grid::rectangle([0.0, 0.0], [1.0, 1.0], shape).unwrap();
            let order = nested_dissection(&g).unwrap();
            let mut seen = vec![false; g.len()];
            for &k in &order {
                assert!(!seen[k]);
                seen[k] = true;
            }
            assert!(seen.iter().all(|&s| s));
        }
        let c = Grid::cuboid([0.0; 3], [1.0; 3], [9, 8, 7]).unwrap();
        assert_eq!(nested_dissection(&c).unwrap().len(), 9 * 8 * 7);
        assert!(nested_dissection(&Grid::interval(0.0, 1.0, 50).unwrap()).is_none());
    }
}
