//! How the Newton systems are solved: one enum of the three linear paths with one solve
//! interface, and the pure rule that chooses between them.

mod ambient;
mod direct;
mod multigrid;

pub(crate) use ambient::Ambient;
pub(crate) use direct::Direct;
pub(crate) use multigrid::MultigridPath;

use super::geometry::Geometry;
use super::linalg::Seconds;
use super::system::System;
use super::tuning::{AMBIENT_MIN_NODES, COARSEST_UNKNOWNS_BOX, MULTIGRID_MIN_UNKNOWNS};
use super::{LinearPath, LinearSolver, MultigridOptions, Timings};
use crate::domain::Grid;
use crate::error::Result;
use crate::manifold::Manifold;

/// The path `linear_solver` asks for on a `grid_dim`-dimensional grid of `nodes` nodes into N
/// (before the checks that may fall back to the direct path: a grid multigrid cannot coarsen,
/// an ambient scalar matrix that is not positive definite). The ambient path needs tangent
/// dimension ≥ 2 and no boundary; `Auto` never takes it on 1-D grids, whose m-block systems
/// the direct path factors as a band at about the cost of the ambient path's scalar band
/// (decision 0032). On boxes [`LinearSolver::Auto`] takes the multigrid path beyond
/// [`COARSEST_UNKNOWNS_BOX`] unknowns: a 3-D factor grows as N^{4/3} log N values and N² flops
/// (32³ → S²: 7.8 against 18.6 CPU s, 409 against 1287 MiB; → SO(3): 13.9 against 57 CPU s;
/// docs/decisions/0033-volumes.md).
pub(crate) fn intended_path(
    linear_solver: LinearSolver,
    manifold: &dyn Manifold,
    grid_dim: usize,
    nodes: usize,
) -> LinearPath {
    let ambient_fits = manifold.dim() >= 2 && manifold.boundary().is_none();
    let unknowns = nodes.saturating_mul(manifold.dim());
    match linear_solver {
        LinearSolver::Auto if grid_dim >= 3 && unknowns > COARSEST_UNKNOWNS_BOX => {
            LinearPath::Multigrid
        }
        LinearSolver::Ambient if ambient_fits => LinearPath::Ambient,
        LinearSolver::Auto if ambient_fits && grid_dim >= 2 && nodes >= AMBIENT_MIN_NODES => {
            LinearPath::Ambient
        }
        LinearSolver::Multigrid(_) => LinearPath::Multigrid,
        LinearSolver::Auto
            if MULTIGRID_MIN_UNKNOWNS.is_some_and(|min| nodes * manifold.dim() >= min) =>
        {
            LinearPath::Multigrid
        }
        _ => LinearPath::Direct,
    }
}

/// What a solve is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Request {
    /// Solve first by CG preconditioned with the held factorisation, to this relative residual
    /// (after a full undamped step, where the matrix moved by O(step) only).
    pub reuse: Option<f64>,
    /// Whether that reuse is tried at any cost ([`super::FactorReuse::Always`]).
    pub reuse_always: bool,
    /// Relative residual of a Krylov path's solve.
    pub forcing: f64,
    /// Whether this is a grid's first, undamped system (its factorisation may serve the same
    /// system for other data, see [`Direct::set_data`]).
    pub first_undamped: bool,
    /// Whether a first system kept from other data may still be reused as it is.
    pub keep_first: bool,
}

/// The result of a solve: whether the step is usable, and the seconds spent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Outcome {
    /// The system was positive definite and the step is finite.
    pub solved: bool,
    /// Factorisation (or setup) and solve seconds.
    pub seconds: Seconds,
}

/// The state of one grid's linear path.
pub(crate) enum SystemPath {
    /// Sparse Cholesky factorisations.
    Direct(Direct),
    /// CG preconditioned with the scalar free-solution factor.
    Ambient(Ambient),
    /// CG preconditioned with a geometric multigrid cycle.
    Multigrid(MultigridPath),
}

impl SystemPath {
    /// The path for `system` on `grid`: `intended` (from [`intended_path`]), falling back to the
    /// direct path where the grid cannot be coarsened. `order` is the node order of
    /// the factorisations.
    pub fn new(
        intended: LinearPath,
        grid: &Grid,
        system: &System<'_>,
        multigrid: MultigridOptions,
        order: super::linalg::NodeOrder,
        ordering: super::Ordering,
    ) -> Self {
        match intended {
            LinearPath::Ambient => SystemPath::Ambient(Ambient::new(order)),
            LinearPath::Multigrid => {
                match MultigridPath::new(grid, system.manifold.dim(), multigrid, ordering) {
                    Some(mg) => SystemPath::Multigrid(mg),
                    None => SystemPath::Direct(Direct::new(order)),
                }
            }
            LinearPath::Direct => SystemPath::Direct(Direct::new(order)),
        }
    }

    /// Which path this is.
    pub fn kind(&self) -> LinearPath {
        match self {
            SystemPath::Direct(_) => LinearPath::Direct,
            SystemPath::Ambient(_) => LinearPath::Ambient,
            SystemPath::Multigrid(_) => LinearPath::Multigrid,
        }
    }

    /// Whether systems are solved by conjugate gradients to a forcing term (ambient, multigrid).
    pub fn is_krylov(&self) -> bool {
        !matches!(self, SystemPath::Direct(_))
    }

    /// The direct path's state, if this is it.
    pub fn direct_mut(&mut self) -> Option<&mut Direct> {
        match self {
            SystemPath::Direct(d) => Some(d),
            _ => None,
        }
    }

    /// Solve the (regularised) system `values` · x = `rhs` in place, as `request` asks.
    pub fn solve(
        &mut self,
        system: &System<'_>,
        geo: &Geometry,
        values: &[f64],
        rhs: &mut [f64],
        request: Request,
        timings: &mut Timings,
    ) -> Result<Outcome> {
        match self {
            SystemPath::Direct(d) => d.solve(system, values, rhs, request, timings),
            SystemPath::Ambient(a) => {
                Ok(a.solve(system, geo, values, rhs, request.forcing, timings))
            }
            SystemPath::Multigrid(mg) => mg.solve(system, geo, values, rhs, request, timings),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::{Sphere, SO3};

    /// Auto takes the multigrid path on boxes beyond the coarsest level's size only; rectangles
    /// keep the ambient/direct rule, and an explicit choice is kept on boxes.
    #[test]
    fn auto_takes_multigrid_on_boxes_only() {
        let (s2, so3) = (Sphere::new(2), SO3::new());
        let just_above = COARSEST_UNKNOWNS_BOX / 2 + 1;
        assert_eq!(
            intended_path(LinearSolver::Auto, &s2, 3, just_above),
            LinearPath::Multigrid
        );
        assert_eq!(
            intended_path(LinearSolver::Auto, &s2, 3, COARSEST_UNKNOWNS_BOX / 2),
            LinearPath::Direct
        );
        assert_eq!(
            intended_path(LinearSolver::Auto, &so3, 3, 64 * 64 * 64),
            LinearPath::Multigrid
        );
        assert_eq!(
            intended_path(LinearSolver::Auto, &s2, 2, just_above),
            LinearPath::Direct
        );
        assert_eq!(
            intended_path(LinearSolver::Auto, &s2, 2, AMBIENT_MIN_NODES),
            LinearPath::Ambient
        );
        assert_eq!(
            intended_path(LinearSolver::Direct, &s2, 3, 1 << 20),
            LinearPath::Direct
        );
    }
}
