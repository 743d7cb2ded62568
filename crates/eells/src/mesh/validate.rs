//! The checks and repairs of [`super::TriangleMesh::new`] (listed in the module docs there).

use std::collections::HashMap;

use nalgebra::Vector3;

use super::MeshError;

/// What [`super::TriangleMesh::new`] repaired.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MeshCleanup {
    /// Vertices merged into an earlier vertex at exactly the same position.
    pub welded_vertices: usize,
    /// Triangles dropped because they had zero area (or repeated corners after welding).
    pub degenerate_triangles: usize,
    /// Vertices dropped because no kept triangle uses them.
    pub unreferenced_vertices: usize,
    /// Triangles whose corner order was reversed to agree with their component.
    pub flipped_triangles: usize,
    /// Number of edge-connected components.
    pub components: usize,
    /// Edges bordered by one triangle only (the mesh has holes or is open there).
    pub boundary_edges: usize,
}

/// Relative area below which a triangle counts as degenerate: |e₁ × e₂| ≤ this · |e|²_max.
const ZERO_AREA: f64 = 1e-14;

type Cleaned = (Vec<[f64; 3]>, Vec<[u32; 3]>, MeshCleanup);

/// Check the input, then repair what can be repaired (see [`MeshCleanup`]) and reject what
/// cannot (non-manifold edges, non-orientable components).
pub(super) fn clean(
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
) -> Result<Cleaned, MeshError> {
    check_input(&vertices, &triangles)?;
    let mut report = MeshCleanup::default();
    let weld = weld_duplicates(&vertices);
    report.welded_vertices = weld
        .iter()
        .enumerate()
        .filter(|(i, &w)| *i != w as usize)
        .count();
    let (mut kept, origin) = drop_degenerate(&vertices, &triangles, &weld);
    report.degenerate_triangles = triangles.len() - kept.len();
    if kept.is_empty() {
        return Err(MeshError::Empty(format!(
            "all {} triangles are degenerate (zero area)",
            triangles.len()
        )));
    }
    let edges = edge_faces(&kept);
    check_manifold_edges(&edges, &origin)?;
    report.boundary_edges = edges.values().filter(|f| f.len() == 1).count();
    let (flip, components) = orient_components(&kept, &edges, &origin)?;
    report.components = components;
    for (t, f) in kept.iter_mut().zip(&flip) {
        if *f == Some(true) {
            t.swap(1, 2);
            report.flipped_triangles += 1;
        }
    }
    let out_vertices = compact_vertices(&vertices, &mut kept);
    report.unreferenced_vertices = vertices.len() - out_vertices.len() - report.welded_vertices;
    Ok((out_vertices, kept, report))
}

/// Errors no repair can fix: nothing to mesh, too many vertices for u32 indices, a non-finite
/// coordinate, an index past the vertices.
fn check_input(vertices: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<(), MeshError> {
    if vertices.is_empty() {
        return Err(MeshError::Empty("no vertices".into()));
    }
    if triangles.is_empty() {
        return Err(MeshError::Empty("no triangles".into()));
    }
    if vertices.len() > u32::MAX as usize {
        return Err(MeshError::TooManyVertices(vertices.len()));
    }
    for (i, v) in vertices.iter().enumerate() {
        if let Some(axis) = v.iter().position(|c| !c.is_finite()) {
            return Err(MeshError::NonFiniteVertex { vertex: i, axis });
        }
    }
    for (f, t) in triangles.iter().enumerate() {
        if let Some(&index) = t.iter().find(|&&i| i as usize >= vertices.len()) {
            return Err(MeshError::IndexOutOfRange {
                face: f,
                index: index as u64,
                vertices: vertices.len(),
            });
        }
    }
    Ok(())
}

/// Each vertex's first vertex at exactly the same position (−0.0 and 0.0 are the same
/// position): itself unless it is a duplicate.
fn weld_duplicates(vertices: &[[f64; 3]]) -> Vec<u32> {
    let key = |p: &[f64; 3]| p.map(|c| if c == 0.0 { 0u64 } else { c.to_bits() });
    let mut first_at: HashMap<[u64; 3], u32> = HashMap::with_capacity(vertices.len());
    vertices
        .iter()
        .enumerate()
        .map(|(i, p)| *first_at.entry(key(p)).or_insert(i as u32))
        .collect()
}

/// The welded triangles without the degenerate ones (zero area or repeated corners), and each
/// kept triangle's input index for messages.
fn drop_degenerate(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    weld: &[u32],
) -> (Vec<[u32; 3]>, Vec<usize>) {
    let mut kept: Vec<[u32; 3]> = Vec::with_capacity(triangles.len());
    let mut origin: Vec<usize> = Vec::with_capacity(triangles.len());
    for (f, t) in triangles.iter().enumerate() {
        let t = t.map(|i| weld[i as usize]);
        let [a, b, c] = t.map(|i| Vector3::from(vertices[i as usize]));
        let (e1, e2, e3) = (b - a, c - a, c - b);
        let longest = e1.dot(&e1).max(e2.dot(&e2)).max(e3.dot(&e3));
        let repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        if !(repeated || e1.cross(&e2).norm() <= ZERO_AREA * longest) {
            kept.push(t);
            origin.push(f);
        }
    }
    (kept, origin)
}

/// Undirected edge (smaller index first) → the triangles that contain it.
type EdgeFaces = HashMap<(u32, u32), Vec<usize>>;

fn edge_faces(kept: &[[u32; 3]]) -> EdgeFaces {
    let mut edges: EdgeFaces = HashMap::with_capacity(kept.len() * 3 / 2);
    for (k, t) in kept.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(k);
        }
    }
    edges
}

/// An edge of more than two triangles is non-manifold; the error names the smallest such edge
/// and up to four of its triangles (input indices).
fn check_manifold_edges(edges: &EdgeFaces, origin: &[usize]) -> Result<(), MeshError> {
    let mut bad: Option<((u32, u32), &Vec<usize>)> = None;
    for (e, faces) in edges {
        if faces.len() > 2 && bad.is_none_or(|(b, _)| *e < b) {
            bad = Some((*e, faces));
        }
    }
    if let Some(((a, b), faces)) = bad {
        let mut list: Vec<usize> = faces.iter().map(|&k| origin[k]).collect();
        list.sort_unstable();
        list.truncate(4);
        return Err(MeshError::NonManifoldEdge {
            a: a as usize,
            b: b as usize,
            count: faces.len(),
            faces: list,
        });
    }
    Ok(())
}

/// Whether to flip each triangle so that it agrees with the first triangle of its component
/// (breadth-first over shared edges), and the number of components.
fn orient_components(
    kept: &[[u32; 3]],
    edges: &EdgeFaces,
    origin: &[usize],
) -> Result<(Vec<Option<bool>>, usize), MeshError> {
    let mut flip: Vec<Option<bool>> = vec![None; kept.len()];
    let mut components = 0;
    let directed = |t: &[u32; 3], a: u32, b: u32| -> bool {
        // whether t traverses the edge as a → b
        (0..3).any(|e| t[e] == a && t[(e + 1) % 3] == b)
    };
    for seed in 0..kept.len() {
        if flip[seed].is_some() {
            continue;
        }
        components += 1;
        flip[seed] = Some(false);
        let mut queue = vec![seed];
        while let Some(k) = queue.pop() {
            let fk = flip[k] == Some(true);
            let t = kept[k];
            for e in 0..3 {
                // the edge as k traverses it after its own flip
                let (mut a, mut b) = (t[e], t[(e + 1) % 3]);
                if fk {
                    std::mem::swap(&mut a, &mut b);
                }
                for &j in &edges[&(a.min(b), a.max(b))] {
                    if j == k {
                        continue;
                    }
                    // consistent: j traverses it as b → a
                    let need = directed(&kept[j], a, b);
                    match flip[j] {
                        None => {
                            flip[j] = Some(need);
                            queue.push(j);
                        }
                        Some(f) if f != need => {
                            return Err(MeshError::NonOrientable { face: origin[j] });
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    Ok((flip, components))
}

/// The vertices in use by `kept`, in their order, with `kept` renumbered to them.
fn compact_vertices(vertices: &[[f64; 3]], kept: &mut [[u32; 3]]) -> Vec<[f64; 3]> {
    let mut new_index = vec![u32::MAX; vertices.len()];
    for t in kept.iter() {
        for &i in t {
            new_index[i as usize] = 0;
        }
    }
    let mut out_vertices = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        if new_index[i] == 0 {
            new_index[i] = out_vertices.len() as u32;
            out_vertices.push(*v);
        }
    }
    for t in kept.iter_mut() {
        *t = t.map(|i| new_index[i as usize]);
    }
    out_vertices
}
