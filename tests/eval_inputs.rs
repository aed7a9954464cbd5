//! `cutsim eval` on good and hostile inputs: every row says what happened, with numbers.

mod common;

use common::{cutsim, eval, f, fixture, object, row};

#[test]
fn cube_is_halved_exactly_and_tracked() {
    let (output, rows, _dir) = eval(&[object("cube.obj")], &[]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let cube = row(&rows, "cube");
    assert_eq!(cube["status"], "ok");
    assert_eq!(cube["triangles"], 12);
    assert_eq!(f(cube, "volume"), 1.0);
    assert_eq!(f(cube, "re_v_pct"), 0.0);
    assert_eq!(cube["loops"], 1);
    assert!((f(cube, "cap_area") - 1.0).abs() < 1e-12);
    assert!(f(cube, "mean_tool_distance_mm") <= 0.1);
    assert_eq!(cube["limit_violations"], 0);
}

#[test]
fn bunny_is_closed_and_halved_to_rounding() {
    let (output, rows, _dir) = eval(&[object("bunny.obj")], &["--no-robot"]);
    assert!(output.status.success());
    let bunny = row(&rows, "bunny");
    assert_eq!(bunny["closed"], true);
    assert_eq!(bunny["repaired"], false);
    assert_eq!(bunny["shells"], 1);
    assert!(f(bunny, "re_v_pct") <= 1e-10, "{bunny}");
    assert!(f(bunny, "volume_balance").abs() <= 1e-12);
    assert!(bunny["mean_tool_distance_mm"].is_null(), "no robot stage with --no-robot");
}

#[test]
fn teapot_is_repaired_with_a_warning() {
    let (output, rows, _dir) = eval(&[object("teapot.obj")], &["--no-robot"]);
    assert!(output.status.success());
    let teapot = row(&rows, "teapot");
    assert_eq!(teapot["closed"], false);
    assert_eq!(teapot["repaired"], true);
    // Four crossing shells as loaded; resolved into one union.
    assert_eq!(teapot["shells"], 1);
    let warnings = teapot["warnings"].to_string();
    assert!(warnings.contains("open mesh: filled 6 holes"), "{warnings}");
    assert!(warnings.contains("cross each other: resolved into the solid"), "{warnings}");
    assert!(f(teapot, "re_v_pct") <= 1e-10);
}

#[test]
fn triangle_soup_is_welded() {
    let (output, rows, _dir) = eval(&[fixture("soup_box_2x1x1.obj")], &["--no-robot"]);
    assert!(output.status.success());
    let soup = row(&rows, "soup_box_2x1x1");
    assert_eq!(soup["vertices"], 8);
    assert_eq!(soup["closed"], true);
    assert!((f(soup, "volume") - 2.0).abs() < 1e-12);
    assert!(soup["warnings"].to_string().contains("welded 28 coincident positions"));
    // The cut goes across the long (x) side.
    assert!(
        (f(soup, "plane_nx").abs() - 1.0).abs() < 1e-12 && (f(soup, "plane_d").abs() - 1.0).abs() < 1e-12
    );
}

#[test]
fn inward_mesh_is_turned_out() {
    let (output, rows, _dir) = eval(&[fixture("inward_cube.obj")], &["--no-robot"]);
    assert!(output.status.success());
    let cube = row(&rows, "inward_cube");
    assert_eq!(f(cube, "volume"), 1.0);
    assert_eq!(cube["repaired"], true);
}

#[test]
fn hole_is_filled() {
    let (output, rows, _dir) = eval(&[fixture("open_top_cube.obj")], &["--no-robot"]);
    assert!(output.status.success());
    let cube = row(&rows, "open_top_cube");
    assert_eq!(cube["closed"], false);
    assert_eq!(cube["repaired"], true);
    assert!((f(cube, "volume") - 1.0).abs() < 1e-15);
    assert!(cube["warnings"].to_string().contains("filled 1 holes (boundary loops of 4 edges)"));
}

#[test]
fn non_manifold_edge_is_reported_and_cut() {
    let (output, rows, _dir) = eval(&[fixture("two_cubes_sharing_an_edge.obj")], &["--no-robot"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let pair = row(&rows, "two_cubes_sharing_an_edge");
    assert_eq!(pair["status"], "ok");
    assert!((f(pair, "volume") - 2.0).abs() < 1e-12);
    assert!(pair["warnings"].to_string().contains("1 non-manifold edges"));
    assert!(f(pair, "re_v_pct") <= 1e-10);
}

#[test]
fn bad_files_are_per_object_errors_and_the_batch_goes_on() {
    let inputs = [
        object("cube.obj"),
        fixture("not_obj.bin"),
        fixture("empty.obj"),
        fixture("nan_vertex.obj"),
        fixture("no_such_file.obj"),
        fixture("inward_cube.obj"),
    ];
    let (output, rows, dir) = eval(&inputs, &["--no-robot", "-v"]);
    assert_eq!(output.status.code(), Some(3), "an object failed: exit 3, not bad usage");
    let names: Vec<&str> = rows.iter().filter_map(|r| r["object"].as_str()).collect();
    assert_eq!(
        names,
        ["cube", "not_obj", "empty", "nan_vertex", "no_such_file", "inward_cube"],
        "input order"
    );
    assert_eq!(row(&rows, "cube")["status"], "ok");
    assert_eq!(row(&rows, "inward_cube")["status"], "ok");
    let error = |name: &str| {
        let r = row(&rows, name);
        assert_eq!(r["status"], "error");
        r["error"].as_str().unwrap_or_default().to_string()
    };
    assert!(error("not_obj").contains("not_obj.bin: not an OBJ file (it contains binary data)"));
    assert!(error("empty").contains("empty.obj: not an OBJ file (the file is empty)"));
    assert!(error("nan_vertex").contains("vertex 4 has a non-finite coordinate"));
    assert!(error("no_such_file").contains("no_such_file.obj: file not found"));
    // Every failure is counted by its stage.
    for name in ["not_obj", "empty", "nan_vertex", "no_such_file"] {
        assert_eq!(row(&rows, name)["error_stage"], "load", "{name}");
    }
    assert!(row(&rows, "cube")["error_stage"].is_null());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("evaluated 6 objects (4 failed)"), "{stderr}");
    // -v says what went wrong as each object finishes, not only at the end, and the summary
    // names the results folder as a folder.
    assert!(stderr.contains("not_obj: error in load: not an OBJ file (it contains binary data)"), "{stderr}");
    assert!(stderr.contains("no_such_file: error in load: file not found"), "{stderr}");
    assert!(stderr.contains(&format!("results in {}/", dir.path().display())), "{stderr}");
}

#[test]
fn usage_errors_name_the_flag() {
    let out = tempfile::tempdir().expect("a temp dir");
    for (flag, value, says) in [
        ("--at", "2,0,0", "beyond the ABB IRB 120's reach"),
        ("--tool-length", "0", "--tool-length"),
        ("--tool-offset", "0,0,150", "within ±1 m (give metres)"),
        ("--tool-offset", "0,0,0,0,90,0", "turned 90.0° from the flange axis"),
        ("--tool-offset", "0.1,0", "give X,Y,Z in metres"),
        ("--spacing", "nan", "--spacing"),
        ("--plane", "normal:0,0,0", "--plane"),
    ] {
        let output = cutsim()
            .args(["eval", "objects/cube.obj", "--out"])
            .arg(out.path())
            .arg(format!("{flag}={value}"))
            .output()
            .expect("cutsim runs");
        assert_eq!(output.status.code(), Some(2), "{flag}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(says), "{flag}: {stderr}");
    }
}

#[test]
fn export_writes_closed_halves_and_tracks_with_fk_consistent_joints() {
    let out = tempfile::tempdir().expect("a temp dir");
    let export = out.path().join("export");
    cutsim()
        .args(["eval", "objects/cube.obj", "--out"])
        .arg(out.path())
        .arg("--export")
        .arg(&export)
        .assert()
        .success();
    for file in ["cube.above.obj", "cube.below.obj", "cube.loops.csv", "cube.path.csv", "cube.joints.csv"] {
        assert!(export.join(file).is_file(), "{file}");
    }
    let above = cutsim::mesh::load(&export.join("cube.above.obj")).expect("the half loads");
    assert!(above.closed, "the exported half is closed as written");
    assert!((above.mass.volume - 0.5).abs() < 1e-15);
}

#[test]
fn generate_refuses_bad_requests_with_exit_code_2() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let file = dir.path().join("a_file");
    std::fs::write(&file, "x").expect("write");
    for (args, says) in [
        (vec![file.to_string_lossy().into_owned()], "not a directory"),
        (vec![dir.path().display().to_string(), "--family".into(), "dodecahedron".into()], "torus"),
        (vec![dir.path().display().to_string(), "--resolution".into(), "3".into()], "4"),
    ] {
        let output = cutsim().arg("generate").args(&args).output().expect("cutsim runs");
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr).to_lowercase();
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
    let output = cutsim().arg("generate").arg(dir.path()).args(["--family", "cube"]).output().expect("runs");
    assert!(output.status.success());
    let cube = cutsim::mesh::load(&dir.path().join("cube.obj")).expect("a generated cube loads");
    assert_eq!((cube.mesh.triangles.len(), cube.closed, cube.mass.volume), (12, true, 1.0));
}

#[test]
fn a_folder_of_datasets_formats_is_searched_recursively_with_names_from_the_path() {
    use cutsim::mesh::formats::write;
    let data = tempfile::tempdir().expect("a temp dir");
    let cube = cutsim::mesh::read_mesh(&object("cube.obj"), 10).expect("the cube");
    let write_to = |relative: &str, bytes: &[u8]| {
        let path = data.path().join(relative);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, bytes).unwrap();
    };
    write_to("thingi/cube.STL", &write::binary_stl(&cube));
    write_to("modelnet/chair/chair_0001.off", write::off(&cube).as_bytes());
    write_to("scans/cube.ply", &write::ply(&cube, write::PlyEncoding::BinaryLittleEndian));
    write_to("objaverse/cube.glb", &write::glb(&cube, None));
    write_to("cube.obj", &std::fs::read(object("cube.obj")).unwrap());
    write_to("notes.txt", b"not a mesh");
    let fifo = data.path().join("pipe.obj");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs").success());

    let (output, rows, _dir) = eval(&[data.path().to_path_buf()], &["--no-robot"]);
    let names: Vec<&str> = rows.iter().filter_map(|r| r["object"].as_str()).collect();
    assert_eq!(
        names,
        ["cube", "modelnet__chair__chair_0001", "objaverse__cube", "pipe", "scans__cube", "thingi__cube"],
        "sorted by relative path, every format, not the .txt"
    );
    for name in ["cube", "modelnet__chair__chair_0001", "objaverse__cube", "scans__cube", "thingi__cube"] {
        assert_eq!(row(&rows, name)["status"], "ok", "{name}");
        assert!((f(row(&rows, name), "volume") - 1.0).abs() < 1e-12, "{name}");
    }
    // The FIFO is refused without blocking the batch.
    let pipe = row(&rows, "pipe")["error"].as_str().unwrap_or_default().to_string();
    assert!(pipe.contains("pipe.obj: not a regular file (it is a FIFO"), "{pipe}");
    assert_eq!(output.status.code(), Some(3), "a failed object");
}

#[test]
fn the_input_cap_is_checked_before_reading_and_names_its_flag() {
    let data = tempfile::tempdir().expect("a temp dir");
    let big = data.path().join("padded.obj");
    let mut bytes = std::fs::read(object("cube.obj")).unwrap();
    bytes.extend(std::iter::repeat_n(b"# padding\n".as_slice(), 150_000).flatten());
    std::fs::write(&big, &bytes).unwrap();
    let (_, rows, _dir) = eval(std::slice::from_ref(&big), &["--no-robot", "--max-input-mb", "1"]);
    let error = row(&rows, "padded")["error"].as_str().unwrap_or_default().to_string();
    assert!(error.contains("over the input cap of 1 MB; raise it with --max-input-mb"), "{error}");
    let (output, rows, _dir) = eval(&[big], &["--no-robot", "--max-input-mb", "2"]);
    assert!(output.status.success());
    assert_eq!(row(&rows, "padded")["status"], "ok");
}

#[test]
fn an_stl_file_is_read_as_stl() {
    let data = tempfile::tempdir().expect("a temp dir");
    let path = data.path().join("cube.stl");
    let cube = cutsim::mesh::read_mesh(&object("cube.obj"), 10).expect("the cube");
    std::fs::write(&path, cutsim::mesh::formats::write::ascii_stl(&cube)).unwrap();
    let (output, rows, _dir) = eval(&[path], &["--no-robot"]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    assert_eq!(f(row(&rows, "cube"), "volume"), 1.0);
}
