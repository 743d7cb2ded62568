//! Bound constraints at ∂N (projected Newton; see [`crate::manifold::Boundary`]).

use crate::solver::geometry::Geometry;
use crate::solver::system::System;
use crate::solver::tuning::BOUNDARY_STIFFNESS;

impl System<'_> {
    /// For every node on ∂N whose descent direction points outwards, ⟨g_j, a_j⟩ < 0 with a_j its
    /// outward conormal in tangent coordinates, remove the outward part of the gradient (it is
    /// the constraint's multiplier, not a residual) and, with `values`, add a stiff spring
    /// K a_j a_jᵀ (K = 1e6 × the mean diagonal) to the node's block, which keeps the step's
    /// outward part at 1e-6 of the rest: the node slides along ∂N. Nodes whose descent points
    /// inwards stay free, so the active set follows the iterate.
    pub(crate) fn constrain_boundary(
        &self,
        geo: &Geometry,
        grad: &mut [f64],
        values: Option<&mut [f64]>,
    ) {
        if geo.boundary.is_empty() {
            return;
        }
        let m = self.manifold.dim();
        let mut active = Vec::new();
        for (j, a) in &geo.boundary {
            let g = &mut grad[j * m..(j + 1) * m];
            let ga: f64 = g.iter().zip(a).map(|(g, a)| g * a).sum();
            if ga < 0.0 {
                g.iter_mut().zip(a).for_each(|(g, a)| *g -= ga * a);
                active.push((*j, a));
            }
        }
        let Some(values) = values else {
            return;
        };
        let diag = self.pattern.diagonal(values);
        let mean = diag.iter().map(|d| d.abs()).sum::<f64>() / diag.len().max(1) as f64;
        let k = BOUNDARY_STIFFNESS * mean.max(1e-300);
        let mut blk = vec![0.0; m * m];
        for (j, a) in active {
            for r in 0..m {
                for c in 0..m {
                    blk[r * m + c] = k * a[r] * a[c];
                }
            }
            self.pattern.add_block(values, j, j, &blk);
        }
    }
}
