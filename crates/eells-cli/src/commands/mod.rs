//! The subcommands, and the one error type they return.

pub mod bench;
mod bench_reference;
mod bench_volume;
pub mod colorize;
pub mod compress;
pub mod demo;
pub mod differences_arg;
pub mod fit;
pub mod ik;
pub mod keyframes;
pub mod keys_csv;
pub mod map_surface;
pub mod markers_csv;
pub mod smoothing_args;
pub mod stop_args;
pub mod times_csv;

use std::fmt;
use std::io::Write;
use std::path::Path;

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

/// User input quoted for an error message, the same in every edge (`eells::spec::quote`).
pub use eells::spec::quote;

/// A number for an error message, the same in every edge (`eells::spec::show`).
pub use eells::spec::show;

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

/// Write `bytes` to a temporary file next to `path` and rename it into place, so that `path`
/// is either the complete result or untouched.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let fail = |e: std::io::Error| CliError::new(path.display(), format!("cannot write: {e}"));
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".eells-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(fail)?;
    tmp.write_all(bytes).map_err(fail)?;
    tmp.as_file().sync_all().map_err(fail)?;
    #[cfg(unix)]
    {
        // tempfile creates 0600; a result file is an ordinary file.
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(fail)?;
    }
    tmp.persist(path).map_err(|e| fail(e.error))?;
    Ok(())
}

/// Read an image file, naming the file in the error.
pub fn read_image(path: &Path) -> Result<image::DynamicImage, CliError> {
    image::ImageReader::open(path)
        .map_err(|e| CliError::new(path.display(), format!("cannot read: {e}")))?
        .with_guessed_format()
        .map_err(|e| CliError::new(path.display(), format!("cannot read: {e}")))?
        .decode()
        .map_err(|e| CliError::new(path.display(), format!("not a readable image: {e}")))
}
