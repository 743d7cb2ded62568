//! The closest point of N = {A = 0, B ≥ τ} to z ∈ R³ and its Jacobian, by Newton's method on
//! the Lagrange (KKT) conditions.
//!
//! On the surface: x − z + μ ∇A(x) = 0, A(x) = 0 (4 unknowns); clamped onto the boundary
//! curve {A = 0, B = τ} of an open mesh: x − z + μ ∇A + ν ∇B = 0, A = 0, B = τ (5 unknowns).
//! Newton's matrix is the KKT matrix
//!
//!   K = [I + μ ∇²A (+ ν ∇²B), ∇A (, ∇B); ∇Aᵀ (; ∇Bᵀ), 0],
//!
//! and by the implicit function theorem Dπ(z) is the top-left 3 × 3 block of K⁻¹ (the right
//! side's derivative in z is (I; 0)): on the surface this is (I − t W)⁻¹ P with t = −μ|∇A|
//! and W the shape operator, written in a basis-free form.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::field::{FieldJet, PlaneField};

/// Where π(z) landed: the point, the multipliers, and the jet of the field there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Projected {
    pub x: Vector3<f64>,
    pub mu: f64,
    /// ν of the boundary constraint, `None` when π(z) is not clamped onto ∂N.
    pub nu: Option<f64>,
    pub jet: FieldJet,
    /// Whether Newton's method met its tolerance.
    pub converged: bool,
}

/// Newton iterations before giving up (each is quadratic near the solution; 3–5 suffice from
/// the closest mesh point).
const MAX_NEWTON: usize = 40;

/// The KKT matrix of the module docs, always 5 × 5: without the boundary constraint its last
/// row and column are those of the identity (ν stays 0), which leaves the solution unchanged
/// and keeps the matrix on the stack.
fn kkt(j: &FieldJet, mu: f64, nu: Option<f64>) -> SMatrix<f64, 5, 5> {
    let mut k = SMatrix::<f64, 5, 5>::zeros();
    let h = Matrix3::identity() + j.hess_a * mu + j.hess_b * nu.unwrap_or(0.0);
    for r in 0..3 {
        for c in 0..3 {
            k[(r, c)] = h[(r, c)];
        }
        k[(r, 3)] = j.grad_a[r];
        k[(3, r)] = j.grad_a[r];
        if nu.is_some() {
            k[(r, 4)] = j.grad_b[r];
            k[(4, r)] = j.grad_b[r];
        }
    }
    if nu.is_none() {
        k[(4, 4)] = 1.0;
    }
    k
}

/// Newton's method on the KKT system from x (with the multipliers fitted to z − x by least
/// squares), steps capped at `max_step`; `tau` = Some(τ) adds the constraint B = τ.
pub(super) fn newton(
    field: &PlaneField,
    z: &Vector3<f64>,
    mut x: Vector3<f64>,
    tau: Option<f64>,
    max_step: f64,
    tol: f64,
) -> Projected {
    let mut j = field.jet(&x);
    let (mut mu, mut nu) = multipliers(&j, z, &x, tau.is_some());
    let mut converged = false;
    for _ in 0..MAX_NEWTON {
        let mut rhs = SVector::<f64, 5>::zeros();
        let r = x - z + j.grad_a * mu + j.grad_b * nu.unwrap_or(0.0);
        for i in 0..3 {
            rhs[i] = -r[i];
        }
        rhs[3] = -j.a;
        if let Some(t) = tau {
            rhs[4] = -(j.b - t);
        }
        let Some(step) = kkt(&j, mu, nu).lu().solve(&rhs) else {
            break;
        };
        let dx = Vector3::new(step[0], step[1], step[2]);
        let len = dx.norm();
        let scale = if len > max_step { max_step / len } else { 1.0 };
        x += dx * scale;
        mu += step[3] * scale;
        if let Some(n) = nu.as_mut() {
            *n += step[4] * scale;
        }
        j = field.jet(&x);
        if len <= tol {
            converged = true;
            break;
        }
    }
    Projected {
        x,
        mu,
        nu,
        jet: j,
        converged,
    }
}

/// A slow but steady approach to a local minimum of |x − z| on A = 0 (and B = τ with `tau`),
/// for a start from which Newton's method did not converge (near a focal point, where the KKT
/// matrix is nearly singular): alternately move x halfway along the part of z − x tangent to
/// the constraints (capped at `max_step`) and return to them by minimum-norm Gauss–Newton
/// steps. `rounds` of them, then Newton's method finishes from there.
pub(super) fn descend(
    field: &PlaneField,
    z: &Vector3<f64>,
    mut x: Vector3<f64>,
    tau: Option<f64>,
    max_step: f64,
    rounds: usize,
) -> Vector3<f64> {
    // the constraint values and gradients at x: (A, ∇A) and, with `tau`, (B − τ, ∇B)
    let constraints = |x: &Vector3<f64>| {
        let j = field.jet(x);
        let mut rows = vec![(j.a, j.grad_a)];
        if let Some(t) = tau {
            rows.push((j.b - t, j.grad_b));
        }
        rows
    };
    // the minimum-norm correction −Jᵀ (J Jᵀ)⁻¹ c, and the projector onto ker J
    let solve = |rows: &[(f64, Vector3<f64>)]| -> (Vector3<f64>, Matrix3<f64>) {
        let gram =
            nalgebra::DMatrix::from_fn(rows.len(), rows.len(), |r, c| rows[r].1.dot(&rows[c].1));
        let Some(inv) = gram.try_inverse() else {
            return (Vector3::zeros(), Matrix3::identity());
        };
        let mut corr = Vector3::zeros();
        let mut range = Matrix3::zeros();
        for r in 0..rows.len() {
            for c in 0..rows.len() {
                corr -= rows[r].1 * (inv[(r, c)] * rows[c].0);
                range += rows[r].1 * rows[c].1.transpose() * inv[(r, c)];
            }
        }
        (corr, Matrix3::identity() - range)
    };
    for _ in 0..rounds {
        let (_, kernel) = solve(&constraints(&x));
        let mut t = kernel * (z - x);
        let len = t.norm();
        if len > max_step {
            t *= max_step / len;
        }
        x += t * 0.5;
        for _ in 0..4 {
            let c = solve(&constraints(&x)).0;
            let l = c.norm();
            x += if l > max_step { c * (max_step / l) } else { c };
        }
    }
    x
}

/// The multipliers (μ, ν) that best balance z − x = μ ∇A + ν ∇B (least squares).
fn multipliers(
    j: &FieldJet,
    z: &Vector3<f64>,
    x: &Vector3<f64>,
    clamped: bool,
) -> (f64, Option<f64>) {
    let r = z - x;
    if !clamped {
        let g2 = j.grad_a.norm_squared().max(1e-300);
        return (j.grad_a.dot(&r) / g2, None);
    }
    let (ga, gb) = (&j.grad_a, &j.grad_b);
    let m = nalgebra::Matrix2::new(ga.dot(ga), ga.dot(gb), ga.dot(gb), gb.dot(gb));
    let rhs = nalgebra::Vector2::new(ga.dot(&r), gb.dot(&r));
    match m.lu().solve(&rhs) {
        Some(s) => (s[0], Some(s[1])),
        None => (0.0, Some(0.0)),
    }
}

/// Dπ(z) at a projection `p` of z: the top-left block of K⁻¹ (module docs), row-major.
pub(super) fn jacobian(p: &Projected, out: &mut [f64]) {
    let k = kkt(&p.jet, p.mu, p.nu);
    let mut rhs = SMatrix::<f64, 5, 3>::zeros();
    for i in 0..3 {
        rhs[(i, i)] = 1.0;
    }
    match k.lu().solve(&rhs) {
        Some(s) => {
            for r in 0..3 {
                for c in 0..3 {
                    out[r * 3 + c] = s[(r, c)];
                }
            }
        }
        // a focal point of N: π jumps, take the tangent projector
        None => {
            let n = p.jet.grad_a.normalize();
            for r in 0..3 {
                for c in 0..3 {
                    out[r * 3 + c] = f64::from(u8::from(r == c)) - n[r] * n[c];
                }
            }
        }
    }
}
