//! OFF (Object File Format, as ModelNet ships it): a header `OFF` (or `COFF`, `NOFF`, `STOFF`…,
//! whose extra per-vertex values are skipped), the counts `vertices faces edges`, one vertex per
//! line (`x y z …`) and one face per line (`n i₀ … iₙ₋₁`, then optional colour values). Indices are
//! 0-based; polygons are fanned. ModelNet's notorious `OFF490 1000 0` (the counts glued to the
//! keyword) is read too. `#` starts a comment. Vertex and face lines are parsed in parallel
//! chunks, each line knowing from its number whether it is a vertex or a face.

use nalgebra::Point3;

use super::text::{concatenate, integer, is_content, line_number, lines, parse_content_lines, shown, tokens};
use super::{malformed, Format};
use crate::mesh::{Mesh, MeshError};

/// Whether the first token of `start` is an OFF keyword. Only the first bytes are looked at:
/// the keyword with a glued count is short, and a JSON or binary file can be one 30 MB "line".
pub(crate) fn has_off_header(start: &[u8]) -> bool {
    let head = &start[..start.len().min(64)];
    let first = tokens(head.split(|&b| b == b'\n').next().unwrap_or_default()).next().unwrap_or_default();
    keyword_end(first).is_some()
}

/// Where the OFF keyword in `token` ends (`OFF`, with optional `ST`, `C`, `N` prefixes), if it
/// is one; what follows may only be the glued vertex count.
fn keyword_end(token: &[u8]) -> Option<usize> {
    let at = memchr::memmem::find(token, b"OFF")?;
    let prefix_ok =
        matches!(&token[..at], b"" | b"C" | b"N" | b"CN" | b"NC" | b"ST" | b"STC" | b"STN" | b"STCN");
    let rest_ok = token[at + 3..].iter().all(u8::is_ascii_digit);
    (prefix_ok && rest_ok).then_some(at + 3)
}

#[derive(Default)]
struct Part {
    mesh: Mesh,
    faces: usize,
    /// The corners of the face being read (kept to reuse its allocation).
    corners: Vec<u32>,
}

/// Parses OFF text.
pub(crate) fn parse_off(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let bytes = super::text::strip_bom(bytes);
    let bad = |offset: usize, reason: &str| {
        malformed(Format::Off, format!("line {}: {reason}", line_number(bytes, offset)))
    };
    // The header: the keyword, then three counts on the same line or the next content lines.
    let mut counts = Vec::with_capacity(3);
    let mut body_start = bytes.len();
    let mut keyword_seen = false;
    for (at, line) in lines(bytes).filter(|(_, l)| is_content(l)) {
        let line = line.split(|&b| b == b'#').next().unwrap_or_default();
        for (i, token) in tokens(line).enumerate() {
            let token = if !keyword_seen && i == 0 {
                keyword_seen = true;
                let end = keyword_end(token).ok_or_else(|| bad(at, "the file must begin with OFF"))?;
                &token[end..]
            } else {
                token
            };
            if token.is_empty() {
                continue;
            }
            let count = integer(token)
                .and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| bad(at, &format!("'{}' is not a count", shown(token))))?;
            counts.push(count);
        }
        if counts.len() >= 2 {
            body_start = (at + line.len() + 1).min(bytes.len());
            break;
        }
    }
    let (vertices, faces) = match counts[..] {
        [v, f, ..] => (v, f),
        _ => return Err(malformed(Format::Off, "the header has no vertex and face counts")),
    };
    let body = &bytes[body_start..];
    let parts = parse_content_lines(body, Some(b'#'), |k, words, part: &mut Part| {
        if k < vertices {
            let mut xyz = [0.0; 3];
            for c in &mut xyz {
                *c = match words.float() {
                    Ok(Some(value)) => value,
                    Ok(None) => return Err("a vertex needs x, y and z".into()),
                    Err(token) => return Err(format!("'{}' is not a number", shown(token))),
                };
            }
            part.mesh.positions.push(Point3::from(xyz));
        } else if k < vertices.saturating_add(faces) {
            part.faces += 1;
            let n = words.integer().ok().flatten().ok_or("a face line must begin with its vertex count")?;
            let Part { corners, mesh: Mesh { triangles, .. }, .. } = part;
            corners.clear();
            for _ in 0..n {
                let index = words
                    .integer()
                    .ok()
                    .flatten()
                    .ok_or_else(|| format!("a face of {n} corners lists fewer indices"))?;
                corners.push(u32::try_from(index).unwrap_or(u32::MAX));
            }
            for i in 1..corners.len().saturating_sub(1) {
                triangles.push([corners[0], corners[i], corners[i + 1]]);
            }
        }
        Ok(())
    })
    .map_err(|(offset, reason)| bad(body_start + offset, &reason))?;
    let mesh = concatenate(&parts.iter().map(|p| &p.mesh).collect::<Vec<_>>());
    let face_lines: usize = parts.iter().map(|p| p.faces).sum();
    if mesh.positions.len() != vertices || face_lines != faces {
        return Err(malformed(
            Format::Off,
            format!(
                "the header declares {vertices} vertices and {faces} faces but the file holds {} and {face_lines}",
                mesh.positions.len()
            ),
        ));
    }
    Ok(mesh)
}
