//! Exact interpolation: a stiff data term and targets moved by the remaining residual until
//! every datum is met (the iteration is in the [smoothing docs](super::smoothing)).

use super::plan::FitPlan;
use super::smoothing::{Smoothing, SmoothingReport, INTERPOLATION_TOLERANCE};
use super::Fit;
use crate::error::{Error, Field, Result, SamplePart};
use crate::solver::SolveReport;

/// C = κ·h^(d−2k)/w̄: a datum is held κ times more stiffly than a one-node bump of the energy
/// costs, so each refit leaves about 1/κ of the residual (measured: 2–4 refits to 1e-8).
const STIFFNESS: f64 = 1e3;
/// Refits with moved targets before giving up (the report then says how close it got).
const MAX_REFITS: usize = 12;

impl Fit<'_> {
    /// The interpolating fit: the stiff fit, then refits with moved targets
    /// y'_i ← π(y'_i + y_i − Ψ(x_i)), each from the last, until the largest relative residual
    /// is below [`INTERPOLATION_TOLERANCE`] or stops shrinking.
    pub(super) fn interpolate(
        &mut self,
        plan: &FitPlan,
        warm: Option<Vec<f64>>,
    ) -> Result<(Vec<f64>, SolveReport, SmoothingReport)> {
        self.check_coincident()?;
        self.data.c = STIFFNESS * self.node_stiffness();
        let targets = self.data.y.clone();
        let (mut values, mut report) = self.solve(plan, warm)?;
        let mut fits = 1;
        let mut residual = self.max_residual_to(&values, &targets);
        while residual > INTERPOLATION_TOLERANCE && fits <= MAX_REFITS {
            self.move_targets(&values, &targets);
            let (v, r) = self.solve(plan, Some(values.clone()))?;
            fits += 1;
            let next = self.max_residual_to(&v, &targets);
            // a residual that stopped shrinking (or NaN) ends the refits
            let improved = next < residual;
            if !improved {
                break;
            }
            (values, report, residual) = (v, r, next);
        }
        self.data.y = targets;
        // the report's misfit is the one to the data, not to the moved targets
        report.energy = self.terms().energy(self.manifold(), &values);
        report.misfit = self.data.misfit(self.manifold(), &values);
        report.objective = report.energy + self.data.c * report.misfit;
        let active = self.data.active().count();
        Ok((
            values,
            report,
            SmoothingReport {
                requested: Some(Smoothing::Interpolate),
                lambda: 0.0,
                weight: self.data.c,
                edf: (self.manifold().dim() * active) as f64,
                gcv: None,
                fits,
                max_residual: residual,
                trace_estimated: false,
                at_search_limit: false,
            },
        ))
    }

    /// y'_i ← π(y'_i + y_i − Ψ(x_i)) for every datum of positive weight.
    fn move_targets(&mut self, values: &[f64], targets: &[f64]) {
        let man = self.manifold();
        let p = man.ambient_dim();
        let (mut z, mut q, mut moved) = (vec![0.0; p], vec![0.0; p], vec![0.0; p]);
        for i in 0..self.data.len() {
            if self.data.w[i] == 0.0 {
                continue;
            }
            self.data.interpolate(i, values, p, &mut z);
            man.project(&z, &mut q);
            let current = &self.data.y[i * p..(i + 1) * p];
            for a in 0..p {
                z[a] = current[a] + targets[i * p + a] - q[a];
            }
            man.project(&z, &mut moved);
            self.data.y[i * p..(i + 1) * p].copy_from_slice(&moved);
        }
    }

    /// Data at one point of M must agree: otherwise no spline passes through both.
    fn check_coincident(&self) -> Result<()> {
        let samples = &self.problem.samples;
        let mut order: Vec<usize> = self.data.active().collect();
        order.sort_by(|&a, &b| {
            samples[a]
                .x
                .iter()
                .zip(&samples[b].x)
                .map(|(u, v)| u.total_cmp(v))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let man = self.manifold();
        let p = man.ambient_dim();
        for pair in order.windows(2) {
            let (i, j) = (pair[0].min(pair[1]), pair[0].max(pair[1]));
            if samples[i].x != samples[j].x {
                continue;
            }
            let (yi, yj) = (
                &self.data.y[i * p..(i + 1) * p],
                &self.data.y[j * p..(j + 1) * p],
            );
            let d = man.dist2(yi, yj).sqrt();
            let size = yi.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            if d > INTERPOLATION_TOLERANCE * size {
                return Err(Error::invalid(
                    Field::Sample {
                        index: j,
                        part: SamplePart::Y,
                    },
                    format!(
                        "samples {i} and {j} are at the same point {:?} but {} apart: no \
                         interpolating spline passes through both (smooth instead, or drop one)",
                        samples[i].x,
                        crate::domain::show(d)
                    ),
                ));
            }
        }
        Ok(())
    }
}
