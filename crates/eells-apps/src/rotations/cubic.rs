//! A C² evaluator for a fitted spline: the interpolating cubic spline in the embedding R^p
//! through the grid values (natural end conditions on an interval, periodic on a circle), plus
//! a smooth correction that makes it take the spline's own values at the key times, followed
//! by the manifold's projection.
//!
//! [`eells::Spline::eval`] interpolates multilinearly, which is all the solver needs but has
//! velocity kinks at every node; angular velocity and acceleration computed from it would show
//! the grid, not the spline. The cubic through the node values is accurate to O(h⁴) for a
//! smooth solution and twice continuously differentiable, so after projection (smooth near
//! N) the curve is C² and its derivatives approximate those of the continuous spline.
//!
//! At a key between two nodes the cubic differs from the multilinear value Ψ(t_i), where the
//! fit measured its residual, by O(h²): an interpolated key would be missed by that much. The
//! correction r is the cubic spline through the key times with the values Ψ(t_i) − cubic(t_i)
//! (natural or periodic like the grid's; beyond the end keys it levels off smoothly, as
//! r(t_n) + r'(t_n)·g·tanh((t − t_n)/g) with g the last gap between keys). It is C², of the
//! size of the discretisation error, and varies on the scale of the gaps between keys (≥ 3
//! grid spacings for a grid chosen from the data), so it moves the curve's derivatives by
//! O(h²/gap²) of their size. With it the curve meets the spline exactly at the keys: at an
//! interpolated key it is the key, to the library's tolerance.

/// Cubic interpolant of `p`-vectors at increasing knots.
#[derive(Debug, Clone)]
pub(crate) struct Cubic {
    p: usize,
    /// Knot positions, increasing; periodic: in [x₀, x₀ + period).
    x: Vec<f64>,
    /// The period (periodic curves), wrapping knot n to knot 0.
    period: Option<f64>,
    values: Vec<f64>,
    /// Second derivatives at the knots, knot-major like `values`.
    second: Vec<f64>,
}

impl Cubic {
    /// The cubic through `values` (knot-major, `p` per knot) at the knots `x` (increasing, at
    /// least two; periodic: spanning less than `period`).
    pub(crate) fn new(x: Vec<f64>, values: Vec<f64>, p: usize, period: Option<f64>) -> Self {
        let second = second_derivatives(&x, &values, p, period);
        Cubic {
            p,
            x,
            period,
            values,
            second,
        }
    }

    /// The cubic through grid values (node-major, `p` per node) at the nodes `lo + k h`.
    /// `period`: the grid is periodic with this span (n h), else it spans (n − 1) h.
    pub(crate) fn on_grid(
        values: &[f64],
        p: usize,
        (lo, h): (f64, f64),
        period: Option<f64>,
    ) -> Self {
        let n = values.len() / p;
        let x = (0..n).map(|k| lo + k as f64 * h).collect();
        Self::new(x, values.to_vec(), p, period)
    }

    /// The interpolant at `s` (clamped to the knots' span; periodic curves wrap).
    pub(crate) fn eval(&self, s: f64) -> Vec<f64> {
        let (n, p) = (self.x.len(), self.p);
        let (k, k1, x0, x1, s) = match self.period {
            Some(span) => {
                let s = self.x[0] + (s - self.x[0]).rem_euclid(span);
                let k = self.x.partition_point(|&x| x <= s).saturating_sub(1);
                let (k1, x1) = if k + 1 < n {
                    (k + 1, self.x[k + 1])
                } else {
                    (0, self.x[0] + span)
                };
                (k, k1, self.x[k], x1, s)
            }
            None => {
                let s = s.clamp(self.x[0], self.x[n - 1]);
                let k = self
                    .x
                    .partition_point(|&x| x <= s)
                    .saturating_sub(1)
                    .min(n - 2);
                (k, k + 1, self.x[k], self.x[k + 1], s)
            }
        };
        let h = x1 - x0;
        let b = ((s - x0) / h).clamp(0.0, 1.0);
        let a = 1.0 - b;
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

    /// The interpolant and its first two derivatives at `s` (open curves: inside the knots'
    /// span; periodic curves wrap): on [x₀, x₁] with b = (s − x₀)/h, a = 1 − b,
    /// y′ = (y₁ − y₀)/h + ((3b² − 1) M₁ − (3a² − 1) M₀) h/6 and y″ = a M₀ + b M₁.
    pub(crate) fn jet(&self, s: f64) -> [Vec<f64>; 3] {
        let (k, k1, x0, x1, s) = self.locate(s);
        let p = self.p;
        let h = x1 - x0;
        let b = ((s - x0) / h).clamp(0.0, 1.0);
        let a = 1.0 - b;
        let (ca, cb) = ((a * a * a - a) * h * h / 6.0, (b * b * b - b) * h * h / 6.0);
        let (da, db) = ((3.0 * a * a - 1.0) * h / 6.0, (3.0 * b * b - 1.0) * h / 6.0);
        let (y, m) = (&self.values, &self.second);
        let mut out = [vec![0.0; p], vec![0.0; p], vec![0.0; p]];
        for c in 0..p {
            let (y0, y1, m0, m1) = (y[k * p + c], y[k1 * p + c], m[k * p + c], m[k1 * p + c]);
            out[0][c] = a * y0 + b * y1 + ca * m0 + cb * m1;
            out[1][c] = (y1 - y0) / h - da * m0 + db * m1;
            out[2][c] = a * m0 + b * m1;
        }
        out
    }

    /// The knot interval containing `s`: (k, k + 1 or 0 when wrapping, x_k, x_{k+1}, s), with
    /// s clamped to the span (open) or wrapped into the period.
    fn locate(&self, s: f64) -> (usize, usize, f64, f64, f64) {
        let n = self.x.len();
        match self.period {
            Some(span) => {
                let s = self.x[0] + (s - self.x[0]).rem_euclid(span);
                let k = self.x.partition_point(|&x| x <= s).saturating_sub(1);
                let (k1, x1) = if k + 1 < n {
                    (k + 1, self.x[k + 1])
                } else {
                    (0, self.x[0] + span)
                };
                (k, k1, self.x[k], x1, s)
            }
            None => {
                let s = s.clamp(self.x[0], self.x[n - 1]);
                let k = self
                    .x
                    .partition_point(|&x| x <= s)
                    .saturating_sub(1)
                    .min(n - 2);
                (k, k + 1, self.x[k], self.x[k + 1], s)
            }
        }
    }

    /// The first derivative at the first and at the last knot (open curves).
    fn end_slopes(&self) -> (Vec<f64>, Vec<f64>) {
        let (n, p) = (self.x.len(), self.p);
        let (y, m) = (&self.values, &self.second);
        let h0 = self.x[1] - self.x[0];
        let h1 = self.x[n - 1] - self.x[n - 2];
        let first = (0..p)
            .map(|c| (y[p + c] - y[c]) / h0 - h0 * (2.0 * m[c] + m[p + c]) / 6.0)
            .collect();
        let (a, b) = ((n - 2) * p, (n - 1) * p);
        let last = (0..p)
            .map(|c| (y[b + c] - y[a + c]) / h1 + h1 * (m[a + c] + 2.0 * m[b + c]) / 6.0)
            .collect();
        (first, last)
    }
}

/// The C² curve of a fitted spline in the embedding (before projection): the cubic through
/// the grid values plus the correction of the module docs.
#[derive(Debug, Clone)]
pub(crate) struct SplineCurve {
    grid: Cubic,
    /// None with fewer than two keys (one key: the curve is constant, the cubic exact).
    correction: Option<Cubic>,
    /// Open curves: (knot, value, slope, gap) at the first and the last key, for the
    /// levelled-off continuation of the correction.
    ends: Option<[End; 2]>,
}

#[derive(Debug, Clone)]
struct End {
    t: f64,
    value: Vec<f64>,
    slope: Vec<f64>,
    gap: f64,
}

impl SplineCurve {
    /// `grid`: the cubic through the grid values; `keys`: the key times (increasing, inside
    /// the grid's span) with the spline's values there.
    pub(crate) fn new(grid: Cubic, keys: &[(f64, Vec<f64>)]) -> Self {
        if keys.len() < 2 {
            return SplineCurve {
                grid,
                correction: None,
                ends: None,
            };
        }
        let p = grid.p;
        let x: Vec<f64> = keys.iter().map(|(t, _)| *t).collect();
        let mut residual = Vec::with_capacity(keys.len() * p);
        for (t, y) in keys {
            let c = grid.eval(*t);
            residual.extend(y.iter().zip(&c).map(|(y, c)| y - c));
        }
        let correction = Cubic::new(x, residual, p, grid.period);
        let ends = grid.period.is_none().then(|| {
            let (first, last) = correction.end_slopes();
            let n = keys.len();
            let at = |k: usize, slope: Vec<f64>, gap: f64| End {
                t: keys[k].0,
                value: correction.values[k * p..(k + 1) * p].to_vec(),
                slope,
                gap,
            };
            [
                at(0, first, keys[1].0 - keys[0].0),
                at(n - 1, last, keys[n - 1].0 - keys[n - 2].0),
            ]
        });
        SplineCurve {
            grid,
            correction: Some(correction),
            ends,
        }
    }

    /// The curve and its first two derivatives at `t` in the embedding (inside the grid's
    /// span; periodic curves wrap).
    pub(crate) fn jet(&self, t: f64) -> [Vec<f64>; 3] {
        let mut z = self.grid.jet(t);
        let Some(correction) = &self.correction else {
            return z;
        };
        let r = match &self.ends {
            Some([first, _]) if t < first.t => first.level_off_jet(t),
            Some([_, last]) if t > last.t => last.level_off_jet(t),
            _ => correction.jet(t),
        };
        for (z, r) in z.iter_mut().zip(r) {
            for (z, r) in z.iter_mut().zip(r) {
                *z += r;
            }
        }
        z
    }
}

impl End {
    /// [`End::level_off`] and its derivatives: with u = (t − t_end)/g, r′ = r′(t_end) sech² u
    /// and r″ = −(2/g) r′(t_end) tanh u sech² u.
    fn level_off_jet(&self, t: f64) -> [Vec<f64>; 3] {
        let th = ((t - self.t) / self.gap).tanh();
        let sech2 = 1.0 - th * th;
        [
            self.level_off(t),
            self.slope.iter().map(|d| d * sech2).collect(),
            self.slope
                .iter()
                .map(|d| -2.0 / self.gap * d * th * sech2)
                .collect(),
        ]
    }

    /// r(t_end) + r'(t_end)·g·tanh((t − t_end)/g): C² at the key, bounded beyond it.
    fn level_off(&self, t: f64) -> Vec<f64> {
        let s = self.gap * ((t - self.t) / self.gap).tanh();
        self.value
            .iter()
            .zip(&self.slope)
            .map(|(v, d)| v + d * s)
            .collect()
    }
}

/// Second derivatives M of the interpolating cubic at knots `x`:
/// h₋ M₋ + 2 (h₋ + h₊) M + h₊ M₊ = 6 ((y₊ − y)/h₊ − (y − y₋)/h₋), natural (M = 0 at the ends)
/// or periodic. The matrix is strictly diagonally dominant (2 (h₋ + h₊) against h₋ + h₊):
/// Jacobi sweeps converge by a factor 2 each, so 80 sweeps reach round-off.
fn second_derivatives(x: &[f64], values: &[f64], p: usize, period: Option<f64>) -> Vec<f64> {
    let n = x.len();
    let periodic = period.is_some();
    let interior = |k: usize| periodic || (k > 0 && k + 1 < n);
    // neighbours of knot k and the gaps to them
    let around = |k: usize| -> (usize, usize, f64, f64) {
        let span = period.unwrap_or(0.0);
        let (a, ha) = if k > 0 {
            (k - 1, x[k] - x[k - 1])
        } else {
            (n - 1, x[0] + span - x[n - 1])
        };
        let (b, hb) = if k + 1 < n {
            (k + 1, x[k + 1] - x[k])
        } else {
            (0, x[0] + span - x[k])
        };
        (a, b, ha, hb)
    };
    let mut rhs = vec![0.0; n * p];
    for k in (0..n).filter(|&k| interior(k)) {
        let (a, b, ha, hb) = around(k);
        for c in 0..p {
            let y = values[k * p + c];
            rhs[k * p + c] = 6.0 * ((values[b * p + c] - y) / hb - (y - values[a * p + c]) / ha);
        }
    }
    let mut m = vec![0.0; n * p];
    let mut next = vec![0.0; n * p];
    for _ in 0..80 {
        for k in (0..n).filter(|&k| interior(k)) {
            let (a, b, ha, hb) = around(k);
            for c in 0..p {
                next[k * p + c] =
                    (rhs[k * p + c] - ha * m[a * p + c] - hb * m[b * p + c]) / (2.0 * (ha + hb));
            }
        }
        std::mem::swap(&mut m, &mut next);
    }
    m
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
        let c = Cubic::on_grid(&vals, 1, (0.0, h), Some(1.0));
        for s in [0.0, 0.013, 0.5, 0.777, 0.999, 1.2] {
            assert!((c.eval(s)[0] - f(s)).abs() < 1e-6, "{s}");
        }
        let open = Cubic::on_grid(&vals, 1, (0.0, h), None);
        assert!((open.eval(0.3)[0] - f(0.3)).abs() < 1e-5);
        assert_eq!(open.eval(-1.0)[0], vals[0]);
        // uneven knots
        let x = vec![0.0, 0.1, 0.15, 0.4, 0.7, 0.72, 1.0];
        let y: Vec<f64> = x.iter().map(|&s: &f64| (1.5 * s).exp()).collect();
        let c = Cubic::new(x.clone(), y.clone(), 1, None);
        for (s, v) in x.iter().zip(&y) {
            assert!((c.eval(*s)[0] - v).abs() < 1e-14);
        }
        let (a, b) = c.end_slopes();
        let d = 1e-7;
        assert!((a[0] - (c.eval(d)[0] - c.eval(0.0)[0]) / d).abs() < 1e-5);
        assert!((b[0] - (c.eval(1.0)[0] - c.eval(1.0 - d)[0]) / d).abs() < 1e-5);
    }

    #[test]
    fn the_corrected_curve_meets_the_key_values_and_stays_c2() {
        let n = 41;
        let h = 1.2 / (n - 1) as f64;
        let f = |s: f64| (3.0 * s).cos();
        let lo = -0.1;
        let vals: Vec<f64> = (0..n).map(|k| f(lo + k as f64 * h)).collect();
        // key values slightly off the grid's cubic, as a multilinear interpolant's are
        let keys: Vec<(f64, Vec<f64>)> = [0.0, 0.37, 0.5001, 1.0]
            .iter()
            .map(|&t| (t, vec![f(t) + 1e-4]))
            .collect();
        let curve = SplineCurve::new(Cubic::on_grid(&vals, 1, (lo, h), None), &keys);
        for (t, v) in &keys {
            assert!((curve.jet(*t)[0][0] - v[0]).abs() < 1e-14, "{t}");
        }
        // second differences are continuous across the end keys and bounded beyond them
        let g = |t: f64| curve.jet(t)[0][0];
        let d = 1e-4;
        for t in [0.0, 1.0] {
            let left = (g(t - 2.0 * d) - 2.0 * g(t - d) + g(t)) / (d * d);
            let right = (g(t) - 2.0 * g(t + d) + g(t + 2.0 * d)) / (d * d);
            assert!((left - right).abs() < 0.05, "{t}: {left} {right}");
        }
        assert!((g(1.1) - f(1.1)).abs() < 1e-3);
    }
}
