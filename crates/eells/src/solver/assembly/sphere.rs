//! The paper's embedded terms w |P_k r|², r = Σ_α c_α Ψ_α, on the unit sphere S^m ⊂ R^(m+1)
//! (the circle and S²), with their exact Newton blocks in closed form: the generic kernel's
//! projector derivatives, cross terms and second fundamental form reduce to dot products, and
//! each node pair gets one block instead of up to three.
//!
//! With P_k = I − x xᵀ (x = Ψ_k) the term is w (|r|² − g²), g = x·r. Along the retraction each
//! Ψ_α moves with velocity B_α and acceleration −Ψ_α (Π(u, v) = −⟨u, v⟩ Ψ on the sphere), and x
//! with B_k and −x. Treating x as one more stencil position (at node k) and writing
//! F_α = B_kᵀ B_α, ρ = P_k r, ρ_f = B_kᵀ r, χ_α = B_αᵀ x:
//!
//! * gradient: 2w c_α B_αᵀ ρ at α, −2w g ρ_f at k (from x);
//! * block (α, β): 2w c_α c_β F_αᵀ F_β, plus −2w c_α (Ψ_α·ρ) I on α = β;
//! * block (α, x): −2w c_α (χ_α ρ_fᵀ + g F_αᵀ);
//! * block (x, x): 2w (g² I − ρ_f ρ_fᵀ),
//!
//! summed over the position pairs of each node pair. On S¹ (u = B_k the unit tangent,
//! ρ_f = u·r) the term is w (Σ_α c_α sin(θ_α − θ_k))². Checked against central differences of
//! the objective and against the generic kernel (`assembly_check`).

use super::{Input, Output, Stencil};
use crate::energy::Terms;
use crate::solver::tuning::SPHERE_TERM_MAX;

/// Whether term t takes this kernel: a projected term whose stencil fits the fixed-size scratch
/// (2-D stencils hold at most 2·3 + 3 = 9 entries; 3-D ones take the generic kernel).
pub(super) fn applies(terms: &Terms, t: usize) -> bool {
    terms.center(t).is_some() && terms.stencil(t).0.len() < SPHERE_TERM_MAX
}

/// The quantities of one term at the iterate (per stencil position α).
struct Local<const P: usize, const M: usize> {
    g: f64,
    rho_f: [f64; M],
    /// F_α, [a][b] = B_k[:, a]·B_α[:, b].
    frames: [[[f64; M]; M]; SPHERE_TERM_MAX],
    /// χ_α = B_αᵀ x.
    chi: [[f64; M]; SPHERE_TERM_MAX],
    /// Ψ_α·ρ.
    psi_rho: [f64; SPHERE_TERM_MAX],
}

/// Term t (with `applies`) into `out`, its blocks only with `hessian`.
pub(super) fn term<const P: usize, const M: usize>(
    input: &Input<'_, '_>,
    t: usize,
    out: &mut Output<'_>,
    hessian: bool,
) {
    let terms = input.system.terms;
    let Some(center) = terms.center(t) else {
        return;
    };
    let st = Stencil::of(terms, t);
    debug_assert!(st.idx.len() < SPHERE_TERM_MAX && P == M + 1 && M <= 2);
    let local = gradient::<P, M>(input, &st, center, out.grad);
    if hessian {
        blocks::<P, M>(input, &st, center, &local, out.values);
    }
}

/// The term's gradient into `grad`, and its local quantities for the blocks.
fn gradient<const P: usize, const M: usize>(
    input: &Input<'_, '_>,
    st: &Stencil<'_>,
    center: usize,
    grad: &mut [f64],
) -> Local<P, M> {
    let (idx, coef, w) = (st.idx, st.coef, st.w);
    let (psi, geo) = (input.psi, input.geo);
    let x = &psi[center * P..(center + 1) * P];
    let bk = geo.basis(center, P, M);
    let mut r = [0.0; P];
    for (&j, &c) in idx.iter().zip(coef) {
        for i in 0..P {
            r[i] += c * psi[j * P + i];
        }
    }
    let g: f64 = (0..P).map(|i| x[i] * r[i]).sum();
    let mut rho = [0.0; P];
    for i in 0..P {
        rho[i] = r[i] - g * x[i];
    }
    let mut local = Local::<P, M> {
        g,
        rho_f: [0.0; M],
        frames: [[[0.0; M]; M]; SPHERE_TERM_MAX],
        chi: [[0.0; M]; SPHERE_TERM_MAX],
        psi_rho: [0.0; SPHERE_TERM_MAX],
    };
    for a in 0..M {
        local.rho_f[a] = (0..P).map(|i| bk[i * M + a] * r[i]).sum();
    }
    let ww = 2.0 * w;
    for (al, (&j, &c)) in idx.iter().zip(coef).enumerate() {
        let (bj, pj) = (geo.basis(j, P, M), &psi[j * P..(j + 1) * P]);
        for a in 0..M {
            for b in 0..M {
                local.frames[al][a][b] = (0..P).map(|i| bk[i * M + a] * bj[i * M + b]).sum();
            }
            local.chi[al][a] = (0..P).map(|i| bj[i * M + a] * x[i]).sum();
            let gr: f64 = (0..P).map(|i| bj[i * M + a] * rho[i]).sum();
            grad[j * M + a] += ww * c * gr;
        }
        local.psi_rho[al] = (0..P).map(|i| pj[i] * rho[i]).sum();
    }
    for a in 0..M {
        grad[center * M + a] -= ww * g * local.rho_f[a];
    }
    local
}

/// The term's Newton blocks into `values`, one per node pair (position s is x, node k).
fn blocks<const P: usize, const M: usize>(
    input: &Input<'_, '_>,
    st: &Stencil<'_>,
    center: usize,
    l: &Local<P, M>,
    values: &mut [f64],
) {
    let (idx, coef, w) = (st.idx, st.coef, st.w);
    let s = idx.len();
    let ww = 2.0 * w;
    let node = |al: usize| if al == s { center } else { idx[al] };
    let mut blk = [0.0; 4];
    let blk = &mut blk[..M * M];
    for al in 0..=s {
        let i = node(al);
        for be in 0..=s {
            let j = node(be);
            if j > i {
                continue;
            }
            for a in 0..M {
                for b in 0..M {
                    blk[a * M + b] = match (al == s, be == s) {
                        (false, false) => {
                            let ff: f64 = (0..M)
                                .map(|e| l.frames[al][e][a] * l.frames[be][e][b])
                                .sum();
                            let diag = if al == be && a == b {
                                -coef[al] * l.psi_rho[al]
                            } else {
                                0.0
                            };
                            ww * (coef[al] * coef[be] * ff + diag)
                        }
                        (false, true) => {
                            -ww * coef[al] * (l.chi[al][a] * l.rho_f[b] + l.g * l.frames[al][b][a])
                        }
                        (true, false) => {
                            -ww * coef[be] * (l.chi[be][b] * l.rho_f[a] + l.g * l.frames[be][a][b])
                        }
                        (true, true) => {
                            let d = if a == b { l.g * l.g } else { 0.0 };
                            ww * (d - l.rho_f[a] * l.rho_f[b])
                        }
                    };
                }
            }
            input.system.pattern.add_block_of::<M>(values, i, j, blk);
        }
    }
}
