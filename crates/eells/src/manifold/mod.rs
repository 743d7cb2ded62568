//! Output manifolds N ⊂ R^p.
//!
//! The solver needs only the operations of Sec. 3.3 of the paper — projection onto N, the
//! tangent space, and the squared geodesic distance with its gradient (the log map) — plus the
//! curvature of the embedding, which the exact Riemannian Newton step needs (Appendix C: the
//! second fundamental form Π appears as soon as the tangent projector is differentiated).
//!
//! Conventions, for every method below:
//! * points of N are given in the embedding R^p (`ambient_dim() = p`), tangent vectors too;
//! * `x` arguments named "on N" must satisfy `project(x) = x` (the solver keeps them so);
//! * matrices are dense, **row-major**, `p × p` (ambient) or `p × n` (a tangent basis: column
//!   `a` is `basis[a], basis[n + a], …`, i.e. entry (row i, column a) is `basis[i * n + a]`).
//!
//! Only [`Manifold::project`], [`Manifold::tangent_basis`], [`Manifold::log`] and the natural
//! coordinate conversions are required. Everything else has a default built from them by
//! finite differences, so that a manifold known only through queries (a triangle mesh) works
//! out of the box; the built-in manifolds override the defaults with closed forms, and the
//! shared check suite (`manifold::testing`, feature `testing` or in tests) compares both.
//!
//! Geometric objects used throughout, for x ∈ N and tangent u, v ∈ T_xN:
//! * the projection retraction R_x(u) = π(x + u), where π is the closest-point projection;
//! * the tangent projector P(x) = B Bᵀ for an orthonormal tangent basis B;
//! * the second fundamental form Π_x(u, v) = ∂²/∂s∂t π(x + s u + t v) at 0, a normal vector
//!   (the projection retraction is second order, so this is also the normal acceleration of
//!   geodesics: Π_x(u, u) = γ''(0) for γ(0) = x, γ'(0) = u);
//! * dP_x\[u\] = d/dt P(π(x + t u)) at 0 = Σ_a Π(u, b_a) b_aᵀ + b_a Π(u, b_a)ᵀ;
//! * d²P_x\[u, v\] = ∂²/∂s∂t P(π(x + s u + t v)) at 0 (symmetric in u, v).

mod capabilities;
mod circle;
mod euclidean;
mod jet;
mod log_jet;
#[cfg(feature = "mesh")]
mod mesh_surface;
#[cfg(feature = "mesh")]
mod mesh_surface_smooth;
mod product;
mod so3;
mod sphere;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
mod tolerance;
mod torus;

pub use capabilities::{
    Boundary, KnownGeometry, LogDerivatives, LogJet, ParallelFrame, TangentLogJet,
};
pub use circle::Circle;
pub use euclidean::Euclidean;
pub use jet::Jet;
#[cfg(feature = "mesh")]
pub use mesh_surface::{MeshSurface, SurfacePoint, SNAP_TOLERANCE};
#[cfg(feature = "mesh")]
pub use mesh_surface_smooth::{SmoothMeshSurface, SUPPORT};
pub(crate) use product::symbol as short_name;
pub use product::Product;
pub use so3::SO3;
pub use sphere::Sphere;
pub use tolerance::{InputReport, InputTolerance};
pub use torus::Torus;

/// A Riemannian submanifold N of R^p, isometrically embedded.
///
/// Object safe: the solver works with `&dyn Manifold`, products hold `Box<dyn Manifold>`.
pub trait Manifold: Send + Sync + std::fmt::Debug {
    /// Dimension p of the embedding space.
    fn ambient_dim(&self) -> usize;

    /// Intrinsic dimension n of N (the size of a tangent basis).
    fn dim(&self) -> usize;

    /// Number of values a user gives per point ("natural coordinates": an angle for the
    /// circle, nine matrix entries for SO(3), the embedding coordinates otherwise).
    fn natural_dim(&self) -> usize;

    /// Short name used in messages, e.g. `sphere S^2`.
    fn name(&self) -> String;

    /// Closest point of N to any `x ∈ R^p`, written to `out` (length p).
    ///
    /// Must be total: where the closest point is not unique (the centre of a sphere, a
    /// singular matrix for SO(3)) the implementation picks one deterministically and
    /// documents which. User input is checked separately by [`Manifold::from_natural`].
    fn project(&self, x: &[f64], out: &mut [f64]);

    /// Orthonormal basis of T_xN for x on N: `basis` is p × n row-major.
    ///
    /// Must depend smoothly on x on open sets (the solver differentiates only P = B Bᵀ,
    /// which is basis independent, but products and tests assume a deterministic result).
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]);

    /// Riemannian logarithm log_x(y) ∈ T_xN for x, y on N: the initial velocity of the
    /// minimising geodesic from x to y reaching y at time 1, so |log_x(y)| = d(x, y) and
    /// ∇_x d²(x, y) = −2 log_x(y) (Sec. 3.3's "derivative of the geodesic distance").
    /// At the cut locus (no unique geodesic) a deterministic choice, documented.
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]);

    /// Riemannian exponential exp_x(v) for x on N, v ∈ T_xN.
    ///
    /// Default: the projection retraction π(x + v), which agrees to second order.
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let z: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + b).collect();
        self.project(&z, out);
    }

    /// Squared geodesic distance d²(x, y) for x, y on N. Default |log_x(y)|².
    fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
        let mut v = vec![0.0; self.ambient_dim()];
        self.log(x, y, &mut v);
        v.iter().map(|a| a * a).sum()
    }

    /// Convert a user value in natural coordinates to a point of N in R^p, checking it
    /// strictly ([`InputTolerance::Strict`] for the built-in manifolds).
    ///
    /// Returns `Err(message)` (without field path) when the value is not (within the
    /// manifold's documented tolerance) a point of N, e.g. a sphere value whose norm is
    /// not within 1e-6 of 1. Accepted values are projected exactly onto N.
    // a conversion that needs the manifold's parameters, hence `&self`
    #[allow(clippy::wrong_self_convention)]
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String>;

    /// [`Manifold::from_natural`] under `tolerance`: accepts a value whose deviation from N,
    /// in the manifold's own measure (see [`InputTolerance`]), is within
    /// [`InputTolerance::bound`], projects it onto N and returns the deviation.
    ///
    /// Default: `from_natural`, deviation 0 — a manifold without a measure of its own keeps
    /// its one rule under either tolerance (the mesh surface's snap distance).
    #[allow(clippy::wrong_self_convention)]
    fn from_natural_within(
        &self,
        natural: &[f64],
        tolerance: InputTolerance,
        out: &mut [f64],
    ) -> Result<f64, String> {
        let _ = tolerance;
        self.from_natural(natural, out).map(|()| 0.0)
    }

    /// Convert a point of N (in R^p) to natural coordinates (length `natural_dim()`).
    fn to_natural(&self, x: &[f64], out: &mut [f64]);

    /// Second fundamental form Π_x(u, v) (see the module docs), a normal vector at x.
    ///
    /// Default: central second differences of π, accurate to about 1e-7 relative.
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let p = self.ambient_dim();
        let mut y = vec![0.0; p];
        mixed_second_difference(x, u, v, out, |z, acc, sign| {
            self.project(z, &mut y);
            acc.iter_mut().zip(&y).for_each(|(a, b)| *a += sign * b);
        });
        // Π is normal: remove the (round-off) tangential part.
        remove_tangential(self, x, out);
    }

    /// Derivative of the tangent projector dP_x\[u\] (p × p row-major), see the module docs.
    ///
    /// Default: built exactly from [`Manifold::second_fundamental_form`].
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let (p, n) = (self.ambient_dim(), self.dim());
        let mut basis = vec![0.0; p * n];
        self.tangent_basis(x, &mut basis);
        out.iter_mut().for_each(|o| *o = 0.0);
        let mut b = vec![0.0; p];
        let mut m = vec![0.0; p];
        for a in 0..n {
            for i in 0..p {
                b[i] = basis[i * n + a];
            }
            self.second_fundamental_form(x, u, &b, &mut m);
            for i in 0..p {
                for j in 0..p {
                    out[i * p + j] += m[i] * b[j] + b[i] * m[j];
                }
            }
        }
    }

    /// Second derivative of the tangent projector d²P_x\[u, v\] (p × p row-major).
    ///
    /// Default: four-point central differences of P along the retraction.
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let p = self.ambient_dim();
        let mut y = vec![0.0; p];
        let mut proj = vec![0.0; p * p];
        mixed_second_difference(x, u, v, out, |z, acc, sign| {
            self.project(z, &mut y);
            tangent_projector(self, &y, &mut proj);
            acc.iter_mut().zip(&proj).for_each(|(a, b)| *a += sign * b);
        });
    }

    /// Jacobian Dπ(z) of the closest-point projection at any z ∈ R^p (p × p row-major),
    /// needed because the spline's value between grid points is π of the multilinear
    /// interpolant, which lies slightly off N.
    ///
    /// Default: central differences of π, accurate to about 1e-9 relative.
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        let p = self.ambient_dim();
        let eps = 1e-6 * norm(z).max(1.0);
        let mut zp = z.to_vec();
        let mut yp = vec![0.0; p];
        let mut ym = vec![0.0; p];
        for j in 0..p {
            zp[j] = z[j] + eps;
            self.project(&zp, &mut yp);
            zp[j] = z[j] - eps;
            self.project(&zp, &mut ym);
            zp[j] = z[j];
            for i in 0..p {
                out[i * p + j] = (yp[i] - ym[i]) / (2.0 * eps);
            }
        }
    }

    /// The jet of π along a curve z(t) in R^p with jet `z` = (z, ż, z̈): the point π(z), the
    /// velocity Dπ(z) ż and the acceleration D²π(z)[ż, ż] + Dπ(z) z̈ of t ↦ π(z(t)) (the chain
    /// rule through the closest-point projection; see [`Jet`]).
    ///
    /// Default: central differences of π along z + t ż + t² z̈ / 2 (accuracy in the docs of
    /// [`Jet`]'s module: about 1e-8 relative for the velocity, 1e-7 for the acceleration).
    fn project_jet(&self, z: &Jet) -> Jet {
        jet::fd_project_jet(self, z)
    }

    /// The jet of the geodesic t ↦ exp_x(t v) at time `t`, for x on N and v ∈ T_xN: its point,
    /// velocity (the parallel transport of v) and acceleration in R^p (normal to N: a geodesic
    /// has no covariant acceleration).
    ///
    /// Default: [`Manifold::exp`] and central differences of it in t (the default `exp` is the
    /// projection retraction, not a geodesic: a manifold without closed-form geodesics should
    /// override `exp`).
    fn geodesic_jet(&self, x: &[f64], v: &[f64], t: f64) -> Jet {
        jet::fd_geodesic_jet(self, x, v, t)
    }

    /// The rate of change of the natural coordinates along a curve through x on N with
    /// velocity `v` (written to `out`, length `natural_dim()`): dθ/dt for angles, v itself
    /// where the natural coordinates are the embedding's.
    ///
    /// Default: `v` when `natural_dim() == ambient_dim()` (the natural coordinates are the
    /// embedding), else central differences of [`Manifold::to_natural`] along π(x + t v).
    fn tangent_to_natural(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        if self.natural_dim() == self.ambient_dim() {
            out.copy_from_slice(v);
        } else {
            let zero = vec![0.0; v.len()];
            out.copy_from_slice(&jet::fd_natural_jet(self, x, v, &zero).velocity);
        }
    }

    /// The second derivative of the natural coordinates along a curve through x on N with
    /// velocity `v` and acceleration `a` in R^p (written to `out`): d²θ/dt² for angles, `a`
    /// itself where the natural coordinates are the embedding's.
    ///
    /// Default: `a` when `natural_dim() == ambient_dim()`, else central second differences of
    /// [`Manifold::to_natural`] along π(x + t v + t² a / 2).
    fn acceleration_to_natural(&self, x: &[f64], v: &[f64], a: &[f64], out: &mut [f64]) {
        if self.natural_dim() == self.ambient_dim() {
            out.copy_from_slice(a);
        } else {
            out.copy_from_slice(&jet::fd_natural_jet(self, x, v, a).acceleration);
        }
    }

    /// Riemannian Hessian of f = ½ d²(·, y) at x on N, in the tangent basis `basis` at x
    /// (n × n row-major): the quadratic form v ↦ d²/dt² f(exp_x(t B v)) at 0.
    ///
    /// Default: the identity (the Hessian at y itself, i.e. a Gauss–Newton model), which is
    /// exact in flat directions. Built-in curved manifolds give the closed form.
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        let _ = (x, y, basis);
        let n = self.dim();
        out.iter_mut().for_each(|o| *o = 0.0);
        for a in 0..n {
            out[a * n + a] = 1.0;
        }
    }

    /// The geometry the solver may use in closed form (default [`KnownGeometry::General`]).
    fn known_geometry(&self) -> KnownGeometry {
        KnownGeometry::General
    }

    /// The manifold's global parallel frame and chart, if it has one (default `None`); see
    /// [`ParallelFrame`] for the contract, which the shared check suite verifies.
    fn parallel_frame(&self) -> Option<&dyn ParallelFrame> {
        None
    }

    /// The derivatives of the logarithm in both arguments, if the manifold offers them
    /// (default `None`); see [`LogDerivatives`]. Log-map differences need them on N without a
    /// [`Manifold::parallel_frame`].
    fn log_derivatives(&self) -> Option<&dyn LogDerivatives> {
        None
    }

    /// How far x and y on N are turned against each other, in radians: the geodesic distance
    /// on S^n, the rotation angle on SO(3), the largest factor's on products; 0 (the default)
    /// where N does not turn (R^p, surfaces). Neighbouring grid values of a curve more than a
    /// quarter turn (π/2) apart are a jump that the grid does not resolve: such a fit is
    /// reported as [`crate::StopReason::Unresolved`].
    fn turn(&self, _x: &[f64], _y: &[f64]) -> f64 {
        0.0
    }

    /// The manifold's boundary, if it has one (default `None`: every closed manifold); see
    /// [`Boundary`].
    fn boundary(&self) -> Option<&dyn Boundary> {
        None
    }

    /// Whether N is the affine space R^p ([`KnownGeometry::Affine`]): no curvature terms.
    fn is_affine(&self) -> bool {
        self.known_geometry() == KnownGeometry::Affine
    }

    /// Distance of any z ∈ R^p from N, |z − π(z)|.
    fn distance_from(&self, z: &[f64]) -> f64 {
        let mut y = vec![0.0; self.ambient_dim()];
        self.project(z, &mut y);
        z.iter()
            .zip(&y)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    }
}

/// ∂²/∂s∂t F(x + s u + t v) at 0 by the four-point central difference with step 1e-4 (relative
/// to |u|, |v|): `add(z, acc, ±1)` accumulates ±F(z) into `acc`, which ends up in `out`.
fn mixed_second_difference(
    x: &[f64],
    u: &[f64],
    v: &[f64],
    out: &mut [f64],
    mut add: impl FnMut(&[f64], &mut [f64], f64),
) {
    let scale = norm(u).max(norm(v)).max(1e-300);
    let eps = 1e-4 / scale;
    out.iter_mut().for_each(|o| *o = 0.0);
    let mut z = vec![0.0; x.len()];
    for (ss, tt, sign) in [
        (1.0, 1.0, 1.0),
        (1.0, -1.0, -1.0),
        (-1.0, 1.0, -1.0),
        (-1.0, -1.0, 1.0),
    ] {
        for i in 0..x.len() {
            z[i] = x[i] + eps * (ss * u[i] + tt * v[i]);
        }
        add(&z, out, sign);
    }
    out.iter_mut().for_each(|o| *o /= 4.0 * eps * eps);
}

/// Euclidean norm of a slice.
pub(crate) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// The tangent projector P(x) = B Bᵀ (p × p row-major) of `m` at x on N.
pub fn tangent_projector<M: Manifold + ?Sized>(m: &M, x: &[f64], out: &mut [f64]) {
    let (p, n) = (m.ambient_dim(), m.dim());
    let mut basis = vec![0.0; p * n];
    m.tangent_basis(x, &mut basis);
    for i in 0..p {
        for j in 0..p {
            out[i * p + j] = (0..n).map(|a| basis[i * n + a] * basis[j * n + a]).sum();
        }
    }
}

/// Remove the component of `v` tangent at x (leaving the normal part).
fn remove_tangential<M: Manifold + ?Sized>(m: &M, x: &[f64], v: &mut [f64]) {
    let (p, n) = (m.ambient_dim(), m.dim());
    let mut basis = vec![0.0; p * n];
    m.tangent_basis(x, &mut basis);
    for a in 0..n {
        let c: f64 = (0..p).map(|i| basis[i * n + a] * v[i]).sum();
        for i in 0..p {
            v[i] -= c * basis[i * n + a];
        }
    }
}

/// Check that every entry of a user value is finite; the message names the first offender.
pub(crate) fn check_finite(values: &[f64]) -> Result<(), String> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!("component {i} is not a finite number")),
        None => Ok(()),
    }
}

/// Check the number of natural coordinates of a user value; the message says what is wrong.
pub fn check_natural_len<M: Manifold + ?Sized>(m: &M, values: &[f64]) -> Result<(), String> {
    if values.len() != m.natural_dim() {
        return Err(format!(
            "expected {} numbers for {}, got {}",
            m.natural_dim(),
            m.name(),
            values.len()
        ));
    }
    Ok(())
}
