//! The circle S^1 ⊂ R^2, with an angle as its natural coordinate.
//!
//! Geometrically this is exactly [`Sphere::new(1)`](Sphere) (every method delegates to it):
//! the point with angle φ is (cos φ, sin φ), the projection is z / |z| (the centre maps to
//! angle 0), the tangent space at x has the basis (−x₁, x₀) (one frame for the whole circle), d(x, y) is the
//! angle between x and y in [0, π], and the curvature is that of the unit circle:
//! Π(u, v) = −(u·v) x.
//!
//! Only the user-facing coordinate differs: one number, an angle in **radians**. Any finite
//! angle is accepted (7.0 and 7.0 − 2π are the same point); [`Manifold::to_natural`] returns
//! the representative atan2(x₁, x₀) in (−π, π]. This is the natural output space for hue
//! (Sec. 4.4 of the paper), phases and headings. Derivatives along curves are angle rates
//! in natural coordinates: θ' = x₀ x₁' − x₁ x₀' and θ'' = x₀ x₁'' − x₁ x₀''.

use super::{check_finite, Jet, KnownGeometry, LogDerivatives, Manifold, ParallelFrame, Sphere};

/// The unit circle S^1 ⊂ R^2; values are single angles in radians.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Circle {
    sphere: Sphere,
}

impl Circle {
    /// The unit circle.
    pub fn new() -> Self {
        Circle {
            sphere: Sphere::new(1),
        }
    }

    /// The point (cos φ, sin φ) of angle φ (radians).
    pub fn point(angle: f64) -> [f64; 2] {
        let (s, c) = angle.sin_cos();
        [c, s]
    }

    /// The angle of a point of R^2 \ {0}, in (−π, π].
    pub fn angle(x: &[f64]) -> f64 {
        let a = x[1].atan2(x[0]);
        // atan2 returns −π for (−1, −0.0); the documented range is (−π, π].
        if a == -std::f64::consts::PI {
            std::f64::consts::PI
        } else {
            a
        }
    }
}

impl Default for Circle {
    fn default() -> Self {
        Circle::new()
    }
}

impl Manifold for Circle {
    fn ambient_dim(&self) -> usize {
        2
    }
    fn dim(&self) -> usize {
        1
    }
    fn natural_dim(&self) -> usize {
        1
    }
    fn name(&self) -> String {
        "circle S^1".into()
    }
    fn known_geometry(&self) -> KnownGeometry {
        KnownGeometry::UnitSphere
    }
    /// The frame (−x₁, x₀), parallel under rotation; the angle atan2(x₁, x₀) as chart.
    fn parallel_frame(&self) -> Option<&dyn ParallelFrame> {
        self.sphere.parallel_frame()
    }
    /// The angle between x and y.
    fn turn(&self, x: &[f64], y: &[f64]) -> f64 {
        self.sphere.turn(x, y)
    }
    /// The unit sphere's (S¹ ⊂ R²).
    fn log_derivatives(&self) -> Option<&dyn LogDerivatives> {
        self.sphere.log_derivatives()
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        self.sphere.project(x, out)
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        self.sphere.tangent_basis(x, basis)
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        self.sphere.log(x, y, v)
    }
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        self.sphere.exp(x, v, out)
    }
    fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
        self.sphere.dist2(x, y)
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        check_finite(natural)?;
        out.copy_from_slice(&Circle::point(natural[0]));
        Ok(())
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        out[0] = Circle::angle(x);
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.sphere.second_fundamental_form(x, u, v, out)
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.sphere.projector_derivative(x, u, out)
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.sphere.projector_second_derivative(x, u, v, out)
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        self.sphere.project_jacobian(z, out)
    }
    fn project_jet(&self, z: &Jet) -> Jet {
        self.sphere.project_jet(z)
    }
    fn geodesic_jet(&self, x: &[f64], v: &[f64], t: f64) -> Jet {
        self.sphere.geodesic_jet(x, v, t)
    }
    /// θ = atan2(x₁, x₀) on the unit circle: θ' = x₀ v₁ − x₁ v₀.
    fn tangent_to_natural(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        out[0] = x[0] * v[1] - x[1] * v[0];
    }
    /// θ'' = x₀ a₁ − x₁ a₀ (the derivative of x₀ x₁' − x₁ x₀'; the velocity terms cancel).
    fn acceleration_to_natural(&self, x: &[f64], _v: &[f64], a: &[f64], out: &mut [f64]) {
        out[0] = x[0] * a[1] - x[1] * a[0];
    }
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        self.sphere.half_dist2_hessian(x, y, basis, out)
    }
    fn distance_from(&self, z: &[f64]) -> f64 {
        self.sphere.distance_from(z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::testing::{check_manifold, Rng};
    use std::f64::consts::PI;

    fn natural(m: &Circle, x: &[f64]) -> f64 {
        let mut out = [0.0];
        m.to_natural(x, &mut out);
        out[0]
    }

    fn point(m: &Circle, angle: f64) -> [f64; 2] {
        let mut x = [0.0; 2];
        m.from_natural(&[angle], &mut x).unwrap();
        x
    }

    #[test]
    fn passes_the_shared_suite() {
        // Angles well outside (−π, π] exercise the wrapping of from_natural.
        check_manifold(
            &Circle::new(),
            &|r: &mut Rng| vec![r.range(-12.0, 12.0)],
            30,
        );
    }

    #[test]
    fn angles_outside_the_principal_range_are_accepted_and_wrapped() {
        let m = Circle::new();
        for (given, wrapped) in [
            (7.0, 7.0 - 2.0 * PI),
            (-4.0, -4.0 + 2.0 * PI),
            (3.0 * PI / 2.0, -PI / 2.0),
            (100.0, 100.0 - 32.0 * PI),
            (0.25, 0.25),
        ] {
            let x = point(&m, given);
            assert!(
                (natural(&m, &x) - wrapped).abs() < 1e-12,
                "{given} → {}",
                natural(&m, &x)
            );
            assert!((m.dist2(&x, &point(&m, wrapped))).sqrt() < 1e-12);
        }
    }

    #[test]
    fn to_natural_range_is_half_open_at_minus_pi() {
        let m = Circle::new();
        assert_eq!(natural(&m, &[-1.0, 0.0]), PI);
        assert_eq!(natural(&m, &[-1.0, -0.0]), PI);
        assert_eq!(natural(&m, &point(&m, -PI)), PI);
        let a = natural(&m, &[-1.0, -1e-12]);
        assert!(a < -PI + 2e-12 && a > -PI);
    }

    #[test]
    fn distance_is_the_shorter_arc() {
        let m = Circle::new();
        let (x, y) = (point(&m, 3.0), point(&m, -3.0));
        assert!((m.dist2(&x, &y).sqrt() - (2.0 * PI - 6.0)).abs() < 1e-12);
        let mut v = [0.0; 2];
        m.log(&x, &y, &mut v);
        // from angle 3 the short way to −3 is counter-clockwise, through π
        let mut e = [0.0; 2];
        m.exp(&x, &v, &mut e);
        assert!((e[0] - y[0]).abs() < 1e-12 && (e[1] - y[1]).abs() < 1e-12);
        assert!(
            v[0] * (-x[1]) + v[1] * x[0] > 0.0,
            "log goes the long way: {v:?}"
        );
    }

    /// The transport maps the tangent (−y₁, y₀) at y to (−x₁, x₀) at x, so it is the
    /// derivative of log_x(y) in y wherever y is not antipodal to x (checked by differences).
    #[test]
    fn parallel_transport_is_the_derivative_of_log() {
        let m = Circle::new();
        for (a, b) in [(0.3, 2.9), (3.0, -3.0), (-2.0, 0.5), (1.0, 1.0)] {
            let (x, y) = (point(&m, a), point(&m, b));
            let mut out = [0.0; 2];
            let frame = m.parallel_frame().expect("the circle has a parallel frame");
            frame.parallel_transport(&x, &y, &[-y[1], y[0]], &mut out);
            assert!((out[0] + x[1]).abs() < 1e-15 && (out[1] - x[0]).abs() < 1e-15);
            let h = 1e-6;
            let (mut lp, mut lm) = ([0.0; 2], [0.0; 2]);
            m.log(&x, &point(&m, b + h), &mut lp);
            m.log(&x, &point(&m, b - h), &mut lm);
            for i in 0..2 {
                assert!(
                    ((lp[i] - lm[i]) / (2.0 * h) - out[i]).abs() < 1e-8,
                    "{a} {b}"
                );
            }
        }
    }

    #[test]
    fn rejects_non_finite_angles() {
        let m = Circle::new();
        let mut x = [0.0; 2];
        assert!(m.from_natural(&[f64::NAN], &mut x).is_err());
        assert!(m.from_natural(&[f64::INFINITY], &mut x).is_err());
    }
}
