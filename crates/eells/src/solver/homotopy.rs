//! The paper's gradual approach to N (end of Sec. 3.2), for hard initialisations.
//!
//! Starting from the free solution, the constraint Ψ_k ∈ N is dropped and replaced by the
//! penalty μ Σ_k |Ψ_k − π(Ψ_k)|², whose weight μ grows by ×10 per stage. Each stage takes a few
//! quadratic steps in the embedding coordinates, with everything that depends on Ψ frozen at
//! the current iterate: the tangent projector at a point off N is that of the iso-distance
//! manifold through it, i.e. P(π(Ψ_k)) (the paper's choice); the geodesic distance is replaced
//! by the Euclidean distance to the virtual target ỹ_i = z_i + log_{π(z_i)}(y_i) (Sec. 3.2); the
//! penalty's target π(Ψ_k) is frozen. Ψ thus approaches N gradually while its energy stays low,
//! which avoids the folds that a direct projection of a far-off free solution can create. The
//! Newton iteration on N takes over afterwards.

use super::linalg::{BlockPattern, Cholesky, Ordering};
use super::tuning::HOMOTOPY_STEPS_PER_STAGE;
use super::{memory, DataTerm, Progress, ProgressFn, Stage};
use crate::domain::Grid;
use crate::energy::Terms;
use crate::error::{Error, Result};
use crate::manifold::{tangent_projector, Manifold};

/// The stages of the gradual approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Stages {
    /// Number of penalty stages.
    pub count: usize,
    /// First penalty weight, relative to the mean diagonal of the energy's matrix.
    pub mu0: f64,
}

/// The quadratic problem of one step: p unknowns per node in the embedding.
struct Quadratic<'a> {
    man: &'a dyn Manifold,
    terms: &'a Terms,
    data: &'a DataTerm,
    pattern: BlockPattern,
}

/// Run the penalty stages on `values` (ambient, p per node) in place, reporting each step to
/// `progress` as [`Stage::Gradual`].
pub(crate) fn homotopy(
    grid: &Grid,
    man: &dyn Manifold,
    terms: &Terms,
    data: &DataTerm,
    values: &mut [f64],
    stages: Stages,
    progress: Option<&ProgressFn>,
) -> Result<()> {
    let p = man.ambient_dim();
    let mut groups: Vec<Vec<usize>> = (0..terms.len())
        .map(|t| {
            let mut g = Vec::new();
            terms.group(t, &mut g);
            g
        })
        .collect();
    groups.extend((0..data.len()).map(|i| data.corners_of(i).to_vec()));
    let pattern = BlockPattern::new(grid.len(), p, groups.into_iter())?;
    let order = Ordering::Auto.node_order(grid);
    let mut chol = Cholesky::analyse(&pattern, memory::available(), &order)?;
    let q = Quadratic {
        man,
        terms,
        data,
        pattern,
    };
    let mut scale = None;
    for stage in 0..stages.count {
        for _ in 0..HOMOTOPY_STEPS_PER_STAGE {
            let change = q.step(values, &mut chol, &mut scale, stages.mu0, stage)?;
            if let Some(callback) = progress {
                callback(&Progress {
                    stage: Stage::Gradual,
                    iteration: stage + 1,
                    objective: f64::NAN,
                    max_change: change,
                });
            }
        }
    }
    Ok(())
}

impl Quadratic<'_> {
    /// One quadratic step of `stage` in place; the largest change of a value. `scale` is the
    /// energy matrix's mean diagonal, taken from the first step.
    fn step(
        &self,
        values: &mut [f64],
        chol: &mut Cholesky,
        scale: &mut Option<f64>,
        mu0: f64,
        stage: usize,
    ) -> Result<f64> {
        let p = self.man.ambient_dim();
        let nodes = values.len() / p;
        let (q, proj) = self.frozen(values);
        let mut a = vec![0.0; self.pattern.nnz()];
        let mut rhs = vec![0.0; nodes * p];
        self.energy(&proj, &mut a);
        let mu = *scale.get_or_insert_with(|| {
            let d = self.pattern.diagonal(&a);
            d.iter().sum::<f64>() / d.len() as f64
        }) * mu0
            * 10f64.powi(stage as i32);
        self.data_term(values, &mut a, &mut rhs);
        // penalty μ |Ψ_k − q_k|²
        self.pattern
            .add_diagonal(&mut a, &vec![2.0 * mu; nodes * p]);
        for k in 0..nodes * p {
            rhs[k] += 2.0 * mu * q[k];
        }
        if !chol.factor_solve(&self.pattern, &a, &mut rhs) {
            return Err(Error::Numerical(
                "homotopy stage: system not positive definite".into(),
            ));
        }
        let change = values
            .iter()
            .zip(&rhs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        values.copy_from_slice(&rhs);
        Ok(change)
    }

    /// The frozen quantities of a step: π(Ψ_k) and its tangent projector at every node.
    fn frozen(&self, values: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let p = self.man.ambient_dim();
        let nodes = values.len() / p;
        let mut q = vec![0.0; nodes * p];
        let mut proj = vec![0.0; nodes * p * p];
        for k in 0..nodes {
            self.man
                .project(&values[k * p..(k + 1) * p], &mut q[k * p..(k + 1) * p]);
            tangent_projector(
                self.man,
                &q[k * p..(k + 1) * p],
                &mut proj[k * p * p..(k + 1) * p * p],
            );
        }
        (q, proj)
    }

    /// The energy Σ w |P_c Σ c_j Ψ_j|² with P_c frozen: blocks 2w c_j c_l P_c.
    fn energy(&self, proj: &[f64], a: &mut [f64]) {
        let p = self.man.ambient_dim();
        let mut blk = vec![0.0; p * p];
        for t in 0..self.terms.len() {
            let (idx, coef) = self.terms.stencil(t);
            let w = self.terms.weight(t);
            let c = self.terms.center(t);
            for (aj, &j) in idx.iter().enumerate() {
                for (al, &l) in idx.iter().enumerate() {
                    if j < l {
                        continue;
                    }
                    let cc = 2.0 * w * coef[aj] * coef[al];
                    for e in 0..p * p {
                        let pc = match c {
                            None if e % (p + 1) == 0 => 1.0,
                            None => 0.0,
                            Some(c) => proj[c * p * p + e],
                        };
                        blk[e] = cc * pc;
                    }
                    self.pattern.add_block(a, j, l, &blk);
                }
            }
        }
    }

    /// The data C Σ |z_i − ỹ_i|², ỹ_i = z_i + log_{π(z_i)} y_i: blocks and right-hand side.
    fn data_term(&self, values: &[f64], a: &mut [f64], rhs: &mut [f64]) {
        let p = self.man.ambient_dim();
        let data = self.data;
        let mut blk = vec![0.0; p * p];
        let mut z = vec![0.0; p];
        let mut qz = vec![0.0; p];
        let mut lg = vec![0.0; p];
        for i in 0..data.len() {
            let (ns, ws) = (data.corners_of(i), data.weights_of(i));
            data.interpolate(i, values, p, &mut z);
            self.man.project(&z, &mut qz);
            self.man.log(&qz, &data.y[i * p..(i + 1) * p], &mut lg);
            for (aj, &j) in ns.iter().enumerate() {
                for e in 0..p {
                    rhs[j * p + e] += 2.0 * data.weight_of(i) * ws[aj] * (z[e] + lg[e]);
                }
                for (al, &l) in ns.iter().enumerate() {
                    if j < l {
                        continue;
                    }
                    let cc = 2.0 * data.weight_of(i) * ws[aj] * ws[al];
                    for e in 0..p * p {
                        blk[e] = if e % (p + 1) == 0 { cc } else { 0.0 };
                    }
                    self.pattern.add_block(a, j, l, &blk);
                }
            }
        }
    }
}
