//! The posture model q_pred: R² → (S¹)ⁿ of Sec. 4.2 — an Eells spline from a task-space
//! rectangle into the torus, learnt from example postures (x, y, q_1 … q_n).
//!
//! Because the values live on the torus, an example with q_1 = 3.1 next to one with
//! q_1 = −3.1 is a small step (0.08 rad through ±π), and the spline passes through ±π
//! without a seam. The same data fitted by an ordinary thin-plate spline on the raw angles
//! ([`AngleSpace::Raw`], the Euclidean manifold R^n) has to go the long way round, through 0
//! — Fig. 3d of the paper, reproduced by `eells ik`.

use std::f64::consts::PI;

use eells::error::Field;
use eells::manifold::{Euclidean, Torus};
use eells::{Differences, Error, Grid, Problem, Result, SolverOptions, Spline};

use crate::robotics::kinematics::{torus_distance, wrap, PlanarChain};
use crate::Weighting;

/// One example posture: the tip position it was recorded at and its joint angles.
#[derive(Debug, Clone, PartialEq)]
pub struct PostureExample {
    /// Task-space position (x, y).
    pub x: [f64; 2],
    /// Joint angles q_1 … q_n (radians; any representative of the angle).
    pub q: Vec<f64>,
}

/// Where the spline takes its values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngleSpace {
    /// The torus (S¹)ⁿ: the Eells spline (the model of the paper).
    Torus,
    /// Raw angles in Rⁿ: the ordinary thin-plate spline (for comparison only).
    Raw,
}

/// The spline's domain, resolution and data weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostureOptions {
    /// Lower-left corner of the task-space rectangle.
    pub lo: [f64; 2],
    /// Upper-right corner.
    pub hi: [f64; 2],
    /// Grid nodes per axis.
    pub nodes: [usize; 2],
    /// How the examples are weighed: a raw C of eq. (3) (the default, see
    /// [`PostureOptions::for_chain`]) or a smoothing.
    pub weighting: Weighting,
    /// Solver settings of the fits (stops: `tolerance`, `max_iterations`).
    pub solver: SolverOptions,
}

/// Data weight of [`PostureOptions::for_chain`]: C = 1e4 on the square [−1.1, 1.1]² (scaled
/// by 1/reach² for other chains, since C scales like 1/L² on rectangles). The examples of
/// Fig. 3c conflict strongly at x = 0 (bent right next to bent left); with this weight the
/// fitted spline reproduces every one of the 15 training postures within 0.05 rad (geodesic
/// distance on (S¹)³; measured 0.020 rad, see the test
/// `spline_reproduces_training_postures`), while staying smooth between them.
pub const POSTURE_WEIGHT: f64 = 1e4;

impl PostureOptions {
    /// The square [−1.1 R, 1.1 R]² around the base (R = reach), 41 × 41 nodes,
    /// raw weight C = [`POSTURE_WEIGHT`] / R².
    pub fn for_chain(chain: &PlanarChain) -> Self {
        let r = 1.1 * chain.reach();
        PostureOptions {
            lo: [-r, -r],
            hi: [r, r],
            nodes: [41, 41],
            weighting: Weighting::Weight(POSTURE_WEIGHT / (chain.reach() * chain.reach())),
            solver: SolverOptions::default(),
        }
    }
}

/// A learnt map from task-space positions to preferred postures.
#[derive(Debug, Clone)]
pub struct PostureModel {
    chain: PlanarChain,
    examples: Vec<PostureExample>,
    space: AngleSpace,
    spline: Spline,
}

impl PostureModel {
    /// Fit the Eells spline into (S¹)ⁿ (n = the chain's joints) to the examples.
    pub fn fit(
        chain: &PlanarChain,
        examples: &[PostureExample],
        options: &PostureOptions,
    ) -> Result<Self> {
        Self::fit_in(chain, examples, options, AngleSpace::Torus)
    }

    /// Fit in the given angle space ([`AngleSpace::Raw`]: thin-plate spline on raw angles).
    pub fn fit_in(
        chain: &PlanarChain,
        examples: &[PostureExample],
        options: &PostureOptions,
        space: AngleSpace,
    ) -> Result<Self> {
        let n = chain.joints();
        if examples.is_empty() {
            return Err(Error::invalid(
                crate::input("examples"),
                "needs at least one posture",
            ));
        }
        for (i, e) in examples.iter().enumerate() {
            if e.q.len() != n {
                return Err(Error::invalid(
                    crate::input(format!("examples[{i}].q")),
                    format!("expected {n} joint angles, got {}", e.q.len()),
                ));
            }
        }
        let grid = Grid::rectangle(options.lo, options.hi, options.nodes)?;
        // log-map differences on the torus: the energy is quadratic in the lifted angles, so
        // Newton needs a step or two where the embedded stencil's chord measure takes dozens
        let problem = match space {
            AngleSpace::Torus => Problem::new(grid, Torus::new(n)).differences(Differences::LogMap),
            AngleSpace::Raw => Problem::new(grid, Euclidean::new(n)),
        }
        .options(options.solver);
        let mut problem = options.weighting.apply(problem);
        for e in examples {
            // raw angles are taken as given in (−π, π], as a recording would store them
            let q: Vec<f64> = e.q.iter().map(|&a| wrap(a)).collect();
            problem = problem.sample(e.x, q);
        }
        // the data are the examples: `data[3].y` is `examples[3].y`
        let spline = problem.fit().map_err(|e| {
            e.map_field(|f| match f {
                Field::Sample { .. } => crate::input(f.to_string().replacen("data", "examples", 1)),
                other => other,
            })
        })?;
        Ok(PostureModel {
            chain: chain.clone(),
            examples: examples.to_vec(),
            space,
            spline,
        })
    }

    /// The preferred posture at task-space position `x`, angles in (−π, π].
    pub fn predict(&self, x: [f64; 2]) -> Result<Vec<f64>> {
        Ok(self.spline.eval(&x)?.into_iter().map(wrap).collect())
    }

    /// Geodesic distance on (S¹)ⁿ from `q` to the closest example posture.
    pub fn nearest_example_distance(&self, q: &[f64]) -> f64 {
        self.examples
            .iter()
            .map(|e| torus_distance(q, &e.q))
            .fold(f64::INFINITY, f64::min)
    }

    /// The chain.
    pub fn chain(&self) -> &PlanarChain {
        &self.chain
    }

    /// The examples.
    pub fn examples(&self) -> &[PostureExample] {
        &self.examples
    }

    /// Torus (Eells) or raw angles (thin-plate).
    pub fn space(&self) -> AngleSpace {
        self.space
    }

    /// The fitted spline (solver report, grid values).
    pub fn spline(&self) -> &Spline {
        &self.spline
    }

    /// The task-space rectangle (lo, hi).
    pub fn domain(&self) -> ([f64; 2], [f64; 2]) {
        let a = self.spline.grid().axes();
        ([a[0].lo, a[1].lo], [a[0].hi, a[1].hi])
    }
}

/// Largest bend of [`bent_posture`], radians per joint (inside the PA-10 elbow limit).
pub const MAX_BEND: f64 = 2.2;

/// A posture reaching `p` with every joint after the first bent by the same angle β, positive
/// (`right = true`, "bent to the right") or negative; the first joint then points the chain
/// at `p`. `None` if `p` is beyond the reach or closer than the bend [`MAX_BEND`] allows.
pub fn bent_posture(chain: &PlanarChain, p: [f64; 2], right: bool) -> Option<Vec<f64>> {
    let n = chain.joints();
    let r = p[0].hypot(p[1]);
    let local = |beta: f64| {
        let mut q = vec![beta; n];
        q[0] = 0.0;
        chain.forward(&q)
    };
    let dist = |beta: f64| {
        let t = local(beta);
        t[0].hypot(t[1])
    };
    if n == 1 {
        return ((r - chain.reach()).abs() < 1e-9).then(|| vec![p[1].atan2(p[0])]);
    }
    if r > chain.reach() || r < dist(MAX_BEND) {
        return None;
    }
    // the tip distance falls monotonically with β on [0, MAX_BEND] for the chains used here
    let (mut a, mut b) = (0.0, MAX_BEND);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if dist(m) > r {
            a = m;
        } else {
            b = m;
        }
    }
    let beta = 0.5 * (a + b);
    let t = local(beta);
    let offset = t[1].atan2(t[0]);
    let sign = if right { 1.0 } else { -1.0 };
    let mut q = vec![sign * beta; n];
    q[0] = wrap(p[1].atan2(p[0]) - sign * offset);
    Some(q)
}

/// The 15 training postures of Fig. 3c: positions on three rings around the base (radii
/// 0.35, 0.6 and 0.85 of the reach), each posture bent to the right (positive joint angles)
/// when right of the base (x > 0), to the left (negative) otherwise. For other chains, sites
/// that [`bent_posture`] cannot reach are left out (all 15 exist for the planar PA-10).
pub fn training_postures(chain: &PlanarChain) -> Vec<PostureExample> {
    let reach = chain.reach();
    // (radius / reach, polar angle in degrees); no position at x = 0
    let sites: [(f64, f64); 15] = [
        (0.85, 10.0),
        (0.85, 60.0),
        (0.85, 120.0),
        (0.85, 170.0),
        (0.85, 215.0),
        (0.85, 270.0 + 35.0),
        (0.6, -20.0),
        (0.6, 35.0),
        (0.6, 145.0),
        (0.6, 200.0),
        (0.6, 250.0),
        (0.6, 290.0),
        (0.35, 45.0),
        (0.35, 135.0),
        (0.35, 180.0 + 60.0),
    ];
    sites
        .iter()
        .filter_map(|&(r, deg)| {
            let a = deg * PI / 180.0;
            let x = [r * reach * a.cos(), r * reach * a.sin()];
            bent_posture(chain, x, x[0] > 0.0).map(|q| PostureExample { x, q })
        })
        .collect()
}
