//! Every format against the OBJ of the same mesh (same triangles, same volume), detection by
//! content, and the quirks and refusals of each reader.

use std::path::Path;

use nalgebra::Point3;

use super::write::{self, PlyEncoding};
use super::{detect, Format};
use crate::mesh::load::parse_bytes;
use crate::mesh::obj::write_obj;
use crate::mesh::test_shapes::cube;
use crate::mesh::{prepare, Mesh, MeshError};

/// The shipped bunny with its coordinates rounded to f32, so that STL and GLB hold it exactly.
fn bunny_f32() -> Mesh {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/objects/bunny.obj"));
    let mut mesh = crate::mesh::read_mesh(path, 100).expect("the shipped bunny");
    for p in &mut mesh.positions {
        *p = p.map(|c| f64::from(c as f32));
    }
    mesh
}

fn obj_bytes(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::new();
    write_obj(mesh, "round trip", &mut out).expect("writes to memory");
    out
}

/// The corners of every triangle, in order: equal for a soup and an indexed mesh of the same
/// surface.
fn triangles(mesh: &Mesh) -> Vec<[Point3<f64>; 3]> {
    (0..mesh.triangles.len()).map(|t| mesh.corners(t)).collect()
}

/// Reads `bytes` under a name that says nothing of the format, checks it is seen as `format`,
/// and that it is the same surface and solid as the OBJ of `mesh`.
fn assert_round_trip(mesh: &Mesh, bytes: &[u8], format: Format) {
    let anonymous = Path::new("mesh.dat");
    assert_eq!(detect(bytes, anonymous), format);
    let read = parse_bytes(bytes, anonymous).unwrap_or_else(|e| panic!("{format:?}: {e}"));
    let obj = parse_bytes(&obj_bytes(mesh), Path::new("mesh.obj")).expect("the OBJ reads");
    assert_eq!(triangles(&read), triangles(&obj), "{format:?}");
    let (a, b) = (prepare(read).expect("a solid").mass.volume, prepare(obj).expect("a solid").mass.volume);
    assert!(((a - b) / b).abs() <= 1e-12, "{format:?}: {a} vs {b}");
}

#[test]
fn every_format_reads_the_same_solid_as_the_obj() {
    for mesh in [cube(), bunny_f32()] {
        assert_round_trip(&mesh, &write::binary_stl(&mesh), Format::Stl);
        assert_round_trip(&mesh, write::ascii_stl(&mesh).as_bytes(), Format::Stl);
        assert_round_trip(&mesh, write::off(&mesh).as_bytes(), Format::Off);
        for encoding in [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian] {
            assert_round_trip(&mesh, &write::ply(&mesh, encoding), Format::Ply);
        }
        assert_round_trip(&mesh, &write::glb(&mesh, None), Format::Gltf);
    }
}

/// The JSON and binary chunks of a GLB.
fn glb_parts(glb: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let json_length = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&glb[20..20 + json_length]).unwrap();
    (json, glb[20 + json_length + 8..].to_vec())
}

#[test]
fn gltf_json_reads_embedded_and_external_buffers() {
    use base64::Engine;
    let mesh = bunny_f32();
    let (mut json, bin) = glb_parts(&write::glb(&mesh, None));
    let encoded = base64::engine::general_purpose::STANDARD.encode(&bin);
    json["buffers"][0]["uri"] = format!("data:application/octet-stream;base64,{encoded}").into();
    assert_round_trip(&mesh, json.to_string().as_bytes(), Format::Gltf);

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bunny.bin"), &bin).unwrap();
    json["buffers"][0]["uri"] = "bunny.bin".into();
    let read = parse_bytes(json.to_string().as_bytes(), &dir.path().join("bunny.gltf")).unwrap();
    assert_eq!(triangles(&read), triangles(&mesh));
}

#[test]
fn gltf_node_transforms_are_applied_and_mirrors_keep_the_solid_outward() {
    // Scale 2 then move by (5, 0, 0): column-major as glTF stores it.
    let scaled = [2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 5.0, 0.0, 0.0, 1.0];
    let p = prepare(parse_bytes(&write::glb(&cube(), Some(scaled)), Path::new("a.glb")).unwrap()).unwrap();
    assert!((p.mass.volume - 8.0).abs() < 1e-12 && !p.repaired);
    assert!((p.mass.centroid.x - 6.0).abs() < 1e-12, "{:?}", p.mass.centroid);
    let mirrored = [-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let p = prepare(parse_bytes(&write::glb(&cube(), Some(mirrored)), Path::new("a.glb")).unwrap()).unwrap();
    assert!((p.mass.volume - 1.0).abs() < 1e-12 && !p.repaired, "the winding was flipped back");
}

#[test]
fn gltf_draco_and_line_primitives_are_refused_with_the_fix() {
    let (mut json, _) = glb_parts(&write::glb(&cube(), None));
    json["meshes"][0]["primitives"][0]["mode"] = 1.into();
    let lines = parse_bytes(&glb_with(&json, &write::glb(&cube(), None)), Path::new("a.glb"));
    assert!(
        matches!(&lines, Err(MeshError::Unsupported { reason }) if reason.contains("Lines")),
        "{lines:?}"
    );

    let (mut json, _) = glb_parts(&write::glb(&cube(), None));
    json["extensionsUsed"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    json["extensionsRequired"] = serde_json::json!(["KHR_draco_mesh_compression"]);
    json["meshes"][0]["primitives"][0]["extensions"] = serde_json::json!({ "KHR_draco_mesh_compression": { "bufferView": 0, "attributes": { "POSITION": 0 } } });
    let draco = parse_bytes(&glb_with(&json, &write::glb(&cube(), None)), Path::new("a.glb"));
    let message = draco.expect_err("Draco is refused").to_string();
    assert!(message.contains("Draco-compressed") && message.contains("without Draco"), "{message}");
}

/// A GLB with the JSON chunk replaced.
fn glb_with(json: &serde_json::Value, glb: &[u8]) -> Vec<u8> {
    glb_from(json, &glb_parts(glb).1)
}

/// A GLB of these chunks.
fn glb_from(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut text = json.to_string().into_bytes();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = b"glTF".to_vec();
    for v in [2, total as u32, text.len() as u32] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

#[test]
fn gltf_child_transforms_compose_and_strips_are_triangles() {
    // A parent moves by (1, 0, 0), its child scales by 2: the cube lands on [1, 3] in x.
    let (mut json, bin) = glb_parts(&write::glb(&cube(), None));
    json["nodes"] = serde_json::json!([{ "children": [1], "translation": [1.0, 0.0, 0.0] }, { "mesh": 0, "scale": [2.0, 2.0, 2.0] }]);
    let p = prepare(parse_bytes(&glb_from(&json, &bin), Path::new("a.glb")).unwrap()).unwrap();
    assert!((p.mass.volume - 8.0).abs() < 1e-12 && (p.mass.centroid.x - 2.0).abs() < 1e-12);

    // A tetrahedron as one strip of six indices: four triangles, every edge used twice.
    let mut bin = Vec::new();
    for c in [0f32, 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1.] {
        bin.extend_from_slice(&c.to_le_bytes());
    }
    for i in [0u32, 1, 2, 3, 0, 1] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    json["nodes"] = serde_json::json!([{ "mesh": 0 }]);
    json["meshes"][0]["primitives"][0]["mode"] = 5.into();
    json["buffers"][0]["byteLength"] = 72.into();
    json["bufferViews"] = serde_json::json!([
        { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
        { "buffer": 0, "byteOffset": 48, "byteLength": 24 }
    ]);
    json["accessors"][0]["count"] = 4.into();
    json["accessors"][0]["min"] = serde_json::json!([0.0, 0.0, 0.0]);
    json["accessors"][0]["max"] = serde_json::json!([1.0, 1.0, 1.0]);
    json["accessors"][1]["count"] = 6.into();
    let mesh = parse_bytes(&glb_from(&json, &bin), Path::new("strip.glb")).unwrap();
    assert_eq!(mesh.triangles.len(), 4);
    let p = prepare(mesh).unwrap();
    assert!(p.closed && (p.mass.volume - 1.0 / 6.0).abs() < 1e-15, "{:?}", p.mass.volume);
}

#[test]
fn gltf_strided_sparse_and_narrow_accessors_read_and_other_types_are_refused() {
    // The bunny's positions interleaved with 4 spare bytes (stride 16, read by the `gltf`
    // reader), its indices as u16 and as u8 where they fit (read in place), against the packed
    // GLB; then one position replaced through a sparse accessor.
    let mesh = bunny_f32();
    let packed = parse_bytes(&write::glb(&mesh, None), Path::new("a.glb")).unwrap();
    let (mut json, bin) = glb_parts(&write::glb(&mesh, None));
    let vertices = mesh.positions.len();
    let mut strided = Vec::new();
    for p in bin[..12 * vertices].chunks_exact(12) {
        strided.extend_from_slice(p);
        strided.extend_from_slice(&[0xAB; 4]);
    }
    let indices: Vec<u32> =
        bin[12 * vertices..].chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().unwrap())).collect();
    assert!(vertices < 1 << 16, "the bunny's indices fit u16");
    let mut with_u16 = strided.clone();
    indices.iter().for_each(|&i| with_u16.extend_from_slice(&(i as u16).to_le_bytes()));
    json["buffers"][0]["byteLength"] = with_u16.len().into();
    json["bufferViews"] = serde_json::json!([
        { "buffer": 0, "byteOffset": 0, "byteLength": strided.len(), "byteStride": 16 },
        { "buffer": 0, "byteOffset": strided.len(), "byteLength": 2 * indices.len() }
    ]);
    json["accessors"][1]["componentType"] = 5123.into();
    let read = parse_bytes(&glb_from(&json, &with_u16), Path::new("a.glb")).unwrap();
    assert_eq!(triangles(&read), triangles(&packed));

    // A tetrahedron with u8 indices, one corner moved from (0, 0, 0) to (0, 0, -1) by a sparse
    // accessor (read by the `gltf` reader): volume 1/3 instead of 1/6.
    let mut bin = Vec::new();
    for c in [0f32, 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 0., 0., -1.] {
        bin.extend_from_slice(&c.to_le_bytes());
    }
    bin.extend_from_slice(&[0u8, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 0, 0, 0]);
    bin.extend_from_slice(&0u32.to_le_bytes());
    let tetrahedron = |sparse: bool, index_type: u32, position_type: u32| {
        let mut json = json.clone();
        json["buffers"][0]["byteLength"] = bin.len().into();
        json["bufferViews"] = serde_json::json!([
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 60, "byteLength": 12 },
            { "buffer": 0, "byteOffset": 76, "byteLength": 4 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 12 }
        ]);
        json["accessors"][0]["count"] = 4.into();
        json["accessors"][0]["componentType"] = position_type.into();
        json["accessors"][0]["min"] = serde_json::json!([0.0, 0.0, -1.0]);
        json["accessors"][0]["max"] = serde_json::json!([1.0, 1.0, 1.0]);
        if sparse {
            json["accessors"][0]["sparse"] = serde_json::json!({
                "count": 1,
                "indices": { "bufferView": 2, "componentType": 5125 },
                "values": { "bufferView": 3 }
            });
        }
        json["accessors"][1] = serde_json::json!({ "bufferView": 1, "componentType": index_type, "count": 12, "type": "SCALAR" });
        parse_bytes(&glb_from(&json, &bin), Path::new("t.glb"))
            .map(|mesh| prepare(mesh).expect("a solid").mass.volume)
    };
    // glTF component types.
    const U8: u32 = 5121;
    const U16: u32 = 5123;
    const F32: u32 = 5126;
    assert!((tetrahedron(false, U8, F32).unwrap() - 1.0 / 6.0).abs() < 1e-15);
    assert!((tetrahedron(true, U8, F32).unwrap() - 1.0 / 3.0).abs() < 1e-15);
    // Indices stored as floats are not indices: an error, not a guess.
    let floats = tetrahedron(false, F32, F32).expect_err("float indices").to_string();
    assert!(floats.contains("indices of type F32 Scalar, not unsigned integer SCALAR"), "{floats}");
    // Quantized positions (here u16, as KHR_mesh_quantization stores them) are refused with the fix.
    let quantized = tetrahedron(false, U8, U16).expect_err("u16 positions");
    assert!(
        matches!(&quantized, MeshError::Unsupported { reason } if reason.contains("dequantize")),
        "{quantized}"
    );
    let (mut narrow, bin) = glb_parts(&write::glb(&cube(), None));
    narrow["bufferViews"][0]["byteStride"] = 4.into();
    // A stride shorter than an element, which the `gltf` reader panics on.
    let narrow = parse_bytes(&glb_from(&narrow, &bin), Path::new("n.glb")).expect_err("stride 4").to_string();
    assert!(narrow.contains("POSITION has byteStride 4 in buffer view 0, less than its 12-byte"), "{narrow}");
}

fn volume(bytes: &[u8], name: &str) -> f64 {
    let mesh = parse_bytes(bytes, Path::new(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    prepare(mesh).expect("a solid").mass.volume
}

#[test]
fn ply_as_scanners_write_it() {
    // float coordinates among normals and colours, `vertex_index`, an extra element and an
    // extra list on the faces, big-endian.
    let mesh = cube();
    let mut bytes = format!(
        "ply\r\nformat binary_big_endian 1.0\r\ncomment scanner\r\nobj_info unit mm\r\nelement vertex {}\r\n\
         property float nx\r\nproperty float32 x\r\nproperty float y\r\nproperty double z\r\nproperty uchar red\r\n\
         element face {}\r\nproperty list uint8 int32 vertex_index\r\nproperty list uchar float texcoord\r\n\
         element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n",
        mesh.positions.len(),
        mesh.triangles.len()
    )
    .into_bytes();
    for p in &mesh.positions {
        bytes.extend_from_slice(&0f32.to_be_bytes());
        bytes.extend_from_slice(&(p.x as f32).to_be_bytes());
        bytes.extend_from_slice(&(p.y as f32).to_be_bytes());
        bytes.extend_from_slice(&p.z.to_be_bytes());
        bytes.push(200);
    }
    for t in &mesh.triangles {
        bytes.push(3);
        t.iter().for_each(|&i| bytes.extend_from_slice(&(i as i32).to_be_bytes()));
        bytes.push(2);
        bytes.extend_from_slice(&[0u8; 8]);
    }
    bytes.extend_from_slice(&[0u8; 8]);
    assert!((volume(&bytes, "scan.ply") - 1.0).abs() < 1e-15);

    // ASCII with integer coordinates and quads.
    let quads =
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty short x\nproperty short y\nproperty short z\n\
                 element face 6\nproperty list uchar uint vertex_indices\nend_header\n\
                 0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n\
                 4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";
    assert!((volume(quads.as_bytes(), "quads.ply") - 1.0).abs() < 1e-15);
    // Counts and indices written as floats read as the same whole numbers; a fraction, a sign or
    // a word where one stands is an error.
    let as_floats = quads.replace("4 0 3 2 1\n", "4.0 0 3e0 2.0 +1\n");
    assert!((volume(as_floats.as_bytes(), "floats.ply") - 1.0).abs() < 1e-15);
    for (bad, expected) in [
        ("4.5 0 3 2 1\n", "a bad list length"),
        ("4 0 3 2 -1\n", "index"),
        ("4 0 3 2 1.5\n", "index"),
        ("4 0 3 2 one\n", "'one' is not a number"),
        ("4 0 3 2\n", "fewer values"),
    ] {
        let text = quads.replace("4 0 3 2 1\n", bad);
        let error = parse_bytes(text.as_bytes(), Path::new("bad.ply")).expect_err(bad).to_string();
        assert!(error.contains(expected), "{bad}: {error}");
    }

    let truncated = &write::ply(&mesh, PlyEncoding::BinaryLittleEndian)[..300];
    let error = parse_bytes(truncated, Path::new("cut.ply")).expect_err("truncated").to_string();
    assert!(error.contains("not a valid PLY file") && error.contains("ends inside"), "{error}");
}

#[test]
fn off_as_datasets_write_it() {
    let mesh = cube();
    let text = write::off(&mesh);
    // ModelNet glues the counts to the keyword; others add comments and colours.
    let glued = text.replacen("OFF\n", "OFF", 1);
    assert!((volume(glued.as_bytes(), "chair_0001.off") - 1.0).abs() < 1e-15);
    let coloured: String = text
        .replacen("OFF\n", "COFF\n# from a dataset\n\n", 1)
        .lines()
        .enumerate()
        .map(|(i, l)| if i > 3 { format!("{l} 255 0 0 255\n") } else { format!("{l}\n") })
        .collect();
    assert!((volume(coloured.as_bytes(), "c.off") - 1.0).abs() < 1e-15);
    let short = text.replacen("8 12 0", "9 12 0", 1);
    let error = parse_bytes(short.as_bytes(), Path::new("s.off")).expect_err("too few vertices").to_string();
    assert!(error.contains("declares 9 vertices"), "{error}");
}

#[test]
fn blank_and_comment_lines_in_a_long_body_keep_every_line_in_its_element() {
    // Several parallel chunks: lines are numbered from line-end counts first, and renumbered
    // after the first chunk that holds lines without content.
    let mesh = crate::generate::icosphere(6, 1.0);
    let off = write::off(&mesh);
    let ply = String::from_utf8(write::ply(&mesh, PlyEncoding::Ascii)).expect("ASCII PLY");
    assert!(off.len() > 3 * super::text::CHUNK_BYTES, "{} bytes", off.len());
    let clean = triangles(&parse_bytes(off.as_bytes(), Path::new("clean.off")).expect("reads"));
    let lines: Vec<&str> = off.lines().collect();
    let vertices = mesh.positions.len();
    // Gaps in the first vertex chunk, at the vertex/face boundary and in the last chunk.
    let gapped = |gap: &str, at: &[usize]| -> String {
        let mut text = String::new();
        for (i, line) in lines.iter().enumerate() {
            if at.contains(&i) {
                text.push_str(gap);
            }
            text.push_str(line);
            text.push('\n');
        }
        text
    };
    let at = [10, 2 + vertices, lines.len() - 5];
    for gap in ["\n", "# exported by a tool\n", "   \t\n", "\r\n"] {
        let text = gapped(gap, &at);
        let read =
            parse_bytes(text.as_bytes(), Path::new("gaps.off")).unwrap_or_else(|e| panic!("{gap:?}: {e}"));
        assert_eq!(triangles(&read), clean, "{gap:?}");
    }
    // Indented lines are content, read as they stand.
    let indented = off.replace("\n3 ", "\n  3 ");
    let read = parse_bytes(indented.as_bytes(), Path::new("indented.off")).expect("reads");
    assert_eq!(triangles(&read), clean);
    // A bad line after the gaps is reported at its own line.
    let mut broken: Vec<String> = gapped("\n", &at).lines().map(String::from).collect();
    let bad = broken.len() - 3;
    broken[bad] = "3 1 x 2".into();
    let error =
        parse_bytes(broken.join("\n").as_bytes(), Path::new("b.off")).expect_err("a bad face").to_string();
    assert!(error.contains(&format!("line {}:", bad + 1)), "{error}");
    // ASCII PLY takes the same path.
    let header_end = ply.find("end_header\n").expect("a header") + "end_header\n".len();
    let body: String = ply[header_end..].lines().flat_map(|l| [l, "\n", "\n"]).collect();
    let read = parse_bytes(format!("{}{body}", &ply[..header_end]).as_bytes(), Path::new("gaps.ply"))
        .expect("reads");
    assert_eq!(triangles(&read), clean);
}

#[test]
fn stl_truncation_and_ascii_quirks() {
    let mesh = cube();
    let binary = write::binary_stl(&mesh);
    assert!(binary.starts_with(b"solid"), "binary STLs often start with 'solid'");
    let error = parse_bytes(&binary[..binary.len() - 7], Path::new("cut.stl")).expect_err("truncated");
    assert!(error.to_string().contains("a binary STL of 12 triangles has 684 bytes"), "{error}");
    // Two solids in one file, CRLF, upper-case exponents.
    let text = write::ascii_stl(&mesh).replace('\n', "\r\n").replace("1.0", "1.0E+00");
    let two = format!("{text}{}", write::ascii_stl(&Mesh::new(vec![], vec![])));
    assert!((volume(two.as_bytes(), "two.stl") - 1.0).abs() < 1e-15);
    assert!(matches!(
        parse_bytes(b"solid x\nfacet normal 0 0 1\n", Path::new("a.stl")),
        Err(MeshError::Malformed { .. })
    ));
}

#[test]
fn extensions_decide_only_what_content_does_not() {
    let obj = obj_bytes(&cube());
    assert_eq!(detect(&obj, Path::new("cube.stl")), Format::Stl, "an unrecognisable .stl is STL");
    assert_eq!(detect(&obj, Path::new("cube.OBJ")), Format::Obj);
    assert_eq!(detect(&obj, Path::new("cube")), Format::Obj);
    assert_eq!(detect(&write::binary_stl(&cube()), Path::new("cube.obj")), Format::Stl);
    assert_eq!(detect(write::off(&cube()).as_bytes(), Path::new("cube.PLY")), Format::Off);
}

#[test]
fn hostile_headers_are_errors_not_panics_or_huge_allocations() {
    let huge =
        "ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\nproperty double x\n\
                property double y\nproperty double z\nend_header\n";
    let cases: [(&[u8], &str); 7] = [
        (huge.as_bytes(), "a.ply"),
        (b"ply\nformat binary_big_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n\
           element face 1\nproperty list uint int vertex_indices\nend_header\n\xff\xff\xff\xff", "b.ply"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "c.ply"),
        (b"OFF\n18446744073709551615 18446744073709551615 0\n1 2 3\n", "d.off"),
        (b"glTF\x02\x00\x00\x00\xff\xff\xff\xff", "e.glb"),
        (b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"mesh\": 7}]}", "f.gltf"),
        (b"\x00\x01", "g.stl"),
    ];
    for (bytes, name) in cases {
        let error = parse_bytes(bytes, Path::new(name)).expect_err(name);
        assert!(
            matches!(error, MeshError::Malformed { .. } | MeshError::NoFaces { .. }),
            "{name}: {error:?}"
        );
    }
}

/// A cube's GLB with one to three of its numeric fields (counts, offsets, strides, lengths,
/// component types, the draw mode) set to hostile values, 5,000 times: each is read or refused,
/// and nothing panics.
#[test]
fn gltf_hostile_field_values_are_errors_not_panics() {
    let (json, bin) = glb_parts(&write::glb(&cube(), None));
    // Both accessors' and both buffer views' numbers, and the buffer's length.
    let mut fields: Vec<(&str, usize, &str)> = Vec::new();
    for index in 0..2 {
        fields.extend(["count", "byteOffset", "componentType"].map(|f| ("accessors", index, f)));
        fields.extend(["byteStride", "byteOffset", "byteLength"].map(|f| ("bufferViews", index, f)));
    }
    fields.push(("buffers", 0, "byteLength"));
    // Small counts, offsets and strides around the cube's 12-byte elements, every component type
    // code (5120..=5126), and numbers no field can hold.
    let values: Vec<i64> = [0, 1, 2, 3, 4, 5, 8, 11, 12, 13, 16, 24, 36, 95, 96, 97, 143, 144, 252, 256]
        .into_iter()
        .chain(5120..=5126)
        .chain([-1, 1 << 31, 1 << 40])
        .collect();
    let mut rng = crate::rng::SplitMix64::new(5);
    let mut pick = |n: usize| (rng.next_f64() * n as f64) as usize;
    for case in 0..5000 {
        let mut hostile = json.clone();
        for _ in 0..1 + pick(3) {
            let value = values[pick(values.len())];
            match pick(fields.len() + 1) {
                k if k < fields.len() => {
                    let (list, index, field) = fields[k];
                    hostile[list][index][field] = value.into();
                }
                _ => hostile["meshes"][0]["primitives"][0]["mode"] = value.rem_euclid(8).into(),
            }
        }
        let bytes = glb_from(&hostile, &bin);
        let read = std::panic::catch_unwind(|| parse_bytes(&bytes, Path::new("hostile.glb")).map(prepare));
        assert!(read.is_ok(), "case {case} panicked: {hostile}");
    }
}

/// The fields the `gltf` reader does unchecked arithmetic on (`offset + stride·(count − 1) +
/// size`): an index accessor of count 0 with a stride (the hostile case that overflowed), counts
/// and offsets past `usize` and a sparse count of 0. Each is an error before the reader runs; the
/// crate is built with overflow checks in every profile (Cargo.toml), so a wrap would panic here.
#[test]
fn gltf_accessor_fields_the_reader_computes_with_are_checked_first() {
    let (json, bin) = glb_parts(&write::glb(&cube(), None));
    let cases: [(&str, usize, &str, serde_json::Value); 5] = [
        ("accessors", 1, "count", 0.into()),
        ("accessors", 0, "count", 0.into()),
        ("accessors", 1, "count", (1u64 << 62).into()),
        ("accessors", 0, "byteOffset", u64::MAX.into()),
        ("bufferViews", 1, "byteOffset", u64::MAX.into()),
    ];
    for (list, index, field, value) in cases {
        for stride in [None, Some(95)] {
            let mut hostile = json.clone();
            hostile[list][index][field] = value.clone();
            if let Some(stride) = stride {
                hostile["bufferViews"][1]["byteStride"] = stride.into();
            }
            let bytes = glb_from(&hostile, &bin);
            let read = std::panic::catch_unwind(|| parse_bytes(&bytes, Path::new("hostile.glb")));
            let read = read
                .unwrap_or_else(|_| panic!("{list}[{index}].{field} = {value}, stride {stride:?} panicked"));
            assert!(read.is_err(), "{list}[{index}].{field} = {value}, stride {stride:?}");
        }
    }
    let mut sparse = json.clone();
    sparse["accessors"][0]["sparse"] = serde_json::json!({
        "count": 0,
        "indices": { "bufferView": 1, "componentType": 5125 },
        "values": { "bufferView": 0 }
    });
    let read = std::panic::catch_unwind(|| parse_bytes(&glb_from(&sparse, &bin), Path::new("s.glb")));
    assert!(read.expect("no panic").is_err());
}

/// Every format's cube with one to four bytes replaced, inserted or removed, or cut short, 4,000
/// times per file: each is read and prepared, or refused, and nothing panics. The bytes are
/// those that matter to the readers (digits, signs, line ends, comment and separator bytes,
/// NUL, non-UTF-8, the letters of keywords, NaN and infinity).
#[test]
fn corrupted_files_of_every_format_are_errors_not_panics() {
    let mesh = cube();
    let files: [(&str, Vec<u8>); 8] = [
        ("a.stl", write::binary_stl(&mesh)),
        ("a.stl", write::ascii_stl(&mesh).into_bytes()),
        ("a.off", write::off(&mesh).into_bytes()),
        ("a.ply", write::ply(&mesh, PlyEncoding::Ascii)),
        ("a.ply", write::ply(&mesh, PlyEncoding::BinaryLittleEndian)),
        ("a.ply", write::ply(&mesh, PlyEncoding::BinaryBigEndian)),
        ("a.obj", obj_bytes(&mesh)),
        ("a.glb", write::glb(&mesh, None)),
    ];
    let alphabet = b"0123456789 -+.eE\n\r\t#/\\\x00\xff\xc3vfnaNIxyz";
    let mut rng = crate::rng::SplitMix64::new(9);
    let mut pick = |n: usize| (rng.next_f64() * n as f64) as usize;
    for (name, file) in &files {
        for case in 0..4000 {
            let mut bytes = file.clone();
            for _ in 0..1 + pick(4) {
                if bytes.len() < 2 {
                    break;
                }
                let at = pick(bytes.len());
                match pick(4) {
                    0 => bytes[at] = alphabet[pick(alphabet.len())],
                    1 => bytes.insert(at, alphabet[pick(alphabet.len())]),
                    2 => drop(bytes.remove(at)),
                    _ => bytes.truncate(at),
                }
            }
            let read = std::panic::catch_unwind(|| parse_bytes(&bytes, Path::new(name)).map(prepare));
            assert!(read.is_ok(), "{name}, case {case} panicked: {:?}", String::from_utf8_lossy(&bytes));
        }
    }
}

/// Numbers at the edges of f64 (huge, denormal, NaN, infinite, past u32) put in place of one to
/// three numbers of a closed cube, an open one and a cube with a cavity, in every text format and
/// binary PLY, 1,500 times per file: each is read and prepared, or refused, and nothing panics.
#[test]
fn extreme_numbers_in_every_format_are_errors_not_panics() {
    use crate::mesh::test_shapes::{box_mesh, merge, with_open_top};
    let cavity = box_mesh(Point3::new(0.2, 0.2, 0.2), Point3::new(0.8, 0.8, 0.8));
    let meshes = [cube(), with_open_top(cube()), merge(&[cube(), cavity])];
    let words: [&[u8]; 16] = [
        b"1e308",
        b"-1e308",
        b"1e-320",
        b"4e-310",
        b"1e-300",
        b"nan",
        b"inf",
        b"-0",
        b"99999999999",
        b"4294967295",
        b"-1",
        b"0",
        b"1",
        b"0.5",
        b"1e-270",
        b"2.5e-308",
    ];
    let doubles = [1e308, -1e308, 1e-320, 4e-310, f64::NAN, 1e-300, 2.5e-308, 1e222];
    let mut rng = crate::rng::SplitMix64::new(21);
    let mut pick = |n: usize| (rng.next_f64() * n as f64) as usize;
    for mesh in &meshes {
        let text: [(&str, Vec<u8>); 4] = [
            ("a.stl", write::ascii_stl(mesh).into_bytes()),
            ("a.off", write::off(mesh).into_bytes()),
            ("a.ply", write::ply(mesh, PlyEncoding::Ascii)),
            ("a.obj", obj_bytes(mesh)),
        ];
        let binary = write::ply(mesh, PlyEncoding::BinaryLittleEndian);
        let header = binary.windows(11).position(|w| w == b"end_header\n").expect("a header") + 11;
        let check = |name: &str, bytes: &[u8]| {
            let read = std::panic::catch_unwind(|| parse_bytes(bytes, Path::new(name)).map(prepare));
            assert!(read.is_ok(), "{name} panicked: {:?}", String::from_utf8_lossy(bytes));
        };
        for (name, file) in &text {
            // Where each word starts.
            let starts: Vec<usize> = (1..file.len())
                .filter(|&i| file[i - 1].is_ascii_whitespace() && !file[i].is_ascii_whitespace())
                .collect();
            for _ in 0..1500 {
                let mut bytes = file.clone();
                // From the last word back, so that the earlier starts still hold.
                let mut chosen: Vec<usize> = (0..1 + pick(3)).map(|_| starts[pick(starts.len())]).collect();
                chosen.sort_unstable();
                chosen.dedup();
                for &start in chosen.iter().rev() {
                    let end =
                        (start..bytes.len()).find(|&i| bytes[i].is_ascii_whitespace()).unwrap_or(bytes.len());
                    bytes.splice(start..end, words[pick(words.len())].iter().copied());
                }
                check(name, &bytes);
            }
        }
        for _ in 0..1500 {
            let mut bytes = binary.clone();
            for _ in 0..1 + pick(3) {
                // One vertex coordinate (8 bytes each, three to a vertex, before the faces).
                let at = header + 8 * pick(3 * mesh.positions.len());
                bytes[at..at + 8].copy_from_slice(&doubles[pick(doubles.len())].to_le_bytes());
            }
            check("b.ply", &bytes);
        }
    }
}
