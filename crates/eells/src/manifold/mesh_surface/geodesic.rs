//! Polyhedral geodesics on a [`MeshSurface`]: the straightest-geodesic walk (exp), shortest
//! paths by shooting (log, distance), and the paper's refined Dijkstra path.
//!
//! * **Walk** (exp_x(v)): a straight line inside a triangle; at an edge the direction is
//!   rotated about the edge into the next triangle's plane, which keeps its angle with the
//!   edge — the line stays straight in the *unfolding* (the triangles rotated into the start
//!   plane). The walk carries that unfolding, a rotation R with R·(direction now) = (direction
//!   at the start), so any point q of the final triangle has the unfolded position
//!   U(q) = u_end + R (q − end). It stops at a boundary edge.
//! * **Shooting** (log_x(y)): w ← U_w(y) − x, where U_w is the unfolding of the walk along w.
//!   When the walk ends in y's triangle this is the straight line to y in that unfolding, so
//!   the iteration stops after one step once the strip of triangles is right; otherwise it
//!   moves w by the unfolded miss, a Newton-like correction. The result is a straight line in an
//!   unfolding: the exact polyhedral geodesic, |w| = d(x, y) to round-off, and exactly the
//!   inverse of the walk. Shortest paths that bend at a vertex (around a saddle vertex or a
//!   hole) are no straight line in any unfolding; there the iteration does not settle and the
//!   refined Dijkstra path below is the answer.
//! * **Initial guess and fallback** (the paper, Sec. 4.3): Dijkstra (A*, with the straight
//!   distance as the admissible heuristic) on the edge graph from x to y, resampled to points
//!   about 2h apart and relaxed as a discrete harmonic map from [0, 1] with fixed ends,
//!   p_i ← π((p_{i−1} + p_{i+1}) / 2) (Gauss–Seidel sweeps). The fallback refines it to h/2
//!   spacing; its length (a chord polygon with vertices on the surface) underestimates the
//!   geodesic by O(h²) relative on smooth parts.
//! * Near pairs (|y − x| ≤ 2h) start shooting from the chord direction. Every shot is checked
//!   against the Dijkstra path: near a saddle vertex the straight line found can be longer than
//!   the shortest path, which bends at the vertex; then the refined path is the answer.
//! * Points on different components have no path: the distance is the straight one, |y − x|.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use nalgebra::{Matrix3, Vector3};

use super::{reject, MeshSurface, SurfacePoint, NONE};
use crate::mesh::{distance, unit_or_zero};

/// Most triangles a walk may cross before it is cut (a safety net, never reached by sane
/// input: a geodesic of length L crosses about L / h triangles).
const MAX_STEPS: usize = 1_000_000;
/// Shooting iterations before giving up on a straight unfolding.
const MAX_SHOTS: usize = 40;
/// Gauss–Seidel sweeps per resolution level of the harmonic-map refinement.
const SWEEPS: usize = 30;
/// How much shorter (relative) the Dijkstra path, measured on the surface, must be to
/// overrule a shot geodesic: its segments that skip a triangle are chords, shorter than the
/// surface by O(spacing² κ²) ≈ 1e-4 of the length on smooth parts.
const SHORTER: f64 = 3e-3;

/// A shortest path's start: its direction in x's face plane, of length d(x, y).
#[derive(Debug, Clone, Copy)]
pub(super) struct Geodesic {
    pub direction: Vector3<f64>,
    /// Whether it is a straight line in an unfolding (the exact polyhedral geodesic).
    pub exact: bool,
}

/// The result of a walk.
#[derive(Debug, Clone, Copy)]
pub(super) struct Walk {
    pub end: SurfacePoint,
    /// Unit direction of the line on arrival, in the end triangle's plane.
    direction: Vector3<f64>,
    /// Unfolded position of `end` in the start triangle's plane.
    unfolded_end: Vector3<f64>,
    /// Rotation from the end triangle's frame to the start triangle's.
    rotation: Matrix3<f64>,
    hit_boundary: bool,
}

/// Rotation matrix about the unit axis k by the angle θ (Rodrigues). Written out rather than
/// nalgebra's `from_axis_angle`, whose grouping of the same terms rounds differently.
fn rotation(k: &Vector3<f64>, theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    let t = 1.0 - c;
    #[rustfmt::skip]
    let r = Matrix3::new(
        c + t * k[0] * k[0],        t * k[0] * k[1] - s * k[2], t * k[0] * k[2] + s * k[1],
        t * k[1] * k[0] + s * k[2], c + t * k[1] * k[1],        t * k[1] * k[2] - s * k[0],
        t * k[2] * k[0] - s * k[1], t * k[2] * k[1] + s * k[0], c + t * k[2] * k[2],
    );
    r
}

impl MeshSurface {
    /// The tangent vector of a face direction w at x: |w| · P ŵ / |P ŵ| (module docs).
    pub(super) fn face_to_tangent(&self, x: &SurfacePoint, w: Vector3<f64>) -> Vector3<f64> {
        let len = w.norm();
        let pw = reject(w, &Vector3::from(x.normal));
        let r = pw.norm();
        if len == 0.0 || r == 0.0 {
            return pw;
        }
        pw * (len / r)
    }

    /// The face direction of a tangent vector v at x, the inverse of
    /// [`MeshSurface::face_to_tangent`]: the oblique projection of P v along the normal onto
    /// the face plane, rescaled to |P v|.
    pub(super) fn tangent_to_face(&self, x: &SurfacePoint, v: Vector3<f64>) -> Vector3<f64> {
        let n = Vector3::from(x.normal);
        let f = &self.face_normals[x.triangle as usize];
        let v = reject(v, &n);
        let len = v.norm();
        if len == 0.0 {
            return Vector3::zeros();
        }
        let nf = n.dot(f);
        let w = if nf > 0.1 {
            v - n * (v.dot(f) / nf)
        } else {
            // normal and face almost perpendicular (a fold): plain projection
            reject(v, f)
        };
        unit_or_zero(w) * len
    }

    /// Walk the straightest geodesic from `start` along the face direction `w` for |w|.
    pub(super) fn walk(&self, start: &SurfacePoint, w: Vector3<f64>) -> Walk {
        let mut t = start.triangle as usize;
        let w = reject(w, &self.face_normals[t]);
        let len = w.norm();
        let start_position = Vector3::from(start.position);
        let mut result = Walk {
            end: *start,
            unfolded_end: start_position,
            rotation: Matrix3::identity(),
            hit_boundary: false,
            direction: Vector3::zeros(),
        };
        if len == 0.0 || !len.is_finite() {
            return result;
        }
        let d0 = w * (1.0 / len);
        let mut d = d0;
        let mut bary = start.barycentric;
        let mut remaining = len;
        let mut rot = Matrix3::identity();
        let mut entry = 3usize; // corner opposite the entry edge (3: none)
        let tris = self.mesh.triangles();
        let verts = self.mesh.vertices();
        for _ in 0..MAX_STEPS {
            let g = &self.gradients[t];
            let db = g.map(|gi| gi.dot(&d));
            let mut s_min = f64::INFINITY;
            let mut j_min = 3;
            for i in 0..3 {
                if i != entry && db[i] < 0.0 {
                    let s = bary[i].max(0.0) / -db[i];
                    if s < s_min {
                        s_min = s;
                        j_min = i;
                    }
                }
            }
            if j_min == 3 || s_min >= remaining {
                // ends inside this triangle
                let mut b = [0.0; 3];
                for i in 0..3 {
                    b[i] = (bary[i] + remaining * db[i]).max(0.0);
                }
                let sum = b[0] + b[1] + b[2];
                b = if sum > 0.0 { b.map(|c| c / sum) } else { bary };
                result.end = self.surface_point(t as u32, b);
                result.unfolded_end = start_position + d0 * len;
                result.rotation = rot;
                result.direction = d;
                return result;
            }
            // move to the exit edge (opposite corner j), exactly onto it
            let j = j_min;
            let (a, c) = ((j + 1) % 3, (j + 2) % 3);
            let ba = (bary[a] + s_min * db[a]).max(0.0);
            let bc = (bary[c] + s_min * db[c]).max(0.0);
            let tau = if ba + bc > 0.0 { bc / (ba + bc) } else { 0.5 };
            let (va, vc) = (tris[t][a], tris[t][c]);
            remaining -= s_min;
            let nb = self.neighbors[t][j];
            if nb == NONE {
                let mut b = [0.0; 3];
                b[a] = 1.0 - tau;
                b[c] = tau;
                result.end = self.surface_point(t as u32, b);
                result.unfolded_end = start_position + d0 * (len - remaining);
                result.rotation = rot;
                result.direction = d;
                result.hit_boundary = true;
                return result;
            }
            let nb = nb as usize;
            // rotate the direction about the edge into the neighbour's plane
            let k =
                unit_or_zero(Vector3::from(verts[vc as usize]) - Vector3::from(verts[va as usize]));
            let (n0, n1) = (&self.face_normals[t], &self.face_normals[nb]);
            let theta = n0.cross(n1).dot(&k).atan2(n0.dot(n1));
            let q = rotation(&k, theta);
            d = unit_or_zero(reject(q * d, n1));
            rot *= q.transpose();
            // barycentric coordinates of the edge point in the neighbour
            let tn = tris[nb];
            let mut b = [0.0; 3];
            let mut opposite = 3;
            for i in 0..3 {
                if tn[i] == va {
                    b[i] = 1.0 - tau;
                } else if tn[i] == vc {
                    b[i] = tau;
                } else {
                    opposite = i;
                }
            }
            bary = b;
            entry = opposite;
            t = nb;
        }
        result.rotation = rot;
        result.direction = d;
        result.hit_boundary = true;
        result
    }

    /// The shortest path from `x` to `y` (module docs).
    /// The shortest path from `x` to `y`, always computed from the lexicographically smaller
    /// end and reversed if needed, so that d(x, y) = d(y, x) exactly even where two geodesics
    /// of almost equal length pass a vertex on either side and shooting could find either.
    pub(super) fn geodesic(&self, x: &SurfacePoint, y: &SurfacePoint) -> Geodesic {
        if x.position <= y.position {
            return self.forward(x, y).0;
        }
        let (g, far) = self.forward(y, x);
        if g.exact {
            // walk the line from y and take its arrival direction at x, reversed
            let walk = self.walk(y, g.direction);
            if walk.end.triangle == x.triangle && !walk.hit_boundary {
                return Geodesic {
                    direction: walk.direction * -g.direction.norm(),
                    exact: true,
                };
            }
            // x on an edge, reached through the other triangle: solve from x instead
            return self.forward(x, y).0;
        }
        Geodesic {
            direction: far,
            exact: false,
        }
    }

    /// The geodesic from x to y, and (for the refined-Dijkstra fallback) the direction of the
    /// same path at y towards x.
    fn forward(&self, x: &SurfacePoint, y: &SurfacePoint) -> (Geodesic, Vector3<f64>) {
        let chord = Vector3::from(y.position) - Vector3::from(x.position);
        let f = &self.face_normals[x.triangle as usize];
        let fy = &self.face_normals[y.triangle as usize];
        if x.triangle == y.triangle || chord.norm() == 0.0 {
            let g = Geodesic {
                direction: chord,
                exact: true,
            };
            return (g, -chord);
        }
        let exact = |direction| {
            (
                Geodesic {
                    direction,
                    exact: true,
                },
                Vector3::zeros(),
            )
        };
        // the direction in `face`'s plane of the segment a → b, of length `len`
        let along = |a: [f64; 3], b: [f64; 3], face: &Vector3<f64>, len: f64| {
            unit_or_zero(reject(Vector3::from(b) - Vector3::from(a), face)) * len
        };
        // near pairs start from the chord (cheaper and closer than the path's first chord)
        let near = if chord.norm() <= 2.0 * self.mean_edge {
            self.shoot(x, y, along(x.position, y.position, f, chord.norm()))
        } else {
            None
        };
        // Start from the path's first chord; a shot geodesic is kept unless the path, measured
        // on the surface, is shorter (it went another way: around a hole, or through a saddle
        // vertex that a straight line can only pass on one side).
        let start = |p: &[[f64; 3]]| along(p[0], p[1], f, polyline_length(p));
        let Some(coarse) = self.harmonic_path(x, y, false) else {
            return (
                self.unreachable(x, chord),
                self.unreachable(y, -chord).direction,
            );
        };
        let coarse_len = self.surface_length(&coarse);
        if let Some(w) = near.or_else(|| self.shoot(x, y, start(&coarse))) {
            if coarse_len >= w.norm() * (1.0 - SHORTER) {
                return exact(w);
            }
        }
        let fine = self.harmonic_path(x, y, true).unwrap_or(coarse);
        let fine_len = self.surface_length(&fine);
        if let Some(w) = self.shoot(x, y, start(&fine)) {
            if fine_len >= w.norm() * (1.0 - SHORTER) {
                return exact(w);
            }
        }
        let n = fine.len();
        let back = along(fine[n - 1], fine[n - 2], fy, fine_len);
        let g = Geodesic {
            direction: along(fine[0], fine[1], f, fine_len),
            exact: false,
        };
        (g, back)
    }

    /// Shooting from the face direction `w` (module docs): the direction of the straight line
    /// to y in an unfolding, or `None` if the iteration does not settle (or hits a boundary).
    fn shoot(
        &self,
        x: &SurfacePoint,
        y: &SurfacePoint,
        mut w: Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        let f = &self.face_normals[x.triangle as usize];
        let mut previous = f64::INFINITY;
        for _ in 0..MAX_SHOTS {
            let walk = self.walk(x, w);
            if walk.hit_boundary {
                return None;
            }
            let miss = Vector3::from(y.position) - Vector3::from(walk.end.position);
            let target = walk.unfolded_end + walk.rotation * miss;
            let w_new = reject(target - Vector3::from(x.position), f);
            let change = (w_new - w).norm();
            if walk.end.triangle == y.triangle && change <= 1e-13 * (w.norm() + self.mean_edge) {
                return Some(w_new);
            }
            // Near a vertex the strip flips from side to side; halve the step when the
            // correction stops shrinking.
            let step = if change > 0.5 * previous { 0.5 } else { 1.0 };
            previous = change;
            w += (w_new - w) * step;
        }
        None
    }

    fn unreachable(&self, x: &SurfacePoint, chord: Vector3<f64>) -> Geodesic {
        let f = &self.face_normals[x.triangle as usize];
        Geodesic {
            direction: unit_or_zero(reject(chord, f)) * chord.norm(),
            exact: false,
        }
    }

    /// Dijkstra's path from x to y relaxed as a discrete harmonic map from [0, 1] with fixed
    /// ends (module docs); `fine` refines it to h/2 spacing. Computed from the
    /// lexicographically smaller end, so that both directions give the same polygon.
    /// `None` if y is not reachable from x.
    pub(super) fn harmonic_path(
        &self,
        x: &SurfacePoint,
        y: &SurfacePoint,
        fine: bool,
    ) -> Option<Vec<[f64; 3]>> {
        let swap = y.position < x.position;
        let (a, b) = if swap { (y, x) } else { (x, y) };
        let raw = self.dijkstra(a, b)?;
        let len = polyline_length(&raw);
        let h = self.mean_edge;
        // coarse to fine: relax at spacing ≈ 8h (or 4 points), then halve the spacing down to
        // 2h (initial guess) or h/2 (fallback), relaxing at each level, so that every level
        // only has to remove the wiggles of its own scale
        let target = if fine { 0.5 * h } else { 2.0 * h };
        let mut k = ((len / (8.0 * h)).ceil() as usize).clamp(4, 256);
        let mut p = resample(&raw, k);
        self.relax(&mut p);
        while len / (k as f64) > target && k < 2048 {
            p = self.refine(&p);
            k *= 2;
            self.relax(&mut p);
        }
        if swap {
            p.reverse();
        }
        Some(p)
    }

    /// Length of a polygon with vertices on the surface, measured *on* the surface where
    /// consecutive vertices lie in adjacent triangles and the segment crosses their shared edge
    /// (straight in the unfolding of the pair), as the chord elsewhere (same triangle: exact;
    /// around a corner: slightly short). A chord across a crease is shorter than any path on the
    /// surface by up to |segment|·(1 − cos(φ/2)) for dihedral angle φ, which would let a coarse
    /// path on a creased mesh look shorter than the true geodesic.
    ///
    /// Measured from the lexicographically smaller end, so that a polygon and its reverse have
    /// the same length (the pair rule can differ by direction where a vertex lies on an edge).
    pub(super) fn surface_length(&self, p: &[[f64; 3]]) -> f64 {
        let mut located: Vec<SurfacePoint> = p.iter().map(|q| self.closest_point(*q)).collect();
        if p[p.len() - 1] < p[0] {
            located.reverse();
        }
        located
            .windows(2)
            .map(|w| self.pair_length(&w[0], &w[1]))
            .sum()
    }

    /// Surface distance of two points in adjacent triangles whose straight line crosses the
    /// shared edge (see [`MeshSurface::surface_length`]); the chord otherwise.
    fn pair_length(&self, a: &SurfacePoint, b: &SurfacePoint) -> f64 {
        let chord = distance(b.position, a.position);
        let (ta, tb) = (a.triangle as usize, b.triangle as usize);
        if ta == tb {
            return chord;
        }
        let Some(j) = (0..3).find(|&j| self.neighbors[ta][j] == tb as u32) else {
            return chord;
        };
        let tris = self.mesh.triangles();
        let verts = self.mesh.vertices();
        let (va, vc) = (
            Vector3::from(verts[tris[ta][(j + 1) % 3] as usize]),
            Vector3::from(verts[tris[ta][(j + 2) % 3] as usize]),
        );
        let k = unit_or_zero(vc - va);
        let (n0, n1) = (&self.face_normals[ta], &self.face_normals[tb]);
        let theta = n0.cross(n1).dot(&k).atan2(n0.dot(n1));
        // rotate b about the shared edge into a's plane (the inverse of a → b's rotation)
        let q = rotation(&k, -theta);
        let ub = va + q * (Vector3::from(b.position) - va);
        // where the straight line a → ub meets the edge line, as a fraction of the edge
        let pa = Vector3::from(a.position);
        let d = ub - pa;
        let e = vc - va;
        let denom = d.cross(&e).dot(n0);
        let straight = d.norm();
        if denom.abs() > 1e-300 {
            let s = (va - pa).cross(&e).dot(n0) / denom; // along a → ub
            let t = (va - pa).cross(&d).dot(n0) / denom; // along the edge
            if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
                return straight;
            }
        }
        // the line passes the shared edge beyond an end, through a third triangle: chord
        chord
    }

    /// Gauss–Seidel sweeps of p_i ← π((p_{i−1} + p_{i+1}) / 2), ends fixed.
    fn relax(&self, p: &mut [[f64; 3]]) {
        for _ in 0..SWEEPS {
            for i in 1..p.len() - 1 {
                let mid = (Vector3::from(p[i - 1]) + Vector3::from(p[i + 1])) * 0.5;
                p[i] = self.closest_point(mid.into()).position;
            }
        }
    }

    /// Insert the projected midpoint of every segment.
    fn refine(&self, p: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut out = Vec::with_capacity(2 * p.len());
        for i in 0..p.len() - 1 {
            out.push(p[i]);
            let mid = (Vector3::from(p[i]) + Vector3::from(p[i + 1])) * 0.5;
            out.push(self.closest_point(mid.into()).position);
        }
        out.push(p[p.len() - 1]);
        out
    }

    /// A* on the edge graph, with x and y joined to their triangles' corners; the polygon
    /// x, v_1, …, v_k, y.
    fn dijkstra(&self, x: &SurfacePoint, y: &SurfacePoint) -> Option<Vec<[f64; 3]>> {
        let verts = self.mesh.vertices();
        let tris = self.mesh.triangles();
        let nv = verts.len();
        let (source, target) = (nv, nv + 1);
        let pos = |i: usize| -> [f64; 3] {
            if i == source {
                x.position
            } else if i == target {
                y.position
            } else {
                verts[i]
            }
        };
        let heuristic = |i: usize| distance(pos(i), y.position);
        let target_corners = tris[y.triangle as usize].map(|c| c as usize);
        // sparse labels: a search between near points touches a few dozen vertices, and
        // clearing arrays the size of the mesh would dominate it
        let mut label: HashMap<usize, (f64, usize)> = HashMap::new();
        let mut heap = BinaryHeap::new();
        label.insert(source, (0.0, usize::MAX));
        heap.push(State {
            f: heuristic(source),
            node: source,
        });
        while let Some(State { node, .. }) = heap.pop() {
            if node == target {
                break;
            }
            let g = label[&node].0;
            let mut relax = |next: usize, heap: &mut BinaryHeap<State>| {
                let cand = g + distance(pos(next), pos(node));
                let known = label.get(&next).map_or(f64::INFINITY, |l| l.0);
                if cand < known {
                    label.insert(next, (cand, node));
                    heap.push(State {
                        f: cand + heuristic(next),
                        node: next,
                    });
                }
            };
            if node == source {
                for c in tris[x.triangle as usize] {
                    relax(c as usize, &mut heap);
                }
                continue;
            }
            let (s, e) = (
                self.adjacency_start[node] as usize,
                self.adjacency_start[node + 1] as usize,
            );
            for &n in &self.adjacency[s..e] {
                relax(n as usize, &mut heap);
            }
            if target_corners.contains(&node) {
                relax(target, &mut heap);
            }
        }
        if !label.contains_key(&target) {
            return None;
        }
        let mut nodes = vec![target];
        while let Some(&last) = nodes.last() {
            if last == source {
                break;
            }
            nodes.push(label[&last].1);
        }
        nodes.reverse();
        Some(nodes.into_iter().map(pos).collect())
    }
}

/// Heap entry ordered by smallest f = g + heuristic.
#[derive(Debug, Clone, Copy)]
struct State {
    f: f64,
    node: usize,
}

impl PartialEq for State {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for State {}
impl PartialOrd for State {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for State {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.node.cmp(&self.node))
    }
}

pub(super) fn polyline_length(p: &[[f64; 3]]) -> f64 {
    p.windows(2).map(|w| distance(w[1], w[0])).sum()
}

/// `k + 1` points at equal arc length along the polygon (ends kept exactly).
fn resample(p: &[[f64; 3]], k: usize) -> Vec<[f64; 3]> {
    let total = polyline_length(p);
    let mut out = Vec::with_capacity(k + 1);
    out.push(p[0]);
    let mut seg = 0;
    let mut seg_start = 0.0;
    for i in 1..k {
        let s = total * i as f64 / k as f64;
        while seg + 1 < p.len() - 1 && seg_start + distance(p[seg + 1], p[seg]) < s {
            seg_start += distance(p[seg + 1], p[seg]);
            seg += 1;
        }
        let l = distance(p[seg + 1], p[seg]);
        let t = if l > 0.0 {
            ((s - seg_start) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (Vector3::from(p[seg]), Vector3::from(p[seg + 1]));
        out.push((a + (b - a) * t).into());
    }
    out.push(p[p.len() - 1]);
    out
}
