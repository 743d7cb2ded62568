//! The tensor-product cubic through grid values: natural on interval axes, periodic on
//! periodic ones, evaluated with partial derivatives up to second order per axis.
//!
//! In one variable the moment form (see [`super::cubic`]) writes the cubic on a cell as
//! Σ_corner φ_corner(x) y_corner + ψ_corner(x) M_corner with the moments M = S y, S the
//! linear map from values to second derivatives. The tensor product of these 1-D
//! interpolants applies one basis per axis: with, for every set T of axes, the array
//! M_T = (Π_{a ∈ T} S_a) y (the moments taken along the axes in T, in any order — the S_a act
//! on different indices and commute),
//!
//! s(x) = Σ_{corners c} Σ_T Π_a β_a(T ∋ a, c_a, x_a) · M_T[c],
//!
//! with β_a the moment-form basis of axis a (ψ if a ∈ T, φ otherwise). It interpolates the
//! grid values, is C² in every variable, and ∂^ν s differentiates the β_a (ν_a ≤ 2). The 2^d
//! arrays are computed once per spline (2^d − 1 line solves per axis pass, linear in the
//! number of nodes).

use super::cubic::{cell_basis, moments};
use crate::domain::{Axis, Grid};

/// The tensor-product cubic of a grid's node values.
#[derive(Debug, Clone)]
pub(crate) struct TensorCubic {
    axes: Vec<Axis>,
    strides: Vec<usize>,
    p: usize,
    /// M_T for every subset T of the axes (bit a set: moments along axis a); M_∅ = values.
    arrays: Vec<Vec<f64>>,
}

impl TensorCubic {
    /// The cubic through `values` (`p` per node, node order of `grid`).
    pub(crate) fn new(grid: &Grid, values: &[f64], p: usize) -> Self {
        let axes = grid.axes().to_vec();
        let strides = grid.strides();
        let d = axes.len();
        let mut arrays: Vec<Vec<f64>> = vec![values.to_vec()];
        for t in 1..(1usize << d) {
            // M_T = S_a M_{T∖a} with a the highest axis of T
            let a = usize::BITS as usize - 1 - t.leading_zeros() as usize;
            let from = &arrays[t & !(1 << a)];
            arrays.push(along_axis(from, p, &axes, &strides, a));
        }
        TensorCubic {
            axes,
            strides,
            p,
            arrays,
        }
    }

    /// ∂^ν s at `x` (inside the grid on interval axes; any value on periodic ones, which wrap),
    /// ν_a ≤ 2 per axis.
    pub(crate) fn eval(&self, x: &[f64], nu: &[usize]) -> Vec<f64> {
        let d = self.axes.len();
        // per axis: lower and upper node offsets and the basis [φ_lo, φ_hi, ψ_lo, ψ_hi]
        let cells: Vec<(usize, usize, [f64; 4])> = (0..d)
            .map(|a| {
                let axis = &self.axes[a];
                let (k, b) = cell_of(axis, x[a]);
                let k1 = (k + 1) % axis.points;
                let w = cell_basis(b, axis.spacing(), nu[a]);
                (k * self.strides[a], k1 * self.strides[a], w)
            })
            .collect();
        let p = self.p;
        let mut out = vec![0.0; p];
        for corner in 0..(1usize << d) {
            let node: usize = (0..d)
                .map(|a| {
                    if corner >> a & 1 == 1 {
                        cells[a].1
                    } else {
                        cells[a].0
                    }
                })
                .sum();
            for (t, array) in self.arrays.iter().enumerate() {
                let w: f64 = (0..d)
                    .map(|a| {
                        let upper = corner >> a & 1;
                        let moment = t >> a & 1;
                        cells[a].2[2 * moment + upper]
                    })
                    .product();
                if w != 0.0 {
                    let v = &array[node * p..(node + 1) * p];
                    out.iter_mut().zip(v).for_each(|(o, v)| *o += w * v);
                }
            }
        }
        out
    }
}

/// Cell k (nodes k, k + 1 mod points) and fraction b ∈ [0, 1] of x on `axis`; periodic axes
/// wrap x into [lo, hi), interval axes clamp it to [lo, hi].
fn cell_of(axis: &Axis, x: f64) -> (usize, f64) {
    let h = axis.spacing();
    if axis.periodic {
        let width = axis.hi - axis.lo;
        let s = (x - axis.lo).rem_euclid(width) / h;
        let k = (s.floor() as usize).min(axis.points - 1);
        (k, (s - k as f64).clamp(0.0, 1.0))
    } else {
        let s = ((x - axis.lo) / h).clamp(0.0, (axis.points - 1) as f64);
        let k = (s.floor() as usize).min(axis.points - 2);
        (k, (s - k as f64).clamp(0.0, 1.0))
    }
}

/// The moments along axis `a` of every grid line of `values` (`p` per node).
fn along_axis(values: &[f64], p: usize, axes: &[Axis], strides: &[usize], a: usize) -> Vec<f64> {
    let axis = &axes[a];
    let n = axis.points;
    let total = values.len() / p;
    let gaps = vec![axis.spacing(); if axis.periodic { n } else { n - 1 }];
    let mut out = vec![0.0; values.len()];
    let mut line = vec![0.0; n * p];
    // the first node of every line along axis a: index with digit a equal to 0
    for start in (0..total).filter(|&j| (j / strides[a]) % n == 0) {
        for k in 0..n {
            let j = start + k * strides[a];
            line[k * p..(k + 1) * p].copy_from_slice(&values[j * p..(j + 1) * p]);
        }
        let m = moments(&line, p, &gaps, axis.periodic);
        for k in 0..n {
            let j = start + k * strides[a];
            out[j * p..(j + 1) * p].copy_from_slice(&m[k * p..(k + 1) * p]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a rectangle with one periodic axis the interpolant meets the nodes, reproduces a
    /// smooth function to O(h⁴) and its partial derivatives to O(h²).
    #[test]
    fn tensor_cubic_meets_the_nodes_and_approximates_derivatives() {
        let tau = 2.0 * std::f64::consts::PI;
        let grid = Grid::new(vec![
            Axis {
                lo: -0.5,
                hi: 1.0,
                points: 31,
                periodic: false,
            },
            Axis {
                lo: 0.0,
                hi: 1.0,
                points: 40,
                periodic: true,
            },
        ])
        .unwrap();
        let f = |x: f64, y: f64| (1.3 * x).exp() * (tau * y).cos();
        let fx = |x: f64, y: f64| 1.3 * f(x, y);
        let fxy = |x: f64, y: f64| -1.3 * tau * (1.3 * x).exp() * (tau * y).sin();
        let fyy = |x: f64, y: f64| -tau * tau * f(x, y);
        let values: Vec<f64> = (0..grid.len())
            .map(|k| {
                let n = grid.node(k);
                f(n[0], n[1])
            })
            .collect();
        let s = TensorCubic::new(&grid, &values, 1);
        for k in [0, 17, 31 * 5 + 3, grid.len() - 1] {
            let n = grid.node(k);
            assert!((s.eval(&n, &[0, 0])[0] - values[k]).abs() < 1e-13);
        }
        // away from the natural end (where s'' = 0 ≠ f'') the errors are O(h²) ≈ 2.5e-3
        for (x, y) in [(0.21, 0.37), (0.6, 0.99), (0.0, 1.3)] {
            assert!((s.eval(&[x, y], &[0, 0])[0] - f(x, y)).abs() < 1e-4);
            assert!((s.eval(&[x, y], &[1, 0])[0] - fx(x, y)).abs() < 1e-2);
            assert!((s.eval(&[x, y], &[1, 1])[0] - fxy(x, y)).abs() < 0.1);
            assert!((s.eval(&[x, y], &[0, 2])[0] - fyy(x, y)).abs() < 1.0);
        }
    }
}
