//! How far off N a user value may be: [`InputTolerance`], and what was normalised:
//! [`InputReport`] (decision 0025).
//!
//! Each manifold measures a value's deviation from N in its own terms: | |x| − 1 | for a
//! unit vector (a sphere, a quaternion), max_ij |(RᵀR − I)_ij| (the largest entry, not the
//! Frobenius norm) for a rotation matrix, 0 for values every number of which is valid (R^p,
//! angles). A value within the tolerance is projected onto N; one further off is an error. A
//! rotation matrix of determinant −1 is an error under either tolerance: it is a reflection,
//! not a nearly orthonormal rotation.

/// How far off N a user value may be before it is refused ([`InputTolerance::bound`]).
///
/// `Forgiving` (the default) takes values as real data give them — quaternions written with
/// 7 digits by a filter that renormalises now and then, matrices written with 6 decimals —
/// and says so ([`InputReport`], one line of `Spline::warnings`); `Strict` is the rule of
/// exact input, where anything beyond round-off is a mistake.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputTolerance {
    /// Deviations up to [`InputTolerance::FORGIVING`] are projected onto N (and reported when
    /// above [`InputTolerance::STRICT`]).
    #[default]
    Forgiving,
    /// Deviations up to [`InputTolerance::STRICT`] are projected onto N, silently.
    Strict,
}

impl InputTolerance {
    /// The forgiving bound: a 1 % error of length or orthonormality.
    pub const FORGIVING: f64 = 1e-2;
    /// The strict bound: round-off of values computed in double precision, or written with
    /// at least 7 significant digits by an exact source.
    pub const STRICT: f64 = 1e-6;

    /// `Strict` if `strict`, else `Forgiving`.
    pub fn strict(strict: bool) -> Self {
        if strict {
            InputTolerance::Strict
        } else {
            InputTolerance::Forgiving
        }
    }

    /// The largest deviation accepted.
    pub fn bound(self) -> f64 {
        match self {
            InputTolerance::Forgiving => Self::FORGIVING,
            InputTolerance::Strict => Self::STRICT,
        }
    }

    /// Whether a value at `deviation` from N is accepted.
    pub fn accepts(self, deviation: f64) -> bool {
        deviation <= self.bound()
    }

    /// What a refusal says is allowed, with `centre` the exact value measured (e.g. `"1 ± "`
    /// for a length, `""` for |RᵀR − I|): `allowed 1 ± 1e-2, or 1 ± 1e-6 with strict` /
    /// `allowed 1 ± 1e-6 with strict, 1 ± 1e-2 without`.
    pub fn allowed(self, centre: &str) -> String {
        let (f, s) = (Self::FORGIVING, Self::STRICT);
        match self {
            InputTolerance::Forgiving => {
                format!("allowed {centre}{f:e}, or {centre}{s:e} with strict")
            }
            InputTolerance::Strict => {
                format!("allowed {centre}{s:e} with strict, {centre}{f:e} without")
            }
        }
    }
}

/// What the conversion of user values onto N did: how many values there were, how many were
/// normalised (their deviation above [`InputTolerance::STRICT`], so that a strict reading
/// would have refused them) and the largest deviation of all.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InputReport {
    /// The tolerance the values were read under.
    pub tolerance: InputTolerance,
    /// Values converted.
    pub values: usize,
    /// Values whose deviation exceeded [`InputTolerance::STRICT`] (projected onto N).
    pub normalised: usize,
    /// The largest deviation of any value (0 for none), in the manifold's own measure.
    pub largest_deviation: f64,
}

impl InputReport {
    /// An empty report of values read under `tolerance`.
    pub fn new(tolerance: InputTolerance) -> Self {
        InputReport {
            tolerance,
            ..Self::default()
        }
    }

    /// Count one value at `deviation` from N.
    pub fn add(&mut self, deviation: f64) {
        self.values += 1;
        if deviation > InputTolerance::STRICT {
            self.normalised += 1;
        }
        self.largest_deviation = self.largest_deviation.max(deviation);
    }

    /// `N of M WHAT, largest deviation D` (WHAT e.g. `keys normalised`; D with two
    /// significant digits, e.g. `1.7e-3`), or None when nothing was normalised.
    pub fn summary(&self, what: &str) -> Option<String> {
        (self.normalised > 0).then(|| {
            format!(
                "{} of {} {what}, largest deviation {:.1e}",
                self.normalised, self.values, self.largest_deviation
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_only_what_strict_input_would_refuse() {
        let mut r = InputReport::default();
        for d in [0.0, 1e-7, 1e-6, 2e-6, 1.7e-3] {
            r.add(d);
        }
        assert_eq!((r.values, r.normalised), (5, 2));
        assert_eq!(r.largest_deviation, 1.7e-3);
        assert_eq!(
            r.summary("keys normalised").unwrap(),
            "2 of 5 keys normalised, largest deviation 1.7e-3"
        );
        let mut quiet = InputReport::default();
        quiet.add(1e-6);
        assert_eq!(quiet.summary("keys normalised"), None);
    }

    #[test]
    fn bounds_and_messages() {
        assert!(InputTolerance::default().accepts(1e-2));
        assert!(!InputTolerance::Forgiving.accepts(1.0001e-2));
        assert!(!InputTolerance::Strict.accepts(1.05e-6));
        assert_eq!(
            InputTolerance::Forgiving.allowed("1 ± "),
            "allowed 1 ± 1e-2, or 1 ± 1e-6 with strict"
        );
        assert_eq!(
            InputTolerance::strict(true).allowed(""),
            "allowed 1e-6 with strict, 1e-2 without"
        );
    }
}
