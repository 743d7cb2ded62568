//! The integration tests of the `eells` library, one module per subject, in one test binary.

mod common;

mod ambient;
mod angles_outside_pi;
mod banded;
mod evaluation;
mod features;
mod hard_cases;
mod input_tolerance;
mod invalid_input;
mod jumps;
mod log_map;
#[cfg(feature = "mesh")]
mod mesh;
#[cfg(feature = "mesh")]
mod mesh_input;
mod metric;
mod multigrid;
mod properties;
mod rotations_and_angles;
mod scipy_smoothing;
mod smoothing;
mod solver_paths;
mod sphere;
