//! The data terms C w_i d²(π(z_i), y_i), z_i = Σ_j s_ij Ψ_j, with the exact Newton model:
//! Dπ at the interpolated point, the Riemannian Hessian of d², and the retraction's Π. Only the
//! second derivative of π at the (off-N, by O(h²)) interpolated point is left out of the
//! Hessian, which affects the rate, not the fixed point.

use super::local::LocalSystem;
use super::{Input, Output};
use crate::solver::StepModel;

/// Scratch of the data kernel.
pub(super) struct Scratch {
    local: LocalSystem,
    z: Vec<f64>,
    q: Vec<f64>,
    jac: Vec<f64>,
    bq: Vec<f64>,
    v: Vec<f64>,
    hq: Vec<f64>,
    gamma: Vec<f64>,
    /// K_α = B_qᵀ J B_α per corner (m × m each).
    ks: Vec<f64>,
    jb: Vec<f64>,
}

impl Scratch {
    pub fn new(p: usize, m: usize, hessian: bool) -> Self {
        Scratch {
            local: LocalSystem::new(hessian),
            z: vec![0.0; p],
            q: vec![0.0; p],
            jac: vec![0.0; p * p],
            bq: vec![0.0; p * m],
            v: vec![0.0; p],
            hq: vec![0.0; m * m],
            gamma: vec![0.0; p],
            ks: Vec::new(),
            jb: vec![0.0; p * m],
        }
    }
}

/// Datum i into `out`.
pub(super) fn term(input: &Input<'_, '_>, i: usize, s: &mut Scratch, out: &mut Output<'_>) {
    let system = input.system;
    let (man, data) = (system.manifold, system.data);
    let (p, m) = system.dims();
    let nodes = data.corners_of(i);
    let y = &data.y[i * p..(i + 1) * p];
    data.interpolate(i, input.psi, p, &mut s.z);
    man.project(&s.z, &mut s.q);
    man.project_jacobian(&s.z, &mut s.jac);
    man.tangent_basis(&s.q, &mut s.bq);
    man.log(&s.q, y, &mut s.v);
    if input.model == StepModel::Newton {
        man.half_dist2_hessian(&s.q, y, &s.bq, &mut s.hq);
    } else {
        s.hq.iter_mut()
            .enumerate()
            .for_each(|(k, h)| *h = if k % (m + 1) == 0 { 1.0 } else { 0.0 });
    }
    // γ = Jᵀ(−2v)
    for b in 0..p {
        s.gamma[b] = (0..p).map(|a| -2.0 * s.jac[a * p + b] * s.v[a]).sum();
    }
    s.local.reset(nodes, None, m);
    gradient_and_frames(input, i, s);
    blocks(input, i, s);
    if input.model == StepModel::Newton && !man.is_affine() {
        retraction(input, i, s);
    }
    s.local.scatter(&system.pattern, out.values, out.grad, m);
}

/// The gradient C s_α B_αᵀ γ at every corner α, and K_α = B_qᵀ J B_α for the blocks.
fn gradient_and_frames(input: &Input<'_, '_>, i: usize, s: &mut Scratch) {
    let (p, m) = input.system.dims();
    let data = input.system.data;
    let (nodes, ws) = (data.corners_of(i), data.weights_of(i));
    s.ks.clear();
    s.ks.resize(nodes.len() * m * m, 0.0);
    for (al, &j) in nodes.iter().enumerate() {
        let bj = input.geo.basis(j, p, m);
        let la = s.local.slot(j);
        for a in 0..m {
            s.local.g[la * m + a] += data.weight_of(i)
                * ws[al]
                * (0..p).map(|k| bj[k * m + a] * s.gamma[k]).sum::<f64>();
        }
        for e in 0..p * m {
            let (r0, c0) = (e / m, e % m);
            s.jb[e] = (0..p).map(|k| s.jac[r0 * p + k] * bj[k * m + c0]).sum();
        }
        for a in 0..m {
            for b in 0..m {
                s.ks[al * m * m + a * m + b] =
                    (0..p).map(|k| s.bq[k * m + a] * s.jb[k * m + b]).sum();
            }
        }
    }
}

/// The blocks 2C s_α s_β K_αᵀ H K_β of every corner pair (with the Hessian only).
fn blocks(input: &Input<'_, '_>, i: usize, s: &mut Scratch) {
    let m = input.system.manifold.dim();
    let data = input.system.data;
    let (nodes, ws) = (data.corners_of(i), data.weights_of(i));
    for al in 0..if s.local.wants_hessian() {
        nodes.len()
    } else {
        0
    } {
        let la = s.local.slot(nodes[al]);
        for be in 0..nodes.len() {
            let lb = s.local.slot(nodes[be]);
            let cc = 2.0 * data.weight_of(i) * ws[al] * ws[be];
            if cc == 0.0 {
                continue;
            }
            let ka = &s.ks[al * m * m..(al + 1) * m * m];
            let kb = &s.ks[be * m * m..(be + 1) * m * m];
            for a in 0..m {
                for b in 0..m {
                    let mut sum = 0.0;
                    for c in 0..m {
                        for d in 0..m {
                            sum += ka[c * m + a] * s.hq[c * m + d] * kb[d * m + b];
                        }
                    }
                    s.local.add(la, lb, a, b, cc * sum);
                }
            }
        }
    }
}

/// The retraction's curvature C s_α ⟨γ, Π_α(b_a, b_b)⟩ on every corner's diagonal block.
fn retraction(input: &Input<'_, '_>, i: usize, s: &mut Scratch) {
    let (p, m) = input.system.dims();
    let data = input.system.data;
    let (nodes, ws) = (data.corners_of(i), data.weights_of(i));
    for (al, &j) in nodes.iter().enumerate() {
        let la = s.local.slot(j);
        let sff = input.geo.sff(j, p, m);
        for a in 0..m {
            for b in 0..m {
                let val: f64 = (0..p).map(|k| s.gamma[k] * sff[(a * m + b) * p + k]).sum();
                s.local.add(la, la, a, b, data.weight_of(i) * ws[al] * val);
            }
        }
    }
}
