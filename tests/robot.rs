//! The robot's motion checked from the outside: every executed cut target in `joints.csv` is put
//! through an independent forward kinematics (rs-opw-kinematics' IRB 120) and compared with the
//! target and needle direction of `path.csv`.

mod common;

use common::{cutsim, object};
use nalgebra::{Point3, Vector3};
use rs_opw_kinematics::kinematic_traits::Kinematics;
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

type Csv = (Vec<String>, Vec<Vec<String>>);

fn read_csv(path: &std::path::Path) -> Csv {
    let mut reader = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let headers = reader.headers().expect("a header").iter().map(str::to_string).collect();
    let rows = reader.records().map(|r| r.expect("a row").iter().map(str::to_string).collect()).collect();
    (headers, rows)
}

fn get<'a>(csv: &'a Csv, row: &'a [String], name: &str) -> &'a str {
    let i = csv.0.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    &row[i]
}

fn num(csv: &Csv, row: &[String], name: &str) -> f64 {
    get(csv, row, name).parse().unwrap_or_else(|_| panic!("{name} is not a number"))
}

/// `eval --placement fixed --export` of `objects` into a fresh folder: the folder (metrics) and
/// the export folder inside it.
fn evaluated(objects: &[&str]) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let export = dir.path().join("export");
    let output = cutsim()
        .args(["eval", "--placement", "fixed", "--out"])
        .arg(dir.path())
        .arg("--export")
        .arg(&export)
        .args(objects.iter().map(|o| object(o)))
        .output()
        .expect("cutsim runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    (dir, export)
}

#[test]
fn every_executed_cut_target_passes_an_independent_forward_kinematics() {
    let (_dir, export) = evaluated(&["cube.obj", "bunny.obj"]);
    let opw = OPWKinematics::new(Parameters::irb120_3_58());
    let tool = 0.15;
    for name in ["cube", "bunny"] {
        let path = read_csv(&export.join(format!("{name}.path.csv")));
        let joints = read_csv(&export.join(format!("{name}.joints.csv")));
        let cut_rows: Vec<&Vec<String>> = path.1.iter().filter(|r| get(&path, r, "kind") == "cut").collect();
        let mut checked = 0;
        for row in &joints.1 {
            if get(&joints, row, "kind") != "cut" || get(&joints, row, "feasible") != "true" {
                continue;
            }
            let q: [f64; 6] = std::array::from_fn(|i| num(&joints, row, &format!("q{}", i + 1)));
            let flange = opw.forward(&q);
            // The flange z axis from the quaternion: the needle.
            let r = flange.rotation;
            let axis = Vector3::new(
                2.0 * (r.x * r.z + r.w * r.y),
                2.0 * (r.y * r.z - r.w * r.x),
                1.0 - 2.0 * (r.x * r.x + r.y * r.y),
            );
            let t = flange.translation;
            let tip = Vector3::new(t.x, t.y, t.z) + axis * tool;
            let k: usize = get(&joints, row, "cut_target").parse().expect("an index");
            let target = cut_rows[k];
            let goal = Point3::new(num(&path, target, "x"), num(&path, target, "y"), num(&path, target, "z"));
            let direction =
                Vector3::new(num(&path, target, "dx"), num(&path, target, "dy"), num(&path, target, "dz"));
            let miss = (Point3::new(tip.x, tip.y, tip.z) - goal).norm();
            assert!(miss < 1e-4, "{name} target {k}: tip {miss} m from path.csv");
            let tilt = axis.angle(&direction).to_degrees();
            assert!(tilt <= 0.1, "{name} target {k}: needle {tilt}° off path.csv's direction");
            checked += 1;
        }
        assert!(checked > 20, "{name}: only {checked} executed cut targets");
    }
}

#[test]
fn skipped_targets_carry_their_reason() {
    let (dir, export) = evaluated(&["cube.obj"]);
    let joints = read_csv(&export.join("cube.joints.csv"));
    let rows = common::rows(dir.path());
    let cube = common::row(&rows, "cube");
    let mut skipped = 0;
    for row in &joints.1 {
        if get(&joints, row, "feasible") == "false" {
            skipped += 1;
            let reason = get(&joints, row, "reason");
            assert!(
                reason == "reach"
                    || reason.starts_with("range:q")
                    || reason.starts_with("collision:")
                    || reason.starts_with("floor:")
                    || reason == "tilt",
                "{reason}"
            );
        }
    }
    assert_eq!(skipped as u64, cube["skipped_targets"].as_u64().expect("a count"));
    assert_eq!(cube["colliding_poses"], 0);
}
