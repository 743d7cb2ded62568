//! The one error type of the crate.

/// Everything that can go wrong when setting up or solving a spline problem.
///
/// Invalid user input is always [`Error::Invalid`], naming the offending field with a
/// JSON-like path (`data[3].y`, `domain.points[1]`) so that a command line can print
/// `error: <field>: <message>` unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A user-supplied value is unusable.
    #[error("{field}: {message}")]
    Invalid {
        /// Path of the field, e.g. `data[2].x`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// The problem would need more memory than is available.
    #[error(
        "{field}: problem too large: needs about {needed_mib} MiB, {available_mib} MiB available"
    )]
    TooLarge {
        /// Path of the field responsible (usually `domain.points`).
        field: String,
        /// Estimated peak memory of the solve.
        needed_mib: u64,
        /// Memory the solver may use.
        available_mib: u64,
    },
    /// The linear algebra failed (a factorisation that should be positive definite was not).
    #[error("solver: {0}")]
    Numerical(String),
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// Prefix the field path, e.g. `y` becomes `data[3].y`.
    pub fn within(self, prefix: &str) -> Self {
        match self {
            Error::Invalid { field, message } => Error::Invalid {
                field: if field.is_empty() {
                    prefix.to_string()
                } else if field.starts_with('[') {
                    format!("{prefix}{field}")
                } else {
                    format!("{prefix}.{field}")
                },
                message,
            },
            Error::TooLarge {
                field,
                needed_mib,
                available_mib,
            } => Error::TooLarge {
                field: format!("{prefix}.{field}"),
                needed_mib,
                available_mib,
            },
            other => other,
        }
    }
}

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
