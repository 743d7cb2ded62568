//! Preconditioned conjugate gradients for the Newton systems.

use super::{BlockPattern, Cholesky};

/// y = A x for the symmetric matrix stored as its lower triangle in `pattern`'s layout.
pub(crate) fn sym_matvec(pattern: &BlockPattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    let (cp, ri) = (pattern.symbolic().col_ptr(), pattern.symbolic().row_idx());
    y.iter_mut().for_each(|v| *v = 0.0);
    for j in 0..x.len() {
        let xj = x[j];
        let mut acc = 0.0;
        for k in cp[j]..cp[j + 1] {
            let (i, v) = (ri[k], values[k]);
            y[i] += v * xj;
            if i != j {
                acc += v * x[i];
            }
        }
        y[j] += acc;
    }
}

/// Outcome of [`pcg`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CgOutcome {
    /// Iterations (each: one product with A, one preconditioner solve).
    pub(crate) iterations: usize,
    /// ‖b − A x‖ / ‖b‖ reached.
    pub(crate) relative_residual: f64,
    /// Whether it reached the requested tolerance.
    pub(crate) converged: bool,
}

impl CgOutcome {
    /// Whether the iterate may serve as a Newton step with an iteration cap of `cap`: converged,
    /// or stopped by the cap with a residual below the right-hand side's (every conjugate-
    /// gradient iterate from zero is a descent direction, the line search decides). A
    /// positive-curvature failure (pᵀAp ≤ 0) before the cap is not usable.
    pub(crate) fn usable(&self, cap: usize) -> bool {
        self.converged || (self.iterations == cap && self.relative_residual < 1.0)
    }
}

/// Conjugate gradients for A x = b (A: lower triangle in `pattern`'s layout), preconditioned
/// by an earlier Cholesky factorisation `chol` of a nearby matrix (Newton matrices of
/// successive steps differ by O(step), so the preconditioned operator is I + O(step) and every
/// iteration gains about that factor). Starts from x = 0; `b` is overwritten by x. Stops at
/// ‖r‖ ≤ `tol` ‖b‖ or after `max_iterations`.
pub(crate) fn pcg(
    pattern: &BlockPattern,
    values: &[f64],
    chol: &mut Cholesky,
    b: &mut [f64],
    tol: f64,
    max_iterations: usize,
) -> CgOutcome {
    pcg_with(
        |x, y| sym_matvec(pattern, values, x, y),
        |z| chol.solve(z),
        b,
        tol,
        max_iterations,
    )
}

/// Preconditioned conjugate gradients for A x = b with the product `matvec(x, y)`: y = A x and
/// the symmetric positive definite preconditioner `precondition(z)`: z ← M⁻¹ z, in place.
/// Starts from x = 0; `b` is overwritten by x. Stops at ‖r‖ ≤ `tol` ‖b‖, after
/// `max_iterations`, or (not converged) where pᵀAp ≤ 0: A is not positive definite.
pub(crate) fn pcg_with(
    mut matvec: impl FnMut(&[f64], &mut [f64]),
    mut precondition: impl FnMut(&mut [f64]),
    b: &mut [f64],
    tol: f64,
    max_iterations: usize,
) -> CgOutcome {
    let n = b.len();
    let dot = |a: &[f64], c: &[f64]| a.iter().zip(c).map(|(x, y)| x * y).sum::<f64>();
    let bnorm = dot(b, b).sqrt();
    let mut r = b.to_vec();
    let x = b;
    x.iter_mut().for_each(|v| *v = 0.0);
    if bnorm == 0.0 || !bnorm.is_finite() {
        return CgOutcome {
            iterations: 0,
            relative_residual: 0.0,
            converged: bnorm == 0.0,
        };
    }
    let mut z = r.clone();
    precondition(&mut z);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = vec![0.0; n];
    let mut rel = 1.0;
    for it in 1..=max_iterations {
        matvec(&p, &mut ap);
        let pap = dot(&p, &ap);
        if pap.is_nan() || pap <= 0.0 {
            // not positive definite along p (or NaN): give up, the caller factors afresh
            return CgOutcome {
                iterations: it,
                relative_residual: rel,
                converged: false,
            };
        }
        let alpha = rz / pap;
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * ap[k];
        }
        rel = dot(&r, &r).sqrt() / bnorm;
        if rel <= tol {
            return CgOutcome {
                iterations: it,
                relative_residual: rel,
                converged: true,
            };
        }
        z.copy_from_slice(&r);
        precondition(&mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
    }
    CgOutcome {
        iterations: max_iterations,
        relative_residual: rel,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1-D chain bi-Laplacian-like SPD matrix (pentadiagonal) plus `shift` on the diagonal.
    fn chain(n: usize, shift: f64) -> (BlockPattern, Vec<f64>, Vec<Vec<f64>>) {
        let groups = (0..n - 2).map(|k| vec![k, k + 1, k + 2]);
        let p = BlockPattern::new(n, 1, groups).unwrap();
        let mut dense = vec![vec![0.0; n]; n];
        let mut values = vec![0.0; p.nnz()];
        for k in 0..n - 2 {
            let c = [1.0, -2.0, 1.0];
            for a in 0..3 {
                for b in 0..=a {
                    let v = c[a] * c[b];
                    p.add_block(&mut values, k + a, k + b, &[v]);
                    dense[k + a][k + b] += v;
                    if a != b {
                        dense[k + b][k + a] += v;
                    }
                }
            }
        }
        for (k, row) in dense.iter_mut().enumerate() {
            let d = shift * (1.0 + 0.1 * (k % 7) as f64);
            p.add_block(&mut values, k, k, &[d]);
            row[k] += d;
        }
        (p, values, dense)
    }

    #[test]
    fn symmetric_product_matches_the_dense_matrix() {
        let (p, values, dense) = chain(9, 0.5);
        let x: Vec<f64> = (0..9).map(|k| (k as f64 * 0.7).sin()).collect();
        let mut y = vec![0.0; 9];
        sym_matvec(&p, &values, &x, &mut y);
        for (r, row) in dense.iter().enumerate() {
            let want: f64 = row.iter().zip(&x).map(|(a, b)| a * b).sum();
            assert!((y[r] - want).abs() < 1e-14, "row {r}: {} vs {want}", y[r]);
        }
    }

    #[test]
    fn pcg_with_a_nearby_factor_converges_fast_to_the_exact_solution() {
        // Preconditioner: the factor of A0; system: A1 = A0 + 1 % diagonal change. The
        // preconditioned operator is I + O(1e-2), so each iteration gains about 1e-2: a
        // residual of 1e-10 needs at most ~5 iterations, and the result must agree with a
        // direct solve of A1 to the same relative accuracy (condition number here < 1e4).
        let n = 200;
        let (p, a0, _) = chain(n, 1e-2);
        let (_, a1, _) = chain(n, 1.01e-2);
        let mut chol =
            Cholesky::analyse(&p, u64::MAX, &crate::solver::linalg::NodeOrder::Auto).unwrap();
        let b: Vec<f64> = (0..n).map(|k| ((k * 37 % 11) as f64) - 5.0).collect();
        let mut exact = b.clone();
        assert!(chol.factor_solve(&p, &a1, &mut exact));
        let mut pre = vec![0.0; n];
        assert!(chol.factor_solve(&p, &a0, &mut pre));
        let mut x = b.clone();
        let out = pcg(&p, &a1, &mut chol, &mut x, 1e-10, 20);
        assert!(out.converged && out.iterations <= 6, "{out:?}");
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, e) in x.iter().zip(&exact) {
            assert!((a - e).abs() < 1e-6 * scale, "{a} vs {e}");
        }
        // plain residual check against A1
        let mut ax = vec![0.0; n];
        sym_matvec(&p, &a1, &x, &mut ax);
        let r: f64 = ax
            .iter()
            .zip(&b)
            .map(|(a, c)| (a - c).powi(2))
            .sum::<f64>()
            .sqrt();
        let bn: f64 = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(r <= 1e-10 * bn * 1.0001, "{r} vs {bn}");
    }
}
