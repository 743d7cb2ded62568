//! The C² evaluator of a fitted spline: a projected tensor-product cubic.
//!
//! The solver works with the multilinear interpolant Ψ = π(z_lin) of the grid values (it is
//! what the data term measures, eq. 3), but z_lin has velocity kinks at every node, so its
//! derivatives show the grid rather than the spline. What [`crate::Spline::eval`] returns is
//!
//! y(x) = π(z(x)),   z = z_cub + r,
//!
//! * z_cub: the tensor-product cubic spline through the grid values in R^p ([`tensor`]):
//!   natural on interval axes (zero second derivative at the ends, the discrete counterpart
//!   of the natural boundary conditions of eq. 2), periodic on periodic axes. It interpolates
//!   the node values, is C² and, for a smooth solution, accurate to O(h⁴) in value, O(h³) in
//!   first and O(h²) in second derivatives — so the evaluator's derivatives converge to the
//!   continuous spline's at the rate of the discretisation itself (O(h²));
//! * r: in one dimension, for interpolating fits, the smooth correction of [`correction`] that
//!   makes y meet Ψ (and so the data) exactly at the data points; r = 0 otherwise (see
//!   decision 0023 for why rectangles and boxes have none and what is reported instead);
//! * π: the manifold's closest-point projection, smooth near N, so y is C². Its derivatives
//!   come from the chain rule through π ([`Manifold::project_jet`], closed forms for the
//!   built-in manifolds): ∂_a y = Dπ(z) ∂_a z and ∂_a∂_b y = D²π(z)[∂_a z, ∂_b z] +
//!   Dπ(z) ∂_a∂_b z (mixed partials by polarisation of the jet along ∂_a z ± ∂_b z).
//!
//! Beyond the ends of an interval the curve continues along the geodesic of its end velocity
//! ([`extrapolation`]); periodic axes wrap; outside a rectangle or box is an error.
//!
//! Derivatives in natural coordinates ([`crate::Spline::derivative`]) are converted by
//! [`Manifold::tangent_to_natural`] and [`Manifold::acceleration_to_natural`]: the
//! embedding's own derivatives for R^p, spheres, SO(3) and meshes, angle rates for circles
//! and tori, factor by factor for products.

mod correction;
mod cubic;
pub(crate) mod extrapolation;
mod tensor;

use crate::domain::Grid;
use crate::error::{Error, Field, Result};
use crate::manifold::{Jet, Manifold};
use cubic::Cubic;
use extrapolation::{continue_geodesically, place, Place};
use tensor::TensorCubic;

/// Which derivative ∂^ν is asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Order {
    First(usize),
    Second(usize),
    Mixed(usize, usize),
}

/// Check ν (one entry per axis, |ν| = 1 or 2).
fn order_of(nu: &[usize], d: usize) -> Result<Order> {
    if nu.len() != d {
        return Err(Error::invalid(
            Field::Derivative,
            format!(
                "expected {d} entries (one per domain axis), got {}",
                nu.len()
            ),
        ));
    }
    let total: usize = nu.iter().fold(0usize, |s, &k| s.saturating_add(k));
    let axes: Vec<usize> = (0..d).filter(|&a| nu[a] > 0).collect();
    match (total, axes.as_slice()) {
        (1, [a]) => Ok(Order::First(*a)),
        (2, [a]) => Ok(Order::Second(*a)),
        (2, [a, b]) => Ok(Order::Mixed(*a, *b)),
        _ => Err(Error::invalid(
            Field::Derivative,
            format!("the order |ν| must be 1 or 2, got {total}"),
        )),
    }
}

/// The C² evaluator of one spline (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct Interpolant {
    grid: Grid,
    cubic: TensorCubic,
    /// 1-D interpolating fits: the correction through the data points.
    correction: Option<Cubic>,
}

impl Interpolant {
    /// The evaluator of the grid `values` (`p` per node); `keys`: the data points of an
    /// interpolating 1-D fit, through which the correction makes the curve meet Ψ (empty:
    /// no correction).
    pub(crate) fn new(grid: &Grid, values: &[f64], p: usize, keys: &[f64]) -> Self {
        let cubic = TensorCubic::new(grid, values, p);
        let correction = if grid.dim() == 1 && !keys.is_empty() {
            correction::correction(grid, values, p, &cubic, keys)
        } else {
            None
        };
        Interpolant {
            grid: grid.clone(),
            cubic,
            correction,
        }
    }

    /// ∂^ν z at x inside the grid (ν_a ≤ 2).
    fn curve(&self, x: &[f64], nu: &[usize]) -> Vec<f64> {
        let mut z = self.cubic.eval(x, nu);
        if let Some(r) = &self.correction {
            let c = r.eval(x[0], nu[0]);
            z.iter_mut().zip(c).for_each(|(z, c)| *z += c);
        }
        z
    }

    /// ∂^ν z with ν = e_a + e_b (a = b allowed), or the first partial along a (b = None).
    fn partial(&self, x: &[f64], axes: &[usize]) -> Vec<f64> {
        let mut nu = vec![0; x.len()];
        for &a in axes {
            nu[a] += 1;
        }
        self.curve(x, &nu)
    }

    /// The jet of y along axis a at `place`: y, ∂_a y, ∂_a² y in R^p.
    fn jet_along(&self, m: &dyn Manifold, place: &Place, a: usize) -> Jet {
        match place {
            Place::Inside(x) => {
                let z = Jet::new(
                    self.partial(x, &[]),
                    self.partial(x, &[a]),
                    self.partial(x, &[a, a]),
                );
                m.project_jet(&z)
            }
            Place::Beyond { end, dt } => {
                let end_jet = self.jet_along(m, &Place::Inside(vec![*end]), 0);
                continue_geodesically(m, &end_jet, *dt)
            }
        }
    }

    /// y, ∂_a y, ∂_b y and ∂_a∂_b y (a ≠ b) inside the grid, by polarisation:
    /// J(±) = jet of π along z with velocity ∂_a z ± ∂_b z and acceleration ±2 ∂_a∂_b z, whose
    /// accelerations differ by 4 (D²π[∂_a z, ∂_b z] + Dπ ∂_a∂_b z).
    fn mixed(&self, m: &dyn Manifold, x: &[f64], a: usize, b: usize) -> [Vec<f64>; 4] {
        let z = self.partial(x, &[]);
        let (za, zb, zab) = (
            self.partial(x, &[a]),
            self.partial(x, &[b]),
            self.partial(x, &[a, b]),
        );
        let combine = |s: f64| {
            let v = za.iter().zip(&zb).map(|(u, w)| u + s * w).collect();
            let acc = zab.iter().map(|w| 2.0 * s * w).collect();
            m.project_jet(&Jet::new(z.clone(), v, acc))
        };
        let (plus, minus) = (combine(1.0), combine(-1.0));
        let ya: Vec<f64> = plus
            .velocity
            .iter()
            .zip(&minus.velocity)
            .map(|(p, q)| 0.5 * (p + q))
            .collect();
        let yb = plus
            .velocity
            .iter()
            .zip(&minus.velocity)
            .map(|(p, q)| 0.5 * (p - q))
            .collect();
        let yab = plus
            .acceleration
            .iter()
            .zip(&minus.acceleration)
            .map(|(p, q)| 0.25 * (p - q))
            .collect();
        [plus.point, ya, yb, yab]
    }

    /// The value at x as a point of N ⊂ R^p.
    pub(crate) fn value(&self, m: &dyn Manifold, x: &[f64]) -> Result<Vec<f64>> {
        let place = place(self.grid.axes(), x)?;
        Ok(match &place {
            Place::Inside(x) => {
                let z = self.partial(x, &[]);
                let mut y = vec![0.0; z.len()];
                m.project(&z, &mut y);
                y
            }
            Place::Beyond { .. } => self.jet_along(m, &place, 0).point,
        })
    }

    /// ∂^ν y at x, in R^p (`natural`: in natural coordinates).
    pub(crate) fn derivative(
        &self,
        m: &dyn Manifold,
        x: &[f64],
        nu: &[usize],
        natural: bool,
    ) -> Result<Vec<f64>> {
        let place = place(self.grid.axes(), x)?;
        let order = order_of(nu, self.grid.dim())?;
        let q = m.natural_dim();
        let mut out = vec![0.0; q];
        Ok(match order {
            Order::First(a) => {
                let j = self.jet_along(m, &place, a);
                if !natural {
                    return Ok(j.velocity);
                }
                m.tangent_to_natural(&j.point, &j.velocity, &mut out);
                out
            }
            Order::Second(a) => {
                let j = self.jet_along(m, &place, a);
                if !natural {
                    return Ok(j.acceleration);
                }
                m.acceleration_to_natural(&j.point, &j.velocity, &j.acceleration, &mut out);
                out
            }
            Order::Mixed(a, b) => {
                // only grids of two or more axes have mixed partials, and those are inside
                let Place::Inside(x) = &place else {
                    return Err(Error::invalid(
                        Field::Point { axis: None },
                        "is outside the domain",
                    ));
                };
                let [y, ya, yb, yab] = self.mixed(m, x, a, b);
                if !natural {
                    return Ok(yab);
                }
                // the same polarisation for the chart: ¼ (A(y_a + y_b, 2 y_ab) − A(y_a − y_b, −2 y_ab))
                let mut minus = vec![0.0; q];
                let v =
                    |s: f64| -> Vec<f64> { ya.iter().zip(&yb).map(|(u, w)| u + s * w).collect() };
                let acc = |s: f64| -> Vec<f64> { yab.iter().map(|w| 2.0 * s * w).collect() };
                m.acceleration_to_natural(&y, &v(1.0), &acc(1.0), &mut out);
                m.acceleration_to_natural(&y, &v(-1.0), &acc(-1.0), &mut minus);
                out.iter()
                    .zip(&minus)
                    .map(|(p, q)| 0.25 * (p - q))
                    .collect()
            }
        })
    }
}
