//! N = R^p, the flat case: the Eells energy (1) is the classical thin-plate energy.

use super::{check_finite, Jet, KnownGeometry, LogDerivatives, Manifold, ParallelFrame};

/// Euclidean space R^p. Values are p plain numbers; every operation is the identity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Euclidean {
    dim: usize,
}

impl Euclidean {
    /// R^dim; `dim` ≥ 1 (checked by the problem builder, which names the field).
    pub const fn new(dim: usize) -> Self {
        Euclidean { dim }
    }
}

/// The identity: R^p is its own chart, and transport does not change a vector.
impl ParallelFrame for Euclidean {
    fn parallel_transport(&self, _x: &[f64], _y: &[f64], v: &[f64], out: &mut [f64]) {
        out.copy_from_slice(v);
    }
    fn chart(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
    }
    fn chart_period(&self, _a: usize) -> f64 {
        0.0
    }
}

impl Manifold for Euclidean {
    fn ambient_dim(&self) -> usize {
        self.dim
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn natural_dim(&self) -> usize {
        self.dim
    }
    fn name(&self) -> String {
        format!("euclidean R^{}", self.dim)
    }
    fn known_geometry(&self) -> KnownGeometry {
        KnownGeometry::Affine
    }
    fn parallel_frame(&self) -> Option<&dyn ParallelFrame> {
        Some(self)
    }
    /// In closed form (see the `log_jet` module).
    fn log_derivatives(&self) -> Option<&dyn LogDerivatives> {
        Some(self)
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
    }
    fn tangent_basis(&self, _x: &[f64], basis: &mut [f64]) {
        let p = self.dim;
        basis.iter_mut().for_each(|b| *b = 0.0);
        for i in 0..p {
            basis[i * p + i] = 1.0;
        }
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        for i in 0..self.dim {
            v[i] = y[i] - x[i];
        }
    }
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        for i in 0..self.dim {
            out[i] = x[i] + v[i];
        }
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        check_finite(natural)?;
        out.copy_from_slice(natural);
        Ok(())
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
    }
    fn second_fundamental_form(&self, _x: &[f64], _u: &[f64], _v: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
    }
    fn projector_derivative(&self, _x: &[f64], _u: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
    }
    fn projector_second_derivative(&self, _x: &[f64], _u: &[f64], _v: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
    }
    fn project_jacobian(&self, _z: &[f64], out: &mut [f64]) {
        let p = self.dim;
        out.iter_mut().for_each(|o| *o = 0.0);
        for i in 0..p {
            out[i * p + i] = 1.0;
        }
    }
    /// π is the identity: the jet itself.
    fn project_jet(&self, z: &Jet) -> Jet {
        z.clone()
    }
    /// The straight line x + t v.
    fn geodesic_jet(&self, x: &[f64], v: &[f64], t: f64) -> Jet {
        let point = x.iter().zip(v).map(|(x, v)| x + t * v).collect();
        Jet::new(point, v.to_vec(), vec![0.0; v.len()])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::testing::{check_manifold, Rng};

    #[test]
    fn r1_and_r3_pass_the_shared_suite() {
        check_manifold(
            &Euclidean::new(1),
            &|r: &mut Rng| vec![3.0 * r.normal()],
            20,
        );
        check_manifold(
            &Euclidean::new(3),
            &|r: &mut Rng| r.normal_vec(3).iter().map(|a| 5.0 * a).collect(),
            20,
        );
    }

    #[test]
    fn rejects_non_finite_values() {
        let m = Euclidean::new(2);
        let mut out = [0.0; 2];
        assert_eq!(
            m.from_natural(&[1.0, f64::INFINITY], &mut out).unwrap_err(),
            "component 1 is not a finite number"
        );
    }
}
