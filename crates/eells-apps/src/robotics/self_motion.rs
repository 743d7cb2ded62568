//! The self-motion manifold of a planar three-joint chain, sampled, and routes along it.
//!
//! For a tip position p the postures q with x(q) = p form the *self-motion manifold* of p: for
//! three joints a union of at most two closed curves in (S¹)³. Parametrise it by the absolute
//! direction φ = q₁ + q₂ + q₃ of the last link: the wrist w = p − l₃ (cos φ, sin φ) must be
//! reached by the first two links, which happens iff
//!
//! c(φ) = (|w|² − l₁² − l₂²) / (2 l₁ l₂) ∈ [−1, 1],
//!
//! and then in two ways (the two bends of the middle joint, s = ±1):
//!
//! q₂ = s · arccos c,  q₁ = atan2(w_y, w_x) − atan2(l₂ sin q₂, l₁ + l₂ cos q₂),  q₃ = φ − q₁ − q₂.
//!
//! Where c = ±1 (the first two links stretched or folded) the two bends meet, so each interval
//! of admissible φ carries one loop (bend +1 one way, bend −1 back); if every φ is admissible
//! the bends form two separate loops. A controller that only moves in the Jacobian's null space
//! moves along the loop it is on: it cannot reach the other loop, and on its own loop plain
//! descent of the distance to a target posture stops in the nearest local minimum.
//!
//! [`SelfMotion`] samples the manifold at [`SAMPLES`] values of φ and both bends, joins
//! neighbouring samples (same bend, next φ; and the two bends at the ends of an admissible
//! interval) into a graph weighted by geodesic distance on (S¹)³, and [`SelfMotion::route`]
//! finds the shortest way (Dijkstra) from a posture to the sample nearest a target posture
//! among those on the same loop: globally, not by descent.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::PI;

use crate::robotics::kinematics::{torus_distance, wrap, PlanarChain};

/// Samples of the last link's direction φ (both bends are sampled at each): 0.5° apart.
pub const SAMPLES: usize = 720;

/// The sampled self-motion manifold of one tip position of a three-joint chain.
#[derive(Debug, Clone)]
pub struct SelfMotion {
    /// Posture of sample (i, bend) at index 2 i + bend, `None` where φ_i is not admissible.
    nodes: Vec<Option<[f64; 3]>>,
}

/// The way along the self-motion from a posture towards the sample nearest a target.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The reachable sample nearest the target: the best posture self-motion can reach.
    pub goal: [f64; 3],
    /// The first sample along the way at least `step` (geodesic, summed along the way) from
    /// the start, or the goal if it is nearer.
    pub waypoint: [f64; 3],
    /// Length of the whole way to the goal (radians, summed geodesic steps).
    pub length: f64,
    /// Whether the nearest sample of all (on either loop) is on another loop than the start,
    /// i.e. unreachable by self-motion from here.
    pub other_loop: bool,
}

impl SelfMotion {
    /// Sample the self-motion manifold of tip position `p`; `None` unless `chain` has exactly
    /// three joints or if no posture reaches `p`.
    pub fn sample(chain: &PlanarChain, p: [f64; 2]) -> Option<SelfMotion> {
        let [l1, l2, l3] = <[f64; 3]>::try_from(chain.links()).ok()?;
        let mut nodes = Vec::with_capacity(2 * SAMPLES);
        for i in 0..SAMPLES {
            let phi = 2.0 * PI * i as f64 / SAMPLES as f64;
            let w = [p[0] - l3 * phi.cos(), p[1] - l3 * phi.sin()];
            let c = (w[0] * w[0] + w[1] * w[1] - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
            for s in [1.0, -1.0] {
                nodes.push((c.abs() <= 1.0).then(|| {
                    let q2 = s * c.acos();
                    let q1 = w[1].atan2(w[0]) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
                    [wrap(q1), wrap(q2), wrap(phi - q1 - q2)]
                }));
            }
        }
        nodes
            .iter()
            .any(Option::is_some)
            .then_some(SelfMotion { nodes })
    }

    /// The sampled postures (at most 2 · [`SAMPLES`]).
    pub fn postures(&self) -> impl Iterator<Item = &[f64; 3]> {
        self.nodes.iter().flatten()
    }

    /// Geodesic distance from `q` to the nearest sample: the distance from `q` to the
    /// self-motion manifold, overestimated by at most half the distance between neighbouring
    /// samples (measured on the default path of the planar PA-10: < 0.01 rad).
    pub fn distance(&self, q: &[f64]) -> f64 {
        self.postures()
            .map(|p| torus_distance(p, q))
            .fold(f64::INFINITY, f64::min)
    }

    /// Neighbours of node `id`: the same bend at the previous and next φ, and the other bend
    /// at the same φ if φ is at the end of an admissible interval (where the bends meet).
    fn neighbours(&self, id: usize) -> impl Iterator<Item = usize> + '_ {
        let (i, bend) = (id / 2, id % 2);
        let prev = 2 * ((i + SAMPLES - 1) % SAMPLES) + bend;
        let next = 2 * ((i + 1) % SAMPLES) + bend;
        let at_end = self.nodes[prev].is_none() || self.nodes[next].is_none();
        [prev, next]
            .into_iter()
            .chain(at_end.then_some(2 * i + 1 - bend))
            .filter(|&k| self.nodes[k].is_some())
    }

    /// The node nearest `q`.
    fn nearest(&self, q: &[f64], among: impl Fn(usize) -> bool) -> Option<usize> {
        self.nodes
            .iter()
            .enumerate()
            .filter_map(|(k, n)| n.filter(|_| among(k)).map(|n| (k, torus_distance(&n, q))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    /// The shortest way along the self-motion from the sample nearest `from` to the sample
    /// nearest `target` on the same loop, and the point `step` along it (see [`Route`]).
    pub fn route(&self, from: &[f64], target: &[f64], step: f64) -> Option<Route> {
        let start = self.nearest(from, |_| true)?;
        let (dist, prev) = self.dijkstra(start);
        let goal = self.nearest(target, |k| dist[k].is_finite())?;
        let best = self.nearest(target, |_| true)?;
        let mut way = vec![goal];
        while let Some(p) = prev[*way.last().expect("non-empty")] {
            way.push(p);
        }
        way.reverse();
        let waypoint = way
            .iter()
            .copied()
            .find(|&k| dist[k] >= step)
            .unwrap_or(goal);
        let at = |k: usize| self.nodes[k].expect("visited nodes are samples");
        Some(Route {
            goal: at(goal),
            waypoint: at(waypoint),
            length: dist[goal],
            other_loop: !dist[best].is_finite(),
        })
    }

    /// Geodesic lengths of the shortest ways from `start` and each node's predecessor.
    fn dijkstra(&self, start: usize) -> (Vec<f64>, Vec<Option<usize>>) {
        let mut dist = vec![f64::INFINITY; self.nodes.len()];
        let mut prev = vec![None; self.nodes.len()];
        let mut heap = BinaryHeap::new();
        dist[start] = 0.0;
        heap.push(Open(0.0, start));
        while let Some(Open(d, k)) = heap.pop() {
            if d > dist[k] {
                continue;
            }
            let here = self.nodes[k].expect("only samples are queued");
            for m in self.neighbours(k) {
                let there = self.nodes[m].expect("neighbours are samples");
                let dm = d + torus_distance(&here, &there);
                if dm < dist[m] {
                    dist[m] = dm;
                    prev[m] = Some(k);
                    heap.push(Open(dm, m));
                }
            }
        }
        (dist, prev)
    }
}

/// A queued node with its tentative distance, smallest first.
struct Open(f64, usize);

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_reach_the_tip() {
        let arm = PlanarChain::pa10_planar();
        for p in [[0.65, 0.0], [0.0, 0.97], [-0.3, 0.2], [0.05, -0.05]] {
            let m = SelfMotion::sample(&arm, p).unwrap();
            let mut count = 0;
            for q in m.postures() {
                let t = arm.forward(q);
                assert!((t[0] - p[0]).hypot(t[1] - p[1]) < 1e-12, "{p:?} {q:?}");
                count += 1;
            }
            assert!(count > 100, "{p:?}: {count} samples");
        }
        assert!(SelfMotion::sample(&arm, [1.2, 0.0]).is_none());
        let two = PlanarChain::new(vec![0.5, 0.5]).unwrap();
        assert!(SelfMotion::sample(&two, [0.5, 0.0]).is_none());
    }

    /// At |p| = 0.4 the wrist circle (radius 0.2 about p) stays inside the annulus
    /// 0.1 ≤ |w| ≤ 0.8 the first two links reach, so the bends are separate loops: a route
    /// from a right-bent posture to a left-bent target ends on the right-bent loop. At
    /// |p| = 0.65 the circle leaves the annulus, the bends meet, and the route gets there.
    #[test]
    fn routes_cross_bends_only_where_the_loops_meet() {
        let arm = PlanarChain::pa10_planar();
        let bent = |p: [f64; 2], s: f64| {
            let m = SelfMotion::sample(&arm, p).unwrap();
            *m.postures()
                .filter(|q| q[1] * s > 0.3)
                .min_by(|a, b| a[2].abs().total_cmp(&b[2].abs()))
                .unwrap()
        };
        for (p, meet) in [([0.4, 0.0], false), ([0.65, 0.0], true)] {
            let (right, left) = (bent(p, 1.0), bent(p, -1.0));
            let m = SelfMotion::sample(&arm, p).unwrap();
            let r = m.route(&right, &left, 0.2).unwrap();
            assert_eq!(r.other_loop, !meet, "{p:?}: {r:?}");
            if meet {
                assert!(torus_distance(&r.goal, &left) < 0.05, "{r:?}");
                // the way is a chain of small steps, longer than the straight distance
                assert!(r.length > torus_distance(&right, &left), "{r:?}");
                // 0.2 along the way (plus at most one sample step), a little less straight
                let d = torus_distance(&r.waypoint, &right);
                assert!((0.15..0.3).contains(&d), "waypoint {d} from the start");
            } else {
                assert!(r.goal[1] > 0.0, "stayed right-bent: {r:?}");
            }
        }
    }
}
