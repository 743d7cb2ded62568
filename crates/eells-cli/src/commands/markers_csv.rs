//! Marker files of `eells map-surface`: one marker per line, `u,v,x,y,z[,name]` — a point
//! (u, v) of the unit square and its target (x, y, z) on the surface, optionally a name
//! (any text without commas, e.g. `nose_tip`).
//!
//! The header is optional: a first record whose first field is not a number is taken as the
//! header and must be `u,v,x,y,z` or `u,v,x,y,z,name` (case-insensitive). Otherwise the
//! rules of [`crate::csv_input`] apply. Every problem is reported as `FILE:LINE: message`.

use std::path::Path;

use super::CliError;
use crate::csv_input::{self, Header, Record};

/// One marker: a point of [0, 1]² and its target in R³ (not yet snapped to the surface).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Line of the file it came from (1-based).
    pub line: usize,
    /// Domain point (u, v) ∈ [0, 1]².
    pub uv: [f64; 2],
    /// Target, as given.
    pub target: [f64; 3],
    /// Optional name (empty if none).
    pub name: String,
}

const COLUMNS: [&str; 5] = ["u", "v", "x", "y", "z"];

/// Read and check a marker file: at least one marker, (u, v) inside [0, 1]², finite numbers,
/// no two markers at the same (u, v).
pub fn read_markers(path: &Path) -> Result<Vec<Marker>, CliError> {
    parse_markers(&csv_input::read_text(path)?, &path.display().to_string())
}

/// A first record whose first field is not a number is the header.
fn is_header(fields: &[String]) -> bool {
    !csv_input::is_number(&fields[0])
}

/// Parse the text of a marker file named `name` (used in messages).
pub fn parse_markers(text: &str, name: &str) -> Result<Vec<Marker>, CliError> {
    let table = csv_input::parse(text, Header::Optional(is_header));
    if let Some(h) = &table.header {
        let header: Vec<String> = h.fields.iter().map(|f| f.to_ascii_lowercase()).collect();
        let ok = header.len() >= 5
            && header.len() <= 6
            && header[..5].iter().zip(COLUMNS).all(|(h, c)| h == c)
            && (header.len() == 5 || header[5] == "name");
        if !ok {
            return Err(CliError::new(
                h.at(name),
                format!(
                    "expected the header u,v,x,y,z (or u,v,x,y,z,name) or a marker u,v,x,y,z, got {}",
                    super::quote(&h.fields.join(","))
                ),
            ));
        }
    }
    let mut markers: Vec<Marker> = Vec::new();
    for record in &table.rows {
        let marker = parse_marker(record, name)?;
        if let Some(m) = markers.iter().find(|m| m.uv == marker.uv) {
            return Err(CliError::new(
                record.at(name),
                format!(
                    "(u, v) = ({}, {}) repeats the marker of line {}",
                    super::show(marker.uv[0]),
                    super::show(marker.uv[1]),
                    m.line
                ),
            ));
        }
        markers.push(marker);
    }
    if markers.is_empty() {
        return Err(CliError::new(name, "no markers (expected lines u,v,x,y,z)"));
    }
    Ok(markers)
}

/// One record `u,v,x,y,z[,name]`: finite numbers, (u, v) in [0, 1]².
fn parse_marker(record: &Record, name: &str) -> Result<Marker, CliError> {
    let at = record.at(name);
    let fields = &record.fields;
    if fields.len() != 5 && fields.len() != 6 {
        return Err(CliError::new(
            at,
            format!(
                "expected 5 values u,v,x,y,z (and optionally a name), got {}",
                fields.len()
            ),
        ));
    }
    let mut v = [0.0; 5];
    for (k, col) in COLUMNS.iter().enumerate() {
        let x: f64 = fields[k].parse().map_err(|_| {
            CliError::new(
                &at,
                format!("{col}: not a number: {}", super::quote(&fields[k])),
            )
        })?;
        if !x.is_finite() {
            return Err(CliError::new(
                &at,
                format!("{col}: not a finite number: {x}"),
            ));
        }
        v[k] = x;
    }
    for (k, col) in ["u", "v"].iter().enumerate() {
        if !(0.0..=1.0).contains(&v[k]) {
            return Err(CliError::new(
                &at,
                format!("{col} = {} is outside [0, 1]", super::show(v[k])),
            ));
        }
    }
    Ok(Marker {
        line: record.line,
        uv: [v[0], v[1]],
        target: [v[2], v[3], v[4]],
        name: fields.get(5).cloned().unwrap_or_default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_optional_and_names_are_kept() {
        let a = parse_markers("u,v,x,y,z\n0.1,0.2,1,0,0\n", "m").unwrap();
        let b = parse_markers("# c\n\n0.1,0.2,1,0,0\n", "m").unwrap();
        assert_eq!(a[0].uv, b[0].uv);
        assert_eq!(b[0].line, 3);
        let c = parse_markers("U,V,X,Y,Z,name\n0.5,0.5,0,0,1,nose\n", "m").unwrap();
        assert_eq!(c[0].name, "nose");
    }

    #[test]
    fn errors_name_file_and_line() {
        let e = |t: &str| parse_markers(t, "m.csv").unwrap_err().to_string();
        assert_eq!(
            e("u,v,x,y,z\n0.1,0.2,1,0\n"),
            "m.csv:2: expected 5 values u,v,x,y,z (and optionally a name), got 4"
        );
        assert_eq!(e("1.5,0.2,1,0,0\n"), "m.csv:1: u = 1.5 is outside [0, 1]");
        assert_eq!(
            e("0.5,0.2,NaN,0,0\n"),
            "m.csv:1: x: not a finite number: NaN"
        );
        assert!(e("a,b,c\n").starts_with("m.csv:1: expected the header"));
        assert_eq!(
            e("\n# only\n"),
            "m.csv: no markers (expected lines u,v,x,y,z)"
        );
        assert!(e("0.5,0.5,1,0,0\n0.5,0.5,0,1,0\n").contains("repeats the marker of line 1"));
    }
}
