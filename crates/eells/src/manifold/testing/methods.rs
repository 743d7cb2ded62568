//! The trait's methods as functions returning fresh vectors, which keeps the checks short.

use super::super::{tangent_projector, Manifold};

pub(super) fn basis_of(m: &dyn Manifold, x: &[f64]) -> Vec<f64> {
    let mut b = vec![0.0; m.ambient_dim() * m.dim()];
    m.tangent_basis(x, &mut b);
    b
}

pub(super) fn project(m: &dyn Manifold, z: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; m.ambient_dim()];
    m.project(z, &mut y);
    y
}

pub(super) fn exp(m: &dyn Manifold, x: &[f64], v: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; m.ambient_dim()];
    m.exp(x, v, &mut y);
    y
}

pub(super) fn log(m: &dyn Manifold, x: &[f64], y: &[f64]) -> Vec<f64> {
    let mut v = vec![0.0; m.ambient_dim()];
    m.log(x, y, &mut v);
    v
}

pub(super) fn projector(m: &dyn Manifold, x: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let mut out = vec![0.0; p * p];
    tangent_projector(m, x, &mut out);
    out
}

pub(super) fn sff(m: &dyn Manifold, x: &[f64], u: &[f64], v: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; m.ambient_dim()];
    m.second_fundamental_form(x, u, v, &mut out);
    out
}

pub(super) fn dp(m: &dyn Manifold, x: &[f64], u: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let mut out = vec![0.0; p * p];
    m.projector_derivative(x, u, &mut out);
    out
}

pub(super) fn d2p(m: &dyn Manifold, x: &[f64], u: &[f64], v: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let mut out = vec![0.0; p * p];
    m.projector_second_derivative(x, u, v, &mut out);
    out
}

pub(super) fn jacobian(m: &dyn Manifold, z: &[f64]) -> Vec<f64> {
    let p = m.ambient_dim();
    let mut out = vec![0.0; p * p];
    m.project_jacobian(z, &mut out);
    out
}

pub(super) fn hessian(m: &dyn Manifold, x: &[f64], y: &[f64], basis: &[f64]) -> Vec<f64> {
    let n = m.dim();
    let mut out = vec![0.0; n * n];
    m.half_dist2_hessian(x, y, basis, &mut out);
    out
}

pub(super) fn from_natural(m: &dyn Manifold, natural: &[f64]) -> Vec<f64> {
    assert_eq!(
        natural.len(),
        m.natural_dim(),
        "{}: sampler returned {} natural coordinates, natural_dim() is {}",
        m.name(),
        natural.len(),
        m.natural_dim()
    );
    let mut x = vec![0.0; m.ambient_dim()];
    if let Err(e) = m.from_natural(natural, &mut x) {
        panic!(
            "{}: from_natural rejected a sampled value {natural:?}: {e}",
            m.name()
        );
    }
    assert!(
        x.iter().all(|v| v.is_finite()),
        "{}: from_natural({natural:?}) gave non-finite {x:?}",
        m.name()
    );
    x
}

pub(super) fn to_natural(m: &dyn Manifold, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; m.natural_dim()];
    m.to_natural(x, &mut out);
    out
}
