//! The paper's gradual approach to N (end of Sec. 3.2), for hard initialisations.
//!
//! Starting from the free solution, the constraint Ψ_k ∈ N is dropped and replaced by the
//! penalty μ Σ_k |Ψ_k − π(Ψ_k)|², whose weight μ grows by ×10 per stage. Each stage takes a few
//! quadratic steps in the embedding coordinates, with everything that depends on Ψ frozen at
//! the current iterate: the tangent projector at a point off N is that of the iso-distance
//! manifold through it, i.e. P(π(Ψ_k)) (the paper's choice); the geodesic distance is
//! replaced by the Euclidean distance to the virtual target ỹ_i = z_i + log_{π(z_i)}(y_i)
//! (Sec. 3.2); the penalty's target π(Ψ_k) is frozen. Ψ thus approaches N gradually while its
//! energy stays low, which avoids the folds that a direct projection of a far-off free solution
//! can create. The Newton iteration on N takes over afterwards.

use super::linear::{BlockPattern, Cholesky};
use super::{available_memory, DataTerm};
use crate::domain::Grid;
use crate::energy::{Terms, NO_CENTER};
use crate::error::{Error, Result};
use crate::manifold::{tangent_projector, Manifold};

/// Quadratic steps per penalty stage.
const STEPS_PER_STAGE: usize = 3;

/// Run `stages` penalty stages from the relative weight `mu0` on `values` (ambient, p per
/// node) in place.
pub fn homotopy(
    grid: &Grid,
    man: &dyn Manifold,
    terms: &Terms,
    data: &DataTerm,
    values: &mut [f64],
    (stages, mu0): (usize, f64),
    progress: Option<&super::ProgressFn>,
) -> Result<()> {
    if !(mu0.is_finite() && mu0 > 0.0) {
        return Err(Error::invalid("init.mu0", "must be a positive number"));
    }
    let p = man.ambient_dim();
    let nodes = grid.len();
    let mut groups: Vec<Vec<usize>> = (0..terms.len())
        .map(|t| {
            let mut g = terms.stencil(t).0.to_vec();
            if terms.center[t] != NO_CENTER && !g.contains(&terms.center[t]) {
                g.push(terms.center[t]);
            }
            g
        })
        .collect();
    groups.extend(
        (0..data.len()).map(|i| data.nodes[i * data.corners..(i + 1) * data.corners].to_vec()),
    );
    let pattern = BlockPattern::new(nodes, p, groups.into_iter())?;
    let order = super::Ordering::Auto.node_order(grid);
    let mut chol = Cholesky::analyse(&pattern, available_memory(), order.as_deref())?;
    let mut proj = vec![0.0; nodes * p * p];
    let mut q = vec![0.0; nodes * p];
    let mut blk = vec![0.0; p * p];
    let mut scale = None;
    for stage in 0..stages {
        for _ in 0..STEPS_PER_STAGE {
            for k in 0..nodes {
                man.project(&values[k * p..(k + 1) * p], &mut q[k * p..(k + 1) * p]);
                tangent_projector(
                    man,
                    &q[k * p..(k + 1) * p],
                    &mut proj[k * p * p..(k + 1) * p * p],
                );
            }
            let mut a = vec![0.0; pattern.nnz()];
            let mut rhs = vec![0.0; nodes * p];
            // energy Σ w |P_c Σ c_j Ψ_j|², P_c frozen: blocks w c_j c_l P_c
            for t in 0..terms.len() {
                let (idx, coef) = terms.stencil(t);
                let w = terms.weight[t];
                let c = terms.center[t];
                for (aj, &j) in idx.iter().enumerate() {
                    for (al, &l) in idx.iter().enumerate() {
                        if j < l {
                            continue;
                        }
                        let cc = 2.0 * w * coef[aj] * coef[al];
                        for e in 0..p * p {
                            let pc = if c == NO_CENTER {
                                if e % (p + 1) == 0 {
                                    1.0
                                } else {
                                    0.0
                                }
                            } else {
                                proj[c * p * p + e]
                            };
                            blk[e] = cc * pc;
                        }
                        pattern.add_block(&mut a, j, l, &blk);
                    }
                }
            }
            let mu = *scale.get_or_insert_with(|| {
                let d = pattern.diagonal(&a);
                d.iter().sum::<f64>() / d.len() as f64
            }) * mu0
                * 10f64.powi(stage as i32);
            // data: C Σ |z_i − ỹ_i|², ỹ_i = z_i + log_{π(z_i)} y_i
            let mut z = vec![0.0; p];
            let mut qz = vec![0.0; p];
            let mut lg = vec![0.0; p];
            for i in 0..data.len() {
                let ns = &data.nodes[i * data.corners..(i + 1) * data.corners];
                let ws = &data.weights[i * data.corners..(i + 1) * data.corners];
                data.interpolate(i, values, p, &mut z);
                man.project(&z, &mut qz);
                man.log(&qz, &data.y[i * p..(i + 1) * p], &mut lg);
                for (aj, &j) in ns.iter().enumerate() {
                    for e in 0..p {
                        rhs[j * p + e] += 2.0 * data.c * ws[aj] * (z[e] + lg[e]);
                    }
                    for (al, &l) in ns.iter().enumerate() {
                        if j < l {
                            continue;
                        }
                        let cc = 2.0 * data.c * ws[aj] * ws[al];
                        for e in 0..p * p {
                            blk[e] = if e % (p + 1) == 0 { cc } else { 0.0 };
                        }
                        pattern.add_block(&mut a, j, l, &blk);
                    }
                }
            }
            // penalty μ |Ψ_k − q_k|²
            pattern.add_diagonal(&mut a, &vec![2.0 * mu; nodes * p]);
            for k in 0..nodes * p {
                rhs[k] += 2.0 * mu * q[k];
            }
            if !chol.factor_solve(&pattern, &a, &mut rhs) {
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
            if let Some(callback) = progress {
                callback(&super::Progress {
                    stage: super::Stage::Gradual,
                    iteration: stage + 1,
                    objective: f64::NAN,
                    max_change: change,
                });
            }
        }
    }
    Ok(())
}
