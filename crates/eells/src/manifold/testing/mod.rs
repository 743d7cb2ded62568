//! The one shared check suite every manifold passes (compiled in tests, or with the crate
//! feature `testing` for downstream manifolds).
//!
//! [`check_manifold`] draws points from a user sampler (natural coordinates, converted with
//! [`Manifold::from_natural`]) and checks every method of the trait against its definition in
//! the module docs of [`crate::manifold`]:
//!
//! * **exact identities** (a point of N is its own projection, BᵀB = I, symmetry of Π, dP,
//!   d²P and the Hessian, dP built from Π, Dπ(x) = P(x) on N): tolerance [`EXACT`] = 1e-12
//!   relative — the identities hold in exact arithmetic, and a few ulps of round-off per
//!   operation on a dozen terms stay below 1e-13;
//! * **round trips** through the transcendental functions (exp∘log, log∘exp, |log|² = d²,
//!   natural coordinates): [`ROUND`] = 1e-10 relative (absolute 1e-13 for tiny vectors);
//! * **first differences** (central, step 1e-5, or 1e-6 for Dπ like the default): truncation
//!   h²|f'''|/6 ≲ 1e-10 and round-off 1e-16/h ≲ 1e-10, tolerance [`FD1`] = 1e-7;
//! * **second differences** (the trait's own finite-difference defaults, step 1e-4, and a
//!   Richardson-extrapolated second difference for the Hessian): truncation ≲ 1e-8 and
//!   round-off 1e-16/h² ≈ 1e-8, tolerance [`FD2`] = 1e-6.
//!
//! A wrong closed form is off by O(1) (a sign, a factor 2, a missing term), so none of these
//! tolerances can hide one; the tests of this module check that deliberately broken manifolds
//! fail. Tolerances are relative to `s = max(1, |x|)` for point-sized quantities and to the
//! sizes of the tangent vectors involved.
//!
//! The trait's finite-difference defaults are hidden by the overrides, so this module
//! re-implements them ([`fd_second_fundamental_form`], [`fd_projector_derivative`],
//! [`fd_projector_second_derivative`], [`fd_project_jacobian`]) — a test checks that the
//! copies agree bit for bit with the defaults — and compares each closed form both with its
//! default and with an independent direct finite difference:
//!
//! * Π with the geodesic acceleration (exp(x, εw) − 2x + exp(x, −εw))/ε², polarised;
//! * dP with the central difference of P(π(x ± εu));
//! * d²P with the central difference of the closed-form dP along π(x ± εv), transporting u
//!   by Dπ(x ± εv) (∂_s π(x + su + tv) = Dπ(x + tv)u);
//! * Dπ at points off N with central differences of π (that *is* the default);
//! * the Hessian of ½d²(·, y) with second differences of ½d²(exp_x(tBc), y);
//! * the curve jets (π along a curve, geodesics, natural-coordinate rates) with central
//!   differences of π, exp and the chart ([`check_jets`]).
//!
//! Derivatives of d² are only checked at y' = exp_x(0.8 log_x y), which keeps y' away from the
//! cut locus of x (where d² is not smooth) on the built-in manifolds; the value checks
//! (symmetry, exp∘log, triangle inequality) use the sampled pair itself.
//!
//! The random numbers come from [`Rng`], a SplitMix64 generator, so the library needs no
//! `rand` dependency and every run checks the same points.

mod boundary;
mod curvature;
mod finite_differences;
mod jets;
mod linalg;
mod methods;
mod pairs;
mod points;
mod report;
mod rng;
#[cfg(test)]
mod tests;

pub use boundary::check_boundary_points;
pub use finite_differences::{
    fd_half_dist2_hessian, fd_project_jacobian, fd_projector_derivative,
    fd_projector_second_derivative, fd_second_fundamental_form,
};
pub use jets::check_jets;
pub use pairs::{check_pairs, check_pairs_with};
pub use points::{check_points, check_points_with};
pub use rng::{random_rotation, Rng};

use super::Manifold;

/// Two points in natural coordinates, as drawn by the sampler of [`check_pairs`].
pub type Pair = (Vec<f64>, Vec<f64>);

/// Exact identities up to round-off (see the module docs).
pub const EXACT: f64 = 1e-12;
/// Round trips through exp, log, atan2 and friends.
pub const ROUND: f64 = 1e-10;
/// Comparisons with central first differences.
pub const FD1: f64 = 1e-7;
/// Comparisons with second differences (the trait's defaults).
pub const FD2: f64 = 1e-6;

/// Run every check on `cases` sampled points and `cases` sampled pairs of points.
///
/// `sample` returns a point in natural coordinates (it must be accepted by
/// [`Manifold::from_natural`]). Panics with a message naming the manifold, the check and the
/// numbers on the first failure.
pub fn check_manifold(m: &dyn Manifold, sample: &dyn Fn(&mut Rng) -> Vec<f64>, cases: usize) {
    check_manifold_with(m, sample, cases, &Tolerances::default());
}

/// [`check_manifold`] with relaxed [`Tolerances`], for discretised manifolds (a mesh).
pub fn check_manifold_with(
    m: &dyn Manifold,
    sample: &dyn Fn(&mut Rng) -> Vec<f64>,
    cases: usize,
    tol: &Tolerances,
) {
    check_points_with(m, sample, cases, tol);
    check_pairs_with(m, &|rng: &mut Rng| (sample(rng), sample(rng)), cases, tol);
    check_jets(m, sample, cases, tol);
}

/// Tolerances of the checks that a *discretised* manifold can only meet up to its resolution.
///
/// [`Tolerances::default`] is the strict set of the module docs, which every smooth
/// manifold meets; the exact identities (BᵀB = I, symmetries, π idempotent and nearest,
/// |log|² = d², log tangent, …) are never relaxed. A triangle mesh with smoothed tangent
/// planes (`MeshSurface`) relaxes these, with the reasons in its own tests:
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    /// The checks that tie π to the tangent basis — z − π(z) normal at π(z), Dπ(x) = P(x),
    /// (π(x+εb) − π(x−εb))/2ε = b, Dπ(z) maps into T_π(z)N. `None`: the strict defaults
    /// (EXACT for the first, FD1 for the others).
    pub tangent: Option<f64>,
    /// Whether the tangent projector P is the one of the points of N (true for every smooth
    /// submanifold). Only then are Π compared with second differences of π and of exp and dP
    /// with Π; a mesh whose tangent planes come from smoothed normals sets it to false.
    pub tangents_from_positions: bool,
    /// log(exp(v)) = v, relative to |v|. Default [`ROUND`]. (On a polyhedron the straightest
    /// geodesic exp(v) need not be the shortest path back: another one may pass a vertex on
    /// the other side.)
    pub log_of_exp: f64,
    /// Relative tolerance of the other geodesic identities: d symmetric, exp(log(y)) = y.
    /// Default [`ROUND`].
    pub geodesic: f64,
    /// The triangle inequality d(x,w) ≤ d(x,y) + d(y,w), relative. Default [`EXACT`].
    pub triangle_inequality: f64,
    /// ∇d² = −2 log against central differences. Default [`FD1`].
    pub gradient: f64,
    /// The Hessian of ½d² against second differences. Default [`FD2`].
    pub hessian: f64,
    /// dP and d²P against central differences of P and dP. Default [`FD1`].
    pub projector: f64,
    /// Whether d is the chordal distance |x − y| of R^p restricted to N, with log_x(y) =
    /// P_x(y − x), the exact −½∇_x d² (a mesh's smooth surface model). Then |log| ≤ d (equal
    /// to second order) instead of |log| = d, log is checked against P_x(y − x) and d² against
    /// |x − y|², exp∘log = id is not required (π(x + P(y − x)) ≠ y off the tangent plane), and
    /// log(exp(v)) = v only to third order: within `log_of_exp` · |v|³ (κ²/2 for curvature
    /// κ). Default false.
    pub chordal: bool,
    /// Π, dP and d²P against the trait's second-difference defaults (step 1e-4), relative.
    /// Default [`FD2`]: the truncation ε²|∂⁴|/6 of a manifold whose curvature varies on a
    /// scale ≳ 1. A surface whose curvature varies on the scale of a mesh's edges has larger
    /// fourth derivatives; such a manifold states its measured truncation (and checks that it
    /// shrinks as ε², which a wrong closed form would not).
    pub second_differences: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            tangent: None,
            tangents_from_positions: true,
            log_of_exp: ROUND,
            geodesic: ROUND,
            triangle_inequality: EXACT,
            gradient: FD1,
            hessian: FD2,
            projector: FD1,
            chordal: false,
            second_differences: FD2,
        }
    }
}
