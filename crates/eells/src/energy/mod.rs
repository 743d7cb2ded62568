//! Discrete energies on the grid: Eells (eq. 1) and harmonic (eq. 9), and the data term (eq. 3).
//!
//! Both energies are sums of **terms** `w · |P(Ψ_k) Σ_j c_j Ψ_j|²` over finite-difference
//! stencils, where P(Ψ_k) is the tangent projector of N at the stencil's centre (Eells) or the
//! identity (harmonic). The weights w carry the cell volume, so that the sum approximates the
//! integral over M and a fixed data weight C gives the same spline at every resolution.
//!
//! **Eells** (eq. 1), S = ∫_M Σ_{α,β} |(∂_α∂_β Ψ)^⊤|² dx: at every node k and axis α whose
//! central second difference fits, the term (Ψ_{k−e_α} − 2Ψ_k + Ψ_{k+e_α}) / h_α² with weight
//! vol · Π_{β≠α} τ_β, where vol = Π h and τ_β is the trapezoid factor (½ on the two boundary
//! layers of a non-periodic axis β, 1 elsewhere); for every pair α < β at nodes interior in both,
//! the central mixed difference (Ψ_{++} − Ψ_{+−} − Ψ_{−+} + Ψ_{−−}) / (4 h_α h_β), weight 2·vol
//! (the pairs αβ and βα of the sum).
//!
//! **Natural boundary conditions** (eq. 2): no term is placed where a stencil does not fit.
//! This is exactly the paper's virtual-point scheme (Sec. 3.1) with the virtual values
//! eliminated: a virtual value enters only the boundary node's own second difference, so
//! minimising over it makes that difference vanish — the first condition of (2) — and the
//! second condition only determines the outer virtual values. The free boundary of the discrete
//! problem then yields a spline that continues linearly (geodesically) beyond the data.
//!
//! **Harmonic** (eq. 9), S = ∫_M Σ_α |∂_α Ψ|² dx, discretised by forward differences on every
//! grid edge, (Ψ_{k+e_α} − Ψ_k) / h_α with the trapezoid weights of the other axes. The chord
//! |Ψ_{k+e} − Ψ_k| is used rather than the geodesic distance: both agree to O(h³) per edge, the
//! chord keeps the energy a quadratic in the embedding, and its constrained minimisers are
//! equally spaced along geodesics, like the continuous harmonic map (piecewise geodesic,
//! constant beyond the data).
//!
//! **Non-uniform metric** on M (Appendix D): a conformal metric Ω·δ adds Christoffel
//! first-order parts to the stencils and Ω-powers to the weights; see [`metric`] and
//! `Terms::build_with_metric`.
//!
//! **Log-map second differences** ([`Differences::LogMap`], available on every N that offers a
//! parallel frame or the derivatives of log: circles, tori, spheres, SO(3), R^p and products of
//! them; the default on spheres S^n, n ≥ 2, SO(3) and products containing them, see
//! [`Differences::for_manifold`]). The embedded stencil P(Ψ_k) Σ_j c_j Ψ_j measures a turn between
//! neighbours by the chord: on S¹ with Ψ_j = (cos θ_j, sin θ_j) its tangent coordinate is
//! Σ_j c_j sin(θ_j − θ_k), which *falls* again beyond a quarter turn, so a jump of nearly π
//! between two neighbours costs almost nothing, and an energy that is a sum of such terms has
//! many nearly flat valleys. The intrinsic stencil replaces each Ψ_j by its logarithm at the
//! centre,
//!
//! r_k = Σ_j c_j log_{Ψ_k}(Ψ_j)  (on S¹: Σ_j c_j wrap(θ_j − θ_k), wrap into (−π, π]),
//!
//! the finite-difference stencil applied in normal coordinates at Ψ_k. *Consistency*: the
//! coefficients of every stencil sum to zero (they annihilate constants; the Christoffel first
//! differences of the metric too), so on a flat N, where normal coordinates at Ψ_k are an
//! affine chart φ (the lifted angle on S¹), r_k = Σ_j c_j (φ_j − φ_k) = Σ_j c_j φ_j: exactly
//! the Euclidean stencil of the chart φ ∘ Ψ, whose Taylor expansion is the covariant second
//! derivative ∇dΨ (eq. 1, Appendix D: with the metric's Christoffel parts) with the same
//! O(h²) error as the Euclidean stencil. The embedded stencil differs from it by
//! O(h²) as well (on S¹, Σ_j c_j (sin Δ_j − Δ_j) = −Σ_j c_j Δ_j³/6 + … with Δ_j = O(h),
//! c_j = O(h⁻²), and the odd part of Δ_j³ cancels in a symmetric stencil), so both are
//! consistent discretisations of the same energy and converge to the same spline. The
//! difference is in the landscape: with a fixed lift the log-map energy is a **quadratic** in
//! φ — the Gauss–Newton model of it is exact, and the Newton iteration on the (then only
//! mildly nonlinear, through the data term) objective converges in a few steps. It is
//! discontinuous only where a neighbour is exactly antipodal (the cut locus of log), which
//! a minimiser avoids.
//!
//! **On curved N** (S^n, SO(3)) the same stencil in normal coordinates at Ψ_k is an intrinsic
//! second difference like the midpoint ones of Bačák, Bergmann, Steidl and Weinmann (SIAM J.
//! Sci. Comput. 2016), which measure 2 d(mid(Ψ_{k−1}, Ψ_{k+1}), Ψ_k) and agree with
//! |log_{Ψ_k}Ψ_{k−1} + log_{Ψ_k}Ψ_{k+1}| to leading order; it keeps every stencil of the
//! paper's (mixed differences, the metric's Christoffel parts) without midpoints. Taylor expansion in normal coordinates gives ∇dΨ + O(h²) again (the
//! curvature enters log_{Ψ_k}(Ψ_j) at third order in h), so it is consistent with the embedded
//! stencil to O(h²). What it changes is what a **jump** costs: the embedded stencil vanishes
//! on a step to the antipode (every value ±Ψ_k, so P(Ψ_k) Σ_j c_j Ψ_j = 0) and charges a jump to
//! a near-antipode almost nothing, while |log| = d charges a jump of angle φ between neighbours
//! h |φ/h²|² = φ²/h³ per node. The energy is no longer quadratic; its exact Newton model needs
//! the Jacobians of log in both arguments and the Hessian of r·log
//! ([`Manifold::log_derivatives`], closed forms in the manifold's `log_jet` module).
//!
//! **Data term** (eq. 3), C Σ_i d²(y_i, Ψ(x_i)) with Ψ(x_i) = π(Σ_j s_ij Ψ_j), the
//! projection onto N of the multilinear interpolant of the grid values (the issue's
//! improvement over the paper's weighted k-nearest neighbours).

mod charts;
mod evaluate;
pub mod metric;
mod terms;

#[cfg(any(test, feature = "testing"))]
pub(crate) use charts::wrap;
pub(crate) use charts::{chart_residual, node_charts, Charts};
pub use metric::Metric;
pub(crate) use terms::Terms;

use crate::manifold::Manifold;

/// Which smoothness energy the spline minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Energy {
    /// Second order, eq. (1): smooth splines extrapolating geodesically (the default).
    #[default]
    Eells,
    /// First order, eq. (9): piecewise geodesic, constant beyond the data.
    Harmonic,
}

/// How a stencil's values are combined on a curved N (see the module docs). The default
/// depends on N: [`Differences::for_manifold`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Differences {
    /// P(Ψ_k) Σ_j c_j Ψ_j in the embedding, the paper's discretisation (the default on R^p,
    /// circles, tori and mesh surfaces).
    Embedded,
    /// Σ_j c_j log_{Ψ_k}(Ψ_j), the stencil in normal coordinates at the centre: quadratic in
    /// the lifted values on flat N (circle, tori), and charging jumps between neighbours on
    /// curved N (spheres, SO(3); the default there); for manifolds with a parallel frame
    /// ([`Manifold::parallel_frame`]) or log derivatives ([`Manifold::log_derivatives`]).
    LogMap,
}

impl Differences {
    /// The default for N: [`Differences::LogMap`] on curved N that offer the derivatives of
    /// log and no parallel frame — S^n for n ≥ 2, SO(3), and products that contain one of them
    /// and whose other factors offer log derivatives too — so that no default fit can end in
    /// a jump the embedded stencil does not charge (a step to the antipode costs 0 there);
    /// [`Differences::Embedded`], the paper's, everywhere else (R^p, where both agree;
    /// circles and tori; mesh surfaces, which have no log derivatives).
    pub fn for_manifold(manifold: &dyn Manifold) -> Differences {
        if !manifold.is_affine()
            && manifold.parallel_frame().is_none()
            && manifold.log_derivatives().is_some()
        {
            Differences::LogMap
        } else {
            Differences::Embedded
        }
    }
}
