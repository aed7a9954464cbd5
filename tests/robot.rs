//! The robot's motion checked from the outside: every executed cut target in `joints.csv` is put
//! through an independent forward kinematics (rs-opw-kinematics' IRB 120) and compared with the
//! target and needle direction of `path.csv`, and every sample of `motion.csv` with its tip, the
//! straight cuts between the targets included.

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

/// The needle tip and axis at `q` by the independent kinematics: a needle of `tool` metres along
/// the flange z axis.
fn needle(opw: &OPWKinematics, q: &[f64; 6], tool: f64) -> (Vector3<f64>, Vector3<f64>) {
    let flange = opw.forward(q);
    // The flange z axis from the quaternion: the needle.
    let r = flange.rotation;
    let axis = Vector3::new(
        2.0 * (r.x * r.z + r.w * r.y),
        2.0 * (r.y * r.z - r.w * r.x),
        1.0 - 2.0 * (r.x * r.x + r.y * r.y),
    );
    let t = flange.translation;
    (Vector3::new(t.x, t.y, t.z) + axis * tool, axis)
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
            let (tip, axis) = needle(&opw, &q, tool);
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
    // The reason families of the skipped_* columns, counted from joints.csv's reasons.
    let mut by_family = std::collections::BTreeMap::<&str, u64>::new();
    for row in &joints.1 {
        if get(&joints, row, "feasible") == "false" {
            skipped += 1;
            let reason = get(&joints, row, "reason");
            let family = match reason.split(':').next().unwrap_or("") {
                "range" | "tilt" => "range",
                "singular" | "branch" => "singular",
                "collision" | "floor" => "collision",
                other => other,
            };
            *by_family.entry(family).or_default() += 1;
            assert!(
                reason == "reach"
                    || reason.starts_with("range:q")
                    || reason.starts_with("collision:")
                    || reason.starts_with("floor:")
                    || reason.starts_with("access:")
                    || reason == "singular"
                    || reason == "tilt",
                "{reason}"
            );
        }
    }
    assert_eq!(skipped as u64, cube["skipped_targets"].as_u64().expect("a count"));
    assert!(skipped > 0, "the fixed cube skips targets");
    for family in ["reach", "range", "singular", "collision", "access"] {
        let column = cube[format!("skipped_{family}").as_str()].as_u64().expect("a count");
        assert_eq!(column, by_family.get(family).copied().unwrap_or(0), "skipped_{family}");
    }
    assert_eq!(cube["colliding_poses"], 0);
}

#[test]
fn the_skipped_reason_columns_sum_to_the_skipped_targets_on_every_shipped_object() {
    // results/metrics.json is `cutsim eval objects/*.obj` as the repository records it (CI gates
    // a fresh run against results/baseline.json, the same run).
    let results = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("results");
    let rows = common::rows(&results);
    assert_eq!(
        rows.len(),
        std::fs::read_dir(common::object(""))
            .unwrap()
            .filter(|e| { e.as_ref().is_ok_and(|e| e.path().extension().is_some_and(|x| x == "obj")) })
            .count()
    );
    for row in &rows {
        let count = |key: &str| row[key].as_u64().unwrap_or_else(|| panic!("{key} in {}", row["object"]));
        let families: u64 = ["reach", "range", "singular", "collision", "access"]
            .iter()
            .map(|f| count(&format!("skipped_{f}")))
            .sum();
        assert_eq!(families, count("skipped_targets"), "{}", row["object"]);
        // The same targets by loop and exact reason, each reason in its family's column.
        let groups = row["skipped_reasons"]
            .as_array()
            .unwrap_or_else(|| panic!("skipped_reasons of {}", row["object"]));
        let by_group: u64 = groups.iter().map(|g| g["targets"].as_u64().expect("a count")).sum();
        assert_eq!(by_group, count("skipped_targets"), "{}", row["object"]);
        let family_of = |reason: &str| match reason.split(':').next().unwrap_or("") {
            "reach" => "reach",
            "range" | "tilt" => "range",
            "singular" | "branch" => "singular",
            "floor" | "collision" => "collision",
            "access" => "access",
            other => panic!("unknown reason {other} in {}", row["object"]),
        };
        for family in ["reach", "range", "singular", "collision", "access"] {
            let in_family: u64 = groups
                .iter()
                .filter(|g| family_of(g["reason"].as_str().unwrap_or("")) == family)
                .map(|g| g["targets"].as_u64().unwrap_or(0))
                .sum();
            assert_eq!(in_family, count(&format!("skipped_{family}")), "{family} of {}", row["object"]);
        }
        let loops = count("loops");
        for g in groups {
            assert!(g["loop"].as_u64().is_some_and(|l| l < loops), "{g} of {}", row["object"]);
            assert!(!g["reason"].as_str().unwrap_or("").is_empty(), "{g}");
        }
    }
}

/// The distance from `p` to the segment `a → b`.
fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

#[test]
fn the_sampled_motion_cuts_straight_between_the_targets_and_ends_at_home() {
    // The cone's plan used to end at a retract: its last targets' way home was never found.
    let dir = tempfile::tempdir().expect("temp dir");
    let export = dir.path().join("export");
    let output = cutsim()
        .args(["eval", "--out"])
        .arg(dir.path())
        .arg("--export")
        .arg(&export)
        .args([object("cone.obj"), object("bunny.obj")])
        .output()
        .expect("cutsim runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let opw = OPWKinematics::new(Parameters::irb120_3_58());
    let tip_of = |q: &[f64; 6]| needle(&opw, q, 0.15).0;
    let rows = common::rows(dir.path());
    for name in ["cone", "bunny"] {
        let motion = read_csv(&export.join(format!("{name}.motion.csv")));
        let q = |row: &[String]| -> [f64; 6] {
            std::array::from_fn(|i| num(&motion, row, &format!("q{}", i + 1)))
        };
        let tip = |row: &[String]| {
            Vector3::new(num(&motion, row, "tip_x"), num(&motion, row, "tip_y"), num(&motion, row, "tip_z"))
        };
        // Every sample's tip is the independent forward kinematics of its joints, and time runs on.
        for pair in motion.1.windows(2) {
            assert!(
                num(&motion, &pair[1], "time_s") >= num(&motion, &pair[0], "time_s"),
                "{name}: time runs back"
            );
        }
        for row in &motion.1 {
            assert!(
                (tip_of(&q(row)) - tip(row)).norm() < 1e-9,
                "{name}: motion.csv tip is not the FK of its joints"
            );
        }
        // Each straight cut: every sample, and the arm midway between two (joint-space
        // interpolation), within 0.1 mm of the segment between the move's first and last sample.
        let mut cuts = 0;
        let mut worst: f64 = 0.0;
        let mut start = 0;
        while start < motion.1.len() {
            let segment = get(&motion, &motion.1[start], "segment").to_string();
            let end = (start..motion.1.len())
                .find(|&k| get(&motion, &motion.1[k], "segment") != segment)
                .unwrap_or(motion.1.len());
            if get(&motion, &motion.1[start], "kind") == "cut" {
                // The move starts at the sample before its first (the previous move's end).
                let (a, b) = (tip(&motion.1[start - 1]), tip(&motion.1[end - 1]));
                for k in start..end {
                    let (q0, q1) = (q(&motion.1[k - 1]), q(&motion.1[k]));
                    let mid: [f64; 6] = std::array::from_fn(|j| 0.5 * (q0[j] + q1[j]));
                    for p in [tip_of(&q1), tip_of(&mid)] {
                        worst = worst.max(segment_distance(&p, &a, &b));
                    }
                }
                cuts += 1;
            }
            start = end;
        }
        assert!(cuts > 20, "{name}: only {cuts} straight cuts");
        assert!(worst < 1e-4, "{name}: the tip leaves a straight cut by {} mm", worst * 1e3);
        let row = common::row(&rows, name);
        assert!(row["max_path_deviation_mm"].as_f64().expect("measured") < 0.1);
        // The plan ends at home.
        let last = motion.1.last().expect("samples");
        let home = [0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0];
        assert!(q(last).iter().zip(home).all(|(a, b)| (a - b).abs() < 1e-12), "{name} ends at {:?}", q(last));
        let joints = read_csv(&export.join(format!("{name}.joints.csv")));
        let posed: Vec<&Vec<String>> =
            joints.1.iter().filter(|r| !get(&joints, r, "q1").is_empty()).collect();
        assert_eq!(get(&joints, posed[posed.len() - 1], "kind"), "home", "{name}");
    }
}
