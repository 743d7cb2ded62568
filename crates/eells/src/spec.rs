//! Domains, manifolds and metrics by name: the specs the command line and the Python package build
//! from, and the limits user input is held to.
//!
//! A problem file says `{"kind": "sphere", "dim": 2}`, a Python script `eells.Sphere(2)`; both
//! read their own syntax into a [`ManifoldSpec`] (or a [`DomainSpec`]) and call `build`, so
//! that they accept the same kinds under the same names, apply the same limits and report the
//! same messages. The specs are plain values without a parser of their own.
//!
//! Errors are [`Error::Invalid`] about a typed [`Field`] (`Field::Manifold(ManifoldPart::Dim)`,
//! a product factor's part, `Field::Domain(DomainPart::Points(Some(1)))`), shown as a problem
//! file names it (`manifold.dim`, `manifold.factors[0].kind`, `domain.points[1]`); an edge
//! with names of its own (a command-line flag) maps the field. The keys of a problem file's
//! objects are in [`field`].

mod domain_spec;
mod manifold_spec;
mod metric_spec;
mod names;

pub use domain_spec::{per_axis, DomainKind, DomainSpec};
#[cfg(feature = "mesh")]
pub use manifold_spec::{read_mesh_surface, read_smooth_mesh_surface};
pub use manifold_spec::{ManifoldKind, ManifoldSpec, SurfaceModel};
pub use metric_spec::MetricSpec;

use crate::error::{Error, Field};

// ---------------------------------------------------------------------------------------------
// The limits.

/// Largest dimension of a manifold, and of a product's factors together. Anything near it is
/// far too large for memory anyway; the cap keeps the memory estimate's per-node m² and p²
/// from overflowing before [`crate::Problem::check_memory`] can refuse the problem.
pub const MAX_MANIFOLD_DIM: usize = 1 << 16;

/// Deepest nesting of products (a product of products … of depth 1 is a plain product). A
/// nested product is the flat product of its factors, so depth adds nothing; the cap bounds
/// the recursion on user input.
pub const MAX_PRODUCT_DEPTH: usize = 8;

/// Largest number of grid nodes (2^31): far above what fits in memory with the solver's
/// factorisation (memory is checked separately and more tightly by
/// [`crate::Problem::check_memory`]); it keeps
/// node counts and indices far from overflowing.
pub const MAX_NODES: usize = 1 << 31;

/// Fewest nodes on an interval axis: the node spacing (hi − lo)/(points − 1) needs two.
pub const MIN_INTERVAL_POINTS: usize = 2;

/// Fewest nodes on a periodic axis: with fewer, a node's two neighbours would coincide.
pub const MIN_PERIODIC_POINTS: usize = 3;

/// Longest piece of user input echoed in a message, in characters (after escaping), so that
/// an error stays one short line whatever the input.
pub const QUOTE_LIMIT: usize = 40;

// ---------------------------------------------------------------------------------------------
// The field names.

/// The field names of spec errors (one place, so that they can become a typed enum).
///
/// All but [`DOMAIN`](field::DOMAIN) and [`MANIFOLD`](field::MANIFOLD) are relative to a
/// spec; those two name a problem's parts, under which an edge reports a spec's errors and the
/// memory check's.
pub mod field {
    /// The name of the kind (`"sphere"`, `"rectangle"`).
    pub const KIND: &str = "kind";
    /// The dimension of a euclidean space, sphere or torus.
    pub const DIM: &str = "dim";
    /// The factors of a product.
    pub const FACTORS: &str = "factors";
    /// The file of a mesh.
    pub const PATH: &str = "path";
    /// A mesh manifold's surface model.
    pub const MODEL: &str = "model";
    /// The lower ends of a domain's axes.
    pub const LO: &str = "lo";
    /// The upper ends of a domain's axes.
    pub const HI: &str = "hi";
    /// The node counts of a domain's axes.
    pub const POINTS: &str = "points";
    /// A problem's domain (the grid's own messages are under this name).
    pub const DOMAIN: &str = "domain";
    /// A problem's manifold.
    pub const MANIFOLD: &str = "manifold";
    /// A problem's metric on the domain (Appendix D).
    pub const METRIC: &str = "metric";
    /// A metric's values, one per grid node.
    pub const VALUES: &str = "values";
    /// The image of an edge metric.
    pub const EDGE_IMAGE: &str = "edge_image";
    /// The gain of an edge metric (the command line's `--edge-gain`).
    pub const EDGE_GAIN: &str = "edge_gain";
    /// The Gaussian blur of an edge metric, in pixels (the command line's `--edge-blur`).
    pub const EDGE_BLUR: &str = "edge_blur";

    /// Factor `i` of a product: `factors[i]`.
    pub fn factor(i: usize) -> String {
        format!("{FACTORS}[{i}]")
    }
}

// ---------------------------------------------------------------------------------------------
// Messages.

/// `unknown kind "name" (expected one of: a, b, c)` about the kind field `kind`.
fn unknown_kind(kind: Field, name: &str, kinds: &[&str]) -> Error {
    Error::invalid(
        kind,
        format!(
            "unknown kind {} (expected one of: {})",
            quote(name),
            kinds.join(", ")
        ),
    )
}

/// A number for an error message: plain when of ordinary size, in exponent form when very large
/// or small, so that a message stays short (`1e300`, not 301 digits).
pub fn show(x: f64) -> String {
    if x != 0.0 && x.is_finite() && (x.abs() >= 1e15 || x.abs() < 1e-5) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `s` quoted for an error message (`"abc"`), escaped, and cut to [`QUOTE_LIMIT`] characters
/// (`"abc…"`) between whole escapes, so that an error stays one short line whatever the input.
/// The escaped characters are counted: a control character prints as `\u{18}`, and a limit on
/// input characters alone let 40 of them make a 320-character message. Every edge quotes user
/// input with it, so their messages agree.
pub fn quote(s: &str) -> String {
    let escaped: String = s.chars().flat_map(char::escape_debug).collect();
    if escaped.chars().count() <= QUOTE_LIMIT {
        return format!("\"{escaped}\"");
    }
    let mut out = String::from("\"");
    let mut shown = 0;
    for c in s.chars() {
        let e: String = c.escape_debug().collect();
        let n = e.chars().count();
        if shown + n > QUOTE_LIMIT - 1 {
            break;
        }
        shown += n;
        out.push_str(&e);
    }
    out.push_str("…\"");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_escapes_and_cuts() {
        assert_eq!(quote("box"), "\"box\"");
        assert_eq!(quote("a\"b\n"), "\"a\\\"b\\n\"");
        let long = "x".repeat(50);
        assert_eq!(quote(&long), format!("\"{}…\"", "x".repeat(39)));
        // a control character escapes to six characters and is not cut in half
        let q = quote(&"\u{18}".repeat(10));
        assert_eq!(q, format!("\"{}…\"", "\\u{18}".repeat(6)));
    }

    #[test]
    fn unknown_kinds_list_the_known_ones() {
        let kind = Field::Manifold(crate::error::ManifoldPart::Kind);
        let e = unknown_kind(kind, "sphear", &["euclidean", "sphere"]);
        assert_eq!(
            e.to_string(),
            "manifold.kind: unknown kind \"sphear\" (expected one of: euclidean, sphere)"
        );
    }
}
