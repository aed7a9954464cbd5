//! The settings of one evaluation, as plain data: the CLI builds it, the pipeline reads it, and
//! `metrics.json` records it so a run can be reproduced.

use std::path::PathBuf;

use serde::Serialize;

use crate::cut::DEFAULT_ON_PLANE_EPSILON;
use crate::path::DEFAULT_SPACING;
use crate::plane::PlaneMethod;
use crate::robot::{IkOptions, DEFAULT_OBJECT_CENTRE, DEFAULT_TOOL_LENGTH};

/// Everything the per-object pipeline needs to know. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalConfig {
    /// How the halving plane is chosen.
    pub plane: PlaneMethod,
    /// Seed for the seeded searches (`box`).
    pub seed: u64,
    /// Vertices nearer the plane than this fraction of the object's size count as on it.
    pub on_plane_epsilon: f64,
    /// The robot stage; `None` skips it (`--no-robot`).
    pub robot: Option<RobotSettings>,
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
            robot: Some(RobotSettings::default()),
            export_dir: None,
        }
    }
}

/// The robot scene and the tracking settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotSettings {
    /// Largest bounding-box edge of the placed object, metres.
    pub size: f64,
    /// Where the object's centroid goes in the robot base frame, metres.
    pub at: [f64; 3],
    /// Needle length along the flange z axis, metres.
    pub tool_length: f64,
    /// Largest step between cut targets, metres.
    pub spacing: f64,
    /// CCD stops when the tip is this close to the target, metres.
    pub ik_tol: f64,
    /// CCD sweeps per target at most.
    pub ik_iters: usize,
}

/// Default object size: 0.15 m, a hand-sized object that the IRB 120 (reach 0.58 m) can circle.
pub const DEFAULT_SIZE: f64 = 0.15;

impl Default for RobotSettings {
    fn default() -> Self {
        let ik = IkOptions::default();
        Self {
            size: DEFAULT_SIZE,
            at: DEFAULT_OBJECT_CENTRE,
            tool_length: DEFAULT_TOOL_LENGTH,
            spacing: DEFAULT_SPACING,
            ik_tol: ik.tol,
            ik_iters: ik.iters,
        }
    }
}
