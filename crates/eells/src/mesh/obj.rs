//! Wavefront OBJ: positions (`v`) and faces (`f`); see [`super::TriangleMesh::parse_obj`].

use super::MeshError;

/// Positions and fan-triangulated faces, indices checked against the vertices read so far.
pub(super) fn parse(text: &str) -> Result<super::RawMesh, MeshError> {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let err = |message: String| MeshError::Obj { line, message };
        let content = raw.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        let Some(tag) = words.next() else { continue };
        match tag {
            "v" => {
                let mut p = [0.0; 3];
                for (axis, c) in p.iter_mut().enumerate() {
                    let w = words
                        .next()
                        .ok_or_else(|| err(format!("vertex needs 3 coordinates, found {axis}")))?;
                    *c = w
                        .parse::<f64>()
                        .map_err(|_| err(format!("vertex coordinate {w:?} is not a number")))?;
                    if !c.is_finite() {
                        return Err(err(format!(
                            "vertex coordinate {w:?} is not a finite number"
                        )));
                    }
                }
                // an optional w (or vertex colour) may follow: ignored
                if vertices.len() >= u32::MAX as usize {
                    return Err(err("too many vertices".into()));
                }
                vertices.push(p);
            }
            "f" => {
                let mut corners: Vec<u32> = Vec::new();
                for w in words {
                    let first = w.split('/').next().unwrap_or("");
                    let i: i64 = first.parse().map_err(|_| {
                        err(format!("face corner {w:?} does not start with an integer"))
                    })?;
                    let n = vertices.len() as i64;
                    let index = if i > 0 {
                        i - 1
                    } else if i < 0 {
                        n + i
                    } else {
                        return Err(err("face index 0 (OBJ indices start at 1)".into()));
                    };
                    if index < 0 || index >= n {
                        return Err(err(format!(
                            "face index {i} out of range ({n} vertices defined so far)"
                        )));
                    }
                    corners.push(index as u32);
                }
                if corners.len() < 3 {
                    return Err(err(format!(
                        "face needs at least 3 corners, found {}",
                        corners.len()
                    )));
                }
                for j in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[j], corners[j + 1]]);
                }
            }
            "l" | "p" => {
                return Err(err(format!(
                    "{tag:?} elements (lines, points) are not surfaces; only triangles and \
                     polygons are supported"
                )))
            }
            // texture coordinates, normals, groups, smoothing, materials: not needed
            _ => {}
        }
    }
    if vertices.is_empty() {
        return Err(MeshError::Empty("no `v` lines".into()));
    }
    if triangles.is_empty() {
        return Err(MeshError::Empty("no `f` lines".into()));
    }
    Ok((vertices, triangles))
}
