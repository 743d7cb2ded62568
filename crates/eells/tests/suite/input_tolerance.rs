//! The input tolerance (decision 0025): values off N within 1e-2 are projected and reported,
//! further off (or beyond 1e-6 under `InputTolerance::Strict`) they are `Error::Invalid`
//! naming the sample; reflections are refused under either tolerance.

use eells::manifold::{Euclidean, Manifold, Product, Sphere, SO3};
use eells::{Error, Grid, InputTolerance, Problem, Smoothing};

fn line() -> Grid {
    Grid::interval(0.0, 1.0, 21).unwrap()
}

/// A unit vector of S² at angle `a` in the xy-plane, scaled to length 1 + `d`.
fn off_unit(a: f64, d: f64) -> [f64; 3] {
    [(1.0 + d) * a.cos(), (1.0 + d) * a.sin(), 0.0]
}

fn sphere_problem(deviations: &[f64]) -> Problem {
    let mut p = Problem::new(line(), Sphere::new(2)).smoothing(Smoothing::Interpolate);
    for (i, &d) in deviations.iter().enumerate() {
        p = p.sample([0.2 * i as f64], off_unit(0.5 * i as f64, d));
    }
    p
}

fn invalid(e: Error) -> (String, String) {
    let text = e.to_string();
    match e {
        Error::Invalid { field, message } => (field.to_string(), message),
        other => panic!("expected Error::Invalid, got {other:?}: {text}"),
    }
}

#[test]
fn values_within_the_tolerance_are_projected_and_counted() {
    let deviations = [0.0, 1.7e-3, -4e-3, 5e-7, 2e-6];
    let spline = sphere_problem(&deviations).fit().unwrap();
    let r = spline.input_report();
    assert_eq!(r.tolerance, InputTolerance::Forgiving);
    assert_eq!((r.values, r.normalised), (5, 3));
    // | |(1 + d) u| − 1 | = |d| up to the rounding of (1 + d) cos, sin: a few ulps
    assert!((r.largest_deviation - 4e-3).abs() < 1e-15, "{r:?}");
    assert_eq!(
        spline.warnings()[0],
        "3 of 5 data values normalised onto S^2, largest deviation 4.0e-3"
    );
    // the data were projected: the interpolating spline meets the unit vectors
    for (i, _) in deviations.iter().enumerate() {
        let y = spline.eval(&[0.2 * i as f64]).unwrap();
        let want = off_unit(0.5 * i as f64, 0.0);
        let err: f64 = y
            .iter()
            .zip(want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "datum {i}: {y:?} vs {want:?}");
    }
    // nothing beyond round-off: no line
    let quiet = sphere_problem(&[0.0, 5e-7, 0.0]).fit().unwrap();
    assert_eq!(quiet.input_report().normalised, 0);
    assert!(quiet.warnings().iter().all(|w| !w.contains("normalised")));
}

#[test]
fn beyond_the_tolerance_or_strict_is_an_error_naming_the_sample() {
    let (field, message) = invalid(sphere_problem(&[0.0, 0.0, 0.011]).fit().unwrap_err());
    assert_eq!(field, "data[2].y");
    assert!(
        message.ends_with("allowed 1 ± 1e-2, or 1 ± 1e-6 with strict)"),
        "{message}"
    );
    let strict = sphere_problem(&[0.0, 2e-6, 0.0]).input_tolerance(InputTolerance::Strict);
    let (field, message) = invalid(strict.clone().fit().unwrap_err());
    assert_eq!(field, "data[1].y");
    assert!(
        message.ends_with("allowed 1 ± 1e-6 with strict, 1 ± 1e-2 without)"),
        "{message}"
    );
    // strict within 1e-6: projected silently, reported as read strictly
    let ok = sphere_problem(&[0.0, 5e-7, 0.0])
        .input_tolerance(InputTolerance::Strict)
        .fit()
        .unwrap();
    let r = ok.input_report();
    assert_eq!((r.tolerance, r.normalised), (InputTolerance::Strict, 0));
    assert!((r.largest_deviation - 5e-7).abs() < 1e-15);
}

/// max |RᵀR − I| is the SO(3) measure: matrices written with 6 decimals (1.05e-6 here) pass
/// by default, fail under strict; a reflection fails under both.
#[test]
fn so3_measures_orthonormality_and_refuses_reflections() {
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let rounded = |x: f64| (x * 1e6).round() / 1e6;
    let r6: Vec<f64> = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]
        .iter()
        .map(|&x| rounded(x))
        .collect();
    let mut d: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let rtr: f64 = (0..3).map(|k| r6[3 * k + i] * r6[3 * k + j]).sum();
            d = d.max((rtr - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    assert!(d > 1e-6 && d < 2e-6, "{d:e}");
    let m = SO3::new();
    let mut out = [0.0; 9];
    let got = m
        .from_natural_within(&r6, InputTolerance::Forgiving, &mut out)
        .unwrap();
    assert_eq!(got, d);
    assert!(m
        .from_natural_within(&r6, InputTolerance::Strict, &mut out)
        .is_err());
    // the projection is the polar factor: the rotation by 0.3 to the rounding error
    assert!((out[1] + s).abs() < 2e-6 && (out[0] - c).abs() < 2e-6);
    let reflection = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0];
    for t in [InputTolerance::Forgiving, InputTolerance::Strict] {
        let e = Problem::new(line(), SO3::new())
            .input_tolerance(t)
            .sample([0.5], reflection)
            .fit()
            .unwrap_err();
        let (field, message) = invalid(e);
        assert_eq!(field, "data[0].y");
        assert_eq!(message, "has determinant -1: a reflection, not a rotation");
    }
}

#[test]
fn a_product_reports_its_largest_factor_deviation() {
    let m = Product::pair(Euclidean::new(2), Sphere::new(2));
    let mut out = [0.0; 5];
    let d = m
        .from_natural_within(
            &[5.0, -3.0, 0.0, 1.003, 0.0],
            InputTolerance::Forgiving,
            &mut out,
        )
        .unwrap();
    assert!((d - 3e-3).abs() < 1e-15);
    assert_eq!(out, [5.0, -3.0, 0.0, 1.0, 0.0]);
    let e = m
        .from_natural_within(
            &[0.0, 0.0, 0.0, 1.02, 0.0],
            InputTolerance::Forgiving,
            &mut out,
        )
        .unwrap_err();
    assert!(
        e.starts_with("S^2 factor (numbers 2 to 4) is not a unit vector"),
        "{e}"
    );
    // the strict conversion is from_natural's
    assert!(m
        .from_natural(&[5.0, -3.0, 0.0, 1.003, 0.0], &mut out)
        .is_err());
}
