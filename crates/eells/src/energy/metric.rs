//! A conformal metric g = Ω(x)·δ on the input domain M (Appendix D), for edge-aware splines.
//!
//! With a non-Euclidean metric g on M the Eells energy (eq. 11) is
//!
//! S(Ψ) = ∫_M g^{ac} g^{bd} ⟨∇'_a dΨ_b, ∇'_c dΨ_d⟩ √det g dx,
//!
//! where the covariant second derivative now contains the Christoffel symbols of g. For the
//! conformal metric g_{αβ} = Ω δ_{αβ} on an m-dimensional grid domain:
//!
//! **Christoffel symbols.** Γ^κ_{αβ} = ½ g^{κλ}(∂_α g_{λβ} + ∂_β g_{λα} − ∂_λ g_{αβ}) with
//! g^{κλ} = δ_{κλ}/Ω gives
//!
//! Γ^κ_{αβ} = (δ_{κα} ∂_βΩ + δ_{κβ} ∂_αΩ − δ_{αβ} ∂_κΩ) / (2Ω).
//!
//! **Covariant Hessian.** ∇'_β dΨ_α = ∂_α∂_βΨ − Σ_κ Γ^κ_{αβ} ∂_κΨ, i.e.
//!
//! ∇'_β dΨ_α = ∂_α∂_βΨ − (∂_βΩ/2Ω) ∂_αΨ − (∂_αΩ/2Ω) ∂_βΨ + δ_{αβ} Σ_γ (∂_γΩ/2Ω) ∂_γΨ,
//!
//! then projected onto T_Ψ N (Theorem 2: the ⊤ of the ambient expression). This is the
//! formula of Appendix D **with the factor δ_{αβ} on the last sum**, which the printed
//! formula lacks (there the gradient sum would also enter the mixed α ≠ β derivatives, which is
//! not the Levi-Civita connection of g; in 1-D both agree). Check in 1-D (m = 1, arc length
//! ds = √Ω dx): Ψ_ss = (Ψ'' − (Ω'/2Ω) Ψ') / Ω, exactly the formula above divided by Ω = g_{xx}.
//!
//! **Weights (eq. 11).** √det g · g^{ac} g^{bd} = Ω^{m/2} · Ω^{−2} for the Eells energy, and
//! √det g · g^{ab} = Ω^{m/2} · Ω^{−1} for the harmonic energy (which is therefore conformally
//! invariant in 2-D: the metric has no effect on it there).
//!
//! **Discretisation** (`Terms::build_with_metric`). Each
//! term of the uniform energy keeps its nodes, trapezoid factors and natural boundary
//! conditions (a term exists exactly where its second difference fits); the first-order
//! Christoffel parts are added to its stencil as central first differences
//! (Ψ_{k+e} − Ψ_{k−e})/(2h) — one-sided where the node lies on the boundary of that axis — and
//! the weight is multiplied by Ω_k^{m/2−2} (Ω at the term's centre node). The Christoffel
//! factors ∂_γΩ/2Ω = ½ ∂_γ ln Ω are central differences of ln Ω over the node array
//! (one-sided on the boundary): for smooth Ω this is the same to O(h²), and where Ω jumps by
//! orders of magnitude between neighbouring pixels the difference of ln Ω stays bounded
//! (a difference of Ω divided by the small Ω of one side would put an enormous penalty on
//! the gradient right next to every edge — the opposite of what the metric is for). Harmonic edge terms
//! use Ω at the edge midpoint, (Ω_k + Ω_{k+e})/2, to the power m/2 − 1. Only stencil
//! coefficients and weights change, so the solver is the same.
//!
//! **Constant Ω.** All Γ vanish and every Eells term is scaled by Ω^{m/2−2}: the spline for
//! (Ω, C) is exactly the uniform spline for C·Ω^{2−m/2} — C·Ω on a rectangle, C·Ω^{3/2} on an
//! interval — the same as stretching the domain by √Ω (the scaling law of
//! the raw weight C, which [`crate::Smoothing::Lambda`] makes scale-free).
//!
//! **Edges** ([`Metric::from_gradients`]). Sec. 4.4 uses "the norm of the image gradients as
//! multiplier in the metric" without a formula. We use Ω = 1 + gain·(g_σ ∗ |∇I|²), |∇I|²
//! summed over the given channels, each in [0, 1], with central differences in pixel units,
//! then smoothed by a Gaussian g_σ of a pixel or two: flat regions keep the Euclidean metric,
//! and the band around an edge becomes long in the metric. The square (rather than |∇I|)
//! keeps Ω smooth where the gradient vanishes and makes weak texture count little compared
//! with real edges. The smoothing matters for the Eells energy: the spline can only use the
//! extra length of an edge band if the band is a few nodes wide, so that a transition fits
//! inside it where Ω is large and nearly constant (a one-pixel band of huge Ω leaves no room,
//! and the Christoffel terms at its sides then resist any gradient there).

use crate::error::{Error, Field, Result};

/// A conformal metric Ω(x)·δ on a grid domain: one positive value of Ω per grid node
/// (node order of [`crate::Grid`], first axis fastest — for an image, row-major).
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    omega: Vec<f64>,
}

impl Metric {
    /// Default gain G of the edge metric ([`Metric::from_gradients`]): with gradients of
    /// values in [0, 1] in pixel units, a sharp edge (|∇I|² ≈ 0.25) makes Ω ≈ 2.5·10⁴.
    pub const DEFAULT_EDGE_GAIN: f64 = 1e5;
    /// Default Gaussian σ of the edge metric, in pixels: a band of a few nodes around each
    /// edge, enough room for the spline's transition (see the module docs).
    pub const DEFAULT_EDGE_BLUR: f64 = 1.0;

    /// A metric from the values of Ω at the grid nodes; each must be finite and positive
    /// (errors name the offending `metric[k]`). The length is checked against the grid when
    /// the problem is fitted.
    pub fn from_values(omega: Vec<f64>) -> Result<Self> {
        if omega.is_empty() {
            return Err(Error::invalid(
                Field::Metric(None),
                "needs one value per grid node, got none",
            ));
        }
        for (k, &v) in omega.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::invalid(
                    Field::Metric(Some(k)),
                    format!("is not a finite number ({v})"),
                ));
            }
            if v <= 0.0 {
                return Err(Error::invalid(
                    Field::Metric(Some(k)),
                    format!("must be positive, got {v}"),
                ));
            }
        }
        Ok(Metric { omega })
    }

    /// The edge metric of Sec. 4.4 for a `width` × `height` image:
    /// Ω = 1 + gain·(g_σ ∗ Σ_c |∇I_c|²) over the channels (each row-major, values in [0, 1]),
    /// gradients by central differences in pixel units (one-sided on the border), smoothed by
    /// a Gaussian of standard deviation `blur` pixels (0: none). See the module docs.
    pub fn from_gradients(
        width: usize,
        height: usize,
        channels: &[&[f64]],
        gain: f64,
        blur: f64,
    ) -> Result<Self> {
        if !(gain.is_finite() && gain >= 0.0) {
            return Err(Error::invalid(
                Field::EdgeGain,
                format!("must be a non-negative finite number, got {gain}"),
            ));
        }
        if !(blur.is_finite() && (0.0..=100.0).contains(&blur)) {
            return Err(Error::invalid(
                Field::EdgeBlur,
                format!("must be a number of pixels in [0, 100], got {blur}"),
            ));
        }
        let n = width * height;
        if width < 2 || height < 2 {
            return Err(Error::invalid(
                Field::Image,
                format!("needs at least 2×2 pixels, got {width}×{height}"),
            ));
        }
        let mut g2 = vec![0.0; n];
        for (c, ch) in channels.iter().enumerate() {
            if ch.len() != n {
                return Err(Error::invalid(
                    Field::Channel(c),
                    format!("expected {n} values, got {}", ch.len()),
                ));
            }
            for y in 0..height {
                for x in 0..width {
                    let at = |x: usize, y: usize| ch[x + width * y];
                    let gx = central(x, width, |i| at(i, y));
                    let gy = central(y, height, |j| at(x, j));
                    g2[x + width * y] += gx * gx + gy * gy;
                }
            }
        }
        if blur > 0.0 {
            g2 = gaussian(&g2, width, height, blur);
        }
        Metric::from_values(g2.into_iter().map(|v| 1.0 + gain * v).collect())
    }

    /// The values of Ω, one per node.
    pub fn values(&self) -> &[f64] {
        &self.omega
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    /// Never true for a constructed metric.
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }
}

/// Separable Gaussian blur (σ in pixels), weights renormalised at the border.
fn gaussian(v: &[f64], width: usize, height: usize, sigma: f64) -> Vec<f64> {
    let r = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f64> = (-r..=r)
        .map(|i| (-0.5 * (i as f64 / sigma).powi(2)).exp())
        .collect();
    let pass = |src: &[f64], len: usize, count: usize, at: &dyn Fn(usize, usize) -> usize| {
        let mut out = vec![0.0; src.len()];
        for line in 0..count {
            for i in 0..len {
                let (mut sum, mut wsum) = (0.0, 0.0);
                for (j, w) in kernel.iter().enumerate() {
                    let t = i as isize + j as isize - r;
                    if t >= 0 && (t as usize) < len {
                        sum += w * src[at(t as usize, line)];
                        wsum += w;
                    }
                }
                out[at(i, line)] = sum / wsum;
            }
        }
        out
    };
    let rows = pass(v, width, height, &|x, y| x + width * y);
    pass(&rows, height, width, &|y, x| x + width * y)
}

/// Central difference of f at i on 0..n (unit spacing), one-sided at the ends.
fn central(i: usize, n: usize, f: impl Fn(usize) -> f64) -> f64 {
    if i == 0 {
        f(1) - f(0)
    } else if i + 1 == n {
        f(i) - f(i - 1)
    } else {
        0.5 * (f(i + 1) - f(i - 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_value() {
        let e = Metric::from_values(vec![1.0, 0.0]).unwrap_err().to_string();
        assert!(e.starts_with("metric[1]:"), "{e}");
        let e = Metric::from_values(vec![f64::NAN]).unwrap_err().to_string();
        assert!(e.starts_with("metric[0]:"), "{e}");
        assert!(Metric::from_values(vec![]).is_err());
    }

    #[test]
    fn gradient_metric_marks_edges() {
        // a vertical step between columns 1 and 2 of a 4×3 image
        let img: Vec<f64> = (0..12)
            .map(|k| if k % 4 >= 2 { 1.0 } else { 0.0 })
            .collect();
        let m = Metric::from_gradients(4, 3, &[&img], 8.0, 0.0).unwrap();
        let v = m.values();
        // central difference 0.5 at columns 1 and 2: Ω = 1 + 8·0.25 = 3; 1 elsewhere
        assert_eq!(v[0], 1.0);
        assert!((v[1] - 3.0).abs() < 1e-12 && (v[2] - 3.0).abs() < 1e-12);
        assert_eq!(v[3], 1.0);
    }
}
