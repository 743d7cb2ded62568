//! The target surface of `eells map-surface`: the analytic unit sphere S² or a triangle mesh,
//! behind the few operations the command needs besides the solver's [`Manifold`] trait —
//! snapping a marker, the unit normal, the geodesic distance, and triangles to draw.

use std::sync::Arc;

use eells::manifold::{
    InputTolerance, Manifold, MeshSurface, SmoothMeshSurface, Sphere, SNAP_TOLERANCE,
};
use nalgebra::Vector3;

/// The surface N ⊂ R³ a square is mapped onto.
#[derive(Debug, Clone)]
pub enum Target {
    /// The unit sphere (`--mesh sphere`), exact.
    Sphere,
    /// A triangle mesh read from a file, flat triangles (`--surface-model flat`; its name
    /// kept for reports).
    Mesh(Arc<MeshSurface>, String),
    /// The smooth surface through a mesh's vertex tangent planes (`--surface-model smooth`,
    /// the default).
    Smooth(Arc<SmoothMeshSurface>, String),
}

/// A point snapped onto the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapped {
    /// The closest point of the surface.
    pub position: [f64; 3],
    /// Its distance from the given point.
    pub distance: f64,
}

/// Triangles to draw the surface with, and a unit normal per vertex.
pub struct DrawMesh {
    pub vertices: Vec<[f64; 3]>,
    pub normals: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

impl Target {
    /// The manifold for the solver.
    pub fn manifold(&self) -> Arc<dyn Manifold> {
        match self {
            Target::Sphere => Arc::new(Sphere::new(2)),
            Target::Mesh(m, _) => m.clone(),
            Target::Smooth(m, _) => m.clone(),
        }
    }

    /// The surface model's name for reports: `sphere`, `flat` or `smooth`.
    pub fn model(&self) -> &'static str {
        match self {
            Target::Sphere => "sphere",
            Target::Mesh(..) => "flat",
            Target::Smooth(..) => "smooth",
        }
    }

    /// The triangle mesh behind a mesh target.
    pub fn mesh(&self) -> Option<&eells::TriangleMesh> {
        match self {
            Target::Sphere => None,
            Target::Mesh(m, _) => Some(m.mesh()),
            Target::Smooth(m, _) => Some(m.mesh()),
        }
    }

    /// The surface's size, the unit of a marker's snap deviation: 1 for the unit sphere, the
    /// bounding-box diagonal of a mesh.
    pub fn size(&self) -> f64 {
        match self {
            Target::Sphere => 1.0,
            Target::Mesh(m, _) => m.diagonal(),
            Target::Smooth(m, _) => m.diagonal(),
        }
    }

    /// The largest snap deviation (distance / [`Target::size`]) taken silently: the
    /// library's strict input rule on the sphere ([`InputTolerance::STRICT`]), its snap
    /// tolerance on a mesh ([`SNAP_TOLERANCE`], as for a mesh value in a problem file).
    pub fn silent_snap(&self) -> f64 {
        match self {
            Target::Sphere => InputTolerance::STRICT,
            Target::Mesh(..) | Target::Smooth(..) => SNAP_TOLERANCE,
        }
    }

    /// Short description for reports.
    pub fn describe(&self) -> String {
        match self {
            Target::Sphere => "unit sphere S^2 (analytic)".into(),
            Target::Mesh(m, name) => format!("{name}: {}", m.name()),
            Target::Smooth(m, name) => format!("{name}: {}", m.name()),
        }
    }

    /// Snap a marker target onto the surface; `None` where the closest point is not defined
    /// (the centre of the sphere).
    pub fn snap(&self, p: [f64; 3]) -> Option<Snapped> {
        match self {
            Target::Sphere => {
                let p = Vector3::from(p);
                let r = p.norm();
                (r > 1e-9).then(|| Snapped {
                    position: (p * (1.0 / r)).into(),
                    distance: (r - 1.0).abs(),
                })
            }
            Target::Mesh(m, _) => {
                let q = m.closest_point(p).position;
                Some(Snapped {
                    position: q,
                    distance: (Vector3::from(p) - Vector3::from(q)).norm(),
                })
            }
            Target::Smooth(m, _) => {
                let q = m.closest_point(p).0;
                Some(Snapped {
                    position: q,
                    distance: (Vector3::from(p) - Vector3::from(q)).norm(),
                })
            }
        }
    }

    /// Closest point of the surface to any point of R³ (total: the solver's projection π).
    pub fn project(&self, p: [f64; 3]) -> [f64; 3] {
        let mut out = [0.0; 3];
        self.manifold_ref(|m| m.project(&p, &mut out));
        out
    }

    /// Closest point and the unit normal there (outward for closed surfaces).
    pub fn project_with_normal(&self, p: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        match self {
            Target::Sphere => {
                let q = self.project(p);
                (q, q)
            }
            Target::Mesh(m, _) => {
                let s = m.closest_point(p);
                (s.position, s.normal)
            }
            Target::Smooth(m, _) => m.closest_point(p),
        }
    }

    /// Distance between two points of the surface as the model measures it: geodesic on the
    /// sphere and on flat triangles, chordal |a − b| on the smooth surface (its data term's
    /// distance, equal to the geodesic one to third order for near points).
    pub fn geodesic_distance(&self, a: [f64; 3], b: [f64; 3]) -> f64 {
        match self {
            Target::Sphere => {
                // atan2 form: accurate for tiny and for near-antipodal angles
                let (a, b) = (Vector3::from(a), Vector3::from(b));
                a.cross(&b).norm().atan2(a.dot(&b))
            }
            Target::Mesh(m, _) => m.geodesic_distance(a, b),
            Target::Smooth(..) => (Vector3::from(a) - Vector3::from(b)).norm(),
        }
    }

    /// Axis-aligned bounding box (min, max).
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        match self {
            Target::Sphere => ([-1.0; 3], [1.0; 3]),
            Target::Mesh(m, _) => m.mesh().bounding_box(),
            Target::Smooth(m, _) => m.mesh().bounding_box(),
        }
    }

    /// The default "up" direction of pictures: +z for the sphere, +y for meshes (the usual
    /// OBJ convention, true for the bunny and the head scans).
    pub fn default_up(&self) -> [f64; 3] {
        match self {
            Target::Sphere => [0.0, 0.0, 1.0],
            Target::Mesh(..) | Target::Smooth(..) => [0.0, 1.0, 0.0],
        }
    }

    /// Triangles for drawing the surface.
    pub fn draw_mesh(&self) -> DrawMesh {
        match self {
            Target::Sphere => uv_sphere(96, 48),
            Target::Mesh(m, _) => draw(m.mesh()),
            Target::Smooth(m, _) => {
                // the mesh's vertices moved onto the smooth surface (within O(h²) of them), so
                // that the map drawn on N is not hidden where N dips below the triangles
                let mut d = draw(m.mesh());
                for (v, n) in d.vertices.iter_mut().zip(d.normals.iter_mut()) {
                    (*v, *n) = m.closest_point(*v);
                }
                d
            }
        }
    }

    fn manifold_ref<R>(&self, f: impl FnOnce(&dyn Manifold) -> R) -> R {
        match self {
            Target::Sphere => f(&Sphere::new(2)),
            Target::Mesh(m, _) => f(m.as_ref()),
            Target::Smooth(m, _) => f(m.as_ref()),
        }
    }
}

/// A mesh's own triangles and vertex normals, to draw it (the smooth surface lies within
/// O(h²) of them).
fn draw(mesh: &eells::TriangleMesh) -> DrawMesh {
    DrawMesh {
        vertices: mesh.vertices().to_vec(),
        normals: mesh.vertex_normals().to_vec(),
        triangles: mesh.triangles().to_vec(),
    }
}

/// A latitude–longitude triangulation of the unit sphere (`slices` around, `stacks` from pole
/// to pole), normals equal to the positions.
fn uv_sphere(slices: u32, stacks: u32) -> DrawMesh {
    let mut vertices = Vec::new();
    for j in 0..=stacks {
        let theta = std::f64::consts::PI * f64::from(j) / f64::from(stacks);
        for i in 0..=slices {
            let phi = 2.0 * std::f64::consts::PI * f64::from(i) / f64::from(slices);
            vertices.push([
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ]);
        }
    }
    let row = slices + 1;
    let mut triangles = Vec::new();
    for j in 0..stacks {
        for i in 0..slices {
            let a = j * row + i;
            let (b, c, d) = (a + 1, a + row, a + row + 1);
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
    }
    DrawMesh {
        normals: vertices.clone(),
        vertices,
        triangles,
    }
}

/// `a / |a|` (multiplied by 1 / |a|), or `fallback` for a (near-)zero or non-finite vector:
/// total, where nalgebra's `normalize` divides by a zero norm.
pub fn normalize_or(a: Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    let n = a.norm();
    if n > 1e-300 && n.is_finite() {
        a * (1.0 / n)
    } else {
        fallback
    }
}
