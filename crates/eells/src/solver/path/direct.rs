//! The direct path: sparse Cholesky, with the held factorisation reused as the preconditioner
//! of later systems where that is cheaper than factoring ([`crate::solver::FactorReuse`]).

use super::{Outcome, Request};
use crate::error::Result;
use crate::solver::linalg::{pcg, Cholesky, NodeOrder, Seconds};
use crate::solver::memory;
use crate::solver::system::System;
use crate::solver::tuning::{REUSE_AUTO_CG, REUSE_MAX_CG, REUSE_MIN_UNKNOWNS};
use crate::solver::Timings;

/// The direct path's state across the systems of one grid.
pub(crate) struct Direct {
    /// The symbolic analysis and the last factorisation (analysed on first use).
    chol: Option<Cholesky>,
    /// Node order of the analysis.
    order: NodeOrder,
    /// Whether the held factorisation is that of a first, undamped system.
    first_system_factored: bool,
    /// Whether the next first system is the held one (flat N, new data: see [`Direct::set_data`]).
    first_system_reusable: bool,
    /// Seconds of a factorisation taken over from another solver, for the next report.
    inherited: Option<f64>,
    /// Seconds of the numeric factorisation held.
    factor_seconds: f64,
}

impl Direct {
    /// Nothing analysed yet; factorisations in node order `order`.
    pub fn new(order: NodeOrder) -> Self {
        Direct {
            chol: None,
            order,
            first_system_factored: false,
            first_system_reusable: false,
            inherited: None,
            factor_seconds: 0.0,
        }
    }

    /// Analyse `system`'s pattern now (as [`Direct::solve`] would on first use).
    pub fn analyse(&mut self, system: &System<'_>) -> Result<()> {
        self.chol = Some(Cholesky::analyse(
            &system.pattern,
            memory::available(),
            &self.order,
        )?);
        Ok(())
    }

    /// Values of the factor (0 before the analysis).
    pub fn factor_len(&self) -> usize {
        self.chol.as_ref().map_or(0, Cholesky::factor_len)
    }

    /// Whether the factorisation is banded.
    pub fn is_banded(&self) -> bool {
        self.chol.as_ref().is_some_and(Cholesky::is_banded)
    }

    /// The held factorisation, if one succeeded, with its seconds.
    pub fn into_factor(self) -> Option<(Cholesky, f64)> {
        let seconds = self.factor_seconds;
        self.chol.filter(Cholesky::is_valid).map(|c| (c, seconds))
    }

    /// The state carried over to a solver of the same pattern on another N: the analysis and
    /// the factorisation, which the next solve takes as preconditioner (its seconds are counted
    /// in that solver's report).
    pub fn adopted(self) -> Direct {
        let inherited = self
            .chol
            .as_ref()
            .is_some_and(Cholesky::is_valid)
            .then_some(self.factor_seconds);
        Direct {
            inherited,
            first_system_factored: false,
            first_system_reusable: false,
            ..self
        }
    }

    /// The seconds of an adopted factorisation, once.
    pub fn take_inherited(&mut self) -> Option<f64> {
        self.inherited.take()
    }

    /// New data with the same cells: on affine N, where the Newton matrix depends neither on
    /// the iterate nor on the data's values (only on the terms, cells, weights, C and the
    /// regulariser), the next first system is the one factored if that was a first system too,
    /// and is solved without factoring again (the free solution's p components: one
    /// factorisation instead of p).
    pub fn set_data(&mut self, same_matrix: bool) {
        self.first_system_reusable = same_matrix && self.first_system_factored;
    }

    /// Solve with the held factorisation in place; false if none is held.
    pub fn solve_held(&mut self, rhs: &mut [f64]) -> bool {
        match &mut self.chol {
            Some(chol) if chol.is_valid() => {
                chol.solve(rhs);
                true
            }
            _ => false,
        }
    }

    /// Solve the system in place (see [`super::SystemPath::solve`]).
    pub fn solve(
        &mut self,
        system: &System<'_>,
        values: &[f64],
        rhs: &mut [f64],
        request: Request,
        timings: &mut Timings,
    ) -> Result<Outcome> {
        if !request.keep_first {
            self.first_system_reusable = false;
        }
        let chol = match &mut self.chol {
            Some(chol) => chol,
            slot => slot.insert(Cholesky::analyse(
                &system.pattern,
                memory::available(),
                &self.order,
            )?),
        };
        chol.last_seconds = Seconds::default();
        if std::mem::take(&mut self.first_system_reusable) && chol.is_valid() {
            chol.solve(rhs);
            return Ok(Outcome {
                solved: rhs.iter().all(|v| v.is_finite()),
                seconds: chol.last_seconds,
            });
        }
        // Auto: from REUSE_MIN_UNKNOWNS unknowns, and at every size where the energy's blocks
        // are constant; decided by size, not by measured times, so that results do not depend
        // on the machine's load
        let cap = if request.reuse_always {
            REUSE_MAX_CG
        } else if rhs.len() >= REUSE_MIN_UNKNOWNS || system.constant_energy {
            REUSE_AUTO_CG
        } else {
            0
        };
        if let Some(eta) = request.reuse.filter(|_| chol.is_valid() && cap > 0) {
            let b = rhs.to_vec();
            let out = pcg(&system.pattern, values, chol, rhs, eta, cap);
            timings.cg_iterations += out.iterations;
            if out.converged && rhs.iter().all(|v| v.is_finite()) {
                timings.inexact_steps += 1;
                return Ok(Outcome {
                    solved: true,
                    seconds: chol.last_seconds,
                });
            }
            rhs.copy_from_slice(&b);
        }
        timings.factorisations += 1;
        let solve_before = chol.last_seconds.solve;
        let ok = chol.factor_solve(&system.pattern, values, rhs);
        chol.last_seconds.solve += solve_before;
        self.factor_seconds = chol.last_seconds.factor;
        self.first_system_factored = request.first_undamped;
        Ok(Outcome {
            solved: ok,
            seconds: chol.last_seconds,
        })
    }
}
