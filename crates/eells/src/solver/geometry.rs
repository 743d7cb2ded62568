//! Per-node geometry of an iterate: tangent bases, second fundamental forms, boundary
//! conormals, and the projector derivatives at a stencil centre.

use crate::manifold::Manifold;

/// Per-node geometry at the current iterate: tangent bases and second fundamental forms.
pub(crate) struct Geometry {
    pub basis: Vec<f64>,
    sff: Vec<f64>,
    /// Nodes on ∂N with their outward unit conormal in tangent coordinates, a = Bᵀν / |Bᵀν|
    /// (empty unless N has a [`Manifold::boundary`]).
    pub boundary: Vec<(usize, Vec<f64>)>,
}

impl Geometry {
    pub fn compute(man: &dyn Manifold, psi: &[f64], nodes: usize, with_sff: bool) -> Self {
        Self::compute_aligned(man, psi, nodes, with_sff, None)
    }

    /// [`Geometry::compute`] with every two-dimensional tangent basis turned towards the one
    /// in `previous` (the last iterate's, same layout): B ← B R with R the orthogonal polar
    /// factor of Bᵀ B_prev, the orthonormal basis of the new tangent plane closest to the old
    /// one. Any orthonormal basis gives the same Newton step, but the manifolds' own bases are
    /// not continuous functions of the point (the sphere's Householder basis switches with the
    /// largest coordinate; no continuous frame exists on S²), and a node whose basis switched
    /// between steps turns its rows of the Newton matrix, so that the previous factorisation is
    /// no preconditioner for the next system ([`super::FactorReuse`]). Only for m = 2 (S², surfaces):
    /// S¹, tori and products of them have parallel frames already, which the log-map
    /// assembly relies on, and SO(3)'s basis is continuous.
    pub fn compute_aligned(
        man: &dyn Manifold,
        psi: &[f64],
        nodes: usize,
        with_sff: bool,
        previous: Option<&[f64]>,
    ) -> Self {
        let (p, m) = (man.ambient_dim(), man.dim());
        let mut basis = vec![0.0; nodes * p * m];
        let previous = previous.filter(|b| m == 2 && b.len() == basis.len());
        // The conormal is asked right after the basis of the same point, so that a mesh's
        // closest-point cache answers it instead of a second BVH query per node.
        let with_boundary = man.boundary();
        let mut boundary = Vec::new();
        let mut nu = vec![0.0; p];
        for j in 0..nodes {
            let x = &psi[j * p..(j + 1) * p];
            let b = &mut basis[j * p * m..(j + 1) * p * m];
            man.tangent_basis(x, b);
            if let Some(prev) = previous {
                align_plane_basis(b, &prev[j * p * m..(j + 1) * p * m], p);
            }
            if with_boundary.is_some_and(|bd| bd.boundary_conormal(x, &mut nu)) {
                let mut a: Vec<f64> = (0..m)
                    .map(|c| (0..p).map(|i| b[i * m + c] * nu[i]).sum())
                    .collect();
                let len = a.iter().map(|v| v * v).sum::<f64>().sqrt();
                if len > 1e-6 {
                    a.iter_mut().for_each(|v| *v /= len);
                    boundary.push((j, a));
                }
            }
        }
        let mut sff = Vec::new();
        if with_sff && !man.is_affine() {
            sff = vec![0.0; nodes * m * m * p];
            let mut u = vec![0.0; p];
            let mut w = vec![0.0; p];
            let mut tmp = vec![0.0; p];
            for j in 0..nodes {
                let x = &psi[j * p..(j + 1) * p];
                let b = &basis[j * p * m..(j + 1) * p * m];
                for a in 0..m {
                    for c in a..m {
                        for i in 0..p {
                            u[i] = b[i * m + a];
                            w[i] = b[i * m + c];
                        }
                        let base = j * m * m * p;
                        man.second_fundamental_form(x, &u, &w, &mut tmp);
                        sff[base + (a * m + c) * p..base + (a * m + c + 1) * p]
                            .copy_from_slice(&tmp);
                        sff[base + (c * m + a) * p..base + (c * m + a + 1) * p]
                            .copy_from_slice(&tmp);
                    }
                }
            }
        }
        Geometry {
            basis,
            sff,
            boundary,
        }
    }

    pub fn basis(&self, j: usize, p: usize, m: usize) -> &[f64] {
        &self.basis[j * p * m..(j + 1) * p * m]
    }

    pub fn sff(&self, j: usize, p: usize, m: usize) -> &[f64] {
        &self.sff[j * m * m * p..(j + 1) * m * m * p]
    }
}

/// Turn the orthonormal basis `b` (p × 2, row-major) of a plane by the orthogonal 2 × 2 matrix
/// R closest to M = bᵀ `prev` (its polar factor), in place: b ← b R. For 2 × 2 matrices the
/// polar factor is (M + s·cof M) / √|det(M + s·cof M)| with s = sign(det M) (a rotation for
/// det M > 0, a reflection for det M < 0); if M is singular (the planes are perpendicular) `b`
/// is left as it is.
fn align_plane_basis(b: &mut [f64], prev: &[f64], p: usize) {
    let mut mm = [0.0; 4];
    for a in 0..2 {
        for c in 0..2 {
            mm[a * 2 + c] = (0..p).map(|i| b[i * 2 + a] * prev[i * 2 + c]).sum();
        }
    }
    let det = mm[0] * mm[3] - mm[1] * mm[2];
    if det.abs() < 1e-12 {
        return;
    }
    let s = det.signum();
    // cofactor matrix of [[a, b], [c, d]] is [[d, −c], [−b, a]]
    let r = [
        mm[0] + s * mm[3],
        mm[1] - s * mm[2],
        mm[2] - s * mm[1],
        mm[3] + s * mm[0],
    ];
    let norm = (r[0] * r[3] - r[1] * r[2]).abs().sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return;
    }
    let r = r.map(|v| v / norm);
    for i in 0..p {
        let (u, v) = (b[i * 2], b[i * 2 + 1]);
        b[i * 2] = u * r[0] + v * r[2];
        b[i * 2 + 1] = u * r[1] + v * r[3];
    }
}

/// Projector derivatives at one stencil centre: dP\[b_a\] and d²P\[b_a, b_b\], p × p each.
#[derive(Default)]
pub(crate) struct CenterGeometry {
    dp: Vec<f64>,
    d2p: Vec<f64>,
}

impl CenterGeometry {
    pub fn compute(
        &mut self,
        man: &dyn Manifold,
        x: &[f64],
        basis: &[f64],
        first: bool,
        second: bool,
    ) {
        let (p, m) = (man.ambient_dim(), man.dim());
        let col = |a: usize| -> Vec<f64> { (0..p).map(|i| basis[i * m + a]).collect() };
        if first {
            self.dp.resize(m * p * p, 0.0);
            for a in 0..m {
                man.projector_derivative(x, &col(a), &mut self.dp[a * p * p..(a + 1) * p * p]);
            }
        }
        if second {
            self.d2p.resize(m * m * p * p, 0.0);
            for a in 0..m {
                for b in a..m {
                    let off = (a * m + b) * p * p;
                    man.projector_second_derivative(
                        x,
                        &col(a),
                        &col(b),
                        &mut self.d2p[off..off + p * p],
                    );
                    if a != b {
                        let src: Vec<f64> = self.d2p[off..off + p * p].to_vec();
                        let off2 = (b * m + a) * p * p;
                        self.d2p[off2..off2 + p * p].copy_from_slice(&src);
                    }
                }
            }
        }
    }

    /// t_a = dP\[b_a\] r for every a (m × p), into `t`.
    pub fn dp_times(&self, r: &[f64], p: usize, m: usize, t: &mut [f64]) {
        for a in 0..m {
            let d = &self.dp[a * p * p..(a + 1) * p * p];
            for i in 0..p {
                t[a * p + i] = (0..p).map(|k| d[i * p + k] * r[k]).sum();
            }
        }
    }

    pub fn d2p(&self, a: usize, b: usize, p: usize, m: usize) -> &[f64] {
        let off = (a * m + b) * p * p;
        &self.d2p[off..off + p * p]
    }
}

#[cfg(test)]
mod tests {
    use super::align_plane_basis;

    fn columns(b: &[f64]) -> ([f64; 3], [f64; 3]) {
        ([b[0], b[2], b[4]], [b[1], b[3], b[5]])
    }

    fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    /// The aligned basis spans the same plane, stays orthonormal, and equals the previous basis
    /// when that spans the same plane, whether the two differ by a rotation or a reflection; a
    /// tilted plane gets the basis closest to the previous one (compared with 3600 rotations
    /// of the fresh basis, the polar factor is at least as close as the best of them).
    #[test]
    fn plane_basis_turns_towards_the_previous_one() {
        // an orthonormal basis of the plane x + 2y + 2z = 0 (rows = coordinates, 2 columns)
        let u = [2.0 / 3.0, -2.0 / 3.0, 1.0 / 3.0];
        let v = [2.0 / 3.0, 1.0 / 3.0, -2.0 / 3.0];
        for (angle, flip) in [(0.3, false), (2.5, false), (-1.9, true), (3.1, true)] {
            let (c, s) = (f64::cos(angle), f64::sin(angle));
            let sign = if flip { -1.0 } else { 1.0 };
            let prev: Vec<f64> = (0..3)
                .flat_map(|i| [c * u[i] + s * v[i], sign * (-s * u[i] + c * v[i])])
                .collect();
            let mut b: Vec<f64> = (0..3).flat_map(|i| [u[i], v[i]]).collect();
            align_plane_basis(&mut b, &prev, 3);
            let err = b
                .iter()
                .zip(&prev)
                .map(|(a, p)| (a - p).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-14, "angle {angle} flip {flip}: {err:e}");
        }
        // previous basis of a tilted plane: the result is orthonormal, in the fresh plane, and
        // no rotation of the fresh basis is closer to the previous one
        let prev = [0.9, 0.1, -0.3, 0.8, 0.3, 0.55];
        let (p0, p1) = columns(&prev);
        let mut b: Vec<f64> = (0..3).flat_map(|i| [u[i], v[i]]).collect();
        align_plane_basis(&mut b, &prev, 3);
        let (b0, b1) = columns(&b);
        let normal = [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0];
        assert!((dot(&b0, &b0) - 1.0).abs() < 1e-14 && (dot(&b1, &b1) - 1.0).abs() < 1e-14);
        assert!(dot(&b0, &b1).abs() < 1e-14);
        assert!(dot(&b0, &normal).abs() < 1e-14 && dot(&b1, &normal).abs() < 1e-14);
        let fit = |x: &[f64; 3], y: &[f64; 3]| dot(x, &p0) + dot(y, &p1);
        let best = (0..3600)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 3600.0;
                let (c, s) = (t.cos(), t.sin());
                let x = [0, 1, 2].map(|i| c * u[i] + s * v[i]);
                let y = [0, 1, 2].map(|i| -s * u[i] + c * v[i]);
                fit(&x, &y).max(fit(&x, &y.map(|e| -e)))
            })
            .fold(f64::MIN, f64::max);
        assert!(fit(&b0, &b1) >= best - 1e-12, "{} < {best}", fit(&b0, &b1));
    }
}
