//! Chart coordinates of the nodes for log-map terms on N with a parallel frame: one chart
//! evaluation per node (an atan2 on S¹) instead of one logarithm per stencil entry.

use crate::manifold::Manifold;
use rayon::prelude::*;

/// Nodes per parallel chunk of [`node_charts`].
const CHART_CHUNK: usize = 4096;

/// `d` wrapped into [−P/2, P/2] by the period P (P = 0: unchanged): a difference of chart
/// coordinates made a logarithm.
#[inline]
pub(crate) fn wrap(d: f64, period: f64) -> f64 {
    if period <= 0.0 {
        return d;
    }
    // chart values lie in one period, so their differences need at most one correction (a
    // compare instead of a call of libm's round, which was 4 % of a megapixel fit)
    let half = 0.5 * period;
    if d > half {
        if d <= 3.0 * half {
            return d - period;
        }
    } else if d >= -half {
        return d;
    } else if d >= -3.0 * half {
        return d + period;
    }
    d - period * (d / period).round()
}

/// The chart coordinates φ of every node (m per node) and the chart's periods.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Charts {
    /// φ of node k at `phi[k * m..(k + 1) * m]`.
    pub phi: Vec<f64>,
    /// Period of each chart coordinate (0: not periodic).
    pub period: Vec<f64>,
}

/// The chart coordinates of every node of `psi`, where N has a parallel frame
/// ([`Manifold::parallel_frame`]); for the log-map terms, whose residual is then
/// Σ_j c_j wrap(φ_j − φ_k) in the frame at Ψ_k — the same to round-off as
/// Σ_j c_j log_{Ψ_k}(Ψ_j) (both differences of angles carry an absolute error of a few 1e-16).
pub(crate) fn node_charts(manifold: &dyn Manifold, psi: &[f64]) -> Option<Charts> {
    let (p, m) = (manifold.ambient_dim(), manifold.dim());
    let frame = manifold.parallel_frame()?;
    let nodes = psi.len() / p.max(1);
    if nodes == 0 || m == 0 {
        return None;
    }
    let mut phi = vec![0.0; nodes * m];
    phi.par_chunks_mut(m * CHART_CHUNK)
        .enumerate()
        .for_each(|(c, out)| {
            for (k, o) in out.chunks_mut(m).enumerate() {
                let node = c * CHART_CHUNK + k;
                frame.chart(&psi[node * p..(node + 1) * p], o);
            }
        });
    let period = (0..m).map(|a| frame.chart_period(a)).collect();
    Some(Charts { phi, period })
}

/// ρ_f = Σ_j c_j wrap(φ_j − φ_k) of the stencil (`idx`, `coef`) centred at node k: a log-map
/// term's residual in the frame at Ψ_k (see [`node_charts`]), into `out` (length m).
pub(crate) fn chart_residual(
    charts: &Charts,
    center: usize,
    idx: &[usize],
    coef: &[f64],
    out: &mut [f64],
) {
    let m = charts.period.len();
    for (a, (o, &per)) in out.iter_mut().zip(&charts.period).enumerate() {
        let pk = charts.phi[center * m + a];
        *o = idx
            .iter()
            .zip(coef)
            .map(|(&j, &c)| c * wrap(charts.phi[j * m + a] - pk, per))
            .sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `wrap` lands in [−P/2, P/2] and differs from its argument by a multiple of P, on either
    /// side of every branch of its fast path (±P/2, ±3P/2) and far outside them.
    #[test]
    fn wrap_reduces_by_whole_periods() {
        let period = std::f64::consts::TAU;
        let mut d = -10.0 * period;
        while d <= 10.0 * period {
            let w = wrap(d, period);
            assert!(w.abs() <= 0.5 * period, "{d} -> {w}");
            let k = (d - w) / period;
            assert!((k - k.round()).abs() < 1e-12, "{d} -> {w}");
            d += 0.0137;
        }
        for d in [0.5, 1.5, -0.5, -1.5].map(|f| f * period) {
            for e in [-1e-12, 0.0, 1e-12] {
                let w = wrap(d + e, period);
                assert!(w.abs() <= 0.5 * period + 1e-12, "{} -> {w}", d + e);
            }
        }
        assert_eq!(wrap(7.5, 0.0), 7.5);
    }
}
