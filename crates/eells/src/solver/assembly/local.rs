//! A dense local gradient and Hessian over one stencil's nodes, scattered into the global system.

use crate::solver::linalg::BlockPattern;

/// The local system of one term: its nodes (the stencil's, and its centre), gradient and, where
/// wanted, Hessian.
#[derive(Default)]
pub(super) struct LocalSystem {
    /// Whether the Hessian is wanted (false: gradient only; `add` and the block scatter skip).
    hessian: bool,
    nodes: Vec<usize>,
    /// Local gradient, m per node.
    pub g: Vec<f64>,
    h: Vec<f64>,
    blk: Vec<f64>,
}

impl LocalSystem {
    /// An empty local system that collects the Hessian too if `hessian`.
    pub fn new(hessian: bool) -> Self {
        LocalSystem {
            hessian,
            ..Default::default()
        }
    }

    /// Start a term over the nodes `idx` and its `center` (if not among them), m per node.
    pub fn reset(&mut self, idx: &[usize], center: Option<usize>, m: usize) {
        self.nodes.clear();
        self.nodes.extend_from_slice(idx);
        if let Some(c) = center {
            if !self.nodes.contains(&c) {
                self.nodes.push(c);
            }
        }
        let s = self.nodes.len() * m;
        self.g.clear();
        self.g.resize(s, 0.0);
        self.h.clear();
        if self.hessian {
            self.h.resize(s * s, 0.0);
        }
    }

    /// Whether the Hessian is collected.
    pub fn wants_hessian(&self) -> bool {
        self.hessian
    }

    /// Position of `node` in the local system (it must be one of the term's nodes).
    pub fn slot(&self, node: usize) -> usize {
        self.nodes
            .iter()
            .position(|&n| n == node)
            .expect("node in stencil")
    }

    /// Add `v` to the Hessian entry (local node la, coordinate a; local node lb, coordinate b).
    pub fn add(&mut self, la: usize, lb: usize, a: usize, b: usize, v: f64) {
        if !self.hessian {
            return;
        }
        let s = self.g.len();
        let m = s / self.nodes.len();
        self.h[(la * m + a) * s + lb * m + b] += v;
    }

    /// Add the local gradient to `grad` and (with the Hessian) its blocks to `values`.
    pub fn scatter(
        &mut self,
        pattern: &BlockPattern,
        values: &mut [f64],
        grad: &mut [f64],
        m: usize,
    ) {
        let s = self.g.len();
        let mut blk = std::mem::take(&mut self.blk);
        blk.resize(m * m, 0.0);
        for (la, &i) in self.nodes.iter().enumerate() {
            for a in 0..m {
                grad[i * m + a] += self.g[la * m + a];
            }
            if !self.hessian {
                continue;
            }
            for (lb, &j) in self.nodes.iter().enumerate() {
                if i < j {
                    continue;
                }
                for a in 0..m {
                    for b in 0..m {
                        blk[a * m + b] = self.h[(la * m + a) * s + lb * m + b];
                    }
                }
                if i == j {
                    // symmetrise the diagonal block
                    for a in 0..m {
                        for b in 0..a {
                            let v = 0.5 * (blk[a * m + b] + blk[b * m + a]);
                            blk[a * m + b] = v;
                            blk[b * m + a] = v;
                        }
                    }
                }
                pattern.add_block(values, i, j, &blk);
            }
        }
        self.blk = blk;
    }
}
