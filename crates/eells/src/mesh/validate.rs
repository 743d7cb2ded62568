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

pub(super) fn clean(
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[u32; 3]>,
) -> Result<Cleaned, MeshError> {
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
    let mut report = MeshCleanup::default();

    // Weld exact duplicates (−0.0 and 0.0 are the same position).
    let key = |p: &[f64; 3]| p.map(|c| if c == 0.0 { 0u64 } else { c.to_bits() });
    let mut first_at: HashMap<[u64; 3], u32> = HashMap::with_capacity(vertices.len());
    let weld: Vec<u32> = vertices
        .iter()
        .enumerate()
        .map(|(i, p)| *first_at.entry(key(p)).or_insert(i as u32))
        .collect();
    report.welded_vertices = weld
        .iter()
        .enumerate()
        .filter(|(i, &w)| *i != w as usize)
        .count();

    // Drop degenerate triangles; remember each kept triangle's input index for messages.
    let mut kept: Vec<[u32; 3]> = Vec::with_capacity(triangles.len());
    let mut origin: Vec<usize> = Vec::with_capacity(triangles.len());
    for (f, t) in triangles.iter().enumerate() {
        let t = t.map(|i| weld[i as usize]);
        let [a, b, c] = t.map(|i| Vector3::from(vertices[i as usize]));
        let (e1, e2, e3) = (b - a, c - a, c - b);
        let longest = e1.dot(&e1).max(e2.dot(&e2)).max(e3.dot(&e3));
        let repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        if repeated || e1.cross(&e2).norm() <= ZERO_AREA * longest {
            report.degenerate_triangles += 1;
        } else {
            kept.push(t);
            origin.push(f);
        }
    }
    if kept.is_empty() {
        return Err(MeshError::Empty(format!(
            "all {} triangles are degenerate (zero area)",
            triangles.len()
        )));
    }

    // Edge → incident triangles; more than two is non-manifold.
    let mut edges: HashMap<(u32, u32), Vec<usize>> = HashMap::with_capacity(kept.len() * 3 / 2);
    for (k, t) in kept.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(k);
        }
    }
    let mut bad: Option<((u32, u32), &Vec<usize>)> = None;
    for (e, faces) in &edges {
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
    report.boundary_edges = edges.values().filter(|f| f.len() == 1).count();

    // Orient each component like its first triangle (breadth-first over shared edges).
    let mut flip: Vec<Option<bool>> = vec![None; kept.len()];
    let directed = |t: &[u32; 3], a: u32, b: u32| -> bool {
        // whether t traverses the edge as a → b
        (0..3).any(|e| t[e] == a && t[(e + 1) % 3] == b)
    };
    for seed in 0..kept.len() {
        if flip[seed].is_some() {
            continue;
        }
        report.components += 1;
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
    for (t, f) in kept.iter_mut().zip(&flip) {
        if *f == Some(true) {
            t.swap(1, 2);
            report.flipped_triangles += 1;
        }
    }

    // Compact the vertices to those in use, keeping their order.
    let mut new_index = vec![u32::MAX; vertices.len()];
    for t in &kept {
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
    report.unreferenced_vertices = vertices.len() - out_vertices.len() - report.welded_vertices;
    for t in &mut kept {
        *t = t.map(|i| new_index[i as usize]);
    }
    Ok((out_vertices, kept, report))
}
