//! When the Newton iteration stops.
//!
//! It has converged when the largest change of a grid value in a full, undamped step is below
//! the tolerance, or when, after two full Newton steps whose changes fell by at least 100×, the
//! quadratic model predicts the next change (K·change², K measured from the two steps) below a
//! tenth of it: the step just taken already reached the accuracy asked for. A small change from
//! a step that the line search or the damping cut says nothing about convergence: after
//! [`STALL_STEPS`] of them in a row the iteration stops as stalled. A failed or stalled
//! iteration still counts as converged where the gradient is at round-off level, or where the
//! run of cut steps that ended it no longer changed the objective (an exact interpolant whose
//! objective is 1e-29; a kink of a piecewise smooth N).

use crate::solver::tuning::{
    PREDICTED_STOP_MARGIN, QUADRATIC_CONTRACTION, ROUND_OFF_CONTRACTION, ROUND_OFF_DECREASE,
    ROUND_OFF_GRADIENT, STALL_STEPS,
};
use crate::solver::StopReason;

/// One accepted step, as the stop rule sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepRecord {
    /// Step length of the line search.
    pub t: f64,
    /// Largest change of a grid value.
    pub change: f64,
    /// Whether the exact Newton model made the step (not Gauss–Newton).
    pub newton: bool,
    /// Whether the step's own system was damped.
    pub damped: bool,
    /// Whether the next system will be damped.
    pub next_damped: bool,
    /// Whether the step was solved to the loosened confirmation forcing.
    pub loosened: bool,
    /// The objective before the step.
    pub previous_objective: f64,
}

/// The stop rule's state across the steps of one iteration.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StopRule {
    /// tolerance × scale: the largest change that counts as converged.
    threshold: f64,
    small_cut_steps: usize,
    /// The objective before the first step of the current run of small cut steps.
    streak_start: f64,
    last_full: bool,
    last_change: f64,
    last_loosened: bool,
    predicted: Option<f64>,
    /// The objective is quadratic (affine N): a full Newton step lands on the minimiser.
    quadratic: bool,
}

impl StopRule {
    /// A rule for changes below `threshold` (tolerance × the data's scale).
    pub fn new(threshold: f64) -> Self {
        StopRule {
            threshold,
            small_cut_steps: 0,
            streak_start: f64::INFINITY,
            last_full: false,
            last_change: f64::INFINITY,
            last_loosened: false,
            predicted: None,
            quadratic: false,
        }
    }

    /// The same rule for a quadratic objective (affine N): there a full Newton step no smaller
    /// than the full step before ([`ROUND_OFF_CONTRACTION`]) made no progress — the iterative
    /// refinement of the linear solve is at its round-off floor, κ·ε, which on fine biharmonic
    /// grids exceeds any tolerance — and the iteration has converged.
    pub fn for_quadratic(self, quadratic: bool) -> Self {
        StopRule { quadratic, ..self }
    }

    /// The change threshold.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// Whether the last step was a full, undamped Newton step (the next system may then be
    /// solved with the held factorisation as preconditioner).
    pub fn last_full(&self) -> bool {
        self.last_full
    }

    /// The next step's change as predicted from observed quadratic convergence.
    pub fn predicted(&self) -> Option<f64> {
        self.predicted
    }

    /// Whether the iteration ends with a run of small cut steps.
    fn in_streak(&self) -> bool {
        self.small_cut_steps > 0
    }

    /// Record an accepted step; `Some` if the iteration stops after it.
    pub fn after_step(&mut self, s: StepRecord) -> Option<StopReason> {
        if s.change < self.threshold {
            if s.t >= 1.0 && !s.damped {
                return Some(StopReason::Tolerance);
            }
            if self.small_cut_steps == 0 {
                self.streak_start = s.previous_objective;
            }
            self.small_cut_steps += 1;
            if self.small_cut_steps >= STALL_STEPS {
                return Some(StopReason::Stalled);
            }
        } else {
            self.small_cut_steps = 0;
        }
        // Quadratic convergence observed over two full Newton steps: the next change is about
        // K·change² with K = change / last_change². A step solved to the loosened forcing, and
        // the step after it, do not count (their changes need not be quadratic in the last).
        let full = s.t >= 1.0 && s.newton && !s.next_damped;
        if self.quadratic
            && full
            && self.last_full
            && !s.loosened
            && s.change >= ROUND_OFF_CONTRACTION * self.last_change
        {
            return Some(StopReason::Tolerance);
        }
        self.predicted = None;
        let quadratic = !(s.loosened || self.last_loosened);
        self.last_loosened = s.loosened;
        if full
            && self.last_full
            && quadratic
            && s.change <= QUADRATIC_CONTRACTION * self.last_change
        {
            let ratio = s.change / self.last_change;
            let predicted = s.change * ratio * ratio;
            if predicted < PREDICTED_STOP_MARGIN * self.threshold {
                return Some(StopReason::Tolerance);
            }
            self.predicted = Some(predicted);
        }
        self.last_full = full;
        self.last_change = s.change;
        None
    }

    /// The final stop: a failed or stalled iteration is converged where the gradient norm is at
    /// round-off level relative to the `objective`, or where its final run of cut steps lowered
    /// the objective (from `start` at the first step to `end`) by at most round-off.
    pub fn finalise(
        &self,
        stop: StopReason,
        gradient_norm: f64,
        objective: f64,
        start: f64,
        end: f64,
    ) -> StopReason {
        let objective = objective.max(1e-300);
        let round_off_gradient = gradient_norm <= ROUND_OFF_GRADIENT * objective;
        let flat_streak = self.in_streak()
            && self.streak_start - end <= ROUND_OFF_DECREASE * start.max(objective);
        match stop {
            StopReason::LineSearchFailed | StopReason::Stalled
                if round_off_gradient || flat_streak =>
            {
                StopReason::Tolerance
            }
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(t: f64, change: f64) -> StepRecord {
        StepRecord {
            t,
            change,
            newton: true,
            damped: false,
            next_damped: false,
            loosened: false,
            previous_objective: 1.0,
        }
    }

    #[test]
    fn a_full_step_below_the_tolerance_converges() {
        let mut rule = StopRule::new(1e-10);
        assert_eq!(rule.after_step(step(1.0, 1e-3)), None);
        assert_eq!(
            rule.after_step(step(1.0, 1e-11)),
            Some(StopReason::Tolerance)
        );
        // a damped step of the same size does not
        let mut rule = StopRule::new(1e-10);
        let damped = StepRecord {
            damped: true,
            ..step(1.0, 1e-11)
        };
        assert_eq!(rule.after_step(damped), None);
    }

    /// On a quadratic objective, a second full step that hardly contracts is the round-off
    /// floor: converged; on a curved N the same steps go on.
    #[test]
    fn a_quadratic_objective_stops_at_the_round_off_floor() {
        // contractions 0.05 (too weak for the quadratic prediction), 0.8 (slow, still
        // progress), then none
        let mut rule = StopRule::new(1e-10).for_quadratic(true);
        assert_eq!(rule.after_step(step(1.0, 1.0)), None);
        assert_eq!(rule.after_step(step(1.0, 0.05)), None);
        assert_eq!(rule.after_step(step(1.0, 0.04)), None);
        assert_eq!(
            rule.after_step(step(1.0, 0.045)),
            Some(StopReason::Tolerance)
        );
        let mut rule = StopRule::new(1e-10);
        for change in [1.0, 0.05, 0.04, 0.045, 0.05] {
            assert_eq!(rule.after_step(step(1.0, change)), None);
        }
    }

    /// Changes 1e-1, 1e-4 (contraction 1e-3, K = 10): the prediction 1e-7 is kept; then
    /// 1e-8 predicts 1e-16 < 0.1 · 1e-10: stop without measuring the next step.
    #[test]
    fn observed_quadratic_convergence_stops_early() {
        let mut rule = StopRule::new(1e-10);
        assert_eq!(rule.after_step(step(1.0, 1e-1)), None);
        assert_eq!(rule.after_step(step(1.0, 1e-4)), None);
        let predicted = rule.predicted().unwrap();
        assert!((predicted - 1e-10).abs() < 1e-22, "{predicted}");
        assert_eq!(
            rule.after_step(step(1.0, 1e-8)),
            Some(StopReason::Tolerance)
        );
        // linear convergence (a factor 10 per step) never predicts
        let mut rule = StopRule::new(1e-10);
        for k in 1..9 {
            assert_eq!(rule.after_step(step(1.0, 10f64.powi(-k))), None);
            assert_eq!(rule.predicted(), None);
        }
        // a loosened step and the one after it do not feed the prediction
        let mut rule = StopRule::new(1e-10);
        rule.after_step(step(1.0, 1e-1));
        let loose = StepRecord {
            loosened: true,
            ..step(1.0, 1e-4)
        };
        assert_eq!(rule.after_step(loose), None);
        assert_eq!(rule.predicted(), None);
        assert_eq!(rule.after_step(step(1.0, 1e-8)), None);
        assert_eq!(rule.predicted(), None);
    }

    #[test]
    fn small_cut_steps_stall_after_five() {
        let mut rule = StopRule::new(1e-10);
        for k in 0..STALL_STEPS - 1 {
            assert_eq!(rule.after_step(step(0.5, 1e-12)), None, "step {k}");
        }
        assert_eq!(rule.after_step(step(0.5, 1e-12)), Some(StopReason::Stalled));
        // a large step in between restarts the count
        let mut rule = StopRule::new(1e-10);
        for _ in 0..STALL_STEPS - 1 {
            rule.after_step(step(0.5, 1e-12));
        }
        rule.after_step(step(0.5, 1.0));
        assert_eq!(rule.after_step(step(0.5, 1e-12)), None);
    }

    #[test]
    fn a_stall_at_round_off_counts_as_converged() {
        let mut rule = StopRule::new(1e-10);
        for _ in 0..STALL_STEPS {
            rule.after_step(StepRecord {
                previous_objective: 2.0,
                ..step(0.5, 1e-12)
            });
        }
        // the streak lowered the objective from 2 to 2 − 1e-13: round-off
        let stop = rule.finalise(StopReason::Stalled, 1.0, 2.0, 5.0, 2.0 - 1e-13);
        assert_eq!(stop, StopReason::Tolerance);
        // by 1e-3: a real stall
        let stop = rule.finalise(StopReason::Stalled, 1.0, 2.0, 5.0, 2.0 - 1e-3);
        assert_eq!(stop, StopReason::Stalled);
        // a line-search failure with a round-off gradient is converged
        let fresh = StopRule::new(1e-10);
        let stop = fresh.finalise(StopReason::LineSearchFailed, 1e-12, 2.0, 2.0, 2.0);
        assert_eq!(stop, StopReason::Tolerance);
        assert_eq!(
            fresh.finalise(StopReason::MaxIterations, 0.0, 2.0, 2.0, 2.0),
            StopReason::MaxIterations
        );
    }
}
