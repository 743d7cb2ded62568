//! Shared code of the fuzz targets: the invariants ([`checks`], also used by the stable
//! regression tests) and structure-aware input generators ([`structured`]).

pub mod checks;
pub mod structured;
