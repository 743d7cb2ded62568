//! `--smoothing` and `--weight`: how a fitting command's spline weighs its data, with the
//! library's meaning ([`eells::Smoothing`], [`eells::Problem::weight`]), and what every
//! fitting command says about it: `warning:` lines on stderr and the `smoothing`, `grid` and
//! `warnings` entries of its JSON report (the same shape as `eells fit`'s RESULT.json).
//!
//! `--smoothing interpolate|auto|λ`: through every datum, λ chosen by generalised
//! cross-validation, or a scale-free λ > 0. `--weight C`: the raw C of eq. (3). Giving both is
//! an error; a command without either uses its own default.

use eells::{GridReport, InputReport, InputTolerance, Smoothing, SmoothingReport};
use eells_apps::Weighting;
use serde_json::{json, Value};

use super::CliError;

/// The message of the library's refusal of a weight together with a smoothing.
const BOTH: &str = "give either a weight C or a smoothing, not both";

/// The weighting asked for by `--weight` and `--smoothing` (not yet parsed), or `default`.
/// A bad `--smoothing` is the library's parse error; both flags at once, the library's
/// `smoothing: give either a weight C or a smoothing, not both`.
pub fn weighting(
    weight: Option<f64>,
    smoothing: Option<&str>,
    default: Weighting,
) -> Result<Weighting, CliError> {
    let smoothing = smoothing.map(str::parse::<Smoothing>).transpose()?;
    match (weight, smoothing) {
        (Some(_), Some(_)) => Err(CliError::new("smoothing", BOTH)),
        (Some(c), None) => Ok(Weighting::Weight(c)),
        (None, Some(s)) => Ok(Weighting::Smoothing(s)),
        (None, None) => Ok(default),
    }
}

/// How a weighting is asked for in a report: `"interpolate"`, `"auto"`, λ, or `null` for a
/// raw weight (as RESULT.json's `smoothing.requested`).
pub fn requested_json(s: Option<Smoothing>) -> Value {
    match s {
        None => Value::Null,
        Some(Smoothing::Lambda(l)) => json!(l),
        Some(other) => json!(other.to_string()),
    }
}

/// The report's `smoothing` object of a fit.
pub fn smoothing_json(r: &SmoothingReport) -> Value {
    json!({
        "lambda": r.lambda,
        "weight": r.weight,
        "edf": r.edf,
        "gcv": r.gcv,
        "fits": r.fits,
        "max_residual": r.max_residual,
        "requested": requested_json(r.requested),
    })
}

/// The report's `grid` object of a fit: how its grid was chosen and how well it resolves the
/// data.
pub fn grid_json(g: &GridReport) -> Value {
    json!({
        "points": g.points,
        "from_data": g.from_data,
        "discretisation_error": g.discretisation_error,
        "target": g.target,
        "crowded_cells": g.crowded_cells,
        "capped_by_memory": g.capped_by_memory,
    })
}

/// The report's `input` object: how the values were read onto N (as RESULT.json's `input`).
pub fn input_json(r: &InputReport) -> Value {
    json!({
        "strict": r.tolerance == InputTolerance::Strict,
        "values": r.values,
        "normalised": r.normalised,
        "largest_deviation": r.largest_deviation,
    })
}

/// Print `warning: N of M WHAT normalised, largest deviation D` on stderr if any value was
/// normalised (`what`: `keys`, `markers`).
pub fn print_input_warning(what: &str, r: &InputReport) {
    if let Some(line) = r.summary(&format!("{what} normalised")) {
        eprintln!("warning: {line}");
    }
}

/// Print each line of a fit's warnings as `warning: <prefix><line>` on stderr.
pub fn print_warnings(prefix: &str, lines: &[String]) {
    for line in lines {
        eprintln!("warning: {prefix}{}", super::one_line(line));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eells::manifold::Euclidean;
    use eells::{Grid, Problem};

    #[test]
    fn both_flags_give_the_library_s_refusal() {
        let e = weighting(Some(1.0), Some("auto"), Weighting::Weight(2.0)).unwrap_err();
        let library = Problem::new(Grid::interval(0.0, 1.0, 5).unwrap(), Euclidean::new(1))
            .weight(1.0)
            .smoothing(Smoothing::Auto)
            .sample([0.5], [1.0])
            .fit()
            .unwrap_err();
        assert_eq!(e.to_string(), library.to_string());
    }

    #[test]
    fn parses_with_the_library_and_falls_back_to_the_default() {
        let d = Weighting::Weight(100.0);
        assert_eq!(weighting(None, None, d).unwrap(), d);
        assert_eq!(
            weighting(None, Some("1e-4"), d).unwrap(),
            Weighting::Smoothing(Smoothing::Lambda(1e-4))
        );
        assert_eq!(
            weighting(Some(3.0), None, d).unwrap(),
            Weighting::Weight(3.0)
        );
        let e = weighting(None, Some("gcv"), d).unwrap_err().to_string();
        let library = "gcv".parse::<Smoothing>().unwrap_err().to_string();
        assert_eq!(e, library);
    }
}
