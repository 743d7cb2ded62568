//! Generalised cross-validation: the hat matrix's trace and the search over λ (the formulas
//! are in the [smoothing docs](super::smoothing)).

use super::free::SCALAR;
use super::plan::{retraction, FitPlan};
use super::smoothing::{Scale, Smoothing, SmoothingReport};
use super::Fit;
use crate::error::Result;
use crate::rng::Rng;
use crate::solver::{DataTerm, SolveReport, SolverOptions, StepModel};

/// Up to this many data (of positive weight) the trace is computed exactly, one solve each.
const EXACT_TRACE_DATA: usize = 100;
/// Rademacher probes of the Hutchinson estimate beyond [`EXACT_TRACE_DATA`]: the trace matters
/// in V(λ) through n − tr A, whose relative error with m probes is about
/// √(2 tr A²/m)/(n − tr A), below 1 % for n above the exact limit.
const HUTCHINSON_PROBES: usize = 10;
/// Seed of the probes (fixed: the same λ on every run).
const PROBE_SEED: u64 = 0x6763_762d_7072_6f62;
/// Points of the coarse scan over log C, from the smoothest end to the stiffest.
const SCAN_POINTS: usize = 7;
/// Golden-section steps around the scan's best point.
const REFINE_STEPS: usize = 5;
/// The smoothest λ searched: the fit is then within a fraction of the energy's null space.
const LAMBDA_SMOOTHEST: f64 = 1e2;
/// The stiffest C searched, in units of h^(d−2k)/w̄: beyond it the data between nodes are
/// interpolated and V(λ) is 0/0.
const STIFFEST_NODE_WEIGHT: f64 = 10.0;

/// The probe vectors of the trace, over the data (zero at data of weight 0).
pub(super) struct Probes {
    vectors: Vec<Vec<f64>>,
    /// Unit vectors (the exact trace), not Rademacher probes.
    exact: bool,
}

/// tr A of one component, and whether it was estimated.
#[derive(Debug, Clone, Copy)]
pub(super) struct Trace {
    pub value: f64,
    pub estimated: bool,
}

impl Probes {
    /// The exact probes for few data, fixed Rademacher probes otherwise.
    pub fn for_data(data: &DataTerm) -> Probes {
        let active: Vec<usize> = data.active().collect();
        let n = data.len();
        if active.len() <= EXACT_TRACE_DATA {
            let vectors = active
                .iter()
                .map(|&i| {
                    let mut e = vec![0.0; n];
                    e[i] = 1.0;
                    e
                })
                .collect();
            return Probes {
                vectors,
                exact: true,
            };
        }
        let mut rng = Rng::new(PROBE_SEED);
        let vectors = (0..HUTCHINSON_PROBES)
            .map(|_| {
                (0..n)
                    .map(|i| match (data.w[i] > 0.0, rng.next_u64() >> 63) {
                        (false, _) => 0.0,
                        (true, 0) => -1.0,
                        (true, _) => 1.0,
                    })
                    .collect()
            })
            .collect();
        Probes {
            vectors,
            exact: false,
        }
    }
}

impl Fit<'_> {
    /// tr A at the current C: A z is the fitted values at the data of the scalar problem
    /// S(f) + C Σ w_i (f(x_i) − z_i)². The first probe is one Newton step from f = 0 (which
    /// factors the matrix H); on the direct path the others are solves with that factor of
    /// H f = 2C Sᵀ W z (the step's right-hand side), once the first probe confirms that
    /// this reproduces the step.
    pub(super) fn hat_trace(&self, probes: &Probes) -> Result<Trace> {
        let problem = self.problem;
        let terms: Vec<DataTerm> = probes
            .vectors
            .iter()
            .map(|z| self.data.with_targets(z.clone()))
            .collect();
        let free_retraction =
            retraction(&problem.grid, &SCALAR, problem.energy, problem.differences);
        let mut solver = self.solver(&SCALAR, &terms[0], free_retraction)?;
        let o = self.options();
        let mut options = SolverOptions { ..*o };
        // one exact step on the direct path; a few inexact ones on a Krylov path
        options.max_iterations = if solver.is_krylov() { 4 } else { 1 };
        options.advanced.step = StepModel::Newton;
        let nodes = problem.grid.len();
        let mut held = false;
        let mut sum = 0.0;
        for (k, (term, z)) in terms.iter().zip(&probes.vectors).enumerate() {
            let mut f = vec![0.0; nodes];
            if held {
                f = self.step_rhs(z);
                solver.solve_held(&mut f);
            } else {
                solver.set_data(term);
                solver.minimise(&mut f, &options, 1.0)?;
                if k == 0 && !solver.is_krylov() {
                    let mut g = self.step_rhs(z);
                    let scale = f.iter().fold(f64::MIN_POSITIVE, |a, v| a.max(v.abs()));
                    held = solver.solve_held(&mut g)
                        && g.iter().zip(&f).all(|(a, b)| (a - b).abs() <= 1e-6 * scale);
                }
            }
            sum += self.fitted_dot(&f, z);
        }
        let value = if probes.exact {
            sum
        } else {
            sum / probes.vectors.len() as f64
        };
        Ok(Trace {
            value,
            estimated: !probes.exact,
        })
    }

    /// 2C Sᵀ W z: minus the scalar objective's gradient at f = 0 for targets z.
    fn step_rhs(&self, z: &[f64]) -> Vec<f64> {
        let mut rhs = vec![0.0; self.problem.grid.len()];
        for (i, &zi) in z.iter().enumerate() {
            if zi == 0.0 {
                continue;
            }
            let c = 2.0 * self.data.weight_of(i) * zi;
            for (&j, &s) in self.data.corners_of(i).iter().zip(self.data.weights_of(i)) {
                rhs[j] += c * s;
            }
        }
        rhs
    }

    /// Σ_i z_i (S f)_i: the probe against the fitted values at the data.
    fn fitted_dot(&self, f: &[f64], z: &[f64]) -> f64 {
        let mut fitted = [0.0];
        z.iter()
            .enumerate()
            .filter(|(_, &zi)| zi != 0.0)
            .map(|(i, &zi)| {
                self.data.interpolate(i, f, 1, &mut fitted);
                zi * fitted[0]
            })
            .sum()
    }

    /// The fit at λ chosen by GCV: a scan over log C from the smoothest λ to the stiffest the
    /// grid resolves, each started as the plan says, then golden-section steps around the best,
    /// each started from the best so far.
    pub(super) fn gcv(
        &mut self,
        plan: &FitPlan,
        warm: Option<Vec<f64>>,
        scale: &Scale,
    ) -> Result<(Vec<f64>, SolveReport, SmoothingReport)> {
        let probes = Probes::for_data(&self.data);
        let lo = scale.weight_of(LAMBDA_SMOOTHEST).ln();
        let hi = (STIFFEST_NODE_WEIGHT * self.node_stiffness())
            .ln()
            .max(lo + 1.0);
        let mut search = Search {
            best: None,
            fits: 0,
            warm,
            scores: Vec::new(),
            scanning: false,
        };
        let step = (hi - lo) / (SCAN_POINTS - 1) as f64;
        let mut scores = Vec::with_capacity(SCAN_POINTS);
        for k in 0..SCAN_POINTS {
            let u = lo + step * k as f64;
            search.scanning = true;
            scores.push((u, self.gcv_at(u, plan, &probes, &mut search)?));
            search.scanning = false;
        }
        let ib = (0..SCAN_POINTS)
            .min_by(|&a, &b| scores[a].1.total_cmp(&scores[b].1))
            .unwrap_or(0);
        // golden section on [a, b] around the best scan point
        let (mut a, mut b) = (
            scores[ib.saturating_sub(1)].0,
            scores[(ib + 1).min(SCAN_POINTS - 1)].0,
        );
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fd) = (
            self.gcv_at(c, plan, &probes, &mut search)?,
            self.gcv_at(d, plan, &probes, &mut search)?,
        );
        for _ in 2..REFINE_STEPS {
            if fc < fd {
                (b, d, fd) = (d, c, fc);
                c = b - g * (b - a);
                fc = self.gcv_at(c, plan, &probes, &mut search)?;
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + g * (b - a);
                fd = self.gcv_at(d, plan, &probes, &mut search)?;
            }
        }
        // a parabola through the best point and its neighbours in u, evaluated at its vertex
        if let Some(u) = search.parabola_vertex() {
            self.gcv_at(u, plan, &probes, &mut search)?;
        }
        let fits = search.fits;
        let best = search.best.expect("the scan evaluated at least one λ");
        // the refinement stays inside the scan's range: a best point at an end is a scan point
        let at_limit = (ib == 0 && best.u <= scores[0].0 + 0.5 * step)
            || (ib + 1 == SCAN_POINTS && best.u >= scores[SCAN_POINTS - 1].0 - 0.5 * step);
        self.data.c = best.u.exp();
        let max_residual = self.max_residual(&best.values);
        Ok((
            best.values,
            best.report,
            SmoothingReport {
                requested: Some(Smoothing::Auto),
                lambda: 0.0,
                weight: best.u.exp(),
                edf: best.edf,
                gcv: Some(best.score),
                fits,
                max_residual,
                trace_estimated: !probes.exact,
                at_search_limit: at_limit,
            },
        ))
    }

    /// V at C = e^u (one fit and one trace), keeping the best fit in `search`.
    fn gcv_at(
        &mut self,
        u: f64,
        plan: &FitPlan,
        probes: &Probes,
        search: &mut Search,
    ) -> Result<f64> {
        self.data.c = u.exp();
        // the scan's points lie decades apart: each starts as the plan says (a stiff fit from
        // a much smoother one can take Newton many steps); the refinement starts from the best
        let warm = match &search.best {
            Some(b) if !search.scanning => Some(b.values.clone()),
            _ => search.warm.take(),
        };
        let (values, report) = self.solve(plan, warm)?;
        search.fits += 1;
        let trace = self.hat_trace(probes)?;
        let m = self.manifold().dim() as f64;
        let n = m * self.data.active().count() as f64;
        let rss = report.misfit / self.data.mean_active_weight();
        let edf = m * trace.value;
        let score = if n - edf > 1e-6 * n {
            n * rss / (n - edf).powi(2)
        } else {
            f64::INFINITY
        };
        search.scores.push((u, score));
        if search.best.as_ref().is_none_or(|b| score < b.score) {
            search.best = Some(Evaluated {
                u,
                score,
                edf,
                values,
                report,
            });
        }
        Ok(score)
    }
}

/// The state of the search over λ.
struct Search {
    best: Option<Evaluated>,
    fits: usize,
    /// The caller's start, for the first fit.
    warm: Option<Vec<f64>>,
    /// Every (log C, V) evaluated.
    scores: Vec<(f64, f64)>,
    /// Whether the fit is one of the scan's.
    scanning: bool,
}

impl Search {
    /// The vertex of the parabola through the best score and its nearest evaluated neighbours
    /// on either side in log C, if it is a minimum strictly between them.
    fn parabola_vertex(&self) -> Option<f64> {
        let mut s: Vec<(f64, f64)> = self
            .scores
            .iter()
            .copied()
            .filter(|p| p.1.is_finite())
            .collect();
        s.sort_by(|a, b| a.0.total_cmp(&b.0));
        let i = (0..s.len()).min_by(|&a, &b| s[a].1.total_cmp(&s[b].1))?;
        if i == 0 || i + 1 == s.len() {
            return None;
        }
        let ((a, fa), (b, fb), (c, fc)) = (s[i - 1], s[i], s[i + 1]);
        let num = (b - a).powi(2) * (fb - fc) - (b - c).powi(2) * (fb - fa);
        let den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
        if den.abs() <= f64::MIN_POSITIVE {
            return None;
        }
        let u = b - 0.5 * num / den;
        let tooclose = (u - b).abs() < 1e-3 * (c - a);
        (u > a && u < c && !tooclose).then_some(u)
    }
}

/// One evaluated λ.
struct Evaluated {
    /// log C.
    u: f64,
    score: f64,
    edf: f64,
    values: Vec<f64>,
    report: SolveReport,
}
