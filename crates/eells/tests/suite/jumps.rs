//! Jumps between neighbours (issue: antipodal data gave a zero-energy step): log-map
//! (intrinsic) differences on S² and SO(3) give the smooth geodesic through antipodal and
//! near-antipodal data, S¹ data at ±π take the short way, and a fit whose grid cannot resolve
//! a turn is reported `unresolved`, never converged.

use eells::manifold::{Circle, Manifold, Sphere, SO3};
use eells::{Differences, Grid, Problem, StopReason};

/// The turns between neighbouring grid values of a fit on an interval (radians).
fn turns(man: &dyn Manifold, values: &[f64]) -> Vec<f64> {
    let p = man.ambient_dim();
    values
        .chunks(p)
        .zip(values.chunks(p).skip(1))
        .map(|(a, b)| man.turn(a, b))
        .collect()
}

/// Two antipodal values on S² (201 nodes, C = 1e6): a half great circle, turning by
/// π / 120 per edge between the data (120 edges from x = 0.2 to 0.8) and geodesically beyond
/// them, in the plane of the first tangent basis vector at the first datum (the log's
/// convention at the cut locus). The paper's stencil gave a step with energy 0 here.
#[test]
fn antipodal_data_on_the_sphere_give_a_half_great_circle() {
    let grid = Grid::interval(0.0, 1.0, 201).unwrap();
    let spline = Problem::new(grid, Sphere::new(2))
        .differences(Differences::LogMap)
        .weight(1e6)
        .sample([0.2], [1.0, 0.0, 0.0])
        .sample([0.8], [-1.0, 0.0, 0.0])
        .fit()
        .unwrap();
    let r = spline.report();
    assert!(r.converged(), "{:?}", r.stop);
    let t = turns(&Sphere::new(2), spline.grid_values());
    let step = std::f64::consts::PI / 120.0;
    // uniform to 1 %: the data term pulls the ends by about 1/C relative
    for (e, &v) in t.iter().enumerate() {
        assert!((v - step).abs() < 0.01 * step, "edge {e}: {v} vs {step}");
    }
    // on one great circle: every value in the plane of the data and the midpoint
    let mid = spline.eval(&[0.5]).unwrap();
    assert!(mid[0].abs() < 1e-3, "{mid:?}");
    let normal = [0.0, -mid[2], mid[1]];
    for v in spline.grid_values().chunks(3) {
        let d: f64 = v.iter().zip(&normal).map(|(a, b)| a * b).sum();
        assert!(d.abs() < 1e-6, "{v:?} off the plane");
    }
}

/// Random near-antipodal pairs on S² (seeded; 170°–179.9° apart): every fit converges to the
/// minor arc, turning by d/60 per edge between the data (61 nodes, data 60 edges apart at
/// the ends).
#[test]
fn near_antipodal_pairs_give_the_minor_arc() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let s2 = Sphere::new(2);
    for case in 0..6 {
        let a = {
            let (z, phi) = (2.0 * uniform() - 1.0, std::f64::consts::TAU * uniform());
            let r = (1.0 - z * z).sqrt();
            [r * phi.cos(), r * phi.sin(), z]
        };
        // b: a turned by an angle near π about an axis orthogonal to a
        let angle = std::f64::consts::PI * (170.0 + 9.9 * uniform()) / 180.0;
        let helper = if a[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let dot: f64 = helper.iter().zip(&a).map(|(h, x)| h * x).sum();
        let mut u: Vec<f64> = (0..3).map(|i| helper[i] - dot * a[i]).collect();
        let n = u.iter().map(|v| v * v).sum::<f64>().sqrt();
        u.iter_mut().for_each(|v| *v /= n);
        let b: Vec<f64> = (0..3)
            .map(|i| angle.cos() * a[i] + angle.sin() * u[i])
            .collect();
        let grid = Grid::interval(0.0, 1.0, 61).unwrap();
        let spline = Problem::new(grid, s2)
            .differences(Differences::LogMap)
            .weight(1e6)
            .sample([0.0], a)
            .sample([1.0], b.clone())
            .fit()
            .unwrap();
        assert!(
            spline.report().converged(),
            "case {case}: {:?}",
            spline.report().stop
        );
        let step = angle / 60.0;
        for (e, &v) in turns(&s2, spline.grid_values()).iter().enumerate() {
            assert!(
                (v - step).abs() < 0.01 * step,
                "case {case} edge {e}: {v} vs {step}"
            );
        }
    }
}

/// Keys at the identity and a half turn about z (the rotations command's case): a uniform
/// turn about +z (the log's convention at θ = π: the rotation vector whose largest component
/// is positive), the angle rising by π/40 per edge, no sign flip.
#[test]
fn a_half_turn_between_rotation_keys_is_a_uniform_turn() {
    let grid = Grid::interval(0.0, 1.0, 41).unwrap();
    let half_turn = [-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0];
    let identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let spline = Problem::new(grid, SO3::new())
        .differences(Differences::LogMap)
        .weight(1e6)
        .sample([0.0], identity)
        .sample([1.0], half_turn)
        .fit()
        .unwrap();
    assert!(spline.report().converged(), "{:?}", spline.report().stop);
    let step = std::f64::consts::PI / 40.0;
    for (k, r) in spline.grid_values().chunks(9).enumerate() {
        // a rotation about z by the angle atan2(R10, R00)
        assert!((r[8] - 1.0).abs() < 1e-6, "node {k}: {r:?}");
        let angle = r[3].atan2(r[0]);
        let expected = step * k as f64;
        // compared modulo 2π (the last node is the half turn, ±π)
        let pi = std::f64::consts::PI;
        let d = (angle - expected + pi).rem_euclid(std::f64::consts::TAU) - pi;
        assert!(d.abs() < 0.01 * step, "node {k}: {angle} vs {expected}");
    }
}

/// S¹ data at ±π (π − 0.05 and −π + 0.05): the short way through π, 0.1 rad in all, with
/// either differences.
#[test]
fn circle_data_at_plus_and_minus_pi_take_the_short_way() {
    for differences in [Differences::Embedded, Differences::LogMap] {
        let grid = Grid::interval(0.0, 1.0, 41).unwrap();
        let spline = Problem::new(grid, Circle::new())
            .differences(differences)
            .weight(1e6)
            .sample([0.0], [std::f64::consts::PI - 0.05])
            .sample([1.0], [-std::f64::consts::PI + 0.05])
            .fit()
            .unwrap();
        assert!(spline.report().converged(), "{:?}", spline.report().stop);
        let t = turns(&Circle::new(), spline.grid_values());
        let total: f64 = t.iter().sum();
        assert!((total - 0.1).abs() < 1e-4, "{differences:?}: {total}");
    }
}

/// Data 170° apart on neighbouring nodes: no smooth map on this grid fits them, so the fit is
/// `unresolved`, not converged, with one warning that says where.
#[test]
fn a_turn_the_grid_cannot_resolve_is_reported_unresolved() {
    let angle = 170f64.to_radians();
    let grid = Grid::interval(0.0, 1.0, 5).unwrap();
    let spline = Problem::new(grid, Sphere::new(2))
        .differences(Differences::LogMap)
        .weight(1e6)
        .sample([0.0], [1.0, 0.0, 0.0])
        .sample([0.25], [angle.cos(), angle.sin(), 0.0])
        .fit()
        .unwrap();
    let r = spline.report();
    assert_eq!(r.stop, StopReason::Unresolved);
    assert!(!r.converged());
    let w = spline.warnings();
    let unresolved: Vec<_> = w.iter().filter(|l| l.contains("unresolved")).collect();
    assert_eq!(unresolved.len(), 1, "{w:?}");
    assert!(
        unresolved[0].contains("quarter turn") && unresolved[0].contains("(0.0000)"),
        "{w:?}"
    );
}

/// Four markers on S² off any great circle (the spline bends): the fit on a 2-D grid with `differences`.
fn four_markers(n: usize, differences: Differences) -> eells::Spline {
    let grid = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap();
    let unit = |v: [f64; 3]| {
        let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / r, v[1] / r, v[2] / r]
    };
    Problem::new(grid, Sphere::new(2))
        .differences(differences)
        .weight(1e3)
        .sample([0.2, 0.2], unit([1.0, 0.0, 0.2]))
        .sample([0.8, 0.2], unit([0.0, 1.0, 0.1]))
        .sample([0.2, 0.8], unit([0.3, 0.2, 1.0]))
        .sample([0.8, 0.8], unit([-0.6, 0.7, 0.5]))
        .fit()
        .unwrap()
}

/// The exact Newton model of the log-map terms converges quadratically: from the first step
/// whose gradient norm is below 1e-3, each next one is at most 10 g² (a linear rate would
/// leave g_{k+1} / g_k bounded below; the data term's Newton model leaves out only the second
/// derivative of π at the interpolated points, which the measured trace does not show).
#[test]
fn log_map_newton_converges_quadratically_on_the_sphere() {
    let spline = four_markers(21, Differences::LogMap);
    let r = spline.report();
    assert!(r.converged(), "{:?}", r.stop);
    let g: Vec<f64> = r.history.iter().map(|h| h.gradient_norm).collect();
    eprintln!("gradient norms {g:?}");
    assert!(r.iterations <= 8, "{} iterations: {g:?}", r.iterations);
    for w in g.windows(2) {
        if w[0] < 1e-3 && w[1] > 1e-12 {
            assert!(w[1] <= 10.0 * w[0] * w[0], "{g:?}");
        }
    }
}

/// Consistency: on smooth data the log-map and the embedded splines are the same spline to
/// O(h²): their largest distance at the grid's common points falls by about 4 per halving of
/// h (at least 3 asked, for the O(h³) part and the data term's interpolation).
#[test]
fn log_map_and_embedded_splines_agree_to_second_order() {
    let s2 = Sphere::new(2);
    let points: Vec<[f64; 2]> = (0..5)
        .flat_map(|i| (0..5).map(move |j| [i as f64 / 4.0, j as f64 / 4.0]))
        .collect();
    let mut previous = f64::INFINITY;
    for n in [11usize, 21, 41] {
        let (a, b) = (
            four_markers(n, Differences::LogMap),
            four_markers(n, Differences::Embedded),
        );
        let gap = points
            .iter()
            .map(|x| s2.dist2(&a.eval(x).unwrap(), &b.eval(x).unwrap()).sqrt())
            .fold(0.0, f64::max);
        eprintln!("n = {n}: largest distance {gap:.3e}");
        assert!(gap < previous / 3.0, "n = {n}: {gap} after {previous}");
        previous = gap;
    }
}

/// The largest turn between neighbouring grid values of a fit on a 2-D grid (radians).
fn widest_turn_2d(spline: &eells::Spline, man: &dyn Manifold) -> f64 {
    let p = man.ambient_dim();
    let s = spline.grid().shape();
    let v = spline.grid_values();
    let at = |i: usize, j: usize| &v[(i + s[0] * j) * p..(i + s[0] * j + 1) * p];
    let mut widest = 0.0f64;
    for j in 0..s[1] {
        for i in 0..s[0] {
            if i + 1 < s[0] {
                widest = widest.max(man.turn(at(i, j), at(i + 1, j)));
            }
            if j + 1 < s[1] {
                widest = widest.max(man.turn(at(i, j), at(i, j + 1)));
            }
        }
    }
    widest
}

/// Antipodal data on a square → S²: (1,0,0) at x = 0.2 and (−1,0,0) at x = 0.8, three
/// heights each. The embedded stencils leave a step at x = 0.5 across the whole square (energy
/// 0): a seam, so `unresolved` with the warning naming it and suggesting log-map differences;
/// the default (log-map) differences give a half great circle in x, constant in y, with every
/// edge turning by about π/(0.6 (n − 1)) (a geodesic: energy 0 as well, but smooth).
fn antipodal_square(n: usize) -> Problem {
    let mut p = Problem::new(
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap(),
        Sphere::new(2),
    )
    .weight(1e4);
    for y in [0.2, 0.5, 0.8] {
        p = p
            .sample([0.2, y], [1.0, 0.0, 0.0])
            .sample([0.8, y], [-1.0, 0.0, 0.0]);
    }
    p
}

#[test]
fn antipodal_data_on_a_square_are_a_seam_under_embedded_and_smooth_by_default() {
    let n = 11;
    let embedded = antipodal_square(n)
        .differences(Differences::Embedded)
        .fit()
        .unwrap();
    assert_eq!(embedded.report().stop, StopReason::Unresolved);
    let w = embedded.warnings();
    assert!(
        w.iter()
            .any(|l| l.contains("unresolved") && l.contains("seam") && l.contains("log-map")),
        "{w:?}"
    );
    let smooth = antipodal_square(n).fit().unwrap();
    assert!(smooth.report().converged(), "{:?}", smooth.report().stop);
    // π over 6 edges between the data (h = 0.1): 30° per edge, allowing 10 % for the ends
    let widest = widest_turn_2d(&smooth, &Sphere::new(2));
    assert!(
        widest < 1.1 * std::f64::consts::PI / 6.0,
        "{}",
        widest.to_degrees()
    );
    assert!(smooth.warnings().is_empty(), "{:?}", smooth.warnings());
}

/// Hue winding once around a grey point (data on a ring about (0.5, 0.5), hue = the angle
/// about it) forces a point defect: neighbours near the centre differ by up to a half turn
/// on every grid. That is not a seam: converged on 21² and 41², with no warning.
#[test]
fn hue_winding_around_a_point_stays_converged() {
    for n in [21, 41] {
        let mut p = Problem::new(
            Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap(),
            Circle::new(),
        )
        .weight(1e3);
        for k in 0..12 {
            let a = std::f64::consts::TAU * k as f64 / 12.0;
            p = p.sample([0.5 + 0.3 * a.cos(), 0.5 + 0.3 * a.sin()], [a]);
        }
        let spline = p.fit().unwrap();
        assert!(
            spline.report().converged(),
            "n = {n}: {:?}",
            spline.report().stop
        );
        // the defect is there: some neighbours turn by more than a quarter turn
        let widest = widest_turn_2d(&spline, &Circle::new());
        assert!(widest > std::f64::consts::FRAC_PI_2, "n = {n}: {widest}");
    }
}

/// A grid chosen from the data is doubled while the fit is unresolved, and a jump still
/// there at the cap (three doublings) is reported `unresolved`: the embedded seam of
/// [`antipodal_square`] costs nothing on every grid. The same data by default (log-map)
/// converge on the first grid's size or finer, without doubling for a jump.
#[test]
fn a_chosen_grid_is_refined_while_unresolved() {
    let seam = antipodal_square(2)
        .differences(Differences::Embedded)
        .grid_from_data()
        .fit()
        .unwrap();
    assert_eq!(seam.report().stop, StopReason::Unresolved);
    let g = seam.grid_report();
    // 6 data: about 24 cells, at least 9 nodes per axis; then 17, 33, 65
    assert_eq!(g.points, [65, 65], "{g:?}");
    assert!(g.from_data && g.discretisation_error.is_none(), "{g:?}");
    assert!(seam.smoothing().fits >= 4, "{:?}", seam.smoothing());
    let smooth = antipodal_square(2).grid_from_data().fit().unwrap();
    assert!(smooth.report().converged(), "{:?}", smooth.report().stop);
}
