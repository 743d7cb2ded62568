//! The ambient path: conjugate gradients preconditioned with the ambient operator of the free
//! solution's scalar matrix A₀, M⁻¹ = Bᵀ (I_p ⊗ A₀⁻¹) B (B the tangent bases): the residual is
//! lifted to R^p at every node, each of its p components solved with the scalar factor, and the
//! result projected back.
//!
//! The Newton matrix in tangent coordinates is H = Bᵀ (A₀ ⊗ I_p) B + K: for the energy terms the
//! blocks are 2w c_α c_β B_αᵀ P B_β (P the tangent projector of the term's centre, B_α ≈ P B_α
//! for the stencil's nodes), for the data 2C s_α s_β B_αᵀ B_β, and K holds the curvature
//! (Weingarten) terms, of lower differential order. Since (Bᵀ A₀⁻¹ B)(Bᵀ A₀ B) =
//! I − Bᵀ A₀⁻¹ (I − BBᵀ) A₀ B and (I − BBᵀ) A₀ B only sees the commutator of the fourth-order A₀
//! with the tangent bundle (third order), the preconditioned operator is the identity plus an
//! operator of order −1: a compact perturbation whose eigenvalues cluster, so the iteration
//! count does not grow with the grid (11–14 iterations per system from 150² to 1000² nodes on
//! the square → S²). M is independent of the tangent bases (no smooth frame is needed, and none
//! exists on S²), symmetric positive definite, and costs one solve with p right-hand sides per
//! iteration, which reads the single-precision scalar factor once.

use super::Outcome;
use crate::error::Result;
use crate::manifold::Euclidean;
use crate::solver::assembly::{EnergyBlocks, Shifts};
use crate::solver::geometry::Geometry;
use crate::solver::linalg::{pcg_with, sym_matvec, Cholesky, NodeOrder, Seconds, SingleFactor};
use crate::solver::system::System;
use crate::solver::tuning::{AMBIENT_FORCING, MULTIGRID_MAX_CG};
use crate::solver::{memory, StepModel, Timings};

/// The real line, the manifold of the scalar system.
static SCALAR: Euclidean = Euclidean::new(1);

/// Seconds of the scalar factor's setup and factorisation, until a report has counted them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PendingSeconds {
    /// Pattern, analysis and assembly.
    pub setup: f64,
    /// Numeric factorisation.
    pub factorisation: f64,
}

/// The scalar factor A₀ in single precision, with its seconds still to be reported.
pub(crate) struct AmbientFactor {
    single: SingleFactor,
    pending: Option<PendingSeconds>,
}

/// The ambient path's state.
pub(crate) struct Ambient {
    /// Node elimination order of the scalar factorisation.
    order: NodeOrder,
    factor: Option<AmbientFactor>,
}

impl Ambient {
    /// No factor yet; the scalar matrix is factored in node order `order`.
    pub fn new(order: NodeOrder) -> Self {
        Ambient {
            order,
            factor: None,
        }
    }

    /// Values of the scalar factor (0 before it exists).
    pub fn factor_len(&self) -> usize {
        self.factor.as_ref().map_or(0, |f| f.single.factor_len())
    }

    /// Whether the scalar factor is banded.
    pub fn is_banded(&self) -> bool {
        self.factor.as_ref().is_some_and(|f| f.single.is_banded())
    }

    /// The seconds of the factor not yet reported, once.
    pub fn take_pending(&mut self) -> Option<PendingSeconds> {
        self.factor.as_mut().and_then(|f| f.pending.take())
    }

    /// Take `chol`, a valid factorisation of the scalar matrix (the free solution's), whose
    /// factorisation took `seconds`.
    pub fn adopt_factor(&mut self, chol: Cholesky, seconds: f64) {
        self.factor = Some(AmbientFactor {
            single: chol.into_single(),
            pending: Some(PendingSeconds {
                setup: 0.0,
                factorisation: seconds,
            }),
        });
    }

    /// Factor A₀ for `system` unless held already. `Ok(false)` where A₀ is not positive
    /// definite: the caller then solves the m-block systems directly.
    pub fn ensure_factor(&mut self, system: &System<'_>, ridge: f64) -> Result<bool> {
        if self.factor.is_some() {
            return Ok(true);
        }
        let Some((chol, pending)) = scalar_factor(system, &self.order, ridge)? else {
            return Ok(false);
        };
        self.factor = Some(AmbientFactor {
            single: chol.into_single(),
            pending: Some(pending),
        });
        Ok(true)
    }

    /// The node order, for a fallback to the direct path.
    pub fn into_order(self) -> NodeOrder {
        self.order
    }

    /// Solve by CG to relative residual `forcing` (at least [`AMBIENT_FORCING`]).
    pub fn solve(
        &self,
        system: &System<'_>,
        geo: &Geometry,
        values: &[f64],
        rhs: &mut [f64],
        forcing: f64,
        timings: &mut Timings,
    ) -> Outcome {
        let Some(factor) = &self.factor else {
            return Outcome {
                solved: false,
                seconds: Seconds::default(),
            };
        };
        let (p, m) = system.dims();
        let n = system.nodes();
        let clock = std::time::Instant::now();
        let mut lifted = vec![0.0f32; n * p];
        let out = pcg_with(
            |x, y| sym_matvec(&system.pattern, values, x, y),
            |z| {
                for j in 0..n {
                    let b = geo.basis(j, p, m);
                    for c in 0..p {
                        lifted[c * n + j] =
                            (0..m).map(|a| b[c * m + a] * z[j * m + a]).sum::<f64>() as f32;
                    }
                }
                factor.single.solve_columns(&mut lifted, p);
                for j in 0..n {
                    let b = geo.basis(j, p, m);
                    for a in 0..m {
                        z[j * m + a] = (0..p)
                            .map(|c| b[c * m + a] * f64::from(lifted[c * n + j]))
                            .sum();
                    }
                }
            },
            rhs,
            forcing.max(AMBIENT_FORCING),
            MULTIGRID_MAX_CG,
        );
        timings.cg_iterations += out.iterations;
        timings.cg_per_step.push(out.iterations);
        timings.inexact_steps += 1;
        let finite = rhs.iter().all(|v| v.is_finite());
        Outcome {
            solved: finite && out.usable(MULTIGRID_MAX_CG),
            seconds: Seconds {
                factor: 0.0,
                solve: clock.elapsed().as_secs_f64(),
            },
        }
    }
}

/// The factor of the scalar matrix A₀ and the seconds of its setup and factorisation: the free
/// solution's first system (N = R, the same terms, data cells and weights, C, and the regulariser
/// `ridge`) in node order `order`. `None` if it is not positive definite.
fn scalar_factor(
    system: &System<'_>,
    order: &NodeOrder,
    ridge: f64,
) -> Result<Option<(Cholesky, PendingSeconds)>> {
    let clock = std::time::Instant::now();
    let data = system.data.with_targets(vec![0.0; system.data.len()]);
    // (the Newton pattern's node blocks: the same terms, data cells and edges)
    let pattern = system.pattern.with_block_size(1)?;
    let mut chol = Cholesky::analyse(&pattern, memory::available(), order)?;
    let scalar = System::with_pattern(&SCALAR, system.terms, system.edges, &data, pattern);
    let nodes = system.nodes();
    let psi = vec![0.0; nodes];
    let geo = Geometry::compute(&SCALAR, &psi, nodes, false);
    let mut values = vec![0.0; scalar.pattern.nnz()];
    let mut grad = vec![0.0; nodes];
    EnergyBlocks::default().assemble_system(
        &scalar,
        &psi,
        &geo,
        StepModel::Newton,
        &mut values,
        &mut grad,
    );
    scalar.regularise(
        &geo,
        &mut values,
        Shifts {
            ridge,
            damping: 0.0,
        },
    );
    let ok = chol.factor(&scalar.pattern, &values);
    let factorisation = chol.last_seconds.factor;
    let setup = clock.elapsed().as_secs_f64() - factorisation;
    Ok(ok.then_some((
        chol,
        PendingSeconds {
            setup,
            factorisation,
        },
    )))
}
