//! The timing of the motion against TOPP-RA (`toppra` on PyPI, Pham & Pham 2018), the
//! time-optimal path parametrization MoveIt uses too. `tests/toppra/compare.py` takes every move
//! of an exported `motion.csv` with the same path and limits, and checks each move's duration at
//! 0.99–1.05× TOPP-RA's and every sample's finite differences within the limits (× 1.01). Runs:
//! cube, torus_r3 and the teapot on the IRB 120, and the cube on a UR5e with the tilt-and-turn
//! positioner (other limits, and the positioner's moves).

mod common;

use std::path::Path;

use cutsim::robot::cell::{Positioner, TILT_TURN};
use cutsim::robot::Robot;

/// TOPP-RA's version the comparison pins.
const TOPPRA: &str = "toppra==0.6.10";

/// The limits file `compare.py` reads for `arm` holding the object on `positioner`.
fn limits(arm: &str, positioner: Positioner, dir: &Path) -> std::path::PathBuf {
    let robot = Robot::builtin(arm, 0.15).expect("a built-in arm");
    let mut speed: Vec<Option<f64>> = robot.chain.joints.iter().map(|j| Some(j.speed)).collect();
    let mut accel: Vec<Option<f64>> = robot.chain.joints.iter().map(|j| Some(j.accel)).collect();
    let axes = match positioner {
        Positioner::None => vec![],
        Positioner::Turntable { turn } => vec![turn],
        Positioner::TiltTurn { tilt, turn } => vec![tilt, turn],
    };
    for k in 0..2 {
        speed.push(axes.get(k).map(|a| a.speed));
        accel.push(axes.get(k).map(|a| a.accel));
    }
    let file = dir.join(format!("{arm}-{}.json", positioner.as_str()));
    let json = serde_json::json!({"speed": speed, "accel": accel, "cut_speed": 0.05, "cut_accel": 1.0});
    std::fs::write(&file, json.to_string()).unwrap();
    file
}

#[test]
fn every_move_takes_what_toppra_takes_and_every_sample_is_within_the_limits() {
    let python = common::tools::python_venv("toppra", &[TOPPRA]);
    let runs: [(&[&str], &str, Positioner, &[&str]); 2] = [
        (&["cube.obj", "torus_r3.obj", "teapot.obj"], "irb120", Positioner::None, &[]),
        (&["cube.obj"], "ur5e", TILT_TURN, &["--robot", "ur5e", "--positioner", "tilt-turn"]),
    ];
    for (objects, arm, positioner, flags) in runs {
        let paths: Vec<_> = objects.iter().map(|o| common::object(o)).collect();
        let dir = tempfile::tempdir().unwrap();
        let export = dir.path().join("export");
        let export_flag = export.to_str().unwrap();
        let (output, rows, _out) = common::eval(&paths, &[flags, &["--export", export_flag, "-q"]].concat());
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        for row in &rows {
            assert!(common::f(row, "max_joint_accel_ratio") <= 1.0 + 1e-6, "{row}");
            assert!(common::f(row, "cut_time_s") < common::f(row, "cycle_time_s"), "{row}");
        }
        let motions: Vec<_> = objects
            .iter()
            .map(|o| export.join(format!("{}.motion.csv", o.trim_end_matches(".obj"))))
            .collect();
        let compare = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/toppra/compare.py");
        let result = std::process::Command::new(&python)
            .arg(compare)
            .arg("--limits")
            .arg(limits(arm, positioner, dir.path()))
            .args(&motions)
            .output()
            .expect("python runs");
        let (stdout, stderr) =
            (String::from_utf8_lossy(&result.stdout), String::from_utf8_lossy(&result.stderr));
        println!("{stdout}");
        assert!(result.status.success(), "{arm}: {stdout}\n{stderr}");
        assert_eq!(stdout.lines().count(), objects.len(), "one line per object: {stdout}");
    }
}
