//! The one error type of the crate, and the typed location of an invalid input.

/// Everything that can go wrong when setting up or solving a spline problem.
///
/// Invalid input is [`Error::Invalid`], naming the offending input by a typed [`Field`]; its
/// `Display` is `<field>: <message>` with the field's name as the command line's PROBLEM.json
/// and the Python package spell it (`data[3].y`, `domain.points[1]`), so that every edge prints
/// the same message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A user-supplied value is unusable.
    #[error("{field}: {message}")]
    Invalid {
        /// Which input.
        field: Field,
        /// What is wrong with it.
        message: String,
    },
    /// The problem would need more memory than is available.
    #[error(
        "{field}: problem too large: needs about {needed_mib} MiB, {available_mib} MiB available"
    )]
    TooLarge {
        /// The input responsible: the grid's node count, or the manifold's dimension where even
        /// the smallest grid would not fit.
        field: Field,
        /// Estimated peak memory of the solve.
        needed_mib: u64,
        /// Memory the solver may use.
        available_mib: u64,
    },
    /// The linear algebra failed (a factorisation that should be positive definite was not).
    #[error("solver: {0}")]
    Numerical(String),
}

/// Which input an error is about, in the library's own terms.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Field {
    /// The domain M, or one of its parameters.
    Domain(DomainPart),
    /// The manifold N, or a part of its description.
    Manifold(ManifoldPart),
    /// The data as a whole (none given).
    Data,
    /// Datum `index`: its point in M or its value on N.
    Sample {
        /// Which datum (0-based, in the order given).
        index: usize,
        /// Which part of it.
        part: SamplePart,
    },
    /// A point at which a spline is evaluated (`axis`: one coordinate of it on a grid with
    /// several axes).
    Point {
        /// The coordinate, on grids with more than one axis.
        axis: Option<usize>,
    },
    /// The order ν of a derivative asked of a spline (one entry per domain axis).
    Derivative,
    /// Grid values given for an objective.
    Values,
    /// The data weight C.
    Weight,
    /// The smoothing control ([`crate::Smoothing`]).
    Smoothing,
    /// How stencils combine values ([`crate::Differences`]).
    Differences,
    /// The metric on M (`Some(k)`: its value at node k).
    Metric(Option<usize>),
    /// An edge metric's gain.
    EdgeGain,
    /// An edge metric's blur.
    EdgeBlur,
    /// The image an edge metric is built from.
    Image,
    /// Channel `c` of that image.
    Channel(usize),
    /// The solver's tolerance.
    Tolerance,
    /// The step regulariser's relative weight.
    Ridge,
    /// The first penalty weight of the gradual approach.
    HomotopyWeight,
    /// An input named by the program that reads it: a command-line flag, a path in its own file
    /// format, an application's parameter.
    Input(String),
}

/// A part of the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum DomainPart {
    /// The domain as a whole (its number of axes, of nodes).
    Whole,
    /// The kind of domain (interval, rectangle, circle, cuboid).
    Kind,
    /// The lower end of an axis (`Some(a)`: axis a of a domain with several axes).
    Lo(Option<usize>),
    /// The upper end of an axis.
    Hi(Option<usize>),
    /// The node count of an axis.
    Points(Option<usize>),
}

/// A part of a manifold's description.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum ManifoldPart {
    /// The manifold as a whole.
    Whole,
    /// Its kind (sphere, so3, …).
    Kind,
    /// Its dimension.
    Dim,
    /// A product's list of factors.
    Factors,
    /// The file of a mesh surface.
    Path,
    /// A part of factor `index` of a product.
    Factor(usize, Box<ManifoldPart>),
}

/// A part of a datum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SamplePart {
    /// Its point in M (`axis`: one coordinate of it on a grid with several axes).
    X {
        /// The coordinate, on grids with more than one axis.
        axis: Option<usize>,
    },
    /// Its value on N.
    Y,
    /// Its weight w_i.
    W,
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: Field, message: impl Into<String>) -> Self {
        Error::Invalid {
            field,
            message: message.into(),
        }
    }

    /// The field an invalid or too large input is about.
    pub fn field(&self) -> Option<&Field> {
        match self {
            Error::Invalid { field, .. } | Error::TooLarge { field, .. } => Some(field),
            Error::Numerical(_) => None,
        }
    }

    /// The same error about the field `f` makes of its field (e.g. a point's error named as
    /// the datum it belongs to).
    pub fn map_field(self, f: impl FnOnce(Field) -> Field) -> Self {
        match self {
            Error::Invalid { field, message } => Error::Invalid {
                field: f(field),
                message,
            },
            Error::TooLarge {
                field,
                needed_mib,
                available_mib,
            } => Error::TooLarge {
                field: f(field),
                needed_mib,
                available_mib,
            },
            other => other,
        }
    }
}

/// Result with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
