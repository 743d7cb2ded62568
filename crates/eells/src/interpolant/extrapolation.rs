//! Where a point lies for the C² evaluator, and the geodesic continuation beyond an
//! interval's ends.
//!
//! The continuous spline on an interval satisfies the natural boundary conditions (eq. 2 of
//! the paper): its covariant acceleration vanishes at the ends, and the energy does not
//! constrain it beyond them, so the minimiser over a larger interval with no data there is
//! the geodesic that leaves the end point with the end velocity. Beyond t_e ∈ {lo, hi} the
//! evaluator therefore returns γ(t) = exp_{y_e}((t − t_e) v_e), with y_e and v_e the value
//! and velocity of the C² curve at t_e: velocity γ' (the parallel transport of v_e, constant
//! speed) and acceleration γ'' (normal to N) come from [`Manifold::geodesic_jet`], in closed
//! form for R^p (a straight line), spheres and circles (great circles), tori (circles side by
//! side), SO(3) (R_e exp((t − t_e) Ω_e), Ω_e = R_eᵀ v_e) and their products. The curve is C¹
//! at t_e; its acceleration jumps there by the tangential part of the C² curve's acceleration
//! at t_e, which the natural end condition of the cubic makes 0 up to the correction's
//! (interpolating fits: O(h²)) and the curvature of π off N.
//!
//! Periodic axes wrap (a circle domain has no ends). On rectangles and boxes a point outside
//! the domain is an error: there the natural boundary conditions do not determine a unique
//! continuation along a single geodesic.

use crate::domain::{show, Axis};
use crate::error::{Error, Field, Result};
use crate::manifold::{Jet, Manifold};

/// Where the evaluator looks for x.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Place {
    /// Inside the grid: the coordinates, periodic ones as given (the cubic wraps them).
    Inside(Vec<f64>),
    /// Beyond the end `end` of an interval, by `dt` (signed: negative before lo).
    Beyond {
        /// The end, lo or hi.
        end: f64,
        /// t − end.
        dt: f64,
    },
}

/// Where `x` lies on a grid with `axes`; errors name the coordinate.
pub(crate) fn place(axes: &[Axis], x: &[f64]) -> Result<Place> {
    let d = axes.len();
    if x.len() != d {
        return Err(Error::invalid(
            Field::Point { axis: None },
            format!("expected {d} coordinate(s), got {}", x.len()),
        ));
    }
    for (a, (axis, &xa)) in axes.iter().zip(x).enumerate() {
        let field = Field::Point {
            axis: (d > 1).then_some(a),
        };
        if !xa.is_finite() {
            return Err(Error::invalid(field, "is not a finite number"));
        }
        if axis.periodic || (axis.lo..=axis.hi).contains(&xa) {
            continue;
        }
        if d == 1 {
            let end = if xa < axis.lo { axis.lo } else { axis.hi };
            return Ok(Place::Beyond { end, dt: xa - end });
        }
        return Err(Error::invalid(
            field,
            format!(
                "{} is outside the domain [{}, {}] (only an interval's spline is continued \
                 beyond its ends)",
                show(xa),
                show(axis.lo),
                show(axis.hi)
            ),
        ));
    }
    Ok(Place::Inside(x.to_vec()))
}

/// The jet of the geodesic continuation at time `dt` past an end where the C² curve has the
/// jet `end` (only its point and velocity are used).
pub(crate) fn continue_geodesically(m: &dyn Manifold, end: &Jet, dt: f64) -> Jet {
    m.geodesic_jet(&end.point, &end.velocity, dt)
}
