//! The arguments of `eval` (and the plane and up-axis groups `cut` shares): the inputs and
//! outputs, the plane search, and the robot cell, turned into an [`EvalConfig`] with its
//! [`RobotSettings`]. Values are checked here, as clap parses them, so a bad one is a usage
//! error that names its flag.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use clap::Args;

use super::{parse_named, Verbosity};
use crate::eval::{
    EvalConfig, ObjectSize, PlacementMode, Positioner, RobotSettings, Shard, Units, DEFAULT_MAX_TILT_DEG,
    DEFAULT_SEED, DEFAULT_SIZE,
};
use crate::export::program::ProgramChoice;
use crate::mesh::Axis;
use crate::path::DEFAULT_SPACING;
use crate::plane::PlaneMethod;
use crate::robot::{
    IkMethod, Robot, ToolOffset, DEFAULT_CUT_ACCEL, DEFAULT_CUT_SPEED, DEFAULT_IK_MAX_SWEEPS, DEFAULT_IK_TOL,
    DEFAULT_TOOL_LENGTH,
};

#[derive(Debug, Args)]
pub(crate) struct EvalArgs {
    /// Mesh files (OBJ, STL, PLY, OFF, glTF/GLB, told apart by content) or directories, searched
    /// recursively for those extensions in sorted order. Default: objects/
    pub(crate) paths: Vec<PathBuf>,

    /// Refuse input files larger than this many MB before reading them.
    #[arg(long, value_name = "MB", default_value_t = crate::mesh::DEFAULT_MAX_INPUT_MB,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub(crate) max_input_mb: u64,

    #[command(flatten)]
    pub(crate) up: UpArgs,

    #[command(flatten)]
    pub(crate) plane: PlaneArgs,

    /// Worker threads (objects are evaluated in parallel; results are identical for any value).
    /// Default: the number of cores.
    #[arg(long, short = 'j', value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub(crate) jobs: Option<u64>,

    /// Directory (created if missing) for metrics.jsonl and metrics.csv (a line appended per
    /// finished object), metrics.json, report.md and plane_time.svg (rewritten every few seconds
    /// and at the end, when all files are written in input order), and report.html, written at
    /// the end (with a 3D view of every scene --export wrote). One eval at a time per folder.
    #[arg(long, default_value = "results")]
    pub(crate) out: PathBuf,

    /// Reuse the rows of the earlier run in --out whose status is ok, whose input (path, size,
    /// SHA-256) and config are unchanged, and whose journal line's seal (row_sha256 in
    /// metrics.jsonl) verifies; evaluate the rest (a row edited since, with a warning).
    #[arg(long)]
    pub(crate) resume: bool,

    /// Exit 0 when every object was attempted, even if some failed (their rows say status =
    /// error and why; `cutsim check` judges them, with expected_failures for the known ones), so
    /// that `cutsim eval … --allow-failures && cutsim check …` runs the gate. Without it such a run
    /// exits 3; bad usage and a run that cannot write its results exit 2 either way.
    #[arg(long)]
    pub(crate) allow_failures: bool,

    /// Evaluate only part I of N (0 <= I < N) of the inputs, chosen by a stable hash of each
    /// input's path; `cutsim merge` joins the parts' folders.
    #[arg(long, value_name = "I/N", value_parser = parse_named::<Shard>)]
    pub(crate) shard: Option<Shard>,

    /// Also write per object into DIR (created if missing): the two closed halves
    /// (<object>.above.obj, .below.obj, file coordinates), the cut loops (.loops.csv), the needle
    /// path (.path.csv, robot frame) and the joints per target (.joints.csv: q1..q6 rad, target,
    /// tip = FK of the joints, distance), and the glTF scene (.glb: halves, cut, path and the arm
    /// with its motion, robot frame; open it in a browser's glTF viewer or Blender).
    #[arg(long, value_name = "DIR")]
    pub(crate) export: Option<PathBuf>,

    /// With --export, the programs a robot cell runs, per object beside the other files: a
    /// comma-separated list of rapid (<object>.mod: ABB RAPID, MoveL and MoveAbsJ with the needle
    /// as tooldata and the object as the work object), urscript (<object>.script: movel and movej
    /// with literal base-frame poses), ros (<object>.trajectory.yaml: a ROS JointTrajectory with
    /// every sample of the motion) and auto (the arm's own: RAPID for ABB arms, URScript for UR
    /// arms, ROS for any other), or none. Every move ends at rest and carries its planned time.
    /// Default: auto.
    #[arg(long, value_name = "LIST", value_parser = parse_named::<ProgramChoice>, requires = "export")]
    pub(crate) program: Option<ProgramChoice>,

    #[command(flatten)]
    pub(crate) verbosity: Verbosity,

    #[command(flatten)]
    pub(crate) robot: RobotArgs,
}

/// A point given on the command line as `x,y,z`, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Xyz(pub(crate) [f64; 3]);

impl FromStr for Xyz {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        crate::text::parse_xyz(s)
            .map(Xyz)
            .ok_or_else(|| format!("'{s}' is not x,y,z with three finite numbers in metres"))
    }
}

impl fmt::Display for Xyz {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{}", self.0[0], self.0[1], self.0[2])
    }
}

#[derive(Debug, Args)]
pub(crate) struct UpArgs {
    /// The input files' up axis: x, y or z. Each file is turned on reading so that it points up
    /// the robot's z (a quarter turn: y-up (x, y, z) → (x, −z, y), x-up → (−z, y, x)); the plane,
    /// the halves and the transform are in those z-up coordinates. Default: each format's own,
    /// y for glTF/GLB (by its specification), z for OBJ, STL, PLY and OFF.
    #[arg(long, value_name = "AXIS", value_parser = parse_named::<Axis>)]
    pub(crate) up: Option<Axis>,
}

#[derive(Debug, Args)]
pub(crate) struct RobotArgs {
    /// Skip the robot stage (placement, needle path, plan and tracking); only load, plane and cut.
    #[arg(long)]
    pub(crate) no_robot: bool,

    /// Which arm: the name of a built-in one (the files of robots/ in the source tree; an unknown
    /// name lists them, and the default is the one whose file says default = true), or the path of
    /// a robot .toml file written like those (DH table with ranges and speeds, kinematics family,
    /// capsules, home pose, base radius, default object centre).
    #[arg(long, value_name = "NAME|PATH")]
    pub(crate) robot: Option<String>,

    /// Size of the placed object: its largest bounding-box edge, in metres, whatever the file's
    /// size; or keep: the file's own size, in --units. A kept object that is bigger than the
    /// robot's reach is still evaluated: the targets out of reach are skipped as `reach`.
    #[arg(long, value_name = "M|keep", default_value_t = ObjectSize::Fit(DEFAULT_SIZE),
          value_parser = object_size)]
    pub(crate) size: ObjectSize,

    /// With --size keep: what one file unit is, m (the default), cm, mm or in.
    #[arg(long, value_parser = parse_named::<Units>)]
    pub(crate) units: Option<Units>,

    /// With --placement fixed: where the object's volume centroid goes in the robot base frame,
    /// metres (x forward, z up); the default is the arm's own (its file's object_centre, for the
    /// default arm 0.30,0,0.30: in front of it at mid height). Also the fallback when no searched
    /// placement meets the constraints.
    #[arg(long, value_name = "X,Y,Z")]
    pub(crate) at: Option<Xyz>,

    /// Needle length from its base (the flange centre, unless --tool-offset moves it) to its tip,
    /// metres.
    #[arg(long, default_value_t = DEFAULT_TOOL_LENGTH, value_parser = positive)]
    pub(crate) tool_length: f64,

    /// The needle's mount on the flange: its base at X,Y,Z (metres) and the needle turned by
    /// RX,RY,RZ degrees (about fixed x, then y, then z), in the controller's flange frame (ABB's
    /// tool0, UR's tool flange), as a program's tooldata gives it; the needle runs --tool-length
    /// along its turned z. It moves the tip in the plan, the scene and the programs alike. Default:
    /// the arm file's tool_offset, else none (the needle on the flange axis). Each coordinate
    /// within ±1 m, the needle at most 60° from the flange axis.
    #[arg(long, value_name = "X,Y,Z[,RX,RY,RZ]", allow_hyphen_values = true)]
    pub(crate) tool_offset: Option<ToolOffset>,

    /// Largest step between cut targets along a loop, metres.
    #[arg(long, default_value_t = DEFAULT_SPACING, value_parser = positive)]
    pub(crate) spacing: f64,

    /// CCD stops when the tip is this close to its target, metres.
    #[arg(long, default_value_t = DEFAULT_IK_TOL, value_parser = positive)]
    pub(crate) ik_tol: f64,

    /// Which solver's poses the robot executes. analytic (default): the closed form's planned
    /// poses, exact and with every branch known. ccd: the thesis' Cyclic Coordinate Descent,
    /// solving each planned target from the pose planned before it, executed only where it
    /// passes the same feasibility test. Both are always measured (analytic_* and ccd_* columns).
    #[arg(long, default_value_t = IkMethod::default(), value_parser = parse_named::<IkMethod>)]
    pub(crate) ik: IkMethod,

    /// fixed: the centroid at --at, not turned. auto (default): search the centre (in reach,
    /// above the floor, clear of the base) and the yaw for the largest feasible share, preferring
    /// a placement whose neighbours (±25 mm, ±15°) are almost as good.
    #[arg(long, default_value_t = PlacementMode::default(), value_parser = parse_named::<PlacementMode>)]
    pub(crate) placement: PlacementMode,

    /// What holds the object. none (default); turntable: it turns about the vertical through its
    /// centroid (q7: ±180°, 90 °/s, angles tried every 15°); tilt-turn: a two-axis positioner
    /// tilts it about the horizontal axis through the centroid square to the robot (q7: ±90°,
    /// 60 °/s, every 30°) and turns it about the plate's normal (q8, as the turntable's). The
    /// angles are chosen per target and change only while the needle is out; q7, q8 in joints.csv
    /// and motion.csv.
    #[arg(long, default_value_t = Positioner::default(), value_parser = parse_named::<Positioner>)]
    pub(crate) positioner: Positioner,

    /// Largest angle between the needle and the into-material direction, degrees (0: within 0.1°).
    #[arg(long, default_value_t = DEFAULT_MAX_TILT_DEG, value_parser = tilt)]
    pub(crate) max_tilt: f64,

    /// Tip speed of the cut, mm/s: the straight moves with the needle in the material (cut, back
    /// along the slit, plunge, retract) run at it, or slower where a joint's speed limit needs it.
    /// The default is ABB's predefined v50.
    #[arg(long, value_name = "MM_PER_S", default_value_t = DEFAULT_CUT_SPEED * 1e3, value_parser = positive)]
    pub(crate) cut_speed: f64,

    /// Tip acceleration limit of those straight moves, mm/s²: every move starts and stops at rest,
    /// the joints within their own acceleration limits (the arm file's accel_deg_s2) as well.
    #[arg(long, value_name = "MM_PER_S2", default_value_t = DEFAULT_CUT_ACCEL * 1e3, value_parser = positive)]
    pub(crate) cut_accel: f64,

    /// CCD sweeps (flange to waist) per target at most.
    #[arg(long, alias = "ik-iters", default_value_t = DEFAULT_IK_MAX_SWEEPS,
          value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub(crate) ik_max_sweeps: u64,
}

impl RobotArgs {
    /// The robot settings, or why the placement cannot work.
    fn settings(&self) -> Result<Option<RobotSettings>, String> {
        if self.no_robot {
            return Ok(None);
        }
        let size = match (self.size, self.units) {
            (ObjectSize::Keep { .. }, units) => ObjectSize::Keep { keep: units.unwrap_or_default() },
            (ObjectSize::Fit(size), Some(units)) => {
                return Err(format!(
                    "--units {units} says what one file unit is, which only --size keep uses; --size {size} \
                     scales every object to {size} m whatever its units"
                ))
            }
            (fit, None) => fit,
        };
        let arm = match &self.robot {
            Some(spec) => {
                Robot::named_or_file(spec, self.tool_length).map_err(|e| format!("--robot: {e}"))?
            }
            None => Robot::default_arm(self.tool_length),
        };
        let arm = match self.tool_offset {
            Some(offset) => arm.with_tool_offset(offset),
            None => arm,
        };
        let default_at = Xyz(arm.object_centre.into());
        let settings = RobotSettings {
            size,
            at: self.at.as_ref().unwrap_or(&default_at).0,
            arm: std::sync::Arc::new(arm),
            spacing: self.spacing,
            ik_tol: self.ik_tol,
            ik_max_sweeps: self.ik_max_sweeps,
            ik: self.ik,
            placement: self.placement,
            positioner: self.positioner,
            max_tilt: self.max_tilt.to_radians(),
            cut_speed: self.cut_speed * 1e-3,
            cut_accel: self.cut_accel * 1e-3,
            programs: ProgramChoice::default(),
        };
        settings.check_reach().map_err(|e| format!("{e}; move it closer (default --at {default_at})"))?;
        Ok(Some(settings))
    }
}

fn tilt(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.0..=90.0).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v} is not an angle from 0 to 90 degrees")),
        Err(e) => Err(format!("'{s}' is not a number: {e}")),
    }
}

fn object_size(s: &str) -> Result<ObjectSize, String> {
    if s == "keep" {
        return Ok(ObjectSize::Keep { keep: Units::default() });
    }
    positive(s).map(ObjectSize::Fit).map_err(|e| format!("{e}; give a size in metres or keep"))
}

fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} is not a positive finite number")),
        Err(e) => Err(format!("'{s}' is not a number: {e}")),
    }
}

#[derive(Debug, Args)]
pub(crate) struct PlaneArgs {
    /// How to choose the halving plane.
    ///
    /// exact (default): the plane through the volume centroid whose normal is a root of
    /// V_above(n) − V/2, found by bracketing root finding on the great circle from the axis of
    /// least inertia (the object's longest direction, so the cut goes across it) toward the axis of
    /// greatest inertia, on the side of the sign change; the root that bracketed Newton steps
    /// reach from that start (in practice the nearest) is taken, to machine precision.
    /// box: the 2020 thesis' Box complex search, seeded by --seed (the baseline; like the thesis,
    /// it clips every triangle for each evaluation).
    /// normal:x,y,z: cut with this direction; the offset that halves the volume is solved.
    /// robot (eval with the robot stage only): of the exact halving planes (one for every normal),
    /// the one whose plan executes the most cut targets, ties to the shorter cycle: normals over a
    /// hemisphere are screened by a coarse placement search, the exact plane and the best few are
    /// placed and planned in full (feasible_pct against exact_plane_feasible_pct shows the gain;
    /// about 2.3 times the time of exact on the shipped objects).
    #[arg(long, default_value_t = PlaneMethod::default(), value_parser = parse_named::<PlaneMethod>, verbatim_doc_comment)]
    pub(crate) plane: PlaneMethod,

    /// Seed for the box search's random starting complex.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub(crate) seed: u64,
}

impl EvalArgs {
    /// The evaluation settings these arguments ask for, or a usage error naming the flag.
    pub(crate) fn config(&self) -> Result<EvalConfig, String> {
        let mut robot = self.robot.settings()?;
        match (&mut robot, self.program) {
            (Some(settings), program) => {
                settings.programs = program.unwrap_or_default();
                settings.programs.check(&settings.arm).map_err(|e| format!("--program: {e}"))?;
            }
            (None, Some(program)) if program != ProgramChoice::NONE => {
                return Err(format!(
                "--program {program} writes the robot's programs, and --no-robot skips the robot: drop one"
            ))
            }
            (None, _) => {}
        }
        if self.plane.plane == PlaneMethod::Robot && robot.is_none() {
            return Err(
                "--plane robot chooses the halving plane by what the robot executes, which --no-robot \
                        skips: drop --no-robot, or give --plane exact"
                    .into(),
            );
        }
        Ok(EvalConfig {
            plane: self.plane.plane,
            seed: self.plane.seed,
            robot,
            export_dir: self.export.clone(),
            max_input_mb: self.max_input_mb,
            up: self.up.up,
            ..EvalConfig::default()
        })
    }

    /// The inputs, `objects/` when none are given.
    pub(crate) fn inputs(&self) -> Vec<PathBuf> {
        if self.paths.is_empty() {
            vec![PathBuf::from("objects")]
        } else {
            self.paths.clone()
        }
    }

    /// Worker threads: `--jobs`, else the number of cores.
    pub(crate) fn jobs(&self) -> usize {
        self.jobs.map_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()), |j| j as usize)
    }
}
