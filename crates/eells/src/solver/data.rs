//! The data term C Σ_i w_i d²(π(Σ_j s_ij Ψ_j), y_i) of eq. (3), with Ψ(x_i) the projection onto N
//! of the multilinear interpolant of the grid values.

use crate::manifold::Manifold;

/// For each datum its interpolation corners and weights, and its target on N.
#[derive(Debug, Clone)]
pub(crate) struct DataTerm {
    /// Grid nodes per datum (2^d on a d-dimensional grid).
    pub corners: usize,
    /// The corner nodes of every datum, `corners` per datum.
    pub nodes: Vec<usize>,
    /// The multilinear weights s_ij, parallel to `nodes`.
    pub weights: Vec<f64>,
    /// Targets in the embedding, p per datum.
    pub y: Vec<f64>,
    /// The sample weights w_i ≥ 0, one per datum.
    pub w: Vec<f64>,
    /// The data weight C.
    pub c: f64,
}

impl DataTerm {
    /// Number of data.
    pub fn len(&self) -> usize {
        self.nodes.len() / self.corners.max(1)
    }

    /// The corner nodes of datum i.
    pub fn corners_of(&self, i: usize) -> &[usize] {
        &self.nodes[i * self.corners..(i + 1) * self.corners]
    }

    /// The interpolation weights of datum i.
    pub fn weights_of(&self, i: usize) -> &[f64] {
        &self.weights[i * self.corners..(i + 1) * self.corners]
    }

    /// C·w_i: the weight of datum i's term.
    pub fn weight_of(&self, i: usize) -> f64 {
        self.c * self.w[i]
    }

    /// The data of positive weight (the others are ignored).
    pub fn active(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(|&i| self.w[i] > 0.0)
    }

    /// The mean weight w̄ of the data of positive weight.
    pub fn mean_active_weight(&self) -> f64 {
        self.w.iter().sum::<f64>() / self.active().count().max(1) as f64
    }

    /// Whether `other` interpolates at the same cells (the same system pattern).
    pub fn same_cells(&self, other: &DataTerm) -> bool {
        self.corners == other.corners && self.nodes == other.nodes
    }

    /// The same cells, weights and C with the targets `y`.
    pub fn with_targets(&self, y: Vec<f64>) -> DataTerm {
        DataTerm { y, ..self.clone() }
    }

    /// Interpolated (off-N) point z_i = Σ_j s_ij Ψ_j.
    pub fn interpolate(&self, i: usize, psi: &[f64], p: usize, z: &mut [f64]) {
        z.iter_mut().for_each(|v| *v = 0.0);
        for (&j, &s) in self.corners_of(i).iter().zip(self.weights_of(i)) {
            for a in 0..p {
                z[a] += s * psi[j * p + a];
            }
        }
    }

    /// Σ_i w_i d²(π(z_i), y_i).
    pub fn misfit(&self, m: &dyn Manifold, psi: &[f64]) -> f64 {
        let p = m.ambient_dim();
        let mut z = vec![0.0; p];
        let mut q = vec![0.0; p];
        (0..self.len())
            .map(|i| {
                self.interpolate(i, psi, p, &mut z);
                m.project(&z, &mut q);
                self.w[i] * m.dist2(&q, &self.y[i * p..(i + 1) * p])
            })
            .sum()
    }
}
