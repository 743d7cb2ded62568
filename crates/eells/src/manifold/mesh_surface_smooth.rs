//! A smooth surface through a triangle mesh's vertex tangent planes (the default surface
//! model of meshes; [`super::MeshSurface`] is the flat one).
//!
//! **The surface.** N is the zero set of the weighted mean of the vertex tangent planes,
//!
//!   f(x) = Σ_i φ(|x − p_i| / r_i) ⟨n_i, x − p_i⟩ / Σ_i φ(|x − p_i| / r_i),
//!
//! with p_i the vertices, n_i their angle-weighted normals, φ Wendland's compactly supported
//! C⁴ kernel and r_i = [`SUPPORT`] × the mean length of the edges at vertex i (so that a point
//! near the mesh sees 20–40 vertices); see the `field` submodule for the closed-form
//! derivatives. N is C⁴ everywhere (no edges, no kinks), passes within O(h²) of the vertices
//! and has the vertex normals as its normals there to O(h). Every quantity of the trait is
//! that of N itself, in closed form from ∇f, ∇²f and ∇³f, with n = ∇f / |∇f|, P = I − n nᵀ and
//! the shape operator W = P ∇²f P / |∇f| (for tangent u, v):
//!
//! * Π(u, v) = −⟨W u, v⟩ n (the normal acceleration of curves on f = 0);
//! * dP[u] = −(n (W u)ᵀ + (W u) nᵀ), which is Σ_a Π(u, b_a) b_aᵀ + b_a Π(u, b_a)ᵀ: the positions
//!   are the surface, so the relation of the module docs of [`super`] holds;
//! * d²P[u, v] = −(n_uv nᵀ + n n_uvᵀ + W u (W v)ᵀ + W v (W u)ᵀ), with
//!   n_uv = P ∇³f[u, v] / |∇f| − a_u W v − a_v W u − ⟨W u, W v⟩ n − ⟨W u, v⟩ c,
//!   a_u = ⟨n, ∇²f u⟩ / |∇f|, c = P ∇²f n / |∇f| (the second derivative of n along
//!   π(x + s u + t v), whose mixed acceleration is Π(u, v));
//! * π(z) by Newton's method on the Lagrange conditions z − x = μ ∇f(x), f(x) = 0, started at
//!   the closest point of the triangles (parry3d's bounding-volume hierarchy), and
//!   Dπ(z) = (I − t W)⁻¹ P by the implicit function theorem (`projection` submodule).
//!
//! **Distances** are chordal: d²(x, y) = |x − y|² and log_x(y) = P_x (y − x), which is exactly
//! −½ of the gradient of d²(·, y) restricted to N, so the data term's Newton model is its
//! exact derivative. For the nearby points of the data term (a fitted value near its marker)
//! the chordal distance equals the geodesic one to third order, d_geo = |x − y| (1 +
//! κ² |x − y|² / 24 + …) along a normal section of curvature κ; unlike a geodesic on N it
//! needs no shooting and has no cut locus. |log_x(y)| ≤ d(x, y) (equal to second order) and
//! exp∘log is the identity only to second order: the shared check suite states this contract
//! for chordal manifolds ([`crate::manifold::testing::Tolerances::chordal`]). The Hessian of
//! ½d²(·, y) along the projection retraction is I + ⟨Π(b_a, b_b), x − y⟩.
//!
//! **Boundaries** (open meshes, holes): the zero set runs on past the boundary edges until
//! the weight sum B = Σ φ vanishes. N is cut at the smooth level curve B = τ, τ half the
//! median of B at the vertices: B is about that median inside (r_i scales with the local
//! edge length, so B does not depend on the mesh's density) and about half of it at a
//! straight boundary edge, so the curve follows the boundary polygon, rounded over an edge
//! length, while seams (two boundaries that meet, B at full level) are bridged smoothly; a point whose closest point on f = 0 has B < τ is clamped
//! onto that curve (Newton on the Lagrange conditions with both constraints), and a point on
//! it reports the outward conormal −P ∇B / |P ∇B| ([`Boundary::boundary_conormal`]).

mod field;
mod projection;
#[cfg(test)]
mod tests;

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;

use super::{check_finite, Boundary, Manifold, Sphere, SNAP_TOLERANCE};
use crate::mesh::{distance, MeshError, TriangleMesh};
use field::PlaneField;
use projection::Projected;

/// Support radius of a vertex's kernel in units of the mean length of its edges. At 3 a point
/// of a regular triangulation is within the support of its nearest 20–40 vertices, and the
/// surface averages the tangent planes of about two rings; smaller supports give a surface
/// that follows each tangent plane closely and bends between them (curvature concentrated
/// halfway between vertices), larger ones smooth more and reach across thin parts.
pub const SUPPORT: f64 = 3.0;

/// Source of instance identities for the per-thread caches.
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// The geometry of N at a point on it (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Geometry {
    /// Unit normal ∇f / |∇f| and |∇f| (of A, see the `field` module).
    n: Vector3<f64>,
    g: f64,
    /// Tangent projector P and shape operator W = P ∇²A P / |∇A|.
    p: Matrix3<f64>,
    w: Matrix3<f64>,
    /// ∇²A / |∇A|.
    h: Matrix3<f64>,
    /// B and P ∇B at x (the boundary's level function).
    b: f64,
    pgrad_b: Vector3<f64>,
}

type Key = (u64, [u64; 3]);

thread_local! {
    static LAST_PROJECTION: std::cell::Cell<Option<(Key, Projected)>> =
        const { std::cell::Cell::new(None) };
    static LAST_GEOMETRY: std::cell::Cell<Option<(Key, Geometry)>> =
        const { std::cell::Cell::new(None) };
}

/// The smooth surface through a triangle mesh's vertex tangent planes, as an output manifold
/// (p = 3, n = 2); see the module docs.
pub struct SmoothMeshSurface {
    mesh: TriangleMesh,
    bvh: TriMesh,
    field: PlaneField,
    /// The boundary level τ of B, `None` on a closed mesh.
    tau: Option<f64>,
    /// Mean edge length h, bounding-box diagonal.
    mean_edge: f64,
    diagonal: f64,
    /// Projections whose Newton iteration missed its tolerance (kept, and counted).
    failures: AtomicUsize,
    id: u64,
}

impl std::fmt::Debug for SmoothMeshSurface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SmoothMeshSurface")
            .field("vertices", &self.mesh.vertices().len())
            .field("triangles", &self.mesh.triangles().len())
            .field("boundary_level", &self.tau)
            .finish()
    }
}

impl SmoothMeshSurface {
    /// Build the surface of a validated mesh: the support radii, the neighbour grid, the
    /// search tree for the starting points, and on an open mesh the boundary level τ.
    pub fn new(mesh: TriangleMesh) -> Result<Self, MeshError> {
        let bvh = super::mesh_surface::search_tree(&mesh)?;
        let nv = mesh.vertices().len();
        let (mut sum, mut count) = (vec![0.0; nv], vec![0usize; nv]);
        let mut edges: std::collections::HashMap<(u32, u32), usize> =
            std::collections::HashMap::new();
        let (mut total, mut all) = (0.0, 0usize);
        for tri in mesh.triangles() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let e = edges.entry((a.min(b), a.max(b))).or_insert(0);
                *e += 1;
                if *e == 1 {
                    let l = distance(mesh.vertices()[a as usize], mesh.vertices()[b as usize]);
                    for v in [a, b] {
                        sum[v as usize] += l;
                        count[v as usize] += 1;
                    }
                    total += l;
                    all += 1;
                }
            }
        }
        let radii: Vec<f64> = (0..nv)
            .map(|i| SUPPORT * sum[i] / count[i].max(1) as f64)
            .collect();
        let field = PlaneField::new(
            mesh.vertices().iter().map(|v| Vector3::from(*v)).collect(),
            mesh.vertex_normals()
                .iter()
                .map(|v| Vector3::from(*v))
                .collect(),
            &radii,
        );
        // half the median weight sum at the vertices: a straight boundary edge sees half the
        // vertices an interior point does, while a seam (two boundaries that meet) sees all
        let open = edges.values().any(|&n| n == 1);
        let tau = open.then(|| {
            let mut levels: Vec<f64> = (mesh.vertices().iter())
                .map(|p| field.jet(&Vector3::from(*p)).b)
                .collect();
            levels.sort_by(f64::total_cmp);
            0.5 * levels[levels.len() / 2]
        });
        let (lo, hi) = mesh.bounding_box();
        Ok(SmoothMeshSurface {
            diagonal: distance(hi, lo),
            mean_edge: total / all.max(1) as f64,
            mesh,
            bvh,
            field,
            tau,
            failures: AtomicUsize::new(0),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        })
    }

    /// The mesh the surface is built from.
    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }

    /// The bounding-box diagonal of the mesh (the unit of [`SNAP_TOLERANCE`]).
    pub fn diagonal(&self) -> f64 {
        self.diagonal
    }

    /// Mean edge length h of the mesh.
    pub fn mean_edge_length(&self) -> f64 {
        self.mean_edge
    }

    /// The weight level τ at which an open mesh's surface ends (`None` on a closed mesh).
    pub fn boundary_level(&self) -> Option<f64> {
        self.tau
    }

    /// How many projections so far ended without meeting Newton's tolerance (the last iterate
    /// is used); 0 on every mesh and grid measured (docs/mesh.md).
    pub fn projection_failures(&self) -> usize {
        self.failures.load(Ordering::Relaxed)
    }

    /// The closest point of N to `p`, and the unit normal of N there (oriented as the
    /// mesh's vertex normals). A non-finite `p` gives the projection of the first vertex.
    pub fn closest_point(&self, p: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let x = self.projected(&p).x;
        let g = self.geometry(x.as_slice());
        (x.into(), g.n.into())
    }

    /// π(z) with its multipliers, remembering the last answer per thread (the solver asks for
    /// the point and its Jacobian one after the other).
    fn projected(&self, z: &[f64]) -> Projected {
        let key = (self.id, [z[0].to_bits(), z[1].to_bits(), z[2].to_bits()]);
        if let Some((k, p)) = LAST_PROJECTION.with(std::cell::Cell::get) {
            if k == key {
                return p;
            }
        }
        let p = self.compute_projection(z);
        LAST_PROJECTION.with(|c| c.set(Some((key, p))));
        // the projection's last jet is the field's at π(z): the solver's next questions are
        // about that point
        let at = (self.id, [0, 1, 2].map(|k| p.x[k].to_bits()));
        LAST_GEOMETRY.with(|c| c.set(Some((at, Self::geometry_of(&p.jet)))));
        p
    }

    fn compute_projection(&self, z: &[f64]) -> Projected {
        let z = if z.iter().all(|c| c.is_finite()) {
            Vector3::new(z[0], z[1], z[2])
        } else {
            Vector3::from(self.mesh.vertices()[0])
        };
        let start = self
            .bvh
            .project_local_point(Vector::new(z[0], z[1], z[2]), false)
            .point;
        let x0 = Vector3::new(start.x, start.y, start.z);
        let (step, tol) = (self.mean_edge, 1e-13 * self.diagonal.max(z.norm()));
        let solve = |tau: Option<f64>| {
            let p = projection::newton(&self.field, &z, x0, tau, step, tol);
            if p.converged {
                return p;
            }
            let x1 = projection::descend(&self.field, &z, x0, tau, step, 60);
            projection::newton(&self.field, &z, x1, tau, step, tol)
        };
        let mut p = solve(None);
        if let Some(tau) = self.tau {
            // beyond the boundary curve: clamp, starting again from the mesh (A vanishes
            // wherever B does, so an unclamped iterate may have run off into B = 0)
            if p.jet.b < tau || !p.converged {
                p = solve(Some(tau));
            }
        }
        if !p.converged {
            self.failures.fetch_add(1, Ordering::Relaxed);
            // an iterate that left the surface's neighbourhood: keep the closest mesh point
            if !(p.x.iter().all(|c| c.is_finite())
                && p.jet.b > 0.0
                && (p.x - x0).norm() < 10.0 * step)
            {
                p.x = x0;
                p.jet = self.field.jet(&x0);
            }
        }
        p
    }

    /// The geometry at x on N (cached per thread: the solver asks for the basis, Π, dP and
    /// d²P at the same node one after the other).
    fn geometry(&self, x: &[f64]) -> Geometry {
        let key = (self.id, [x[0].to_bits(), x[1].to_bits(), x[2].to_bits()]);
        if let Some((k, g)) = LAST_GEOMETRY.with(std::cell::Cell::get) {
            if k == key {
                return g;
            }
        }
        let geo = Self::geometry_of(&self.field.jet(&Vector3::new(x[0], x[1], x[2])));
        LAST_GEOMETRY.with(|c| c.set(Some((key, geo))));
        geo
    }

    /// The geometry of N at a point of it, from the field's jet there.
    fn geometry_of(j: &field::FieldJet) -> Geometry {
        let g = j.grad_a.norm().max(1e-300);
        let n = j.grad_a / g;
        let p = Matrix3::identity() - n * n.transpose();
        let h = j.hess_a / g;
        Geometry {
            n,
            g,
            p,
            w: p * h * p,
            h,
            b: j.b,
            pgrad_b: p * j.grad_b,
        }
    }

    /// n_uv of the module docs for tangent u, v (already projected).
    fn normal_second_derivative(
        &self,
        x: &[f64],
        geo: &Geometry,
        u: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> Vector3<f64> {
        let xv = Vector3::new(x[0], x[1], x[2]);
        let t = self.field.third_a(&xv, u, v) / geo.g;
        let (wu, wv) = (geo.w * u, geo.w * v);
        let hn = geo.h * geo.n;
        let (au, av) = (hn.dot(u), hn.dot(v));
        let c = geo.p * hn;
        geo.p * t - wv * au - wu * av - geo.n * wu.dot(&wv) - c * wu.dot(v)
    }
}

/// The first three entries of an ambient vector.
fn vector(u: &[f64]) -> Vector3<f64> {
    Vector3::new(u[0], u[1], u[2])
}

/// Write a 3 × 3 matrix row-major.
fn write(m: &Matrix3<f64>, out: &mut [f64]) {
    for r in 0..3 {
        for c in 0..3 {
            out[r * 3 + c] = m[(r, c)];
        }
    }
}

impl Boundary for SmoothMeshSurface {
    fn boundary_conormal(&self, x: &[f64], out: &mut [f64]) -> bool {
        let Some(tau) = self.tau else { return false };
        let g = self.geometry(x);
        // points clamped onto the curve meet B = τ to Newton's tolerance (≈ 1e-15 relative)
        let len = g.pgrad_b.norm();
        if (g.b - tau).abs() > 1e-9 * tau || len < 1e-300 {
            return false;
        }
        out.copy_from_slice((-g.pgrad_b / len).as_slice());
        true
    }
}

impl Manifold for SmoothMeshSurface {
    fn ambient_dim(&self) -> usize {
        3
    }
    fn dim(&self) -> usize {
        2
    }
    fn natural_dim(&self) -> usize {
        3
    }
    fn name(&self) -> String {
        format!(
            "smooth surface of a triangle mesh ({} vertices, {} triangles)",
            self.mesh.vertices().len(),
            self.mesh.triangles().len()
        )
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(self.projected(x).x.as_slice());
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        Sphere::new(2).tangent_basis(self.geometry(x).n.as_slice(), basis);
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        let g = self.geometry(x);
        v.copy_from_slice((g.p * (vector(y) - vector(x))).as_slice());
    }
    fn dist2(&self, x: &[f64], y: &[f64]) -> f64 {
        (vector(y) - vector(x)).norm_squared()
    }
    /// A value on the smooth surface or on the mesh's triangles (a vertex, a point of a
    /// face: the surface does not pass through them, decision 0029), each within
    /// [`SNAP_TOLERANCE`] × the bounding-box diagonal, is accepted and projected onto the
    /// smooth surface.
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        check_finite(natural)?;
        let x = self.projected(natural).x;
        let d = (x - vector(natural)).norm();
        let allowed = SNAP_TOLERANCE * self.diagonal;
        if d > allowed {
            let q = Vector::new(natural[0], natural[1], natural[2]);
            let on_mesh = self.bvh.project_local_point(q, false).point;
            let dm = (Vector3::new(on_mesh.x, on_mesh.y, on_mesh.z) - vector(natural)).norm();
            if dm > allowed {
                return Err(format!(
                    "is not on the mesh surface (distance {:e} from its closest point, allowed \
                     {allowed:e} = {SNAP_TOLERANCE} × the bounding-box diagonal)",
                    d.min(dm)
                ));
            }
        }
        out.copy_from_slice(x.as_slice());
        Ok(())
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let g = self.geometry(x);
        let c = -(g.w * vector(u)).dot(&(g.p * vector(v)));
        out.copy_from_slice((g.n * c).as_slice());
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let g = self.geometry(x);
        let wu = g.w * vector(u);
        write(&-(g.n * wu.transpose() + wu * g.n.transpose()), out);
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let g = self.geometry(x);
        let (u, v) = (g.p * vector(u), g.p * vector(v));
        let nuv = self.normal_second_derivative(x, &g, &u, &v);
        let (wu, wv) = (g.w * u, g.w * v);
        let m = nuv * g.n.transpose()
            + g.n * nuv.transpose()
            + wu * wv.transpose()
            + wv * wu.transpose();
        write(&-m, out);
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        let p = self.projected(z);
        // on N itself (a boundary point included): the tangent projector
        if (p.x - vector(z)).norm() <= 1e-12 * self.diagonal {
            write(&self.geometry(p.x.as_slice()).p, out);
        } else {
            projection::jacobian(&p, out);
        }
    }
    fn half_dist2_hessian(&self, x: &[f64], y: &[f64], basis: &[f64], out: &mut [f64]) {
        // d²/dt² ½|γ(t) − y|² = |γ'|² + ⟨γ'', x − y⟩ with γ'' = Π(v, v) = −⟨W v, v⟩ n
        let g = self.geometry(x);
        let off = g.n.dot(&(vector(x) - vector(y)));
        let col = |a: usize| Vector3::new(basis[a], basis[2 + a], basis[4 + a]);
        for a in 0..2 {
            for b in 0..2 {
                let eye = f64::from(u8::from(a == b));
                out[a * 2 + b] = eye - (g.w * col(a)).dot(&col(b)) * off;
            }
        }
    }
    fn boundary(&self) -> Option<&dyn Boundary> {
        self.tau.is_some().then_some(self as &dyn Boundary)
    }
}
