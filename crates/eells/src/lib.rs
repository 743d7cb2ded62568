//! eells: manifold-valued thin-plate splines.
pub mod error;
pub mod manifold;

pub use error::{Error, Result};
pub use manifold::Manifold;
