//! The command line, and only that: clap parses the arguments and this module turns them into the
//! plain config structs the rest of the crate takes. Nothing else in the crate sees clap. Every
//! default is taken from the constant or `Default` impl that owns it, never typed twice.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use clap::{Args, Parser, Subcommand};

use crate::check::{CheckOptions, ReportFormat, DEFAULT_TIMING_RATIO, DEFAULT_TOLERANCE_PCT};
use crate::eval::{
    EvalConfig, ObjectSize, PlacementMode, Positioner, RobotSettings, Shard, Units, DEFAULT_MAX_TILT_DEG,
    DEFAULT_SEED, DEFAULT_SIZE,
};
use crate::generate::DEFAULT_RESOLUTION;
use crate::mesh::Axis;
use crate::path::DEFAULT_SPACING;
use crate::plane::PlaneMethod;
use crate::robot::{
    IkMethod, DEFAULT_CUT_SPEED, DEFAULT_IK_MAX_SWEEPS, DEFAULT_IK_TOL, DEFAULT_OBJECT_CENTRE,
    DEFAULT_TOOL_LENGTH,
};

/// The parsed command line.
#[derive(Debug, Parser)]
#[command(
    name = "cutsim",
    version,
    about = "Cut 3D objects exactly in half with a simulated ABB IRB 120 and measure how well it went",
    long_about = "cutsim finds the plane that halves each object's volume, splits the mesh into two closed \
halves, drives a simulated ABB IRB 120 along the cut with CCD inverse kinematics, and writes metric \
tables (results/metrics.csv, metrics.json, report.md) that can be compared, plotted and gated in CI.\n\n\
Messages and summaries go to stderr; data (generate --list, completions, man) to stdout.\n\n\
Exit codes: 0 all objects evaluated (and all thresholds hold); 1 a `check` threshold or \
baseline regression failed; 2 bad usage or an object that could not be evaluated."
)]
pub struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Evaluate every object: load, repair, halving plane, cut, needle path, placement and a
    /// collision-free cut by the IRB 120 (closed-form IK; CCD measured beside it); write
    /// results/metrics.{jsonl,csv,json}, report.md, plane_time.svg and report.html.
    Eval(EvalArgs),
    /// Cut one object and write its two closed halves and loops (the `eval --export` files).
    Cut(CutArgs),
    /// Write procedural test objects (closed, outward OBJ) of shape families that vary dimension,
    /// curvature and convexity.
    Generate(GenerateArgs),
    /// Rewrite report.md, plane_time.svg and report.html from a metrics.json.
    Report(ReportArgs),
    /// Check a metrics.json against thresholds and optionally a baseline run (exit 1 on failure).
    Check(CheckArgs),
    /// Merge the results folders of the shards of one batch (`eval --shard I/N`) into one, with
    /// the tables a single run over all inputs writes.
    Merge(MergeArgs),
    /// Print a shell completion script to stdout, e.g. `cutsim completions bash > ~/.local/share/bash-completion/completions/cutsim`.
    Completions(CompletionsArgs),
    /// Print the man page (roff) to stdout, e.g. `cutsim man | man -l -`, or write one page per
    /// command with --out.
    Man(ManArgs),
}

/// What the terminal shows besides the summary line.
#[derive(Debug, Args, Clone, Copy)]
pub(crate) struct Verbosity {
    /// No progress bar and no per-object warnings (errors and the summary still print).
    #[arg(long, short = 'q', conflicts_with = "verbose")]
    pub(crate) quiet: bool,

    /// One line per finished object with its key figures.
    #[arg(long, short = 'v')]
    pub(crate) verbose: bool,
}

#[derive(Debug, Args)]
pub(crate) struct CutArgs {
    /// The mesh to cut (OBJ, STL, PLY, OFF, glTF/GLB).
    pub(crate) mesh: PathBuf,

    #[command(flatten)]
    pub(crate) plane: PlaneArgs,

    #[command(flatten)]
    pub(crate) up: UpArgs,

    /// Directory (created if missing) for <object>.above.obj and <object>.below.obj (the closed
    /// halves, file coordinates turned z-up) and <object>.loops.csv (the cut loops).
    #[arg(long, default_value = "results/cut")]
    pub(crate) out: PathBuf,
}

impl CutArgs {
    pub(crate) fn config(&self) -> EvalConfig {
        EvalConfig {
            plane: self.plane.plane,
            seed: self.plane.seed,
            robot: None,
            export_dir: Some(self.out.clone()),
            up: self.up.up,
            ..EvalConfig::default()
        }
    }
}

#[derive(Debug, Args)]
pub(crate) struct GenerateArgs {
    /// Directory (created if missing) for one <name>.obj per object and SOURCES.md, which says
    /// how each was made and its analytic volume.
    #[arg(default_value = "objects")]
    pub(crate) dir: PathBuf,

    /// Seed for the seeded shapes (the bumpy blobs); the same seed gives the same bytes.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub(crate) seed: u64,

    /// Only these families (repeatable). Default: all of them (see --list).
    #[arg(long = "family", value_name = "NAME")]
    pub(crate) families: Vec<String>,

    /// Segments around a full circle (4 to 2048).
    #[arg(long, default_value_t = DEFAULT_RESOLUTION)]
    pub(crate) resolution: u32,

    /// List the families on stdout and exit.
    #[arg(long)]
    pub(crate) list: bool,
}

#[derive(Debug, Args)]
pub(crate) struct ReportArgs {
    /// The metrics.json of an `eval` run.
    pub(crate) metrics: PathBuf,

    /// Directory (created if missing) for report.md, plane_time.svg and report.html. Default:
    /// beside the metrics file.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,

    /// The run's `--export` folder: report.html embeds its `<object>.glb` scenes. Default: none,
    /// so the page has no 3D views.
    #[arg(long, value_name = "DIR")]
    pub(crate) scenes: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub(crate) struct CheckArgs {
    /// The metrics.json of an `eval` run.
    pub(crate) metrics: PathBuf,

    /// Thresholds in TOML: a [default] table and [objects.NAME] overrides, e.g. `re_v_pct.max = 1e-10`.
    #[arg(long)]
    pub(crate) thresholds: PathBuf,

    /// A previous metrics.json; non-timing metrics that got worse by more than --tolerance fail.
    #[arg(long)]
    pub(crate) baseline: Option<PathBuf>,

    /// Allowed worsening against the baseline, in percent.
    #[arg(long, default_value_t = DEFAULT_TOLERANCE_PCT)]
    pub(crate) tolerance: f64,

    /// Also compare timings (*_ms) with the baseline: fail when new > --timing-ratio × old. Only
    /// meaningful against a baseline written on the same machine.
    #[arg(long)]
    pub(crate) timings: bool,

    /// Allowed slowdown factor for --timings.
    #[arg(long, default_value_t = DEFAULT_TIMING_RATIO)]
    pub(crate) timing_ratio: f64,

    /// Accept a thresholds file with no checks, and a run with no objects (both are errors
    /// otherwise: a gate that checks nothing passes everything).
    #[arg(long)]
    pub(crate) allow_empty: bool,

    /// Judge a run that did not finish (`"complete": false`: killed, still running, or merged
    /// with --allow-missing) instead of failing it.
    #[arg(long)]
    pub(crate) allow_incomplete: bool,

    /// text: failures and a verdict on stderr. json: the same as one JSON object on stdout.
    /// junit: JUnit XML on stdout (one test case per object, one failure per failed check), as
    /// GitLab and Jenkins read it; the verdict line still goes to stderr.
    #[arg(long, default_value_t = ReportFormat::Text, value_parser = parse_named::<ReportFormat>)]
    pub(crate) format: ReportFormat,
}

impl CheckArgs {
    pub(crate) fn options(&self) -> CheckOptions {
        CheckOptions {
            tolerance_pct: self.tolerance,
            timing_ratio: self.timings.then_some(self.timing_ratio),
            allow_empty: self.allow_empty,
            allow_incomplete: self.allow_incomplete,
        }
    }
}

#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// The results folders of the shards (or their metrics.json files).
    #[arg(required = true)]
    pub(crate) shards: Vec<PathBuf>,

    /// Directory (created if missing) for the merged metrics.csv, metrics.jsonl, metrics.json,
    /// report.md and plane_time.svg.
    #[arg(long)]
    pub(crate) out: PathBuf,

    /// Merge even when some shards of the batch are not given; the result is marked incomplete.
    #[arg(long)]
    pub(crate) allow_missing: bool,
}

#[derive(Debug, Args)]
pub(crate) struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub(crate) shell: clap_complete::Shell,
}

#[derive(Debug, Args)]
pub(crate) struct ManArgs {
    /// Write cutsim.1 and one cutsim-<command>.1 per command into this directory (created if
    /// missing) instead of printing cutsim.1 to stdout.
    #[arg(long, value_name = "DIR")]
    pub(crate) out: Option<PathBuf>,
}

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
    /// metres (x forward, z up); the default is in front of the IRB 120 at mid height. Also the
    /// fallback when no searched placement meets the constraints.
    #[arg(long, value_name = "X,Y,Z", default_value_t = Xyz(DEFAULT_OBJECT_CENTRE))]
    pub(crate) at: Xyz,

    /// Needle length along the flange z axis, metres.
    #[arg(long, default_value_t = DEFAULT_TOOL_LENGTH, value_parser = positive)]
    pub(crate) tool_length: f64,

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

    /// none (default), or turntable: the object turns about the vertical through its centroid
    /// (±180°, 90 °/s, angles tried every 15°), chosen per target; written as q7 in joints.csv.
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
        let settings = RobotSettings {
            size,
            at: self.at.0,
            tool_length: self.tool_length,
            spacing: self.spacing,
            ik_tol: self.ik_tol,
            ik_max_sweeps: self.ik_max_sweeps,
            ik: self.ik,
            placement: self.placement,
            positioner: self.positioner,
            max_tilt_deg: self.max_tilt,
            cut_speed_mm_s: self.cut_speed,
        };
        settings
            .check_reach()
            .map_err(|e| format!("{e}; move it closer (default --at {})", Xyz(DEFAULT_OBJECT_CENTRE)))?;
        Ok(Some(settings))
    }
}

fn parse_named<T: FromStr<Err = String>>(s: &str) -> Result<T, String> {
    s.parse()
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
    #[arg(long, default_value_t = PlaneMethod::default(), value_parser = parse_plane, verbatim_doc_comment)]
    pub(crate) plane: PlaneMethod,

    /// Seed for the box search's random starting complex.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub(crate) seed: u64,
}

fn parse_plane(s: &str) -> Result<PlaneMethod, String> {
    s.parse()
}

impl EvalArgs {
    /// The evaluation settings these arguments ask for, or a usage error naming the flag.
    pub(crate) fn config(&self) -> Result<EvalConfig, String> {
        Ok(EvalConfig {
            plane: self.plane.plane,
            seed: self.plane.seed,
            robot: self.robot.settings()?,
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    fn parse(args: &[&str]) -> Command {
        Cli::try_parse_from(std::iter::once("cutsim").chain(args.iter().copied())).unwrap().command
    }

    #[test]
    fn the_command_line_is_well_formed() {
        Cli::command().debug_assert();
    }

    #[test]
    fn eval_defaults_are_the_config_defaults() {
        let Command::Eval(args) = parse(&["eval"]) else { panic!("not eval") };
        assert_eq!(args.config().unwrap(), EvalConfig::default());
        assert_eq!(args.inputs(), [PathBuf::from("objects")]);
    }

    #[test]
    fn check_defaults_are_the_check_defaults() {
        let Command::Check(args) = parse(&["check", "m.json", "--thresholds", "t.toml"]) else {
            panic!("not check")
        };
        assert_eq!(args.options(), CheckOptions::default());
        assert_eq!(args.timing_ratio, DEFAULT_TIMING_RATIO);
    }

    #[test]
    fn cut_and_generate_defaults() {
        let Command::Cut(args) = parse(&["cut", "a.obj"]) else { panic!("not cut") };
        let config = args.config();
        assert_eq!((config.plane, config.seed, config.robot), (PlaneMethod::default(), DEFAULT_SEED, None));
        let Command::Generate(args) = parse(&["generate"]) else { panic!("not generate") };
        assert_eq!((args.seed, args.resolution), (DEFAULT_SEED, DEFAULT_RESOLUTION));
    }

    #[test]
    fn robot_flags_reach_the_settings() {
        let Command::Eval(args) =
            parse(&["eval", "--at", "0.35,0.05,0.25", "--tool-length", "0.1", "--ik-iters", "7"])
        else {
            panic!("not eval")
        };
        let robot = args.config().unwrap().robot.unwrap();
        assert_eq!((robot.at, robot.tool_length, robot.ik_max_sweeps), ([0.35, 0.05, 0.25], 0.1, 7));
        let Command::Eval(args) = parse(&["eval", "--no-robot"]) else { panic!("not eval") };
        assert_eq!(args.config().unwrap().robot, None);
    }

    /// The config of `cutsim eval ARGS`, or its usage error.
    fn eval_config(args: &[&str]) -> Result<EvalConfig, String> {
        let argv: Vec<&str> = ["eval"].iter().chain(args).copied().collect();
        let Command::Eval(args) = parse(&argv) else { panic!("not eval") };
        args.config()
    }

    #[test]
    fn size_and_units_reach_the_settings() {
        let size = |args: &[&str]| eval_config(args).unwrap().robot.unwrap().size;
        assert_eq!(size(&["--size", "0.2"]), ObjectSize::Fit(0.2));
        assert_eq!(size(&["--size", "keep"]), ObjectSize::Keep { keep: Units::M });
        assert_eq!(size(&["--size", "keep", "--units", "in"]), ObjectSize::Keep { keep: Units::In });
        let message = eval_config(&["--units", "mm"]).unwrap_err();
        assert!(message.contains("--units mm") && message.contains("only --size keep uses"), "{message}");
    }

    #[test]
    fn the_up_axis_reaches_the_config() {
        assert_eq!(eval_config(&["--up", "y"]).unwrap().up, Some(Axis::Y));
        let Command::Cut(args) = parse(&["cut", "a.glb", "--up", "z"]) else { panic!("not cut") };
        assert_eq!(args.config().up, Some(Axis::Z));
    }

    #[test]
    fn a_placement_out_of_reach_names_the_flag() {
        let Command::Eval(args) = parse(&["eval", "--at", "2,0,0.3"]) else { panic!("not eval") };
        let message = args.config().unwrap_err();
        assert!(message.contains("--at 2,0,0.3") && message.contains("default --at 0.3,0,0.3"), "{message}");
    }

    #[test]
    fn bad_values_are_usage_errors() {
        for args in [
            &["eval", "--size", "-1"][..],
            &["eval", "--size", "big"],
            &["eval", "--units", "ft"],
            &["eval", "--up", "w"],
            &["eval", "--at", "1,2"],
            &["eval", "--plane", "sideways"],
            &["eval", "--jobs", "0"],
            &["eval", "--ik", "newton"],
            &["eval", "--placement", "best"],
            &["eval", "--max-tilt", "91"],
            &["eval", "-q", "-v"],
            &["eval", "--shard", "3/3"],
            &["merge", "a"],
            &["check", "m.json", "--thresholds", "t.toml", "--format", "xml"],
        ] {
            let argv = std::iter::once("cutsim").chain(args.iter().copied());
            assert!(Cli::try_parse_from(argv).is_err(), "{args:?}");
        }
    }
}
