//! Keyframe CSV files: `t,w,x,y,z` (unit quaternions), `t,r00,r01,…,r22` (row-major rotation
//! matrices) or, for S² curves, `t,x,y,z`, each with an optional column `weight` (a key's
//! sample weight w ≥ 0, default 1; in the matrix and S² layouts it may also be called `w`,
//! which in the quaternion layout is the quaternion's scalar part). The header is required
//! (case-insensitive) and its columns may come in any order; otherwise the rules of
//! [`crate::csv_input`] apply. Every problem is reported as `FILE:LINE: message`.
//!
//! Values off the manifold within the [`InputTolerance`] — | |q| − 1 | for a quaternion,
//! max |RᵀR − I| for a matrix, | |y| − 1 | for a direction: 1e-2, or 1e-6 under `--strict` —
//! are normalised and counted in an [`InputReport`]; a matrix of determinant −1 is an error.

use std::path::Path;

use eells::manifold::{InputReport, InputTolerance, Manifold, SO3};
use eells_apps::rotations::{Rotation3, UnitQuaternion, Vector3};

use super::{show, CliError};
use crate::csv_input::{self, Header};

/// Two keys at the same time closer than this (radians) are one key.
const SAME_KEY: f64 = 1e-6;

const MATRIX: [&str; 9] = [
    "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22",
];

/// A parsed row: its line number, values in the column order asked for and weight.
struct Row {
    line: usize,
    values: Vec<f64>,
    weight: f64,
}

/// The column of the key weights in the header `cols` of a file with columns `layout`, if
/// any: `weight`, or `w` where the layout has no `w` of its own.
fn weight_column(cols: &[String], layout: &[&str], at: &str) -> Result<Option<usize>, CliError> {
    let find = |c: &str| cols.iter().position(|h| h == c);
    let w = if layout.contains(&"w") {
        None
    } else {
        find("w")
    };
    match (find("weight"), w) {
        (Some(_), Some(_)) => Err(CliError::new(
            at,
            "has both a \"w\" and a \"weight\" column (one weight column, please)",
        )),
        (a, b) => Ok(a.or(b)),
    }
}

/// A key's weight from its field: a finite number ≥ 0.
fn parse_weight(field: &str, col: &str, at: &str) -> Result<f64, CliError> {
    let w: f64 = field
        .parse()
        .map_err(|_| CliError::new(at, format!("{col}: not a number: {}", super::quote(field))))?;
    if w.is_finite() && w >= 0.0 {
        Ok(w)
    } else {
        Err(CliError::new(
            at,
            format!(
                "{col}: a weight must be a finite number ≥ 0, got {}",
                show(w)
            ),
        ))
    }
}

/// Parse the text of the file `name` (header required) and return the rows' values for the
/// first of `layouts` whose columns are all in the header (plus which layout matched), with
/// their weights (1 without a weight column).
fn parse_table(text: &str, name: &str, layouts: &[&[&str]]) -> Result<(usize, Vec<Row>), CliError> {
    let table = csv_input::parse(text, Header::Required);
    let Some(header) = table.header else {
        return Err(CliError::new(name, "empty file (expected a header line)"));
    };
    let cols: Vec<String> = header
        .fields
        .iter()
        .map(|c| c.to_ascii_lowercase())
        .collect();
    let expected = layouts
        .iter()
        .map(|l| l.join(","))
        .collect::<Vec<_>>()
        .join(" or ");
    let found = layouts
        .iter()
        .position(|layout| layout.iter().all(|c| cols.iter().any(|h| h == c)));
    let Some(k) = found else {
        // name the first missing column of the layout that matches best
        let best = layouts
            .iter()
            .max_by_key(|l| l.iter().filter(|c| cols.iter().any(|h| h == *c)).count())
            .expect("at least one layout");
        let missing = best
            .iter()
            .find(|c| !cols.iter().any(|h| h == *c))
            .expect("some column is missing");
        return Err(CliError::new(
            header.at(name),
            format!("missing column \"{missing}\" (expected the header {expected})"),
        ));
    };
    let index: Vec<usize> = layouts[k]
        .iter()
        .map(|c| cols.iter().position(|h| h == c).expect("checked"))
        .collect();
    let weight = weight_column(&cols, layouts[k], &header.at(name))?;
    let mut rows = Vec::new();
    for record in table.rows {
        let at = record.at(name);
        let fields = &record.fields;
        if fields.len() != cols.len() {
            return Err(CliError::new(
                at,
                format!(
                    "expected {} values (as in the header), got {}",
                    cols.len(),
                    fields.len()
                ),
            ));
        }
        let mut values = Vec::with_capacity(index.len());
        for (&i, col) in index.iter().zip(layouts[k]) {
            let v: f64 = fields[i].parse().map_err(|_| {
                CliError::new(
                    &at,
                    format!("{col}: not a number: {}", super::quote(&fields[i])),
                )
            })?;
            if !v.is_finite() {
                return Err(CliError::new(
                    &at,
                    format!("{col}: not a finite number: {v}"),
                ));
            }
            values.push(v);
        }
        let weight = match weight {
            Some(i) => parse_weight(&fields[i], &cols[i], &at)?,
            None => 1.0,
        };
        rows.push(Row {
            line: record.line,
            values,
            weight,
        });
    }
    Ok((k, rows))
}

/// Check the time column: sorted, repeats only with the same value (`same`), closed motions
/// in [0, 1). Returns the indices of the rows to keep; a kept row's weight becomes the sum of
/// the weights of its repeats.
fn check_times<T>(
    name: &str,
    rows: &mut [Row],
    values: &[T],
    closed: bool,
    angle: impl Fn(&T, &T) -> f64,
) -> Result<Vec<usize>, CliError> {
    let mut keep: Vec<usize> = Vec::new();
    for i in 0..rows.len() {
        let at = format!("{name}:{}", rows[i].line);
        let t = rows[i].values[0];
        if closed && !(0.0..1.0).contains(&t) {
            return Err(CliError::new(
                at,
                format!(
                    "t = {} is outside [0, 1) (a --closed motion has period 1)",
                    show(t)
                ),
            ));
        }
        if let Some(&j) = keep.last() {
            let prev = rows[j].values[0];
            if t < prev {
                return Err(CliError::new(
                    at,
                    format!(
                        "t = {} comes after t = {} (line {}): keys must be sorted by time",
                        show(t),
                        show(prev),
                        rows[j].line
                    ),
                ));
            }
            if t == prev {
                let a = angle(&values[j], &values[i]);
                if a > SAME_KEY {
                    return Err(CliError::new(
                        at,
                        format!(
                            "t = {} repeats line {} with a different value ({:.4}° apart)",
                            show(t),
                            rows[j].line,
                            a.to_degrees()
                        ),
                    ));
                }
                rows[j].weight += rows[i].weight;
                continue;
            }
        }
        keep.push(i);
    }
    if keep.len() < 2 {
        return Err(CliError::new(
            name,
            format!(
                "needs at least two keys at different times, got {}",
                keep.len()
            ),
        ));
    }
    Ok(keep)
}

/// A rotation key: time, rotation, weight.
pub type RotationKey = (f64, UnitQuaternion<f64>, f64);
/// A direction key: time, unit vector, weight.
pub type SphereKey = (f64, Vector3<f64>, f64);

/// Rotation keys from the file `path` (see [`parse_rotation_keys`]).
pub fn read_rotation_keys(
    path: &Path,
    closed: bool,
    tolerance: InputTolerance,
) -> Result<(Vec<RotationKey>, InputReport), CliError> {
    parse_rotation_keys(
        &csv_input::read_text(path)?,
        &path.display().to_string(),
        closed,
        tolerance,
    )
}

/// Direction keys from the file `path` (see [`parse_sphere_keys`]).
pub fn read_sphere_keys(
    path: &Path,
    closed: bool,
    tolerance: InputTolerance,
) -> Result<(Vec<SphereKey>, InputReport), CliError> {
    parse_sphere_keys(
        &csv_input::read_text(path)?,
        &path.display().to_string(),
        closed,
        tolerance,
    )
}

/// A unit vector's (or quaternion's) length `len` under `tolerance`: its deviation, or the
/// message `WHAT is not of unit length (|SYMBOL| = …, allowed …)`.
fn unit_length(
    len: f64,
    tolerance: InputTolerance,
    what: &str,
    symbol: &str,
) -> Result<f64, String> {
    let deviation = (len - 1.0).abs();
    if tolerance.accepts(deviation) {
        Ok(deviation)
    } else {
        Err(format!(
            "{what} is not of unit length (|{symbol}| = {}, {})",
            show(len),
            tolerance.allowed("1 ± ")
        ))
    }
}

/// Rotation keys from `t,w,x,y,z` or `t,r00,…,r22` text (and an optional weight column),
/// projected onto SO(3) within `tolerance`, and what that did (every row counted, repeats
/// included); errors name `name` and the line.
pub fn parse_rotation_keys(
    text: &str,
    name: &str,
    closed: bool,
    tolerance: InputTolerance,
) -> Result<(Vec<RotationKey>, InputReport), CliError> {
    let mut mat: Vec<&str> = vec!["t"];
    mat.extend(MATRIX);
    let (layout, mut rows) = parse_table(text, name, &[&["t", "w", "x", "y", "z"], &mat])?;
    let mut quats = Vec::with_capacity(rows.len());
    let mut input = InputReport::new(tolerance);
    for row in &rows {
        let at = format!("{name}:{}", row.line);
        let v = &row.values;
        let (q, deviation) = if layout == 0 {
            let q = nalgebra::Quaternion::new(v[1], v[2], v[3], v[4]);
            let deviation = unit_length(q.norm(), tolerance, "quaternion", "q")
                .map_err(|msg| CliError::new(&at, msg))?;
            (UnitQuaternion::new_normalize(q), deviation)
        } else {
            let mut r = [0.0; 9];
            let deviation = SO3
                .from_natural_within(&v[1..10], tolerance, &mut r)
                .map_err(|msg| CliError::new(&at, format!("rotation matrix {msg}")))?;
            let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
                nalgebra::Matrix3::from_row_slice(&r),
            ));
            (q, deviation)
        };
        input.add(deviation);
        quats.push(q);
    }
    let keep = check_times(name, &mut rows, &quats, closed, |a, b| a.angle_to(b))?;
    let keys = keep
        .into_iter()
        .map(|i| (rows[i].values[0], quats[i], rows[i].weight))
        .collect();
    Ok((keys, input))
}

/// Direction keys from `t,x,y,z` text (and an optional weight column), normalised within
/// `tolerance`, and what that did; errors name `name` and the line.
pub fn parse_sphere_keys(
    text: &str,
    name: &str,
    closed: bool,
    tolerance: InputTolerance,
) -> Result<(Vec<SphereKey>, InputReport), CliError> {
    let (_, mut rows) = parse_table(text, name, &[&["t", "x", "y", "z"]])?;
    let mut points = Vec::with_capacity(rows.len());
    let mut input = InputReport::new(tolerance);
    for row in &rows {
        let v = &row.values;
        let p = Vector3::new(v[1], v[2], v[3]);
        let len = p.norm();
        let deviation = unit_length(len, tolerance, "point", "y")
            .map_err(|msg| CliError::new(format!("{name}:{}", row.line), msg))?;
        input.add(deviation);
        points.push(p / len);
    }
    let keep = check_times(name, &mut rows, &points, closed, |a, b| a.angle(b))?;
    let keys = keep
        .into_iter()
        .map(|i| (rows[i].values[0], points[i], rows[i].weight))
        .collect();
    Ok((keys, input))
}
