//! The one reader of the CLI's CSV inputs (keyframes, markers, postures, trajectories, hue
//! hints), so that every file follows the same rules:
//!
//! - fields are separated by commas and not quoted (every format is a table of numbers and
//!   short names, so a `"` is an ordinary character);
//! - every field is trimmed of surrounding whitespace;
//! - blank lines and lines whose first non-blank character is `#` are skipped;
//! - records may have different lengths here, so that each format can say which line has the
//!   wrong number of values;
//! - every record keeps its 1-based line number, for messages such as `keys.csv:17: …`.
//!
//! Whether the first record is a header is the format's choice ([`Header`]).

use std::path::Path;

use crate::commands::CliError;

/// One record: its line in the file and its trimmed fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Record {
    /// 1-based line number where the record starts.
    pub line: usize,
    /// The fields, trimmed.
    pub fields: Vec<String>,
}

impl Record {
    /// `name:line`, the location prefix of an error about this record.
    pub fn at(&self, name: &str) -> String {
        format!("{name}:{}", self.line)
    }
}

/// How a format treats its first record.
#[derive(Debug, Clone, Copy)]
pub enum Header {
    /// The first record is always the header.
    Required,
    /// The first record is the header if the predicate says so (given its fields).
    Optional(fn(&[String]) -> bool),
}

/// A parsed file: the header (if the format has one and the file has records) and the rows.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Table {
    /// The header record, if any.
    pub header: Option<Record>,
    /// The data records in file order.
    pub rows: Vec<Record>,
}

/// Split `text` into records by the rules of the module.
pub fn parse(text: &str, header: Header) -> Table {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .quoting(false)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    // The crate's line count skips empty lines, and a record's byte offset is where the
    // reader started looking for it (before any empty lines): its line is that of the first
    // byte from there on that is not a line break.
    let line_starts: Vec<usize> = std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect();
    let line_of = |byte: u64| {
        let from = usize::try_from(byte).unwrap_or(text.len()).min(text.len());
        let start = text.as_bytes()[from..]
            .iter()
            .position(|&b| b != b'\n' && b != b'\r')
            .map_or(text.len(), |k| from + k);
        line_starts.partition_point(|&s| s <= start)
    };
    let mut table = Table::default();
    let mut first = true;
    for record in reader.records() {
        // reading from memory a text that is valid UTF-8 cannot fail
        let Ok(record) = record else { continue };
        let blank = record.len() == 1 && record[0].is_empty();
        // comments are skipped here rather than by the crate, whose line count skips them
        if blank || record.get(0).is_some_and(|f| f.starts_with('#')) {
            continue;
        }
        let row = Record {
            line: record.position().map_or(0, |p| line_of(p.byte())),
            fields: record.iter().map(str::to_string).collect(),
        };
        let is_header = match header {
            Header::Required => first,
            Header::Optional(test) => first && test(&row.fields),
        };
        first = false;
        if is_header {
            table.header = Some(row);
        } else {
            table.rows.push(row);
        }
    }
    table
}

/// The text of the CSV file `path`, naming the file in the error.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    let name = path.display();
    let bytes =
        std::fs::read(path).map_err(|e| CliError::new(&name, format!("cannot read: {e}")))?;
    String::from_utf8(bytes).map_err(|_| CliError::new(&name, "not a text file (invalid UTF-8)"))
}

/// Whether `field` parses as a number (finite or not).
pub fn is_number(field: &str) -> bool {
    field.parse::<f64>().is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(t: &Table) -> Vec<(usize, Vec<&str>)> {
        t.rows
            .iter()
            .map(|r| (r.line, r.fields.iter().map(String::as_str).collect()))
            .collect()
    }

    #[test]
    fn comments_blank_lines_and_whitespace_are_skipped_and_lines_counted() {
        let text = "# c\n t , x \n\n   \n  # indented\n1, 2 ,3\r\n4,5\n";
        let t = parse(text, Header::Required);
        assert_eq!(t.header.as_ref().unwrap().line, 2);
        assert_eq!(t.header.as_ref().unwrap().fields, ["t", "x"]);
        assert_eq!(fields(&t), [(6, vec!["1", "2", "3"]), (7, vec!["4", "5"])]);
    }

    #[test]
    fn an_optional_header_is_taken_only_when_the_predicate_says_so() {
        let numeric = |f: &[String]| !f.iter().all(|f| is_number(f));
        let t = parse("1,2\n3,4\n", Header::Optional(numeric));
        assert!(t.header.is_none());
        assert_eq!(t.rows.len(), 2);
        let t = parse("x,y\n3,4\n", Header::Optional(numeric));
        assert_eq!(t.header.as_ref().unwrap().line, 1);
        assert_eq!(fields(&t), [(2, vec!["3", "4"])]);
        // only the first record can be a header
        let t = parse("1,2\nx,y\n", Header::Optional(numeric));
        assert_eq!(t.rows[1].fields, ["x", "y"]);
    }

    #[test]
    fn quotes_are_ordinary_characters_and_empty_fields_are_kept() {
        let t = parse("a\n\"1,2\"\n,\n", Header::Required);
        assert_eq!(fields(&t), [(2, vec!["\"1", "2\""]), (3, vec!["", ""])]);
        assert_eq!(t.rows[0].at("f.csv"), "f.csv:2");
        assert_eq!(parse("", Header::Required), Table::default());
    }
}
