//! The ambient path (`LinearSolver::Ambient`: conjugate gradients preconditioned with the
//! scalar free-solution factor applied to every ambient component, no factorisation of an
//! m-block Newton matrix) reaches the same minimiser as the direct path (a sparse Cholesky
//! factorisation of every Newton system, `LinearSolver::Direct` with `FactorReuse::Never`), on
//! every N of tangent dimension ≥ 2 without boundary: S² with four markers on a square, the
//! flat torus T² ⊂ R⁴ with scattered angles, SO(3) ⊂ R⁹ keyframes on a line. Its iteration
//! count does not grow with the grid, and on N where it does not apply it is the direct path.

use crate::common;

use eells::manifold::{Circle, Torus, SO3};
use eells::{AdvancedOptions, FactorReuse, Grid, LinearSolver, Problem, SolverOptions};
use eells_apps::datasets::problems;

fn fit(p: Problem, linear_solver: LinearSolver) -> eells::Spline {
    let reuse = if linear_solver == LinearSolver::Direct {
        FactorReuse::Never
    } else {
        FactorReuse::Auto
    };
    p.options(SolverOptions {
        advanced: AdvancedOptions::default()
            .with_linear_solver(linear_solver)
            .with_reuse_factorisation(reuse),
        ..Default::default()
    })
    .fit()
    .unwrap()
}

/// The direct and the ambient path reach the same minimiser (`common::assert_same_fit`).
fn same_minimiser(problem: Problem) -> eells::SolveReport {
    let direct = fit(problem.clone(), LinearSolver::Direct);
    let ambient = fit(problem, LinearSolver::Ambient);
    let (rd, ra) = (direct.report(), ambient.report());
    // both met the tolerance; `unresolved` is a converged iteration whose map has a seam (the
    // torus map below: the embedded stencils let its second angle jump by 178° along 12 edges
    // from a defect to the boundary), and both paths must find the same one
    let met = |r: &eells::SolveReport| r.converged() || r.stop == eells::StopReason::Unresolved;
    assert!(met(rd) && met(ra) && rd.stop == ra.stop, "{rd:?}\n{ra:?}");
    assert_eq!(rd.timings.linear_path.as_str(), "direct");
    assert_eq!(
        ra.timings.linear_path.as_str(),
        "ambient",
        "{:?}",
        ra.timings
    );
    // the one factorisation is the scalar one; every system was solved by CG
    assert_eq!(ra.timings.factorisations, 1, "{:?}", ra.timings);
    assert!(ra.timings.inexact_steps > 0 && ra.timings.cg_iterations > 0);
    common::assert_same_fit(&direct, &ambient);
    ra.clone()
}

#[test]
fn the_ambient_path_reaches_the_direct_minimiser_on_a_sphere_square() {
    // 40² → S², four markers, C = 1e4: coarse-to-fine start from 20², 10² (ambient there too)
    same_minimiser(problems::square(40));
}

#[test]
fn the_ambient_path_reaches_the_direct_minimiser_on_a_torus() {
    // 30 × 24 → T² ⊂ R⁴ (m = 2, p = 4), six scattered angle pairs
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 0.8], [30, 24]).unwrap();
    let mut p = Problem::new(grid, Torus::new(2)).weight(1e3);
    for (x, y) in [
        ([0.1, 0.1], [0.5, -2.0]),
        ([0.9, 0.15], [-2.5, 2.5]),
        ([0.5, 0.4], [3.0, 0.3]),
        ([0.2, 0.7], [-0.4, -1.2]),
        ([0.8, 0.7], [1.5, 1.0]),
        ([0.45, 0.75], [0.0, 2.2]),
    ] {
        p = p.sample(x, y);
    }
    same_minimiser(p);
}

#[test]
fn the_ambient_path_reaches_the_direct_minimiser_on_rotations() {
    // 161 nodes on [0, 1] → SO(3) ⊂ R⁹ (m = 3, p = 9), five keyframes up to 2 rad apart
    let grid = Grid::interval(0.0, 1.0, 161).unwrap();
    let mut p = Problem::new(grid, SO3::new()).weight(1e4);
    for (t, w) in [
        (0.05, [0.1, 0.0, 0.2]),
        (0.3, [1.2, 0.4, -0.3]),
        (0.5, [0.2, 1.5, 0.6]),
        (0.7, [-0.8, 0.9, 1.1]),
        (0.95, [0.3, -0.5, 1.9]),
    ] {
        let angle = f64::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        let r = common::rotation(w, angle);
        p = p.sample([t], SO3::from_rotation(&r));
    }
    same_minimiser(p);
}

/// The preconditioned operator is the identity plus a compact perturbation (see
/// `Solver::precondition_with`), so the conjugate-gradient iterations per Newton system do not
/// grow with the grid: measured 11–12 per system at 150², 300², 500² and 1000². Here at 40²
/// and 80² they must stay within 16 and differ by at most 3; an operator that did not cluster
/// would need about twice as many iterations for each halving of the grid spacing.
#[test]
fn ambient_iterations_do_not_grow_with_the_grid() {
    let most = |n: usize| {
        let s = fit(problems::square(n), LinearSolver::Ambient);
        let r = s.report();
        assert!(r.converged(), "{r:?}");
        *r.timings.cg_per_step.iter().max().expect("CG systems")
    };
    let (coarse, fine) = (most(40), most(80));
    eprintln!("most CG iterations per system: 40² {coarse}, 80² {fine}");
    assert!(coarse <= 16 && fine <= 16, "40²: {coarse}, 80²: {fine}");
    assert!(fine <= coarse + 3, "40²: {coarse}, 80²: {fine}");
}

#[test]
fn on_a_circle_the_ambient_path_is_the_direct_one() {
    // one tangent dimension: nothing to lift, the m-block factor is the scalar one
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [20, 20]).unwrap();
    let p = Problem::new(grid, Circle::new())
        .weight(1e3)
        .sample([0.2, 0.2], [0.5])
        .sample([0.8, 0.3], [2.5])
        .sample([0.5, 0.8], [-1.0]);
    let r = fit(p, LinearSolver::Ambient);
    assert!(r.report().converged());
    assert_eq!(r.report().timings.linear_path.as_str(), "direct");
}
