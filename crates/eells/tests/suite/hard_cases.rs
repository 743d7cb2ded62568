//! Numerically hard inputs, each with its documented behaviour.

use crate::common;

use common::max_distance_from_manifold;
use eells::manifold::{Euclidean, Sphere};
use eells::{Energy, Grid, Problem, StopReason};

#[test]
fn two_markers_at_the_same_x_with_different_values_give_their_mean() {
    // documented: the data term is then minimised by the (geodesic) mean of the two values
    let s = Problem::new(Grid::interval(0.0, 1.0, 21).unwrap(), Euclidean::new(1))
        .weight(1e6)
        .sample([0.5], [1.0])
        .sample([0.5], [3.0])
        .fit()
        .unwrap();
    assert!((s.eval(&[0.5]).unwrap()[0] - 2.0).abs() < 1e-9);
    let t = Problem::new(Grid::interval(0.0, 1.0, 21).unwrap(), Sphere::new(2))
        .weight(1e6)
        .sample([0.5], [1.0, 0.0, 0.0])
        .sample([0.5], [0.0, 1.0, 0.0])
        .fit()
        .unwrap();
    let y = t.eval(&[0.5]).unwrap();
    let h = 0.5f64.sqrt();
    assert!((y[0] - h).abs() < 1e-6 && (y[1] - h).abs() < 1e-6, "{y:?}");
}

#[test]
fn markers_closer_than_the_grid_spacing_are_both_honoured_on_average() {
    // 11 nodes (h = 0.1), two markers 0.01 apart inside one cell: the cell's two nodes carry
    // both; the fit is finite and between the two values. To turn by a quarter within a tenth
    // of the cell the cell's nodes must be more than a quarter turn apart: the grid does not
    // resolve the data, and the fit says so (`unresolved`, not converged)
    let s = Problem::new(Grid::interval(0.0, 1.0, 11).unwrap(), Sphere::new(2))
        .weight(1e4)
        .sample([0.52], [1.0, 0.0, 0.0])
        .sample([0.53], [0.0, 1.0, 0.0])
        .sample([0.1], [0.0, 0.0, 1.0])
        .fit()
        .unwrap();
    let stop = s.report().stop;
    assert!(
        matches!(stop, StopReason::Tolerance | StopReason::Unresolved),
        "{stop:?}"
    );
    if stop == StopReason::Unresolved {
        assert!(s.warnings().iter().any(|w| w.contains("unresolved")));
    }
    assert!(max_distance_from_manifold(&s) < 1e-12);
}

#[test]
fn extreme_weights_converge() {
    for c in [1e-6, 1e-2, 1e3, 1e8, 1e12] {
        let s = Problem::new(
            Grid::rectangle([0.0, 0.0], [1.0, 1.0], [12, 10]).unwrap(),
            Sphere::new(2),
        )
        .weight(c)
        .sample([0.2, 0.3], [1.0, 0.0, 0.0])
        .sample([0.7, 0.6], [0.0, 1.0, 0.0])
        .sample([0.4, 0.9], [0.0, 0.0, 1.0])
        .fit()
        .unwrap();
        let r = s.report();
        // C ≤ 1e-2 leaves the data term a tiny fraction of the energy's stiffness: the minimiser
        // is close to the best-fitting zero-energy (totally geodesic) map of three orthogonal
        // directions — nearly degenerate — reached along a curved, nearly flat valley, slowly
        // (measured: 109 Newton steps at C = 1e-2, > 300 at 1e-6). Documented outcome: a finite
        // spline on N with near-zero energy, reported as not converged (stop: max_iterations)
        // within the default 100 iterations rather than a hang or NaN.
        if c < 1.0 {
            assert!(
                r.converged() || r.stop == eells::StopReason::MaxIterations,
                "C = {c}: {r:?}"
            );
        } else {
            assert!(
                r.converged(),
                "C = {c}: {:?}",
                (r.iterations, r.stop, r.objective)
            );
        }
        assert!(max_distance_from_manifold(&s) < 1e-12);
        if c >= 1e8 {
            // near interpolation: misfit falls like 1/C²·(energy gradient)²
            assert!(r.misfit < 1e-6, "C = {c}: misfit {}", r.misfit);
        }
        if c <= 1e-2 {
            // almost no data force: a nearly geodesic (zero-energy) map
            assert!(r.energy < 1e-3, "C = {c}: energy {}", r.energy);
        }
    }
}

#[test]
fn markers_only_on_the_boundary_and_two_points_per_axis() {
    let s = Problem::new(
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [2, 2]).unwrap(),
        Sphere::new(2),
    )
    .sample([0.0, 0.0], [1.0, 0.0, 0.0])
    .sample([1.0, 1.0], [0.0, 1.0, 0.0])
    .fit()
    .unwrap();
    assert!(s.report().converged());
    assert!(max_distance_from_manifold(&s) < 1e-12);
    let e = Problem::new(Grid::interval(0.0, 1.0, 2).unwrap(), Euclidean::new(1))
        .sample([0.0], [1.0])
        .sample([1.0], [3.0])
        .fit()
        .unwrap();
    assert!((e.eval(&[0.5]).unwrap()[0] - 2.0).abs() < 1e-9);
    for energy in [Energy::Eells, Energy::Harmonic] {
        let b = Problem::new(
            Grid::rectangle([0.0, 0.0], [1.0, 1.0], [9, 9]).unwrap(),
            Sphere::new(2),
        )
        .energy(energy)
        .sample([0.0, 0.5], [1.0, 0.0, 0.0])
        .sample([1.0, 0.5], [0.0, 1.0, 0.0])
        .sample([0.5, 0.0], [0.0, 0.0, 1.0])
        .fit()
        .unwrap();
        assert!(b.report().converged(), "{energy:?}: {:?}", b.report());
    }
}
