//! Backtracking line search on the true objective, along a retraction.
//!
//! Armijo with factor ½, as in step 6 of Algorithm 1: along the projection retraction
//! Ψ_j ← π(Ψ_j + t u_j), or, where the energy is quadratic in chart coordinates (log-map terms
//! on N with a parallel frame, affine N), along the exponential map Ψ_j ← exp_{Ψ_j}(t u_j): there
//! a Newton step lands where its model says, while along the projection an angle moves by atan of
//! the step. Both retractions agree to second order, so the Newton matrix is the same.

use crate::manifold::Manifold;
use crate::solver::tuning::{ARMIJO, LINE_SEARCH_HALVINGS, NEGLIGIBLE_SLOPE};

/// How a step moves the grid values along N (chosen by the fit plan).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Retraction {
    /// Ψ ← π(Ψ + u): the closest-point projection.
    Projection,
    /// Ψ ← exp_Ψ(u): the exponential map.
    Exponential,
}

impl Retraction {
    /// `trial` ← R_psi(t · step), node by node (p values per node).
    pub fn apply(
        self,
        manifold: &dyn Manifold,
        psi: &[f64],
        step: &[f64],
        t: f64,
        trial: &mut [f64],
    ) {
        let p = manifold.ambient_dim();
        let mut z = vec![0.0; p];
        for ((x, u), out) in psi.chunks(p).zip(step.chunks(p)).zip(trial.chunks_mut(p)) {
            for i in 0..p {
                z[i] = t * u[i];
            }
            match self {
                Retraction::Exponential => manifold.exp(x, &z, out),
                Retraction::Projection => {
                    for i in 0..p {
                        z[i] += x[i];
                    }
                    manifold.project(&z, out);
                }
            }
        }
    }
}

/// The first step length t = 1, ½, ¼, … whose objective `objective(t)` is finite and satisfies
/// Armijo's condition f ≤ f0 + 1e-4 t · slope (any finite value where the slope is round-off,
/// ≤ 1e-13 |f0|), with that objective; `None` after 50 halvings.
pub(crate) fn backtrack(
    f0: f64,
    slope: f64,
    mut objective: impl FnMut(f64) -> f64,
) -> Option<(f64, f64)> {
    let negligible = is_negligible(f0, slope);
    let mut t = 1.0;
    for _ in 0..LINE_SEARCH_HALVINGS {
        let f = objective(t);
        if f.is_finite() && (negligible || f <= f0 + ARMIJO * t * slope) {
            return Some((t, f));
        }
        t *= 0.5;
    }
    None
}

/// Whether the directional derivative `slope` at objective `f0` is at round-off level.
pub(crate) fn is_negligible(f0: f64, slope: f64) -> bool {
    -slope <= NEGLIGIBLE_SLOPE * f0.abs().max(1e-300)
}

/// Achieved over predicted decrease of a step of length t: along a Newton step the quadratic
/// model is f0 + t gᵀδ (1 − t/2), since δᵀHδ = −gᵀδ; 1 where the decrease is negligible.
pub(crate) fn decrease_ratio(f0: f64, f: f64, t: f64, slope: f64) -> f64 {
    let predicted = -t * slope * (1.0 - 0.5 * t);
    if is_negligible(f0, slope) || predicted <= 0.0 {
        1.0
    } else {
        (f0 - f) / predicted
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::Circle;

    /// On f(x) = (x − 1)² from x = 0 along the Newton step δ = 1 the full step is taken; along
    /// an overlong step δ = 8 the search halves until Armijo holds (t = 1/8 lands on the
    /// minimum); an objective that never decreases fails.
    #[test]
    fn armijo_backtracking_on_a_quadratic() {
        let f = |x: f64| (x - 1.0) * (x - 1.0);
        let slope = |d: f64| -2.0 * d;
        assert_eq!(backtrack(1.0, slope(1.0), f), Some((1.0, 0.0)));
        let (t, v) = backtrack(1.0, slope(8.0), |t| f(8.0 * t)).unwrap();
        assert_eq!(t, 0.125);
        assert_eq!(v, 0.0);
        assert_eq!(backtrack(1.0, slope(1.0), |_| 2.0), None);
        // a non-finite objective is never accepted, even with a negligible slope
        assert_eq!(
            backtrack(1.0, 0.0, |t| if t > 0.3 { f64::NAN } else { 1.0 }),
            Some((0.25, 1.0))
        );
    }

    #[test]
    fn the_newton_model_predicts_a_quadratic_exactly() {
        // f(x) = (x − 1)², f0 = 1, δ = 1: f(t) = (1 − t)², model 1 − 2t(1 − t/2) = (1 − t)²
        for t in [1.0, 0.5, 0.25] {
            let fx = (1.0 - t) * (1.0 - t);
            assert!((decrease_ratio(1.0, fx, t, -2.0) - 1.0).abs() < 1e-15);
        }
        assert_eq!(decrease_ratio(1.0, 1.0, 1.0, 0.0), 1.0);
    }

    /// On S¹ the exponential map moves the angle by the step, the projection by its arctangent.
    #[test]
    fn retractions_on_the_circle() {
        let circle = Circle::new();
        let (psi, step) = ([1.0, 0.0], [0.0, 1.0]);
        let mut out = [0.0; 2];
        Retraction::Exponential.apply(&circle, &psi, &step, 1.0, &mut out);
        assert!((out[1].atan2(out[0]) - 1.0).abs() < 1e-15);
        Retraction::Projection.apply(&circle, &psi, &step, 1.0, &mut out);
        assert!((out[1].atan2(out[0]) - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    }
}
