//! The settings of one evaluation, as plain data: the CLI builds it, the pipeline reads it, and
//! `metrics.json` records it so a run can be reproduced.

use std::path::PathBuf;

use serde::Serialize;

use crate::cut::DEFAULT_ON_PLANE_EPSILON;
use crate::plane::PlaneMethod;

/// Everything the per-object pipeline needs to know. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalConfig {
    /// How the halving plane is chosen.
    pub plane: PlaneMethod,
    /// Seed for the seeded searches (`box`).
    pub seed: u64,
    /// Vertices nearer the plane than this fraction of the object's size count as on it.
    pub on_plane_epsilon: f64,
    /// Where to write the per-object halves, loops, path and joints (`--export`).
    #[serde(skip)]
    pub export_dir: Option<PathBuf>,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            plane: PlaneMethod::Exact,
            seed: 1,
            on_plane_epsilon: DEFAULT_ON_PLANE_EPSILON,
            export_dir: None,
        }
    }
}
