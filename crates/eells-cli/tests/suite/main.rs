//! The integration tests of the `eells` command, one module per subject, in one test binary:
//! they run the real executable on real files.

mod bench_cli;
mod cli;
mod colour;
mod features;
mod fit_derivatives;
mod fit_smoothing;
mod fuzz_regressions;
mod ik;
mod input_and_warnings;
mod keyframes_at;
mod keyframes_cli;
mod map_surface;
mod stops;
mod volume;

use std::process::{Command, Output};

/// The `eells` executable under test.
pub(crate) fn eells() -> Command {
    Command::new(env!("CARGO_BIN_EXE_eells"))
}

/// Success; returns stdout.
pub(crate) fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "status {:?}, stderr {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}
