//! How closely the spline follows its data: the `smoothing` control and what a fit reports
//! about it.
//!
//! # The scale-free λ
//!
//! Eq. (3) weighs the data by a raw C whose meaning depends on the units of M: stretching
//! the domain by a (t → a·t + b) multiplies the energy of order k (k = 2 for the Eells
//! energy, 1 for the harmonic) on a d-dimensional M by a^(d−2k), so the same C smooths a
//! curve over seconds and over milliseconds very differently. A [`Smoothing::Lambda`] λ fixes
//! that: the fit minimises
//!
//! ```text
//!     (1/W) Σ_i w_i d²(y_i, Ψ(x_i))  +  λ · L^(2k−d) · S(Ψ),
//! ```
//!
//! W = Σ_i w_i the total sample weight and L the data's length scale: the geometric mean over
//! the axes of the data's extent along each (the axis' length where the data have no extent
//! or the axis is periodic). It is eq. (3) with
//!
//! ```text
//!     C = L^(d−2k) / (λ · W),
//! ```
//!
//! which [`Spline::smoothing`](super::Spline::smoothing) reports. Both terms are invariant
//! under t → a·t + b and under a change of the grid (S(Ψ) is an integral over M), so the same
//! λ gives the same curve in any time unit and on any grid fine enough for the data. λ = 1
//! weighs the mean squared misfit against the energy of a map that bends by one radian over
//! the data's extent; practical values run from about 1e-2 (strong smoothing) to 1e-9 (close
//! to interpolation). On R¹ in 1-D, λ·W·L³ is the `lam` of scipy's `make_smoothing_spline`.
//!
//! # Interpolation
//!
//! [`Smoothing::Interpolate`] drives the misfit to zero: the data term is weighted as stiffly
//! as the grid can resolve (C = κ·h^(d−2k)/w̄ with h the grid spacing and w̄ the mean sample
//! weight, much stiffer than any bump of the energy between nodes) and the targets are moved by
//! the remaining residual, y'_i ← π(y'_i + y_i − Ψ(x_i)), until every datum is met to
//! [`INTERPOLATION_TOLERANCE`] relative to max(1, |y_i|). The fixed point of that iteration
//! is exact interpolation, independent of κ; κ only sets how fast it gets there.
//!
//! # Generalised cross-validation
//!
//! [`Smoothing::Auto`] chooses λ by minimising
//!
//! ```text
//!     V(λ) = n_m · RSS(λ) / (n_m − m·tr A(λ))²,     RSS = Σ_i w_i d²(y_i, Ψ(x_i)),
//! ```
//!
//! n_m = m·n scalar observations (m = dim N, n data of positive weight), A(λ) the hat matrix of
//! one component of the linearised problem: the map from targets to fitted values of the
//! scalar problem S(f) + C Σ w_i (f(x_i) − z_i)² with the energy's flat operator. On R^p that
//! is the exact GCV of the discrete problem (the p components share one hat matrix); on flat N
//! with log-map differences it is the exact GCV of the lifted problem; on curved N it is the
//! GCV of the Gauss–Newton linearisation at the solution with geodesic residuals, with the
//! curvature terms of the energy's second variation (of relative size |dΨ|²·curvature) left
//! out of the hat matrix. The trace is exact for few data and a Hutchinson estimate with fixed
//! Rademacher probes, common to every λ of the search, otherwise.
//!
//! GCV assumes independent errors of one size: with outliers, correlated noise (a densely
//! sampled smooth signal), or very few data (n_m close to the null space of the energy,
//! e.g. 2 or 3 samples in 1-D) it can pick a λ far from the useful one; the report's `edf`
//! and `gcv` show what it chose, and a λ at the end of the searched range is reported as a
//! warning.

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Field, Result};

/// Largest distance of an interpolating spline from a datum, relative to max(1, |y_i|).
pub const INTERPOLATION_TOLERANCE: f64 = 1e-8;

/// How closely the spline follows its data (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smoothing {
    /// Pass through every datum (to [`INTERPOLATION_TOLERANCE`]).
    Interpolate,
    /// Choose λ by generalised cross-validation.
    Auto,
    /// A scale-free smoothing parameter λ > 0: larger is smoother.
    Lambda(f64),
}

impl Smoothing {
    /// Check the value: λ positive and finite.
    pub fn validate(&self) -> Result<()> {
        match *self {
            Smoothing::Lambda(l) if !(l.is_finite() && l > 0.0) => Err(Error::invalid(
                Field::Smoothing,
                format!(
                    "λ must be a positive finite number, got {}",
                    crate::domain::show(l)
                ),
            )),
            _ => Ok(()),
        }
    }
}

impl FromStr for Smoothing {
    type Err = Error;

    /// `interpolate`, `auto` or a positive number λ (the spelling of PROBLEM.json, the command
    /// line's `--smoothing` and Python's `smoothing=`).
    fn from_str(text: &str) -> Result<Self> {
        let t = text.trim();
        let s = match t {
            "interpolate" => Smoothing::Interpolate,
            "auto" => Smoothing::Auto,
            _ => match t.parse::<f64>() {
                Ok(l) => Smoothing::Lambda(l),
                Err(_) => {
                    return Err(Error::invalid(
                        Field::Smoothing,
                        format!(
                            "must be \"interpolate\", \"auto\" or a positive number λ, got {}",
                            crate::spec::quote(text)
                        ),
                    ))
                }
            },
        };
        s.validate()?;
        Ok(s)
    }
}

impl fmt::Display for Smoothing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Smoothing::Interpolate => f.write_str("interpolate"),
            Smoothing::Auto => f.write_str("auto"),
            Smoothing::Lambda(l) => write!(f, "{l}"),
        }
    }
}

/// What a fit chose and measured about its smoothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingReport {
    /// How the smoothing was asked for (`None`: a raw weight C was given).
    pub requested: Option<Smoothing>,
    /// The scale-free λ of the final fit (the one a user can pass back as
    /// [`Smoothing::Lambda`]); for interpolation the λ of the stiff weight used.
    pub lambda: f64,
    /// The data weight C of eq. (3) of the final fit.
    pub weight: f64,
    /// Effective degrees of freedom m·tr A at the final fit (m = dim N, A the hat matrix of
    /// one component; the number of scalar observations for exact interpolation).
    pub edf: f64,
    /// The GCV score V(λ) of the final fit (`None` unless chosen by GCV).
    pub gcv: Option<f64>,
    /// Fits solved to get there (GCV evaluations, interpolation refits).
    pub fits: usize,
    /// Largest distance of the spline from a datum of positive weight, relative to
    /// max(1, |y_i|) (geodesic on N).
    pub max_residual: f64,
    /// Whether the trace was estimated (Hutchinson) rather than computed exactly.
    pub trace_estimated: bool,
    /// GCV's minimum lies at an end of the searched range of λ.
    pub at_search_limit: bool,
}

/// The scale of the data term: C ↔ λ for a problem (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scale {
    /// L^(d−2k).
    pub length_power: f64,
    /// W = Σ_i w_i.
    pub total_weight: f64,
}

impl Scale {
    /// The scale of data `points` (x_i of positive weight, d per datum) with total weight
    /// `total_weight` on `grid` for an energy of order `order`.
    pub fn new(
        grid: &crate::domain::Grid,
        points: &[f64],
        order: usize,
        total_weight: f64,
    ) -> Scale {
        let d = grid.dim();
        let mut log_length = 0.0;
        for (a, axis) in grid.axes().iter().enumerate() {
            let (lo, hi) = points
                .iter()
                .skip(a)
                .step_by(d)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                    (lo.min(x), hi.max(x))
                });
            let extent = hi - lo;
            let axis_length = axis.hi - axis.lo;
            let resolved = extent > 1e-12 * axis_length;
            let length = if axis.periodic || !resolved {
                axis_length
            } else {
                extent
            };
            log_length += length.ln();
        }
        let length = (log_length / d as f64).exp();
        Scale {
            length_power: length.powi(d as i32 - 2 * order as i32),
            total_weight,
        }
    }

    /// C of a λ.
    pub fn weight_of(&self, lambda: f64) -> f64 {
        self.length_power / (lambda * self.total_weight)
    }

    /// λ of a C.
    pub fn lambda_of(&self, weight: f64) -> f64 {
        self.length_power / (weight * self.total_weight)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Grid;

    #[test]
    fn parses_the_three_forms_and_refuses_the_rest() {
        assert_eq!(
            "interpolate".parse::<Smoothing>().unwrap(),
            Smoothing::Interpolate
        );
        assert_eq!(" auto ".parse::<Smoothing>().unwrap(), Smoothing::Auto);
        assert_eq!(
            "1e-3".parse::<Smoothing>().unwrap(),
            Smoothing::Lambda(1e-3)
        );
        for bad in ["", "gcv", "0", "-1", "nan", "inf"] {
            let e = bad.parse::<Smoothing>().unwrap_err().to_string();
            assert!(e.starts_with("smoothing: "), "{bad}: {e}");
        }
    }

    /// t → a·t + b multiplies C by a^(d−2k) at fixed λ: what keeps the minimiser in place.
    #[test]
    fn weight_follows_the_energy_under_rescaling() {
        let x: Vec<f64> = vec![0.1, 0.4, 0.9];
        for a in [1e-3, 1.0, 1e3] {
            let grid = Grid::interval(-a, 2.0 * a, 11).unwrap();
            let xs: Vec<f64> = x.iter().map(|t| a * t + 0.5 * a).collect();
            let s = Scale::new(&grid, &xs, 2, 3.0);
            let reference = Scale::new(&Grid::interval(-1.0, 2.0, 11).unwrap(), &x, 2, 3.0);
            let ratio = s.weight_of(0.1) / reference.weight_of(0.1);
            assert!((ratio / a.powi(-3) - 1.0).abs() < 1e-12, "{a}: {ratio}");
            assert!((s.lambda_of(s.weight_of(0.1)) - 0.1).abs() < 1e-15);
        }
    }
}
