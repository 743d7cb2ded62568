//! What a manifold declares about itself beyond the required operations, so that the solver can
//! take faster or constrained paths without probing: a known closed-form geometry, a global
//! parallel frame with a chart, a boundary. [`Product`](super::Product) combines its factors'
//! declarations, and the shared check suite (`manifold::testing`) verifies every declared one.

/// Geometry of N ⊂ R^p that the solver knows in closed form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KnownGeometry {
    /// Nothing beyond the trait's operations (default).
    #[default]
    General,
    /// N = R^p with the identity projection: every curvature term vanishes and the energy is
    /// quadratic (the Euclidean space and products of Euclidean spaces).
    Affine,
    /// The unit sphere S^m ⊂ R^(m+1) (the circle for m = 1) with π(z) = z / |z| and
    /// Π(u, v) = −⟨u, v⟩ x: the paper's embedded stencils are assembled in closed form.
    UnitSphere,
}

/// A global parallel frame: zero curvature, trivial holonomy and a
/// [`Manifold::tangent_basis`](super::Manifold::tangent_basis) that is parallel, T_{y→x} B_y = B_x
/// for all x, y (the circle, tori, R^p and products of them).
///
/// This is what log-map second differences ([`crate::Differences::LogMap`]) need: on such N,
/// log_x(y) in the basis at x is a difference of chart coordinates, its derivative in y is the
/// identity in tangent coordinates, and the energy's Newton matrix does not depend on the
/// iterate.
pub trait ParallelFrame: Send + Sync {
    /// Parallel transport of the tangent vector `v` at `y` to `x` (both on N) along the
    /// minimising geodesic, written to `out` (ambient, length p).
    fn parallel_transport(&self, x: &[f64], y: &[f64], v: &[f64], out: &mut [f64]);

    /// A chart φ (write φ(x), length m, into `out`) in which the log map is a difference:
    /// log_x(y) in the tangent basis at x is wrap(φ(y) − φ(x)), coordinate a wrapped into
    /// [−P_a/2, P_a/2] by its period P_a = [`ParallelFrame::chart_period`], wherever y is not in
    /// the cut locus of x. The log-map terms then cost one chart evaluation per node.
    fn chart(&self, x: &[f64], out: &mut [f64]);

    /// Period of chart coordinate `a` (0: not periodic).
    fn chart_period(&self, a: usize) -> f64;
}

/// The derivatives of the logarithm in both arguments, for intrinsic (log-map) second
/// differences Σ_j c_j log_{Ψ_k}(Ψ_j) on curved N ([`crate::Differences::LogMap`]), whose
/// exact Newton model needs them: see [`LogJet`] for what is computed. Offered in closed form
/// by the unit spheres, SO(3), R^p and products of them; the shared check suite compares it
/// with central differences of [`Manifold::log`](super::Manifold::log) along geodesics.
pub trait LogDerivatives: Send + Sync {
    /// The [`LogJet`] of log at (x, y) (both on N, y not in the cut locus of x) for the vector
    /// `a` (length p), into `out` (whose fields must have the lengths [`LogJet::new`] gives).
    fn log_jet(&self, x: &[f64], y: &[f64], a: &[f64], out: &mut LogJet);

    /// The [`TangentLogJet`] of log at (x, y) for `a`: the [`LogJet`] on the tangent bases
    /// `bx` of T_xN and `by` of T_yN (p × m each, row-major, the columns' ambient vectors), into
    /// `out` (lengths as [`TangentLogJet::new`] gives). The default projects
    /// [`LogDerivatives::log_jet`]; a closed form on the m tangent directions is cheaper where
    /// m < p (SO(3): 3 directions instead of 9).
    fn tangent_log_jet(
        &self,
        x: &[f64],
        y: &[f64],
        a: &[f64],
        bx: &[f64],
        by: &[f64],
        out: &mut TangentLogJet,
    ) {
        self.log_jet(x, y, a, &mut out.ambient);
        out.project(bx, by);
    }
}

/// A [`LogJet`] on tangent bases B_x, B_y (p × m, row-major): with both p × m matrices and
/// the 2m × 2m matrix row-major,
///
/// * `fx` = ∂_x L B_x and `fy` = ∂_y L B_y;
/// * `pair` = diag(B_x, B_y)ᵀ H diag(B_x, B_y), H the Hessian of a·L of [`LogJet::hess`].
#[derive(Debug, Clone, PartialEq)]
pub struct TangentLogJet {
    /// ∂L/∂x B_x (p × m).
    pub fx: Vec<f64>,
    /// ∂L/∂y B_y (p × m).
    pub fy: Vec<f64>,
    /// The Hessian of a·L in tangent coordinates (2m × 2m, x first).
    pub pair: Vec<f64>,
    /// Storage of the ambient jet that the default [`LogDerivatives::tangent_log_jet`]
    /// projects.
    pub ambient: LogJet,
}

impl TangentLogJet {
    /// Zeroed storage for N ⊂ R^p of dimension m.
    pub fn new(p: usize, m: usize) -> Self {
        TangentLogJet {
            fx: vec![0.0; p * m],
            fy: vec![0.0; p * m],
            pair: vec![0.0; 4 * m * m],
            ambient: LogJet::new(p),
        }
    }

    /// `fx`, `fy` and `pair` from the ambient jet in `self.ambient` and the bases.
    pub fn project(&mut self, bx: &[f64], by: &[f64]) {
        let p = self.ambient.jx.len().isqrt();
        let m = self.fx.len() / p.max(1);
        let jet = &self.ambient;
        for i in 0..p {
            for b in 0..m {
                let (mut fx, mut fy) = (0.0, 0.0);
                for e in 0..p {
                    fx += jet.jx[i * p + e] * bx[e * m + b];
                    fy += jet.jy[i * p + e] * by[e * m + b];
                }
                self.fx[i * m + b] = fx;
                self.fy[i * m + b] = fy;
            }
        }
        let q = 2 * p;
        let basis = |x: usize| if x == 0 { bx } else { by };
        for x in 0..2 {
            for y in 0..2 {
                let (bx, by) = (basis(x), basis(y));
                for a in 0..m {
                    for b in 0..m {
                        let mut v = 0.0;
                        for i in 0..p {
                            let row = &jet.hess[(x * p + i) * q + y * p..][..p];
                            let hb: f64 = (0..p).map(|e| row[e] * by[e * m + b]).sum();
                            v += bx[i * m + a] * hb;
                        }
                        self.pair[(x * m + a) * 2 * m + y * m + b] = v;
                    }
                }
            }
        }
    }
}

/// First and second derivatives of L(x, y) = log_x(y) ∈ R^p, in ambient form, along curves
/// x(t), y(t) on N with x'(0) = u ∈ T_xN, y'(0) = v ∈ T_yN and normal accelerations
/// x''(0) = Π_x(u, u), y''(0) = Π_y(v, v) (geodesics, or the projection retraction: every
/// second-order retraction): with both p × p matrices and the 2p × 2p matrix row-major,
///
/// * d/dt L(x(t), y) = `jx` u and d/dt L(x, y(t)) = `jy` v at t = 0;
/// * d²/dt² a·L(x(t), y(t)) = (u; v)ᵀ `hess` (u; v) at t = 0, `hess` symmetric.
///
/// Only the action on tangent vectors is specified (entries acting on normal directions are
/// whatever the closed form gives).
#[derive(Debug, Clone, PartialEq)]
pub struct LogJet {
    /// ∂L/∂x on T_xN (p × p).
    pub jx: Vec<f64>,
    /// ∂L/∂y on T_yN (p × p).
    pub jy: Vec<f64>,
    /// The Hessian of a·L on T_xN × T_yN (2p × 2p, x first).
    pub hess: Vec<f64>,
}

impl LogJet {
    /// Zeroed storage for N ⊂ R^p.
    pub fn new(p: usize) -> Self {
        LogJet {
            jx: vec![0.0; p * p],
            jy: vec![0.0; p * p],
            hess: vec![0.0; 4 * p * p],
        }
    }
}

/// A manifold with boundary ∂N (an open mesh, a mesh with holes).
///
/// The projection clamps points beyond ∂N onto it, so a grid node pushed outwards sticks there
/// and its gradient keeps an outward part that no move can reduce. The solver treats such nodes
/// as bound-constrained (projected Newton, Bertsekas 1982): when the descent direction −g of a
/// node on ∂N points outwards (⟨g, ν⟩ < 0) its move is restricted to ⟨ν, v⟩ = 0 and the outward
/// part of g, which a Lagrange multiplier balances, is left out of the step and of the reported
/// gradient norm.
pub trait Boundary: Send + Sync {
    /// If x lies on ∂N, write the outward unit conormal ν into `out` (length p; ν ∈ T_xN,
    /// normal to ∂N, pointing out of N) and return true; otherwise return false.
    fn boundary_conormal(&self, x: &[f64], out: &mut [f64]) -> bool;
}
