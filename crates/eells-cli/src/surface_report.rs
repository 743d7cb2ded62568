//! Distortion statistics of a map Ψ: [0, 1]² → N ⊂ R³ given by its values on a regular
//! n × n grid (node (i, j) at (u, v) = (i h, j h), h = 1/(n − 1), first axis fastest).
//!
//! Per grid cell [u_i, u_i + h] × [v_j, v_j + h] the Jacobian J = [∂Ψ/∂u, ∂Ψ/∂v] (3 × 2) is
//! taken at the cell centre by central differences of the four corner values,
//!
//!   ∂Ψ/∂u ≈ (Ψ₁₀ − Ψ₀₀ + Ψ₁₁ − Ψ₀₁) / 2h,   ∂Ψ/∂v ≈ (Ψ₀₁ − Ψ₀₀ + Ψ₁₁ − Ψ₁₀) / 2h,
//!
//! with singular values σ₁ ≥ σ₂ ≥ 0 (square roots of the eigenvalues of JᵀJ). Reported:
//! * the **area element** σ₁σ₂ = |∂Ψ/∂u × ∂Ψ/∂v| (surface area per unit domain area) and the
//!   **area ratio** σ₁σ₂ / mean(σ₁σ₂) over the cells considered — 1 everywhere for a map of
//!   constant area scale; its spread q95/q5 measures a fish-eye;
//! * the **conformal distortion** σ₁/σ₂ ≥ 1 — 1 for an angle-preserving cell; a cell with
//!   σ₂ ≤ 1e-12 σ₁ is counted as degenerate and left out of these quantiles;
//! * the **mapped area** Σ σ₁σ₂ h² (the image area, overlaps counted twice).
//!
//! The markers' hull: H is the convex hull of the markers' (u, v). Its image area is
//! area(Ψ(H)) = Σ_cells σ₁σ₂ · |cell ∩ H| (cells clipped exactly against H). The target hull T
//! is a fan triangulation of H — from the interior marker nearest to the mean of H's vertices
//! if there is one (triangles apex, hₖ, hₖ₊₁ all around), else from H's first vertex (lowest
//! u, then lowest v) — with every vertex replaced by its marker's snapped target; each flat target triangle is subdivided 24 × 24
//! times and every sub-vertex projected onto N. On the sphere this is exactly the spherical
//! polygon with geodesic edges (closest-point projection onto S² is central projection, which
//! maps chords to great-circle arcs); on a mesh it is a good approximation where the surface
//! between neighbouring hull markers is a height field over their triangle. The report's
//! `hull_area_ratio` = area(Ψ(H)) / area(T): 1 when the image of the hull fills the target
//! hull, below 1 for a contracted image (the harmonic map of the paper's Fig. 4c). If the
//! projected triangulation folds over (more than 2 % of its area in sub-triangles oriented
//! against the surface normal), T is not a meaningful region and the ratio is reported as
//! null.

use nalgebra::Vector3;
use serde_json::{json, Value};

use crate::surface_target::Target;

/// A degenerate cell: σ₂ below this fraction of σ₁.
const DEGENERATE: f64 = 1e-12;
/// The target hull counts as folded if more than this fraction of its area has the wrong
/// orientation.
const FOLDED: f64 = 0.02;
/// Subdivisions per edge of a target hull triangle (relative area error on the unit sphere's
/// octant triangle: 3.7e-4, see the tests).
const HULL_SUBDIVISIONS: usize = 48;

/// Quantiles 5/50/95 %, extremes and the spread q95/q5 of a set of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantiles {
    pub min: f64,
    pub q05: f64,
    pub q50: f64,
    pub q95: f64,
    pub max: f64,
}

impl Quantiles {
    /// Linear-interpolation quantiles (numpy's default) of the finite values; `None` if none.
    pub fn of(values: &[f64]) -> Option<Quantiles> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let pos = p * (v.len() - 1) as f64;
            let (k, f) = (pos.floor() as usize, pos - pos.floor());
            if k + 1 < v.len() {
                v[k] * (1.0 - f) + v[k + 1] * f
            } else {
                v[k]
            }
        };
        Some(Quantiles {
            min: v[0],
            q05: q(0.05),
            q50: q(0.5),
            q95: q(0.95),
            max: v[v.len() - 1],
        })
    }

    /// q95 / q5 (infinite if q5 = 0).
    pub fn spread(&self) -> f64 {
        self.q95 / self.q05
    }

    pub fn to_json(self) -> Value {
        json!({
            "min": self.min, "q05": self.q05, "q50": self.q50, "q95": self.q95, "max": self.max,
            "spread_q95_q05": finite_or_null(self.spread()),
        })
    }
}

/// Per-cell Jacobian measures of a grid map.
#[derive(Debug, Clone)]
pub struct Cells {
    /// Nodes per side.
    pub n: usize,
    /// Area element σ₁σ₂ per cell (cell (i, j) at index i + (n − 1) j).
    pub area_element: Vec<f64>,
    /// σ₁/σ₂ per cell (infinite for a degenerate cell).
    pub conformal: Vec<f64>,
}

impl Cells {
    /// The cells of an n × n grid map with node positions `nodes` (first axis fastest).
    pub fn new(n: usize, nodes: &[[f64; 3]]) -> Cells {
        assert!(n >= 2 && nodes.len() == n * n);
        let h = 1.0 / (n - 1) as f64;
        let m = n - 1;
        let mut area_element = Vec::with_capacity(m * m);
        let mut conformal = Vec::with_capacity(m * m);
        for j in 0..m {
            for i in 0..m {
                let p = |a: usize, b: usize| Vector3::from(nodes[(i + a) + n * (j + b)]);
                let ju = ((p(1, 0) - p(0, 0)) + (p(1, 1) - p(0, 1))) * (0.5 / h);
                let jv = ((p(0, 1) - p(0, 0)) + (p(1, 1) - p(1, 0))) * (0.5 / h);
                let (s1, s2) = singular_values(&ju, &jv);
                area_element.push(ju.cross(&jv).norm());
                conformal.push(if s2 > DEGENERATE * s1 {
                    s1 / s2
                } else {
                    f64::INFINITY
                });
            }
        }
        Cells {
            n,
            area_element,
            conformal,
        }
    }

    fn h(&self) -> f64 {
        1.0 / (self.n - 1) as f64
    }

    /// Centre (u, v) of cell k.
    fn centre(&self, k: usize) -> [f64; 2] {
        let m = self.n - 1;
        let h = self.h();
        [((k % m) as f64 + 0.5) * h, ((k / m) as f64 + 0.5) * h]
    }

    /// Statistics over the cells `keep` selects.
    pub fn stats(&self, keep: impl Fn(usize) -> bool) -> Option<Value> {
        let ks: Vec<usize> = (0..self.area_element.len()).filter(|&k| keep(k)).collect();
        if ks.is_empty() {
            return None;
        }
        let areas: Vec<f64> = ks.iter().map(|&k| self.area_element[k]).collect();
        let mean = areas.iter().sum::<f64>() / areas.len() as f64;
        let ratio: Vec<f64> = areas.iter().map(|a| a / mean).collect();
        let conf: Vec<f64> = ks.iter().map(|&k| self.conformal[k]).collect();
        let degenerate = conf.iter().filter(|c| !c.is_finite()).count();
        let h2 = self.h() * self.h();
        Some(json!({
            "cells": ks.len(),
            "mapped_area": areas.iter().sum::<f64>() * h2,
            "area_ratio": Quantiles::of(&ratio).map(Quantiles::to_json),
            "conformal_distortion": Quantiles::of(&conf).map(Quantiles::to_json),
            "degenerate_cells": degenerate,
        }))
    }

    /// Statistics over all cells and over the cells whose centre lies in the markers' hull.
    pub fn report(&self, hull: &[[f64; 2]]) -> Value {
        json!({
            "all_cells": self.stats(|_| true),
            "hull_cells": if hull.len() >= 3 {
                self.stats(|k| inside_convex(hull, self.centre(k)))
            } else {
                None
            },
        })
    }

    /// area(Ψ(H)) = Σ_cells σ₁σ₂ |cell ∩ H| for the convex polygon H (counter-clockwise).
    pub fn mapped_hull_area(&self, hull: &[[f64; 2]]) -> f64 {
        let m = self.n - 1;
        let h = self.h();
        let mut total = 0.0;
        for (k, a) in self.area_element.iter().enumerate() {
            let (i, j) = ((k % m) as f64, (k / m) as f64);
            let cell = vec![
                [i * h, j * h],
                [(i + 1.0) * h, j * h],
                [(i + 1.0) * h, (j + 1.0) * h],
                [i * h, (j + 1.0) * h],
            ];
            total += a * polygon_area(&clip_convex(cell, hull));
        }
        total
    }
}

/// Singular values σ₁ ≥ σ₂ of the 3 × 2 matrix [a, b].
pub fn singular_values(a: &Vector3<f64>, b: &Vector3<f64>) -> (f64, f64) {
    let (p, q, r) = (a.dot(a), a.dot(b), b.dot(b));
    let mean = 0.5 * (p + r);
    let disc = (0.25 * (p - r) * (p - r) + q * q).sqrt();
    ((mean + disc).max(0.0).sqrt(), (mean - disc).max(0.0).sqrt())
}

/// The convex hull of `points`, counter-clockwise, starting at the lowest (u, then v); indices
/// into `points`. Collinear points on the boundary are dropped.
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| {
        points[a][0]
            .total_cmp(&points[b][0])
            .then(points[a][1].total_cmp(&points[b][1]))
    });
    idx.dedup_by(|a, b| points[*a] == points[*b]);
    if idx.len() < 3 {
        return idx;
    }
    let turn = |o: usize, a: usize, b: usize| {
        let (o, a, b) = (points[o], points[a], points[b]);
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut lower: Vec<usize> = Vec::new();
    for &p in &idx {
        while lower.len() >= 2 && turn(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<usize> = Vec::new();
    for &p in idx.iter().rev() {
        while upper.len() >= 2 && turn(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Shoelace area of a polygon (positive for counter-clockwise).
pub fn polygon_area(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    if n < 3 {
        return 0.0;
    }
    0.5 * (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
}

/// Whether `p` lies in the counter-clockwise convex polygon `hull` (boundary included).
pub fn inside_convex(hull: &[[f64; 2]], p: [f64; 2]) -> bool {
    (0..hull.len()).all(|i| {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= -1e-15
    })
}

/// Sutherland–Hodgman: `poly` clipped against the counter-clockwise convex polygon `clip`.
pub fn clip_convex(mut poly: Vec<[f64; 2]>, clip: &[[f64; 2]]) -> Vec<[f64; 2]> {
    for i in 0..clip.len() {
        if poly.is_empty() {
            break;
        }
        let (a, b) = (clip[i], clip[(i + 1) % clip.len()]);
        let side = |p: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        let mut out = Vec::with_capacity(poly.len() + 1);
        for k in 0..poly.len() {
            let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
            let (sp, sq) = (side(p), side(q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let t = sp / (sp - sq);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        poly = out;
    }
    poly
}

/// Area of the target hull T (module docs) spanned by `targets` (points on N, in hull order);
/// `None` if the projected triangulation folds over.
/// `apex`: the target of an interior marker to fan from (see the module docs), if any.
pub fn target_hull_area(
    target: &Target,
    targets: &[[f64; 3]],
    apex: Option<[f64; 3]>,
) -> Option<f64> {
    target_hull_area_with(target, targets, apex, HULL_SUBDIVISIONS)
}

fn target_hull_area_with(
    target: &Target,
    targets: &[[f64; 3]],
    apex: Option<[f64; 3]>,
    s: usize,
) -> Option<f64> {
    if targets.len() < 3 {
        return None;
    }
    let n = targets.len();
    let fan: Vec<[[f64; 3]; 3]> = match apex {
        Some(o) => (0..n)
            .map(|k| [o, targets[k], targets[(k + 1) % n]])
            .collect(),
        None => (1..n - 1)
            .map(|k| [targets[0], targets[k], targets[k + 1]])
            .collect(),
    };
    let (mut positive, mut negative) = (0.0, 0.0);
    for [a, b, c] in fan.iter().map(|t| t.map(Vector3::from)) {
        let point = |i: usize, j: usize| {
            let (x, y) = (i as f64 / s as f64, j as f64 / s as f64);
            let p = a + ((b - a) * x + (c - a) * y);
            target.project_with_normal(p.into())
        };
        let mut row: Vec<Vec<([f64; 3], [f64; 3])>> = Vec::with_capacity(s + 1);
        for i in 0..=s {
            row.push((0..=s - i).map(|j| point(i, j)).collect());
        }
        let mut tri =
            |p: ([f64; 3], [f64; 3]), q: ([f64; 3], [f64; 3]), r: ([f64; 3], [f64; 3])| {
                let v = |x: [f64; 3]| Vector3::from(x);
                let nrm = (v(q.0) - v(p.0)).cross(&(v(r.0) - v(p.0)));
                let area = 0.5 * nrm.norm();
                let n = v(p.1) + v(q.1) + v(r.1);
                if nrm.dot(&n) >= 0.0 {
                    positive += area;
                } else {
                    negative += area;
                }
            };
        for i in 0..s {
            for j in 0..s - i {
                tri(row[i][j], row[i + 1][j], row[i][j + 1]);
                if j + 1 < s - i {
                    tri(row[i + 1][j], row[i + 1][j + 1], row[i][j + 1]);
                }
            }
        }
    }
    let total: f64 = positive + negative;
    // closest points on a polyhedron flip a few small sub-triangles in concave creases
    // (0.4 % of the area on the bunny's flank); a fan triangle cutting through the body
    // flips a large part
    let folded = positive.min(negative) > FOLDED * total;
    (!folded && total > 0.0).then_some(total)
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_linearly() {
        let v: Vec<f64> = (0..=100).map(f64::from).collect();
        let q = Quantiles::of(&v).unwrap();
        assert_eq!(
            (q.min, q.q05, q.q50, q.q95, q.max),
            (0.0, 5.0, 50.0, 95.0, 100.0)
        );
        assert!(Quantiles::of(&[f64::INFINITY]).is_none());
    }

    #[test]
    fn an_affine_map_has_constant_area_and_known_conformal_distortion() {
        // Ψ(u, v) = (2u, v, 0): σ₁ = 2, σ₂ = 1 everywhere, mapped area 2
        let n = 5;
        let nodes: Vec<[f64; 3]> = (0..n * n)
            .map(|k| {
                let (i, j) = ((k % n) as f64 / 4.0, (k / n) as f64 / 4.0);
                [2.0 * i, j, 0.0]
            })
            .collect();
        let c = Cells::new(n, &nodes);
        let s = c.stats(|_| true).unwrap();
        assert!((s["mapped_area"].as_f64().unwrap() - 2.0).abs() < 1e-12);
        assert!((s["area_ratio"]["max"].as_f64().unwrap() - 1.0).abs() < 1e-12);
        assert!((s["conformal_distortion"]["q50"].as_f64().unwrap() - 2.0).abs() < 1e-12);
        // the hull [0.25, 0.75]² has domain area 1/4, image area 1/2
        let hull = [[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]];
        assert!((c.mapped_hull_area(&hull) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn hull_and_clipping() {
        let pts = [
            [0.5, 0.5],
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.0],
        ];
        let h = convex_hull(&pts);
        assert_eq!(h, vec![1, 2, 3, 4]);
        let poly: Vec<[f64; 2]> = h.iter().map(|&i| pts[i]).collect();
        assert!((polygon_area(&poly) - 1.0).abs() < 1e-15);
        let tri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        let clipped = clip_convex(poly, &tri);
        assert!((polygon_area(&clipped) - 0.5).abs() < 1e-15);
        assert!(inside_convex(&tri, [0.2, 0.2]) && !inside_convex(&tri, [0.8, 0.8]));
    }

    #[test]
    fn target_hull_on_the_sphere_is_the_spherical_triangle() {
        // the octant triangle: area 4π/8 = π/2 (Girard: three right angles, excess π/2)
        let t = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let rel = |s: usize| {
            let a = target_hull_area_with(&Target::Sphere, &t, None, s).unwrap();
            (std::f64::consts::FRAC_PI_2 - a) / std::f64::consts::FRAC_PI_2
        };
        // inscribed (chordal) sub-triangles underestimate the area by O(h²): the error must be
        // positive and fall by 4 when the subdivision doubles (measured 1.46e-3 at 24)
        let (e24, e48) = (rel(24), rel(48));
        assert!(e24 > 0.0 && e48 > 0.0, "{e24} {e48}");
        assert!((e24 / e48 - 4.0).abs() < 0.2, "order: {e24} / {e48}");
        assert!(e48 < 5e-4, "{e48}");
    }
}
