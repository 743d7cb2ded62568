//! Triangle meshes: reading (OBJ, PLY), validation and per-vertex normals.
//!
//! Geometry and input only; the manifold built on a mesh (closest-point projection, tangent
//! planes, geodesics) is [`crate::manifold::MeshSurface`].
//!
//! [`TriangleMesh::new`] is the one gate every mesh passes, from a file or from code:
//!
//! * **rejected** (a [`MeshError`] naming the face or vertex): no vertices or no triangles,
//!   a non-finite coordinate, an index out of range, more than `u32::MAX` vertices, an edge
//!   shared by more than two triangles (non-manifold), a component that cannot be oriented
//!   consistently (a Möbius strip), and a mesh all of whose triangles are degenerate;
//! * **repaired**, with counts in [`MeshCleanup`]: vertices at exactly the same position are
//!   welded into one; degenerate triangles — repeated corners after welding, or zero area
//!   (|e₁ × e₂| ≤ 1e-14 |e|²_max, i.e. the smallest angle below about 1e-14 rad) — are
//!   dropped; vertices no kept triangle uses are dropped; triangles whose winding disagrees
//!   with their component's first triangle are flipped, so that normals are consistent.
//!
//! Thin ("sliver") triangles are kept: their normals come from the cross product of two edges,
//! which is well defined for any positive area, and the closest-point projection handles
//! them exactly. Several components and boundaries (holes) are fine.

mod obj;
mod ply;
mod validate;

use std::path::Path;

use nalgebra::Vector3;

pub use validate::MeshCleanup;

/// Vertices and triangles as read from a file, before validation.
type RawMesh = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// Why a mesh was rejected. Messages name the line (files), face or vertex (0-based indices
/// into the arrays given to [`TriangleMesh::new`], or 1-based line numbers of a file).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The file name ends in neither `.obj` nor `.ply`.
    #[error("{path}: unknown mesh format (expected a .obj or .ply file)")]
    UnknownFormat {
        /// The file.
        path: String,
    },
    /// A line of an OBJ file is malformed.
    #[error("line {line}: {message}")]
    Obj {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A PLY file is malformed.
    #[error("PLY: {0}")]
    Ply(String),
    /// The mesh has no vertices or no triangles.
    #[error("the mesh is empty: {0}")]
    Empty(String),
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex}: coordinate {axis} is not a finite number")]
    NonFiniteVertex {
        /// 0-based vertex index.
        vertex: usize,
        /// 0, 1 or 2 (x, y, z).
        axis: usize,
    },
    /// A triangle names a vertex that does not exist.
    #[error("face {face}: vertex index {index} out of range (the mesh has {vertices} vertices)")]
    IndexOutOfRange {
        /// 0-based triangle index.
        face: usize,
        /// The offending index.
        index: u64,
        /// Number of vertices.
        vertices: usize,
    },
    /// More vertices than a `u32` index can address.
    #[error("too many vertices: {0} (at most {max})", max = u32::MAX)]
    TooManyVertices(usize),
    /// An edge is shared by more than two triangles.
    #[error(
        "non-manifold edge between vertices {a} and {b}: shared by {count} triangles \
         (faces {faces:?}); every edge may border at most two triangles"
    )]
    NonManifoldEdge {
        /// Vertex index (of the input).
        a: usize,
        /// Vertex index (of the input).
        b: usize,
        /// How many triangles share it.
        count: usize,
        /// The first few of those triangles (0-based input face indices).
        faces: Vec<usize>,
    },
    /// A connected component cannot be oriented consistently.
    #[error(
        "face {face}: the component containing this triangle is not orientable \
         (a Möbius-like strip); normals cannot be made consistent"
    )]
    NonOrientable {
        /// 0-based input face index.
        face: usize,
    },
}

/// A triangle mesh in R³: vertex positions and counter-clockwise triangles (outward normal
/// by the right-hand rule), validated and cleaned by [`TriangleMesh::new`].
#[derive(Debug, Clone)]
pub struct TriangleMesh {
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
    normals: Vec<[f64; 3]>,
    cleanup: MeshCleanup,
}

impl TriangleMesh {
    /// Validate and clean a mesh (see the module docs for what is rejected and repaired).
    ///
    /// Indices in errors refer to the arrays given here; after cleaning, vertices and
    /// triangles may be renumbered (welded, dropped), keeping their relative order.
    pub fn new(vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        let (vertices, triangles, cleanup) = validate::clean(vertices, triangles)?;
        let normals = vertex_normals(&vertices, &triangles);
        Ok(TriangleMesh {
            vertices,
            triangles,
            normals,
            cleanup,
        })
    }

    /// Read a `.obj` or `.ply` file (by extension, case-insensitive).
    pub fn read(path: &Path) -> Result<Self, MeshError> {
        let name = path.display().to_string();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        let bytes = || {
            std::fs::read(path).map_err(|e| MeshError::Io {
                path: name.clone(),
                message: e.to_string(),
            })
        };
        let within = |e: MeshError| match e {
            MeshError::Io { .. } | MeshError::UnknownFormat { .. } => e,
            other => MeshError::Io {
                path: name.clone(),
                message: other.to_string(),
            },
        };
        match ext.as_deref() {
            Some("obj") => {
                let b = bytes()?;
                let text = String::from_utf8_lossy(&b);
                Self::parse_obj(&text).map_err(within)
            }
            Some("ply") => Self::parse_ply(&bytes()?).map_err(within),
            _ => Err(MeshError::UnknownFormat { path: name }),
        }
    }

    /// Parse Wavefront OBJ text: `v x y z` and `f` lines (see [`obj`](self) module docs).
    ///
    /// `f` entries may be `i`, `i/t`, `i//n` or `i/t/n`, 1-based or negative (relative to the
    /// last vertex so far); texture and normal indices, `vt`, `vn`, `o`, `g`, `s`, `usemtl`,
    /// `mtllib` and comments are ignored. Polygons with more than three corners are
    /// fan-triangulated from their first corner (exact for convex planar polygons, which is
    /// what exporters write); `l` and `p` elements are rejected with their line number.
    pub fn parse_obj(text: &str) -> Result<Self, MeshError> {
        let (v, f) = obj::parse(text)?;
        Self::new(v, f)
    }

    /// Parse a PLY file (`format ascii 1.0` or `binary_little_endian 1.0`): the `x y z`
    /// properties of the `vertex` element (any numeric type, other properties skipped) and the
    /// `vertex_indices` (or `vertex_index`) list of the `face` element, polygons
    /// fan-triangulated. Big-endian files are rejected.
    pub fn parse_ply(bytes: &[u8]) -> Result<Self, MeshError> {
        let (v, f) = ply::parse(bytes)?;
        Self::new(v, f)
    }

    /// Vertex positions.
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices
    }

    /// Triangles, as indices into [`TriangleMesh::vertices`], consistently oriented.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Unit vertex normals: the angle-weighted mean of the incident triangles' unit normals
    /// (Thürmer & Wüthrich 1998), which depends only on the surface, not on how its fan is
    /// subdivided, and is not dominated by sliver triangles as area weighting can be.
    pub fn vertex_normals(&self) -> &[[f64; 3]] {
        &self.normals
    }

    /// Smallest and largest coordinates, `(min, max)`.
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        (lo, hi)
    }

    /// What [`TriangleMesh::new`] repaired.
    pub fn cleanup(&self) -> &MeshCleanup {
        &self.cleanup
    }

    /// Unit normal of triangle `t` (right-hand rule), from the cross product of its edges.
    pub fn face_normal(&self, t: usize) -> [f64; 3] {
        let [a, b, c] = self.corners(t).map(Vector3::from);
        unit_or_zero((b - a).cross(&(c - a))).into()
    }

    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [[f64; 3]; 3] {
        let [i, j, k] = self.triangles[t];
        [
            self.vertices[i as usize],
            self.vertices[j as usize],
            self.vertices[k as usize],
        ]
    }

    /// The icosphere: the regular icosahedron inscribed in the unit sphere, each triangle
    /// split into four `subdivisions` times, new vertices pushed onto the sphere.
    /// 20·4^s triangles, 10·4^s + 2 vertices; the longest edge is about 1.1 / 2^s. `s` is
    /// capped at 8 (1.3 million triangles).
    pub fn icosphere(subdivisions: u32) -> TriangleMesh {
        let (v, f) = icosphere(subdivisions.min(8));
        TriangleMesh::new(v, f).expect("the icosphere is a valid mesh")
    }

    /// The height field z = `height(x, y)` over the rectangle [lo, hi] (finite, lo < hi on
    /// both axes): an open mesh of n × n cells (n ≥ 1), each split along its diagonal from
    /// (x_i, y_j) to (x_{i+1}, y_{j+1}), counter-clockwise seen from +z. Errors as
    /// [`TriangleMesh::new`]'s (a height that is not finite).
    pub fn height_field(
        lo: [f64; 2],
        hi: [f64; 2],
        n: usize,
        height: impl Fn(f64, f64) -> f64,
    ) -> Result<TriangleMesh, MeshError> {
        let n = n.max(1);
        let at = |k: usize, a: usize| lo[a] + (hi[a] - lo[a]) * k as f64 / n as f64;
        let mut v = Vec::with_capacity((n + 1) * (n + 1));
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (at(i, 0), at(j, 1));
                v.push([x, y, height(x, y)]);
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut f = Vec::with_capacity(2 * n * n);
        for j in 0..n {
            for i in 0..n {
                f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        TriangleMesh::new(v, f)
    }
}

// ---------------------------------------------------------------------------------------------
// The two vector operations of the mesh code that nalgebra has no exact counterpart of.

/// a / |a| (multiplied by 1 / |a|), or zero where |a| is 0 or not finite: total, where
/// nalgebra's `normalize` divides by a zero norm.
pub(crate) fn unit_or_zero(a: Vector3<f64>) -> Vector3<f64> {
    let r = a.norm();
    if r > 0.0 && r.is_finite() {
        a * (1.0 / r)
    } else {
        Vector3::zeros()
    }
}

/// |a − b| of two stored points.
pub(crate) fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (Vector3::from(a) - Vector3::from(b)).norm()
}

/// Angle-weighted unit vertex normals (see [`TriangleMesh::vertex_normals`]). A vertex whose
/// weighted sum cancels (a knife edge folded flat, which validation cannot exclude) falls
/// back to the normal of its first incident triangle, so every normal is a unit vector.
fn vertex_normals(vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> Vec<[f64; 3]> {
    let mut acc = vec![Vector3::zeros(); vertices.len()];
    let mut first: Vec<Option<Vector3<f64>>> = vec![None; vertices.len()];
    for t in triangles {
        let p = t.map(|i| Vector3::from(vertices[i as usize]));
        let n = unit_or_zero((p[1] - p[0]).cross(&(p[2] - p[0])));
        for c in 0..3 {
            let e1 = p[(c + 1) % 3] - p[c];
            let e2 = p[(c + 2) % 3] - p[c];
            // the corner angle, stable for slivers (atan2 rather than acos)
            let angle = e1.cross(&e2).norm().atan2(e1.dot(&e2));
            let v = t[c] as usize;
            acc[v] += n * angle;
            first[v].get_or_insert(n);
        }
    }
    acc.iter()
        .zip(&first)
        .map(|(a, f)| {
            if a.norm() > 1e-12 {
                unit_or_zero(*a).into()
            } else {
                f.map_or([0.0, 0.0, 1.0], Into::into)
            }
        })
        .collect()
}

/// Vertices and triangles of the icosphere with `s` subdivisions.
fn icosphere(s: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    use std::collections::HashMap;
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = [
        [-1.0, g, 0.0],
        [1.0, g, 0.0],
        [-1.0, -g, 0.0],
        [1.0, -g, 0.0],
        [0.0, -1.0, g],
        [0.0, 1.0, g],
        [0.0, -1.0, -g],
        [0.0, 1.0, -g],
        [g, 0.0, -1.0],
        [g, 0.0, 1.0],
        [-g, 0.0, -1.0],
        [-g, 0.0, 1.0],
    ]
    .iter()
    .map(|p| unit_or_zero(Vector3::from(*p)).into())
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..s {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(f.len() * 4);
        let mut midpoint = |a: u32, b: u32, v: &mut Vec<[f64; 3]>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                let p = unit_or_zero(Vector3::from(v[a as usize]) + Vector3::from(v[b as usize]));
                v.push(p.into());
                (v.len() - 1) as u32
            })
        };
        for &[a, b, c] in &f {
            let ab = midpoint(a, b, &mut v);
            let bc = midpoint(b, c, &mut v);
            let ca = midpoint(c, a, &mut v);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    (v, f)
}
