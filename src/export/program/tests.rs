//! The programs of a planned cut (the sphere of `track`'s tests, on the IRB 120) read back and
//! replayed, and damaged ones caught.

use nalgebra::Point3;

use super::read::{read_rapid, read_trajectory, read_urscript, RapidMove};
use super::replay::{read_motion_csv, replay_rapid, replay_trajectory, MotionRow};
use super::*;
use crate::robot::track::tests::tracked_sphere;
use crate::robot::Tracking;

/// Half the last printed digit of RAPID's degrees and seconds, and a rounding's worth more.
const RAPID_DEG: f64 = 0.5e-6 + 1e-9;
const PRINTED_S: f64 = 0.5e-6 + 1e-9;
/// Half the last printed digit of the trajectory's radians, in degrees, and its nanoseconds.
const ROS_DEG: f64 = 0.5e-9 * 57.3 + 1e-12;
const ROS_S: f64 = 0.5e-9 + 1e-12;

fn motion(tracking: &Tracking) -> Vec<MotionRow> {
    let bytes = crate::export::motion_csv(tracking).unwrap();
    read_motion_csv(std::str::from_utf8(&bytes).unwrap()).unwrap()
}

/// The sphere's cut with its work object turned and moved (any frame will do: the targets are
/// given in it).
fn programs(object: &str) -> (Tracking, [String; 3]) {
    let (_, tracking) = tracked_sphere();
    let arm = Robot::default();
    let placement =
        Placement { scale: 1.0, centroid: Point3::origin(), yaw: 0.7, centre: Point3::new(0.35, 0.1, 0.25) };
    let cell = ProgramCell {
        object,
        arm: &arm,
        placement: &placement,
        positioner: Positioner::None,
        cut_speed: 0.05,
        cut_accel: 1.0,
    };
    let texts = [
        rapid::program(&cell, &tracking.samples),
        urscript::program(&cell, &tracking.samples),
        ros::trajectory(&cell, &tracking.samples),
    ];
    (tracking, texts)
}

#[test]
fn the_rapid_module_replays_the_plan_on_the_branches_its_confdata_names() {
    let (tracking, [rapid, _, _]) = programs("sphere");
    let program = read_rapid(&rapid).unwrap();
    assert_eq!(program.module, "cut_sphere");
    let replay = replay_rapid(&program, &Robot::default(), &motion(&tracking)).unwrap();
    replay.check(RAPID_DEG, PRINTED_S).unwrap();
    assert!(replay.linear_targets >= tracking.executed, "{replay:?}");
    assert!(replay.joint_targets >= 2, "{replay:?}");
}

#[test]
fn the_trajectory_holds_every_sample_to_its_digits() {
    let (tracking, [_, _, yaml]) = programs("sphere");
    let trajectory = read_trajectory(&yaml).unwrap();
    let arm = Robot::default();
    assert_eq!(trajectory.joint_names, ["joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"]);
    let replay = replay_trajectory(&trajectory, &arm, &motion(&tracking)).unwrap();
    replay.check(ROS_DEG, ROS_S).unwrap();
    assert_eq!(replay.joint_targets, tracking.samples.len());
    // Every move starts and ends at rest, and between its samples the speeds are within the
    // joints' limits.
    for (point, sample) in trajectory.points.iter().zip(&tracking.samples) {
        for (j, v) in point.velocities.iter().enumerate() {
            assert!(v.abs() <= arm.chain.joints[j].speed * 1.001, "{v} at {}", sample.time_s);
        }
    }
    assert!(trajectory.points.last().unwrap().velocities.iter().all(|v| *v == 0.0));
}

#[test]
fn the_urscript_program_reads_back_move_for_move() {
    let (tracking, [_, script, _]) = programs("sphere");
    let program = read_urscript(&script).unwrap();
    assert_eq!(program.name, "cut_sphere");
    assert_eq!(program.moves.len(), moves(&tracking.samples).len() + 1, "home, then every move");
}

#[test]
fn a_deleted_comma_is_an_error_naming_its_line() {
    let (_, [rapid, script, yaml]) = programs("sphere");
    let damage = |text: &str, marker: &str| -> (String, usize) {
        let line = text.lines().position(|l| l.trim_start().starts_with(marker)).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        lines[line] = lines[line].replacen(", ", " ", 1);
        (lines.join("\n"), line + 1)
    };
    let (bad, line) = damage(&rapid, "MoveL");
    assert_eq!(read_rapid(&bad).unwrap_err().line, line);
    let (bad, line) = damage(&script, "movel");
    assert_eq!(read_urscript(&bad).unwrap_err().line, line);
    let (bad, line) = damage(&yaml, "- positions");
    assert_eq!(read_trajectory(&bad).unwrap_err().line, line);
}

#[test]
fn a_swapped_confdata_is_caught_by_the_replay() {
    let (tracking, [rapid, _, _]) = programs("sphere");
    let motion = motion(&tracking);
    let arm = Robot::default();
    let program = read_rapid(&rapid).unwrap();
    let k = program.moves.iter().position(|m| matches!(m, RapidMove::Linear { .. })).unwrap();
    // The wrist flipped (cfx's last bit), the arm turned to another quadrant of axis 1, and the
    // confdata of another branch: each must be refused or fail the comparison.
    for change in [|c: &mut [i32; 4]| c[3] ^= 1, |c: &mut [i32; 4]| c[0] += 2, |c: &mut [i32; 4]| c[3] ^= 4] {
        let mut damaged = program.clone();
        if let RapidMove::Linear { conf, .. } = &mut damaged.moves[k] {
            change(conf);
        }
        let caught =
            replay_rapid(&damaged, &arm, &motion).map_or(true, |r| r.check(RAPID_DEG, PRINTED_S).is_err());
        assert!(caught, "a changed confdata replays as the plan");
    }
}

#[test]
fn a_changed_target_or_time_is_caught_by_the_replay() {
    let (tracking, [rapid, _, _]) = programs("sphere");
    let motion = motion(&tracking);
    let arm = Robot::default();
    let program = read_rapid(&rapid).unwrap();
    let k = program.moves.iter().rposition(|m| matches!(m, RapidMove::Linear { .. })).unwrap();
    let mut moved = program.clone();
    if let RapidMove::Linear { position_mm, .. } = &mut moved.moves[k] {
        position_mm[2] += 0.002;
    }
    assert!(replay_rapid(&moved, &arm, &motion).map_or(true, |r| r.check(RAPID_DEG, PRINTED_S).is_err()));
    let mut slower = program.clone();
    if let RapidMove::Linear { time, .. } = &mut slower.moves[k] {
        *time = time.map(|t| t + 1e-5);
    }
    assert!(replay_rapid(&slower, &arm, &motion).unwrap().check(RAPID_DEG, PRINTED_S).is_err());
    let mut shorter = program;
    shorter.moves.pop();
    assert!(replay_rapid(&shorter, &arm, &motion).is_err());
}

#[test]
fn an_object_name_cannot_add_a_line_to_a_program() {
    let evil = "x\"!\nENDPROC\nENDMODULE\r\n# def f():\u{2028}é";
    let (_, texts) = programs(evil);
    let (_, plain) = programs("x");
    for (text, clean) in texts.iter().zip(&plain) {
        assert_eq!(text.lines().count(), clean.lines().count(), "the name added a line:\n{text}");
        assert!(text.is_ascii());
    }
    let [rapid, script, yaml] = &texts;
    read_rapid(rapid).unwrap();
    read_urscript(script).unwrap();
    read_trajectory(yaml).unwrap();
    assert!(rapid.lines().next().unwrap().starts_with("MODULE cut_x_"), "{rapid}");
}

#[test]
fn numbers_are_written_to_their_digits_without_a_sign_on_zero() {
    for (x, decimals, text) in [
        (std::f64::consts::FRAC_PI_2, 9, "1.570796327"),
        (-0.25, 3, "-0.250"),
        (-1e-12, 6, "0.000000"),
        (0.0, 0, "0"),
        (-2.5e-7, 6, "0.000000"),
        (9e9, 6, "9000000000.000000"),
        (123456.0, 2, "123456.00"),
        (-3.0, 0, "-3"),
    ] {
        assert_eq!(fixed(x, decimals), text, "{x} to {decimals}");
    }
    let mut rng = crate::rng::SplitMix64::new(7);
    for _ in 0..10_000 {
        let x = rng.range(-10.0, 10.0);
        let written: f64 = fixed(x, 9).parse().unwrap();
        assert!((written - x).abs() <= 0.5e-9 + 1e-15, "{x} as {written}");
    }
}

#[test]
fn the_program_list_names_languages_and_auto_takes_the_arm_s_own() {
    let irb120 = Robot::default();
    let ur5e = Robot::builtin("ur5e", 0.15).unwrap();
    let choice = |s: &str| s.parse::<ProgramChoice>();
    assert_eq!(ProgramChoice::default().languages(&irb120), [Language::Rapid]);
    assert_eq!(ProgramChoice::default().languages(&ur5e), [Language::UrScript]);
    assert_eq!(choice("auto,ros").unwrap().languages(&irb120), [Language::Rapid, Language::Ros]);
    assert_eq!(choice("ros, auto,ros").unwrap().languages(&ur5e), [Language::UrScript, Language::Ros]);
    assert_eq!(choice("none").unwrap().languages(&irb120), []);
    assert_eq!(choice("auto,ros").unwrap().to_string(), "auto,ros");
    assert!(choice("none,ros").unwrap_err().contains("alone"));
    assert!(choice("rapid,krl").unwrap_err().contains("'krl'"));
    assert!(choice("rapid").unwrap().check(&ur5e).unwrap_err().contains("opw"));
    assert!(choice("urscript").unwrap().check(&irb120).unwrap_err().contains("Universal Robots"));
    let mut other = irb120.clone();
    other.vendor = None;
    assert_eq!(ProgramChoice::default().languages(&other), [Language::Ros]);
}

#[test]
fn the_irb_120_s_flange_at_zero_is_abb_s_tool0_at_the_calibration_pose() {
    // ABB: at all-zero joints the IRB 120's tool0 is at (374, 0, 630) mm with the quaternion
    // [0.70711, 0, 0.70711, 0]: z forward, x down.
    let arm = Robot::default_arm(0.0);
    let tool0 = tool_pose(&arm, &[0.0; 6]);
    let t = tool0.translation.vector * 1e3;
    assert!((t - nalgebra::Vector3::new(374.0, 0.0, 630.0)).norm() < 1e-9, "{t}");
    let q = tool0.rotation.into_inner();
    let expected = [std::f64::consts::FRAC_1_SQRT_2, 0.0, std::f64::consts::FRAC_1_SQRT_2, 0.0];
    let sign = q.w.signum();
    for (got, want) in [q.w, q.i, q.j, q.k].iter().zip(expected) {
        assert!((sign * got - want).abs() < 1e-12, "{q:?}");
    }
}
