//! A spline problem — domain, manifold, energy, data, weight — and its solution.

use std::sync::Arc;

use crate::domain::Grid;
use crate::energy::{Differences, Energy, Metric, Terms};
use crate::error::{Error, Result};
use crate::manifold::{check_natural_len, Euclidean, Manifold};
use crate::solver::{
    DataTerm, FactorReuse, Init, LinearSolver, Progress, ProgressFn, SolveReport, Solver,
    SolverOptions, Stage, AUTO_HOMOTOPY_STRETCH,
};

/// Grids with more nodes than this start from the solution on a twice coarser grid
/// ([`Init::Auto`], curved N only). From 500 nodes this leaves 2–3 Newton steps on the
/// problem's grid instead of 5 (the paper's 726- and 2.7k-point squares), and is cheaper.
pub const COARSE_TO_FINE_NODES: usize = 500;

/// A coarser grid is used only if it keeps at least this many nodes per datum: on a grid
/// that does not resolve the data the coarse spline aliases them (on S¹: winds differently
/// between nearby hints) and starts the fine iteration in a worse basin. Measured on the
/// 133 × 100 flower with 333 hints (`eells compress --report`): 13 300 → 3 350 nodes
/// (10 per datum) is harmless; going on to 850 (2.6 per datum) took the S¹ fit from 29
/// iterations and RGB error 0.047 to the 100-iteration cap and 0.054.
pub const COARSE_NODES_PER_DATUM: usize = 4;

/// The same threshold for problems with a metric on M (Appendix D): an edge metric resampled
/// on a twice coarser grid blurs the edges it encodes, and from a coarse solution that bled
/// across them the fine iteration can end in another local minimum (Fig. 6's disc: 18° instead
/// of 4° hue error inside with the edge metric), so such problems start coarse only where a
/// free solution would be too expensive.
pub const COARSE_TO_FINE_NODES_WITH_METRIC: usize = 10_000;

/// [`Init::Auto`] skips the coarse-to-fine start on S¹ with log-map differences and the direct
/// solver from this many nodes (with [`FactorReuse::Auto`]), where the free solution's
/// factorisation serves every Newton step (see [`Problem::fit`]). On smaller grids the coarse
/// start is cheap, and skipping it changed which minimum small photos reach (133×100 rocket
/// `s1`: RGB RMSE 0.0291 → 0.0298, and a stall at a wrap of the log-map stencil; `compress
/// --report --keep 0.025 --seed 1`). It was [`crate::solver::REUSE_MIN_UNKNOWNS`] until that
/// was lowered for the embedded stencils.
pub const ONE_FACTORISATION_MIN_NODES: usize = 20_000;

/// Tolerance of the coarser grids of the coarse-to-fine start (see [`Problem::fit`]).
pub const COARSE_TOLERANCE: f64 = 1e-6;

/// With [`Differences::LogMap`]: at most this many Newton iterations on each coarser grid of
/// the coarse-to-fine start (fewer if [`SolverOptions::max_iterations`] is smaller); the
/// coarse solution only starts the fine iteration. A coarse grid that resolves neither the
/// hue's jumps nor the resampled edge metric can converge slowly (the 133 × 100 astronaut's S¹
/// hue with the edge metric: 67 × 50 nodes, the cap of 100 iterations, the last 86 lowering
/// the objective by 0.06 % in all) while the fine grid, started from the 20th iterate, still
/// needs 4 steps (1.1 s instead of 3.0 s, same RGB error). Lowered from 20 to 10 once the
/// start no longer ran the homotopy (docs/colour.md, "Megapixel decompression"): on the 21
/// runs of the compression table the RGB error is the same to 4 digits, the S¹ fits take
/// 10–13 % less time, the 1000² astronaut 41 s instead of 48 s. Not applied with the default
/// embedded differences: there the fine grid's iteration depends more on its start (the
/// torus posture model of `tests/robotics.rs` ends in another minimum from a capped start).
pub const COARSE_MAX_ITERATIONS: usize = 10;

/// Default data weight C of eq. (3). With the energy integrated over a unit domain, C = 1000
/// makes the spline pass within a few thousandths of smooth data while still smoothing
/// noise; use 1e6 and more for practical interpolation. C scales like 1/L³ (intervals) or
/// 1/L² (rectangles) when the domain is stretched by L.
pub const DEFAULT_WEIGHT: f64 = 1000.0;

/// One data pair (x_i, y_i): a point of M and a value on N in natural coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Point of the domain (one coordinate per axis).
    pub x: Vec<f64>,
    /// Value in the manifold's natural coordinates.
    pub y: Vec<f64>,
}

/// A manifold-valued thin-plate spline problem, eq. (3): minimise S(Ψ) + C Σ d²(y_i, Ψ(x_i)).
///
/// ```
/// use eells::{Grid, Problem, manifold::Sphere};
/// let spline = Problem::new(Grid::interval(0.0, 1.0, 101)?, Sphere::new(2))
///     .weight(1e4)
///     .sample([0.2], [1.0, 0.0, 0.0])
///     .sample([0.5], [0.0, 1.0, 0.0])
///     .sample([0.8], [0.0, 0.0, 1.0])
///     .fit()?;
/// let y = spline.eval(&[0.5])?;
/// assert!((y[1] - 1.0).abs() < 0.05);
/// assert!(spline.report().converged);
/// # Ok::<(), eells::Error>(())
/// ```
#[derive(Clone)]
pub struct Problem {
    grid: Grid,
    manifold: Arc<dyn Manifold>,
    energy: Energy,
    metric: Option<Arc<Metric>>,
    differences: Differences,
    weight: f64,
    samples: Vec<Sample>,
    options: SolverOptions,
    progress: Option<ProgressFn>,
}

impl std::fmt::Debug for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("grid", &self.grid)
            .field("manifold", &self.manifold)
            .field("energy", &self.energy)
            .field("weight", &self.weight)
            .field("samples", &self.samples.len())
            .field("options", &self.options)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl Problem {
    /// A problem on `grid` with values in `manifold`, Eells energy, weight [`DEFAULT_WEIGHT`].
    pub fn new(grid: Grid, manifold: impl Manifold + 'static) -> Self {
        Self::with_shared(grid, Arc::new(manifold))
    }

    /// Same as [`Problem::new`] for a manifold already behind an `Arc` (e.g. chosen at run time).
    pub fn with_shared(grid: Grid, manifold: Arc<dyn Manifold>) -> Self {
        Problem {
            grid,
            manifold,
            energy: Energy::Eells,
            metric: None,
            differences: Differences::Embedded,
            weight: DEFAULT_WEIGHT,
            samples: Vec::new(),
            options: SolverOptions::default(),
            progress: None,
        }
    }

    /// Call `callback` after every iteration of the solve (free solution, gradual approach,
    /// Newton), e.g. to drive a progress bar. It runs on the solving thread.
    pub fn on_progress(mut self, callback: impl Fn(&Progress) + Send + Sync + 'static) -> Self {
        self.progress = Some(Arc::new(callback));
        self
    }

    /// Choose the energy (default [`Energy::Eells`]).
    pub fn energy(mut self, energy: Energy) -> Self {
        self.energy = energy;
        self
    }

    /// Use the conformal metric Ω·δ on the domain (Appendix D; default: the Euclidean metric).
    /// It needs one value per grid node, checked by [`Problem::fit`]. See
    /// [`crate::energy::metric`] for the derivation and how a constant Ω rescales C.
    pub fn metric(mut self, metric: Metric) -> Self {
        self.metric = Some(Arc::new(metric));
        self
    }

    /// How stencils combine values on N (default [`Differences::Embedded`], the paper's).
    /// [`Differences::LogMap`] is for flat N (circle, tori; see [`crate::energy`]): there the
    /// energy is quadratic in the lifted values and Newton needs a few steps; [`Problem::fit`]
    /// refuses it on curved N.
    pub fn differences(mut self, differences: Differences) -> Self {
        self.differences = differences;
        self
    }

    /// Set the data weight C (checked by [`Problem::fit`]: finite and positive).
    pub fn weight(mut self, c: f64) -> Self {
        self.weight = c;
        self
    }

    /// Add one data pair.
    pub fn sample(mut self, x: impl AsRef<[f64]>, y: impl AsRef<[f64]>) -> Self {
        self.samples.push(Sample {
            x: x.as_ref().to_vec(),
            y: y.as_ref().to_vec(),
        });
        self
    }

    /// Add many data pairs.
    pub fn samples(mut self, samples: impl IntoIterator<Item = Sample>) -> Self {
        self.samples.extend(samples);
        self
    }

    /// Solver settings.
    pub fn options(mut self, options: SolverOptions) -> Self {
        self.options = options;
        self
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The manifold.
    pub fn manifold(&self) -> &dyn Manifold {
        self.manifold.as_ref()
    }

    /// The energy's terms, with the metric if one is set (checked against the grid).
    fn terms(&self) -> Result<Terms> {
        self.check_terms()?;
        Ok(self.build_terms())
    }

    /// [`Problem::terms`] without the checks of [`Problem::check_terms`].
    fn build_terms(&self) -> Terms {
        Terms::build_with_metric(&self.grid, self.energy, self.metric.as_deref())
            .with_differences(self.differences)
    }

    /// The errors [`Problem::terms`] reports: a metric not given per grid node, log-map
    /// differences on curved N.
    fn check_terms(&self) -> Result<()> {
        if let Some(m) = &self.metric {
            if m.len() != self.grid.len() {
                return Err(Error::invalid(
                    "metric",
                    format!(
                        "needs one value per grid node ({}), got {}",
                        self.grid.len(),
                        m.len()
                    ),
                ));
            }
        }
        if self.differences == Differences::LogMap && !self.manifold.is_flat() {
            let man = self.manifold.as_ref();
            if !crate::manifold::offers_parallel_transport(man) {
                return Err(Error::invalid(
                    "differences",
                    format!(
                        "log-map differences need a flat manifold (circle, torus, products \
                         with R^n); {} is curved",
                        man.name()
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Check everything and build the data term (targets embedded in R^p).
    fn data_term(&self) -> Result<DataTerm> {
        if !(self.weight.is_finite() && self.weight > 0.0) {
            return Err(Error::invalid(
                "weight",
                format!(
                    "must be a positive finite number, got {}",
                    crate::domain::show(self.weight)
                ),
            ));
        }
        if self.samples.is_empty() {
            return Err(Error::invalid("data", "needs at least one data point"));
        }
        let man = self.manifold.as_ref();
        let p = man.ambient_dim();
        let corners = 1usize << self.grid.dim();
        let mut data = DataTerm {
            corners,
            nodes: Vec::with_capacity(self.samples.len() * corners),
            weights: Vec::with_capacity(self.samples.len() * corners),
            y: vec![0.0; self.samples.len() * p],
            c: self.weight,
        };
        for (i, s) in self.samples.iter().enumerate() {
            let st = self.grid.locate(&s.x, &format!("data[{i}].x"))?;
            data.nodes.extend_from_slice(&st.nodes);
            data.weights.extend_from_slice(&st.weights);
            let field = format!("data[{i}].y");
            check_natural_len(man, &s.y).map_err(|e| e.within(&field))?;
            man.from_natural(&s.y, &mut data.y[i * p..(i + 1) * p])
                .map_err(|msg| Error::invalid(field, msg))?;
        }
        Ok(data)
    }

    /// Objective parts (energy, misfit) of arbitrary grid values in the embedding (node-major,
    /// p per node, first axis fastest), e.g. to verify a solution independently.
    pub fn objective(&self, values: &[f64]) -> Result<(f64, f64)> {
        let p = self.manifold.ambient_dim();
        if values.len() != self.grid.len() * p {
            return Err(Error::invalid(
                "values",
                format!(
                    "expected {} numbers, got {}",
                    self.grid.len() * p,
                    values.len()
                ),
            ));
        }
        let data = self.data_term()?;
        let terms = self.terms()?;
        Ok((
            terms.energy(self.manifold.as_ref(), values),
            data.misfit(self.manifold.as_ref(), values),
        ))
    }

    /// Estimated peak memory of [`Problem::fit`] in bytes (see [`crate::solver::estimate_memory`]).
    pub fn estimated_memory(&self) -> u64 {
        let man = self.manifold.as_ref();
        crate::solver::estimate_memory_for(
            self.grid.len() as f64,
            self.grid.dim(),
            man,
            self.options.linear_solver,
        )
    }

    /// Solve: Algorithm 1 (free solution, projection onto N, Riemannian Newton steps).
    pub fn fit(&self) -> Result<Spline> {
        if self.manifold.dim() == 0 {
            return Err(Error::invalid("manifold.dim", "must be at least 1"));
        }
        // refuse a problem too large for the machine before allocating anything
        let (needed, available) = (self.estimated_memory(), crate::solver::available_memory());
        if needed > available {
            return Err(Error::TooLarge {
                field: "domain.points".into(),
                needed_mib: needed >> 20,
                available_mib: available >> 20,
            });
        }
        let data = self.data_term()?;
        let o = &self.options;
        if !(o.tolerance.is_finite() && o.tolerance > 0.0) {
            return Err(Error::invalid("tolerance", "must be a positive number"));
        }
        let man = self.manifold.as_ref();
        let p = man.ambient_dim();
        // The terms and the regulariser's edges, built where first needed: on the coarse-to-
        // fine path by the fine grid's solver on the second thread (below), while the coarse
        // grid is being solved (0.33 + 0.04 s on a 1000² grid).
        self.check_terms()?;
        let (terms, edges) = (std::sync::OnceLock::new(), std::sync::OnceLock::new());
        let terms = || terms.get_or_init(|| self.build_terms());
        let edges = || edges.get_or_init(|| grid_edges(&self.grid));
        let scale = data.y.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        // the Newton iteration's solver on N, where it does not take over the free solution's
        let newton_solver = || {
            Solver::new(
                &self.grid,
                man,
                terms(),
                edges(),
                &data,
                o.ordering,
                o.linear_solver,
            )
        };
        let clock = std::time::Instant::now();

        // Coarse-to-fine start (Init::Auto on large curved problems): solve the same problem on
        // a grid with half the spacing, interpolate onto this grid and project; the Newton
        // iteration here then needs only a couple of steps, and no free solution is needed.
        let threshold = if self.metric.is_some() {
            COARSE_TO_FINE_NODES_WITH_METRIC
        } else {
            COARSE_TO_FINE_NODES
        };
        // Not where the free solution's factorisation serves the Newton iteration too (one
        // tangent dimension, log-map differences on a parallel frame, the direct solver: see
        // `Solver::adopt`): every fine-grid step then costs a solve, not a factorisation, and
        // the coarse start no longer pays. Measured on the photos at full size (`eells
        // decompress --method s1-edges|s1` of `eells compress --keep 0.025 --seed 1`, release):
        // 1.7–6.4 s → 1.0–3.7 s per image, RGB RMSE within −0.8 … +0.6 % per image; the 1000²
        // astronaut 22.3 → 13.1 s, RMSE 0.01080 either way, final objective 69.03 → 59.79.
        // Only from ONE_FACTORISATION_MIN_NODES nodes with FactorReuse::Auto.
        let one_factorisation = man.dim() == 1
            && self.differences == Differences::LogMap
            && crate::manifold::offers_parallel_transport(man)
            && o.reuse_factorisation
                .reuses_from(self.grid.len(), ONE_FACTORISATION_MIN_NODES)
            && !matches!(o.linear_solver, LinearSolver::Multigrid(_));
        // (only on large grids, where the four times coarser one still resolves the solution:
        // on a 30 × 24 torus fit, 8 × 6 started a basin with 1.7 times the objective)
        let coarsen_twice = crate::solver::ambient_applies(o.linear_solver, man, self.grid.len())
            && self.grid.len() >= crate::solver::AMBIENT_MIN_NODES;
        let resolves = |c: &Grid| c.len() >= COARSE_NODES_PER_DATUM * self.samples.len();
        if !man.is_flat()
            && o.init == Init::Auto
            && self.grid.len() > threshold
            && !one_factorisation
        {
            if let Some(coarse_grid) = self
                .grid
                .coarsened()
                .map(|g| {
                    // Where this grid's systems are solved on the ambient path, one conjugate-
                    // gradient solve removes the interpolation error of any frequency at a
                    // cost that does not grow with the grid (`Solver::precondition_with`), so
                    // the start may come from a grid with four times the spacing: the 1000²
                    // square → S² from 250² instead of 500², 31–35 s → 26.7 s (2 steps either
                    // way, 34 CG iterations instead of 31, same objective to 13 digits); from
                    // 125² 25.8 s, not adopted: the further the start, the more the coarse grid
                    // must resolve for the fine iteration to start in the right basin.
                    match g.coarsened() {
                        Some(c) if coarsen_twice && resolves(&c) => c,
                        _ => g,
                    }
                })
                .filter(resolves)
            {
                // a metric given per fine node is carried over by interpolating Ω
                let metric = match &self.metric {
                    Some(m) => {
                        let omega = m.values();
                        let mut coarse_omega = Vec::with_capacity(coarse_grid.len());
                        for k in 0..coarse_grid.len() {
                            let st = self.grid.locate(&coarse_grid.node(k), "metric")?;
                            coarse_omega.push(
                                st.nodes
                                    .iter()
                                    .zip(&st.weights)
                                    .map(|(&j, &w)| w * omega[j])
                                    .sum(),
                            );
                        }
                        Some(Arc::new(Metric::from_values(coarse_omega)?))
                    }
                    None => None,
                };
                // The coarse solution only starts this grid's iteration, and differs from this
                // grid's minimiser by the discretisation error O(h²) anyway: solving it to
                // COARSE_TOLERANCE instead of 1e-10 saves 1–2 steps per level and leaves this
                // grid's step count unchanged (measured: 2 steps on the 500² hue grid either way).
                let coarse = Problem {
                    grid: coarse_grid,
                    metric,
                    options: SolverOptions {
                        tolerance: o.tolerance.max(COARSE_TOLERANCE),
                        max_iterations: if self.differences == Differences::LogMap {
                            o.max_iterations.min(COARSE_MAX_ITERATIONS)
                        } else {
                            o.max_iterations
                        },
                        ..*o
                    },
                    ..self.clone()
                };
                // The fine grid's solver is built on a second thread while this one solves the
                // coarse grid, with everything of its first system that does not depend on the
                // iterate (`Solver::prepare`): on the ambient path the scalar factor (analysis,
                // assembly and factorisation of A₀, single-threaded), on the multigrid path the
                // coarsest level's analysis. Their seconds are reported in `setup` and
                // `factorisation` and overlap `coarse_seconds`. Measured on the 1000² square →
                // S², 4 interleaved pairs: 27.5–30.5 s (median 27.7) against 29.4–30.3 s
                // (median 29.75) one after the other (the two compete for memory bandwidth,
                // so the overlap saves less than the coarse start's 2.6 s). Building the solver
                // there too (its pattern, analysis and the terms it needs), interleaved against
                // doing it before the coarse start: the 14k flower hue fit (`profile_fit hue
                // 133 100 266`, fastest of 11) 81–87 ms against 92–134 ms, and 129–134 against
                // 148–152 ms in a slow phase of the machine; the 1000² hue grid → S¹ with
                // log-map differences and multigrid 12.5–13.1 s against 13.6–14.1 s.
                let (start, fit_seconds, solver) = std::thread::scope(|scope| {
                    let solver = scope.spawn(|| {
                        let mut solver = newton_solver()?;
                        solver.prepare(o)?;
                        Ok::<_, Error>(solver)
                    });
                    let start = coarse.fit();
                    let seconds = clock.elapsed().as_secs_f64();
                    let solver = solver
                        .join()
                        .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
                    (start, seconds, solver)
                });
                let start = start?;
                let mut solver = solver?;
                let interpolation = std::time::Instant::now();
                // π of the multilinear interpolant at every node (Spline::eval_embedded's value)
                let mut values = vec![0.0; self.grid.len() * p];
                start
                    .grid()
                    .interpolate_onto(start.grid_values(), p, &self.grid, &mut values)?;
                project_onto(man, &mut values);
                let coarse_seconds = fit_seconds + interpolation.elapsed().as_secs_f64();
                solver.set_progress(self.progress.clone(), Stage::Newton);
                let mut report = solver.minimise(&mut values, o, scale)?;
                report.timings.coarse_seconds = coarse_seconds;
                let r = start.report();
                report.free_iterations = r.free_iterations;
                report.coarse_iterations = r.coarse_iterations + r.iterations;
                return self.finish(values, report);
            }
        }

        // Step 1: the free solution, N replaced by R^p. Its energy and data term do not couple
        // the p components (the paper's remark at the end of Sec. 3.2): it is p scalar problems
        // with one matrix, far cheaper than one p-block system (p = 9 for SO(3)).
        let scalar = Euclidean::new(1);
        let nodes = self.grid.len();
        let mut values = vec![0.0; nodes * p];
        // On curved N the free solution is only a starting guess: one exact solve of the
        // quadratic problem suffices. For N = R^p it is the answer, refined to the tolerance.
        let free_options = SolverOptions {
            step: crate::solver::StepModel::Newton,
            max_iterations: if man.is_flat() {
                o.max_iterations.max(1)
            } else {
                1
            },
            ..*o
        };
        let components: Vec<DataTerm> = (0..p)
            .map(|c| DataTerm {
                y: data.y.iter().skip(c).step_by(p).copied().collect(),
                ..data.clone()
            })
            .collect();
        let (free_report, free) = {
            let mut free = Solver::new(
                &self.grid,
                &scalar,
                terms(),
                edges(),
                &components[0],
                o.ordering,
                o.linear_solver,
            )?;
            let mut column = vec![0.0; nodes];
            let mut reports = Vec::with_capacity(p);
            for (c, comp) in components.iter().enumerate() {
                free.set_data(comp);
                column.iter_mut().for_each(|v| *v = 0.0);
                let r = free.minimise(&mut column, &free_options, scale)?;
                for (k, v) in column.iter().enumerate() {
                    values[k * p + c] = *v;
                }
                if let Some(callback) = &self.progress {
                    callback(&Progress {
                        stage: Stage::FreeSolution,
                        iteration: c + 1,
                        objective: r.objective,
                        max_change: r.history.last().map_or(0.0, |h| h.max_change),
                    });
                }
                reports.push(r);
            }
            (SolveReport::combine(&reports), free)
        };
        let mut report = if man.is_flat() {
            free_report.clone()
        } else {
            let free_seconds = clock.elapsed().as_secs_f64();
            // on S¹ (one tangent dimension) the free solution's pattern, analysis and
            // factorisation serve the Newton iteration too (see `Solver::adopt`)
            let mut solver = if man.dim() > 1 {
                // with more tangent dimensions the free solution's factorisation may serve as
                // the ambient preconditioner instead (`Solver::precondition_with`)
                let mut s = newton_solver()?;
                s.precondition_with(free);
                s
            } else if o.reuse_factorisation == FactorReuse::Never {
                newton_solver()?
            } else {
                free.adopt(man, &data).map_or_else(newton_solver, Ok)?
            };
            solver.set_progress(self.progress.clone(), Stage::Newton);
            // how much the projection magnifies near the free solution (1/|z| on a sphere)
            let n = man.dim() as f64;
            let mut jac = vec![0.0; p * p];
            let stretch = values
                .chunks(p)
                .map(|x| {
                    man.project_jacobian(x, &mut jac);
                    (jac.iter().map(|v| v * v).sum::<f64>() / n).sqrt()
                })
                .fold(0.0, f64::max);
            // Not with log-map differences: their energy is quadratic in the lifted angles, and
            // the Newton iteration from the projected free solution reached as good a minimum
            // in half the time. Measured on the seven photos at full size (`eells compress
            // --keep 0.025 --seed 1`, then `eells decompress --method s1-edges`, release):
            // 4–53 s → 4–17 s per image (astronaut 512²: 53 s and `stalled` → 17 s,
            // converged), RGB RMSE within −0.3 % … +0.8 % per image (mean 0.01981 → 0.01987);
            // on the 1000² astronaut 104 → 78 s, RMSE 0.01084 → 0.01080, final objective
            // 97.0 → 69.1. The homotopy's p-block systems at every stage cost more than the
            // Newton steps they save.
            let far = stretch > AUTO_HOMOTOPY_STRETCH && self.differences != Differences::LogMap;
            let init = match o.init {
                Init::Auto if far => Init::gradual(),
                other => other,
            };
            if let Init::Homotopy { stages, mu0 } = init {
                crate::solver::homotopy(
                    &self.grid,
                    man,
                    terms(),
                    &data,
                    &mut values,
                    (stages, mu0),
                    self.progress.as_ref(),
                )?;
            }
            project_onto(man, &mut values);
            let mut report = solver.minimise(&mut values, o, scale)?;
            report.timings.coarse_seconds = free_seconds;
            report
        };
        report.free_iterations = free_report.iterations;
        self.finish(values, report)
    }

    fn finish(&self, values: Vec<f64>, report: SolveReport) -> Result<Spline> {
        if report.energy.is_nan() || values.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(
                "the iteration produced non-finite values".into(),
            ));
        }
        Ok(Spline {
            problem: self.clone(),
            values,
            report,
        })
    }
}

/// Replace every node's value (p per node) by its projection onto N.
fn project_onto(man: &dyn Manifold, values: &mut [f64]) {
    let mut q = vec![0.0; man.ambient_dim()];
    for z in values.chunks_mut(man.ambient_dim()) {
        man.project(z, &mut q);
        z.copy_from_slice(&q);
    }
}

/// Node pairs of the grid's edges, for the step regulariser: each node with its successor
/// along every axis (wrapping on periodic axes, which have at least 3 nodes), in the order of
/// the harmonic energy's first-difference terms (`Terms::build(grid, Energy::Harmonic)`),
/// without building them (0.17 s of a megapixel fit).
fn grid_edges(grid: &Grid) -> Vec<(usize, usize)> {
    let axes = grid.axes();
    let strides = grid.strides();
    let mut edges = Vec::with_capacity(grid.len() * axes.len());
    let mut mi = vec![0usize; axes.len()];
    for k in 0..grid.len() {
        for (a, axis) in axes.iter().enumerate() {
            if !axis.periodic && mi[a] + 1 == axis.points {
                continue;
            }
            let next = k - mi[a] * strides[a] + (mi[a] + 1) % axis.points * strides[a];
            edges.push((k, next));
        }
        for (a, i) in mi.iter_mut().enumerate() {
            *i += 1;
            if *i < axes[a].points {
                break;
            }
            *i = 0;
        }
    }
    edges
}

/// A fitted spline: grid values on N, the solver's report, and evaluation anywhere in M.
#[derive(Debug, Clone)]
pub struct Spline {
    problem: Problem,
    values: Vec<f64>,
    report: SolveReport,
}

impl Spline {
    /// Value at a point of M in natural coordinates: π of the multilinear interpolant.
    pub fn eval(&self, x: &[f64]) -> Result<Vec<f64>> {
        let y = self.eval_embedded(x)?;
        let mut out = vec![0.0; self.manifold().natural_dim()];
        self.manifold().to_natural(&y, &mut out);
        Ok(out)
    }

    /// Value at a point of M as a point of N ⊂ R^p.
    pub fn eval_embedded(&self, x: &[f64]) -> Result<Vec<f64>> {
        let st = self.problem.grid.locate(x, "x")?;
        let p = self.manifold().ambient_dim();
        let mut z = vec![0.0; p];
        for (&j, &s) in st.nodes.iter().zip(&st.weights) {
            for a in 0..p {
                z[a] += s * self.values[j * p + a];
            }
        }
        let mut y = vec![0.0; p];
        self.manifold().project(&z, &mut y);
        Ok(y)
    }

    /// Grid values in the embedding, node-major (p per node, first axis fastest).
    pub fn grid_values(&self) -> &[f64] {
        &self.values
    }

    /// Grid values in natural coordinates, one vector per node (first axis fastest).
    pub fn grid_values_natural(&self) -> Vec<Vec<f64>> {
        let (p, d) = (self.manifold().ambient_dim(), self.manifold().natural_dim());
        self.values
            .chunks(p)
            .map(|x| {
                let mut out = vec![0.0; d];
                self.manifold().to_natural(x, &mut out);
                out
            })
            .collect()
    }

    /// The solver's report (iterations, energy, misfit, convergence, history).
    pub fn report(&self) -> &SolveReport {
        &self.report
    }

    /// The problem this spline solves.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.problem.grid
    }

    /// The manifold.
    pub fn manifold(&self) -> &dyn Manifold {
        self.problem.manifold.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The edges enumerated directly are the node pairs of the harmonic energy's terms, in
    /// their order, on every kind of grid (the definition `grid_edges` replaced).
    #[test]
    fn grid_edges_are_the_harmonic_terms_node_pairs() {
        let axis = |points, periodic| crate::domain::Axis {
            lo: 0.0,
            hi: 1.0,
            points,
            periodic,
        };
        let grids = [
            Grid::interval(0.0, 1.0, 7).unwrap(),
            Grid::circle(9).unwrap(),
            Grid::rectangle([0.0, 0.0], [1.0, 2.0], [5, 4]).unwrap(),
            Grid::cuboid([0.0; 3], [1.0; 3], [4, 3, 5]).unwrap(),
            // a torus, and a mixed box: periodic, interval, periodic (3 nodes: the shortest)
            Grid::new(vec![axis(8, true), axis(6, true)]).unwrap(),
            Grid::new(vec![axis(4, true), axis(5, false), axis(3, true)]).unwrap(),
        ];
        for grid in grids {
            let t = Terms::build(&grid, Energy::Harmonic);
            let expected: Vec<(usize, usize)> = (0..t.len())
                .map(|k| {
                    let (idx, _) = t.stencil(k);
                    (idx[0], idx[1])
                })
                .collect();
            assert_eq!(grid_edges(&grid), expected, "{:?}", grid.shape());
        }
    }
}
