//! Arms as data: the built-in files against their makers' published figures and independent
//! kinematics, a modified copy of an arm file planned with, and bad arm files refused with a
//! message that names the file and the parameter.

mod common;

use std::f64::consts::{PI, TAU};
use std::path::Path;

use approx::assert_relative_eq;
use common::{cutsim, eval, f, object, row};
use cutsim::robot::{arm_file, Robot};
use nalgebra::{Isometry3, Point3, Vector3};
use rs_opw_kinematics::kinematic_traits::Kinematics;
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

const TOOL: f64 = 0.15;

fn arm_text(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots").join(format!("{name}.toml"));
    std::fs::read_to_string(path).expect("the built-in arm's file")
}

fn joints_in_range(robot: &Robot, rng: &mut cutsim::rng::SplitMix64) -> [f64; 6] {
    std::array::from_fn(|i| rng.range(robot.chain.joints[i].range.min, robot.chain.joints[i].range.max))
}

#[test]
fn every_built_in_arm_loads_and_exactly_one_is_the_default() {
    let names = arm_file::builtin_names();
    assert!(names.contains(&"irb120") && names.contains(&"ur5e"), "{names:?}");
    for name in &names {
        let robot = Robot::builtin(name, TOOL).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(&robot.id, name);
        assert!(robot.chain.contains(&robot.home), "{name}: home in range");
        assert!(robot.max_tip_reach() > 0.3, "{name}");
    }
    let defaults = names.iter().filter(|n| arm_text(n).lines().any(|l| l.trim() == "default = true")).count();
    assert_eq!(defaults, 1);
    assert_eq!(Robot::default().id, "irb120");
}

#[test]
fn the_irb120_file_gives_the_datasheet_flange_point_and_matches_rs_opw_kinematics() {
    let robot = Robot::builtin("irb120", TOOL).expect("built in");
    let zero = robot.chain.flange(&[0.0; 6]);
    assert_relative_eq!(zero.translation.vector, Vector3::new(0.374, 0.0, 0.630), epsilon = 1e-12);
    // Reach: the upper arm plus the elbow-to-wrist offset, about 0.58 m, then the flange.
    assert_relative_eq!(robot.max_tip_reach(), 0.27 + 0.07f64.hypot(0.302) + 0.072 + TOOL, epsilon = 1e-15);
    assert_eq!(robot.shoulder(), Point3::new(0.0, 0.0, 0.290));
    let opw = OPWKinematics::new(Parameters::irb120_3_58());
    let mut rng = cutsim::rng::SplitMix64::new(120);
    let mut worst: f64 = 0.0;
    for _ in 0..5000 {
        let q = joints_in_range(&robot, &mut rng);
        let theirs = opw.forward(&q).translation;
        let ours = robot.chain.flange(&q).translation.vector;
        worst = worst.max((ours - Vector3::new(theirs.x, theirs.y, theirs.z)).norm());
    }
    assert!(worst < 1e-12, "worst flange position difference {worst:e} m");
    // Home points the needle straight down from (0.302, 0, 0.558).
    let home = robot.home_pose();
    assert_relative_eq!(home.axis.expect("an axis"), -Vector3::z(), epsilon = 1e-12);
    assert_relative_eq!(home.tip, Point3::new(0.302, 0.0, 0.558 - TOOL), epsilon = 1e-12);
}

#[test]
fn the_irb120_capsules_follow_its_links() {
    let robot = Robot::builtin("irb120", TOOL).expect("built in");
    let frames = robot.chain.forward(&[0.0; 6]).frames;
    let ends = |name: &str| {
        let c = robot.capsules.iter().find(|c| c.name == name).expect("a capsule");
        (frames[c.frame] * c.a, frames[c.frame] * c.b)
    };
    assert_relative_eq!(ends("upper_arm").0, Point3::new(0.0, 0.0, 0.290), epsilon = 1e-12);
    assert_relative_eq!(ends("upper_arm").1, Point3::new(0.0, 0.0, 0.560), epsilon = 1e-12);
    assert_relative_eq!(ends("forearm").1, Point3::new(0.302, 0.0, 0.630), epsilon = 1e-12);
    assert_relative_eq!(ends("wrist").0, Point3::new(0.302, 0.0, 0.630), epsilon = 1e-12);
    assert_relative_eq!(ends("base").1, Point3::new(0.0, 0.0, 0.20), epsilon = 1e-12);
    // Base outwards: collision reasons name the innermost part first.
    assert!(robot.capsules.windows(2).all(|w| w[0].frame <= w[1].frame));
}

/// UR's own forward kinematics: the product of the 4×4 DH matrices of its published table,
/// written out entry by entry (Universal Robots, "DH parameters for calculations of kinematics
/// and dynamics"), independent of the crate's chain.
fn ur5e_flange(q: &[f64; 6]) -> nalgebra::Matrix4<f64> {
    let d = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996];
    let a = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0];
    let alpha = [
        std::f64::consts::FRAC_PI_2,
        0.0,
        0.0,
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
        0.0,
    ];
    let mut t = nalgebra::Matrix4::identity();
    for i in 0..6 {
        let (st, ct) = q[i].sin_cos();
        let (sa, ca) = alpha[i].sin_cos();
        #[rustfmt::skip]
        let link = nalgebra::Matrix4::new(
            ct, -st * ca,  st * sa, a[i] * ct,
            st,  ct * ca, -ct * sa, a[i] * st,
            0.0,      sa,       ca,      d[i],
            0.0,     0.0,      0.0,       1.0,
        );
        t *= link;
    }
    t
}

#[test]
fn the_ur5e_file_matches_the_makers_dh_table() {
    let robot = Robot::builtin("ur5e", TOOL).expect("built in");
    assert_eq!(robot.ik.family(), "ur");
    // The datasheet's zero pose: arm stretched along −x, flange at (a2 + a3, −(d4 + d6), d1 − d5).
    let zero = robot.chain.flange(&[0.0; 6]);
    assert_relative_eq!(zero.translation.vector, Vector3::new(-0.8172, -0.2329, 0.0628), epsilon = 1e-12);
    let mut rng = cutsim::rng::SplitMix64::new(5);
    let mut worst: f64 = 0.0;
    for _ in 0..5000 {
        let q = joints_in_range(&robot, &mut rng);
        let theirs = ur5e_flange(&q);
        let ours = robot.chain.flange(&q).to_homogeneous();
        worst = worst.max((ours - theirs).abs().max());
    }
    assert!(worst < 1e-12, "worst difference from UR's matrices {worst:e}");
}

#[test]
fn every_closed_form_pose_of_every_built_in_arm_round_trips() {
    for name in arm_file::builtin_names() {
        let robot = Robot::builtin(name, TOOL).expect("built in");
        let mut rng = cutsim::rng::SplitMix64::new(9);
        let mut found = 0;
        for _ in 0..2000 {
            let q = joints_in_range(&robot, &mut rng);
            let frames = robot.chain.forward(&q);
            let (tip, axis) = (frames.tool_tip(&robot.tool), frames.tool_axis(&robot.tool));
            for p in robot.solve_needle(&tip, &axis, q[5]).iter().flatten() {
                let back = robot.chain.forward(p);
                assert!((back.tool_tip(&robot.tool) - tip).norm() < 1e-9, "{name}: {q:?} → {p:?}");
                assert!((back.tool_axis(&robot.tool) - axis).norm() < 1e-9, "{name}");
                found += 1;
            }
            let flange: Isometry3<f64> = robot.chain.flange(&q);
            // The wrist point of every pose is where the family says it can be.
            let reach = robot.ik.wrist_reach();
            let wrist = (flange * Point3::new(0.0, 0.0, -reach.behind) - robot.shoulder()).norm();
            assert!(
                reach.min - 1e-12 <= wrist && wrist <= reach.max + 1e-12,
                "{name}: {wrist} outside {reach:?}"
            );
            let all = robot.solve_pose(&flange);
            for (branch, pose) in all.iter().enumerate() {
                assert_eq!(
                    robot.ik.pose_branch(&robot.chain, &flange, branch),
                    *pose,
                    "{name}: branch {branch}"
                );
            }
            for p in all.iter().flatten() {
                let back = robot.chain.flange(p);
                assert!((back.translation.vector - flange.translation.vector).norm() < 1e-9, "{name}");
                assert!(back.rotation.angle_to(&flange.rotation) < 1e-9, "{name}");
            }
        }
        assert!(found >= 2000, "{name}: only {found} poses");
    }
}

/// The smallest singular value of the tool frame's Jacobian at `q` (metres and radians).
fn smallest_singular_value(robot: &Robot, q: &[f64; 6]) -> f64 {
    let frames = robot.chain.forward(q);
    let tip = frames.tool_tip(&robot.tool);
    let columns: Vec<nalgebra::Vector6<f64>> = (0..6)
        .map(|j| {
            let (p, k) = frames.joint_axis(j);
            let v = k.cross(&(tip - p));
            nalgebra::Vector6::new(v.x, v.y, v.z, k.x, k.y, k.z)
        })
        .collect();
    nalgebra::Matrix6::from_columns(&columns).singular_values().min()
}

#[test]
fn an_arm_file_mounts_the_needle_and_tool_offset_replaces_its_mount() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let path = dir.path().join("irb120_bracket.toml");
    let text = arm_text("irb120").replacen(
        "flange_turn_deg = 180",
        "flange_turn_deg = 180\ntool_offset = [0.02, 0, 0.01, 0, 15, 0]",
        1,
    );
    std::fs::write(&path, text).expect("written");
    let robot = Robot::named_or_file(path.to_str().expect("utf-8"), TOOL).expect("the file loads");
    assert_eq!((robot.tool.offset.xyz, robot.tool.offset.rxyz_deg), ([0.02, 0.0, 0.01], [0.0, 15.0, 0.0]));
    // tool0 is the DH flange turned half a turn: the base 20 mm along tool0's x is at −x.
    assert!((robot.tool.base() - Point3::new(-0.02, 0.0, 0.01)).norm() < 1e-15);
    let replaced = robot.with_tool_offset(cutsim::robot::ToolOffset::default());
    assert_eq!(replaced.tool.on_flange_axis(), Some(TOOL));
    // The run records the mount, and a run of the file's arm plans with it.
    let out = dir.path().join("out");
    let output = cutsim()
        .args(["eval", "-q", "--placement", "fixed", "--robot"])
        .arg(&path)
        .arg(object("cube.obj"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(
        metrics["config"]["robot"]["arm"]["tool_offset"],
        serde_json::json!([[0.02, 0.0, 0.01], [0.0, 15.0, 0.0]])
    );
    assert!(f(row(&common::rows(&out), "cube"), "feasible_pct") > 0.0);
}

#[test]
fn a_needle_off_the_flange_axis_is_solved_with_q6_kept_on_every_built_in_arm() {
    // A base 36 mm aside and the needle turned 27° off the flange axis.
    let offset: cutsim::robot::ToolOffset = "0.03,-0.02,0.01,10,-25,40".parse().expect("an offset");
    let turn = |a: f64, b: f64| ((a - b + PI).rem_euclid(TAU) - PI).abs();
    for name in arm_file::builtin_names() {
        let plain = Robot::builtin(name, TOOL).expect("built in");
        let robot = plain.clone().with_tool_offset(offset);
        assert_eq!(robot.tool.on_flange_axis(), None);
        let mut rng = cutsim::rng::SplitMix64::new(11);
        let (mut poses, mut recovered, mut other_root, mut singular) = (0, 0, 0, 0);
        const TARGETS: usize = 1000;
        for _ in 0..TARGETS {
            let q = joints_in_range(&robot, &mut rng);
            let frames = robot.chain.forward(&q);
            let (tip, axis) = (frames.tool_tip(&robot.tool), frames.tool_axis(&robot.tool));
            let branches = robot.solve_needle(&tip, &axis, q[5]);
            for p in branches.iter().flatten() {
                let back = robot.chain.forward(p);
                assert!((back.tool_tip(&robot.tool) - tip).norm() < 1e-9, "{name}: {q:?} → {p:?}");
                assert!((back.tool_axis(&robot.tool) - axis).norm() < 1e-9, "{name}: {q:?} → {p:?}");
                assert_eq!(p[5], q[5], "{name}: q6 is the rule's, not solved");
                poses += 1;
            }
            let same = |p: &[f64; 6]| p.iter().zip(&q).all(|(&a, &b)| turn(a, b) < 1e-6);
            if branches.iter().flatten().any(same) {
                recovered += 1;
                continue;
            }
            // Not given back: the branch it is on (by the full-pose closed form) has another roll
            // that gives the rule's q6 and that one was found, or the pose is near a singularity,
            // where branches meet (the Jacobian's smallest singular value below 0.02).
            let full = plain.solve_pose(&robot.chain.flange(&q));
            let branch = full.iter().position(|p| p.is_some_and(|p| same(&p))).expect("the pose's branch");
            if branches[branch].is_some() {
                other_root += 1;
            } else if smallest_singular_value(&robot, &q) < 0.02 {
                singular += 1;
            } else {
                panic!("{name}: {q:?} (branch {branch}) lost");
            }
        }
        eprintln!(
            "{name}: {recovered} of {TARGETS} given back, {other_root} another root, {singular} singular"
        );
        assert!(
            recovered >= TARGETS * 85 / 100,
            "{name}: {recovered} of {TARGETS} targets gave their pose back"
        );
        assert!(singular <= TARGETS * 5 / 100, "{name}: {singular} of {TARGETS} lost at singularities");
        assert!(poses >= 2 * TARGETS, "{name}: only {poses} poses");
    }
}

/// The IRB 120's file with its upper arm 30 mm longer and its waist range narrowed to ±90°.
fn modified_irb120() -> String {
    let text = arm_text("irb120");
    let text = text.replacen("a = 0.270\n", "a = 0.300\n", 1);
    let text = text.replacen("range_deg = [-165, 165]", "range_deg = [-90, 90]", 1);
    assert_ne!(text, arm_text("irb120"));
    text
}

#[test]
fn a_modified_copy_of_an_arm_file_is_one_file_and_plans() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let path = dir.path().join("irb120_long.toml");
    std::fs::write(&path, modified_irb120()).expect("written");
    let robot = Robot::named_or_file(path.to_str().expect("utf-8"), TOOL).expect("the copy loads");
    let stock = Robot::builtin("irb120", TOOL).expect("built in");
    assert_relative_eq!(robot.max_tip_reach(), stock.max_tip_reach() + 0.03, epsilon = 1e-12);
    let (output, rows, _out) =
        eval(&[object("cube.obj"), object("torus_r3.obj")], &["--robot", path.to_str().expect("utf-8")]);
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    for name in ["cube", "torus_r3"] {
        let r = row(&rows, name);
        assert_eq!(r["status"], "ok", "{r}");
        assert!(f(r, "feasible_pct") > 0.0, "{name} cuts something");
        assert_eq!(f(r, "colliding_poses"), 0.0);
        assert_eq!(f(r, "limit_violations"), 0.0);
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(_out.path().join("metrics.json")).expect("json"))
            .expect("json");
    assert_eq!(json["config"]["robot"]["arm"]["id"], "irb120_long");
}

#[test]
fn a_bad_arm_file_is_a_usage_error_naming_the_file_and_the_parameter() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let cases = [
        (
            "twist.toml",
            arm_text("irb120").replacen("alpha_deg = 0\n", "alpha_deg = 10\n", 1),
            "joint 2: α = 0.1745, the opw family needs 0",
        ),
        (
            "family.toml",
            arm_text("irb120").replace("kinematics = \"opw\"", "kinematics = \"scara\""),
            "unknown kinematics 'scara'",
        ),
        (
            "wrong_family.toml",
            arm_text("irb120").replace("kinematics = \"opw\"", "kinematics = \"ur\""),
            "the UR family needs π/2",
        ),
        (
            "typo.toml",
            arm_text("irb120").replacen("speed_deg_s", "speed_dps", 1),
            "unknown field `speed_dps`",
        ),
        (
            "range.toml",
            arm_text("irb120").replacen("range_deg = [-165, 165]", "range_deg = [165, -165]", 1),
            "joint 1 (waist): range_deg",
        ),
        (
            "no_accel.toml",
            arm_text("irb120").replacen("accel_deg_s2 = 50\n", "", 1),
            "joint 1 (waist): accel_deg_s2 is missing",
        ),
        (
            "zero_accel.toml",
            arm_text("irb120").replacen("accel_deg_s2 = 84", "accel_deg_s2 = 0", 1),
            "joint 6 (flange turn): accel_deg_s2 = 0 must be a positive number",
        ),
        (
            "ros_name.toml",
            arm_text("irb120").replacen("ros_name = \"joint_2\"", "ros_name = \"joint 2\"", 1),
            "ros_name = \"joint 2\" is not a ROS name",
        ),
        (
            "flange_turn.toml",
            arm_text("irb120").replacen("flange_turn_deg = 180", "flange_turn_deg = nan", 1),
            "flange_turn_deg = NaN is not a finite angle",
        ),
        (
            "home.toml",
            arm_text("irb120").replace("home_deg = [0, 0, 0, 0, 90, 0]", "home_deg = [0, 0, 0, 0, 150, 0]"),
            "home_deg: q5",
        ),
        (
            "tool_mm.toml",
            arm_text("irb120").replacen(
                "flange_turn_deg = 180",
                "flange_turn_deg = 180\ntool_offset = [0, 0, 40]",
                1,
            ),
            "tool_offset = [0.0, 0.0, 40.0]: the needle's base 40 m from the flange is not within ±1 m",
        ),
        (
            "tool_two.toml",
            arm_text("irb120").replacen(
                "flange_turn_deg = 180",
                "flange_turn_deg = 180\ntool_offset = [0, 0]",
                1,
            ),
            "tool_offset = [0.0, 0.0]: 2 numbers; give X,Y,Z in metres",
        ),
    ];
    for (file, text, expected) in cases {
        let path = dir.path().join(file);
        std::fs::write(&path, text).expect("written");
        let output = cutsim()
            .arg("eval")
            .arg(object("cube.obj"))
            .arg("--robot")
            .arg(&path)
            .arg("--out")
            .arg(dir.path().join("out"))
            .output()
            .expect("runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{file}: {stderr}");
        assert!(stderr.contains(file) && stderr.contains(expected), "{file}: {stderr}");
    }
    let output = cutsim().args(["eval", "--robot", "irb999"]).arg(object("cube.obj")).output().expect("runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr.contains("unknown robot 'irb999'") && stderr.contains("irb120, ur5e"), "{stderr}");
}
