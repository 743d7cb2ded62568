//! Geometric multigrid for the fine-grid Newton systems: a preconditioner for conjugate
//! gradients that needs no factorisation of the finest grid.
//!
//! **Hierarchy.** Every level halves the node count per axis by keeping every other node
//! (interval axes of n nodes keep 0, 2, 4, …, and the last node n − 1 when n is even;
//! periodic axes keep the even nodes and wrap around, with one gap of a single spacing when n
//! is odd). Axes too short to coarsen (interval < 5, periodic < 8 nodes) are kept as they are.
//! Levels are added until the unknowns fall to [`MultigridOptions::coarsest_unknowns`], where
//! the existing sparse Cholesky solves exactly.
//!
//! **Prolongation of tangent unknowns.** A level's unknowns are m tangent coordinates per
//! node, ξ_c in the basis B_c of the node's base point. The coarse nodes coincide with fine
//! nodes, so the coarse base points are the fine iterate injected at those nodes (on N
//! already, no projection needed) and B_c is the fine basis there. The prolongation
//! interpolates the embedded tangent vectors B_c ξ_c and expresses the result in the fine
//! node's tangent basis:
//!
//! P = blockdiag(B_fᵀ) · (I_interp ⊗ I_p) · blockdiag(B_c),   P_fc = w_fc B_fᵀ B_c (m × m),
//!
//! with w_fc the tensor-product interpolation weights (on S¹ with an angle coordinate:
//! scalar interpolation times the cosine of the frame angle difference).
//!
//! **Interpolation order.** For a 2m-th order operator the transfer orders must satisfy
//! m_P + m_R > 2m (Hemker 1990; Trottenberg, Oosterlee, Schüller, *Multigrid*, 2001,
//! Sec. 4.7): the Eells energy is of 4th order (2m = 4) and Galerkin restriction is Pᵀ, so
//! linear interpolation (order 2, m_P + m_R = 4) is on the edge and cubic (order 4) is safe.
//! Cubic interpolation here is Lagrange on the four nearest coarse nodes along an axis (three,
//! quadratic, on an interval of 5 nodes),
//! shifted one-sided at interval ends (it reproduces cubics up to the boundary). Both are
//! offered ([`Interpolation`]). Per cycle cubic is the better method (model bi-Laplacian
//! below: convergence factor 0.32–0.35 against 0.56–0.59), but with Galerkin coarse operators
//! it widens the stencils: on the 500² hue grid the fine operator has 17 blocks per row, the
//! coarse levels 80 and 116 with cubic, 25 with linear interpolation. Setup and cycles cost
//! 2–3× as much, and on the real problems the iteration counts of the cubic V-cycle grew with
//! the grid (below), so the default is linear interpolation with a large coarsest level.
//!
//! **Coarse operators.** Galerkin, A_c = Pᵀ A P (two sparse products): the data term (large C
//! at scattered nodes), natural boundary conditions, the regulariser and shifts, and the
//! Appendix-D metric of hue problems (Ω varying by 1e5 across edges) are carried to the coarse
//! levels without rediscretising anything, and A_c is positive definite whenever A is (P has
//! full column rank: B_fᵀ B_c = I at coincident nodes).
//!
//! **Smoother.** Symmetric block Gauss–Seidel (forward sweeps before the coarse correction,
//! backward sweeps after, m × m node blocks solved exactly), so that a cycle is a symmetric
//! positive definite preconditioner for conjugate gradients. The sweeps are sequential (one
//! thread); the products with A, P and Pᵀ run on rayon's threads.
//!
//! **Measured convergence.** As a stationary iteration on the model bi-Laplacian with 20
//! anchors and a 1e-10 ridge (`multigrid_convergence` below, V(2,2), down to 300 unknowns), the
//! energy-norm convergence factor per cycle is 0.32 (65²) / 0.35 (129²) with cubic and
//! 0.56 / 0.59 with linear interpolation. On the solver's problems the cubic V-cycle's CG counts
//! grew with the grid while the linear two-grid counts stayed flat on S¹; a hierarchy kept
//! across Newton steps helps on S¹ only (its transfers hold the frames of an earlier iterate).
//! The measurements per problem, and why multigrid is not the default path, are in
//! docs/decisions/0008-multigrid-not-chosen-by-auto.md.

use super::block_sparse::{gemv_acc, BlockCsr};
use super::ordering::{nested_dissection_of_shape, Ordering};
use super::{BlockPattern, Cholesky, NodeOrder, SingleFactor};
use crate::domain::Grid;
use crate::error::Result;
use crate::solver::tuning::COARSEST_UNKNOWNS_BOX;
use crate::solver::{Interpolation, MultigridOptions};

/// Interpolation from the coarse nodes of one axis to all its fine nodes.
#[derive(Debug, Clone)]
struct AxisTransfer {
    /// Fine index of every coarse node.
    coarse_pos: Vec<usize>,
    /// For every fine index: (coarse index, weight).
    weights: Vec<Vec<(usize, f64)>>,
}

/// Lagrange weights at x of the nodes xs.
fn lagrange(xs: &[f64], x: f64) -> Vec<f64> {
    (0..xs.len())
        .map(|j| {
            (0..xs.len())
                .filter(|&k| k != j)
                .map(|k| (x - xs[k]) / (xs[j] - xs[k]))
                .product()
        })
        .collect()
}

impl AxisTransfer {
    /// The transfer of an axis of `n` nodes, or `None` if it is too short to coarsen.
    fn new(n: usize, periodic: bool, interpolation: Interpolation) -> Option<Self> {
        if (periodic && n < 8) || (!periodic && n < 5) {
            return None;
        }
        let mut coarse_pos: Vec<usize> = (0..n).step_by(2).collect();
        if !periodic && n % 2 == 0 {
            coarse_pos.push(n - 1);
        }
        let nc = coarse_pos.len();
        // an interval axis of 5 nodes has only 3 coarse nodes: quadratic there
        let width = match interpolation {
            Interpolation::Linear => 2,
            Interpolation::Cubic => 4,
        }
        .min(nc);
        let weights = (0..n)
            .map(|i| {
                if let Ok(c) = coarse_pos.binary_search(&i) {
                    return vec![(c, 1.0)];
                }
                // coarse neighbours k (left, at i − 1) and k + 1
                let k = i / 2;
                let (idx, xs): (Vec<usize>, Vec<f64>) = if periodic {
                    let lo = k as isize + 1 - width as isize / 2;
                    (lo..lo + width as isize)
                        .map(|q| {
                            let wrap = q.rem_euclid(nc as isize) as usize;
                            let turns = q.div_euclid(nc as isize) as f64;
                            (wrap, coarse_pos[wrap] as f64 + turns * n as f64)
                        })
                        .unzip()
                } else {
                    let lo = (k + 1).saturating_sub(width / 2).min(nc - width);
                    (lo..lo + width).map(|q| (q, coarse_pos[q] as f64)).unzip()
                };
                idx.into_iter()
                    .zip(lagrange(&xs, i as f64))
                    .filter(|&(_, w)| w != 0.0)
                    .collect()
            })
            .collect();
        Some(AxisTransfer {
            coarse_pos,
            weights,
        })
    }

    /// The identity on an axis of n nodes (an axis that is not coarsened).
    fn identity(n: usize) -> Self {
        AxisTransfer {
            coarse_pos: (0..n).collect(),
            weights: (0..n).map(|i| vec![(i, 1.0)]).collect(),
        }
    }

    fn coarse_len(&self) -> usize {
        self.coarse_pos.len()
    }
}

/// One coarsening step: per-axis transfers from a level to the next coarser one.
#[derive(Debug, Clone)]
struct Coarsening {
    /// Node counts per axis of the finer level.
    fine_shape: Vec<usize>,
    axes: Vec<AxisTransfer>,
    /// For every node of the coarser level: the finest-grid node it coincides with.
    finest_node: Vec<usize>,
}

impl Coarsening {
    fn coarse_shape(&self) -> Vec<usize> {
        self.axes.iter().map(|a| a.coarse_len()).collect()
    }

    fn coarse_len(&self) -> usize {
        self.coarse_shape().iter().product()
    }

    /// Interpolation weights of fine node `f` (first axis fastest): (coarse node, weight).
    fn weights(&self, mut f: usize, out: &mut Vec<(usize, f64)>) {
        out.clear();
        out.push((0, 1.0));
        let mut stride = 1;
        for (a, axis) in self.axes.iter().enumerate() {
            let i = f % self.fine_shape[a];
            f /= self.fine_shape[a];
            let w = &axis.weights[i];
            let len = out.len();
            for t in 0..len {
                let (c, v) = out[t];
                for (k, &(ci, wi)) in w.iter().enumerate() {
                    let e = (c + ci * stride, v * wi);
                    if k == 0 {
                        out[t] = e;
                    } else {
                        out.push(e);
                    }
                }
            }
            stride *= axis.coarse_len();
        }
    }
}

/// The most unknowns of the coarsest level on a grid of `grid_dim` axes:
/// `options.coarsest_unknowns`, on boxes at most [`COARSEST_UNKNOWNS_BOX`].
pub(crate) fn coarsest_target(grid_dim: usize, options: &MultigridOptions) -> usize {
    if grid_dim >= 3 {
        options.coarsest_unknowns.min(COARSEST_UNKNOWNS_BOX)
    } else {
        options.coarsest_unknowns
    }
}

/// The grid part of the hierarchy (fixed per problem): how each level is coarsened.
#[derive(Debug, Clone)]
pub(crate) struct Shape {
    steps: Vec<Coarsening>,
    /// Elimination order of the coarsest level's nodes for its factorisation (`None`: AMD).
    coarsest_order: NodeOrder,
}

impl Shape {
    /// Coarsen `grid` until at most [`coarsest_target`] unknowns (m per node) remain, or no
    /// axis can be coarsened further. The coarsest level is factored in the elimination
    /// order `ordering` gives its grid: nested dissection on rectangles and boxes (its
    /// Galerkin operator with linear interpolation couples nodes at most two coarse steps
    /// apart, which the two-layer separators of [`super::ordering`] disconnect; at 1000²
    /// analysis + factorisation take half the time of AMD's); with cubic interpolation, whose
    /// operators reach four steps, and on periodic grids: AMD.
    pub(crate) fn new(
        grid: &Grid,
        m: usize,
        options: &MultigridOptions,
        ordering: Ordering,
    ) -> Self {
        let periodic: Vec<bool> = grid.axes().iter().map(|a| a.periodic).collect();
        let mut shape = grid.shape();
        let mut finest: Vec<usize> = (0..grid.len()).collect();
        let mut steps = Vec::new();
        let target = coarsest_target(grid.dim(), options);
        while shape.iter().product::<usize>() * m > target {
            let axes: Vec<Option<AxisTransfer>> = shape
                .iter()
                .zip(&periodic)
                .map(|(&n, &per)| AxisTransfer::new(n, per, options.interpolation))
                .collect();
            if axes.iter().all(|a| a.is_none()) {
                break;
            }
            let axes: Vec<AxisTransfer> = axes
                .into_iter()
                .zip(&shape)
                .map(|(a, &n)| a.unwrap_or_else(|| AxisTransfer::identity(n)))
                .collect();
            let step = Coarsening {
                fine_shape: shape.clone(),
                axes,
                finest_node: Vec::new(),
            };
            // coarse node (multi-index) → fine node of this level → finest node
            let coarse_shape = step.coarse_shape();
            let fine_strides = crate::domain::shape_strides(&shape);
            let finest_node: Vec<usize> = (0..step.coarse_len())
                .map(|mut c| {
                    let mut f = 0;
                    for (a, &nc) in coarse_shape.iter().enumerate() {
                        f += step.axes[a].coarse_pos[c % nc] * fine_strides[a];
                        c /= nc;
                    }
                    finest[f]
                })
                .collect();
            finest = finest_node.clone();
            shape = coarse_shape;
            steps.push(Coarsening {
                finest_node,
                ..step
            });
        }
        let coarsest_order = match (ordering, options.interpolation) {
            (Ordering::Amd, _) | (_, Interpolation::Cubic) => NodeOrder::Amd,
            _ if steps.is_empty() => NodeOrder::Amd,
            _ => nested_dissection_of_shape(&shape, &periodic)
                .map_or(NodeOrder::Amd, NodeOrder::Given),
        };
        Shape {
            steps,
            coarsest_order,
        }
    }

    /// Number of coarse levels (0: no coarsening possible or needed).
    pub(crate) fn coarse_levels(&self) -> usize {
        self.steps.len()
    }

    /// The symbolic analysis of the coarsest level's matrix pattern, in this shape's order.
    fn analyse_coarsest(&self, pattern: &BlockPattern) -> Result<Cholesky> {
        Cholesky::analyse(
            pattern,
            crate::solver::memory::available(),
            &self.coarsest_order,
        )
    }
}

/// One level of the numeric hierarchy.
struct Level {
    a: BlockCsr,
    /// Inverses of the diagonal blocks (m × m each), for Gauss–Seidel.
    dinv: Vec<f64>,
    /// Prolongation from the next coarser level, and its transpose (the restriction).
    p: BlockCsr,
    pt: BlockCsr,
}

/// The coarsest level's direct solver: analysed (ready for a numeric factorisation), or
/// factored and rounded to single precision for the cycles' solves. The coarse correction of a
/// preconditioner need not be exact: with |L̃ − L| ≤ 2⁻²⁴|L| it carries a relative error of
/// about κ(A_c)^½ 2⁻²⁴, 0.015 for the bi-Laplacian on the 501² coarsest grid of a 1000² hue
/// grid, which the conjugate gradients absorb (the ambient path's argument, see
/// [`SingleFactor`]), while its two triangular solves, bound by the traffic through L, take
/// half the time (docs/decisions/0010-single-precision-factors.md).
enum Coarsest {
    Analysed(Cholesky),
    Factored(SingleFactor),
}

/// The multigrid preconditioner for one Newton matrix.
pub(crate) struct Multigrid {
    options: MultigridOptions,
    levels: Vec<Level>,
    coarsest: Option<(BlockPattern, Coarsest)>,
}

impl std::fmt::Debug for Multigrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Multigrid")
            .field("levels", &self.levels.len())
            .finish()
    }
}

/// Inverse of the symmetric positive definite m × m block `a` (row-major) by Cholesky, or
/// `None` if it is not numerically positive definite.
fn spd_inverse(m: usize, a: &[f64], out: &mut [f64]) -> Option<()> {
    let mut l = vec![0.0; m * m];
    for j in 0..m {
        let d = a[j * m + j] - (0..j).map(|k| l[j * m + k] * l[j * m + k]).sum::<f64>();
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        l[j * m + j] = d;
        for i in j + 1..m {
            l[i * m + j] =
                (a[i * m + j] - (0..j).map(|k| l[i * m + k] * l[j * m + k]).sum::<f64>()) / d;
        }
    }
    // columns of L⁻¹, then A⁻¹ = L⁻ᵀ L⁻¹
    let mut li = vec![0.0; m * m];
    for c in 0..m {
        for i in c..m {
            let s: f64 = (c..i).map(|k| l[i * m + k] * li[k * m + c]).sum();
            li[i * m + c] = (if i == c { 1.0 } else { 0.0 } - s) / l[i * m + i];
        }
    }
    for i in 0..m {
        for j in 0..m {
            out[i * m + j] = (i.max(j)..m).map(|k| li[k * m + i] * li[k * m + j]).sum();
        }
    }
    Some(())
}

impl Multigrid {
    /// An empty preconditioner; [`Multigrid::setup`] builds it for a matrix.
    pub(crate) fn new(options: MultigridOptions) -> Self {
        Multigrid {
            options,
            levels: Vec::new(),
            coarsest: None,
        }
    }

    /// The fine operator of the last setup.
    pub(crate) fn fine(&self) -> &BlockCsr {
        &self.levels[0].a
    }

    /// Whether a hierarchy has been built (by [`Multigrid::setup`]).
    pub(crate) fn is_set_up(&self) -> bool {
        self.levels.len() >= 2
    }

    /// Replace the finest level's operator by `a` (same pattern, e.g. the next Newton
    /// matrix) and recompute its smoother, keeping the transfers and coarse levels: the cycle
    /// stays a symmetric positive definite preconditioner (Gauss–Seidel on `a`, an SPD
    /// coarse correction), only a less exact one. `Err(a)` if a diagonal block of `a` is not
    /// positive definite or there is no hierarchy (nothing is changed then).
    pub(crate) fn update_fine(&mut self, a: BlockCsr) -> std::result::Result<(), BlockCsr> {
        if !self.is_set_up() || a.rows != self.levels[0].a.rows {
            return Err(a);
        }
        let Some(dinv) = block_inverses(&a) else {
            return Err(a);
        };
        self.levels[0].a = a;
        self.levels[0].dinv = dinv;
        Ok(())
    }

    /// Unknowns of the coarsest level of the last setup.
    pub(crate) fn coarsest_unknowns(&self) -> usize {
        self.levels.last().map_or(0, |l| l.a.rows * l.a.m)
    }

    /// Build the hierarchy for the fine matrix `a` (m × m blocks over the finest grid's
    /// nodes), with tangent bases `basis(k)` (p × m row-major) at finest node k. `Ok(false)`
    /// if a level is not positive definite (the caller falls back to another model).
    pub(crate) fn setup<'b>(
        &mut self,
        shape: &Shape,
        a: BlockCsr,
        p: usize,
        basis: impl Fn(usize) -> &'b [f64] + Sync,
    ) -> Result<bool> {
        let (operators, coarsest) = galerkin(shape, a, p, &basis);
        let mut levels: Vec<Level> = Vec::with_capacity(operators.len() + 1);
        for (a, p, pt) in operators {
            let Some(dinv) = block_inverses(&a) else {
                return Ok(false);
            };
            levels.push(Level { a, dinv, p, pt });
        }
        // the coarsest level: exact solve by sparse Cholesky (`Shape::new` chooses the order),
        // analysis reused while the pattern stays the same (it does across Newton steps: P's
        // pattern is fixed; and after `Multigrid::analyse`)
        let (pattern, values) = coarsest.to_lower()?;
        let (pattern, mut chol) = match self.coarsest.take() {
            Some((old, solver)) if old.same_blocks(&pattern) => match solver {
                Coarsest::Analysed(chol) => (old, chol),
                Coarsest::Factored(single) => (old, single.into_cholesky()?),
            },
            _ => {
                let chol = shape.analyse_coarsest(&pattern)?;
                (pattern, chol)
            }
        };
        let ok = chol.factor(&pattern, &values);
        self.coarsest = Some((
            pattern,
            if ok {
                Coarsest::Factored(chol.into_single())
            } else {
                Coarsest::Analysed(chol)
            },
        ));
        levels.push(Level {
            dinv: Vec::new(),
            a: coarsest,
            p: BlockCsr::default(),
            pt: BlockCsr::default(),
        });
        // a failed coarsest factorisation leaves no usable hierarchy (see `is_set_up`)
        self.levels = if ok { levels } else { Vec::new() };
        Ok(ok)
    }

    /// The symbolic analysis of the coarsest level for fine matrices with the block pattern
    /// `pattern` (p ambient dimensions), ahead of the first [`Multigrid::setup`], which then
    /// only factors: the coarse patterns depend on the fine pattern and `shape` alone, not on
    /// values or bases, so this may run while the start iterate is still being computed
    /// (`Problem::fit` overlaps it with the coarse-to-fine start). It builds the Galerkin
    /// products once with zero values (the products keep every structural entry).
    pub(crate) fn analyse(
        &mut self,
        shape: &Shape,
        pattern: &BlockPattern,
        p: usize,
    ) -> Result<()> {
        if shape.steps.is_empty() {
            return Ok(());
        }
        let m = pattern.block();
        let a = BlockCsr::from_lower(pattern, &vec![0.0; pattern.nnz()]);
        let basis = vec![0.0; p * m];
        let (_, coarsest) = galerkin(shape, a, p, &|_| &basis[..]);
        let (pattern, _) = coarsest.to_lower()?;
        let chol = shape.analyse_coarsest(&pattern)?;
        self.coarsest = Some((pattern, Coarsest::Analysed(chol)));
        Ok(())
    }

    /// z ← M⁻¹ z: one cycle from zero for the residual z.
    pub(crate) fn precondition(&self, z: &mut [f64]) {
        let b = z.to_vec();
        self.cycle(0, &b, z);
    }

    /// x ≈ A_l⁻¹ b by one cycle from x = 0.
    fn cycle(&self, l: usize, b: &[f64], x: &mut [f64]) {
        if l + 1 == self.levels.len() {
            let mut rounded: Vec<f32> = b.iter().map(|&v| v as f32).collect();
            let Some((_, Coarsest::Factored(single))) = &self.coarsest else {
                unreachable!("a set-up hierarchy has a factored coarsest level");
            };
            single.solve_columns(&mut rounded, 1);
            x.iter_mut()
                .zip(&rounded)
                .for_each(|(x, &r)| *x = f64::from(r));
            return;
        }
        let level = &self.levels[l];
        let coarse = &self.levels[l + 1];
        let m = level.a.m;
        x.iter_mut().for_each(|v| *v = 0.0);
        for _ in 0..self.options.sweeps {
            gauss_seidel(&level.a, &level.dinv, b, x, true);
        }
        let nc = coarse.a.rows * m;
        // r = b − A x, restricted; then γ coarse corrections (γ = 1: V-cycle, 2: W-cycle)
        let mut r = vec![0.0; b.len()];
        level.a.matvec(x, &mut r);
        r.iter_mut().zip(b).for_each(|(ri, bi)| *ri = bi - *ri);
        let mut bc = vec![0.0; nc];
        level.pt.matvec(&r, &mut bc);
        let mut xc = vec![0.0; nc];
        let mut rc = bc.clone();
        let mut dc = vec![0.0; nc];
        for g in 0..self.options.cycle_index.max(1) {
            if g > 0 {
                coarse.a.matvec(&xc, &mut rc);
                rc.iter_mut().zip(&bc).for_each(|(ri, bi)| *ri = bi - *ri);
            }
            self.cycle(l + 1, &rc, &mut dc);
            xc.iter_mut().zip(&dc).for_each(|(a, d)| *a += d);
        }
        level.p.matvec(&xc, &mut r);
        x.iter_mut().zip(&r).for_each(|(xi, ci)| *xi += ci);
        for _ in 0..self.options.sweeps {
            gauss_seidel(&level.a, &level.dinv, b, x, false);
        }
    }
}

/// Inverses of the diagonal blocks of `a`, or `None` if one is not positive definite.
fn block_inverses(a: &BlockCsr) -> Option<Vec<f64>> {
    let (m, mm) = (a.m, a.m * a.m);
    let mut out = vec![0.0; a.rows * mm];
    for r in 0..a.rows {
        let k = (a.row_ptr[r]..a.row_ptr[r + 1]).find(|&k| a.col_idx[k] as usize == r)?;
        spd_inverse(m, a.block(k), &mut out[r * mm..(r + 1) * mm])?;
    }
    Some(out)
}

/// One block Gauss–Seidel sweep for A x = b, in natural node order or backwards.
fn gauss_seidel(a: &BlockCsr, dinv: &[f64], b: &[f64], x: &mut [f64], forward: bool) {
    match a.m {
        1 => gauss_seidel_m::<1>(a, dinv, b, x, forward),
        2 => gauss_seidel_m::<2>(a, dinv, b, x, forward),
        3 => gauss_seidel_m::<3>(a, dinv, b, x, forward),
        _ => gauss_seidel_any(a, dinv, b, x, forward),
    }
}

/// [`gauss_seidel`] for blocks of a size known at compile time (the sweeps are most of a
/// cycle's time; fixed-size blocks let the compiler unroll and drop bounds checks).
fn gauss_seidel_m<const M: usize>(
    a: &BlockCsr,
    dinv: &[f64],
    b: &[f64],
    x: &mut [f64],
    forward: bool,
) {
    let step = |r: usize, x: &mut [f64]| {
        let mut s = [0.0; M];
        s.copy_from_slice(&b[r * M..(r + 1) * M]);
        let (lo, hi) = (a.row_ptr[r], a.row_ptr[r + 1]);
        for (&c, blk) in a.col_idx[lo..hi]
            .iter()
            .zip(a.vals[lo * M * M..hi * M * M].chunks_exact(M * M))
        {
            let c = c as usize;
            if c != r {
                let xc = &x[c * M..(c + 1) * M];
                for i in 0..M {
                    for k in 0..M {
                        s[i] -= blk[i * M + k] * xc[k];
                    }
                }
            }
        }
        let d = &dinv[r * M * M..(r + 1) * M * M];
        for i in 0..M {
            x[r * M + i] = (0..M).map(|k| d[i * M + k] * s[k]).sum();
        }
    };
    if forward {
        (0..a.rows).for_each(|r| step(r, x));
    } else {
        (0..a.rows).rev().for_each(|r| step(r, x));
    }
}

/// [`gauss_seidel`] for any block size.
fn gauss_seidel_any(a: &BlockCsr, dinv: &[f64], b: &[f64], x: &mut [f64], forward: bool) {
    let (m, mm) = (a.m, a.m * a.m);
    let mut s = vec![0.0; m];
    let mut t = vec![0.0; m];
    let mut step = |r: usize| {
        s.copy_from_slice(&b[r * m..(r + 1) * m]);
        t.iter_mut().for_each(|v| *v = 0.0);
        for k in a.row_ptr[r]..a.row_ptr[r + 1] {
            let c = a.col_idx[k] as usize;
            if c != r {
                gemv_acc(m, a.block(k), &x[c * m..(c + 1) * m], &mut t);
            }
        }
        s.iter_mut().zip(&t).for_each(|(si, ti)| *si -= ti);
        let xr = &mut x[r * m..(r + 1) * m];
        xr.iter_mut().for_each(|v| *v = 0.0);
        gemv_acc(m, &dinv[r * mm..(r + 1) * mm], &s, xr);
    };
    if forward {
        (0..a.rows).for_each(&mut step);
    } else {
        (0..a.rows).rev().for_each(&mut step);
    }
}

/// The Galerkin hierarchy of the fine matrix `a`: per coarsening step of `shape` the level's
/// operator, prolongation P and restriction Pᵀ, and the coarsest operator, A_c = Pᵀ A P.
fn galerkin<'b>(
    shape: &Shape,
    a: BlockCsr,
    p: usize,
    basis: &(impl Fn(usize) -> &'b [f64] + Sync),
) -> (Vec<(BlockCsr, BlockCsr, BlockCsr)>, BlockCsr) {
    let m = a.m;
    let mut levels = Vec::with_capacity(shape.steps.len());
    let mut current = a;
    let mut finer_finest: Option<&[usize]> = None;
    for step in &shape.steps {
        let pr = prolongation(step, finer_finest, m, p, basis);
        let pt = pr.transpose();
        let coarse = pt.multiply(&current.multiply(&pr));
        levels.push((current, pr, pt));
        current = coarse;
        finer_finest = Some(&step.finest_node);
    }
    (levels, current)
}

/// The block prolongation of one coarsening step: P_fc = w_fc B_fᵀ B_c, with the bases of the
/// finest-grid nodes the level's nodes coincide with (`finer_finest`: `None` on the finest
/// level, where node k is finest node k).
fn prolongation<'b>(
    step: &Coarsening,
    finer_finest: Option<&[usize]>,
    m: usize,
    p: usize,
    basis: &(impl Fn(usize) -> &'b [f64] + Sync),
) -> BlockCsr {
    let mm = m * m;
    let rows: usize = step.fine_shape.iter().product();
    let mut row_ptr = Vec::with_capacity(rows + 1);
    row_ptr.push(0);
    let mut col_idx = Vec::new();
    let mut vals = Vec::new();
    let mut w = Vec::new();
    for f in 0..rows {
        step.weights(f, &mut w);
        w.sort_unstable_by_key(|e| e.0);
        let bf = basis(finer_finest.map_or(f, |v| v[f]));
        for &(c, wc) in &w {
            let bc = basis(step.finest_node[c]);
            col_idx.push(c as u32);
            let start = vals.len();
            vals.resize(start + mm, 0.0);
            for i in 0..m {
                for j in 0..m {
                    vals[start + i * m + j] =
                        wc * (0..p).map(|k| bf[k * m + i] * bc[k * m + j]).sum::<f64>();
                }
            }
        }
        row_ptr.push(col_idx.len());
    }
    BlockCsr {
        rows,
        cols: step.coarse_len(),
        m,
        row_ptr,
        col_idx,
        vals,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_interpolation_reproduces_cubics_and_handles_every_axis_kind() {
        // Lagrange cubic weights reproduce x³ exactly (order 4) on interval axes of odd and
        // even length and on periodic axes (where the wrap-around is a shift by n)
        for (n, periodic) in [(9, false), (10, false), (16, true), (17, true), (5, false)] {
            let t = AxisTransfer::new(n, periodic, Interpolation::Cubic).unwrap();
            for (i, w) in t.weights.iter().enumerate() {
                let sum: f64 = w.iter().map(|e| e.1).sum();
                assert!((sum - 1.0).abs() < 1e-14, "n={n} i={i}");
                if !periodic {
                    // cubics where there are four coarse nodes, quadratics otherwise (n = 5)
                    let f = |x: f64| {
                        if t.coarse_len() >= 4 {
                            x * x * x - 2.0 * x
                        } else {
                            x * x - 2.0 * x
                        }
                    };
                    let v: f64 = w
                        .iter()
                        .map(|&(c, wc)| wc * f(t.coarse_pos[c] as f64))
                        .sum();
                    assert!((v - f(i as f64)).abs() < 1e-9, "n={n} i={i}: {v}");
                }
            }
        }
        // periodic: a trigonometric polynomial of low frequency is reproduced to O(h⁴)
        let n = 64;
        let t = AxisTransfer::new(n, true, Interpolation::Cubic).unwrap();
        let f = |x: f64| (2.0 * std::f64::consts::PI * x / n as f64).sin();
        for (i, w) in t.weights.iter().enumerate() {
            let v: f64 = w
                .iter()
                .map(|&(c, wc)| wc * f(t.coarse_pos[c] as f64))
                .sum();
            assert!((v - f(i as f64)).abs() < 1e-4, "i={i}");
        }
        assert!(AxisTransfer::new(4, false, Interpolation::Cubic).is_none());
        assert!(AxisTransfer::new(7, true, Interpolation::Cubic).is_none());
    }

    /// The scalar model problem: the discrete bi-Laplacian Σ |D_xx u|² + 2|D_xy u|² + |D_yy u|²
    /// on an n × n grid (natural boundary: only the second differences that fit), plus a
    /// data-like anchor C at a few scattered nodes and a 1e-10 ridge (the shape of the hue
    /// systems, where only the data fix the affine null space).
    fn model(n: usize) -> (BlockPattern, Vec<f64>) {
        let id = |i: usize, j: usize| i + n * j;
        let mut terms: Vec<(Vec<usize>, Vec<f64>)> = Vec::new();
        for j in 0..n {
            for i in 0..n {
                if i + 2 < n {
                    terms.push((
                        vec![id(i, j), id(i + 1, j), id(i + 2, j)],
                        vec![1.0, -2.0, 1.0],
                    ));
                }
                if j + 2 < n {
                    terms.push((
                        vec![id(i, j), id(i, j + 1), id(i, j + 2)],
                        vec![1.0, -2.0, 1.0],
                    ));
                }
                if i + 1 < n && j + 1 < n {
                    let s = std::f64::consts::SQRT_2;
                    terms.push((
                        vec![id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1)],
                        vec![s, -s, -s, s],
                    ));
                }
            }
        }
        let pattern = BlockPattern::new(n * n, 1, terms.iter().map(|t| t.0.clone())).unwrap();
        let mut values = vec![0.0; pattern.nnz()];
        for (idx, c) in &terms {
            for a in 0..idx.len() {
                for b in 0..idx.len() {
                    if idx[a] >= idx[b] && (idx[a] > idx[b] || a == b) {
                        pattern.add_block(&mut values, idx[a], idx[b], &[c[a] * c[b]]);
                    }
                }
            }
        }
        let mut diag = vec![1e-10; n * n];
        for k in 0..20 {
            let (i, j) = ((k * 37 + 5) % n, (k * 53 + 11) % n);
            diag[id(i, j)] += 1.0;
        }
        pattern.add_diagonal(&mut values, &diag);
        (pattern, values)
    }

    /// Asymptotic convergence factor of the cycle as a stationary iteration,
    /// e ← (I − M⁻¹A) e, measured in the energy norm over `iters` cycles after a few
    /// warm-up cycles.
    fn convergence_factor(n: usize, options: MultigridOptions) -> f64 {
        let (pattern, values) = model(n);
        let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap();
        let shape = Shape::new(&grid, 1, &options, Ordering::Auto);
        assert!(shape.coarse_levels() >= 2, "n={n}");
        let a = BlockCsr::from_lower(&pattern, &values);
        let one = [1.0];
        let mut mg = Multigrid::new(options);
        assert!(mg.setup(&shape, a, 1, |_| &one[..]).unwrap());
        let a = mg.fine().clone();
        let nn = n * n;
        let mut e: Vec<f64> = (0..nn)
            .map(|k| ((k * 7919) % 1013) as f64 - 506.0)
            .collect();
        let mut ae = vec![0.0; nn];
        let energy = |e: &[f64], ae: &mut Vec<f64>| {
            a.matvec(e, ae);
            e.iter()
                .zip(ae.iter())
                .map(|(x, y)| x * y)
                .sum::<f64>()
                .sqrt()
        };
        let (warm, iters) = (3, 8);
        let mut start = 0.0;
        for it in 0..warm + iters {
            if it == warm {
                start = energy(&e, &mut ae);
            }
            a.matvec(&e, &mut ae);
            mg.precondition(&mut ae);
            e.iter_mut().zip(&ae).for_each(|(x, d)| *x -= d);
        }
        (energy(&e, &mut ae) / start).powf(1.0 / iters as f64)
    }

    #[test]
    fn coarsest_level_analysed_ahead_gives_the_same_cycle() {
        // `Multigrid::analyse` (zero values, no bases) must find the coarsest pattern that
        // `setup` builds from the real matrix, so that setup reuses it (an analysis of another
        // pattern would be replaced, and a wrong one would fail or differ): the cycles of the
        // two hierarchies agree to the last bit. Nested dissection orders the coarsest level
        // for linear interpolation on a rectangle, AMD for cubic or when asked.
        let n = 65;
        let (pattern, values) = model(n);
        let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap();
        let options = MultigridOptions {
            coarsest_unknowns: 300,
            ..MultigridOptions::default()
        };
        let shape = Shape::new(&grid, 1, &options, Ordering::Auto);
        assert!(shape.coarse_levels() >= 2);
        assert!(shape.coarsest_order.given().is_some());
        let cubic = MultigridOptions {
            interpolation: Interpolation::Cubic,
            ..options
        };
        assert!(Shape::new(&grid, 1, &cubic, Ordering::Auto)
            .coarsest_order
            .given()
            .is_none());
        assert!(Shape::new(&grid, 1, &options, Ordering::Amd)
            .coarsest_order
            .given()
            .is_none());
        let one = [1.0];
        let mut direct = Multigrid::new(options);
        assert!(direct
            .setup(&shape, BlockCsr::from_lower(&pattern, &values), 1, |_| &one
                [..])
            .unwrap());
        let mut ahead = Multigrid::new(options);
        ahead.analyse(&shape, &pattern, 1).unwrap();
        {
            let (analysed, built) = (&ahead.coarsest, &direct.coarsest);
            let (Some((analysed, Coarsest::Analysed(_))), Some((built, Coarsest::Factored(_)))) =
                (analysed, built)
            else {
                panic!("an analysed and a factored coarsest level");
            };
            assert!(analysed.same_blocks(built));
        }
        assert!(ahead
            .setup(&shape, BlockCsr::from_lower(&pattern, &values), 1, |_| &one
                [..])
            .unwrap());
        let r: Vec<f64> = (0..n * n).map(|k| ((k * 31) % 17) as f64 - 8.0).collect();
        let (mut x, mut y) = (r.clone(), r.clone());
        direct.precondition(&mut x);
        ahead.precondition(&mut y);
        assert_eq!(x, y);
        assert!(x.iter().zip(&r).any(|(a, b)| a != b));
    }

    #[test]
    fn multigrid_convergence() {
        // V(2,2) with cubic interpolation on the model bi-Laplacian: the convergence factor
        // must be well below 1/2 and must not grow with the grid (h-independence: 65² vs
        // 129², 3 and 4 coarse levels down to ≤ 300 unknowns). An exact two-level method would
        // show the smoothing factor of Gauss–Seidel for the bi-Laplacian (~0.6 per sweep pair
        // on high frequencies); the bound 0.5 could fail if the transfer were too weak.
        let options = MultigridOptions {
            coarsest_unknowns: 300,
            interpolation: Interpolation::Cubic,
            ..MultigridOptions::default()
        };
        let small = convergence_factor(65, options);
        let large = convergence_factor(129, options);
        eprintln!("cubic V(2,2): 65² {small:.3}, 129² {large:.3}");
        assert!(small < 0.5 && large < 0.5, "{small} {large}");
        assert!(large < small + 0.1, "h-dependence: {small} → {large}");
        let linear = MultigridOptions {
            interpolation: Interpolation::Linear,
            ..options
        };
        let (ls, ll) = (
            convergence_factor(65, linear),
            convergence_factor(129, linear),
        );
        eprintln!("linear V(2,2): 65² {ls:.3}, 129² {ll:.3}");
    }
}
