//! The checks of a declared boundary ∂N: the conormal, at sampled boundary points and wherever
//! the point checks meet one.

use super::super::{Boundary, Manifold};
use super::linalg::{add, combine, coords, norm};
use super::methods::{basis_of, from_natural, project};
use super::report::{expect, expect_close};
use super::rng::{seed_for, Rng};
use super::ROUND;

/// The declared boundary at points of ∂N drawn by `sample` (natural coordinates): at every one
/// the conormal exists and is a unit tangent vector pointing out of N (see
/// [`check_points`](super::check_points) for the checks at points inside N, which also check
/// the conormal wherever one is reported).
pub fn check_boundary_points(
    m: &dyn Manifold,
    sample: &dyn Fn(&mut Rng) -> Vec<f64>,
    cases: usize,
) {
    let boundary = m
        .boundary()
        .unwrap_or_else(|| panic!("{}: declares no boundary", m.name()));
    let mut rng = Rng::new(seed_for(m, 3));
    let mut nu = vec![0.0; m.ambient_dim()];
    for case in 0..cases {
        let natural = sample(&mut rng);
        let x = from_natural(m, &natural);
        let at = || format!("  boundary case {case}, natural = {natural:?}\n  x = {x:?}");
        assert!(
            boundary.boundary_conormal(&x, &mut nu),
            "{}: no conormal on the boundary\n{}",
            m.name(),
            at()
        );
        let s = norm(&x).max(1.0);
        check_conormal(m, boundary, &x, &basis_of(m, &x), s, at);
    }
}

/// Where x lies on ∂N, the conormal is a unit tangent vector pointing out of N: a small move
/// along it is clamped back onto ∂N (it moves x by less than half its length), a move against
/// it stays on N (it moves x by more).
pub(super) fn check_conormal(
    m: &dyn Manifold,
    boundary: &dyn Boundary,
    x: &[f64],
    b: &[f64],
    s: f64,
    at: impl Fn() -> String,
) {
    let (p, n) = (m.ambient_dim(), m.dim());
    let mut nu = vec![0.0; p];
    if !boundary.boundary_conormal(x, &mut nu) {
        return;
    }
    expect(m, "boundary: |ν| = 1", (norm(&nu) - 1.0).abs(), ROUND, &at);
    let tangent = combine(b, p, n, &coords(b, p, n, &nu));
    expect_close(m, "boundary: ν tangent", &tangent, &nu, ROUND, &at);
    let eps = 1e-6 * s;
    let out = norm(&add(&project(m, &add(x, &nu, eps)), x, -1.0));
    let inward = norm(&add(&project(m, &add(x, &nu, -eps)), x, -1.0));
    expect(
        m,
        "boundary: ν points out of N",
        (out / eps - 0.5).max(0.0),
        0.0,
        &at,
    );
    expect(
        m,
        "boundary: −ν points into N",
        (0.5 - inward / eps).max(0.0),
        0.0,
        &at,
    );
}
