//! The fitted curve behind every keyframe path, and [`KeyframePath`]: what a rotation path
//! and a direction path answer alike besides their samples.

use std::sync::Arc;

use super::{analysis, fit_grid, Geometry, Jet, Method, Metrics, Settings};
use eells::{Error, Result, SolveReport, Spline};

/// A curve as a function of the user's time t (embedded values and their rates).
pub(crate) type Eval = Arc<dyn Fn(f64) -> Result<Jet> + Send + Sync>;

/// A fitted curve and what the metrics need.
#[derive(Clone)]
pub(crate) struct Curve {
    pub f: Eval,
    pub closed: bool,
    /// Where the curve is defined (open: the keys' range and the extension).
    pub domain: (f64, f64),
    pub times: Vec<f64>,
    pub keys: Vec<Vec<f64>>,
    pub weights: Vec<f64>,
    /// The fitted spline (grid-based methods).
    pub spline: Option<Spline>,
}

impl Curve {
    /// The curve `method` makes of the embedded `keys` at `times` with `weights`: the grid
    /// spline of eq. (3) for [`Method::Eells`] (on N) and [`Method::Embed`] (in R^p, then
    /// projected), else the closed-form `baseline` (slerp, SQUAD), which ignores the weights.
    pub fn fit<G: Geometry>(
        (times, keys, weights): (Vec<f64>, Vec<Vec<f64>>, Vec<f64>),
        closed: bool,
        method: Method,
        settings: &Settings,
        baseline: impl FnOnce() -> Eval,
    ) -> Result<Curve> {
        let (f, spline) = match method {
            Method::Eells | Method::Embed => {
                let data = (times.as_slice(), keys.as_slice(), weights.as_slice());
                let (f, s) = fit_grid::<G>(data, closed, method == Method::Embed, settings)?;
                (f, Some(s))
            }
            Method::Slerp | Method::Squad => (baseline(), None),
        };
        Ok(Curve {
            f,
            closed,
            domain: settings.domain(&times, closed),
            times,
            keys,
            weights,
            spline,
        })
    }
}

impl std::fmt::Debug for Curve {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Curve")
            .field("closed", &self.closed)
            .field("times", &self.times)
            .finish_non_exhaustive()
    }
}

impl Curve {
    /// Range of t on which the curve is defined (closed: one period).
    pub fn domain(&self) -> (f64, f64) {
        self.domain
    }

    /// The keys' own range (closed: one period).
    pub fn key_range(&self) -> (f64, f64) {
        if self.closed {
            (0.0, 1.0)
        } else {
            (self.times[0], self.times[self.times.len() - 1])
        }
    }

    /// The curve and its rates at any finite t (`t` otherwise).
    pub fn at(&self, t: f64) -> Result<Jet> {
        if !t.is_finite() {
            return Err(Error::invalid(
                crate::input("t"),
                format!("is not a finite number, got {}", eells::spec::show(t)),
            ));
        }
        (self.f)(t)
    }

    pub fn metrics<G: Geometry>(&self) -> Metrics {
        // the metrics evaluate at finite times inside the domain, where no evaluator fails
        let f = |t: f64| self.at(t).map(|j| j.x).expect("a finite time");
        let (lo, _) = self.domain;
        analysis::metrics::<G>(&analysis::Subject {
            f: &f,
            times: &self.times,
            keys: &self.keys,
            weights: &self.weights,
            closed: self.closed,
            extension: if self.closed { 0.0 } else { self.times[0] - lo },
        })
    }

    /// Uniform sample times over [lo, hi] (closed: t_k = lo + k (hi − lo)/n, k < n; open:
    /// n points including both ends; `lo`, `hi` finite).
    pub fn sample_times(&self, lo: f64, hi: f64, n: usize) -> Result<Vec<f64>> {
        for (name, v) in [("lo", lo), ("hi", hi)] {
            if !v.is_finite() {
                return Err(Error::invalid(
                    crate::input(name),
                    format!("is not a finite number, got {}", eells::spec::show(v)),
                ));
            }
        }
        let h = if self.closed {
            (hi - lo) / n as f64
        } else {
            (hi - lo) / (n.max(2) - 1) as f64
        };
        Ok((0..n)
            .map(|k| {
                if !self.closed && k + 1 == n && n > 1 {
                    hi
                } else {
                    lo + k as f64 * h
                }
            })
            .collect())
    }
}

/// What every keyframe path ([`super::RotationPath`], [`super::SpherePath`]) answers besides
/// its samples: where it is defined, how it was made, and the fit's reports.
pub trait KeyframePath: sealed::Fitted {
    /// Range of t the path is defined on: the keys' range plus [`super::Settings::extend`]
    /// times its length on either side (open), [0, 1) (closed).
    fn domain(&self) -> (f64, f64) {
        self.curve().domain()
    }

    /// The keys' time range (closed: [0, 1)).
    fn key_range(&self) -> (f64, f64) {
        self.curve().key_range()
    }

    /// The method that made this path.
    fn method(&self) -> Method {
        self.made_by()
    }

    /// The solver's report (grid-based methods only).
    fn solve_report(&self) -> Option<&SolveReport> {
        self.curve().spline.as_ref().map(|s| s.report())
    }

    /// The fitted spline (grid-based methods only): its smoothing, grid and solver reports.
    fn spline(&self) -> Option<&Spline> {
        self.curve().spline.as_ref()
    }

    /// The spline's [`Spline::warnings`] (none for the baselines).
    fn warnings(&self) -> Vec<String> {
        self.spline().map_or(Vec::new(), |s| s.warnings())
    }

    /// The comparison metrics (see [`Metrics`]), measured the same way for every method.
    fn metrics(&self) -> Metrics {
        self.measure()
    }
}

pub(crate) mod sealed {
    use super::{Curve, Method, Metrics};

    /// The paths of this crate and the curve they wrap. Sealed: the trait is unnameable outside
    /// the crate, so `Curve` never leaves it although the lint sees a public method.
    #[allow(private_interfaces)]
    pub trait Fitted {
        fn curve(&self) -> &Curve;
        fn made_by(&self) -> Method;
        fn measure(&self) -> Metrics;
    }
}
