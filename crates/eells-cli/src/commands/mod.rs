//! The subcommands, and the one error type they return.

pub mod demo;
pub mod fit;
pub mod ik;
pub mod keyframes;
mod keys_csv;

use std::fmt;

/// A failed command: printed as `error: <message>`, exit status 2. The message is always
/// `<field path>: <what is wrong>`, one line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CliError {
    message: String,
}

impl CliError {
    /// An error about `field` (a JSON path, a file name or a command-line flag).
    pub fn new(field: impl fmt::Display, message: impl fmt::Display) -> Self {
        CliError {
            message: one_line(&format!("{field}: {message}")),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}

/// The library's messages are passed through unchanged.
impl From<eells::Error> for CliError {
    fn from(e: eells::Error) -> Self {
        CliError {
            message: one_line(&e.to_string()),
        }
    }
}

/// Collapse line breaks so that an error is always exactly one line on stderr.
pub fn one_line(s: &str) -> String {
    if s.contains(['\n', '\r']) {
        s.split(['\n', '\r'])
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join(" ")
    } else {
        s.to_string()
    }
}
