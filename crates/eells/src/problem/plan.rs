//! The fit plan: how a fit starts, which solver takes over from which, and how steps move —
//! decided from the problem's shape alone, before anything is solved.
//!
//! The rules and the measurements behind their thresholds are in docs/decisions/ (coarse-to-fine
//! start, one factorisation on S¹, the ambient preconditioner, the gradual approach).

use crate::domain::Grid;
use crate::energy::{Differences, Energy};
use crate::manifold::Manifold;
use crate::solver::newton::Retraction;
use crate::solver::path::intended_path;
use crate::solver::tuning::{
    AMBIENT_MIN_NODES, AUTO_HOMOTOPY_STRETCH, COARSE_NODES_PER_DATUM, COARSE_TO_FINE_NODES,
    COARSE_TO_FINE_NODES_WITH_METRIC, ONE_FACTORISATION_MIN_NODES,
};
use crate::solver::{FactorReuse, Init, LinearPath, LinearSolver, SolverOptions};

/// What the plan is decided from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlanInput<'p> {
    pub grid: &'p Grid,
    pub manifold: &'p dyn Manifold,
    pub energy: Energy,
    pub differences: Differences,
    /// Whether M carries a metric (Appendix D).
    pub metric: bool,
    /// Number of data.
    pub samples: usize,
    pub options: &'p SolverOptions,
}

/// How a fit proceeds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FitPlan {
    /// How the Newton iteration on this grid starts.
    pub start: Start,
    /// How steps move on N.
    pub retraction: Retraction,
}

/// How the iteration on the problem's grid starts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Start {
    /// N is affine: the free solution is the spline (solved to the tolerance).
    FreeIsSolution,
    /// The solution on `grid` (coarser, fitted with its own plan), interpolated onto this
    /// grid and projected.
    CoarseToFine {
        /// The coarser grid.
        grid: Grid,
    },
    /// The free solution, possibly moved to N gradually, then projected.
    Free {
        /// What the Newton solver takes over from the free solution's solver.
        handover: Handover,
        /// Whether the gradual approach runs first.
        gradual: Gradual,
    },
}

/// What the Newton solver on N takes over from the free solution's scalar solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Handover {
    /// Nothing: a solver of its own.
    Nothing,
    /// Its pattern, analysis and factorisation (one tangent dimension: the same pattern).
    Factorisation,
    /// Its factorisation as the ambient preconditioner (on the ambient path).
    AmbientPreconditioner,
}

/// Whether the gradual approach to N runs before the projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Gradual {
    /// Never.
    Never,
    /// Always, with these stages.
    Always { stages: usize, mu0: f64 },
    /// Where the projection magnifies near the free solution by more than `stretch` (RMS
    /// singular value of Dπ): a free solution near the medial axis of N (the centre of a
    /// sphere, a nearly singular matrix for SO(3)) projects with a jump that the Newton
    /// iteration would need many damped steps to undo.
    IfStretched {
        stretch: f64,
        stages: usize,
        mu0: f64,
    },
}

/// The plan of a fit.
pub(crate) fn plan(input: PlanInput<'_>) -> FitPlan {
    let retraction = retraction(input.grid, input.manifold, input.energy, input.differences);
    let start = if input.manifold.is_affine() {
        Start::FreeIsSolution
    } else if let Some(grid) = coarse_start(&input) {
        Start::CoarseToFine { grid }
    } else {
        Start::Free {
            handover: handover(&input),
            gradual: gradual(&input),
        }
    };
    FitPlan { start, retraction }
}

/// The retraction of the steps into `manifold`: the exponential map where the energy terms'
/// Newton blocks are constant (affine N, or log-map terms on N with a parallel frame) — the
/// energy is then quadratic in chart coordinates and a Newton step lands where its model says —
/// the projection elsewhere.
pub(crate) fn retraction(
    grid: &Grid,
    manifold: &dyn Manifold,
    energy: Energy,
    differences: Differences,
) -> Retraction {
    let has_terms = grid.axes().iter().any(|a| match energy {
        Energy::Eells => a.periodic || a.points >= 3,
        Energy::Harmonic => a.points >= 2,
    });
    let log_map_terms = differences == Differences::LogMap
        && energy == Energy::Eells
        && manifold.parallel_frame().is_some();
    if has_terms && (manifold.is_affine() || log_map_terms) {
        Retraction::Exponential
    } else {
        Retraction::Projection
    }
}

/// The coarser grid of a coarse-to-fine start, where one is used: with [`Init::Auto`] on grids
/// of more than [`COARSE_TO_FINE_NODES`] nodes ([`COARSE_TO_FINE_NODES_WITH_METRIC`] with a
/// metric), a twice coarser grid (four times on the ambient path from [`AMBIENT_MIN_NODES`]
/// nodes, where one CG solve removes interpolation error of any frequency) that keeps
/// [`COARSE_NODES_PER_DATUM`] nodes per datum; not where the free solution's factorisation
/// serves every Newton step ([`one_factorisation`]).
fn coarse_start(input: &PlanInput<'_>) -> Option<Grid> {
    let (grid, o) = (input.grid, input.options);
    let threshold = if input.metric {
        COARSE_TO_FINE_NODES_WITH_METRIC
    } else {
        COARSE_TO_FINE_NODES
    };
    if o.init != Init::Auto || grid.len() <= threshold || one_factorisation(input) {
        return None;
    }
    let coarsen_twice = intended_path(
        o.advanced.linear_solver,
        input.manifold,
        grid.len(),
        grid.dim(),
    ) == LinearPath::Ambient
        && grid.len() >= AMBIENT_MIN_NODES;
    let resolves = |c: &Grid| c.len() >= COARSE_NODES_PER_DATUM * input.samples;
    grid.coarsened()
        .map(|g| match g.coarsened() {
            Some(c) if coarsen_twice && resolves(&c) => c,
            _ => g,
        })
        .filter(resolves)
}

/// Whether the free solution's factorisation serves every Newton step as well (one tangent
/// dimension, log-map differences on a parallel frame, the direct path, from
/// [`ONE_FACTORISATION_MIN_NODES`] nodes with [`FactorReuse::Auto`]): then every fine-grid step
/// costs a solve, not a factorisation, and a coarse start no longer pays.
fn one_factorisation(input: &PlanInput<'_>) -> bool {
    let o = input.options;
    input.manifold.dim() == 1
        && input.differences == Differences::LogMap
        && input.manifold.parallel_frame().is_some()
        && o.advanced
            .reuse_factorisation
            .reuses_from(input.grid.len(), ONE_FACTORISATION_MIN_NODES)
        && !matches!(o.advanced.linear_solver, LinearSolver::Multigrid(_))
}

/// What the Newton solver takes over from the free solution's solver.
fn handover(input: &PlanInput<'_>) -> Handover {
    if input.manifold.dim() > 1 {
        Handover::AmbientPreconditioner
    } else if input.options.advanced.reuse_factorisation == FactorReuse::Never {
        Handover::Nothing
    } else {
        Handover::Factorisation
    }
}

/// Whether the gradual approach runs: as asked, or with [`Init::Auto`] where the projection is
/// ill-conditioned — but not with log-map differences, whose energy is quadratic in the lifted
/// values and reaches as good a minimum from the projected free solution in half the time.
fn gradual(input: &PlanInput<'_>) -> Gradual {
    match input.options.init {
        Init::Homotopy { stages, mu0 } => Gradual::Always { stages, mu0 },
        Init::FreeSolution => Gradual::Never,
        Init::Auto if input.differences == Differences::LogMap => Gradual::Never,
        Init::Auto => match Init::gradual() {
            Init::Homotopy { stages, mu0 } => Gradual::IfStretched {
                stretch: AUTO_HOMOTOPY_STRETCH,
                stages,
                mu0,
            },
            _ => Gradual::Never,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::{Circle, Euclidean, Sphere, SO3};

    fn input<'p>(
        grid: &'p Grid,
        manifold: &'p dyn Manifold,
        differences: Differences,
        options: &'p SolverOptions,
    ) -> PlanInput<'p> {
        PlanInput {
            grid,
            manifold,
            energy: Energy::Eells,
            differences,
            metric: false,
            samples: 4,
            options,
        }
    }

    fn square(n: usize) -> Grid {
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap()
    }

    #[test]
    fn affine_manifolds_are_solved_by_the_free_solution() {
        let o = SolverOptions::default();
        let g = square(40);
        let p = plan(input(&g, &Euclidean::new(3), Differences::Embedded, &o));
        assert_eq!(p.start, Start::FreeIsSolution);
        assert_eq!(p.retraction, Retraction::Exponential);
    }

    #[test]
    fn small_grids_start_free_large_ones_coarse() {
        let o = SolverOptions::default();
        let s2 = Sphere::new(2);
        let small = square(22); // 484 nodes
        let p = plan(input(&small, &Sphere::new(2), Differences::Embedded, &o));
        let Start::Free { handover, gradual } = p.start else {
            panic!("{:?}", p.start);
        };
        assert_eq!(handover, Handover::AmbientPreconditioner);
        assert!(matches!(gradual, Gradual::IfStretched { stretch, .. } if stretch == 2.0));
        assert_eq!(p.retraction, Retraction::Projection);
        let large = square(23); // 529 nodes
        let p = plan(input(&large, &Sphere::new(2), Differences::Embedded, &o));
        assert_eq!(p.start, Start::CoarseToFine { grid: square(12) });
        // a coarse grid must keep four nodes per datum
        let crowded = PlanInput {
            samples: 40,
            ..input(&large, &s2, Differences::Embedded, &o)
        };
        assert!(matches!(plan(crowded).start, Start::Free { .. }));
        // with a metric only from 10 000 nodes
        let metric = PlanInput {
            metric: true,
            ..input(&large, &s2, Differences::Embedded, &o)
        };
        assert!(matches!(plan(metric).start, Start::Free { .. }));
        // asked for the free start
        let free = SolverOptions {
            init: Init::FreeSolution,
            ..o
        };
        let p = plan(input(&large, &Sphere::new(2), Differences::Embedded, &free));
        assert!(matches!(
            p.start,
            Start::Free {
                gradual: Gradual::Never,
                ..
            }
        ));
    }

    #[test]
    fn the_ambient_path_starts_from_four_times_coarser() {
        let o = SolverOptions::default();
        let g = square(400); // 160 000 nodes ≥ 150 000: ambient
        let p = plan(input(&g, &SO3::new(), Differences::Embedded, &o));
        assert_eq!(p.start, Start::CoarseToFine { grid: square(100) });
        let g = square(300);
        let p = plan(input(&g, &SO3::new(), Differences::Embedded, &o));
        assert_eq!(p.start, Start::CoarseToFine { grid: square(150) });
    }

    #[test]
    fn log_map_circles_factor_once_from_twenty_thousand_nodes() {
        let o = SolverOptions::default();
        let g = square(142); // 20 164 nodes
        let p = plan(input(&g, &Circle::new(), Differences::LogMap, &o));
        assert_eq!(
            p.start,
            Start::Free {
                handover: Handover::Factorisation,
                gradual: Gradual::Never
            }
        );
        assert_eq!(p.retraction, Retraction::Exponential);
        let g = square(141); // 19 881 nodes
        let p = plan(input(&g, &Circle::new(), Differences::LogMap, &o));
        assert!(matches!(p.start, Start::CoarseToFine { .. }));
        // with the paper's stencils the circle starts coarse, along the projection
        let g = square(142);
        let p = plan(input(&g, &Circle::new(), Differences::Embedded, &o));
        assert!(matches!(p.start, Start::CoarseToFine { .. }));
        assert_eq!(p.retraction, Retraction::Projection);
        // without factorisation reuse nothing is handed over
        let mut never = o;
        never.advanced.reuse_factorisation = FactorReuse::Never;
        let small = square(10);
        let p = plan(input(&small, &Circle::new(), Differences::LogMap, &never));
        assert!(matches!(
            p.start,
            Start::Free {
                handover: Handover::Nothing,
                ..
            }
        ));
    }

    #[test]
    fn a_two_point_interval_has_no_energy_to_keep() {
        let o = SolverOptions::default();
        let g = Grid::interval(0.0, 1.0, 2).unwrap();
        let p = plan(input(&g, &Circle::new(), Differences::LogMap, &o));
        assert_eq!(p.retraction, Retraction::Projection);
    }
}
