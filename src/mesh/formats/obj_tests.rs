//! Each quirk as an exporter writes it, and the parallel reader against a plain one.

use super::*;
use crate::mesh::prepare;

/// The unit cube's eight corners, as every exporter lists them.
const CUBE_VERTICES: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";
/// Its six outward quads.
const CUBE_FACES: &str = "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

fn volume_of(bytes: &[u8]) -> f64 {
    let mesh = parse_obj(bytes).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(bytes)));
    prepare(mesh).expect("a cube").mass.volume
}

fn cube_with(header: &[u8], vertices: &str, faces: impl AsRef<[u8]>) -> Vec<u8> {
    [header, vertices.as_bytes(), faces.as_ref()].concat()
}

#[test]
fn polygons_are_fanned_and_groups_merged() {
    let text = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng a\nf 1 2 3 4\ng b\nf 1/1 3/1 2/1\n";
    let mesh = parse_obj(text).unwrap();
    assert_eq!(mesh.triangles, [[0, 1, 2], [0, 2, 3], [0, 2, 1]]);
}

#[test]
fn latin1_comments_names_and_mtllib_are_tolerated() {
    // Blender 2.7x on a Windows machine with a Latin-1 file name.
    let header = b"# Blender v2.79 (sub 0) OBJ File: 'caf\xe9.blend'\nmtllib caf\xe9.mtl\no W\xfcrfel_Cube\n";
    let file = cube_with(
        header,
        CUBE_VERTICES,
        [&b"usemtl Mat\xe9riau\ns off\n"[..], CUBE_FACES.as_bytes()].concat(),
    );
    assert!((volume_of(&file) - 1.0).abs() < 1e-15);
}

#[test]
fn bare_usemtl_and_mtllib_are_ignored() {
    let file = cube_with(b"mtllib\nusemtl\n", CUBE_VERTICES, format!("usemtl\n{CUBE_FACES}"));
    assert!((volume_of(&file) - 1.0).abs() < 1e-15);
}

#[test]
fn a_bom_does_not_hide_the_first_vertex() {
    // Notepad-style UTF-8 with a BOM, and an unused vertex last: losing the first vertex would
    // shift every index by one and give a volume of 1.25.
    let vertices = format!("{CUBE_VERTICES}v 0.5 0.5 2\n");
    let file = cube_with(b"\xEF\xBB\xBF", &vertices, CUBE_FACES);
    assert_eq!(parse_obj(&file).unwrap().positions.len(), 9);
    assert!((volume_of(&file) - 1.0).abs() < 1e-15, "{}", volume_of(&file));
}

#[test]
fn backslash_continues_a_line_with_lf_or_crlf() {
    let faces = CUBE_FACES.replacen("f 1 4 3 2\n", "f 1 4 \\\n3 2\n", 1).replacen("f 5 6", "f 5 \\\r\n6", 1);
    let file = cube_with(b"", CUBE_VERTICES, &faces);
    assert_eq!(parse_obj(&file).unwrap().triangles.len(), 12);
    assert!((volume_of(&file) - 1.0).abs() < 1e-15);
}

#[test]
fn homogeneous_w_and_vertex_colours_are_read_past() {
    let w: String = CUBE_VERTICES.lines().map(|l| format!("{l} 1.0\n")).collect();
    let rgb: String = CUBE_VERTICES.lines().map(|l| format!("{l} 0.8 0.2 0.1\n")).collect();
    for vertices in [w, rgb] {
        assert!((volume_of(&cube_with(b"", &vertices, CUBE_FACES)) - 1.0).abs() < 1e-15);
    }
}

#[test]
fn negative_indices_count_back_from_the_last_vertex() {
    // Each face right after its own vertices, as streaming exporters write it.
    let mut file = String::new();
    for face in CUBE_FACES.lines() {
        for index in face.split_whitespace().skip(1) {
            let i: usize = index.parse().unwrap();
            file.push_str(CUBE_VERTICES.lines().nth(i - 1).unwrap());
            file.push('\n');
        }
        file.push_str("f -4 -3 -2 -1\n");
    }
    let mesh = parse_obj(file.as_bytes()).unwrap();
    assert_eq!((mesh.positions.len(), mesh.triangles.len()), (24, 12));
    assert!((volume_of(file.as_bytes()) - 1.0).abs() < 1e-15);
}

#[test]
fn points_lines_normals_and_texture_coordinates_are_ignored() {
    let extra = "vn 0 0 1\nvt 0.5 0.5\np 1 2\nl 1 2 3\ncstype bezier\n";
    let faces = CUBE_FACES
        .replace("f 1 4 3 2", "f 1/1/1 4/1/1 3/1/1 2/1/1")
        .replace("f 5 6 7 8", "f 5//1 6//1 7//1 8//1");
    let file = cube_with(extra.as_bytes(), CUBE_VERTICES, &faces);
    assert_eq!(parse_obj(&file).unwrap().triangles.len(), 12);
    assert!((volume_of(&file) - 1.0).abs() < 1e-15);
}

#[test]
fn windows_line_ends_and_trailing_comments() {
    let file = cube_with(
        b"# exported\r\n",
        &CUBE_VERTICES.replace('\n', " # corner\r\n"),
        CUBE_FACES.replace('\n', "\r\n"),
    );
    assert!((volume_of(&file) - 1.0).abs() < 1e-15);
}

#[test]
fn errors_name_the_line() {
    assert_eq!(
        parse_obj(b"v 0 0 0\nv 1 x 0\n"),
        Err(MeshError::NotObj { reason: "line 2: 'x' is not a number".into() })
    );
    assert_eq!(
        // Line numbers count the file's lines, continued ones too.
        parse_obj(b"# a\nv 1 \\\n0 0\nv 1 0\n"),
        Err(MeshError::NotObj { reason: "line 4: a 'v' line needs x, y and z".into() })
    );
    assert_eq!(parse_obj(b"v 0 0 0\nf 1 0 1\n"), Err(MeshError::IndexOutOfRange));
    assert_eq!(parse_obj(b"v 0 0 0\nf 1 -7 1\n"), Err(MeshError::IndexOutOfRange));
    assert_eq!(parse_obj(b"v 0 0 0\nf 1 99999999999 1\n"), Err(MeshError::IndexOutOfRange));
    assert!(matches!(parse_obj(b"\x7fELF\x02\x01\x00\x00"), Err(MeshError::NotObj { .. })));
    assert_eq!(parse_obj(b" \n\n"), Err(MeshError::NotObj { reason: "the file is empty".into() }));
    assert_eq!(parse_obj(b"hello\n"), Err(MeshError::NotObj { reason: "it has no 'v' or 'f' lines".into() }));
}

#[test]
fn chunks_join_into_the_same_mesh_as_one_pass() {
    // Many chunks, with negative indices that reach back across chunk boundaries.
    let n = 400_000;
    let mut relative = String::new();
    let mut absolute = String::new();
    for i in 0..n {
        let line = format!("v {i}.25 {} 0.5\n", i % 7);
        relative.push_str(&line);
        absolute.push_str(&line);
        if i >= 3 && i % 2 == 0 {
            relative.push_str("f -1 -3 -4 -2\n");
            absolute.push_str(&format!("f {} {} {} {}\n", i + 1, i - 1, i - 2, i));
        }
    }
    assert!(relative.len() > 3 * super::super::text::CHUNK_BYTES);
    let a = parse_obj(relative.as_bytes()).unwrap();
    assert_eq!(a, parse_obj(absolute.as_bytes()).unwrap());
    assert_eq!(a.positions.len(), n);
    assert_eq!(a.positions[n - 1], Point3::new((n - 1) as f64 + 0.25, ((n - 1) % 7) as f64, 0.5));
}

#[test]
fn words_end_at_whitespace_comments_and_line_ends_only() {
    // A number glued to a comment is read; one glued to anything else is refused, whole.
    let mesh = parse_obj(b"v 0 0 0#a\nv 1 0 0\t# b\nv 0 1 0\r\nf 1/4/2 2//9 3#c\n").unwrap();
    assert_eq!((mesh.positions.len(), mesh.triangles), (3, vec![[0, 1, 2]]));
    let refused = |text: &[u8]| match parse_obj(text) {
        Err(MeshError::NotObj { reason }) => reason,
        other => panic!("{other:?}"),
    };
    assert_eq!(refused(b"v 1.5e 0 0\n"), "line 1: '1.5e' is not a number");
    assert_eq!(refused(b"v 0 1,5 0\n"), "line 1: '1,5' is not a number");
    assert_eq!(refused(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3a/1\n"), "line 4: '3a/1' is not a vertex index");
    assert_eq!(refused(b"v 0 0 # 0\n"), "line 1: a 'v' line needs x, y and z");
}
