//! Files whose first bytes lie about their format: a valid binary STL whose free 80-byte header
//! begins with `ply`, `OFF` or `glTF` (exporters put any text there) is read as the STL its exact
//! size of 84 + 50·n bytes says it is; a GLB is recognised by its magic only with a length field
//! equal to the file's length.

use std::path::Path;

use cutsim::mesh::formats::write;
use cutsim::mesh::{parse_bytes, read_mesh};

fn cube_stl() -> Vec<u8> {
    let cube =
        read_mesh(&Path::new(env!("CARGO_MANIFEST_DIR")).join("objects/cube.obj"), 10).expect("the cube");
    write::binary_stl(&cube)
}

#[test]
fn a_binary_stl_whose_header_begins_like_another_format_is_read_as_stl() {
    for header in [
        &b"ply\nformat ascii 1.0\n"[..],
        b"OFF\n8 12 0\n",
        b"glTF\x02\x00\x00\x00\x10\x00\x00\x00",
        b" OFF 3 1 0",
    ] {
        let mut stl = cube_stl();
        stl[..header.len()].copy_from_slice(header);
        for name in ["cube.stl", "cube.bin", "cube.ply"] {
            let mesh = parse_bytes(&stl, Path::new(name))
                .unwrap_or_else(|e| panic!("{:?} as {name}: {e}", String::from_utf8_lossy(header)));
            assert_eq!(mesh.triangles.len(), 12, "{:?}", String::from_utf8_lossy(header));
        }
    }
}

#[test]
fn the_glb_magic_counts_only_with_its_length_field() {
    let cube = parse_bytes(&cube_stl(), Path::new("cube.stl")).unwrap();
    let glb = write::glb(&cube, None);
    assert_eq!(parse_bytes(&glb, Path::new("cube.bin")).expect("a GLB").triangles.len(), 12);
    // The same bytes with one byte more: the length field no longer matches, so the magic alone
    // does not make it a GLB, and as a .obj it is refused as not OBJ (not read as a glTF).
    let mut longer = glb.clone();
    longer.push(b'\n');
    let error = parse_bytes(&longer, Path::new("cube.obj")).expect_err("not a GLB by its length").to_string();
    assert!(error.contains("not an OBJ file"), "{error}");
}
