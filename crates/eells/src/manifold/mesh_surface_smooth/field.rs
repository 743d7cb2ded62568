//! The implicit function of the smooth mesh surface and its derivatives to third order.
//!
//! With the vertices p_i, their unit normals n_i and support radii r_i,
//!
//!   A(x) = Σ_i w_i(x) ⟨n_i, x − p_i⟩,   B(x) = Σ_i w_i(x),   w_i(x) = φ(|x − p_i| / r_i),
//!
//! φ(s) = (1 − s)⁶ (35 s² + 18 s + 3) / 3 for s < 1 and 0 beyond (Wendland's ψ₃,₂, C⁴ as a
//! radial function in R³, normalised to φ(0) = 1). The surface is A = 0 where B > 0, the same
//! set as the weighted mean of the tangent planes f = A / B; A is cheaper to differentiate and
//! has the same tangent planes and shape operator on the zero set (every geometric quantity is
//! invariant under A → h A for h > 0). Writing w = ψ(q), q = |d|² / r², d = x − p:
//!
//! * ψ'(q) = −28 (5s + 1)(1 − s)⁵ / 3, ψ''(q) = 140 (1 − s)⁴, ψ'''(q) = −280 (1 − s)³ / s;
//! * ∇w = 2ψ' d / r², ∇²w = 4ψ'' d dᵀ / r⁴ + 2ψ' I / r²,
//!   ∇³w[u, v] = 8ψ''' (d·u)(d·v) d / r⁶ + 4ψ'' ((u·v) d + (d·v) u + (d·u) v) / r⁴
//!   (ψ''' (d·u)(d·v) d = O(s² r³) → 0 at the vertex itself).

use nalgebra::{Matrix3, Vector3};

/// φ(s), ψ'(q), ψ''(q) and ψ'''(q)·s of the module docs at s = √q ∈ [0, 1).
fn kernel(s: f64) -> [f64; 4] {
    let t = 1.0 - s;
    let t3 = t * t * t;
    let t4 = t3 * t;
    [
        t4 * t * t * (35.0 * s * s + 18.0 * s + 3.0) / 3.0,
        -28.0 * (5.0 * s + 1.0) * t4 * t / 3.0,
        140.0 * t4,
        -280.0 * t3,
    ]
}

/// Values and derivatives of A and B at a point (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct FieldJet {
    pub a: f64,
    pub grad_a: Vector3<f64>,
    pub hess_a: Matrix3<f64>,
    pub b: f64,
    pub grad_b: Vector3<f64>,
    pub hess_b: Matrix3<f64>,
}

/// A uniform hash grid over the vertices' support balls: cell (i, j, k) lists every vertex
/// whose ball |x − p| < r meets the cell's box.
#[derive(Debug)]
struct NeighbourGrid {
    cell: f64,
    origin: Vector3<f64>,
    cells: std::collections::HashMap<[i32; 3], (u32, u32)>,
    entries: Vec<u32>,
}

impl NeighbourGrid {
    fn new(points: &[Vector3<f64>], radii: &[f64]) -> Self {
        let mut sorted = radii.to_vec();
        sorted.sort_by(f64::total_cmp);
        // the median radius: most balls meet 2³ or 3³ cells, a query reads one cell
        let cell = sorted[sorted.len() / 2].max(1e-300);
        let origin = points
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |m, p| m.inf(p));
        let key = |x: f64, o: f64| ((x - o) / cell).floor() as i32;
        let mut pairs: Vec<([i32; 3], u32)> = Vec::new();
        for (i, (p, &r)) in points.iter().zip(radii).enumerate() {
            let lo: [i32; 3] = [0, 1, 2].map(|k| key(p[k] - r, origin[k]));
            let hi: [i32; 3] = [0, 1, 2].map(|k| key(p[k] + r, origin[k]));
            for a in lo[0]..=hi[0] {
                for b in lo[1]..=hi[1] {
                    for c in lo[2]..=hi[2] {
                        pairs.push(([a, b, c], i as u32));
                    }
                }
            }
        }
        pairs.sort_unstable();
        let mut cells = std::collections::HashMap::new();
        let mut entries = Vec::with_capacity(pairs.len());
        let mut start = 0;
        while start < pairs.len() {
            let k = pairs[start].0;
            let mut end = start;
            while end < pairs.len() && pairs[end].0 == k {
                entries.push(pairs[end].1);
                end += 1;
            }
            cells.insert(k, (start as u32, (end - start) as u32));
            start = end;
        }
        NeighbourGrid {
            cell,
            origin,
            cells,
            entries,
        }
    }

    /// The vertices whose support ball may contain x (a superset).
    fn candidates(&self, x: &Vector3<f64>) -> &[u32] {
        let k = [0, 1, 2].map(|i| ((x[i] - self.origin[i]) / self.cell).floor());
        if !k.iter().all(|c| c.abs() < f64::from(i32::MAX)) {
            return &[];
        }
        match self.cells.get(&k.map(|c| c as i32)) {
            Some(&(s, n)) => &self.entries[s as usize..(s + n) as usize],
            None => &[],
        }
    }
}

/// The weighted tangent planes of a mesh: A, B and their derivatives (module docs).
#[derive(Debug)]
pub(super) struct PlaneField {
    points: Vec<Vector3<f64>>,
    normals: Vec<Vector3<f64>>,
    inv_r2: Vec<f64>,
    grid: NeighbourGrid,
}

impl PlaneField {
    pub fn new(points: Vec<Vector3<f64>>, normals: Vec<Vector3<f64>>, radii: &[f64]) -> Self {
        let grid = NeighbourGrid::new(&points, radii);
        PlaneField {
            inv_r2: radii.iter().map(|r| 1.0 / (r * r)).collect(),
            points,
            normals,
            grid,
        }
    }

    /// Call `f(i, d, q)` for every vertex i with q = |d|²/r_i² < 1, d = x − p_i.
    fn for_each(&self, x: &Vector3<f64>, mut f: impl FnMut(usize, Vector3<f64>, f64)) {
        for &i in self.grid.candidates(x) {
            let i = i as usize;
            let d = x - self.points[i];
            let q = d.norm_squared() * self.inv_r2[i];
            if q < 1.0 {
                f(i, d, q);
            }
        }
    }

    /// A, B and their gradients and Hessians at x.
    pub fn jet(&self, x: &Vector3<f64>) -> FieldJet {
        let mut j = FieldJet {
            a: 0.0,
            grad_a: Vector3::zeros(),
            hess_a: Matrix3::zeros(),
            b: 0.0,
            grad_b: Vector3::zeros(),
            hess_b: Matrix3::zeros(),
        };
        self.for_each(x, |i, d, q| {
            let ir2 = self.inv_r2[i];
            let [w, w1, w2, _] = kernel(q.sqrt());
            let n = &self.normals[i];
            let l = n.dot(&d);
            let gw = d * (2.0 * w1 * ir2);
            let hw =
                d * d.transpose() * (4.0 * w2 * ir2 * ir2) + Matrix3::identity() * (2.0 * w1 * ir2);
            j.a += w * l;
            j.grad_a += gw * l + n * w;
            j.hess_a += hw * l + gw * n.transpose() + n * gw.transpose();
            j.b += w;
            j.grad_b += gw;
            j.hess_b += hw;
        });
        j
    }

    /// The third derivative ∇³A[u, v, ·] at x (a vector).
    pub fn third_a(&self, x: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let mut out = Vector3::zeros();
        self.for_each(x, |i, d, q| {
            let ir2 = self.inv_r2[i];
            let s = q.sqrt();
            let [_, w1, w2, w3s] = kernel(s);
            let n = &self.normals[i];
            let l = n.dot(&d);
            let (du, dv) = (d.dot(u), d.dot(v));
            // ψ''' (d·u)(d·v) d with ψ''' = w3s / s; its limit at s = 0 is 0
            let cubic = if s > 1e-12 {
                d * (8.0 * w3s / s * du * dv * ir2 * ir2 * ir2)
            } else {
                Vector3::zeros()
            };
            let t3 = cubic + (d * u.dot(v) + u * dv + v * du) * (4.0 * w2 * ir2 * ir2);
            let hw =
                |a: &Vector3<f64>| d * (4.0 * w2 * ir2 * ir2 * d.dot(a)) + a * (2.0 * w1 * ir2);
            let (hu, hv) = (hw(u), hw(v));
            out += t3 * l + n * hu.dot(v) + hu * n.dot(v) + hv * n.dot(u);
        });
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form derivatives against central differences of the lower ones (step 1e-6 of
    /// the support radius: truncation and round-off both about 1e-9 relative).
    #[test]
    fn derivatives_match_central_differences() {
        let points: Vec<Vector3<f64>> = (0..40)
            .map(|k| {
                let t = k as f64 * 0.7;
                Vector3::new(t.sin(), (1.3 * t).cos(), 0.2 * (0.5 * t).sin())
            })
            .collect();
        let normals: Vec<Vector3<f64>> = points
            .iter()
            .map(|p| (Vector3::new(0.1, 0.2, 1.0) + p * 0.3).normalize())
            .collect();
        let radii: Vec<f64> = (0..40).map(|k| 0.8 + 0.01 * k as f64).collect();
        let f = PlaneField::new(points, normals, &radii);
        let (u, v) = (Vector3::new(0.3, -0.5, 0.8), Vector3::new(-0.7, 0.1, 0.4));
        for x in [Vector3::new(0.1, 0.2, 0.05), Vector3::new(-0.4, 0.5, 0.3)] {
            let j = f.jet(&x);
            assert!(j.b > 0.1, "vertices in range: {}", j.b);
            let h = 1e-6;
            for k in 0..3 {
                let e = Vector3::ith(k, h);
                let (p, m) = (f.jet(&(x + e)), f.jet(&(x - e)));
                let close =
                    |a: f64, b: f64, s: f64| assert!((a - b).abs() < 1e-7 * s, "{a} vs {b}");
                close((p.a - m.a) / (2.0 * h), j.grad_a[k], 1.0 + j.grad_a.norm());
                close((p.b - m.b) / (2.0 * h), j.grad_b[k], 1.0 + j.grad_b.norm());
                for r in 0..3 {
                    let s = 1.0 + j.hess_a.norm() + j.hess_b.norm();
                    close((p.grad_a[r] - m.grad_a[r]) / (2.0 * h), j.hess_a[(r, k)], s);
                    close((p.grad_b[r] - m.grad_b[r]) / (2.0 * h), j.hess_b[(r, k)], s);
                }
            }
            // ∇³A[u, v] = d/dt ∇²A(x + t v) u
            let (p, m) = (f.jet(&(x + v * h)), f.jet(&(x - v * h)));
            let fd = (p.hess_a - m.hess_a) * u / (2.0 * h);
            let t = f.third_a(&x, &u, &v);
            assert!((fd - t).norm() < 1e-6 * (1.0 + t.norm()), "{fd} vs {t}");
        }
    }
}
