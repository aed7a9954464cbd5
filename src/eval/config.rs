//! The settings of one evaluation, as plain data: the CLI builds it, the pipeline reads it, and
//! `metrics.json` records it so a run can be reproduced.

use std::path::PathBuf;

use serde::Serialize;

use crate::plane::PlaneMethod;

/// Everything the per-object pipeline needs to know. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalConfig {
    /// How the halving plane is chosen.
    pub plane: PlaneMethod,
    /// Seed for the seeded searches (`box`).
    pub seed: u64,
    /// Where to write the per-object halves, loops, path and joints (`--export`).
    #[serde(skip)]
    pub export_dir: Option<PathBuf>,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self { plane: PlaneMethod::Exact, seed: 1, export_dir: None }
    }
}
