//! The paper's embedded terms w |P(Ψ_k) r|², r = Σ_j c_j Ψ_j, on any N, and unprojected
//! (harmonic) terms w |r|² on curved N, with the exact Newton model of the solver's module docs:
//! the Gauss–Newton blocks 2w c_α c_β F_αᵀ F_β, the projector's derivative ⟨r, dP[u_c] r⟩ in the
//! gradient, its cross terms and second derivative in the blocks, and the retraction's second
//! fundamental form.
//!
//! Frame coordinates: with P = B_k B_kᵀ, |P δr|² = |B_kᵀ δr|², so a projected term works in the
//! centre's tangent coordinates (q = m rows), an unprojected one in the embedding (q = p rows):
//! F_α = B_kᵀ B_α or B_α (q × m), ρ_f = B_kᵀ r or r.

use super::local::LocalSystem;
use super::{Input, Output, Stencil};
use crate::solver::geometry::CenterGeometry;
use crate::solver::StepModel;

/// Scratch of the embedded kernel, kept across the terms of one range (consecutive terms share
/// their centre, whose projector derivatives are computed once).
pub(super) struct Scratch {
    local: LocalSystem,
    r: Vec<f64>,
    rho: Vec<f64>,
    frames: Vec<f64>,
    rho_f: Vec<f64>,
    tv: Vec<f64>,
    cross: Vec<f64>,
    blk: Vec<f64>,
    last_center: Option<usize>,
    center_geo: CenterGeometry,
}

impl Scratch {
    pub fn new(p: usize, m: usize) -> Self {
        Scratch {
            // the blocks go straight into the matrix: the local system collects the gradient
            local: LocalSystem::new(false),
            r: vec![0.0; p],
            rho: vec![0.0; p],
            frames: Vec::new(),
            rho_f: Vec::new(),
            tv: vec![0.0; m * p],
            cross: vec![0.0; m * m],
            blk: vec![0.0; m * m],
            last_center: None,
            center_geo: CenterGeometry::default(),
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
    let (p, m) = system.dims();
    let st = Stencil::of(system.terms, t);
    let (idx, coef) = (st.idx, st.coef);
    let center = system.terms.center(t);
    let newton = input.model == StepModel::Newton;
    let frozen = input.model == StepModel::PaperFrozenProjector;
    s.local.reset(idx, center, m);
    s.r.iter_mut().for_each(|v| *v = 0.0);
    for (&j, &c) in idx.iter().zip(coef) {
        for i in 0..p {
            s.r[i] += c * input.psi[j * p + i];
        }
    }
    if let Some(k) = center.filter(|&k| s.last_center != Some(k)) {
        let x = &input.psi[k * p..(k + 1) * p];
        let basis = input.geo.basis(k, p, m);
        s.center_geo
            .compute(system.manifold, x, basis, newton || !frozen, newton);
        s.last_center = Some(k);
    }
    frames(input, idx, center, s);
    gauss_newton::<M>(input, &st, s, out, hessian);
    if let (Some(k), false) = (center, frozen) {
        projector::<M>(input, &st, k, s, out, hessian && newton);
    }
    if newton && hessian {
        retraction::<M>(input, &st, s, out);
    }
    s.local.scatter(&system.pattern, out.values, out.grad, m);
}

/// ρ = P r, ρ_f and the frames F_α of the term (see the module docs), into the scratch.
fn frames(input: &Input<'_, '_>, idx: &[usize], center: Option<usize>, s: &mut Scratch) {
    let (p, m) = input.system.dims();
    let q = if center.is_some() { m } else { p };
    s.frames.clear();
    s.frames.resize(idx.len() * q * m, 0.0);
    s.rho_f.clear();
    s.rho_f.resize(q, 0.0);
    let Some(k) = center else {
        s.rho.copy_from_slice(&s.r);
        s.rho_f.copy_from_slice(&s.r);
        for (al, &j) in idx.iter().enumerate() {
            s.frames[al * q * m..(al + 1) * q * m].copy_from_slice(input.geo.basis(j, p, m));
        }
        return;
    };
    let bk = input.geo.basis(k, p, m);
    for a in 0..m {
        s.rho_f[a] = (0..p).map(|i| bk[i * m + a] * s.r[i]).sum();
    }
    for i in 0..p {
        s.rho[i] = (0..m).map(|a| bk[i * m + a] * s.rho_f[a]).sum();
    }
    for (al, &j) in idx.iter().enumerate() {
        let bj = input.geo.basis(j, p, m);
        let f = &mut s.frames[al * q * m..(al + 1) * q * m];
        for a in 0..m {
            for b in 0..m {
                f[a * m + b] = (0..p).map(|i| bk[i * m + a] * bj[i * m + b]).sum();
            }
        }
    }
}

/// Gradient 2w c_α F_αᵀ ρ_f (into the local gradient, scattered by the caller) and the
/// Gauss–Newton blocks 2w c_α c_β F_αᵀ F_β, written straight into the matrix: only blocks
/// (i, j) with node i ≥ j are stored, so no dense local Hessian is formed. A node listed twice
/// in a stencil contributes both orders on its diagonal block, of which `add_block` takes the
/// lower triangles.
fn gauss_newton<const M: usize>(
    input: &Input<'_, '_>,
    st: &Stencil<'_>,
    s: &mut Scratch,
    out: &mut Output<'_>,
    hessian: bool,
) {
    let (idx, coef, w) = (st.idx, st.coef, st.w);
    let m = input.system.manifold.dim();
    let q = s.rho_f.len();
    for al in 0..idx.len() {
        let fa = &s.frames[al * q * m..(al + 1) * q * m];
        for a in 0..m {
            s.local.g[al * m + a] +=
                2.0 * w * coef[al] * (0..q).map(|i| fa[i * m + a] * s.rho_f[i]).sum::<f64>();
        }
        if !hessian {
            continue;
        }
        for be in 0..idx.len() {
            if idx[be] > idx[al] {
                continue;
            }
            let fb = &s.frames[be * q * m..(be + 1) * q * m];
            let cc = 2.0 * w * coef[al] * coef[be];
            for a in 0..m {
                for b in 0..m {
                    let v: f64 = (0..q).map(|i| fa[i * m + a] * fb[i * m + b]).sum();
                    s.blk[a * m + b] = cc * v;
                }
            }
            input
                .system
                .pattern
                .add_block_of::<M>(out.values, idx[al], idx[be], &s.blk);
        }
    }
}

/// The projector's derivative at the centre k: w ⟨r, dP[b_a] r⟩ in the gradient; with
/// `hessian` the cross terms 2w c_α X_α in blocks (k, α) and (α, k),
/// X_α[a][b] = (dP_a r) · B_α[:, b], and w ⟨r, d²P[b_a, b_b] r⟩ in block (k, k).
fn projector<const M: usize>(
    input: &Input<'_, '_>,
    st: &Stencil<'_>,
    center: usize,
    s: &mut Scratch,
    out: &mut Output<'_>,
    hessian: bool,
) {
    let (idx, coef, w) = (st.idx, st.coef, st.w);
    let (p, m) = input.system.dims();
    let pattern = &input.system.pattern;
    let lk = s.local.slot(center);
    s.center_geo.dp_times(&s.r, p, m, &mut s.tv);
    for a in 0..m {
        s.local.g[lk * m + a] += w * (0..p).map(|i| s.tv[a * p + i] * s.r[i]).sum::<f64>();
    }
    if !hessian {
        return;
    }
    for (al, &j) in idx.iter().enumerate() {
        let bj = input.geo.basis(j, p, m);
        let cc = 2.0 * w * coef[al];
        for a in 0..m {
            for b in 0..m {
                let x: f64 = (0..p).map(|i| s.tv[a * p + i] * bj[i * m + b]).sum();
                s.cross[a * m + b] = cc * x;
            }
        }
        for a in 0..m {
            for b in 0..m {
                s.blk[a * m + b] = match center.cmp(&j) {
                    std::cmp::Ordering::Greater => s.cross[a * m + b],
                    std::cmp::Ordering::Less => s.cross[b * m + a],
                    std::cmp::Ordering::Equal => s.cross[a * m + b] + s.cross[b * m + a],
                };
            }
        }
        pattern.add_block_of::<M>(out.values, center.max(j), center.min(j), &s.blk);
    }
    // w ⟨r, d²P[b_a, b_b] r⟩ (symmetric in a, b)
    for a in 0..m {
        for b in 0..m {
            let d2 = s.center_geo.d2p(a, b, p, m);
            let mut v = 0.0;
            for i in 0..p {
                let row: f64 = (0..p).map(|k| d2[i * p + k] * s.r[k]).sum();
                v += s.r[i] * row;
            }
            s.blk[a * m + b] = w * v;
        }
    }
    pattern.add_block_of::<M>(out.values, center, center, &s.blk);
}

/// The retraction's curvature: 2w c_α W_α(ρ) in block (α, α), W_α(ρ)[a][b] = ρ · Π_α(b_a, b_b)
/// (symmetric, Π is).
fn retraction<const M: usize>(
    input: &Input<'_, '_>,
    st: &Stencil<'_>,
    s: &mut Scratch,
    out: &mut Output<'_>,
) {
    let (idx, coef, w) = (st.idx, st.coef, st.w);
    let (p, m) = input.system.dims();
    for (al, &j) in idx.iter().enumerate() {
        let sff = input.geo.sff(j, p, m);
        for a in 0..m {
            for b in 0..m {
                let v: f64 = (0..p).map(|i| s.rho[i] * sff[(a * m + b) * p + i]).sum();
                s.blk[a * m + b] = 2.0 * w * coef[al] * v;
            }
        }
        input
            .system
            .pattern
            .add_block_of::<M>(out.values, j, j, &s.blk);
    }
}
