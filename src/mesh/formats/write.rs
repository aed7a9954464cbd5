//! Writers of every format cutsim reads, so that round-trip tests and benchmarks make their
//! fixtures from a mesh instead of shipping binary files. Coordinates keep full precision where
//! the format allows (ASCII formats print the shortest round-trip text, PLY uses `double`);
//! STL and GLB store f32 as their specs say.

use std::fmt::Write as _;

use super::super::Mesh;

/// OBJ as `save_obj` writes it (full f64 precision, 1-based `f a b c`).
pub fn obj(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::new();
    super::super::obj::write_obj(mesh, "written by cutsim", &mut out).expect("writing to memory cannot fail");
    out
}

/// Binary STL: zero normals, f32 corners.
pub fn binary_stl(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    // "solid" in a binary header is legal and common; the reader must not be fooled by it.
    out.extend_from_slice(&[b"solid binary STL written by cutsim".as_slice(), &[b' '; 46]].concat());
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in 0..mesh.triangles.len() {
        out.extend_from_slice(&[0u8; 12]);
        for p in mesh.corners(t) {
            for c in [p.x, p.y, p.z] {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

/// ASCII STL as CAD exporters indent it.
pub fn ascii_stl(mesh: &Mesh) -> String {
    let mut out = String::from("solid cutsim\n");
    for t in 0..mesh.triangles.len() {
        out.push_str("  facet normal 0 0 0\n    outer loop\n");
        for p in mesh.corners(t) {
            let _ = writeln!(out, "      vertex {:?} {:?} {:?}", p.x, p.y, p.z);
        }
        out.push_str("    endloop\n  endfacet\n");
    }
    out.push_str("endsolid cutsim\n");
    out
}

/// OFF with 0-based triangle faces.
pub fn off(mesh: &Mesh) -> String {
    let mut out = format!("OFF\n{} {} 0\n", mesh.positions.len(), mesh.triangles.len());
    for p in &mesh.positions {
        let _ = writeln!(out, "{:?} {:?} {:?}", p.x, p.y, p.z);
    }
    for [a, b, c] in &mesh.triangles {
        let _ = writeln!(out, "3 {a} {b} {c}");
    }
    out
}

/// How a PLY file stores its data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Text lines.
    Ascii,
    /// Binary, little-endian.
    BinaryLittleEndian,
    /// Binary, big-endian.
    BinaryBigEndian,
}

/// PLY with `double` coordinates and `list uchar int vertex_indices` faces.
pub fn ply(mesh: &Mesh, encoding: PlyEncoding) -> Vec<u8> {
    let format = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment written by cutsim\nelement vertex {}\nproperty double x\n\
         property double y\nproperty double z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.triangles.len()
    )
    .into_bytes();
    let big = encoding == PlyEncoding::BinaryBigEndian;
    let f64_bytes = |v: f64| if big { v.to_be_bytes() } else { v.to_le_bytes() };
    let i32_bytes = |v: u32| if big { (v as i32).to_be_bytes() } else { (v as i32).to_le_bytes() };
    for p in &mesh.positions {
        match encoding {
            PlyEncoding::Ascii => {
                out.extend_from_slice(format!("{:?} {:?} {:?}\n", p.x, p.y, p.z).as_bytes())
            }
            _ => [p.x, p.y, p.z].into_iter().for_each(|c| out.extend_from_slice(&f64_bytes(c))),
        }
    }
    for &[a, b, c] in &mesh.triangles {
        match encoding {
            PlyEncoding::Ascii => out.extend_from_slice(format!("3 {a} {b} {c}\n").as_bytes()),
            _ => {
                out.push(3);
                [a, b, c].into_iter().for_each(|i| out.extend_from_slice(&i32_bytes(i)));
            }
        }
    }
    out
}

/// GLB: one buffer of f32 positions and u32 indices, one mesh, one node with `matrix` (column-
/// major, as glTF stores it; `None` for no transform), one scene.
pub fn glb(mesh: &Mesh, matrix: Option<[f32; 16]>) -> Vec<u8> {
    let mut bin = Vec::with_capacity(12 * mesh.positions.len() + 12 * mesh.triangles.len());
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in &mesh.positions {
        for (k, c) in [p.x, p.y, p.z].into_iter().enumerate() {
            let c = c as f32;
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let positions_length = bin.len();
    mesh.triangles.iter().flatten().for_each(|i| bin.extend_from_slice(&i.to_le_bytes()));
    let node = match matrix {
        Some(m) => serde_json::json!({ "mesh": 0, "matrix": m }),
        None => serde_json::json!({ "mesh": 0 }),
    };
    let json = serde_json::json!({
        "asset": { "version": "2.0", "generator": "cutsim" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [node],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1, "mode": 4 }] }],
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": positions_length, "target": 34962 },
            { "buffer": 0, "byteOffset": positions_length, "byteLength": bin.len() - positions_length, "target": 34963 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": mesh.positions.len(), "type": "VEC3", "min": lo, "max": hi },
            { "bufferView": 1, "componentType": 5125, "count": 3 * mesh.triangles.len(), "type": "SCALAR" }
        ]
    });
    let mut json = json.to_string().into_bytes();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}
