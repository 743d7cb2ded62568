//! A surface given by a triangle mesh, N = ∪ triangles ⊂ R³ (Sec. 4.3 of the paper).
//!
//! **Two geometries, on purpose.** The *points* of N are the points of the piecewise-flat
//! triangles: [`Manifold::project`] is the exact closest point on the triangles (through a
//! bounding-volume hierarchy, parry3d), where the paper takes the nearest vertex. The
//! *tangent planes* are smoothed: T_xN is the orthogonal complement of the interpolated normal
//!
//!   N(x) = (Σ_i λ_i n_i) / |Σ_i λ_i n_i|,
//!
//! with λ the barycentric coordinates of x in its triangle and n_i the angle-weighted vertex
//! normals ([`TriangleMesh::vertex_normals`]). The face planes would make the tangent field —
//! and with it the Eells energy S = Σ |P(x_k) ∂²Ψ|² of eq. (1), which projects second
//! derivatives onto T_xN — jump at every edge, so that a spline would feel the triangulation;
//! N(x) is continuous across edges and vertices, and on a mesh inscribed in a smooth surface
//! it approximates that surface's normal to O(h). The closest point itself stays exact: a
//! projection along the smoothed normals would not be a nearest point and has no unique answer
//! far from the surface.
//!
//! **Distances** are polyhedral geodesic distances, see [`geodesic`]: straight lines in the
//! unfolding of the triangles a shortest path crosses, found by shooting from x (exact, to
//! round-off, whenever the shortest path crosses no vertex — always inside one triangle or two
//! adjacent ones), with the paper's Dijkstra path refined by a discrete harmonic map from
//! [0, 1] as the initial guess and the fallback. [`Manifold::exp`] walks the straightest
//! geodesic (unfolding across each edge, Polthier & Schmies 1998) and stops at a boundary.
//!
//! **Tangent vectors vs. face directions.** A geodesic leaves x along a direction w in the face
//! plane, a tangent vector lives in T_xN. They are identified by the orthogonal projection
//! P w onto T_xN and its inverse, the oblique projection v ↦ v − (⟨v, f⟩ / ⟨n, f⟩) n along N
//! (f the face normal; both planes make the angle θ = ∠(n, f) = O(h)). So log_x(y) = d · P ŵ /
//! |P ŵ| has length d exactly, exp undoes it exactly, and the gradient ∇_x d² = −2 d ŵ (in the
//! face plane) and −2 log_x(y) agree on T_xN up to the factor 1/cos θ = 1 + O(h²).
//!
//! **Curvature terms.** The trait's finite-difference defaults would differentiate the exact
//! projection, which is affine inside a face (zero curvature) and kinks at edges (spikes of
//! size dihedral angle / ε): useless. Instead every curvature term is the one of the smoothed
//! surface that the normal field N describes, computed exactly from N = m / |m|, m = Σ λ_i n_i
//! (affine on a face): with a = M u = Σ ⟨∇λ_i, u⟩ n_i (the derivative of m along π(x + t u)),
//! N_u = P a / |m|;
//! * Π(u, v) = −½ (⟨N_u, v⟩ + ⟨N_v, u⟩) N, the symmetrised shape operator (the solver's
//!   retraction term). Measured on the bunny (50 × 50 grid, 5 markers 4 cm apart, the
//!   `mesh_surface` bench's problem): 11 Newton iterations, against 19 with Π = 0 (the
//!   literal second-order term of the face-affine retraction);
//! * dP[u] = −(N_u Nᵀ + N N_uᵀ), the exact derivative of P(π(x + t u)), and d²P[u, v] its
//!   exact second derivative (module docs of [`super`] for the definitions). dP is **not**
//!   Σ Π(u, b) bᵀ + b Π(u, b)ᵀ here: that relation holds when P is the tangent projector of
//!   the positions, and here the positions are the faces'; the two differ by the
//!   antisymmetric part of the shape operator, O(h).
//!
//! All are smooth inside faces and kink at edges (the normal field is continuous, its
//! derivative is not), which the solver's line search and Gauss–Newton fallback absorb. The
//! Hessian of ½d² keeps the identity default: in the unfolding d² = |U(y) − x|², whose Hessian
//! along straight lines is exactly the identity. The one inconsistency left is first order:
//! the solver moves a node along B δ, the projection moves it along the face, P_f B δ, which
//! differs by O(θ) = O(h) in the normal direction (the price of smooth tangent planes on
//! flat faces); it shows as more damped steps on problems that cover strongly curved parts.
//!
//! **Boundaries** (holes, open meshes): the closest point of a point beyond a boundary edge is
//! on that edge, the tangent plane there is still the interpolated one (the boundary vertices'
//! normals average only the triangles present), geodesics that would leave the surface stop at
//! the boundary (exp), and shortest paths around a hole, which bend at boundary vertices, come
//! from the refined Dijkstra path. A node that the projection has clamped onto a boundary edge
//! or vertex reports its outward conormal ([`Boundary::boundary_conormal`]), and the solver
//! keeps it from being pushed outwards again (projected Newton; see the trait method).

mod geodesic;

use nalgebra::Vector3;
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use super::{check_finite, Boundary, Manifold, Sphere};
use crate::mesh::{distance, unit_or_zero, MeshError, TriangleMesh};

/// Remove the component along the unit vector n.
fn reject(v: Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    v - n * v.dot(n)
}

/// The first three entries of an ambient vector.
fn vector(u: &[f64]) -> Vector3<f64> {
    Vector3::new(u[0], u[1], u[2])
}

/// How far (relative to the bounding-box diagonal) a user value may lie from the surface in
/// [`Manifold::from_natural`]; accepted values are snapped to their closest point.
pub const SNAP_TOLERANCE: f64 = 1e-4;

/// A point of a mesh surface: where it is, in which triangle, and the interpolated normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Position in R³ (on the triangle).
    pub position: [f64; 3],
    /// Index of the triangle it lies on.
    pub triangle: u32,
    /// Barycentric coordinates in that triangle (non-negative, summing to 1), in the order of
    /// its corners in [`TriangleMesh::triangles`].
    pub barycentric: [f64; 3],
    /// Unit normal there, interpolated from the vertex normals (the smoothed normal of the
    /// module docs, not the face normal).
    pub normal: [f64; 3],
}

/// The triangle-mesh surface as an output manifold (p = 3, n = 2); see the module docs.
pub struct MeshSurface {
    mesh: TriangleMesh,
    bvh: TriMesh,
    face_normals: Vec<Vector3<f64>>,
    /// Barycentric gradients ∇λ_i of each triangle (vectors in its plane).
    gradients: Vec<[Vector3<f64>; 3]>,
    /// Triangle across the edge opposite corner i (corners i+1, i+2), or `NONE`.
    neighbors: Vec<[u32; 3]>,
    /// Vertex adjacency (compressed rows) for the Dijkstra search.
    adjacency_start: Vec<u32>,
    adjacency: Vec<u32>,
    /// Outward unit conormal of every boundary vertex (the normalised sum over its boundary
    /// edges of their faces' in-plane outward normals), `None` for interior vertices.
    vertex_conormals: Vec<Option<Vector3<f64>>>,
    /// Mean edge length, the mesh's resolution h.
    mean_edge: f64,
    /// Bounding-box diagonal, the mesh's size.
    diagonal: f64,
    /// Unique per instance (a key of the closest-point cache).
    id: u64,
}

pub(crate) const NONE: u32 = u32::MAX;

/// Barycentric coordinate below which a point counts as on the opposite edge (and above
/// 1 − ON_EDGE as on the vertex) for [`Boundary::boundary_conormal`]: points clamped onto a
/// boundary edge by the projection have exactly 0 or round-off.
const ON_EDGE: f64 = 1e-9;

/// Source of [`MeshSurface`] identities for the per-thread cache of [`MeshSurface::locate`].
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

type CacheKey = (u64, [u64; 3]);

thread_local! {
    static LAST: std::cell::Cell<Option<(CacheKey, SurfacePoint)>> =
        const { std::cell::Cell::new(None) };
}

impl std::fmt::Debug for MeshSurface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshSurface")
            .field("vertices", &self.mesh.vertices().len())
            .field("triangles", &self.mesh.triangles().len())
            .field("mean_edge", &self.mean_edge)
            .finish()
    }
}

/// parry3d's bounding-volume hierarchy over the triangles of `mesh`, for closest points on
/// them (both surface models start their projections from it).
pub(super) fn search_tree(mesh: &TriangleMesh) -> Result<TriMesh, MeshError> {
    let verts: Vec<Vector> = mesh
        .vertices()
        .iter()
        .map(|v| Vector::new(v[0], v[1], v[2]))
        .collect();
    TriMesh::with_flags(verts, mesh.triangles().to_vec(), TriMeshFlags::empty())
        .map_err(|e| MeshError::Empty(format!("cannot build the search tree: {e}")))
}

impl MeshSurface {
    /// Build the search structures (BVH, adjacency) of a validated mesh.
    pub fn new(mesh: TriangleMesh) -> Result<Self, MeshError> {
        let bvh = search_tree(&mesh)?;
        let nt = mesh.triangles().len();
        let mut face_normals = Vec::with_capacity(nt);
        let mut gradients = Vec::with_capacity(nt);
        for t in 0..nt {
            let [a, b, c] = mesh.corners(t).map(Vector3::from);
            let n = (b - a).cross(&(c - a));
            let nn = n.dot(&n);
            face_normals.push(unit_or_zero(n));
            // ∇λ_i = N × e_i / |N|², e_i the edge opposite corner i, counter-clockwise
            gradients.push([c - b, a - c, b - a].map(|e| n.cross(&e) * (1.0 / nn)));
        }
        // neighbours across edges
        let mut by_edge: std::collections::HashMap<(u32, u32), (u32, u8)> =
            std::collections::HashMap::with_capacity(nt * 3 / 2);
        let mut neighbors = vec![[NONE; 3]; nt];
        for (t, tri) in mesh.triangles().iter().enumerate() {
            for i in 0..3 {
                let (a, b) = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
                let key = (a.min(b), a.max(b));
                if let Some((s, j)) = by_edge.remove(&key) {
                    neighbors[t][i] = s;
                    neighbors[s as usize][j as usize] = t as u32;
                } else {
                    by_edge.insert(key, (t as u32, i as u8));
                }
            }
        }
        // boundary edges: the outward conormal in the face plane is −∇λ_i / |∇λ_i| (∇λ_i points
        // from the edge opposite corner i towards that corner)
        let mut sums = vec![Vector3::zeros(); mesh.vertices().len()];
        let mut on_boundary = vec![false; mesh.vertices().len()];
        for (t, tri) in mesh.triangles().iter().enumerate() {
            for i in 0..3 {
                if neighbors[t][i] == NONE {
                    let c = -unit_or_zero(gradients[t][i]);
                    for v in [tri[(i + 1) % 3], tri[(i + 2) % 3]] {
                        sums[v as usize] += c;
                        on_boundary[v as usize] = true;
                    }
                }
            }
        }
        let vertex_conormals = sums
            .iter()
            .zip(&on_boundary)
            .map(|(s, &b)| (b && s.norm() > 1e-12).then(|| unit_or_zero(*s)))
            .collect();
        // vertex adjacency and the mean edge length
        let nv = mesh.vertices().len();
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); nv];
        let mut total = 0.0;
        let mut count = 0usize;
        for tri in mesh.triangles() {
            for i in 0..3 {
                let (a, b) = (tri[i], tri[(i + 1) % 3]);
                if !lists[a as usize].contains(&b) {
                    lists[a as usize].push(b);
                    lists[b as usize].push(a);
                    total += distance(mesh.vertices()[a as usize], mesh.vertices()[b as usize]);
                    count += 1;
                }
            }
        }
        let mut adjacency_start = Vec::with_capacity(nv + 1);
        let mut adjacency = Vec::with_capacity(2 * count);
        for l in &lists {
            adjacency_start.push(adjacency.len() as u32);
            adjacency.extend_from_slice(l);
        }
        adjacency_start.push(adjacency.len() as u32);
        let (lo, hi) = mesh.bounding_box();
        let diagonal = distance(hi, lo);
        Ok(MeshSurface {
            mesh,
            bvh,
            face_normals,
            gradients,
            neighbors,
            adjacency_start,
            adjacency,
            vertex_conormals,
            mean_edge: total / count.max(1) as f64,
            diagonal,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        })
    }

    /// The mesh.
    pub fn mesh(&self) -> &TriangleMesh {
        &self.mesh
    }

    /// The bounding-box diagonal, the mesh's size (the unit of [`SNAP_TOLERANCE`]).
    pub fn diagonal(&self) -> f64 {
        self.diagonal
    }

    /// Mean edge length (the resolution h of the mesh).
    pub fn mean_edge_length(&self) -> f64 {
        self.mean_edge
    }

    /// The exact closest point of the triangles to `p`, with its triangle, barycentric
    /// coordinates and interpolated normal. Ties (equidistant triangles) go to the one the
    /// search meets first, deterministically. A non-finite `p` gives the first corner of
    /// triangle 0.
    pub fn closest_point(&self, p: [f64; 3]) -> SurfacePoint {
        if !p.iter().all(|c| c.is_finite()) {
            return self.surface_point(0, [1.0, 0.0, 0.0]);
        }
        let (proj, (tri, loc)) = self
            .bvh
            .project_local_point_and_get_location(Vector::new(p[0], p[1], p[2]), false);
        let bary = loc.barycentric_coordinates().unwrap_or([1.0, 0.0, 0.0]);
        let mut sp = self.surface_point(tri, bary);
        sp.position = [proj.point.x, proj.point.y, proj.point.z];
        sp
    }

    /// The point of triangle `t` with barycentric coordinates `bary`.
    fn surface_point(&self, t: u32, bary: [f64; 3]) -> SurfacePoint {
        let c = self.mesh.corners(t as usize);
        let position = [0, 1, 2].map(|k| bary[0] * c[0][k] + bary[1] * c[1][k] + bary[2] * c[2][k]);
        SurfacePoint {
            position,
            triangle: t,
            barycentric: bary,
            normal: self.interpolated_normal(t, bary).0.into(),
        }
    }

    /// N = m / |m| with m = Σ λ_i n_i, and |m|. Falls back to the face normal where m
    /// (almost) cancels, which validation cannot exclude on a folded mesh.
    fn interpolated_normal(&self, t: u32, bary: [f64; 3]) -> (Vector3<f64>, f64) {
        let tri = self.mesh.triangles()[t as usize];
        let n = self.mesh.vertex_normals();
        let mut m = Vector3::zeros();
        for i in 0..3 {
            m += Vector3::from(n[tri[i] as usize]) * bary[i];
        }
        let r = m.norm();
        if r > 1e-6 {
            (m * (1.0 / r), r)
        } else {
            (self.face_normals[t as usize], 0.0)
        }
    }

    /// The smoothed normal N at s, r = |m| (0 where the fallback face normal is used), and
    /// M u = Σ ⟨∇λ_i, u⟩ n_i, the derivative of m = Σ λ_i n_i along π(x + t u).
    fn normal_and_derivative(
        &self,
        s: &SurfacePoint,
        u: &[f64],
    ) -> (Vector3<f64>, f64, Vector3<f64>) {
        let (n, r) = self.interpolated_normal(s.triangle, s.barycentric);
        let tri = self.mesh.triangles()[s.triangle as usize];
        let g = &self.gradients[s.triangle as usize];
        let vn = self.mesh.vertex_normals();
        let u3 = vector(u);
        let mut mu = Vector3::zeros();
        for i in 0..3 {
            mu += Vector3::from(vn[tri[i] as usize]) * g[i].dot(&u3);
        }
        (n, r, mu)
    }

    /// Polyhedral geodesic distance between the closest points of `a` and `b` (see the module
    /// docs and the `geodesic` submodule).
    pub fn geodesic_distance(&self, a: [f64; 3], b: [f64; 3]) -> f64 {
        let sa = self.closest_point(a);
        let sb = self.closest_point(b);
        self.geodesic(&sa, &sb).direction.norm()
    }

    /// [`MeshSurface::closest_point`] of a slice, remembering the last answer per thread: the
    /// solver asks for the basis, Π, dP and d²P at the same node one after the other.
    fn locate(&self, x: &[f64]) -> SurfacePoint {
        let key = (self.id, [x[0].to_bits(), x[1].to_bits(), x[2].to_bits()]);
        LAST.with(|last| {
            if let Some((k, sp)) = last.get() {
                if k == key {
                    return sp;
                }
            }
            let sp = self.closest_point([x[0], x[1], x[2]]);
            last.set(Some((key, sp)));
            sp
        })
    }
}

impl Boundary for MeshSurface {
    fn boundary_conormal(&self, x: &[f64], out: &mut [f64]) -> bool {
        // On a boundary vertex: its conormal; on a boundary edge (barycentric coordinate of
        // the opposite corner 0, up to ON_EDGE): the face's outward in-plane normal. Either
        // is then made tangent to the smoothed plane T_xN.
        let s = self.locate(x);
        let t = s.triangle as usize;
        let tri = self.mesh.triangles()[t];
        let at_vertex = (0..3).find(|&k| s.barycentric[k] >= 1.0 - ON_EDGE);
        let nu = match at_vertex {
            Some(k) => self.vertex_conormals[tri[k] as usize],
            None => (0..3)
                .find(|&i| s.barycentric[i] <= ON_EDGE && self.neighbors[t][i] == NONE)
                .map(|i| -unit_or_zero(self.gradients[t][i])),
        };
        let Some(nu) = nu else { return false };
        let tangent = reject(nu, &Vector3::from(s.normal));
        if tangent.norm() < 1e-6 {
            return false;
        }
        out.copy_from_slice(unit_or_zero(tangent).as_slice());
        true
    }
}

impl Manifold for MeshSurface {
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
            "triangle mesh ({} vertices, {} triangles)",
            self.mesh.vertices().len(),
            self.mesh.triangles().len()
        )
    }
    fn project(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.locate(x).position);
    }
    fn tangent_basis(&self, x: &[f64], basis: &mut [f64]) {
        Sphere::new(2).tangent_basis(&self.locate(x).normal, basis);
    }
    fn log(&self, x: &[f64], y: &[f64], v: &mut [f64]) {
        let sx = self.locate(x);
        let sy = self.locate(y);
        let w = self.geodesic(&sx, &sy).direction;
        v.copy_from_slice(self.face_to_tangent(&sx, w).as_slice());
    }
    fn exp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let sx = self.locate(x);
        let w = self.tangent_to_face(&sx, vector(v));
        out.copy_from_slice(&self.walk(&sx, w).end.position);
    }
    fn from_natural(&self, natural: &[f64], out: &mut [f64]) -> Result<(), String> {
        check_finite(natural)?;
        let s = self.locate(natural);
        let d = distance([natural[0], natural[1], natural[2]], s.position);
        let allowed = SNAP_TOLERANCE * self.diagonal;
        if d > allowed {
            return Err(format!(
                "is not on the mesh surface (distance {d:e} from its closest point, allowed \
                 {allowed:e} = {SNAP_TOLERANCE} × the bounding-box diagonal)"
            ));
        }
        out.copy_from_slice(&s.position);
        Ok(())
    }
    fn to_natural(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(x);
    }
    fn second_fundamental_form(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        // Π of the smoothed surface: −½(⟨N_u, v⟩ + ⟨N_v, u⟩) N, the symmetrised shape
        // operator of the normal field (module docs)
        out.iter_mut().for_each(|o| *o = 0.0);
        let s = self.locate(x);
        let (n, r, a) = self.normal_and_derivative(&s, u);
        let (_, _, b) = self.normal_and_derivative(&s, v);
        if r > 0.0 {
            let c = -0.5 * (reject(a, &n).dot(&vector(v)) + reject(b, &n).dot(&vector(u))) / r;
            out[..3].copy_from_slice((n * c).as_slice());
        }
    }
    fn projector_derivative(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        // P = I − N Nᵀ: dP[u] = −(N_u Nᵀ + N N_uᵀ), N_u = P M u / |m| (module docs)
        let s = self.locate(x);
        let (n, r, mu) = self.normal_and_derivative(&s, u);
        let nu = if r > 0.0 {
            reject(mu, &n) * (1.0 / r)
        } else {
            Vector3::zeros()
        };
        for i in 0..3 {
            for j in 0..3 {
                out[i * 3 + j] = -(nu[i] * n[j] + n[i] * nu[j]);
            }
        }
    }
    fn projector_second_derivative(&self, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        // m is affine on a face, so with a = M u, b = M v, r = |m|:
        // N_u = P a / r, N_uv = −((N·b) P a + (N·a) P b + (P a · b) N) / r², and
        // d²P[u, v] = −(N_uv Nᵀ + N_u N_vᵀ + N_v N_uᵀ + N N_uvᵀ)
        let s = self.locate(x);
        let (n, r, a) = self.normal_and_derivative(&s, u);
        let (_, _, b) = self.normal_and_derivative(&s, v);
        out.iter_mut().for_each(|o| *o = 0.0);
        if r == 0.0 {
            return;
        }
        let (pa, pb) = (reject(a, &n), reject(b, &n));
        let (nu, nv) = (pa * (1.0 / r), pb * (1.0 / r));
        let (na, nb, ab) = (n.dot(&a), n.dot(&b), pa.dot(&b));
        let nuv = -(pa * nb + pb * na + n * ab) / (r * r);
        for i in 0..3 {
            for j in 0..3 {
                out[i * 3 + j] = -(nuv[i] * n[j] + nu[i] * nv[j] + nv[i] * nu[j] + n[i] * nuv[j]);
            }
        }
    }
    fn boundary(&self) -> Option<&dyn Boundary> {
        // counted by the validation on the same (kept) triangles as `neighbors`
        (self.mesh.cleanup().boundary_edges > 0).then_some(self as &dyn Boundary)
    }
    fn project_jacobian(&self, z: &[f64], out: &mut [f64]) {
        // Inside a face's normal prism π is the orthogonal projection onto the face plane;
        // in an edge's wedge it projects onto the edge line; in a vertex's cone it is constant.
        let s = self.locate(z);
        let tri = self.mesh.triangles()[s.triangle as usize];
        let on_surface = distance([z[0], z[1], z[2]], s.position) <= 1e-12 * self.diagonal;
        let zeros: Vec<usize> = (0..3).filter(|&i| s.barycentric[i] == 0.0).collect();
        out.iter_mut().for_each(|o| *o = 0.0);
        // on the surface itself (an edge or vertex included): the face's projector
        match if on_surface { 0 } else { zeros.len() } {
            0 => {
                let f = self.face_normals[s.triangle as usize];
                for i in 0..3 {
                    for j in 0..3 {
                        out[i * 3 + j] = if i == j { 1.0 } else { 0.0 } - f[i] * f[j];
                    }
                }
            }
            1 => {
                let i = zeros[0];
                let v = self.mesh.vertices();
                let k = unit_or_zero(
                    Vector3::from(v[tri[(i + 2) % 3] as usize])
                        - Vector3::from(v[tri[(i + 1) % 3] as usize]),
                );
                for a in 0..3 {
                    for b in 0..3 {
                        out[a * 3 + b] = k[a] * k[b];
                    }
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifold::testing::{check_pairs_with, check_points_with, Rng, Tolerances};

    fn longest_edge(mesh: &TriangleMesh) -> f64 {
        (0..mesh.triangles().len())
            .flat_map(|t| {
                let c = mesh.corners(t);
                [
                    distance(c[1], c[0]),
                    distance(c[2], c[1]),
                    distance(c[0], c[2]),
                ]
            })
            .fold(0.0, f64::max)
    }

    /// Largest |2π − Σ corner angles| over the vertices (the mesh's concentrated curvature).
    fn max_angle_deficit(mesh: &TriangleMesh) -> f64 {
        let mut sum = vec![0.0; mesh.vertices().len()];
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let c = mesh.corners(t).map(Vector3::from);
            for i in 0..3 {
                let (e1, e2) = (c[(i + 1) % 3] - c[i], c[(i + 2) % 3] - c[i]);
                sum[tri[i] as usize] += e1.cross(&e2).norm().atan2(e1.dot(&e2));
            }
        }
        sum.iter()
            .map(|s| (2.0 * std::f64::consts::PI - s).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn fine_icosphere_passes_the_shared_suite() {
        let m = MeshSurface::new(TriangleMesh::icosphere(4)).unwrap();
        let h_max = longest_edge(m.mesh());
        let tol = Tolerances {
            // face plane vs smoothed tangent plane: angle θ ≤ angular circumradius < h_max
            tangent: Some(h_max),
            tangents_from_positions: false,
            // the shortest path back may pass a vertex on the other side: its direction differs
            // by less than the vertex's angle deficit δ
            log_of_exp: 2.0 * max_angle_deficit(m.mesh()),
            // exact polyhedral geodesics: symmetric and exp∘log = id to round-off (strict)
            geodesic: 1e-10,
            triangle_inequality: 1e-12,
            // −2 log = −2d P ŵ/|P ŵ| vs the true −2d ŵ: relative 1/cos θ − 1 ≤ θ²/2, θ ≤ h
            gradient: h_max * h_max,
            // d² is exactly quadratic along straight lines of one unfolding (Hessian = I, the
            // default), but has kinks where two geodesics pass a vertex on either side; a
            // second difference (step 2e-3) straddling one is off by up to d·δ/2e-3. Measured
            // worst on these pairs: 1.3e-2.
            hessian: 0.05,
            // dP is the exact derivative of P(π(x + tu)) (strict)
            projector: 1e-7,
            chordal: false,
            second_differences: crate::manifold::testing::FD2,
        };
        let on_mesh = |r: &mut Rng| {
            let u = r.unit_vector(3);
            m.closest_point([u[0], u[1], u[2]]).position.to_vec()
        };
        check_points_with(&m, &on_mesh, 30, &tol);
        // Pairs at distance up to 3 h_max, the data term's regime (a fitted point near its
        // marker). Farther apart, d² has kinks wherever two geodesics pass a vertex on either
        // side (the shadow of its angle deficit), which second differences cannot straddle;
        // long pairs are checked for their values in tests/mesh.rs.
        check_pairs_with(
            &m,
            &|r: &mut Rng| {
                let x = on_mesh(r);
                let t = r.range(0.0, 3.0 * h_max);
                let u = r.unit_vector(3);
                let y = m.closest_point([0, 1, 2].map(|i| x[i] + t * u[i])).position;
                (x, y.to_vec())
            },
            30,
            &tol,
        );
    }
}

#[cfg(test)]
mod spot_tests {
    use super::*;
    use crate::manifold::testing::Rng;

    #[test]
    fn shot_geodesics_agree_with_the_refined_dijkstra_path_on_spot() {
        // Two independent constructions of the distance on a real mesh (Spot, 5856 triangles,
        // saddles included): the unfolded straight line (shooting) and the paper's Dijkstra path
        // relaxed as a discrete harmonic map at h/2 spacing, measured on the surface. The
        // relaxed path is longer where it is not yet straight; 1 % separates agreement from a
        // path that went another way.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/spot.obj");
        let m = MeshSurface::new(TriangleMesh::read(std::path::Path::new(path)).unwrap()).unwrap();
        let (lo, hi) = m.mesh().bounding_box();
        let mut rng = Rng::new(3);
        let h = m.mean_edge_length();
        let mut exact = [0usize; 2];
        let mut worst = 0.0f64;
        let cases = 40;
        for case in 0..2 * cases {
            let a = m.closest_point([0, 1, 2].map(|k| rng.range(lo[k], hi[k])));
            // first long pairs (random), then short ones (1–3 h, the data term's regime)
            let short = case >= cases;
            let b = if short {
                let u = rng.unit_vector(3);
                let t = rng.range(h, 3.0 * h);
                m.closest_point([0, 1, 2].map(|k| a.position[k] + t * u[k]))
            } else {
                m.closest_point([0, 1, 2].map(|k| rng.range(lo[k], hi[k])))
            };
            let g = m.geodesic(&a, &b);
            let d = g.direction.norm();
            let fine = m.surface_length(&m.harmonic_path(&a, &b, true).unwrap());
            if g.exact {
                exact[short as usize] += 1;
                worst = worst.max((d - fine).abs() / d.max(1e-300));
            } else {
                assert!(
                    (d - fine).abs() < 1e-12 * d,
                    "the fallback is the refined path: {d} vs {fine}, reversed {}",
                    m.surface_length(&m.harmonic_path(&b, &a, true).unwrap())
                );
            }
            // a shortest path is never longer than a path on the surface (up to the chords of
            // segments that skip a triangle)
            assert!(d <= fine * (1.0 + 3e-3), "shot {d} vs path {fine}");
        }
        eprintln!(
            "spot: exact shots {}/{cases} long, {}/{cases} short; worst |shot − path|/d {worst:.2e}",
            exact[0], exact[1]
        );
        assert!(worst < 1e-2, "{worst}");
        // long shortest paths on a real mesh often bend at saddle vertices (no straight line
        // in any unfolding): measured 16/40; short ones rarely do
        assert!(
            exact[0] >= cases / 4 && exact[1] >= cases * 9 / 10,
            "{exact:?}"
        );
    }
}
