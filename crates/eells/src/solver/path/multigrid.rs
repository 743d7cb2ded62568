//! The multigrid path: conjugate gradients preconditioned by a geometric multigrid cycle built
//! for each Newton matrix (tangent bases of the current iterate in the prolongation).

use super::{Outcome, Request};
use crate::domain::Grid;
use crate::error::Result;
use crate::solver::geometry::Geometry;
use crate::solver::linalg::block_sparse::BlockCsr;
use crate::solver::linalg::multigrid::{Multigrid, Shape};
use crate::solver::linalg::{pcg_with, Seconds};
use crate::solver::system::System;
use crate::solver::tuning::{MULTIGRID_MAX_CG, MULTIGRID_MIN_FORCING};
use crate::solver::{MultigridOptions, Ordering, Timings};

/// The grid hierarchy and the preconditioner of the current system.
pub(crate) struct MultigridPath {
    shape: Shape,
    mg: Multigrid,
}

impl MultigridPath {
    /// The hierarchy of `grid` for m unknowns per node, or `None` where the grid cannot be
    /// coarsened (or is small enough to be solved directly).
    pub fn new(
        grid: &Grid,
        m: usize,
        options: MultigridOptions,
        ordering: Ordering,
    ) -> Option<Self> {
        let shape = Shape::new(grid, m, &options, ordering);
        (shape.coarse_levels() > 0).then(|| MultigridPath {
            shape,
            mg: Multigrid::new(options),
        })
    }

    /// The symbolic analysis of the coarsest level for `system`'s pattern, ahead of the first
    /// solve (it depends on the pattern only).
    pub fn analyse(&mut self, system: &System<'_>) -> Result<()> {
        self.mg
            .analyse(&self.shape, &system.pattern, system.manifold.ambient_dim())
    }

    /// Solve to the request's forcing term (at least [`MULTIGRID_MIN_FORCING`]). Where reuse is
    /// asked for on a one-dimensional tangent space (S¹) the previous hierarchy's transfers and
    /// coarse levels are kept and only the finest level is updated; if that does not reach the
    /// forcing term, the hierarchy is built afresh and the system solved again. (On S² kept
    /// transfers hold frames of an earlier iterate and needed many more CG iterations than a
    /// fresh hierarchy.) Not solved if the matrix is not positive definite (a level's diagonal
    /// block or coarsest factorisation, or a CG curvature pᵀAp ≤ 0).
    pub fn solve(
        &mut self,
        system: &System<'_>,
        geo: &Geometry,
        values: &[f64],
        rhs: &mut [f64],
        request: Request,
        timings: &mut Timings,
    ) -> Result<Outcome> {
        let (p, m) = system.dims();
        let reuse = request.reuse.is_some() && m == 1;
        let forcing = request.forcing.max(MULTIGRID_MIN_FORCING);
        let mg = &mut self.mg;
        let mut seconds = Seconds::default();
        let clock = std::time::Instant::now();
        let fine = BlockCsr::from_lower(&system.pattern, values);
        let (mut fine, kept_rhs) = if reuse && mg.is_set_up() {
            match mg.update_fine(fine) {
                Ok(()) => (None, Some(rhs.to_vec())),
                Err(fine) => (Some(fine), None),
            }
        } else {
            (Some(fine), None)
        };
        seconds.factor += clock.elapsed().as_secs_f64();
        let mut usable = false;
        for attempt in 0..2 {
            if let Some(a) = fine.take() {
                let clock = std::time::Instant::now();
                let ok = mg.setup(&self.shape, a, p, |k| geo.basis(k, p, m))?;
                seconds.factor += clock.elapsed().as_secs_f64();
                timings.factorisations += 1;
                if !ok {
                    break;
                }
            }
            let clock = std::time::Instant::now();
            let mgr = &*mg;
            let out = pcg_with(
                |x, y| mgr.fine().matvec(x, y),
                |z| mgr.precondition(z),
                rhs,
                forcing,
                MULTIGRID_MAX_CG,
            );
            seconds.solve += clock.elapsed().as_secs_f64();
            timings.cg_iterations += out.iterations;
            timings.cg_per_step.push(out.iterations);
            let finite = rhs.iter().all(|v| v.is_finite());
            if let (0, Some(b)) = (attempt, &kept_rhs) {
                if out.converged && finite {
                    usable = true;
                    break;
                }
                // the kept hierarchy is not good enough: build it for this matrix
                rhs.copy_from_slice(b);
                fine = Some(mgr.fine().clone());
                continue;
            }
            // not converged: a positive-curvature failure (pᵀAp ≤ 0) leaves a residual ≥ the
            // last one; the cap leaves a descent direction that the line search can use
            usable = finite && out.usable(MULTIGRID_MAX_CG);
            break;
        }
        timings.multigrid_setup += seconds.factor;
        timings.multigrid_levels = self.shape.coarse_levels();
        timings.multigrid_coarsest = mg.coarsest_unknowns();
        timings.inexact_steps += 1;
        Ok(Outcome {
            solved: usable,
            seconds,
        })
    }
}
