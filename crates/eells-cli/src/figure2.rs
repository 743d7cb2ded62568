//! Figure 2 of the paper: one curve on S² through six markers, computed four ways.
//!
//! (a) a linear spline of the markers' spherical coordinates (polar angle, azimuth in
//!     (−π, π]) mapped back to the sphere; (b) the cubic thin-plate spline in R³, projected
//!     onto S²; (c) the harmonic spline on S² (eq. 9); (d) the Eells spline on S² (eq. 1).
//! All four use the same grid (201 nodes on [0, 1]) and weight; the summary measures what the
//! picture shows: misfit at the markers, the intrinsic Eells energy of each curve, and how
//! unevenly equally spaced times are spread along the curve (ratio of the largest to the
//! smallest angular speed).

use std::f64::consts::PI;

use eells::manifold::{Euclidean, Manifold, Sphere};
use eells::{Energy, Grid, Problem, Spline};
use nalgebra::Vector3;
use serde::Serialize;

use crate::render::sphere::{SpherePanel, SphereView};

/// The six markers (time, direction), shared with the library's examples and benchmark.
pub use eells_apps::datasets::FIGURE2_MARKERS as MARKERS;

const NODES: usize = 201;
const WEIGHT: f64 = 1e4;

/// Per-method numbers for the summary.
#[derive(Debug, Serialize)]
pub struct MethodSummary {
    pub method: String,
    /// Σ d²(y_i, Ψ(x_i)) on the sphere.
    pub misfit: f64,
    /// Intrinsic Eells energy of the curve (on the 201-node grid).
    pub eells_energy: f64,
    /// max / min angular speed over [0.1, 0.9] (1 for a constant-speed curve).
    pub speed_ratio: f64,
    pub iterations: usize,
}

/// Everything the demo computes.
pub struct Figure2 {
    pub panels: Vec<SpherePanel>,
    pub summary: Vec<MethodSummary>,
}

fn to_array(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

fn grid() -> Grid {
    Grid::interval(0.0, 1.0, NODES).expect("valid grid")
}

fn fit(
    manifold: impl Manifold + 'static,
    energy: Energy,
    ys: &[Vec<f64>],
) -> Result<Spline, eells::Error> {
    let mut p = Problem::new(grid(), manifold).energy(energy).weight(WEIGHT);
    for ((t, _), y) in MARKERS.iter().zip(ys) {
        p = p.sample([*t], y);
    }
    p.fit()
}

/// A method's curve: a map from t ∈ [0, 1] to S², plus its iteration count.
struct Curve {
    title: &'static str,
    method: &'static str,
    eval: Box<dyn Fn(f64) -> [f64; 3]>,
    iterations: usize,
}

fn spherical(y: [f64; 3]) -> [f64; 2] {
    [y[2].clamp(-1.0, 1.0).acos(), y[1].atan2(y[0])]
}

fn from_spherical(a: &[f64]) -> [f64; 3] {
    [a[0].sin() * a[1].cos(), a[0].sin() * a[1].sin(), a[0].cos()]
}

fn curves() -> Result<Vec<Curve>, eells::Error> {
    let ys: Vec<Vec<f64>> = MARKERS.iter().map(|(_, y)| y.to_vec()).collect();
    let angles: Vec<Vec<f64>> = MARKERS
        .iter()
        .map(|(_, y)| spherical(*y).to_vec())
        .collect();
    let a = fit(Euclidean::new(2), Energy::Harmonic, &angles)?;
    let b = fit(Euclidean::new(3), Energy::Eells, &ys)?;
    let c = fit(Sphere::new(2), Energy::Harmonic, &ys)?;
    let d = fit(Sphere::new(2), Energy::Eells, &ys)?;
    let its = |s: &Spline| s.report().iterations + s.report().free_iterations;
    Ok(vec![
        Curve {
            title: "(a) spherical coords",
            method: "linear spline of (polar, azimuth), mapped to S^2",
            iterations: its(&a),
            eval: Box::new(move |t| from_spherical(&a.eval(&[t]).expect("t in domain"))),
        },
        Curve {
            title: "(b) R³, projected",
            method: "cubic spline in R^3, projected onto S^2",
            iterations: its(&b),
            eval: Box::new(move |t| {
                let y = to_array(&b.eval(&[t]).expect("t in domain"));
                Vector3::from(y).normalize().into()
            }),
        },
        Curve {
            title: "(c) harmonic",
            method: "harmonic energy on S^2 (eq. 9)",
            iterations: its(&c),
            eval: Box::new(move |t| to_array(&c.eval(&[t]).expect("t in domain"))),
        },
        Curve {
            title: "(d) Eells",
            method: "Eells energy on S^2 (eq. 1)",
            iterations: its(&d),
            eval: Box::new(move |t| to_array(&d.eval(&[t]).expect("t in domain"))),
        },
    ])
}

/// Compute the four curves, their panels and the summary.
pub fn compute() -> Result<Figure2, eells::Error> {
    let sphere = Sphere::new(2);
    let ys: Vec<Vec<f64>> = MARKERS.iter().map(|(_, y)| y.to_vec()).collect();
    // the intrinsic Eells objective, used to score every curve the same way
    let mut scorer = Problem::new(grid(), Sphere::new(2)).weight(WEIGHT);
    for ((t, _), y) in MARKERS.iter().zip(&ys) {
        scorer = scorer.sample([*t], y);
    }
    let mut panels = Vec::new();
    let mut summary = Vec::new();
    for curve in curves()? {
        let f = &curve.eval;
        let values: Vec<f64> = (0..NODES)
            .flat_map(|k| f(k as f64 / (NODES - 1) as f64))
            .collect();
        let energy = scorer.objective(&values)?.energy;
        let misfit: f64 = MARKERS.iter().map(|(t, y)| sphere.dist2(&f(*t), y)).sum();
        let speeds: Vec<f64> = (0..160)
            .map(|k| {
                let t = 0.1 + 0.8 * k as f64 / 160.0;
                sphere.dist2(&f(t), &f(t + 0.005)).sqrt() / 0.005
            })
            .collect();
        let (lo, hi) = speeds.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &s| {
            (lo.min(s), hi.max(s))
        });
        summary.push(MethodSummary {
            method: curve.method.to_string(),
            misfit,
            eells_energy: energy,
            speed_ratio: hi / lo.max(1e-12),
            iterations: curve.iterations,
        });
        panels.push(SpherePanel {
            title: curve.title.to_string(),
            curve: (0..=400).map(|k| f(k as f64 / 400.0)).collect(),
            samples: (0..=20).map(|k| f(k as f64 / 20.0)).collect(),
            fitted: MARKERS.iter().map(|(t, _)| f(*t)).collect(),
            markers: MARKERS.iter().map(|(_, y)| *y).collect(),
            labels: MARKERS.iter().map(|(t, _)| format!("{t}")).collect(),
        });
    }
    Ok(Figure2 { panels, summary })
}

/// The camera used for the figure: looking at the markers' mean direction from above.
pub fn view() -> SphereView {
    let m = MARKERS
        .iter()
        .fold(Vector3::zeros(), |a, (_, y)| a + Vector3::from(*y))
        .normalize();
    SphereView {
        azimuth_deg: m[1].atan2(m[0]) * 180.0 / PI,
        elevation_deg: (m[2].asin() * 180.0 / PI).max(25.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_four_methods_differ_as_the_paper_describes() {
        let fig = compute().unwrap();
        let s = &fig.summary;
        // (d) has the lowest intrinsic Eells energy among curves that fit the data
        assert!(s[3].eells_energy < s[1].eells_energy, "{s:?}");
        assert!(s[3].eells_energy < s[2].eells_energy, "{s:?}");
        // (a) cannot cross the azimuth seam: far from the markers between 0.4 and 0.55, so its
        // energy is much larger
        assert!(s[0].eells_energy > 2.0 * s[3].eells_energy, "{s:?}");
        // (c) harmonic samples are evenly spread between markers; (b) projected ones are not
        assert!(s[1].speed_ratio > s[3].speed_ratio, "{s:?}");
        // all methods pass close to the markers
        for m in s {
            assert!(m.misfit < 0.1, "{m:?}");
        }
    }
}
