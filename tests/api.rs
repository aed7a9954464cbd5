//! The library's embedding surface (`cutsim::api`, what the Python package calls) gives what the
//! command line gives: the same rows, the same cut, the same messages.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use cutsim::api::{self, ErrorKind, Plane, Setting, Settings};
use cutsim::generate::icosphere;
use nalgebra::Vector3;

fn settings(flags: &[(&str, Setting)]) -> Result<Settings, String> {
    let flags: Vec<(String, Setting)> = flags.iter().map(|(n, s)| (n.to_string(), s.clone())).collect();
    Settings::from_flags(&flags)
}

#[test]
fn a_solid_cuts_into_closed_halves_whose_volumes_sum_to_its_own() {
    let sphere = icosphere(3, 2.0);
    let solid = api::solid(sphere).unwrap();
    let volume = solid.volume().unwrap();
    let plane = Plane { normal: Vector3::new(0.0, 0.6, 0.8), offset: 0.25 };
    let halves = solid.cut(Some(plane)).unwrap();
    assert_eq!(halves.plane.plane, plane);
    assert_eq!(halves.plane.evaluations, 0, "a plane given is not searched");
    assert!(((halves.volume_above + halves.volume_below) / volume - 1.0).abs() < 1e-12);
    assert!(halves.volume_above < halves.volume_below, "the plane is above the centre");
    // The exact plane halves it.
    let exact = solid.cut(None).unwrap();
    assert!(exact.plane.re_v_pct < 1e-9, "{}", exact.plane.re_v_pct);
    assert!(exact.plane.evaluations > 0);
}

#[test]
fn a_plane_that_misses_is_a_cut_error_with_the_command_lines_message() {
    let solid = api::solid(icosphere(2, 1.0)).unwrap();
    let error = solid.cut(Some(Plane { normal: Vector3::z(), offset: 5.0 })).unwrap_err();
    assert_eq!(error.kind, ErrorKind::Cut);
    assert_eq!(
        error.message,
        "the plane 0.000000x + 0.000000y + 1.000000z = 5.000000 leaves the above side empty; give a plane \
         that crosses the object"
    );
    let missing = api::load(Path::new("no/such.obj"), None).unwrap_err();
    assert_eq!(
        (missing.kind, missing.message.as_str()),
        (ErrorKind::Mesh, "no/such.obj: file not found; check the path")
    );
}

#[test]
fn rows_of_files_and_of_meshes_in_memory_agree() {
    let quick = settings(&[("no_robot", Setting::Switch(true))]).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("objects/cube.obj");
    let file = serde_json::to_value(api::evaluate_file(&path, &quick)).unwrap();
    assert_eq!(file["object"], "cube");
    assert_eq!(file["status"], "ok");
    let solid = api::load(&path, None).unwrap();
    let memory = serde_json::to_value(api::evaluate_mesh(solid.mesh(), "cube", &quick)).unwrap();
    assert_eq!(memory["file"], "");
    for key in ["volume", "plane_nx", "plane_ny", "plane_nz", "plane_d", "re_v_pct", "cap_area", "loops"] {
        assert_eq!(memory[key], file[key], "{key}");
    }
    let many = api::evaluate_many(
        &[path.clone(), PathBuf::from("missing.obj")],
        &quick,
        2,
        false,
        &AtomicBool::new(false),
    )
    .unwrap()
    .expect("not cancelled");
    assert_eq!(many.skipped, None);
    let many = many.rows;
    assert_eq!(many.len(), 2);
    assert!(!many[0].failed() && many[1].failed());
    assert_eq!(many[1].error(), "missing.obj: file not found; check the path");
    assert_eq!(many[1].error_stage(), Some("load"));
    // Cancelled before it starts, a batch evaluates nothing.
    let cancelled = api::evaluate_many(&[path], &quick, 1, false, &AtomicBool::new(true)).unwrap();
    assert!(cancelled.is_none());
    // A folder's other files are named as eval names them.
    let objects = api::evaluate_many(
        &[Path::new(env!("CARGO_MANIFEST_DIR")).join("objects")],
        &quick,
        2,
        false,
        &AtomicBool::new(false),
    )
    .unwrap()
    .unwrap();
    assert_eq!(objects.skipped.as_deref(), Some("skipped 1 file: 1 .md"));
}

#[test]
fn bad_settings_are_refused_with_the_flags_message() {
    let error = settings(&[("max_tilt", Setting::Value("95".into()))]).unwrap_err();
    assert_eq!(
        error,
        "invalid value '95' for '--max-tilt <MAX_TILT>': 95 is not an angle from 0 to 90 degrees"
    );
}
