//! The step regulariser and the Levenberg–Marquardt damping added to a Newton system.

use crate::solver::geometry::Geometry;
use crate::solver::system::System;

/// Relative weights of what is added to a system's matrix (× its mean diagonal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Shifts {
    /// The step regulariser λ Σ_edges |u_a − u_b|².
    pub ridge: f64,
    /// The Levenberg–Marquardt damping μ I.
    pub damping: f64,
}

impl System<'_> {
    /// Add the step regulariser (λ|u_a − u_b|² over the grid's edges, λ = `ridge` × the mean
    /// diagonal) and the damping (× the mean diagonal) to `values`. The regulariser makes the
    /// system definite where the data leave directions free and selects the smoothest of equal
    /// steps; both act on the step only, not on the objective.
    pub(crate) fn regularise(&self, geo: &Geometry, values: &mut [f64], shifts: Shifts) {
        let (p, m) = self.dims();
        let diag = self.pattern.diagonal(values);
        let mean = diag.iter().map(|d| d.abs()).sum::<f64>() / diag.len().max(1) as f64;
        let lambda = shifts.ridge * mean.max(1e-300);
        let mut blk = vec![0.0; m * m];
        let eye: Vec<f64> = (0..m * m)
            .map(|k| if k % (m + 1) == 0 { lambda } else { 0.0 })
            .collect();
        for &(a, b) in self.edges {
            // λ|u_a − u_b|²: +λI on both diagonals, −λ B_aᵀB_b off the diagonal
            self.pattern.add_block(values, a, a, &eye);
            self.pattern.add_block(values, b, b, &eye);
            let (hi, lo) = if a > b { (a, b) } else { (b, a) };
            let (bh, bl) = (geo.basis(hi, p, m), geo.basis(lo, p, m));
            for r in 0..m {
                for c in 0..m {
                    blk[r * m + c] =
                        -lambda * (0..p).map(|i| bh[i * m + r] * bl[i * m + c]).sum::<f64>();
                }
            }
            self.pattern.add_block(values, hi, lo, &blk);
        }
        if shifts.damping > 0.0 {
            self.pattern
                .add_diagonal(values, &vec![shifts.damping * mean; diag.len()]);
        }
    }
}
