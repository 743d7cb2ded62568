//! The flat torus T^k = (S^1)^k ⊂ R^(2k), with k angles as natural coordinates.
//!
//! Built as the [`Product`] of k [`Circle`]s, so it is block separable: circle i occupies
//! ambient coordinates 2i, 2i + 1 and tangent coordinate i, and every matrix (tangent basis,
//! P, dP, d²P, Dπ, the Hessian of ½d²) is block diagonal with one 2 × 2 (ambient) or 1 × 1
//! (tangent) block per circle. The metric is the product metric,
//! d²(x, y) = Σ_i Δφ_i² with each Δφ_i ∈ [0, π] the shorter arc of circle i; the embedding
//! in R^(2k) is isometric but not flat as a submanifold (each circle has curvature 1).
//!
//! Angles are in radians; any finite angles are accepted and [`Manifold::to_natural`]
//! returns each in (−π, π].

use super::{Circle, Jet, LogDerivatives, Manifold, ParallelFrame, Product};

/// The torus (S^1)^k; values are k angles in radians.
#[derive(Debug)]
pub struct Torus {
    k: usize,
    product: Product,
}

impl Torus {
    /// The k-torus (S^1)^k (k ≥ 1).
    pub fn new(k: usize) -> Self {
        let circles = (0..k)
            .map(|_| Box::new(Circle::new()) as Box<dyn Manifold>)
            .collect();
        Torus {
            k,
            product: Product::new(circles),
        }
    }

    /// The number k of circles.
    pub fn circles(&self) -> usize {
        self.k
    }

    /// The torus as a product of circles (for block-separable solvers).
    pub fn as_product(&self) -> &Product {
        &self.product
    }
}

impl Clone for Torus {
    fn clone(&self) -> Self {
        Torus::new(self.k)
    }
}

impl PartialEq for Torus {
    fn eq(&self, other: &Self) -> bool {
        self.k == other.k
    }
}

impl Eq for Torus {}

impl Manifold for Torus {
    fn ambient_dim(&self) -> usize {
        2 * self.k
    }
    fn dim(&self) -> usize {
        self.k
    }
    fn natural_dim(&self) -> usize {
        self.k
    }
    fn name(&self) -> String {
        format!("torus T^{}", self.k)
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        self.product.project(x, out)
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        self.product.tangent_basis(x, basis)
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        self.product.log(x, y, v)
    }
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        self.product.exp(x, v, out)
    }
    /// The circles' frames side by side; the k angles as chart.
    fn parallel_frame(&self) -> Option<&dyn ParallelFrame> {
        self.product.parallel_frame()
    }
    /// The largest circle's.
    fn turn(&self, x: &[f64], y: &[f64]) -> f64 {
        self.product.turn(x, y)
    }
    /// The circles' side by side.
    fn log_derivatives(&self) -> Option<&dyn LogDerivatives> {
        self.product.log_derivatives()
    }
    fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
        self.product.dist2(x, y)
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        // Circles accept every finite angle, so the only possible error is a non-finite
        // component, reported with the torus's own index.
        self.product.from_natural(natural, out)
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        self.product.to_natural(x, out)
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.product.second_fundamental_form(x, u, v, out)
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.product.projector_derivative(x, u, out)
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.product.projector_second_derivative(x, u, v, out)
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        self.product.project_jacobian(z, out)
    }
    fn project_jet(&self, z: &Jet) -> Jet {
        self.product.project_jet(z)
    }
    fn geodesic_jet(&self, x: &[f64], v: &[f64], t: f64) -> Jet {
        self.product.geodesic_jet(x, v, t)
    }
    fn tangent_to_natural(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        self.product.tangent_to_natural(x, v, out)
    }
    fn acceleration_to_natural(&self, x: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        self.product.acceleration_to_natural(x, v, a, out)
    }
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        self.product.half_dist2_hessian(x, y, basis, out)
    }
    fn distance_from(&self, z: &[f64]) -> f64 {
        self.product.distance_from(z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::testing::{check_manifold, Rng};
    use std::f64::consts::PI;

    #[test]
    fn torus3_passes_the_shared_suite() {
        let m = Torus::new(3);
        assert_eq!((m.ambient_dim(), m.dim(), m.natural_dim()), (6, 3, 3));
        check_manifold(
            &m,
            &|r: &mut Rng| (0..3).map(|_| r.range(-10.0, 10.0)).collect(),
            25,
        );
    }

    #[test]
    fn is_block_separable() {
        let m = Torus::new(3);
        let mut x = vec![0.0; 6];
        m.from_natural(&[0.3, 2.0, -1.0], &mut x).unwrap();
        let mut b = vec![0.0; 18];
        m.tangent_basis(&x, &mut b);
        let mut jac = vec![0.0; 36];
        m.project_jacobian(&[0.5, 1.0, -2.0, 0.1, 0.3, 0.3], &mut jac);
        let mut dp = vec![0.0; 36];
        m.projector_derivative(&x, &[b[0], b[3], 0.0, 0.0, 0.0, 0.0], &mut dp);
        for i in 0..6 {
            for a in 0..3 {
                if i / 2 != a {
                    assert_eq!(b[i * 3 + a], 0.0, "basis ({i}, {a})");
                }
            }
            for j in 0..6 {
                if i / 2 != j / 2 {
                    assert_eq!(jac[i * 6 + j], 0.0, "Dπ ({i}, {j})");
                    assert_eq!(dp[i * 6 + j], 0.0, "dP ({i}, {j})");
                }
            }
        }
        assert_eq!(m.as_product().factors().len(), 3);
        assert_eq!(m.as_product().ambient_range(1), 2..4);
    }

    #[test]
    fn distance_and_wrapping() {
        let m = Torus::new(2);
        let mut x = vec![0.0; 4];
        let mut y = vec![0.0; 4];
        m.from_natural(&[3.0, 0.0], &mut x).unwrap();
        m.from_natural(&[-3.0 + 4.0 * PI, 0.5], &mut y).unwrap();
        let want = (2.0 * PI - 6.0).powi(2) + 0.25;
        assert!((m.dist2(&x, &y) - want).abs() < 1e-12);
        let mut nat = [0.0; 2];
        m.to_natural(&y, &mut nat);
        assert!((nat[0] + 3.0).abs() < 1e-12 && (nat[1] - 0.5).abs() < 1e-12);
        assert_eq!(
            m.from_natural(&[0.0, f64::NAN], &mut x).unwrap_err(),
            "component 1 is not a finite number"
        );
        assert_eq!(m.name(), "torus T^2");
    }
}
