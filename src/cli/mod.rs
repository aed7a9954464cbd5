//! The command line, and only that: clap parses the arguments and this module turns them into the
//! plain config structs the rest of the crate takes. Nothing else in the crate sees clap. Every
//! default is taken from the constant or `Default` impl that owns it, never typed twice.

mod eval_args;
pub(crate) mod settings;

use std::path::PathBuf;
use std::str::FromStr;

use clap::{Args, Parser, Subcommand};

use crate::check::{CheckOptions, ReportFormat, DEFAULT_TIMING_RATIO, DEFAULT_TOLERANCE_PCT};
use crate::eval::{EvalConfig, DEFAULT_SEED};
use crate::generate::DEFAULT_RESOLUTION;
use crate::plane::PlaneMethod;
pub(crate) use eval_args::{EvalArgs, PlaneArgs, UpArgs};

/// The parsed command line.
#[derive(Debug, Parser)]
#[command(
    name = "cutsim",
    version,
    about = "Cut 3D objects exactly in half with a simulated robot arm and measure how well it went",
    long_about = "cutsim finds the plane that halves each object's volume, splits the mesh into two closed \
halves, drives a simulated 6-axis arm (any arm given as data, see --robot) along the cut with \
closed-form and CCD inverse kinematics, and writes metric \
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
    /// collision-free cut by the arm (closed-form IK; CCD measured beside it); write
    /// results/metrics.{jsonl,csv,json}, report.md, plane_time.svg and report.html.
    Eval(Box<EvalArgs>),
    /// Cut one object and write its two closed halves and loops (the `eval --export` files).
    Cut(CutArgs),
    /// Write procedural test objects (closed, outward OBJ) of shape families that vary dimension,
    /// curvature and convexity.
    Generate(GenerateArgs),
    /// Rewrite report.md, plane_time.svg and report.html from a metrics.json.
    Report(ReportArgs),
    /// Check a metrics.json against thresholds and optionally a baseline run (exit 1 on failure);
    /// `check --init > thresholds.toml` writes a starting thresholds file for any objects.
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
    /// The settings of the cut, or a usage error naming the flag.
    pub(crate) fn config(&self) -> Result<EvalConfig, String> {
        if self.plane.plane == PlaneMethod::Robot {
            return Err(
                "--plane robot chooses the halving plane by what the robot executes, and cut runs no \
                        robot: use `cutsim eval MESH --plane robot --export DIR` (the halves are written \
                        there), or give cut --plane exact"
                    .into(),
            );
        }
        Ok(EvalConfig {
            plane: self.plane.plane,
            seed: self.plane.seed,
            robot: None,
            export_dir: Some(self.out.clone()),
            up: self.up.up,
            ..EvalConfig::default()
        })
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

    /// The run's `--export` folder: report.html embeds its `<object>.glb` scenes. Default: the
    /// folders the run recorded (`scenes` in metrics.json), none if it exported nothing.
    #[arg(long, value_name = "DIR")]
    pub(crate) scenes: Option<PathBuf>,
}

#[derive(Debug, Args)]
#[command(
    after_help = "Exit codes: 0 every check holds (expected failures may fail); 1 a check failed; 2 the \
inputs could not be judged (then --format json, junit and github still print a document saying why)."
)]
pub(crate) struct CheckArgs {
    /// The metrics.json of an `eval` run (required unless --init).
    pub(crate) metrics: Option<PathBuf>,

    /// Thresholds in TOML (required unless --init): a [default] table for every object,
    /// [objects."NAME"] overrides, e.g. `re_v_pct.max = 1e-10`, and expected_failures = ["NAME", …],
    /// objects known to fail. Start one with --init.
    #[arg(long, value_name = "FILE")]
    pub(crate) thresholds: Option<PathBuf>,

    /// Print a thresholds file to stdout and exit: a [default] table of the physical bounds (they
    /// hold for any objects, each commented with what it bounds) and commented examples of
    /// [objects."NAME"] and expected_failures. `cutsim check --init > thresholds.toml`; with a
    /// metrics file, the bounds on metrics its run did not measure (after `eval --no-robot`, the
    /// robot's) are commented out.
    #[arg(long, conflicts_with_all = ["thresholds", "baseline"])]
    pub(crate) init: bool,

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

    /// For a gate made for these very objects: an [objects."NAME"] table or expected_failures
    /// name that matches no object of the run is an error (exit 2), not a warning, and an
    /// expected failure whose checks all hold fails the gate (exit 1), not a warning.
    #[arg(long)]
    pub(crate) strict: bool,

    /// text: warnings, failures and a verdict on stderr. json: one JSON object on stdout
    /// (passed, failures, expected_failures, warnings). junit: JUnit XML on stdout (one test case
    /// per object, a failure per failed object, skipped for an expected failure), as GitLab and
    /// Jenkins read it. github: GitHub Actions annotations on stdout (::error per failed check,
    /// ::warning per warning). An input error is still a document in json, junit and github;
    /// warnings and the verdict line always go to stderr too.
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
            strict: self.strict,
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
/// The `--format` of a `cutsim check` command line, read from the raw arguments (`--format junit`
/// or `--format=junit`), for a usage error that clap found before it parsed the format.
pub(crate) fn check_format_in(args: &[std::ffi::OsString]) -> Option<ReportFormat> {
    let mut args = args.iter().skip(1).map(|a| a.to_str().unwrap_or_default());
    if args.next() != Some("check") {
        return None;
    }
    // The last one given wins, as it does for clap.
    let mut format = None;
    while let Some(arg) = args.next() {
        if arg == "--format" {
            format = args.next();
        } else if let Some(value) = arg.strip_prefix("--format=") {
            format = Some(value);
        }
    }
    format.and_then(|value| value.parse().ok())
}

/// Parses a value with its type's own `FromStr` (which names what is wrong).
fn parse_named<T: FromStr<Err = String>>(s: &str) -> Result<T, String> {
    s.parse()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{ObjectSize, Units};
    use crate::mesh::Axis;
    use crate::plane::PlaneMethod;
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
        let Command::Check(args) = parse(&["check", "--init"]) else { panic!("not check") };
        assert!(args.init && args.metrics.is_none() && args.thresholds.is_none());
        let Command::Check(args) = parse(&["check", "--format", "github", "--strict"]) else {
            panic!("not check")
        };
        assert!(args.options().strict && args.format == ReportFormat::Github);
    }

    #[test]
    fn cut_and_generate_defaults() {
        let Command::Cut(args) = parse(&["cut", "a.obj"]) else { panic!("not cut") };
        let config = args.config().unwrap();
        assert_eq!((config.plane, config.seed, config.robot), (PlaneMethod::default(), DEFAULT_SEED, None));
        let Command::Cut(args) = parse(&["cut", "a.obj", "--plane", "robot"]) else { panic!("not cut") };
        let message = args.config().unwrap_err();
        assert!(
            message.contains("cut runs no robot") && message.contains("eval MESH --plane robot"),
            "{message}"
        );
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
        assert_eq!((robot.at, robot.arm.tool.length, robot.ik_max_sweeps), ([0.35, 0.05, 0.25], 0.1, 7));
        let Command::Eval(args) = parse(&["eval", "--no-robot"]) else { panic!("not eval") };
        assert_eq!(args.config().unwrap().robot, None);
        // The robot's plane needs the robot.
        assert_eq!(eval_config(&["--plane", "robot"]).unwrap().plane, PlaneMethod::Robot);
        let message = eval_config(&["--plane", "robot", "--no-robot"]).unwrap_err();
        assert!(message.contains("--no-robot") && message.contains("--plane exact"), "{message}");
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
        assert_eq!(args.config().unwrap().up, Some(Axis::Z));
    }

    #[test]
    fn a_placement_out_of_reach_names_the_flag() {
        let Command::Eval(args) = parse(&["eval", "--at", "2,0,0.3"]) else { panic!("not eval") };
        let message = args.config().unwrap_err();
        assert!(message.contains("--at 2,0,0.3") && message.contains("default --at 0.3,0,0.3"), "{message}");
    }

    #[test]
    fn the_check_format_is_found_before_clap_parses() {
        let format = |args: &[&str]| {
            let argv: Vec<std::ffi::OsString> =
                std::iter::once("cutsim").chain(args.iter().copied()).map(Into::into).collect();
            check_format_in(&argv)
        };
        assert_eq!(format(&["check", "m.json", "--format", "junit", "--bad"]), Some(ReportFormat::Junit));
        assert_eq!(format(&["check", "--format=json", "--format", "github"]), Some(ReportFormat::Github));
        assert_eq!(format(&["check", "--format", "junit", "--format=json"]), Some(ReportFormat::Json));
        assert_eq!(format(&["check", "--format", "xml"]), None);
        assert_eq!(format(&["eval", "--format", "junit"]), None);
        assert_eq!(format(&["check", "--format"]), None);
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
            &["check", "--init", "--thresholds", "t.toml"],
        ] {
            let argv = std::iter::once("cutsim").chain(args.iter().copied());
            assert!(Cli::try_parse_from(argv).is_err(), "{args:?}");
        }
    }
}
