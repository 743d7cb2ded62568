//! The checks of the curve jets: [`Manifold::project_jet`], [`Manifold::geodesic_jet`],
//! [`Manifold::tangent_to_natural`] and [`Manifold::acceleration_to_natural`], each against
//! central differences of the method it differentiates (π, exp, the natural chart).
//!
//! The differences use the step ε = 1e-4 relative to the curve's scale, as the trait's
//! defaults do: first derivatives are then accurate to ε²|f'''|/6 + 1e-16/ε ≈ 1e-9 (checked to
//! [`FD1`]) and second derivatives to ε²|f''''|/12 + 1e-16/ε² ≈ 1e-8 (checked to [`FD2`]),
//! relative to the sizes of the velocities involved. The jet of π is also compared with the
//! Jacobian: Dπ(z) ż must be the jet's velocity.

use super::super::Manifold;
use super::linalg::{add, mat_vec, max_abs, norm};
use super::methods::{basis_of, exp, from_natural, jacobian, project, to_natural};
use super::report::{expect, expect_close};
use super::rng::{random_tangent, seed_for, Rng};
use super::{Tolerances, FD1, FD2, ROUND};
use crate::manifold::Jet;

const EPS: f64 = 1e-4;

/// f(0), f'(0), f''(0) by central differences of f at ±ε.
fn central(f: impl Fn(f64) -> Vec<f64>, eps: f64) -> Jet {
    let (a, c, b) = (f(-eps), f(0.0), f(eps));
    let v = a
        .iter()
        .zip(&b)
        .map(|(a, b)| (b - a) / (2.0 * eps))
        .collect();
    let acc = (0..c.len())
        .map(|i| (a[i] - 2.0 * c[i] + b[i]) / (eps * eps))
        .collect();
    Jet::new(c, v, acc)
}

/// Differences of natural coordinates, reduced by multiples of 2π where a chart wrapped
/// (an angle crossing ±π within the step).
fn unwrapped(n: Vec<f64>, reference: &[f64]) -> Vec<f64> {
    let tau = 2.0 * std::f64::consts::PI;
    n.iter()
        .zip(reference)
        .map(|(v, r)| {
            let d = v - r;
            if d.abs() > 0.5 * tau {
                r + d - tau * (d / tau).round()
            } else {
                *v
            }
        })
        .collect()
}

/// Run the jet checks at `cases` sampled points.
pub fn check_jets(
    m: &dyn Manifold,
    sample: &dyn Fn(&mut Rng) -> Vec<f64>,
    cases: usize,
    tol: &Tolerances,
) {
    let mut rng = Rng::new(seed_for(m, 7));
    let (p, n) = (m.ambient_dim(), m.dim());
    for case in 0..cases {
        let x = from_natural(m, &sample(&mut rng));
        let b = basis_of(m, &x);
        let s = norm(&x).max(1.0);
        let at = || format!("case {case}: x = {x:?}");
        // the jet of π at a point near N along a random curve
        let z = add(&x, &rng.normal_vec(p), 0.02 * s);
        let dz = rng.normal_vec(p);
        let ddz = rng.normal_vec(p);
        let jet = m.project_jet(&Jet::new(z.clone(), dz.clone(), ddz.clone()));
        let eps = EPS * s;
        let fd = central(
            |t| {
                let w: Vec<f64> = (0..p)
                    .map(|i| z[i] + t * dz[i] + 0.5 * t * t * ddz[i])
                    .collect();
                project(m, &w)
            },
            eps,
        );
        let size = (norm(&dz) + norm(&ddz)).max(1.0);
        expect_close(
            m,
            "project_jet point = π(z)",
            &jet.point,
            &fd.point,
            ROUND * s,
            at,
        );
        let tangent = tol.tangent.unwrap_or(FD1);
        expect_close(
            m,
            "project_jet velocity against differences of π",
            &jet.velocity,
            &fd.velocity,
            tangent * size,
            at,
        );
        expect_close(
            m,
            "project_jet acceleration against second differences of π",
            &jet.acceleration,
            &fd.acceleration,
            FD2.max(tangent) * size * size,
            at,
        );
        if tol.tangents_from_positions {
            let jv = mat_vec(&jacobian(m, &z), p, &dz);
            expect_close(
                m,
                "project_jet velocity = Dπ(z) ż",
                &jet.velocity,
                &jv,
                FD1 * size,
                at,
            );
        }
        // the geodesic jet at a time t along a tangent v
        let v = random_tangent(&mut rng, &b, p, n, 0.7);
        let t = 0.3 + rng.normal_vec(1)[0].abs().min(1.0);
        let geo = m.geodesic_jet(&x, &v, t);
        let along = |tt: f64| exp(m, &x, &v.iter().map(|a| (t + tt) * a).collect::<Vec<_>>());
        let fd = central(along, EPS);
        expect_close(
            m,
            "geodesic_jet point = exp_x(t v)",
            &geo.point,
            &fd.point,
            tol.geodesic * s,
            at,
        );
        expect_close(
            m,
            "geodesic_jet velocity against differences of exp",
            &geo.velocity,
            &fd.velocity,
            tol.log_of_exp.max(FD1),
            at,
        );
        expect_close(
            m,
            "geodesic_jet acceleration against second differences of exp",
            &geo.acceleration,
            &fd.acceleration,
            tol.log_of_exp.max(FD2),
            at,
        );
        check_natural_rates(m, &mut rng, &x, &b, at);
    }
}

/// tangent_to_natural and acceleration_to_natural against differences of the chart along
/// π(x + t v + t² a / 2).
fn check_natural_rates(
    m: &dyn Manifold,
    rng: &mut Rng,
    x: &[f64],
    b: &[f64],
    at: impl Fn() -> String + Copy,
) {
    let (p, n, q) = (m.ambient_dim(), m.dim(), m.natural_dim());
    let v = random_tangent(rng, b, p, n, 1.0);
    let a = rng.normal_vec(p);
    // a curve on N with velocity v and acceleration a' = the jet of π along x + t v + t² a/2
    let curve = m.project_jet(&Jet::new(x.to_vec(), v.clone(), a.clone()));
    let reference = to_natural(m, x);
    let fd = central(
        |t| {
            let w: Vec<f64> = (0..p)
                .map(|i| x[i] + t * v[i] + 0.5 * t * t * a[i])
                .collect();
            unwrapped(to_natural(m, &project(m, &w)), &reference)
        },
        EPS,
    );
    let mut rate = vec![0.0; q];
    m.tangent_to_natural(x, &curve.velocity, &mut rate);
    let size = (norm(&v) + norm(&a)).max(1.0);
    expect_close(
        m,
        "tangent_to_natural against differences of the chart",
        &rate,
        &fd.velocity,
        FD1 * size,
        at,
    );
    let mut acc = vec![0.0; q];
    m.acceleration_to_natural(x, &curve.velocity, &curve.acceleration, &mut acc);
    expect(
        m,
        "acceleration_to_natural against second differences of the chart",
        max_abs(&add(&acc, &fd.acceleration, -1.0)),
        FD2 * size * size,
        at,
    );
}
