//! Terms on affine N and log-map terms: gradient 2w c_α ρ_f, Newton blocks 2w c_α c_β I.
//!
//! On R^p the tangent coordinates are the embedding's, r = Σ_j c_j Ψ_j, and the blocks are
//! 2w c_α c_β I. A log-map term's frames F_α = B_kᵀ T_{α→k} B_α are I, since the tangent basis
//! of a manifold with a parallel frame is parallel (its contract, checked by the shared manifold
//! suite); F_k = I too (the coefficients sum to zero, so the centre's derivative −Σ_{j≠k} c_j is
//! its own coefficient). So its gradient is 2w c_α ρ_f with ρ_f = B_kᵀ Σ_j c_j log_{Ψ_k}(Ψ_j),
//! and its Newton blocks 2w c_α c_β I are exact (no projector, and the retraction's
//! second-order part is normal to the chart).

use super::{Input, Output};
use crate::energy::chart_residual;

/// Scratch of the flat kernel: the residual ρ_f (length m), a logarithm (length p), a block.
pub(super) struct Scratch {
    rf: Vec<f64>,
    lv: Vec<f64>,
    blk: Vec<f64>,
}

impl Scratch {
    pub fn new(p: usize, m: usize) -> Self {
        Scratch {
            rf: vec![0.0; m],
            lv: vec![0.0; p],
            blk: vec![0.0; m * m],
        }
    }
}

/// Term t into `out` (its blocks only with `hessian`).
pub(super) fn term<const M: usize>(
    input: &Input<'_, '_>,
    t: usize,
    s: &mut Scratch,
    out: &mut Output<'_>,
    hessian: bool,
) {
    let system = input.system;
    let (idx, coef) = system.terms.stencil(t);
    let w = system.terms.weight(t);
    let m = s.rf.len();
    match system.terms.center(t) {
        Some(center) if !system.manifold.is_affine() => log_map_residual(input, center, t, s),
        _ => {
            s.rf.iter_mut().for_each(|v| *v = 0.0);
            for (&j, &c) in idx.iter().zip(coef) {
                for (a, v) in s.rf.iter_mut().enumerate() {
                    *v += c * input.psi[j * m + a];
                }
            }
        }
    }
    for (&j, &c) in idx.iter().zip(coef) {
        for (a, v) in s.rf.iter().enumerate() {
            out.grad[j * m + a] += 2.0 * w * c * v;
        }
    }
    if !hessian {
        return;
    }
    for (&i, &ci) in idx.iter().zip(coef) {
        for (&j, &cj) in idx.iter().zip(coef) {
            if i < j {
                continue;
            }
            let v = 2.0 * w * ci * cj;
            for (e, b) in s.blk.iter_mut().enumerate() {
                *b = if e % (m + 1) == 0 { v } else { 0.0 };
            }
            system.pattern.add_block_of::<M>(out.values, i, j, &s.blk);
        }
    }
}

/// ρ_f = B_kᵀ Σ_j c_j log_{Ψ_k}(Ψ_j) of the log-map term t centred at k, in the frame at Ψ_k:
/// from the nodes' chart coordinates where N has a chart (Σ_j c_j wrap(φ_j − φ_k)), else from
/// the logarithms; into `s.rf`.
fn log_map_residual(input: &Input<'_, '_>, center: usize, t: usize, s: &mut Scratch) {
    let (p, m) = input.system.dims();
    let (idx, coef) = input.system.terms.stencil(t);
    s.rf.iter_mut().for_each(|v| *v = 0.0);
    if let Some(charts) = input.charts {
        chart_residual(charts, center, idx, coef, &mut s.rf);
        return;
    }
    let psi = input.psi;
    let pk = &psi[center * p..(center + 1) * p];
    let bk = input.geo.basis(center, p, m);
    for (&j, &c) in idx.iter().zip(coef) {
        if j != center {
            input
                .system
                .manifold
                .log(pk, &psi[j * p..(j + 1) * p], &mut s.lv);
            for (a, v) in s.rf.iter_mut().enumerate() {
                *v += c * (0..p).map(|i| bk[i * m + a] * s.lv[i]).sum::<f64>();
            }
        }
    }
}
