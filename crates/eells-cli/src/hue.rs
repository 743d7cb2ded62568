//! Hue splines on pixel grids (Sec. 4.4): HSV conversion and the six ways to fill in H.
//!
//! An image of w × h pixels is the grid [0, w−1] × [0, h−1] with one node per pixel centre
//! (spacing one pixel; node index x + w·y, the image's row-major order). A hue H ∈ [0, 1) is
//! the angle 2πH on S¹.
//!
//! A sample's **chroma** is S·V ∈ [0, 1] (the HSV cone's distance from the grey axis). Where
//! it is small the hue is noise (8-bit RGB near grey rounds it to any angle), so the chroma
//! methods let it say little: `s1-chroma` weights each S¹ sample's data term by its chroma
//! (`Sample::w`), `chroma-vector` fits the point S·V·(cos 2πH, sin 2πH) of the colour disc,
//! which is near 0 there and pulls on the angle only through its length.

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
    /// S¹-valued spline with the edge metric, each sample weighted by its chroma S·V.
    #[value(name = "s1-chroma")]
    S1Chroma,
    /// Euclidean spline of the chroma vector S·V·(cos 2πH, sin 2πH) (edge metric); H is its
    /// angle.
    #[value(name = "chroma-vector")]
    ChromaVector,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Method {
    /// All methods, in report order.
    pub const ALL: [Method; 6] = [
        Method::Real,
        Method::CosSin,
        Method::S1,
        Method::S1Edges,
        Method::S1Chroma,
        Method::ChromaVector,
    ];

    /// The default of `eells decompress` (the best of the compression table, docs/colour.md).
    pub const DECOMPRESS_DEFAULT: Method = Method::ChromaVector;

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Method::S1Edges => "s1-edges",
            Method::S1 => "s1",
            Method::Real => "real",
            Method::CosSin => "cossin",
            Method::S1Chroma => "s1-chroma",
            Method::ChromaVector => "chroma-vector",
        }
    }

    /// Whether each sample's data term is weighted by its chroma S·V.
    pub fn chroma_weighted(self) -> bool {
        matches!(self, Method::S1Chroma)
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
    /// Wrapped angle differences (few Newton steps; the default of every colour command).
    #[default]
    #[value(name = "log-map")]
    LogMap,
    /// Embedded second differences projected onto the tangent (the paper's; on photos their
    /// near-free jumps make Newton creep, see docs/colour.md).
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
    /// Weight every hue sample's data term by its chroma S·V, whatever the method (`colorize`;
    /// [`Method::S1Chroma`] always does).
    pub chroma_weights: bool,
}

impl Default for HueSolve {
    fn default() -> Self {
        HueSolve {
            max_iterations: eells::SolverOptions::default().max_iterations,
            tolerance: HUE_TOLERANCE,
            quiet: false,
            differences: HueDifferences::default(),
            trace: false,
            chroma_weights: false,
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
    /// Saturation S ∈ [0, 1] of the sampled colour.
    pub saturation: f64,
    /// Value V ∈ [0, 1] of the sampled colour.
    pub value: f64,
}

impl HueSample {
    /// A sample of a fully saturated, bright colour (chroma 1).
    pub fn pure(x: f64, y: f64, hue: f64) -> Self {
        HueSample {
            x,
            y,
            hue,
            saturation: 1.0,
            value: 1.0,
        }
    }

    /// The chroma S·V ∈ [0, 1]: 0 for white, grey and black, 1 for a pure colour.
    pub fn chroma(&self) -> f64 {
        (self.saturation * self.value).clamp(0.0, 1.0)
    }
}

/// (H, chroma S·V) in the natural coordinates of the method's manifold.
type ToNatural = Box<dyn Fn(f64, f64) -> Vec<f64>>;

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
/// weighted by `weighting` (the commands' default: [`DEFAULT_WEIGHT`]) times, where
/// `chroma_weights` is set (always for [`Method::S1Chroma`]), each sample's chroma S·V.
/// `metric` is used by the methods that take the edge metric (ignored by `s1`).
///
/// If no sample has chroma > 0 the hue carries no information anywhere (a grey image or grey
/// hints): the chroma weights fall back to equal ones, with a warning in [`HueFill::warnings`].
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
    let tau = std::f64::consts::TAU;
    let (manifold, natural): (Arc<dyn Manifold>, ToNatural) = match method {
        Method::S1 | Method::S1Edges | Method::S1Chroma => {
            (Arc::new(Circle::new()), Box::new(move |h, _| vec![tau * h]))
        }
        Method::Real => (Arc::new(Euclidean::new(1)), Box::new(|h, _| vec![h])),
        Method::CosSin => (
            Arc::new(Euclidean::new(2)),
            Box::new(move |h, _| vec![(tau * h).cos(), (tau * h).sin()]),
        ),
        Method::ChromaVector => (
            Arc::new(Euclidean::new(2)),
            Box::new(move |h, c| vec![c * (tau * h).cos(), c * (tau * h).sin()]),
        ),
    };
    let chroma_weights = solve.chroma_weights || method.chroma_weighted();
    let any_chroma = samples.iter().any(|s| s.chroma() > 0.0);
    let mut extra_warnings = Vec::new();
    if chroma_weights && !any_chroma {
        extra_warnings.push(format!(
            "no hue sample has chroma S·V > 0 (all {} are white, grey or black): the hue \
             samples are weighted equally",
            samples.len()
        ));
    }
    let data = samples.iter().map(|s| Sample {
        x: vec![s.x, s.y],
        y: natural(s.hue, s.chroma()),
        w: if chroma_weights && any_chroma {
            s.chroma()
        } else {
            1.0
        },
    });
    let metric = metric.filter(|_| method.uses_edges());
    let spline = fit_on_pixels((width, height), manifold, data, metric, weighting, solve)?;
    let values = spline.grid_values();
    let report = spline.report().clone();
    if solve.trace {
        print_trace(method.name(), &report);
    }
    let hue = match method {
        Method::Real => values.iter().map(|&v| wrap_turn(v)).collect(),
        // S¹ values are (cos, sin) in the embedding; the R² values are normalised by atan2
        _ => values
            .chunks(2)
            .map(|z| wrap_turn(z[1].atan2(z[0]) / tau))
            .collect(),
    };
    let mut warnings = extra_warnings;
    warnings.extend(spline.warnings());
    Ok(HueFill {
        hue,
        report,
        smoothing: spline.smoothing(),
        warnings,
    })
}

/// A filled-in saturation and what the fit reports about itself.
#[derive(Debug, Clone)]
pub struct SaturationFill {
    /// The saturation of every pixel, row-major, in [0, 1].
    pub saturation: Vec<f64>,
    /// The solver's report.
    pub report: eells::SolveReport,
    /// The spline's warnings, and one line if values outside [0, 1] were clamped.
    pub warnings: Vec<String>,
}

/// Fill in the saturation S of every pixel: the scalar (R¹) spline through the samples'
/// saturations with the same grid, metric and weighting as the hue (every sample weighted
/// equally: a white hint's S = 0 is as much a datum as a red hint's S = 1). A thin-plate spline
/// overshoots between data, so the values are clamped to [0, 1]; a warning gives how many.
pub fn fill_saturation(
    width: usize,
    height: usize,
    samples: &[HueSample],
    metric: Option<&Metric>,
    weighting: eells_apps::Weighting,
    solve: &HueSolve,
) -> Result<SaturationFill, CliError> {
    if samples.is_empty() {
        return Err(CliError::new("hints", "no hue samples"));
    }
    let data = samples.iter().map(|s| Sample {
        x: vec![s.x, s.y],
        y: vec![s.saturation],
        w: 1.0,
    });
    let spline = fit_on_pixels(
        (width, height),
        Arc::new(Euclidean::new(1)),
        data,
        metric,
        weighting,
        solve,
    )?;
    let report = spline.report().clone();
    if solve.trace {
        print_trace("saturation", &report);
    }
    let mut warnings = spline.warnings();
    let (mut clamped, mut worst) = (0usize, 0.0f64);
    let saturation = spline
        .grid_values()
        .iter()
        .map(|&v| {
            let c = v.clamp(0.0, 1.0);
            if c != v {
                clamped += 1;
                worst = worst.max((c - v).abs());
            }
            c
        })
        .collect();
    if clamped > 0 {
        warnings.push(format!(
            "saturation: {clamped} of {} pixels outside [0, 1] clamped (by up to {worst:.3})",
            width * height
        ));
    }
    Ok(SaturationFill {
        saturation,
        report,
        warnings,
    })
}

/// The spline through `data` on the `width` × `height` pixel grid, with the hue fills'
/// solver settings, progress spinner and `--trace` lines.
fn fit_on_pixels(
    (width, height): (usize, usize),
    manifold: Arc<dyn Manifold>,
    data: impl IntoIterator<Item = Sample>,
    metric: Option<&Metric>,
    weighting: eells_apps::Weighting,
    solve: &HueSolve,
) -> Result<eells::Spline, CliError> {
    let grid = Grid::rectangle(
        [0.0, 0.0],
        [(width - 1) as f64, (height - 1) as f64],
        [width, height],
    )?;
    let options = eells::SolverOptions {
        tolerance: solve.tolerance,
        max_iterations: solve.max_iterations,
        ..Default::default()
    };
    let mut problem = weighting
        .apply(Problem::with_shared(grid, manifold))
        .differences(solve.differences.library())
        .options(options)
        .samples(data);
    if let Some(m) = metric {
        problem = problem.metric(m.clone());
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
    Ok(fitted?)
}

/// The iteration trace of a fill on stderr: one line per Newton step of the finest grid.
fn print_trace(name: &str, report: &eells::SolveReport) {
    eprintln!(
        "{}: {} coarse iterations; finest grid: step objective |grad|_max length ratio \
         max_change model",
        name, report.coarse_iterations
    );
    for (k, h) in report.history.iter().enumerate() {
        eprintln!(
            "{} {:3} {:.9e} {:.3e} {:.4} {:8.3} {:.3e} {}",
            name,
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
        name,
        report.stop.as_str(),
        report.gradient_norm
    );
    let t = &report.timings;
    eprintln!(
        "{}: seconds: before the finest Newton iteration {:.2}, setup {:.2}, assembly {:.2}, \
         factorisation {:.2} ({}), solve {:.2}, line search {:.2}; {} unknowns, factor {} values",
        name,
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

    fn quiet() -> HueSolve {
        HueSolve {
            quiet: true,
            ..HueSolve::default()
        }
    }

    /// Red samples at three corners, a grey one (S = 0, its 8-bit hue 0.4) between them.
    fn red_and_grey(grey_saturation: f64) -> Vec<HueSample> {
        vec![
            HueSample::pure(1.0, 1.0, 0.0),
            HueSample::pure(1.0, 6.0, 0.0),
            HueSample::pure(10.0, 1.0, 0.0),
            HueSample {
                x: 6.0,
                y: 4.0,
                hue: 0.4,
                saturation: grey_saturation,
                value: 0.5,
            },
        ]
    }

    fn fill(samples: &[HueSample], method: Method) -> HueFill {
        let weighting = eells_apps::Weighting::Weight(DEFAULT_WEIGHT);
        fill_hue(12, 8, samples, method, None, weighting, &quiet()).unwrap()
    }

    /// `s1-chroma` gives a grey sample weight 0: the hue is the red samples' everywhere (three
    /// non-collinear data with weight > 0 and the same value; a constant map has energy 0);
    /// `s1-edges` follows the grey sample's noise hue to within a tenth of a turn.
    #[test]
    fn a_grey_sample_carries_no_hue() {
        const GREY: usize = 4 * 12 + 6;
        let samples = red_and_grey(0.0);
        assert_eq!(samples[3].chroma(), 0.0);
        let chroma = fill(&samples, Method::S1Chroma);
        // the solver's tolerance 1e-6 (largest change of a value per step) bounds the error
        let worst = chroma
            .hue
            .iter()
            .map(|&h| hue_distance(h, 0.0))
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "{worst}");
        assert!(chroma.warnings.is_empty(), "{:?}", chroma.warnings);
        let plain = fill(&samples, Method::S1Edges);
        assert!(
            hue_distance(plain.hue[GREY], 0.4) < 0.1,
            "{}",
            plain.hue[GREY]
        );
        // the chroma vector: the grey sample is the vector 0, the others (1, 0): the second
        // component is 0 everywhere, so the hue is red wherever the first stays positive
        let vector = fill(&samples, Method::ChromaVector);
        assert!(
            hue_distance(vector.hue[GREY], 0.0) < 1e-9,
            "{}",
            vector.hue[GREY]
        );
        // a weakly coloured sample pulls a little: weight S·V = 0.05
        let weak = fill(&red_and_grey(0.1), Method::S1Chroma);
        let at = hue_distance(weak.hue[GREY], 0.0);
        assert!(at > 0.01 && at < hue_distance(plain.hue[GREY], 0.0), "{at}");
    }

    /// Only grey samples: the hue says nothing, the weights fall back to equal ones, with a
    /// warning.
    #[test]
    fn only_grey_samples_warn() {
        let mut samples = red_and_grey(0.0);
        for s in &mut samples {
            s.saturation = 0.0;
        }
        let f = fill(&samples, Method::S1Chroma);
        assert_eq!(f.warnings.len(), 1, "{:?}", f.warnings);
        assert!(f.warnings[0].starts_with("no hue sample has chroma"));
    }

    /// The saturation spline: a white hint (S = 0) and a red one (S = 1) on a uniform grid,
    /// interpolated (C large), are 0 and 1 at their pixels and in [0, 1] everywhere.
    #[test]
    fn saturation_spline_follows_the_hints() {
        let samples = red_and_grey(0.0);
        let weighting = eells_apps::Weighting::Weight(1e6);
        let f = fill_saturation(12, 8, &samples, None, weighting, &quiet()).unwrap();
        // C = 1e6: the misfit is of order 1/C relative to the energy
        assert!((f.saturation[12 + 1] - 1.0).abs() < 1e-3);
        assert!(f.saturation[4 * 12 + 6].abs() < 1e-3);
        assert!(f.saturation.iter().all(|s| (0.0..=1.0).contains(s)));
    }

    #[test]
    fn method_names_parse() {
        use clap::ValueEnum;
        for m in Method::ALL {
            assert_eq!(Method::from_str(m.name(), false), Ok(m));
            assert_eq!(m.to_string(), m.name());
        }
        assert_eq!(Method::DECOMPRESS_DEFAULT, Method::ChromaVector);
    }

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
