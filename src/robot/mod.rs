//! The robot: a DH chain with forward kinematics, the ABB IRB 120 data, CCD inverse kinematics,
//! collision checks against the object, motion timing, and tracking of a whole needle path.
//!
//! Everything is in the robot base frame (metres, z up, x forward). The tool is a straight needle
//! along the flange z axis; its tip is the point that follows the path, its axis the direction that
//! should point into the material.

pub mod analytic;
pub mod ccd;
pub mod collision;
pub mod dh;
pub mod feasibility;
pub mod irb120;
pub mod motion;
pub mod track;

pub use analytic::{first_out_of_range, solve_needle, solve_pose, Branches, BRANCHES};
pub use ccd::{solve, IkOptions, IkSolution};
pub use collision::{Capsule, Collider, CollisionError};
pub use dh::{DhChain, DhJoint, Frames, JointRange, Joints};
pub use feasibility::{
    pose_reason, swept_collision, target_poses, FeasibilityOptions, Infeasible, SweepHit, SweepOptions,
};
pub use irb120::{LinkCapsule, HOME, IRB120, IRB120_CAPSULES};
pub use track::{track_path, write_joints_csv, TargetRecord, Tracking};

use nalgebra::{Point3, Vector3};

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
    pub chain: DhChain,
    /// Needle length from the flange to the tip along flange z, metres.
    pub tool_length: f64,
    pub capsules: Vec<LinkCapsule>,
    /// Radius of the needle shaft for collision checks, metres.
    pub needle_radius: f64,
    /// The shaft is checked from the flange to this far short of the tip: the tip touches the object
    /// by design, and near it the shaft may graze the surface it cuts.
    pub needle_clearance: f64,
    /// Joint vector that tracking starts from and returns to.
    pub home: Joints,
}

impl Robot {
    /// The IRB 120 with a needle of `tool_length` metres.
    pub fn irb120(tool_length: f64) -> Self {
        Self {
            chain: IRB120,
            tool_length,
            capsules: IRB120_CAPSULES.to_vec(),
            needle_radius: 0.001,
            needle_clearance: 0.01,
            home: HOME,
        }
    }

    /// Tool tip at `q`.
    pub fn tip(&self, q: &Joints) -> Point3<f64> {
        self.chain.forward(q).tool_tip(self.tool_length)
    }

    /// Tool tip and needle axis of the home pose.
    pub fn home_tip(&self) -> (Point3<f64>, Vector3<f64>) {
        let frames = self.chain.forward(&self.home);
        (frames.tool_tip(self.tool_length), frames.tool_axis())
    }

    /// Link capsules (and optionally the needle shaft) posed by `frames`.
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

/// Everything tracking needs besides the path and the object.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotConfig {
    pub robot: Robot,
    pub ik: IkOptions,
    /// Joint-space interpolation between targets is checked for collisions every this many radians
    /// of the largest joint change (default 2°).
    pub interpolation_step: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self { robot: Robot::default(), ik: IkOptions::default(), interpolation_step: 2f64.to_radians() }
    }
}
