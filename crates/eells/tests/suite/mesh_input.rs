//! Mesh input: OBJ and PLY readers, validation (each rejected class), repairs (welding,
//! degenerate triangles, orientation), the real meshes, and the awkward geometry the manifold
//! must survive (slivers, boundaries, several components).

use std::path::PathBuf;

use eells::manifold::testing::Rng;
use eells::manifold::{Manifold, MeshSurface};
use eells::{MeshError, TriangleMesh};

fn norm(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

const TETRA_OBJ: &str = "\
# a tetrahedron
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
";

#[test]
fn obj_reads_positions_and_faces_ignoring_the_rest() {
    let text = "\
mtllib x.mtl
o thing
v 0 0 0 1.0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 1
vn 0 0 1
g group
s off
usemtl m
f 1/1/1 2/2/1 3/1/1 4/2/1   # a quad, fan-triangulated
";
    let m = TriangleMesh::parse_obj(text).unwrap();
    assert_eq!(m.vertices().len(), 4);
    assert_eq!(m.triangles(), &[[0, 1, 2], [0, 2, 3]]);
    assert!(m.vertex_normals().iter().all(|n| *n == [0.0, 0.0, 1.0]));
    // negative (relative) indices and v//n corners
    let rel = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3//1 -2//1 -1//1\n";
    assert_eq!(
        TriangleMesh::parse_obj(rel).unwrap().triangles(),
        &[[0, 1, 2]]
    );
    let t = TriangleMesh::parse_obj(TETRA_OBJ).unwrap();
    assert_eq!((t.vertices().len(), t.triangles().len()), (4, 4));
    assert_eq!(t.bounding_box(), ([0.0; 3], [1.0; 3]));
}

fn obj_error(text: &str) -> String {
    TriangleMesh::parse_obj(text).unwrap_err().to_string()
}

#[test]
fn obj_errors_name_the_line() {
    assert_eq!(
        obj_error("v 0 0 0\nv 1 x 0\n"),
        "line 2: vertex coordinate \"x\" is not a number"
    );
    assert_eq!(
        obj_error("v 0 0\n"),
        "line 1: vertex needs 3 coordinates, found 2"
    );
    assert_eq!(
        obj_error("v 0 0 nan\n"),
        "line 1: vertex coordinate \"nan\" is not a finite number"
    );
    assert_eq!(
        obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n"),
        "line 5: face index 4 out of range (3 vertices defined so far)"
    );
    assert_eq!(
        obj_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
        "line 4: face index 0 (OBJ indices start at 1)"
    );
    assert_eq!(
        obj_error("v 0 0 0\nv 1 0 0\nf 1 2\n"),
        "line 3: face needs at least 3 corners, found 2"
    );
    assert_eq!(
        obj_error("v 0 0 0\nv 1 0 0\nf 1 -5 2\n"),
        "line 3: face index -5 out of range (2 vertices defined so far)"
    );
    assert_eq!(
        obj_error("v 0 0 0\nf a b c\n"),
        "line 2: face corner \"a\" does not start with an integer"
    );
    assert!(obj_error("v 0 0 0\nv 1 0 0\nl 1 2\n").starts_with("line 3: \"l\" elements"));
    assert_eq!(obj_error("# nothing\n"), "the mesh is empty: no `v` lines");
    assert_eq!(obj_error("v 0 0 0\n"), "the mesh is empty: no `f` lines");
}

/// The tetrahedron as a PLY file, ascii or binary little endian, with an extra vertex property
/// (a colour byte) and a face property after the list, both of which must be skipped.
fn tetra_ply(binary: bool) -> Vec<u8> {
    let v = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let f = [[0i32, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let format = if binary {
        "binary_little_endian"
    } else {
        "ascii"
    };
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment test\nelement vertex 4\nproperty float x\n\
         property float y\nproperty float z\nproperty uchar red\nelement face 4\n\
         property list uchar int vertex_indices\nproperty ushort flags\nend_header\n"
    )
    .into_bytes();
    for p in v {
        if binary {
            for c in p {
                out.extend(c.to_le_bytes());
            }
            out.push(200);
        } else {
            out.extend(format!("{} {} {} 200\n", p[0], p[1], p[2]).bytes());
        }
    }
    for t in f {
        if binary {
            out.push(3);
            for i in t {
                out.extend(i.to_le_bytes());
            }
            out.extend(7u16.to_le_bytes());
        } else {
            out.extend(format!("3 {} {} {} 7\n", t[0], t[1], t[2]).bytes());
        }
    }
    out
}

#[test]
fn ply_ascii_and_binary_give_the_same_mesh_as_obj() {
    let obj = TriangleMesh::parse_obj(TETRA_OBJ).unwrap();
    for binary in [false, true] {
        let m = TriangleMesh::parse_ply(&tetra_ply(binary)).unwrap();
        assert_eq!(m.vertices(), obj.vertices(), "binary = {binary}");
        assert_eq!(m.triangles(), obj.triangles(), "binary = {binary}");
    }
}

fn ply_error(bytes: &[u8]) -> String {
    TriangleMesh::parse_ply(bytes).unwrap_err().to_string()
}

#[test]
fn ply_errors_say_what_is_wrong() {
    assert_eq!(
        ply_error(b"plyx\nend_header\n"),
        "PLY: the file does not start with `ply`"
    );
    assert_eq!(
        ply_error(b"ply\nformat ascii 1.0\n"),
        "PLY: header ends before `end_header`"
    );
    assert!(
        ply_error(b"ply\nformat binary_big_endian 1.0\nend_header\n")
            .contains("binary_big_endian PLY is not supported")
    );
    assert_eq!(
        ply_error(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n"),
        "PLY: no `face` element"
    );
    let good = tetra_ply(true);
    // truncated body
    assert_eq!(
        ply_error(&good[..good.len() - 5]),
        "PLY: face 3: the file ends early"
    );
    // a lying count: more vertices than bytes
    let text = String::from_utf8_lossy(&tetra_ply(false)).replace("vertex 4", "vertex 4000000000");
    assert_eq!(
        ply_error(text.as_bytes()),
        "PLY: vertex 9: the file ends early"
    );
    // an index out of range is caught by validation
    let text = String::from_utf8_lossy(&tetra_ply(false)).replace("3 1 2 3 7", "3 1 2 9 7");
    assert_eq!(
        ply_error(text.as_bytes()),
        "face 3: vertex index 9 out of range (the mesh has 4 vertices)"
    );
    let text = String::from_utf8_lossy(&tetra_ply(false)).replace("3 1 2 3 7", "3 1 2 -1 7");
    assert_eq!(
        ply_error(text.as_bytes()),
        "PLY: face 3: vertex index -1 is not valid"
    );
    assert!(
        ply_error(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n")
            .contains("`property` before any `element`")
    );
}

#[test]
fn every_invalid_mesh_class_is_rejected_with_a_clear_message() {
    let tri = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let msg = |r: Result<TriangleMesh, MeshError>| r.unwrap_err().to_string();
    assert_eq!(
        msg(TriangleMesh::new(vec![], vec![[0, 1, 2]])),
        "the mesh is empty: no vertices"
    );
    assert_eq!(
        msg(TriangleMesh::new(tri.clone(), vec![])),
        "the mesh is empty: no triangles"
    );
    let mut nan = tri.clone();
    nan[1][2] = f64::NAN;
    assert_eq!(
        msg(TriangleMesh::new(nan, vec![[0, 1, 2]])),
        "vertex 1: coordinate 2 is not a finite number"
    );
    assert_eq!(
        msg(TriangleMesh::new(tri.clone(), vec![[0, 1, 2], [0, 1, 7]])),
        "face 1: vertex index 7 out of range (the mesh has 3 vertices)"
    );
    // all degenerate: collinear, and repeated corners
    let line = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
    assert_eq!(
        msg(TriangleMesh::new(line, vec![[0, 1, 2], [0, 0, 1]])),
        "the mesh is empty: all 2 triangles are degenerate (zero area)"
    );
    // three triangles on one edge (0–1): a "book" with three pages
    let book = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, 1.0, 0.0],
        [0.5, -1.0, 0.0],
        [0.5, 0.0, 1.0],
    ];
    assert_eq!(
        msg(TriangleMesh::new(
            book,
            vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]
        )),
        "non-manifold edge between vertices 0 and 1: shared by 3 triangles (faces [0, 1, 2]); \
         every edge may border at most two triangles"
    );
    // a Möbius strip: a band of 5 quads whose ends are glued with a half twist
    let n = 5;
    let mut v = Vec::new();
    for k in 0..n {
        let a = std::f64::consts::PI * 2.0 * k as f64 / n as f64;
        let t = a / 2.0;
        for s in [-0.3, 0.3] {
            let r = 1.0 + s * t.cos();
            v.push([r * a.cos(), r * a.sin(), s * t.sin()]);
        }
    }
    let mut f = Vec::new();
    for k in 0..n as u32 {
        let (a, b) = (2 * k, 2 * k + 1);
        let (c, d) = if k + 1 < n as u32 {
            (2 * k + 2, 2 * k + 3)
        } else {
            (1, 0) // the half twist: the ends meet swapped
        };
        f.push([a, c, d]);
        f.push([a, d, b]);
    }
    let e = msg(TriangleMesh::new(v, f));
    assert!(e.contains("is not orientable"), "{e}");
}

#[test]
fn duplicates_are_welded_degenerates_dropped_and_orientation_made_consistent() {
    // two triangles of a square given as separate triangles (duplicated corners), one of them
    // wound the other way, plus a degenerate sliver of zero area and an unused vertex
    let v = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 0.0, 0.0],  // = 0
        [1.0, 1.0, -0.0], // = 2 (−0.0 is 0.0)
        [0.0, 1.0, 0.0],
        [0.5, 0.0, 0.0], // on edge 0–1: (0, 6, 1) has zero area
        [9.0, 9.0, 9.0], // unused
    ];
    let f = vec![[0, 1, 2], [3, 5, 4], [0, 6, 1]];
    let m = TriangleMesh::new(v, f).unwrap();
    let c = m.cleanup();
    assert_eq!(c.welded_vertices, 2);
    assert_eq!(c.degenerate_triangles, 1);
    assert_eq!(c.flipped_triangles, 1);
    assert_eq!(c.components, 1);
    assert_eq!(c.boundary_edges, 4);
    assert_eq!(m.vertices().len(), 4);
    assert_eq!(c.unreferenced_vertices, 2); // the sliver's midpoint and (9, 9, 9)
                                            // both normals now point the same way (+z after the flip of the second triangle)
    assert_eq!(m.face_normal(0), [0.0, 0.0, 1.0]);
    assert_eq!(m.face_normal(1), [0.0, 0.0, 1.0]);
    assert!(m.vertex_normals().iter().all(|n| *n == [0.0, 0.0, 1.0]));
}

#[test]
fn slivers_keep_finite_normals_projections_and_geodesics() {
    // a fan around the origin with one triangle whose smallest angle is 1e-9 rad
    let eps = 1e-9;
    let v = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, eps, 0.0],
        [0.0, 1.0, 0.2],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, -0.2],
    ];
    let f = vec![[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5], [0, 5, 1]];
    let mesh = TriangleMesh::new(v, f).unwrap();
    assert_eq!(mesh.cleanup().degenerate_triangles, 0, "the sliver is kept");
    for n in mesh.vertex_normals() {
        assert!((norm(n) - 1.0).abs() < 1e-12, "{n:?}");
    }
    let s = MeshSurface::new(mesh).unwrap();
    let mut rng = Rng::new(1);
    let mut next = || rng.range(-1.0, 1.0);
    for _ in 0..200 {
        let z = [next() * 1.2, next() * 1e-8 + 1e-9, next() * 0.5];
        let p = s.closest_point(z);
        assert!(p.position.iter().all(|c| c.is_finite()) && (norm(&p.normal) - 1.0).abs() < 1e-12);
        let mut b = [0.0; 6];
        s.tangent_basis(&p.position, &mut b);
        assert!(b.iter().all(|c| c.is_finite()));
        let w = s.closest_point([next(), next(), 0.0]).position;
        let mut l = [0.0; 3];
        s.log(&p.position, &w, &mut l);
        assert!(l.iter().all(|c| c.is_finite()), "{l:?}");
        let mut dp = [0.0; 9];
        s.projector_derivative(&p.position, &[b[0], b[2], b[4]], &mut dp);
        assert!(dp.iter().all(|c| c.is_finite()));
    }
}

#[test]
fn boundaries_and_components_are_handled() {
    // two unit squares (each two triangles) far apart: two components with boundaries
    let mut v = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    v.extend(v.clone().iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    let f = vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
    let mesh = TriangleMesh::new(v, f).unwrap();
    assert_eq!(mesh.cleanup().components, 2);
    assert_eq!(mesh.cleanup().boundary_edges, 8);
    let s = MeshSurface::new(mesh).unwrap();
    // beyond the boundary the closest point is on the boundary edge, normal still +z
    let p = s.closest_point([0.5, -2.0, 1.0]);
    assert_eq!(p.position, [0.5, 0.0, 0.0]);
    assert_eq!(p.normal, [0.0, 0.0, 1.0]);
    // exp stops at the boundary
    let mut e = [0.0; 3];
    s.exp(&[0.5, 0.5, 0.0], &[0.0, -3.0, 0.0], &mut e);
    assert!(
        (e[1] - 0.0).abs() < 1e-15 && (e[0] - 0.5).abs() < 1e-15,
        "{e:?}"
    );
    // geodesics within a component: straight; between components: the straight distance
    let d = s.geodesic_distance([0.1, 0.1, 0.0], [0.9, 0.8, 0.0]);
    assert!((d - (0.64f64 + 0.49).sqrt()).abs() < 1e-14);
    let d = s.geodesic_distance([0.5, 0.5, 0.0], [5.5, 0.5, 0.0]);
    assert!((d - 5.0).abs() < 1e-14, "{d}");
}

#[test]
fn read_dispatches_on_the_extension_and_names_the_file() {
    let dir = std::env::temp_dir().join(format!("eells-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("t.OBJ");
    std::fs::write(&obj, TETRA_OBJ).unwrap();
    assert_eq!(TriangleMesh::read(&obj).unwrap().triangles().len(), 4);
    let ply = dir.join("t.ply");
    std::fs::write(&ply, tetra_ply(true)).unwrap();
    assert_eq!(TriangleMesh::read(&ply).unwrap().triangles().len(), 4);
    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nf 1 1 1\n").unwrap();
    let e = TriangleMesh::read(&bad).unwrap_err().to_string();
    assert!(
        e.starts_with(&bad.display().to_string()) && e.contains("degenerate"),
        "{e}"
    );
    let e = TriangleMesh::read(&dir.join("t.stl"))
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("unknown mesh format (expected a .obj or .ply file)"),
        "{e}"
    );
    let e = TriangleMesh::read(&dir.join("missing.obj"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.obj"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The real meshes the repository carries (credits in examples/data/README.md and
/// tests/data/README.md): the Stanford bunny (5k faces, open at its base), Keenan Crane's spot
/// (closed) and Lee Perry-Smith's face scan (open).
#[test]
fn the_real_meshes_load_with_their_documented_sizes_and_topology() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // (file, V, F, open) as their sources give them
    for (path, v, f, open) in [
        ("../../examples/data/bunny_5k.obj", 5108, 9999, true),
        ("tests/data/spot.obj", 2930, 5856, false),
        (
            "../../examples/data/face_leeperrysmith.obj",
            3227,
            6374,
            true,
        ),
    ] {
        let name = path.rsplit('/').next().unwrap_or(path);
        let m = TriangleMesh::read(&root.join(path)).unwrap();
        assert_eq!((m.vertices().len(), m.triangles().len()), (v, f), "{name}");
        let c = m.cleanup();
        assert_eq!(c.components, 1, "{name}");
        assert_eq!(c.boundary_edges > 0, open, "{name}");
        assert_eq!(c.flipped_triangles + c.degenerate_triangles, 0, "{name}");
        let s = MeshSurface::new(m).unwrap();
        let (lo, hi) = s.mesh().bounding_box();
        let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        let p = s.closest_point(centre);
        assert!(p.position.iter().all(|c| c.is_finite()));
    }
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    /// Replace a few bytes of a valid file (the fuzz engineer's harness goes further).
    fn mutate(mut bytes: Vec<u8>, edits: &[(usize, u8)]) -> Vec<u8> {
        for &(at, b) in edits {
            if !bytes.is_empty() {
                let i = at % bytes.len();
                bytes[i] = b;
            }
        }
        bytes
    }

    proptest! {
        #![proptest_config(crate::common::fixed_proptest(300))]

        #[test]
        fn parsers_return_errors_instead_of_panicking(
            raw in proptest::collection::vec(any::<u8>(), 0..300),
            edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..6),
        ) {
            let _ = TriangleMesh::parse_obj(&String::from_utf8_lossy(&raw));
            let _ = TriangleMesh::parse_ply(&raw);
            let mut ply = b"ply\nformat binary_little_endian 1.0\n".to_vec();
            ply.extend(&raw);
            let _ = TriangleMesh::parse_ply(&ply);
            for binary in [false, true] {
                if let Ok(m) = TriangleMesh::parse_ply(&mutate(tetra_ply(binary), &edits)) {
                    let s = MeshSurface::new(m).unwrap();
                    let p = s.closest_point([0.3, 0.2, 0.1]);
                    prop_assert!(p.position.iter().all(|c| c.is_finite()));
                }
            }
            if let Ok(m) = TriangleMesh::parse_obj(&String::from_utf8_lossy(
                &mutate(TETRA_OBJ.as_bytes().to_vec(), &edits),
            )) {
                let s = MeshSurface::new(m).unwrap();
                let a = s.closest_point([0.3, 0.2, 0.1]).position;
                let b = s.closest_point([-1.0, 2.0, 0.5]).position;
                prop_assert!(s.geodesic_distance(a, b).is_finite());
            }
        }
    }
}

#[test]
fn user_values_are_snapped_within_the_tolerance_and_rejected_beyond() {
    // bounding-box diagonal √3 of the tetrahedron; allowed distance 1e-4 · √3
    let s = MeshSurface::new(TriangleMesh::parse_obj(TETRA_OBJ).unwrap()).unwrap();
    let mut out = [0.0; 3];
    s.from_natural(&[0.2, 0.2, -1e-5], &mut out).unwrap();
    assert_eq!(out, [0.2, 0.2, 0.0]);
    let e = s.from_natural(&[0.2, 0.2, -0.01], &mut out).unwrap_err();
    assert!(
        e.starts_with("is not on the mesh surface (distance 1e-2"),
        "{e}"
    );
    let e = s.from_natural(&[0.2, f64::NAN, 0.0], &mut out).unwrap_err();
    assert_eq!(e, "component 1 is not a finite number");
}

#[test]
fn two_fans_touching_at_one_vertex_are_accepted_and_walkable() {
    // a bow tie: two triangles sharing only vertex 0 (a non-manifold vertex)
    let v = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.5, 0.0],
        [1.0, -0.5, 0.0],
        [-1.0, -0.5, 0.0],
        [-1.0, 0.5, 0.0],
    ];
    let m = TriangleMesh::new(v, vec![[0, 2, 1], [0, 4, 3]]).unwrap();
    assert_eq!(m.cleanup().components, 2); // edge-connected components
    let s = MeshSurface::new(m).unwrap();
    let d = s.geodesic_distance([0.8, 0.1, 0.0], [-0.8, 0.1, 0.0]);
    assert!(d.is_finite() && d >= 1.6 - 1e-12, "{d}");
    let mut e = [0.0; 3];
    s.exp(&[0.8, 0.0, 0.0], &[-2.0, 0.0, 0.0], &mut e);
    assert!(e.iter().all(|c| c.is_finite()), "{e:?}");
}
