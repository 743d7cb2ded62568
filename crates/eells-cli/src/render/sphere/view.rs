//! The view: the camera frame, the orthographic projection, and polylines on S² cut into
//! pieces that the projection draws as smooth near-side and far-side runs.

use nalgebra::Vector3;

/// Camera direction: the viewer looks at the sphere's centre from the unit
/// vector `(cos e cos a, cos e sin a, sin e)` with a = azimuth, e = elevation;
/// the projection of +z points up on the screen (unless looking along ±z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereView {
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
}

impl Default for SphereView {
    fn default() -> Self {
        SphereView {
            azimuth_deg: 30.0,
            elevation_deg: 25.0,
        }
    }
}

impl SphereView {
    /// Orthonormal camera frame `[right, up, toward_viewer]` (right-handed:
    /// right × up = toward_viewer). Non-finite angles count as 0.
    pub fn frame(&self) -> [Vector3<f64>; 3] {
        let finite_or_zero = |x: f64| if x.is_finite() { x } else { 0.0 };
        let a = finite_or_zero(self.azimuth_deg).to_radians();
        let e = finite_or_zero(self.elevation_deg).to_radians();
        let (sa, ca) = a.sin_cos();
        let (se, ce) = e.sin_cos();
        let toward = Vector3::new(ce * ca, ce * sa, se);
        let right = Vector3::new(-sa, ca, 0.0);
        let up = Vector3::new(-se * ca, -se * sa, ce);
        [right, up, toward]
    }

    /// Orthographic projection of a point of S² to `[u, v, depth]`: (u, v) in
    /// the unit disc (u to the right, v up), depth > 0 on the near hemisphere.
    /// Returns `None` for points that are not (within 1e-3) unit vectors,
    /// including NaN or infinite coordinates; near-unit points are normalised.
    pub fn project(&self, p: [f64; 3]) -> Option<[f64; 3]> {
        let p = unit(p)?;
        let [r, u, t] = self.frame();
        Some([p.dot(&r), p.dot(&u), p.dot(&t)])
    }
}

/// `p` normalised if it is finite and within 1e-3 of unit length.
fn unit(p: [f64; 3]) -> Option<Vector3<f64>> {
    let p = Vector3::from(p);
    let n = p.norm();
    if n.is_finite() && (n - 1.0).abs() <= 1e-3 {
        Some(p / n)
    } else {
        None
    }
}

/// Largest angle between consecutive points after densification.
const MAX_STEP_RAD: f64 = 0.75 * std::f64::consts::PI / 180.0;

/// Split a polyline into runs of valid points and subdivide each step along
/// the great circle so no step exceeds [`MAX_STEP_RAD`]. Invalid points and
/// (near-)antipodal steps, whose geodesic is undefined, break the line.
fn densify(points: &[[f64; 3]]) -> Vec<Vec<[f64; 3]>> {
    let mut pieces = Vec::new();
    let mut cur: Vec<[f64; 3]> = Vec::new();
    for &p in points {
        let Some(b) = unit(p) else {
            if cur.len() > 1 {
                pieces.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        };
        if let Some(&a) = cur.last() {
            let a = Vector3::from(a);
            let theta = a.dot(&b).clamp(-1.0, 1.0).acos();
            if theta > std::f64::consts::PI - 1e-3 {
                if cur.len() > 1 {
                    pieces.push(std::mem::take(&mut cur));
                }
                cur.clear();
            } else if theta > MAX_STEP_RAD {
                let n = (theta / MAX_STEP_RAD).ceil() as usize;
                let st = theta.sin();
                for k in 1..n {
                    let t = k as f64 / n as f64;
                    let wa = ((1.0 - t) * theta).sin() / st;
                    let wb = (t * theta).sin() / st;
                    cur.push((a * wa + b * wb).into());
                }
            }
        }
        cur.push(b.into());
    }
    if cur.len() > 1 {
        pieces.push(cur);
    }
    pieces
}

/// A polyline in camera coordinates, split at the horizon into runs that lie
/// on the near (depth ≥ 0) and far hemisphere; crossings are put on the rim.
#[derive(Default)]
pub(super) struct Runs {
    /// Runs of (u, v) on the near hemisphere, then on the far one.
    pub(super) front: Vec<Vec<[f64; 2]>>,
    pub(super) back: Vec<Vec<[f64; 2]>>,
}

/// Append the runs of one densified piece of a polyline to `runs`.
fn split_at_horizon(view: &SphereView, piece: &[[f64; 3]], runs: &mut Runs) {
    let [r, u, t] = view.frame();
    let cam: Vec<[f64; 3]> = piece
        .iter()
        .map(|&p| {
            let p = Vector3::from(p);
            [p.dot(&r), p.dot(&u), p.dot(&t)]
        })
        .collect();
    let Some(first) = cam.first() else { return };
    let mut front = first[2] >= 0.0;
    let mut cur = vec![[first[0], first[1]]];
    for w in cam.windows(2) {
        let (a, b) = (w[0], w[1]);
        let b_front = b[2] >= 0.0;
        if b_front != front {
            let s = a[2] / (a[2] - b[2]);
            let (x, y) = (a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]));
            let n = x.hypot(y);
            let c = if n > 1e-12 { [x / n, y / n] } else { [x, y] };
            cur.push(c);
            let done = std::mem::replace(&mut cur, vec![c]);
            if front {
                runs.front.push(done);
            } else {
                runs.back.push(done);
            }
            front = b_front;
        }
        cur.push([b[0], b[1]]);
    }
    if cur.len() > 1 {
        if front {
            runs.front.push(cur);
        } else {
            runs.back.push(cur);
        }
    }
}

/// The runs of a whole polyline: densified, then split at the horizon.
pub(super) fn curve_runs(view: &SphereView, points: &[[f64; 3]]) -> Runs {
    let mut runs = Runs::default();
    for piece in densify(points) {
        split_at_horizon(view, &piece, &mut runs);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{dot, sph};
    use super::super::PanelLayout;
    use super::*;

    const EPS: f64 = 1e-12;

    #[test]
    fn frame_is_orthonormal_and_right_handed() {
        for (a, e) in [(0.0, 0.0), (30.0, 25.0), (-120.0, 89.0), (400.0, -90.0)] {
            let [r, u, t] = SphereView {
                azimuth_deg: a,
                elevation_deg: e,
            }
            .frame();
            for (x, y, want) in [
                (r, r, 1.0),
                (u, u, 1.0),
                (t, t, 1.0),
                (r, u, 0.0),
                (r, t, 0.0),
                (u, t, 0.0),
            ] {
                assert!((x.dot(&y) - want).abs() < 1e-12, "az {a} el {e}");
            }
            assert!((r.cross(&u).dot(&t) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn projection_maps_view_direction_to_centre_and_90_degrees_to_rim() {
        // Camera on +x: the view direction goes to the centre, +y to the right
        // rim, +z to the top rim.
        let v = SphereView {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
        };
        let c = v.project([1.0, 0.0, 0.0]).unwrap();
        assert!(c[0].abs() < EPS && c[1].abs() < EPS && (c[2] - 1.0).abs() < EPS);
        let right = v.project([0.0, 1.0, 0.0]).unwrap();
        assert!((right[0] - 1.0).abs() < EPS && right[1].abs() < EPS && right[2].abs() < EPS);
        let top = v.project([0.0, 0.0, 1.0]).unwrap();
        assert!(top[0].abs() < EPS && (top[1] - 1.0).abs() < EPS && top[2].abs() < EPS);
        let behind = v.project([-1.0, 0.0, 0.0]).unwrap();
        assert!(behind[0].abs() < EPS && behind[1].abs() < EPS && (behind[2] + 1.0).abs() < EPS);

        // A general view: the camera direction is the centre, and every point
        // 90° away from it (a great circle) lands on the rim at depth 0.
        let v = SphereView {
            azimuth_deg: 35.0,
            elevation_deg: 20.0,
        };
        let d = sph(35.0, 20.0);
        let c = v.project(d).unwrap();
        assert!(c[0].abs() < 1e-12 && c[1].abs() < 1e-12 && (c[2] - 1.0).abs() < 1e-12);
        let e1 = sph(35.0 + 90.0, 0.0); // horizontal, perpendicular to d
        let e2 = sph(35.0 + 180.0, 70.0); // "up" in the camera plane
        assert!(dot(d, e1).abs() < 1e-12 && dot(d, e2).abs() < 1e-12);
        for k in 0..12 {
            let (s, co) = (f64::from(k) * 30.0_f64).to_radians().sin_cos();
            let p = [
                co * e1[0] + s * e2[0],
                co * e1[1] + s * e2[1],
                co * e1[2] + s * e2[2],
            ];
            let q = v.project(p).unwrap();
            assert!((q[0].hypot(q[1]) - 1.0).abs() < 1e-12 && q[2].abs() < 1e-12);
        }
        // And in pixels: centre of the sphere area, and radius away.
        let l = PanelLayout::new(300);
        assert_eq!(l.pixel(0.0, 0.0), (150.0, f64::from(l.band) + 150.0));
        let (x, y) = l.pixel(0.0, 1.0);
        assert!((x - 150.0).abs() < EPS && (f64::from(l.band) + 150.0 - y - l.radius).abs() < EPS);
    }

    #[test]
    fn invalid_points_do_not_project() {
        let v = SphereView::default();
        for p in [
            [f64::NAN, 0.0, 1.0],
            [f64::INFINITY, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.5, 0.0, 0.0],
        ] {
            assert!(v.project(p).is_none(), "{p:?}");
        }
        assert!(v.project([1.0 + 1e-4, 0.0, 0.0]).is_some());
    }

    #[test]
    fn densify_breaks_at_invalid_and_antipodal_points_and_bounds_steps() {
        let pieces = densify(&[
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [f64::NAN, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [1.0, 0.0, 0.0],
        ]);
        assert_eq!(pieces.len(), 2);
        for piece in &pieces {
            for w in piece.windows(2) {
                assert!(dot(w[0], w[1]).clamp(-1.0, 1.0).acos() <= MAX_STEP_RAD + 1e-12);
            }
            for p in piece {
                assert!((dot(*p, *p) - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn horizon_split_puts_crossings_on_the_rim() {
        let view = SphereView {
            azimuth_deg: 0.0,
            elevation_deg: 0.0,
        };
        // Equator seen from +x: front half y∈[-1,1] through +x, back half through -x.
        let eq: Vec<[f64; 3]> = (0..=360).map(|i| sph(f64::from(i), 0.0)).collect();
        let runs = curve_runs(&view, &eq);
        assert_eq!(runs.back.len(), 1);
        assert_eq!(runs.front.len(), 2); // starts and ends in front, at lon 0
        for run in runs.front.iter().chain(&runs.back) {
            for &[u, v] in run {
                assert!(u.hypot(v) <= 1.0 + 1e-12);
            }
        }
        let b = &runs.back[0];
        for end in [b[0], b[b.len() - 1]] {
            assert!(
                (end[0].abs() - 1.0).abs() < 1e-9 && end[1].abs() < 1e-9,
                "{end:?}"
            );
        }
    }
}
