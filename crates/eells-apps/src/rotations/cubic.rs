//! A C² evaluator for grid values: the interpolating cubic spline through the node values in
//! the embedding R^p (natural end conditions on an interval, periodic on a circle), followed
//! by the manifold's projection.
//!
//! [`eells::Spline::eval`] interpolates multilinearly, which is all the solver needs but has
//! velocity kinks at every node; angular velocity and acceleration computed from it would show
//! the grid, not the spline. The cubic through the node values is accurate to O(h⁴) for a
//! smooth solution and twice continuously differentiable, so after projection (smooth near
//! N) the curve is C² and its derivatives approximate those of the continuous spline.

/// Cubic interpolant of `p`-vectors at uniformly spaced nodes `lo + k h`.
#[derive(Debug, Clone)]
pub(crate) struct CubicGrid {
    p: usize,
    n: usize,
    lo: f64,
    h: f64,
    periodic: bool,
    values: Vec<f64>,
    /// Second derivatives at the nodes, node-major like `values`.
    second: Vec<f64>,
}

impl CubicGrid {
    /// Interpolate `values` (node-major, `p` per node). Periodic grids wrap node n to node 0,
    /// so their span is `n h`; interval grids span `(n − 1) h`.
    pub(crate) fn new(values: &[f64], p: usize, lo: f64, h: f64, periodic: bool) -> Self {
        let n = values.len() / p;
        // M_{k−1} + 4 M_k + M_{k+1} = 6 (y_{k−1} − 2 y_k + y_{k+1}) / h², natural: M = 0 at the
        // ends. The matrix is strictly diagonally dominant (4 against 1 + 1): Jacobi sweeps
        // converge by a factor 2 each, so 80 sweeps reach round-off.
        let at = |k: isize| -> usize {
            if periodic {
                k.rem_euclid(n as isize) as usize
            } else {
                k as usize
            }
        };
        let mut rhs = vec![0.0; n * p];
        let interior = |k: usize| periodic || (k > 0 && k + 1 < n);
        for k in 0..n {
            if !interior(k) {
                continue;
            }
            let (a, b) = (at(k as isize - 1), at(k as isize + 1));
            for c in 0..p {
                rhs[k * p + c] = 6.0
                    * (values[a * p + c] - 2.0 * values[k * p + c] + values[b * p + c])
                    / (h * h);
            }
        }
        let mut m = vec![0.0; n * p];
        let mut next = vec![0.0; n * p];
        for _ in 0..80 {
            for k in 0..n {
                if !interior(k) {
                    continue;
                }
                let (a, b) = (at(k as isize - 1), at(k as isize + 1));
                for c in 0..p {
                    next[k * p + c] = (rhs[k * p + c] - m[a * p + c] - m[b * p + c]) / 4.0;
                }
            }
            std::mem::swap(&mut m, &mut next);
        }
        CubicGrid {
            p,
            n,
            lo,
            h,
            periodic,
            values: values.to_vec(),
            second: m,
        }
    }

    /// The interpolant at `s` (clamped to the grid's span; periodic grids wrap).
    pub(crate) fn eval(&self, s: f64) -> Vec<f64> {
        let (n, p, h) = (self.n, self.p, self.h);
        let u = (s - self.lo) / h;
        let (k, f) = if self.periodic {
            let u = u.rem_euclid(n as f64);
            let k = (u.floor() as usize).min(n - 1);
            (k, u - k as f64)
        } else {
            let u = u.clamp(0.0, (n - 1) as f64);
            let k = (u.floor() as usize).min(n - 2);
            (k, u - k as f64)
        };
        let k1 = if self.periodic { (k + 1) % n } else { k + 1 };
        let (a, b) = (1.0 - f, f);
        let (ca, cb) = ((a * a * a - a) * h * h / 6.0, (b * b * b - b) * h * h / 6.0);
        (0..p)
            .map(|c| {
                a * self.values[k * p + c]
                    + b * self.values[k1 * p + c]
                    + ca * self.second[k * p + c]
                    + cb * self.second[k1 * p + c]
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_smooth_function_and_wraps() {
        let n = 64;
        let h = 1.0 / n as f64;
        let f = |s: f64| (2.0 * std::f64::consts::PI * s).sin();
        let vals: Vec<f64> = (0..n).map(|k| f(k as f64 * h)).collect();
        let c = CubicGrid::new(&vals, 1, 0.0, h, true);
        for s in [0.0, 0.013, 0.5, 0.777, 0.999, 1.2] {
            assert!((c.eval(s)[0] - f(s)).abs() < 1e-6, "{s}");
        }
        let open = CubicGrid::new(&vals, 1, 0.0, h, false);
        assert!((open.eval(0.3)[0] - f(0.3)).abs() < 1e-5);
        assert_eq!(open.eval(-1.0)[0], vals[0]);
    }
}
