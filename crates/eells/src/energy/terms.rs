//! The energy's stencil terms w · |P(Ψ_k) Σ_j c_j Ψ_j|², built once per grid (see the module
//! docs of [`crate::energy`] for the stencils and their weights).

use super::{Differences, Energy, Metric};
use crate::domain::Grid;
use crate::manifold::Manifold;

/// Stored in place of a centre for unprojected (harmonic) terms.
const UNPROJECTED: usize = usize::MAX;

/// The energy's stencil terms, stored flat: term t uses the nodes `idx[start[t]..start[t + 1]]`
/// with the coefficients `coef[..]`, weight `weight[t]`, and is projected at its centre.
#[derive(Debug, Clone)]
pub(crate) struct Terms {
    /// Offsets into `idx`/`coef`, one more than the number of terms.
    start: Vec<usize>,
    /// Node indices of all stencils, concatenated (distinct within a stencil).
    idx: Vec<usize>,
    /// Finite-difference coefficients, parallel to `idx`.
    coef: Vec<f64>,
    /// Volume weight of each term.
    weight: Vec<f64>,
    /// Node whose tangent projector applies, or [`UNPROJECTED`].
    center: Vec<usize>,
    /// How projected terms combine their values.
    differences: Differences,
}

impl Terms {
    /// Number of terms.
    pub fn len(&self) -> usize {
        self.weight.len()
    }

    /// Whether there are no terms (a 2-point interval has no second differences).
    pub fn is_empty(&self) -> bool {
        self.weight.is_empty()
    }

    /// Nodes and coefficients of term t.
    pub fn stencil(&self, t: usize) -> (&[usize], &[f64]) {
        let r = self.start[t]..self.start[t + 1];
        (&self.idx[r.clone()], &self.coef[r])
    }

    /// Volume weight of term t.
    pub fn weight(&self, t: usize) -> f64 {
        self.weight[t]
    }

    /// The node whose tangent projector applies to term t (`None`: an unprojected term).
    pub fn center(&self, t: usize) -> Option<usize> {
        let c = self.center[t];
        (c != UNPROJECTED).then_some(c)
    }

    /// The nodes of term t with its centre (for the system's pattern), into `out`.
    pub fn group(&self, t: usize, out: &mut Vec<usize>) {
        out.clear();
        out.extend_from_slice(self.stencil(t).0);
        if let Some(c) = self.center(t) {
            if !out.contains(&c) {
                out.push(c);
            }
        }
    }

    /// How projected terms combine their values.
    pub fn differences(&self) -> Differences {
        self.differences
    }

    /// The same terms with log-map (intrinsic) or embedded differences.
    pub fn with_differences(mut self, differences: Differences) -> Terms {
        self.differences = differences;
        self
    }

    /// Whether term t is evaluated with log-map differences on `manifold`.
    pub fn log_map(&self, t: usize, manifold: &dyn Manifold) -> bool {
        self.differences == Differences::LogMap
            && self.center[t] != UNPROJECTED
            && !manifold.is_affine()
    }

    /// Whether every term is a log-map term on `manifold`.
    pub fn all_log_map(&self, manifold: &dyn Manifold) -> bool {
        (0..self.len()).all(|t| self.log_map(t, manifold))
    }

    fn push(&mut self, nodes: &[(usize, f64)], weight: f64, center: usize) {
        if self.start.is_empty() {
            self.start.push(0);
        }
        // merge repeated nodes (only possible on very small periodic axes)
        let base = self.idx.len();
        for &(n, c) in nodes {
            match self.idx[base..].iter().position(|&m| m == n) {
                Some(p) => self.coef[base + p] += c,
                None => {
                    self.idx.push(n);
                    self.coef.push(c);
                }
            }
        }
        self.start.push(self.idx.len());
        self.weight.push(weight);
        self.center.push(center);
    }

    /// Build the terms of `energy` on `grid` (Euclidean metric on M).
    #[cfg(test)]
    pub fn build(grid: &Grid, energy: Energy) -> Terms {
        Self::build_with_metric(grid, energy, None)
    }

    /// Build the terms of `energy` on `grid` with the conformal metric Ω·δ on M (`None`: Ω = 1,
    /// the same terms as [`Terms::build`]). See [`super::metric`] for the derivation:
    /// Christoffel first-order parts added to each second-difference stencil, weights ×
    /// Ω^{m/2−2} (Eells) or Ω^{m/2−1} (harmonic), m = grid dimension. The metric must have one
    /// value per grid node (the problem checks it).
    pub fn build_with_metric(grid: &Grid, energy: Energy, metric: Option<&Metric>) -> Terms {
        debug_assert!(metric.is_none_or(|m| m.len() == grid.len()));
        let builder = Stencils::new(grid, metric);
        // embedded until the problem chooses (`Terms::with_differences`)
        let mut terms = Terms {
            start: vec![0],
            idx: Vec::new(),
            coef: Vec::new(),
            weight: Vec::new(),
            center: Vec::new(),
            differences: Differences::Embedded,
        };
        let mut nodes: Vec<(usize, f64)> = Vec::with_capacity(16);
        for k in 0..grid.len() {
            let mi = grid.multi_index(k);
            match energy {
                Energy::Eells => builder.eells(k, &mi, &mut nodes, &mut terms),
                Energy::Harmonic => builder.harmonic(k, &mi, &mut terms),
            }
        }
        terms
    }
}

/// The grid's finite-difference stencils, with the metric's Christoffel parts and weights.
struct Stencils<'g> {
    axes: &'g [crate::domain::Axis],
    strides: Vec<usize>,
    vol: f64,
    metric: Option<&'g Metric>,
}

impl<'g> Stencils<'g> {
    fn new(grid: &'g Grid, metric: Option<&'g Metric>) -> Self {
        Stencils {
            axes: grid.axes(),
            strides: grid.strides(),
            vol: grid.cell_volume(),
            metric,
        }
    }

    fn omega(&self, k: usize) -> f64 {
        self.metric.map_or(1.0, |m| m.values()[k])
    }

    /// Whether a central stencil along axis a fits at multi-index coordinate i.
    fn fits(&self, i: usize, a: usize) -> bool {
        self.axes[a].periodic || (i >= 1 && i + 1 < self.axes[a].points)
    }

    /// The node `delta` steps from node k (coordinate i) along axis a, wrapping periodic axes.
    fn step(&self, k: usize, i: usize, a: usize, delta: isize) -> usize {
        let n = self.axes[a].points as isize;
        let j = (i as isize + delta).rem_euclid(n) as usize;
        k - i * self.strides[a] + j * self.strides[a]
    }

    /// First difference along axis a at node k (coordinate i): (node, coefficient) pairs of the
    /// central difference, one-sided on the boundary.
    fn first(&self, k: usize, i: usize, a: usize) -> [(usize, f64); 2] {
        let h = self.axes[a].spacing();
        if self.fits(i, a) {
            [
                (self.step(k, i, a, -1), -0.5 / h),
                (self.step(k, i, a, 1), 0.5 / h),
            ]
        } else if i == 0 {
            [(k, -1.0 / h), (self.step(k, i, a, 1), 1.0 / h)]
        } else {
            [(self.step(k, i, a, -1), -1.0 / h), (k, 1.0 / h)]
        }
    }

    /// G_γ = ∂_γΩ / (2Ω) at node k for every axis γ, as ½ ∂_γ ln Ω: the same for smooth Ω,
    /// and well behaved where Ω changes by orders of magnitude between neighbours.
    fn half_log_grad(&self, k: usize, mi: &[usize]) -> Vec<f64> {
        (0..self.axes.len())
            .map(|g| match self.metric {
                None => 0.0,
                Some(_) => {
                    0.5 * self
                        .first(k, mi[g], g)
                        .iter()
                        .map(|&(n, c)| c * self.omega(n).ln())
                        .sum::<f64>()
                }
            })
            .collect()
    }

    /// The trapezoid factor of the axes not in `skip` (½ on the boundary layers of each
    /// non-periodic axis).
    fn trap(&self, mi: &[usize], skip: &[usize]) -> f64 {
        let mut t = 1.0;
        for (b, axis) in self.axes.iter().enumerate() {
            if skip.contains(&b) || axis.periodic {
                continue;
            }
            if mi[b] == 0 || mi[b] + 1 == axis.points {
                t *= 0.5;
            }
        }
        t
    }

    /// The Eells terms centred at node k: a second difference per axis whose stencil fits, and
    /// a mixed difference per pair of axes, each with its Christoffel parts.
    fn eells(&self, k: usize, mi: &[usize], nodes: &mut Vec<(usize, f64)>, terms: &mut Terms) {
        let d = self.axes.len();
        let gl = self.half_log_grad(k, mi);
        let scale = if self.metric.is_some() {
            self.omega(k).powf(d as f64 / 2.0 - 2.0)
        } else {
            1.0
        };
        for a in 0..d {
            if !self.fits(mi[a], a) {
                continue;
            }
            let h2 = self.axes[a].spacing().powi(2);
            nodes.clear();
            nodes.extend([
                (self.step(k, mi[a], a, -1), 1.0 / h2),
                (k, -2.0 / h2),
                (self.step(k, mi[a], a, 1), 1.0 / h2),
            ]);
            // − Σ_κ Γ^κ_aa ∂_κΨ with Γ^a_aa = G_a, Γ^κ_aa = −G_κ (κ ≠ a)
            for g in 0..d {
                let c = if g == a { -gl[g] } else { gl[g] };
                if c != 0.0 {
                    nodes.extend(self.first(k, mi[g], g).map(|(n, f)| (n, c * f)));
                }
            }
            terms.push(nodes, scale * self.vol * self.trap(mi, &[a]), k);
        }
        for a in 0..d {
            for b in a + 1..d {
                if !self.fits(mi[a], a) || !self.fits(mi[b], b) {
                    continue;
                }
                let c = 1.0 / (4.0 * self.axes[a].spacing() * self.axes[b].spacing());
                nodes.clear();
                for (da, db, s) in [(1, 1, c), (1, -1, -c), (-1, 1, -c), (-1, -1, c)] {
                    let ka = self.step(k, mi[a], a, da);
                    nodes.push((self.step(ka, mi[b], b, db), s));
                }
                // − G_b ∂_aΨ − G_a ∂_bΨ
                for (x, y) in [(a, b), (b, a)] {
                    let c = -gl[y];
                    if c != 0.0 {
                        nodes.extend(self.first(k, mi[x], x).map(|(n, f)| (n, c * f)));
                    }
                }
                terms.push(nodes, 2.0 * scale * self.vol * self.trap(mi, &[a, b]), k);
            }
        }
    }

    /// The harmonic terms from node k: a forward difference along every axis with a next node.
    fn harmonic(&self, k: usize, mi: &[usize], terms: &mut Terms) {
        let power = self.axes.len() as f64 / 2.0 - 1.0;
        for (a, axis) in self.axes.iter().enumerate() {
            if !axis.periodic && mi[a] + 1 == axis.points {
                continue;
            }
            let h = axis.spacing();
            let next = self.step(k, mi[a], a, 1);
            let scale = if self.metric.is_some() {
                (0.5 * (self.omega(k) + self.omega(next))).powf(power)
            } else {
                1.0
            };
            let nodes = [(k, -1.0 / h), (next, 1.0 / h)];
            terms.push(&nodes, scale * self.vol * self.trap(mi, &[a]), UNPROJECTED);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::Euclidean;

    /// The discrete Eells energy of a smooth function converges to the integral.
    #[test]
    fn eells_energy_of_quadratic_on_rectangle() {
        // Ψ = (x², x y, y²)  ⇒  Σ_αβ |∂αβΨ|² = 4 + 2·1 + 4 = 10 (Euclidean), ∫ over [0,1]×[0,2] = 20
        for n in [11usize, 41] {
            let g = Grid::rectangle([0.0, 0.0], [1.0, 2.0], [n, 2 * n - 1]).unwrap();
            let t = Terms::build(&g, Energy::Eells);
            let psi: Vec<f64> = (0..g.len())
                .flat_map(|k| {
                    let x = g.node(k);
                    [x[0] * x[0], x[0] * x[1], x[1] * x[1]]
                })
                .collect();
            let e = t.energy(&Euclidean::new(3), &psi);
            // missing half cells at the boundary: error O(h)
            let h = 1.0 / (n - 1) as f64;
            assert!((e - 20.0).abs() < 40.0 * h, "n={n}: {e}");
        }
    }

    #[test]
    fn harmonic_energy_of_linear_function_is_exact() {
        // Ψ = 3x − y on [0,1]×[0,1]: |∇Ψ|² = 10, trapezoid weights make the sum exact.
        let g = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [7, 5]).unwrap();
        let t = Terms::build(&g, Energy::Harmonic);
        let psi: Vec<f64> = (0..g.len())
            .map(|k| {
                let x = g.node(k);
                3.0 * x[0] - x[1]
            })
            .collect();
        let e = t.energy(&Euclidean::new(1), &psi);
        assert!((e - 10.0).abs() < 1e-12, "{e}");
    }

    #[test]
    fn affine_functions_have_zero_eells_energy() {
        let g = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [6, 9]).unwrap();
        let t = Terms::build(&g, Energy::Eells);
        let psi: Vec<f64> = (0..g.len())
            .map(|k| {
                let x = g.node(k);
                2.0 + 3.0 * x[0] - 5.0 * x[1]
            })
            .collect();
        assert!(t.energy(&Euclidean::new(1), &psi).abs() < 1e-18);
    }

    /// Ψ = s(x) = x + x²/2 is linear in the arc length of Ω = (1 + x)² (√Ω = ds/dx), so its
    /// covariant second derivative Ψ'' − (Ω'/2Ω)Ψ' vanishes: discrete energy O(h²).
    #[test]
    fn arc_length_function_has_no_energy_in_its_metric() {
        let mut prev = f64::INFINITY;
        for n in [21usize, 41, 81] {
            let g = Grid::interval(0.0, 1.0, n).unwrap();
            let omega = (0..n).map(|k| (1.0 + g.node(k)[0]).powi(2)).collect();
            let m = Metric::from_values(omega).unwrap();
            let psi: Vec<f64> = (0..n)
                .map(|k| g.node(k)[0] + 0.5 * g.node(k)[0].powi(2))
                .collect();
            let e = Terms::build_with_metric(&g, Energy::Eells, Some(&m))
                .energy(&Euclidean::new(1), &psi);
            let uniform = Terms::build(&g, Energy::Eells).energy(&Euclidean::new(1), &psi);
            assert!(e < 1e-3 * uniform, "n={n}: {e} vs {uniform}");
            assert!(e < 0.3 * prev, "n={n}: {e} after {prev}");
            prev = e;
        }
    }

    /// A uniform metric of 1 gives the very same terms as `build`.
    #[test]
    fn unit_metric_equals_uniform_terms() {
        let g = Grid::rectangle([0.0, 0.0], [1.0, 2.0], [5, 6]).unwrap();
        let m = Metric::from_values(vec![1.0; g.len()]).unwrap();
        for energy in [Energy::Eells, Energy::Harmonic] {
            let a = Terms::build(&g, energy);
            let b = Terms::build_with_metric(&g, energy, Some(&m));
            assert_eq!(a.idx, b.idx);
            assert_eq!(a.coef, b.coef);
            assert_eq!(a.weight, b.weight);
        }
    }

    /// Eells terms are projected at their own node, harmonic ones are not projected.
    #[test]
    fn centres_follow_the_energy() {
        let g = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [4, 3]).unwrap();
        let eells = Terms::build(&g, Energy::Eells);
        assert!((0..eells.len()).all(|t| eells.center(t).is_some()));
        let harmonic = Terms::build(&g, Energy::Harmonic);
        assert!((0..harmonic.len()).all(|t| harmonic.center(t).is_none()));
        let mut group = Vec::new();
        harmonic.group(0, &mut group);
        assert_eq!(group, harmonic.stencil(0).0);
    }

    /// A jump to the antipode on S² (e₀ up to node 10, −e₀ after it, 21 nodes): the paper's
    /// stencil gives it energy 0 (P(Ψ_k)(Ψ_{k−1} − 2Ψ_k + Ψ_{k+1}) vanishes when every value is
    /// ±Ψ_k), the log-map stencil charges each of the two nodes at the jump
    /// h |π b / h²|² = π²/h³, while the geodesic half circle from e₀ at node 0 to −e₀ at node 20 has log-map
    /// energy 0 (to round-off: its second differences cancel exactly).
    #[test]
    fn log_map_differences_charge_a_jump_to_the_antipode() {
        use crate::manifold::Sphere;
        let n = 21;
        let g = Grid::interval(0.0, 1.0, n).unwrap();
        let h = 1.0 / (n - 1) as f64;
        let s2 = Sphere::new(2);
        let jump: Vec<f64> = (0..n)
            .flat_map(|k| {
                if k <= 10 {
                    [1.0, 0.0, 0.0]
                } else {
                    [-1.0, 0.0, 0.0]
                }
            })
            .collect();
        let arc: Vec<f64> = (0..n)
            .flat_map(|k| {
                let t = std::f64::consts::PI * k as f64 / 20.0;
                [t.cos(), t.sin(), 0.0]
            })
            .collect();
        let embedded = Terms::build(&g, Energy::Eells);
        let log_map = embedded.clone().with_differences(Differences::LogMap);
        assert!(embedded.energy(&s2, &jump).abs() < 1e-20);
        let charged = log_map.energy(&s2, &jump);
        let expected = 2.0 * std::f64::consts::PI.powi(2) / h.powi(3);
        assert!(
            (charged - expected).abs() < 1e-12 * expected,
            "{charged} vs {expected}"
        );
        assert!(log_map.energy(&s2, &arc) < 1e-18 * expected);
    }
}
