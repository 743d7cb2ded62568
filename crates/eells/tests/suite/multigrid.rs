//! The multigrid path (conjugate gradients preconditioned by a geometric multigrid cycle, no
//! factorisation of the finest grid) reaches the same minimiser as the direct path (a sparse
//! Cholesky factorisation of every Newton system, `LinearSolver::Direct` with
//! `FactorReuse::Never`): on S¹ with scattered data, S² with four markers, periodic domains,
//! a 1-D domain, a hue problem with an Appendix-D edge metric, and the same with log-map
//! second differences on the circle (the CLI's default for `decompress`). The hierarchies here are
//! forced down to 200 unknowns so that these mid-size problems get 2–4 coarse levels.

use crate::common;

use eells::domain::Axis;
use eells::manifold::{Circle, Sphere};
use eells::solver::Interpolation;
use eells::{
    Differences, FactorReuse, Grid, LinearSolver, Metric, MultigridOptions, Problem, Sample,
    SolverOptions,
};
use eells_apps::datasets::problems;

fn fit(p: Problem, (linear_solver, reuse): (LinearSolver, FactorReuse)) -> eells::Spline {
    p.options(SolverOptions {
        advanced: eells::AdvancedOptions::default()
            .with_linear_solver(linear_solver)
            .with_reuse_factorisation(reuse),
        ..Default::default()
    })
    .fit()
    .unwrap()
}

/// Both interpolations (linear: the default; cubic), hierarchies down to 200 unknowns, a new
/// hierarchy for every system; and linear with the hierarchy kept across Newton steps
/// (`FactorReuse::Auto`: only the finest level is updated after a full step; S¹ only).
fn multigrids() -> [(LinearSolver, FactorReuse); 3] {
    let mg = |interpolation| {
        LinearSolver::Multigrid(MultigridOptions {
            coarsest_unknowns: 200,
            interpolation,
            ..Default::default()
        })
    };
    [
        (mg(Interpolation::Linear), FactorReuse::Never),
        (mg(Interpolation::Cubic), FactorReuse::Never),
        (mg(Interpolation::Linear), FactorReuse::Auto),
    ]
}

/// The direct and every multigrid path reach the same minimiser (`common::assert_same_fit`), and
/// the multigrid result is stationary by finite differences.
fn same_minimiser(problem: Problem, weight: f64) -> Vec<eells::SolveReport> {
    let direct = fit(problem.clone(), (LinearSolver::Direct, FactorReuse::Never));
    let rd = direct.report();
    assert_eq!(rd.timings.linear_path.as_str(), "direct");
    multigrids()
        .into_iter()
        .map(|solver| {
            let mg = fit(problem.clone(), solver);
            let rm = mg.report();
            assert!(rd.converged() && rm.converged(), "{rd:?}\n{rm:?}");
            assert_eq!(rm.timings.linear_path.as_str(), "multigrid", "{:?}", rm.timings);
            assert!(rm.timings.multigrid_levels >= 2, "{:?}", rm.timings);
            assert_eq!(rm.timings.factor_nnz, 0, "the fine grid must not be factored");
            let d = common::assert_same_fit(&direct, &mg);
            // independent check of stationarity: finite-difference directional derivatives
            let g = common::relative_tangent_gradient(&mg, weight, 5);
            assert!(g < 1e-5, "relative directional derivative {g}");
            eprintln!(
                "{solver:?}: steps {} vs {}, cg per step {:?}, levels {}, coarsest {}, grids differ {d:.1e}",
                rd.iterations,
                rm.iterations,
                rm.timings.cg_per_step,
                rm.timings.multigrid_levels,
                rm.timings.multigrid_coarsest
            );
            rm.clone()
        })
        .collect()
}

#[test]
fn multigrid_reaches_the_direct_minimiser_on_a_hue_image() {
    // 90 × 70 → S¹ with 150 scattered data (large C at the data's cells)
    same_minimiser(problems::hue(90, 70, 150), 1e3);
}

#[test]
fn multigrid_reaches_the_direct_minimiser_on_a_sphere_square() {
    // 45² → S² with four markers (tangent dimension 2: 2 × 2 blocks in P and A_c)
    // few iterations per step: the cycle is a good preconditioner (on S² the hierarchy is
    // built afresh for every system even with FactorReuse::Auto)
    for r in same_minimiser(problems::square(45), 1e4) {
        let worst = r.timings.cg_per_step.iter().max().copied().unwrap_or(0);
        assert!(worst <= 40, "{:?}", r.timings.cg_per_step);
    }
}

/// Samples of a smooth map into S² on a domain with one periodic axis t ∈ [0, 1).
fn periodic_samples(n: usize) -> Vec<Sample> {
    (0..n)
        .map(|k| {
            let t = (k as f64 * 0.618_033_988_7).fract();
            let s = (k as f64 * 0.414_213_562_4).fract();
            let a = 2.0 * std::f64::consts::PI * t;
            let (z, r) = ((0.6 * s - 0.3).sin(), (0.6 * s - 0.3).cos());
            Sample {
                x: vec![t, s],
                y: vec![r * a.cos(), r * a.sin(), z],
                w: 1.0,
            }
        })
        .collect()
}

#[test]
fn multigrid_reaches_the_direct_minimiser_on_a_periodic_domain() {
    // cylinder: periodic axis of 49 nodes (odd: one short wrap-around gap on every level)
    // times an interval of 30 nodes (even: the last node kept), into S²
    let grid = Grid::new(vec![
        Axis {
            lo: 0.0,
            hi: 1.0,
            points: 49,
            periodic: true,
        },
        Axis {
            lo: 0.0,
            hi: 1.0,
            points: 30,
            periodic: false,
        },
    ])
    .unwrap();
    let p = Problem::new(grid, Sphere::new(2))
        .weight(1e3)
        .samples(periodic_samples(60));
    same_minimiser(p, 1e3);
}

#[test]
fn multigrid_reaches_the_direct_minimiser_on_a_circle_and_an_interval() {
    // 1-D domains: the circle (periodic, 400 nodes) and an interval (301 nodes) into S²
    let samples: Vec<Sample> = periodic_samples(12)
        .into_iter()
        .map(|s| Sample {
            x: vec![s.x[0]],
            y: s.y,
            w: s.w,
        })
        .collect();
    let circle = Problem::new(Grid::circle(400).unwrap(), Sphere::new(2))
        .weight(1e4)
        .samples(samples.clone());
    same_minimiser(circle, 1e4);
    let line = Problem::new(Grid::interval(0.0, 1.0, 301).unwrap(), Sphere::new(2))
        .weight(1e4)
        .samples(samples);
    same_minimiser(line, 1e4);
}

#[test]
fn multigrid_reaches_the_direct_minimiser_with_an_edge_metric() {
    // hue image with the Appendix-D metric: Ω = 1 except a vertical band of Ω = 1e5 (an
    // "edge" the spline may bend across cheaply... the coefficients jump by 1e5 across it)
    let (w, h) = (80, 60);
    let omega: Vec<f64> = (0..w * h)
        .map(|k| {
            let i = k % w;
            if (38..41).contains(&i) {
                1e5
            } else {
                1.0
            }
        })
        .collect();
    let p = problems::hue(w, h, 120).metric(Metric::from_values(omega).unwrap());
    same_minimiser(p, 1e3);
}

#[test]
fn multigrid_reaches_the_direct_minimiser_with_log_map_differences_and_an_edge_metric() {
    // what `eells decompress --method s1-edges` solves: the circle with log-map stencils
    // (Differences::LogMap, whose Newton matrix differs from the embedded one) and a band of
    // Ω = 1e4 across the image; angles 6x + 2 sin 3y handed over wrapped into (−π, π]
    let (w, h) = (80, 60);
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 0.75], [w, h]).unwrap();
    let omega: Vec<f64> = (0..w * h)
        .map(|k| {
            if (38..41).contains(&(k % w)) {
                1e4
            } else {
                1.0
            }
        })
        .collect();
    let mut state = 7u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let samples: Vec<Sample> = (0..150)
        .map(|_| {
            let (x, y) = (next(), 0.75 * next());
            let a = 6.0 * x + 2.0 * (3.0 * y).sin();
            Sample {
                x: vec![x, y],
                y: vec![a.sin().atan2(a.cos())],
                w: 1.0,
            }
        })
        .collect();
    let p = Problem::new(grid, Circle::new())
        .differences(Differences::LogMap)
        .metric(Metric::from_values(omega).unwrap())
        .weight(1e3)
        .samples(samples);
    same_minimiser(p, 1e3);
}

#[test]
fn multigrid_reaches_the_direct_minimiser_in_a_box() {
    // 10³ → S² with 40 scattered directions: the volume benchmark's field on a small box
    // (2 000 unknowns, coarsened to 5³ and 3³)
    same_minimiser(problems::volume_directions(10, 40), 1e3);
}
