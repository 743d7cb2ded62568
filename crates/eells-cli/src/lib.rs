//! The `eells` command line tool as a library: the subcommands and the parsers of its input
//! files (problem JSON, keyframe / posture / hint CSV, the `.eells` container), so that the
//! binary (`src/main.rs`), the integration tests and the fuzz targets (`fuzz/`) share them.

pub mod commands;
pub mod container;
pub mod csv_input;
pub mod figure2;
pub mod figure6;
pub mod hue;
pub mod huge_pages;
pub mod ik_figures;
pub mod matrix_market;
pub mod output_dir;
pub mod png_output;
pub mod problem_file;
pub mod progress;
pub mod render;
pub mod result_file;
pub mod surface_report;
pub mod surface_target;
pub mod volume_figure;
