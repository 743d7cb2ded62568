//! The discrete energy Σ_t w_t |P(Ψ_center) r_t|² of grid values.

use super::{chart_residual, node_charts, Charts, Differences, Terms};
use crate::manifold::Manifold;
use rayon::prelude::*;

/// Terms per chunk of a parallel [`Terms::energy`] (about 5 000 grid nodes in 2-D): below it
/// the sum runs on one thread, where thread start-up would cost more than it saves.
const ENERGY_CHUNK: usize = 16_384;

impl Terms {
    /// Energy of grid values `psi` (node-major, p values per node, all on N):
    /// Σ_t w_t |P(Ψ_center) Σ_j c_j Ψ_j|², or |Σ_j c_j log_{Ψ_k}(Ψ_j)|² for log-map terms.
    ///
    /// Large sums run on rayon's threads in fixed chunks of [`ENERGY_CHUNK`] terms whose partial
    /// sums are added in order, so the value does not depend on the number of threads.
    pub fn energy(&self, manifold: &dyn Manifold, psi: &[f64]) -> f64 {
        let charts = if self.differences() == Differences::LogMap && !manifold.is_affine() {
            node_charts(manifold, psi)
        } else {
            None
        };
        let charts = charts.as_ref();
        let chunks = self.len().div_ceil(ENERGY_CHUNK);
        if chunks <= 1 {
            return self.energy_range(manifold, psi, 0..self.len(), charts);
        }
        let parts: Vec<f64> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let range = c * ENERGY_CHUNK..((c + 1) * ENERGY_CHUNK).min(self.len());
                self.energy_range(manifold, psi, range, charts)
            })
            .collect();
        parts.iter().sum()
    }

    /// [`Terms::energy`] of the terms `range` only.
    fn energy_range(
        &self,
        manifold: &dyn Manifold,
        psi: &[f64],
        range: std::ops::Range<usize>,
        charts: Option<&Charts>,
    ) -> f64 {
        let (p, m) = (manifold.ambient_dim(), manifold.dim());
        let affine = manifold.is_affine();
        let mut basis = vec![0.0; p * m];
        let mut r = vec![0.0; p];
        let mut last_center = None;
        let mut total = 0.0;
        let mut v = vec![0.0; p];
        let mut rf = vec![0.0; m];
        for t in range {
            let (nodes, coefs) = self.stencil(t);
            r.iter_mut().for_each(|v| *v = 0.0);
            if let (true, Some(k)) = (self.log_map(t, manifold), self.center(t)) {
                // |Σ_j c_j log_{Ψ_k}(Ψ_j)|², already tangent at Ψ_k
                if let Some(charts) = charts {
                    // in the frame at Ψ_k: Σ_j c_j wrap(φ_j − φ_k)
                    chart_residual(charts, k, nodes, coefs, &mut rf);
                    total += self.weight(t) * rf.iter().map(|v| v * v).sum::<f64>();
                    continue;
                }
                let pk = &psi[k * p..(k + 1) * p];
                for (&j, &c) in nodes.iter().zip(coefs) {
                    if j != k {
                        manifold.log(pk, &psi[j * p..(j + 1) * p], &mut v);
                        r.iter_mut().zip(&v).for_each(|(a, b)| *a += c * b);
                    }
                }
                total += self.weight(t) * r.iter().map(|v| v * v).sum::<f64>();
                continue;
            }
            for (&j, &c) in nodes.iter().zip(coefs) {
                for i in 0..p {
                    r[i] += c * psi[j * p + i];
                }
            }
            let sq = match self.center(t) {
                Some(center) if !affine => {
                    if last_center != Some(center) {
                        manifold.tangent_basis(&psi[center * p..(center + 1) * p], &mut basis);
                        last_center = Some(center);
                    }
                    // |P r|² = |Bᵀ r|² for an orthonormal tangent basis B
                    (0..m)
                        .map(|a| {
                            let c: f64 = (0..p).map(|i| basis[i * m + a] * r[i]).sum();
                            c * c
                        })
                        .sum()
                }
                _ => r.iter().map(|v| v * v).sum::<f64>(),
            };
            total += self.weight(t) * sq;
        }
        total
    }
}
