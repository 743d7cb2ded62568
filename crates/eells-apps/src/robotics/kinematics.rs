//! A planar serial chain: revolute joints in a plane, given by its link lengths.
//!
//! Joint i turns link i relative to link i − 1 (link 0 relative to the x axis), so the
//! absolute direction of link i is φ_i = q_1 + … + q_i and the tip is
//!
//! x(q) = Σ_i l_i (cos φ_i, sin φ_i).
//!
//! Angles are in radians and live on the circle: q_i and q_i + 2π are the same posture.
//! The Jacobian is J_{·j} = ∂x/∂q_j = Σ_{i ≥ j} l_i (−sin φ_i, cos φ_i) — column j is the
//! tip position relative to joint j, turned by 90°.

use std::f64::consts::PI;

use eells::{Error, Result};

/// Range of one joint: `None` is a joint without limits (it turns through 360°).
pub type JointLimit = Option<(f64, f64)>;

/// A planar chain of revolute joints, base at the origin.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarChain {
    links: Vec<f64>,
    limits: Vec<JointLimit>,
}

impl PlanarChain {
    /// A chain with these link lengths (positive, finite) and no joint limits.
    pub fn new(links: impl Into<Vec<f64>>) -> Result<Self> {
        let links = links.into();
        if links.is_empty() {
            return Err(Error::invalid(
                crate::input("links"),
                "needs at least one link",
            ));
        }
        for (i, &l) in links.iter().enumerate() {
            if !(l.is_finite() && l > 0.0) {
                return Err(Error::invalid(
                    crate::input(format!("links[{i}]")),
                    format!("must be a positive finite length, got {l}"),
                ));
            }
        }
        let limits = vec![None; links.len()];
        Ok(PlanarChain { links, limits })
    }

    /// The planar three-joint configuration of the Mitsubishi PA-10 used in Sec. 4.2 of the
    /// paper (Fig. 3a), scaled so that the reach is 1: links 0.45 (shoulder–elbow),
    /// 0.35 (elbow–wrist) and 0.20 (wrist–tip).
    ///
    /// As in the paper two of the three joints have no limits: the shoulder (joint 0) and the
    /// wrist (joint 2) turn freely; the elbow (joint 1) is limited to ±2.5 rad (±143°, close
    /// to the PA-10's elbow range). The limits are *reported*, not enforced, by the
    /// controllers (see [`crate::robotics::control`]); the ratios of the real PA-10's link
    /// lengths (0.45 m, 0.48 m, 0.07 m to the flange) are changed so that the wrist link is
    /// long enough for its posture to matter.
    pub fn pa10_planar() -> Self {
        PlanarChain {
            links: vec![0.45, 0.35, 0.20],
            limits: vec![None, Some((-2.5, 2.5)), None],
        }
    }

    /// Set the limits, one entry per joint (`None` = unlimited).
    pub fn with_limits(mut self, limits: Vec<JointLimit>) -> Result<Self> {
        if limits.len() != self.links.len() {
            return Err(Error::invalid(
                crate::input("limits"),
                format!(
                    "expected {} entries, got {}",
                    self.links.len(),
                    limits.len()
                ),
            ));
        }
        for (i, l) in limits.iter().enumerate() {
            if let Some((lo, hi)) = *l {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(Error::invalid(
                        crate::input(format!("limits[{i}]")),
                        format!("needs finite lo < hi, got [{lo}, {hi}]"),
                    ));
                }
            }
        }
        self.limits = limits;
        Ok(self)
    }

    /// Number of joints n.
    pub fn joints(&self) -> usize {
        self.links.len()
    }

    /// Link lengths.
    pub fn links(&self) -> &[f64] {
        &self.links
    }

    /// Joint limits.
    pub fn limits(&self) -> &[JointLimit] {
        &self.limits
    }

    /// Reach Σ l_i: the workspace is the disc of this radius minus, if one link is longer
    /// than all others together, a hole around the base (see [`PlanarChain::inner_reach`]).
    pub fn reach(&self) -> f64 {
        self.links.iter().sum()
    }

    /// Radius of the unreachable disc around the base: max(0, 2 max l_i − Σ l_i).
    pub fn inner_reach(&self) -> f64 {
        let max = self.links.iter().cloned().fold(0.0, f64::max);
        (2.0 * max - self.reach()).max(0.0)
    }

    /// Whether the tip can reach `p`.
    pub fn reachable(&self, p: [f64; 2]) -> bool {
        let r = p[0].hypot(p[1]);
        r <= self.reach() && r >= self.inner_reach()
    }

    /// Positions of the base, every joint and the tip (n + 1 points).
    pub fn joint_positions(&self, q: &[f64]) -> Vec<[f64; 2]> {
        let mut out = Vec::with_capacity(self.links.len() + 1);
        let (mut x, mut y, mut phi) = (0.0, 0.0, 0.0);
        out.push([x, y]);
        for (l, qi) in self.links.iter().zip(q) {
            phi += qi;
            x += l * phi.cos();
            y += l * phi.sin();
            out.push([x, y]);
        }
        out
    }

    /// Tip position x(q).
    pub fn forward(&self, q: &[f64]) -> [f64; 2] {
        *self.joint_positions(q).last().expect("at least the base")
    }

    /// Jacobian ∂x/∂q, row-major 2 × n.
    pub fn jacobian(&self, q: &[f64]) -> Vec<f64> {
        let n = self.links.len();
        let pos = self.joint_positions(q);
        let tip = pos[n];
        let mut jac = vec![0.0; 2 * n];
        for j in 0..n {
            // tip relative to joint j, turned by +90°
            let (dx, dy) = (tip[0] - pos[j][0], tip[1] - pos[j][1]);
            jac[j] = -dy;
            jac[n + j] = dx;
        }
        jac
    }

    /// How far each joint is beyond its limits (0 inside or without limits), radians.
    /// Angles are first wrapped to (−π, π].
    pub fn limit_excess(&self, q: &[f64]) -> Vec<f64> {
        self.limits
            .iter()
            .zip(q)
            .map(|(l, &qi)| match *l {
                None => 0.0,
                Some((lo, hi)) => {
                    let a = wrap(qi);
                    (lo - a).max(a - hi).max(0.0)
                }
            })
            .collect()
    }
}

/// An angle wrapped to (−π, π].
pub fn wrap(a: f64) -> f64 {
    let w = a - 2.0 * PI * ((a + PI) / (2.0 * PI)).floor();
    // w ∈ [−π, π); move −π to π
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// Geodesic distance on the torus (S¹)ⁿ: √Σ Δ_i² with Δ_i the shorter arc between the angles.
pub fn torus_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| wrap(y - x).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The logarithm on the torus: the shortest angle steps from `a` to `b`, each in (−π, π].
pub fn torus_log(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| wrap(y - x)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_kinematics_of_known_postures() {
        let arm = PlanarChain::pa10_planar();
        let p = arm.forward(&[0.0, 0.0, 0.0]);
        assert!((p[0] - 1.0).abs() < 1e-15 && p[1].abs() < 1e-15);
        // shoulder up, elbow back down to horizontal, wrist straight
        let p = arm.forward(&[PI / 2.0, -PI / 2.0, 0.0]);
        assert!(
            (p[0] - 0.55).abs() < 1e-12 && (p[1] - 0.45).abs() < 1e-12,
            "{p:?}"
        );
        // 2π turns change nothing
        let a = arm.forward(&[0.3, -1.0, 2.0]);
        let b = arm.forward(&[0.3 + 2.0 * PI, -1.0 - 4.0 * PI, 2.0]);
        assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let arm = PlanarChain::new(vec![0.7, 0.3, 0.5, 0.2]).unwrap();
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for q in [
            [0.0, 0.0, 0.0, 0.0],
            [0.3, -1.2, 2.5, 0.7],
            [3.1, 3.0, -2.9, -0.4],
        ] {
            let jac = arm.jacobian(&q);
            for j in 0..4 {
                let (mut qp, mut qm) = (q, q);
                qp[j] += h;
                qm[j] -= h;
                let (xp, xm) = (arm.forward(&qp), arm.forward(&qm));
                for r in 0..2 {
                    let fd = (xp[r] - xm[r]) / (2.0 * h);
                    worst = worst.max((fd - jac[r * 4 + j]).abs());
                }
            }
        }
        assert!(worst < 1e-8, "Jacobian vs finite differences: {worst:e}");
    }

    #[test]
    fn wrap_and_torus_distance() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((torus_distance(&[3.0], &[-3.0]) - (2.0 * PI - 6.0)).abs() < 1e-12);
        let d = torus_log(&[3.0, 0.0], &[-3.0, 1.0]);
        assert!((d[0] - (2.0 * PI - 6.0)).abs() < 1e-12 && (d[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn limits_and_workspace() {
        let arm = PlanarChain::pa10_planar();
        assert_eq!(arm.limit_excess(&[3.0, 2.7, -3.0])[1], 2.7 - 2.5);
        assert_eq!(arm.limit_excess(&[3.0, 2.0, -3.0]), vec![0.0; 3]);
        assert!(arm.reachable([0.5, 0.5]) && !arm.reachable([0.9, 0.9]));
        assert_eq!(arm.inner_reach(), 0.0);
        assert_eq!(PlanarChain::new(vec![1.0, 0.3]).unwrap().inner_reach(), 0.7);
        assert!(PlanarChain::new(vec![1.0, -0.3]).is_err());
        assert!(arm.with_limits(vec![None]).is_err());
    }
}
