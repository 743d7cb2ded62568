//! `eells rotations KEYS.csv` and `eells sphere-curve POINTS.csv`: keyframe interpolation
//! on SO(3) and S² with the baselines side by side (library: `eells_apps::rotations`).
//!
//! The curve lives on the keys' own time axis (any unit): an open motion is defined on
//! [t_first − e·T, t_last + e·T] (T = t_last − t_first, e = `--extend`), a closed one on
//! t ∈ [0, 1) with period 1. `--smoothing` (default `interpolate`: through every key) or a raw
//! `--weight C` decide how closely the spline follows the keys; `--nodes N` fixes its grid
//! (default: chosen from the keys). A `weight` column in the keys gives each key a sample
//! weight w ≥ 0 (see [`super::keys_csv`]).
//!
//! Output CSV (`--out`): `t,w,x,y,z,wx,wy,wz,alpha` for rotations, `t,x,y,z,wx,wy,wz,alpha`
//! for S² curves, at `--samples N` times (N points from the first to the last key (open) or
//! t = k/N, k < N (closed); quaternion signs continuous along the samples) or at the times of
//! `--at TIMES.csv` in their order (see [`super::times_csv`]; each quaternion canonical,
//! w ≥ 0). ω = (wx, wy, wz) is the angular velocity in rad per unit t (world frame unless
//! `--frame body`; on S² ω = x × ẋ) and alpha the magnitude |ω̇| of the angular (covariant)
//! acceleration in rad per unit t², both the exact derivatives of the curve at the row's time
//! ([`RotationPath::at`], [`SpherePath::at`]). `--at` times beyond the keys of an open motion
//! are evaluated as the method continues there, with one `warning:` line saying how many.

//! `--report REPORT.json` writes the settings, the chosen method's smoothing, grid, metrics and
//! warnings and a comparison of every method on the same keys, and prints that comparison as
//! a Markdown table. `--figure PNG` draws the motion (rotations: frames of a body plus the
//! angular speed of Eells, slerp and SQUAD; S²: one sphere panel per method). Every line of
//! the splines' warnings is printed as `warning: …` on stderr, after one line for keys that
//! were normalised onto N (within 1e-2; `--strict` refuses anything beyond 1e-6, see
//! [`super::keys_csv`]), which the report records as `input`. All files are written only
//! after everything has been computed, each atomically.

use std::path::PathBuf;

use eells::{Energy, InputReport, InputTolerance, Smoothing, Spline};
use eells_apps::rotations::{
    interpolate_rotations, interpolate_sphere, Frame, KeyframePath, Method, Metrics, Motion,
    RotationKeys, RotationPath, Settings, SphereKeys, SpherePath, DEFAULT_EXTENSION, MIN_NODES,
};
use eells_apps::Weighting;
use serde_json::{json, Value};

use super::differences_arg::DifferencesArg;
use super::keys_csv::{read_rotation_keys, read_sphere_keys};
use super::smoothing_args::{
    self, grid_json, input_json, print_input_warning, print_warnings, smoothing_json,
};
use super::stop_args::StopArgs;
use super::times_csv::read_times;
use super::write_atomically;
use super::CliError;
use crate::png_output;
use crate::render;

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The manifold-valued spline (energy from --energy).
    Eells,
    /// Piecewise slerp (geodesic pieces, first order).
    Slerp,
    /// Shoemake's SQUAD (rotations only).
    Squad,
    /// Spline in R^9 (R^3), projected onto SO(3) (S^2).
    Embed,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Eells => Method::Eells,
            MethodArg::Slerp => Method::Slerp,
            MethodArg::Squad => Method::Squad,
            MethodArg::Embed => Method::Embed,
        }
    }
}

/// `--energy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EnergyArg {
    /// Second order (smooth, geodesic extrapolation).
    Eells,
    /// First order (piecewise geodesic).
    Harmonic,
}

/// `--frame`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameArg {
    /// Spatial frame: dR/dt = ω× R.
    World,
    /// Body frame: dR/dt = R ω×.
    Body,
}

/// Arguments shared by `eells rotations` and `eells sphere-curve`.
#[derive(Debug, Clone, clap::Args)]
pub struct KeyframeArgs {
    /// The keys (CSV with a header: t,w,x,y,z or t,r00,...,r22 for rotations; t,x,y,z on S^2).
    #[arg(value_name = "KEYS.csv")]
    pub keys: PathBuf,
    /// Output samples (CSV).
    #[arg(long, value_name = "PATH.csv")]
    pub out: PathBuf,
    /// Periodic motion over t in [0, 1) (the circle domain).
    #[arg(long)]
    pub closed: bool,
    /// Number of equally spaced output samples (default 200): from the first to the last key
    /// (open), t = k/N (closed).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Evaluate at the times of this file instead of --samples, in the order given, in the
    /// keys' time unit: a CSV with a column `t`, or one number per line without a header.
    #[arg(long, value_name = "TIMES.csv")]
    pub at: Option<PathBuf>,
    /// How closely the spline follows the keys: `interpolate` (default: through every key),
    /// `auto` (λ by generalised cross-validation) or a scale-free λ > 0 (the same curve in
    /// any time unit).
    #[arg(long, value_name = "interpolate|auto|λ", allow_negative_numbers = true)]
    pub smoothing: Option<String>,
    /// Raw data weight C of eq. (3) on the keys' time axis (positive), instead of --smoothing.
    #[arg(long, value_name = "C", value_parser = parse_weight, allow_negative_numbers = true)]
    pub weight: Option<f64>,
    /// Energy of the spline methods (eells, embed).
    #[arg(long, value_enum, default_value = "eells")]
    pub energy: EnergyArg,
    /// Stencils of the eells method: `log-map` (default; charges a jump between neighbouring
    /// nodes) or `embedded` (the paper's).
    #[arg(long, value_enum)]
    pub differences: Option<DifferencesArg>,
    /// Interpolation method.
    #[arg(long, value_enum, default_value = "eells")]
    pub method: MethodArg,
    /// Frame of the angular velocity columns.
    #[arg(long, value_enum, default_value = "world")]
    pub frame: FrameArg,
    /// Grid nodes of the spline methods, at least 3 (default: as many as the keys need).
    #[arg(long, value_name = "N")]
    pub nodes: Option<usize>,
    /// Define an open motion this fraction of the keys' time span beyond the first and the
    /// last key (a number ≥ 0).
    #[arg(long, value_name = "FRACTION", default_value_t = DEFAULT_EXTENSION,
          value_parser = parse_extension, allow_negative_numbers = true)]
    pub extend: f64,
    /// Write a JSON summary comparing all methods (and print it as a table).
    #[arg(long, value_name = "REPORT.json")]
    pub report: Option<PathBuf>,
    /// Draw the motion (PNG).
    #[arg(long, value_name = "PNG")]
    pub figure: Option<PathBuf>,
    /// The solver's stops (spline methods; the report's `solver.stop` says which applied).
    #[command(flatten)]
    pub stops: StopArgs,
    /// Refuse keys further than 1e-6 off unit length / orthonormality (by default keys
    /// within 1e-2 are normalised, with a warning).
    #[arg(long)]
    pub strict: bool,
}

fn parse_weight(s: &str) -> Result<f64, String> {
    let c: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if c.is_finite() && c > 0.0 {
        Ok(c)
    } else {
        Err("must be a positive finite number".into())
    }
}

fn parse_extension(s: &str) -> Result<f64, String> {
    let e: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if e.is_finite() && e >= 0.0 {
        Ok(e)
    } else {
        Err("must be a finite number ≥ 0".into())
    }
}

impl KeyframeArgs {
    fn settings(&self, weighting: Weighting, energy: Energy) -> Settings {
        Settings {
            energy,
            weighting,
            nodes: self.nodes,
            extend: self.extend,
            differences: self.differences.map(DifferencesArg::library),
            options: self.stops.apply(Settings::default().options),
        }
    }
    fn energy(&self) -> Energy {
        match self.energy {
            EnergyArg::Eells => Energy::Eells,
            EnergyArg::Harmonic => Energy::Harmonic,
        }
    }
    fn motion(&self) -> Motion {
        if self.closed {
            Motion::Closed
        } else {
            Motion::Open
        }
    }
    fn tolerance(&self) -> InputTolerance {
        InputTolerance::strict(self.strict)
    }
    fn frame(&self) -> Frame {
        match self.frame {
            FrameArg::World => Frame::World,
            FrameArg::Body => Frame::Body,
        }
    }
    /// Check the flags before anything is read; returns the weighting asked for.
    fn check(&self) -> Result<Weighting, CliError> {
        let min = if self.closed { 3 } else { 2 };
        if let (Some(_), Some(_)) = (&self.at, self.samples) {
            return Err(CliError::new(
                "--at",
                "cannot be used with --samples (give either the times or their number)",
            ));
        }
        let samples = self.samples();
        if samples < min || samples > 10_000_000 {
            return Err(CliError::new(
                "--samples",
                format!("must be between {min} and 10000000, got {samples}"),
            ));
        }
        if let Some(n) = self.nodes.filter(|&n| n < MIN_NODES) {
            return Err(CliError::new(
                "--nodes",
                format!("must be at least {MIN_NODES}, got {n}"),
            ));
        }
        smoothing_args::weighting(
            self.weight,
            self.smoothing.as_deref(),
            Weighting::Smoothing(Smoothing::Interpolate),
        )
    }
    fn samples(&self) -> usize {
        self.samples.unwrap_or(DEFAULT_SAMPLES)
    }
    /// The output times: those of `--at` (read and checked) or `--samples` over `range`.
    fn times(&self, range: (f64, f64)) -> Result<Times, CliError> {
        match &self.at {
            Some(path) => Ok(Times::At(read_times(path)?)),
            None => Ok(Times::Samples(range, self.samples())),
        }
    }
    fn sample_range(&self, key_range: (f64, f64)) -> (f64, f64) {
        if self.closed {
            (0.0, 1.0)
        } else {
            key_range
        }
    }
}

/// `--samples` when neither it nor `--at` is given.
const DEFAULT_SAMPLES: usize = 200;

/// Where the output CSV evaluates.
enum Times {
    /// `--samples N` over a range (see [`KeyframeArgs::sample_range`]).
    Samples((f64, f64), usize),
    /// `--at`: these times, in this order.
    At(Vec<f64>),
}

/// The `warning:` line about `--at` times outside the keys' range of an open motion (none for
/// closed motions, which are periodic), saying what the method does there.
fn outside_warning(
    times: &Times,
    closed: bool,
    (key_range, domain): ((f64, f64), (f64, f64)),
    method: Method,
) -> Option<String> {
    let Times::At(times) = times else { return None };
    if closed {
        return None;
    }
    let outside: Vec<f64> = times
        .iter()
        .copied()
        .filter(|&t| t < key_range.0 || t > key_range.1)
        .collect();
    if outside.is_empty() {
        return None;
    }
    let lo = outside.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = outside.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let what = match method {
        Method::Eells | Method::Embed => format!(
            "the spline is defined on [{}, {}] and continues along the geodesic of its end \
             velocity beyond",
            num(domain.0),
            num(domain.1)
        ),
        Method::Slerp | Method::Squad => {
            format!("{} holds the end keys (zero velocity)", method.name())
        }
    };
    Some(format!(
        "{} of {} --at times outside the keys' range [{}, {}] (from {} to {}): {what}",
        outside.len(),
        times.len(),
        num(key_range.0),
        num(key_range.1),
        num(lo),
        num(hi),
    ))
}

/// The rows of the comparison: (label, method, energy).
const ROWS: [(&str, Method, Energy); 5] = [
    ("eells", Method::Eells, Energy::Eells),
    ("harmonic", Method::Eells, Energy::Harmonic),
    ("slerp", Method::Slerp, Energy::Eells),
    ("squad", Method::Squad, Energy::Eells),
    ("embed", Method::Embed, Energy::Eells),
];

fn metrics_json(m: &Metrics) -> Value {
    json!({
        "max_velocity_jump": m.max_velocity_jump,
        "max_acceleration_jump": m.max_acceleration_jump,
        "integral_squared_acceleration": m.integral_squared_acceleration,
        "mean_speed": m.mean_speed,
        "max_key_error_deg": m.max_key_error_deg,
        "extrapolation": m.extrapolation.map(|x| json!({
            "margin": x.margin,
            "deviation_deg": x.deviation_deg,
            "speed_ratio": x.speed_ratio,
        })),
    })
}

fn table(rows: &[Fitted]) -> String {
    let mut s = String::from(
        "| method | max velocity jump (rad/t) | max accel. jump (rad/t²) | ∫\\|accel\\|² | key error (°) | extrapolation deviation (°) | extrapolation speed ratio |\n|---|---|---|---|---|---|---|\n",
    );
    for f in rows {
        let (name, m) = (&f.label, &f.metrics);
        let (dev, ratio) = match m.extrapolation {
            Some(x) => (
                format!("{:.3}", x.deviation_deg),
                format!("{:.3}", x.speed_ratio),
            ),
            None => ("–".into(), "–".into()),
        };
        s += &format!(
            "| {name} | {:.4} | {:.3} | {:.1} | {:.4} | {dev} | {ratio} |\n",
            m.max_velocity_jump,
            m.max_acceleration_jump,
            m.integral_squared_acceleration,
            m.max_key_error_deg,
        );
    }
    s
}

/// The label of a fit in the comparison (and of its warnings).
fn label(method: Method, energy: Energy) -> String {
    match (method, energy) {
        (Method::Eells, Energy::Harmonic) => "harmonic".into(),
        (Method::Embed, Energy::Harmonic) => "embed (harmonic)".into(),
        (m, _) => m.name().into(),
    }
}

/// What the report says about one fit.
struct Fitted<'a> {
    label: String,
    metrics: Metrics,
    spline: Option<&'a Spline>,
    warnings: Vec<String>,
}

fn report_json(
    args: &KeyframeArgs,
    (kind, input): (&str, &InputReport),
    (chosen, domain): (&Fitted, (f64, f64)),
    settings: &Settings,
    rows: &[Fitted],
) -> String {
    let spline = chosen.spline;
    let v = json!({
        "keys": args.keys.display().to_string(),
        "input": input_json(input),
        "kind": kind,
        "motion": if args.closed { "closed" } else { "open" },
        "method": Method::from(args.method).name(),
        "energy": if args.energy == EnergyArg::Eells { "eells" } else { "harmonic" },
        "smoothing": spline.map(|s| smoothing_json(&s.smoothing())),
        "extend": if args.closed { Value::Null } else { json!(args.extend) },
        "domain": [domain.0, domain.1],
        "nodes": spline.map(|s| s.grid().axes()[0].points),
        "grid": spline.map(|s| grid_json(s.grid_report())),
        "samples": if args.at.is_some() { Value::Null } else { json!(args.samples()) },
        "at": args.at.as_ref().map(|p| p.display().to_string()),
        "frame": if args.frame == FrameArg::World { "world" } else { "body" },
        "units": "angles in rad, times in the keys' unit t (key error and extrapolation deviation in degrees)",
        "solver": spline.map(|s| s.report()).map(|r| json!({
            "iterations": r.iterations,
            "converged": r.converged(),
            "stop": r.stop.as_str(),
            "max_iterations": settings.options.max_iterations,
            "tolerance": settings.options.tolerance,
            "energy": r.energy,
            "misfit": r.misfit,
        })),
        "metrics": metrics_json(&chosen.metrics),
        "warnings": chosen.warnings,
        "comparison": rows.iter().map(|f| {
            let mut o = metrics_json(&f.metrics);
            o["method"] = json!(f.label);
            o["smoothing"] = json!(f.spline.map(|s| smoothing_json(&s.smoothing())));
            o["warnings"] = json!(f.warnings);
            o
        }).collect::<Vec<_>>(),
    });
    serde_json::to_string_pretty(&v).expect("serialises") + "\n"
}

/// What the report says about `p`, fitted with (method, energy).
fn fitted<P: KeyframePath>((method, energy): (Method, Energy), p: &P) -> Fitted<'_> {
    Fitted {
        label: label(method, energy),
        metrics: p.metrics(),
        spline: p.spline(),
        warnings: p.warnings(),
    }
}

/// The report of `rotations` or `sphere-curve`: the chosen fit (the cache's first) and one
/// comparison row per `methods` entry, fitting what the cache lacks; prints the rows' table.
fn report_text<P: KeyframePath + Clone>(
    args: &KeyframeArgs,
    command: (&str, &InputReport),
    settings: &Settings,
    cache: &mut Cache<P>,
    methods: &[(Method, Energy)],
    fit: impl Fn(Method, Energy) -> Result<P, CliError> + Copy,
) -> Result<String, CliError> {
    for &key in methods {
        cache.get(key, fit)?;
    }
    let paths = &cache.paths;
    let rows: Vec<Fitted> = methods
        .iter()
        .map(|key| {
            let (_, p) = paths.iter().find(|(k, _)| k == key).expect("fitted above");
            fitted(*key, p)
        })
        .collect();
    let (key, chosen) = &paths[0];
    let text = report_json(
        args,
        command,
        (&fitted(*key, chosen), chosen.domain()),
        settings,
        &rows,
    );
    print!("{}", table(&rows));
    Ok(text)
}

fn num(v: f64) -> String {
    format!("{v}")
}

/// Paths fitted once each, by (method, energy): the chosen one first, then whatever the
/// report and the figure need.
struct Cache<P> {
    paths: Vec<((Method, Energy), P)>,
}

impl<P: Clone> Cache<P> {
    fn get(
        &mut self,
        key: (Method, Energy),
        fit: impl Fn(Method, Energy) -> Result<P, CliError>,
    ) -> Result<P, CliError> {
        if let Some((_, p)) = self.paths.iter().find(|(k, _)| *k == key) {
            return Ok(p.clone());
        }
        let p = fit(key.0, key.1)?;
        self.paths.push((key, p.clone()));
        Ok(p)
    }

    /// Print every fit's warnings: the chosen one's as they are, the others' after their label.
    fn print_warnings(&self, warnings: impl Fn(&P) -> Vec<String>) {
        for (i, ((method, energy), p)) in self.paths.iter().enumerate() {
            let prefix = if i == 0 {
                String::new()
            } else {
                format!("{} (comparison): ", label(*method, *energy))
            };
            print_warnings(&prefix, &warnings(p));
        }
    }
}

/// Run `eells rotations`.
pub fn run_rotations(args: &KeyframeArgs) -> Result<(), CliError> {
    let weighting = args.check()?;
    let (keys, input) = read_rotation_keys(&args.keys, args.closed, args.tolerance())?;
    let keys = RotationKeys::weighted(keys).map_err(|e| CliError::new(args.keys.display(), e))?;
    let motion = args.motion();
    let settings = args.settings(weighting, args.energy());
    let fit = |method: Method, energy: Energy| -> Result<RotationPath, CliError> {
        let s = Settings { energy, ..settings };
        Ok(interpolate_rotations(&keys, motion, method, &s)?)
    };
    let chosen = (args.method.into(), args.energy());
    let mut cache = Cache { paths: Vec::new() };
    let path = cache.get(chosen, fit)?;
    let (lo, hi) = args.sample_range(path.key_range());
    let times = args.times((lo, hi))?;
    let samples = match &times {
        Times::Samples((lo, hi), n) => path.sample(*lo, *hi, *n, args.frame())?,
        Times::At(ts) => ts
            .iter()
            .map(|&t| path.at(t, args.frame()))
            .collect::<Result<_, _>>()?,
    };
    let outside = outside_warning(
        &times,
        args.closed,
        (path.key_range(), path.domain()),
        chosen.0,
    );
    let mut csv = String::from("t,w,x,y,z,wx,wy,wz,alpha\n");
    for s in samples {
        let q = s.rotation;
        let w = s.angular_velocity;
        let fields = [
            s.t,
            q.w,
            q.i,
            q.j,
            q.k,
            w.x,
            w.y,
            w.z,
            s.angular_acceleration.norm(),
        ];
        csv += &fields.map(num).join(",");
        csv.push('\n');
    }
    let mut outputs: Vec<(PathBuf, Vec<u8>)> = vec![(args.out.clone(), csv.into_bytes())];
    if let Some(report) = &args.report {
        let methods = ROWS.map(|(_, m, e)| (m, e));
        let text = report_text(
            args,
            ("rotations", &input),
            &settings,
            &mut cache,
            &methods,
            fit,
        )?;
        outputs.push((report.clone(), text.into_bytes()));
    }
    if let Some(png) = &args.figure {
        let paths = [
            ("Eells", cache.get((Method::Eells, Energy::Eells), fit)?),
            ("slerp", cache.get((Method::Slerp, Energy::Eells), fit)?),
            ("SQUAD", cache.get((Method::Squad, Energy::Eells), fit)?),
        ];
        let img = render::frames::motion_figure(&paths, keys.times(), (lo, hi), args.closed);
        outputs.push((png.clone(), png_output::encode(&img)));
    }
    print_input_warning("keys", &input);
    cache.print_warnings(RotationPath::warnings);
    print_warnings("", &Vec::from_iter(outside));
    for (p, bytes) in outputs {
        write_atomically(&p, &bytes)?;
    }
    Ok(())
}

/// Run `eells sphere-curve`.
pub fn run_sphere(args: &KeyframeArgs) -> Result<(), CliError> {
    let weighting = args.check()?;
    if args.method == MethodArg::Squad {
        return Err(CliError::new(
            "--method",
            "squad interpolates rotations; for S^2 use eells, slerp or embed",
        ));
    }
    let (keys, input) = read_sphere_keys(&args.keys, args.closed, args.tolerance())?;
    let keys = SphereKeys::weighted(keys).map_err(|e| CliError::new(args.keys.display(), e))?;
    let motion = args.motion();
    let settings = args.settings(weighting, args.energy());
    let fit = |method: Method, energy: Energy| -> Result<SpherePath, CliError> {
        let s = Settings { energy, ..settings };
        Ok(interpolate_sphere(&keys, motion, method, &s)?)
    };
    let chosen = (args.method.into(), args.energy());
    let mut cache = Cache { paths: Vec::new() };
    let path = cache.get(chosen, fit)?;
    let (lo, hi) = args.sample_range(path.key_range());
    let times = args.times((lo, hi))?;
    let samples = match &times {
        Times::Samples((lo, hi), n) => path.sample(*lo, *hi, *n, args.frame())?,
        Times::At(ts) => ts.iter().map(|&t| path.at(t)).collect::<Result<_, _>>()?,
    };
    let outside = outside_warning(
        &times,
        args.closed,
        (path.key_range(), path.domain()),
        chosen.0,
    );
    let mut csv = String::from("t,x,y,z,wx,wy,wz,alpha\n");
    for s in samples {
        let (p, w) = (s.point, s.angular_velocity);
        let fields = [s.t, p.x, p.y, p.z, w.x, w.y, w.z, s.acceleration.norm()];
        csv += &fields.map(num).join(",");
        csv.push('\n');
    }
    let mut outputs: Vec<(PathBuf, Vec<u8>)> = vec![(args.out.clone(), csv.into_bytes())];
    if let Some(report) = &args.report {
        let methods: Vec<_> = ROWS
            .iter()
            .filter(|r| r.1 != Method::Squad)
            .map(|r| (r.1, r.2))
            .collect();
        let text = report_text(
            args,
            ("sphere-curve", &input),
            &settings,
            &mut cache,
            &methods,
            fit,
        )?;
        outputs.push((report.clone(), text.into_bytes()));
    }
    if let Some(png) = &args.figure {
        let mut panels = Vec::new();
        for (title, method, energy) in [
            ("slerp", Method::Slerp, Energy::Eells),
            ("R³, projected", Method::Embed, Energy::Eells),
            ("harmonic", Method::Eells, Energy::Harmonic),
            ("Eells", Method::Eells, Energy::Eells),
        ] {
            let p = cache.get((method, energy), fit)?;
            panels.push(sphere_panel(title, &p, &keys, (lo, hi)));
        }
        let mean = keys.points().iter().sum::<nalgebra::Vector3<f64>>();
        let view = if mean.norm() > 1e-9 {
            let m = mean.normalize();
            render::sphere::SphereView {
                azimuth_deg: m.y.atan2(m.x).to_degrees(),
                elevation_deg: m.z.asin().to_degrees().max(25.0),
            }
        } else {
            render::sphere::SphereView::default()
        };
        let img = render::sphere::render_sphere_panels(&panels, &view, 360, 4);
        outputs.push((png.clone(), png_output::encode(&img)));
    }
    print_input_warning("keys", &input);
    cache.print_warnings(SpherePath::warnings);
    print_warnings("", &Vec::from_iter(outside));
    for (p, bytes) in outputs {
        write_atomically(&p, &bytes)?;
    }
    Ok(())
}

/// One panel of the S² figure: the curve over its domain, samples over the sampled range, the
/// keys and where the curve is at the key times.
fn sphere_panel(
    title: &str,
    p: &SpherePath,
    keys: &SphereKeys,
    (lo, hi): (f64, f64),
) -> render::sphere::SpherePanel {
    let (a, b) = p.domain();
    // finite times: the evaluator cannot fail
    let at = |t: f64| {
        let v = p.point(t).expect("a finite time");
        [v.x, v.y, v.z]
    };
    let k = 20;
    render::sphere::SpherePanel {
        title: title.into(),
        curve: (0..=400)
            .map(|i| at(a + (b - a) * i as f64 / 400.0))
            .collect(),
        samples: (0..=k)
            .map(|i| at(lo + (hi - lo) * i as f64 / k as f64))
            .collect(),
        fitted: keys.times().iter().map(|&t| at(t)).collect(),
        markers: keys.points().iter().map(|v| [v.x, v.y, v.z]).collect(),
        labels: keys.times().iter().map(|t| format!("{t}")).collect(),
    }
}
