//! cutsim: cut a 3D object exactly in half with a simulated robot arm and measure how well it went.
//!
//! Conventions used everywhere: geometry in `f64`, lengths in metres (the input file's own units
//! until the object is placed in the robot scene), right-handed frames with z up and x forward.
//! A plane is `n·x = d` with unit `n`; "above" means `n·x > d`.
//!
//! The modules follow the data: [`mesh`] loads and repairs, [`plane`] finds the halving plane,
//! [`cut`] splits the mesh into two closed halves and their loops, [`path`] turns the loops into
//! needle targets, [`robot`] tracks them with CCD, `eval` runs the pipeline per object and per
//! batch into `record`'s rows, `report` writes the tables, `check` gates CI on them and
//! [`generate`] makes test objects. `cli` parses the command line and `commands` runs it.
//! Lower layers never import higher ones: mesh → plane → cut → path → robot → eval → report,
//! check → commands.
//!
//! The public API is what the binary, the integration tests and the benchmarks need, and [`api`],
//! the entry points for programs that embed cutsim (the Python package in `python/`).

#![forbid(unsafe_code)]

pub mod api;
mod check;
mod cli;
mod commands;
pub mod cut;
mod eval;
mod export;
mod files;
pub mod generate;
pub mod mesh;
mod output;
pub mod path;
pub mod plane;
mod record;
mod report;
pub mod rng;
pub mod robot;
mod text;

pub use cli::Cli;
pub use commands::{run, usage_error};
pub use export::program;
pub use robot::cell::{placement, Placement};
