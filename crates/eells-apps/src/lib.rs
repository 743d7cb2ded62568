//! # eells-apps — applications of manifold-valued thin-plate splines
//!
//! Ready-made uses of [`eells`] from the paper (Steinke et al., Eurographics 2008), built on
//! its public API only (`Problem`, `Spline`, the manifolds, `SolverOptions`), so each one
//! doubles as a worked example of that API:
//!
//! - [`rotations`]: keyframe interpolation of orientations (SO(3)) and directions (S²), Sec. 4.1,
//!   with slerp, SQUAD and the projected flat spline as baselines;
//! - [`robotics`]: posture splines into the torus and the tracking controller of eq. (8),
//!   Sec. 4.2;
//! - [`datasets`]: the small embedded data sets and benchmark problems of the paper's figures
//!   and its Sec. 4.5 table, shared by the examples, the benchmarks and `eells bench`.

pub mod datasets;
pub mod robotics;
pub mod rotations;

use eells::error::Field;
use eells::{Error, Problem, Smoothing};

/// How an application's spline weighs its data: a [`Smoothing`] (scale-free λ, GCV or
/// interpolation) or a raw data weight C of eq. (3), in the units of the application's
/// domain. The library refuses both at once; one value of this type is one of the two.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Weighting {
    /// [`Problem::smoothing`].
    Smoothing(Smoothing),
    /// [`Problem::weight`]: the raw C.
    Weight(f64),
}

impl Weighting {
    /// `problem` with this weighting.
    pub fn apply(self, problem: Problem) -> Problem {
        match self {
            Weighting::Smoothing(s) => problem.smoothing(s),
            Weighting::Weight(c) => problem.weight(c),
        }
    }
}

impl std::fmt::Display for Weighting {
    /// `smoothing interpolate`, `smoothing 0.0001`, `weight 10000`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Weighting::Smoothing(s) => write!(f, "smoothing {s}"),
            Weighting::Weight(c) => write!(f, "weight {c}"),
        }
    }
}

/// The field of an application's own input, by the application's name for it (`keys[3].t`).
pub(crate) fn input(name: impl Into<String>) -> Field {
    Field::Input(name.into())
}

/// The error `e` about a part of the input `prefix` (`path[3]` and `q`: `path[3].q`).
pub(crate) fn within(e: Error, prefix: &str) -> Error {
    e.map_field(|f| {
        let name = f.to_string();
        input(if name.starts_with('[') {
            format!("{prefix}{name}")
        } else {
            format!("{prefix}.{name}")
        })
    })
}
