//! Input domains M: regular grids over intervals, rectangles, circles (and boxes).
//!
//! A [`Grid`] is a tensor product of one to three [`Axis`] values. Each axis is either a closed
//! interval [lo, hi] sampled at `points` nodes with spacing h = (hi − lo)/(points − 1), or a
//! periodic parameter t ∈ [0, 1) sampled at `points` nodes t_k = k/points (spacing 1/points,
//! no boundary). Nodes are numbered with the **first axis fastest**: node (i, j, k) has index
//! i + n₀ (j + n₁ k). Everything downstream (stencils, interpolation, the unknown vector)
//! works on any number of axes, so a 3-D box is one more constructor, not a rewrite.

use crate::error::{DomainPart, Error, Field, Result};
use crate::spec::{MIN_INTERVAL_POINTS, MIN_PERIODIC_POINTS};

pub use crate::spec::MAX_NODES;

/// One axis of a grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    /// Left end (0 for a periodic axis).
    pub lo: f64,
    /// Right end (1 for a periodic axis, where 1 is identified with 0).
    pub hi: f64,
    /// Number of nodes (≥ 2 for an interval axis, ≥ 3 for a periodic one).
    pub points: usize,
    /// Whether the axis wraps around (a circle).
    pub periodic: bool,
}

impl Axis {
    /// Node spacing h.
    pub fn spacing(&self) -> f64 {
        if self.periodic {
            (self.hi - self.lo) / self.points as f64
        } else {
            (self.hi - self.lo) / (self.points - 1) as f64
        }
    }

    /// Coordinate of node k.
    pub fn node(&self, k: usize) -> f64 {
        if !self.periodic && k + 1 == self.points {
            self.hi
        } else {
            self.lo + k as f64 * self.spacing()
        }
    }

    /// Check this axis (`axis`: its index on a grid of several axes, for the messages).
    fn validate(&self, axis: Option<usize>) -> Result<()> {
        let field = |part| Field::Domain(part);
        if !self.lo.is_finite() {
            return Err(Error::invalid(
                field(DomainPart::Lo(axis)),
                "is not a finite number",
            ));
        }
        if !self.hi.is_finite() {
            return Err(Error::invalid(
                field(DomainPart::Hi(axis)),
                "is not a finite number",
            ));
        }
        if self.hi <= self.lo {
            return Err(Error::invalid(
                field(DomainPart::Hi(axis)),
                format!(
                    "must be greater than lo ({} <= {})",
                    show(self.hi),
                    show(self.lo)
                ),
            ));
        }
        if !(self.hi - self.lo).is_finite() {
            return Err(Error::invalid(
                field(DomainPart::Hi(axis)),
                format!(
                    "the domain's width hi − lo = {:e} − ({:e}) overflows",
                    self.hi, self.lo
                ),
            ));
        }
        let min = if self.periodic {
            MIN_PERIODIC_POINTS
        } else {
            MIN_INTERVAL_POINTS
        };
        if self.points < min {
            return Err(Error::invalid(
                field(DomainPart::Points(axis)),
                format!("needs at least {min} points per axis, got {}", self.points),
            ));
        }
        Ok(())
    }

    /// Cell index and fractional position of x on this axis: x lies between nodes
    /// `k` and `k + 1` (mod points if periodic) at fraction `f ∈ [0, 1]`.
    /// `None` if x is outside the axis (periodic axes accept [lo, hi]).
    fn locate(&self, x: f64) -> Option<(usize, f64)> {
        if !x.is_finite() || x < self.lo || x > self.hi {
            return None;
        }
        let h = self.spacing();
        let s = (x - self.lo) / h;
        if self.periodic {
            let k = (s.floor() as usize).min(self.points);
            let f = s - k as f64;
            Some((k % self.points, f.clamp(0.0, 1.0)))
        } else {
            let k = (s.floor() as usize).min(self.points - 2);
            Some((k, (s - k as f64).clamp(0.0, 1.0)))
        }
    }
}

pub(crate) use crate::spec::show;

/// A regular grid over the input domain M.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    axes: Vec<Axis>,
}

/// Multilinear interpolation weights of one point: up to 2^d (node, weight) pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct Stencil {
    /// Node indices.
    pub nodes: Vec<usize>,
    /// Weights, non-negative, summing to 1.
    pub weights: Vec<f64>,
}

/// Node index strides of a grid with `shape` nodes per axis, first axis fastest: node
/// (i_0, i_1, …) is Σ_a i_a · stride_a.
pub(crate) fn shape_strides(shape: &[usize]) -> Vec<usize> {
    shape
        .iter()
        .scan(1, |s, &n| {
            let v = *s;
            *s *= n;
            Some(v)
        })
        .collect()
}

impl Grid {
    /// A grid from explicit axes (1 to 3 of them), validated.
    pub fn new(axes: Vec<Axis>) -> Result<Self> {
        if axes.is_empty() || axes.len() > 3 {
            return Err(Error::invalid(
                Field::Domain(DomainPart::Whole),
                "a grid has 1 to 3 axes",
            ));
        }
        let single = axes.len() == 1;
        for (a, axis) in axes.iter().enumerate() {
            axis.validate((!single).then_some(a))?;
        }
        let grid = Grid { axes };
        grid.nodes_checked()?;
        Ok(grid)
    }

    /// The interval [lo, hi] with `points` nodes.
    pub fn interval(lo: f64, hi: f64, points: usize) -> Result<Self> {
        Grid::new(vec![Axis {
            lo,
            hi,
            points,
            periodic: false,
        }])
    }

    /// The rectangle [lo₀, hi₀] × [lo₁, hi₁] with its own node count per axis.
    pub fn rectangle(lo: [f64; 2], hi: [f64; 2], points: [usize; 2]) -> Result<Self> {
        Self::boxed(&lo, &hi, &points)
    }

    /// The box [lo₀, hi₀] × [lo₁, hi₁] × [lo₂, hi₂].
    pub fn cuboid(lo: [f64; 3], hi: [f64; 3], points: [usize; 3]) -> Result<Self> {
        Self::boxed(&lo, &hi, &points)
    }

    fn boxed(lo: &[f64], hi: &[f64], points: &[usize]) -> Result<Self> {
        let axes = (0..lo.len())
            .map(|a| Axis {
                lo: lo[a],
                hi: hi[a],
                points: points[a],
                periodic: false,
            })
            .collect();
        Grid::new(axes)
    }

    /// The circle: periodic parameter t ∈ [0, 1) with `points` nodes (no boundary).
    pub fn circle(points: usize) -> Result<Self> {
        Grid::new(vec![Axis {
            lo: 0.0,
            hi: 1.0,
            points,
            periodic: true,
        }])
    }

    fn nodes_checked(&self) -> Result<usize> {
        let mut n: usize = 1;
        for a in &self.axes {
            n = n
                .checked_mul(a.points)
                .filter(|&n| n <= MAX_NODES)
                .ok_or_else(|| {
                    Error::invalid(
                        Field::Domain(DomainPart::Points(None)),
                        "too many grid points",
                    )
                })?;
        }
        Ok(n)
    }

    /// The same domain with about half the nodes per axis (an interval axis of n nodes gets
    /// (n + 1)/2, so that every other node is kept; a periodic one n/2), or `None` if an
    /// axis would fall below 3 nodes.
    pub fn coarsened(&self) -> Option<Grid> {
        let axes: Option<Vec<Axis>> = self
            .axes
            .iter()
            .map(|a| {
                let points = if a.periodic {
                    a.points / 2
                } else {
                    a.points.div_ceil(2)
                };
                (points >= 3).then_some(Axis { points, ..*a })
            })
            .collect();
        Some(Grid { axes: axes? })
    }

    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Number of axes (the dimension m of M).
    pub fn dim(&self) -> usize {
        self.axes.len()
    }

    /// Node counts per axis.
    pub fn shape(&self) -> Vec<usize> {
        self.axes.iter().map(|a| a.points).collect()
    }

    /// Total number of nodes.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.points).product()
    }

    /// Always false: a valid grid has at least 2 nodes.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Index stride of each axis (first axis fastest).
    pub fn strides(&self) -> Vec<usize> {
        shape_strides(&self.shape())
    }

    /// Volume of one grid cell, Π h_a.
    pub fn cell_volume(&self) -> f64 {
        self.axes.iter().map(|a| a.spacing()).product()
    }

    /// Multi-index of node `k`.
    pub fn multi_index(&self, mut k: usize) -> Vec<usize> {
        self.axes
            .iter()
            .map(|a| {
                let i = k % a.points;
                k /= a.points;
                i
            })
            .collect()
    }

    /// Coordinates of node `k`.
    pub fn node(&self, k: usize) -> Vec<f64> {
        self.multi_index(k)
            .iter()
            .zip(&self.axes)
            .map(|(&i, a)| a.node(i))
            .collect()
    }

    /// Check that the C² evaluator ([`crate::Spline::eval`], [`crate::Spline::derivative`])
    /// of a spline on this grid accepts x, before anything is fitted: inside the domain,
    /// periodic axes anywhere, and on an interval also beyond its ends (the geodesic
    /// continuation). Errors as the evaluator's ([`Field::Point`]).
    pub fn check_evaluable(&self, x: &[f64]) -> Result<()> {
        crate::interpolant::extrapolation::place(&self.axes, x).map(|_| ())
    }

    /// Multilinear interpolation stencil of the point x (2^d corners, zero weights kept so
    /// the sparsity pattern does not depend on where inside its cell x falls).
    ///
    /// Errors are about [`Field::Point`] (a coordinate of it on grids of several axes) when x
    /// has the wrong length, is not finite or lies outside M.
    pub fn locate(&self, x: &[f64]) -> Result<Stencil> {
        let d = self.axes.len();
        if x.len() != d {
            return Err(Error::invalid(
                Field::Point { axis: None },
                format!("expected {d} coordinate(s), got {}", x.len()),
            ));
        }
        let strides = self.strides();
        let mut cells = Vec::with_capacity(d);
        for (a, (axis, &xa)) in self.axes.iter().zip(x).enumerate() {
            let name = Field::Point {
                axis: (d > 1).then_some(a),
            };
            if !xa.is_finite() {
                return Err(Error::invalid(name, "is not a finite number"));
            }
            let cell = axis.locate(xa).ok_or_else(|| {
                Error::invalid(
                    name,
                    format!(
                        "{} is outside the domain [{}, {}]",
                        show(xa),
                        show(axis.lo),
                        show(axis.hi)
                    ),
                )
            })?;
            cells.push(cell);
        }
        let corners = 1usize << d;
        let mut nodes = Vec::with_capacity(corners);
        let mut weights = Vec::with_capacity(corners);
        for c in 0..corners {
            let mut node = 0;
            let mut w = 1.0;
            for (a, (axis, &(k, f))) in self.axes.iter().zip(&cells).enumerate() {
                let upper = (c >> a) & 1 == 1;
                let idx = if upper { (k + 1) % axis.points } else { k };
                node += idx * strides[a];
                w *= if upper { f } else { 1.0 - f };
            }
            nodes.push(node);
            weights.push(w);
        }
        Ok(Stencil { nodes, weights })
    }

    /// Multilinear interpolation of node values given on this grid (`values`, `p` per node) at
    /// every node of `onto`, a grid over the same domain, into `out` (`p` per node of `onto`,
    /// node order as everywhere). The weights are those of [`Grid::locate`], bit for bit, but
    /// found once per axis: interpolating a coarse-to-fine start node by node through `locate`
    /// (six small allocations per node) took 8–10 ms of the 14k-node hue fit's ~100 ms.
    pub fn interpolate_onto(
        &self,
        values: &[f64],
        p: usize,
        onto: &Grid,
        out: &mut [f64],
    ) -> Result<()> {
        let d = self.dim();
        if onto.dim() != d {
            return Err(Error::invalid(
                Field::Domain(DomainPart::Whole),
                format!("has {} axes, the values' grid {d}", onto.dim()),
            ));
        }
        if values.len() != self.len() * p || out.len() != onto.len() * p {
            return Err(Error::invalid(
                Field::Values,
                format!(
                    "expected {} and {} values for {p} per node, got {} and {}",
                    self.len() * p,
                    onto.len() * p,
                    values.len(),
                    out.len()
                ),
            ));
        }
        // per axis and node of `onto`: (lower, upper) node index times stride, fraction
        let strides = self.strides();
        let mut cells: Vec<Vec<(usize, usize, f64)>> = Vec::with_capacity(d);
        for (a, (axis, target)) in self.axes.iter().zip(&onto.axes).enumerate() {
            let mut c = Vec::with_capacity(target.points);
            for i in 0..target.points {
                let x = target.node(i);
                let (k, f) = axis.locate(x).ok_or_else(|| {
                    Error::invalid(
                        Field::Domain(DomainPart::Whole),
                        format!(
                            "node {} on axis {a} is outside the values' domain [{}, {}]",
                            show(x),
                            show(axis.lo),
                            show(axis.hi)
                        ),
                    )
                })?;
                c.push((k * strides[a], ((k + 1) % axis.points) * strides[a], f));
            }
            cells.push(c);
        }
        let corners = 1usize << d;
        let mut index = [0usize; 3];
        for z in out.chunks_mut(p) {
            z.iter_mut().for_each(|v| *v = 0.0);
            for c in 0..corners {
                let (mut node, mut w) = (0, 1.0);
                for a in 0..d {
                    let (lo, hi, f) = cells[a][index[a]];
                    if (c >> a) & 1 == 1 {
                        node += hi;
                        w *= f;
                    } else {
                        node += lo;
                        w *= 1.0 - f;
                    }
                }
                for (v, y) in z.iter_mut().zip(&values[node * p..(node + 1) * p]) {
                    *v += w * y;
                }
            }
            // next node, first axis fastest
            for a in 0..d {
                index[a] += 1;
                if index[a] < onto.axes[a].points {
                    break;
                }
                index[a] = 0;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `interpolate_onto` gives what `locate` does at every node, bit for bit, on nested and
    /// non-nested coarsenings (an interval axis of 100 nodes coarsens to 50, whose nodes are
    /// not every other fine node) and on a periodic axis.
    #[test]
    fn interpolate_onto_matches_locate() {
        let fine = Grid::new(vec![
            Axis {
                lo: -1.0,
                hi: 2.0,
                points: 13,
                periodic: false,
            },
            Axis {
                lo: 0.0,
                hi: 1.0,
                points: 10,
                periodic: true,
            },
            Axis {
                lo: 0.5,
                hi: 0.75,
                points: 6,
                periodic: false,
            },
        ])
        .unwrap();
        for coarse in [
            fine.coarsened().unwrap(),
            Grid::new(vec![
                Axis {
                    lo: -1.0,
                    hi: 2.0,
                    points: 4,
                    periodic: false,
                },
                Axis {
                    lo: 0.0,
                    hi: 1.0,
                    points: 3,
                    periodic: true,
                },
                Axis {
                    lo: 0.5,
                    hi: 0.75,
                    points: 2,
                    periodic: false,
                },
            ])
            .unwrap(),
        ] {
            let p = 2;
            let values: Vec<f64> = (0..coarse.len() * p)
                .map(|i| (0.37 * i as f64).sin())
                .collect();
            let mut out = vec![0.0; fine.len() * p];
            coarse
                .interpolate_onto(&values, p, &fine, &mut out)
                .unwrap();
            for k in 0..fine.len() {
                let st = coarse.locate(&fine.node(k)).unwrap();
                for a in 0..p {
                    let mut z = 0.0;
                    for (&j, &w) in st.nodes.iter().zip(&st.weights) {
                        z += w * values[j * p + a];
                    }
                    assert_eq!(out[k * p + a], z, "node {k}, component {a}");
                }
            }
        }
        let other = Grid::rectangle([0.0, 0.0], [1.0, 2.0], [4, 4]).unwrap();
        let wider = Grid::rectangle([0.0, 0.0], [1.0, 3.0], [4, 4]).unwrap();
        let mut out = vec![0.0; 16];
        let e = other
            .interpolate_onto(&[0.0; 16], 1, &wider, &mut out)
            .unwrap_err();
        assert!(e.to_string().contains("outside"), "{e}");
        assert!(other
            .interpolate_onto(&[0.0; 15], 1, &wider, &mut out)
            .is_err());
    }

    #[test]
    fn interval_nodes_and_locate() {
        let g = Grid::interval(0.0, 2.0, 5).unwrap();
        assert_eq!(g.len(), 5);
        assert_eq!(g.node(4), vec![2.0]);
        let s = g.locate(&[1.25]).unwrap();
        assert_eq!(s.nodes, vec![2, 3]);
        assert!((s.weights[0] - 0.5).abs() < 1e-15 && (s.weights[1] - 0.5).abs() < 1e-15);
        // right end lies in the last cell with weight 1 on the last node
        let s = g.locate(&[2.0]).unwrap();
        assert_eq!(s.nodes, vec![3, 4]);
        assert_eq!(s.weights, vec![0.0, 1.0]);
        assert!(g.locate(&[2.0000001]).is_err());
    }

    #[test]
    fn circle_wraps() {
        let g = Grid::circle(4).unwrap();
        let s = g.locate(&[0.875]).unwrap();
        assert_eq!(s.nodes, vec![3, 0]);
        assert!((s.weights[1] - 0.5).abs() < 1e-15);
        let s = g.locate(&[1.0]).unwrap();
        assert_eq!(s.nodes[0], 0);
        assert!((s.weights[0] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn rectangle_first_axis_fastest() {
        let g = Grid::rectangle([0.0, 0.0], [1.0, 2.0], [3, 5]).unwrap();
        assert_eq!(g.multi_index(7), vec![1, 2]);
        assert_eq!(g.node(7), vec![0.5, 1.0]);
        let s = g.locate(&[0.25, 1.0]).unwrap();
        assert_eq!(s.nodes, vec![6, 7, 9, 10]);
        let sum: f64 = s.weights.iter().sum();
        assert!((sum - 1.0).abs() < 1e-15);
    }

    #[test]
    fn invalid_grids_name_the_field() {
        let e = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [4, 1]).unwrap_err();
        assert_eq!(e.to_string().split(':').next().unwrap(), "domain.points[1]");
        let e = Grid::interval(1.0, 0.0, 4).unwrap_err();
        assert!(e.to_string().starts_with("domain.hi:"), "{e}");
        let e = Grid::interval(0.0, f64::NAN, 4).unwrap_err();
        assert!(e.to_string().starts_with("domain.hi:"), "{e}");
    }
}
