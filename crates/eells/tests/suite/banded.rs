//! The banded factorisation of 1-D grids (`Ordering::Auto` on intervals and circles) reaches
//! the same minimiser as faer's sparse Cholesky (`Ordering::Amd`), on R³, S² and SO(3), on an
//! interval (natural node order) and on a circle (folded order 0, n−1, 1, n−2, …), and the
//! reports say which factorisation was used.

use crate::common;

use eells::manifold::{Euclidean, Manifold, Sphere, SO3};
use eells::solver::Ordering;
use eells::{AdvancedOptions, FactorReuse, Grid, LinearSolver, Problem, SolverOptions, Spline};

fn fit(p: Problem, ordering: Ordering) -> Spline {
    p.options(SolverOptions {
        advanced: AdvancedOptions::default()
            .with_linear_solver(LinearSolver::Direct)
            .with_reuse_factorisation(FactorReuse::Never)
            .with_ordering(ordering),
        ..Default::default()
    })
    .fit()
    .unwrap()
}

/// Six samples of a smooth curve on N at t ∈ [0.05, 0.9], as `value(t)`.
fn problem(grid: Grid, man: impl Manifold + 'static, value: impl Fn(f64) -> Vec<f64>) -> Problem {
    let mut p = Problem::new(grid, man).weight(1e3);
    for k in 0..6 {
        let t = 0.05 + 0.17 * k as f64;
        p = p.sample([t], value(t));
    }
    p
}

/// The banded and the sparse factorisation give the same fit (`common::assert_same_fit`: the
/// objectives to 1e-8 relative, the grid values to 1e-8); on curved N the Newton reports say
/// banded and sparse.
fn same_minimiser(p: Problem, curved: bool) {
    let banded = fit(p.clone(), Ordering::Auto);
    let sparse = fit(p, Ordering::Amd);
    let (rb, rs) = (banded.report(), sparse.report());
    assert!(rb.converged() && rs.converged(), "{rb:?}\n{rs:?}");
    if curved {
        assert!(rb.timings.banded, "{:?}", rb.timings);
        assert!(!rs.timings.banded, "{:?}", rs.timings);
    }
    common::assert_same_fit(&banded, &sparse);
}

fn grids() -> [Grid; 2] {
    [
        Grid::interval(-0.2, 1.2, 57).unwrap(),
        Grid::circle(48).unwrap(),
    ]
}

#[test]
fn banded_and_sparse_factorisations_agree_in_r3() {
    for grid in grids() {
        let value = |t: f64| vec![t.sin(), (2.0 * t).cos(), t * t];
        same_minimiser(problem(grid, Euclidean::new(3), value), false);
    }
}

#[test]
fn banded_and_sparse_factorisations_agree_on_s2() {
    for grid in grids() {
        let value = |t: f64| {
            let (a, b) = (2.5 * t, 0.4 + t);
            vec![b.sin() * a.cos(), b.sin() * a.sin(), b.cos()]
        };
        same_minimiser(problem(grid, Sphere::new(2), value), true);
    }
}

#[test]
fn banded_and_sparse_factorisations_agree_on_so3() {
    for grid in grids() {
        let value = |t: f64| SO3::from_scaled_axis([1.4 * t, 0.8 * (3.0 * t).cos(), 0.5]).to_vec();
        same_minimiser(problem(grid, SO3::new(), value), true);
    }
}
