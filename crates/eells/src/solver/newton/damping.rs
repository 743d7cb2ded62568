//! Levenberg–Marquardt control of the step size: where the line search had to cut a step, or
//! the objective fell by much less than the quadratic model predicted, the model is not trusted
//! that far and the next system is damped by μ·(mean diagonal)·I; where a full step did what the
//! model said, the damping is relaxed. Far from the solution (keys nearly half a turn apart,
//! whose projected free solution jumps) damped steps get there in far fewer iterations than ever
//! shorter line-search steps. Damping acts on the step only.

use crate::solver::tuning::{DAMPING_OFF, DAMPING_START};

/// The damping μ of the next system (0: undamped).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Damping {
    mu: f64,
}

impl Damping {
    /// μ, relative to the mean diagonal.
    pub fn value(&self) -> f64 {
        self.mu
    }

    /// Whether the next system is undamped.
    pub fn is_off(&self) -> bool {
        self.mu == 0.0
    }

    /// After a step of length `t` (0: none taken) that achieved `ratio` of the model's
    /// predicted decrease: ×10 (from [`DAMPING_START`]) after a cut step (t < ¼) or a poor one
    /// (ratio < ¼), ÷10 after a full step that achieved more than ¾ (off below
    /// [`DAMPING_OFF`]), unchanged otherwise.
    pub fn update(&mut self, t: f64, ratio: f64) {
        if t > 0.0 && (t < 0.25 || ratio < 0.25) {
            self.mu = (self.mu * 10.0).max(DAMPING_START);
        } else if t >= 1.0 && ratio > 0.75 {
            self.mu = if self.mu > DAMPING_OFF {
                self.mu * 0.1
            } else {
                0.0
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_grows_on_cut_steps_and_fades_on_good_ones() {
        let mut d = Damping::default();
        assert!(d.is_off());
        d.update(1.0, 0.9);
        assert!(d.is_off(), "a good full step keeps it off");
        d.update(0.125, 0.9);
        assert_eq!(d.value(), DAMPING_START);
        d.update(1.0, 0.1);
        assert_eq!(d.value(), 10.0 * DAMPING_START, "a poor step damps more");
        d.update(0.5, 0.5);
        assert_eq!(
            d.value(),
            10.0 * DAMPING_START,
            "an ordinary step changes nothing"
        );
        d.update(0.0, 0.0);
        assert_eq!(d.value(), 10.0 * DAMPING_START, "no step changes nothing");
        // good full steps divide by ten until the damping is negligible, then switch it off
        let mut previous = d.value();
        let mut steps = 0;
        while !d.is_off() {
            d.update(1.0, 0.9);
            assert!(d.value() < previous);
            previous = d.value();
            steps += 1;
        }
        assert!((4..=6).contains(&steps), "{steps}");
    }
}
