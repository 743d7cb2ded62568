//! Discrete energies on the grid: Eells (eq. 1) and harmonic (eq. 9), and the data term (eq. 3).
//!
//! Both energies are sums of **terms** `w · |P(Ψ_k) Σ_j c_j Ψ_j|²` over finite-difference
//! stencils, where P(Ψ_k) is the tangent projector of N at the stencil's centre (Eells) or the
//! identity (harmonic). The weights w carry the cell volume, so that the sum approximates the
//! integral over M and a fixed data weight C gives the same spline at every resolution.
//!
//! **Eells** (eq. 1), S = ∫_M Σ_{α,β} |(∂_α∂_β Ψ)^⊤|² dx: at every node k and axis α whose
//! central second difference fits, the term (Ψ_{k−e_α} − 2Ψ_k + Ψ_{k+e_α}) / h_α² with weight
//! vol · Π_{β≠α} τ_β, where vol = Π h and τ_β is the trapezoid factor (½ on the two boundary
//! layers of a non-periodic axis β, 1 elsewhere); for every pair α < β at nodes interior in both,
//! the central mixed difference (Ψ_{++} − Ψ_{+−} − Ψ_{−+} + Ψ_{−−}) / (4 h_α h_β), weight 2·vol
//! (the pairs αβ and βα of the sum).
//!
//! **Natural boundary conditions** (eq. 2): no term is placed where a stencil does not fit.
//! This is exactly the paper's virtual-point scheme (Sec. 3.1) with the virtual values
//! eliminated: a virtual value enters only the boundary node's own second difference, so
//! minimising over it makes that difference vanish — the first condition of (2) — and the
//! second condition only determines the outer virtual values. The free boundary of the discrete
//! problem then yields a spline that continues linearly (geodesically) beyond the data.
//!
//! **Harmonic** (eq. 9), S = ∫_M Σ_α |∂_α Ψ|² dx, discretised by forward differences on every
//! grid edge, (Ψ_{k+e_α} − Ψ_k) / h_α with the trapezoid weights of the other axes. The chord
//! |Ψ_{k+e} − Ψ_k| is used rather than the geodesic distance: both agree to O(h³) per edge, the
//! chord keeps the energy a quadratic in the embedding, and its constrained minimisers are
//! equally spaced along geodesics, like the continuous harmonic map (piecewise geodesic,
//! constant beyond the data).
//!
//! **Non-uniform metric** on M (Appendix D): a conformal metric Ω·δ adds Christoffel
//! first-order parts to the stencils and Ω-powers to the weights; see [`metric`] and
//! [`Terms::build_with_metric`].
//!
//! **Log-map second differences** ([`Differences::LogMap`], an option for flat N: the circle,
//! tori, products with R^p). The embedded stencil P(Ψ_k) Σ_j c_j Ψ_j measures a turn between
//! neighbours by the chord: on S¹ with Ψ_j = (cos θ_j, sin θ_j) its tangent coordinate is
//! Σ_j c_j sin(θ_j − θ_k), which *falls* again beyond a quarter turn, so a jump of nearly π
//! between two neighbours costs almost nothing, and an energy that is a sum of such terms has
//! many nearly flat valleys. The intrinsic stencil replaces each Ψ_j by its logarithm at the
//! centre,
//!
//! r_k = Σ_j c_j log_{Ψ_k}(Ψ_j)  (on S¹: Σ_j c_j wrap(θ_j − θ_k), wrap into (−π, π]),
//!
//! the finite-difference stencil applied in normal coordinates at Ψ_k. *Consistency*: the
//! coefficients of every stencil sum to zero (they annihilate constants; the Christoffel first
//! differences of the metric too), so on a flat N, where normal coordinates at Ψ_k are an
//! affine chart φ (the lifted angle on S¹), r_k = Σ_j c_j (φ_j − φ_k) = Σ_j c_j φ_j: exactly
//! the Euclidean stencil of the chart φ ∘ Ψ, whose Taylor expansion is the covariant second
//! derivative ∇dΨ (eq. 1, Appendix D: with the metric's Christoffel parts) with the same
//! O(h²) error as the Euclidean stencil. The embedded stencil differs from it by
//! O(h²) as well (on S¹, Σ_j c_j (sin Δ_j − Δ_j) = −Σ_j c_j Δ_j³/6 + … with Δ_j = O(h),
//! c_j = O(h⁻²), and the odd part of Δ_j³ cancels in a symmetric stencil), so both are
//! consistent discretisations of the same energy and converge to the same spline. The
//! difference is in the landscape: with a fixed lift the log-map energy is a **quadratic** in
//! φ — the Gauss–Newton model of it is exact, and the Newton iteration on the (then only
//! mildly nonlinear, through the data term) objective converges in a few steps. It is
//! discontinuous only where a neighbour is exactly antipodal (the cut locus of log), which
//! a minimiser avoids. On curved N (S², SO(3)) the log map's derivative needs Jacobi fields;
//! the option is refused there ([`Manifold::parallel_transport`] returns false).
//!
//! **Data term** (eq. 3), C Σ_i d²(y_i, Ψ(x_i)) with Ψ(x_i) = π(Σ_j s_ij Ψ_j), the
//! projection onto N of the multilinear interpolant of the grid values (the issue's
//! improvement over the paper's weighted k-nearest neighbours).

pub mod metric;

pub use metric::Metric;

use crate::domain::Grid;
use crate::manifold::Manifold;

/// Which smoothness energy the spline minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Energy {
    /// Second order, eq. (1): smooth splines extrapolating geodesically (the default).
    #[default]
    Eells,
    /// First order, eq. (9): piecewise geodesic, constant beyond the data.
    Harmonic,
}

/// How a stencil's values are combined on a curved N (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Differences {
    /// P(Ψ_k) Σ_j c_j Ψ_j in the embedding, the paper's discretisation (the default).
    #[default]
    Embedded,
    /// Σ_j c_j log_{Ψ_k}(Ψ_j), the stencil in normal coordinates at the centre: quadratic in
    /// the lifted values on flat N (circle, tori); only for manifolds with a path-independent
    /// [`Manifold::parallel_transport`].
    LogMap,
}

/// The energy's stencil terms, stored flat: term t uses nodes `idx[start[t]..start[t+1]]`
/// with coefficients `coef[..]`, weight `weight[t]`, and is projected at `center[t]`
/// (`NO_CENTER` for unprojected, harmonic terms).
#[derive(Debug, Clone, Default)]
pub struct Terms {
    /// Offsets into `idx`/`coef`, one more than the number of terms.
    pub start: Vec<usize>,
    /// Node indices of all stencils, concatenated (distinct within a stencil).
    pub idx: Vec<usize>,
    /// Finite-difference coefficients, parallel to `idx`.
    pub coef: Vec<f64>,
    /// Volume weight of each term.
    pub weight: Vec<f64>,
    /// Node whose tangent projector applies, or `NO_CENTER`.
    pub center: Vec<usize>,
    /// How projected terms combine their values ([`Differences::Embedded`] by default).
    pub differences: Differences,
}

/// Marker for an unprojected term.
pub const NO_CENTER: usize = usize::MAX;

/// `d` wrapped into [−P/2, P/2] by the period P (P = 0: unchanged): a difference of
/// [`Manifold::chart`] coordinates made a logarithm.
#[inline]
pub fn wrap(d: f64, period: f64) -> f64 {
    if period <= 0.0 {
        return d;
    }
    // chart values lie in one period, so their differences need at most one correction (a
    // compare instead of a call of libm's round, which was 4 % of a megapixel fit)
    let half = 0.5 * period;
    if d > half {
        if d <= 3.0 * half {
            return d - period;
        }
    } else if d >= -half {
        return d;
    } else if d >= -3.0 * half {
        return d + period;
    }
    d - period * (d / period).round()
}

/// Chart coordinates φ of every node of `psi` (m per node) and the chart's periods, where N
/// offers a chart ([`Manifold::chart`]); for the log-map terms, whose r_k is then
/// Σ_j c_j wrap(φ_j − φ_k) in the frame at Ψ_k. The same to round-off as Σ_j c_j log_{Ψ_k}(Ψ_j)
/// (both differences of angles carry an absolute error of a few 1e-16), at one atan2 per node
/// instead of one per stencil entry.
pub(crate) fn node_charts(manifold: &dyn Manifold, psi: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    use rayon::prelude::*;
    const CHUNK: usize = 4096;
    let (p, m) = (manifold.ambient_dim(), manifold.dim());
    let nodes = psi.len() / p.max(1);
    let mut phi = vec![0.0; nodes * m];
    if nodes == 0 || m == 0 || !manifold.chart(&psi[..p], &mut phi[..m]) {
        return None;
    }
    phi.par_chunks_mut(m * CHUNK)
        .enumerate()
        .for_each(|(c, out)| {
            for (k, o) in out.chunks_mut(m).enumerate() {
                let node = c * CHUNK + k;
                manifold.chart(&psi[node * p..(node + 1) * p], o);
            }
        });
    Some((phi, (0..m).map(|a| manifold.chart_period(a)).collect()))
}

/// ρ_f = Σ_j c_j wrap(φ_j − φ_k) of the stencil (`idx`, `coef`) centred at node k, from the
/// nodes' chart coordinates `phi` (m per node) and the chart's periods: a log-map term's
/// residual in the frame at Ψ_k (see [`node_charts`]).
pub(crate) fn chart_residual(
    (phi, period): (&[f64], &[f64]),
    center: usize,
    idx: &[usize],
    coef: &[f64],
    out: &mut [f64],
) {
    let m = period.len();
    for (a, (o, &per)) in out.iter_mut().zip(period).enumerate() {
        let pk = phi[center * m + a];
        *o = idx
            .iter()
            .zip(coef)
            .map(|(&j, &c)| c * wrap(phi[j * m + a] - pk, per))
            .sum();
    }
}

/// Terms per chunk of a parallel [`Terms::energy`] (about 5 000 grid nodes in 2-D): below it
/// the sum runs on one thread, where thread start-up would cost more than it saves.
pub const ENERGY_CHUNK: usize = 16_384;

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

    /// The same terms with log-map (intrinsic) or embedded differences.
    pub fn with_differences(mut self, differences: Differences) -> Terms {
        self.differences = differences;
        self
    }

    /// Whether term t is evaluated with log-map differences on `manifold`.
    pub fn log_map(&self, t: usize, manifold: &dyn Manifold) -> bool {
        self.differences == Differences::LogMap
            && self.center[t] != NO_CENTER
            && !manifold.is_flat()
    }

    /// Build the terms of `energy` on `grid` (Euclidean metric on M).
    pub fn build(grid: &Grid, energy: Energy) -> Terms {
        Self::build_with_metric(grid, energy, None)
    }

    /// Build the terms of `energy` on `grid` with the conformal metric Ω·δ on M (`None`: Ω = 1,
    /// the same terms as [`Terms::build`]). See [`metric`] for the derivation: Christoffel
    /// first-order parts added to each second-difference stencil, weights × Ω^{m/2−2}
    /// (Eells) or Ω^{m/2−1} (harmonic), m = grid dimension.
    ///
    /// # Panics
    /// If the metric does not have one value per grid node ([`crate::Problem::fit`] checks
    /// this and returns an error instead).
    pub fn build_with_metric(grid: &Grid, energy: Energy, metric: Option<&Metric>) -> Terms {
        let axes = grid.axes();
        let d = axes.len();
        let strides = grid.strides();
        let vol = grid.cell_volume();
        if let Some(m) = metric {
            assert_eq!(m.len(), grid.len(), "metric needs one value per grid node");
        }
        let omega = |k: usize| metric.map_or(1.0, |m| m.values()[k]);
        let mut terms = Terms {
            start: vec![0],
            ..Default::default()
        };
        let fits = |i: usize, a: usize| axes[a].periodic || (i >= 1 && i + 1 < axes[a].points);
        let step = |k: usize, i: usize, a: usize, delta: isize| -> usize {
            let n = axes[a].points as isize;
            let j = (i as isize + delta).rem_euclid(n) as usize;
            k - i * strides[a] + j * strides[a]
        };
        // first difference along axis a at node k (multi-index i = mi[a]): (node, coefficient)
        // pairs of the central difference, one-sided on the boundary
        let first = |k: usize, i: usize, a: usize| -> [(usize, f64); 2] {
            let h = axes[a].spacing();
            if fits(i, a) {
                [(step(k, i, a, -1), -0.5 / h), (step(k, i, a, 1), 0.5 / h)]
            } else if i == 0 {
                [(k, -1.0 / h), (step(k, i, a, 1), 1.0 / h)]
            } else {
                [(step(k, i, a, -1), -1.0 / h), (k, 1.0 / h)]
            }
        };
        // G_γ = ∂_γΩ / (2Ω) at node k for every axis γ
        let half_log_grad = |k: usize, mi: &[usize]| -> Vec<f64> {
            (0..d)
                .map(|g| match metric {
                    None => 0.0,
                    // ½ ∂_γ ln Ω: the same as ∂_γΩ / 2Ω for smooth Ω, and well behaved
                    // where Ω changes by orders of magnitude between neighbours
                    Some(_) => {
                        0.5 * first(k, mi[g], g)
                            .iter()
                            .map(|&(n, c)| c * omega(n).ln())
                            .sum::<f64>()
                    }
                })
                .collect()
        };
        let eells_power = d as f64 / 2.0 - 2.0;
        let harmonic_power = d as f64 / 2.0 - 1.0;
        let trap = |mi: &[usize], skip: &[usize]| -> f64 {
            let mut t = 1.0;
            for (b, axis) in axes.iter().enumerate() {
                if skip.contains(&b) || axis.periodic {
                    continue;
                }
                if mi[b] == 0 || mi[b] + 1 == axis.points {
                    t *= 0.5;
                }
            }
            t
        };
        let mut nodes: Vec<(usize, f64)> = Vec::with_capacity(16);
        for k in 0..grid.len() {
            let mi = grid.multi_index(k);
            match energy {
                Energy::Eells => {
                    let gl = half_log_grad(k, &mi);
                    let scale = if metric.is_some() {
                        omega(k).powf(eells_power)
                    } else {
                        1.0
                    };
                    for a in 0..d {
                        if !fits(mi[a], a) {
                            continue;
                        }
                        let h2 = axes[a].spacing().powi(2);
                        nodes.clear();
                        nodes.extend([
                            (step(k, mi[a], a, -1), 1.0 / h2),
                            (k, -2.0 / h2),
                            (step(k, mi[a], a, 1), 1.0 / h2),
                        ]);
                        // − Σ_κ Γ^κ_aa ∂_κΨ with Γ^a_aa = G_a, Γ^κ_aa = −G_κ (κ ≠ a)
                        for g in 0..d {
                            let c = if g == a { -gl[g] } else { gl[g] };
                            if c != 0.0 {
                                nodes.extend(first(k, mi[g], g).map(|(n, f)| (n, c * f)));
                            }
                        }
                        terms.push(&nodes, scale * vol * trap(&mi, &[a]), k);
                    }
                    for a in 0..d {
                        for b in a + 1..d {
                            if !fits(mi[a], a) || !fits(mi[b], b) {
                                continue;
                            }
                            let c = 1.0 / (4.0 * axes[a].spacing() * axes[b].spacing());
                            nodes.clear();
                            for (da, db, s) in [(1, 1, c), (1, -1, -c), (-1, 1, -c), (-1, -1, c)] {
                                let ka = step(k, mi[a], a, da);
                                let kab = step(ka, mi[b], b, db);
                                nodes.push((kab, s));
                            }
                            // − G_b ∂_aΨ − G_a ∂_bΨ
                            for (x, y) in [(a, b), (b, a)] {
                                let c = -gl[y];
                                if c != 0.0 {
                                    nodes.extend(first(k, mi[x], x).map(|(n, f)| (n, c * f)));
                                }
                            }
                            terms.push(&nodes, 2.0 * scale * vol * trap(&mi, &[a, b]), k);
                        }
                    }
                }
                Energy::Harmonic => {
                    for a in 0..d {
                        if !axes[a].periodic && mi[a] + 1 == axes[a].points {
                            continue;
                        }
                        let h = axes[a].spacing();
                        let next = step(k, mi[a], a, 1);
                        let scale = if metric.is_some() {
                            (0.5 * (omega(k) + omega(next))).powf(harmonic_power)
                        } else {
                            1.0
                        };
                        let nodes = [(k, -1.0 / h), (next, 1.0 / h)];
                        terms.push(&nodes, scale * vol * trap(&mi, &[a]), NO_CENTER);
                    }
                }
            }
        }
        terms
    }

    /// Energy of grid values `psi` (node-major, p values per node, all on N):
    /// Σ_t w_t |P(Ψ_center) Σ_j c_j Ψ_j|².
    ///
    /// Large sums run on rayon's threads in fixed chunks of [`ENERGY_CHUNK`] terms whose partial
    /// sums are added in order, so the value does not depend on the number of threads.
    pub fn energy(&self, manifold: &dyn Manifold, psi: &[f64]) -> f64 {
        use rayon::prelude::*;
        let charts = if self.differences == Differences::LogMap && !manifold.is_flat() {
            node_charts(manifold, psi)
        } else {
            None
        };
        let charts = charts.as_ref();
        let chunks = self.len().div_ceil(ENERGY_CHUNK);
        if chunks <= 1 {
            return self.energy_range(manifold, psi, 0..self.len(), charts);
        }
        let parts: Vec<f64> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let range = c * ENERGY_CHUNK..((c + 1) * ENERGY_CHUNK).min(self.len());
                self.energy_range(manifold, psi, range, charts)
            })
            .collect();
        parts.iter().sum()
    }

    /// [`Terms::energy`] of the terms `range` only.
    fn energy_range(
        &self,
        manifold: &dyn Manifold,
        psi: &[f64],
        range: std::ops::Range<usize>,
        charts: Option<&(Vec<f64>, Vec<f64>)>,
    ) -> f64 {
        let (p, m) = (manifold.ambient_dim(), manifold.dim());
        let flat = manifold.is_flat();
        let mut basis = vec![0.0; p * m];
        let mut r = vec![0.0; p];
        let mut last_center = NO_CENTER;
        let mut total = 0.0;
        let mut v = vec![0.0; p];
        let mut rf = vec![0.0; m];
        for t in range {
            let (nodes, coefs) = self.stencil(t);
            r.iter_mut().for_each(|v| *v = 0.0);
            if self.log_map(t, manifold) {
                // |Σ_j c_j log_{Ψ_k}(Ψ_j)|², already tangent at Ψ_k
                let k = self.center[t];
                if let Some((phi, period)) = charts {
                    // in the frame at Ψ_k: Σ_j c_j wrap(φ_j − φ_k)
                    chart_residual((phi, period), k, nodes, coefs, &mut rf);
                    total += self.weight[t] * rf.iter().map(|v| v * v).sum::<f64>();
                    continue;
                }
                let pk = &psi[k * p..(k + 1) * p];
                for (&j, &c) in nodes.iter().zip(coefs) {
                    if j != k {
                        manifold.log(pk, &psi[j * p..(j + 1) * p], &mut v);
                        r.iter_mut().zip(&v).for_each(|(a, b)| *a += c * b);
                    }
                }
                total += self.weight[t] * r.iter().map(|v| v * v).sum::<f64>();
                continue;
            }
            for (&j, &c) in nodes.iter().zip(coefs) {
                for i in 0..p {
                    r[i] += c * psi[j * p + i];
                }
            }
            let center = self.center[t];
            let sq = if center == NO_CENTER || flat {
                r.iter().map(|v| v * v).sum::<f64>()
            } else {
                if center != last_center {
                    manifold.tangent_basis(&psi[center * p..(center + 1) * p], &mut basis);
                    last_center = center;
                }
                // |P r|² = |Bᵀ r|² for an orthonormal tangent basis B
                (0..m)
                    .map(|a| {
                        let c: f64 = (0..p).map(|i| basis[i * m + a] * r[i]).sum();
                        c * c
                    })
                    .sum()
            };
            total += self.weight[t] * sq;
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::Euclidean;

    /// `wrap` lands in [−P/2, P/2] and differs from its argument by a multiple of P, on either
    /// side of every branch of its fast path (±P/2, ±3P/2) and far outside them.
    #[test]
    fn wrap_reduces_by_whole_periods() {
        let period = std::f64::consts::TAU;
        let mut d = -10.0 * period;
        while d <= 10.0 * period {
            let w = wrap(d, period);
            assert!(w.abs() <= 0.5 * period, "{d} -> {w}");
            let k = (d - w) / period;
            assert!((k - k.round()).abs() < 1e-12, "{d} -> {w}");
            d += 0.0137;
        }
        for d in [0.5, 1.5, -0.5, -1.5].map(|f| f * period) {
            for e in [-1e-12, 0.0, 1e-12] {
                let w = wrap(d + e, period);
                assert!(w.abs() <= 0.5 * period + 1e-12, "{} -> {w}", d + e);
            }
        }
        assert_eq!(wrap(7.5, 0.0), 7.5);
    }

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
}
