//! The robot: a DH chain with forward kinematics, the ABB IRB 120 data, closed-form and CCD
//! inverse kinematics, exact collision checks against the object, feasibility of a pose, the plan
//! of a feasible cut (with an optional turntable), motion timing, and the metrics of the motion.
//!
//! Everything is in the robot base frame (metres, z up, x forward). The tool is a straight needle
//! along the flange z axis; its tip is the point that follows the path, its axis the direction that
//! should point into the material.

pub(crate) mod analytic;
pub(crate) mod ccd;
pub(crate) mod collision;
pub(crate) mod dh;
mod distance_field;
pub mod feasibility;
pub(crate) mod irb120;
mod measure;
pub(crate) mod motion;
pub(crate) mod plan;
mod segment_mesh;
pub(crate) mod track;

pub use analytic::{solve_needle, solve_pose, Branches, NeedleSolver};
pub use ccd::{solve, IkOptions, IkSolution};
pub(crate) use ccd::{DEFAULT_IK_MAX_SWEEPS, DEFAULT_IK_TOL};
pub use collision::Collider;
pub(crate) use dh::Frames;
pub use dh::{DhChain, DhJoint, JointRange, Joints};
pub use feasibility::{swept_collision, target_poses, FeasibilityOptions, Infeasible, SweepOptions};
pub use irb120::LinkCapsule;
pub use irb120::IRB120;
pub(crate) use irb120::{max_tip_reach, HOME, IRB120_CAPSULES, SHOULDER};
pub(crate) use plan::{Cell, CutTarget, PlanOptions, Planner, Pose, TimedPlan, DEFAULT_CUT_SPEED, TURNTABLE};
pub(crate) use track::{track, IkMethod, Tracking};

use nalgebra::Point3;

use crate::path::ToolPose;

/// Needle length used when none is configured, metres. Longer than the 0.10 m first tried: with a
/// 0.15 m object at [`DEFAULT_OBJECT_CENTRE`] it tracks cut loops in every plane tried (mean tool
/// distance ≤ 0.006 mm) with the links pushed clear of the object at every target.
pub const DEFAULT_TOOL_LENGTH: f64 = 0.15;

/// Recommended point in the robot frame for the centroid of an object scaled to 0.15 m, metres:
/// in front of the robot at mid height, where the needle reaches every side of the object.
/// The needle cannot point into the material everywhere (wrist ranges and reach): on 0.075 m
/// circles here the mean needle-axis error is 15–43° per plane, the position error ≤ 0.01 mm.
pub const DEFAULT_OBJECT_CENTRE: [f64; 3] = [0.30, 0.0, 0.30];

/// An arm with its needle: kinematics, collision capsules and home pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Kinematics, ranges and speeds.
    pub chain: DhChain,
    /// Needle length from the flange to the tip along flange z, metres.
    pub tool_length: f64,
    /// Collision capsules of the links.
    pub capsules: Vec<LinkCapsule>,
    /// Radius of the needle for collision checks, metres. 0: the needle is its axis, and the slit
    /// it cuts is the allowance (see [`collision::SLIT_HALF_WIDTH`]); a needle of radius r would
    /// have points r off the cut plane inside the object wherever its tip is in the material.
    pub needle_radius: f64,
    /// Joint vector that tracking starts from and returns to.
    pub home: Joints,
}

impl Robot {
    /// The IRB 120 with a needle of `tool_length` metres.
    pub fn irb120(tool_length: f64) -> Self {
        Self {
            chain: IRB120,
            tool_length,
            // Base outwards: collision checks report the first touching part in this order.
            capsules: {
                let mut capsules = IRB120_CAPSULES.to_vec();
                capsules.sort_by_key(|c| c.frame);
                capsules
            },
            needle_radius: 0.0,
            home: HOME,
        }
    }

    /// Tool tip at `q`.
    pub fn tip(&self, q: &Joints) -> Point3<f64> {
        self.chain.forward(q).tool_tip(self.tool_length)
    }

    /// Tool tip and needle axis of the home pose: where a path starts and ends.
    pub fn home_pose(&self) -> ToolPose {
        let frames = self.chain.forward(&self.home);
        ToolPose { tip: frames.tool_tip(self.tool_length), axis: Some(frames.tool_axis()) }
    }

    /// Link capsules (and optionally the needle, flange to tip) posed by `frames`.
    pub fn posed_capsules<'a>(
        &'a self,
        frames: &'a Frames,
        with_needle: bool,
    ) -> impl Iterator<Item = collision::PosedCapsule> + 'a {
        collision::posed_capsules(self, frames, with_needle)
    }
}

impl Default for Robot {
    fn default() -> Self {
        Self::irb120(DEFAULT_TOOL_LENGTH)
    }
}
