//! PLY (ascii and binary little endian): `vertex` positions and `face` index lists; see
//! [`super::TriangleMesh::parse_ply`]. Every count and length is checked against the bytes
//! actually present, so a lying header cannot make the reader allocate or read past the end.

use super::MeshError;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn read_le(self, b: &[u8]) -> f64 {
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
        }
    }
}

#[derive(Debug)]
enum Property {
    Scalar(Scalar, String),
    List(Scalar, Scalar, String),
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

fn err(message: impl Into<String>) -> MeshError {
    MeshError::Ply(message.into())
}

/// Parse a whole PLY file into vertex positions and fan-triangulated faces.
pub(super) fn parse(bytes: &[u8]) -> Result<super::RawMesh, MeshError> {
    let (lines, body) = header_lines(bytes)?;
    if lines.first().map(|l| l.trim()) != Some("ply") {
        return Err(err("the file does not start with `ply`"));
    }
    let (binary, elements) = parse_header(&lines)?;
    let layout = Layout::find(&elements)?;
    let mut reader: Box<dyn ValueReader> = if binary {
        Box::new(Binary { bytes, pos: body })
    } else {
        Box::new(Ascii::new(&bytes[body..]))
    };
    read_body(reader.as_mut(), &elements, &layout)
}

/// The header's lines up to and including `end_header` (without line ends), and the offset
/// of the body that follows.
fn header_lines(bytes: &[u8]) -> Result<(Vec<String>, usize), MeshError> {
    let mut pos = 0;
    let mut lines: Vec<String> = Vec::new();
    loop {
        let Some(end) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(err("header ends before `end_header`"));
        };
        let line = String::from_utf8_lossy(&bytes[pos..pos + end])
            .trim_end_matches('\r')
            .to_string();
        pos += end + 1;
        let done = line.trim() == "end_header";
        lines.push(line);
        if done {
            return Ok((lines, pos));
        }
    }
}

/// The format (true: binary little endian) and the elements declared by the header lines
/// after the first; errors name the line.
fn parse_header(lines: &[String]) -> Result<(bool, Vec<Element>), MeshError> {
    let mut binary = None;
    let mut elements: Vec<Element> = Vec::new();
    for (k, line) in lines.iter().enumerate().skip(1) {
        let at = |m: String| err(format!("header line {}: {m}", k + 1));
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.first().copied() {
            None | Some("comment") | Some("obj_info") | Some("end_header") => {}
            Some("format") => binary = Some(parse_format(w.get(1).copied()).map_err(at)?),
            Some("element") => elements.push(parse_element(&w).map_err(at)?),
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(at("`property` before any `element`".into()));
                };
                el.properties.push(parse_property(&w).map_err(at)?);
            }
            Some(other) => return Err(at(format!("unknown header keyword {other:?}"))),
        }
    }
    let binary = binary.ok_or_else(|| err("header has no `format` line"))?;
    Ok((binary, elements))
}

/// The word after `format`: true for binary little endian, false for ascii.
fn parse_format(word: Option<&str>) -> Result<bool, String> {
    match word {
        Some("ascii") => Ok(false),
        Some("binary_little_endian") => Ok(true),
        Some("binary_big_endian") => Err("binary_big_endian PLY is not supported \
             (convert to ascii or binary_little_endian)"
            .into()),
        other => Err(format!("unknown format {other:?}")),
    }
}

/// An `element NAME COUNT` line (its properties follow on the next lines).
fn parse_element(w: &[&str]) -> Result<Element, String> {
    let (Some(name), Some(count)) = (w.get(1), w.get(2)) else {
        return Err("`element` needs a name and a count".into());
    };
    let count = count
        .parse::<usize>()
        .map_err(|_| format!("element count {count:?} is not a number"))?;
    Ok(Element {
        name: name.to_string(),
        count,
        properties: Vec::new(),
    })
}

/// A `property TYPE NAME` or `property list COUNT_TYPE ITEM_TYPE NAME` line.
fn parse_property(w: &[&str]) -> Result<Property, String> {
    let ty = |s: Option<&&str>| -> Result<Scalar, String> {
        let s = s.copied().unwrap_or("");
        Scalar::parse(s).ok_or_else(|| format!("unknown property type {s:?}"))
    };
    if w.get(1) == Some(&"list") {
        let (c, i) = (ty(w.get(2))?, ty(w.get(3))?);
        let name = w.get(4).ok_or("list property needs a name")?;
        Ok(Property::List(c, i, name.to_string()))
    } else {
        let t = ty(w.get(1))?;
        let name = w.get(2).ok_or("property needs a name")?;
        Ok(Property::Scalar(t, name.to_string()))
    }
}

/// Where the mesh is in the elements: the vertex element and its x, y, z properties, the face
/// element and its index list.
struct Layout {
    vertex: usize,
    xyz: Vec<usize>,
    face: usize,
    indices: usize,
}

impl Layout {
    fn find(elements: &[Element]) -> Result<Layout, MeshError> {
        let vertex = elements
            .iter()
            .position(|e| e.name == "vertex")
            .ok_or_else(|| err("no `vertex` element"))?;
        let face = elements
            .iter()
            .position(|e| e.name == "face")
            .ok_or_else(|| err("no `face` element"))?;
        let xyz: Vec<usize> = ["x", "y", "z"]
            .iter()
            .map(|axis| {
                elements[vertex]
                    .properties
                    .iter()
                    .position(|p| matches!(p, Property::Scalar(_, n) if n == axis))
                    .ok_or_else(|| {
                        err(format!(
                            "the vertex element has no scalar property {axis:?}"
                        ))
                    })
            })
            .collect::<Result<_, _>>()?;
        let indices = elements[face]
            .properties
            .iter()
            .position(|p| {
                matches!(p, Property::List(_, _, n) if n == "vertex_indices" || n == "vertex_index")
            })
            .ok_or_else(|| err("the face element has no `vertex_indices` list"))?;
        Ok(Layout {
            vertex,
            xyz,
            face,
            indices,
        })
    }

    /// The position of one vertex from its scalar values `row` (property index, value); NaN
    /// for a missing coordinate.
    fn position(&self, row: &[(usize, f64)]) -> [f64; 3] {
        let get = |k: usize| row.iter().find(|(pi, _)| *pi == self.xyz[k]).map(|r| r.1);
        let p = [get(0), get(1), get(2)];
        p.map(|c| c.unwrap_or(f64::NAN))
    }
}

/// Read every element's items in order, keeping the vertex positions and the faces'
/// triangles; errors name the element and the item.
fn read_body(
    reader: &mut dyn ValueReader,
    elements: &[Element],
    layout: &Layout,
) -> Result<super::RawMesh, MeshError> {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut row = Vec::new();
    for (e, el) in elements.iter().enumerate() {
        if el.properties.is_empty() {
            continue; // nothing to read, whatever the count says
        }
        for item in 0..el.count {
            let at = |m: String| err(format!("{} {item}: {m}", el.name));
            for (pi, prop) in el.properties.iter().enumerate() {
                match prop {
                    Property::Scalar(t, _) => {
                        let v = reader.next(*t).map_err(at)?;
                        if e == layout.vertex {
                            row.push((pi, v));
                        }
                    }
                    Property::List(ct, it, _) => {
                        let list = read_list(reader, *ct, *it).map_err(at)?;
                        if e == layout.face && pi == layout.indices {
                            fan_triangles(&list, &mut triangles).map_err(at)?;
                        }
                    }
                }
            }
            if e == layout.vertex {
                vertices.push(layout.position(&row));
                row.clear();
            }
        }
    }
    Ok((vertices, triangles))
}

/// One list property: its length (of type `count`), then that many values of type `item`.
fn read_list(
    reader: &mut dyn ValueReader,
    count: Scalar,
    item: Scalar,
) -> Result<Vec<f64>, String> {
    let n = reader.next(count)?;
    if !(n >= 0.0 && n.fract() == 0.0 && n < 1e9) {
        return Err(format!("list length {n} is not a count"));
    }
    let n = n as usize;
    let mut list = Vec::new();
    for _ in 0..n {
        list.push(reader.next(item)?);
    }
    Ok(list)
}

/// Append the fan triangulation (c₀, cⱼ, cⱼ₊₁) of a face with vertex indices `corners`.
fn fan_triangles(corners: &[f64], triangles: &mut Vec<[u32; 3]>) -> Result<(), String> {
    let n = corners.len();
    if n < 3 {
        return Err(format!("face needs at least 3 corners, found {n}"));
    }
    let mut c = Vec::with_capacity(n);
    for &v in corners {
        if !(v >= 0.0 && v.fract() == 0.0 && v <= u32::MAX as f64) {
            return Err(format!("vertex index {v} is not valid"));
        }
        c.push(v as u32);
    }
    for j in 1..n - 1 {
        triangles.push([c[0], c[j], c[j + 1]]);
    }
    Ok(())
}

/// The next value of a given type from the body.
trait ValueReader {
    fn next(&mut self, t: Scalar) -> Result<f64, String>;
}

struct Binary<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl ValueReader for Binary<'_> {
    fn next(&mut self, t: Scalar) -> Result<f64, String> {
        let n = t.size();
        if self.pos + n > self.bytes.len() {
            return Err("the file ends early".into());
        }
        let v = t.read_le(&self.bytes[self.pos..self.pos + n]);
        self.pos += n;
        Ok(v)
    }
}

struct Ascii<'a> {
    words: std::str::SplitAsciiWhitespace<'a>,
}

impl<'a> Ascii<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        // Non-UTF-8 bytes cannot be part of a number: keep the valid prefix, so that the
        // reader then reports "ends early" at the first value it cannot find.
        let text = match std::str::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or(""),
        };
        Ascii {
            words: text.split_ascii_whitespace(),
        }
    }
}

impl ValueReader for Ascii<'_> {
    fn next(&mut self, t: Scalar) -> Result<f64, String> {
        let w = self.words.next().ok_or("the file ends early")?;
        let v: f64 = w.parse().map_err(|_| format!("{w:?} is not a number"))?;
        let integral = !matches!(t, Scalar::F32 | Scalar::F64);
        if integral && v.fract() != 0.0 {
            return Err(format!("{w:?} is not an integer"));
        }
        Ok(v)
    }
}
