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
    /// Evaluate every object: load, repair, halving plane; write results/metrics.{csv,json}.
    Eval(EvalArgs),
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
    /// greatest inertia; the root nearest that start (steps of π/64 … π/2, then Brent) is taken.
    /// box: the 2020 thesis' Box complex search, seeded by --seed (the baseline).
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
