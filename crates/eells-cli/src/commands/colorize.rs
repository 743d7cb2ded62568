//! `eells colorize GRAY.png HINTS.(png|csv) --out OUT.png`: hue colourisation (Fig. 6).
//!
//! The hue H of every pixel is an S¹-valued thin-plate spline through the hints. The other
//! two HSV channels are not interpolated: S = 1 everywhere, and V is the grey value of the
//! input (`--value gray`, the default, for grey photos: the result has the photo's
//! brightness) or 1 (`--value one`, as in Fig. 6, where the input is a black-and-white
//! drawing that only supplies edges).
//!
//! With `--metric edges` (default) the domain carries the conformal metric
//! Ω = 1 + G·(g_σ ∗ |∇I|²) of the grey image I ∈ [0, 1] (`--edge-gain G`, `--edge-blur σ`;
//! see `eells::energy::metric`), so that the hue can
//! change across edges but varies slowly inside regions; `--metric uniform` is the
//! Euclidean metric.
//!
//! Hints: a PNG of the same size whose non-transparent pixels carry the hue (for a PNG
//! without alpha, every pixel with saturation ≥ 0.2 — white, grey and black mean "no
//! hint"), or a CSV file with lines `x,y,hue`: pixel column and row (0-based, may be
//! fractional) and the hue in degrees, by the rules of [`crate::csv_input`]; a first record
//! that is not all numbers is a header and skipped.
//!
//! The hints are weighted by `--weight C` (default [`crate::hue::DEFAULT_WEIGHT`]) or a
//! `--smoothing`; the fit's warnings are printed as `warning: …` lines on stderr.

use std::path::{Path, PathBuf};

use image::{Rgb, RgbImage};

use super::smoothing_args::{self, print_warnings};
use super::stop_args::{describe_stop, StopArgs};
use super::{read_image, CliError};
use crate::csv_input::{self, Header};
use crate::hue::{
    fill_hue, hsv_to_rgb, rgb_to_hsv, wrap_turn, HueDifferences, HueFill, HueSample, HueSolve,
    Method, DEFAULT_WEIGHT,
};
use crate::png_output;
use eells::Metric;
use eells_apps::Weighting;

/// Which metric the domain carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MetricKind {
    /// Euclidean metric.
    Uniform,
    /// Ω = 1 + G·|∇I|² from the grey image.
    Edges,
}

/// What V channel the output gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ValueMode {
    /// V = grey value of the input.
    Gray,
    /// V = 1 (Fig. 6).
    One,
}

/// Arguments of `eells colorize`.
#[derive(Debug, Clone, clap::Args)]
pub struct ColorizeArgs {
    /// The grey image (any PNG; colour inputs are converted to luma).
    #[arg(value_name = "GRAY.png")]
    pub gray: PathBuf,
    /// The hue hints: PNG (non-transparent pixels) or CSV (x,y,hue in degrees).
    #[arg(value_name = "HINTS.png|HINTS.csv")]
    pub hints: PathBuf,
    /// Output PNG (written atomically).
    #[arg(long, value_name = "OUT.png")]
    pub out: PathBuf,
    /// Metric on the image domain.
    #[arg(long, value_enum, default_value = "edges")]
    pub metric: MetricKind,
    /// Edge gain G of Ω = 1 + G·|∇I|².
    #[arg(long, value_name = "G", default_value_t = crate::hue::DEFAULT_EDGE_GAIN,
          value_parser = parse_non_negative, allow_negative_numbers = true)]
    pub edge_gain: f64,
    /// Gaussian σ (pixels) smoothing |∇I|² in the edge metric.
    #[arg(long, value_name = "PIXELS", default_value_t = crate::hue::DEFAULT_EDGE_BLUR,
          value_parser = parse_non_negative, allow_negative_numbers = true)]
    pub edge_blur: f64,
    /// Raw data weight C of eq. (3) of the hints (positive; default 100, a pixel being the
    /// unit of length).
    #[arg(long, value_name = "C", value_parser = parse_positive, allow_negative_numbers = true)]
    pub weight: Option<f64>,
    /// How closely the hue follows the hints, instead of --weight: `interpolate`, `auto`
    /// (λ by generalised cross-validation) or a scale-free λ > 0.
    #[arg(long, value_name = "interpolate|auto|λ", allow_negative_numbers = true)]
    pub smoothing: Option<String>,
    /// V channel of the output.
    #[arg(long, value_enum, default_value = "gray")]
    pub value: ValueMode,
    /// The solver's stops (default tolerance 1e-6, see `hue::HUE_TOLERANCE`).
    #[command(flatten)]
    pub stops: StopArgs,
    /// No progress spinner (it is shown on a terminal for fits longer than a second).
    #[arg(long, short)]
    pub quiet: bool,
    /// Stencils of the S¹ spline: the paper's embedded ones (default here: on Fig. 6 they
    /// converge in 5 steps and bleed 0.5° less than `log-map`, see docs/colour.md) or wrapped
    /// angle differences (`log-map`, the default of `decompress`: a few Newton steps).
    #[arg(long, value_enum, default_value = "embedded")]
    pub differences: HueDifferences,
    /// Print the Newton iteration trace to stderr.
    #[arg(long)]
    pub trace: bool,
}

pub fn parse_positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err("must be a positive finite number".into())
    }
}

pub fn parse_non_negative(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err("must be a non-negative finite number".into())
    }
}

/// A grey image as values in [0, 1], row-major.
#[derive(Debug, Clone)]
pub struct Gray {
    pub width: usize,
    pub height: usize,
    pub values: Vec<f64>,
}

/// Colourise: the hue of every pixel from the hints (default solver settings).
pub fn colorize(
    gray: &Gray,
    hints: &[HueSample],
    metric: MetricKind,
    edge_gain: f64,
    edge_blur: f64,
    weight: f64,
) -> Result<Vec<f64>, CliError> {
    let solve = HueSolve {
        quiet: true,
        differences: HueDifferences::Embedded,
        ..HueSolve::default()
    };
    let weighting = Weighting::Weight(weight);
    Ok(colorize_with(
        gray,
        hints,
        metric,
        (edge_gain, edge_blur),
        weighting,
        &solve,
    )?
    .hue)
}

/// [`colorize`] with any weighting and the solver's stops; also returns what the fit reports.
pub fn colorize_with(
    gray: &Gray,
    hints: &[HueSample],
    metric: MetricKind,
    (edge_gain, edge_blur): (f64, f64),
    weighting: Weighting,
    solve: &HueSolve,
) -> Result<HueFill, CliError> {
    let (method, metric) = match metric {
        MetricKind::Uniform => (Method::S1, None),
        MetricKind::Edges => (
            Method::S1Edges,
            Some(Metric::from_gradients(
                gray.width,
                gray.height,
                &[&gray.values],
                edge_gain,
                edge_blur,
            )?),
        ),
    };
    fill_hue(
        gray.width,
        gray.height,
        hints,
        method,
        metric.as_ref(),
        weighting,
        solve,
    )
}

/// The colour image of hue `hue`, S = 1 and V from `gray` or 1.
pub fn render(gray: &Gray, hue: &[f64], value: ValueMode) -> RgbImage {
    let mut img = RgbImage::new(gray.width as u32, gray.height as u32);
    for (k, p) in img.pixels_mut().enumerate() {
        let v = match value {
            ValueMode::Gray => gray.values[k],
            ValueMode::One => 1.0,
        };
        let (r, g, b) = hsv_to_rgb(hue[k], 1.0, v);
        *p = Rgb([to_u8(r), to_u8(g), to_u8(b)]);
    }
    img
}

pub fn to_u8(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Run `eells colorize`.
pub fn run(args: &ColorizeArgs) -> Result<(), CliError> {
    let weighting = smoothing_args::weighting(
        args.weight,
        args.smoothing.as_deref(),
        Weighting::Weight(DEFAULT_WEIGHT),
    )?;
    let img = read_image(&args.gray)?.to_luma8();
    let gray = Gray {
        width: img.width() as usize,
        height: img.height() as usize,
        values: img.pixels().map(|p| p.0[0] as f64 / 255.0).collect(),
    };
    if gray.width < 2 || gray.height < 2 {
        return Err(CliError::new(
            args.gray.display(),
            format!(
                "needs at least 2×2 pixels, got {}×{}",
                gray.width, gray.height
            ),
        ));
    }
    let hints = read_hints(&args.hints, gray.width, gray.height)?;
    let fill = colorize_with(
        &gray,
        &hints,
        args.metric,
        (args.edge_gain, args.edge_blur),
        weighting,
        &HueSolve {
            differences: args.differences,
            trace: args.trace,
            ..HueSolve::from_args(&args.stops, args.quiet)
        },
    )?;
    print_warnings("", &fill.warnings);
    png_output::write(&args.out, &render(&gray, &fill.hue, args.value))?;
    println!("hue spline: {}", describe_stop(&fill.report));
    Ok(())
}

/// Hints from a PNG or CSV file (by extension; anything but `.csv` is read as an image).
pub fn read_hints(path: &Path, width: usize, height: usize) -> Result<Vec<HueSample>, CliError> {
    let name = path.display().to_string();
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let hints = if is_csv {
        parse_hints_csv(&csv_input::read_text(path)?, &name, width, height)?
    } else {
        hints_from_image(&read_image(path)?, &name, width, height)?
    };
    if hints.is_empty() {
        return Err(CliError::new(&name, "contains no hue hint"));
    }
    Ok(hints)
}

/// The hints of a hint image (file `name`): its non-transparent pixels, or for an image
/// without alpha every pixel with saturation ≥ 0.2. The image must be `width` × `height`.
pub fn hints_from_image(
    img: &image::DynamicImage,
    name: &str,
    width: usize,
    height: usize,
) -> Result<Vec<HueSample>, CliError> {
    let has_alpha = img.color().has_alpha();
    let rgba = img.to_rgba8();
    if (rgba.width() as usize, rgba.height() as usize) != (width, height) {
        return Err(CliError::new(
            name,
            format!(
                "is {}×{} pixels, the grey image {width}×{height}",
                rgba.width(),
                rgba.height()
            ),
        ));
    }
    let mut hints = Vec::new();
    for (x, y, p) in rgba.enumerate_pixels() {
        let [r, g, b, a] = p.0;
        let (h, s, _) = rgb_to_hsv(r as f64 / 255.0, g as f64 / 255.0, b as f64 / 255.0);
        let hint = if has_alpha { a > 0 } else { s >= 0.2 };
        if hint {
            hints.push(HueSample {
                x: x as f64,
                y: y as f64,
                hue: h,
            });
        }
    }
    Ok(hints)
}

/// A first record with a field that is not a number is the header.
fn is_header(fields: &[String]) -> bool {
    !fields.iter().all(|f| csv_input::is_number(f))
}

/// Parse `x,y,hue` records (hue in degrees; header optional, see `is_header`).
pub fn parse_hints_csv(
    text: &str,
    name: &str,
    width: usize,
    height: usize,
) -> Result<Vec<HueSample>, CliError> {
    let mut hints = Vec::new();
    for record in csv_input::parse(text, Header::Optional(is_header)).rows {
        let at = record.at(name);
        let fields = &record.fields;
        if fields.len() != 3 {
            return Err(CliError::new(
                at,
                format!("expected 3 fields x,y,hue, got {}", fields.len()),
            ));
        }
        let mut v = [0.0; 3];
        for (j, f) in fields.iter().enumerate() {
            v[j] = f
                .parse::<f64>()
                .ok()
                .filter(|n| n.is_finite())
                .ok_or_else(|| {
                    CliError::new(&at, format!("{} is not a finite number", super::quote(f)))
                })?;
        }
        let [x, y, deg] = v;
        // an empty image (width or height 0) has no pixel: every hint is outside it
        let inside = |v: f64, n: usize| n > 0 && (0.0..=(n - 1) as f64).contains(&v);
        if !inside(x, width) || !inside(y, height) {
            return Err(CliError::new(
                at,
                format!(
                    "pixel ({}, {}) is outside the {width}×{height} image (0 ..= {}, 0 ..= {})",
                    super::show(x),
                    super::show(y),
                    width as f64 - 1.0,
                    height as f64 - 1.0
                ),
            ));
        }
        hints.push(HueSample {
            x,
            y,
            hue: wrap_turn(deg / 360.0),
        });
    }
    Ok(hints)
}
