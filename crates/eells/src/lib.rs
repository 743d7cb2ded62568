//! # eells — manifold-valued thin-plate splines
//!
//! Smooth interpolation and approximation of data whose values live on a curved manifold N —
//! directions on a sphere, rotations in SO(3), angles on a circle or torus, points on a
//! surface — following Steinke, Hein, Peters and Schölkopf, *Manifold-valued thin-plate
//! splines with applications in computer graphics* (Eurographics 2008).
//!
//! A map Ψ from a grid domain M (interval, rectangle, circle, box) into N ⊂ R^p minimises
//!
//! S_Eells(Ψ) + C Σ_i d²(y_i, Ψ(x_i)),   S_Eells(Ψ) = ∫_M Σ_{α,β} |(∂²Ψ/∂x^α∂x^β)^⊤|² dx
//!
//! (eqs. 1 and 3): the squared second derivatives projected onto the tangent space of N, plus
//! the squared geodesic distances to the data. For N = R^p this is the classical thin-plate /
//! natural cubic smoothing spline; the projection ⊤ is what makes it intrinsic on curved N, so
//! data on a great circle give exactly that great circle, extrapolated geodesically beyond the
//! data by the natural boundary conditions (eq. 2).
//!
//! ```
//! use eells::{Grid, Problem, manifold::Sphere};
//! // Three directions at times 0.25, 0.5, 0.75 on one great circle …
//! let s = std::f64::consts::FRAC_1_SQRT_2;
//! let spline = Problem::new(Grid::interval(0.0, 1.0, 201)?, Sphere::new(2))
//!     .weight(1e6)
//!     .sample([0.25], [1.0, 0.0, 0.0])
//!     .sample([0.50], [s, s, 0.0])
//!     .sample([0.75], [0.0, 1.0, 0.0])
//!     .fit()?;
//! // … give that great circle, continued beyond the last marker.
//! let y = spline.eval(&[1.0])?;
//! assert!((y[0] + s).abs() < 1e-3 && (y[1] - s).abs() < 1e-3 && y[2].abs() < 1e-9);
//! # Ok::<(), eells::Error>(())
//! ```
//!
//! A fitted [`Spline`] is evaluated by a **C² evaluator**: [`Spline::eval`] is the
//! closest-point projection onto N of the cubic spline through the grid values (natural on
//! intervals, periodic on circles, tensor products on rectangles and boxes; in 1-D corrected
//! so that an interpolating fit meets its data), with analytic derivatives
//! ([`Spline::derivative`]: velocities, accelerations, mixed partials, by the chain rule
//! through the projection) and, on an interval, the geodesic continuation beyond its ends.
//! [`Spline::eval_multilinear`] is the piecewise-multilinear interpolant that the data term
//! measures. See `docs/evaluation.md` and decision 0023.
//!
//! The pieces: [`domain`] (grids), [`manifold`] (the output manifolds and their three
//! operations of Sec. 3.3), [`energy`] (the discrete energies), [`solver`] (Algorithm 1 with
//! an exact Riemannian Newton step), [`problem`] (the user-facing [`Problem`] → [`Spline`]).
// Index loops mirror the formulas in the docs (r_i = Σ_j c_j Ψ_ji, …); keep them.
#![allow(clippy::needless_range_loop)]
#![warn(missing_docs)]

pub mod domain;
pub mod energy;
pub mod error;
mod interpolant;
pub mod manifold;
#[cfg(feature = "mesh")]
pub mod mesh;
pub mod problem;
mod rng;
pub mod solver;
pub mod spec;

pub use domain::Grid;
pub use energy::{Differences, Energy, Metric};
pub use error::{Error, Result};
pub use manifold::{InputReport, InputTolerance, Manifold};
#[cfg(feature = "mesh")]
pub use mesh::{MeshError, TriangleMesh};
pub use problem::{
    GridReport, Objective, Problem, Sample, Smoothing, SmoothingReport, Spline,
    INTERPOLATION_TOLERANCE, MAX_VALUE_MAGNITUDE,
};
pub use solver::{
    AdvancedOptions, FactorReuse, Init, LinearPath, LinearSolver, MultigridOptions, Progress,
    SolveReport, SolverOptions, Stage, StepModel, StopReason,
};
