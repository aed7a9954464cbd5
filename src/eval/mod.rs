//! Running the pipeline: [`evaluate_object`] turns one file into one [`Row`]; [`run_batch`] does
//! that for many files in parallel and keeps the outputs up to date as objects finish, reusing
//! finished rows with `--resume` ([`Resume`]) and taking one part of the inputs with `--shard`
//! ([`Shard`]).

mod batch;
mod cell;
mod config;
mod error;
mod identity;
mod input;
mod object;
mod resume;
mod robot_plane;
mod shard;
#[cfg(test)]
mod wider_tests;

pub(crate) use crate::robot::cell::{ObjectSize, Positioner, Units};
pub(crate) use batch::{
    collect_inputs, evaluate_exported, evaluate_input, export_evaluated, no_inputs_message, object_name,
    progress_bar, run_batch, BatchOptions, Input,
};
pub(crate) use config::{
    EvalConfig, PlacementMode, RobotSettings, DEFAULT_MAX_TILT_DEG, DEFAULT_SEED, DEFAULT_SIZE,
};
pub(crate) use error::EvalError;
pub(crate) use object::{
    cut_at, evaluate_object, evaluate_source, plane_and_cut, prepare_in_unit_frame, Evaluated, PlaneCut,
    Source,
};
pub(crate) use resume::Resume;
pub(crate) use shard::Shard;
