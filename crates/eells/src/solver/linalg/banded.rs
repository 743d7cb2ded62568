//! Banded Cholesky factorisation A = L Lᵀ of the Newton systems of 1-D grids.
//!
//! On an interval the energy's stencils (second differences: nodes k−1, k, k+1), the data's
//! interpolation cells and the regulariser's edges couple only nodes a few steps apart, so in
//! the natural node order every nonzero a_ij has |i − j| ≤ b (the scalar bandwidth: the node
//! bandwidth times the block size m, plus m − 1). Then L has the same band, and the row-wise
//! Cholesky recurrence
//!
//!   l_ij = (a_ij − Σ_{k<j} l_ik l_jk) / l_jj,   l_ii = (a_ii − Σ_{k<i} l_ik²)^½,
//!
//! with k running over the band only, costs n·b²/2 multiply-adds, with no ordering, no
//! symbolic analysis and no fill beyond the band. On a circle the first and last nodes couple
//! too; the folded order 0, n−1, 1, n−2, 2, … puts every node next to its neighbours on both
//! sides, so the cyclic band of width b becomes an ordinary band of width about 2b (no
//! bordered solve needed).

use super::BlockPattern;

/// Node bandwidths (in the order used) up to which a pattern is factored as a band: the 1-D
/// stencils reach two nodes, data cells with cubic interpolation three; the folded order of a
/// circle doubles that. Wider patterns (2-D and 3-D grids) keep the sparse factorisation.
pub(crate) const MAX_NODE_BANDWIDTH: usize = 8;

/// A symmetric positive definite matrix's Cholesky factor in band storage, with the scalar
/// permutation it was factored in.
#[derive(Debug, Clone)]
pub(crate) struct Banded<T> {
    /// Scalar unknowns.
    n: usize,
    /// Scalar bandwidth b: l_ij = 0 for i − j > b.
    bw: usize,
    /// `new_of[old]`: position of scalar unknown `old` in the factored order.
    new_of: Vec<usize>,
    /// Row i of L at `band[i(b+1)..(i+1)(b+1)]`: l_{i,i−b}, …, l_ii (zeros before column 0).
    band: Vec<T>,
}

/// The node order a band is factored in: natural on intervals, folded on circles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BandOrder {
    /// Nodes in their own order.
    Natural,
    /// 0, n−1, 1, n−2, …: a cyclic band becomes an ordinary one.
    Folded,
}

impl BandOrder {
    /// Position of node `k` of `nodes` in this order.
    fn position(self, k: usize, nodes: usize) -> usize {
        match self {
            BandOrder::Natural => k,
            BandOrder::Folded if k < nodes.div_ceil(2) => 2 * k,
            BandOrder::Folded => 2 * (nodes - 1 - k) + 1,
        }
    }
}

/// The order and node bandwidth in which `pattern` is a band of at most
/// [`MAX_NODE_BANDWIDTH`] nodes, natural order first; `None` if it is in neither.
pub(crate) fn band_order(pattern: &BlockPattern) -> Option<(BandOrder, usize)> {
    let nodes = pattern.nodes();
    [BandOrder::Natural, BandOrder::Folded]
        .into_iter()
        .map(|order| {
            let width = (0..nodes)
                .flat_map(|j| pattern.col(j).iter().map(move |&i| (i as usize, j)))
                .map(|(i, j)| order.position(i, nodes).abs_diff(order.position(j, nodes)))
                .max()
                .unwrap_or(0);
            (order, width)
        })
        .find(|&(_, width)| width <= MAX_NODE_BANDWIDTH)
}

impl<T> Banded<T> {
    /// Values of the band storage of L.
    pub(crate) fn len(&self) -> usize {
        self.n * (self.bw + 1)
    }

    /// Bytes of the band storage.
    pub(crate) fn bytes(&self) -> u64 {
        (self.len() * std::mem::size_of::<T>()) as u64
    }
}

impl Banded<f64> {
    /// The (unfactored) band of `pattern` in `order` with node bandwidth `node_bw`.
    pub(crate) fn new(pattern: &BlockPattern, order: BandOrder, node_bw: usize) -> Self {
        let (nodes, m) = (pattern.nodes(), pattern.block());
        let mut new_of = vec![0; nodes * m];
        for k in 0..nodes {
            let at = order.position(k, nodes);
            for a in 0..m {
                new_of[k * m + a] = at * m + a;
            }
        }
        let bw = node_bw * m + m - 1;
        Banded {
            n: nodes * m,
            bw,
            new_of,
            band: Vec::new(),
        }
    }

    /// Factor the matrix with `pattern`'s layout (lower triangle, scalar CSC) and `values`;
    /// `false` if a pivot is not positive (not numerically positive definite) or not finite.
    pub(crate) fn factor(&mut self, pattern: &BlockPattern, values: &[f64]) -> bool {
        let w = self.bw + 1;
        self.band.clear();
        self.band.resize(self.n * w, 0.0);
        let symbolic = pattern.symbolic();
        let (col_ptr, row_idx) = (symbolic.col_ptr(), symbolic.row_idx());
        for j in 0..self.n {
            for p in col_ptr[j]..col_ptr[j + 1] {
                let (r, c) = (self.new_of[row_idx[p]], self.new_of[j]);
                let (hi, lo) = (r.max(c), r.min(c));
                self.band[hi * w + lo + self.bw - hi] += values[p];
            }
        }
        for i in 0..self.n {
            let first = i.saturating_sub(self.bw);
            for j in first..=i {
                // columns k in [max(first, j − b), j) are in both rows' bands
                let k0 = first.max(j.saturating_sub(self.bw));
                let (row_i, row_j) = (i * w + self.bw - i, j * w + self.bw - j);
                let dot: f64 = (k0..j)
                    .map(|k| self.band[row_i + k] * self.band[row_j + k])
                    .sum();
                let s = self.band[row_i + j] - dot;
                self.band[row_i + j] = if j < i {
                    s / self.band[row_j + j]
                } else if s > 0.0 && s.is_finite() {
                    s.sqrt()
                } else {
                    return false;
                };
            }
        }
        true
    }

    /// The factor in single precision (for a preconditioner).
    pub(crate) fn to_single(&self) -> Banded<f32> {
        Banded {
            n: self.n,
            bw: self.bw,
            new_of: self.new_of.clone(),
            band: self.band.iter().map(|&v| v as f32).collect(),
        }
    }
}

impl Banded<f32> {
    /// Back to an unfactored double-precision band of the same order and width.
    pub(crate) fn into_double(self) -> Banded<f64> {
        Banded {
            n: self.n,
            bw: self.bw,
            new_of: self.new_of,
            band: Vec::new(),
        }
    }
}

impl<T> Banded<T>
where
    T: Copy + Default + std::ops::Mul<Output = T> + std::ops::Sub<Output = T>,
    T: std::ops::Div<Output = T> + std::ops::SubAssign,
{
    /// Solve L Lᵀ x = rhs in place (in the original order), with `work` of length n.
    pub(crate) fn solve_with(&self, rhs: &mut [T], work: &mut Vec<T>) {
        let (n, bw, w) = (self.n, self.bw, self.bw + 1);
        work.clear();
        work.resize(n, T::default());
        for (old, &v) in rhs.iter().enumerate() {
            work[self.new_of[old]] = v;
        }
        // L y = b, row by row
        for i in 0..n {
            let first = i.saturating_sub(bw);
            let row = i * w + bw - i;
            let mut s = work[i];
            for k in first..i {
                s -= self.band[row + k] * work[k];
            }
            work[i] = s / self.band[row + i];
        }
        // Lᵀ x = y, column by column of Lᵀ (row i of L) from the last
        for i in (0..n).rev() {
            let first = i.saturating_sub(bw);
            let row = i * w + bw - i;
            let x = work[i] / self.band[row + i];
            work[i] = x;
            for k in first..i {
                let l = self.band[row + k];
                work[k] -= l * x;
            }
        }
        for (old, v) in rhs.iter_mut().enumerate() {
            *v = work[self.new_of[old]];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::solver::linalg::Cholesky;

    /// A random symmetric positive definite matrix on the pattern of 1-D second-difference
    /// stencils with m × m blocks (periodic: the stencils wrap around), diagonally dominant.
    fn random_system(
        nodes: usize,
        m: usize,
        periodic: bool,
        seed: u64,
    ) -> (BlockPattern, Vec<f64>) {
        let reach = |k: usize, d: usize| {
            if periodic {
                Some((k + d) % nodes)
            } else {
                (k + d < nodes).then_some(k + d)
            }
        };
        let groups: Vec<Vec<usize>> = (0..nodes)
            .filter_map(|k| Some(vec![k, reach(k, 1)?, reach(k, 2)?]))
            .collect();
        let p = BlockPattern::new(nodes, m, groups.into_iter()).unwrap();
        let mut rng = Rng::new(seed);
        let mut values = vec![0.0; p.nnz()];
        for j in 0..nodes {
            for &i in p.col(j) {
                let i = i as usize;
                let mut blk: Vec<f64> = (0..m * m).map(|_| rng.uniform() - 0.5).collect();
                if i == j {
                    for a in 0..m {
                        for b in 0..a {
                            blk[b * m + a] = blk[a * m + b];
                        }
                        blk[a * m + a] = 5.0 * m as f64 + rng.uniform();
                    }
                }
                p.add_block(&mut values, i, j, &blk);
            }
        }
        (p, values)
    }

    /// The banded factorisation solves the same systems as faer's sparse Cholesky, on
    /// intervals (natural order) and circles (folded order), block sizes 1, 2 and 3. Both are
    /// backward stable on these well-conditioned matrices (diagonally dominant, κ ≈ 10), so
    /// the solutions agree to a few hundred ulps.
    #[test]
    fn banded_solves_agree_with_sparse_cholesky() {
        for (nodes, m, periodic) in [
            (7, 1, false),
            (40, 3, false),
            (31, 2, true),
            (12, 3, true),
            (3, 3, true),
        ] {
            let (p, values) = random_system(nodes, m, periodic, nodes as u64);
            let (order, width) = band_order(&p).expect("1-D patterns are banded");
            assert_eq!(
                order == BandOrder::Folded,
                periodic && nodes > 3,
                "{nodes} {periodic}"
            );
            assert!(width <= 4, "{width}");
            let mut banded = Banded::new(&p, order, width);
            assert!(banded.factor(&p, &values));
            let mut sparse = Cholesky::analyse_sparse(&p, u64::MAX, None).unwrap();
            assert!(sparse.factor(&p, &values));
            let b: Vec<f64> = (0..nodes * m).map(|i| (i as f64 * 0.7).sin()).collect();
            let (mut x, mut y) = (b.clone(), b.clone());
            banded.solve_with(&mut x, &mut Vec::new());
            sparse.solve(&mut y);
            for (u, v) in x.iter().zip(&y) {
                assert!((u - v).abs() < 1e-12, "{nodes} {m} {periodic}: {u} vs {v}");
            }
            // single precision: the rounded factor solves to single precision
            let single = banded.to_single();
            let mut z: Vec<f32> = b.iter().map(|&v| v as f32).collect();
            single.solve_with(&mut z, &mut Vec::new());
            for (u, v) in z.iter().zip(&y) {
                assert!((*u as f64 - v).abs() < 1e-5, "{u} vs {v}");
            }
        }
    }

    #[test]
    fn indefinite_band_is_reported() {
        let p = BlockPattern::new(3, 1, [vec![0, 1], vec![1, 2]].into_iter()).unwrap();
        let mut values = vec![0.0; p.nnz()];
        for k in 0..3 {
            p.add_block(&mut values, k, k, &[1.0]);
        }
        p.add_block(&mut values, 1, 0, &[0.5]);
        p.add_block(&mut values, 2, 1, &[2.0]);
        let (order, width) = band_order(&p).unwrap();
        let mut banded = Banded::new(&p, order, width);
        assert!(!banded.factor(&p, &values));
    }

    /// A 2-D grid's pattern (rows of 12 nodes coupled to the next row) is not a narrow band.
    #[test]
    fn two_dimensional_patterns_are_not_banded() {
        let side = 12;
        let groups = (0..side * (side - 1)).map(|k| vec![k, k + side]);
        let p = BlockPattern::new(side * side, 1, groups).unwrap();
        assert!(band_order(&p).is_none());
    }
}
