//! The command line, and only that: clap parses the arguments and this module turns them into the
//! plain config structs the rest of the crate takes. Nothing else in the crate sees clap.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use crate::eval::{EvalConfig, RobotSettings, DEFAULT_SIZE};
use crate::path::DEFAULT_SPACING;
use crate::plane::PlaneMethod;
use crate::robot::DEFAULT_TOOL_LENGTH;

#[derive(Debug, Parser)]
#[command(
    name = "cutsim",
    version,
    about = "Cut 3D objects exactly in half with a simulated ABB IRB 120 and measure how well it went",
    long_about = "cutsim finds the plane that halves each object's volume, splits the mesh into two closed \
halves, drives a simulated ABB IRB 120 along the cut with CCD inverse kinematics, and writes metric \
tables (results/metrics.csv, metrics.json, report.md) that can be compared, plotted and gated in CI.\n\nExit codes: 0 all objects evaluated (and all thresholds hold); 1 a `check` threshold or \
baseline regression failed; 2 bad usage or an object that could not be evaluated."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Evaluate every object: load, repair, halving plane, cut, needle path and CCD tracking by the
    /// IRB 120; write results/metrics.{csv,json}, report.md and plane_time.svg.
    Eval(EvalArgs),
    /// Cut one object and write its two closed halves and loops (the `eval --export` files).
    Cut(CutArgs),
    /// Write procedural test objects (closed, outward OBJ) of shape families that vary dimension,
    /// curvature and convexity.
    Generate(GenerateArgs),
    /// Rewrite report.md and plane_time.svg from a metrics.json.
    Report(ReportArgs),
    /// Check a metrics.json against thresholds and optionally a baseline run (exit 1 on failure).
    Check(CheckArgs),
}

#[derive(Debug, Args)]
pub struct CutArgs {
    /// The OBJ mesh to cut.
    pub mesh: PathBuf,

    #[command(flatten)]
    pub plane: PlaneArgs,

    /// Directory for <object>.above.obj, <object>.below.obj and <object>.loops.csv.
    #[arg(long, default_value = "results/cut")]
    pub out: PathBuf,
}

impl CutArgs {
    pub fn config(&self) -> EvalConfig {
        EvalConfig {
            plane: self.plane.plane,
            seed: self.plane.seed,
            robot: None,
            export_dir: Some(self.out.clone()),
            ..EvalConfig::default()
        }
    }
}

#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Directory to write the OBJ files into (created if missing).
    #[arg(default_value = "objects")]
    pub dir: PathBuf,

    /// Seed for the seeded shapes (the bumpy blobs); the same seed gives the same bytes.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Only these families (repeatable). Default: all of them.
    #[arg(long = "family", value_name = "NAME")]
    pub families: Vec<String>,

    /// Segments around a full circle (4 to 2048). Default: 80.
    #[arg(long)]
    pub resolution: Option<u32>,

    /// List the families and exit.
    #[arg(long)]
    pub list: bool,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The metrics.json of an `eval` run.
    pub metrics: PathBuf,

    /// Directory for report.md and plane_time.svg. Default: beside the metrics file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The metrics.json of an `eval` run.
    pub metrics: PathBuf,

    /// Thresholds in TOML: a [default] table and [objects.NAME] overrides, e.g. `re_v_pct.max = 1e-10`.
    #[arg(long)]
    pub thresholds: PathBuf,

    /// A previous metrics.json; non-timing metrics that got worse by more than --tolerance fail.
    #[arg(long)]
    pub baseline: Option<PathBuf>,

    /// Allowed worsening against the baseline, in percent.
    #[arg(long, default_value_t = 1.0)]
    pub tolerance: f64,

    /// Also compare timings (*_ms) with the baseline: fail when new > --timing-ratio × old.
    #[arg(long)]
    pub timings: bool,

    /// Allowed slowdown factor for --timings.
    #[arg(long, default_value_t = 2.0)]
    pub timing_ratio: f64,
}

impl CheckArgs {
    pub fn options(&self) -> crate::check::CheckOptions {
        crate::check::CheckOptions {
            tolerance_pct: self.tolerance,
            timing_ratio: self.timings.then_some(self.timing_ratio),
        }
    }
}

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// OBJ files or directories of them (their *.obj, sorted). Default: objects/
    pub paths: Vec<PathBuf>,

    #[command(flatten)]
    pub plane: PlaneArgs,

    /// Worker threads (objects are evaluated in parallel). Default: the number of cores.
    #[arg(long, short = 'j', value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,

    /// Directory for metrics.csv and metrics.json (rewritten after every finished object).
    #[arg(long, default_value = "results")]
    pub out: PathBuf,

    /// Also write per object into DIR: the two closed halves (<object>.above.obj, .below.obj, file
    /// coordinates), the cut loops (.loops.csv), the needle path (.path.csv, robot frame) and the
    /// joints per target (.joints.csv: q1..q6 rad, target, tip = FK of the joints, distance).
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,

    /// No progress bar (it is hidden anyway when stderr is not a terminal).
    #[arg(long, short = 'q')]
    pub quiet: bool,

    #[command(flatten)]
    pub robot: RobotArgs,
}

#[derive(Debug, Args)]
pub struct RobotArgs {
    /// Skip the robot stage (placement, needle path, CCD); only load, plane and cut.
    #[arg(long)]
    pub no_robot: bool,

    /// Size of the placed object: its largest bounding-box edge, in metres.
    #[arg(long, default_value_t = DEFAULT_SIZE, value_parser = positive)]
    pub size: f64,

    /// Where the object's volume centroid goes in the robot base frame, metres (x forward, z up).
    /// The default puts a 0.15 m object in front of the IRB 120 at mid height, where the needle
    /// reaches every side of it.
    #[arg(long, value_name = "X,Y,Z", default_value = "0.3,0,0.3", value_parser = point)]
    pub at: [f64; 3],

    /// Needle length along the flange z axis, metres.
    #[arg(long, default_value_t = DEFAULT_TOOL_LENGTH, value_parser = positive)]
    pub tool_length: f64,

    /// Largest step between cut targets along a loop, metres.
    #[arg(long, default_value_t = DEFAULT_SPACING, value_parser = positive)]
    pub spacing: f64,

    /// Inverse kinematics: ccd (Cyclic Coordinate Descent, as in the thesis) is the only one.
    #[arg(long, default_value = "ccd", value_parser = ["ccd"])]
    pub ik: String,

    /// CCD stops when the tip is this close to its target, metres (default 1e-5 = 0.01 mm).
    #[arg(long, default_value_t = 1e-5, value_parser = positive)]
    pub ik_tol: f64,

    /// CCD sweeps per target at most.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub ik_iters: u64,
}

/// The IRB 120's reach from the shoulder to the wrist centre, metres.
const WRIST_REACH: f64 = 0.58;
/// Height of the shoulder above the base, metres.
const SHOULDER_HEIGHT: f64 = 0.29;

impl RobotArgs {
    /// The robot settings, or why the placement cannot work.
    pub fn settings(&self) -> Result<Option<RobotSettings>, String> {
        if self.no_robot {
            return Ok(None);
        }
        let shoulder = nalgebra::Point3::new(0.0, 0.0, SHOULDER_HEIGHT);
        let far = (nalgebra::Point3::from(self.at) - shoulder).norm() + self.size / 2.0;
        let reach = WRIST_REACH + self.tool_length + 0.072;
        if far > reach {
            return Err(format!(
                "--at {},{},{} with --size {} puts the object up to {far:.3} m from the shoulder, beyond the \
                 IRB 120's reach of {reach:.3} m with this tool; move it closer (default --at 0.3,0,0.3)",
                self.at[0], self.at[1], self.at[2], self.size
            ));
        }
        Ok(Some(RobotSettings {
            size: self.size,
            at: self.at,
            tool_length: self.tool_length,
            spacing: self.spacing,
            ik_tol: self.ik_tol,
            ik_iters: self.ik_iters as usize,
        }))
    }
}

fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} is not a positive finite number")),
        Err(e) => Err(format!("'{s}' is not a number: {e}")),
    }
}

fn point(s: &str) -> Result<[f64; 3], String> {
    let values: Result<Vec<f64>, _> = s.split(',').map(|v| v.trim().parse::<f64>()).collect();
    match values.as_deref() {
        Ok([x, y, z]) if [x, y, z].iter().all(|v| v.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(format!("'{s}' is not x,y,z with three finite numbers in metres")),
    }
}

#[derive(Debug, Args)]
pub struct PlaneArgs {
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
    #[arg(long, default_value = "exact", value_parser = parse_plane, verbatim_doc_comment)]
    pub plane: PlaneMethod,

    /// Seed for the box search's random starting complex.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

fn parse_plane(s: &str) -> Result<PlaneMethod, String> {
    s.parse()
}

impl EvalArgs {
    /// The evaluation settings these arguments ask for, or a usage error naming the flag.
    pub fn config(&self) -> Result<EvalConfig, String> {
        Ok(EvalConfig {
            plane: self.plane.plane,
            seed: self.plane.seed,
            robot: self.robot.settings()?,
            export_dir: self.export.clone(),
            ..EvalConfig::default()
        })
    }

    /// The inputs, `objects/` when none are given.
    pub fn inputs(&self) -> Vec<PathBuf> {
        if self.paths.is_empty() {
            vec![PathBuf::from("objects")]
        } else {
            self.paths.clone()
        }
    }

    /// Worker threads: `--jobs`, else the number of cores.
    pub fn jobs(&self) -> usize {
        self.jobs.map_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()), |j| j as usize)
    }
}
