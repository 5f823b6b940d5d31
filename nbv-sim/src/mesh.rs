//! Triangle meshes for scene objects: a small Wavefront OBJ reader and a PLY
//! reader (ASCII and binary), enough for static scene geometry.
//!
//! OBJ: `v x y z` and `f a b c ...` lines (indices 1-based, negative =
//! relative, `a/b/c` forms accepted, polygons fanned into triangles); every
//! other statement is ignored. PLY: a `vertex` element with `x y z`
//! properties and a `face` element with a vertex-index list; other elements
//! and properties are skipped.

use nalgebra::Point3;
use std::path::{Path, PathBuf};

/// A triangle mesh in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    /// The file it was read from.
    pub path: PathBuf,
    /// Vertices, metres.
    pub vertices: Vec<Point3<f64>>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// Vertices and triangles read from a mesh file.
pub type MeshData = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// A mesh-reading error: the 1-based line (0 when not line-related) and a message.
pub type MeshError = (usize, String);

/// Reads an `.obj` or `.ply` file.
pub fn load_mesh(path: &Path) -> Result<TriangleMesh, MeshError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let bytes = std::fs::read(path).map_err(|e| (0, format!("cannot read the file: {e}")))?;
    let (vertices, triangles) = match ext.as_str() {
        "obj" => {
            let text =
                std::str::from_utf8(&bytes).map_err(|e| (0, format!("not UTF-8 text: {e}")))?;
            parse_obj(text)?
        }
        "ply" => parse_ply(&bytes)?,
        other => {
            return Err((
                0,
                format!("unknown mesh format '.{other}' (use .obj or .ply)"),
            ))
        }
    };
    if triangles.is_empty() {
        return Err((0, "the mesh has no triangles".into()));
    }
    Ok(TriangleMesh {
        path: path.to_path_buf(),
        vertices,
        triangles,
    })
}

/// Parses Wavefront OBJ text into vertices and triangles.
pub fn parse_obj(text: &str) -> Result<MeshData, MeshError> {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut poly: Vec<u32> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let mut c = [0.0f64; 3];
                for (k, slot) in c.iter_mut().enumerate() {
                    let tok = it
                        .next()
                        .ok_or((line_no, format!("vertex needs 3 coordinates, got {k}")))?;
                    *slot = tok
                        .parse::<f64>()
                        .map_err(|_| (line_no, format!("bad vertex coordinate '{tok}'")))?;
                    if !slot.is_finite() {
                        return Err((
                            line_no,
                            format!("vertex coordinate must be finite, got {tok}"),
                        ));
                    }
                }
                vertices.push(Point3::from(c));
            }
            Some("f") => {
                poly.clear();
                for tok in it {
                    let first = tok.split('/').next().unwrap_or("");
                    let idx: i64 = first
                        .parse()
                        .map_err(|_| (line_no, format!("bad face index '{tok}'")))?;
                    let n = vertices.len() as i64;
                    let resolved = if idx > 0 { idx - 1 } else { n + idx };
                    if idx == 0 || resolved < 0 || resolved >= n {
                        return Err((
                            line_no,
                            format!("face index {idx} out of range (1..={n} defined so far)"),
                        ));
                    }
                    poly.push(resolved as u32);
                }
                if poly.len() < 3 {
                    return Err((
                        line_no,
                        format!("a face needs at least 3 vertices, got {}", poly.len()),
                    ));
                }
                for k in 1..poly.len() - 1 {
                    triangles.push([poly[0], poly[k], poly[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok((vertices, triangles))
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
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
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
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
}

#[derive(Debug)]
enum Prop {
    Scalar(String, Scalar),
    List(String, Scalar, Scalar),
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Prop>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Format {
    Ascii,
    Le,
    Be,
}

/// Parses a PLY file (ascii, binary_little_endian or binary_big_endian).
pub fn parse_ply(bytes: &[u8]) -> Result<MeshData, MeshError> {
    // Header.
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let next_line = |pos: &mut usize| -> Option<String> {
        if *pos >= bytes.len() {
            return None;
        }
        let end = bytes[*pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map(|e| *pos + e)
            .unwrap_or(bytes.len());
        let s = String::from_utf8_lossy(&bytes[*pos..end])
            .trim()
            .to_string();
        *pos = (end + 1).min(bytes.len());
        Some(s)
    };
    let first = next_line(&mut pos).ok_or((1, "empty file".to_string()))?;
    line_no += 1;
    if first != "ply" {
        return Err((1, "not a PLY file (first line must be 'ply')".into()));
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let l = next_line(&mut pos).ok_or((line_no, "header has no 'end_header'".to_string()))?;
        line_no += 1;
        let toks: Vec<&str> = l.split_whitespace().collect();
        match toks.first().copied() {
            Some("format") => {
                format = Some(match toks.get(1).copied() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::Le,
                    Some("binary_big_endian") => Format::Be,
                    other => return Err((line_no, format!("unknown PLY format {other:?}"))),
                });
            }
            Some("element") => {
                let name = toks
                    .get(1)
                    .ok_or((line_no, "element without a name".to_string()))?;
                let count = toks
                    .get(2)
                    .and_then(|c| c.parse().ok())
                    .ok_or((line_no, "element without a valid count".to_string()))?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let el = elements
                    .last_mut()
                    .ok_or((line_no, "property before any element".to_string()))?;
                let bad = || (line_no, format!("bad property line '{l}'"));
                if toks.get(1) == Some(&"list") {
                    let c = toks.get(2).and_then(|t| Scalar::parse(t)).ok_or_else(bad)?;
                    let v = toks.get(3).and_then(|t| Scalar::parse(t)).ok_or_else(bad)?;
                    let n = toks.get(4).ok_or_else(bad)?;
                    el.props.push(Prop::List(n.to_string(), c, v));
                } else {
                    let t = toks.get(1).and_then(|t| Scalar::parse(t)).ok_or_else(bad)?;
                    let n = toks.get(2).ok_or_else(bad)?;
                    el.props.push(Prop::Scalar(n.to_string(), t));
                }
            }
            Some("end_header") => break,
            _ => {}
        }
    }
    let format = format.ok_or((line_no, "header has no 'format' line".to_string()))?;
    let mut reader = Reader {
        bytes,
        pos,
        format,
        line: line_no + 1,
        tokens: Vec::new(),
    };
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut poly: Vec<u32> = Vec::new();
    for el in &elements {
        let is_vertex = el.name == "vertex";
        let is_face = el.name == "face";
        let idx = |n: &str| {
            el.props
                .iter()
                .position(|p| matches!(p, Prop::Scalar(name, _) if name == n))
        };
        let (xi, yi, zi) = (idx("x"), idx("y"), idx("z"));
        if is_vertex && (xi.is_none() || yi.is_none() || zi.is_none()) {
            return Err((0, "vertex element lacks x, y or z".into()));
        }
        for _ in 0..el.count {
            reader.start_record()?;
            let mut xyz = [0.0f64; 3];
            for (k, p) in el.props.iter().enumerate() {
                match p {
                    Prop::Scalar(_, t) => {
                        let v = reader.scalar(*t)?;
                        if is_vertex {
                            if Some(k) == xi {
                                xyz[0] = v;
                            } else if Some(k) == yi {
                                xyz[1] = v;
                            } else if Some(k) == zi {
                                xyz[2] = v;
                            }
                        }
                    }
                    Prop::List(name, ct, vt) => {
                        let n = reader.scalar(*ct)?;
                        if !(0.0..=1e6).contains(&n) {
                            return Err((reader.line, format!("bad list length {n}")));
                        }
                        let take = is_face && (name == "vertex_indices" || name == "vertex_index");
                        poly.clear();
                        for _ in 0..n as usize {
                            let v = reader.scalar(*vt)?;
                            if take {
                                poly.push(v as u32);
                            }
                        }
                        if take {
                            if poly.len() < 3 {
                                return Err((
                                    reader.line,
                                    format!("a face needs at least 3 vertices, got {}", poly.len()),
                                ));
                            }
                            for k in 1..poly.len() - 1 {
                                triangles.push([poly[0], poly[k], poly[k + 1]]);
                            }
                        }
                    }
                }
            }
            if is_vertex {
                if xyz.iter().any(|v| !v.is_finite()) {
                    return Err((reader.line, "vertex coordinate must be finite".into()));
                }
                vertices.push(Point3::from(xyz));
            }
            reader.end_record();
        }
    }
    let n = vertices.len() as u32;
    if let Some(bad) = triangles.iter().flatten().find(|&&i| i >= n) {
        return Err((0, format!("face index {bad} out of range ({n} vertices)")));
    }
    Ok((vertices, triangles))
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    format: Format,
    line: usize,
    tokens: Vec<String>,
}

impl Reader<'_> {
    fn start_record(&mut self) -> Result<(), MeshError> {
        if self.format != Format::Ascii {
            return Ok(());
        }
        loop {
            if self.pos >= self.bytes.len() {
                return Err((self.line, "unexpected end of file".into()));
            }
            let end = self.bytes[self.pos..]
                .iter()
                .position(|&b| b == b'\n')
                .map(|e| self.pos + e)
                .unwrap_or(self.bytes.len());
            let s = String::from_utf8_lossy(&self.bytes[self.pos..end]).to_string();
            self.pos = (end + 1).min(self.bytes.len());
            let toks: Vec<String> = s.split_whitespace().rev().map(str::to_string).collect();
            if toks.is_empty() {
                self.line += 1;
                continue;
            }
            self.tokens = toks;
            return Ok(());
        }
    }

    fn end_record(&mut self) {
        if self.format == Format::Ascii {
            self.line += 1;
        }
    }

    fn scalar(&mut self, t: Scalar) -> Result<f64, MeshError> {
        if self.format == Format::Ascii {
            let tok = self
                .tokens
                .pop()
                .ok_or((self.line, "too few values on the line".to_string()))?;
            return tok
                .parse::<f64>()
                .map_err(|_| (self.line, format!("bad number '{tok}'")));
        }
        let n = t.size();
        if self.pos + n > self.bytes.len() {
            return Err((0, "unexpected end of binary data".into()));
        }
        let mut buf = [0u8; 8];
        buf[..n].copy_from_slice(&self.bytes[self.pos..self.pos + n]);
        self.pos += n;
        if self.format == Format::Be {
            buf[..n].reverse();
        }
        Ok(match t {
            Scalar::I8 => buf[0] as i8 as f64,
            Scalar::U8 => buf[0] as f64,
            Scalar::I16 => i16::from_le_bytes([buf[0], buf[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([buf[0], buf[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(buf),
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn obj_quads_are_fanned_and_negative_indices_resolve() {
        let (v, t) =
            parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1/1 2//2 3 4\nf -4 -3 -2\n")
                .unwrap();
        assert_eq!(v.len(), 4);
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
    }

    #[test]
    fn obj_errors_name_the_line() {
        assert_eq!(parse_obj("v 0 0 0\nv 1 0\n").unwrap_err().0, 2);
        assert_eq!(parse_obj("v 0 0 0\nf 1 2 3\n").unwrap_err().0, 2);
    }

    #[test]
    fn ply_ascii_and_binary_agree() {
        let ascii = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
        let (va, ta) = parse_ply(ascii).unwrap();
        let mut bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
        for p in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
            for c in p {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        bin.push(3);
        for i in [0i32, 1, 2] {
            bin.extend_from_slice(&i.to_le_bytes());
        }
        let (vb, tb) = parse_ply(&bin).unwrap();
        assert_eq!(va, vb);
        assert_eq!(ta, tb);
        assert_eq!(ta, vec![[0, 1, 2]]);
    }
}
