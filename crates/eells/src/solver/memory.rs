//! How much memory a solve may use and will need: one estimate and one check, made before
//! anything large is allocated.

use crate::error::{DomainPart, Error, Field, Result};

/// Memory the solver may use: `MemAvailable` from /proc/meminfo, or 8 GiB where that is unknown.
pub(crate) fn available() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map(|kb| kb * 1024)
        .unwrap_or(8 << 30)
}

/// `Ok` if `needed` bytes fit in `available` bytes, else [`Error::TooLarge`] with both in MiB.
pub(crate) fn ensure_fits(needed: u64, available: u64) -> Result<()> {
    if needed > available {
        return Err(Error::TooLarge {
            field: Field::Domain(DomainPart::Points(None)),
            needed_mib: needed >> 20,
            available_mib: available >> 20,
        });
    }
    Ok(())
}

/// Cholesky factor values per node per log₂ N on a 2-D grid (measured 11.8 with faer's
/// nested-dissection analysis of the 13-point bi-Laplacian pattern at 2500²), rounded up.
pub(crate) const FILL_PER_LOG_NODES: f64 = 12.5;

/// The parts of a Newton system that set its memory: grid size and dimension, tangent and
/// ambient dimensions of N, the block size of the matrix that is factored (m on the direct
/// path, 1 on the ambient path, whose factor is the scalar matrix's) and how many nodes it has
/// (all on the direct and ambient paths, the coarsest level's on the multigrid path).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SystemSize {
    /// Grid nodes (a float: a product of axis sizes beyond `usize` only has to be refused).
    pub nodes: f64,
    /// Axes of the grid.
    pub grid_dim: usize,
    /// Tangent dimension m of N.
    pub tangent_dim: usize,
    /// Ambient dimension p of N.
    pub ambient_dim: usize,
    /// Block size of the factored matrix.
    pub factor_block: usize,
    /// Nodes of the factored matrix: `nodes`, or the coarsest multigrid level's.
    pub factored_nodes: f64,
    /// Whether a multigrid hierarchy (Galerkin operators, transfers) is held beside the matrix.
    pub hierarchy: bool,
}

impl SystemSize {
    /// Peak-memory estimate of a fit in bytes (saturating), meant never to be below what the
    /// fit will ask for, so that a problem too large is refused before anything is allocated:
    /// - the stencils and block pattern, 25 m² · 16 + 200 + 40 p² bytes per node;
    /// - the Cholesky factor of the grid bi-Laplacian with nested dissection, in doubles: in
    ///   2-D about 12 b² log₂ N values per node (11.8 measured at 2500² with b = 1, the
    ///   count faer's symbolic analysis gives), which the factorisation checks exactly (values and workspace) once the
    ///   pattern is analysed; N^{1/3} more in 3-D; little in 1-D;
    /// - the coarser grids of a coarse-to-fine start, whose solver may exist while the fine
    ///   grid's is prepared: a factor 1 + 1/(2^d − 1) (the sum of the grid sizes 2^{-dk});
    /// - on the multigrid path the factor is the coarsest level's (`factored_nodes`), and the
    ///   hierarchy (Galerkin operators that couple more neighbours on fewer nodes, smoother
    ///   blocks, CG and cycle vectors, transfers) three times the fine pattern plus 200 p
    ///   bytes per node: 32³ → S² then gives 495 MB (measured peak 409 MiB), 64³ 2.6 GB
    ///   (measured 2.2 GiB).
    ///
    /// At 1000² → S² it gives 4.8 GiB on the ambient path (measured peak 2.8 GiB) and
    /// 12.8 GiB on the direct one (measured 8.4 GiB).
    pub fn estimate(&self) -> u64 {
        let n = self.nodes;
        let (m, p) = (self.tangent_dim as f64, self.ambient_dim as f64);
        let per_node_pattern = 25.0 * m * m * 16.0 + 200.0 + 40.0 * p * p;
        let b2 = (self.factor_block * self.factor_block) as f64;
        let f = self.factored_nodes.min(n);
        let fill = match self.grid_dim {
            1 => 5.0 * b2 * 8.0,
            2 => FILL_PER_LOG_NODES * 8.0 * b2 * f.log2().max(1.0),
            _ => 40.0 * b2 * f.powf(1.0 / 3.0) * f.log2().max(1.0),
        };
        let ladder = 1.0 + 1.0 / ((1u64 << self.grid_dim.min(3)) as f64 - 1.0);
        let hierarchy = if self.hierarchy {
            3.0 * per_node_pattern + 200.0 * p
        } else {
            0.0
        };
        let bytes = n * (per_node_pattern + hierarchy) + f * fill * ladder;
        if bytes >= u64::MAX as f64 {
            u64::MAX
        } else {
            bytes as u64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn size(factor_block: usize) -> SystemSize {
        SystemSize {
            nodes: 1e6,
            grid_dim: 2,
            tangent_dim: 2,
            ambient_dim: 3,
            factor_block,
            factored_nodes: 1e6,
            hierarchy: false,
        }
    }

    /// At 1000² → S² the ambient path's estimate stays above its measured peak (2.8 GiB) and
    /// well below the direct path's (8.4 GiB measured), so a machine that holds the ambient fit
    /// is not refused for the direct one's factor.
    #[test]
    fn the_estimate_brackets_the_measured_peaks() {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        let ambient = gib(size(1).estimate());
        let direct = gib(size(2).estimate());
        assert!(ambient > 2.8 && ambient < 6.0, "{ambient}");
        assert!(direct < 14.0, "{direct}");
        assert!(direct > 8.4, "{direct}");
        let huge = SystemSize {
            nodes: 1e300,
            factored_nodes: 1e300,
            ..size(2)
        };
        assert_eq!(huge.estimate(), u64::MAX);
    }

    /// On a box into S² the multigrid path's estimate stays above its measured peaks (409 MiB
    /// at 32³ nodes, 2240 MiB at 64³, coarsest level 9 826 unknowns) without refusing what
    /// fits, and the direct path's, whose 3-D factor grows as N^{4/3} log N, is far larger.
    #[test]
    fn box_estimates_bracket_the_measured_multigrid_peaks() {
        let mib = |nodes: f64, multigrid: bool| {
            let size = SystemSize {
                nodes,
                grid_dim: 3,
                tangent_dim: 2,
                ambient_dim: 3,
                factor_block: 2,
                factored_nodes: if multigrid { 5000.0 } else { nodes },
                hierarchy: multigrid,
            };
            (size.estimate() >> 20) as f64
        };
        let (small, large) = (mib(32768.0, true), mib(262144.0, true));
        assert!(small > 409.0 && small < 800.0, "{small}");
        assert!(large > 2240.0 && large < 4000.0, "{large}");
        assert!(mib(262144.0, false) > 10.0 * large);
    }

    #[test]
    fn the_check_reports_mebibytes() {
        assert!(ensure_fits(10, 10).is_ok());
        match ensure_fits(3 << 20, 2 << 20) {
            Err(Error::TooLarge {
                needed_mib,
                available_mib,
                ..
            }) => assert_eq!((needed_mib, available_mib), (3, 2)),
            other => panic!("{other:?}"),
        }
    }
}
