//! SO(3), the circle, the torus and products: closed-form geodesics, invariance, exactness.

use crate::common;

use common::{max_distance_from_manifold, normal, relative_tangent_gradient, Rng};
use eells::manifold::{Circle, Euclidean, Product, Torus, SO3};
use eells::{Grid, Problem};
use nalgebra::{Rotation3, Vector3};

fn mat(r: &Rotation3<f64>) -> [f64; 9] {
    SO3::from_rotation(r)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// R(t) = R0 · exp(t ω): a one-parameter subgroup through R0 (a geodesic of SO(3)).
fn subgroup(t: f64) -> Rotation3<f64> {
    let r0 = Rotation3::from_scaled_axis(Vector3::new(0.3, -1.1, 0.4));
    r0 * Rotation3::from_scaled_axis(Vector3::new(1.5, 0.5, -2.0) * t)
}

#[test]
fn keyframes_on_a_one_parameter_subgroup_give_that_geodesic_with_extrapolation() {
    let grid = Grid::interval(0.0, 1.0, 101).unwrap();
    let mut p = Problem::new(grid.clone(), SO3::new()).weight(1e3);
    for t in [0.3, 0.45, 0.6] {
        p = p.sample([t], mat(&subgroup(t)));
    }
    let s = p.fit().unwrap();
    assert!(s.report().converged(), "{:#?}", s.report());
    let mut worst = 0.0f64;
    for k in 0..grid.len() {
        let t = grid.node(k)[0];
        worst = worst.max(max_abs_diff(
            &s.grid_values()[9 * k..9 * k + 9],
            &mat(&subgroup(t)),
        ));
    }
    // the subgroup has zero discrete Eells energy (its second differences R(e^{δΩ}+e^{−δΩ}−2I)
    // are normal) and zero misfit at nodes: the exact minimiser, extrapolation included
    assert!(worst < 1e-9, "deviation from the geodesic {worst}");
}

#[test]
fn left_and_right_multiplication_commute_with_the_spline() {
    let mut rng = Rng::new(3);
    let grid = Grid::interval(0.0, 1.0, 61).unwrap();
    let keys: Vec<(f64, Rotation3<f64>)> = [0.1, 0.35, 0.6, 0.9]
        .iter()
        .map(|&t| {
            (
                t,
                Rotation3::from_scaled_axis(Vector3::new(
                    normal(&mut rng),
                    normal(&mut rng),
                    normal(&mut rng),
                )),
            )
        })
        .collect();
    let fit = |l: &Rotation3<f64>, r: &Rotation3<f64>| {
        let mut p = Problem::new(grid.clone(), SO3::new()).weight(500.0);
        for (t, q) in &keys {
            p = p.sample([*t], mat(&(l * q * r)));
        }
        p.fit().unwrap()
    };
    let id = Rotation3::identity();
    let base = fit(&id, &id);
    let l = Rotation3::from_scaled_axis(Vector3::new(0.7, 2.0, -0.4));
    let r = Rotation3::from_scaled_axis(Vector3::new(-1.2, 0.1, 0.9));
    let moved = fit(&l, &r);
    let mut worst = 0.0f64;
    for k in 0..grid.len() {
        let b = SO3::to_rotation(&base.grid_values()[9 * k..9 * k + 9]);
        worst = worst.max(max_abs_diff(
            &mat(&(l * b * r)),
            &moved.grid_values()[9 * k..9 * k + 9],
        ));
    }
    assert!(worst < 1e-9, "bi-invariance broken by {worst}");
    assert!(max_distance_from_manifold(&moved) < 1e-12);
    assert!(relative_tangent_gradient(&moved, 500.0, 1) < 1e-6);
}

#[test]
fn distance_is_the_embedding_metric_two_theta_squared() {
    let a = mat(&Rotation3::identity());
    let b = mat(&Rotation3::from_scaled_axis(Vector3::new(0.0, 0.0, 1.25)));
    let s = Problem::new(Grid::interval(0.0, 1.0, 3).unwrap(), SO3::new())
        .weight(1.0)
        .sample([0.0], a)
        .sample([1.0], b);
    // a 3-node grid whose end values are the data: misfit 0; check the objective's misfit at a
    // grid that is off by a known rotation instead
    let values: Vec<f64> = [a, a, a].concat();
    let misfit = s.objective(&values).unwrap().misfit;
    assert!((misfit - 2.0 * 1.25f64.powi(2)).abs() < 1e-12, "{misfit}");
}

#[test]
fn affine_angles_on_the_square_are_reproduced_exactly_on_the_torus() {
    // θ₁ = 4x − 3y + 1, θ₂ = −5x + 0.5, θ₃ = 2y − 3: they wrap several times past ±π, which an
    // ordinary spline of the raw angles cannot follow; on (S¹)³ these are geodesic maps with zero
    // discrete energy (the second differences of e^{iθ} with θ affine are radial).
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [13, 11]).unwrap();
    let th = |x: &[f64]| {
        [
            4.0 * x[0] - 3.0 * x[1] + 1.0,
            -5.0 * x[0] + 0.5,
            2.0 * x[1] - 3.0,
        ]
    };
    let mut p = Problem::new(grid.clone(), Torus::new(3)).weight(1e3);
    for k in [0usize, 5, 12, 40, 77, 100, 142] {
        p = p.sample(grid.node(k), th(&grid.node(k)));
    }
    let s = p.fit().unwrap();
    assert!(s.report().converged(), "{:#?}", s.report());
    let wrap = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
    };
    let mut worst = 0.0f64;
    for (k, v) in s.grid_values_natural().iter().enumerate() {
        let want = th(&grid.node(k));
        for i in 0..3 {
            worst = worst.max(wrap(v[i] - want[i]).abs());
        }
    }
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn affine_data_anywhere_on_the_square_is_reproduced_exactly_in_euclidean_space() {
    // bilinear interpolation is exact for affine maps, so data need not sit on nodes
    let grid = Grid::rectangle([-1.0, 0.0], [2.0, 1.0], [16, 9]).unwrap();
    let f = |x: &[f64]| [1.0 + 2.0 * x[0] - x[1], 0.5 * x[1] - 3.0 * x[0]];
    let mut rng = Rng::new(11);
    let mut p = Problem::new(grid.clone(), Euclidean::new(2)).weight(50.0);
    for _ in 0..6 {
        let x = [-1.0 + 3.0 * rng.uniform(), rng.uniform()];
        p = p.sample(x, f(&x));
    }
    let s = p.fit().unwrap();
    for (k, v) in s.grid_values_natural().iter().enumerate() {
        let want = f(&grid.node(k));
        assert!(max_abs_diff(v, &want) < 1e-9, "node {k}: {v:?} vs {want:?}");
    }
}

#[test]
fn circle_angles_outside_the_principal_range_are_the_same_angles() {
    let grid = Grid::interval(0.0, 1.0, 41).unwrap();
    let fit = |shift: f64| {
        Problem::new(grid.clone(), Circle::new())
            .sample([0.2], [3.0 + shift])
            .sample([0.5], [-2.9 + shift])
            .sample([0.8], [-2.5 + shift])
            .fit()
            .unwrap()
    };
    let a = fit(0.0);
    let b = fit(4.0 * std::f64::consts::PI);
    assert!(max_abs_diff(a.grid_values(), b.grid_values()) < 1e-12);
    // the spline goes the short way through ±π between 3.0 and −2.9 (0.38 rad apart)
    let mid = a.eval(&[0.35]).unwrap()[0];
    assert!(mid.abs() > 2.9, "went the long way: {mid}");
}

#[test]
fn a_product_of_independent_factors_is_solved_as_its_factors() {
    // R³ × SO(3) decouples (the paper: block-diagonal systems), so the pose spline's parts equal
    // the separate splines
    let grid = Grid::interval(0.0, 1.0, 51).unwrap();
    let keys: Vec<(f64, [f64; 3], Rotation3<f64>)> = vec![
        (
            0.1,
            [0.0, 1.0, 2.0],
            Rotation3::from_scaled_axis(Vector3::new(0.2, 0.0, 0.0)),
        ),
        (
            0.5,
            [1.0, -1.0, 0.0],
            Rotation3::from_scaled_axis(Vector3::new(0.0, 1.2, 0.3)),
        ),
        (
            0.9,
            [2.0, 0.5, -1.0],
            Rotation3::from_scaled_axis(Vector3::new(-0.5, 0.4, 2.0)),
        ),
    ];
    let mut pose =
        Problem::new(grid.clone(), Product::pair(Euclidean::new(3), SO3::new())).weight(1e3);
    let mut pos = Problem::new(grid.clone(), Euclidean::new(3)).weight(1e3);
    let mut rot = Problem::new(grid.clone(), SO3::new()).weight(1e3);
    for (t, x, r) in &keys {
        pose = pose.sample([*t], [x.as_slice(), &mat(r)].concat());
        pos = pos.sample([*t], x);
        rot = rot.sample([*t], mat(r));
    }
    let (pose, pos, rot) = (pose.fit().unwrap(), pos.fit().unwrap(), rot.fit().unwrap());
    for k in 0..grid.len() {
        let v = &pose.grid_values()[12 * k..12 * k + 12];
        assert!(max_abs_diff(&v[..3], &pos.grid_values()[3 * k..3 * k + 3]) < 1e-9);
        assert!(max_abs_diff(&v[3..], &rot.grid_values()[9 * k..9 * k + 9]) < 1e-9);
    }
}

#[test]
fn rotations_near_half_a_turn_are_handled() {
    // consecutive keys 179.9° apart: the log map near π must stay accurate
    let grid = Grid::interval(0.0, 1.0, 41).unwrap();
    let a = Rotation3::identity();
    let b = Rotation3::from_scaled_axis(Vector3::new(0.0, 0.0, 179.9f64.to_radians()));
    let s = Problem::new(grid, SO3::new())
        .weight(1e4)
        .sample([0.25], mat(&a))
        .sample([0.75], mat(&b))
        .fit()
        .unwrap();
    assert!(s.report().converged(), "{:#?}", s.report());
    let mid = SO3::to_rotation(&s.eval(&[0.5]).unwrap());
    // halfway along the geodesic: 89.95° about z
    assert!(
        (mid.angle().to_degrees() - 89.95).abs() < 0.05,
        "{}",
        mid.angle().to_degrees()
    );
}
