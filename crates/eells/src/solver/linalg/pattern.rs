//! The block sparsity pattern of the Newton systems.
//!
//! The unknowns are m numbers per grid node (m = dim N: tangent coordinates, or 1 for the free
//! Euclidean solution's scalar system), so the matrix is block sparse with m × m blocks on a
//! pattern that depends only on the grid, the energy's stencils and the data's interpolation
//! cells. It is built once per problem and its lower triangle laid out as a scalar CSC matrix,
//! into which the assembly adds blocks directly (no triplets, no sort).

use faer::sparse::SymbolicSparseColMat;
use rayon::prelude::*;

use crate::error::{DomainPart, Error, Field, Result};

/// Lower-triangular block pattern over grid nodes, with the scalar CSC layout for block size m.
#[derive(Debug)]
pub(crate) struct BlockPattern {
    m: usize,
    /// For node column j: the sorted node rows i ≥ j with a nonzero block (first is j), at
    /// `col_rows[col_start[j]..col_start[j + 1]]`. One flat array rather than a vector per
    /// column: `add_block` searches it for every block of every term (8–10 % of a fit's
    /// profile), and at a million nodes the per-column vectors cost 128 MB against 60 MB
    /// (peak of the megapixel decompression 3032 → 2954 MB, same output).
    col_start: Vec<usize>,
    col_rows: Vec<u32>,
    /// Scalar CSC: column pointers and row indices of the lower triangle.
    symbolic: SymbolicSparseColMat<usize>,
}

impl BlockPattern {
    /// Build from groups of nodes that couple (every pair within a group gets a block).
    pub(crate) fn new(
        nodes: usize,
        m: usize,
        groups: impl Iterator<Item = Vec<usize>>,
    ) -> Result<Self> {
        let groups: Vec<Vec<usize>> = groups.collect();
        Self::from_groups(nodes, m, |visit| groups.iter().for_each(|g| visit(g)))
    }

    /// Build from the groups `for_each_group` passes to its visitor, without a vector per
    /// group: one pass counts the pairs per column, a second fills one flat array, and each
    /// column is then sorted and deduplicated in place and the array compacted into the
    /// pattern's columns (no vector per stencil or per node).
    pub(crate) fn from_groups(
        nodes: usize,
        m: usize,
        for_each_group: impl Fn(&mut dyn FnMut(&[usize])),
    ) -> Result<Self> {
        if u32::try_from(nodes).is_err() {
            return Err(Error::invalid(
                Field::Domain(DomainPart::Points(None)),
                format!("{nodes} grid nodes: at most {} are supported", u32::MAX),
            ));
        }
        let oom = || Error::Numerical("out of memory building the matrix pattern".into());
        // counts[b] = number of (a > b) pairs, duplicates included, plus the diagonal
        let mut counts = vec![1usize; nodes + 1];
        for_each_group(&mut |g: &[usize]| {
            for &a in g {
                for &b in g {
                    if a > b {
                        counts[b] += 1;
                    }
                }
            }
        });
        let mut start = Vec::with_capacity(nodes + 1);
        let mut acc = 0usize;
        for c in counts.iter().take(nodes) {
            start.push(acc);
            acc += c;
        }
        start.push(acc);
        let mut flat: Vec<u32> = Vec::new();
        flat.try_reserve_exact(acc).map_err(|_| oom())?;
        flat.resize(acc, 0);
        let mut fill: Vec<usize> = start[..nodes].to_vec();
        for (j, f) in fill.iter_mut().enumerate() {
            flat[*f] = j as u32;
            *f += 1;
        }
        for_each_group(&mut |g: &[usize]| {
            for &a in g {
                for &b in g {
                    if a > b {
                        flat[fill[b]] = a as u32;
                        fill[b] += 1;
                    }
                }
            }
        });
        drop(fill);
        drop(counts);
        // columns sorted and deduplicated in place on all threads (a third of the pattern's
        // time at 1M nodes when sequential), then compacted
        let mut lens = vec![0usize; nodes];
        {
            let mut slices: Vec<&mut [u32]> = Vec::with_capacity(nodes);
            let mut rest = &mut flat[..];
            for j in 0..nodes {
                let (column, tail) = rest.split_at_mut(start[j + 1] - start[j]);
                slices.push(column);
                rest = tail;
            }
            slices
                .into_par_iter()
                .zip(lens.par_iter_mut())
                .for_each(|(c, len)| {
                    c.sort_unstable();
                    let mut w = 0;
                    for r in 0..c.len() {
                        if w == 0 || c[r] != c[w - 1] {
                            c[w] = c[r];
                            w += 1;
                        }
                    }
                    *len = w;
                });
        }
        let mut col_start = Vec::with_capacity(nodes + 1);
        col_start.push(0);
        let mut w = 0;
        for j in 0..nodes {
            flat.copy_within(start[j]..start[j] + lens[j], w);
            w += lens[j];
            col_start.push(w);
        }
        flat.truncate(w);
        flat.shrink_to_fit();
        Self::from_flat(m, col_start, flat)
    }

    /// Build from the sorted node rows i ≥ j of every node column j (each starting with j).
    pub(crate) fn from_columns(m: usize, col_nodes: Vec<Vec<usize>>) -> Result<Self> {
        let nodes = col_nodes.len();
        if u32::try_from(nodes).is_err() {
            return Err(Error::invalid(
                Field::Domain(DomainPart::Points(None)),
                format!("{nodes} grid nodes: at most {} are supported", u32::MAX),
            ));
        }
        let mut col_start = Vec::with_capacity(nodes + 1);
        col_start.push(0);
        let mut col_rows = Vec::with_capacity(col_nodes.iter().map(Vec::len).sum());
        for c in &col_nodes {
            col_rows.extend(c.iter().map(|&i| i as u32));
            col_start.push(col_rows.len());
        }
        Self::from_flat(m, col_start, col_rows)
    }

    /// Build from the flat columns (see the fields).
    fn from_flat(m: usize, col_start: Vec<usize>, col_rows: Vec<u32>) -> Result<Self> {
        let nodes = col_start.len() - 1;
        let column = |j: usize| &col_rows[col_start[j]..col_start[j + 1]];
        debug_assert!((0..nodes).all(|j| column(j).first() == Some(&(j as u32))));
        let n = nodes * m;
        let nnz: usize = (0..nodes)
            .map(|j| m * (m + 1) / 2 + (column(j).len() - 1) * m * m)
            .sum();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        row_idx
            .try_reserve_exact(nnz)
            .map_err(|_| Error::Numerical("out of memory building the matrix pattern".into()))?;
        col_ptr.push(0);
        for j in 0..nodes {
            for b in 0..m {
                for &i in column(j) {
                    let i = i as usize;
                    let a0 = if i == j { b } else { 0 };
                    for a in a0..m {
                        row_idx.push(i * m + a);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        Ok(BlockPattern {
            m,
            col_start,
            col_rows,
            symbolic,
        })
    }

    /// The same node blocks with block size `m` (e.g. the scalar pattern of an m-block one).
    pub(crate) fn with_block_size(&self, m: usize) -> Result<Self> {
        Self::from_flat(m, self.col_start.clone(), self.col_rows.clone())
    }

    /// Number of node columns (grid nodes).
    pub(crate) fn nodes(&self) -> usize {
        self.col_start.len() - 1
    }

    /// For node column j: the sorted node rows i ≥ j with a stored block (the first is j).
    pub(crate) fn col(&self, j: usize) -> &[u32] {
        &self.col_rows[self.col_start[j]..self.col_start[j + 1]]
    }

    /// Whether both patterns store the same blocks.
    pub(crate) fn same_blocks(&self, other: &BlockPattern) -> bool {
        self.m == other.m && self.col_start == other.col_start && self.col_rows == other.col_rows
    }

    /// The scalar CSC layout of the lower triangle.
    pub(crate) fn symbolic(&self) -> &SymbolicSparseColMat<usize> {
        &self.symbolic
    }

    /// Block size.
    pub(crate) fn block(&self) -> usize {
        self.m
    }

    /// Number of scalar unknowns.
    pub(crate) fn dim(&self) -> usize {
        self.nodes() * self.m
    }

    /// Number of stored (lower-triangle) values.
    pub(crate) fn nnz(&self) -> usize {
        self.symbolic.row_idx().len()
    }

    /// Add the m × m block `blk` (row-major) at node block (i, j), i ≥ j, to `values`.
    /// For i = j only the lower triangle of `blk` is used.
    pub(crate) fn add_block(&self, values: &mut [f64], i: usize, j: usize, blk: &[f64]) {
        self.add_block_of::<0>(values, i, j, blk);
    }

    /// [`BlockPattern::add_block`] for block size `M` known at compile time (0: at run time;
    /// otherwise it must be this pattern's).
    #[inline]
    pub(crate) fn add_block_of<const M: usize>(
        &self,
        values: &mut [f64],
        i: usize,
        j: usize,
        blk: &[f64],
    ) {
        debug_assert!(M == 0 || M == self.m);
        let m = if M > 0 { M } else { self.m };
        let cp = self.symbolic.col_ptr();
        if m == 1 {
            // (S¹ and every scalar system: one value, at the row's position in column j)
            values[cp[j] + self.position(i, j)] += blk[0];
            return;
        }
        if i == j {
            for b in 0..m {
                let base = cp[j * m + b];
                for a in b..m {
                    values[base + a - b] += blk[a * m + b];
                }
            }
        } else {
            let k = self.position(i, j);
            for b in 0..m {
                let base = cp[j * m + b] + (m - b) + (k - 1) * m;
                for a in 0..m {
                    values[base + a] += blk[a * m + b];
                }
            }
        }
    }

    /// The position of node row i among the rows of node column j (0 for i = j): the number of
    /// rows before it, counted without branches (a column holds a stencil's neighbourhood,
    /// 10–30 rows on grids; the binary search's mispredicted branches were 14–17 % of the
    /// 14k-node hue fit's profile).
    #[inline]
    fn position(&self, i: usize, j: usize) -> usize {
        let col = self.col(j);
        let row = i as u32;
        let k = if col.len() <= 64 {
            col.iter().map(|&r| usize::from(r < row)).sum()
        } else {
            col.partition_point(|&r| r < row)
        };
        assert!(col.get(k) == Some(&row), "block outside the pattern");
        k
    }

    /// Add `v` to every diagonal entry.
    pub(crate) fn add_diagonal(&self, values: &mut [f64], v: &[f64]) {
        let cp = self.symbolic.col_ptr();
        for (c, &d) in v.iter().enumerate() {
            values[cp[c]] += d;
        }
    }

    /// Diagonal entries.
    pub(crate) fn diagonal(&self, values: &[f64]) -> Vec<f64> {
        let cp = self.symbolic.col_ptr();
        (0..self.dim()).map(|c| values[cp[c]]).collect()
    }
}
