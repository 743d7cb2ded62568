//! The invariants the fuzz targets check, one function per parser. Shared by the fuzz targets
//! (`fuzz/fuzz_targets/*.rs`) and the stable regression tests
//! (`crates/eells-cli/tests/fuzz_regressions.rs`, which includes this file by path), so this
//! file uses only what eells-cli's tests can use: `eells`, `eells_cli`, `image`, `serde_json`.
//!
//! Beyond "no panic": every error is one non-empty line naming the input; what parses is
//! what the parser promises (values finite, inside the domain, on the manifold, sorted …);
//! where a writer exists, write → read gives back the same thing.

use eells_cli::commands::{colorize, ik, keys_csv, markers_csv};
use eells_cli::container::Compressed;
use eells_cli::problem_file;
use eells_cli::result_file::ResultFile;

/// Grids up to this many nodes are also fitted by [`problem_json`] with `fit = true`.
pub const FIT_NODES: usize = 400;
/// Newton iterations allowed in those fits (keeps one execution in milliseconds).
pub const FIT_ITERATIONS: usize = 25;

/// Longest error message accepted: a field path, a short explanation and a few short
/// numbers or quoted pieces of input (the CLI cuts echoed input to 40 characters and prints
/// extreme numbers in exponent form).
pub const MAX_ERROR_CHARS: usize = 300;

/// An error message: one short line, not empty.
fn one_line(what: &str, message: &str) {
    assert!(!message.is_empty(), "{what}: empty error message");
    assert!(
        message.chars().count() <= MAX_ERROR_CHARS,
        "{what}: error message of {} characters: {message:?}",
        message.chars().count()
    );
    assert!(
        !message.contains(['\n', '\r']),
        "{what}: error message has a line break: {message:?}"
    );
}

/// `eells fit`'s problem parser on arbitrary bytes; with `fit`, small problems are solved
/// too (with few iterations): the result must be finite and on the manifold, or a typed error.
pub fn problem_json(data: &[u8], fit: bool) {
    let file = match problem_file::parse_str(data, "p.json") {
        Ok(f) => f,
        Err(e) => return one_line("problem parse error", &e.to_string()),
    };
    let grid = file.problem.grid();
    for (i, x) in file.eval.iter().enumerate() {
        assert!(
            grid.locate(x).is_ok(),
            "eval[{i}] = {x:?} accepted but outside the domain"
        );
    }
    let samples = serde_json::from_slice::<serde_json::Value>(data)
        .ok()
        .and_then(|v| v["data"].as_array().map(Vec::len))
        .unwrap_or(0);
    let size = grid.len() * file.problem.manifold().ambient_dim();
    // a grid chosen from the data can be as fine as memory allows: not fitted here
    let small = grid.len() <= FIT_NODES && size <= 4 * FIT_NODES && !file.grid_from_data;
    if !fit || !small || samples > 64 {
        return;
    }
    let mut options = file.options;
    options.max_iterations = options.max_iterations.min(FIT_ITERATIONS);
    let spline = match file.problem.options(options).fit() {
        Ok(s) => s,
        Err(e) => return one_line("fit error", &e.to_string()),
    };
    let m = spline.manifold();
    let p = m.ambient_dim();
    let r = spline.report();
    // A finished solve reports finite numbers (a NaN would have to be a typed error instead).
    assert!(
        r.energy.is_finite() && r.misfit.is_finite(),
        "energy {} misfit {}",
        r.energy,
        r.misfit
    );
    for (k, z) in spline.grid_values().chunks(p).enumerate() {
        assert!(z.iter().all(|v| v.is_finite()), "node {k}: {z:?}");
        // 1e-8: projection onto N is exact to rounding (≈1e-15 relative); the slack covers
        // values of size up to ~1e6 on Euclidean factors, which are not projected at all.
        let d = m.distance_from(z);
        assert!(d <= 1e-8, "node {k} is {d:e} off {}", m.name());
    }
    for (i, x) in file.eval.iter().take(16).enumerate() {
        let y = spline
            .eval(x)
            .unwrap_or_else(|e| panic!("eval[{i}] was accepted by the parser, then: {e}"));
        assert!(y.iter().all(|v| v.is_finite()), "eval[{i}] = {y:?}");
    }
}

/// The keyframe CSV readers: byte 0 picks rotations / S² and open / closed, the rest is the
/// file's text.
pub fn keys_csv(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return; // the CLI reads files with read_to_string: not UTF-8 is an I/O error
    };
    let closed = mode & 1 == 1;
    let tolerance = eells::InputTolerance::strict(mode & 4 == 4);
    let times: Vec<f64> = if mode & 2 == 0 {
        match keys_csv::parse_rotation_keys(text, "k.csv", closed, tolerance) {
            Ok((keys, input)) => {
                assert!(input.largest_deviation <= tolerance.bound(), "{input:?}");
                for (t, q, w) in &keys {
                    let n = q.quaternion().norm();
                    assert!((n - 1.0).abs() < 1e-12, "t = {t}: |q| = {n}");
                    assert!(w.is_finite() && *w >= 0.0, "t = {t}: w = {w}");
                }
                keys.iter().map(|k| k.0).collect()
            }
            Err(e) => return error_names(&e.to_string(), "k.csv"),
        }
    } else {
        match keys_csv::parse_sphere_keys(text, "k.csv", closed, tolerance) {
            Ok((keys, input)) => {
                assert!(input.largest_deviation <= tolerance.bound(), "{input:?}");
                for (t, y, w) in &keys {
                    assert!(
                        (y.norm() - 1.0).abs() < 1e-12,
                        "t = {t}: |y| = {}",
                        y.norm()
                    );
                    assert!(w.is_finite() && *w >= 0.0, "t = {t}: w = {w}");
                }
                keys.iter().map(|k| k.0).collect()
            }
            Err(e) => return error_names(&e.to_string(), "k.csv"),
        }
    };
    assert!(times.len() >= 2, "{} keys accepted", times.len());
    assert!(times.iter().all(|t| t.is_finite()));
    assert!(
        times.windows(2).all(|w| w[0] < w[1]),
        "times not strictly increasing: {times:?}"
    );
    if closed {
        assert!(times.iter().all(|t| (0.0..1.0).contains(t)), "{times:?}");
    }
}

/// An error message that is one line and starts with the file name.
fn error_names(message: &str, name: &str) {
    one_line(name, message);
    assert!(
        message.starts_with(name),
        "error does not name the file {name}: {message:?}"
    );
}

/// `eells ik --trajectory` / `--postures` readers (the default arm): byte 0 picks which.
pub fn ik_csv(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let arm = eells_apps::robotics::PlanarChain::pa10_planar();
    let options = eells_apps::robotics::posture::PostureOptions::for_chain(&arm);
    let inside = |p: [f64; 2]| {
        p.iter().all(|v| v.is_finite())
            && (options.lo[0]..=options.hi[0]).contains(&p[0])
            && (options.lo[1]..=options.hi[1]).contains(&p[1])
            && arm.reachable(p)
    };
    if mode & 1 == 0 {
        match ik::parse_trajectory(text, "t.csv", &arm, &options) {
            Ok(path) => {
                assert!(path.len() >= 2);
                assert!(path.iter().all(|&p| inside(p)), "{path:?}");
            }
            Err(e) => error_names(&e.to_string(), "t.csv"),
        }
    } else {
        match ik::parse_postures(text, "p.csv", &arm, &options) {
            Ok(examples) => {
                assert!(!examples.is_empty());
                for e in &examples {
                    assert!(inside(e.x), "{:?}", e.x);
                    assert_eq!(e.q.len(), arm.joints());
                    assert!(e.q.iter().all(|v| v.is_finite()));
                }
            }
            Err(e) => error_names(&e.to_string(), "p.csv"),
        }
    }
}

/// A hue hint must lie on the image and have a hue in [0, 1).
fn check_hint(h: &eells_cli::hue::HueSample, width: usize, height: usize) {
    assert!(
        (0.0..=width as f64 - 1.0).contains(&h.x) && (0.0..=height as f64 - 1.0).contains(&h.y),
        "hint at ({}, {}) outside {width}×{height}",
        h.x,
        h.y
    );
    assert!((0.0..1.0).contains(&h.hue), "hue {} outside [0, 1)", h.hue);
    assert!(
        (0.0..=1.0).contains(&h.saturation) && (0.0..=1.0).contains(&h.value),
        "saturation {} or value {} outside [0, 1]",
        h.saturation,
        h.value
    );
}

/// `eells colorize`'s hint CSV: bytes 0 and 1 are the image width and height, the rest is
/// the text.
pub fn hints_csv(data: &[u8]) {
    let [w, h, rest @ ..] = data else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let (width, height) = (*w as usize, *h as usize);
    match colorize::parse_hints_csv(text, "h.csv", width, height) {
        Ok(hints) => hints.iter().for_each(|h| check_hint(h, width, height)),
        Err(e) => error_names(&e.to_string(), "h.csv"),
    }
}

/// `eells colorize`'s hint image: any bytes the image crate decodes (with its default
/// memory limits, as `read_image` uses), against a grey image of the same size and of one
/// pixel more in width.
pub fn hint_png(data: &[u8]) {
    let Ok(reader) = image::ImageReader::new(std::io::Cursor::new(data)).with_guessed_format()
    else {
        return;
    };
    let Ok(img) = reader.decode() else {
        return;
    };
    let (width, height) = (img.width() as usize, img.height() as usize);
    match colorize::hints_from_image(&img, "h.png", width, height) {
        Ok(hints) => hints.iter().for_each(|h| check_hint(h, width, height)),
        Err(e) => error_names(&e.to_string(), "h.png"),
    }
    let e = colorize::hints_from_image(&img, "h.png", width + 1, height)
        .expect_err("a hint image of another size is refused");
    error_names(&e.to_string(), "h.png");
}

/// With the checksums (and, if they do not add up, the section lengths) of a container
/// header made consistent, so that the fuzzer reaches the section decoders.
pub fn fix_container(bytes: &mut [u8]) {
    use eells_cli::container::HEADER;
    if bytes.len() < HEADER || &bytes[..8] != eells_cli::container::MAGIC {
        return;
    }
    let rest = (bytes.len() - HEADER) as u64;
    let u32_at = |b: &[u8], o: usize| u32::from_le_bytes(b[o..o + 4].try_into().unwrap());
    let (a, b) = (u32_at(bytes, 32) as u64, u32_at(bytes, 36) as u64);
    if a + b != rest {
        let a = a.min(rest);
        bytes[32..36].copy_from_slice(&(a as u32).to_le_bytes());
        bytes[36..40].copy_from_slice(&((rest - a) as u32).to_le_bytes());
    }
    bytes[8..10].copy_from_slice(&eells_cli::container::VERSION.to_le_bytes());
    let a = u32_at(bytes, 32) as usize;
    let sv = crc32(&bytes[HEADER..HEADER + a]);
    let hue = crc32(&bytes[HEADER + a..]);
    bytes[40..44].copy_from_slice(&sv.to_le_bytes());
    bytes[44..48].copy_from_slice(&hue.to_le_bytes());
    let header = crc32(&bytes[..48]);
    bytes[48..52].copy_from_slice(&header.to_le_bytes());
}

/// CRC-32 (IEEE), bitwise: an independent implementation of the container's checksum.
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// The `.eells` container decoder: byte 0 odd means "fix the checksums first" (see
/// [`fix_container`]). What decodes must be consistent and survive encode → decode.
pub fn container_decode(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut bytes = rest.to_vec();
    if mode & 1 == 1 {
        fix_container(&mut bytes);
    }
    match Compressed::decode(&bytes) {
        Ok(c) => container_consistent(&c),
        Err(e) => one_line("container error", &e),
    }
}

/// A decoded container is consistent, and encode → decode gives it back.
pub fn container_consistent(c: &Compressed) {
    let pixels = c.width * c.height;
    assert!(pixels > 0);
    assert_eq!(c.v.len(), pixels);
    assert_eq!(c.s.len(), pixels);
    assert_eq!(c.index.len(), c.hue.len());
    assert!(!c.index.is_empty());
    assert!(
        c.index.windows(2).all(|w| w[0] < w[1]),
        "indices not ascending"
    );
    assert!(c.index.iter().all(|&k| (k as usize) < pixels));
    container_round_trip(c);
}

/// encode → decode is the identity.
pub fn container_round_trip(c: &Compressed) {
    let bytes = c.encode();
    let back = Compressed::decode(&bytes).unwrap_or_else(|e| panic!("own encoding refused: {e}"));
    assert_eq!(&back, c, "encode → decode changed the content");
}

/// RESULT.json: the text is JSON and gives back every field exactly (non-finite numbers as
/// `null`).
pub fn result_json(r: &ResultFile) {
    let text = r.to_json();
    let v: serde_json::Value = serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("RESULT.json is not JSON ({e}): {text}"));
    let same = |json: &serde_json::Value, x: f64, what: &str| {
        if x.is_finite() {
            assert_eq!(json.as_f64(), Some(x), "{what}: {json} written for {x:e}");
        } else {
            assert!(json.is_null(), "{what}: {json} written for {x}");
        }
    };
    same(&v["energy"], r.energy, "energy");
    same(&v["misfit"], r.misfit, "misfit");
    same(&v["gradient_norm"], r.gradient_norm, "gradient_norm");
    same(&v["seconds"], r.seconds, "seconds");
    assert_eq!(v["iterations"].as_u64(), Some(r.iterations as u64));
    assert_eq!(
        v["free_iterations"].as_u64(),
        Some(r.free_iterations as u64)
    );
    assert_eq!(
        v["coarse_iterations"].as_u64(),
        Some(r.coarse_iterations as u64)
    );
    assert_eq!(v["converged"].as_bool(), Some(r.converged));
    assert_eq!(v["stop"].as_str(), Some(r.stop));
    same(
        &v["input"]["largest_deviation"],
        r.input.largest_deviation,
        "input.largest_deviation",
    );
    let rows = |json: &serde_json::Value, rows: &[Vec<f64>], what: &str| {
        let a = json.as_array().expect("a list");
        assert_eq!(a.len(), rows.len(), "{what}: number of rows");
        for (i, (j, row)) in a.iter().zip(rows).enumerate() {
            let j = j.as_array().expect("a row");
            assert_eq!(j.len(), row.len(), "{what}[{i}]: length");
            for (x, &y) in j.iter().zip(row) {
                same(x, y, &format!("{what}[{i}]"));
            }
        }
    };
    rows(&v["eval"], &r.eval, "eval");
    same(
        &v["smoothing"]["lambda"],
        r.smoothing.lambda,
        "smoothing.lambda",
    );
    same(
        &v["smoothing"]["weight"],
        r.smoothing.weight,
        "smoothing.weight",
    );
    let points: Vec<usize> = v["grid"]["points"]
        .as_array()
        .expect("grid.points")
        .iter()
        .map(|n| n.as_u64().expect("a count") as usize)
        .collect();
    assert_eq!(points, r.grid_report.points);
    let warnings: Vec<&str> = v["warnings"]
        .as_array()
        .expect("warnings")
        .iter()
        .map(|w| w.as_str().expect("a string"))
        .collect();
    assert_eq!(warnings, r.warnings);
    match &r.grid {
        None => assert!(v["grid"].get("values").is_none()),
        Some(g) => {
            let shape: Vec<usize> = v["grid"]["shape"]
                .as_array()
                .expect("shape")
                .iter()
                .map(|n| n.as_u64().expect("a count") as usize)
                .collect();
            assert_eq!(shape, g.shape);
            rows(&v["grid"]["values"], &g.values, "grid.values");
        }
    }
}

/// A validated mesh is what [`eells::mesh::TriangleMesh::new`] promises, cleaning it again
/// changes nothing, and writing it as OBJ and reading that back gives the same mesh.
fn mesh_consistent(m: &eells::mesh::TriangleMesh) {
    let (v, t) = (m.vertices(), m.triangles());
    assert!(!v.is_empty() && !t.is_empty());
    assert!(v.iter().flatten().all(|c| c.is_finite()));
    let mut used = vec![false; v.len()];
    for (f, tri) in t.iter().enumerate() {
        assert!(
            tri.iter().all(|&i| (i as usize) < v.len()),
            "face {f}: {tri:?}"
        );
        assert!(
            tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2],
            "face {f} repeats a corner: {tri:?}"
        );
        tri.iter().for_each(|&i| used[i as usize] = true);
    }
    assert!(used.iter().all(|&u| u), "an unreferenced vertex was kept");
    for (i, n) in m.vertex_normals().iter().enumerate() {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        // normals are normalised sums of face normals; 1e-9 is far above rounding
        assert!(
            n.iter().all(|c| c.is_finite()) && (len - 1.0).abs() < 1e-9,
            "vertex {i}: normal {n:?}"
        );
    }
    let again = eells::mesh::TriangleMesh::new(v.to_vec(), t.to_vec())
        .unwrap_or_else(|e| panic!("a cleaned mesh is refused when cleaned again: {e}"));
    assert_eq!(again.vertices(), v, "cleaning twice moved vertices");
    assert_eq!(again.triangles(), t, "cleaning twice changed triangles");
    let c = again.cleanup();
    assert_eq!(
        (
            c.welded_vertices,
            c.degenerate_triangles,
            c.unreferenced_vertices,
            c.flipped_triangles
        ),
        (0, 0, 0, 0),
        "cleaning twice repaired again: {c:?}"
    );
    // {:?} prints the shortest decimal that parses back to the same f64
    let mut obj = String::new();
    for p in v {
        obj += &format!("v {:?} {:?} {:?}\n", p[0], p[1], p[2]);
    }
    for tri in t {
        obj += &format!("f {} {} {}\n", tri[0] + 1, tri[1] + 1, tri[2] + 1);
    }
    let back = eells::mesh::TriangleMesh::parse_obj(&obj)
        .unwrap_or_else(|e| panic!("own OBJ refused: {e}"));
    assert_eq!(back.vertices(), v, "OBJ round trip moved vertices");
    assert_eq!(back.triangles(), t, "OBJ round trip changed triangles");
}

/// The OBJ reader on arbitrary text (invalid UTF-8 is replaced, as `TriangleMesh::read` does).
pub fn mesh_obj(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match eells::mesh::TriangleMesh::parse_obj(&text) {
        Ok(m) => mesh_consistent(&m),
        Err(e) => one_line("OBJ error", &e.to_string()),
    }
}

/// The PLY reader (ASCII and binary little-endian) on arbitrary bytes.
pub fn mesh_ply(data: &[u8]) {
    match eells::mesh::TriangleMesh::parse_ply(data) {
        Ok(m) => mesh_consistent(&m),
        Err(e) => one_line("PLY error", &e.to_string()),
    }
}

/// `eells map-surface`'s marker CSV reader: what parses is at least one marker, (u, v) in
/// [0, 1]², finite targets, distinct (u, v), names without commas, lines increasing.
pub fn markers_csv(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return; // the CLI rejects non-UTF-8 before parsing
    };
    match markers_csv::parse_markers(text, "m.csv") {
        Ok(markers) => {
            assert!(!markers.is_empty(), "no markers accepted");
            for (i, m) in markers.iter().enumerate() {
                for c in m.uv {
                    assert!((0.0..=1.0).contains(&c), "line {}: uv {:?}", m.line, m.uv);
                }
                assert!(m.target.iter().all(|c| c.is_finite()), "line {}", m.line);
                assert!(!m.name.contains(','), "line {}: name {:?}", m.line, m.name);
                if i > 0 {
                    assert!(m.line > markers[i - 1].line, "line order");
                }
                for n in &markers[..i] {
                    assert!(n.uv != m.uv, "lines {} and {}: same (u, v)", n.line, m.line);
                }
            }
        }
        Err(e) => error_names(&e.to_string(), "m.csv"),
    }
}
