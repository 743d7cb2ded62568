//! PROBLEM.json → a validated [`eells::Problem`] plus evaluation points.
//!
//! The file is parsed into a [`serde_json::Value`] first and then walked by hand, so every
//! error names the offending field with a JSON path (`domain.lo[1]`, `data[2].y`, `eval[3]`)
//! and reads `path: what is wrong`. The domain and the manifold are read into the library's
//! specs ([`eells::spec`]), which name the kinds, check them against the limits and build
//! them; checks the library does itself (grid sizes, data values, sample weights, the weight
//! C and the smoothing, and that not both of those are given) are left to it, and its
//! messages are passed through under their JSON paths. This module only adds what the
//! library cannot know: the shape of the JSON, and unknown and missing fields.

use std::path::{Path, PathBuf};

use eells::error::Field;
use eells::spec::{
    field, per_axis, DomainKind, DomainSpec, ManifoldKind, ManifoldSpec, MetricSpec, SurfaceModel,
    MIN_INTERVAL_POINTS, MIN_PERIODIC_POINTS,
};
use eells::{
    Differences, Energy, Error, Grid, Init, InputTolerance, Metric, Problem, Sample, Smoothing,
    SolverOptions,
};
use serde_json::{Map, Value};

use crate::commands::quote;

/// A problem file, checked.
#[derive(Debug, Clone)]
pub struct ProblemFile {
    /// Domain, manifold, energy, weight or smoothing, and data (solver options not yet
    /// applied); [`Problem::grid_from_data`] is set when the domain gives no `points`.
    pub problem: Problem,
    /// Whether the node counts are left to the fit ([`Problem::grid_from_data`]): the
    /// problem's grid then has the domain's bounds and the fewest nodes allowed, a placeholder.
    pub grid_from_data: bool,
    /// Solver settings from the optional `"solver"` object (defaults otherwise).
    pub options: SolverOptions,
    /// Query points, each already checked to lie in the domain.
    pub eval: Vec<Vec<f64>>,
    /// `"derivatives"`: the order (0, 1 or 2) of the partial derivatives wanted at the query
    /// points (0 when absent).
    pub derivatives: usize,
}

type Result<T> = std::result::Result<T, Error>;

/// Parse a problem from JSON text. `root` names the whole document in messages that concern
/// it (a parse error, an unknown top-level field), usually the file name. The files it names
/// (a mesh's `path`, a metric's `edge_image`) are read relative to the working directory.
pub fn parse_str(text: &[u8], root: &str) -> Result<ProblemFile> {
    parse_str_in(text, root, Path::new(""))
}

/// [`parse_str`] for a problem file in directory `dir`: the files it names are read relative
/// to `dir` (absolute paths as they are).
pub fn parse_str_in(text: &[u8], root: &str, dir: &Path) -> Result<ProblemFile> {
    let value: Value = serde_json::from_slice(text).map_err(|e| syntax_error(&e, root))?;
    parse_value_in(&value, root, dir)
}

/// `root:line:column: message` for a JSON syntax error.
fn syntax_error(e: &serde_json::Error, root: &str) -> Error {
    let full = e.to_string();
    // serde_json appends " at line L column C"; the position goes in front instead.
    let message = match full.rfind(" at line ") {
        Some(i) => full[..i].to_string(),
        None => full,
    };
    invalid(format!("{root}:{}:{}", e.line(), e.column()), message)
}

/// Parse a problem from an already parsed JSON document (files relative to the working
/// directory).
pub fn parse_value(value: &Value, root: &str) -> Result<ProblemFile> {
    parse_value_in(value, root, Path::new(""))
}

/// [`parse_value`] with the files the document names relative to `dir`.
pub fn parse_value_in(value: &Value, root: &str, dir: &Path) -> Result<ProblemFile> {
    let top = object(value, root)?;
    check_fields(
        top,
        root,
        &[
            "domain",
            "manifold",
            "energy",
            "differences",
            "metric",
            "weight",
            "smoothing",
            "data",
            "eval",
            "derivatives",
            "solver",
            "strict",
        ],
    )?;

    let (domain, grid_from_data) = domain(required(top, "", field::DOMAIN)?, field::DOMAIN)?;
    let grid = domain.build()?;
    let manifold = manifold(required(top, "", field::MANIFOLD)?, field::MANIFOLD, dir)?.build()?;
    let mut problem = Problem::with_shared(grid, manifold);
    if grid_from_data {
        problem = problem.grid_from_data();
    }
    if let Some(v) = top.get(field::METRIC) {
        problem = metric(v, field::METRIC, dir)?.apply(problem)?;
    }
    // refused before the data are read (the fit checks the same before allocating)
    problem.check_memory()?;
    if let Some(v) = top.get("energy") {
        problem = problem.energy(energy(v, "energy")?);
    }
    if let Some(v) = top.get("differences") {
        problem = problem.differences(differences(v, "differences")?);
    }
    if let Some(v) = top.get("weight") {
        problem = problem.weight(number(v, "weight")?);
    }
    if let Some(v) = top.get("smoothing") {
        problem = problem.smoothing(smoothing(v, "smoothing")?);
    }
    if let Some(v) = top.get("strict") {
        let strict = v
            .as_bool()
            .ok_or_else(|| expected("strict", "true or false", v))?;
        problem = problem.input_tolerance(InputTolerance::strict(strict));
    }
    let samples = data(required(top, "", "data")?, "data")?;
    problem = problem.samples(samples);

    let options = match top.get("solver") {
        Some(v) => solver(v, "solver")?,
        None => SolverOptions::default(),
    };

    let eval = match top.get("eval") {
        Some(v) => eval_points(v, "eval", problem.grid())?,
        None => Vec::new(),
    };

    let derivatives = match top.get("derivatives") {
        Some(v) => derivative_order(count(v, "derivatives")?, "derivatives")?,
        None => 0,
    };

    Ok(ProblemFile {
        problem,
        grid_from_data,
        options,
        eval,
        derivatives,
    })
}

// ---------------------------------------------------------------------------------------------
// The sections of the file.

/// `"domain"`: interval, rectangle, circle or cuboid, and whether its `points` were left out
/// (then the spec has the fewest nodes allowed, and the fit chooses them from the data).
fn domain(v: &Value, path: &str) -> Result<(DomainSpec, bool)> {
    use field::{HI, LO, POINTS};
    let obj = object(v, path)?;
    let kind = kind(obj, path, DomainKind::parse)?;
    check_fields(obj, path, kind.fields())?;
    let from_data = !obj.contains_key(POINTS);
    let numbers_of = |key| numbers(required(obj, path, key)?, &join(path, key));
    let points_of = |fewest| match obj.get(POINTS) {
        Some(v) => count(v, &join(path, POINTS)),
        None => Ok(fewest),
    };
    let spec = match kind {
        DomainKind::Interval => DomainSpec::Interval {
            lo: number(required(obj, path, LO)?, &join(path, LO))?,
            hi: number(required(obj, path, HI)?, &join(path, HI))?,
            points: points_of(MIN_INTERVAL_POINTS)?,
        },
        DomainKind::Rectangle => DomainSpec::Rectangle {
            lo: fixed(numbers_of(LO)?, &join(path, LO))?,
            hi: fixed(numbers_of(HI)?, &join(path, HI))?,
            points: fixed(counts(obj, path, 2)?, &join(path, POINTS))?,
        },
        DomainKind::Circle => DomainSpec::Circle {
            points: points_of(MIN_PERIODIC_POINTS)?,
        },
        DomainKind::Cuboid => DomainSpec::Cuboid {
            lo: fixed(numbers_of(LO)?, &join(path, LO))?,
            hi: fixed(numbers_of(HI)?, &join(path, HI))?,
            points: fixed(counts(obj, path, 3)?, &join(path, POINTS))?,
        },
    };
    Ok((spec, from_data))
}

/// The `"points"` array of a domain object: node counts per axis (the fewest allowed on each
/// of `axes` axes when it is left out).
fn counts(obj: &Map<String, Value>, path: &str, axes: usize) -> Result<Vec<usize>> {
    let pts_path = join(path, field::POINTS);
    let Some(v) = obj.get(field::POINTS) else {
        return Ok(vec![MIN_INTERVAL_POINTS; axes]);
    };
    array(v, &pts_path)?
        .iter()
        .enumerate()
        .map(|(i, p)| count(p, &index(&pts_path, i)))
        .collect()
}

/// `"manifold"` (or a factor of one at `path`): euclidean, sphere, circle, torus or so3, a
/// `product` of such with its `factors` (nested products included), or a `mesh` read from
/// the OBJ or PLY file at `path`, relative to `dir`. The library checks dimensions, the
/// products' depth and the mesh, and names the factor in its messages
/// (`manifold.factors[1].dim`).
fn manifold(v: &Value, path: &str, dir: &Path) -> Result<ManifoldSpec> {
    let obj = object(v, path)?;
    // the library names the kind of the top manifold; a factor's is under its own path
    let kind = kind(obj, path, ManifoldKind::parse).map_err(|e| {
        e.map_field(|f| match f {
            Field::Manifold(part) => Field::Input(format!("{path}{part}")),
            other => other,
        })
    })?;
    check_fields(obj, path, kind.fields())?;
    match kind {
        ManifoldKind::Product => {
            let p = join(path, field::FACTORS);
            let factors = array(required(obj, path, field::FACTORS)?, &p)?
                .iter()
                .enumerate()
                .map(|(i, f)| manifold(f, &index(&p, i), dir))
                .collect::<Result<Vec<_>>>()?;
            Ok(ManifoldSpec::Product(factors))
        }
        ManifoldKind::Mesh => {
            let model = match obj.get(field::MODEL) {
                None => SurfaceModel::default(),
                Some(v) => {
                    let p = join(path, field::MODEL);
                    let name = string(v, &p)?;
                    SurfaceModel::parse(name)
                        .ok_or_else(|| unknown_value(&p, name, &SurfaceModel::NAMES))?
                }
            };
            Ok(ManifoldSpec::Mesh {
                path: file(obj, path, field::PATH, dir)?,
                model,
            })
        }
        _ => {
            let dim = if kind.takes_dim() {
                count(required(obj, path, field::DIM)?, &join(path, field::DIM))?
            } else {
                0
            };
            ManifoldSpec::with_dim(kind, dim)
        }
    }
}

/// `"metric"`: the conformal metric of Appendix D, either `{"values": [Ω₀, Ω₁, …]}` (one
/// per grid node, first axis fastest) or `{"edge_image": "gray.png", "edge_gain": G,
/// "edge_blur": σ}` (the edge metric of `colorize`, from the image's luma; the defaults of
/// `--edge-gain` and `--edge-blur`), not both. The library checks it against the grid.
fn metric(v: &Value, path: &str, dir: &Path) -> Result<MetricSpec> {
    use field::{EDGE_BLUR, EDGE_GAIN, EDGE_IMAGE, VALUES};
    let obj = object(v, path)?;
    check_fields(obj, path, &[VALUES, EDGE_IMAGE, EDGE_GAIN, EDGE_BLUR])?;
    match (obj.get(VALUES), obj.contains_key(EDGE_IMAGE)) {
        (Some(values), false) => {
            if let Some(k) = [EDGE_GAIN, EDGE_BLUR]
                .into_iter()
                .find(|k| obj.contains_key(*k))
            {
                return Err(invalid(
                    path,
                    format!("{} needs \"{EDGE_IMAGE}\"", quote(k)),
                ));
            }
            Ok(MetricSpec::Values(numbers(values, &join(path, VALUES))?))
        }
        (None, true) => {
            let image = file(obj, path, EDGE_IMAGE, dir)?;
            let setting = |key, default| match obj.get(key) {
                Some(v) => number(v, &join(path, key)),
                None => Ok(default),
            };
            let edge_gain = setting(EDGE_GAIN, Metric::DEFAULT_EDGE_GAIN)?;
            let edge_blur = setting(EDGE_BLUR, Metric::DEFAULT_EDGE_BLUR)?;
            let (width, height, luma) = read_luma(&image, &join(path, EDGE_IMAGE))?;
            Ok(MetricSpec::Edges {
                width,
                height,
                channels: vec![luma],
                edge_gain,
                edge_blur,
            })
        }
        _ => Err(invalid(
            path,
            format!("expected exactly one of \"{VALUES}\" and \"{EDGE_IMAGE}\""),
        )),
    }
}

/// The file named by the string `obj[key]`, relative to `dir` unless absolute.
fn file(obj: &Map<String, Value>, path: &str, key: &str, dir: &Path) -> Result<PathBuf> {
    let p = join(path, key);
    let name = string(required(obj, path, key)?, &p)?;
    if name.is_empty() {
        return Err(invalid(p, "expected a file name, got the empty string"));
    }
    Ok(dir.join(name))
}

/// The luma of the image at `file` in [0, 1], row-major, as `colorize` reads its grey image;
/// errors about `path` name the file.
fn read_luma(file: &Path, path: &str) -> Result<(usize, usize, Vec<f64>)> {
    let fail = |what: &str, e: &dyn std::fmt::Display| {
        invalid(path, format!("{}: {what}: {e}", file.display()))
    };
    let img = image::ImageReader::open(file)
        .map_err(|e| fail("cannot read", &e))?
        .with_guessed_format()
        .map_err(|e| fail("cannot read", &e))?
        .decode()
        .map_err(|e| fail("not a readable image", &e))?
        .to_luma8();
    let luma = img.pixels().map(|p| f64::from(p.0[0]) / 255.0).collect();
    Ok((img.width() as usize, img.height() as usize, luma))
}

/// `"energy"`: `"eells"` or `"harmonic"`.
fn energy(v: &Value, path: &str) -> Result<Energy> {
    match string(v, path)? {
        "eells" => Ok(Energy::Eells),
        "harmonic" => Ok(Energy::Harmonic),
        other => Err(unknown_value(path, other, &["eells", "harmonic"])),
    }
}

/// `"differences"`: `"embedded"` (the paper's stencils) or `"log-map"` (intrinsic stencils;
/// refused by the library on meshes); absent: the library's default for N
/// ([`Differences::for_manifold`]: log-map on spheres S^n, n ≥ 2, SO(3) and products with
/// them, embedded elsewhere).
fn differences(v: &Value, path: &str) -> Result<Differences> {
    match string(v, path)? {
        "embedded" => Ok(Differences::Embedded),
        "log-map" => Ok(Differences::LogMap),
        other => Err(unknown_value(path, other, &["embedded", "log-map"])),
    }
}

/// `"data"`: a list of `{"x": …, "y": …}` with an optional weight `"w"` (default 1). Values
/// and weights are checked by the library when it fits.
fn data(v: &Value, path: &str) -> Result<Vec<Sample>> {
    array(v, path)?
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let p = index(path, i);
            let obj = object(item, &p)?;
            check_fields(obj, &p, &["x", "y", "w"])?;
            Ok(Sample {
                x: point(required(obj, &p, "x")?, &join(&p, "x"))?,
                y: point(required(obj, &p, "y")?, &join(&p, "y"))?,
                w: match obj.get("w") {
                    Some(w) => number(w, &join(&p, "w"))?,
                    None => 1.0,
                },
            })
        })
        .collect()
}

/// `"smoothing"`: `"interpolate"`, `"auto"` or a positive number λ, as a JSON number or as a
/// string (read by the library's parser, so the messages are its own).
fn smoothing(v: &Value, path: &str) -> Result<Smoothing> {
    match v {
        Value::String(s) => parse_smoothing(s),
        Value::Number(_) => {
            let s = Smoothing::Lambda(number(v, path)?);
            s.validate()?;
            Ok(s)
        }
        _ => Err(expected(
            path,
            "\"interpolate\", \"auto\" or a positive number λ",
            v,
        )),
    }
}

/// A smoothing from text (PROBLEM.json's string form, `--smoothing`): the library's parser,
/// with the echoed text quoted (and cut) as every message quotes user input.
pub fn parse_smoothing(text: &str) -> Result<Smoothing> {
    text.parse::<Smoothing>().map_err(|e| match e {
        Error::Invalid { field, message } => {
            let message = message.replace(&format!("{text:?}"), &quote(text));
            Error::invalid(field, message)
        }
        other => other,
    })
}

/// `"eval"`: a list of points, each checked as the C² evaluator checks it (inside the domain,
/// or beyond an interval's ends, where the spline continues geodesically).
fn eval_points(v: &Value, path: &str, grid: &Grid) -> Result<Vec<Vec<f64>>> {
    array(v, path)?
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let p = index(path, i);
            let x = point(item, &p)?;
            grid.check_evaluable(&x).map_err(|e| at_point(e, &p))?;
            Ok(x)
        })
        .collect()
}

/// The order of the derivatives at the query points: 0, 1 or 2 (`path` otherwise).
pub fn derivative_order(n: usize, path: &str) -> Result<usize> {
    if n <= 2 {
        Ok(n)
    } else {
        Err(invalid(path, format!("must be 0, 1 or 2, got {n}")))
    }
}

/// `"solver"`: `max_iterations`, `tolerance`, `init`.
fn solver(v: &Value, path: &str) -> Result<SolverOptions> {
    let obj = object(v, path)?;
    check_fields(obj, path, &["max_iterations", "tolerance", "init"])?;
    let mut options = SolverOptions::default();
    if let Some(v) = obj.get("max_iterations") {
        options.max_iterations = count(v, &join(path, "max_iterations"))?;
    }
    if let Some(v) = obj.get("tolerance") {
        let p = join(path, "tolerance");
        options.tolerance = number(v, &p)?;
        check_tolerance(options.tolerance, &p)?;
    }
    if let Some(v) = obj.get("init") {
        let p = join(path, "init");
        options.init = match string(v, &p)? {
            "auto" => Init::Auto,
            "free" => Init::FreeSolution,
            "homotopy" => Init::gradual(),
            other => return Err(unknown_value(&p, other, &["auto", "free", "homotopy"])),
        };
    }
    Ok(options)
}

/// The tolerance must be a positive finite number (checked here, under its own path, before
/// the library would report it as plain `tolerance`).
pub fn check_tolerance(t: f64, path: &str) -> Result<()> {
    if t.is_finite() && t > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            path,
            format!("must be a positive finite number, got {t}"),
        ))
    }
}

// ---------------------------------------------------------------------------------------------
// Errors.

/// An error about the value at JSON path `path`.
fn invalid(path: impl Into<String>, message: impl Into<String>) -> Error {
    Error::invalid(Field::Input(path.into()), message)
}

/// A point's error ([`Field::Point`]) about the point at JSON path `path` (`eval[3]`,
/// `eval[3][1]` for one coordinate).
pub fn at_point(e: Error, path: &str) -> Error {
    e.map_field(|f| match f {
        Field::Point { axis } => {
            let a = axis.map(|a| format!("[{a}]")).unwrap_or_default();
            Field::Input(format!("{path}{a}"))
        }
        other => other,
    })
}

// ---------------------------------------------------------------------------------------------
// Walking JSON with paths.

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn index(path: &str, i: usize) -> String {
    format!("{path}[{i}]")
}

/// What a JSON value is, for "expected …, got …" messages.
fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("{b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) if s.chars().count() <= 40 => format!("the string {s:?}"),
        Value::String(_) => "a string".into(),
        Value::Array(_) => "an array".into(),
        Value::Object(_) => "an object".into(),
    }
}

fn expected(path: &str, what: &str, v: &Value) -> Error {
    invalid(path, format!("expected {what}, got {}", describe(v)))
}

fn object<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>> {
    v.as_object().ok_or_else(|| expected(path, "an object", v))
}

fn array<'a>(v: &'a Value, path: &str) -> Result<&'a [Value]> {
    v.as_array()
        .map(Vec::as_slice)
        .ok_or_else(|| expected(path, "an array", v))
}

fn string<'a>(v: &'a Value, path: &str) -> Result<&'a str> {
    v.as_str().ok_or_else(|| expected(path, "a string", v))
}

/// A finite number. (serde_json already refuses `NaN` tokens and numbers such as 1e400 that
/// overflow to infinity, as syntax errors; the check is kept for other sources of values.)
fn number(v: &Value, path: &str) -> Result<f64> {
    let x = v.as_f64().ok_or_else(|| expected(path, "a number", v))?;
    if !x.is_finite() {
        return Err(invalid(path, "is not a finite number"));
    }
    Ok(x)
}

/// A non-negative whole number (`201` or `201.0`).
fn count(v: &Value, path: &str) -> Result<usize> {
    if let Some(n) = v.as_u64() {
        return usize::try_from(n).map_err(|_| invalid(path, format!("is too large ({n})")));
    }
    let x = v
        .as_f64()
        .ok_or_else(|| expected(path, "a non-negative whole number", v))?;
    if !x.is_finite() || x < 0.0 || x.fract() != 0.0 {
        return Err(expected(path, "a non-negative whole number", v));
    }
    if x >= usize::MAX as f64 {
        return Err(invalid(path, format!("is too large ({x:e})")));
    }
    Ok(x as usize)
}

fn numbers(v: &Value, path: &str) -> Result<Vec<f64>> {
    array(v, path)?
        .iter()
        .enumerate()
        .map(|(i, x)| number(x, &index(path, i)))
        .collect()
}

/// A point or value: a list of numbers, or a single number standing for a list of one.
fn point(v: &Value, path: &str) -> Result<Vec<f64>> {
    match v {
        Value::Number(_) => Ok(vec![number(v, path)?]),
        Value::Array(_) => numbers(v, path),
        _ => Err(expected(path, "a number or an array of numbers", v)),
    }
}

/// Exactly `N` values (one per axis), as the library's specs count them.
fn fixed<const N: usize, T: Copy>(values: Vec<T>, path: &str) -> Result<[T; N]> {
    per_axis(&values).map_err(|message| invalid(path, message))
}

fn required<'a>(obj: &'a Map<String, Value>, path: &str, key: &str) -> Result<&'a Value> {
    obj.get(key)
        .ok_or_else(|| invalid(join(path, key), "missing"))
}

/// Reject fields other than `allowed`; the message names the first unknown one.
fn check_fields(obj: &Map<String, Value>, path: &str, allowed: &[&str]) -> Result<()> {
    match obj.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(invalid(path, format!("unknown field {}", quote(k)))),
        None => Ok(()),
    }
}

/// The `"kind"` of an object, named as `parse` (the library's) names it.
fn kind<K>(obj: &Map<String, Value>, path: &str, parse: fn(&str) -> Result<K>) -> Result<K> {
    let k = string(required(obj, path, field::KIND)?, &join(path, field::KIND))?;
    parse(k)
}

fn unknown_value(path: &str, value: &str, known: &[&str]) -> Error {
    invalid(
        path,
        format!(
            "unknown value {} (expected one of: {})",
            quote(value),
            known.join(", ")
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(json: &str) -> String {
        parse_str(json.as_bytes(), "p.json")
            .unwrap_err()
            .to_string()
    }

    const OK: &str = r#"{"domain": {"kind": "interval", "lo": 0, "hi": 1, "points": 11},
        "manifold": {"kind": "sphere", "dim": 2}, "data": [{"x": 0.5, "y": [1, 0, 0]}]}"#;

    #[test]
    fn valid_problem_parses() {
        let f = parse_str(OK.as_bytes(), "p.json").unwrap();
        assert_eq!(f.problem.grid().len(), 11);
        assert!(f.eval.is_empty());
    }

    #[test]
    fn syntax_errors_lead_with_the_position() {
        assert_eq!(err("{\n  \"domain\": NaN}"), "p.json:2:13: expected value");
        assert!(
            err("[1e400]").starts_with("p.json:1:"),
            "{}",
            err("[1e400]")
        );
    }

    #[test]
    fn paths() {
        let e = err(&OK.replace("\"points\": 11", "\"pionts\": 11"));
        assert_eq!(e, "domain: unknown field \"pionts\"");
        let e = err(&OK.replace("\"sphere\"", "\"sphear\""));
        assert_eq!(
            e,
            "manifold.kind: unknown kind \"sphear\" (expected one of: euclidean, sphere, circle, torus, so3, product, mesh)"
        );
        let e = err(&OK.replace("\"dim\": 2", "\"dim\": 2.5"));
        assert_eq!(
            e,
            "manifold.dim: expected a non-negative whole number, got the number 2.5"
        );
        let e = err(&OK.replace("\"x\": 0.5", "\"x\": \"a\""));
        assert_eq!(
            e,
            "data[0].x: expected a number or an array of numbers, got the string \"a\""
        );
    }

    #[test]
    fn memory_is_checked_before_anything_is_allocated() {
        let huge_manifold = OK.replace(
            r#"{"kind": "sphere", "dim": 2}"#,
            r#"{"kind": "euclidean", "dim": 65536}"#,
        );
        let e = err(&huge_manifold);
        assert!(e.starts_with("manifold.dim: problem too large"), "{e}");
        let huge_grid = OK.replace(
            r#"{"kind": "interval", "lo": 0, "hi": 1, "points": 11}"#,
            r#"{"kind": "rectangle", "lo": [0, 0], "hi": [1, 1], "points": [40000, 40000]}"#,
        );
        let e = err(&huge_grid);
        assert!(e.starts_with("domain.points: problem too large"), "{e}");
        assert_eq!(
            err(&OK.replace("\"dim\": 2", "\"dim\": 65537")),
            "manifold.dim: is too large (65537; at most 65536)"
        );
    }

    #[test]
    fn cuboid_domains() {
        let cuboid = r#"{"kind": "cuboid", "lo": [0, 0, 0], "hi": [1, 2, 3], "points": [3, 4, 5]}"#;
        let text = OK
            .replace(
                r#"{"kind": "interval", "lo": 0, "hi": 1, "points": 11}"#,
                cuboid,
            )
            .replace("\"x\": 0.5", "\"x\": [0.5, 1, 1.5]");
        let f = parse_str(text.as_bytes(), "p.json").unwrap();
        assert_eq!(f.problem.grid().shape(), [3, 4, 5]);
        let e = err(&text.replace("[3, 4, 5]", "[3, 4, 1]"));
        assert_eq!(
            e,
            "domain.points[2]: needs at least 2 points per axis, got 1"
        );
        let e = err(&text.replace("[1, 2, 3]", "[1, 2]"));
        assert_eq!(e, "domain.hi: expected 3 numbers, got 2");
        let e = err(&text.replace("\"kind\": \"cuboid\"", "\"kind\": \"box\""));
        assert_eq!(
            e,
            "domain.kind: unknown kind \"box\" (expected one of: interval, rectangle, circle, cuboid)"
        );
    }

    #[test]
    fn points_may_be_left_out_on_every_kind() {
        let domains = [
            (r#"{"kind": "interval", "lo": 0, "hi": 1}"#, "0.5"),
            (
                r#"{"kind": "rectangle", "lo": [0, 0], "hi": [1, 1]}"#,
                "[0.5, 0.5]",
            ),
            (r#"{"kind": "circle"}"#, "0.5"),
            (
                r#"{"kind": "cuboid", "lo": [0, 0, 0], "hi": [1, 1, 1]}"#,
                "[0.5, 0.5, 0.5]",
            ),
        ];
        for (domain, x) in domains {
            let text = OK
                .replace(
                    r#"{"kind": "interval", "lo": 0, "hi": 1, "points": 11}"#,
                    domain,
                )
                .replace("\"x\": 0.5", &format!("\"x\": {x}"));
            let f = parse_str(text.as_bytes(), "p.json").unwrap();
            assert!(f.grid_from_data, "{domain}");
            let fewest = if domain.contains("circle") { 3 } else { 2 };
            assert!(f.problem.grid().shape().iter().all(|&n| n == fewest));
        }
        assert!(!parse_str(OK.as_bytes(), "p.json").unwrap().grid_from_data);
        let e = err(&OK.replace(", \"hi\": 1", ""));
        assert_eq!(e, "domain.hi: missing");
    }

    #[test]
    fn smoothing_and_sample_weights() {
        let with = |s: &str| OK.replace("\"data\"", &format!("\"smoothing\": {s}, \"data\""));
        for s in ["\"auto\"", "\"interpolate\"", "1e-3", "\"1e-3\""] {
            parse_str(with(s).as_bytes(), "p.json").unwrap();
        }
        assert_eq!(
            err(&with("0")),
            "smoothing: λ must be a positive finite number, got 0"
        );
        assert_eq!(
            err(&with("false")),
            "smoothing: expected \"interpolate\", \"auto\" or a positive number λ, got false"
        );
        let long = err(&with(&format!("\"{}\"", "y".repeat(400))));
        assert!(long.len() < 150 && long.ends_with("…\""), "{long}");
        let e = err(&OK.replace("\"y\": [1, 0, 0]", "\"y\": [1, 0, 0], \"w\": \"2\""));
        assert_eq!(e, "data[0].w: expected a number, got the string \"2\"");
        let w = OK.replace("\"y\": [1, 0, 0]", "\"y\": [1, 0, 0], \"w\": 2.5");
        parse_str(w.as_bytes(), "p.json").unwrap();
    }

    #[test]
    fn kinds_are_quoted_as_the_command_line_quotes() {
        for kind in ["a\"b", "\u{18}\u{18}", &"long".repeat(20)] {
            let text = OK.replace("\"sphere\"", &serde_json::to_string(kind).unwrap());
            let want = format!(
                "manifold.kind: unknown kind {} (expected one of: euclidean, sphere, circle, torus, so3, product, mesh)",
                quote(kind)
            );
            assert_eq!(err(&text), want);
        }
    }
}
