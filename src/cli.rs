//! The command line, and only that: clap parses the arguments and this module turns them into the
//! plain config structs the rest of the crate takes. Nothing else in the crate sees clap.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use crate::eval::EvalConfig;
use crate::plane::PlaneMethod;

#[derive(Debug, Parser)]
#[command(
    name = "cutsim",
    version,
    about = "Cut 3D objects exactly in half with a simulated ABB IRB 120 and measure how well it went",
    long_about = "cutsim finds the plane that halves each object's volume, splits the mesh into two closed \
halves, and writes metric tables (results/metrics.csv, metrics.json) that can be compared, plotted and \
gated in CI.\n\nExit codes: 0 all objects evaluated (and all thresholds hold); 1 a `check` threshold or \
baseline regression failed; 2 bad usage or an object that could not be evaluated."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Evaluate every object: load, repair, halving plane, cut; write results/metrics.{csv,json},
    /// report.md and plane_time.svg.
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

    /// Also write each object's two halves (<object>.above.obj, .below.obj) and loops into DIR.
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,

    /// No progress bar (it is hidden anyway when stderr is not a terminal).
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

#[derive(Debug, Args)]
pub struct PlaneArgs {
    /// How to choose the halving plane.
    ///
    /// exact (default): the plane through the volume centroid whose normal is a root of
    /// V_above(n) − V/2, found by bracketing root finding on the great circle from the axis of
    /// least inertia (the object's longest direction, so the cut goes across it) toward the axis of
    /// greatest inertia; the root nearest that start (steps of π/64 … π/2, then safeguarded
    /// Newton) is taken.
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
    /// The evaluation settings these arguments ask for.
    pub fn config(&self) -> EvalConfig {
        EvalConfig {
            plane: self.plane.plane,
            seed: self.plane.seed,
            export_dir: self.export.clone(),
            ..EvalConfig::default()
        }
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
