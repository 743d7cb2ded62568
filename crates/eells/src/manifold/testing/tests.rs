//! The suite checked against itself: the generator, the re-implemented defaults, and
//! deliberately broken manifolds that must fail.

use super::linalg::{add, dot, norm};
use super::methods::{basis_of, d2p, dp, jacobian, project, sff};
use super::rng::random_tangent;
use super::*;
use crate::manifold::{Euclidean, Sphere};

/// Forwards only the required methods, so every other method is the trait default.
#[derive(Debug)]
struct Defaults<M>(M);

impl<M: Manifold> Manifold for Defaults<M> {
    fn ambient_dim(&self) -> usize {
        self.0.ambient_dim()
    }
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn natural_dim(&self) -> usize {
        self.0.natural_dim()
    }
    fn name(&self) -> String {
        format!("defaults of {}", self.0.name())
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        self.0.project(x, out)
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        self.0.tangent_basis(x, basis)
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        self.0.log(x, y, v)
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        self.0.from_natural(natural, out)
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        self.0.to_natural(x, out)
    }
}

#[test]
fn rng_is_deterministic_and_uniform() {
    let mut a = Rng::new(7);
    let mut b = Rng::new(7);
    for _ in 0..100 {
        assert_eq!(a.next_u64(), b.next_u64());
    }
    let mean: f64 = (0..10_000).map(|_| a.uniform()).sum::<f64>() / 10_000.0;
    assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
    let var: f64 = (0..10_000).map(|_| a.normal().powi(2)).sum::<f64>() / 10_000.0;
    assert!((var - 1.0).abs() < 0.05, "variance {var}");
}

#[test]
fn reimplemented_defaults_match_the_trait_defaults_exactly() {
    let m = Defaults(Sphere::new(3));
    let mut rng = Rng::new(3);
    for _ in 0..5 {
        let x = project(&m, &rng.normal_vec(4));
        let b = basis_of(&m, &x);
        let u = random_tangent(&mut rng, &b, 4, 3, 1.3);
        let v = random_tangent(&mut rng, &b, 4, 3, 0.7);
        let z = add(&x, &rng.normal_vec(4), 0.2);
        assert_eq!(
            sff(&m, &x, &u, &v),
            fd_second_fundamental_form(&m, &x, &u, &v)
        );
        assert_eq!(dp(&m, &x, &u), fd_projector_derivative(&m, &x, &u));
        assert_eq!(
            d2p(&m, &x, &u, &v),
            fd_projector_second_derivative(&m, &x, &u, &v)
        );
        assert_eq!(jacobian(&m, &z), fd_project_jacobian(&m, &z));
    }
}

#[test]
fn point_checks_pass_for_euclidean_defaults() {
    // The flat case: every default is exact (identity Hessian included).
    let m = Defaults(Euclidean::new(3));
    check_manifold(&m, &|r: &mut Rng| r.normal_vec(3), 10);
}

/// A sphere with one deliberately wrong closed form, to show the suite fails.
#[derive(Debug)]
struct Broken(Sphere, u8);

impl Manifold for Broken {
    fn ambient_dim(&self) -> usize {
        self.0.ambient_dim()
    }
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn natural_dim(&self) -> usize {
        self.0.natural_dim()
    }
    fn name(&self) -> String {
        format!("broken({}) {}", self.1, self.0.name())
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        self.0.project(x, out)
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        self.0.tangent_basis(x, basis)
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        self.0.log(x, y, v);
        if self.1 == 0 {
            v.iter_mut().for_each(|a| *a *= 1.0 + 1e-6);
        }
    }
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        self.0.exp(x, v, out)
    }
    fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
        self.0.dist2(x, y)
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        self.0.from_natural(natural, out)
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        self.0.to_natural(x, out)
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.0.second_fundamental_form(x, u, v, out);
        if self.1 == 1 {
            out.iter_mut().for_each(|a| *a *= 1.001);
        }
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.0.projector_derivative(x, u, out)
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        self.0.projector_second_derivative(x, u, v, out);
        if self.1 == 2 {
            // drop the 2 (u·v) x xᵀ term
            let p = x.len();
            let c = 2.0 * dot(u, v);
            for i in 0..p {
                for j in 0..p {
                    out[i * p + j] -= c * x[i] * x[j];
                }
            }
        }
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        self.0.project_jacobian(z, out);
        if self.1 == 3 {
            // the Jacobian at |z| = 1, i.e. P(π(z)) without the 1/|z|
            let r = norm(z);
            out.iter_mut().for_each(|a| *a *= r);
        }
    }
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        if self.1 == 4 {
            // the Gauss–Newton default
            let n = self.dim();
            out.iter_mut().for_each(|o| *o = 0.0);
            (0..n).for_each(|a| out[a * n + a] = 1.0);
        } else {
            self.0.half_dist2_hessian(x, y, basis, out)
        }
    }
}

fn run_broken(flaw: u8) {
    let m = Broken(Sphere::new(2), flaw);
    check_manifold(&m, &|r: &mut Rng| r.unit_vector(3), 10);
}

#[test]
fn unbroken_sphere_passes() {
    run_broken(99);
}

#[test]
#[should_panic(expected = "log(x, exp(x, v)) = v")]
fn detects_log_off_by_1e6_relative() {
    run_broken(0);
}

#[test]
#[should_panic(expected = "Π vs finite-difference default")]
fn detects_second_fundamental_form_off_by_1e3_relative() {
    run_broken(1);
}

#[test]
#[should_panic(expected = "d²P[u,v] vs finite-difference default")]
fn detects_missing_term_in_projector_second_derivative() {
    run_broken(2);
}

#[test]
#[should_panic(expected = "Dπ(z) off N vs finite differences")]
fn detects_wrong_projection_jacobian_off_the_manifold() {
    run_broken(3);
}

#[test]
#[should_panic(expected = "Hessian of ½d²(·,y) vs second differences")]
fn detects_gauss_newton_hessian_on_a_curved_manifold() {
    run_broken(4);
}
