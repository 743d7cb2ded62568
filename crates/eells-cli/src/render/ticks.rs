//! An f64 axis with ticks exactly where a figure wants them (multiples of π/2, powers of
//! ten), for plotters charts.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// A tick label: at most two decimals, no trailing zeros, a true minus sign.
pub fn fmt_tick(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s {
        "-0" => "0".into(),
        _ => s.replace('-', "−"),
    }
}

/// The range [lo, hi] with ticks (and labels) at the given values only.
pub struct FixedTicks {
    axis: RangedCoordf64,
    ticks: Vec<f64>,
}

impl FixedTicks {
    /// The axis over [lo, hi] with `ticks`.
    pub fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        FixedTicks {
            axis: (lo..hi).into(),
            ticks,
        }
    }
}

impl Ranged for FixedTicks {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.axis.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, _hint: Hint) -> Vec<f64> {
        self.ticks.clone()
    }

    fn range(&self) -> Range<f64> {
        self.axis.range()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short_with_a_true_minus() {
        assert_eq!(fmt_tick(0.50), "0.5");
        assert_eq!(fmt_tick(-0.0), "0");
        assert_eq!(fmt_tick(-1.0), "−1");
        assert_eq!(fmt_tick(2.125), "2.12");
        let axis = FixedTicks::new(0.0, 2.0, vec![0.0, 1.5]);
        assert_eq!(axis.range(), 0.0..2.0);
        assert_eq!(axis.map(&1.0, (0, 100)), 50);
    }
}
