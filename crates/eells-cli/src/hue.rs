//! Hue splines on pixel grids (Sec. 4.4): HSV conversion and the four ways to fill in H.
//!
//! An image of w × h pixels is the grid [0, w−1] × [0, h−1] with one node per pixel centre
//! (spacing one pixel; node index x + w·y, the image's row-major order). A hue H ∈ [0, 1) is
//! the angle 2πH on S¹.

use std::sync::Arc;

use eells::manifold::{Circle, Euclidean};
use eells::{Grid, Manifold, Metric, Problem, Sample};

use crate::commands::CliError;

/// How H is rebuilt from its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// S¹-valued spline with the edge metric (the paper's method).
    #[value(name = "s1-edges")]
    S1Edges,
    /// S¹-valued spline, uniform metric.
    #[value(name = "s1")]
    S1,
    /// H as a real number in [0, 1), Euclidean spline (edge metric), wrapped back into [0, 1).
    #[value(name = "real")]
    Real,
    /// Euclidean spline of (cos 2πH, sin 2πH) (edge metric), normalised: the naive peer.
    #[value(name = "cossin")]
    CosSin,
}

impl Method {
    /// All methods, in report order.
    pub const ALL: [Method; 4] = [Method::Real, Method::CosSin, Method::S1, Method::S1Edges];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Method::S1Edges => "s1-edges",
            Method::S1 => "s1",
            Method::Real => "real",
            Method::CosSin => "cossin",
        }
    }

    /// Whether the method uses the edge metric.
    pub fn uses_edges(self) -> bool {
        !matches!(self, Method::S1)
    }
}

/// Default data weight C for hue splines on a pixel grid.
pub const DEFAULT_WEIGHT: f64 = 100.0;
/// Default edge gain G of Ω = 1 + G·(g_σ ∗ |∇I|²).
pub const DEFAULT_EDGE_GAIN: f64 = eells::Metric::DEFAULT_EDGE_GAIN;
/// Default Gaussian σ (pixels) of the edge metric for `colorize` (drawn edges: sharp).
pub const DEFAULT_EDGE_BLUR: f64 = eells::Metric::DEFAULT_EDGE_BLUR;
/// Default σ for `compress`/`decompress`: photo edges from S and V are noisier, and with
/// σ = 1 the solver needs up to 100 iterations on them (with σ = 2 about 10) for an RGB
/// error within 0.004 of it on the 133×100 flower.
pub const COMPRESS_EDGE_BLUR: f64 = 2.0;

/// Solver tolerance for hue fills: the largest change of a grid value in one step, here
/// ≈ 1e-7 turn — far below the 16-bit resolution of stored hues.
pub const HUE_TOLERANCE: f64 = 1e-6;

/// How the S¹ spline's stencils combine hues (`--differences`), see
/// [`eells::Differences`]: `log-map` sums wrapped angle differences, Σ_j c_j wrap(θ_j − θ_k),
/// a quadratic in the lifted angle; `embedded` is the paper's P(Ψ_k) Σ_j c_j Ψ_j, whose
/// tangent part Σ_j c_j sin(θ_j − θ_k) makes near-antipodal jumps almost free.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum HueDifferences {
    /// Wrapped angle differences (few Newton steps; the default of `compress`/`decompress`).
    #[default]
    #[value(name = "log-map")]
    LogMap,
    /// Embedded second differences projected onto the tangent (the paper's; the default of
    /// `colorize`).
    #[value(name = "embedded")]
    Embedded,
}

impl HueDifferences {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            HueDifferences::LogMap => "log-map",
            HueDifferences::Embedded => "embedded",
        }
    }

    /// The library's setting.
    pub fn library(self) -> eells::Differences {
        match self {
            HueDifferences::LogMap => eells::Differences::LogMap,
            HueDifferences::Embedded => eells::Differences::Embedded,
        }
    }
}

/// The solver's stops and the spinner of a hue fill.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HueSolve {
    /// Newton iterations allowed (default 100).
    pub max_iterations: usize,
    /// Largest change of a grid value per iteration at which to stop (default
    /// [`HUE_TOLERANCE`]).
    pub tolerance: f64,
    /// No progress spinner.
    pub quiet: bool,
    /// Stencils of the S¹ methods (ignored by `real` and `cossin`, which are Euclidean).
    pub differences: HueDifferences,
    /// Print the Newton iteration trace of the finest grid to stderr.
    pub trace: bool,
}

impl Default for HueSolve {
    fn default() -> Self {
        HueSolve {
            max_iterations: eells::SolverOptions::default().max_iterations,
            tolerance: HUE_TOLERANCE,
            quiet: false,
            differences: HueDifferences::default(),
            trace: false,
        }
    }
}

impl HueSolve {
    /// The defaults with the command line's `--max-iterations`, `--tolerance`, `--quiet`.
    pub fn from_args(stops: &crate::commands::stop_args::StopArgs, quiet: bool) -> Self {
        let d = HueSolve::default();
        HueSolve {
            max_iterations: stops.max_iterations.unwrap_or(d.max_iterations),
            tolerance: stops.tolerance.unwrap_or(d.tolerance),
            quiet,
            ..d
        }
    }
}

/// One hue sample at pixel (x, y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HueSample {
    /// Column (pixel units, 0 ..= width − 1).
    pub x: f64,
    /// Row (pixel units, 0 ..= height − 1).
    pub y: f64,
    /// Hue in [0, 1).
    pub hue: f64,
}

/// A hue H ∈ [0, 1) in the natural coordinates of the method's manifold.
type ToNatural = Box<dyn Fn(f64) -> Vec<f64>>;

/// A filled-in hue and what the fit reports about itself.
#[derive(Debug, Clone)]
pub struct HueFill {
    /// The hue of every pixel, row-major, in [0, 1).
    pub hue: Vec<f64>,
    /// The solver's report (iterations, which stop applied).
    pub report: eells::SolveReport,
    /// The smoothing of the fit (λ, C, residual).
    pub smoothing: eells::SmoothingReport,
    /// [`eells::Spline::warnings`].
    pub warnings: Vec<String>,
}

/// Fill in the hue of every pixel of a `width` × `height` image from `samples`, the data term
/// weighted by `weighting` (the commands' default: [`DEFAULT_WEIGHT`]).
/// `metric` is used by the methods that take the edge metric (ignored by `s1`).
pub fn fill_hue(
    width: usize,
    height: usize,
    samples: &[HueSample],
    method: Method,
    metric: Option<&Metric>,
    weighting: eells_apps::Weighting,
    solve: &HueSolve,
) -> Result<HueFill, CliError> {
    if samples.is_empty() {
        return Err(CliError::new("hints", "no hue samples"));
    }
    let grid = Grid::rectangle(
        [0.0, 0.0],
        [(width - 1) as f64, (height - 1) as f64],
        [width, height],
    )?;
    let tau = std::f64::consts::TAU;
    let (manifold, natural): (Arc<dyn Manifold>, ToNatural) = match method {
        Method::S1 | Method::S1Edges => (Arc::new(Circle::new()), Box::new(move |h| vec![tau * h])),
        Method::Real => (Arc::new(Euclidean::new(1)), Box::new(|h| vec![h])),
        Method::CosSin => (
            Arc::new(Euclidean::new(2)),
            Box::new(move |h| vec![(tau * h).cos(), (tau * h).sin()]),
        ),
    };
    let options = eells::SolverOptions {
        tolerance: solve.tolerance,
        max_iterations: solve.max_iterations,
        ..Default::default()
    };
    let mut problem = weighting
        .apply(Problem::with_shared(grid, manifold))
        .differences(solve.differences.library())
        .options(options)
        .samples(samples.iter().map(|s| Sample {
            x: vec![s.x, s.y],
            y: natural(s.hue),
            w: 1.0,
        }));
    if method.uses_edges() {
        if let Some(m) = metric {
            problem = problem.metric(m.clone());
        }
    }
    // progress on a terminal for fits longer than a second (megapixel images take minutes)
    let spinner = crate::progress::Spinner::new(solve.quiet);
    if solve.trace {
        // every iteration of every stage and grid (the coarse-to-fine levels too)
        // (the gradual stages of the homotopy report no objective: NaN, printed as "–")
        problem = problem.on_progress(|p: &eells::Progress| {
            let objective = if p.objective.is_nan() {
                "–".to_string()
            } else {
                format!("{:.9e}", p.objective)
            };
            eprintln!(
                "  {:?} iteration {}: objective {objective}, largest change {:.3e}",
                p.stage, p.iteration, p.max_change
            )
        });
    } else if let Some(callback) = spinner.callback() {
        problem = problem.on_progress(callback);
    }
    let fitted = problem.fit();
    spinner.finish();
    let spline = fitted?;
    let values = spline.grid_values();
    let hue = wrap_turn;
    let report = spline.report().clone();
    if solve.trace {
        print_trace(method, &report);
    }
    let hue = match method {
        Method::Real => values.iter().map(|&v| hue(v)).collect(),
        // S¹ values are (cos, sin) in the embedding; cos/sin values are normalised by atan2
        Method::S1 | Method::S1Edges | Method::CosSin => values
            .chunks(2)
            .map(|z| hue(z[1].atan2(z[0]) / tau))
            .collect(),
    };
    Ok(HueFill {
        hue,
        report,
        smoothing: spline.smoothing(),
        warnings: spline.warnings(),
    })
}

/// The iteration trace of a fill on stderr: one line per Newton step of the finest grid.
fn print_trace(method: Method, report: &eells::SolveReport) {
    eprintln!(
        "{}: {} coarse iterations; finest grid: step objective |grad|_max length ratio \
         max_change model",
        method.name(),
        report.coarse_iterations
    );
    for (k, h) in report.history.iter().enumerate() {
        eprintln!(
            "{} {:3} {:.9e} {:.3e} {:.4} {:8.3} {:.3e} {}",
            method.name(),
            k + 1,
            h.objective,
            h.gradient_norm,
            h.step_length,
            h.ratio,
            h.max_change,
            if h.newton { "newton" } else { "gauss-newton" }
        );
    }
    eprintln!(
        "{}: stop {}, final |grad|_max {:.3e}",
        method.name(),
        report.stop.as_str(),
        report.gradient_norm
    );
    let t = &report.timings;
    eprintln!(
        "{}: seconds: before the finest Newton iteration {:.2}, setup {:.2}, assembly {:.2}, \
         factorisation {:.2} ({}), solve {:.2}, line search {:.2}; {} unknowns, factor {} values",
        method.name(),
        t.coarse_seconds,
        t.setup,
        t.assembly,
        t.factorisation,
        t.factorisations,
        t.solve,
        t.line_search,
        t.unknowns,
        t.factor_nnz
    );
}

/// RGB in [0, 1] → (H ∈ [0, 1), S, V); grey pixels get H = 0.
pub fn rgb_to_hsv(r: f64, g: f64, b: f64) -> (f64, f64, f64) {
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let v = max;
    let s = if max > 0.0 { d / max } else { 0.0 };
    if d <= 0.0 {
        return (0.0, s, v);
    }
    let h = if max == r {
        ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        (b - r) / d + 2.0
    } else {
        (r - g) / d + 4.0
    };
    ((h / 6.0).rem_euclid(1.0), s, v)
}

/// (H, S, V) → RGB in [0, 1]; H is taken modulo 1.
pub fn hsv_to_rgb(h: f64, s: f64, v: f64) -> (f64, f64, f64) {
    let h6 = h.rem_euclid(1.0) * 6.0;
    let c = v * s;
    let x = c * (1.0 - ((h6 % 2.0) - 1.0).abs());
    let (r, g, b) = match h6 as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    (r + m, g + m, b + m)
}

/// `x` modulo 1, in [0, 1). (`rem_euclid` alone returns 1.0 for tiny negative `x`, since
/// x + 1 rounds to 1.)
pub fn wrap_turn(x: f64) -> f64 {
    let r = x.rem_euclid(1.0);
    if r >= 1.0 {
        0.0
    } else {
        r
    }
}

/// Smallest distance between two hues on the circle, in turns (0 ..= 0.5).
pub fn hue_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hsv_round_trip() {
        for &(r, g, b) in &[
            (1.0, 0.0, 0.0),
            (0.2, 0.7, 0.3),
            (0.9, 0.1, 0.8),
            (0.5, 0.5, 0.5),
            (0.0, 0.0, 0.0),
            (0.3, 0.2, 0.9),
            (1.0, 0.0, 0.01),
        ] {
            let (h, s, v) = rgb_to_hsv(r, g, b);
            assert!((0.0..1.0).contains(&h));
            let (r2, g2, b2) = hsv_to_rgb(h, s, v);
            assert!((r - r2).abs() + (g - g2).abs() + (b - b2).abs() < 1e-12);
        }
        assert!(hue_distance(0.95, 0.05) - 0.1 < 1e-12);
        assert_eq!(
            (-1e-20f64).rem_euclid(1.0),
            1.0,
            "the case wrap_turn exists for"
        );
        assert_eq!(wrap_turn(-1e-20), 0.0);
        assert_eq!(wrap_turn(-0.25), 0.75);
    }
}
