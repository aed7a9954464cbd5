//! Wavefront OBJ as exporters really write it: positions (`v x y z`, with an optional `w` or
//! `r g b` after them) and faces (`f 1 2 3 4`, `f 1/1/1 …`, `f -3 -2 -1`), every object and
//! group merged into one index space, polygons fanned from their first corner. Everything else
//! (normals, texture coordinates, `usemtl`, `mtllib`, `o`, `g`, `s`, points, lines, comments) is
//! skipped, whatever bytes it holds. A BOM is stripped and `\` continues a line.
//!
//! The file is parsed in chunks of whole lines in parallel. A negative index counts back from
//! the vertices seen so far, which a chunk does not know, so it is kept chunk-relative and fixed
//! when the chunks are joined in file order.

use memchr::memchr;
use nalgebra::Point3;
use rayon::prelude::*;

use super::text::{chunks, concatenate, line_number, shown, strip_bom, Words};
use crate::mesh::{Mesh, MeshError};

/// Parses OBJ bytes into a raw mesh (not yet checked for range or finiteness: see `load`).
pub(crate) fn parse_obj(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let bytes = strip_bom(bytes);
    // Both scans read every byte, so they run on the chunks in parallel (a `\` and the line end
    // it continues never straddle a chunk, which ends at a line end).
    let (binary, continued) = chunks(bytes)
        .par_iter()
        .map(|(_, chunk)| (memchr(0, chunk).is_some(), has_continuation(chunk)))
        .reduce(|| (false, false), |a, b| (a.0 || b.0, a.1 || b.1));
    if binary {
        return Err(MeshError::NotObj { reason: "it contains binary data".into() });
    }
    let joined;
    let text = if continued {
        joined = join_continued_lines(bytes);
        &joined[..]
    } else {
        bytes
    };
    let parsed: Vec<Result<Chunk, BadLine>> =
        chunks(text).into_par_iter().map(|(offset, chunk)| parse_chunk(chunk, offset)).collect();
    let mut pieces = Vec::with_capacity(parsed.len());
    for piece in parsed {
        // The earliest error in the file wins, whatever finished first.
        pieces.push(piece.map_err(|bad| match bad {
            BadLine::IndexOutOfRange => MeshError::IndexOutOfRange,
            BadLine::Unreadable { offset, reason } => {
                MeshError::NotObj { reason: format!("line {}: {reason}", line_number(bytes, offset)) }
            }
        })?);
    }
    let mesh = join(pieces)?;
    if mesh.triangles.is_empty() && mesh.positions.is_empty() {
        let blank = text.iter().all(|b| b.is_ascii_whitespace());
        let reason = if blank { "the file is empty" } else { "it has no 'v' or 'f' lines" };
        return Err(MeshError::NotObj { reason: reason.into() });
    }
    Ok(mesh)
}

/// Why a chunk stopped.
enum BadLine {
    /// A face index of 0 or past what u32 holds.
    IndexOutOfRange,
    /// A line that is not OBJ, at this byte of the file.
    Unreadable { offset: usize, reason: String },
}

/// What one chunk of lines holds.
#[derive(Default)]
struct Chunk {
    mesh: Mesh,
    /// Corners given by negative indices: (flat corner number in `triangles`, vertex number
    /// relative to this chunk's first vertex, possibly negative).
    relative: Vec<(usize, i64)>,
}

/// One polygon corner as read.
#[derive(Clone, Copy)]
enum Corner {
    /// A 0-based vertex number in the whole file.
    Absolute(u32),
    /// A vertex number relative to the chunk's first vertex.
    Relative(i64),
}

fn parse_chunk(chunk: &[u8], offset: usize) -> Result<Chunk, BadLine> {
    let mut out = Chunk::default();
    out.mesh.positions.reserve(chunk.len() / 40);
    out.mesh.triangles.reserve(chunk.len() / 40);
    let mut corners: Vec<Corner> = Vec::with_capacity(8);
    let mut words = Words::new(chunk, Some(b'#'));
    while !words.is_done() {
        let line_start = words.at;
        let fail = |reason: String| BadLine::Unreadable { offset: offset + line_start, reason };
        match words.word() {
            Some(b"v") => {
                let mut xyz = [0.0; 3];
                for c in &mut xyz {
                    *c = match words.float() {
                        Ok(Some(value)) => value,
                        Ok(None) => return Err(fail("a 'v' line needs x, y and z".into())),
                        Err(token) => return Err(fail(format!("'{}' is not a number", shown(token)))),
                    };
                }
                out.mesh.positions.push(Point3::from(xyz));
            }
            Some(b"f") => {
                corners.clear();
                loop {
                    let value = match words.corner() {
                        Ok(Some(value)) => value,
                        Ok(None) => break,
                        Err(token) => return Err(fail(format!("'{}' is not a vertex index", shown(token)))),
                    };
                    corners.push(match value {
                        0 => return Err(BadLine::IndexOutOfRange),
                        v if v > 0 => {
                            Corner::Absolute(u32::try_from(v - 1).map_err(|_| BadLine::IndexOutOfRange)?)
                        }
                        v => Corner::Relative(out.mesh.positions.len() as i64 + v),
                    });
                }
                // Fewer than three corners bound no area: such a face is as good as absent.
                for i in 1..corners.len().saturating_sub(1) {
                    let mut triangle = [0u32; 3];
                    for (k, corner) in [corners[0], corners[i], corners[i + 1]].into_iter().enumerate() {
                        match corner {
                            Corner::Absolute(v) => triangle[k] = v,
                            Corner::Relative(v) => out.relative.push((3 * out.mesh.triangles.len() + k, v)),
                        }
                    }
                    out.mesh.triangles.push(triangle);
                }
            }
            _ => {}
        }
        words.next_line();
    }
    Ok(out)
}

/// Concatenates the chunks in file order and resolves their relative corners.
fn join(pieces: Vec<Chunk>) -> Result<Mesh, MeshError> {
    let mut mesh = concatenate(&pieces.iter().map(|p| &p.mesh).collect::<Vec<_>>());
    let (mut first_vertex, mut first_corner) = (0i64, 0usize);
    for piece in &pieces {
        for &(corner, vertex) in &piece.relative {
            let index = u32::try_from(first_vertex + vertex).map_err(|_| MeshError::IndexOutOfRange)?;
            let corner = first_corner + corner;
            mesh.triangles[corner / 3][corner % 3] = index;
        }
        first_vertex += piece.mesh.positions.len() as i64;
        first_corner += 3 * piece.mesh.triangles.len();
    }
    Ok(mesh)
}

/// A `\` right before a line end (the OBJ spec's continuation).
fn has_continuation(bytes: &[u8]) -> bool {
    memchr::memchr_iter(b'\\', bytes).any(|i| continuation_length(&bytes[i + 1..]).is_some())
}

/// The length of the line end after a `\`, if one follows it directly.
fn continuation_length(after: &[u8]) -> Option<usize> {
    match after {
        [b'\n', ..] => Some(1),
        [b'\r', b'\n', ..] => Some(2),
        _ => None,
    }
}

/// The text with every `\`+line end turned into spaces: the same length, so byte offsets (and
/// the line numbers of messages) still point into the original file.
fn join_continued_lines(bytes: &[u8]) -> Vec<u8> {
    let mut out = bytes.to_vec();
    for i in memchr::memchr_iter(b'\\', bytes) {
        if let Some(n) = continuation_length(&bytes[i + 1..]) {
            out[i..=i + n].fill(b' ');
        }
    }
    out
}

#[cfg(test)]
#[path = "obj_tests.rs"]
mod tests;
