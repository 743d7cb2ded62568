//! Second-order jets of curves, and the trait defaults that act on them.
//!
//! A [`Jet`] is a point, velocity and acceleration (y, ẏ, ÿ) of a curve in R^p at one time.
//! Three trait methods use it (see [`Manifold`]):
//!
//! * [`Manifold::project_jet`]: the jet of π∘z from the jet of a curve z in R^p,
//!   (π(z), Dπ(z) ż, D²π(z)[ż, ż] + Dπ(z) z̈) — the chain rule through the closest-point
//!   projection, which is what differentiating the C² evaluator (π of a cubic) needs;
//! * [`Manifold::geodesic_jet`]: the jet of t ↦ exp_x(t v) at a time t — geodesic
//!   extrapolation beyond the end of an interval;
//! * [`Manifold::tangent_to_natural`], [`Manifold::acceleration_to_natural`]: the first and
//!   second derivatives of the natural coordinates along a curve with a given jet (angle rates
//!   for circles and tori, the embedding's own derivatives otherwise).
//!
//! The built-in manifolds override all of them with closed forms. The defaults here are
//! central differences with step ε = 1e-4 (relative to the sizes involved), as for the other
//! finite-difference defaults of the trait: the truncation error is ε²|f'''|/6 ≈ 2e-9 of the
//! third derivative's size and the round-off 1e-16/ε ≈ 1e-12 (first derivatives) and
//! 1e-16/ε² ≈ 1e-8 (second derivatives), so first derivatives are accurate to about 1e-8 and
//! second derivatives to about 1e-7 relative where π (or exp, or the chart) is smooth. On a
//! triangle mesh π is only piecewise smooth, and the differences see its kinks when the
//! curve crosses an edge within ε.

use super::{norm, Manifold};

/// Point, velocity and acceleration of a curve in R^p at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Jet {
    /// The point y (length p).
    pub point: Vec<f64>,
    /// The velocity ẏ.
    pub velocity: Vec<f64>,
    /// The acceleration ÿ (in the embedding: for a curve on N it has a normal part).
    pub acceleration: Vec<f64>,
}

impl Jet {
    /// The jet (point, velocity, acceleration).
    pub fn new(point: Vec<f64>, velocity: Vec<f64>, acceleration: Vec<f64>) -> Self {
        Jet {
            point,
            velocity,
            acceleration,
        }
    }

    /// The jet of a constant curve at `point`.
    pub fn at_rest(point: Vec<f64>) -> Self {
        let p = point.len();
        Jet::new(point, vec![0.0; p], vec![0.0; p])
    }

    /// The components `range` of each part (a factor of a product).
    pub fn slice(&self, range: std::ops::Range<usize>) -> Jet {
        Jet::new(
            self.point[range.clone()].to_vec(),
            self.velocity[range.clone()].to_vec(),
            self.acceleration[range].to_vec(),
        )
    }

    /// Write `part` into the components `range` of each part.
    pub(crate) fn set_slice(&mut self, range: std::ops::Range<usize>, part: &Jet) {
        self.point[range.clone()].copy_from_slice(&part.point);
        self.velocity[range.clone()].copy_from_slice(&part.velocity);
        self.acceleration[range].copy_from_slice(&part.acceleration);
    }

    /// A jet of zeros of length p.
    pub(crate) fn zeros(p: usize) -> Jet {
        Jet::at_rest(vec![0.0; p])
    }
}

/// Step of the central differences of the defaults, relative to the curve's scale.
const STEP: f64 = 1e-4;

/// f'(0) and f''(0) of a curve f: R → R^q from f(−ε), f(0), f(ε), with the point f(0).
fn central(f: impl Fn(f64) -> Vec<f64>, eps: f64) -> Jet {
    let (a, c, b) = (f(-eps), f(0.0), f(eps));
    let velocity = a
        .iter()
        .zip(&b)
        .map(|(a, b)| (b - a) / (2.0 * eps))
        .collect();
    let acceleration = a
        .iter()
        .zip(&b)
        .zip(&c)
        .map(|((a, b), c)| (a - 2.0 * c + b) / (eps * eps))
        .collect();
    Jet::new(c, velocity, acceleration)
}

/// The step for a curve with velocity `v` and acceleration `a` at a point of size `x`: ε
/// times the time over which the curve moves by the point's scale.
fn step(x: &[f64], v: &[f64], a: &[f64]) -> f64 {
    let scale = norm(x).max(1.0);
    let speed = norm(v).max(norm(a).sqrt()).max(1e-300);
    STEP * scale / speed
}

/// Default of [`Manifold::project_jet`]: central differences of t ↦ π(z + t ż + t² z̈ / 2),
/// whose first and second derivatives at 0 are Dπ ż and D²π[ż, ż] + Dπ z̈.
pub(crate) fn fd_project_jet<M: Manifold + ?Sized>(m: &M, z: &Jet) -> Jet {
    let p = m.ambient_dim();
    let eps = step(&z.point, &z.velocity, &z.acceleration);
    central(
        |t| {
            let w: Vec<f64> = (0..p)
                .map(|i| z.point[i] + t * z.velocity[i] + 0.5 * t * t * z.acceleration[i])
                .collect();
            let mut y = vec![0.0; p];
            m.project(&w, &mut y);
            y
        },
        eps,
    )
}

/// Default of [`Manifold::geodesic_jet`]: the point exp_x(t v) and central differences of it
/// in t.
pub(crate) fn fd_geodesic_jet<M: Manifold + ?Sized>(m: &M, x: &[f64], v: &[f64], t: f64) -> Jet {
    let p = m.ambient_dim();
    let eps = step(x, v, &[]);
    central(
        |s| {
            let w: Vec<f64> = v.iter().map(|a| (t + s) * a).collect();
            let mut y = vec![0.0; p];
            m.exp(x, &w, &mut y);
            y
        },
        eps,
    )
}

/// Default of the natural-coordinate conversions for a manifold whose natural coordinates are
/// not its embedding: central differences of the chart along π(x + t v + t² a / 2), with the
/// differences of the chart taken as small steps (a chart with a wrap-around, like an angle,
/// must override these).
pub(crate) fn fd_natural_jet<M: Manifold + ?Sized>(m: &M, x: &[f64], v: &[f64], a: &[f64]) -> Jet {
    let (p, q) = (m.ambient_dim(), m.natural_dim());
    let eps = step(x, v, a);
    central(
        |t| {
            let w: Vec<f64> = (0..p)
                .map(|i| x[i] + t * v[i] + 0.5 * t * t * a[i])
                .collect();
            let mut y = vec![0.0; p];
            m.project(&w, &mut y);
            let mut out = vec![0.0; q];
            m.to_natural(&y, &mut out);
            out
        },
        eps,
    )
}
