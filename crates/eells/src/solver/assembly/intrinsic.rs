//! Log-map terms w |r|², r = Σ_{j≠k} c_j log_{Ψ_k}(Ψ_j), on curved N (S^n, SO(3), products
//! with them): the intrinsic second differences of [`crate::energy`], with their exact Newton
//! model from the log derivatives of [`LogDerivatives`](crate::manifold::LogDerivatives).
//!
//! r is an ambient vector tangent at Ψ_k, so |r|² is its Riemannian length and no frame at the
//! centre is needed. With the jets L_j = log(Ψ_k, Ψ_j) (the centre's own entry is log(Ψ_k, Ψ_k)
//! = 0 whatever Ψ_k, so it drops out) and the node moves u_α = B_α ξ_α:
//!
//! * δr = Σ_α F_α ξ_α with F_j = c_j ∂_y L_j B_j and F_k = Σ_j c_j ∂_x L_j B_k;
//! * gradient 2w F_αᵀ r;
//! * Newton blocks 2w F_αᵀ F_β (Gauss–Newton) + 2w Σ_j c_j Bᵀ H_j(r) B on the node pair
//!   (k, j), with H_j(r) the Hessian of r·L_j along the curves of the retraction (its second
//!   fundamental form included), which only the [`StepModel::Newton`] model adds.
//!
//! Checked against central differences of the objective in `assembly_check`.

use super::local::LocalSystem;
use super::{Input, Output};
use crate::manifold::TangentLogJet;
use crate::solver::StepModel;

/// Scratch of the intrinsic kernel.
pub(super) struct Scratch {
    local: LocalSystem,
    r: Vec<f64>,
    l: Vec<f64>,
    jet: TangentLogJet,
    /// F_α (p × m) per local node, in the local system's node order.
    frames: Vec<f64>,
}

impl Scratch {
    pub fn new(p: usize, m: usize, hessian: bool) -> Self {
        Scratch {
            local: LocalSystem::new(hessian),
            r: vec![0.0; p],
            l: vec![0.0; p],
            jet: TangentLogJet::new(p, m),
            frames: Vec::new(),
        }
    }
}

/// Term t into `out` (its blocks only if the scratch was made with `hessian`).
pub(super) fn term(input: &Input<'_, '_>, t: usize, s: &mut Scratch, out: &mut Output<'_>) {
    let system = input.system;
    let man = system.manifold;
    let (p, m) = system.dims();
    let (idx, coef) = system.terms.stencil(t);
    let w = system.terms.weight(t);
    let Some(k) = system.terms.center(t) else {
        return;
    };
    let Some(derivatives) = man.log_derivatives() else {
        return;
    };
    let psi = input.psi;
    let point = |j: usize| &psi[j * p..(j + 1) * p];
    s.local.reset(idx, Some(k), m);
    let kslot = s.local.slot(k);
    s.r.iter_mut().for_each(|v| *v = 0.0);
    for (&j, &c) in idx.iter().zip(coef) {
        if j != k {
            man.log(point(k), point(j), &mut s.l);
            s.r.iter_mut().zip(&s.l).for_each(|(a, b)| *a += c * b);
        }
    }
    let nodes = idx.len() + usize::from(!idx.contains(&k));
    s.frames.clear();
    s.frames.resize(nodes * p * m, 0.0);
    let newton = input.model == StepModel::Newton && s.local.wants_hessian();
    let bk = input.geo.basis(k, p, m);
    for (&j, &c) in idx.iter().zip(coef) {
        if j == k {
            continue;
        }
        let bj = input.geo.basis(j, p, m);
        derivatives.tangent_log_jet(point(k), point(j), &s.r, bk, bj, &mut s.jet);
        let jslot = s.local.slot(j);
        for i in 0..p {
            for b in 0..m {
                s.frames[(kslot * p + i) * m + b] += c * s.jet.fx[i * m + b];
                s.frames[(jslot * p + i) * m + b] += c * s.jet.fy[i * m + b];
            }
        }
        if newton {
            let slots = [kslot, jslot];
            for (x, &sx) in slots.iter().enumerate() {
                for (y, &sy) in slots.iter().enumerate() {
                    for a in 0..m {
                        for b in 0..m {
                            let v = s.jet.pair[(x * m + a) * 2 * m + y * m + b];
                            s.local.add(sx, sy, a, b, 2.0 * w * c * v);
                        }
                    }
                }
            }
        }
    }
    for al in 0..nodes {
        let fa = &s.frames[al * p * m..(al + 1) * p * m];
        for a in 0..m {
            let g: f64 = (0..p).map(|i| fa[i * m + a] * s.r[i]).sum();
            s.local.g[al * m + a] += 2.0 * w * g;
        }
        if !s.local.wants_hessian() {
            continue;
        }
        for be in 0..nodes {
            let fb = &s.frames[be * p * m..(be + 1) * p * m];
            for a in 0..m {
                for b in 0..m {
                    let v: f64 = (0..p).map(|i| fa[i * m + a] * fb[i * m + b]).sum();
                    s.local.add(al, be, a, b, 2.0 * w * v);
                }
            }
        }
    }
    s.local.scatter(&system.pattern, out.values, out.grad, m);
}
