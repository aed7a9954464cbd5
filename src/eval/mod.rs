//! Running the pipeline: [`evaluate_object`] turns one file into one [`Row`]; [`run_batch`] does
//! that for many files in parallel and keeps the outputs up to date as objects finish.

mod batch;
mod cell;
mod config;
mod object;
pub mod placement;
mod scene;

pub(crate) use batch::{collect_inputs, object_name, run_batch, BatchOptions};
pub(crate) use config::{
    EvalConfig, PlacementMode, Positioner, RobotSettings, DEFAULT_MAX_TILT_DEG, DEFAULT_SEED, DEFAULT_SIZE,
};
pub(crate) use object::evaluate_object;
pub use scene::Placement;
