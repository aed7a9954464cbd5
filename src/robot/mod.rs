//! The robot: an arm read from its data file (DH chain with ranges, speeds and accelerations, the closed form of
//! its kinematic family, link capsules), CCD inverse kinematics, exact collision checks against
//! the object, feasibility of a pose, the plan of a feasible cut (with an optional positioner),
//! the motion's timing under speed and acceleration limits, and the metrics of the motion.
//!
//! Everything is in the robot base frame (metres, z up, x forward). The tool is a straight needle
//! held by the flange, on its z axis unless an offset mounts it elsewhere ([`tool`]); its tip is the
//! point that follows the path, its axis the direction that should point into the material.

pub mod arm_file;
pub(crate) mod ccd;
pub mod cell;
pub(crate) mod collision;
pub(crate) mod dh;
mod distance_field;
pub mod feasibility;
pub mod ik;
mod measure;
pub(crate) mod plan;
mod segment_mesh;
pub(crate) mod timing;
pub mod tool;
pub(crate) mod track;

pub use ccd::{solve, IkOptions, IkSolution};
pub(crate) use ccd::{DEFAULT_IK_MAX_SWEEPS, DEFAULT_IK_TOL};
pub use collision::Collider;
pub(crate) use dh::Frames;
pub use dh::{DhChain, DhJoint, JointRange, Joints};
pub use feasibility::{swept_collision, target_poses, FeasibilityOptions, Infeasible, SweepOptions};
pub use ik::{Branches, ClosedForm, Kinematics, NeedleBranches, NeedleSolver};
pub(crate) use plan::{PlanOptions, Planner, Pose, TimedPlan, DEFAULT_CUT_ACCEL, DEFAULT_CUT_SPEED};
pub use tool::{Tool, ToolOffset};
pub(crate) use track::{track, IkMethod, Tracking};

use nalgebra::{Isometry3, Point3, Vector3};

use crate::path::ToolPose;

/// Needle length used when none is configured, metres. Longer than the 0.10 m first tried: with a
/// 0.15 m object at the default arm's object centre it tracks cut loops in every plane tried (mean tool
/// distance ≤ 0.006 mm) with the links pushed clear of the object at every target.
pub const DEFAULT_TOOL_LENGTH: f64 = 0.15;

/// A link enclosed by a capsule: the segment `a → b`, both given in DH frame `frame`, swept by a
/// ball of `radius`. Joints `1..=frame` move it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    /// Link name in messages and tables (`upper_arm`).
    pub name: &'static str,
    /// DH frame that carries the segment.
    pub frame: usize,
    /// Segment start, in `frame`, metres.
    pub a: Point3<f64>,
    /// Segment end, in `frame`, metres.
    pub b: Point3<f64>,
    /// Ball radius, metres.
    pub radius: f64,
}

/// An arm with its needle: kinematics, collision capsules, home pose and the cell around its base.
/// Read from a data file ([`arm_file`]); nothing else in the crate knows a particular arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Short name: the data file's stem (`--robot` and node names).
    pub id: String,
    /// Display name.
    pub name: String,
    /// Kinematics, ranges and speeds.
    pub chain: DhChain,
    /// The closed form of the chain's kinematic family.
    pub ik: Kinematics,
    /// The needle and its mount on the flange.
    pub tool: Tool,
    /// Collision capsules of the links, base outwards.
    pub capsules: Vec<LinkCapsule>,
    /// Radius of the needle for collision checks, metres. 0: the needle is its axis, and the slit
    /// it cuts is the allowance (see [`collision::SLIT_HALF_WIDTH`]); a needle of radius r would
    /// have points r off the cut plane inside the object wherever its tip is in the material.
    pub needle_radius: f64,
    /// Joint vector that tracking starts from and returns to.
    pub home: Joints,
    /// Radius of the base housing about the waist axis, metres: placed objects keep clear of it.
    pub base_radius: f64,
    /// Where an object's centroid goes by default (`--at`), robot frame, metres.
    pub object_centre: Point3<f64>,
    /// Who makes it, as its file says (`ABB`): which program `--program auto` writes.
    pub vendor: Option<String>,
    /// The controller's flange frame (ABB's tool0) is the DH flange frame turned by this about its
    /// z axis, radians: programs give poses in it.
    pub flange_turn: f64,
    /// The joints' names in the maker's ROS description (a trajectory's `joint_names`).
    pub joint_names: [String; dh::JOINTS],
}

impl Robot {
    /// Tool tip at `q`.
    pub fn tip(&self, q: &Joints) -> Point3<f64> {
        self.chain.forward(q).tool_tip(&self.tool)
    }

    /// The point the reach is measured from, on the shoulder axis.
    pub fn shoulder(&self) -> Point3<f64> {
        self.ik.shoulder()
    }

    /// Largest distance from [`Robot::shoulder`] to the needle tip, metres.
    pub fn max_tip_reach(&self) -> f64 {
        self.ik.flange_reach() + self.tool.reach()
    }

    /// The lazy closed-form solver of the needle target `tip`, `axis` (robot frame), q6 the
    /// in-range equivalent of `q6_near`.
    pub fn needle_solver(&self, tip: &Point3<f64>, axis: &Vector3<f64>, q6_near: f64) -> NeedleSolver<'_> {
        self.ik.needle(&self.chain, &self.tool, tip, axis, q6_near)
    }

    /// Every pose of the needle target `tip`, `axis` (see [`Robot::needle_solver`]).
    pub fn solve_needle(&self, tip: &Point3<f64>, axis: &Vector3<f64>, q6_near: f64) -> Branches {
        self.needle_solver(tip, axis, q6_near).all_branches()
    }

    /// Every pose that puts the flange at `flange` (robot frame).
    pub fn solve_pose(&self, flange: &Isometry3<f64>) -> Branches {
        self.ik.pose(&self.chain, flange)
    }

    /// Tool tip and needle axis of the home pose: where a path starts and ends.
    pub fn home_pose(&self) -> ToolPose {
        let frames = self.chain.forward(&self.home);
        ToolPose { tip: frames.tool_tip(&self.tool), axis: Some(frames.tool_axis(&self.tool)) }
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
    /// The default arm (its data file says `default = true`) with the default needle.
    fn default() -> Self {
        Self::default_arm(DEFAULT_TOOL_LENGTH)
    }
}
