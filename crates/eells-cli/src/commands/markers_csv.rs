//! Marker files of `eells map-surface`: one marker per line, `u,v,x,y,z[,name]` — a point
//! (u, v) of the unit square and its target (x, y, z) on the surface, optionally a name
//! (any text without commas, e.g. `nose_tip`).
//!
//! The header is optional: a first record whose first field is not a number is taken as the
//! header and must start with `u,v,x,y,z` (case-insensitive), followed by any of `name` and a
//! weight column `w` (or `weight`: the marker's sample weight w ≥ 0, default 1) in either
//! order; a file without a header has no weights. Otherwise the rules of [`crate::csv_input`]
//! apply. Every problem is reported as `FILE:LINE: message`.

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
    /// Sample weight w ≥ 0 (1 unless the file has a weight column).
    pub weight: f64,
}

const COLUMNS: [&str; 5] = ["u", "v", "x", "y", "z"];

/// Where the optional columns are: the name and the weight (field indices), and the weight
/// column's name as the header spells it.
#[derive(Debug, Clone, Default)]
struct Layout {
    /// The header's column names, lower case.
    columns: Vec<String>,
    name: Option<usize>,
    weight: Option<(usize, String)>,
}

impl Layout {
    /// The layout of a header, or None if it is not one of this format's.
    fn of(header: &[String]) -> Option<Layout> {
        let lower: Vec<String> = header.iter().map(|f| f.to_ascii_lowercase()).collect();
        if lower.len() < 5 || lower[..5].iter().zip(COLUMNS).any(|(h, c)| h != c) {
            return None;
        }
        let mut layout = Layout {
            columns: lower.clone(),
            ..Layout::default()
        };
        for (i, h) in lower.iter().enumerate().skip(5) {
            match h.as_str() {
                "name" if layout.name.is_none() => layout.name = Some(i),
                "w" | "weight" if layout.weight.is_none() => {
                    layout.weight = Some((i, header[i].clone()))
                }
                _ => return None,
            }
        }
        Some(layout)
    }
}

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
    let layout = match &table.header {
        None => None,
        Some(h) => Some(Layout::of(&h.fields).ok_or_else(|| {
            CliError::new(
                h.at(name),
                format!(
                    "expected the header u,v,x,y,z (then optionally name and w) or a marker \
                     u,v,x,y,z, got {}",
                    super::quote(&h.fields.join(","))
                ),
            )
        })?),
    };
    let mut markers: Vec<Marker> = Vec::new();
    for record in &table.rows {
        let marker = parse_marker(record, name, layout.as_ref())?;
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

/// One record `u,v,x,y,z[,name]` (or as the header's `layout` says): finite numbers, (u, v) in
/// [0, 1]², a weight ≥ 0.
fn parse_marker(record: &Record, name: &str, layout: Option<&Layout>) -> Result<Marker, CliError> {
    let at = record.at(name);
    let fields = &record.fields;
    // a header without a name column still allows a name after the last column
    let (columns, named) = match layout {
        Some(l) => (l.columns.clone(), l.name.is_some()),
        None => (COLUMNS.map(String::from).to_vec(), false),
    };
    let n = columns.len();
    if fields.len() != n && (named || fields.len() != n + 1) {
        let how = if named {
            "as in the header"
        } else {
            "and optionally a name"
        };
        return Err(CliError::new(
            at,
            format!(
                "expected {n} values {} ({how}), got {}",
                columns.join(","),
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
    let name_field = match layout.and_then(|l| l.name) {
        Some(i) => Some(i),
        None => (fields.len() == n + 1).then_some(n),
    };
    let weight = match layout.and_then(|l| l.weight.as_ref()) {
        None => 1.0,
        Some((i, col)) => {
            let w: f64 = fields[*i].parse().map_err(|_| {
                CliError::new(
                    &at,
                    format!("{col}: not a number: {}", super::quote(&fields[*i])),
                )
            })?;
            if !(w.is_finite() && w >= 0.0) {
                return Err(CliError::new(
                    &at,
                    format!(
                        "{col}: a weight must be a finite number ≥ 0, got {}",
                        super::show(w)
                    ),
                ));
            }
            w
        }
    };
    Ok(Marker {
        line: record.line,
        uv: [v[0], v[1]],
        target: [v[2], v[3], v[4]],
        name: name_field.map(|i| fields[i].clone()).unwrap_or_default(),
        weight,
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
        assert_eq!(c[0].weight, 1.0);
        let d = parse_markers("u,v,x,y,z,w,name\n0.5,0.5,0,0,1,2.5,nose\n", "m").unwrap();
        assert_eq!((d[0].weight, d[0].name.as_str()), (2.5, "nose"));
        let e = parse_markers("u,v,x,y,z,name,weight\n0.5,0.5,0,0,1,nose,0\n", "m").unwrap();
        assert_eq!((e[0].weight, e[0].name.as_str()), (0.0, "nose"));
    }

    #[test]
    fn weights_are_checked() {
        let e = |t: &str| parse_markers(t, "m.csv").unwrap_err().to_string();
        assert_eq!(
            e("u,v,x,y,z,w\n0.1,0.2,1,0,0,1\n0.3,0.2,1,0,0,-1\n"),
            "m.csv:3: w: a weight must be a finite number ≥ 0, got -1"
        );
        assert_eq!(
            e("u,v,x,y,z,w\n0.1,0.2,1,0,0,heavy\n"),
            "m.csv:2: w: not a number: \"heavy\""
        );
        assert_eq!(
            e("u,v,x,y,z,w\n0.1,0.2,1,0,0\n"),
            "m.csv:2: expected 6 values u,v,x,y,z,w (and optionally a name), got 5"
        );
        assert_eq!(
            e("u,v,x,y,z,w,name\n0.1,0.2,1,0,0,1\n"),
            "m.csv:2: expected 7 values u,v,x,y,z,w,name (as in the header), got 6"
        );
        let named = parse_markers("u,v,x,y,z,w\n0.1,0.2,1,0,0,3,tip\n", "m").unwrap();
        assert_eq!((named[0].weight, named[0].name.as_str()), (3.0, "tip"));
        assert!(e("u,v,x,y,z,w,weight\n").starts_with("m.csv:1: expected the header"));
    }

    #[test]
    fn errors_name_file_and_line() {
        let e = |t: &str| parse_markers(t, "m.csv").unwrap_err().to_string();
        assert_eq!(
            e("u,v,x,y,z\n0.1,0.2,1,0\n"),
            "m.csv:2: expected 5 values u,v,x,y,z (and optionally a name), got 4"
        );
        assert_eq!(
            e("0.1,0.2,1,0\n"),
            "m.csv:1: expected 5 values u,v,x,y,z (and optionally a name), got 4"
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
