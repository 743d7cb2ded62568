//! `eells rotations KEYS.csv` and `eells sphere-curve POINTS.csv`: keyframe interpolation
//! on SO(3) and S² with the baselines side by side (library: `eells_apps::rotations`).
//!
//! Output CSV (`--out`): `t,w,x,y,z,wx,wy,wz,alpha` for rotations (quaternion with continuous
//! sign along the samples), `t,x,y,z,wx,wy,wz,alpha` for S² curves; ω = (wx, wy, wz) is the
//! angular velocity in rad per unit t (world frame unless `--frame body`; on S² ω = x × ẋ) and
//! alpha the magnitude of the angular (covariant) acceleration in rad per unit t². Samples:
//! N points from the first to the last key (open) or t = k/N, k < N (closed).
//!
//! `--report REPORT.json` writes the settings, the chosen method's metrics and a comparison
//! of every method on the same keys, and prints that comparison as a Markdown table.
//! `--figure PNG` draws the motion (rotations: frames of a body plus the angular speed of
//! Eells, slerp and SQUAD; S²: one sphere panel per method). All files are written only
//! after everything has been computed, each atomically.

use std::path::PathBuf;

use eells::Energy;
use eells_apps::rotations::{
    interpolate_rotations, interpolate_sphere, Frame, Method, Metrics, Motion, RotationKeys,
    RotationPath, Settings, SphereKeys, SpherePath,
};
use serde_json::{json, Value};

use super::keys_csv::{read_rotation_keys, read_sphere_keys};
use super::stop_args::StopArgs;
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
    /// Number of output samples.
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub samples: usize,
    /// Data weight C (positive; default 1e6: interpolation).
    #[arg(long, value_name = "C", value_parser = parse_weight, allow_negative_numbers = true)]
    pub weight: Option<f64>,
    /// Energy of the spline methods (eells, embed).
    #[arg(long, value_enum, default_value = "eells")]
    pub energy: EnergyArg,
    /// Interpolation method.
    #[arg(long, value_enum, default_value = "eells")]
    pub method: MethodArg,
    /// Frame of the angular velocity columns.
    #[arg(long, value_enum, default_value = "world")]
    pub frame: FrameArg,
    /// Grid nodes of the spline methods.
    #[arg(long, value_name = "N", default_value_t = eells_apps::rotations::DEFAULT_NODES)]
    pub nodes: usize,
    /// Write a JSON summary comparing all methods (and print it as a table).
    #[arg(long, value_name = "REPORT.json")]
    pub report: Option<PathBuf>,
    /// Draw the motion (PNG).
    #[arg(long, value_name = "PNG")]
    pub figure: Option<PathBuf>,
    /// The solver's stops (spline methods; the report's `solver.stop` says which applied).
    #[command(flatten)]
    pub stops: StopArgs,
}

fn parse_weight(s: &str) -> Result<f64, String> {
    let c: f64 = s.trim().parse().map_err(|e| format!("{e}"))?;
    if c.is_finite() && c > 0.0 {
        Ok(c)
    } else {
        Err("must be a positive finite number".into())
    }
}

impl KeyframeArgs {
    fn settings(&self, energy: Energy) -> Settings {
        Settings {
            energy,
            weight: self
                .weight
                .unwrap_or(eells_apps::rotations::DEFAULT_KEY_WEIGHT),
            nodes: self.nodes,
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
    fn frame(&self) -> Frame {
        match self.frame {
            FrameArg::World => Frame::World,
            FrameArg::Body => Frame::Body,
        }
    }
    fn check(&self) -> Result<(), CliError> {
        let min = if self.closed { 3 } else { 2 };
        if self.samples < min || self.samples > 10_000_000 {
            return Err(CliError::new(
                "--samples",
                format!("must be between {min} and 10000000, got {}", self.samples),
            ));
        }
        Ok(())
    }
    fn sample_range(&self, key_range: (f64, f64)) -> (f64, f64) {
        if self.closed {
            (0.0, 1.0)
        } else {
            key_range
        }
    }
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

fn table(rows: &[(String, Metrics)]) -> String {
    let mut s = String::from(
        "| method | max velocity jump (rad/t) | max accel. jump (rad/t²) | ∫\\|accel\\|² | key error (°) | extrapolation deviation (°) | extrapolation speed ratio |\n|---|---|---|---|---|---|---|\n",
    );
    for (name, m) in rows {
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

fn report_json(
    args: &KeyframeArgs,
    kind: &str,
    chosen: &Metrics,
    solver: Option<&eells::SolveReport>,
    rows: &[(String, Metrics)],
) -> String {
    let v = json!({
        "keys": args.keys.display().to_string(),
        "kind": kind,
        "motion": if args.closed { "closed" } else { "open" },
        "method": Method::from(args.method).name(),
        "energy": if args.energy == EnergyArg::Eells { "eells" } else { "harmonic" },
        "weight": args.weight.unwrap_or(eells_apps::rotations::DEFAULT_KEY_WEIGHT),
        "nodes": args.nodes,
        "samples": args.samples,
        "frame": if args.frame == FrameArg::World { "world" } else { "body" },
        "units": "angles in rad, times in the keys' unit t (key error and extrapolation deviation in degrees)",
        "solver": solver.map(|r| json!({
            "iterations": r.iterations,
            "converged": r.converged(),
            "stop": r.stop.as_str(),
            "max_iterations": args.settings(Energy::Eells).options.max_iterations,
            "tolerance": args.settings(Energy::Eells).options.tolerance,
            "energy": r.energy,
            "misfit": r.misfit,
        })),
        "metrics": metrics_json(chosen),
        "comparison": rows.iter().map(|(name, m)| {
            let mut o = metrics_json(m);
            o["method"] = json!(name);
            o
        }).collect::<Vec<_>>(),
    });
    serde_json::to_string_pretty(&v).expect("serialises") + "\n"
}

fn num(v: f64) -> String {
    format!("{v}")
}

/// Run `eells rotations`.
pub fn run_rotations(args: &KeyframeArgs) -> Result<(), CliError> {
    args.check()?;
    let keys = RotationKeys::new(read_rotation_keys(&args.keys, args.closed)?)
        .map_err(|e| CliError::new(args.keys.display(), e))?;
    let motion = args.motion();
    let fit = |method: Method, energy: Energy| -> Result<RotationPath, CliError> {
        Ok(interpolate_rotations(
            &keys,
            motion,
            method,
            &args.settings(energy),
        )?)
    };
    let path = fit(args.method.into(), args.energy())?;
    let (lo, hi) = args.sample_range(path.key_range());
    let mut csv = String::from("t,w,x,y,z,wx,wy,wz,alpha\n");
    for s in path.sample(lo, hi, args.samples, args.frame()) {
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
            s.angular_acceleration,
        ];
        csv += &fields.map(num).join(",");
        csv.push('\n');
    }
    let mut outputs: Vec<(PathBuf, Vec<u8>)> = vec![(args.out.clone(), csv.into_bytes())];
    if let Some(report) = &args.report {
        let mut rows = Vec::new();
        for (name, method, energy) in ROWS {
            rows.push((name.to_string(), fit(method, energy)?.metrics()));
        }
        let text = report_json(
            args,
            "rotations",
            &path.metrics(),
            path.solve_report(),
            &rows,
        );
        outputs.push((report.clone(), text.into_bytes()));
        print!("{}", table(&rows));
    }
    if let Some(png) = &args.figure {
        let paths = [
            ("Eells", fit(Method::Eells, Energy::Eells)?),
            ("slerp", fit(Method::Slerp, Energy::Eells)?),
            ("SQUAD", fit(Method::Squad, Energy::Eells)?),
        ];
        let img = render::frames::motion_figure(&paths, keys.times(), (lo, hi), args.closed);
        outputs.push((png.clone(), png_output::encode(&img)));
    }
    for (p, bytes) in outputs {
        write_atomically(&p, &bytes)?;
    }
    Ok(())
}

/// Run `eells sphere-curve`.
pub fn run_sphere(args: &KeyframeArgs) -> Result<(), CliError> {
    args.check()?;
    if args.method == MethodArg::Squad {
        return Err(CliError::new(
            "--method",
            "squad interpolates rotations; for S^2 use eells, slerp or embed",
        ));
    }
    let keys = SphereKeys::new(read_sphere_keys(&args.keys, args.closed)?)
        .map_err(|e| CliError::new(args.keys.display(), e))?;
    let motion = args.motion();
    let fit = |method: Method, energy: Energy| -> Result<SpherePath, CliError> {
        Ok(interpolate_sphere(
            &keys,
            motion,
            method,
            &args.settings(energy),
        )?)
    };
    let path = fit(args.method.into(), args.energy())?;
    let (lo, hi) = args.sample_range(path.key_range());
    let mut csv = String::from("t,x,y,z,wx,wy,wz,alpha\n");
    for s in path.sample(lo, hi, args.samples, args.frame()) {
        let (p, w) = (s.point, s.angular_velocity);
        let fields = [s.t, p.x, p.y, p.z, w.x, w.y, w.z, s.angular_acceleration];
        csv += &fields.map(num).join(",");
        csv.push('\n');
    }
    let mut outputs: Vec<(PathBuf, Vec<u8>)> = vec![(args.out.clone(), csv.into_bytes())];
    if let Some(report) = &args.report {
        let mut rows = Vec::new();
        for (name, method, energy) in ROWS {
            if method != Method::Squad {
                rows.push((name.to_string(), fit(method, energy)?.metrics()));
            }
        }
        let text = report_json(
            args,
            "sphere-curve",
            &path.metrics(),
            path.solve_report(),
            &rows,
        );
        outputs.push((report.clone(), text.into_bytes()));
        print!("{}", table(&rows));
    }
    if let Some(png) = &args.figure {
        let mut panels = Vec::new();
        for (title, method, energy) in [
            ("slerp", Method::Slerp, Energy::Eells),
            ("R³, projected", Method::Embed, Energy::Eells),
            ("harmonic", Method::Eells, Energy::Harmonic),
            ("Eells", Method::Eells, Energy::Eells),
        ] {
            let p = fit(method, energy)?;
            let (a, b) = p.domain();
            let at = |t: f64| {
                let v = p.point(t);
                [v.x, v.y, v.z]
            };
            let k = 20;
            panels.push(render::sphere::SpherePanel {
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
            });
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
    for (p, bytes) in outputs {
        write_atomically(&p, &bytes)?;
    }
    Ok(())
}
