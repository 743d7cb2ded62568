//! The C² evaluator ([`Spline::eval`], [`Spline::derivative`]): convergence to the continuous
//! spline (scipy's natural smoothing spline on R¹), analytic derivatives against differences
//! on S², SO(3), circles and rectangles, refinement orders, equivariance, the geodesic
//! continuation beyond an interval's ends, the interpolation contract, and bad input.

use eells::manifold::{Circle, Euclidean, Sphere, SO3};
use eells::{Error, Grid, Manifold, Problem, Smoothing, Spline, INTERPOLATION_TOLERANCE};
use serde::Deserialize;

use super::common::{rotate, rotation};

#[derive(Deserialize)]
struct Fixture {
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    lo: f64,
    hi: f64,
    weight: f64,
    x: Vec<f64>,
    y: Vec<f64>,
    eval_x: Vec<f64>,
    value: Vec<f64>,
    first: Vec<f64>,
    second: Vec<f64>,
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn norm(a: &[f64]) -> f64 {
    a.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Least-squares slope of log(err) against log(h): the observed order.
fn observed_order(h: &[f64], err: &[f64]) -> f64 {
    let xs: Vec<f64> = h.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = err.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    sxy / xs.iter().map(|x| (x - mx) * (x - mx)).sum::<f64>()
}

/// Errors of value, first and second derivative against the fixture, relative to the largest
/// |value|, |first|, |second| of the reference.
fn scipy_errors(case: &Case, points: usize) -> [f64; 3] {
    let grid = Grid::interval(case.lo, case.hi, points).unwrap();
    let mut problem = Problem::new(grid, Euclidean::new(1)).weight(case.weight);
    for (x, y) in case.x.iter().zip(&case.y) {
        problem = problem.sample([*x], [*y]);
    }
    let s = problem.fit().unwrap();
    let scale = |v: &[f64]| v.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let refs = [&case.value, &case.first, &case.second];
    let mut out = [0.0f64; 3];
    for (k, &t) in case.eval_x.iter().enumerate() {
        let got = [
            s.eval(&[t]).unwrap()[0],
            s.derivative(&[t], &[1]).unwrap()[0],
            s.derivative(&[t], &[2]).unwrap()[0],
        ];
        for o in 0..3 {
            out[o] = out[o].max((got[o] - refs[o][k]).abs() / scale(refs[o]));
        }
    }
    out
}

#[test]
fn derivatives_converge_to_scipys_smoothing_spline() {
    // `scripts/scipy_derivative_fixtures.py`: make_smoothing_spline(x, y, lam = 1/C) and its
    // derivative(), continued linearly beyond the data and beyond the domain. The grid
    // solution converges at O(h²); the cubic through it adds O(h⁴) to values, and its
    // derivatives follow the grid values' error, so values and first derivatives converge at
    // second order. The continuous spline's f''' jumps at every datum, which the cubic's
    // moments (hat-weighted averages of f'') smear over one cell: second derivatives converge
    // at first order there.
    let text = include_str!("../fixtures/smoothing_spline_derivatives_1d.json");
    let fixture: Fixture = serde_json::from_str(text).unwrap();
    let sizes = [101usize, 201, 401, 801, 1601];
    for case in &fixture.cases {
        let errs: Vec<[f64; 3]> = sizes.iter().map(|&n| scipy_errors(case, n)).collect();
        let h: Vec<f64> = sizes.iter().map(|&n| 1.0 / (n - 1) as f64).collect();
        let orders: Vec<f64> = (0..3)
            .map(|o| observed_order(&h, &errs.iter().map(|e| e[o]).collect::<Vec<_>>()))
            .collect();
        println!("{}: errors {errs:?}, orders {orders:.2?}", case.name);
        assert!(orders[0] > 1.6, "{}: value order {}", case.name, orders[0]);
        assert!(
            orders[1] > 1.6,
            "{}: first-derivative order {}",
            case.name,
            orders[1]
        );
        assert!(
            orders[2] > 0.8,
            "{}: second-derivative order {}",
            case.name,
            orders[2]
        );
        let last = errs[sizes.len() - 1];
        // at 1601 nodes (measured: 1.0e-6 / 1.4e-6 / 2.8e-4 and 1.2e-5 / 1.1e-5 / 3.7e-3 on the
        // five times wider domain)
        assert!(
            last[0] < 3e-5 && last[1] < 3e-5 && last[2] < 1e-2,
            "{}: {last:?}",
            case.name
        );
    }
}

/// An interpolating fit through a few directions on S² on [0, 1].
fn sphere_curve(points: usize) -> Spline {
    let keys: [(f64, [f64; 3]); 4] = [
        (0.1, [1.0, 0.0, 0.0]),
        (0.4, [0.0, 1.0, 0.0]),
        (0.65, [0.0, 0.6, 0.8]),
        (0.9, [-0.6, 0.0, 0.8]),
    ];
    let mut p = Problem::new(Grid::interval(0.0, 1.0, points).unwrap(), Sphere::new(2))
        .smoothing(Smoothing::Interpolate);
    for (t, y) in keys {
        p = p.sample([t], y);
    }
    p.fit().unwrap()
}

/// Central differences of t ↦ f(t) (step δ).
fn central(f: impl Fn(f64) -> Vec<f64>, t: f64, d: f64) -> Vec<f64> {
    let (a, b) = (f(t - d), f(t + d));
    a.iter().zip(&b).map(|(a, b)| (b - a) / (2.0 * d)).collect()
}

/// First derivatives against central differences of `eval`, second derivatives against
/// central differences of the first. With δ = 1e-5 the truncation is δ²|y'''|/6 ≈ 1e-9 of a
/// third derivative of size ≤ 100 (measured ≈ 400 on the sphere curve: 7e-9) and the
/// round-off 1e-16/δ ≈ 1e-11: 1e-6 relative to the derivative's size leaves a margin of
/// 100 and still catches any wrong term of a closed form (an O(1) error). The cubic's third
/// derivative jumps at the nodes, so a difference of y' centred *on* a node is off by
/// δ/4 times the jump (measured 7e-5): the times are kept off the nodes. `natural` compares
/// the natural-coordinate derivatives.
fn check_against_differences(s: &Spline, times: &[f64], natural: bool) {
    let d = 1e-5;
    let value = |t: f64| {
        if natural {
            s.eval(&[t]).unwrap()
        } else {
            s.eval_embedded(&[t]).unwrap()
        }
    };
    let deriv = |t: f64, k: usize| {
        if natural {
            s.derivative(&[t], &[k]).unwrap()
        } else {
            s.derivative_embedded(&[t], &[k]).unwrap()
        }
    };
    for &t in times {
        let v = deriv(t, 1);
        let fd = central(value, t, d);
        assert!(
            max_diff(&v, &fd) < 1e-6 * norm(&v).max(1.0),
            "t = {t}: {v:?} vs {fd:?}"
        );
        let a = deriv(t, 2);
        let fd = central(|t| deriv(t, 1), t, d);
        assert!(
            max_diff(&a, &fd) < 1e-6 * norm(&a).max(1.0),
            "t = {t}: {a:?} vs {fd:?}"
        );
    }
}

#[test]
fn sphere_derivatives_match_differences_and_are_tangent() {
    let s = sphere_curve(101);
    // inside, at a node, at a key, near the ends and beyond them
    let times = [0.013, 0.2537, 0.4049, 0.5021, 0.777, 0.995, 1.2, -0.3];
    check_against_differences(&s, &times, false);
    check_against_differences(&s, &times, true);
    for t in times {
        let (y, v) = (s.eval(&[t]).unwrap(), s.derivative(&[t], &[1]).unwrap());
        let dot: f64 = y.iter().zip(&v).map(|(a, b)| a * b).sum();
        assert!(
            dot.abs() < 1e-12 * norm(&v).max(1.0),
            "t = {t}: y·ẏ = {dot}"
        );
    }
}

/// An interpolating rotation path through four key rotations.
fn rotation_path(points: usize) -> Spline {
    let keys = [
        (0.0, SO3::from_scaled_axis([0.0, 0.0, 0.0])),
        (0.3, SO3::from_scaled_axis([0.4, -0.2, 0.9])),
        (0.7, SO3::from_scaled_axis([1.2, 0.5, 0.1])),
        (1.0, SO3::from_scaled_axis([0.3, 1.4, -0.6])),
    ];
    let mut p = Problem::new(Grid::interval(0.0, 1.0, points).unwrap(), SO3)
        .smoothing(Smoothing::Interpolate);
    for (t, r) in keys {
        p = p.sample([t], r);
    }
    p.fit().unwrap()
}

#[test]
fn rotation_derivatives_match_differences() {
    let s = rotation_path(81);
    check_against_differences(&s, &[0.051, 0.3013, 0.41, 0.66, 0.99, 1.15, -0.2], true);
    // R'ᵀR is skew: the velocity is tangent at R
    for t in [0.2, 0.8] {
        let r = SO3::matrix(&s.eval(&[t]).unwrap());
        let dr = SO3::matrix(&s.derivative(&[t], &[1]).unwrap());
        let w = r.transpose() * dr;
        assert!((w + w.transpose()).abs().max() < 1e-12 * w.abs().max());
    }
}

#[test]
fn circle_angle_rates_are_derivatives_of_the_angle() {
    // angles that wind past ±π: the rates are those of the continuous angle
    let mut p = Problem::new(Grid::interval(0.0, 1.0, 61).unwrap(), Circle::new())
        .smoothing(Smoothing::Interpolate);
    for (t, a) in [(0.0, 2.5), (0.4, 3.4), (0.7, 4.4), (1.0, 4.0)] {
        p = p.sample([t], [a]);
    }
    let s = p.fit().unwrap();
    let d = 1e-5;
    let unwrapped = |t: f64, reference: f64| {
        let a = s.eval(&[t]).unwrap()[0];
        let tau = 2.0 * std::f64::consts::PI;
        a - tau * ((a - reference) / tau).round()
    };
    for t in [0.1, 0.38, 0.55, 0.9] {
        let a0 = s.eval(&[t]).unwrap()[0];
        let fd = (unwrapped(t + d, a0) - unwrapped(t - d, a0)) / (2.0 * d);
        let rate = s.derivative(&[t], &[1]).unwrap()[0];
        assert!(
            (rate - fd).abs() < 1e-6 * rate.abs().max(1.0),
            "{t}: {rate} vs {fd}"
        );
        let fd2 = (unwrapped(t + d, a0) - 2.0 * a0 + unwrapped(t - d, a0)) / (d * d);
        let acc = s.derivative(&[t], &[2]).unwrap()[0];
        // second differences of values: round-off 1e-16/δ² = 1e-6, truncation ≲ 1e-8
        assert!(
            (acc - fd2).abs() < 1e-4 * acc.abs().max(1.0),
            "{t}: {acc} vs {fd2}"
        );
    }
}

#[test]
fn rectangle_partials_match_differences() {
    // S²-valued on a rectangle: ∂x, ∂y, ∂x², ∂x∂y, ∂y² against central differences
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 2.0], [9, 13]).unwrap();
    let mut p = Problem::new(grid, Sphere::new(2)).weight(100.0);
    for (x, y) in [
        ([0.1, 0.2], [1.0, 0.0, 0.0]),
        ([0.9, 0.3], [0.0, 1.0, 0.0]),
        ([0.5, 1.5], [0.0, 0.0, 1.0]),
        ([0.2, 1.9], [0.6, 0.0, 0.8]),
    ] {
        p = p.sample(x, y);
    }
    let s = p.fit().unwrap();
    let d = 1e-5;
    let at = [0.37, 0.81];
    let shifted = |a: usize, t: f64| {
        let mut x = at;
        x[a] += t;
        x
    };
    for a in 0..2 {
        let mut nu = [0, 0];
        nu[a] = 1;
        let v = s.derivative(&at, &nu).unwrap();
        let fd = central(|t| s.eval(&shifted(a, t)).unwrap(), 0.0, d);
        assert!(
            max_diff(&v, &fd) < 1e-6 * norm(&v).max(1.0),
            "∂{a}: {v:?} {fd:?}"
        );
        for b in 0..2 {
            let mut nu2 = nu;
            nu2[b] += 1;
            let w = s.derivative(&at, &nu2).unwrap();
            let fd = central(|t| s.derivative(&shifted(b, t), &nu).unwrap(), 0.0, d);
            assert!(
                max_diff(&w, &fd) < 1e-6 * norm(&w).max(1.0),
                "{nu2:?}: {w:?} {fd:?}"
            );
        }
    }
    // outside a rectangle is an error naming the coordinate
    let e = s.eval(&[0.5, 2.1]).unwrap_err();
    assert!(e.to_string().starts_with("x[1]:"), "{e}");
}

#[test]
fn sphere_derivatives_converge_under_refinement() {
    // keys at nodes of every grid (multiples of 1/20), so that the data's positions inside
    // their cells add no oscillation; the order is measured from successive differences
    // d_n − d_{2n}. Values and velocities converge at second order (measured 2.00, 2.01);
    // accelerations at first order (measured 0.96): the continuous spline's third
    // derivative jumps at each datum, and the cubic's moments average y'' over a cell there.
    let keys: [(f64, [f64; 3]); 3] = [
        (0.1, [1.0, 0.0, 0.0]),
        (0.5, [0.0, 1.0, 0.0]),
        (0.85, [0.0, 0.6, 0.8]),
    ];
    let fits: Vec<Spline> = [21usize, 41, 81, 161, 321]
        .iter()
        .map(|&n| {
            let mut p =
                Problem::new(Grid::interval(0.0, 1.0, n).unwrap(), Sphere::new(2)).weight(1e3);
            for (t, y) in keys {
                p = p.sample([t], y);
            }
            p.fit().unwrap()
        })
        .collect();
    let times = [0.23, 0.5, 0.61, 0.95];
    for order in 0..3usize {
        let get = |s: &Spline, t: f64| match order {
            0 => s.eval(&[t]).unwrap(),
            k => s.derivative(&[t], &[k]).unwrap(),
        };
        let changes: Vec<f64> = fits
            .windows(2)
            .map(|w| {
                times
                    .iter()
                    .map(|&t| max_diff(&get(&w[0], t), &get(&w[1], t)))
                    .fold(0.0, f64::max)
            })
            .collect();
        let h: Vec<f64> = [20.0, 40.0, 80.0, 160.0].iter().map(|n| 1.0 / n).collect();
        let p = observed_order(&h, &changes);
        println!("order {order}: changes {changes:?}, observed order {p:.2}");
        let expected = if order == 2 { 0.8 } else { 1.7 };
        assert!(p > expected, "derivative {order}: observed order {p}");
    }
}

#[test]
fn rotating_the_data_rotates_values_and_derivatives() {
    let r = rotation([0.3, -1.0, 0.5], 1.1);
    let keys: [(f64, [f64; 3]); 3] = [
        (0.1, [1.0, 0.0, 0.0]),
        (0.5, [0.0, 0.8, 0.6]),
        (0.9, [-0.6, 0.0, 0.8]),
    ];
    let fit = |rot: bool| {
        let mut p = Problem::new(Grid::interval(0.0, 1.0, 61).unwrap(), Sphere::new(2))
            .smoothing(Smoothing::Interpolate);
        for (t, y) in keys {
            p = p.sample([t], if rot { rotate(&r, &y) } else { y });
        }
        p.fit().unwrap()
    };
    let (a, b) = (fit(false), fit(true));
    // both fits converge to 1e-10 in the grid values; the evaluator is linear-then-projected,
    // so values and derivatives agree to a few 1e-10 times their size
    for t in [0.0, 0.3, 0.5, 0.77, 1.0, 1.3] {
        let (ya, yb) = (a.eval(&[t]).unwrap(), b.eval(&[t]).unwrap());
        assert!(max_diff(&rotate(&r, &ya), &yb) < 1e-8, "{t}");
        for k in [1, 2] {
            let (da, db) = (
                a.derivative(&[t], &[k]).unwrap(),
                b.derivative(&[t], &[k]).unwrap(),
            );
            assert!(
                max_diff(&rotate(&r, &da), &db) < 1e-8 * norm(&da).max(1.0),
                "{t} {k}"
            );
        }
    }
}

#[test]
fn beyond_the_ends_the_curve_is_a_geodesic_continuing_c1() {
    let s = sphere_curve(101);
    for (end, dir) in [(1.0, 1.0), (0.0, -1.0)] {
        let (y0, v0) = (s.eval(&[end]).unwrap(), s.derivative(&[end], &[1]).unwrap());
        // C¹: the one-sided velocities agree (inside the step is 1e-9, so the change is
        // 1e-9 |y''|)
        let inside = s.derivative(&[end - dir * 1e-9], &[1]).unwrap();
        let outside = s.derivative(&[end + dir * 1e-9], &[1]).unwrap();
        assert!(max_diff(&inside, &outside) < 1e-6, "{end}");
        for k in 1..6 {
            let t = end + dir * 0.1 * k as f64;
            let (y, v, a) = (
                s.eval(&[t]).unwrap(),
                s.derivative(&[t], &[1]).unwrap(),
                s.derivative(&[t], &[2]).unwrap(),
            );
            // constant speed, zero covariant acceleration (a is normal: a = −|v|² y)
            assert!((norm(&v) - norm(&v0)).abs() < 1e-12, "{t}");
            let along: f64 = a.iter().zip(&y).map(|(a, y)| a * y).sum();
            let tangential: Vec<f64> = a.iter().zip(&y).map(|(a, y)| a - along * y).collect();
            assert!(norm(&tangential) < 1e-12 * norm(&a).max(1.0), "{t}");
            // on the great circle through y0 along v0
            let (w, dt) = (norm(&v0), t - end);
            let want: Vec<f64> = (0..3)
                .map(|i| (w * dt).cos() * y0[i] + (w * dt).sin() / w * v0[i])
                .collect();
            assert!(max_diff(&y, &want) < 1e-12, "{t}");
        }
    }
    // SO(3): R(t) = R_e exp((t − 1) Ω_e) with R_e' = R_e Ω_e
    let r = rotation_path(61);
    let re = SO3::matrix(&r.eval(&[1.0]).unwrap());
    let om = re.transpose() * SO3::matrix(&r.derivative(&[1.0], &[1]).unwrap());
    let w = nalgebra::Vector3::new(om[(2, 1)], om[(0, 2)], om[(1, 0)]);
    let want = re * nalgebra::Rotation3::new(w * 0.4).into_inner();
    let got = SO3::matrix(&r.eval(&[1.4]).unwrap());
    assert!((got - want).abs().max() < 1e-12);
}

#[test]
fn interpolating_fits_meet_their_data_through_eval() {
    // keys between nodes, where the cubic alone would miss them by O(h²)
    let s = sphere_curve(41);
    let keys = [
        (0.1, [1.0, 0.0, 0.0]),
        (0.4, [0.0, 1.0, 0.0]),
        (0.65, [0.0, 0.6, 0.8]),
    ];
    for (t, y) in keys {
        let got = s.eval(&[t]).unwrap();
        assert!(max_diff(&got, &y) < INTERPOLATION_TOLERANCE, "{t}: {got:?}");
    }
    assert!(s.evaluator_deviation() < 1e-14);
    // on a circle domain (periodic): the correction is periodic too
    let mut p = Problem::new(Grid::circle(40).unwrap(), Euclidean::new(2))
        .smoothing(Smoothing::Interpolate);
    let data = [
        (0.013, [1.0, 0.2]),
        (0.33, [-0.4, 1.0]),
        (0.61, [0.3, -0.7]),
        (0.97, [0.9, 0.0]),
    ];
    for (t, y) in data {
        p = p.sample([t], y);
    }
    let c = p.fit().unwrap();
    for (t, y) in data {
        assert!(
            max_diff(&c.eval(&[t]).unwrap(), &y) < INTERPOLATION_TOLERANCE,
            "{t}"
        );
    }
    // periodic: any t wraps, values and derivatives alike
    assert!(max_diff(&c.eval(&[1.25]).unwrap(), &c.eval(&[0.25]).unwrap()) < 1e-14);
    assert!(
        max_diff(
            &c.derivative(&[-0.75], &[2]).unwrap(),
            &c.derivative(&[0.25], &[2]).unwrap()
        ) < 1e-10
    );
}

#[test]
fn rectangle_interpolation_reports_the_evaluators_distance_from_the_data() {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [7, 7]).unwrap();
    let mut p = Problem::new(grid, Euclidean::new(1)).smoothing(Smoothing::Interpolate);
    // not on one plane (the thin-plate spline of coplanar data is affine, which the cubic
    // reproduces exactly)
    let data = [
        ([0.13, 0.2], 1.0),
        ([0.71, 0.4], -1.0),
        ([0.4, 0.88], 2.0),
        ([0.55, 0.52], 0.0),
        ([0.9, 0.9], 1.5),
    ];
    for (x, y) in data {
        p = p.sample(x, [y]);
    }
    let s = p.fit().unwrap();
    // the multilinear interpolant meets the data, the cubic through the grid misses them
    let d = s.evaluator_deviation();
    println!("deviation of the C² evaluator on a 7 × 7 grid: {d:.3e}");
    let direct = data
        .iter()
        .map(|(x, y)| (s.eval(x).unwrap()[0] - y).abs() / f64::max(1.0, y.abs()))
        .fold(0.0, f64::max);
    assert!((d - direct).abs() < 1e-8, "{d} vs {direct}");
    assert!(d > INTERPOLATION_TOLERANCE);
    assert!(
        s.warnings().iter().any(|w| w.contains("C² evaluator")),
        "{:?}",
        s.warnings()
    );
}

#[test]
fn bad_evaluation_input_is_a_typed_error() {
    let s = sphere_curve(21);
    let field = |e: Error| e.to_string();
    assert!(field(s.eval(&[f64::NAN]).unwrap_err()).starts_with("x:"));
    assert!(field(s.eval(&[0.1, 0.2]).unwrap_err()).starts_with("x:"));
    assert!(field(s.derivative(&[0.5], &[0]).unwrap_err()).starts_with("nu:"));
    assert!(field(s.derivative(&[0.5], &[3]).unwrap_err()).starts_with("nu:"));
    assert!(field(s.derivative(&[0.5], &[1, 0]).unwrap_err()).starts_with("nu:"));
    assert!(field(s.derivative_embedded(&[f64::INFINITY], &[1]).unwrap_err()).starts_with("x:"));
    assert!(field(s.derivative(&[0.5], &[usize::MAX]).unwrap_err()).starts_with("nu:"));
    // the multilinear evaluator keeps its domain
    assert!(s.eval_multilinear(&[1.2]).is_err());
    assert!(s.eval(&[1.2]).is_ok());
    let m: &dyn Manifold = s.manifold();
    assert_eq!(s.derivative(&[0.3], &[2]).unwrap().len(), m.natural_dim());
}
