//! The smooth correction that makes a 1-D interpolating spline's C² curve meet its data.
//!
//! The fit measures its data term at Ψ(t_i) = π(z_lin(t_i)), z_lin the piecewise-linear
//! interpolant of the grid values; the cubic z_cub through the same values differs from
//! z_lin by O(h²) between nodes, so π(z_cub) would miss an interpolated datum by that much.
//! The correction r is the cubic spline (natural on an interval, periodic on a circle)
//! through the key times t_i with the values r(t_i) = z_lin(t_i) − z_cub(t_i), continued
//! linearly beyond the first and last key (C², since a natural spline has r'' = 0 there).
//! The evaluator is π(z_cub + r): at a key it is π(z_lin(t_i)) = Ψ(t_i) exactly, so an
//! interpolating fit meets every datum to [`crate::INTERPOLATION_TOLERANCE`].
//!
//! r is of the size of the discretisation error and varies on the scale of the gaps between
//! keys; it changes the curve's derivatives by O(h²/gap) (first) and O(h²/gap²) (second)
//! relative. Keys closer than a grid cell make the second derivatives of r large (z_lin has
//! slope jumps of O(h |z''|) at the nodes, which r follows over the short gap): that is the
//! price of meeting such data exactly, and a grid that fine is what the crowded-cell warning
//! asks for. Only interpolating fits are corrected: a smoothing fit does not pass through its
//! data, and its C² curve is left as the plain projected cubic (whose distance from Ψ at the
//! data is of the discretisation error's order).

use super::cubic::Cubic;
use super::tensor::TensorCubic;
use crate::domain::Grid;

/// Keys closer than this fraction of the domain's width are one key.
const SAME_KEY: f64 = 1e-12;

/// The correction of the module docs for the 1-D grid `grid` with node `values` (`p` per
/// node), its cubic `cubic` and the data points `keys` (inside the domain); `None` without
/// keys.
pub(crate) fn correction(
    grid: &Grid,
    values: &[f64],
    p: usize,
    cubic: &TensorCubic,
    keys: &[f64],
) -> Option<Cubic> {
    let axis = grid.axes()[0];
    let width = axis.hi - axis.lo;
    let mut t: Vec<f64> = keys
        .iter()
        .map(|&t| {
            if axis.periodic {
                axis.lo + (t - axis.lo).rem_euclid(width)
            } else {
                t
            }
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() <= SAME_KEY * width);
    if axis.periodic && t.len() > 1 && t[0] + width - t[t.len() - 1] <= SAME_KEY * width {
        t.pop();
    }
    if t.is_empty() {
        return None;
    }
    let mut residual = Vec::with_capacity(t.len() * p);
    for &s in &t {
        let stencil = grid.locate(&[s.clamp(axis.lo, axis.hi)]).ok()?;
        let mut lin = vec![0.0; p];
        for (&j, &w) in stencil.nodes.iter().zip(&stencil.weights) {
            for c in 0..p {
                lin[c] += w * values[j * p + c];
            }
        }
        let cub = cubic.eval(&[s], &[0]);
        residual.extend(lin.iter().zip(&cub).map(|(l, c)| l - c));
    }
    Some(Cubic::new(t, residual, p, axis.periodic.then_some(width)))
}
