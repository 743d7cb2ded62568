//! Cholesky factorisation of the Newton systems: sparse (faer, supernodal) with one symbolic
//! analysis per pattern, reused by the numeric factorisation of every Newton step, or banded
//! ([`super::banded`]) where the pattern is a narrow band (1-D grids); and a single-precision
//! copy of a factor for use as a preconditioner.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::SparseColMatRef;
use faer::{Conj, MatMut, Par, Side};

use super::banded::{band_order, Banded};
use super::{BlockPattern, NodeOrder, Seconds};
use crate::error::{Error, Result};

/// A symbolic Cholesky analysis reused across numeric factorisations.
pub(crate) struct Cholesky {
    kernel: Kernel,
    /// Whether the kernel holds a successful factorisation.
    valid: bool,
    /// Seconds of the last numeric factorisation and of the triangular solves since.
    pub(crate) last_seconds: Seconds,
}

/// How a factor is stored and computed.
enum Kernel {
    /// Supernodal sparse Cholesky (faer) with its analysis, values and workspace.
    Sparse {
        symbolic: Box<SymbolicCholesky<usize>>,
        l_values: Vec<f64>,
        buffer: MemBuffer,
    },
    /// A band in natural or folded node order, and the solves' workspace.
    Banded(Banded<f64>, Vec<f64>),
}

impl std::fmt::Debug for Cholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cholesky")
            .field("len_val", &self.factor_len())
            .field("banded", &self.is_banded())
            .finish()
    }
}

impl Cholesky {
    /// Analysis of the pattern in `order`: a given node elimination order (`order[new] = old`,
    /// expanded to the pattern's blocks), AMD, or ([`NodeOrder::Auto`]) a band where the
    /// pattern is one in its natural or folded order ([`band_order`]: 1-D grids), else AMD.
    /// Refuses, with an estimate, a factor that would not fit in `available_bytes`.
    pub(crate) fn analyse(
        pattern: &BlockPattern,
        available_bytes: u64,
        order: &NodeOrder,
    ) -> Result<Self> {
        if *order == NodeOrder::Auto {
            if let Some((band, width)) = band_order(pattern) {
                let banded = Banded::new(pattern, band, width);
                crate::solver::memory::ensure_fits(banded.bytes(), available_bytes)?;
                return Ok(Cholesky {
                    kernel: Kernel::Banded(banded, Vec::new()),
                    valid: false,
                    last_seconds: Seconds::default(),
                });
            }
        }
        Self::analyse_sparse(pattern, available_bytes, order.given())
    }

    /// [`Cholesky::analyse`] without the banded kernel: faer's symbolic analysis in `order`,
    /// or AMD when `None`.
    pub(crate) fn analyse_sparse(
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
            pattern.symbolic().as_ref(),
            Side::Lower,
            ordering,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| Error::Numerical(format!("symbolic factorisation failed: {e:?}")))?;
        // the factor's values and the numeric factorisation's workspace, exactly
        let scratch = symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
            .or(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq))
            .size_bytes() as u64;
        crate::solver::memory::ensure_fits(
            symbolic.len_val() as u64 * 8 + scratch,
            available_bytes,
        )?;
        Self::with_symbolic(Box::new(symbolic), Vec::new())
    }

    /// A factorisation of the analysed pattern `symbolic`, not yet factored, whose values
    /// reuse the allocation `storage`.
    fn with_symbolic(symbolic: Box<SymbolicCholesky<usize>>, storage: Vec<f64>) -> Result<Self> {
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
            kernel: Kernel::Sparse {
                symbolic,
                l_values,
                buffer,
            },
            valid: false,
            last_seconds: Seconds::default(),
        })
    }

    /// Number of values in the factor L (the band's storage for a banded factor).
    pub(crate) fn factor_len(&self) -> usize {
        match &self.kernel {
            Kernel::Sparse { symbolic, .. } => symbolic.len_val(),
            Kernel::Banded(b, _) => b.len(),
        }
    }

    /// Whether the factor is a band ([`super::banded`]).
    pub(crate) fn is_banded(&self) -> bool {
        matches!(self.kernel, Kernel::Banded(..))
    }

    /// Factor the matrix with the pattern's layout and `values`, then solve A x = rhs in place.
    /// Returns `false` if the matrix is not numerically positive definite.
    pub(crate) fn factor_solve(
        &mut self,
        pattern: &BlockPattern,
        values: &[f64],
        rhs: &mut [f64],
    ) -> bool {
        self.last_seconds = Seconds::default();
        if !self.factor(pattern, values) {
            return false;
        }
        self.solve(rhs);
        rhs.iter().all(|v| v.is_finite())
    }

    /// Numeric factorisation of the matrix with the pattern's layout and `values`; `false` (and
    /// no usable factor) if it is not numerically positive definite.
    pub(crate) fn factor(&mut self, pattern: &BlockPattern, values: &[f64]) -> bool {
        let clock = std::time::Instant::now();
        let ok = match &mut self.kernel {
            Kernel::Sparse {
                symbolic,
                l_values,
                buffer,
            } => symbolic
                .factorize_numeric_llt(
                    l_values,
                    SparseColMatRef::new(pattern.symbolic().as_ref(), values),
                    Side::Lower,
                    LltRegularization::default(),
                    Par::Seq,
                    MemStack::new(buffer),
                    Default::default(),
                )
                .is_ok(),
            Kernel::Banded(banded, _) => banded.factor(pattern, values),
        };
        self.valid = ok;
        self.last_seconds.factor = clock.elapsed().as_secs_f64();
        ok
    }

    /// Whether the last factorisation succeeded (so that [`Cholesky::solve`] may be used).
    pub(crate) fn is_valid(&self) -> bool {
        self.valid
    }

    /// Solve L Lᵀ x = rhs in place with the last successful factorisation; adds the time to
    /// `last_seconds.solve`.
    pub(crate) fn solve(&mut self, rhs: &mut [f64]) {
        debug_assert!(self.valid);
        let clock = std::time::Instant::now();
        match &mut self.kernel {
            Kernel::Sparse {
                symbolic,
                l_values,
                buffer,
            } => {
                let llt = LltRef::new(symbolic, l_values);
                let n = rhs.len();
                let rhs_mat = MatMut::from_column_major_slice_mut(rhs, n, 1);
                llt.solve_in_place_with_conj(Conj::No, rhs_mat, Par::Seq, MemStack::new(buffer));
            }
            Kernel::Banded(banded, work) => banded.solve_with(rhs, work),
        }
        self.last_seconds.solve += clock.elapsed().as_secs_f64();
    }
}

impl Cholesky {
    /// The factor in single precision, for use as a preconditioner only ([`SingleFactor`]).
    /// Converted in place: value i is read from bytes 8i..8i+8 and written to 4i..4i+4, which
    /// no later read needs; the tail is then given back (`shrink_to_fit`, a shrinking
    /// `mremap` for an allocation this large). A converted copy beside the double-precision
    /// values put 4 bytes per factor value (0.9 GB at 1000² → S²) on the peak and took 0.18 s
    /// of page faults and copying at 500².
    pub(crate) fn into_single(self) -> SingleFactor {
        debug_assert!(self.valid);
        let (symbolic, mut storage) = match self.kernel {
            Kernel::Sparse {
                symbolic, l_values, ..
            } => (symbolic, l_values),
            Kernel::Banded(banded, _) => return SingleFactor::Banded(banded.to_single()),
        };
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
        SingleFactor::Sparse {
            storage,
            len,
            symbolic,
        }
    }
}

/// A Cholesky factor L rounded to single precision: a preconditioner M = L̃ L̃ᵀ at half the
/// memory traffic of its triangular solves, which is what bounds them (one pass over L per
/// solve). With |L̃ − L| ≤ 2⁻²⁴ |L| elementwise, M⁻¹A₀ = I + O(κ(L) 2⁻²⁴) with κ(L) = κ(A₀)^½,
/// about 10⁶ for the bi-Laplacian on a 1000² grid (κ(A₀) ~ h⁻⁴): a perturbation of order
/// 0.1, which conjugate gradients absorb in an iteration or two, never a solve that has to be
/// accurate.
pub(crate) enum SingleFactor {
    /// A sparse factor.
    Sparse {
        symbolic: Box<SymbolicCholesky<usize>>,
        /// The `len` single-precision values of L, two per element (see
        /// [`Cholesky::into_single`]).
        storage: Vec<f64>,
        len: usize,
    },
    /// A banded factor.
    Banded(Banded<f32>),
}

impl std::fmt::Debug for SingleFactor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SingleFactor")
            .field("len_val", &self.factor_len())
            .finish()
    }
}

impl SingleFactor {
    /// Number of values in the factor L.
    pub(crate) fn factor_len(&self) -> usize {
        match self {
            SingleFactor::Sparse { symbolic, .. } => symbolic.len_val(),
            SingleFactor::Banded(b) => b.len(),
        }
    }

    /// Whether the factor is a band.
    pub(crate) fn is_banded(&self) -> bool {
        matches!(self, SingleFactor::Banded(_))
    }

    /// Back to a double-precision factorisation of the same analysis, for a new numeric
    /// factorisation (the rounded values are discarded; their allocation is grown in place).
    pub(crate) fn into_cholesky(self) -> Result<Cholesky> {
        match self {
            SingleFactor::Sparse {
                symbolic, storage, ..
            } => Cholesky::with_symbolic(symbolic, storage),
            SingleFactor::Banded(b) => Ok(Cholesky {
                kernel: Kernel::Banded(b.into_double(), Vec::new()),
                valid: false,
                last_seconds: Seconds::default(),
            }),
        }
    }

    /// Solve L̃ L̃ᵀ X = R in place for the `k` columns of `rhs` (column-major, n × k), reading
    /// the factor once for all of them: a triangular solve is bound by memory traffic through
    /// L, so k columns cost far less than k solves (3 columns: 1.8 times faster than 3 solves
    /// on the 500² square, measured in double precision).
    pub(crate) fn solve_columns(&self, rhs: &mut [f32], k: usize) {
        debug_assert!(k > 0 && rhs.len() % k == 0);
        let n = rhs.len() / k;
        let (symbolic, storage, len) = match self {
            SingleFactor::Sparse {
                symbolic,
                storage,
                len,
            } => (symbolic, storage, *len),
            SingleFactor::Banded(b) => {
                let mut work = Vec::with_capacity(n);
                rhs.chunks_mut(n).for_each(|c| b.solve_with(c, &mut work));
                return;
            }
        };
        let par = Par::Seq;
        let mut buffer = MemBuffer::new(symbolic.solve_in_place_scratch::<f32>(k, par));
        let l_values: &[f32] = &bytemuck::cast_slice(&storage[..])[..len];
        let llt = LltRef::new(symbolic, l_values);
        let mat = MatMut::from_column_major_slice_mut(rhs, n, k);
        llt.solve_in_place_with_conj(Conj::No, mat, par, MemStack::new(&mut buffer));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memory estimate's fill per node (`FILL_PER_LOG_NODES` values per log₂ N in 2-D)
    /// is not below what faer's analysis of the Eells stencil's pattern (second differences
    /// along each axis and the mixed 2 × 2 squares) with the nested-dissection order finds:
    /// 8.7 at 160², 11.8 measured at 2500². It grows slowly with N; beyond the calibration the
    /// factorisation's exact check still refuses a factor that does not fit.
    #[test]
    fn the_fill_estimate_bounds_the_analysed_fill() {
        let side = 160usize;
        let node = |i: usize, j: usize| i + side * j;
        let mut groups = Vec::new();
        for j in 0..side {
            for i in 0..side {
                if i + 2 < side {
                    groups.push(vec![node(i, j), node(i + 1, j), node(i + 2, j)]);
                }
                if j + 2 < side {
                    groups.push(vec![node(i, j), node(i, j + 1), node(i, j + 2)]);
                }
                if i + 1 < side && j + 1 < side {
                    let square = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)];
                    groups.push(square.iter().map(|&(a, b)| node(a, b)).collect());
                }
            }
        }
        let n = side * side;
        let pattern = BlockPattern::new(n, 1, groups.into_iter()).unwrap();
        let order = crate::solver::linalg::ordering::nested_dissection_of_shape(
            &[side, side],
            &[false, false],
        )
        .unwrap();
        let chol = Cholesky::analyse(&pattern, u64::MAX, &NodeOrder::Given(order)).unwrap();
        let per_log = chol.factor_len() as f64 / (n as f64 * (n as f64).log2());
        let bound = crate::solver::memory::FILL_PER_LOG_NODES;
        // above half the bound too: a pattern or ordering change that moves the fill a lot
        // should revisit the calibration
        assert!(
            per_log <= bound && per_log > 0.5 * bound,
            "{per_log} values per node per log₂ N"
        );
    }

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
        let mut chol = Cholesky::analyse(&p, u64::MAX, &NodeOrder::Auto).unwrap();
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
            let mut chol = Cholesky::analyse_sparse(&p, u64::MAX, None).unwrap();
            assert!(chol.factor(&p, &values));
            let Kernel::Sparse { l_values, .. } = &chol.kernel else {
                unreachable!("analysed sparse")
            };
            let rounded: Vec<f32> = l_values.iter().map(|&v| v as f32).collect();
            let reference: Vec<Vec<f64>> = (0..3)
                .map(|c| {
                    let mut x: Vec<f64> = (0..n).map(|i| ((i + 2 * c) as f64).sin()).collect();
                    chol.solve(&mut x);
                    x
                })
                .collect();
            let single = chol.into_single();
            let SingleFactor::Sparse { storage, len, .. } = &single else {
                unreachable!("analysed sparse")
            };
            let stored: &[f32] = &bytemuck::cast_slice(&storage[..])[..*len];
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
        let mut chol = Cholesky::analyse(&p, u64::MAX, &NodeOrder::Auto).unwrap();
        let mut rhs = vec![1.0, 1.0];
        assert!(!chol.factor_solve(&p, &values, &mut rhs));
    }
}
