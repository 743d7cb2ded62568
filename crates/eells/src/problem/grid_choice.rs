//! A grid chosen from the data ([`Problem::grid_from_data`]), and the check that a given grid
//! resolves its data.

use std::collections::HashMap;

use super::smoothing::Smoothing;
use super::{Problem, Request, Sample, Spline};
use crate::domain::{Axis, Grid, MAX_NODES};
use crate::error::{Error, Result};
use crate::solver::{DataTerm, StopReason};

/// Nodes per gap between consecutive distinct data in 1-D.
const NODES_PER_GAP: f64 = 3.0;
/// Grid cells per datum to start from on 2-D and 3-D domains.
const CELLS_PER_DATUM: f64 = 4.0;
/// Fewest nodes of a chosen axis.
const MIN_POINTS: usize = 9;
/// The discretisation error is held below this fraction of max(spread, residual).
const RELATIVE_ERROR: f64 = 1e-3;
/// Grid doublings after the first choice before giving up on the target.
const MAX_DOUBLINGS: usize = 4;
/// Grid doublings of an unresolved fit (a jump) before reporting it: a jump that an 8× finer
/// grid still has is not the grid's coarseness.
const UNRESOLVED_DOUBLINGS: usize = 3;

/// How the grid of a fit was chosen, and how well it resolves the data.
#[derive(Debug, Clone, PartialEq)]
pub struct GridReport {
    /// Nodes per axis of the grid of the spline.
    pub points: Vec<usize>,
    /// Whether the node counts were chosen from the data.
    pub from_data: bool,
    /// The estimated discretisation error: a third of the largest distance, over the nodes of
    /// a twice coarser grid, between this grid's spline and that grid's (the Richardson
    /// estimate for the second-order discretisation; on N; chosen grids only).
    pub discretisation_error: Option<f64>,
    /// What it was held to: 1e-3 of the larger of the data's spread (RMS deviation from their
    /// mean in the embedding) and the fit's RMS residual.
    pub target: Option<f64>,
    /// Grid cells holding two or more distinct data points (of positive weight): the grid is
    /// coarser than the data there.
    pub crowded_cells: usize,
    /// The memory available stopped the refinement before the target was met.
    pub capped_by_memory: bool,
}

impl GridReport {
    /// The report of a grid given by the user.
    pub(super) fn given(grid: &Grid, crowded_cells: usize) -> GridReport {
        GridReport {
            points: grid.shape(),
            from_data: false,
            discretisation_error: None,
            target: None,
            crowded_cells,
            capped_by_memory: false,
        }
    }
}

/// Cells of `grid` holding two or more distinct points of samples of positive weight.
pub(super) fn crowded_cells(grid: &Grid, samples: &[Sample]) -> usize {
    let mut cells: HashMap<Vec<usize>, (&[f64], bool)> = HashMap::new();
    let mut crowded = 0;
    for s in samples.iter().filter(|s| s.w > 0.0) {
        let Ok(st) = grid.locate(&s.x) else {
            continue;
        };
        let mut key = st.nodes.clone();
        key.sort_unstable();
        match cells.get_mut(&key) {
            None => {
                cells.insert(key, (&s.x, false));
            }
            Some((x, counted)) => {
                if !*counted && *x != s.x.as_slice() {
                    *counted = true;
                    crowded += 1;
                }
            }
        }
    }
    crowded
}

/// The fit on a grid chosen from the data, refined until the discretisation error meets its
/// target or memory runs out.
pub(super) fn fit_on_data_grid(problem: &Problem, request: Request) -> Result<Spline> {
    // the samples' own errors first (a negative weight is named, not skipped); the spread of
    // the data is the same on every grid
    let spread = spread(&problem.data_term()?, problem.manifold.ambient_dim());
    let mut points = first_points(problem)?;
    let mut capped = false;
    while problem.on_points(&points)?.check_memory().is_err() {
        capped = true;
        points = coarser(problem.grid.axes(), &points);
        if points.iter().all(|&n| n <= 3) {
            problem.on_points(&points)?.check_memory()?;
        }
    }
    let fine = problem.on_points(&points)?;
    let mut spline = fine.fit_on_grid(request, None)?;
    let mut fits = spline.smoothing().fits;
    if spline.report().stop == StopReason::Unresolved {
        spline = refine_unresolved(problem, spline, request, &mut fits, &mut capped)?;
        if spline.report().stop == StopReason::Unresolved {
            // still a jump: the change between grids would be the jump, not an error estimate
            let mut smoothing = spline.smoothing();
            smoothing.fits = fits;
            let report = GridReport {
                points: spline.grid().shape(),
                from_data: true,
                discretisation_error: None,
                target: None,
                crowded_cells: spline.grid_report().crowded_cells,
                capped_by_memory: capped,
            };
            return Ok(spline.with_reports(smoothing, report));
        }
    }
    // refits and the comparison keep the λ found (scale-free: the same on every grid)
    let keep = match request {
        Request::Smoothing(Smoothing::Interpolate) | Request::Weight(_) => request,
        _ => Request::Smoothing(Smoothing::Lambda(spline.smoothing().lambda)),
    };
    let first = spline.smoothing();
    let mut estimate;
    let mut target;
    let mut doublings = 0;
    // after a doubling, the twice coarser grid is the last one: its fit is the comparison
    let mut previous: Option<Spline> = None;
    loop {
        let coarse = match previous.take() {
            Some(coarse) => coarse,
            None => {
                let coarse_points = coarser(problem.grid.axes(), spline.grid().shape().as_slice());
                let coarse = problem.on_points(&coarse_points)?.fit_on_grid(keep, None)?;
                fits += coarse.smoothing().fits;
                coarse
            }
        };
        // second order: the fine grid's error is about a third of the change (Richardson)
        estimate = distance_between(&spline, &coarse)? / 3.0;
        target = RELATIVE_ERROR * spread.max(rms_residual(&spline));
        if estimate <= target || doublings == MAX_DOUBLINGS {
            break;
        }
        let finer = finer(problem.grid.axes(), spline.grid().shape().as_slice());
        let refined = problem.on_points(&finer)?;
        if refined.check_memory().is_err() {
            capped = true;
            break;
        }
        let p = problem.manifold.ambient_dim();
        let mut warm = vec![0.0; refined.grid.len() * p];
        spline
            .grid()
            .interpolate_onto(spline.grid_values(), p, &refined.grid, &mut warm)?;
        let fitted = refined.fit_on_grid(keep, Some(warm))?;
        fits += fitted.smoothing().fits;
        previous = Some(std::mem::replace(&mut spline, fitted));
        doublings += 1;
    }
    let mut smoothing = spline.smoothing();
    smoothing.requested = first.requested;
    smoothing.gcv = first.gcv.or(smoothing.gcv);
    smoothing.at_search_limit = first.at_search_limit;
    smoothing.fits = fits;
    let report = GridReport {
        points: spline.grid().shape(),
        from_data: true,
        discretisation_error: Some(estimate),
        target: Some(target),
        crowded_cells: spline.grid_report().crowded_cells,
        capped_by_memory: capped && estimate > target,
    };
    Ok(spline.with_reports(smoothing, report))
}

/// Double a chosen grid while its fit is unresolved (a jump between neighbours, see
/// `problem::seams`): a jump that only the grid's coarseness made is smoothed on a finer
/// grid. At most [`UNRESOLVED_DOUBLINGS`] times and within the memory available (`capped` is set
/// when memory stops it); each refit starts afresh (interpolating a jump would keep it) with
/// the original request. Still unresolved at the cap, the finest fit is returned as it is:
/// its stop stays [`StopReason::Unresolved`], with its warning. `fits` counts the fits.
fn refine_unresolved(
    problem: &Problem,
    mut spline: Spline,
    request: Request,
    fits: &mut usize,
    capped: &mut bool,
) -> Result<Spline> {
    for _ in 0..UNRESOLVED_DOUBLINGS {
        if spline.report().stop != StopReason::Unresolved {
            break;
        }
        let refined = problem.on_points(&finer(problem.grid.axes(), &spline.grid().shape()))?;
        if refined.check_memory().is_err() {
            *capped = true;
            break;
        }
        spline = refined.fit_on_grid(request, None)?;
        *fits += spline.smoothing().fits;
    }
    Ok(spline)
}

impl Problem {
    /// The same problem on the grid of this one's bounds with `points` nodes per axis.
    fn on_points(&self, points: &[usize]) -> Result<Problem> {
        let axes = self
            .grid
            .axes()
            .iter()
            .zip(points)
            .map(|(a, &points)| Axis { points, ..*a })
            .collect();
        Ok(Problem {
            grid: Grid::new(axes)?,
            nodes_from_data: false,
            ..self.clone()
        })
    }
}

/// The first choice of node counts: 3 per gap between consecutive distinct data in 1-D, about
/// 4 cells per datum in 2-D and 3-D, at least [`MIN_POINTS`] per axis.
fn first_points(problem: &Problem) -> Result<Vec<usize>> {
    let axes = problem.grid.axes();
    let xs: Vec<&[f64]> = problem
        .samples
        .iter()
        .filter(|s| s.w > 0.0 && s.x.len() == axes.len())
        .map(|s| s.x.as_slice())
        .collect();
    if xs.is_empty() {
        return Err(Error::invalid(
            crate::error::Field::Data,
            "needs at least one data point of positive weight",
        ));
    }
    if axes.len() == 1 {
        let a = &axes[0];
        let mut t: Vec<f64> = xs.iter().map(|x| x[0]).collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        let mut gaps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        if a.periodic && t.len() > 1 {
            gaps.push(a.hi - a.lo - (t[t.len() - 1] - t[0]));
        }
        let length = a.hi - a.lo;
        let gap = gaps
            .into_iter()
            .filter(|g| *g > 1e-12 * length)
            .fold(f64::INFINITY, f64::min);
        let cells = if gap.is_finite() {
            (NODES_PER_GAP * length / gap).ceil()
        } else {
            0.0
        };
        let cells = cells.clamp(0.0, (MAX_NODES - 1) as f64) as usize;
        let points = if a.periodic { cells } else { cells + 1 };
        return Ok(vec![points.max(MIN_POINTS)]);
    }
    let d = axes.len() as f64;
    let log_volume: f64 = axes.iter().map(|a| (a.hi - a.lo).ln()).sum();
    let cells = (CELLS_PER_DATUM * xs.len() as f64).min(MAX_NODES as f64 / 2f64.powf(d));
    let cell = ((log_volume - cells.ln()) / d).exp();
    Ok(axes
        .iter()
        .map(|a| {
            let cells = ((a.hi - a.lo) / cell).ceil().min(1e9) as usize;
            (if a.periodic { cells } else { cells + 1 }).max(MIN_POINTS)
        })
        .collect())
}

/// Twice coarser node counts (every other node kept on intervals).
fn coarser(axes: &[Axis], points: &[usize]) -> Vec<usize> {
    axes.iter()
        .zip(points)
        .map(|(a, &n)| {
            if a.periodic {
                (n / 2).max(3)
            } else {
                ((n - 1) / 2 + 1).max(2)
            }
        })
        .collect()
}

/// Twice finer node counts (a node between every two).
fn finer(axes: &[Axis], points: &[usize]) -> Vec<usize> {
    axes.iter()
        .zip(points)
        .map(|(a, &n)| if a.periodic { 2 * n } else { 2 * n - 1 })
        .collect()
}

/// The largest distance on N between `coarse` at its nodes and `fine` there: every node of the
/// twice coarser grid is a node of the fine one, so this is the change of the discrete
/// solution, not the interpolation error between coarse nodes.
fn distance_between(fine: &Spline, coarse: &Spline) -> Result<f64> {
    let man = fine.manifold();
    let p = man.ambient_dim();
    let grid = coarse.grid();
    let mut worst = 0.0f64;
    for (k, y) in coarse.grid_values().chunks(p).enumerate() {
        let f = fine.eval_multilinear_embedded(&grid.node(k))?;
        worst = worst.max(man.dist2(&f, y).sqrt());
    }
    Ok(worst)
}

/// RMS deviation of the data (of positive weight) from their mean, in the embedding (p
/// coordinates per datum).
fn spread(data: &DataTerm, p: usize) -> f64 {
    let active: Vec<usize> = data.active().collect();
    let n = active.len().max(1) as f64;
    let mut mean = vec![0.0; p];
    for &i in &active {
        for a in 0..p {
            mean[a] += data.y[i * p + a] / n;
        }
    }
    let sum: f64 = active
        .iter()
        .map(|&i| {
            (0..p)
                .map(|a| (data.y[i * p + a] - mean[a]).powi(2))
                .sum::<f64>()
        })
        .sum();
    (sum / n).sqrt()
}

/// RMS residual of a fit: √(Σ w_i d² / Σ w_i).
fn rms_residual(spline: &Spline) -> f64 {
    let total: f64 = spline
        .problem()
        .samples
        .iter()
        .map(|s| s.w)
        .sum::<f64>()
        .max(f64::MIN_POSITIVE);
    (spline.report().misfit / total).sqrt()
}
