//! Hard case of the reliability issue: angles given outside [−π, π] (circle and torus data).
//!
//! Documented behaviour (README, "Values Y"): an angle may be any finite number; it names the
//! point (cos θ, sin θ) of S¹, so θ and θ + 2πk are the same datum, and results come back in
//! (−π, π]. A shift by whole turns only changes the rounding of θ: |θ + 2πk| < 2^53·ulp keeps
//! the datum to within ulp(2πk) ≈ 1.4e-16·2π|k| rad. Beyond about 1e15 rad a turn is no longer
//! resolved (the spacing of f64 exceeds 2π there) — such an angle is still accepted and gives
//! whatever point cos/sin of that f64 is, which is well defined but no longer "θ mod 2π" of
//! any decimal the user meant.

use std::f64::consts::{PI, TAU};

use eells::manifold::{Circle, Torus};
use eells::{Grid, Problem};

/// Difference of two angles on the circle, in [0, π].
fn angle_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

#[test]
fn circle_data_shifted_by_whole_turns_give_the_same_spline() {
    let x = [0.1, 0.3, 0.45, 0.7, 0.9];
    let theta = [3.0, -2.9, 0.4, 2.5, -3.1];
    let turns = [-1000.0, 7.0, 0.0, -3.0, 10_000.0];
    let fit = |shift: bool| {
        let mut p = Problem::new(Grid::interval(0.0, 1.0, 81).unwrap(), Circle::new()).weight(1e4);
        for i in 0..x.len() {
            let y = theta[i] + if shift { TAU * turns[i] } else { 0.0 };
            p = p.sample([x[i]], [y]);
        }
        p.fit().unwrap()
    };
    let (plain, shifted) = (fit(false), fit(true));
    assert!(plain.report().converged() && shifted.report().converged());
    let mut worst = 0.0f64;
    for k in 0..=100 {
        let t = k as f64 / 100.0;
        let (a, b) = (plain.eval(&[t]).unwrap()[0], shifted.eval(&[t]).unwrap()[0]);
        // results in natural coordinates are in (−π, π]
        assert!(a > -PI && a <= PI && b > -PI && b <= PI, "{a} {b}");
        worst = worst.max(angle_gap(a, b));
    }
    // The shifted data differ from the plain ones by rounding only: ≤ ulp(2π·10⁴) ≈ 9e-12 rad.
    // A smoothing spline moves by at most about that much per datum, so 1e-9 has a factor 100
    // of room and still fails for any real dependence on the representative (e.g. a spline
    // through the raw numbers would be off by thousands of radians).
    assert!(worst < 1e-9, "splines differ by {worst:e} rad");
}

#[test]
fn torus_data_wrapping_many_times_equal_their_wrapped_values() {
    let grid = || Grid::rectangle([0.0, 0.0], [1.0, 1.0], [9, 8]).unwrap();
    let samples = [
        ([0.1, 0.2], [0.5, -3.0]),
        ([0.8, 0.3], [-2.5, 2.9]),
        ([0.4, 0.9], [3.1, 0.0]),
        ([0.6, 0.6], [-0.2, -1.7]),
    ];
    let wraps = [[3.0, -12.0], [-40.0, 1.0], [1.0, 1.0], [-1.0, 250.0]];
    let fit = |shift: bool| {
        let mut p = Problem::new(grid(), Torus::new(2)).weight(1e3);
        for (i, (x, y)) in samples.iter().enumerate() {
            let y: Vec<f64> = (0..2)
                .map(|j| y[j] + if shift { TAU * wraps[i][j] } else { 0.0 })
                .collect();
            p = p.sample(x, y);
        }
        p.fit().unwrap()
    };
    let (plain, shifted) = (fit(false), fit(true));
    assert!(plain.report().converged() && shifted.report().converged());
    let mut worst = 0.0f64;
    for (a, b) in plain
        .grid_values_natural()
        .iter()
        .zip(shifted.grid_values_natural())
    {
        for j in 0..2 {
            assert!(a[j] > -PI && a[j] <= PI && b[j] > -PI && b[j] <= PI);
            worst = worst.max(angle_gap(a[j], b[j]));
        }
    }
    // as above: rounding of θ + 2πk (k ≤ 250: ≤ 2.3e-13 rad) is all that differs
    assert!(worst < 1e-9, "splines differ by {worst:e} rad");
}

#[test]
fn huge_angles_are_accepted_as_the_point_cos_sin_names() {
    // One marker: the spline is constant, equal to the datum (cos 1e300, sin 1e300).
    for y in [1e300, -7.5e17, 1e16 + 1.0] {
        let s = Problem::new(Grid::interval(0.0, 1.0, 11).unwrap(), Circle::new())
            .sample([0.5], [y])
            .fit()
            .unwrap();
        let want = y.sin().atan2(y.cos());
        for t in [0.0, 0.5, 1.0] {
            let got = s.eval(&[t]).unwrap()[0];
            assert!(got.is_finite());
            // a constant spline through one datum: exact up to rounding of the solve
            assert!(angle_gap(got, want) < 1e-9, "y = {y:e}: {got} vs {want}");
        }
    }
}

#[test]
fn non_finite_angles_are_typed_errors() {
    for y in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = Problem::new(Grid::interval(0.0, 1.0, 11).unwrap(), Circle::new())
            .sample([0.5], [y])
            .fit()
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("data[0].y"), "{e}");
    }
}
