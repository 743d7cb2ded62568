//! Raster figures for the `eells` CLI.
//!
//! 2-D plots are laid out by plotters on [`canvas::Canvas`]; the shaded sphere pictures
//! ([`sphere`]) and the mesh pictures ([`raster`]) are drawn by hand. All of them stroke
//! through the one anti-aliased rasteriser ([`coverage`]) and write with the one embedded
//! font ([`text`]), so no system font, fontconfig or freetype is ever needed.

pub mod canvas;
pub mod coverage;
pub mod frames;
pub mod palette;
pub mod raster;
pub mod sphere;
pub mod text;
pub mod ticks;
