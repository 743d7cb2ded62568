//! Splines into S^2: closed-form geodesics, stationarity, equivariance, refinement.

use crate::common;

use common::{
    max_distance_from_manifold, normal, relative_tangent_gradient, rotate, rotation, Rng,
};
use eells::{manifold::Sphere, Energy, Grid, Problem, SolverOptions, StepModel};
use nalgebra::Rotation3;

/// Constant-speed great circle through e_x at t = 0 with angular speed `w`, in the plane
/// spanned by e_x and the unit vector `v` ⊥ e_x.
fn great_circle(t: f64, w: f64, v: [f64; 3]) -> [f64; 3] {
    let (c, s) = ((w * t).cos(), (w * t).sin());
    [c + s * v[0], s * v[1], s * v[2]]
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn markers_on_a_great_circle_at_nodes_give_that_geodesic_everywhere() {
    // nodes t_k = k/100; markers at t = 0.3 … 0.6 (nodes); the geodesic has zero discrete Eells
    // energy (its second differences are normal) and zero misfit, so it is the minimiser.
    let v = [0.0, 0.6, 0.8];
    let grid = Grid::interval(0.0, 1.0, 101).unwrap();
    let mut problem = Problem::new(grid.clone(), Sphere::new(2)).weight(1e3);
    for t in [0.3, 0.4, 0.5, 0.6] {
        problem = problem.sample([t], great_circle(t, 2.0, v));
    }
    let spline = problem.fit().unwrap();
    assert!(spline.report().converged());
    let mut worst = 0.0f64;
    for k in 0..grid.len() {
        let t = grid.node(k)[0];
        let want = great_circle(t, 2.0, v);
        let got = &spline.grid_values()[3 * k..3 * k + 3];
        worst = worst.max((0..3).map(|i| (got[i] - want[i]).abs()).fold(0.0, f64::max));
    }
    // includes the extrapolation over [0, 0.3) and (0.6, 1]
    assert!(worst < 1e-9, "max deviation from the geodesic {worst}");
}

#[test]
fn markers_on_a_great_circle_off_nodes_stay_on_it_and_extrapolate_geodesically() {
    let v = [0.0, 0.0, 1.0];
    let grid = Grid::interval(0.0, 1.0, 201).unwrap();
    let mut problem = Problem::new(grid.clone(), Sphere::new(2)).weight(1e4);
    for t in [0.31, 0.377, 0.45, 0.5213, 0.64] {
        problem = problem.sample([t], great_circle(t, 2.5, v));
    }
    let spline = problem.fit().unwrap();
    let psi = spline.grid_values();
    // reflection y → −y maps the data to itself: the minimiser lies in the plane y = 0
    let off_plane = (0..grid.len())
        .map(|k| psi[3 * k + 1].abs())
        .fold(0.0, f64::max);
    assert!(off_plane < 1e-10, "left the great circle by {off_plane}");
    // beyond the data the curve is a constant-speed geodesic: equal angles between nodes
    let angle = |k: usize| {
        dot(&psi[3 * k..3 * k + 3], &psi[3 * k + 3..3 * k + 6])
            .clamp(-1.0, 1.0)
            .acos()
    };
    for range in [0..55, 135..200] {
        let a0 = angle(range.start);
        for k in range {
            assert!(
                (angle(k) - a0).abs() < 1e-9,
                "node {k}: step {} vs {a0}",
                angle(k)
            );
        }
    }
    // and the speed matches the data's: 2.5 rad per unit time, up to the O(h²) interpolation
    let speed = angle(10) * 200.0;
    assert!((speed - 2.5).abs() < 1e-3, "speed {speed}");
}

fn four_markers(n: usize, step: StepModel) -> (Problem, eells::Spline) {
    four_markers_with(
        n,
        SolverOptions {
            advanced: eells::AdvancedOptions::default().with_step(step),
            max_iterations: 300,
            ..Default::default()
        },
    )
}

/// The paper's problem with the paper's (embedded) stencils: its Algorithm 1, the
/// frozen-projector step, is a step for them (with log-map differences the intrinsic blocks
/// have no projector to freeze, and it reaches the stationary point).
fn four_markers_with(n: usize, options: SolverOptions) -> (Problem, eells::Spline) {
    let s = 0.5f64.sqrt();
    let problem = Problem::new(
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap(),
        Sphere::new(2),
    )
    .differences(eells::Differences::Embedded)
    .weight(1e4)
    .sample([0.2, 0.2], [1.0, 0.0, 0.0])
    .sample([0.8, 0.25], [0.0, 1.0, 0.0])
    .sample([0.15, 0.8], [0.0, 0.0, 1.0])
    .sample([0.8, 0.8], [-s, 0.0, s])
    .options(options);
    let spline = problem.fit().unwrap();
    (problem, spline)
}

#[test]
fn newton_result_is_stationary_and_the_frozen_projector_result_is_not() {
    let (_, newton) = four_markers(21, StepModel::Newton);
    let r = newton.report();
    assert!(r.converged(), "{r:?}");
    assert!(max_distance_from_manifold(&newton) < 1e-12);
    for seed in 1..4 {
        let g = relative_tangent_gradient(&newton, 1e4, seed);
        // central differences with ε = 1e-5 leave O(ε²) ≈ 1e-10 relative
        assert!(g < 1e-6, "Newton: relative directional derivative {g}");
    }
    // Algorithm 1 taken literally stops elsewhere (see solver docs) …
    let (_, paper) = four_markers(21, StepModel::PaperFrozenProjector);
    let g = relative_tangent_gradient(&paper, 1e4, 1);
    assert!(
        g > 1e-3,
        "the frozen-projector fixed point looked stationary: {g}"
    );
    // … at a higher objective than the true minimiser.
    assert!(paper.report().objective > r.objective * (1.0 + 1e-3));
    // Gauss–Newton with the exact gradient reaches the same minimiser, more slowly.
    let (_, gn) = four_markers(21, StepModel::GaussNewton);
    assert!((gn.report().objective - r.objective).abs() < 1e-9 * r.objective);
    assert!(gn.report().iterations > r.iterations);
}

#[test]
fn newton_converges_quadratically() {
    let (_, spline) = four_markers(31, StepModel::Newton);
    let h = &spline.report().history;
    let changes: Vec<f64> = h.iter().map(|l| l.max_change).collect();
    assert!(h.len() <= 10, "{changes:?}");
    // once in the basin (change < 1e-3), each change is at most ~ (previous change)²,
    // until round-off (1e-13) is reached; the solver stops once the next model step is below
    // the tolerance (1e-10), so the last recorded change is at most ~1e-5
    assert!(spline.report().converged());
    assert!(*changes.last().unwrap() < 1e-5, "{changes:?}");
    let mut checked = 0;
    for w in changes.windows(2) {
        if w[0] < 1e-3 && w[0] > 1e-7 {
            assert!(w[1] < 10.0 * w[0] * w[0], "not quadratic: {changes:?}");
            checked += 1;
        }
    }
    assert!(checked >= 1, "{changes:?}");
}

#[test]
fn rotating_the_data_rotates_the_spline() {
    let mut rng = Rng::new(7);
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [15, 12]).unwrap();
    let xs: Vec<[f64; 2]> = (0..5).map(|_| [rng.uniform(), rng.uniform()]).collect();
    let ys: Vec<[f64; 3]> = (0..5)
        .map(|_| {
            let v = [normal(&mut rng) + 2.0, normal(&mut rng), normal(&mut rng)];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            [v[0] / n, v[1] / n, v[2] / n]
        })
        .collect();
    let fit = |r: &Rotation3<f64>| {
        let mut p = Problem::new(grid.clone(), Sphere::new(2)).weight(300.0);
        for (x, y) in xs.iter().zip(&ys) {
            p = p.sample(x, rotate(r, y));
        }
        p.fit().unwrap()
    };
    let id = rotation([1.0, 0.0, 0.0], 0.0);
    let base = fit(&id);
    for (axis, angle) in [([0.3, -1.0, 0.5], 2.1), ([0.0, 0.0, 1.0], 3.0)] {
        let q = rotation(axis, angle);
        let rotated = fit(&q);
        let mut worst = 0.0f64;
        for k in 0..grid.len() {
            let want = rotate(&q, &base.grid_values()[3 * k..3 * k + 3]);
            let got = &rotated.grid_values()[3 * k..3 * k + 3];
            worst = worst.max((0..3).map(|i| (want[i] - got[i]).abs()).fold(0.0, f64::max));
        }
        // both solves converge to 1e-10 in the max change; quadratic convergence puts the
        // remaining error far below that
        assert!(worst < 1e-9, "axis {axis:?}: {worst}");
    }
}

#[test]
fn periodic_domain_keeps_the_symmetry_of_symmetric_data() {
    // data symmetric under t → 1 − t combined with the reflection y₂ → −y₂
    let grid = Grid::circle(64).unwrap();
    let refl = |y: [f64; 3]| [y[0], -y[1], y[2]];
    let pts = [
        (0.1, [0.8, 0.6, 0.0]),
        (0.3, [0.0, 0.6, 0.8]),
        (0.45, [-0.6, 0.0, 0.8]),
    ];
    let mut problem = Problem::new(grid.clone(), Sphere::new(2)).weight(1e3);
    for (t, y) in pts {
        problem = problem.sample([t], y).sample([1.0 - t], refl(y));
    }
    let spline = problem.fit().unwrap();
    let psi = spline.grid_values();
    let n = grid.len();
    let mut worst = 0.0f64;
    for k in 1..n {
        let a = &psi[3 * k..3 * k + 3];
        let b = refl([psi[3 * (n - k)], psi[3 * (n - k) + 1], psi[3 * (n - k) + 2]]);
        worst = worst.max((0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max));
    }
    assert!(worst < 1e-9, "symmetry broken by {worst}");
    // and the curve is closed and smooth across t = 0: second differences are bounded there
    let d2 = |k: usize| {
        let (a, b, c) = ((k + n - 1) % n, k, (k + 1) % n);
        (0..3)
            .map(|i| (psi[3 * a + i] - 2.0 * psi[3 * b + i] + psi[3 * c + i]).abs())
            .fold(0.0, f64::max)
    };
    let interior = (1..n - 1).map(d2).fold(0.0, f64::max);
    assert!(d2(0) <= interior);
}

#[test]
fn harmonic_energy_gives_piecewise_geodesics_constant_beyond_the_data() {
    let grid = Grid::interval(0.0, 1.0, 101).unwrap();
    let ys = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.6, 0.8]];
    let ts = [0.2, 0.5, 0.8];
    let mut problem = Problem::new(grid.clone(), Sphere::new(2))
        .energy(Energy::Harmonic)
        .weight(1e3);
    for (t, y) in ts.iter().zip(&ys) {
        problem = problem.sample([*t], y);
    }
    let spline = problem.fit().unwrap();
    assert!(spline.report().converged());
    let psi = spline.grid_values();
    let node = |k: usize| [psi[3 * k], psi[3 * k + 1], psi[3 * k + 2]];
    // constant beyond the first and last marker (nodes 20 and 80)
    for k in 0..20 {
        let d = (0..3)
            .map(|i| (node(k)[i] - node(20)[i]).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-9, "node {k} moved {d}");
    }
    for k in 81..101 {
        let d = (0..3)
            .map(|i| (node(k)[i] - node(80)[i]).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-9, "node {k} moved {d}");
    }
    // between markers: on the great circle through the segment's end values, equally spaced
    for (a, b) in [(20usize, 50usize), (50, 80)] {
        let (pa, pb) = (node(a), node(b));
        let normal = [
            pa[1] * pb[2] - pa[2] * pb[1],
            pa[2] * pb[0] - pa[0] * pb[2],
            pa[0] * pb[1] - pa[1] * pb[0],
        ];
        let step = dot(&node(a), &node(a + 1)).acos();
        for k in a..b {
            assert!(dot(&node(k), &normal).abs() < 1e-9, "node {k} off the arc");
            assert!(
                (dot(&node(k), &node(k + 1)).acos() - step).abs() < 1e-8,
                "uneven at {k}"
            );
        }
    }
    // the kink: directions before and after the middle marker differ
    let before: Vec<f64> = (0..3).map(|i| node(50)[i] - node(49)[i]).collect();
    let after: Vec<f64> = (0..3).map(|i| node(51)[i] - node(50)[i]).collect();
    let cos = dot(&before, &after) / (dot(&before, &before) * dot(&after, &after)).sqrt();
    assert!(cos < 0.99, "no kink at the middle marker: cos {cos}");
}

#[test]
fn refinement_converges() {
    // the paper measured O(h^1.7) against a fine reference. Ours: second order inside, but the
    // natural boundary condition is imposed one node in (see energy docs), an O(h) local
    // error at the boundary (the paper's virtual-point scheme has the same), so the order lies
    // between 1 and 2; measured against the 121-node reference: 1.28 (16→31) and 1.63 (31→61),
    // the second biased up by the reference's own error. A first-order scheme would give ≤ 1.
    let eval: Vec<[f64; 2]> = (0..5)
        .flat_map(|i| (0..5).map(move |j| [0.1 + 0.2 * i as f64, 0.1 + 0.2 * j as f64]))
        .collect();
    let values = |n: usize| {
        let (_, s) = four_markers(n, StepModel::Newton);
        eval.iter().map(|x| s.eval(x).unwrap()).collect::<Vec<_>>()
    };
    let reference = values(121);
    let errs: Vec<f64> = [16usize, 31, 61]
        .iter()
        .map(|&n| {
            values(n)
                .iter()
                .zip(&reference)
                .map(|(a, b)| (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max))
                .fold(0.0, f64::max)
        })
        .collect();
    println!("refinement errors {errs:?}");
    let order1 = (errs[0] / errs[1]).log2();
    let order2 = (errs[1] / errs[2]).log2();
    assert!(
        order1 > 1.2 && order2 > 1.4,
        "orders {order1} {order2} from {errs:?}"
    );
}

#[test]
fn single_marker_gives_a_constant_map() {
    let y = [0.0, 0.6, -0.8];
    let spline = Problem::new(
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [9, 7]).unwrap(),
        Sphere::new(2),
    )
    .sample([0.3, 0.6], y)
    .fit()
    .unwrap();
    // any geodesic map through y has zero objective; the step regulariser picks the constant,
    // resolving that free direction to about 1e-8 (solver docs: FIRST_STEP_RIDGE)
    for v in spline.grid_values().chunks(3) {
        for i in 0..3 {
            assert!((v[i] - y[i]).abs() < 1e-7, "{v:?}");
        }
    }
}

#[test]
fn antipodal_consecutive_markers_still_give_a_valid_spline() {
    // no unique geodesic between them. The paper's stencil vanishes on the step to the
    // antipode, which fits both markers exactly at energy 0: that result is a point of N, never
    // NaN, but it is reported `unresolved`, not converged. Log-map differences charge the step
    // and converge to a half great circle (see the `jumps` tests).
    for (differences, stop) in [
        (eells::Differences::Embedded, eells::StopReason::Unresolved),
        (eells::Differences::LogMap, eells::StopReason::Tolerance),
    ] {
        let spline = Problem::new(Grid::interval(0.0, 1.0, 51).unwrap(), Sphere::new(2))
            .differences(differences)
            .sample([0.3], [1.0, 0.0, 0.0])
            .sample([0.7], [-1.0, 0.0, 0.0])
            .fit()
            .unwrap();
        assert!(spline.grid_values().iter().all(|v| v.is_finite()));
        assert!(max_distance_from_manifold(&spline) < 1e-12);
        assert_eq!(
            spline.report().stop,
            stop,
            "{differences:?}: {:?}",
            spline.report()
        );
    }
}

#[test]
fn coarse_to_fine_start_reaches_the_same_minimiser() {
    // 105 × 105 nodes > COARSE_TO_FINE_NODES: Init::Auto starts from the 53 × 53 solution
    let auto = four_markers(105, StepModel::Newton).1;
    let r = auto.report();
    assert!(r.coarse_iterations > 0, "no coarse start: {r:?}");
    assert!(r.iterations <= 3, "{} fine Newton steps", r.iterations);
    let free = four_markers_with(
        105,
        SolverOptions {
            init: eells::Init::FreeSolution,
            ..Default::default()
        },
    )
    .1;
    assert!((free.report().objective - r.objective).abs() < 1e-10 * r.objective);
    let worst = free
        .grid_values()
        .iter()
        .zip(auto.grid_values())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "{worst}");
}
