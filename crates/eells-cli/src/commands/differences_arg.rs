//! `--differences`: the stencils of the spline on curved N, for the commands that fit maps
//! into spheres or rotations (`rotations`, `sphere-curve`, `map-surface`).

use eells::Differences;

/// `--differences`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DifferencesArg {
    /// Intrinsic second differences Σ c_j log_{Ψ_k}(Ψ_j) (the default on S² and SO(3)): they
    /// charge a jump between neighbours, so antipodal keys give a smooth turn.
    LogMap,
    /// The paper's embedded stencils P(Ψ_k) Σ c_j Ψ_j, to reproduce its figures (a step to
    /// the antipode costs them nothing).
    Embedded,
}

impl DifferencesArg {
    /// The library's value.
    pub fn library(self) -> Differences {
        match self {
            DifferencesArg::LogMap => Differences::LogMap,
            DifferencesArg::Embedded => Differences::Embedded,
        }
    }
}
