//! Jumps between neighbouring grid values: a start that does not begin with one, and the check
//! that a result has none.
//!
//! A turn of more than a quarter (π/2, [`Manifold::turn`]) between two neighbouring nodes is
//! not a smooth map sampled finely enough: the embedded stencil P(Ψ_k) Σ_j c_j Ψ_j even
//! vanishes on a jump to the antipode, so such a map can be a zero of the discrete energy. The
//! log-map stencil charges it (|log| = π), but a map with such an edge is still not a
//! resolved spline: the fit reports [`StopReason::Unresolved`] — on a curve at any such edge,
//! on 2-D and 3-D grids where the wide edges form a seam rather than the core of a point
//! (or line) defect that the data force ([`super::seams`]).
//!
//! **Start at antipodal data.** The free solution between antipodal data passes through (near)
//! the centre of the sphere, or a singular matrix for SO(3), where the projection onto N has no
//! unique closest point: the projected start jumps there. The tie is broken by the log's own
//! convention at the cut locus: with (a, b) the widest edge of the projected start and
//! v = log_a(b) / |log_a(b)| (on S^n π times the first tangent basis vector at a; on SO(3) the
//! rotation vector whose largest component is positive), the start is π(z + η |z|_max v) with
//! η = [`TIE_BREAK`]: on S² between e₀ and −e₀ the half great circle through v, on SO(3)
//! between I and a half turn about z a turn about ±z (the sign of log at that edge). It
//! replaces the plain projection only if its widest turn is smaller; a start without a jump is
//! left alone.

use super::seams::jump_clusters;
use super::{grid_edges, project_onto};
use crate::energy::Metric;
use crate::manifold::Manifold;
use crate::{Grid, StopReason};

/// More than this between neighbours is a jump (a quarter turn).
pub(crate) const QUARTER_TURN: f64 = std::f64::consts::FRAC_PI_2;

/// The size η of the tie-breaking offset, relative to the free solution's largest value.
const TIE_BREAK: f64 = 0.1;

/// The widest turn between neighbouring values of `values` (p per node) on `grid`'s edges, and
/// that edge; `None` without edges.
pub(crate) fn widest_turn(
    man: &dyn Manifold,
    grid: &Grid,
    values: &[f64],
) -> Option<(f64, (usize, usize))> {
    let p = man.ambient_dim();
    grid_edges(grid)
        .into_iter()
        .map(|(a, b)| {
            let t = man.turn(&values[a * p..(a + 1) * p], &values[b * p..(b + 1) * p]);
            (t, (a, b))
        })
        .fold(None, |best, (t, e)| match best {
            Some((bt, _)) if bt >= t => best,
            _ => Some((t, e)),
        })
}

/// Project the free solution `values` onto N as the start of the Newton iteration, breaking
/// the tie at antipodal data (see the module docs).
pub(crate) fn project_start(man: &dyn Manifold, grid: &Grid, values: &mut [f64]) {
    let free = values.to_vec();
    project_onto(man, values);
    let Some((turn, (a, b))) = widest_turn(man, grid, values) else {
        return;
    };
    if turn <= QUARTER_TURN {
        return;
    }
    let p = man.ambient_dim();
    let mut v = vec![0.0; p];
    man.log(
        &values[a * p..(a + 1) * p],
        &values[b * p..(b + 1) * p],
        &mut v,
    );
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let size = free
        .chunks(p)
        .map(|z| z.iter().map(|x| x * x).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    if !(norm > 0.0 && size > 0.0) {
        return;
    }
    let eta = TIE_BREAK * size / norm;
    let mut tied: Vec<f64> = free
        .iter()
        .enumerate()
        .map(|(i, z)| z + eta * v[i % p])
        .collect();
    project_onto(man, &mut tied);
    if widest_turn(man, grid, &tied).is_some_and(|(t, _)| t < turn) {
        values.copy_from_slice(&tied);
    }
}

/// The stop of a fit whose Newton iteration stopped with `stop` at `values`: a converged
/// result with a jump the grid does not resolve — any jump edge on a curve, a seam on a 2-D
/// or 3-D grid, never a defect's core ([`super::seams`]) — is [`StopReason::Unresolved`].
pub(crate) fn resolved_stop(
    man: &dyn Manifold,
    grid: &Grid,
    values: &[f64],
    metric: Option<&Metric>,
    stop: StopReason,
) -> StopReason {
    if stop.is_converged() && jump_clusters(man, grid, values, metric).seam.is_some() {
        StopReason::Unresolved
    } else {
        stop
    }
}
