//! PLY (Stanford polygon files, as scanners write them): a text header of elements and their
//! properties, then the data as ASCII lines or binary rows of either byte order. The `vertex`
//! element's `x`, `y`, `z` may have any scalar type; the `face` element's `vertex_indices` (or
//! `vertex_index`) list gives 0-based polygons, fanned. Every other element and property is
//! skipped by its declared size. Hand-written: the PLY crates read every property of every row
//! into a map of dynamically typed values, which is several times slower than this reader and
//! not needed for positions and faces.

use nalgebra::Point3;

use super::text::{concatenate, integer, line_number, lines, parse_content_lines, shown, tokens, Words};
use super::{malformed, Format};
use crate::mesh::{Mesh, MeshError};

/// A PLY scalar type.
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
    fn parse(name: &[u8]) -> Option<Self> {
        Some(match name {
            b"char" | b"int8" => Self::I8,
            b"uchar" | b"uint8" => Self::U8,
            b"short" | b"int16" => Self::I16,
            b"ushort" | b"uint16" => Self::U16,
            b"int" | b"int32" => Self::I32,
            b"uint" | b"uint32" => Self::U32,
            b"float" | b"float32" => Self::F32,
            b"double" | b"float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    /// The value at the start of `b` (at least `size()` bytes).
    fn read(self, b: &[u8], big_endian: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().expect("size checked by the caller");
                f64::from(if big_endian { <$t>::from_be_bytes(a) } else { <$t>::from_le_bytes(a) })
            }};
        }
        match self {
            Self::I8 => f64::from(b[0] as i8),
            Self::U8 => f64::from(b[0]),
            Self::I16 => num!(i16, 2),
            Self::U16 => num!(u16, 2),
            Self::I32 => num!(i32, 4),
            Self::U32 => num!(u32, 4),
            Self::F32 => num!(f32, 4),
            Self::F64 => num!(f64, 8),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Property {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Element {
    name: Vec<u8>,
    count: usize,
    properties: Vec<(Vec<u8>, Property)>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

/// What the header says and where the data begins.
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    body_start: usize,
}

/// Where the positions and the faces are found in the rows.
struct Layout {
    vertex: usize,
    xyz: [usize; 3],
    face: Option<(usize, usize)>,
}

/// Whether the file's start (byte-order mark stripped) is a PLY header: `ply` alone on the first line.
pub(crate) fn has_ply_header(start: &[u8]) -> bool {
    start.starts_with(b"ply") && matches!(start.get(3), Some(b'\n' | b'\r'))
}

/// Parses PLY bytes.
pub(crate) fn parse_ply(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let header = parse_header(bytes)?;
    let layout = layout(&header.elements)?;
    let body = &bytes[header.body_start..];
    let mesh = match header.encoding {
        Encoding::Ascii => parse_ascii(body, &header.elements, &layout)
            .map_err(|(at, reason)| bad_line(bytes, header.body_start + at, &reason))?,
        Encoding::Binary { big_endian } => parse_binary(body, &header.elements, &layout, big_endian)?,
    };
    Ok(mesh)
}

fn bad_line(bytes: &[u8], offset: usize, reason: &str) -> MeshError {
    malformed(Format::Ply, format!("line {}: {reason}", line_number(bytes, offset)))
}

fn parse_header(bytes: &[u8]) -> Result<Header, MeshError> {
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for (at, line) in lines(bytes) {
        let words: Vec<&[u8]> = tokens(line).collect();
        let bad = |reason: &str| bad_line(bytes, at, reason);
        match words[..] {
            [b"ply"] | [b"comment", ..] | [b"obj_info", ..] | [] => {}
            [b"format", kind, _version] => {
                encoding = Some(match kind {
                    b"ascii" => Encoding::Ascii,
                    b"binary_little_endian" => Encoding::Binary { big_endian: false },
                    b"binary_big_endian" => Encoding::Binary { big_endian: true },
                    _ => return Err(bad(&format!("unknown format '{}'", shown(kind)))),
                })
            }
            [b"element", name, count] => {
                let count = integer(count)
                    .and_then(|n| usize::try_from(n).ok())
                    .ok_or_else(|| bad(&format!("'{}' is not an element count", shown(count))))?;
                elements.push(Element { name: name.to_vec(), count, properties: Vec::new() });
            }
            [b"property", b"list", count, item, name] => {
                let (Some(count), Some(item)) = (Scalar::parse(count), Scalar::parse(item)) else {
                    return Err(bad("unknown list property type"));
                };
                let element = elements.last_mut().ok_or_else(|| bad("a property before any element"))?;
                element.properties.push((name.to_vec(), Property::List { count, item }));
            }
            [b"property", kind, name] => {
                let kind = Scalar::parse(kind)
                    .ok_or_else(|| bad(&format!("unknown property type '{}'", shown(kind))))?;
                let element = elements.last_mut().ok_or_else(|| bad("a property before any element"))?;
                element.properties.push((name.to_vec(), Property::Scalar(kind)));
            }
            [b"end_header"] => {
                let encoding = encoding.ok_or_else(|| bad("end_header before any 'format' line"))?;
                let body_start = (at + line.len() + 1).min(bytes.len());
                return Ok(Header { encoding, elements, body_start });
            }
            _ => return Err(bad(&format!("unknown header line '{}'", shown(line.trim_ascii())))),
        }
    }
    Err(malformed(Format::Ply, "the header has no end_header line"))
}

fn layout(elements: &[Element]) -> Result<Layout, MeshError> {
    let vertex = elements
        .iter()
        .position(|e| e.name == b"vertex")
        .ok_or_else(|| malformed(Format::Ply, "there is no 'vertex' element"))?;
    let scalar = |name: &[u8]| {
        elements[vertex]
            .properties
            .iter()
            .position(|(n, p)| n == name && matches!(p, Property::Scalar(_)))
            .ok_or_else(|| {
                malformed(Format::Ply, format!("the vertex element has no scalar '{}'", shown(name)))
            })
    };
    let xyz = [scalar(b"x")?, scalar(b"y")?, scalar(b"z")?];
    let face = elements.iter().position(|e| e.name == b"face").and_then(|f| {
        let list = elements[f].properties.iter().position(|(n, p)| {
            (n == b"vertex_indices" || n == b"vertex_index") && matches!(p, Property::List { .. })
        });
        list.map(|l| (f, l))
    });
    Ok(Layout { vertex, xyz, face })
}

/// Fans the polygon `corners` into `triangles`.
fn fan(corners: &[u32], triangles: &mut Vec<[u32; 3]>) {
    for i in 1..corners.len().saturating_sub(1) {
        triangles.push([corners[0], corners[i], corners[i + 1]]);
    }
}

/// An index as read (any numeric type), or past every vertex when it cannot be one.
fn index(value: f64) -> u32 {
    if value >= 0.0 && value < f64::from(u32::MAX) && value.fract() == 0.0 {
        value as u32
    } else {
        u32::MAX
    }
}

#[derive(Default)]
struct Part {
    mesh: Mesh,
    corners: Vec<u32>,
}

/// The next value of an ASCII row, or why there is none (the row ended, or the word is not a
/// number).
fn ascii_value(words: &mut Words) -> Result<f64, String> {
    match words.float() {
        Ok(Some(value)) => Ok(value),
        Ok(None) => Err(FEWER_VALUES.into()),
        Err(token) => Err(format!("'{}' is not a number", shown(token))),
    }
}

const FEWER_VALUES: &str = "the row has fewer values than its element's properties";

/// The next value of an ASCII row where a count or an index stands: `Some` if it is a whole number
/// from 0 up (read as an integer, several times faster than a float, or as a float written
/// another way, "3.0" or "1e3"), `None` for any other number.
fn ascii_whole(words: &mut Words) -> Result<Option<u64>, String> {
    match words.integer() {
        Ok(Some(value)) => Ok(u64::try_from(value).ok()),
        Ok(None) => Err(FEWER_VALUES.into()),
        Err(token) => match fast_float2::parse::<f64, _>(token) {
            Ok(v) if v >= 0.0 && v < u64::MAX as f64 && v.fract() == 0.0 => Ok(Some(v as u64)),
            Ok(_) => Ok(None),
            Err(_) => Err(format!("'{}' is not a number", shown(token))),
        },
    }
}

fn parse_ascii(body: &[u8], elements: &[Element], layout: &Layout) -> Result<Mesh, (usize, String)> {
    // Content line k belongs to the element whose cumulative range holds it.
    let ends: Vec<usize> = elements
        .iter()
        .scan(0usize, |seen, e| {
            *seen = seen.saturating_add(e.count);
            Some(*seen)
        })
        .collect();
    let parts = parse_content_lines(body, None, |k, words, part: &mut Part| {
        let Some(element) = ends.iter().position(|&end| k < end) else { return Ok(()) };
        let wanted_face = layout.face.filter(|&(f, _)| f == element).map(|(_, l)| l);
        if element != layout.vertex && wanted_face.is_none() {
            return Ok(());
        }
        let mut xyz = [0.0; 3];
        for (p, (_, property)) in elements[element].properties.iter().enumerate() {
            match property {
                Property::Scalar(_) => {
                    let value = ascii_value(words)?;
                    if element == layout.vertex {
                        if let Some(c) = layout.xyz.iter().position(|&i| i == p) {
                            xyz[c] = value;
                        }
                    }
                }
                Property::List { .. } => {
                    let Some(n) = ascii_whole(words)? else { return Err("a bad list length".into()) };
                    let face = wanted_face == Some(p);
                    part.corners.clear();
                    for _ in 0..n {
                        // Past every vertex when it cannot be an index.
                        let index = ascii_whole(words)?.and_then(|i| u32::try_from(i).ok());
                        if face {
                            part.corners.push(index.unwrap_or(u32::MAX));
                        }
                    }
                    if face {
                        let Part { corners, mesh } = part;
                        fan(corners, &mut mesh.triangles);
                    }
                }
            }
        }
        if element == layout.vertex {
            part.mesh.positions.push(Point3::from(xyz));
        }
        Ok(())
    })?;
    let mesh = concatenate(&parts.iter().map(|p| &p.mesh).collect::<Vec<_>>());
    if mesh.positions.len() != elements[layout.vertex].count {
        return Err((
            body.len(),
            format!(
                "the header declares {} vertices but the file holds {}",
                elements[layout.vertex].count,
                mesh.positions.len()
            ),
        ));
    }
    Ok(mesh)
}

fn parse_binary(body: &[u8], elements: &[Element], layout: &Layout, big: bool) -> Result<Mesh, MeshError> {
    let truncated = |what: &[u8]| {
        malformed(Format::Ply, format!("the binary data ends inside the '{}' element", shown(what)))
    };
    let mut mesh = Mesh::default();
    let mut at = 0;
    let mut corners = Vec::new();
    for (e, element) in elements.iter().enumerate() {
        let fixed: Option<usize> = element
            .properties
            .iter()
            .map(|(_, p)| match p {
                Property::Scalar(s) => Some(s.size()),
                Property::List { .. } => None,
            })
            .sum();
        if let Some(stride) = fixed {
            // Fixed-size rows: the vertices of nearly every file, read at their offsets.
            let size = stride.checked_mul(element.count).filter(|&s| s <= body.len() - at);
            let size = size.ok_or_else(|| truncated(&element.name))?;
            if e == layout.vertex {
                let offsets = layout.xyz.map(|p| {
                    element.properties[..p]
                        .iter()
                        .map(|(_, q)| match q {
                            Property::Scalar(s) => s.size(),
                            Property::List { .. } => 0,
                        })
                        .sum::<usize>()
                });
                let kinds = layout.xyz.map(|p| match element.properties[p].1 {
                    Property::Scalar(s) => s,
                    Property::List { .. } => Scalar::F64,
                });
                mesh.positions.reserve_exact(element.count);
                for row in body[at..at + size].chunks_exact(stride.max(1)) {
                    let c = |k: usize| kinds[k].read(&row[offsets[k]..], big);
                    mesh.positions.push(Point3::new(c(0), c(1), c(2)));
                }
            }
            at += size;
            continue;
        }
        let face_list = layout.face.filter(|&(f, _)| f == e).map(|(_, l)| l);
        for _ in 0..element.count {
            let mut xyz = [0.0; 3];
            for (p, (_, property)) in element.properties.iter().enumerate() {
                match *property {
                    Property::Scalar(s) => {
                        let bytes = body.get(at..at + s.size()).ok_or_else(|| truncated(&element.name))?;
                        if e == layout.vertex {
                            if let Some(c) = layout.xyz.iter().position(|&i| i == p) {
                                xyz[c] = s.read(bytes, big);
                            }
                        }
                        at += s.size();
                    }
                    Property::List { count, item } => {
                        let bytes =
                            body.get(at..at + count.size()).ok_or_else(|| truncated(&element.name))?;
                        let n = count.read(bytes, big);
                        let n = if n >= 0.0 { n as usize } else { return Err(truncated(&element.name)) };
                        at += count.size();
                        let size = n.checked_mul(item.size()).filter(|&s| s <= body.len() - at);
                        let size = size.ok_or_else(|| truncated(&element.name))?;
                        let items = &body[at..at + size];
                        if face_list == Some(p) {
                            corners.clear();
                            corners.extend(items.chunks_exact(item.size()).map(|b| index(item.read(b, big))));
                            fan(&corners, &mut mesh.triangles);
                        }
                        at += size;
                    }
                }
            }
            if e == layout.vertex {
                mesh.positions.push(Point3::from(xyz));
            }
        }
    }
    Ok(mesh)
}
