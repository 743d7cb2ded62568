//! `eells colorize GRAY.png HINTS.(png|csv) --out OUT.png`: hue colourisation (Fig. 6).
//!
//! The hue H of every pixel is an S¹-valued thin-plate spline through the hints, each hint
//! weighted by its chroma S·V (a white, grey or black hint says nothing about the hue). The
//! saturation S is a second, scalar spline through the hints' own saturations with the same
//! metric and weighting (`--saturation hints`, the default; white and grey hints have S = 0,
//! so they keep their region grey), clamped to [0, 1]; `--saturation one` gives S = 1
//! everywhere, as in the paper. V is chosen so that the output's luma is the input's grey
//! value (`--value luma`, the default, for grey photos: turned back to grey, the result is
//! the input), or V is the grey value (`--value gray`) or 1 (`--value one`, as in Fig. 6,
//! where the input is a black-and-white drawing that only supplies edges).
//!
//! With `--metric edges` (default) the domain carries the conformal metric
//! Ω = 1 + G·(g_σ ∗ |∇I|²) of the grey image I ∈ [0, 1] (`--edge-gain G`, `--edge-blur σ`;
//! see `eells::energy::metric`), so that the hue can
//! change across edges but varies slowly inside regions; `--metric uniform` is the
//! Euclidean metric.
//!
//! Hints: a PNG of the same size whose non-transparent pixels carry their colour (white and
//! grey ones included: "no colour here"; for a PNG without alpha, every pixel with
//! saturation ≥ 0.2 — white, grey and black then mean "no hint"), or a CSV file with lines
//! `x,y,hue[,saturation]`: pixel column and row (0-based, may be fractional), the hue in
//! degrees and the saturation in [0, 1] (default 1; V = 1), by the rules of
//! [`crate::csv_input`]; a first record that is not all numbers is a header and skipped.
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
    fill_hue, fill_saturation, hsv_to_rgb, rgb_to_hsv, wrap_turn, HueDifferences, HueFill,
    HueSample, HueSolve, Method, SaturationFill, DEFAULT_WEIGHT,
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

/// What S channel the output gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SaturationMode {
    /// S = the spline of the hints' saturations.
    Hints,
    /// S = 1 (Fig. 6).
    One,
}

/// What V channel the output gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ValueMode {
    /// The V for which the output's luma equals the grey value (clamped to V ≤ 1).
    Luma,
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
    /// V channel of the output: the output's luma is the grey value (`luma`), V is the grey
    /// value (`gray`) or V = 1 (`one`, Fig. 6).
    #[arg(long, value_enum, default_value = "luma")]
    pub value: ValueMode,
    /// S channel of the output: a spline through the hints' saturations (white and grey hints
    /// S = 0) or 1 everywhere (the paper's Fig. 6).
    #[arg(long, value_enum, default_value = "hints")]
    pub saturation: SaturationMode,
    /// The solver's stops (default tolerance 1e-6, see `hue::HUE_TOLERANCE`).
    #[command(flatten)]
    pub stops: StopArgs,
    /// No progress spinner (it is shown on a terminal for fits longer than a second).
    #[arg(long, short)]
    pub quiet: bool,
    /// Stencils of the S¹ spline: wrapped angle differences (`log-map`: a few Newton steps)
    /// or the paper's embedded ones (on photos they creep: 115 s and 93 steps against 3 s and
    /// 2 steps for the same picture of a 600×400 photo, see docs/colour.md).
    #[arg(long, value_enum, default_value = "log-map")]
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

/// Colourise: the hue of every pixel from the hints, with the paper's embedded stencils (as
/// Fig. 6 is drawn) and otherwise the default solver settings.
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
        SaturationMode::One,
    )?
    .0
    .hue)
}

/// [`colorize`] with any weighting and the solver's stops; also returns what the fit reports.
/// The hue samples are weighted by their chroma (`solve.chroma_weights` is set here); with
/// `saturation` the saturation is filled in too, by the same grid, metric and weighting.
pub fn colorize_with(
    gray: &Gray,
    hints: &[HueSample],
    metric: MetricKind,
    (edge_gain, edge_blur): (f64, f64),
    weighting: Weighting,
    solve: &HueSolve,
    saturation: SaturationMode,
) -> Result<(HueFill, Option<SaturationFill>), CliError> {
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
    let solve = HueSolve {
        chroma_weights: true,
        ..*solve
    };
    let hue = fill_hue(
        gray.width,
        gray.height,
        hints,
        method,
        metric.as_ref(),
        weighting,
        &solve,
    )?;
    let saturation = match saturation {
        SaturationMode::One => None,
        SaturationMode::Hints => Some(fill_saturation(
            gray.width,
            gray.height,
            hints,
            metric.as_ref(),
            weighting,
            &solve,
        )?),
    };
    Ok((hue, saturation))
}

/// The colour image of hue `hue`, saturation `saturation` (`None`: S = 1) and V from `gray`
/// or 1.
pub fn render(gray: &Gray, hue: &[f64], saturation: Option<&[f64]>, value: ValueMode) -> RgbImage {
    let mut img = RgbImage::new(gray.width as u32, gray.height as u32);
    for (k, p) in img.pixels_mut().enumerate() {
        let s = saturation.map_or(1.0, |s| s[k]);
        let v = match value {
            ValueMode::Luma => value_for_luma(hue[k], s, gray.values[k]),
            ValueMode::Gray => gray.values[k],
            ValueMode::One => 1.0,
        };
        let (r, g, b) = hsv_to_rgb(hue[k], s, v);
        *p = Rgb([to_u8(r), to_u8(g), to_u8(b)]);
    }
    img
}

/// The luma of RGB in [0, 1] as the grey image is read (`image`'s `to_luma8`: Rec. 709
/// weights 0.2126, 0.7152, 0.0722 on the stored, gamma-encoded values).
pub fn luma(r: f64, g: f64, b: f64) -> f64 {
    0.2126 * r + 0.7152 * g + 0.0722 * b
}

/// The V ∈ [0, 1] at which the colour (H, S, V) has luma `y`: RGB is V times the colour at
/// V = 1, so V = y / luma(H, S, 1), clamped to 1 where that colour is too dark to reach `y`
/// (a saturated blue has luma ≤ 0.0722·V).
pub fn value_for_luma(h: f64, s: f64, y: f64) -> f64 {
    let (r, g, b) = hsv_to_rgb(h, s, 1.0);
    let l = luma(r, g, b);
    if l > 0.0 {
        (y / l).clamp(0.0, 1.0)
    } else {
        0.0
    }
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
    let (fill, saturation) = colorize_with(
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
        args.saturation,
    )?;
    print_warnings("", &fill.warnings);
    if let Some(s) = &saturation {
        print_warnings("saturation spline: ", &s.warnings);
    }
    let s = saturation.as_ref().map(|s| s.saturation.as_slice());
    png_output::write(&args.out, &render(&gray, &fill.hue, s, args.value))?;
    println!("hue spline: {}", describe_stop(&fill.report));
    if let Some(s) = &saturation {
        println!("saturation spline: {}", describe_stop(&s.report));
    }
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

/// The hints of a hint image (file `name`): its non-transparent pixels (white and grey ones
/// too: their S = 0 means "no colour"), or for an image without alpha every pixel with
/// saturation ≥ 0.2. Each hint keeps its pixel's H, S and V. The image must be `width` ×
/// `height`.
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
        let (h, s, v) = rgb_to_hsv(r as f64 / 255.0, g as f64 / 255.0, b as f64 / 255.0);
        let hint = if has_alpha { a > 0 } else { s >= 0.2 };
        if hint {
            hints.push(HueSample {
                x: x as f64,
                y: y as f64,
                hue: h,
                saturation: s,
                value: v,
            });
        }
    }
    Ok(hints)
}

/// A first record with a field that is not a number is the header.
fn is_header(fields: &[String]) -> bool {
    !fields.iter().all(|f| csv_input::is_number(f))
}

/// Parse `x,y,hue[,saturation]` records (hue in degrees, saturation in [0, 1], default 1;
/// V = 1; header optional, see `is_header`).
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
        if !(3..=4).contains(&fields.len()) {
            return Err(CliError::new(
                at,
                format!(
                    "expected 3 or 4 fields x,y,hue[,saturation], got {}",
                    fields.len()
                ),
            ));
        }
        let mut v = [0.0, 0.0, 0.0, 1.0];
        for (j, f) in fields.iter().enumerate() {
            v[j] = f
                .parse::<f64>()
                .ok()
                .filter(|n| n.is_finite())
                .ok_or_else(|| {
                    CliError::new(&at, format!("{} is not a finite number", super::quote(f)))
                })?;
        }
        let [x, y, deg, saturation] = v;
        if !(0.0..=1.0).contains(&saturation) {
            return Err(CliError::new(
                at,
                format!("saturation {} is outside [0, 1]", super::show(saturation)),
            ));
        }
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
            saturation,
            value: 1.0,
        });
    }
    Ok(hints)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The luma of the colour (H, S, value_for_luma(H, S, y)) is y wherever V ≤ 1 can reach
    /// it, checked on the RGB the HSV conversion gives (an independent path: luma of the
    /// output pixel), and V = 1 where the colour is too dark.
    #[test]
    fn value_for_luma_gives_the_grey() {
        for &(h, s, y) in &[
            (0.0, 1.0, 0.2),
            (0.6, 0.5, 0.5),
            (0.33, 0.2, 0.9),
            (0.1, 0.0, 0.4),
        ] {
            let v = value_for_luma(h, s, y);
            let (r, g, b) = hsv_to_rgb(h, s, v);
            assert!((luma(r, g, b) - y).abs() < 1e-12, "{h} {s} {y}");
        }
        // pure blue reaches at most luma 0.0722
        assert_eq!(value_for_luma(2.0 / 3.0, 1.0, 0.5), 1.0);
    }
}
