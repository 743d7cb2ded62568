//! Which wide turns between neighbouring grid values are a jump the grid does not resolve.
//!
//! A **jump edge** is a grid edge whose values turn by more than a quarter turn
//! ([`QUARTER_TURN`], [`Manifold::turn`]). On a curve every jump edge is a jump. On a grid of
//! dimension m ≥ 2 a map can be *forced* by its data to have a core where neighbours differ a
//! lot at every resolution: a map into S¹ (or SO(3)) of nonzero degree around a point of a 2-D
//! domain (hue around a grey pixel, a circle map with three markers) must turn by a full turn
//! around every loop about that point, however small, so the few edges nearest to it turn by a
//! quarter or more whatever h. Such a **point defect** touches O(1) cells; in 3-D the defects
//! of S¹ maps are lines, a core of O(1) cells across along a curve. A **seam** — a map that
//! jumps across a curve in 2-D, a surface in 3-D, which refinement would smooth or which the
//! embedded stencil failed to charge — has jump edges all along it: O(L/h) cells in 2-D,
//! O(A/h²) in 3-D.
//!
//! So the jump edges are grouped into clusters (two jump edges are in one cluster when a grid
//! cell contains both), and a cluster is a seam when it is wider than a defect's core:
//! on a 2-D grid when it spans more than [`CORE_SPAN`] cells along some axis; on a 3-D grid
//! when it also touches more cells than a line defect with a core of [`LINE_CORE_CELLS`]
//! cells across could along its span. Clusters that are not seams are counted as point (or
//! line) defects and allowed. The price: a seam shorter than [`CORE_SPAN`] + 1 cells (in 3-D
//! one less than [`LINE_CORE_CELLS`] + 1 cells across) passes as a defect.
//!
//! **Metric.** With a conformal metric Ω·δ on the domain (Appendix D), an edge whose Ω is
//! more than [`STRETCHED`] times the grid's median is [`STRETCHED`]^{1/2} times longer in the
//! metric than a typical one: the metric asks for a jump there (across an image edge), so such
//! edges are not jump edges.

use std::collections::HashMap;

use super::jumps::QUARTER_TURN;
use crate::energy::Metric;
use crate::manifold::Manifold;
use crate::Grid;

/// The widest a defect's core may be, in cells along any axis: a core at a node touches the
/// 2 × 2 cells around it, one inside a cell that cell and its four neighbours (3 across); on
/// coarse grids the second-order energy spreads it further (4 cells across for a torus map
/// with four data on 9 × 8 nodes), so a seam is a cluster wider than 5.
pub(crate) const CORE_SPAN: usize = 5;

/// The most cells a line defect's core touches across the line, per cell along it (3 × 3).
pub(crate) const LINE_CORE_CELLS: usize = 9;

/// An edge whose metric Ω exceeds this multiple of the median is stretched by the metric.
pub(crate) const STRETCHED: f64 = 4.0;

/// The jump edges of a fit, grouped.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct JumpClusters {
    /// The widest turn on a seam, and its edge (node indices): the fit is unresolved.
    pub seam: Option<(f64, (usize, usize))>,
    /// Clusters that are defect cores (allowed).
    pub defects: usize,
}

/// Group the jump edges of `values` (p per node) on `grid`; see the module docs.
pub(crate) fn jump_clusters(
    man: &dyn Manifold,
    grid: &Grid,
    values: &[f64],
    metric: Option<&Metric>,
) -> JumpClusters {
    let p = man.ambient_dim();
    let stretched = stretched_edges(metric);
    let edges: Vec<(f64, usize, usize)> = super::grid_edges(grid)
        .into_iter()
        .filter(|&(a, b)| !stretched(a, b))
        .map(|(a, b)| {
            let t = man.turn(&values[a * p..(a + 1) * p], &values[b * p..(b + 1) * p]);
            (t, a, b)
        })
        .filter(|&(t, _, _)| t > QUARTER_TURN)
        .collect();
    let widest =
        |members: &mut dyn Iterator<Item = usize>| {
            members.map(|e| edges[e]).fold(
                None,
                |best: Option<(f64, (usize, usize))>, (t, a, b)| match best {
                    Some((bt, _)) if bt >= t => best,
                    _ => Some((t, (a, b))),
                },
            )
        };
    if grid.dim() == 1 {
        return JumpClusters {
            seam: widest(&mut (0..edges.len())),
            defects: 0,
        };
    }
    let mut out = JumpClusters::default();
    for c in cluster(grid, &edges) {
        if is_seam(grid, &c.cells) {
            let w = widest(&mut c.edges.iter().copied());
            if w.is_some_and(|(t, _)| out.seam.is_none_or(|(s, _)| t > s)) {
                out.seam = w;
            }
        } else {
            out.defects += 1;
        }
    }
    out
}

/// Whether edge (a, b) is stretched by the metric ([`STRETCHED`]).
fn stretched_edges(metric: Option<&Metric>) -> impl Fn(usize, usize) -> bool + '_ {
    let median = metric.map(|m| {
        let mut v = m.values().to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    });
    move |a, b| match (metric, median) {
        (Some(m), Some(med)) => 0.5 * (m.values()[a] + m.values()[b]) > STRETCHED * med,
        _ => false,
    }
}

/// A cluster of jump edges: indices into the edge list, and the cells (node index of the
/// lower corner) that contain them, sorted.
struct Cluster {
    edges: Vec<usize>,
    cells: Vec<usize>,
}

/// The clusters of jump edges, by union–find over the cells that contain an edge.
fn cluster(grid: &Grid, edges: &[(f64, usize, usize)]) -> Vec<Cluster> {
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut parent: Vec<usize> = (0..edges.len()).collect();
    let strides = grid.strides();
    let mut first_in_cell: HashMap<usize, usize> = HashMap::new();
    let mut edge_cells: Vec<Vec<usize>> = Vec::with_capacity(edges.len());
    for (e, &(_, a, b)) in edges.iter().enumerate() {
        let cells: Vec<usize> = cells_of_edge(grid, a, b)
            .iter()
            .map(|c| c.iter().zip(&strides).map(|(i, s)| i * s).sum())
            .collect();
        for &id in &cells {
            if let Some(&f) = first_in_cell.get(&id) {
                let (ra, rb) = (root(&mut parent, f), root(&mut parent, e));
                parent[ra] = rb;
            } else {
                first_in_cell.insert(id, e);
            }
        }
        edge_cells.push(cells);
    }
    let mut index: HashMap<usize, usize> = HashMap::new();
    let mut clusters: Vec<Cluster> = Vec::new();
    for (e, cells) in edge_cells.into_iter().enumerate() {
        let r = root(&mut parent, e);
        let c = *index.entry(r).or_insert_with(|| {
            clusters.push(Cluster {
                edges: Vec::new(),
                cells: Vec::new(),
            });
            clusters.len() - 1
        });
        clusters[c].edges.push(e);
        clusters[c].cells.extend(cells);
    }
    for c in &mut clusters {
        c.cells.sort_unstable();
        c.cells.dedup();
    }
    clusters
}

/// The grid cells (lower-corner multi-indices) that contain the edge between neighbours a and
/// b: the edge's own axis at its start, either side along every other axis where a cell fits.
fn cells_of_edge(grid: &Grid, a: usize, b: usize) -> Vec<Vec<usize>> {
    let axes = grid.axes();
    let (ma, mb) = (grid.multi_index(a), grid.multi_index(b));
    let along = (0..axes.len()).find(|&i| ma[i] != mb[i]).unwrap_or(0);
    // the start of the edge along its axis: a, unless the edge wraps the other way
    let start = if (ma[along] + 1) % axes[along].points == mb[along] {
        ma[along]
    } else {
        mb[along]
    };
    let mut cells = vec![Vec::with_capacity(axes.len())];
    for (i, axis) in axes.iter().enumerate() {
        let options: Vec<usize> = if i == along {
            vec![start]
        } else {
            let n = axis.points;
            let below = if axis.periodic {
                Some((ma[i] + n - 1) % n)
            } else {
                ma[i].checked_sub(1)
            };
            let at = (axis.periodic || ma[i] + 1 < n).then_some(ma[i]);
            below.into_iter().chain(at).collect()
        };
        cells = cells
            .into_iter()
            .flat_map(|c| {
                options.iter().map(move |&o| {
                    let mut c = c.clone();
                    c.push(o);
                    c
                })
            })
            .collect();
    }
    cells
}

/// Whether a cluster touching `cells` (distinct lower-corner node indices) is a seam rather
/// than a defect's core.
fn is_seam(grid: &Grid, cells: &[usize]) -> bool {
    let corners: Vec<Vec<usize>> = cells.iter().map(|&c| grid.multi_index(c)).collect();
    let span = (0..grid.dim())
        .map(|i| {
            let mut idx: Vec<usize> = corners.iter().map(|c| c[i]).collect();
            idx.sort_unstable();
            idx.dedup();
            idx.len()
        })
        .max()
        .unwrap_or(0);
    if span <= CORE_SPAN {
        return false;
    }
    // a line defect's core: at most LINE_CORE_CELLS cells across, at each of `span` places
    grid.dim() == 2 || cells.len() > LINE_CORE_CELLS * span
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::{Circle, Sphere};

    /// Angles θ on a grid as points of S¹ ⊂ R².
    fn circle_values(theta: &[f64]) -> Vec<f64> {
        theta.iter().flat_map(|t| [t.cos(), t.sin()]).collect()
    }

    fn rectangle(n: usize) -> Grid {
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap()
    }

    /// θ = the angle about a point inside a cell, on 21² and 81²: one defect, no seam, at
    /// every resolution; the same map with a half turn added on one half is a seam.
    #[test]
    fn a_winding_is_a_defect_and_a_half_turn_step_is_a_seam() {
        for n in [21, 81] {
            let grid = rectangle(n);
            let theta: Vec<f64> = (0..grid.len())
                .map(|k| {
                    let x = grid.node(k);
                    (x[1] - 0.513).atan2(x[0] - 0.487)
                })
                .collect();
            let c = jump_clusters(&Circle::new(), &grid, &circle_values(&theta), None);
            assert_eq!((c.seam, c.defects), (None, 1), "n = {n}");
            // a step of 0.6 turns along x = 0.24 (between nodes): a seam across the grid
            let stepped: Vec<f64> = (0..grid.len())
                .map(|k| {
                    let x = grid.node(k);
                    if x[0] < 0.24 {
                        0.0
                    } else {
                        0.6 * std::f64::consts::TAU
                    }
                })
                .collect();
            let c = jump_clusters(&Circle::new(), &grid, &circle_values(&stepped), None);
            let (t, (a, b)) = c.seam.expect("a seam");
            assert!((t - 0.4 * std::f64::consts::TAU).abs() < 1e-9, "{t}");
            assert!(grid.node(a)[0] < 0.24 && grid.node(b)[0] > 0.24, "{a} {b}");
        }
    }

    /// A step across a periodic axis's wrap and on a 3-D grid is a seam; a winding about a
    /// line of the box (a line defect) is not.
    #[test]
    fn seams_and_line_defects_in_three_dimensions() {
        let grid = Grid::cuboid([0.0; 3], [1.0; 3], [13, 13, 13]).unwrap();
        let winding: Vec<f64> = (0..grid.len())
            .map(|k| {
                let x = grid.node(k);
                (x[1] - 0.52).atan2(x[0] - 0.47)
            })
            .collect();
        let c = jump_clusters(&Circle::new(), &grid, &circle_values(&winding), None);
        assert!(c.seam.is_none() && c.defects >= 1, "{c:?}");
        let s2 = Sphere::new(2);
        let step: Vec<f64> = (0..grid.len())
            .flat_map(|k| {
                let s = if grid.node(k)[2] < 0.5 { 1.0 } else { -1.0 };
                [s, 0.0, 0.0]
            })
            .collect();
        assert!(jump_clusters(&s2, &grid, &step, None).seam.is_some());
    }

    /// Edges where the metric is large are not jump edges: the metric asks for the jump.
    #[test]
    fn a_step_across_a_stretched_edge_is_allowed() {
        let grid = rectangle(21);
        let step: Vec<f64> = (0..grid.len())
            .map(|k| if grid.node(k)[0] < 0.49 { 0.0 } else { 2.5 })
            .collect();
        let omega: Vec<f64> = (0..grid.len())
            .map(|k| {
                if (grid.node(k)[0] - 0.5).abs() < 0.03 {
                    50.0
                } else {
                    1.0
                }
            })
            .collect();
        let metric = Metric::from_values(omega).unwrap();
        let values = circle_values(&step);
        let man = Circle::new();
        assert!(jump_clusters(&man, &grid, &values, None).seam.is_some());
        assert_eq!(
            jump_clusters(&man, &grid, &values, Some(&metric)).seam,
            None
        );
    }
}
