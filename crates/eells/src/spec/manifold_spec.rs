//! [`ManifoldSpec`]: a value manifold N by kind and dimension, a product of such, or a mesh.

#[cfg(feature = "mesh")]
use std::path::Path;
use std::path::PathBuf;
use std::sync::Arc;

use super::{field, unknown_kind, MAX_MANIFOLD_DIM, MAX_PRODUCT_DEPTH};
use crate::error::{Error, Field, ManifoldPart, Result};
use crate::manifold::{Circle, Euclidean, Manifold, Product, Sphere, Torus, SO3};
#[cfg(feature = "mesh")]
use crate::{manifold::MeshSurface, TriangleMesh};

/// The kinds of manifold, by the names problems use for them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ManifoldKind {
    /// `"euclidean"`: R^dim.
    Euclidean,
    /// `"sphere"`: S^dim ⊂ R^(dim+1).
    Sphere,
    /// `"circle"`: S¹, values are angles.
    Circle,
    /// `"torus"`: (S¹)^dim, values are angles.
    Torus,
    /// `"so3"`: rotations SO(3).
    So3,
    /// `"product"`: the product of its factors.
    Product,
    /// `"mesh"`: a triangle mesh read from a file.
    Mesh,
}

impl ManifoldKind {
    /// The kinds [`ManifoldKind::parse`] accepts, in the order messages list them: every
    /// kind, as the command line's problem files and the Python package name them.
    pub const NAMED: [ManifoldKind; 7] = [
        ManifoldKind::Euclidean,
        ManifoldKind::Sphere,
        ManifoldKind::Circle,
        ManifoldKind::Torus,
        ManifoldKind::So3,
        ManifoldKind::Product,
        ManifoldKind::Mesh,
    ];

    /// The kind's name (`"so3"`).
    pub fn name(self) -> &'static str {
        match self {
            ManifoldKind::Euclidean => "euclidean",
            ManifoldKind::Sphere => "sphere",
            ManifoldKind::Circle => "circle",
            ManifoldKind::Torus => "torus",
            ManifoldKind::So3 => "so3",
            ManifoldKind::Product => "product",
            ManifoldKind::Mesh => "mesh",
        }
    }

    /// The [named](ManifoldKind::NAMED) kind called `name` (exact spelling); an error about
    /// the manifold's kind listing them otherwise.
    pub fn parse(name: &str) -> Result<Self> {
        let kind = Field::Manifold(ManifoldPart::Kind);
        Self::NAMED
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| unknown_kind(kind, name, &Self::NAMED.map(Self::name)))
    }

    /// Whether a spec of this kind is given by a dimension ([`field::DIM`]).
    pub fn takes_dim(self) -> bool {
        matches!(
            self,
            ManifoldKind::Euclidean | ManifoldKind::Sphere | ManifoldKind::Torus
        )
    }

    /// The fields a spec of this kind has, [`field::KIND`] included.
    pub fn fields(self) -> &'static [&'static str] {
        match self {
            ManifoldKind::Euclidean | ManifoldKind::Sphere | ManifoldKind::Torus => {
                &[field::KIND, field::DIM]
            }
            ManifoldKind::Circle | ManifoldKind::So3 => &[field::KIND],
            ManifoldKind::Product => &[field::KIND, field::FACTORS],
            ManifoldKind::Mesh => &[field::KIND, field::PATH, field::MODEL],
        }
    }
}

/// A value manifold N; [`ManifoldSpec::build`] checks it and makes the manifold.
#[derive(Debug, Clone, PartialEq)]
pub enum ManifoldSpec {
    /// Flat R^dim.
    Euclidean {
        /// The dimension, 1 to [`MAX_MANIFOLD_DIM`].
        dim: usize,
    },
    /// The unit sphere S^dim ⊂ R^(dim+1).
    Sphere {
        /// The dimension, 1 to [`MAX_MANIFOLD_DIM`].
        dim: usize,
    },
    /// The circle S¹.
    Circle,
    /// The flat torus (S¹)^dim.
    Torus {
        /// The number of circles, 1 to [`MAX_MANIFOLD_DIM`].
        dim: usize,
    },
    /// Rotations SO(3).
    So3,
    /// The product of the factors, in order (at least one, nested at most
    /// [`MAX_PRODUCT_DEPTH`] deep, of total dimension at most [`MAX_MANIFOLD_DIM`]).
    Product(Vec<ManifoldSpec>),
    /// The surface of a triangle mesh read from an OBJ or PLY file ([`read_mesh_surface`]).
    Mesh {
        /// The file (a relative path is relative to the working directory; a problem file
        /// resolves its paths against its own directory first).
        path: PathBuf,
        /// Which surface the mesh stands for.
        model: SurfaceModel,
    },
    /// The surface of a triangle mesh given by its arrays, validated and cleaned as
    /// [`TriangleMesh::new`](crate::TriangleMesh::new) does (kind [`ManifoldKind::Mesh`];
    /// errors are about the manifold as a whole: `manifold: face 3: …`).
    Triangles {
        /// Vertex positions.
        vertices: Vec<[f64; 3]>,
        /// Counter-clockwise triangles, as indices into `vertices`.
        triangles: Vec<[u32; 3]>,
        /// Which surface the mesh stands for.
        model: SurfaceModel,
    },
}

/// The surface a triangle mesh stands for (`"model"` of a mesh manifold; the CLI's
/// `--surface-model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SurfaceModel {
    /// The smooth implicit surface through the vertex tangent planes
    /// ([`SmoothMeshSurface`](crate::manifold::SmoothMeshSurface)), on which Newton converges
    /// (docs/decisions/0029).
    #[default]
    Smooth,
    /// The flat triangles under interpolated normals ([`MeshSurface`](crate::manifold::MeshSurface)),
    /// the paper's setting.
    Flat,
}

impl SurfaceModel {
    /// The names a spec uses, in order.
    pub const NAMES: [&'static str; 2] = ["smooth", "flat"];

    /// The model named `name` (`"smooth"` or `"flat"`).
    pub fn parse(name: &str) -> Option<SurfaceModel> {
        match name {
            "smooth" => Some(SurfaceModel::Smooth),
            "flat" => Some(SurfaceModel::Flat),
            _ => None,
        }
    }

    /// The model's name.
    pub fn name(self) -> &'static str {
        match self {
            SurfaceModel::Smooth => "smooth",
            SurfaceModel::Flat => "flat",
        }
    }
}

impl ManifoldSpec {
    /// The spec of a kind given by at most a dimension: `dim` for euclidean, sphere and
    /// torus, ignored by circle and so3. Products and meshes are not given by a dimension
    /// (an error about the kind).
    pub fn with_dim(kind: ManifoldKind, dim: usize) -> Result<Self> {
        Ok(match kind {
            ManifoldKind::Euclidean => ManifoldSpec::Euclidean { dim },
            ManifoldKind::Sphere => ManifoldSpec::Sphere { dim },
            ManifoldKind::Circle => ManifoldSpec::Circle,
            ManifoldKind::Torus => ManifoldSpec::Torus { dim },
            ManifoldKind::So3 => ManifoldSpec::So3,
            ManifoldKind::Product | ManifoldKind::Mesh => {
                return Err(Error::invalid(
                    Field::Manifold(ManifoldPart::Kind),
                    format!("a {} is not given by a dimension", kind.name()),
                ))
            }
        })
    }

    /// The kind of this spec.
    pub fn kind(&self) -> ManifoldKind {
        match self {
            ManifoldSpec::Euclidean { .. } => ManifoldKind::Euclidean,
            ManifoldSpec::Sphere { .. } => ManifoldKind::Sphere,
            ManifoldSpec::Circle => ManifoldKind::Circle,
            ManifoldSpec::Torus { .. } => ManifoldKind::Torus,
            ManifoldSpec::So3 => ManifoldKind::So3,
            ManifoldSpec::Product(_) => ManifoldKind::Product,
            ManifoldSpec::Mesh { .. } | ManifoldSpec::Triangles { .. } => ManifoldKind::Mesh,
        }
    }

    /// The manifold, after checking the whole spec (dimensions, products) before anything
    /// is built. Errors are about the manifold's parts: `manifold.dim: must be at least 1, got
    /// 0`, `manifold.factors[1].dim: is too large (…)`, `manifold.path: bunny.obj: …`.
    pub fn build(&self) -> Result<Arc<dyn Manifold>> {
        self.check(1)?;
        self.make().map(Arc::from)
    }

    /// Check the spec at product depth `depth` (1 at the top) without building anything;
    /// its intrinsic dimension if valid, so that a product can bound its total.
    fn check(&self, depth: usize) -> Result<usize> {
        match self {
            ManifoldSpec::Euclidean { dim }
            | ManifoldSpec::Sphere { dim }
            | ManifoldSpec::Torus { dim } => check_dim(*dim),
            ManifoldSpec::Circle => Ok(1),
            ManifoldSpec::So3 => Ok(3),
            ManifoldSpec::Mesh { .. } | ManifoldSpec::Triangles { .. } => Ok(2),
            ManifoldSpec::Product(factors) => check_product(factors, depth),
        }
    }

    /// Build a checked spec.
    fn make(&self) -> Result<Box<dyn Manifold>> {
        Ok(match self {
            ManifoldSpec::Euclidean { dim } => Box::new(Euclidean::new(*dim)),
            ManifoldSpec::Sphere { dim } => Box::new(Sphere::new(*dim)),
            ManifoldSpec::Circle => Box::new(Circle::new()),
            ManifoldSpec::Torus { dim } => Box::new(Torus::new(*dim)),
            ManifoldSpec::So3 => Box::new(SO3::new()),
            ManifoldSpec::Product(factors) => {
                let built = factors
                    .iter()
                    .enumerate()
                    .map(|(i, f)| f.make().map_err(|e| e.map_field(|f| f.in_factor(i))))
                    .collect::<Result<Vec<_>>>()?;
                Box::new(Product::new(built))
            }
            #[cfg(feature = "mesh")]
            ManifoldSpec::Mesh { path, model } => match model {
                SurfaceModel::Smooth => Box::new(read_smooth_mesh_surface(path)?),
                SurfaceModel::Flat => Box::new(read_mesh_surface(path)?),
            },
            #[cfg(feature = "mesh")]
            ManifoldSpec::Triangles {
                vertices,
                triangles,
                model,
            } => {
                let whole = || Field::Manifold(ManifoldPart::Whole);
                let invalid = |e: String| Error::invalid(whole(), e);
                let mesh = TriangleMesh::new(vertices.clone(), triangles.clone())
                    .map_err(|e| invalid(e.to_string()))?;
                match model {
                    SurfaceModel::Smooth => Box::new(
                        crate::manifold::SmoothMeshSurface::new(mesh)
                            .map_err(|e| invalid(e.to_string()))?,
                    ),
                    SurfaceModel::Flat => {
                        Box::new(MeshSurface::new(mesh).map_err(|e| invalid(e.to_string()))?)
                    }
                }
            }
            #[cfg(not(feature = "mesh"))]
            ManifoldSpec::Mesh { .. } | ManifoldSpec::Triangles { .. } => {
                return Err(Error::invalid(
                    Field::Manifold(ManifoldPart::Path),
                    "mesh surfaces need eells' `mesh` feature",
                ))
            }
        })
    }
}

/// A dimension between 1 and [`MAX_MANIFOLD_DIM`].
fn check_dim(dim: usize) -> Result<usize> {
    let field = Field::Manifold(ManifoldPart::Dim);
    if dim == 0 {
        return Err(Error::invalid(field, "must be at least 1, got 0"));
    }
    if dim > MAX_MANIFOLD_DIM {
        return Err(Error::invalid(
            field,
            format!("is too large ({dim}; at most {MAX_MANIFOLD_DIM})"),
        ));
    }
    Ok(dim)
}

/// The factors of a product at `depth`: each valid, at least one, not too deep, total
/// dimension at most [`MAX_MANIFOLD_DIM`].
fn check_product(factors: &[ManifoldSpec], depth: usize) -> Result<usize> {
    let field = |part| Field::Manifold(part);
    if depth > MAX_PRODUCT_DEPTH {
        return Err(Error::invalid(
            field(ManifoldPart::Whole),
            format!("products nest at most {MAX_PRODUCT_DEPTH} deep"),
        ));
    }
    if factors.is_empty() {
        return Err(Error::invalid(
            field(ManifoldPart::Factors),
            "needs at least one factor",
        ));
    }
    let mut total = 0usize;
    for (i, f) in factors.iter().enumerate() {
        let dim = f
            .check(depth + 1)
            .map_err(|e| e.map_field(|f| f.in_factor(i)))?;
        total = total.saturating_add(dim);
    }
    if total > MAX_MANIFOLD_DIM {
        return Err(Error::invalid(
            field(ManifoldPart::Factors),
            format!("total dimension is too large ({total}; at most {MAX_MANIFOLD_DIM})"),
        ));
    }
    Ok(total)
}

/// The surface of the triangle mesh in the `.obj` or `.ply` file at `path`, validated and
/// cleaned ([`TriangleMesh::read`]). Errors are about the manifold's path and start with the
/// file's name: `manifold.path: bunny.obj: line 7: …`.
#[cfg(feature = "mesh")]
pub fn read_mesh_surface(path: &Path) -> Result<MeshSurface> {
    let field = || Field::Manifold(ManifoldPart::Path);
    let mesh = TriangleMesh::read(path).map_err(|e| Error::invalid(field(), e.to_string()))?;
    MeshSurface::new(mesh).map_err(|e| Error::invalid(field(), format!("{}: {e}", path.display())))
}

/// The smooth surface model ([`SmoothMeshSurface`](crate::manifold::SmoothMeshSurface)) of
/// the mesh in the file at `path`; errors as [`read_mesh_surface`]'s.
#[cfg(feature = "mesh")]
pub fn read_smooth_mesh_surface(path: &Path) -> Result<crate::manifold::SmoothMeshSurface> {
    let field = || Field::Manifold(ManifoldPart::Path);
    let mesh = TriangleMesh::read(path).map_err(|e| Error::invalid(field(), e.to_string()))?;
    crate::manifold::SmoothMeshSurface::new(mesh)
        .map_err(|e| Error::invalid(field(), format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(feature = "mesh")]
    fn spot() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/spot.obj")
    }

    /// The message of a spec's error as a problem reports it (`manifold.…: …`).
    fn err(spec: ManifoldSpec) -> String {
        spec.build().unwrap_err().to_string()
    }

    #[test]
    fn every_kind_builds() {
        let cases = [
            (ManifoldSpec::Euclidean { dim: 3 }, "euclidean R^3"),
            (ManifoldSpec::Sphere { dim: 2 }, "sphere S^2"),
            (ManifoldSpec::Circle, "circle S^1"),
            (ManifoldSpec::Torus { dim: 2 }, "torus T^2"),
            (ManifoldSpec::So3, "rotations SO(3)"),
            (
                ManifoldSpec::Product(vec![ManifoldSpec::Sphere { dim: 2 }, ManifoldSpec::Circle]),
                "S^2 × S^1",
            ),
        ];
        for (spec, name) in cases {
            let m = spec.build().unwrap();
            assert_eq!(m.name(), name);
            assert_eq!(spec.check(1).unwrap(), m.dim(), "{name}");
        }
        #[cfg(feature = "mesh")]
        {
            for model in [SurfaceModel::Smooth, SurfaceModel::Flat] {
                let mesh = ManifoldSpec::Mesh {
                    path: spot(),
                    model,
                }
                .build()
                .unwrap();
                let smooth = mesh.name().starts_with("smooth surface");
                assert_eq!(smooth, model == SurfaceModel::Smooth, "{}", mesh.name());
                assert_eq!((mesh.dim(), mesh.ambient_dim()), (2, 3));
            }
            let ico = TriangleMesh::icosphere(1);
            let arrays = ManifoldSpec::Triangles {
                vertices: ico.vertices().to_vec(),
                triangles: ico.triangles().to_vec(),
                model: SurfaceModel::default(),
            };
            assert_eq!(arrays.kind(), ManifoldKind::Mesh);
            assert_eq!(arrays.build().unwrap().dim(), 2);
            let bad = ManifoldSpec::Triangles {
                vertices: ico.vertices().to_vec(),
                triangles: vec![[0, 1, 99]],
                model: SurfaceModel::Flat,
            };
            let e = err(ManifoldSpec::Product(vec![ManifoldSpec::Circle, bad]));
            assert!(e.starts_with("manifold.factors[1]: "), "{e}");
        }
    }

    #[test]
    fn kinds_by_name() {
        for kind in ManifoldKind::NAMED {
            assert_eq!(ManifoldKind::parse(kind.name()), Ok(kind));
            assert_eq!(kind.fields().contains(&field::DIM), kind.takes_dim());
            if let Ok(spec) = ManifoldSpec::with_dim(kind, 2) {
                assert_eq!(spec.kind(), kind);
            } else {
                assert!(matches!(kind, ManifoldKind::Product | ManifoldKind::Mesh));
            }
        }
        let e = ManifoldKind::parse("sphear").unwrap_err();
        assert_eq!(
            e.to_string(),
            "manifold.kind: unknown kind \"sphear\" (expected one of: euclidean, sphere, circle, torus, so3, product, mesh)"
        );
        assert!(ManifoldKind::parse("SO3").is_err());
        assert_eq!(ManifoldKind::parse("product"), Ok(ManifoldKind::Product));
        assert_eq!(
            ManifoldSpec::with_dim(ManifoldKind::Circle, 7),
            Ok(ManifoldSpec::Circle)
        );
        assert_eq!(
            ManifoldSpec::with_dim(ManifoldKind::Product, 2)
                .unwrap_err()
                .to_string(),
            "manifold.kind: a product is not given by a dimension"
        );
    }

    #[test]
    fn dimensions_are_limited() {
        assert_eq!(
            err(ManifoldSpec::Sphere { dim: 0 }),
            "manifold.dim: must be at least 1, got 0"
        );
        assert_eq!(
            err(ManifoldSpec::Torus {
                dim: MAX_MANIFOLD_DIM + 1
            }),
            "manifold.dim: is too large (65537; at most 65536)"
        );
        let largest = ManifoldSpec::Euclidean {
            dim: MAX_MANIFOLD_DIM,
        };
        assert_eq!(largest.build().unwrap().dim(), MAX_MANIFOLD_DIM);
    }

    #[test]
    fn products_are_checked_factor_by_factor() {
        assert_eq!(
            err(ManifoldSpec::Product(vec![])),
            "manifold.factors: needs at least one factor"
        );
        let bad =
            ManifoldSpec::Product(vec![ManifoldSpec::Circle, ManifoldSpec::Sphere { dim: 0 }]);
        assert_eq!(
            err(bad),
            "manifold.factors[1].dim: must be at least 1, got 0"
        );
        let half = || ManifoldSpec::Euclidean {
            dim: MAX_MANIFOLD_DIM / 2,
        };
        let big = ManifoldSpec::Product(vec![half(), half(), ManifoldSpec::Circle]);
        assert_eq!(
            err(big),
            "manifold.factors: total dimension is too large (65537; at most 65536)"
        );
        let mut nested = ManifoldSpec::Circle;
        for _ in 0..MAX_PRODUCT_DEPTH {
            nested = ManifoldSpec::Product(vec![nested]);
        }
        assert_eq!(nested.build().unwrap().name(), "S^1");
        let e = err(ManifoldSpec::Product(vec![nested]));
        let path = "manifold".to_string() + &".factors[0]".repeat(MAX_PRODUCT_DEPTH);
        assert_eq!(e, format!("{path}: products nest at most 8 deep"));
    }

    #[test]
    #[cfg(feature = "mesh")]
    fn mesh_errors_name_the_file() {
        let e = err(ManifoldSpec::Mesh {
            path: "/nonexistent/m.obj".into(),
            model: SurfaceModel::Smooth,
        });
        assert!(e.starts_with("manifold.path: /nonexistent/m.obj: "), "{e}");
        let e = err(ManifoldSpec::Mesh {
            path: "surface.stl".into(),
            model: SurfaceModel::Flat,
        });
        assert_eq!(
            e,
            "manifold.path: surface.stl: unknown mesh format (expected a .obj or .ply file)"
        );
        let e = read_mesh_surface(Path::new("m.ply")).unwrap_err();
        assert_eq!(e.field(), Some(&Field::Manifold(ManifoldPart::Path)));
        assert!(e.to_string().starts_with("manifold.path: m.ply: "), "{e}");
    }
}
