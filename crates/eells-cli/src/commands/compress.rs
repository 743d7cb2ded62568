//! `eells compress` / `eells decompress`: the paper's hue experiment (Sec. 4.4, Fig. 7).
//!
//! This is an experiment, not a codec: compression converts RGB to HSV, keeps the **full** S
//! and V channels (8 bits each, PNG-coded) and the hue of a random fraction `--keep` of the
//! pixels (16 bits each), in the container format of [`crate::container`]; the container is
//! 1.5–12× the bytes of a JPEG of the same photo at the same RGB error (`compress --report`).
//! Decompression rebuilds H at every pixel with a spline (`--method`, see [`Method`]; default
//! [`Method::DECOMPRESS_DEFAULT`]) and converts back to RGB. The edge metric is
//! Ω = 1 + G·g_σ ∗ (|∇S|² + |∇V|²) of the stored channels (`--edge-gain G`,
//! `--edge-blur σ`).
//!
//! `eells compress --report IN.png` prints a JSON table instead: the RGB RMSE (RGB in
//! [0, 1], over all pixels and channels) of every method after the round trip through the
//! container, its decompression seconds, and the container's bytes against the input PNG
//! file, a JPEG (quality 90) of the input and the smallest JPEG whose RMSE is at most that of
//! the default method, with each fit's smoothing and warnings.
//! `--figure FIG.png` also draws original, samples and reconstructions. The hue samples are
//! weighted by `--weight C` (default [`crate::hue::DEFAULT_WEIGHT`]) or a `--smoothing`; every
//! line of a fit's warnings is printed as `warning: …` on stderr.

use std::path::{Path, PathBuf};
use std::time::Instant;

use image::{Rgb, RgbImage};
use serde::Serialize;

use super::colorize::{parse_non_negative, parse_positive, to_u8};
use super::smoothing_args::{self, print_warnings, requested_json};
use super::stop_args::{describe_stop, StopArgs};
use super::{read_image, write_atomically, CliError};
use crate::container::Compressed;
use crate::hue::{
    fill_hue, hsv_to_rgb, rgb_to_hsv, HueDifferences, HueFill, HueSample, HueSolve, Method,
    DEFAULT_WEIGHT,
};
use crate::png_output;
use crate::render::text;
use eells_apps::Weighting;

/// Arguments of `eells compress`.
#[derive(Debug, Clone, clap::Args)]
pub struct CompressArgs {
    /// The image to compress (PNG or any format the image crate reads).
    #[arg(value_name = "IN.png")]
    pub input: PathBuf,
    /// Fraction of pixels whose hue is kept, in (0, 1].
    #[arg(long, value_name = "FRACTION", default_value_t = 0.025,
          value_parser = parse_fraction, allow_negative_numbers = true)]
    pub keep: f64,
    /// Seed of the random choice of hue samples.
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// The container to write (required unless --report).
    #[arg(long, value_name = "FILE.eells", required_unless_present = "report")]
    pub out: Option<PathBuf>,
    /// Print a JSON table comparing all decompression methods instead.
    #[arg(long)]
    pub report: bool,
    /// With --report: also draw original / samples / reconstructions into this PNG.
    #[arg(long, value_name = "FIG.png", requires = "report")]
    pub figure: Option<PathBuf>,
    /// How the hue is rebuilt for the report (the same settings as `eells decompress`).
    #[command(flatten)]
    pub rebuild: RebuildArgs,
}

/// Arguments of `eells decompress`.
#[derive(Debug, Clone, clap::Args)]
pub struct DecompressArgs {
    /// The container written by `eells compress`.
    #[arg(value_name = "FILE.eells")]
    pub input: PathBuf,
    /// Output PNG (written atomically).
    #[arg(long, value_name = "OUT.png")]
    pub out: PathBuf,
    /// How the hue is rebuilt (default: the best of the compression table, docs/colour.md).
    #[arg(long, value_enum, default_value_t = Method::DECOMPRESS_DEFAULT)]
    pub method: Method,
    /// How the hue spline is set up.
    #[command(flatten)]
    pub rebuild: RebuildArgs,
}

/// The hue spline's settings, shared by `eells decompress` and `eells compress --report`.
#[derive(Debug, Clone, clap::Args)]
pub struct RebuildArgs {
    /// Edge gain G of Ω = 1 + G·g_σ ∗ (|∇S|² + |∇V|²).
    #[arg(long, value_name = "G", default_value_t = crate::hue::DEFAULT_EDGE_GAIN,
          value_parser = parse_non_negative, allow_negative_numbers = true)]
    pub edge_gain: f64,
    /// Gaussian σ (pixels) smoothing the gradients in the edge metric.
    #[arg(long, value_name = "PIXELS", default_value_t = crate::hue::COMPRESS_EDGE_BLUR,
          value_parser = parse_non_negative, allow_negative_numbers = true)]
    pub edge_blur: f64,
    /// Raw data weight C of eq. (3) of the hue samples (positive; default 100, a pixel being
    /// the unit of length).
    #[arg(long, value_name = "C", value_parser = parse_positive, allow_negative_numbers = true)]
    pub weight: Option<f64>,
    /// How closely the hue follows the samples, instead of --weight: `interpolate`, `auto`
    /// (λ by generalised cross-validation) or a scale-free λ > 0.
    #[arg(long, value_name = "interpolate|auto|λ", allow_negative_numbers = true)]
    pub smoothing: Option<String>,
    /// The solver's stops (default tolerance 1e-6, see `hue::HUE_TOLERANCE`).
    #[command(flatten)]
    pub stops: StopArgs,
    /// No progress spinner (it is shown on a terminal for fits longer than a second).
    #[arg(long, short)]
    pub quiet: bool,
    /// Stencils of the S¹ methods: wrapped angle differences (`log-map`) or the paper's
    /// embedded ones.
    #[arg(long, value_enum, default_value = "log-map")]
    pub differences: HueDifferences,
    /// Print each spline's Newton iteration trace to stderr.
    #[arg(long)]
    pub trace: bool,
}

fn parse_fraction(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err("must be a fraction in (0, 1]".into())
    }
}

/// An RGB image as values in [0, 1].
struct Rgbf {
    width: usize,
    height: usize,
    rgb: Vec<[f64; 3]>,
}

fn load_rgb(path: &Path) -> Result<(Rgbf, RgbImage), CliError> {
    let img = read_image(path)?.to_rgb8();
    let (width, height) = (img.width() as usize, img.height() as usize);
    if width < 2 || height < 2 {
        return Err(CliError::new(
            path.display(),
            format!("needs at least 2×2 pixels, got {width}×{height}"),
        ));
    }
    let rgb = img
        .pixels()
        .map(|p| p.0.map(|c| c as f64 / 255.0))
        .collect();
    Ok((Rgbf { width, height, rgb }, img))
}

/// The stream that chooses the kept pixels: SplitMix64 (Steele, Lea and Flood 2014), seeded
/// with `--seed`. Which pixels a seed keeps is part of what an `.eells` file and the
/// compression table mean, so this is the container's own generator, pinned by the reference
/// values in the tests, and not the library's test RNG (`eells::manifold::testing::Rng`, the
/// same algorithm behind a test-only feature).
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
}

/// Compress: full S and V, the hue of round(keep·pixels) (at least 1) random pixels.
fn compress(img: &Rgbf, keep: f64, seed: u64) -> Compressed {
    let n = img.rgb.len();
    let (mut v, mut s, mut hue_all) = (vec![0u8; n], vec![0u8; n], vec![0u16; n]);
    for (k, p) in img.rgb.iter().enumerate() {
        let (h, sat, val) = rgb_to_hsv(p[0], p[1], p[2]);
        v[k] = to_u8(val);
        s[k] = to_u8(sat);
        hue_all[k] = ((h * 65536.0).round() as u32 % 65536) as u16;
    }
    let count = ((keep * n as f64).round() as usize).clamp(1, n);
    // partial Fisher–Yates
    let mut perm: Vec<u32> = (0..n as u32).collect();
    let mut rng = SplitMix64(seed);
    for i in 0..count {
        let j = i + (rng.next() % (n - i) as u64) as usize;
        perm.swap(i, j);
    }
    let mut index = perm[..count].to_vec();
    index.sort_unstable();
    let hue = index.iter().map(|&k| hue_all[k as usize]).collect();
    Compressed {
        width: img.width,
        height: img.height,
        seed,
        v,
        s,
        index,
        hue,
    }
}

impl RebuildArgs {
    /// The weighting asked for (default: the raw weight [`DEFAULT_WEIGHT`]).
    fn weighting(&self) -> Result<Weighting, CliError> {
        smoothing_args::weighting(
            self.weight,
            self.smoothing.as_deref(),
            Weighting::Weight(DEFAULT_WEIGHT),
        )
    }
}

/// The hue of every pixel rebuilt by `method`.
fn rebuild_hue(
    c: &Compressed,
    method: Method,
    rebuild: &RebuildArgs,
    weighting: Weighting,
) -> Result<HueFill, CliError> {
    let (edge_gain, edge_blur) = (rebuild.edge_gain, rebuild.edge_blur);
    let solve = HueSolve {
        differences: rebuild.differences,
        trace: rebuild.trace,
        ..HueSolve::from_args(&rebuild.stops, rebuild.quiet)
    };
    let samples: Vec<HueSample> = c
        .index
        .iter()
        .zip(&c.hue)
        .map(|(&k, &h)| HueSample {
            x: (k as usize % c.width) as f64,
            y: (k as usize / c.width) as f64,
            hue: h as f64 / 65536.0,
            saturation: c.s[k as usize] as f64 / 255.0,
            value: c.v[k as usize] as f64 / 255.0,
        })
        .collect();
    let metric = if method.uses_edges() {
        let s: Vec<f64> = c.s.iter().map(|&x| x as f64 / 255.0).collect();
        let v: Vec<f64> = c.v.iter().map(|&x| x as f64 / 255.0).collect();
        Some(eells::Metric::from_gradients(
            c.width,
            c.height,
            &[&s, &v],
            edge_gain,
            edge_blur,
        )?)
    } else {
        None
    };
    fill_hue(
        c.width,
        c.height,
        &samples,
        method,
        metric.as_ref(),
        weighting,
        &solve,
    )
}

/// RGB image of hue `hue` with the stored S and V.
fn to_rgb(c: &Compressed, hue: &[f64]) -> RgbImage {
    let mut img = RgbImage::new(c.width as u32, c.height as u32);
    for (k, p) in img.pixels_mut().enumerate() {
        let (r, g, b) = hsv_to_rgb(hue[k], c.s[k] as f64 / 255.0, c.v[k] as f64 / 255.0);
        *p = Rgb([to_u8(r), to_u8(g), to_u8(b)]);
    }
    img
}

fn rmse(a: &Rgbf, b: &RgbImage) -> f64 {
    let mut sum = 0.0;
    for (p, q) in a.rgb.iter().zip(b.pixels()) {
        for (a, b) in p.iter().zip(q.0) {
            let d = a - b as f64 / 255.0;
            sum += d * d;
        }
    }
    (sum / (3 * a.rgb.len()) as f64).sqrt()
}

/// One row of the report.
#[derive(Debug, Clone, Serialize)]
pub struct MethodRow {
    pub method: String,
    pub rmse: f64,
    pub seconds: f64,
    /// Newton iterations of the spline solver on the image's grid (0 for the Euclidean
    /// methods' direct solve).
    pub iterations: usize,
    /// Newton iterations on the coarser grids of the coarse-to-fine start (large images).
    pub coarse_iterations: usize,
    /// Which stop applied: `tolerance`, `max_iterations` or `line_search`.
    pub stop: &'static str,
    /// Whether the tolerance was reached.
    pub converged: bool,
    /// The fit's smoothing (as in RESULT.json).
    pub smoothing: serde_json::Value,
    /// The fit's warnings, one line each.
    pub warnings: Vec<String>,
}

/// The JSON report of `eells compress --report`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub image: String,
    pub width: usize,
    pub height: usize,
    pub keep: f64,
    pub seed: u64,
    pub samples: usize,
    pub edge_gain: f64,
    pub edge_blur: f64,
    /// How the fits were weighted: the raw C asked for (`null` with a smoothing).
    pub weight: Option<f64>,
    /// The smoothing asked for (`interpolate`, `auto`, λ; `null` with a raw weight).
    pub smoothing: serde_json::Value,
    /// Stencils of the S¹ methods (`log-map` or `embedded`, `--differences`).
    pub differences: &'static str,
    pub bytes: Bytes,
    /// Error with the true hue everywhere: the floor set by 8-bit S and V.
    pub rmse_true_hue: f64,
    pub methods: Vec<MethodRow>,
}

/// Sizes in bytes.
#[derive(Debug, Clone, Serialize)]
pub struct Bytes {
    pub container: usize,
    pub input_file: usize,
    pub png: usize,
    pub jpeg_q90: usize,
    /// The smallest JPEG of the input as good as the container with `decompress`'s default.
    pub jpeg_matching: JpegMatch,
}

/// The JPEG of the input (the `image` crate's encoder, qualities 1–100) with the fewest bytes
/// whose RGB RMSE is at most `target`, the RMSE of `decompress`'s default method.
#[derive(Debug, Clone, Serialize)]
pub struct JpegMatch {
    /// The RMSE to match.
    pub target_rmse: f64,
    /// Its quality, bytes and RMSE; `null` if even quality 100 is worse than the target.
    pub quality: Option<u8>,
    pub bytes: Option<usize>,
    pub rmse: Option<f64>,
}

fn encode_jpeg(img: &RgbImage, quality: u8) -> Result<Vec<u8>, CliError> {
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, quality)
        .encode_image(img)
        .map_err(|e| CliError::new("jpeg", e))?;
    Ok(jpeg)
}

/// The smallest JPEG with RMSE ≤ `target` (every quality tried: the error is not monotone in
/// the quality at the last digit).
fn matching_jpeg(img: &Rgbf, rgb8: &RgbImage, target: f64) -> Result<JpegMatch, CliError> {
    let mut best: Option<(u8, usize, f64)> = None;
    for quality in 1..=100u8 {
        let jpeg = encode_jpeg(rgb8, quality)?;
        if best.is_some_and(|(_, bytes, _)| jpeg.len() >= bytes) {
            continue;
        }
        let decoded = image::load_from_memory_with_format(&jpeg, image::ImageFormat::Jpeg)
            .map_err(|e| CliError::new("jpeg", e))?
            .to_rgb8();
        let e = rmse(img, &decoded);
        if e <= target {
            best = Some((quality, jpeg.len(), e));
        }
    }
    Ok(JpegMatch {
        target_rmse: target,
        quality: best.map(|b| b.0),
        bytes: best.map(|b| b.1),
        rmse: best.map(|b| b.2),
    })
}

/// Run `eells compress`.
pub fn run_compress(args: &CompressArgs) -> Result<(), CliError> {
    let weighting = args.rebuild.weighting()?;
    let (img, rgb8) = load_rgb(&args.input)?;
    let c = compress(&img, args.keep, args.seed);
    let bytes = c.encode();
    if let Some(out) = &args.out {
        write_atomically(out, &bytes)?;
    }
    if !args.report {
        return Ok(());
    }
    let input_file = std::fs::metadata(&args.input)
        .map(|m| m.len() as usize)
        .unwrap_or(0);
    let png = png_output::encode(&rgb8).len();
    let jpeg = encode_jpeg(&rgb8, 90)?;
    // decompress from the container bytes, as `eells decompress` would
    let c = Compressed::decode(&bytes).map_err(|e| CliError::new("container", e))?;
    let truth: Vec<f64> = img
        .rgb
        .iter()
        .map(|p| rgb_to_hsv(p[0], p[1], p[2]).0)
        .collect();
    let rmse_true_hue = rmse(&img, &to_rgb(&c, &truth));
    let mut methods = Vec::new();
    let mut panels = vec![("original".to_string(), rgb8.clone())];
    let mut hue_panels = vec![("true H".to_string(), hue_image(c.width, c.height, &truth))];
    panels.push(("H samples".to_string(), samples_image(&c)));
    hue_panels.push((
        "".to_string(),
        RgbImage::from_pixel(c.width as u32, c.height as u32, Rgb([255, 255, 255])),
    ));
    for method in Method::ALL {
        let start = Instant::now();
        let fill = rebuild_hue(&c, method, &args.rebuild, weighting)?;
        let (hue, solve) = (&fill.hue, &fill.report);
        print_warnings(&format!("{}: ", method.name()), &fill.warnings);
        let out = to_rgb(&c, hue);
        let seconds = start.elapsed().as_secs_f64();
        let e = rmse(&img, &out);
        methods.push(MethodRow {
            method: method.name().into(),
            rmse: e,
            seconds,
            iterations: solve.iterations,
            coarse_iterations: solve.coarse_iterations,
            stop: solve.stop.as_str(),
            converged: solve.converged(),
            smoothing: smoothing_args::smoothing_json(&fill.smoothing),
            warnings: fill.warnings.clone(),
        });
        if args.figure.is_some() {
            panels.push((format!("{} {:.3}", method.name(), e), out));
            hue_panels.push((
                format!("H {}", method.name()),
                hue_image(c.width, c.height, hue),
            ));
        }
    }
    let target = methods
        .iter()
        .find(|m| m.method == Method::DECOMPRESS_DEFAULT.name())
        .map_or(0.0, |m| m.rmse);
    let jpeg_matching = matching_jpeg(&img, &rgb8, target)?;
    let report = Report {
        image: args.input.display().to_string(),
        width: c.width,
        height: c.height,
        keep: args.keep,
        seed: args.seed,
        samples: c.index.len(),
        edge_gain: args.rebuild.edge_gain,
        edge_blur: args.rebuild.edge_blur,
        weight: match weighting {
            Weighting::Weight(c) => Some(c),
            Weighting::Smoothing(_) => None,
        },
        smoothing: match weighting {
            Weighting::Weight(_) => serde_json::Value::Null,
            Weighting::Smoothing(s) => requested_json(Some(s)),
        },
        differences: args.rebuild.differences.name(),
        bytes: Bytes {
            container: bytes.len(),
            input_file,
            png,
            jpeg_q90: jpeg.len(),
            jpeg_matching,
        },
        rmse_true_hue,
        methods,
    };
    if let Some(fig) = &args.figure {
        png_output::write(fig, &figure(&panels, &hue_panels))?;
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&report).expect("report serialises")
    );
    Ok(())
}

/// Run `eells decompress`.
pub fn run_decompress(args: &DecompressArgs) -> Result<(), CliError> {
    let weighting = args.rebuild.weighting()?;
    let name = args.input.display().to_string();
    let bytes = std::fs::read(&args.input)
        .map_err(|e| CliError::new(&name, format!("cannot read: {e}")))?;
    let c = Compressed::decode(&bytes).map_err(|e| CliError::new(&name, e))?;
    if c.width < 2 || c.height < 2 {
        return Err(CliError::new(
            &name,
            format!("needs at least 2×2 pixels, got {}×{}", c.width, c.height),
        ));
    }
    let fill = rebuild_hue(&c, args.method, &args.rebuild, weighting)?;
    print_warnings("", &fill.warnings);
    png_output::write(&args.out, &to_rgb(&c, &fill.hue))?;
    println!("hue spline: {}", describe_stop(&fill.report));
    Ok(())
}

/// Hue at full saturation and value.
fn hue_image(width: usize, height: usize, hue: &[f64]) -> RgbImage {
    let mut img = RgbImage::new(width as u32, height as u32);
    for (k, p) in img.pixels_mut().enumerate() {
        let (r, g, b) = hsv_to_rgb(hue[k], 1.0, 1.0);
        *p = Rgb([to_u8(r), to_u8(g), to_u8(b)]);
    }
    img
}

/// The sampled pixels in their hue (full S and V) on black.
fn samples_image(c: &Compressed) -> RgbImage {
    let mut img = RgbImage::new(c.width as u32, c.height as u32);
    for (&k, &h) in c.index.iter().zip(&c.hue) {
        let (r, g, b) = hsv_to_rgb(h as f64 / 65536.0, 1.0, 1.0);
        let (x, y) = ((k as usize % c.width) as u32, (k as usize / c.width) as u32);
        img.put_pixel(x, y, Rgb([to_u8(r), to_u8(g), to_u8(b)]));
    }
    img
}

/// Two rows of labelled panels: images, then hue channels.
fn figure(top: &[(String, RgbImage)], bottom: &[(String, RgbImage)]) -> RgbImage {
    let (w, h) = (top[0].1.width(), top[0].1.height());
    let (pad, label) = (6u32, 17u32);
    let cols = top.len().max(bottom.len()) as u32;
    let mut out = RgbImage::from_pixel(
        cols * (w + pad) + pad,
        2 * (h + label + pad) + pad,
        Rgb([255, 255, 255]),
    );
    for (row, panels) in [top, bottom].iter().enumerate() {
        let y0 = pad + row as u32 * (h + label + pad);
        for (i, (name, img)) in panels.iter().enumerate() {
            let x0 = pad + i as u32 * (w + pad);
            image::imageops::replace(&mut out, img, x0 as i64, y0 as i64);
            let (x, y) = (f64::from(x0), f64::from(y0 + h + 2));
            text::draw(&mut out, x, y, name, 13.0, Rgb([0, 0, 0]));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    #[test]
    fn the_sampler_is_splitmix64() {
        // the reference outputs of SplitMix64 for seeds 0 and 1234567
        let mut r = SplitMix64(0);
        let first: Vec<u64> = (0..3).map(|_| r.next()).collect();
        assert_eq!(
            first,
            [
                0xE220_A839_7B1D_CDAF,
                0x6E78_9E6A_A1B9_65F4,
                0x06C4_5D18_8009_454F
            ]
        );
        let mut r = SplitMix64(1_234_567);
        let first: Vec<u64> = (0..5).map(|_| r.next()).collect();
        assert_eq!(
            first,
            [
                6_457_827_717_110_365_317,
                3_203_168_211_198_807_973,
                9_817_491_932_198_370_423,
                4_593_380_528_125_082_431,
                16_408_922_859_458_223_821,
            ]
        );
    }
}
