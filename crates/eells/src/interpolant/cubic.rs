//! Interpolating cubic splines in one variable, in the moment form.
//!
//! On a cell [x_k, x_{k+1}] of width h, with b = (x − x_k)/h and a = 1 − b, the cubic through
//! values y_k, y_{k+1} with second derivatives ("moments") M_k, M_{k+1} is
//!
//! s(x) = a y_k + b y_{k+1} + (a³ − a) h²/6 · M_k + (b³ − b) h²/6 · M_{k+1}.
//!
//! Continuity of s' at the interior knots gives the moment equations
//!
//! h₋ M_{k−1} + 2 (h₋ + h₊) M_k + h₊ M_{k+1} = 6 ((y_{k+1} − y_k)/h₊ − (y_k − y_{k−1})/h₋),
//!
//! closed by M = 0 at both ends (the natural spline, which continues linearly beyond them)
//! or cyclically (periodic). The matrix is strictly diagonally dominant (2 (h₋ + h₊) against
//! h₋ + h₊), so elimination without pivoting is stable; the cyclic system is solved by the
//! Sherman–Morrison formula around the same elimination.

/// The four basis functions of the moment form on a cell and their derivatives in x:
/// [φ_lo, φ_hi, ψ_lo, ψ_hi] of `order` 0, 1 or 2 at fraction `b` of a cell of width `h`
/// (s = φ_lo y_k + φ_hi y_{k+1} + ψ_lo M_k + ψ_hi M_{k+1}).
pub(crate) fn cell_basis(b: f64, h: f64, order: usize) -> [f64; 4] {
    let a = 1.0 - b;
    match order {
        0 => [
            a,
            b,
            (a * a * a - a) * h * h / 6.0,
            (b * b * b - b) * h * h / 6.0,
        ],
        1 => [
            -1.0 / h,
            1.0 / h,
            -(3.0 * a * a - 1.0) * h / 6.0,
            (3.0 * b * b - 1.0) * h / 6.0,
        ],
        2 => [0.0, 0.0, a, b],
        _ => [0.0; 4],
    }
}

/// The moments of the cubic through `values` (`n` knots × `p` components, knot-major) with
/// knot gaps `gaps`: gaps[k] = x_{k+1} − x_k, n − 1 of them for an open spline, n for a
/// periodic one (the last closes the loop). Natural end conditions when open.
pub(crate) fn moments(values: &[f64], p: usize, gaps: &[f64], periodic: bool) -> Vec<f64> {
    let n = values.len() / p;
    let mut m = vec![0.0; n * p];
    if periodic {
        if n < 2 {
            return m;
        }
    } else if n < 3 {
        return m;
    }
    // equation rows: every knot (periodic) or the interior knots (open)
    let rows: Vec<usize> = if periodic {
        (0..n).collect()
    } else {
        (1..n - 1).collect()
    };
    let gap_before = |k: usize| if k > 0 { gaps[k - 1] } else { gaps[n - 1] };
    let (mut lo, mut diag, mut up) = (vec![], vec![], vec![]);
    let mut rhs = Vec::with_capacity(rows.len() * p);
    for &k in &rows {
        let (hm, hp) = (gap_before(k), gaps[k]);
        let (km, kp) = ((k + n - 1) % n, (k + 1) % n);
        lo.push(hm);
        diag.push(2.0 * (hm + hp));
        up.push(hp);
        for c in 0..p {
            let y = values[k * p + c];
            rhs.push(6.0 * ((values[kp * p + c] - y) / hp - (y - values[km * p + c]) / hm));
        }
    }
    if periodic {
        cyclic_solve(&lo, &diag, &up, &mut rhs, p);
    } else {
        thomas(&lo, &diag, &up, &mut rhs, p);
    }
    for (i, &k) in rows.iter().enumerate() {
        m[k * p..(k + 1) * p].copy_from_slice(&rhs[i * p..(i + 1) * p]);
    }
    m
}

/// Solve lo_i m_{i−1} + diag_i m_i + up_i m_{i+1} = r_i (lo_0 and up_{n−1} unused) for `p`
/// right-hand sides, in place. Requires diagonal dominance (no pivoting).
fn thomas(lo: &[f64], diag: &[f64], up: &[f64], r: &mut [f64], p: usize) {
    let n = diag.len();
    if n == 0 {
        return;
    }
    let mut c = vec![0.0; n];
    let mut d = diag[0];
    c[0] = up[0] / d;
    r[..p].iter_mut().for_each(|v| *v /= d);
    for i in 1..n {
        d = diag[i] - lo[i] * c[i - 1];
        c[i] = up[i] / d;
        for k in 0..p {
            r[i * p + k] = (r[i * p + k] - lo[i] * r[(i - 1) * p + k]) / d;
        }
    }
    for i in (0..n - 1).rev() {
        for k in 0..p {
            r[i * p + k] -= c[i] * r[(i + 1) * p + k];
        }
    }
}

/// The cyclic system (lo_0 couples row 0 to the last unknown, up_{n−1} the last row to the
/// first), by Sherman–Morrison: A = T + u vᵀ with u = (γ, 0, …, up_{n−1}),
/// v = (1, 0, …, lo_0/γ), γ = −diag_0, T tridiagonal and still diagonally dominant.
fn cyclic_solve(lo: &[f64], diag: &[f64], up: &[f64], r: &mut [f64], p: usize) {
    let n = diag.len();
    if n == 2 {
        // both neighbours of each knot are the other knot
        let (a, b) = ([diag[0], lo[0] + up[0]], [lo[1] + up[1], diag[1]]);
        let det = a[0] * b[1] - a[1] * b[0];
        for k in 0..p {
            let (r0, r1) = (r[k], r[p + k]);
            r[k] = (r0 * b[1] - a[1] * r1) / det;
            r[p + k] = (a[0] * r1 - b[0] * r0) / det;
        }
        return;
    }
    let gamma = -diag[0];
    let mut t = diag.to_vec();
    t[0] -= gamma;
    t[n - 1] -= lo[0] * up[n - 1] / gamma;
    thomas(lo, &t, up, r, p);
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = up[n - 1];
    thomas(lo, &t, up, &mut u, 1);
    let vu = u[0] + lo[0] / gamma * u[n - 1];
    for k in 0..p {
        let vy = r[k] + lo[0] / gamma * r[(n - 1) * p + k];
        let f = vy / (1.0 + vu);
        for i in 0..n {
            r[i * p + k] -= f * u[i];
        }
    }
}

/// A cubic spline of `p`-vectors through values at increasing knots (natural or periodic),
/// evaluated with its first two derivatives; beyond the knots an open spline continues
/// linearly (its second derivative is 0 at the end knots, so this is C²).
#[derive(Debug, Clone)]
pub(crate) struct Cubic {
    p: usize,
    /// Knot positions, increasing; periodic: spanning less than `period`.
    x: Vec<f64>,
    period: Option<f64>,
    values: Vec<f64>,
    moments: Vec<f64>,
}

impl Cubic {
    /// The cubic through `values` (knot-major, `p` per knot) at the knots `x` (increasing, at
    /// least one; periodic: x_last − x_0 < `period`).
    pub(crate) fn new(x: Vec<f64>, values: Vec<f64>, p: usize, period: Option<f64>) -> Self {
        let n = x.len();
        let mut gaps: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        if let Some(span) = period {
            gaps.push(x[0] + span - x[n - 1]);
        }
        let moments = moments(&values, p, &gaps, period.is_some());
        Cubic {
            p,
            x,
            period,
            values,
            moments,
        }
    }

    /// The derivative of order 0, 1 or 2 at `t`.
    pub(crate) fn eval(&self, t: f64, order: usize) -> Vec<f64> {
        let (n, p) = (self.x.len(), self.p);
        if n == 1 {
            let c = if order == 0 { 1.0 } else { 0.0 };
            return self.values.iter().map(|v| c * v).collect();
        }
        let (x0, xl) = (self.x[0], self.x[n - 1]);
        let (k, k1, lo, h, t) = match self.period {
            Some(span) => {
                let t = x0 + (t - x0).rem_euclid(span);
                let k = self.x.partition_point(|&x| x <= t).saturating_sub(1);
                let (k1, hi) = if k + 1 < n {
                    (k + 1, self.x[k + 1])
                } else {
                    (0, x0 + span)
                };
                (k, k1, self.x[k], hi - self.x[k], t)
            }
            None if t < x0 || t > xl => return self.linear_continuation(t, order),
            None => {
                let k = self
                    .x
                    .partition_point(|&x| x <= t)
                    .saturating_sub(1)
                    .min(n - 2);
                (k, k + 1, self.x[k], self.x[k + 1] - self.x[k], t)
            }
        };
        let w = cell_basis(((t - lo) / h).clamp(0.0, 1.0), h, order);
        (0..p)
            .map(|c| {
                w[0] * self.values[k * p + c]
                    + w[1] * self.values[k1 * p + c]
                    + w[2] * self.moments[k * p + c]
                    + w[3] * self.moments[k1 * p + c]
            })
            .collect()
    }

    /// Beyond the knots of an open spline: s(e) + s'(e) (t − e), e the nearer end knot.
    fn linear_continuation(&self, t: f64, order: usize) -> Vec<f64> {
        let n = self.x.len();
        let e = if t < self.x[0] {
            self.x[0]
        } else {
            self.x[n - 1]
        };
        let slope = self.eval(e, 1);
        match order {
            0 => self
                .eval(e, 0)
                .iter()
                .zip(&slope)
                .map(|(v, d)| v + d * (t - e))
                .collect(),
            1 => slope,
            _ => vec![0.0; self.p],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Natural and periodic cubics reproduce smooth functions to O(h⁴) and meet their knots.
    #[test]
    fn reproduces_smooth_functions_and_meets_the_knots() {
        let tau = 2.0 * std::f64::consts::PI;
        let n = 64;
        let x: Vec<f64> = (0..n).map(|k| k as f64 / n as f64).collect();
        let y: Vec<f64> = x.iter().map(|&s| (tau * s).sin()).collect();
        let c = Cubic::new(x.clone(), y.clone(), 1, Some(1.0));
        for s in [0.0, 0.013, 0.5, 0.777, 0.999, 1.2, -0.3] {
            // interpolation error h⁴ |f''''| · 5/384 ≈ 3e-7 · 1.2e3 / 1.7e7 ≈ 4e-8
            assert!((c.eval(s, 0)[0] - (tau * s).sin()).abs() < 1e-6, "{s}");
            assert!(
                (c.eval(s, 1)[0] - tau * (tau * s).cos()).abs() < 1e-3,
                "{s}"
            );
            assert!(
                (c.eval(s, 2)[0] + tau * tau * (tau * s).sin()).abs() < 0.1,
                "{s}"
            );
        }
        // uneven knots, open: exact at the knots, C¹ and C² across them, M = 0 at the ends
        let x = vec![0.0, 0.1, 0.15, 0.4, 0.7, 0.72, 1.0];
        let y: Vec<f64> = x.iter().map(|&s: &f64| (1.5 * s).exp()).collect();
        let c = Cubic::new(x.clone(), y.clone(), 1, None);
        let d = 1e-9;
        for (s, v) in x.iter().zip(&y) {
            assert!((c.eval(*s, 0)[0] - v).abs() < 1e-14);
            for order in [1, 2] {
                let jump = c.eval(s + d, order)[0] - c.eval(s - d, order)[0];
                assert!(jump.abs() < 1e-6, "{s} {order}: {jump}");
            }
        }
        assert_eq!(c.eval(0.0, 2)[0], 0.0);
        // linear beyond the ends
        let (e, s) = (c.eval(1.0, 0)[0], c.eval(1.0, 1)[0]);
        assert!((c.eval(1.5, 0)[0] - (e + 0.5 * s)).abs() < 1e-14);
        assert_eq!(c.eval(-1.0, 2)[0], 0.0);
    }

    /// The cyclic solve agrees with the equations it solves, for 2, 3 and many knots.
    #[test]
    fn cyclic_moments_satisfy_their_equations() {
        for n in [2usize, 3, 7] {
            let gaps: Vec<f64> = (0..n).map(|k| 0.1 + 0.05 * k as f64).collect();
            let values: Vec<f64> = (0..n * 2).map(|k| ((k * 7 % 5) as f64).sin()).collect();
            let m = moments(&values, 2, &gaps, true);
            for k in 0..n {
                let (km, kp) = ((k + n - 1) % n, (k + 1) % n);
                let (hm, hp) = (gaps[km], gaps[k]);
                for c in 0..2 {
                    let y = |j: usize| values[j * 2 + c];
                    let lhs =
                        hm * m[km * 2 + c] + 2.0 * (hm + hp) * m[k * 2 + c] + hp * m[kp * 2 + c];
                    let rhs = 6.0 * ((y(kp) - y(k)) / hp - (y(k) - y(km)) / hm);
                    assert!((lhs - rhs).abs() < 1e-10, "{n} {k}: {lhs} {rhs}");
                }
            }
        }
    }
}
