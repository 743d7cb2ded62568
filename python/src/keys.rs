//! Keyframe checks of the Python classes `eells.RotationSpline`, `eells.SphereSpline` and
//! `eells.PoseSpline`, with the messages of the CLI's keyframe CSV reader (`eells rotations`,
//! `eells sphere-curve`) under the Python argument's name instead of `FILE:LINE`:
//!
//! | CLI (`keys.csv:4: …`) | Python (`ValueError`) |
//! |---|---|
//! | `t: not a finite number: NaN` | `times[2]: not a finite number: NaN` |
//! | `t = 1 comes after t = 2 (line 3): keys must be sorted by time` | `times[2]: t = 1 comes after t = 2 (times[1]): keys must be sorted by time` |
//! | `t = 1 repeats line 3 with a different value (…° apart)` | `times[2]: t = 1 repeats times[1] with a different value (…° apart)` |
//! | `quaternion is not of unit length (|q| = 1.1, allowed 1 ± 1e-2)` | `rotations[2]: quaternion is not of unit length (…)` |
//! | `keys.csv: needs at least two keys at different times, got 1` | `times: needs at least two keys at different times, got 1` |
//!
//! Unsorted times are an error, a time given twice with the same value (within 1e-6 rad)
//! is one key with the sum of the weights, as in the CLI.
//!
//! **Unit length.** Values within [`InputTolerance::STRICT`] of the manifold are projected onto
//! it silently; with `strict = false` values within [`InputTolerance::FORGIVING`] (quaternion length,
//! max |RᵀR − I|, vector length) are projected too and counted in one warning line
//! (`3 of 499 keys normalised, largest deviation 1.7e-3`); further off is an error.

use eells::error::Field;
use eells::manifold::{Manifold, SO3};
use eells::spec::show;
use eells::{Error, InputReport, InputTolerance, Result};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Two keys at the same time closer than this (radians, or length units for positions) are
/// one key (the CLI's `SAME_KEY`).
const SAME_KEY: f64 = 1e-6;

fn invalid(field: String, message: impl Into<String>) -> Error {
    Error::invalid(Field::Input(field), message)
}

/// The library's [`InputReport`] of the keys read so far, under its [`InputTolerance`]: the
/// same bounds, counts and words as the CLI's keyframe reader.
#[derive(Debug)]
pub struct Normalised(InputReport);

impl Normalised {
    pub fn new(strict: bool) -> Self {
        Normalised(InputReport::new(InputTolerance::strict(strict)))
    }

    /// What a refusal says is allowed, `centre` the exact value (`"1 ± "` for a length, `""`
    /// for |RᵀR − I|).
    fn allowed(&self, centre: &str) -> String {
        self.0.tolerance.allowed(centre)
    }

    /// Record one value's deviation; `Err(())` when it is too far off.
    fn record(&mut self, deviation: f64) -> std::result::Result<(), ()> {
        if !self.0.tolerance.accepts(deviation) {
            return Err(());
        }
        self.0.add(deviation);
        Ok(())
    }

    /// The warning line, if any value was normalised by more than the strict tolerance.
    pub fn warning(&self) -> Option<String> {
        self.0.summary("keys normalised")
    }
}

/// A unit quaternion from (w, x, y, z) in row `i` of `rotations`.
pub fn quaternion(i: usize, q: &[f64], seen: &mut Normalised) -> Result<UnitQuaternion<f64>> {
    if let Some(v) = q.iter().find(|v| !v.is_finite()) {
        return Err(invalid(
            format!("rotations[{i}]"),
            format!("not a finite number: {v}"),
        ));
    }
    let q = Quaternion::new(q[0], q[1], q[2], q[3]);
    let len = q.norm();
    seen.record((len - 1.0).abs()).map_err(|()| {
        invalid(
            format!("rotations[{i}]"),
            format!(
                "quaternion is not of unit length (|q| = {}, {})",
                show(len),
                seen.allowed("1 ± ")
            ),
        )
    })?;
    Ok(UnitQuaternion::new_normalize(q))
}

/// A rotation from the row-major matrix in row `i` of `rotations`, projected onto SO(3).
pub fn matrix(i: usize, r: &[f64], seen: &mut Normalised) -> Result<UnitQuaternion<f64>> {
    let field = || format!("rotations[{i}]");
    if let Some(k) = r.iter().position(|v| !v.is_finite()) {
        return Err(invalid(
            field(),
            format!("rotation matrix component {k} is not a finite number"),
        ));
    }
    let m = Matrix3::from_row_slice(r);
    let err = (m.tr_mul(&m) - Matrix3::identity()).abs().max();
    seen.record(err).map_err(|()| {
        invalid(
            field(),
            format!(
                "rotation matrix is not orthonormal (max |RᵀR − I| = {err:.3e}, {})",
                seen.allowed("")
            ),
        )
    })?;
    if m.determinant() < 0.0 {
        return Err(invalid(
            field(),
            "rotation matrix has determinant -1: a reflection, not a rotation",
        ));
    }
    let mut out = [0.0; 9];
    SO3.project(r, &mut out);
    Ok(UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(&out)),
    ))
}

/// A unit vector from row `i` of the argument `field` (`points`).
pub fn unit_vector(
    field: &str,
    i: usize,
    p: &[f64],
    seen: &mut Normalised,
) -> Result<Vector3<f64>> {
    if let Some(v) = p.iter().find(|v| !v.is_finite()) {
        return Err(invalid(
            format!("{field}[{i}]"),
            format!("not a finite number: {v}"),
        ));
    }
    let p = Vector3::new(p[0], p[1], p[2]);
    let len = p.norm();
    seen.record((len - 1.0).abs()).map_err(|()| {
        invalid(
            format!("{field}[{i}]"),
            format!(
                "point is not of unit length (|y| = {}, {})",
                show(len),
                seen.allowed("1 ± ")
            ),
        )
    })?;
    Ok(p / len)
}

/// Finite positions (row `i` of `positions`).
pub fn position(i: usize, p: &[f64]) -> Result<Vector3<f64>> {
    if let Some(v) = p.iter().find(|v| !v.is_finite()) {
        return Err(invalid(
            format!("positions[{i}]"),
            format!("not a finite number: {v}"),
        ));
    }
    Ok(Vector3::new(p[0], p[1], p[2]))
}

/// Checked keys: strictly increasing times, their values and weights.
#[derive(Debug, Clone)]
pub struct Keys<T> {
    pub times: Vec<f64>,
    pub values: Vec<T>,
    pub weights: Vec<f64>,
}

/// How far apart two values at the same time are, as the CLI's words say it
/// (`0.0573° apart`), if more than [`SAME_KEY`]; `None` if they are the same key.
pub type Differ<'a, T> = &'a dyn Fn(&T, &T) -> Option<String>;

/// Rotations further apart than [`SAME_KEY`] radians, in degrees.
pub fn rotations_differ(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> Option<String> {
    let angle = a.angle_to(b);
    (angle > SAME_KEY).then(|| format!("{:.4}° apart", angle.to_degrees()))
}

/// Unit vectors further apart than [`SAME_KEY`] radians, in degrees.
pub fn directions_differ(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<String> {
    let angle = a.angle(b);
    (angle > SAME_KEY).then(|| format!("{:.4}° apart", angle.to_degrees()))
}

/// Poses whose positions or rotations differ.
pub fn poses_differ(
    a: &(Vector3<f64>, UnitQuaternion<f64>),
    b: &(Vector3<f64>, UnitQuaternion<f64>),
) -> Option<String> {
    let d = (a.0 - b.0).norm();
    if d > SAME_KEY {
        return Some(format!("positions {} apart", show(d)));
    }
    rotations_differ(&a.1, &b.1)
}

/// Check the weights (finite, ≥ 0) and times (finite, sorted, a repeat only with the same
/// value, in [0, 1) for a closed motion) of keys given in the user's order, and merge the
/// repeats (their weights add up).
pub fn check<T>(
    times: &[f64],
    values: Vec<T>,
    weights: &[f64],
    closed: bool,
    differ: Differ<'_, T>,
) -> Result<Keys<T>> {
    for (i, &w) in weights.iter().enumerate() {
        if !(w.is_finite() && w >= 0.0) {
            return Err(invalid(
                format!("weights[{i}]"),
                format!("a weight must be a finite number ≥ 0, got {}", show(w)),
            ));
        }
    }
    let mut keep: Vec<usize> = Vec::new();
    let mut merged: Vec<f64> = Vec::new();
    for (i, &t) in times.iter().enumerate() {
        let field = format!("times[{i}]");
        if !t.is_finite() {
            return Err(invalid(field, format!("not a finite number: {t}")));
        }
        if closed && !(0.0..1.0).contains(&t) {
            return Err(invalid(
                field,
                format!(
                    "t = {} is outside [0, 1) (a closed motion has period 1)",
                    show(t)
                ),
            ));
        }
        if let Some(&j) = keep.last() {
            let prev = times[j];
            if t < prev {
                return Err(invalid(
                    field,
                    format!(
                        "t = {} comes after t = {} (times[{j}]): keys must be sorted by time",
                        show(t),
                        show(prev)
                    ),
                ));
            }
            if t == prev {
                if let Some(apart) = differ(&values[j], &values[i]) {
                    return Err(invalid(
                        field,
                        format!(
                            "t = {} repeats times[{j}] with a different value ({apart})",
                            show(t)
                        ),
                    ));
                }
                *merged.last_mut().expect("a kept key") += weights[i];
                continue;
            }
        }
        keep.push(i);
        merged.push(weights[i]);
    }
    if keep.len() < 2 {
        return Err(invalid(
            "times".into(),
            format!(
                "needs at least two keys at different times, got {}",
                keep.len()
            ),
        ));
    }
    let mut values: Vec<Option<T>> = values.into_iter().map(Some).collect();
    Ok(Keys {
        times: keep.iter().map(|&i| times[i]).collect(),
        values: keep
            .iter()
            .map(|&i| values[i].take().expect("each key once"))
            .collect(),
        weights: merged,
    })
}
