//! Block-sparse matrices in compressed rows, full storage, m × m blocks (row-major): the
//! operators and transfer matrices of the multigrid hierarchy ([`super::multigrid`]).
//!
//! The Newton systems themselves live in the lower-triangle scalar CSC layout of
//! [`BlockPattern`] that the Cholesky factorisation wants; [`BlockCsr::from_lower`] expands one
//! to full rows (what Gauss–Seidel sweeps and a row-parallel product need), and
//! [`BlockCsr::to_lower`] goes back for the coarsest level's direct solve. Products are
//! row-by-row (Gustavson) on rayon's threads.

use rayon::prelude::*;

use super::BlockPattern;
use crate::error::Result;

/// A block-sparse matrix: `rows` × `cols` blocks of m × m, rows compressed, columns sorted.
#[derive(Debug, Clone, Default)]
pub(crate) struct BlockCsr {
    /// Block rows.
    pub(crate) rows: usize,
    /// Block columns.
    pub(crate) cols: usize,
    /// Block size.
    pub(crate) m: usize,
    /// Start of each block row in `col_idx` (rows + 1 entries).
    pub(crate) row_ptr: Vec<usize>,
    /// Block column of every stored block.
    pub(crate) col_idx: Vec<u32>,
    /// m² values per stored block, row-major.
    pub(crate) vals: Vec<f64>,
}

/// c += a · b for m × m row-major blocks (unrolled for the common m = 1, 2).
#[inline(always)]
fn gemm_acc(m: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    match m {
        1 => c[0] += a[0] * b[0],
        2 => {
            c[0] += a[0] * b[0] + a[1] * b[2];
            c[1] += a[0] * b[1] + a[1] * b[3];
            c[2] += a[2] * b[0] + a[3] * b[2];
            c[3] += a[2] * b[1] + a[3] * b[3];
        }
        _ => {
            for i in 0..m {
                for k in 0..m {
                    let aik = a[i * m + k];
                    for j in 0..m {
                        c[i * m + j] += aik * b[k * m + j];
                    }
                }
            }
        }
    }
}

/// y += a · x for an m × m row-major block.
#[inline(always)]
pub(crate) fn gemv_acc(m: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    match m {
        1 => y[0] += a[0] * x[0],
        2 => {
            y[0] += a[0] * x[0] + a[1] * x[1];
            y[1] += a[2] * x[0] + a[3] * x[1];
        }
        _ => {
            for i in 0..m {
                y[i] += (0..m).map(|k| a[i * m + k] * x[k]).sum::<f64>();
            }
        }
    }
}

/// Row ranges for `parts` pieces of about equal stored blocks.
fn row_chunks(row_ptr: &[usize], parts: usize) -> Vec<std::ops::Range<usize>> {
    let rows = row_ptr.len() - 1;
    let total = row_ptr[rows].max(1);
    let mut out = Vec::with_capacity(parts);
    let mut start = 0;
    for k in 1..=parts {
        let target = total * k / parts;
        let mut end = start;
        while end < rows && row_ptr[end] < target {
            end += 1;
        }
        if k == parts {
            end = rows;
        }
        if end > start {
            out.push(start..end);
        }
        start = end;
    }
    out
}

impl BlockCsr {
    /// Value block of stored entry `k`.
    #[inline]
    pub(crate) fn block(&self, k: usize) -> &[f64] {
        let mm = self.m * self.m;
        &self.vals[k * mm..(k + 1) * mm]
    }

    /// The symmetric matrix stored as its lower triangle in `pattern`'s layout, in full rows.
    pub(crate) fn from_lower(pattern: &BlockPattern, values: &[f64]) -> Self {
        let m = pattern.block();
        let mm = m * m;
        let nodes = pattern.nodes();
        let cp = pattern.symbolic().col_ptr();
        // row r holds the columns j < r with r in column j (strictly lower), then column r
        let mut lower = vec![0usize; nodes];
        for j in 0..nodes {
            for &i in &pattern.col(j)[1..] {
                lower[i as usize] += 1;
            }
        }
        let mut row_ptr = Vec::with_capacity(nodes + 1);
        row_ptr.push(0);
        for r in 0..nodes {
            row_ptr.push(row_ptr[r] + lower[r] + pattern.col(r).len());
        }
        let nnz = row_ptr[nodes];
        let mut col_idx = vec![0u32; nnz];
        let mut vals = vec![0.0; nnz * mm];
        let mut fill: Vec<usize> = row_ptr[..nodes].to_vec();
        for j in 0..nodes {
            let c = pattern.col(j);
            // diagonal block (both triangles from the stored lower one) and the blocks below it
            let at = row_ptr[j] + lower[j];
            col_idx[at] = j as u32;
            for b in 0..m {
                for a in b..m {
                    let v = values[cp[j * m + b] + a - b];
                    vals[at * mm + a * m + b] = v;
                    vals[at * mm + b * m + a] = v;
                }
            }
            for (k, &i) in c.iter().enumerate().skip(1) {
                let i = i as usize;
                // A[i, j] (row i, strictly lower) and A[j, i] = A[i, j]ᵀ (row j, upper)
                let lo = fill[i];
                fill[i] += 1;
                let up = at + k;
                col_idx[lo] = j as u32;
                col_idx[up] = i as u32;
                for b in 0..m {
                    let base = cp[j * m + b] + (m - b) + (k - 1) * m;
                    for a in 0..m {
                        let v = values[base + a];
                        vals[lo * mm + a * m + b] = v;
                        vals[up * mm + b * m + a] = v;
                    }
                }
            }
        }
        BlockCsr {
            rows: nodes,
            cols: nodes,
            m,
            row_ptr,
            col_idx,
            vals,
        }
    }

    /// The lower triangle of this (symmetric, square) matrix as a [`BlockPattern`] and values.
    pub(crate) fn to_lower(&self) -> Result<(BlockPattern, Vec<f64>)> {
        let col_nodes: Vec<Vec<usize>> = (0..self.rows)
            .map(|r| {
                (self.row_ptr[r]..self.row_ptr[r + 1])
                    .map(|k| self.col_idx[k] as usize)
                    .filter(|&c| c >= r)
                    .collect()
            })
            .collect();
        let pattern = BlockPattern::from_columns(self.m, col_nodes)?;
        let m = self.m;
        let mut values = vec![0.0; pattern.nnz()];
        let mut blk = vec![0.0; m * m];
        for r in 0..self.rows {
            for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                let c = self.col_idx[k] as usize;
                if c < r {
                    continue;
                }
                // stored block (c, r) of the lower triangle = A[r, c]ᵀ
                let a = self.block(k);
                for i in 0..m {
                    for j in 0..m {
                        blk[i * m + j] = a[j * m + i];
                    }
                }
                if c == r {
                    // the diagonal block's lower triangle only
                    pattern.add_block(&mut values, r, r, a);
                } else {
                    pattern.add_block(&mut values, c, r, &blk);
                }
            }
        }
        Ok((pattern, values))
    }

    /// y = A x (block vectors of m per row), rows split over rayon's threads.
    pub(crate) fn matvec(&self, x: &[f64], y: &mut [f64]) {
        let m = self.m;
        let rows_per_task = (self.rows / (4 * rayon::current_num_threads()).max(1)).max(256);
        y.par_chunks_mut(rows_per_task * m)
            .enumerate()
            .for_each(|(t, ys)| {
                let r0 = t * rows_per_task;
                for (dr, yr) in ys.chunks_mut(m).enumerate() {
                    let r = r0 + dr;
                    yr.iter_mut().for_each(|v| *v = 0.0);
                    for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                        let c = self.col_idx[k] as usize;
                        gemv_acc(m, self.block(k), &x[c * m..(c + 1) * m], yr);
                    }
                }
            });
    }

    /// The transpose (blocks transposed too).
    pub(crate) fn transpose(&self) -> BlockCsr {
        let (m, mm) = (self.m, self.m * self.m);
        let mut count = vec![0usize; self.cols + 1];
        for &c in &self.col_idx {
            count[c as usize + 1] += 1;
        }
        for c in 0..self.cols {
            count[c + 1] += count[c];
        }
        let row_ptr = count.clone();
        let mut fill = count;
        let nnz = self.col_idx.len();
        let mut col_idx = vec![0u32; nnz];
        let mut vals = vec![0.0; nnz * mm];
        for r in 0..self.rows {
            for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                let c = self.col_idx[k] as usize;
                let at = fill[c];
                fill[c] += 1;
                col_idx[at] = r as u32;
                let a = self.block(k);
                for i in 0..m {
                    for j in 0..m {
                        vals[at * mm + j * m + i] = a[i * m + j];
                    }
                }
            }
        }
        BlockCsr {
            rows: self.cols,
            cols: self.rows,
            m,
            row_ptr,
            col_idx,
            vals,
        }
    }

    /// The product self · other (Gustavson's row-by-row algorithm, rows in parallel chunks).
    pub(crate) fn multiply(&self, other: &BlockCsr) -> BlockCsr {
        assert_eq!(self.cols, other.rows);
        assert_eq!(self.m, other.m);
        let (m, mm) = (self.m, self.m * self.m);
        let chunks = row_chunks(&self.row_ptr, 4 * rayon::current_num_threads().max(1));
        let parts: Vec<(Vec<usize>, Vec<u32>, Vec<f64>)> = chunks
            .into_par_iter()
            .map(|rows| {
                let mut marker = vec![usize::MAX; other.cols];
                let mut lens = Vec::with_capacity(rows.len());
                let mut cols: Vec<u32> = Vec::new();
                let mut vals: Vec<f64> = Vec::new();
                let mut order: Vec<(u32, usize)> = Vec::new();
                let mut sorted: Vec<f64> = Vec::new();
                for r in rows {
                    let start = cols.len();
                    for kx in self.row_ptr[r]..self.row_ptr[r + 1] {
                        let j = self.col_idx[kx] as usize;
                        let xb = &self.vals[kx * mm..(kx + 1) * mm];
                        for ky in other.row_ptr[j]..other.row_ptr[j + 1] {
                            let c = other.col_idx[ky] as usize;
                            let pos = if marker[c] == usize::MAX {
                                marker[c] = cols.len();
                                cols.push(c as u32);
                                vals.resize(vals.len() + mm, 0.0);
                                marker[c]
                            } else {
                                marker[c]
                            };
                            gemm_acc(
                                m,
                                xb,
                                &other.vals[ky * mm..(ky + 1) * mm],
                                &mut vals[pos * mm..(pos + 1) * mm],
                            );
                        }
                    }
                    // reset the marker and sort the row by column
                    order.clear();
                    for (k, &c) in cols[start..].iter().enumerate() {
                        marker[c as usize] = usize::MAX;
                        order.push((c, start + k));
                    }
                    order.sort_unstable();
                    sorted.clear();
                    for (i, &(c, k)) in order.iter().enumerate() {
                        cols[start + i] = c;
                        sorted.extend_from_slice(&vals[k * mm..(k + 1) * mm]);
                    }
                    vals[start * mm..].copy_from_slice(&sorted);
                    lens.push(cols.len() - start);
                }
                (lens, cols, vals)
            })
            .collect();
        let nnz: usize = parts.iter().map(|p| p.1.len()).sum();
        let mut row_ptr = Vec::with_capacity(self.rows + 1);
        row_ptr.push(0);
        let mut col_idx = Vec::with_capacity(nnz);
        let mut vals = Vec::with_capacity(nnz * mm);
        for (lens, c, v) in parts {
            for l in lens {
                row_ptr.push(row_ptr.last().copied().unwrap_or(0) + l);
            }
            col_idx.extend_from_slice(&c);
            vals.extend_from_slice(&v);
        }
        debug_assert_eq!(row_ptr.len(), self.rows + 1);
        BlockCsr {
            rows: self.rows,
            cols: other.cols,
            m,
            row_ptr,
            col_idx,
            vals,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense matrix (rows × cols scalars) of a block matrix.
    fn dense(a: &BlockCsr) -> Vec<Vec<f64>> {
        let m = a.m;
        let mut d = vec![vec![0.0; a.cols * m]; a.rows * m];
        for r in 0..a.rows {
            for k in a.row_ptr[r]..a.row_ptr[r + 1] {
                let c = a.col_idx[k] as usize;
                for i in 0..m {
                    for j in 0..m {
                        d[r * m + i][c * m + j] += a.block(k)[i * m + j];
                    }
                }
            }
        }
        d
    }

    fn pseudo(k: usize) -> f64 {
        ((k * 7919 % 1009) as f64) / 1009.0 - 0.5
    }

    /// A random rectangular block matrix with a few blocks per row.
    fn random(rows: usize, cols: usize, m: usize, seed: usize) -> BlockCsr {
        let mut row_ptr = vec![0];
        let mut col_idx = Vec::new();
        let mut vals = Vec::new();
        for r in 0..rows {
            let mut cs: Vec<u32> = (0..3)
                .map(|t| ((r * 31 + t * 17 + seed) % cols) as u32)
                .collect();
            cs.sort_unstable();
            cs.dedup();
            for &c in &cs {
                col_idx.push(c);
                for e in 0..m * m {
                    vals.push(pseudo(seed + r * 101 + c as usize * 13 + e));
                }
            }
            row_ptr.push(col_idx.len());
        }
        BlockCsr {
            rows,
            cols,
            m,
            row_ptr,
            col_idx,
            vals,
        }
    }

    #[test]
    fn product_and_transpose_match_dense_algebra() {
        for m in [1, 2, 3] {
            let a = random(23, 17, m, 1);
            let b = random(17, 11, m, 5);
            let (da, db, dc) = (dense(&a), dense(&b), dense(&a.multiply(&b)));
            for i in 0..23 * m {
                for j in 0..11 * m {
                    let want: f64 = (0..17 * m).map(|k| da[i][k] * db[k][j]).sum();
                    assert!((dc[i][j] - want).abs() < 1e-14, "m={m} ({i},{j})");
                }
            }
            let dt = dense(&a.transpose());
            for i in 0..23 * m {
                for j in 0..17 * m {
                    assert_eq!(dt[j][i], da[i][j]);
                }
            }
        }
    }

    #[test]
    fn lower_triangle_round_trip_and_product() {
        // a symmetric block matrix through the solver's lower layout and back
        let m = 2;
        let p =
            BlockPattern::new(5, m, [vec![0, 1, 3], vec![2, 4], vec![1, 4]].into_iter()).unwrap();
        let mut values = vec![0.0; p.nnz()];
        for (k, v) in values.iter_mut().enumerate() {
            *v = pseudo(k) + 0.1;
        }
        let full = BlockCsr::from_lower(&p, &values);
        let d = dense(&full);
        for i in 0..10 {
            for j in 0..10 {
                assert_eq!(d[i][j], d[j][i]);
            }
        }
        let x: Vec<f64> = (0..10).map(|k| pseudo(3 * k + 1)).collect();
        let (mut y1, mut y2) = (vec![0.0; 10], vec![0.0; 10]);
        super::super::sym_matvec(&p, &values, &x, &mut y1);
        full.matvec(&x, &mut y2);
        for (a, b) in y1.iter().zip(&y2) {
            assert!((a - b).abs() < 1e-15);
        }
        let (p2, v2) = full.to_lower().unwrap();
        assert_eq!(p2.nnz(), p.nnz());
        assert_eq!(v2, values);
    }
}
