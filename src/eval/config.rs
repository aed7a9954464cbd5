//! The settings of one evaluation, as plain data: the CLI builds it, the pipeline reads it, and
//! `metrics.json` records it so a run can be reproduced.

use std::path::PathBuf;

use serde::Serialize;

use crate::cut::DEFAULT_ON_PLANE_EPSILON;
use crate::path::DEFAULT_SPACING;
use crate::plane::PlaneMethod;
use crate::robot::{
    max_tip_reach, DEFAULT_IK_MAX_SWEEPS, DEFAULT_IK_TOL, DEFAULT_OBJECT_CENTRE, DEFAULT_TOOL_LENGTH,
    SHOULDER,
};

/// Everything the per-object pipeline needs to know. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct EvalConfig {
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
            seed: DEFAULT_SEED,
            on_plane_epsilon: DEFAULT_ON_PLANE_EPSILON,
            robot: Some(RobotSettings::default()),
            export_dir: None,
        }
    }
}

/// The robot scene and the tracking settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct RobotSettings {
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
    pub ik_max_sweeps: u64,
}

/// Default seed of the seeded searches and shapes.
pub(crate) const DEFAULT_SEED: u64 = 1;

/// Default object size: 0.15 m, a hand-sized object that the IRB 120 (reach 0.58 m) can circle.
pub(crate) const DEFAULT_SIZE: f64 = 0.15;

impl Default for RobotSettings {
    fn default() -> Self {
        Self {
            size: DEFAULT_SIZE,
            at: DEFAULT_OBJECT_CENTRE,
            tool_length: DEFAULT_TOOL_LENGTH,
            spacing: DEFAULT_SPACING,
            ik_tol: DEFAULT_IK_TOL,
            ik_max_sweeps: DEFAULT_IK_MAX_SWEEPS,
        }
    }
}

impl RobotSettings {
    /// Whether the whole placed object lies within the IRB 120's reach with this needle (its
    /// farthest point, taken as `size / 2` from the centroid, measured from the shoulder).
    pub(crate) fn check_reach(&self) -> Result<(), String> {
        let far = (nalgebra::Point3::from(self.at) - SHOULDER).norm() + self.size / 2.0;
        let reach = max_tip_reach(self.tool_length);
        if far > reach {
            return Err(format!(
                "--at {},{},{} with --size {} puts the object up to {far:.3} m from the shoulder, beyond the \
                 IRB 120's reach of {reach:.3} m with a {} m needle",
                self.at[0], self.at[1], self.at[2], self.size, self.tool_length
            ));
        }
        Ok(())
    }
}
