//! Reading an OBJ file into a raw [`Mesh`]: positions and faces only, every object and group of
//! the file merged into one index space, polygons fanned into triangles by `tobj`. Nothing is
//! repaired here; this only turns bytes into numbers or says why it cannot.

use std::io::{BufReader, Cursor};
use std::path::Path;

use nalgebra::Point3;

use super::{Mesh, MeshError};

/// Reads `path` as OBJ. Missing, unreadable, binary, empty and non-finite inputs are errors.
pub(crate) fn read_obj(path: &Path) -> Result<Mesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => MeshError::NotFound,
        _ => MeshError::Unreadable { reason: e.to_string() },
    })?;
    parse_obj(&bytes)
}

/// Parses OBJ text held in memory.
pub(crate) fn parse_obj(bytes: &[u8]) -> Result<Mesh, MeshError> {
    if bytes.contains(&0) {
        return Err(MeshError::NotObj { reason: "it contains binary data".into() });
    }
    if std::str::from_utf8(bytes).is_err() {
        return Err(MeshError::NotObj { reason: "it is not UTF-8 text".into() });
    }
    let options =
        tobj::LoadOptions { triangulate: true, single_index: false, ignore_points: true, ignore_lines: true };
    let mut reader = BufReader::new(Cursor::new(bytes));
    // Materials are irrelevant to geometry: refuse to open .mtl files.
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| match e {
        tobj::LoadError::FaceVertexOutOfBounds => MeshError::IndexOutOfRange,
        tobj::LoadError::ReadError => MeshError::Unreadable { reason: e.to_string() },
        other => MeshError::NotObj { reason: other.to_string() },
    })?;

    let mut mesh = Mesh::default();
    for model in &models {
        let base = mesh.positions.len() as u64;
        for p in model.mesh.positions.chunks_exact(3) {
            mesh.positions.push(Point3::new(p[0], p[1], p[2]));
        }
        for t in model.mesh.indices.chunks_exact(3) {
            let index = |i: u32| -> Result<u32, MeshError> {
                u32::try_from(base + u64::from(i)).map_err(|_| MeshError::IndexOutOfRange)
            };
            mesh.triangles.push([index(t[0])?, index(t[1])?, index(t[2])?]);
        }
    }
    if let Some((i, p)) = mesh.positions.iter().enumerate().find(|(_, p)| !p.iter().all(|c| c.is_finite())) {
        return Err(MeshError::NonFinite { vertex: i + 1, x: p.x, y: p.y, z: p.z });
    }
    if mesh.triangles.is_empty() {
        let text = String::from_utf8_lossy(bytes);
        let vertices = text.lines().filter(|l| l.trim_start().starts_with("v ")).count();
        return Err(match vertices {
            0 if text.trim().is_empty() => MeshError::NotObj { reason: "the file is empty".into() },
            0 => MeshError::NotObj { reason: "it has no 'v' or 'f' lines".into() },
            vertices => MeshError::NoFaces { vertices },
        });
    }
    let n = mesh.positions.len() as u32;
    if mesh.triangles.iter().flatten().any(|&i| i >= n) {
        return Err(MeshError::IndexOutOfRange);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_are_fanned_and_groups_merged() {
        let text = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng a\nf 1 2 3 4\ng b\nf 1/1 3/1 2/1\n";
        let mesh = parse_obj(text).unwrap();
        assert_eq!(mesh.triangles.len(), 3);
        assert!(mesh.triangles.iter().flatten().all(|&i| (i as usize) < mesh.positions.len()));
    }

    #[test]
    fn bad_inputs_have_their_own_errors() {
        assert!(matches!(parse_obj(b"\x7fELF\x02\x01\x00\x00"), Err(MeshError::NotObj { .. })));
        assert!(matches!(parse_obj(b"solid cube\nfacet normal 0 0 1\n"), Err(MeshError::NotObj { .. })));
        assert!(matches!(parse_obj(b""), Err(MeshError::NotObj { .. })));
        assert_eq!(parse_obj(b"v 0 0 0\nv 1 0 0\n"), Err(MeshError::NoFaces { vertices: 2 }));
        assert_eq!(parse_obj(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), Err(MeshError::IndexOutOfRange));
        let nan = parse_obj(b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
        assert!(matches!(nan, Err(MeshError::NonFinite { vertex: 2, .. })), "{nan:?}");
    }
}
