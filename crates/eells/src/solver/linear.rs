//! The sparse symmetric systems of the Newton steps, and their Cholesky factorisation.
//!
//! The unknowns are m numbers per grid node (m = dim N: tangent coordinates, or m = p for the
//! free Euclidean solution), so the matrix is block sparse with m × m blocks on a pattern that
//! depends only on the grid, the energy's stencils and the data's interpolation cells. The
//! pattern is built once per problem, its lower triangle laid out as a scalar CSC matrix, and
//! faer's symbolic Cholesky analysis (AMD ordering, supernodal) is computed once and reused by
//! the numeric factorisation of every Newton step.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

use crate::error::{Error, Result};
use rayon::prelude::*;

/// Lower-triangular block pattern over grid nodes, with the scalar CSC layout for block size m.
#[derive(Debug)]
pub struct BlockPattern {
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
    pub fn new(nodes: usize, m: usize, groups: impl Iterator<Item = Vec<usize>>) -> Result<Self> {
        let groups: Vec<Vec<usize>> = groups.collect();
        Self::from_groups(nodes, m, |visit| groups.iter().for_each(|g| visit(g)))
    }

    /// Build from the groups `for_each_group` passes to its visitor, without a vector per
    /// group: one pass counts the pairs per column, a second fills one flat array, and each
    /// column is then sorted and deduplicated in place and the array compacted into the
    /// pattern's columns (no vector per stencil or per node).
    pub fn from_groups(
        nodes: usize,
        m: usize,
        for_each_group: impl Fn(&mut dyn FnMut(&[usize])),
    ) -> Result<Self> {
        if u32::try_from(nodes).is_err() {
            return Err(Error::invalid(
                "domain.points",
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
                "domain.points",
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
    pub fn symbolic(&self) -> &SymbolicSparseColMat<usize> {
        &self.symbolic
    }

    /// Block size.
    pub fn block(&self) -> usize {
        self.m
    }

    /// Number of scalar unknowns.
    pub fn dim(&self) -> usize {
        self.nodes() * self.m
    }

    /// Number of stored (lower-triangle) values.
    pub fn nnz(&self) -> usize {
        self.symbolic.row_idx().len()
    }

    /// Add the m × m block `blk` (row-major) at node block (i, j), i ≥ j, to `values`.
    /// For i = j only the lower triangle of `blk` is used.
    pub fn add_block(&self, values: &mut [f64], i: usize, j: usize, blk: &[f64]) {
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
    pub fn add_diagonal(&self, values: &mut [f64], v: &[f64]) {
        let cp = self.symbolic.col_ptr();
        for (c, &d) in v.iter().enumerate() {
            values[cp[c]] += d;
        }
    }

    /// Diagonal entries.
    pub fn diagonal(&self, values: &[f64]) -> Vec<f64> {
        let cp = self.symbolic.col_ptr();
        (0..self.dim()).map(|c| values[cp[c]]).collect()
    }
}

/// A symbolic Cholesky analysis reused across numeric factorisations.
pub struct Cholesky {
    symbolic: SymbolicCholesky<usize>,
    l_values: Vec<f64>,
    buffer: MemBuffer,
    /// Whether `l_values` holds a successful factorisation.
    valid: bool,
    /// Seconds of the last numeric factorisation and of the last triangular solves.
    pub(crate) last_seconds: (f64, f64),
}

impl std::fmt::Debug for Cholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cholesky")
            .field("len_val", &self.symbolic.len_val())
            .finish()
    }
}

impl Cholesky {
    /// Symbolic analysis of the pattern, with the node elimination order `order`
    /// (`order[new] = old`, expanded to the pattern's blocks) or AMD when `None`. Refuses, with
    /// an estimate, a factor that would not fit in `available_bytes`.
    pub fn analyse(
        pattern: &BlockPattern,
        available_bytes: u64,
        order: Option<&[usize]>,
    ) -> Result<Self> {
        let m = pattern.block();
        let (fwd, inv): (Vec<usize>, Vec<usize>) = match order {
            Some(order) => {
                let fwd: Vec<usize> = order
                    .iter()
                    .flat_map(|&k| (0..m).map(move |a| k * m + a))
                    .collect();
                let mut inv = vec![0; fwd.len()];
                for (new, &old) in fwd.iter().enumerate() {
                    inv[old] = new;
                }
                (fwd, inv)
            }
            None => (Vec::new(), Vec::new()),
        };
        let ordering = if order.is_some() {
            SymmetricOrdering::Custom(PermRef::new_checked(&fwd, &inv, fwd.len()))
        } else {
            SymmetricOrdering::Amd
        };
        let symbolic = factorize_symbolic_cholesky(
            pattern.symbolic.as_ref(),
            Side::Lower,
            ordering,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| Error::Numerical(format!("symbolic factorisation failed: {e:?}")))?;
        let need = symbolic.len_val() as u64 * 8 * 2;
        if need > available_bytes {
            return Err(Error::TooLarge {
                field: "domain.points".into(),
                needed_mib: need >> 20,
                available_mib: available_bytes >> 20,
            });
        }
        Self::with_symbolic(symbolic, Vec::new())
    }

    /// A factorisation of the analysed pattern `symbolic`, not yet factored, whose values
    /// reuse the allocation `storage`.
    fn with_symbolic(symbolic: SymbolicCholesky<usize>, storage: Vec<f64>) -> Result<Self> {
        let req = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        let buffer = MemBuffer::try_new(req).map_err(|_| {
            Error::Numerical("out of memory for the factorisation workspace".into())
        })?;
        let mut l_values = storage;
        l_values.clear();
        l_values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|_| Error::Numerical("out of memory for the Cholesky factor".into()))?;
        l_values.resize(symbolic.len_val(), 0.0);
        Ok(Cholesky {
            symbolic,
            l_values,
            buffer,
            valid: false,
            last_seconds: (0.0, 0.0),
        })
    }

    /// Number of values in the factor L.
    pub fn factor_len(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Factor the matrix with the pattern's layout and `values`, then solve A x = rhs in place.
    /// Returns `false` if the matrix is not numerically positive definite.
    pub fn factor_solve(
        &mut self,
        pattern: &BlockPattern,
        values: &[f64],
        rhs: &mut [f64],
    ) -> bool {
        self.last_seconds = (0.0, 0.0);
        if !self.factor(pattern, values) {
            return false;
        }
        self.solve(rhs);
        rhs.iter().all(|v| v.is_finite())
    }

    /// Numeric factorisation of the matrix with the pattern's layout and `values`; `false` (and
    /// no usable factor) if it is not numerically positive definite.
    pub fn factor(&mut self, pattern: &BlockPattern, values: &[f64]) -> bool {
        let a = SparseColMatRef::new(pattern.symbolic.as_ref(), values);
        let clock = std::time::Instant::now();
        let stack = MemStack::new(&mut self.buffer);
        let ok = self
            .symbolic
            .factorize_numeric_llt(
                &mut self.l_values,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .is_ok();
        self.valid = ok;
        self.last_seconds.0 = clock.elapsed().as_secs_f64();
        ok
    }

    /// Whether the last factorisation succeeded (so that [`Cholesky::solve`] may be used).
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// Solve L Lᵀ x = rhs in place with the last successful factorisation; adds the time to
    /// `last_seconds.1`.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        debug_assert!(self.valid);
        let clock = std::time::Instant::now();
        let llt = LltRef::new(&self.symbolic, &self.l_values);
        let n = rhs.len();
        let rhs_mat = MatMut::from_column_major_slice_mut(rhs, n, 1);
        llt.solve_in_place_with_conj(Conj::No, rhs_mat, Par::Seq, MemStack::new(&mut self.buffer));
        self.last_seconds.1 += clock.elapsed().as_secs_f64();
    }
}

impl Cholesky {
    /// The factor in single precision, for use as a preconditioner only ([`SingleFactor`]).
    /// Converted in place: value i is read from bytes 8i..8i+8 and written to 4i..4i+4, which
    /// no later read needs; the tail is then given back (`shrink_to_fit`, a shrinking
    /// `mremap` for an allocation this large). A converted copy beside the double-precision
    /// values put 4 bytes per factor value (0.9 GB at 1000² → S²) on the peak and took 0.18 s
    /// of page faults and copying at 500².
    pub fn into_single(self) -> SingleFactor {
        debug_assert!(self.valid);
        let mut storage = self.l_values;
        let len = storage.len();
        {
            let words: &mut [u32] = bytemuck::cast_slice_mut(&mut storage[..]);
            for i in 0..len {
                let (lo, hi) = if cfg!(target_endian = "little") {
                    (words[2 * i], words[2 * i + 1])
                } else {
                    (words[2 * i + 1], words[2 * i])
                };
                let bits = (lo as u64) | ((hi as u64) << 32);
                words[i] = (f64::from_bits(bits) as f32).to_bits();
            }
        }
        storage.truncate(len.div_ceil(2));
        storage.shrink_to_fit();
        SingleFactor {
            storage,
            len,
            symbolic: self.symbolic,
        }
    }
}

/// A Cholesky factor L rounded to single precision: a preconditioner M = L̃ L̃ᵀ at half the
/// memory traffic of its triangular solves, which is what bounds them (one pass over L per
/// solve). With |L̃ − L| ≤ 2⁻²⁴ |L| elementwise, M⁻¹A₀ = I + O(κ(L) 2⁻²⁴) with κ(L) = κ(A₀)^½,
/// about 10⁶ for the bi-Laplacian on a 1000² grid (κ(A₀) ~ h⁻⁴): a perturbation of order
/// 0.1, which conjugate gradients absorb in an iteration or two, never a solve that has to be
/// accurate.
pub struct SingleFactor {
    symbolic: SymbolicCholesky<usize>,
    /// The `len` single-precision values of L, two per element (see [`Cholesky::into_single`]).
    storage: Vec<f64>,
    len: usize,
}

impl std::fmt::Debug for SingleFactor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SingleFactor")
            .field("len_val", &self.symbolic.len_val())
            .finish()
    }
}

impl SingleFactor {
    /// Number of values in the factor L.
    pub fn factor_len(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Back to a double-precision factorisation of the same analysis, for a new numeric
    /// factorisation (the rounded values are discarded; their allocation is grown in place).
    pub fn into_cholesky(self) -> Result<Cholesky> {
        Cholesky::with_symbolic(self.symbolic, self.storage)
    }

    /// Solve L̃ L̃ᵀ X = R in place for the `k` columns of `rhs` (column-major, n × k), reading
    /// the factor once for all of them: a triangular solve is bound by memory traffic through
    /// L, so k columns cost far less than k solves (3 columns: 1.8 times faster than 3 solves
    /// on the 500² square, measured in double precision).
    pub fn solve_columns(&self, rhs: &mut [f32], k: usize) {
        debug_assert!(k > 0 && rhs.len() % k == 0);
        let n = rhs.len() / k;
        let par = Par::Seq;
        let mut buffer = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f32>(k, par));
        let l_values: &[f32] = &bytemuck::cast_slice(&self.storage[..])[..self.len];
        let llt = LltRef::new(&self.symbolic, l_values);
        let mat = MatMut::from_column_major_slice_mut(rhs, n, k);
        llt.solve_in_place_with_conj(Conj::No, mat, par, MemStack::new(&mut buffer));
    }
}

/// y = A x for the symmetric matrix stored as its lower triangle in `pattern`'s layout.
pub fn sym_matvec(pattern: &BlockPattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    let (cp, ri) = (pattern.symbolic.col_ptr(), pattern.symbolic.row_idx());
    y.iter_mut().for_each(|v| *v = 0.0);
    for j in 0..x.len() {
        let xj = x[j];
        let mut acc = 0.0;
        for k in cp[j]..cp[j + 1] {
            let (i, v) = (ri[k], values[k]);
            y[i] += v * xj;
            if i != j {
                acc += v * x[i];
            }
        }
        y[j] += acc;
    }
}

/// Outcome of [`pcg`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CgOutcome {
    /// Iterations (each: one product with A, one preconditioner solve).
    pub iterations: usize,
    /// ‖b − A x‖ / ‖b‖ reached.
    pub relative_residual: f64,
    /// Whether it reached the requested tolerance.
    pub converged: bool,
}

impl CgOutcome {
    /// Whether the iterate may serve as a Newton step with an iteration cap of `cap`: converged,
    /// or stopped by the cap with a residual below the right-hand side's (every conjugate-
    /// gradient iterate from zero is a descent direction, the line search decides). A
    /// positive-curvature failure (pᵀAp ≤ 0) before the cap is not usable.
    pub fn usable(&self, cap: usize) -> bool {
        self.converged || (self.iterations == cap && self.relative_residual < 1.0)
    }
}

/// Conjugate gradients for A x = b (A: lower triangle in `pattern`'s layout), preconditioned
/// by an earlier Cholesky factorisation `chol` of a nearby matrix (Newton matrices of
/// successive steps differ by O(step), so the preconditioned operator is I + O(step) and every
/// iteration gains about that factor). Starts from x = 0; `b` is overwritten by x. Stops at
/// ‖r‖ ≤ `tol` ‖b‖ or after `max_iterations`.
pub fn pcg(
    pattern: &BlockPattern,
    values: &[f64],
    chol: &mut Cholesky,
    b: &mut [f64],
    tol: f64,
    max_iterations: usize,
) -> CgOutcome {
    pcg_with(
        |x, y| sym_matvec(pattern, values, x, y),
        |z| chol.solve(z),
        b,
        tol,
        max_iterations,
    )
}

/// Preconditioned conjugate gradients for A x = b with the product `matvec(x, y)`: y = A x and
/// the symmetric positive definite preconditioner `precondition(z)`: z ← M⁻¹ z, in place.
/// Starts from x = 0; `b` is overwritten by x. Stops at ‖r‖ ≤ `tol` ‖b‖, after
/// `max_iterations`, or (not converged) where pᵀAp ≤ 0: A is not positive definite.
pub fn pcg_with(
    mut matvec: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&mut [f64]),
    b: &mut [f64],
    tol: f64,
    max_iterations: usize,
) -> CgOutcome {
    let n = b.len();
    let dot = |a: &[f64], c: &[f64]| a.iter().zip(c).map(|(x, y)| x * y).sum::<f64>();
    let bnorm = dot(b, b).sqrt();
    let mut r = b.to_vec();
    let x = b;
    x.iter_mut().for_each(|v| *v = 0.0);
    if bnorm == 0.0 || !bnorm.is_finite() {
        return CgOutcome {
            iterations: 0,
            relative_residual: 0.0,
            converged: bnorm == 0.0,
        };
    }
    let mut z = r.clone();
    precondition(&mut z);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = vec![0.0; n];
    let mut rel = 1.0;
    for it in 1..=max_iterations {
        matvec(&p, &mut ap);
        let pap = dot(&p, &ap);
        if pap.is_nan() || pap <= 0.0 {
            // not positive definite along p (or NaN): give up, the caller factors afresh
            return CgOutcome {
                iterations: it,
                relative_residual: rel,
                converged: false,
            };
        }
        let alpha = rz / pap;
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * ap[k];
        }
        rel = dot(&r, &r).sqrt() / bnorm;
        if rel <= tol {
            return CgOutcome {
                iterations: it,
                relative_residual: rel,
                converged: true,
            };
        }
        z.copy_from_slice(&r);
        precondition(&mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
    }
    CgOutcome {
        iterations: max_iterations,
        relative_residual: rel,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_pattern_solves_a_small_spd_system() {
        // 3 nodes in a chain, block size 2: A = kron(T, I2) + diag, T tridiagonal [2 -1; -1 2 -1; -1 2]
        let p = BlockPattern::new(3, 2, [vec![0, 1], vec![1, 2]].into_iter()).unwrap();
        let mut values = vec![0.0; p.nnz()];
        let i2 = |s: f64| vec![s, 0.0, 0.0, s];
        for k in 0..3 {
            p.add_block(&mut values, k, k, &i2(2.0));
        }
        p.add_block(&mut values, 1, 0, &[-1.0, 0.5, 0.0, -1.0]);
        p.add_block(&mut values, 2, 1, &i2(-1.0));
        let mut chol = Cholesky::analyse(&p, u64::MAX, None).unwrap();
        let x_true = [1.0, -2.0, 0.5, 3.0, -1.0, 0.25];
        // A x by hand (dense)
        let mut a = [[0.0; 6]; 6];
        for k in 0..3 {
            a[2 * k][2 * k] = 2.0;
            a[2 * k + 1][2 * k + 1] = 2.0;
        }
        let b10 = [[-1.0, 0.5], [0.0, -1.0]];
        for r in 0..2 {
            for c in 0..2 {
                a[2 + r][c] = b10[r][c];
                a[c][2 + r] = b10[r][c];
            }
        }
        for r in 0..2 {
            a[4 + r][2 + r] = -1.0;
            a[2 + r][4 + r] = -1.0;
        }
        let mut rhs: Vec<f64> = (0..6)
            .map(|r| (0..6).map(|c| a[r][c] * x_true[c]).sum())
            .collect();
        assert!(chol.factor_solve(&p, &values, &mut rhs));
        for (x, t) in rhs.iter().zip(x_true) {
            assert!((x - t).abs() < 1e-12, "{rhs:?}");
        }
    }

    /// The in-place conversion of `into_single` keeps every factor value as `v as f32`, and
    /// the single-precision factor solves the system to single precision, for 1, 2 and 3
    /// right-hand sides (odd and even factor lengths).
    #[test]
    fn single_precision_factor_is_the_rounded_factor() {
        for n in [5usize, 8, 13] {
            // tridiagonal [−1 3 −1] plus a coupling to the node two ahead
            let groups = (0..n).map(|k| (k..(k + 3).min(n)).collect::<Vec<_>>());
            let p = BlockPattern::new(n, 1, groups).unwrap();
            let mut values = vec![0.0; p.nnz()];
            for k in 0..n {
                p.add_block(&mut values, k, k, &[3.0 + 0.1 * k as f64]);
                if k + 1 < n {
                    p.add_block(&mut values, k + 1, k, &[-1.0]);
                }
                if k + 2 < n {
                    p.add_block(&mut values, k + 2, k, &[0.3]);
                }
            }
            let mut chol = Cholesky::analyse(&p, u64::MAX, None).unwrap();
            assert!(chol.factor(&p, &values));
            let rounded: Vec<f32> = chol.l_values.iter().map(|&v| v as f32).collect();
            let reference: Vec<Vec<f64>> = (0..3)
                .map(|c| {
                    let mut x: Vec<f64> = (0..n).map(|i| ((i + 2 * c) as f64).sin()).collect();
                    chol.solve(&mut x);
                    x
                })
                .collect();
            let single = chol.into_single();
            let stored: &[f32] = &bytemuck::cast_slice(&single.storage[..])[..single.len];
            assert_eq!(stored, &rounded[..], "n = {n}");
            for k in 1..=3 {
                let mut rhs: Vec<f32> = (0..k)
                    .flat_map(|c| (0..n).map(move |i| ((i + 2 * c) as f64).sin() as f32))
                    .collect();
                single.solve_columns(&mut rhs, k);
                for c in 0..k {
                    for i in 0..n {
                        let (x, r) = (rhs[c * n + i] as f64, reference[c][i]);
                        assert!((x - r).abs() < 1e-5 * r.abs().max(1.0), "n {n}, {x} vs {r}");
                    }
                }
            }
            // back to double precision for a new factorisation of the same analysis: the
            // solves are those of the first factorisation again, to the last digit
            let mut again = single.into_cholesky().unwrap();
            assert!(!again.is_valid());
            assert!(again.factor(&p, &values));
            for (c, r) in reference.iter().enumerate() {
                let mut x: Vec<f64> = (0..n).map(|i| ((i + 2 * c) as f64).sin()).collect();
                again.solve(&mut x);
                assert_eq!(&x, r, "n = {n}");
            }
        }
    }

    #[test]
    fn indefinite_matrix_is_reported() {
        let p = BlockPattern::new(2, 1, [vec![0, 1]].into_iter()).unwrap();
        let mut values = vec![0.0; p.nnz()];
        p.add_block(&mut values, 0, 0, &[1.0]);
        p.add_block(&mut values, 1, 1, &[1.0]);
        p.add_block(&mut values, 1, 0, &[2.0]);
        let mut chol = Cholesky::analyse(&p, u64::MAX, None).unwrap();
        let mut rhs = vec![1.0, 1.0];
        assert!(!chol.factor_solve(&p, &values, &mut rhs));
    }

    /// A 1-D chain bi-Laplacian-like SPD matrix (pentadiagonal) plus `shift` on the diagonal.
    fn chain(n: usize, shift: f64) -> (BlockPattern, Vec<f64>, Vec<Vec<f64>>) {
        let groups = (0..n - 2).map(|k| vec![k, k + 1, k + 2]);
        let p = BlockPattern::new(n, 1, groups).unwrap();
        let mut dense = vec![vec![0.0; n]; n];
        let mut values = vec![0.0; p.nnz()];
        for k in 0..n - 2 {
            let c = [1.0, -2.0, 1.0];
            for a in 0..3 {
                for b in 0..=a {
                    let v = c[a] * c[b];
                    p.add_block(&mut values, k + a, k + b, &[v]);
                    dense[k + a][k + b] += v;
                    if a != b {
                        dense[k + b][k + a] += v;
                    }
                }
            }
        }
        for (k, row) in dense.iter_mut().enumerate() {
            let d = shift * (1.0 + 0.1 * (k % 7) as f64);
            p.add_block(&mut values, k, k, &[d]);
            row[k] += d;
        }
        (p, values, dense)
    }

    #[test]
    fn symmetric_product_matches_the_dense_matrix() {
        let (p, values, dense) = chain(9, 0.5);
        let x: Vec<f64> = (0..9).map(|k| (k as f64 * 0.7).sin()).collect();
        let mut y = vec![0.0; 9];
        sym_matvec(&p, &values, &x, &mut y);
        for (r, row) in dense.iter().enumerate() {
            let want: f64 = row.iter().zip(&x).map(|(a, b)| a * b).sum();
            assert!((y[r] - want).abs() < 1e-14, "row {r}: {} vs {want}", y[r]);
        }
    }

    #[test]
    fn pcg_with_a_nearby_factor_converges_fast_to_the_exact_solution() {
        // Preconditioner: the factor of A0; system: A1 = A0 + 1 % diagonal change. The
        // preconditioned operator is I + O(1e-2), so each iteration gains about 1e-2: a
        // residual of 1e-10 needs at most ~5 iterations, and the result must agree with a
        // direct solve of A1 to the same relative accuracy (condition number here < 1e4).
        let n = 200;
        let (p, a0, _) = chain(n, 1e-2);
        let (_, a1, _) = chain(n, 1.01e-2);
        let mut chol = Cholesky::analyse(&p, u64::MAX, None).unwrap();
        let b: Vec<f64> = (0..n).map(|k| ((k * 37 % 11) as f64) - 5.0).collect();
        let mut exact = b.clone();
        assert!(chol.factor_solve(&p, &a1, &mut exact));
        let mut pre = vec![0.0; n];
        assert!(chol.factor_solve(&p, &a0, &mut pre));
        let mut x = b.clone();
        let out = pcg(&p, &a1, &mut chol, &mut x, 1e-10, 20);
        assert!(out.converged && out.iterations <= 6, "{out:?}");
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, e) in x.iter().zip(&exact) {
            assert!((a - e).abs() < 1e-6 * scale, "{a} vs {e}");
        }
        // plain residual check against A1
        let mut ax = vec![0.0; n];
        sym_matvec(&p, &a1, &x, &mut ax);
        let r: f64 = ax
            .iter()
            .zip(&b)
            .map(|(a, c)| (a - c).powi(2))
            .sum::<f64>()
            .sqrt();
        let bn: f64 = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(r <= 1e-10 * bn * 1.0001, "{r} vs {bn}");
    }
}
