//! `--at TIMES.csv`: the times at which `eells rotations` and `eells sphere-curve` evaluate,
//! in the keys' time unit and in the order given (repeats and any order allowed).
//!
//! Either a CSV with a header that has a column `t` (other columns are ignored) or one number
//! per line without a header; otherwise the rules of [`crate::csv_input`] apply (`#` comments
//! and blank lines skipped, fields trimmed). Every problem is one error `FILE:LINE: message`:
//! a field that is not a number, NaN or ±inf, a header without a `t` column, a row without a
//! `t` field, a headerless line with more than one field, or a file without any time.

use std::path::Path;

use super::{quote, CliError};
use crate::csv_input::{self, is_number, Header};

/// The first record is a header unless its fields are all numbers.
fn is_header(fields: &[String]) -> bool {
    !fields.iter().all(|f| is_number(f))
}

/// Read the times of `path` (see the module docs).
pub fn read_times(path: &Path) -> Result<Vec<f64>, CliError> {
    parse_times(&csv_input::read_text(path)?, &path.display().to_string())
}

/// Parse the text of a times file called `name` (see the module docs).
pub fn parse_times(text: &str, name: &str) -> Result<Vec<f64>, CliError> {
    let table = csv_input::parse(text, Header::Optional(is_header));
    let column = match &table.header {
        Some(h) => {
            let col = h.fields.iter().position(|f| f.eq_ignore_ascii_case("t"));
            Some(col.ok_or_else(|| {
                CliError::new(
                    h.at(name),
                    format!(
                        "the header has no column \"t\" (got {}; or give one number per line \
                         without a header)",
                        h.fields.join(",")
                    ),
                )
            })?)
        }
        None => None,
    };
    let mut times = Vec::with_capacity(table.rows.len());
    for row in &table.rows {
        let at = row.at(name);
        let field = match column {
            Some(c) => row.fields.get(c).ok_or_else(|| {
                CliError::new(&at, format!("no value in column \"t\" (column {})", c + 1))
            })?,
            None if row.fields.len() == 1 => &row.fields[0],
            None => {
                return Err(CliError::new(
                    &at,
                    format!(
                        "{} fields; without a header give one time per line",
                        row.fields.len()
                    ),
                ))
            }
        };
        let t: f64 = field
            .parse()
            .map_err(|_| CliError::new(&at, format!("t: not a number: {}", quote(field))))?;
        if !t.is_finite() {
            return Err(CliError::new(
                &at,
                format!("t: not a finite number: {}", quote(field)),
            ));
        }
        times.push(t);
    }
    if times.is_empty() {
        return Err(CliError::new(name, "no times (an empty file)"));
    }
    Ok(times)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse_times(text, "at.csv").unwrap_err().to_string()
    }

    #[test]
    fn header_or_bare_numbers_in_the_order_given() {
        assert_eq!(
            parse_times("0.5\n0.1\n0.5\n", "a").unwrap(),
            [0.5, 0.1, 0.5]
        );
        assert_eq!(
            parse_times("# c\nid,T\n7, 2\n8,-1e-3\n", "a").unwrap(),
            [2.0, -1e-3]
        );
    }

    #[test]
    fn every_bad_input_names_the_line() {
        assert_eq!(err(""), "at.csv: no times (an empty file)");
        assert_eq!(
            err("t\n# only a header\n"),
            "at.csv: no times (an empty file)"
        );
        assert!(err("time\n1\n").starts_with("at.csv:1: the header has no column \"t\""));
        assert!(err("t\n1\nNaN\n").starts_with("at.csv:3: t: not a finite number"));
        assert!(err("0\ninf\n").starts_with("at.csv:2: t: not a finite number"));
        assert!(err("t\n1\nabc\n").starts_with("at.csv:3: t: not a number: \"abc\""));
        assert!(err("1\n2,3\n").starts_with("at.csv:2: 2 fields"));
        assert!(err("x,t\n1\n").starts_with("at.csv:2: no value in column \"t\""));
    }
}
