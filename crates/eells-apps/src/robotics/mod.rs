//! Learning task-space tracking (Sec. 4.2 and Fig. 3 of the paper).
//!
//! A redundant planar arm has to follow a desired tip path. Many postures reach each point;
//! the paper learns *preferred* postures from a handful of examples with an Eells spline
//! q_pred: R² → (S¹)ⁿ (values on the torus, so joints that turn through ±π are no problem)
//! and adds the distance to q_pred to the tracking cost, eq. (7).
//!
//! - [`kinematics`]: [`PlanarChain`] — any planar serial chain given by its link lengths,
//!   forward kinematics, Jacobian, joint limits, and the planar PA-10 of Fig. 3a.
//! - [`posture`]: [`PostureModel`] — the learnt q_pred, from any examples (x, y, q_1 … q_n),
//!   and the 15 training postures of Fig. 3c.
//! - [`self_motion`]: [`self_motion::SelfMotion`] — the postures of a three-joint arm with
//!   the same tip, sampled, and shortest ways along them.
//! - [`control`]: the controller of eqs. (7)/(8), resolved motion rate control with a
//!   null-space pull to a rest posture, and the tracking simulation.
//!
//! ```
//! use eells_apps::robotics::{control, posture, PlanarChain, PostureModel, PostureOptions};
//! let arm = PlanarChain::pa10_planar();
//! let examples = posture::training_postures(&arm);
//! let mut options = PostureOptions::for_chain(&arm);
//! options.nodes = [21, 21]; // coarse, for a quick doc test
//! let model = PostureModel::fit(&arm, &examples, &options)?;
//! let path = control::default_path(&arm, 100);
//! let q0 = control::reach(&arm, &model.predict(path[0])?, path[0])?;
//! let ctrl = control::Controller::Posture { model: &model, gains: Default::default() };
//! let run = control::simulate(&arm, &ctrl, &path, &q0)?;
//! assert!(run.rms_tracking_error() < 0.02);
//! # Ok::<(), eells::Error>(())
//! ```

pub mod control;
pub mod kinematics;
pub mod posture;
pub mod self_motion;

pub use control::{simulate, Controller, PostureGains, PostureLaw, RmrcGains, Run};
pub use kinematics::{torus_distance, wrap, JointLimit, PlanarChain};
pub use posture::{training_postures, AngleSpace, PostureExample, PostureModel, PostureOptions};
