//! Task-space tracking controllers: the posture controller of eqs. (7)/(8) and resolved
//! motion rate control (RMRC), and a simulation along a desired tip path.
//!
//! # The posture controller (eq. 7)
//!
//! At step k, with posture q, tip x = x(q), Jacobian J and the desired path x_d, the step δq
//! minimises
//!
//! ‖x(q + δq) − x − δx_d − κ [x_d − x]‖² + λ₁ ‖δq‖² + λ₂ d²_{(S¹)ⁿ}(q + δq, q_pred(x_d)),
//!
//! where δx_d = x_d(t_{k+1}) − x_d(t_k) is the feed-forward step, κ the feedback gain and
//! q_pred the learnt [`PostureModel`] (evaluated at the next desired position). Linearising
//! x(q + δq) ≈ x + J δq and d²(q + δq, q_pred) ≈ ‖δq − Δ‖² with Δ = log_q q_pred (the
//! wrapped angle differences, so the pull goes the short way through ±π) and setting the
//! derivative to zero gives the control law
//!
//! (Jᵀ J + (λ₁ + λ₂) I) δq = Jᵀ (δx_d + κ [x_d − x]) + λ₂ Δ,
//!
//! with Δ shortened to at most [`PostureGains::max_pull`] per step. This is eq. (8) written
//! without the pseudo-inverse (the paper's printed form factors (J Jᵀ)⁻¹ Jᵀ out of both terms; this normal-equation form is the exact minimiser of the
//! linearised cost and stays well defined at singular postures). It is [`PostureLaw::Eq8`].
//!
//! # The default: the pull in the null space, routed along the self-motion
//!
//! Eq. (8) trades tracking for the pull wherever q_pred's own tip misses x_d. The default
//! [`PostureLaw::NullSpace`] keeps the task term as a constraint (the limit λ₁, λ₂ → 0 of
//! eq. (7)): δq = J⁺ (δx_d + κ [x_d − x]) + (I − J⁺ J) Δ, corrected back onto the path, with
//! Δ aimed along the sampled self-motion ([`SelfMotion`]) at the posture nearest q_pred.
//!
//! # RMRC (λ₂ = 0)
//!
//! δq = J⁺ (δx_d + κ [x_d − x]) + α (I − J⁺ J) log_q q_rest, J⁺ = Jᵀ (J Jᵀ + μ² I)⁻¹:
//! the damped pseudo-inverse for the task and the usual null-space pull towards a single
//! rest posture q_rest (here the start posture) with gain α. The pull is taken along the
//! shortest arcs, so once a joint has turned more than π away from its rest angle the pull
//! on it changes direction (visible in Fig. 3h as a kink of the RMRC curves).
//!
//! Joint limits are not enforced by either controller; [`Run::limit_violations`] reports
//! them.

use eells::{Error, Result};
use nalgebra::{DMatrix, DVector};

use crate::robotics::kinematics::{torus_distance, torus_log, wrap, PlanarChain};
use crate::robotics::posture::PostureModel;
use crate::robotics::self_motion::SelfMotion;

/// How the posture controller combines tracking with the pull towards q_pred.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PostureLaw {
    /// The pull acts in the Jacobian's null space only, routed along the self-motion (the
    /// default): δq = J⁺ (δx_d + κ [x_d − x]) + (I − J⁺ J) Δ, J⁺ = Jᵀ (J Jᵀ + μ² I)⁻¹, then
    /// [`CORRECTIONS`] Gauss–Newton corrections of the tip back to x + δx_d + κ [x_d − x]
    /// (the null-space step of up to `max_pull` would otherwise drift the tip by O(max_pull²)).
    /// The tip follows x_d as with RMRC; the posture moves along the arm's self-motion.
    ///
    /// Δ = log_q a, shortened to `max_pull`, aims at a = q_pred(x_d) only where that is a
    /// descent to the nearest posture of the self-motion: for a three-joint arm the
    /// self-motion manifold of x_d is sampled ([`SelfMotion`]) and, if the shortest way along
    /// it from q to the posture nearest q_pred is longer than `max_pull`, a is the point
    /// `max_pull` along that way. So the arm goes round its self-motion loop the short way
    /// to the global nearest posture, where plain descent would stop in a local minimum on
    /// the wrong bend. Postures on the other loop (where the two bends form separate loops)
    /// are out of reach of self-motion; the arm then goes to the nearest posture of its own
    /// loop and crosses when the loops meet. Arms with other than three joints use plain
    /// descent (a = q_pred).
    #[default]
    NullSpace,
    /// Eq. (8) as printed (normal-equation form): the pull competes with the task term, so
    /// the arm can leave the right-bent branch for the left-bent one, and the tip is pulled
    /// off the path wherever q_pred's own tip misses x_d (by up to 0.043 reach on the default
    /// path): RMS 9.1e-3, mean distance to q_pred 0.064 rad.
    Eq8,
}

impl PostureLaw {
    /// The name used by the command line (`null-space`, `eq8`).
    pub fn name(self) -> &'static str {
        match self {
            PostureLaw::NullSpace => "null-space",
            PostureLaw::Eq8 => "eq8",
        }
    }
}

/// Gains of the posture controller, eq. (7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PostureGains {
    /// How tracking and the pull are combined.
    pub law: PostureLaw,
    /// Damping μ² of the pseudo-inverse of the null-space law (lengths², relative to reach²).
    pub damping: f64,
    /// Feedback gain κ on the tip error (per step, 0 < κ ≤ 1).
    pub kappa: f64,
    /// λ₁: weight of small steps.
    pub lambda1: f64,
    /// λ₂: weight of the distance to q_pred.
    pub lambda2: f64,
    /// Longest pull Δ = log_q q_pred used in one step (radians; longer ones are shortened
    /// to this length). The linearisation of eq. (7) holds for small steps only; without the
    /// cap, a q_pred far from q (where the preferred bend flips sign at x = 0) asks for one
    /// large step that throws the tip off the path.
    pub max_pull: f64,
}

/// Default gains: the null-space law, κ = 0.5, μ² = 1e-4, pull capped at 0.2 rad per step
/// (lengths in units of the reach); λ₁ = λ₂ = 0.01 for [`PostureLaw::Eq8`].
///
/// For eq. (8) the cap matters on the default path: where the preferred bend changes sign
/// (x = 0) the arm has to leave the right-bent family of postures for the left-bent one, a
/// barrier for a local controller. With caps of 0.1 rad and less (measured: 0.05, 0.1) eq. (8)
/// stays right-bent all the way, like RMRC; with 0.15–0.2 it crosses over, at the price of a
/// transient tracking error of ~0.03 · reach. For the routed null-space law the cap is the
/// longest move along the self-motion per step.
impl Default for PostureGains {
    fn default() -> Self {
        PostureGains {
            law: PostureLaw::NullSpace,
            damping: 1e-4,
            kappa: 0.5,
            lambda1: 0.01,
            lambda2: 0.01,
            max_pull: 0.2,
        }
    }
}

/// Settings of resolved motion rate control.
#[derive(Debug, Clone, PartialEq)]
pub struct RmrcGains {
    /// Feedback gain κ (as for the posture controller).
    pub kappa: f64,
    /// Null-space gain α towards the rest posture.
    pub null_gain: f64,
    /// Damping μ² of the pseudo-inverse (lengths², relative to reach²).
    pub damping: f64,
    /// The rest posture q_rest.
    pub rest: Vec<f64>,
}

impl RmrcGains {
    /// κ = 0.5, α = 0.1, μ² = 1e-4 and the given rest posture.
    pub fn with_rest(rest: Vec<f64>) -> Self {
        RmrcGains {
            kappa: 0.5,
            null_gain: 0.1,
            damping: 1e-4,
            rest,
        }
    }
}

/// A controller: maps (posture, desired now, desired next) to a joint step.
#[derive(Debug, Clone)]
pub enum Controller<'a> {
    /// Eq. (8) with the learnt posture model.
    Posture {
        /// The learnt q_pred.
        model: &'a PostureModel,
        /// κ, λ₁, λ₂.
        gains: PostureGains,
    },
    /// Resolved motion rate control with a null-space pull to a rest posture.
    Rmrc(RmrcGains),
}

impl Controller<'_> {
    /// The step δq at posture q towards `next`, currently desired `now`.
    pub fn step(
        &self,
        chain: &PlanarChain,
        q: &[f64],
        now: [f64; 2],
        next: [f64; 2],
    ) -> Result<Vec<f64>> {
        let n = chain.joints();
        let x = chain.forward(q);
        let j = DMatrix::from_row_slice(2, n, &chain.jacobian(q));
        let kappa = match self {
            Controller::Posture { gains, .. } => gains.kappa,
            Controller::Rmrc(g) => g.kappa,
        };
        let b = DVector::from_vec(vec![
            next[0] - now[0] + kappa * (now[0] - x[0]),
            next[1] - now[1] + kappa * (now[1] - x[1]),
        ]);
        let dq = match self {
            Controller::Posture { model, gains } => {
                let pred = model.predict(next)?;
                let aim = match gains.law {
                    PostureLaw::NullSpace => pull_aim(chain, q, next, &pred, gains.max_pull),
                    PostureLaw::Eq8 => pred,
                };
                let mut delta = DVector::from_vec(torus_log(q, &aim));
                let len = delta.norm();
                if len > gains.max_pull {
                    delta *= gains.max_pull / len;
                }
                match gains.law {
                    PostureLaw::NullSpace => {
                        let (pinv, null) = pseudo_inverse(&j, gains.damping)?;
                        let dq = &pinv * &b + null * delta;
                        let goal = [x[0] + b[0], x[1] + b[1]];
                        corrected(chain, q, dq, goal, gains.damping)?
                    }
                    PostureLaw::Eq8 => {
                        let a = j.transpose() * &j
                            + DMatrix::identity(n, n) * (gains.lambda1 + gains.lambda2);
                        let rhs = j.transpose() * b + delta * gains.lambda2;
                        a.cholesky()
                            .ok_or_else(|| {
                                Error::Numerical("posture step: singular system".into())
                            })?
                            .solve(&rhs)
                    }
                }
            }
            Controller::Rmrc(g) => {
                let (pinv, null) = pseudo_inverse(&j, g.damping)?;
                let rest = DVector::from_vec(torus_log(q, &g.rest));
                &pinv * b + null * rest * g.null_gain
            }
        };
        Ok(dq.iter().copied().collect())
    }
}

/// Gauss–Newton corrections of the null-space law's step (see [`PostureLaw::NullSpace`]).
pub const CORRECTIONS: usize = 2;

/// Where the null-space law's pull aims (see [`PostureLaw::NullSpace`]): q_pred itself if
/// plain descent reaches the nearest posture of the self-motion of `next` within one pull
/// of `max_pull` (or the arm has other than three joints), else the point `max_pull` along
/// the shortest way there.
fn pull_aim(
    chain: &PlanarChain,
    q: &[f64],
    next: [f64; 2],
    pred: &[f64],
    max_pull: f64,
) -> Vec<f64> {
    SelfMotion::sample(chain, next)
        .and_then(|m| m.route(q, pred, max_pull))
        .filter(|r| r.length > max_pull)
        .map_or_else(|| pred.to_vec(), |r| r.waypoint.to_vec())
}

/// The step `dq` from `q`, followed by [`CORRECTIONS`] damped Gauss–Newton steps
/// δ = J⁺ (goal − x(q + dq)) that bring the tip back to `goal`: a null-space motion is
/// tangent to the self-motion, so a finite one moves the tip by O(|dq|²).
fn corrected(
    chain: &PlanarChain,
    q: &[f64],
    dq: DVector<f64>,
    goal: [f64; 2],
    damping: f64,
) -> Result<DVector<f64>> {
    let n = q.len();
    let mut dq = dq;
    for _ in 0..CORRECTIONS {
        let moved: Vec<f64> = q.iter().zip(dq.iter()).map(|(a, d)| a + d).collect();
        let x = chain.forward(&moved);
        let e = DVector::from_vec(vec![goal[0] - x[0], goal[1] - x[1]]);
        let j = DMatrix::from_row_slice(2, n, &chain.jacobian(&moved));
        let (pinv, _) = pseudo_inverse(&j, damping)?;
        dq += pinv * e;
    }
    Ok(dq)
}

/// The damped pseudo-inverse J⁺ = Jᵀ (J Jᵀ + μ² I)⁻¹ and the null-space projector I − J⁺ J.
fn pseudo_inverse(j: &DMatrix<f64>, damping: f64) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let (rows, n) = j.shape();
    let jjt = j * j.transpose() + DMatrix::identity(rows, rows) * damping;
    let pinv = j.transpose()
        * jjt
            .try_inverse()
            .ok_or_else(|| Error::Numerical("singular J Jᵀ".into()))?;
    let null = DMatrix::identity(n, n) - &pinv * j;
    Ok((pinv, null))
}

/// The record of one tracking run.
#[derive(Debug, Clone)]
pub struct Run {
    /// Postures q(t_k), angles wrapped to (−π, π], one per path point.
    pub q: Vec<Vec<f64>>,
    /// Tip positions x(q(t_k)).
    pub tip: Vec<[f64; 2]>,
    /// The desired path x_d(t_k).
    pub desired: Vec<[f64; 2]>,
}

impl Run {
    /// |x(t_k) − x_d(t_k)| per step.
    pub fn tracking_errors(&self) -> Vec<f64> {
        self.tip
            .iter()
            .zip(&self.desired)
            .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
            .collect()
    }

    /// Root mean square of [`Run::tracking_errors`].
    pub fn rms_tracking_error(&self) -> f64 {
        let e = self.tracking_errors();
        (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt()
    }

    /// Geodesic distance on (S¹)ⁿ from q(t_k) to q_pred(x_d(t_k)) per step.
    pub fn distances_to_prediction(&self, model: &PostureModel) -> Result<Vec<f64>> {
        self.q
            .iter()
            .zip(&self.desired)
            .map(|(q, &x)| Ok(torus_distance(q, &model.predict(x)?)))
            .collect()
    }

    /// Geodesic distance from q(t_k) to the closest training posture, per step.
    pub fn distances_to_examples(&self, model: &PostureModel) -> Vec<f64> {
        self.q
            .iter()
            .map(|q| model.nearest_example_distance(q))
            .collect()
    }

    /// Per joint: (number of steps outside the joint's limits, largest excess in radians).
    pub fn limit_violations(&self, chain: &PlanarChain) -> Vec<(usize, f64)> {
        let mut out = vec![(0usize, 0.0f64); chain.joints()];
        for q in &self.q {
            for (o, e) in out.iter_mut().zip(chain.limit_excess(q)) {
                if e > 0.0 {
                    o.0 += 1;
                    o.1 = o.1.max(e);
                }
            }
        }
        out
    }
}

/// Follow `path` (one desired tip position per time step) from posture `q0` with `controller`.
pub fn simulate(
    chain: &PlanarChain,
    controller: &Controller<'_>,
    path: &[[f64; 2]],
    q0: &[f64],
) -> Result<Run> {
    if path.len() < 2 {
        return Err(Error::invalid(
            crate::input("path"),
            "needs at least two points",
        ));
    }
    if q0.len() != chain.joints() {
        return Err(Error::invalid(
            crate::input("q0"),
            format!("expected {} joint angles, got {}", chain.joints(), q0.len()),
        ));
    }
    let mut q: Vec<f64> = q0.iter().map(|&a| wrap(a)).collect();
    let mut run = Run {
        q: Vec::with_capacity(path.len()),
        tip: Vec::with_capacity(path.len()),
        desired: path.to_vec(),
    };
    for k in 0..path.len() {
        run.q.push(q.clone());
        run.tip.push(chain.forward(&q));
        if k + 1 < path.len() {
            let dq = controller
                .step(chain, &q, path[k], path[k + 1])
                .map_err(|e| crate::within(e, &format!("path[{}]", k + 1)))?;
            for (a, d) in q.iter_mut().zip(dq) {
                *a = wrap(*a + d);
            }
        }
    }
    Ok(run)
}

/// Move `q` so that its tip reaches `target` (damped Newton steps, at most 100), keeping
/// the posture as close as possible to the start (minimum-norm corrections).
pub fn reach(chain: &PlanarChain, q: &[f64], target: [f64; 2]) -> Result<Vec<f64>> {
    let n = chain.joints();
    let mut q = q.to_vec();
    for _ in 0..100 {
        let x = chain.forward(&q);
        let e = DVector::from_vec(vec![target[0] - x[0], target[1] - x[1]]);
        if e.norm() < 1e-12 {
            break;
        }
        let j = DMatrix::from_row_slice(2, n, &chain.jacobian(&q));
        let jjt = &j * j.transpose() + DMatrix::identity(2, 2) * 1e-6;
        let inv = jjt
            .try_inverse()
            .ok_or_else(|| Error::Numerical("reach: singular J Jᵀ".into()))?;
        let dq = j.transpose() * inv * e;
        for (a, d) in q.iter_mut().zip(dq.iter()) {
            *a = wrap(*a + d);
        }
    }
    Ok(q)
}

/// The desired path of Fig. 3e: `steps` points from the right of the base (polar angle
/// −20°, radius 0.65 · reach) up and over the top, where the arm is nearly stretched
/// (0.97 · reach at x = 0), and down the left side to 200° (radius 0.65 · reach): the
/// half-ellipse x = 0.65 R cos a, y = 0.97 R sin a above the shoulder, the circle of radius
/// 0.65 R below it. The speed profile is a cosine ramp, starting and ending at rest. On the
/// left the preferred first-joint angle passes through ±π.
///
/// The top is nearly stretched on purpose: the training postures are bent to the right for
/// x > 0 and to the left for x < 0, and a planar 3-link arm can only change the sign of its
/// bend along a tip path by passing through a posture where the bends can be exchanged; this
/// is cheapest near the stretched arm.
pub fn default_path(chain: &PlanarChain, steps: usize) -> Vec<[f64; 2]> {
    let r = chain.reach();
    let (a0, a1) = (-20f64.to_radians(), 200f64.to_radians());
    (0..steps)
        .map(|k| {
            let s = k as f64 / (steps.max(2) - 1) as f64;
            let s = 0.5 - 0.5 * (std::f64::consts::PI * s).cos();
            let a = a0 + (a1 - a0) * s;
            let ry = if a.sin() > 0.0 { 0.97 } else { 0.65 };
            [0.65 * r * a.cos(), ry * r * a.sin()]
        })
        .collect()
}
