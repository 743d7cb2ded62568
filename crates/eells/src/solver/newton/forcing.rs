//! Forcing terms of inexact Newton steps: how accurately each system is solved.

use crate::solver::tuning::{CONFIRMATION_FORCING, FIRST_FORCING, MIN_FORCING};

/// Eisenstat & Walker (1996), choice 2 with γ = 0.9, α = 2: η = 0.9 (‖g_k‖ / ‖g_{k−1}‖)²,
/// capped at [`FIRST_FORCING`] so that the step stays close to the exact one and floored at
/// [`MIN_FORCING`]. η ~ ‖g_k‖ keeps the convergence quadratic.
pub(crate) fn forcing_term(gnorm: f64, last_gnorm: f64) -> f64 {
    let r = gnorm / last_gnorm;
    if r.is_finite() {
        (0.9 * r * r).clamp(MIN_FORCING, FIRST_FORCING)
    } else {
        FIRST_FORCING
    }
}

/// The forcing term of a step whose change quadratic convergence predicts (`predicted`, the
/// K·change² of the predicted stop) to be near the stop `threshold` (tolerance × scale): such a
/// system is mostly solved to find that its step is below the tolerance, after which the
/// iteration stops without taking it, so its accuracy does not reach the result.
/// η = max(η_EW, min([`CONFIRMATION_FORCING`], 0.1·threshold/predicted)) keeps the step's error
/// near a tenth of the tolerance if it is taken (Dembo & Steihaug: do not oversolve); far from
/// convergence 0.1·threshold/predicted is far below η_EW, which then applies unchanged.
pub(crate) fn confirmation_forcing(forcing: f64, predicted: Option<f64>, threshold: f64) -> f64 {
    match predicted {
        Some(c) if c > 0.0 => forcing.max((0.1 * threshold / c).min(CONFIRMATION_FORCING)),
        _ => forcing,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The confirmation forcing only loosens a system whose predicted change is near the stop
    /// threshold, never beyond [`CONFIRMATION_FORCING`], and never tightens the
    /// Eisenstat–Walker term.
    #[test]
    fn confirmation_forcing_loosens_only_near_the_threshold() {
        let ew = 1e-6;
        assert_eq!(confirmation_forcing(ew, None, 1e-10), ew);
        // far from convergence: 0.1 · 1e-10 / 1e-4 = 1e-7 < η_EW
        assert_eq!(confirmation_forcing(ew, Some(1e-4), 1e-10), ew);
        // predicted 1.4e-10 against 1e-10: 0.07, capped
        assert_eq!(
            confirmation_forcing(ew, Some(1.4e-10), 1e-10),
            CONFIRMATION_FORCING
        );
        // in between: a tenth of the threshold over the prediction
        let eta = confirmation_forcing(ew, Some(1e-7), 1e-10);
        assert!((eta - 1e-4).abs() < 1e-18, "{eta}");
        // a looser Eisenstat–Walker term stays
        assert_eq!(confirmation_forcing(1e-1, Some(1.4e-10), 1e-10), 1e-1);
        assert_eq!(confirmation_forcing(ew, Some(0.0), 1e-10), ew);
    }

    /// The Eisenstat–Walker term follows the squared gradient ratio between its bounds, and
    /// falls back to the cap where there is no previous gradient.
    #[test]
    fn forcing_term_is_quadratic_in_the_gradient_ratio_and_bounded() {
        assert_eq!(forcing_term(1.0, f64::INFINITY), MIN_FORCING);
        assert_eq!(forcing_term(1.0, 0.0), FIRST_FORCING);
        assert_eq!(forcing_term(1.0, 1.0), FIRST_FORCING);
        let eta = forcing_term(1e-3, 1.0);
        assert!((eta - 0.9e-6).abs() < 1e-20, "{eta}");
        assert_eq!(forcing_term(1e-12, 1.0), MIN_FORCING);
    }
}
