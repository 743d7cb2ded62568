//! `eells ik --out DIR [--trajectory FILE.csv] [--postures FILE.csv] [--links L1,L2,…]`:
//! learning task-space tracking, Sec. 4.2 and Fig. 3 of the paper.
//!
//! Fits the posture model q_pred (Eells spline into the torus) and, for comparison, a
//! thin-plate spline on the raw angles; follows the desired tip path with the posture
//! controller of eq. (8) and with resolved motion rate control; writes `DIR/report.json`
//! and the figures `fig3d.png`, `fig3e.png`, `fig3fg.png`, `fig3h.png`. The splines weigh the
//! postures by `--weight C` (default [`posture::POSTURE_WEIGHT`]/R², R the arm's reach) or a
//! `--smoothing`; their warnings are printed as `warning: …` lines on stderr.
//!
//! CSV files: comma-separated numbers by the rules of [`crate::csv_input`]; the header is
//! optional (a first record without any number is taken as one). Errors name the file and
//! the 1-based line number: `error: path.csv: row 7: …`.
//!
//! Nothing is written unless everything succeeded (all figures are rendered in memory first).

use std::path::{Path, PathBuf};

use eells_apps::robotics::control::{self, Controller, PostureGains, PostureLaw, RmrcGains, Run};
use eells_apps::robotics::posture::{
    self, AngleSpace, PostureExample, PostureModel, PostureOptions,
};
use eells_apps::robotics::self_motion::SelfMotion;
use eells_apps::robotics::{torus_distance, PlanarChain};
use image::RgbImage;
use serde_json::{json, Value};

use super::smoothing_args::{self, print_warnings, smoothing_json};
use super::stop_args::StopArgs;
use super::{write_atomically, CliError};
use crate::csv_input::{self, Header, Record};
use crate::ik_figures;
use crate::png_output;

/// Steps of the default path.
pub const DEFAULT_STEPS: usize = 400;

/// `--law`: the posture controller's law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LawArg {
    /// The pull towards q_pred in the Jacobian's null space, routed along the self-motion.
    NullSpace,
    /// Eq. (8) as printed.
    Eq8,
}

/// Arguments of `eells ik`.
#[derive(Debug, Clone, clap::Args)]
pub struct IkArgs {
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Desired tip path: CSV rows `x,y`, one per time step (default: the 400-step arc of
    /// Fig. 3e from the right of the base over the top to the left).
    #[arg(long, value_name = "FILE.csv")]
    pub trajectory: Option<PathBuf>,
    /// Training postures: CSV rows `x,y,q1,…,qn` (radians; default: the 15 of Fig. 3c).
    #[arg(long, value_name = "FILE.csv")]
    pub postures: Option<PathBuf>,
    /// Link lengths of your own planar arm, comma separated (default: the planar PA-10,
    /// 0.45,0.35,0.2 with the elbow limited to ±2.5 rad). A custom arm has no joint limits.
    #[arg(long, value_name = "L1,L2,...", value_delimiter = ',', num_args = 1..)]
    pub links: Option<Vec<f64>>,
    /// The posture controller's law: `null-space` (default: the tip tracks as with RMRC and
    /// the pull towards q_pred acts in the Jacobian's null space, routed the short way along
    /// the arm's self-motion to the posture nearest q_pred; --lambda1/--lambda2 are unused)
    /// or `eq8` (eq. (8) as printed: λ1 and λ2 weigh the pull against tracking).
    #[arg(long, value_enum, default_value = "null-space")]
    pub law: LawArg,
    /// Feedback gain κ of both controllers (per step, in (0, 1]).
    #[arg(long, value_name = "K", allow_negative_numbers = true, default_value_t = PostureGains::default().kappa)]
    pub kappa: f64,
    /// λ1 of eq. (7), `--law eq8` only: weight of small steps [default: 0.01].
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda1: Option<f64>,
    /// λ2 of eq. (7), `--law eq8` only: weight of the distance to q_pred [default: 0.01].
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub lambda2: Option<f64>,
    /// Longest pull towards q_pred per step (radians).
    #[arg(long, value_name = "RAD", allow_negative_numbers = true, default_value_t = PostureGains::default().max_pull)]
    pub max_pull: f64,
    /// Raw data weight C of eq. (3) of the posture splines (positive; default 1e4/R², R the
    /// arm's reach).
    #[arg(long, value_name = "C", value_parser = super::colorize::parse_positive,
          allow_negative_numbers = true)]
    pub weight: Option<f64>,
    /// How closely the posture splines follow the postures, instead of --weight:
    /// `interpolate`, `auto` (λ by generalised cross-validation) or a scale-free λ > 0.
    #[arg(long, value_name = "interpolate|auto|λ", allow_negative_numbers = true)]
    pub smoothing: Option<String>,
    /// The stops of the posture spline's solver (report: `posture_model.stop`).
    #[command(flatten)]
    pub stops: StopArgs,
}

/// What the figures say about the data.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The arm's name, e.g. "planar PA-10" or "2-link arm".
    pub arm: String,
    /// Whether this is the paper's setup: default arm, training postures and path.
    pub paper: bool,
}

/// Everything computed by `eells ik`.
pub struct Outcome {
    /// The setup, for the figures.
    pub setup: Setup,
    /// The arm.
    pub arm: PlanarChain,
    /// q_pred (torus).
    pub model: PostureModel,
    /// The raw-angle thin-plate spline.
    pub raw: PostureModel,
    /// The posture controller's run.
    pub posture: Run,
    /// The RMRC run.
    pub rmrc: Run,
    /// The report.
    pub report: Value,
}

/// Run `eells ik`.
pub fn run(args: &IkArgs) -> Result<(), CliError> {
    let arm = match &args.links {
        None => PlanarChain::pa10_planar(),
        Some(l) => PlanarChain::new(l.clone()).map_err(|e| cli_field(e, "--links"))?,
    };
    let mut options = PostureOptions::for_chain(&arm);
    options.solver = args.stops.apply(options.solver);
    options.weighting =
        smoothing_args::weighting(args.weight, args.smoothing.as_deref(), options.weighting)?;
    let examples = training_examples(args, &arm, &options)?;
    let (path, source) = desired_path(args, &arm, &options)?;
    let gains = checked_gains(args)?;
    if gains.law == PostureLaw::NullSpace && (args.lambda1.is_some() || args.lambda2.is_some()) {
        eprintln!("warning: --lambda1 and --lambda2 have no effect with --law null-space");
    }
    if gains.law == PostureLaw::NullSpace && arm.joints() != 3 {
        eprintln!(
            "warning: --law null-space routes along the self-motion only for 3-joint arms; this {}-joint arm pulls towards q_pred by descent and may stay on another bend (--law eq8 follows q_pred at the cost of tracking)",
            arm.joints()
        );
    }
    let setup = Setup {
        arm: match args.links {
            None => "planar PA-10".into(),
            Some(_) => format!("{}-link arm", arm.joints()),
        },
        paper: args.links.is_none() && args.postures.is_none() && args.trajectory.is_none(),
    };
    let outcome = compute(arm, &examples, &options, &path, (&source, setup), gains)?;
    print_warnings("", &outcome.model.spline().warnings());
    print_warnings(
        "raw angles (comparison): ",
        &outcome.raw.spline().warnings(),
    );
    let (json_path, figures) = write_outputs(&args.out, &outcome)?;
    print_summary(&outcome.report, &json_path, &figures);
    Ok(())
}

/// `--postures`, or the default training postures if at least three exist for this arm.
fn training_examples(
    args: &IkArgs,
    arm: &PlanarChain,
    options: &PostureOptions,
) -> Result<Vec<PostureExample>, CliError> {
    match &args.postures {
        None => {
            let ex = posture::training_postures(arm);
            if ex.len() < 3 {
                return Err(CliError::new(
                    "--links",
                    format!(
                        "only {} of the 15 default training postures exist for this arm; give --postures",
                        ex.len()
                    ),
                ));
            }
            Ok(ex)
        }
        Some(p) => read_postures(p, arm, options),
    }
}

/// `--trajectory`, or the default path if this arm reaches all of it; and how the report
/// names its source.
fn desired_path(
    args: &IkArgs,
    arm: &PlanarChain,
    options: &PostureOptions,
) -> Result<(Vec<[f64; 2]>, String), CliError> {
    match &args.trajectory {
        None => {
            let path = control::default_path(arm, DEFAULT_STEPS);
            if let Some(k) = path.iter().position(|&p| !arm.reachable(p)) {
                return Err(CliError::new(
                    "--links",
                    format!("the default path leaves this arm's workspace at step {k}; give --trajectory"),
                ));
            }
            Ok((path, "default".to_string()))
        }
        Some(p) => Ok((read_trajectory(p, arm, options)?, p.display().to_string())),
    }
}

/// The posture controller's gains, each checked against its range (κ in (0, 1], λ ≥ 0,
/// positive pull).
fn checked_gains(args: &IkArgs) -> Result<PostureGains, CliError> {
    let gains = PostureGains {
        law: match args.law {
            LawArg::NullSpace => PostureLaw::NullSpace,
            LawArg::Eq8 => PostureLaw::Eq8,
        },
        kappa: args.kappa,
        lambda1: args.lambda1.unwrap_or(PostureGains::default().lambda1),
        lambda2: args.lambda2.unwrap_or(PostureGains::default().lambda2),
        max_pull: args.max_pull,
        ..PostureGains::default()
    };
    for (flag, v, ok) in [
        (
            "--kappa",
            gains.kappa,
            gains.kappa > 0.0 && gains.kappa <= 1.0,
        ),
        ("--lambda1", gains.lambda1, gains.lambda1 >= 0.0),
        ("--lambda2", gains.lambda2, gains.lambda2 >= 0.0),
        ("--max-pull", gains.max_pull, gains.max_pull > 0.0),
    ] {
        if !(v.is_finite() && ok) {
            let want = if flag == "--kappa" {
                "in (0, 1]"
            } else if flag == "--max-pull" {
                "positive"
            } else {
                "non-negative"
            };
            return Err(CliError::new(flag, format!("must be {want}, got {v}")));
        }
    }
    Ok(gains)
}

/// Render every figure, then write `report.json` and the figures into `out`. Returns the
/// report's path and the figures (their names first).
fn write_outputs(
    out: &Path,
    outcome: &Outcome,
) -> Result<(PathBuf, Vec<(String, RgbImage)>), CliError> {
    // render everything before writing anything
    let figures = ik_figures::render_all(outcome);
    let out_name = out.display().to_string();
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::new(&out_name, format!("cannot create directory: {e}")))?;
    let report = serde_json::to_string_pretty(&outcome.report).expect("report serialises");
    let json_path = out.join("report.json");
    write_atomically(&json_path, (report + "\n").as_bytes())?;
    for (name, img) in &figures {
        png_output::write(&out.join(name), img)?;
    }
    Ok((json_path, figures))
}

/// Both controllers' tracking errors and distances to q_pred, and what was written.
fn print_summary(report: &Value, json_path: &Path, figures: &[(String, RgbImage)]) {
    let r = &report["controllers"];
    let law = match r["posture"]["settings"]["law"].as_str() {
        Some("null-space") => "null-space law",
        _ => "eq. 8",
    };
    println!(
        "posture controller ({law}): RMS tracking error {:.2e}, mean distance to q_pred {:.3} rad",
        r["posture"]["rms_tracking_error"]
            .as_f64()
            .unwrap_or(f64::NAN),
        r["posture"]["distance_to_q_pred"]["mean"]
            .as_f64()
            .unwrap_or(f64::NAN)
    );
    println!(
        "RMRC with null-space pull:  RMS tracking error {:.2e}, mean distance to q_pred {:.3} rad",
        r["rmrc"]["rms_tracking_error"].as_f64().unwrap_or(f64::NAN),
        r["rmrc"]["distance_to_q_pred"]["mean"]
            .as_f64()
            .unwrap_or(f64::NAN)
    );
    println!(
        "wrote {} and {}",
        json_path.display(),
        figures
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
}

fn cli_field(e: eells::Error, flag: &str) -> CliError {
    match e {
        eells::Error::Invalid { field, message } => {
            let field = field.to_string().replacen("links", flag, 1);
            CliError::new(field, message)
        }
        other => other.into(),
    }
}

/// Fit both splines, run both controllers, measure.
pub fn compute(
    arm: PlanarChain,
    examples: &[PostureExample],
    options: &PostureOptions,
    path: &[[f64; 2]],
    (source, setup): (&str, Setup),
    gains: PostureGains,
) -> Result<Outcome, CliError> {
    let model = PostureModel::fit(&arm, examples, options)?;
    let raw = PostureModel::fit_in(&arm, examples, options, AngleSpace::Raw)?;
    let q0 = control::reach(&arm, &model.predict(path[0])?, path[0])?;
    let rmrc_gains = RmrcGains {
        kappa: gains.kappa,
        ..RmrcGains::with_rest(q0.clone())
    };
    let posture_run = control::simulate(
        &arm,
        &Controller::Posture {
            model: &model,
            gains,
        },
        path,
        &q0,
    )?;
    let rmrc_run = control::simulate(&arm, &Controller::Rmrc(rmrc_gains.clone()), path, &q0)?;

    let training_error = examples
        .iter()
        .map(|e| Ok(torus_distance(&model.predict(e.x)?, &e.q)))
        .collect::<Result<Vec<_>, eells::Error>>()?
        .into_iter()
        .fold(0.0, f64::max);
    let sr = model.spline().report();
    let (lo, hi) = model.domain();
    let first_joint_gap = path
        .iter()
        .map(|&x| {
            let (a, b) = (model.predict(x)?, raw.predict(x)?);
            Ok(torus_distance(&a[..1], &b[..1]))
        })
        .collect::<Result<Vec<_>, eells::Error>>()?
        .into_iter()
        .fold(0.0, f64::max);
    let tip_error = |m: &PostureModel| -> Result<f64, eells::Error> {
        let mut worst = 0.0f64;
        for &x in path {
            let t = arm.forward(&m.predict(x)?);
            worst = worst.max((t[0] - x[0]).hypot(t[1] - x[1]));
        }
        Ok(worst)
    };
    let floor = distance_floor(&arm, &model, path)?;
    let report = json!({
        "arm": {
            "links": arm.links(),
            "joint_limits_rad": arm.limits().iter().map(|l| match l {
                None => Value::Null,
                Some((a, b)) => json!([a, b]),
            }).collect::<Vec<_>>(),
        },
        "posture_model": {
            "manifold": format!("torus (S^1)^{}", arm.joints()),
            "domain": { "lo": lo, "hi": hi },
            "nodes": options.nodes,
            "smoothing": smoothing_json(&model.spline().smoothing()),
            "warnings": model.spline().warnings(),
            "examples": examples.len(),
            "max_training_posture_error_rad": training_error,
            "solver_iterations": sr.iterations,
            "converged": sr.converged(),
            "stop": sr.stop.as_str(),
            "max_iterations": options.solver.max_iterations,
            "tolerance": options.solver.tolerance,
        },
        "path": {
            "source": source,
            "steps": path.len(),
            "distance_floor_rad": floor,
        },
        "controllers": {
            "posture": controller_report(&posture_run, &model, &arm, json!({
                "law": gains.law.name(),
                "formula": match gains.law {
                    PostureLaw::NullSpace => "dq = J+ (dx_d + kappa (x_d - x)) + (I - J+ J) D, J+ = J^T (J J^T + mu2 I)^-1, then 2 Gauss-Newton corrections of the tip to x + dx_d + kappa (x_d - x); D = log_q a shortened to max_pull, a = q_pred(x_d), or (3-joint arms) the point max_pull along the shortest way on the sampled self-motion of x_d to the posture nearest q_pred where that way is longer than max_pull",
                    PostureLaw::Eq8 => "eq. (8): (J^T J + (lambda1 + lambda2) I) dq = J^T (dx_d + kappa (x_d - x)) + lambda2 D, D = log_q q_pred(x_d) shortened to max_pull",
                },
                "pull": match (gains.law, arm.joints()) {
                    (PostureLaw::NullSpace, 3) => "routed along the self-motion",
                    (PostureLaw::NullSpace, _) => "descent (self-motion routing needs 3 joints)",
                    (PostureLaw::Eq8, _) => "weighted against tracking",
                },
                "kappa": gains.kappa,
                "lambda1": (gains.law == PostureLaw::Eq8).then_some(gains.lambda1),
                "lambda2": (gains.law == PostureLaw::Eq8).then_some(gains.lambda2),
                "max_pull_rad": gains.max_pull, "mu2": gains.damping,
            }))?,
            "rmrc": controller_report(&rmrc_run, &model, &arm, json!({
                "law": "dq = J+ (dx_d + kappa (x_d - x)) + alpha (I - J+ J) log_q q_rest, J+ = J^T (J J^T + mu2 I)^-1, q_rest = start posture",
                "kappa": rmrc_gains.kappa, "alpha": rmrc_gains.null_gain, "mu2": rmrc_gains.damping,
            }))?,
        },
        "raw_angle_spline": {
            "description": "thin-plate spline on raw angles (euclidean R^n), same data, grid and weighting",
            "smoothing": smoothing_json(&raw.spline().smoothing()),
            "warnings": raw.spline().warnings(),
            "max_first_joint_gap_to_eells_along_path_rad": first_joint_gap,
            "max_tip_error_of_q_pred_along_path": {
                "eells": tip_error(&model)?,
                "raw_angles": tip_error(&raw)?,
            },
        },
    });
    Ok(Outcome {
        setup,
        arm,
        model,
        raw,
        posture: posture_run,
        rmrc: rmrc_run,
        report,
    })
}

/// Per step, the distance from q_pred(x_d) to the nearest posture whose tip is x_d (sampled
/// self-motion, three-joint arms only, else null): a lower bound on the distance to q_pred of
/// any controller that tracks x_d exactly. Mean and max.
fn distance_floor(
    arm: &PlanarChain,
    model: &PostureModel,
    path: &[[f64; 2]],
) -> Result<Value, CliError> {
    let mut floor = Vec::with_capacity(path.len());
    for &x in path {
        match SelfMotion::sample(arm, x) {
            Some(m) => floor.push(m.distance(&model.predict(x)?)),
            None => return Ok(Value::Null),
        }
    }
    Ok(stats(&floor))
}

/// Range [min, max] of joint `j` over the examples on the same side (sign of x) as `x`.
pub fn training_band(model: &PostureModel, x: [f64; 2], j: usize) -> Option<(f64, f64)> {
    let side = x[0] > 0.0;
    model
        .examples()
        .iter()
        .filter(|e| (e.x[0] > 0.0) == side)
        .map(|e| eells_apps::robotics::wrap(e.q[j]))
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((f64::min(a, v), f64::max(b, v))),
        })
}

fn stats(v: &[f64]) -> Value {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let max = v.iter().cloned().fold(0.0, f64::max);
    json!({ "mean": mean, "max": max })
}

fn controller_report(
    run: &Run,
    model: &PostureModel,
    arm: &PlanarChain,
    settings: Value,
) -> Result<Value, CliError> {
    let errors = run.tracking_errors();
    // fraction of steps with every joint after the first inside the training band of its side
    let n = arm.joints();
    let inside = run
        .q
        .iter()
        .zip(&run.desired)
        .filter(|(q, &x)| {
            (1..n).all(|j| {
                training_band(model, x, j)
                    .map(|(a, b)| q[j] >= a - 1e-9 && q[j] <= b + 1e-9)
                    .unwrap_or(false)
            })
        })
        .count() as f64
        / run.q.len() as f64;
    let limits = run
        .limit_violations(arm)
        .into_iter()
        .enumerate()
        .filter(|(j, _)| arm.limits()[*j].is_some())
        .map(|(j, (steps, excess))| json!({ "joint": j + 1, "steps": steps, "max_excess_rad": excess }))
        .collect::<Vec<_>>();
    Ok(json!({
        "settings": settings,
        "rms_tracking_error": run.rms_tracking_error(),
        "max_tracking_error": errors.iter().cloned().fold(0.0, f64::max),
        "distance_to_q_pred": stats(&run.distances_to_prediction(model)?),
        "distance_to_nearest_training_posture": stats(&run.distances_to_examples(model)),
        "fraction_of_steps_inside_training_bands": inside,
        "joint_limit_violations": limits,
    }))
}

/// A first record none of whose fields is a number is the header.
fn is_header(fields: &[String]) -> bool {
    !fields.iter().any(|f| csv_input::is_number(f))
}

/// The data records of the CSV text of file `name` (header optional, see [`is_header`]).
fn parse_csv(text: &str, name: &str) -> Result<Vec<Record>, CliError> {
    let rows = csv_input::parse(text, Header::Optional(is_header)).rows;
    if rows.is_empty() {
        return Err(CliError::new(name, "no data rows"));
    }
    Ok(rows)
}

/// `name: row LINE`, the location prefix of this file's errors.
fn row_at(name: &str, record: &Record) -> String {
    format!("{name}: row {}", record.line)
}

fn parse_row(name: &str, record: &Record, columns: &[String]) -> Result<Vec<f64>, CliError> {
    let at = row_at(name, record);
    let fields = &record.fields;
    if fields.len() != columns.len() {
        return Err(CliError::new(
            &at,
            format!(
                "expected {} columns ({}), got {}",
                columns.len(),
                columns.join(", "),
                fields.len()
            ),
        ));
    }
    fields
        .iter()
        .zip(columns)
        .map(|(f, c)| match f.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(CliError::new(
                format!("{at}: column {c}"),
                format!("{} is not a finite number", super::quote(f)),
            )),
        })
        .collect()
}

fn check_position(
    at: &str,
    p: [f64; 2],
    arm: &PlanarChain,
    options: &PostureOptions,
) -> Result<(), CliError> {
    if p[0] < options.lo[0] || p[0] > options.hi[0] || p[1] < options.lo[1] || p[1] > options.hi[1]
    {
        return Err(CliError::new(
            at,
            format!(
                "({}, {}) is outside the task-space rectangle [{}, {}] x [{}, {}]",
                super::show(p[0]),
                super::show(p[1]),
                options.lo[0],
                options.hi[0],
                options.lo[1],
                options.hi[1]
            ),
        ));
    }
    if !arm.reachable(p) {
        return Err(CliError::new(
            at,
            format!(
                "({}, {}) is out of reach (distance {:.4} from the base, reach {})",
                super::show(p[0]),
                super::show(p[1]),
                p[0].hypot(p[1]),
                arm.reach()
            ),
        ));
    }
    Ok(())
}

/// Read a desired path from the file `path` (see [`parse_trajectory`]).
pub fn read_trajectory(
    path: &Path,
    arm: &PlanarChain,
    options: &PostureOptions,
) -> Result<Vec<[f64; 2]>, CliError> {
    parse_trajectory(
        &csv_input::read_text(path)?,
        &path.display().to_string(),
        arm,
        options,
    )
}

/// Read training postures from the file `path` (see [`parse_postures`]).
pub fn read_postures(
    path: &Path,
    arm: &PlanarChain,
    options: &PostureOptions,
) -> Result<Vec<PostureExample>, CliError> {
    parse_postures(
        &csv_input::read_text(path)?,
        &path.display().to_string(),
        arm,
        options,
    )
}

/// A desired path from CSV text: rows `x,y`, at least two, every point reachable.
pub fn parse_trajectory(
    text: &str,
    name: &str,
    arm: &PlanarChain,
    options: &PostureOptions,
) -> Result<Vec<[f64; 2]>, CliError> {
    let columns = ["x".to_string(), "y".to_string()];
    let rows = parse_csv(text, name)?;
    if rows.len() < 2 {
        return Err(CliError::new(name, "needs at least two rows (x, y)"));
    }
    rows.iter()
        .map(|record| {
            let v = parse_row(name, record, &columns)?;
            let p = [v[0], v[1]];
            check_position(&row_at(name, record), p, arm, options)?;
            Ok(p)
        })
        .collect()
}

/// Training postures from CSV text: rows `x,y,q1,…,qn`.
pub fn parse_postures(
    text: &str,
    name: &str,
    arm: &PlanarChain,
    options: &PostureOptions,
) -> Result<Vec<PostureExample>, CliError> {
    let mut columns = vec!["x".to_string(), "y".to_string()];
    columns.extend((1..=arm.joints()).map(|j| format!("q{j}")));
    parse_csv(text, name)?
        .iter()
        .map(|record| {
            let v = parse_row(name, record, &columns)?;
            let x = [v[0], v[1]];
            check_position(&row_at(name, record), x, arm, options)?;
            Ok(PostureExample {
                x,
                q: v[2..].to_vec(),
            })
        })
        .collect()
}
