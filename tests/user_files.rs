//! The object as the user has it: a glTF is turned z-up from y-up (or from `--up`), `--size keep`
//! keeps the file's size in `--units`, files of one stem keep their extensions in their names,
//! and the files a folder holds that cutsim does not read are summed up on stderr.

mod common;

use common::{eval, f, row};
use cutsim::mesh::formats::write;
use cutsim::mesh::Mesh;
use nalgebra::Point3;
use serde_json::Value;

/// A box with a notch: the L of (0,0) (3,0) (3,1) (2,1) (2,2) (0,2) in xy, 1.25 high, its corners
/// times `scale` (exact in f32, as GLB stores them), z-up and outward. It has no symmetry, so a
/// wrong up axis moves its plane and its placement.
fn notched_box(scale: f64) -> Mesh {
    let outline = [[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [2.0, 1.0], [2.0, 2.0], [0.0, 2.0]];
    let n = outline.len() as u32;
    let positions = [0.0, 1.25]
        .iter()
        .flat_map(|&z| outline.iter().map(move |&[x, y]| Point3::new(x * scale, y * scale, z * scale)))
        .collect();
    // The L fanned from its reflex corner (3), below turned down, above up, and the sides.
    let fan = [[3, 4, 5], [3, 5, 0], [3, 0, 1], [3, 1, 2]];
    let mut triangles: Vec<[u32; 3]> = fan.iter().map(|&[a, b, c]| [a, c, b]).collect();
    triangles.extend(fan.iter().map(|&[a, b, c]| [a + n, b + n, c + n]));
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.extend([[i, j, j + n], [i, j + n, i + n]]);
    }
    Mesh::new(positions, triangles)
}

/// `mesh` (z-up) as Blender's glTF exporter writes it, y-up: (x, y, z) → (x, z, −y).
fn y_up(mesh: &Mesh) -> Mesh {
    let positions = mesh.positions.iter().map(|p| Point3::new(p.x, p.z, -p.y)).collect();
    Mesh::new(positions, mesh.triangles.clone())
}

/// A row without what may differ between two files of one model: names, the file, timings.
fn comparable(row: &Value) -> Value {
    let mut row = row.clone();
    let map = row.as_object_mut().expect("a row is an object");
    map.retain(|key, _| {
        !(key == "object" || key == "file" || key.starts_with("input_") || key.ends_with("_ms"))
    });
    row
}

#[test]
fn the_same_model_as_y_up_glb_and_z_up_ply_gives_the_same_row() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let model = notched_box(0.0625);
    let (glb, ply) = (dir.path().join("notch.glb"), dir.path().join("notch.ply"));
    std::fs::write(&glb, write::glb(&y_up(&model), None)).unwrap();
    std::fs::write(&ply, write::ply(&model, write::PlyEncoding::BinaryLittleEndian)).unwrap();

    let (output, rows, _out) = eval(&[glb.clone(), ply], &["-q"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let (from_glb, from_ply) = (row(&rows, "notch.glb"), row(&rows, "notch.ply"));
    assert_eq!((&from_glb["input_up"], &from_ply["input_up"]), (&"y".into(), &"z".into()));
    assert!(f(from_ply, "targets") > 0.0 && f(from_ply, "feasible_pct") > 0.0, "{from_ply}");
    assert_eq!(comparable(from_glb), comparable(from_ply));

    // Read in its own axes, the GLB is another object: the plane and the placement move.
    let (output, rows, _out) = eval(&[glb], &["-q", "--up", "z"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let lying = row(&rows, "notch");
    assert_eq!(lying["input_up"], "z");
    assert_ne!(comparable(lying), comparable(from_ply));
    assert_ne!(
        (f(lying, "plane_ny"), f(lying, "plane_nz")),
        (f(from_ply, "plane_ny"), f(from_ply, "plane_nz"))
    );
}

#[test]
fn a_kept_size_is_the_files_in_its_units() {
    let dir = tempfile::tempdir().expect("a temp dir");
    // 30 × 20 × 12.5 mm, written in millimetres.
    let tiny = dir.path().join("finger.ply");
    std::fs::write(&tiny, write::ply(&notched_box(10.0), write::PlyEncoding::Ascii)).unwrap();
    let (output, rows, _out) = eval(&[tiny], &["-q", "--size", "keep", "--units", "mm"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let finger = row(&rows, "finger");
    assert_eq!(f(finger, "transform_scale"), 0.001);
    assert!(f(finger, "targets") > 0.0, "{finger}");

    // 3 × 2 × 1.25 m, beyond the IRB 120's reach of 0.58 m: evaluated, with the far targets
    // skipped for reach.
    let huge = dir.path().join("crate.stl");
    std::fs::write(&huge, write::binary_stl(&notched_box(1.0))).unwrap();
    let (output, rows, out) = eval(&[huge], &["-q", "--size", "keep"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let big = row(&rows, "crate");
    assert_eq!((&big["status"], f(big, "transform_scale")), (&"ok".into(), 1.0));
    assert!(f(big, "infeasible_reach") > 0.0, "{big}");
    let metrics = std::fs::read_to_string(out.path().join("metrics.json")).unwrap();
    let config: Value = serde_json::from_str::<Value>(&metrics).unwrap()["config"].clone();
    assert_eq!(config["robot"]["size"], serde_json::json!({"keep": "m"}));
}

#[test]
fn files_of_one_stem_keep_their_extensions_and_skipped_files_are_summed_up() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let model = notched_box(0.0625);
    for (name, bytes) in [
        ("monkey.glb", write::glb(&y_up(&model), None)),
        ("monkey.ply", write::ply(&model, write::PlyEncoding::Ascii)),
        ("monkey.stl", write::binary_stl(&model)),
        ("arm.urdf", b"<robot/>".to_vec()),
        ("gripper.urdf", b"<robot/>".to_vec()),
        ("link.dae", b"<COLLADA/>".to_vec()),
        (".hidden", b"".to_vec()),
    ] {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let (output, rows, _out) = eval(&[dir.path().to_path_buf()], &["--no-robot"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let names: Vec<&str> = rows.iter().filter_map(|r| r["object"].as_str()).collect();
    assert_eq!(names, ["monkey.glb", "monkey.ply", "monkey.stl"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let skipped: Vec<&str> = stderr.lines().filter(|l| l.starts_with("skipped")).collect();
    assert_eq!(skipped, ["skipped 3 files: 2 .urdf, 1 .dae"], "{stderr}");
}
