//! Products N = N₁ × … × N_k of manifolds, e.g. position and orientation R^3 × SO(3).
//!
//! With N_i ⊂ R^(p_i) the product sits in R^(p₁ + … + p_k) with the ambient coordinates
//! concatenated, and it is the Riemannian product: the closest point, the exponential and
//! the logarithm act factor by factor, and
//!
//! * d²(x, y) = Σ_i d_i²(x_i, y_i) (so the "sum of squares" product metric);
//! * the tangent basis is block diagonal, each factor's basis in its own block of rows and
//!   columns; P = BBᵀ is block diagonal;
//! * every curvature object is block diagonal or blockwise: Π(u, v)_i = Π_i(u_i, v_i),
//!   dP[u] = diag(dP_i[u_i]), d²P[u, v] = diag(d²P_i[u_i, v_i]), Dπ(z) = diag(Dπ_i(z_i)) and the
//!   Hessian of ½d²(·, y) is Σ_i (the factor Hessian ⊕ 0), expressed in whichever basis of
//!   the product the caller passes (so it is exact for any orthonormal basis, not only the
//!   block diagonal one);
//! * jets of π and of geodesics, and derivatives in natural coordinates, are the factors'
//!   side by side;
//! * natural coordinates are concatenated; a rejected value names the factor and the range
//!   of its numbers.
//!
//! This is the "direct sum of several Riemannian manifolds" case of Sec. 3.2 of the paper:
//! all matrices are block diagonal and the factors decouple.

use std::ops::Range;

use super::{
    check_finite, Boundary, InputTolerance, Jet, KnownGeometry, LogDerivatives, LogJet, Manifold,
    ParallelFrame, TangentLogJet,
};

/// The product N₁ × … × N_k of boxed manifolds.
#[derive(Debug)]
pub struct Product {
    factors: Vec<Box<dyn Manifold>>,
    /// Offsets of each factor in the ambient, tangent and natural coordinates (k + 1 each).
    ambient: Vec<usize>,
    tangent: Vec<usize>,
    natural: Vec<usize>,
}

fn offsets(factors: &[Box<dyn Manifold>], size: impl Fn(&dyn Manifold) -> usize) -> Vec<usize> {
    let mut out = vec![0];
    for f in factors {
        out.push(out.last().unwrap() + size(f.as_ref()));
    }
    out
}

/// The short symbol of a factor in the product's name: `euclidean R^3` → `R^3`,
/// `sphere S^2` → `S^2`; products are parenthesised.
pub(crate) fn symbol(name: &str) -> String {
    if name.contains(" × ") {
        return format!("({name})");
    }
    match name.split_once(' ') {
        Some((first, rest))
            if !rest.is_empty() && first.chars().all(|c| c.is_ascii_lowercase()) =>
        {
            rest.to_string()
        }
        _ => name.to_string(),
    }
}

impl Product {
    /// The product of `factors`, in this order (at least one factor is expected; the empty
    /// product is the single point R^0).
    pub fn new(factors: Vec<Box<dyn Manifold>>) -> Self {
        let ambient = offsets(&factors, |m| m.ambient_dim());
        let tangent = offsets(&factors, |m| m.dim());
        let natural = offsets(&factors, |m| m.natural_dim());
        Product {
            factors,
            ambient,
            tangent,
            natural,
        }
    }

    /// The product a × b.
    pub fn pair(a: impl Manifold + 'static, b: impl Manifold + 'static) -> Self {
        Product::new(vec![Box::new(a), Box::new(b)])
    }

    /// The factors, in order.
    pub fn factors(&self) -> &[Box<dyn Manifold>] {
        &self.factors
    }

    /// Ambient coordinates of factor `i` in the product's R^p.
    pub fn ambient_range(&self, i: usize) -> Range<usize> {
        self.ambient[i]..self.ambient[i + 1]
    }

    /// Tangent coordinates (columns of the tangent basis) of factor `i`.
    pub fn tangent_range(&self, i: usize) -> Range<usize> {
        self.tangent[i]..self.tangent[i + 1]
    }

    /// Natural coordinates of factor `i`.
    pub fn natural_range(&self, i: usize) -> Range<usize> {
        self.natural[i]..self.natural[i + 1]
    }

    fn p(&self) -> usize {
        *self.ambient.last().unwrap()
    }

    fn n(&self) -> usize {
        *self.tangent.last().unwrap()
    }

    /// Fill the p × p block-diagonal `out` from per-factor p_i × p_i matrices.
    fn block_diagonal(&self, out: &mut [f64], mut block: impl FnMut(usize, &mut [f64])) {
        let p = self.p();
        out.iter_mut().for_each(|o| *o = 0.0);
        for i in 0..self.factors.len() {
            let r = self.ambient_range(i);
            let pi = r.len();
            let mut m = vec![0.0; pi * pi];
            block(i, &mut m);
            for a in 0..pi {
                out[(r.start + a) * p + r.start..(r.start + a) * p + r.end]
                    .copy_from_slice(&m[a * pi..(a + 1) * pi]);
            }
        }
    }
}

/// Factor by factor (offered by [`Manifold::parallel_frame`] only where every factor has a
/// frame).
impl ParallelFrame for Product {
    fn parallel_transport(&self, x: &[f64], y: &[f64], v: &[f64], out: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            if let Some(frame) = f.parallel_frame() {
                frame.parallel_transport(&x[r.clone()], &y[r.clone()], &v[r.clone()], &mut out[r]);
            }
        }
    }
    /// The factors' charts side by side.
    fn chart(&self, x: &[f64], out: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let (r, c) = (self.ambient_range(i), self.tangent_range(i));
            if let Some(frame) = f.parallel_frame() {
                frame.chart(&x[r], &mut out[c]);
            }
        }
    }
    fn chart_period(&self, a: usize) -> f64 {
        (0..self.factors.len())
            .find(|&i| self.tangent_range(i).contains(&a))
            .and_then(|i| {
                let frame = self.factors[i].parallel_frame()?;
                Some(frame.chart_period(a - self.tangent_range(i).start))
            })
            .unwrap_or(0.0)
    }
}

/// A point is on ∂N where one factor's component is on that factor's boundary; the conormal is
/// that factor's, zero in the other factors' coordinates (at a corner, where several factors'
/// components are on their boundaries, the first such factor's).
impl Boundary for Product {
    fn boundary_conormal(&self, x: &[f64], out: &mut [f64]) -> bool {
        for (i, f) in self.factors.iter().enumerate() {
            let Some(boundary) = f.boundary() else {
                continue;
            };
            let r = self.ambient_range(i);
            let mut nu = vec![0.0; r.len()];
            if boundary.boundary_conormal(&x[r.clone()], &mut nu) {
                out.iter_mut().for_each(|o| *o = 0.0);
                out[r].copy_from_slice(&nu);
                return true;
            }
        }
        false
    }
}

/// Block diagonal: factor i's ∂_x L, ∂_y L in its rows and columns, and its Hessian's four
/// blocks (xx, xy, yx, yy) at its ranges of x and of y.
impl LogDerivatives for Product {
    fn log_jet(&self, x: &[f64], y: &[f64], a: &[f64], out: &mut LogJet) {
        let p = self.p();
        out.jx.iter_mut().for_each(|v| *v = 0.0);
        out.jy.iter_mut().for_each(|v| *v = 0.0);
        out.hess.iter_mut().for_each(|v| *v = 0.0);
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            let pi = r.len();
            let mut jet = LogJet::new(pi);
            f.log_derivatives()
                .expect("every factor offers log derivatives")
                .log_jet(&x[r.clone()], &y[r.clone()], &a[r.clone()], &mut jet);
            let at = (r.start, r.start);
            place_block(&mut out.jx, p, at, &jet.jx, (pi, pi));
            place_block(&mut out.jy, p, at, &jet.jy, (pi, pi));
            place_pair(&mut out.hess, p, r.start, &jet.hess, pi);
        }
    }

    /// Each factor's own tangent jet on its block of the bases, where both bases are block
    /// diagonal (as [`Manifold::tangent_basis`] gives them); the projection otherwise.
    fn tangent_log_jet(
        &self,
        x: &[f64],
        y: &[f64],
        a: &[f64],
        bx: &[f64],
        by: &[f64],
        out: &mut TangentLogJet,
    ) {
        let (p, n) = (self.p(), self.n());
        if !(self.is_block_diagonal(bx) && self.is_block_diagonal(by)) {
            self.log_jet(x, y, a, &mut out.ambient);
            out.project(bx, by);
            return;
        }
        out.fx.iter_mut().for_each(|v| *v = 0.0);
        out.fy.iter_mut().for_each(|v| *v = 0.0);
        out.pair.iter_mut().for_each(|v| *v = 0.0);
        for (i, f) in self.factors.iter().enumerate() {
            let (r, c) = (self.ambient_range(i), self.tangent_range(i));
            let (pi, ni) = (r.len(), c.len());
            let block = |b: &[f64]| -> Vec<f64> {
                (0..pi)
                    .flat_map(|row| b[(r.start + row) * n + c.start..][..ni].to_vec())
                    .collect()
            };
            let mut jet = TangentLogJet::new(pi, ni);
            f.log_derivatives()
                .expect("every factor offers log derivatives")
                .tangent_log_jet(
                    &x[r.clone()],
                    &y[r.clone()],
                    &a[r.clone()],
                    &block(bx),
                    &block(by),
                    &mut jet,
                );
            let at = (r.start, c.start);
            place_block(&mut out.fx, n, at, &jet.fx, (pi, ni));
            place_block(&mut out.fy, n, at, &jet.fy, (pi, ni));
            place_pair(&mut out.pair, n, c.start, &jet.pair, ni);
        }
        debug_assert_eq!(out.fx.len(), p * n);
    }
}

/// Write the row-major `rows × cols` matrix `block` into the row-major matrix `out` with
/// `out_cols` columns, its first entry at (row, col) = `at`.
fn place_block(
    out: &mut [f64],
    out_cols: usize,
    at: (usize, usize),
    block: &[f64],
    (rows, cols): (usize, usize),
) {
    for r in 0..rows {
        let dst = (at.0 + r) * out_cols + at.1;
        out[dst..dst + cols].copy_from_slice(&block[r * cols..(r + 1) * cols]);
    }
}

/// Write a factor's 2k × 2k matrix over (its x coordinates, its y coordinates) into the
/// product's 2K × 2K one over (x, y), the factor's coordinates starting at `start` in each
/// half: local index i < k is global `start + i`, i ≥ k is `K + start + i − k`.
fn place_pair(out: &mut [f64], total: usize, start: usize, local: &[f64], k: usize) {
    for (row, local_row) in local.chunks_exact(2 * k).enumerate() {
        let global_row = (row / k) * total + start + row % k;
        for (half, src) in local_row.chunks_exact(k).enumerate() {
            let dst = global_row * 2 * total + half * total + start;
            out[dst..dst + k].copy_from_slice(src);
        }
    }
}

impl Product {
    /// Whether the p × n basis `b` is zero outside the factors' (ambient, tangent) blocks.
    fn is_block_diagonal(&self, b: &[f64]) -> bool {
        let n = self.n();
        (0..self.factors.len()).all(|i| {
            let c = self.tangent_range(i);
            self.ambient_range(i).all(|row| {
                (0..n)
                    .filter(|col| !c.contains(col))
                    .all(|col| b[row * n + col] == 0.0)
            })
        })
    }
}

impl Manifold for Product {
    fn ambient_dim(&self) -> usize {
        self.p()
    }
    fn dim(&self) -> usize {
        self.n()
    }
    fn natural_dim(&self) -> usize {
        *self.natural.last().unwrap()
    }
    fn name(&self) -> String {
        if self.factors.is_empty() {
            return "R^0".into();
        }
        let parts: Vec<String> = self.factors.iter().map(|f| symbol(&f.name())).collect();
        parts.join(" × ")
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            f.project(&x[r.clone()], &mut out[r]);
        }
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        let n = self.n();
        basis.iter_mut().for_each(|b| *b = 0.0);
        for (i, f) in self.factors.iter().enumerate() {
            let (r, c) = (self.ambient_range(i), self.tangent_range(i));
            let ni = c.len();
            let mut bi = vec![0.0; r.len() * ni];
            f.tangent_basis(&x[r.clone()], &mut bi);
            for a in 0..r.len() {
                basis[(r.start + a) * n + c.start..(r.start + a) * n + c.end]
                    .copy_from_slice(&bi[a * ni..(a + 1) * ni]);
            }
        }
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            f.log(&x[r.clone()], &y[r.clone()], &mut v[r]);
        }
    }
    /// Affine if every factor is (a product of Euclidean spaces is one); a product of spheres
    /// is not a sphere.
    fn known_geometry(&self) -> KnownGeometry {
        if !self.factors.is_empty() && self.factors.iter().all(|f| f.is_affine()) {
            KnownGeometry::Affine
        } else {
            KnownGeometry::General
        }
    }
    /// The factors' frames side by side, if every factor has one.
    fn parallel_frame(&self) -> Option<&dyn ParallelFrame> {
        self.factors
            .iter()
            .all(|f| f.parallel_frame().is_some())
            .then_some(self as &dyn ParallelFrame)
    }
    /// The largest factor's turn.
    fn turn(&self, x: &[f64], y: &[f64]) -> f64 {
        (0..self.factors.len())
            .map(|i| {
                let r = self.ambient_range(i);
                self.factors[i].turn(&x[r.clone()], &y[r])
            })
            .fold(0.0, f64::max)
    }
    /// The factors' side by side (block diagonal), if every factor offers them.
    fn log_derivatives(&self) -> Option<&dyn LogDerivatives> {
        self.factors
            .iter()
            .all(|f| f.log_derivatives().is_some())
            .then_some(self as &dyn LogDerivatives)
    }
    /// The boundary of whichever factors have one (∂(N₁ × N₂) = ∂N₁ × N₂ ∪ N₁ × ∂N₂).
    fn boundary(&self) -> Option<&dyn Boundary> {
        self.factors
            .iter()
            .any(|f| f.boundary().is_some())
            .then_some(self as &dyn Boundary)
    }
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            f.exp(&x[r.clone()], &v[r.clone()], &mut out[r]);
        }
    }
    fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
        self.factors
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let r = self.ambient_range(i);
                f.dist2(&x[r.clone()], &y[r])
            })
            .sum()
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        self.from_natural_within(natural, InputTolerance::Strict, out)
            .map(drop)
    }
    /// The deviation is the largest of the factors'.
    fn from_natural_within(
        &self,
        natural: &[f64],
        tolerance: InputTolerance,
        out: &mut [f64],
    ) -> Result<f64, String> {
        // Check finiteness first so that the component index is the product's own.
        check_finite(natural)?;
        let mut deviation: f64 = 0.0;
        for (i, f) in self.factors.iter().enumerate() {
            let (r, q) = (self.ambient_range(i), self.natural_range(i));
            let d = f
                .from_natural_within(&natural[q.clone()], tolerance, &mut out[r])
                .map_err(|e| {
                    let numbers = if q.len() == 1 {
                        format!("number {}", q.start)
                    } else {
                        format!("numbers {} to {}", q.start, q.end - 1)
                    };
                    format!("{} factor ({numbers}) {e}", symbol(&f.name()))
                })?;
            deviation = deviation.max(d);
        }
        Ok(deviation)
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let (r, q) = (self.ambient_range(i), self.natural_range(i));
            f.to_natural(&x[r], &mut out[q]);
        }
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            f.second_fundamental_form(&x[r.clone()], &u[r.clone()], &v[r.clone()], &mut out[r]);
        }
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.block_diagonal(out, |i, m| {
            let r = self.ambient_range(i);
            self.factors[i].projector_derivative(&x[r.clone()], &u[r], m)
        });
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.block_diagonal(out, |i, m| {
            let r = self.ambient_range(i);
            self.factors[i].projector_second_derivative(&x[r.clone()], &u[r.clone()], &v[r], m)
        });
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        self.block_diagonal(out, |i, m| {
            let r = self.ambient_range(i);
            self.factors[i].project_jacobian(&z[r], m)
        });
    }
    fn project_jet(&self, z: &Jet) -> Jet {
        let mut out = Jet::zeros(self.p());
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            out.set_slice(r.clone(), &f.project_jet(&z.slice(r)));
        }
        out
    }
    fn geodesic_jet(&self, x: &[f64], v: &[f64], t: f64) -> Jet {
        let mut out = Jet::zeros(self.p());
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            out.set_slice(r.clone(), &f.geodesic_jet(&x[r.clone()], &v[r], t));
        }
        out
    }
    fn tangent_to_natural(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let (r, q) = (self.ambient_range(i), self.natural_range(i));
            f.tangent_to_natural(&x[r.clone()], &v[r], &mut out[q]);
        }
    }
    fn acceleration_to_natural(&self, x: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        for (i, f) in self.factors.iter().enumerate() {
            let (r, q) = (self.ambient_range(i), self.natural_range(i));
            f.acceleration_to_natural(&x[r.clone()], &v[r.clone()], &a[r], &mut out[q]);
        }
    }
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        // H = Σ_i Cᵢᵀ Hᵢ Cᵢ with Cᵢ = Bᵢᵀ basis[rows of factor i] (nᵢ × n), Bᵢ and Hᵢ the
        // factor's own basis and Hessian: exact for any orthonormal basis of the product.
        let n = self.n();
        out.iter_mut().for_each(|o| *o = 0.0);
        for (i, f) in self.factors.iter().enumerate() {
            let r = self.ambient_range(i);
            let (pi, ni) = (r.len(), f.dim());
            let mut bi = vec![0.0; pi * ni];
            f.tangent_basis(&x[r.clone()], &mut bi);
            let mut hi = vec![0.0; ni * ni];
            f.half_dist2_hessian(&x[r.clone()], &y[r.clone()], &bi, &mut hi);
            let mut c = vec![0.0; ni * n];
            for a in 0..ni {
                for col in 0..n {
                    c[a * n + col] = (0..pi)
                        .map(|k| bi[k * ni + a] * basis[(r.start + k) * n + col])
                        .sum();
                }
            }
            for a in 0..ni {
                for b in 0..ni {
                    let h = hi[a * ni + b];
                    if h == 0.0 {
                        continue;
                    }
                    for k in 0..n {
                        let hc = h * c[a * n + k];
                        for l in 0..n {
                            out[k * n + l] += hc * c[b * n + l];
                        }
                    }
                }
            }
        }
    }
    fn distance_from(&self, z: &[f64]) -> f64 {
        self.factors
            .iter()
            .enumerate()
            .map(|(i, f)| f.distance_from(&z[self.ambient_range(i)]).powi(2))
            .sum::<f64>()
            .sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::testing::{check_manifold, random_rotation, Rng};
    use crate::manifold::{Circle, Euclidean, Sphere, SO3};

    #[test]
    fn names() {
        assert_eq!(
            Product::pair(Euclidean::new(3), SO3::new()).name(),
            "R^3 × SO(3)"
        );
        assert_eq!(
            Product::pair(Sphere::new(2), Circle::new()).name(),
            "S^2 × S^1"
        );
        let nested = Product::pair(
            Product::pair(Sphere::new(2), Circle::new()),
            Euclidean::new(1),
        );
        assert_eq!(nested.name(), "(S^2 × S^1) × R^1");
    }

    #[test]
    fn r3_times_so3_passes_the_shared_suite() {
        let m = Product::pair(Euclidean::new(3), SO3::new());
        assert_eq!((m.ambient_dim(), m.dim(), m.natural_dim()), (12, 6, 12));
        check_manifold(
            &m,
            &|r: &mut Rng| {
                let mut v: Vec<f64> = r.normal_vec(3).iter().map(|a| 2.0 * a).collect();
                v.extend(random_rotation(r));
                v
            },
            15,
        );
    }

    #[test]
    fn s2_times_circle_passes_the_shared_suite() {
        let m = Product::pair(Sphere::new(2), Circle::new());
        assert_eq!((m.ambient_dim(), m.dim(), m.natural_dim()), (5, 3, 4));
        check_manifold(
            &m,
            &|r: &mut Rng| {
                let mut v = r.unit_vector(3);
                v.push(r.range(-7.0, 7.0));
                v
            },
            20,
        );
    }

    #[test]
    fn structure_is_block_diagonal() {
        let m = Product::pair(Sphere::new(2), Circle::new());
        let mut x = vec![0.0; 5];
        m.from_natural(&[0.0, 0.6, 0.8, 1.0], &mut x).unwrap();
        let mut b = vec![0.0; 15];
        m.tangent_basis(&x, &mut b);
        // rows 0..3 only in columns 0..2, rows 3..5 only in column 2
        for i in 0..5 {
            for a in 0..3 {
                if (i < 3) != (a < 2) {
                    assert_eq!(b[i * 3 + a], 0.0, "basis entry ({i}, {a})");
                }
            }
        }
        let u = [b[0], b[3], b[6], b[9], b[12]]; // first basis vector, sphere block
        let w = [b[2], b[5], b[8], b[11], b[14]]; // last basis vector, circle block
        let mut h = vec![0.0; 5];
        m.second_fundamental_form(&x, &u, &w, &mut h);
        assert!(
            h.iter().all(|a| a.abs() < 1e-15),
            "mixed Π must vanish: {h:?}"
        );
        for mat in [
            {
                let mut o = vec![0.0; 25];
                m.projector_derivative(&x, &u, &mut o);
                o
            },
            {
                let mut o = vec![0.0; 25];
                m.project_jacobian(&[0.1, 1.0, 0.2, -2.0, 0.5], &mut o);
                o
            },
        ] {
            for i in 0..5 {
                for j in 0..5 {
                    if (i < 3) != (j < 3) {
                        assert_eq!(mat[i * 5 + j], 0.0, "off-block entry ({i}, {j})");
                    }
                }
            }
        }
    }

    #[test]
    fn distance_is_the_sum_of_squares() {
        let m = Product::pair(Euclidean::new(3), Circle::new());
        let mut x = vec![0.0; 5];
        let mut y = vec![0.0; 5];
        m.from_natural(&[1.0, 2.0, 3.0, 0.5], &mut x).unwrap();
        m.from_natural(&[1.0, 5.0, 7.0, 2.0], &mut y).unwrap();
        assert!((m.dist2(&x, &y) - (9.0 + 16.0 + 1.5 * 1.5)).abs() < 1e-12);
    }

    #[test]
    fn rejection_names_the_factor() {
        let m = Product::pair(Euclidean::new(3), SO3::new());
        let mut x = vec![0.0; 12];
        let mut bad = vec![1.0, 2.0, 3.0];
        bad.extend([1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]);
        let e = m.from_natural(&bad, &mut x).unwrap_err();
        assert!(
            e.starts_with("SO(3) factor (numbers 3 to 11) has determinant -1"),
            "{e}"
        );
        let mut nan = bad.clone();
        nan[7] = f64::NAN;
        assert_eq!(
            m.from_natural(&nan, &mut x).unwrap_err(),
            "component 7 is not a finite number"
        );
        let s = Product::pair(Sphere::new(2), Circle::new());
        let e = s
            .from_natural(&[0.0, 0.0, 0.0, 1.0], &mut [0.0; 5])
            .unwrap_err();
        assert!(
            e.starts_with("S^2 factor (numbers 0 to 2) is the zero vector"),
            "{e}"
        );
    }

    /// The flat patch [0, 1]² as a mesh of 2n² triangles: an open mesh, boundary on all sides.
    #[cfg(feature = "mesh")]
    fn patch(n: usize) -> crate::TriangleMesh {
        crate::TriangleMesh::height_field([0.0, 0.0], [1.0, 1.0], n, |_, _| 0.0).unwrap()
    }

    /// The shared suite's boundary checks on points of the patch's edges, alone and as the first
    /// factor of patch × R: the conormal is a unit tangent pointing out of N, and the product
    /// reports it in the mesh factor's coordinates.
    #[test]
    #[cfg(feature = "mesh")]
    fn an_open_mesh_factor_gives_the_product_its_boundary() {
        use crate::manifold::testing::check_boundary_points;
        use crate::manifold::MeshSurface;
        let on_edge = |rng: &mut Rng| {
            let t = 0.05 + 0.9 * rng.uniform();
            match (4.0 * rng.uniform()) as usize {
                0 => vec![t, 0.0, 0.0],
                1 => vec![1.0, t, 0.0],
                2 => vec![t, 1.0, 0.0],
                _ => vec![0.0, t, 0.0],
            }
        };
        check_boundary_points(&MeshSurface::new(patch(4)).unwrap(), &on_edge, 40);
        let open = Product::pair(MeshSurface::new(patch(4)).unwrap(), Euclidean::new(1));
        assert!(open.boundary().is_some());
        let with_scalar = |rng: &mut Rng| {
            let mut x = on_edge(rng);
            x.push(2.0 * rng.uniform() - 1.0);
            x
        };
        check_boundary_points(&open, &with_scalar, 40);
        let mut nu = [0.0; 4];
        assert!(open
            .boundary()
            .unwrap()
            .boundary_conormal(&[0.0, 0.5, 0.0, 3.0], &mut nu));
        assert!(
            (nu[0] + 1.0).abs() < 1e-9 && nu[1..].iter().all(|v| v.abs() < 1e-9),
            "{nu:?}"
        );
        let inside = [0.5, 0.5, 0.0, 3.0];
        assert!(!open.boundary().unwrap().boundary_conormal(&inside, &mut nu));
    }

    #[test]
    fn products_combine_their_factors_capabilities() {
        let flat = Product::pair(Euclidean::new(2), Euclidean::new(1));
        assert_eq!(flat.known_geometry(), KnownGeometry::Affine);
        assert!(flat.parallel_frame().is_some() && flat.boundary().is_none());
        let cylinder = Product::pair(Circle::new(), Euclidean::new(1));
        assert_eq!(cylinder.known_geometry(), KnownGeometry::General);
        assert!(cylinder.parallel_frame().is_some());
        let curved = Product::pair(Sphere::new(2), Euclidean::new(1));
        assert!(curved.parallel_frame().is_none() && curved.boundary().is_none());
    }

    /// A map pushed over the patch's boundary, as the first factor of patch × R: the product's
    /// fit is the patch's own fit in the first factor (the product decouples), so the boundary
    /// constraint acts through the product. Before products forwarded their factors' boundary, the
    /// clamped nodes kept an outward gradient no move could reduce and the fit did not converge.
    #[test]
    #[cfg(feature = "mesh")]
    fn a_product_with_an_open_mesh_keeps_its_boundary_constraint() {
        let grid = crate::Grid::rectangle([0.0, 0.0], [1.0, 1.0], [13, 13]).unwrap();
        let target = |u: f64| 0.5 + 1.8 * (u - 0.5);
        let markers = [(0.3, 0.3), (0.7, 0.3), (0.7, 0.7), (0.3, 0.7)];
        let mesh: std::sync::Arc<dyn Manifold> =
            std::sync::Arc::new(crate::manifold::MeshSurface::new(patch(8)).unwrap());
        let mut alone = crate::Problem::with_shared(grid.clone(), mesh).weight(1e3);
        let both: std::sync::Arc<dyn Manifold> = std::sync::Arc::new(Product::new(vec![
            Box::new(crate::manifold::MeshSurface::new(patch(8)).unwrap()),
            Box::new(Euclidean::new(1)),
        ]));
        let mut paired = crate::Problem::with_shared(grid.clone(), both).weight(1e3);
        for (k, (u, v)) in markers.into_iter().enumerate() {
            alone = alone.sample([u, v], [target(u), target(v), 0.0]);
            paired = paired.sample([u, v], [target(u), target(v), 0.0, k as f64]);
        }
        let (alone, paired) = (alone.fit().unwrap(), paired.fit().unwrap());
        assert!(alone.report().converged(), "{:?}", alone.report());
        assert!(paired.report().converged(), "{:?}", paired.report());
        let mut held = 0;
        for (a, b) in alone
            .grid_values()
            .chunks(3)
            .zip(paired.grid_values().chunks(4))
        {
            // the tolerance of both fits (1e-10 relative to the data's scale, 3) and round-off
            for i in 0..3 {
                assert!((a[i] - b[i]).abs() < 1e-8, "{a:?} vs {b:?}");
            }
            assert!(b[..2].iter().all(|&c| (-1e-12..=1.0 + 1e-12).contains(&c)));
            held += usize::from(b[..2].iter().any(|&c| !(1e-9..=1.0 - 1e-9).contains(&c)));
        }
        assert!(held >= 12, "{held} nodes on the boundary");
    }
}
