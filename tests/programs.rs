//! The programs `eval --export --program` writes, read back and replayed against the exported
//! `motion.csv` (`cutsim::program::replay`): the needle tip within 0.001 mm and its axis within
//! 0.001° of the plan at every linear target, the joints of the planned branch, joint targets and
//! times to their printed digits. RAPID modules are also checked by `rapidchecker` (PyPI, a RAPID
//! grammar checker: about 20 ms a line, so each module is sampled) and trajectories loaded with
//! PyYAML and compared with `motion.csv` (`tests/programs/check.py`; at about 1 MB/s, only the
//! smallest two of each folder of all objects). The cube runs on the IRB 120,
//! the UR5e and the tilt-and-turn positioner in every `cargo test`; every shipped object on all
//! three in the ignored test `.ci/run` runs, from its own evaluations.

mod common;

use std::path::{Path, PathBuf};

use cutsim::program::read::{read_rapid, read_trajectory, read_urscript};
use cutsim::program::replay::{read_motion_csv, replay_rapid, replay_trajectory, replay_urscript, Replay};
use cutsim::robot::Robot;

/// The Python packages of the independent checks.
const CHECKERS: [&str; 2] = ["rapidchecker==0.1.5", "PyYAML==6.0.2"];

/// Half the last printed digit (and a rounding's worth): RAPID's degrees and seconds (6 decimals),
/// URScript's radians (10), the trajectory's radians (9) and nanoseconds.
const RAPID_DEG: f64 = 0.5e-6 + 1e-9;
const RAPID_S: f64 = 0.5e-6 + 1e-9;
const URSCRIPT_DEG: f64 = 0.5e-10 * 57.296 + 1e-12;
const ROS_DEG: f64 = 0.5e-9 * 57.296 + 1e-12;
const NANOSECOND_S: f64 = 0.5e-9 + 1e-12;

/// One evaluation whose programs are replayed.
struct Run {
    /// Its name (a folder under `CUTSIM_CLI_RESULTS` in CI).
    name: &'static str,
    arm: &'static str,
    flags: &'static [&'static str],
    /// `--tool-offset`'s value, or empty.
    tool_offset: &'static str,
}

const RUNS: [Run; 3] = [
    Run { name: "", arm: "irb120", flags: &["--program", "auto,ros"], tool_offset: "" },
    Run { name: "ur5e", arm: "ur5e", flags: &["--robot", "ur5e", "--program", "auto,ros"], tool_offset: "" },
    // The positioner a plan uses is the row's: a narrower choice where it executes more.
    Run {
        name: "tilt-turn",
        arm: "irb120",
        flags: &["--positioner", "tilt-turn", "--program", "rapid,ros"],
        tool_offset: "",
    },
];

/// A needle mounted 36 mm off the flange centre and turned 27° from its axis.
const OFFSET: &str = "0.03,-0.02,0.01,10,-25,40";

const OFFSET_RUNS: [Run; 2] = [
    Run { name: "", arm: "irb120", flags: &["--program", "auto,ros"], tool_offset: OFFSET },
    Run { name: "", arm: "ur5e", flags: &["--robot", "ur5e", "--program", "auto,ros"], tool_offset: OFFSET },
];

/// The largest differences over the programs of one folder, and how many were read.
#[derive(Debug, Default)]
struct Summary {
    programs: usize,
    linear_targets: usize,
    worst_tip_mm: f64,
    worst_axis_deg: f64,
    worst_joint_deg: f64,
}

impl Summary {
    fn add(&mut self, replay: &Replay) {
        self.programs += 1;
        self.linear_targets += replay.linear_targets;
        self.worst_tip_mm = self.worst_tip_mm.max(replay.tip_mm);
        self.worst_axis_deg = self.worst_axis_deg.max(replay.axis_deg);
        self.worst_joint_deg = self.worst_joint_deg.max(replay.joint_deg);
    }
}

/// Reads and replays every program in `export` against its object's `motion.csv`; the objects
/// whose program is missing or off are listed in the panic.
fn replay_folder(export: &Path, run: &Run) -> Summary {
    let mut arm = Robot::builtin(run.arm, 0.15).expect("a built-in arm");
    if !run.tool_offset.is_empty() {
        arm = arm.with_tool_offset(run.tool_offset.parse().expect("an offset"));
    }
    let mut summary = Summary::default();
    let mut failures = Vec::new();
    let mut motions: Vec<PathBuf> = std::fs::read_dir(export)
        .expect("the export folder")
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".motion.csv"))
        .collect();
    motions.sort();
    assert!(!motions.is_empty(), "no motion.csv in {}", export.display());
    for motion_path in &motions {
        let stem =
            motion_path.file_name().unwrap().to_string_lossy().trim_end_matches(".motion.csv").to_owned();
        let motion = read_motion_csv(&std::fs::read_to_string(motion_path).unwrap()).unwrap();
        let text = |suffix: &str| std::fs::read_to_string(export.join(format!("{stem}{suffix}")));
        let native = if run.arm == "ur5e" { ".script" } else { ".mod" };
        let program = text(native).map_err(|e| format!("{native}: {e}"));
        let yaml = text(".trajectory.yaml").map_err(|e| format!(".trajectory.yaml: {e}"));
        let outcomes = [
            match native {
                ".mod" => (
                    "rapid",
                    program
                        .and_then(|p| read_rapid(&p).map_err(|e| e.to_string()))
                        .and_then(|p| replay_rapid(&p, &arm, &motion)),
                    RAPID_DEG,
                ),
                _ => (
                    "urscript",
                    program
                        .and_then(|p| read_urscript(&p).map_err(|e| e.to_string()))
                        .and_then(|p| replay_urscript(&p, &arm, &motion)),
                    URSCRIPT_DEG,
                ),
            },
            (
                "ros",
                yaml.and_then(|y| read_trajectory(&y).map_err(|e| e.to_string()))
                    .and_then(|t| replay_trajectory(&t, &arm, &motion)),
                ROS_DEG,
            ),
        ];
        for (language, outcome, printed_deg) in outcomes {
            let printed_s = if language == "ros" { NANOSECOND_S } else { RAPID_S };
            match outcome.and_then(|r| r.check(printed_deg, printed_s).map(|()| r)) {
                Ok(replay) => summary.add(&replay),
                Err(e) => failures.push(format!("{stem} {language}: {e}")),
            }
        }
    }
    assert!(failures.is_empty(), "{} ({}):\n{}", export.display(), run.arm, failures.join("\n"));
    summary
}

/// `cutsim eval OBJECTS RUN.flags --export` in a temporary folder: (its folder, the export).
fn evaluate(objects: &[PathBuf], run: &Run) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let export = dir.path().join("export");
    let output = common::cutsim()
        .arg("eval")
        .args(objects)
        .args(run.flags)
        .args(if run.tool_offset.is_empty() { vec![] } else { vec!["--tool-offset", run.tool_offset] })
        .arg("--export")
        .arg(&export)
        .arg("--out")
        .arg(dir.path())
        .arg("-q")
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    (dir, export)
}

/// `tests/programs/check.py` on the folders: rapidchecker on every module (sampled to at most
/// `lines` lines) and PyYAML on the `trajectories` smallest trajectories of each folder (0: all),
/// compared with their motion.csv.
fn independent_checks(folders: &[&Path], lines: usize, trajectories: usize) {
    let python = common::tools::python_venv("programs", &CHECKERS);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/programs/check.py");
    let output = std::process::Command::new(python)
        .arg(script)
        .arg(lines.to_string())
        .arg(trajectories.to_string())
        .args(folders)
        .output()
        .expect("python runs");
    assert!(
        output.status.success(),
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn the_cube_s_programs_replay_its_plan_on_every_arm_and_positioner() {
    let mut folders = Vec::new();
    for run in &RUNS {
        let (dir, export) = evaluate(&[common::object("cube.obj")], run);
        let summary = replay_folder(&export, run);
        assert_eq!(summary.programs, 2, "{summary:?}");
        assert!(summary.linear_targets > 50, "{summary:?}");
        folders.push((dir, export));
    }
    let paths: Vec<&Path> = folders.iter().map(|(_, e)| e.as_path()).collect();
    independent_checks(&paths, 300, 0);
}

#[test]
fn an_offset_needle_s_programs_replay_its_plan_and_state_the_offset() {
    for run in &OFFSET_RUNS {
        let (_dir, export) = evaluate(&[common::object("cube.obj")], run);
        let summary = replay_folder(&export, run);
        eprintln!("{} with --tool-offset {OFFSET}: {summary:?}", run.arm);
        assert_eq!(summary.programs, 2, "{summary:?}");
        assert!(summary.linear_targets > 50, "{summary:?}");
        // The tool as the controller takes it: the needle's base at the offset, its tip 0.15 m
        // along the turned z.
        let native = if run.arm == "ur5e" { "cube.script" } else { "cube.mod" };
        let text = std::fs::read_to_string(export.join(native)).unwrap();
        let tool = cutsim::robot::Tool::new(0.15, OFFSET.parse().unwrap(), 0.0).in_controller_flange();
        let t = tool.translation.vector;
        let shown = if run.arm == "ur5e" {
            format!("set_tcp(p[{:.10}, {:.10}, {:.10}, ", t.x, t.y, t.z)
        } else {
            format!("tooldata tNeedle := [TRUE, [[{:.6}, {:.6}, {:.6}], ", t.x * 1e3, t.y * 1e3, t.z * 1e3)
        };
        assert!(text.contains(&shown), "{native} lacks {shown}:\n{}", &text[..text.len().min(1500)]);
    }
}

#[test]
fn a_file_name_with_a_newline_a_quote_and_a_bang_adds_no_line_to_a_program() {
    let dir = tempfile::tempdir().unwrap();
    let name = "cube\"!\nENDPROC\nMoveL x;#";
    let file = dir.path().join(format!("{name}.obj"));
    std::fs::copy(common::object("cube.obj"), &file).unwrap();
    for run in &RUNS[..2] {
        let (_out, export) = evaluate(std::slice::from_ref(&file), run);
        replay_folder(&export, run);
        for entry in std::fs::read_dir(&export).unwrap() {
            let path = entry.unwrap().path();
            let is_program =
                [".mod", ".script", ".trajectory.yaml"].iter().any(|s| path.to_string_lossy().ends_with(s));
            if is_program {
                // The name is only ever in a comment, on the comment's own line.
                let text = std::fs::read_to_string(&path).unwrap();
                for line in text.lines().filter(|l| l.contains("ENDPROC_MoveL x;") || l.contains("MoveL x;"))
                {
                    assert!(line.trim_start().starts_with(['!', '#']), "{line}");
                }
            }
        }
    }
}

#[test]
#[ignore = "three evaluations of objects/ with their programs (~1 min in release); .ci/run runs it"]
fn every_shipped_object_s_programs_replay_its_plan() {
    let given = std::env::var_os("CUTSIM_CLI_RESULTS").map(PathBuf::from);
    let mut objects: Vec<PathBuf> = std::fs::read_dir(common::object(""))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    objects.sort();
    let mut kept = Vec::new();
    let mut folders = Vec::new();
    for run in &RUNS {
        let export = match &given {
            Some(dir) => dir.join(run.name).join("export"),
            None => {
                let (dir, export) = evaluate(&objects, run);
                kept.push(dir);
                export
            }
        };
        let summary = replay_folder(&export, run);
        assert_eq!(summary.programs, 2 * objects.len(), "{} {summary:?}", run.arm);
        eprintln!("{} {}: {summary:?}", run.arm, run.name);
        folders.push(export);
    }
    let paths: Vec<&Path> = folders.iter().map(PathBuf::as_path).collect();
    independent_checks(&paths, 30, 2);
}

#[test]
fn a_program_list_that_cannot_be_written_is_a_usage_error_naming_the_fix() {
    let dir = tempfile::tempdir().unwrap();
    let export = dir.path().to_str().unwrap();
    let cube = common::object("cube.obj");
    let cases: [(&[&str], &str); 4] = [
        (&["--program", "ros"], "--export"),
        (&["--program", "ros,krl", "--export", export], "unknown program 'krl'"),
        (&["--robot", "ur5e", "--program", "rapid", "--export", export], "kinematics opw"),
        (&["--no-robot", "--program", "ros", "--export", export], "--no-robot"),
    ];
    for (flags, message) in cases {
        let output = common::cutsim()
            .arg("eval")
            .arg(&cube)
            .args(flags)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(stderr.contains(message), "{flags:?}: {stderr}");
    }
}
