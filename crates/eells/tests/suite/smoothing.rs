//! The smoothing control: GCV against scipy, the scale-free λ, exact interpolation, sample
//! weights, the grid chosen from the data, and their errors.

use eells::manifold::testing::{random_rotation, Rng};
use eells::manifold::{Euclidean, Sphere, SO3 as So3};
use eells::{Error, Grid, Manifold, Problem, Sample, Smoothing, Spline};
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    cases: Vec<GcvCase>,
}

#[derive(Deserialize)]
struct GcvCase {
    name: String,
    x: Vec<f64>,
    y: Vec<f64>,
    w: Vec<f64>,
    lam: f64,
    fit_y: Vec<f64>,
    eval_x: Vec<f64>,
    eval_y: Vec<f64>,
}

/// `base` followed by the rotation of scaled axis `omega` (in the body frame).
fn compose(base: &[f64], omega: [f64; 3]) -> Vec<f64> {
    So3::entries(&(So3::matrix(base) * So3::matrix(&So3::from_scaled_axis(omega)))).to_vec()
}

/// The largest geodesic distance between the two splines' values at `points`.
fn max_distance(
    a: &Spline,
    b: &Spline,
    points: &[Vec<f64>],
    map: impl Fn(&[f64]) -> Vec<f64>,
) -> f64 {
    let man = a.manifold();
    points
        .iter()
        .map(|x| {
            let ya = a.eval_embedded(x).unwrap();
            let yb = b.eval_embedded(&map(x)).unwrap();
            man.dist2(&ya, &yb).sqrt()
        })
        .fold(0.0, f64::max)
}

/// GCV on R¹ chooses what scipy's `make_smoothing_spline(x, y, w, lam=None)` chooses: fitted
/// values within 1 % of the data's range (the bound; the discretisation error of 2001
/// nodes is far below it, so what remains is where each finds the flat minimum of V). λ itself
/// is compared through scipy's lam = λ·W·L³.
#[test]
fn gcv_on_the_line_matches_scipy() {
    let fixture: Fixture =
        serde_json::from_str(include_str!("../fixtures/gcv_1d.json")).expect("fixture parses");
    for case in fixture.cases {
        let (lo, hi) = (case.x[0], case.x[case.x.len() - 1]);
        let mut problem = Problem::new(Grid::interval(lo, hi, 2001).unwrap(), Euclidean::new(1))
            .smoothing(Smoothing::Auto);
        for ((x, y), w) in case.x.iter().zip(&case.y).zip(&case.w) {
            problem = problem.weighted_sample([*x], [*y], *w);
        }
        let spline = problem.fit().unwrap();
        let range = case.y.iter().fold(f64::NEG_INFINITY, |a, &v| a.max(v))
            - case.y.iter().fold(f64::INFINITY, |a, &v| a.min(v));
        let mut worst = 0.0f64;
        for (x, f) in case
            .x
            .iter()
            .zip(&case.fit_y)
            .chain(case.eval_x.iter().zip(&case.eval_y))
        {
            worst = worst.max((spline.eval(&[*x]).unwrap()[0] - f).abs() / range);
        }
        let s = spline.smoothing();
        let total: f64 = case.w.iter().sum();
        let lam = s.lambda * total * (hi - lo).powi(3);
        eprintln!(
            "{}: |f − scipy| ≤ {worst:.2e} of the range; lam {lam:.4e} vs scipy {:.4e}; edf {:.2}; \
             {} fits",
            case.name, case.lam, s.edf, s.fits
        );
        assert!(worst < 0.01, "{}: {worst}", case.name);
        assert!(s.gcv.is_some() && s.fits <= 13, "{}: {s:?}", case.name);
        assert!(spline.report().converged());
    }
}

/// Random points on S² near a great circle, with noise.
fn sphere_keys(rng: &mut Rng, n: usize, noise: f64) -> Vec<(f64, Vec<f64>)> {
    (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5 * rng.uniform()) / n as f64;
            let (a, b) = (3.0 * t, 0.4 * (5.0 * t).sin());
            let y = [
                a.cos() * b.cos() + noise * rng.normal(),
                a.sin() * b.cos() + noise * rng.normal(),
                b.sin() + noise * rng.normal(),
            ];
            let r = (y.iter().map(|v| v * v).sum::<f64>()).sqrt();
            (t, y.iter().map(|v| v / r).collect())
        })
        .collect()
}

/// t → a·t + b leaves the spline of a fixed λ unchanged (to 1e-6 relative: the Newton
/// tolerance is 1e-10 of the gradient, so the fits agree far better than that), for a = 1e-3
/// and 1e3 and for an interval and a rectangle.
#[test]
fn lambda_is_invariant_under_affine_changes_of_the_domain() {
    let mut rng = Rng::new(11);
    let keys = sphere_keys(&mut rng, 25, 0.05);
    let fit = |a: f64, b: f64| {
        let grid = Grid::interval(a * -0.1 + b, a * 1.1 + b, 241).unwrap();
        let mut p = Problem::new(grid, Sphere::new(2)).smoothing(Smoothing::Lambda(1e-4));
        for (t, y) in &keys {
            p = p.sample([a * t + b], y);
        }
        p.fit().unwrap()
    };
    let reference = fit(1.0, 0.0);
    let points: Vec<Vec<f64>> = (0..=100)
        .map(|k| vec![-0.1 + 1.2 * k as f64 / 100.0])
        .collect();
    for (a, b) in [(1e-3, 5.0), (1e3, -2e3)] {
        let other = fit(a, b);
        let d = max_distance(&reference, &other, &points, |x| vec![a * x[0] + b]);
        assert!(d < 1e-6, "a = {a}: {d}");
        let ratio = other.smoothing().weight / reference.smoothing().weight;
        assert!(
            (ratio * a.powi(3) - 1.0).abs() < 1e-9,
            "a = {a}: C ratio {ratio}"
        );
    }
    // a rectangle → R²: the energy of order 2 on a 2-D domain scales by a^(−2)
    let fit2 = |a: f64| {
        let grid = Grid::rectangle([0.0, 0.0], [a, a], [21, 21]).unwrap();
        let mut p = Problem::new(grid, Euclidean::new(1)).smoothing(Smoothing::Lambda(1e-3));
        let mut r = Rng::new(3);
        for _ in 0..30 {
            let (u, v) = (r.uniform(), r.uniform());
            p = p.sample([a * u, a * v], [(3.0 * u).sin() + v + 0.1 * r.normal()]);
        }
        p.fit().unwrap()
    };
    let (one, big) = (fit2(1.0), fit2(1e3));
    let pts: Vec<Vec<f64>> = (0..=10)
        .flat_map(|i| (0..=10).map(move |j| vec![i as f64 / 10.0, j as f64 / 10.0]))
        .collect();
    let d = max_distance(&one, &big, &pts, |x| vec![1e3 * x[0], 1e3 * x[1]]);
    assert!(d < 1e-6, "rectangle: {d}");
}

/// Refining the grid at fixed λ converges (λ means the same on every grid): the change from
/// 201 to 401 nodes is about 4× the change from 401 to 801 (second order), and small.
#[test]
fn lambda_means_the_same_on_every_grid() {
    let mut rng = Rng::new(5);
    let keys = sphere_keys(&mut rng, 20, 0.05);
    let fit = |n: usize| {
        let mut p = Problem::new(Grid::interval(0.0, 1.0, n).unwrap(), Sphere::new(2))
            .smoothing(Smoothing::Lambda(1e-5));
        for (t, y) in &keys {
            p = p.sample([*t], y);
        }
        p.fit().unwrap()
    };
    let (a, b, c) = (fit(201), fit(401), fit(801));
    let pts: Vec<Vec<f64>> = (0..=50).map(|k| vec![k as f64 / 50.0]).collect();
    let (d1, d2) = (
        max_distance(&a, &c, &pts, |x| x.to_vec()),
        max_distance(&b, &c, &pts, |x| x.to_vec()),
    );
    assert!(d1 < 1e-3 && d2 < d1 / 2.5, "{d1} {d2}");
}

/// Interpolation passes through every datum to 1e-8 on R³, S² and SO(3), with data of very
/// different sizes and densities, whatever the time unit.
#[test]
fn interpolation_meets_every_datum() {
    let mut rng = Rng::new(7);
    let check = |spline: &Spline, samples: &[Sample]| {
        let man = spline.manifold();
        for s in samples {
            let mut y = vec![0.0; man.ambient_dim()];
            man.from_natural(&s.y, &mut y).unwrap();
            let f = spline.eval_embedded(&s.x).unwrap();
            let size = y.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            let d = man.dist2(&f, &y).sqrt() / size;
            assert!(d <= 1e-8, "{}: {d} at {:?}", man.name(), s.x);
        }
        let r = spline.smoothing();
        assert!(r.max_residual <= 1e-8 && r.fits <= 6, "{r:?}");
        assert!(spline.warnings().is_empty(), "{:?}", spline.warnings());
    };
    // R³ in kilometres over milliseconds
    let samples: Vec<Sample> = (0..40)
        .map(|i| {
            let t = 1e-3 * (i as f64 + 0.3 * rng.uniform());
            Sample::new([t], [1e3 * rng.normal(), 5e2 * rng.normal(), rng.normal()])
        })
        .collect();
    let p = Problem::new(
        Grid::interval(-1e-3, 41e-3, 400).unwrap(),
        Euclidean::new(3),
    )
    .smoothing(Smoothing::Interpolate)
    .samples(samples.clone());
    check(&p.fit().unwrap(), &samples);
    // S²: 60 keys over 75 s
    let samples: Vec<Sample> = sphere_keys(&mut rng, 60, 0.2)
        .into_iter()
        .map(|(t, y)| Sample::new([75.0 * t], y))
        .collect();
    let p = Problem::new(Grid::interval(-5.0, 80.0, 1000).unwrap(), Sphere::new(2))
        .smoothing(Smoothing::Interpolate)
        .samples(samples.clone());
    check(&p.fit().unwrap(), &samples);
    // SO(3): 30 rotations, 30° apart on average
    let mut r = random_rotation(&mut rng);
    let samples: Vec<Sample> = (0..30)
        .map(|i| {
            r = compose(
                &r,
                [0.4 * rng.normal(), 0.4 * rng.normal(), 0.4 * rng.normal()],
            );
            Sample::new([i as f64], r.clone())
        })
        .collect();
    let p = Problem::new(Grid::interval(-2.0, 31.0, 400).unwrap(), So3::new())
        .smoothing(Smoothing::Interpolate)
        .samples(samples.clone());
    check(&p.fit().unwrap(), &samples);
}

/// Two data at one point that disagree cannot both be interpolated: an error naming both;
/// data that agree are accepted.
#[test]
fn interpolation_refuses_conflicting_data_at_one_point() {
    let grid = Grid::interval(0.0, 1.0, 51).unwrap();
    let p = Problem::new(grid, Sphere::new(2))
        .smoothing(Smoothing::Interpolate)
        .sample([0.2], [1.0, 0.0, 0.0])
        .sample([0.5], [0.0, 1.0, 0.0])
        .sample([0.5], [0.0, 0.0, 1.0]);
    let e = p.fit().unwrap_err().to_string();
    assert!(
        e.starts_with("data[2].y: samples 1 and 2 are at the same point"),
        "{e}"
    );
    let p = p
        .sample([0.5], [0.0, 0.0, 1.0])
        .smoothing(Smoothing::Lambda(1e-3));
    assert!(p.fit().is_ok(), "smoothing accepts them");
}

/// w = 0 is the sample dropped; w = 2 is the sample given twice (exactly, on R^p and N).
#[test]
fn sample_weights_are_repeated_samples() {
    let grid = Grid::interval(0.0, 1.0, 101).unwrap();
    let mut rng = Rng::new(9);
    let keys = sphere_keys(&mut rng, 12, 0.05);
    let base = || {
        let mut p = Problem::new(grid.clone(), Sphere::new(2)).weight(1e4);
        for (t, y) in &keys {
            p = p.sample([*t], y);
        }
        p
    };
    let pts: Vec<Vec<f64>> = (0..=50).map(|k| vec![k as f64 / 50.0]).collect();
    let extra = [0.0, 0.0, 1.0];
    let dropped = base().fit().unwrap();
    let zero = base().weighted_sample([0.45], extra, 0.0).fit().unwrap();
    assert!(max_distance(&dropped, &zero, &pts, |x| x.to_vec()) < 1e-9);
    let twice = base()
        .sample([0.45], extra)
        .sample([0.45], extra)
        .fit()
        .unwrap();
    let double = base().weighted_sample([0.45], extra, 2.0).fit().unwrap();
    assert!(max_distance(&twice, &double, &pts, |x| x.to_vec()) < 1e-8);
    assert!(max_distance(&dropped, &double, &pts, |x| x.to_vec()) > 1e-2);
}

/// GCV on noisy rotations lands near the best λ of a sweep against the truth.
#[test]
fn gcv_on_noisy_rotations_is_near_the_best_lambda() {
    let mut rng = Rng::new(21);
    let n = 120;
    let truth = |t: f64| So3::from_scaled_axis([2.0 * t, (4.0 * t).sin(), 0.5 * t * t]).to_vec();
    let noise = 3f64.to_radians() / 3f64.sqrt();
    let samples: Vec<Sample> = (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64 * 2.0;
            let y = compose(
                &truth(t),
                [
                    noise * rng.normal(),
                    noise * rng.normal(),
                    noise * rng.normal(),
                ],
            );
            Sample::new([t], y)
        })
        .collect();
    let problem = |s: Smoothing| {
        Problem::new(Grid::interval(0.0, 2.0, 481).unwrap(), So3::new())
            .smoothing(s)
            .samples(samples.clone())
            .fit()
            .unwrap()
    };
    let man = So3::new();
    let error = |spline: &Spline| {
        let mut sum = 0.0f64;
        for k in 0..=200 {
            let t = 2.0 * k as f64 / 200.0;
            sum += man.dist2(&spline.eval_embedded(&[t]).unwrap(), &truth(t));
        }
        (sum / 201.0).sqrt().to_degrees()
    };
    let auto = problem(Smoothing::Auto);
    let sweep: Vec<(f64, f64)> = [1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3]
        .iter()
        .map(|&l| (l, error(&problem(Smoothing::Lambda(l)))))
        .collect();
    let best = sweep.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    let e = error(&auto);
    eprintln!(
        "auto: {e:.3}° (λ {:.2e}); sweep {sweep:?}",
        auto.smoothing().lambda
    );
    assert!(e < 1.3 * best, "auto {e}° vs best {best}°");
    assert!(auto.smoothing().trace_estimated);
}

/// The grid from the data: at least 3 nodes per gap in 1-D, and the estimated discretisation
/// error reported and within its target.
#[test]
fn grid_from_data_resolves_the_data() {
    let mut rng = Rng::new(4);
    let keys = sphere_keys(&mut rng, 30, 0.0);
    let mut p = Problem::new(Grid::interval(-0.1, 1.1, 2).unwrap(), Sphere::new(2))
        .grid_from_data()
        .smoothing(Smoothing::Interpolate);
    for (t, y) in &keys {
        p = p.sample([*t], y);
    }
    let spline = p.fit().unwrap();
    let g = spline.grid_report();
    let gap = keys
        .windows(2)
        .map(|w| w[1].0 - w[0].0)
        .fold(f64::INFINITY, f64::min);
    let h = 1.2 / (g.points[0] - 1) as f64;
    assert!(g.from_data && h <= gap / 3.0 + 1e-12, "{g:?} gap {gap}");
    let (e, t) = (g.discretisation_error.unwrap(), g.target.unwrap());
    assert!(e <= t && t > 0.0, "{g:?}");
    assert!(spline.smoothing().max_residual <= 1e-8);
}

/// A grid coarser than the data is reported: a count and a warning.
#[test]
fn a_grid_coarser_than_the_data_is_reported() {
    let mut p = Problem::new(Grid::interval(0.0, 1.0, 5).unwrap(), Euclidean::new(1)).weight(10.0);
    for k in 0..20 {
        let t = k as f64 / 19.0;
        p = p.sample([t], [t * t]);
    }
    let spline = p.fit().unwrap();
    assert_eq!(spline.grid_report().crowded_cells, 4);
    assert!(spline
        .warnings()
        .iter()
        .any(|w| w.contains("coarser than the data")));
}

/// Every bad smoothing input is one typed error naming its field.
#[test]
fn bad_smoothing_inputs_are_errors() {
    let p = || {
        Problem::new(Grid::interval(0.0, 1.0, 11).unwrap(), Euclidean::new(1))
            .sample([0.2], [1.0])
            .sample([0.7], [2.0])
    };
    let msg = |e: Error| e.to_string();
    for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = msg(p().smoothing(Smoothing::Lambda(l)).fit().unwrap_err());
        assert!(
            e.starts_with("smoothing: λ must be a positive finite number"),
            "{e}"
        );
    }
    let e = msg(p()
        .weight(10.0)
        .smoothing(Smoothing::Auto)
        .fit()
        .unwrap_err());
    assert_eq!(
        e,
        "smoothing: give either a weight C or a smoothing, not both"
    );
    for w in [-1.0, f64::NAN] {
        let e = msg(p().weighted_sample([0.5], [0.0], w).fit().unwrap_err());
        assert!(
            e.starts_with("data[2].w: must be a finite number ≥ 0"),
            "{e}"
        );
    }
    let zero = Problem::new(Grid::interval(0.0, 1.0, 11).unwrap(), Euclidean::new(1))
        .weighted_sample([0.5], [0.0], 0.0);
    assert!(msg(zero.fit().unwrap_err()).starts_with("data: every sample has weight 0"));
}
