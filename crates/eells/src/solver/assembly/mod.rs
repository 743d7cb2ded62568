//! Assembly of the gradient and the Newton matrix of the objective (4) at an iterate.
//!
//! Terms and data are split into contiguous ranges assembled on rayon's threads, each into its
//! own value and gradient arrays, which are then added in order (deterministic): the system's
//! pattern is fixed, so every thread scatters straight into the CSC value layout. Per term the
//! work is in one of five kernels: [`flat`] (terms on R^p and log-map terms on N with a parallel
//! frame, blocks 2w c_α c_β I), [`intrinsic`] (log-map terms on curved N), [`sphere`] (the paper's embedded stencils on unit spheres in closed form), [`embedded`]
//! (embedded stencils on any N, through the projector's derivatives) and [`data`].

mod data;
mod embedded;
mod flat;
mod intrinsic;
mod local;
mod regulariser;

pub(crate) use regulariser::Shifts;
mod sphere;

use rayon::prelude::*;

use super::geometry::Geometry;
use super::system::System;
use super::tuning::PARALLEL_ASSEMBLY_TERMS;
use super::StepModel;
use crate::energy::{node_charts, Charts};
use crate::manifold::KnownGeometry;

/// Which part of the local systems is computed for a set of terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Part {
    /// Nothing.
    Skip,
    /// The gradient only.
    Gradient,
    /// The gradient and the Newton blocks.
    Full,
}

/// What to assemble: the parts for the energy terms and for the data terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Parts {
    /// Energy terms.
    pub energy: Part,
    /// Data terms.
    pub data: Part,
}

/// Inputs shared by every kernel of one assembly.
pub(crate) struct Input<'s, 'a> {
    pub system: &'s System<'a>,
    pub psi: &'s [f64],
    pub geo: &'s Geometry,
    pub model: StepModel,
    /// Chart coordinates of the nodes for log-map terms, where N has a chart.
    pub charts: Option<&'s Charts>,
}

/// One term's stencil: its nodes, coefficients and weight.
pub(crate) struct Stencil<'t> {
    pub idx: &'t [usize],
    pub coef: &'t [f64],
    pub w: f64,
}

impl<'t> Stencil<'t> {
    /// Term t of `terms`.
    pub fn of(terms: &'t crate::energy::Terms, t: usize) -> Self {
        let (idx, coef) = terms.stencil(t);
        Stencil {
            idx,
            coef,
            w: terms.weight(t),
        }
    }
}

/// Where a kernel adds its contributions: the pattern's values and the tangent gradient.
pub(crate) struct Output<'v> {
    pub values: &'v mut [f64],
    pub grad: &'v mut [f64],
}

impl System<'_> {
    /// Add the gradient and (for [`Part::Full`] parts) the Newton blocks at `psi` to `values`
    /// and `grad` (see the solver's module docs for the model). `values` is touched only by
    /// parts that are [`Part::Full`].
    pub(crate) fn assemble(
        &self,
        psi: &[f64],
        geo: &Geometry,
        model: StepModel,
        out: Output<'_>,
        parts: Parts,
    ) {
        let count = |part: Part, n: usize| if part == Part::Skip { 0 } else { n };
        let (nt, nd) = (
            count(parts.energy, self.terms.len()),
            count(parts.data, self.data.len()),
        );
        let hessian = (parts.energy == Part::Full, parts.data == Part::Full);
        // chart coordinates of the nodes for log-map terms (one atan2 per node on S¹)
        let charts = if nt > 0 && self.constant_energy && !self.manifold.is_affine() {
            node_charts(self.manifold, psi)
        } else {
            None
        };
        let input = Input {
            system: self,
            psi,
            geo,
            model,
            charts: charts.as_ref(),
        };
        let threads = rayon::current_num_threads().max(1);
        if threads == 1 || nt < PARALLEL_ASSEMBLY_TERMS {
            assemble_range(&input, 0..nt, 0..nd, out, hessian);
            return;
        }
        let chunk = |k: usize, n: usize| k * n / threads..(k + 1) * n / threads;
        let values_len = if hessian.0 || hessian.1 {
            out.values.len()
        } else {
            0
        };
        let chunks: Vec<(Vec<f64>, Vec<f64>)> = (1..threads)
            .into_par_iter()
            .map(|k| {
                let mut v = vec![0.0; values_len];
                let mut g = vec![0.0; out.grad.len()];
                let part = Output {
                    values: &mut v,
                    grad: &mut g,
                };
                assemble_range(&input, chunk(k, nt), chunk(k, nd), part, hessian);
                (v, g)
            })
            .collect();
        // (the collect keeps the reduction order deterministic)
        let Output { values, grad } = out;
        let first = Output {
            values: &mut *values,
            grad: &mut *grad,
        };
        assemble_range(&input, chunk(0, nt), chunk(0, nd), first, hessian);
        for (v, g) in chunks {
            values.iter_mut().zip(&v).for_each(|(a, b)| *a += b);
            grad.iter_mut().zip(&g).for_each(|(a, b)| *a += b);
        }
    }
}

/// The energy's Newton blocks, kept where they do not depend on the iterate.
#[derive(Debug, Default)]
pub(crate) struct EnergyBlocks {
    /// The pattern's values of the energy terms alone, assembled on the first system.
    kept: Option<Vec<f64>>,
}

impl EnergyBlocks {
    /// Whether the blocks are kept already.
    #[cfg(test)]
    pub fn is_kept(&self) -> bool {
        self.kept.is_some()
    }

    /// The gradient and the Newton matrix of `system` at `psi` (`values` and `grad` zero on
    /// entry). Where the energy's blocks are constant (log-map terms on N with a parallel frame,
    /// affine N: blocks 2w c_α c_β I) they are assembled on the first call and copied on every
    /// later one; only their gradient and the data terms are assembled again, and the matrices
    /// of successive steps differ only by the data blocks. The energy's gradient is still
    /// assembled term by term, not as the kept matrix times the values: a residual
    /// r = Σ_j c_j Ψ_j cancels before it is scaled, a product after it (which on a 401-node line
    /// left round-off that kept the iteration from the tolerance 1e-10).
    pub fn assemble_system(
        &mut self,
        system: &System<'_>,
        psi: &[f64],
        geo: &Geometry,
        model: StepModel,
        values: &mut [f64],
        grad: &mut [f64],
    ) {
        let parts = |energy, data| Parts { energy, data };
        if !system.constant_energy {
            let out = Output { values, grad };
            system.assemble(psi, geo, model, out, parts(Part::Full, Part::Full));
            return;
        }
        match &self.kept {
            Some(energy) => {
                values.copy_from_slice(energy);
                let out = Output { values, grad };
                system.assemble(psi, geo, model, out, parts(Part::Gradient, Part::Full));
            }
            None => {
                let out = Output {
                    values: &mut *values,
                    grad: &mut *grad,
                };
                system.assemble(psi, geo, model, out, parts(Part::Full, Part::Skip));
                self.kept = Some(values.to_vec());
                let out = Output { values, grad };
                system.assemble(psi, geo, model, out, parts(Part::Skip, Part::Full));
            }
        }
    }
}

/// The terms `terms` and data `data` of one thread's share into `out`; `hessian` says whether
/// blocks are wanted for (energy, data). Compiled separately for S¹ ⊂ R² and S² ⊂ R³ so that
/// the small loops over ambient and tangent coordinates have constant bounds (`P = M = 0`: the
/// dimensions at run time).
fn assemble_range(
    input: &Input<'_, '_>,
    terms: std::ops::Range<usize>,
    data_range: std::ops::Range<usize>,
    out: Output<'_>,
    hessian: (bool, bool),
) {
    let man = input.system.manifold;
    let f = match (man.ambient_dim(), man.dim()) {
        (2, 1) => assemble_range_in::<2, 1>,
        (3, 2) if man.known_geometry() == KnownGeometry::UnitSphere => assemble_range_in::<3, 2>,
        _ => assemble_range_in::<0, 0>,
    };
    f(input, terms, data_range, out, hessian);
}

/// [`assemble_range`] with p = `P`, m = `M` known at compile time (0: at run time).
fn assemble_range_in<const P: usize, const M: usize>(
    input: &Input<'_, '_>,
    terms: std::ops::Range<usize>,
    data_range: std::ops::Range<usize>,
    mut out: Output<'_>,
    (hessian_terms, hessian_data): (bool, bool),
) {
    let system = input.system;
    let man = system.manifold;
    let (p, m) = if P > 0 { (P, M) } else { system.dims() };
    let newton = input.model == StepModel::Newton && !man.is_affine();
    // the Newton model's embedded terms on S¹ and S² in closed form
    let sphere = P == M + 1 && M > 0 && newton && man.known_geometry() == KnownGeometry::UnitSphere;
    let mut flat = flat::Scratch::new(p, m);
    let mut embedded = embedded::Scratch::new(p, m);
    let mut intrinsic = intrinsic::Scratch::new(p, m, hessian_terms);
    let chart_log_map = man.parallel_frame().is_some();
    for t in terms {
        let log_map = system.terms.log_map(t, man);
        if man.is_affine() || (log_map && chart_log_map) {
            flat::term::<M>(input, t, &mut flat, &mut out, hessian_terms);
        } else if log_map {
            intrinsic::term(input, t, &mut intrinsic, &mut out);
        } else if sphere && sphere::applies(system.terms, t) {
            sphere::term::<P, M>(input, t, &mut out, hessian_terms);
        } else {
            embedded::term::<M>(input, t, &mut embedded, &mut out, hessian_terms);
        }
    }
    let mut data = data::Scratch::new(p, m, hessian_data);
    for i in data_range {
        data::term(input, i, &mut data, &mut out);
    }
}
