//! The rotation group SO(3) ⊂ R^9 (Sec. 3.3 of the paper).
//!
//! A rotation matrix R is stored as its nine entries **row-major**, x[3i + j] = R_ij, and
//! SO(3) carries the metric induced by this embedding, the Frobenius inner product
//! ⟨A, B⟩ = tr(AᵀB). The paper calls the induced distance "the absolute value of the rotation
//! angle"; with the Frobenius metric it is **√2 times** the angle:
//!
//! > **d(R₁, R₂) = ‖log(R₁ᵀR₂)‖_F = √2 θ, so d² = 2θ²**, where θ ∈ [0, π] is the angle of the
//! > rotation R₁ᵀR₂. A tangent vector RΩ (Ω = [ω]× skew) has length |RΩ|_F = √2 |ω|.
//!
//! Every method here (`dist2`, `log`, the Hessian) uses this metric, so a data term built on
//! `dist2` weighs a rotation error θ as 2θ² (a constant factor against the paper's θ²);
//! [`SO3::rotation_angle`] converts back to the angle (θ = d / √2). The metric is
//! bi-invariant, so geodesics are R exp(tΩ) whatever the scale.
//!
//! * **projection**: the closest rotation in the Frobenius norm (the polar factor with the
//!   determinant fix): with the SVD z = U Σ Vᵀ, σ₁ ≥ σ₂ ≥ σ₃ ≥ 0, π(z) = U diag(1, 1, δ) Vᵀ,
//!   δ = det(U) det(V) = sign det z (for det z < 0 the smallest singular direction is
//!   flipped). It is unique and smooth iff σ₂ + δσ₃ > 0. Where it is not (rank ≤ 1, or
//!   det z < 0 with σ₂ = σ₃, e.g. a reflection), the same formula still returns *a* closest
//!   rotation, deterministically (nalgebra's SVD), but π is discontinuous there. The zero
//!   matrix maps to the identity, and so does input with a non-finite entry. The SVD is
//!   nalgebra's general one (its 3 × 3 special case goes through the eigenvalues of zᵀz and
//!   loses half the digits of small singular values); its polar factor is only accurate to
//!   ~1e-11, so it is polished by Newton's method on the optimality condition
//!   skew(Rᵀz) = 0 (quadratic convergence; the result satisfies it to round-off).
//! * **tangent space**: T_R = {RΩ : Ω skew}; basis b_a = R E_a / √2 with the generators
//!   E_a = [e_a]× (orthonormal: ⟨RE_a, RE_b⟩ = 2δ_ab). Coordinates c in this basis are the
//!   rotation vector scaled by √2: Σ c_a b_a = R [c/√2]×. Projector P_R(M) = (M − R Mᵀ R)/2.
//! * **log / exp**: log_R₁(R₂) = R₁ [ω]× with ω the rotation vector of R₁ᵀR₂ (|ω| = θ ≤ π),
//!   computed from a quaternion by Shepperd's method and θ = 2 atan2(|q_v|, q_w): accurate at
//!   θ → 0 *and* θ → π (nalgebra's `Rotation3::angle` uses acos of the trace and its `axis`
//!   the antisymmetric part, both of which lose digits near π). At θ = π exactly both ±ω are
//!   minimising; the one whose largest component is positive is returned. exp by Rodrigues'
//!   formula with stable coefficients sin θ/θ and 2 sin²(θ/2)/θ².
//! * **curvature** (R(s, t) a surface in SO(3) with R_s = U, R_t = V):
//!   Π(RΩ₁, RΩ₂) = R(Ω₁Ω₂ + Ω₂Ω₁)/2 (polar factor of I + A is I + A + A²/2 + O(A³));
//!   dP[U](M) = −(U MᵀR + R MᵀU)/2; d²P[U, V](M) = −(W MᵀR + U MᵀV + V MᵀU + R MᵀW)/2 with
//!   W = R_st = Π(U, V).
//! * **Jacobian of π** at any z, with R = π(z) and S = Rᵀz (symmetric): differentiating
//!   z = RS gives dR = RΩ with the Sylvester equation SΩ + ΩS = Rᵀdz − dzᵀR, which for
//!   Ω = [ω]× reads ((tr S) I − S) ω = 2 vee(skew(Rᵀdz)) (a 3 × 3 solve per column; the matrix
//!   has eigenvalues λ_i + λ_j, λ the eigenvalues of S, positive where π is smooth). Where it
//!   is singular (π not differentiable) the column is set to 0.
//! * **jet of π** along z(t): with C = Rᵀż, R' = RΩ solves ΩS + SΩ = C − Cᵀ as above, and
//!   S' = C − ΩS (from Rᵀż = ΩS + S'). Differentiating once more, Ω'S + SΩ' = D − Dᵀ − ΩS' − S'Ω
//!   with D = C' = −ΩC + Rᵀz̈, solved for Ω' by the same 3 × 3 system; then
//!   R'' = R(Ω² + Ω'). (This is the "polar factor" rule: R'' is exact, not a difference.)
//! * **geodesics** are one-parameter subgroups (bi-invariant metric): exp_R(tRΩ) = R exp(tΩ),
//!   velocity R exp(tΩ) Ω, acceleration R exp(tΩ) Ω².
//! * **Hessian of ½d²(·, Y)** at R: SO(3) is a symmetric space, so the Hessian of ½r² at
//!   distance r along a unit-speed geodesic with tangent T is 1 along T and √κ r cot(√κ r) on
//!   each eigenspace of the Jacobi operator X ↦ R(X, T)T = −¼[[X, T], T] (bi-invariant
//!   metric). For T = R[ω̂]×/√2 (unit in the Frobenius norm) and X ⊥ T that operator is
//!   X ↦ X/8 — this is where the factor 2 of the metric enters: κ = 1/8, not 1/4. With
//!   r = √2 θ, √κ r = θ/2, so in the orthonormal basis the Hessian is
//!   e eᵀ + (θ/2) cot(θ/2) (I − e eᵀ), e the unit vector of log_R(Y): 1 along the geodesic,
//!   (θ/2) cot(θ/2) across it (1 at θ = 0, 0 at the cut locus θ = π, where d² stops being
//!   smooth). The shared suite checks it against second differences of ½d².

use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};

use super::{check_finite, InputTolerance, Jet, LogDerivatives, Manifold};

/// The rotation group SO(3), embedded in R^9 as row-major 3 × 3 matrices with the
/// Frobenius metric (d² = 2θ², see the module docs). Values are nine matrix entries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[allow(clippy::upper_case_acronyms)]
pub struct SO3;

/// The rotation matrix of nine row-major entries (the first nine of `x`), as stored.
fn matrix(x: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(&x[..9])
}

/// Write the nine entries of m row-major into out[..9].
fn store(m: &Matrix3<f64>, out: &mut [f64]) {
    out[..9].copy_from_slice(&SO3::entries(m));
}

/// The vector of the skew part of m: vee((m − mᵀ)/2).
fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// Unit quaternion (w, v) of a rotation matrix by Shepperd's method (pivot on the largest of
/// trace and diagonal entries, so no division by a small number), sign fixed so that w ≥ 0.
fn quaternion(r: &Matrix3<f64>) -> (f64, Vector3<f64>) {
    let (r00, r11, r22) = (r[(0, 0)], r[(1, 1)], r[(2, 2)]);
    let tr = r00 + r11 + r22;
    let (w, v);
    if tr >= r00 && tr >= r11 && tr >= r22 {
        w = 0.5 * (1.0 + tr).max(0.0).sqrt();
        let f = 0.25 / w;
        v = Vector3::new(
            (r[(2, 1)] - r[(1, 2)]) * f,
            (r[(0, 2)] - r[(2, 0)]) * f,
            (r[(1, 0)] - r[(0, 1)]) * f,
        );
    } else if r00 >= r11 && r00 >= r22 {
        let x = 0.5 * (1.0 + r00 - r11 - r22).max(0.0).sqrt();
        let f = 0.25 / x;
        w = (r[(2, 1)] - r[(1, 2)]) * f;
        v = Vector3::new(x, (r[(0, 1)] + r[(1, 0)]) * f, (r[(0, 2)] + r[(2, 0)]) * f);
    } else if r11 >= r22 {
        let y = 0.5 * (1.0 - r00 + r11 - r22).max(0.0).sqrt();
        let f = 0.25 / y;
        w = (r[(0, 2)] - r[(2, 0)]) * f;
        v = Vector3::new((r[(0, 1)] + r[(1, 0)]) * f, y, (r[(1, 2)] + r[(2, 1)]) * f);
    } else {
        let z = 0.5 * (1.0 - r00 - r11 + r22).max(0.0).sqrt();
        let f = 0.25 / z;
        w = (r[(1, 0)] - r[(0, 1)]) * f;
        v = Vector3::new((r[(0, 2)] + r[(2, 0)]) * f, (r[(1, 2)] + r[(2, 1)]) * f, z);
    }
    if w < 0.0 {
        (-w, -v)
    } else {
        (w, v)
    }
}

/// Rotation vector ω (|ω| = θ ∈ [0, π]) of a rotation matrix: the robust matrix logarithm.
fn log_vec(r: &Matrix3<f64>) -> Vector3<f64> {
    let (w, v) = quaternion(r);
    let s = v.norm();
    if s == 0.0 {
        return Vector3::zeros();
    }
    // θ = 2 atan2(s, w); ω = θ v / s (atan2(s, w)/s → 1/w smoothly as s → 0).
    v * (2.0 * s.atan2(w) / s)
}

/// Rotation angle θ ∈ [0, π] of a rotation matrix.
fn angle_of(r: &Matrix3<f64>) -> f64 {
    let (w, v) = quaternion(r);
    2.0 * v.norm().atan2(w)
}

/// exp([ω]×) by Rodrigues: I + (sin θ/θ) K + (2 sin²(θ/2)/θ²) K².
fn exp_vec(w: &Vector3<f64>) -> Matrix3<f64> {
    let t = w.norm();
    let (a, b) = if t < 1e-8 {
        (1.0 - t * t / 6.0, 0.5 - t * t / 24.0)
    } else {
        let h = (0.5 * t).sin() / t;
        (t.sin() / t, 2.0 * h * h)
    };
    let k = w.cross_matrix();
    Matrix3::identity() + (k * a + k * k * b)
}

/// (θ/2) cot(θ/2), with its Taylor series near 0.
fn half_theta_cot(theta: f64) -> f64 {
    let h = 0.5 * theta;
    if h.abs() < 1e-4 {
        1.0 - h * h / 3.0
    } else {
        h * h.cos() / h.sin()
    }
}

/// The closest rotation to z (see the module docs), or `None` for non-finite input.
///
/// nalgebra's SVD gives the polar factor to only about 1e-11 (the asymmetry of Rᵀz, which
/// vanishes at the exact polar factor, reaches 1e-10 on random input near SO(3)); the
/// finite-difference curvature defaults divide that by ε² = 1e-8. So the SVD result is
/// polished by Newton's method on the optimality condition skew(Rᵀz) = 0: with S = Rᵀz,
/// R ← R exp([ω]×), ((tr S) I − sym S) ω = 2 vee(skew S). Convergence is quadratic, and the
/// step is skipped where the system is singular or the step is not small (degenerate z).
///
/// Near SO(3) (det z > 0, max |zᵀz − I| ≤ [`NEAR_ROTATION`]) the SVD is replaced by the
/// Newton–Schulz iteration R ← R (3I − RᵀR)/2 from R = z, which keeps the polar factor of
/// its iterate and converges quadratically to it (|I − RᵀR| ← ¾|I − RᵀR|² + O(|·|³)), in at
/// most 5 steps from the threshold; the same polish follows.
fn closest_rotation(z: &[f64]) -> Option<Matrix3<f64>> {
    if z[..9].iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut r = match newton_schulz(&matrix(z)) {
        Some(r) => r,
        None => svd_rotation(z)?,
    };
    let z = matrix(z);
    for _ in 0..3 {
        let s = r.tr_mul(&z);
        let Some(w) = sylvester_solve(&s, &(vee(&s) * 2.0)) else {
            break;
        };
        let step = w.norm();
        if step >= 1e-3 {
            break;
        }
        r *= exp_vec(&w);
        if step < 1e-15 {
            break;
        }
    }
    Some(r)
}

/// Largest max |zᵀz − I| for which [`closest_rotation`] iterates instead of the SVD (the
/// Newton–Schulz iteration converges for singular values in (0, √3); at this threshold they
/// lie in [0.5, 1.3]).
const NEAR_ROTATION: f64 = 0.25;

/// The polar factor of z near SO(3) by the Newton–Schulz iteration (see
/// [`closest_rotation`]), or `None` where z is not near SO(3).
fn newton_schulz(z: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let id = Matrix3::identity();
    if z.determinant() <= 0.0 || (z.tr_mul(z) - id).abs().max() > NEAR_ROTATION {
        return None;
    }
    let mut r = *z;
    for _ in 0..8 {
        let g = r.tr_mul(&r);
        if (g - id).abs().max() <= 1e-15 {
            break;
        }
        r *= (id * 3.0 - g) * 0.5;
    }
    Some(r)
}

/// U diag(1, 1, δ) Vᵀ from the SVD z = U Σ Vᵀ, δ = det(U Vᵀ) (δ = −1 flips the smallest
/// singular direction); `None` where the SVD fails.
fn svd_rotation(z: &[f64]) -> Option<Matrix3<f64>> {
    // nalgebra's general SVD (DMatrix avoids the Matrix3 special case, which works with the
    // eigenvalues of zᵀz and loses half the digits of small singular values).
    let svd = DMatrix::from_row_slice(3, 3, &z[..9]).svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let mut u = Matrix3::from_fn(|i, j| u[(i, j)]);
    let vt = Matrix3::from_fn(|i, j| vt[(i, j)]);
    if u.determinant() * vt.determinant() < 0.0 {
        u.column_mut(2).neg_mut();
    }
    Some(u * vt)
}

/// Solve S[ω]× + [ω]×S = [k]× for symmetric S (the symmetric part of `s` is used), i.e.
/// ((tr S) I − S) ω = k; `None` if that matrix is singular.
fn sylvester_solve(s: &Matrix3<f64>, k: &Vector3<f64>) -> Option<Vector3<f64>> {
    let tr = s[(0, 0)] + s[(1, 1)] + s[(2, 2)];
    let a = Matrix3::from_fn(|i, j| {
        let sym = 0.5 * (s[(i, j)] + s[(j, i)]);
        if i == j {
            tr - sym
        } else {
            -sym
        }
    });
    let w = a.try_inverse()? * k;
    w.iter().all(|v| v.is_finite()).then_some(w)
}

/// Projection of an ambient vector onto T_R: R skew(Rᵀ M).
fn tangent_part(r: &Matrix3<f64>, m: &[f64]) -> Matrix3<f64> {
    r * vee(&r.tr_mul(&matrix(m))).cross_matrix()
}

/// Π(U, V) = R (Ω₁Ω₂ + Ω₂Ω₁)/2 with Ω = Rᵀ U (skew part).
fn sff(r: &Matrix3<f64>, u: &[f64], v: &[f64]) -> Matrix3<f64> {
    let o1 = vee(&r.tr_mul(&matrix(u))).cross_matrix();
    let o2 = vee(&r.tr_mul(&matrix(v))).cross_matrix();
    r * ((o1 * o2 + o2 * o1) * 0.5)
}

impl SO3 {
    /// SO(3) with the Frobenius metric of R^9.
    pub fn new() -> Self {
        SO3
    }

    /// The 3 × 3 matrix of nine row-major entries (the first nine of `x`), as given: no
    /// projection, so it is a rotation only if `x` is one.
    pub fn matrix(x: &[f64]) -> Matrix3<f64> {
        matrix(x)
    }

    /// The nine row-major entries of a 3 × 3 matrix: the point of R^9 this crate stores.
    pub fn entries(m: &Matrix3<f64>) -> [f64; 9] {
        let mut out = [0.0; 9];
        out.copy_from_slice(m.transpose().as_slice());
        out
    }

    /// The nine row-major entries of a nalgebra rotation.
    pub fn from_rotation(r: &Rotation3<f64>) -> [f64; 9] {
        SO3::entries(r.matrix())
    }

    /// The nalgebra rotation of nine row-major entries (projected onto SO(3) first, so the
    /// result is always a proper rotation).
    pub fn to_rotation(x: &[f64]) -> Rotation3<f64> {
        Rotation3::from_matrix_unchecked(closest_rotation(x).unwrap_or_else(Matrix3::identity))
    }

    /// The rotation `exp([ω]×)` of a rotation vector ω (axis times angle in radians), row-major.
    pub fn from_scaled_axis(omega: [f64; 3]) -> [f64; 9] {
        SO3::entries(&exp_vec(&Vector3::from(omega)))
    }

    /// The rotation vector ω (|ω| ∈ [0, π]) of a rotation matrix (row-major), stable near 0
    /// and π; at exactly π the sign making the largest component positive.
    pub fn scaled_axis(x: &[f64]) -> [f64; 3] {
        log_vec(&matrix(x)).into()
    }

    /// The angle θ ∈ [0, π] (radians) of the rotation taking x to y, i.e. of xᵀy; equal to
    /// d(x, y) / √2 in this crate's metric.
    pub fn rotation_angle(x: &[f64], y: &[f64]) -> f64 {
        angle_of(&matrix(x).tr_mul(&matrix(y)))
    }

    /// [`SO3::rotation_angle`] in degrees.
    pub fn rotation_angle_degrees(x: &[f64], y: &[f64]) -> f64 {
        SO3::rotation_angle(x, y).to_degrees()
    }
}

impl Manifold for SO3 {
    fn ambient_dim(&self) -> usize {
        9
    }
    fn dim(&self) -> usize {
        3
    }
    fn natural_dim(&self) -> usize {
        9
    }
    fn name(&self) -> String {
        "rotations SO(3)".into()
    }
    /// The rotation angle θ = d / √2 of x⁻¹y.
    fn turn(&self, x: &[f64], y: &[f64]) -> f64 {
        angle_of(&matrix(x).tr_mul(&matrix(y)))
    }
    /// In closed form (see the `log_jet` module).
    fn log_derivatives(&self) -> Option<&dyn LogDerivatives> {
        Some(self)
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        store(&closest_rotation(x).unwrap_or_else(Matrix3::identity), out);
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        let r = matrix(x);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        for a in 0..3 {
            let b = SO3::entries(&(r * Vector3::ith(a, 1.0).cross_matrix()));
            for i in 0..9 {
                basis[i * 3 + a] = s * b[i];
            }
        }
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        let r = matrix(x);
        let w = log_vec(&r.tr_mul(&matrix(y)));
        store(&(r * w.cross_matrix()), v);
    }
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let r = matrix(x);
        let w = vee(&r.tr_mul(&matrix(v)));
        store(&(r * exp_vec(&w)), out);
    }
    fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
        let t = angle_of(&matrix(x).tr_mul(&matrix(y)));
        2.0 * t * t
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        self.from_natural_within(natural, InputTolerance::Strict, out)
            .map(drop)
    }
    /// The deviation is max_ij |(RᵀR − I)_ij|; a matrix of determinant −1 is refused under
    /// either tolerance; an accepted one is replaced by its closest rotation (the polar
    /// factor).
    fn from_natural_within(
        &self,
        natural: &[f64],
        tolerance: InputTolerance,
        out: &mut [f64],
    ) -> Result<f64, String> {
        check_finite(natural)?;
        let r = matrix(natural);
        let err = (r.tr_mul(&r) - Matrix3::identity()).abs().max();
        if !tolerance.accepts(err) {
            return Err(format!(
                "is not orthonormal (max |RᵀR − I| = {err:.3e}, {})",
                tolerance.allowed("")
            ));
        }
        if r.determinant() < 0.0 {
            return Err("has determinant -1: a reflection, not a rotation".into());
        }
        self.project(natural, out);
        Ok(err)
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        out[..9].copy_from_slice(&x[..9]);
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        store(&sff(&matrix(x), u, v), out);
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        // dP[U](M) = −(U MᵀR + R MᵀU)/2: entry ((i,j),(k,l)) = −(U_il R_kj + R_il U_kj)/2.
        let r = matrix(x);
        let u = tangent_part(&r, u);
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    for l in 0..3 {
                        out[(3 * i + j) * 9 + 3 * k + l] =
                            -0.5 * (u[(i, l)] * r[(k, j)] + r[(i, l)] * u[(k, j)]);
                    }
                }
            }
        }
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let r = matrix(x);
        let w = sff(&r, u, v);
        let u = tangent_part(&r, u);
        let v = tangent_part(&r, v);
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    for l in 0..3 {
                        let (il, kj) = ((i, l), (k, j));
                        out[(3 * i + j) * 9 + 3 * k + l] =
                            -0.5 * (w[il] * r[kj] + u[il] * v[kj] + v[il] * u[kj] + r[il] * w[kj]);
                    }
                }
            }
        }
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        // dR = R[ω]× with ((tr S) I − S) ω = 2 vee(skew(Rᵀ dz)), S = Rᵀz, for dz = e_k e_lᵀ.
        out[..81].iter_mut().for_each(|o| *o = 0.0);
        let Some(r) = closest_rotation(z) else {
            return;
        };
        let s = r.tr_mul(&matrix(z));
        for k in 0..3 {
            for l in 0..3 {
                // Rᵀ e_k e_lᵀ has row i = R_ki e_lᵀ.
                let mut rtdz = Matrix3::zeros();
                for i in 0..3 {
                    rtdz[(i, l)] = r[(k, i)];
                }
                let Some(w) = sylvester_solve(&s, &(vee(&rtdz) * 2.0)) else {
                    continue;
                };
                let dr = SO3::entries(&(r * w.cross_matrix()));
                for (a, v) in dr.iter().enumerate() {
                    out[a * 9 + 3 * k + l] = *v;
                }
            }
        }
    }
    fn project_jet(&self, z: &Jet) -> Jet {
        let mut point = vec![0.0; 9];
        let Some(r) = closest_rotation(&z.point) else {
            self.project(&z.point, &mut point);
            return Jet::at_rest(point);
        };
        store(&r, &mut point);
        let s = r.tr_mul(&matrix(&z.point));
        // R' = RΩ: ((tr S) I − S) ω = vee(C − Cᵀ) = 2 vee(skew C), C = Rᵀż
        let c = r.tr_mul(&matrix(&z.velocity));
        let Some(w) = sylvester_solve(&s, &(vee(&c) * 2.0)) else {
            return Jet::at_rest(point);
        };
        let o = w.cross_matrix();
        let ds = c - o * s;
        let d = -o * c + r.tr_mul(&matrix(&z.acceleration));
        let rhs = d - d.transpose() - o * ds - ds * o;
        // rhs is skew: vee(rhs) is its vector
        let dw = sylvester_solve(&s, &vee(&rhs)).unwrap_or_else(Vector3::zeros);
        let (mut velocity, mut acceleration) = (vec![0.0; 9], vec![0.0; 9]);
        store(&(r * o), &mut velocity);
        store(&(r * (o * o + dw.cross_matrix())), &mut acceleration);
        Jet::new(point, velocity, acceleration)
    }
    fn geodesic_jet(&self, x: &[f64], v: &[f64], t: f64) -> Jet {
        let r = matrix(x);
        let w = vee(&r.tr_mul(&matrix(v)));
        let o = w.cross_matrix();
        let rt = r * exp_vec(&(w * t));
        let (mut point, mut velocity, mut acceleration) =
            (vec![0.0; 9], vec![0.0; 9], vec![0.0; 9]);
        store(&rt, &mut point);
        store(&(rt * o), &mut velocity);
        store(&(rt * o * o), &mut acceleration);
        Jet::new(point, velocity, acceleration)
    }
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        let r = matrix(x);
        let w = log_vec(&r.tr_mul(&matrix(y)));
        let theta = w.norm();
        let c = half_theta_cot(theta);
        let lg = SO3::entries(&(r * w.cross_matrix()));
        let len = std::f64::consts::SQRT_2 * theta; // |log|_F
        let mut e = [0.0; 3];
        if len > 0.0 {
            for (a, ea) in e.iter_mut().enumerate() {
                *ea = (0..9).map(|i| basis[i * 3 + a] * lg[i]).sum::<f64>() / len;
            }
        }
        for a in 0..3 {
            for b in 0..3 {
                let id = if a == b { 1.0 } else { 0.0 };
                out[a * 3 + b] = e[a] * e[b] + c * (id - e[a] * e[b]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::testing::{
        check_manifold, check_pairs, fd_half_dist2_hessian, random_rotation, Rng, FD2,
    };
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    const IDENTITY: [f64; 9] = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];

    fn max_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
    }

    /// a b of row-major entries.
    fn mul(a: &[f64], b: &[f64]) -> [f64; 9] {
        SO3::entries(&(matrix(a) * matrix(b)))
    }

    /// aᵀ b of row-major entries.
    fn mul_tn(a: &[f64], b: &[f64]) -> [f64; 9] {
        SO3::entries(&matrix(a).tr_mul(&matrix(b)))
    }

    /// exp([ω]×), row-major.
    fn exp_of(w: [f64; 3]) -> [f64; 9] {
        SO3::from_scaled_axis(w)
    }

    #[test]
    fn passes_the_shared_suite() {
        check_manifold(&SO3, &|r: &mut Rng| random_rotation(r), 25);
    }

    /// Pairs R, R exp(θ[n]×) with θ between 179° and 180°.
    fn near_pi_pair(r: &mut Rng) -> (Vec<f64>, Vec<f64>) {
        let x = random_rotation(r);
        let n = r.unit_vector(3);
        let theta = (179.0 + r.uniform()).to_radians();
        let q = exp_of([theta * n[0], theta * n[1], theta * n[2]]);
        (x.clone(), mul(&x, &q).to_vec())
    }

    #[test]
    fn passes_the_pair_checks_near_pi() {
        check_pairs(&SO3, &near_pi_pair, 25);
    }

    #[test]
    fn distance_is_sqrt2_times_the_angle() {
        let m = SO3;
        let id = IDENTITY;
        for (axis, deg) in [
            ([0.0, 0.0, 1.0], 90.0),
            ([1.0, 0.0, 0.0], 30.0),
            ([1.0, 1.0, 1.0], 120.0),
            ([0.0, 1.0, 0.0], 180.0),
            ([0.3, -0.5, 0.2], 179.999),
            ([0.3, -0.5, 0.2], 1e-6),
        ] {
            let a = Vector3::new(axis[0], axis[1], axis[2]).normalize();
            let rot =
                Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(a), f64::to_radians(deg));
            let r = SO3::from_rotation(&rot);
            let theta = f64::to_radians(deg);
            let d2 = m.dist2(&id, &r);
            assert!(
                (d2 - 2.0 * theta * theta).abs() <= 1e-13 * (1.0 + d2),
                "{deg}°: d² = {d2}"
            );
            assert!((SO3::rotation_angle(&id, &r) - theta).abs() < 1e-13);
            assert!((SO3::rotation_angle_degrees(&r, &id) - deg).abs() < 1e-11);
            let mut v = [0.0; 9];
            m.log(&id, &r, &mut v);
            let fro2: f64 = v.iter().map(|a| a * a).sum();
            assert!((fro2 - 2.0 * theta * theta).abs() <= 1e-13 * (1.0 + fro2));
        }
        // 90° about z: [[0, −1, 0], [1, 0, 0], [0, 0, 1]]
        let rz = [0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        assert!((m.dist2(&id, &rz) - 2.0 * (PI / 2.0).powi(2)).abs() < 1e-14);
    }

    #[test]
    fn log_is_accurate_near_pi_and_near_zero() {
        let m = SO3;
        let mut rng = Rng::new(11);
        for deg in [179.0, 179.9, 179.999, 179.99999, 180.0, 1e-3, 1e-9] {
            for _ in 0..20 {
                let x = random_rotation(&mut rng);
                let n = rng.unit_vector(3);
                let theta = f64::to_radians(deg);
                let w = [theta * n[0], theta * n[1], theta * n[2]];
                let y = mul(&x, &exp_of(w));
                let mut v = [0.0; 9];
                m.log(&x, &y, &mut v);
                let got: [f64; 3] = vee(&matrix(&mul_tn(&x, &v))).into();
                // At exactly π (and within round-off of it) ±ω are both correct.
                let err = if deg == 180.0 {
                    max_diff(&got, &w).min(max_diff(&got, &w.map(|a| -a)))
                } else {
                    max_diff(&got, &w)
                };
                assert!(
                    err <= 1e-13,
                    "{deg}°: log error {err:e}, got {got:?}, want {w:?}"
                );
                let mut e = [0.0; 9];
                m.exp(&x, &v, &mut e);
                assert!(max_diff(&e, &y) <= 1e-14, "{deg}°: exp(log) error");
                let t = SO3::rotation_angle(&x, &y);
                assert!(
                    (t - theta).abs() <= 1e-13 * theta.max(1e-3),
                    "{deg}°: angle {t} vs {theta}"
                );
            }
        }
    }

    #[test]
    fn log_at_exactly_pi_is_deterministic() {
        let x = IDENTITY;
        let y = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0]; // π about x
        let w = SO3::scaled_axis(&y);
        assert_eq!(w, [PI, 0.0, 0.0]);
        let y2 = [-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0]; // π about z
        assert_eq!(SO3::scaled_axis(&y2), [0.0, 0.0, PI]);
        let mut v = [0.0; 9];
        SO3.log(&x, &y, &mut v);
        assert!((SO3.dist2(&x, &y) - 2.0 * PI * PI).abs() < 1e-13);
    }

    #[test]
    fn hessian_matches_finite_differences_near_pi() {
        // Beyond the 0.8 shrink of the shared suite: 170°, 179° and 179.9° pairs directly.
        let mut rng = Rng::new(5);
        for deg in [170.0f64, 179.0, 179.9] {
            let x = random_rotation(&mut rng);
            let n = rng.unit_vector(3);
            let t = deg.to_radians();
            let y = mul(&x, &exp_of([t * n[0], t * n[1], t * n[2]]));
            let mut b = [0.0; 27];
            SO3.tangent_basis(&x, &mut b);
            let mut h = [0.0; 9];
            SO3.half_dist2_hessian(&x, &y, &b, &mut h);
            // Step h = 5e-4: the stencil (tangent steps up to √2 h, i.e. angle steps up to h)
            // stays inside the distance 1.7e-3 rad to the cut locus at 179.9°; round-off in
            // the second differences ≈ 1e-15 · 20 / h² ≈ 1e-7.
            let fd = fd_half_dist2_hessian(&SO3, &x, &y, &b, 5e-4);
            let err = max_diff(&h, &fd);
            assert!(err <= FD2, "{deg}°: Hessian {h:?} vs FD {fd:?}: {err:e}");
            // eigenvalues 1 and (θ/2)cot(θ/2) (twice)
            let tr: f64 = h[0] + h[4] + h[8];
            assert!((tr - 1.0 - 2.0 * half_theta_cot(t)).abs() < 1e-12);
        }
    }

    #[test]
    fn from_natural_rejects_reflections_and_non_orthonormal_matrices() {
        let m = SO3;
        let mut out = [0.0; 9];
        let reflection = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0];
        assert_eq!(
            m.from_natural(&reflection, &mut out).unwrap_err(),
            "has determinant -1: a reflection, not a rotation"
        );
        let sheared = [1.0, 0.01, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let e = m.from_natural(&sheared, &mut out).unwrap_err();
        assert!(
            e.starts_with("is not orthonormal (max |RᵀR − I| = 1.000e-2"),
            "{e}"
        );
        let scaled = IDENTITY.map(|a| 2.0 * a);
        assert!(m
            .from_natural(&scaled, &mut out)
            .unwrap_err()
            .starts_with("is not orthonormal"));
        let mut nan = IDENTITY;
        nan[4] = f64::NAN;
        assert_eq!(
            m.from_natural(&nan, &mut out).unwrap_err(),
            "component 4 is not a finite number"
        );
        // within tolerance: accepted and projected exactly
        let nearly = [1.0, 1e-7, 0.0, -1e-7, 1.0, 0.0, 0.0, 0.0, 1.0];
        m.from_natural(&nearly, &mut out).unwrap();
        let rtr = mul_tn(&out, &out);
        assert!(max_diff(&rtr, &IDENTITY) < 1e-15);
    }

    #[test]
    fn projection_is_the_polar_factor() {
        let mut rng = Rng::new(9);
        for _ in 0..20 {
            let r = random_rotation(&mut rng);
            // z = R S with S symmetric positive definite → π(z) = R
            let a: Vec<f64> = rng.normal_vec(9).iter().map(|v| 0.3 * v).collect();
            let mut s = IDENTITY;
            for i in 0..3 {
                for j in 0..3 {
                    s[3 * i + j] += 0.5 * (a[3 * i + j] + a[3 * j + i]);
                }
            }
            let z = mul(&r, &s);
            let mut p = [0.0; 9];
            SO3.project(&z, &mut p);
            assert!(max_diff(&p, &r) < 1e-13, "{p:?} vs {r:?}");
        }
        // Degenerate input: deterministic, and a rotation.
        let mut p = [0.0; 9];
        SO3.project(&[0.0; 9], &mut p);
        assert_eq!(p, IDENTITY);
        SO3.project(&[f64::NAN; 9], &mut p);
        assert_eq!(p, IDENTITY);
        // det < 0: the smallest singular direction is flipped.
        SO3.project(&[2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -0.5], &mut p);
        assert!(max_diff(&p, &IDENTITY) < 1e-15, "{p:?}");
        for z in [
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0],
        ] {
            SO3.project(&z, &mut p);
            assert!(max_diff(&mul_tn(&p, &p), &IDENTITY) < 1e-14);
            assert!(Matrix3::from_row_slice(&p).determinant() > 0.0);
        }
    }

    #[test]
    fn projection_satisfies_the_polar_condition_to_round_off() {
        // At the closest rotation R of z, Rᵀz is symmetric. nalgebra's SVD alone leaves an
        // asymmetry up to ~1e-10 here; the Newton polish brings it to round-off.
        let mut rng = Rng::new(1);
        for case in 0..2000 {
            let x = random_rotation(&mut rng);
            let sc = [1e-1, 1e-3, 1e-4, 1e-6, 0.5][case % 5];
            let z: Vec<f64> = x.iter().map(|a| a + sc * rng.normal()).collect();
            let mut r = [0.0; 9];
            SO3.project(&z, &mut r);
            let s = mul_tn(&r, &z);
            let asym = max_diff(&s, &[s[0], s[3], s[6], s[1], s[4], s[7], s[2], s[5], s[8]]);
            assert!(asym <= 4e-15, "case {case}: asymmetry of Rᵀz {asym:e}");
            assert!(max_diff(&mul_tn(&r, &r), &IDENTITY) <= 4e-15);
        }
    }

    #[test]
    fn the_iteration_near_so3_gives_the_svd_polar_factor() {
        // Every iterate is U p(H) for z = U H, so Rᵀz stays symmetric: the iteration meets the
        // optimality condition to round-off (1e-14 on entries of size 1) without the polish,
        // and agrees with the SVD's polar factor to that one's accuracy (about 1e-11, see
        // `closest_rotation`; 1e-10 allowed).
        let mut rng = Rng::new(4);
        let mut iterated = 0;
        for case in 0..200 {
            let x = random_rotation(&mut rng);
            let sc = [1e-2, 0.05, 0.08, 1e-8][case % 4];
            let z: Vec<f64> = x.iter().map(|a| a + sc * rng.normal()).collect();
            let Some(fast) = newton_schulz(&matrix(&z)) else {
                continue;
            };
            iterated += 1;
            let svd = svd_rotation(&z).expect("finite input");
            let diff = (fast - svd).abs().max();
            assert!(diff <= 1e-10, "case {case}: {diff:e}");
            let st = fast.tr_mul(&matrix(&z));
            let asym = (st - st.transpose()).abs().max();
            assert!(asym <= 1e-14, "case {case}: asymmetry {asym:e}");
            let orth = (fast.tr_mul(&fast) - Matrix3::identity()).abs().max();
            assert!(orth <= 1e-15, "case {case}: orthogonality {orth:e}");
        }
        assert!(iterated >= 150, "only {iterated} cases near SO(3)");
        // far from SO(3) or det ≤ 0: the SVD decides
        assert!(newton_schulz(&(Matrix3::identity() * 2.0)).is_none());
        assert!(newton_schulz(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0))).is_none());
    }

    #[test]
    fn nalgebra_round_trip() {
        let rot = Rotation3::from_euler_angles(0.3, -1.2, 2.5);
        let x = SO3::from_rotation(&rot);
        assert!(
            (x[3] - rot.matrix()[(1, 0)]).abs() == 0.0,
            "row-major layout"
        );
        let back = SO3::to_rotation(&x);
        assert!((back.matrix() - rot.matrix()).abs().max() < 1e-15);
        let w = SO3::scaled_axis(&x);
        let sa = rot.scaled_axis();
        assert!(max_diff(&w, sa.as_slice()) < 1e-12);
        assert!(max_diff(&SO3::from_scaled_axis(w), &x) < 1e-15);
    }

    #[test]
    fn tangent_coordinates_are_the_rotation_vector_times_sqrt2() {
        let x = random_rotation(&mut Rng::new(2));
        let mut b = [0.0; 27];
        SO3.tangent_basis(&x, &mut b);
        let w = [0.1, -0.2, 0.3];
        let y = mul(&x, &exp_of(w));
        let mut v = [0.0; 9];
        SO3.log(&x, &y, &mut v);
        for a in 0..3 {
            let c: f64 = (0..9).map(|i| b[i * 3 + a] * v[i]).sum();
            assert!((c - std::f64::consts::SQRT_2 * w[a]).abs() < 1e-14);
        }
    }
}
