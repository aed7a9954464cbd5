//! STL, binary and ASCII. Binary STL is an 80-byte header, a little-endian u32 triangle count and
//! 50 bytes per triangle (normal, three f32 corners, 2 attribute bytes); it is recognised by its
//! exact size, since many binary headers begin with `solid` too. ASCII STL lists `vertex x y z`
//! lines, three per `outer loop`. STL stores every corner of every triangle, so the mesh comes out
//! as a soup (three vertices per triangle) for the welder to join; stored normals are ignored
//! (the winding decides). Hand-written rather than through `stl_io`: that crate reads f32 into its
//! own indexed mesh through a hash map, which costs more than this whole reader.

use memchr::memmem;
use nalgebra::Point3;
use rayon::prelude::*;

use super::text::{chunks, line_number, Words};
use super::{malformed, Format};
use crate::mesh::{Mesh, MeshError};

const HEADER: usize = 84;
const RECORD: usize = 50;

/// Whether `bytes` are exactly as long as the binary STL their count field declares.
pub(crate) fn is_binary_stl(bytes: &[u8]) -> bool {
    declared_triangles(bytes).is_some_and(|n| HEADER as u64 + RECORD as u64 * n == bytes.len() as u64)
}

/// Whether the file's start (byte-order mark stripped) is an ASCII STL's: `solid` and a `facet`
/// in its first 4 kB (a binary STL's free header may begin with `solid` too).
pub(crate) fn has_ascii_header(start: &[u8]) -> bool {
    start.trim_ascii_start().starts_with(b"solid")
        && memchr::memmem::find(&start[..start.len().min(4096)], b"facet").is_some()
}

fn declared_triangles(bytes: &[u8]) -> Option<u64> {
    let count: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u64::from(u32::from_le_bytes(count)))
}

/// Parses binary or ASCII STL.
pub(crate) fn parse_stl(bytes: &[u8]) -> Result<Mesh, MeshError> {
    if is_binary_stl(bytes) {
        return Ok(parse_binary(bytes));
    }
    let start = super::text::strip_bom(bytes).trim_ascii_start();
    if start.starts_with(b"solid") && memmem::find(bytes, b"facet").is_some() {
        return parse_ascii(bytes);
    }
    Err(match declared_triangles(bytes) {
        Some(n) => malformed(
            Format::Stl,
            format!(
                "a binary STL of {n} triangles has {} bytes, but this file has {}: it is truncated or not STL",
                HEADER as u64 + RECORD as u64 * n,
                bytes.len()
            ),
        ),
        None => malformed(Format::Stl, "it is shorter than a binary STL header and not ASCII STL"),
    })
}

fn parse_binary(bytes: &[u8]) -> Mesh {
    let records = &bytes[HEADER..];
    // Corner `k` is corner `k % 3` of record `k / 3`: an indexed parallel iterator, which rayon
    // writes straight into the vector it sizes once.
    let corner = |k: usize| {
        let at = RECORD * (k / 3) + 12 + 12 * (k % 3);
        let f = |at: usize| {
            f64::from(f32::from_le_bytes([records[at], records[at + 1], records[at + 2], records[at + 3]]))
        };
        Point3::new(f(at), f(at + 4), f(at + 8))
    };
    soup((0..3 * (records.len() / RECORD)).into_par_iter().map(corner).collect())
}

/// Indexes a list of corners as consecutive triangles.
fn soup(positions: Vec<Point3<f64>>) -> Mesh {
    let triangles =
        (0..positions.len() as u32 / 3).into_par_iter().map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    Mesh { positions, triangles }
}

/// The `vertex` lines of a chunk, and how many `outer loop`s it opens.
struct Corners {
    positions: Vec<Point3<f64>>,
    loops: usize,
}

fn parse_ascii(bytes: &[u8]) -> Result<Mesh, MeshError> {
    let parsed: Vec<Result<Corners, usize>> =
        chunks(bytes).into_par_iter().map(|(offset, chunk)| ascii_chunk(chunk, offset)).collect();
    let pieces = parsed.into_iter().collect::<Result<Vec<Corners>, usize>>().map_err(|offset| {
        malformed(Format::Stl, format!("line {}: a 'vertex' needs three numbers", line_number(bytes, offset)))
    })?;
    let loops = pieces.iter().map(|p| p.loops).sum::<usize>();
    let mut positions = Vec::with_capacity(pieces.iter().map(|p| p.positions.len()).sum());
    for piece in &pieces {
        positions.extend_from_slice(&piece.positions);
    }
    drop(pieces);
    if positions.len() != 3 * loops {
        return Err(malformed(
            Format::Stl,
            format!("{} vertices in {loops} facets; every facet's loop needs exactly 3", positions.len()),
        ));
    }
    if loops == 0 {
        return Err(malformed(Format::Stl, "it has 'solid' and 'facet' but no complete facet"));
    }
    Ok(soup(positions))
}

fn ascii_chunk(chunk: &[u8], offset: usize) -> Result<Corners, usize> {
    let mut out = Corners { positions: Vec::with_capacity(chunk.len() / 90), loops: 0 };
    let mut words = Words::new(chunk, None);
    while !words.is_done() {
        let at = words.at;
        match words.word() {
            Some(b"vertex") => {
                let mut xyz = [0.0; 3];
                for c in &mut xyz {
                    *c = words.float().ok().flatten().ok_or(offset + at)?;
                }
                out.positions.push(Point3::from(xyz));
            }
            Some(b"outer") => out.loops += 1,
            _ => {}
        }
        words.next_line();
    }
    Ok(out)
}
