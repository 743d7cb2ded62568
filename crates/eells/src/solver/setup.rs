//! A Newton solver for one grid: its system, its linear path, and what it keeps between solves
//! (the energy's constant blocks, the factorisation), with the two ways a fit hands state from
//! the free solution's scalar solver to the Newton solver on N.

use super::assembly::{EnergyBlocks, Part, Parts};
use super::data::DataTerm;
use super::geometry::Geometry;
use super::linalg::multigrid::coarsest_target;
use super::memory::{self, SystemSize};
use super::newton::Retraction;
use super::observer::SystemObserver;
use super::path::{intended_path, SystemPath};
use super::system::System;
use super::{LinearPath, LinearSolver, MultigridOptions, Ordering, ProgressFn, Stage, StepModel};
use crate::domain::Grid;
use crate::energy::Terms;
use crate::error::Result;
use crate::manifold::Manifold;

/// What a solver is built from, beside the grid.
pub(crate) struct SystemInputs<'a> {
    /// The manifold N.
    pub manifold: &'a dyn Manifold,
    /// The energy's terms.
    pub terms: &'a Terms,
    /// The grid's edges (the step regulariser's graph).
    pub edges: &'a [(usize, usize)],
    /// The data term.
    pub data: &'a DataTerm,
}

/// How a solver solves and moves: the fit plan's choices for one grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SolverSetup {
    /// The user's linear-solver option.
    pub linear_solver: LinearSolver,
    /// The fill-reducing ordering.
    pub ordering: Ordering,
    /// The retraction of the steps.
    pub retraction: Retraction,
}

/// The peak-memory estimate of a solve on `grid` into `manifold` with `linear_solver`.
pub(crate) fn estimate_memory(
    grid: &Grid,
    manifold: &dyn Manifold,
    linear_solver: LinearSolver,
) -> u64 {
    let nodes = grid.axes().iter().map(|a| a.points as f64).product::<f64>();
    estimate_memory_of(nodes, grid.dim(), manifold, linear_solver)
}

/// [`estimate_memory`] of a grid of `nodes` nodes in `grid_dim` dimensions.
pub(crate) fn estimate_memory_of(
    nodes: f64,
    grid_dim: usize,
    manifold: &dyn Manifold,
    linear_solver: LinearSolver,
) -> u64 {
    let count = if nodes < usize::MAX as f64 {
        nodes as usize
    } else {
        usize::MAX
    };
    let m = manifold.dim();
    let path = intended_path(linear_solver, manifold, grid_dim, count);
    let factor_block = match path {
        LinearPath::Ambient => 1,
        _ => m,
    };
    // the multigrid path factors its coarsest level only, of at most the target's unknowns
    // (more only where axes too short to coarsen remain, which the factorisation's own exact
    // check still refuses in time)
    let factored_nodes = match path {
        LinearPath::Multigrid => {
            let o = multigrid_options(linear_solver);
            nodes.min(coarsest_target(grid_dim, &o) as f64 / m.max(1) as f64)
        }
        _ => nodes,
    };
    SystemSize {
        nodes,
        grid_dim,
        tangent_dim: m,
        ambient_dim: manifold.ambient_dim(),
        factor_block,
        factored_nodes,
        hierarchy: path == LinearPath::Multigrid && factored_nodes < nodes,
    }
    .estimate()
}

/// The multigrid settings of `linear_solver`: its own, or the defaults where
/// [`LinearSolver::Auto`] chose the path.
fn multigrid_options(linear_solver: LinearSolver) -> MultigridOptions {
    match linear_solver {
        LinearSolver::Multigrid(o) => o,
        _ => MultigridOptions::default(),
    }
}

/// Everything fixed for one grid's Newton iterations.
pub(crate) struct Solver<'a> {
    pub(super) system: System<'a>,
    pub(super) path: SystemPath,
    pub(super) energy_blocks: EnergyBlocks,
    pub(super) retraction: Retraction,
    pub(super) progress: Option<(ProgressFn, Stage)>,
    /// Called with the first system, then dropped.
    pub(super) observer: Option<SystemObserver>,
    /// Pattern, ordering and analysis seconds (and what `prepare` did ahead).
    pub(super) setup_seconds: f64,
}

impl<'a> Solver<'a> {
    /// The solver of `inputs` on `grid`; refuses, before allocating, a problem whose estimated
    /// memory exceeds what is available.
    pub fn new(grid: &Grid, inputs: SystemInputs<'a>, setup: SolverSetup) -> Result<Self> {
        let SystemInputs {
            manifold,
            terms,
            edges,
            data,
        } = inputs;
        let estimate = estimate_memory(grid, manifold, setup.linear_solver);
        memory::ensure_fits(estimate, memory::available())?;
        let clock = std::time::Instant::now();
        let system = System::new(grid.len(), manifold, terms, edges, data)?;
        let order = setup.ordering.node_order(grid);
        let intended = intended_path(setup.linear_solver, manifold, grid.dim(), grid.len());
        let multigrid = multigrid_options(setup.linear_solver);
        let mut path = SystemPath::new(intended, grid, &system, multigrid, order, setup.ordering);
        if let Some(direct) = path.direct_mut() {
            direct.analyse(&system)?;
        }
        Ok(Solver {
            system,
            path,
            energy_blocks: EnergyBlocks::default(),
            retraction: setup.retraction,
            progress: None,
            observer: None,
            setup_seconds: clock.elapsed().as_secs_f64(),
        })
    }

    /// This solver's pattern, analysis, factorisation and (where constant on both) energy
    /// blocks, for the same terms on another N with the same tangent dimension and the same
    /// data cells: the Newton solver on S¹ taking over the scalar solver of the free solution.
    ///
    /// With one tangent dimension the two systems have the same pattern, and with log-map
    /// differences the same matrix wherever the data sit on grid nodes (the energy blocks are
    /// 2w c_α c_β in both, an on-node datum's block is 2C in both). The first Newton system is
    /// then solved by CG preconditioned with the free solution's factorisation, and a megapixel
    /// fit needs one analysis and one numeric factorisation in all. `None` (nothing kept) if the
    /// dimensions or the data cells differ.
    pub fn adopt(
        self,
        manifold: &'a dyn Manifold,
        data: &'a DataTerm,
        retraction: Retraction,
    ) -> Option<Solver<'a>> {
        if manifold.dim() != self.system.manifold.dim() || !data.same_cells(self.system.data) {
            return None;
        }
        let was_constant = self.system.constant_energy;
        let System {
            terms,
            edges,
            pattern,
            ..
        } = self.system;
        let system = System::with_pattern(manifold, terms, edges, data, pattern);
        // the energy blocks carry over where they are constant on both: 2w c_α c_β I
        let energy_blocks = if system.constant_energy && was_constant {
            self.energy_blocks
        } else {
            EnergyBlocks::default()
        };
        let path = match self.path {
            SystemPath::Direct(direct) => SystemPath::Direct(direct.adopted()),
            other => other,
        };
        Some(Solver {
            system,
            path,
            energy_blocks,
            retraction,
            ..self
        })
    }

    /// Precondition this solver's systems with the ambient operator of `scalar`'s factorisation
    /// (the free solution's solver: same terms, same data cells, N = R). Nothing changes unless
    /// this solver is on the ambient path and `scalar` holds a valid factorisation; its
    /// factorisation is then counted in this solver's report, like an adopted one.
    pub fn precondition_with(&mut self, scalar: Solver<'a>) {
        let SystemPath::Ambient(ambient) = &mut self.path else {
            return;
        };
        let flat_scalar = scalar.system.manifold.is_affine() && scalar.system.manifold.dim() == 1;
        if let (true, SystemPath::Direct(direct)) = (flat_scalar, scalar.path) {
            if let Some((chol, seconds)) = direct.into_factor() {
                ambient.adopt_factor(chol, seconds);
            }
        }
    }

    /// Everything of the first Newton system that does not depend on the iterate, ahead of
    /// [`Solver::minimise`] (which otherwise does it itself), so that it may run on another
    /// thread while the start is computed: the ambient path's scalar factor, or the multigrid
    /// path's analysis of its coarsest level (counted in this solver's setup seconds).
    pub fn prepare(&mut self, ridge: f64) -> Result<()> {
        self.ensure_ambient_factor(ridge)?;
        if let SystemPath::Multigrid(mg) = &mut self.path {
            let clock = std::time::Instant::now();
            mg.analyse(&self.system)?;
            self.setup_seconds += clock.elapsed().as_secs_f64();
        }
        Ok(())
    }

    /// On the ambient path without its scalar factor yet: factor A₀ (it does not depend on the
    /// iterate); where A₀ is not positive definite, leave the ambient path for the direct one.
    pub(super) fn ensure_ambient_factor(&mut self, ridge: f64) -> Result<()> {
        let SystemPath::Ambient(ambient) = &mut self.path else {
            return Ok(());
        };
        if !ambient.ensure_factor(&self.system, ridge)? {
            let placeholder =
                SystemPath::Direct(super::path::Direct::new(super::linalg::NodeOrder::Amd));
            if let SystemPath::Ambient(ambient) = std::mem::replace(&mut self.path, placeholder) {
                self.path = SystemPath::Direct(super::path::Direct::new(ambient.into_order()));
            }
        }
        Ok(())
    }

    /// Report every iteration to `callback` as `stage`.
    pub fn set_progress(&mut self, callback: Option<ProgressFn>, stage: Stage) {
        self.progress = callback.map(|c| (c, stage));
    }

    /// Call `observer` with this solver's first system.
    pub fn set_observer(&mut self, observer: Option<SystemObserver>) {
        self.observer = observer;
    }

    /// Use another data term with the same cells (same pattern), e.g. another component of a
    /// Euclidean problem. On affine N with the same weights and C, the next first system is the
    /// one factored already and is solved without factoring it again.
    pub fn set_data(&mut self, data: &'a DataTerm) {
        debug_assert!(data.same_cells(self.system.data));
        let old = self.system.data;
        let same_matrix = self.system.manifold.is_affine()
            && data.c == old.c
            && data.w == old.w
            && data.weights == old.weights;
        if let Some(direct) = self.path.direct_mut() {
            direct.set_data(same_matrix);
        }
        self.system.data = data;
    }

    /// Solve with the factorisation of the last system, in place, on the direct path; false
    /// where there is none (another path, or nothing factored yet).
    pub fn solve_held(&mut self, rhs: &mut [f64]) -> bool {
        self.path.direct_mut().is_some_and(|d| d.solve_held(rhs))
    }

    /// Whether the linear systems are solved by a Krylov method (inexact steps).
    pub fn is_krylov(&self) -> bool {
        self.path.is_krylov()
    }

    /// (energy, misfit) at grid values `psi`.
    pub fn evaluate(&self, psi: &[f64]) -> (f64, f64) {
        (
            self.system.energy(psi),
            self.system.data.misfit(self.system.manifold, psi),
        )
    }

    /// Max-norm of the exact tangent gradient at `psi`.
    pub fn gradient_norm(&self, psi: &[f64]) -> f64 {
        self.gradient(psi).iter().fold(0.0, |a, g| a.max(g.abs()))
    }

    /// The exact tangent gradient (in the manifold's tangent bases) at `psi`.
    pub fn gradient(&self, psi: &[f64]) -> Vec<f64> {
        let system = &self.system;
        let (nodes, m) = (system.nodes(), system.manifold.dim());
        let geo = Geometry::compute(system.manifold, psi, nodes, false);
        let mut grad = vec![0.0; nodes * m];
        let out = super::assembly::Output {
            values: &mut [],
            grad: &mut grad,
        };
        let parts = Parts {
            energy: Part::Gradient,
            data: Part::Gradient,
        };
        system.assemble(psi, &geo, StepModel::GaussNewton, out, parts);
        system.constrain_boundary(&geo, &mut grad, None);
        grad
    }
}
