//! The performance paths of the solver reach the same minimiser as the plain one: inexact
//! Newton steps preconditioned by an earlier factorisation, the coarse-to-fine start, and the
//! predicted-convergence stop. References are independent of those paths: a run that factors
//! every system (`FactorReuse::Never`), and the finite-difference stationarity measure of
//! `common::relative_tangent_gradient`.

use crate::common;

use eells::{AdvancedOptions, FactorReuse, Problem, SolverOptions};
use eells_apps::datasets::problems;

fn with_reuse(p: Problem, reuse: FactorReuse) -> eells::Spline {
    p.options(SolverOptions {
        advanced: AdvancedOptions::default().with_reuse_factorisation(reuse),
        ..Default::default()
    })
    .fit()
    .unwrap()
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The exact and the inexact path reach the same minimiser (`common::assert_same_fit`).
fn same_minimiser(problem: Problem, weight: f64) {
    let exact = with_reuse(problem.clone(), FactorReuse::Never);
    let inexact = with_reuse(problem, FactorReuse::Always);
    let (re, ri) = (exact.report(), inexact.report());
    assert!(re.converged() && ri.converged(), "{re:?}\n{ri:?}");
    assert_eq!(re.timings.inexact_steps, 0);
    assert!(
        ri.timings.inexact_steps > 0,
        "the inexact path was not exercised: {:?}",
        ri.timings
    );
    common::assert_same_fit(&exact, &inexact);
    // and it is as stationary as the direct result: the finite-difference measure (central
    // differences, step 1e-5, so itself accurate to ~1e-7 relative) must stay below 1e-5 and
    // within 2× + 1e-7 of the direct result's
    let gi = common::relative_tangent_gradient(&inexact, weight, 7);
    let ge = common::relative_tangent_gradient(&exact, weight, 7);
    eprintln!("relative directional derivatives: inexact {gi:.3e}, direct {ge:.3e}");
    assert!(
        gi < 1e-5 && gi <= 2.0 * ge + 1e-7,
        "inexact {gi}, direct {ge}"
    );
}

#[test]
fn inexact_steps_reach_the_direct_minimiser_on_a_sphere_square() {
    // 40² → S², four markers: coarse-to-fine start from 20², 10²
    same_minimiser(problems::square(40), 1e4);
}

#[test]
fn inexact_steps_reach_the_direct_minimiser_on_a_hue_image() {
    // 120 × 90 → S¹, 2 % of the pixels as data (216 scattered large-C terms)
    same_minimiser(problems::hue(120, 90, 216), 1e3);
}

#[test]
fn paper_problems_need_at_most_four_newton_steps() {
    // The paper's Sec. 4.5 sizes (it averaged 3.5 steps). Counted on the problem's own grid;
    // the coarse-to-fine start's steps on coarser grids are reported separately.
    for (name, p) in [
        ("line 105", problems::line(105)),
        ("square 11²", problems::square(11)),
        ("square 27²", problems::square(27)),
        ("square 52²", problems::square(52)),
        ("hue 133×100", problems::hue(133, 100, 266)),
    ] {
        let s = p.fit().unwrap();
        let r = s.report();
        assert!(r.converged(), "{name}: {r:?}");
        assert!(r.iterations <= 4, "{name}: {} steps", r.iterations);
    }
}

#[test]
fn predicted_stop_leaves_the_gradient_at_the_tolerance_level() {
    // The stop after two full Newton steps with quadratic contraction (predicted next change
    // below 1e-11) must return the point a run to a 1000× tighter tolerance reaches, to about
    // the tolerance 1e-10 (bound 1e-9: a margin of 10 over the tolerance, far below the last
    // measured change of ~1e-5 that the prediction extrapolates from).
    let p = problems::square(52);
    let s = p.fit().unwrap();
    let g = common::relative_tangent_gradient(&s, 1e4, 3);
    assert!(g < 1e-6, "relative directional derivative {g}");
    let tight = p
        .options(SolverOptions {
            tolerance: 1e-13,
            ..Default::default()
        })
        .fit()
        .unwrap();
    let d = max_rel_diff(s.grid_values(), tight.grid_values());
    assert!(
        d < 1e-9,
        "tolerance 1e-10 result is {d} away from the 1e-13 one"
    );
}

/// After a full Newton step the next system of a sphere square is solved with the previous
/// factorisation (`FactorReuse::Auto`), so the image grid is factored once. This needs tangent
/// bases that turn continuously with the iterate: the sphere's own (Householder) bases switch
/// where the largest coordinate of a point changes, which turned those nodes' rows of the
/// matrix and made the old factor useless (2 factorisations for 2 steps before the solver
/// aligned each basis with the previous iterate's).
#[test]
fn a_sphere_square_reuses_its_factorisation_across_newton_steps() {
    for n in [110, 160] {
        let spline = with_reuse(problems::square(n), FactorReuse::Auto);
        let r = spline.report();
        assert!(r.converged(), "{n}: {:?}", r.stop);
        assert!(r.iterations >= 2, "{n}: {} steps", r.iterations);
        assert_eq!(r.timings.factorisations, 1, "{n}: {:?}", r.timings);
        assert!(r.timings.inexact_steps >= 1, "{n}: {:?}", r.timings);
    }
}

/// The p components of a problem into R^p share one matrix: the first system of every
/// component after the first is solved with the first one's factorisation (`Solver::set_data`),
/// and gives the same values as factoring it again (the same factor, so to round-off of the
/// solve: 1e-12 relative).
#[test]
fn the_components_of_a_euclidean_problem_share_one_factorisation() {
    use eells::manifold::Euclidean;
    use eells::Grid;
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [30, 25]).unwrap();
    let mut problem = Problem::new(grid, Euclidean::new(3)).weight(1e3);
    for k in 0..40 {
        let (x, y) = ((k as f64 * 0.37).fract(), (k as f64 * 0.61).fract());
        problem = problem.sample([x, y], [x.sin(), y * y, (x + y).cos()]);
    }
    let fit = |reuse: FactorReuse| {
        problem
            .clone()
            .options(SolverOptions {
                advanced: AdvancedOptions::default().with_reuse_factorisation(reuse),
                max_iterations: 1,
                ..Default::default()
            })
            .fit()
            .unwrap()
    };
    let (shared, separate) = (fit(FactorReuse::Auto), fit(FactorReuse::Never));
    assert_eq!(shared.report().timings.factorisations, 1);
    assert_eq!(separate.report().timings.factorisations, 3);
    let scale = separate
        .grid_values()
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    let d = max_rel_diff(shared.grid_values(), separate.grid_values());
    assert!(d <= 1e-12 * scale, "grids differ by {d:e}");
}

/// On S¹ with log-map differences the Newton matrix is the free solution's (energy blocks
/// 2w c_α c_β, on-node data 2C), so the Newton iteration takes the free solution's
/// factorisation over (`Solver::adopt`) and the whole fit factors one matrix: the coarse start
/// is skipped and every step is a conjugate-gradient solve preconditioned by that factor. The
/// reference factors every system (`FactorReuse::Never`, which also restores the
/// coarse-to-fine start): the same minimiser to the tolerance (`common::assert_same_fit`).
#[test]
fn an_s1_log_map_fit_factors_one_matrix() {
    use eells::Differences;
    // 160 × 140 = 22 400 unknowns, 1.5 % of the nodes as data (off-node)
    let problem = problems::hue(160, 140, 340).differences(Differences::LogMap);
    let once = with_reuse(problem.clone(), FactorReuse::Auto);
    let every = with_reuse(problem, FactorReuse::Never);
    let (r1, rn) = (once.report(), every.report());
    assert!(r1.converged() && rn.converged(), "{r1:?}\n{rn:?}");
    assert_eq!(r1.timings.factorisations, 1, "{:?}", r1.timings);
    assert_eq!(r1.coarse_iterations, 0, "no coarse start");
    assert!(rn.coarse_iterations > 0, "the reference starts coarse");
    assert!(rn.timings.factorisations >= 2, "{:?}", rn.timings);
    common::assert_same_fit(&every, &once);
}

/// With log-map differences on S¹ the objective is quadratic in the angles while no
/// difference in a stencil crosses ±π and the data sit on grid nodes. A Newton step along the
/// exponential map (the angle moves by exactly the tangent coordinate) then lands on the
/// minimiser up to the bias of the first step's regulariser (λ = 1e-8 relative; the second
/// step moves 3e-8). Along the projection retraction the angle moves by atan of the step, and
/// the second step still moved 4e-4: the bound 1e-6 separates the two by a factor of 30 on
/// either side.
#[test]
fn a_quadratic_s1_log_map_fit_converges_in_one_newton_step() {
    use eells::manifold::Circle;
    use eells::{Differences, Grid};
    let (nx, ny) = (41, 31);
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 0.75], [nx, ny]).unwrap();
    let mut problem = Problem::new(grid, Circle::new())
        .weight(1e3)
        .differences(Differences::LogMap);
    // a smooth angle field that winds 1.5 times across the square, sampled at every 5th node
    for i in (0..nx).step_by(5) {
        for j in (0..ny).step_by(5) {
            let (x, y) = (
                i as f64 / (nx - 1) as f64,
                0.75 * j as f64 / (ny - 1) as f64,
            );
            let angle = 3.0 * std::f64::consts::PI * x + (2.0 * y).sin();
            problem = problem.sample([x, y], [angle]);
        }
    }
    let fit = problem.fit().unwrap();
    let r = fit.report();
    assert!(r.converged(), "{r:?}");
    assert!(r.iterations <= 2, "{} steps: {:?}", r.iterations, r.history);
    assert!(
        r.history.iter().skip(1).all(|h| h.max_change < 1e-6),
        "{:?}",
        r.history
    );
}
