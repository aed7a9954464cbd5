//! Closed-form inverse kinematics, one solver per kinematic family. A needle target (tip and
//! needle direction, the needle along the flange z axis) fixes q1–q5 of any 6R arm whose last
//! axis carries the tool; the roll about the needle is q6 alone, so it is chosen by rule and never
//! solved for. Each family gives every pose of a target (at most 8, numbered by branch bits) from
//! its own geometry, and its constructor refuses a chain without the structure it assumes. A
//! needle mounted off the flange axis keeps the rule for q6 and solves the roll about the needle
//! on top of the family's full-pose closed form ([`offset`]).
//!
//! [`ClosedForm`] is the family's interface; [`Kinematics`] is the family an arm's data file names
//! (`kinematics = "opw"` or `"ur"`), checked against its chain when the file is read.

pub(crate) mod offset;
pub(crate) mod opw;
pub(crate) mod ur;

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry3, Point3, Vector3};

use super::dh::{DhChain, JointRange, Joints};
use super::tool::Tool;

/// Number of poses of one target.
pub(crate) const BRANCHES: usize = 8;

/// One answer per branch (index = sum of the family's branch bits); `None` where the target is
/// out of reach. Poses are returned whether or not their joints are in range.
pub type Branches = [Option<Joints>; BRANCHES];

/// A kinematic family's closed form, built for one chain.
pub trait ClosedForm: Sized {
    /// The lazy solver of one needle target.
    type Needle<'a>: NeedleBranches
    where
        Self: 'a;

    /// The closed form of `chain`, or which parameter breaks the structure it assumes.
    fn of(chain: &DhChain) -> Result<Self, String>;

    /// The point the reach is measured from: on the shoulder axis, base frame, metres.
    fn shoulder(&self) -> Point3<f64>;

    /// Largest distance from [`ClosedForm::shoulder`] to the flange over all joint angles (an
    /// upper bound where it is not attained), metres.
    fn flange_reach(&self) -> f64;

    /// The poses of the needle target `tip`, `axis` (base frame) with a needle of `tool_length`,
    /// q6 the in-range equivalent of `q6_near`; nothing is solved until a branch is asked for.
    fn needle<'a>(
        &'a self,
        chain: &'a DhChain,
        tool_length: f64,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        q6_near: f64,
    ) -> Self::Needle<'a>;

    /// Every pose that puts the flange at `flange` (base frame).
    fn pose(&self, chain: &DhChain, flange: &Isometry3<f64>) -> Branches;

    /// Where the wrist point can be, for any branch: see [`WristReach`].
    fn wrist_reach(&self) -> WristReach;

    /// The pose of `branch` alone that puts the flange at `flange`: [`ClosedForm::pose`]`[branch]`
    /// for a fraction of its work.
    fn pose_branch(&self, chain: &DhChain, flange: &Isometry3<f64>, branch: usize) -> Option<Joints>;
}

/// Where a family's first solved point, the wrist point (`behind` the flange centre on its z
/// axis: the spherical wrist's centre, UR's p5), can be: between `min` and `max` from
/// [`ClosedForm::shoulder`] for every branch. A necessary condition, so a target whose wrist
/// point is outside it has no pose, and an offset needle's solver tells so without solving.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WristReach {
    /// Distance of the wrist point behind the flange centre, metres.
    pub behind: f64,
    /// Least distance from the shoulder, metres.
    pub min: f64,
    /// Largest distance from the shoulder, metres.
    pub max: f64,
}

/// The poses of one needle target, solved a branch at a time: a search that stops at the first
/// feasible pose usually needs few of the eight.
pub trait NeedleBranches {
    /// The pose of `branch` (0..8); `None` out of reach, for a bad axis or any other number.
    fn branch(&mut self, branch: usize) -> Option<Joints>;

    /// Every branch at once.
    fn all_branches(&mut self) -> Branches {
        std::array::from_fn(|b| self.branch(b))
    }
}

/// The closed form of an arm, by family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kinematics {
    /// Ortho-parallel arm with a spherical wrist (most 6-axis industrial arms).
    Opw(opw::Opw),
    /// Universal Robots' structure: three parallel axes and an offset wrist.
    Ur(ur::Ur),
}

/// A needle target's lazy solver, by family. It lives on the stack for one target, so the
/// larger variant is not boxed: that would allocate in the planner's innermost loop.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum NeedleSolver<'a> {
    /// Spherical wrist.
    Opw(<opw::Opw as ClosedForm>::Needle<'a>),
    /// Universal Robots.
    Ur(<ur::Ur as ClosedForm>::Needle<'a>),
    /// A needle off the flange axis, either family.
    Offset(offset::OffsetNeedle<'a>),
}

impl NeedleBranches for NeedleSolver<'_> {
    fn branch(&mut self, branch: usize) -> Option<Joints> {
        match self {
            Self::Opw(s) => s.branch(branch),
            Self::Ur(s) => s.branch(branch),
            Self::Offset(s) => s.branch(branch),
        }
    }
}

impl Kinematics {
    /// Names of the families as robot files write them.
    pub(crate) const FAMILIES: [&'static str; 2] = ["opw", "ur"];

    /// The closed form of `family` for `chain`.
    pub fn of(family: &str, chain: &DhChain) -> Result<Self, String> {
        match family {
            "opw" => opw::Opw::of(chain).map(Self::Opw),
            "ur" => ur::Ur::of(chain).map(Self::Ur),
            other => Err(format!("unknown kinematics '{other}'; use {}", Self::FAMILIES.join(" or "))),
        }
    }

    /// The family's name.
    pub fn family(&self) -> &'static str {
        match self {
            Self::Opw(_) => "opw",
            Self::Ur(_) => "ur",
        }
    }

    /// See [`ClosedForm::shoulder`].
    pub fn shoulder(&self) -> Point3<f64> {
        match self {
            Self::Opw(k) => k.shoulder(),
            Self::Ur(k) => k.shoulder(),
        }
    }

    /// See [`ClosedForm::flange_reach`].
    pub fn flange_reach(&self) -> f64 {
        match self {
            Self::Opw(k) => k.flange_reach(),
            Self::Ur(k) => k.flange_reach(),
        }
    }

    /// The poses of the needle target `tip`, `axis` (base frame) with `tool`, q6 the in-range
    /// equivalent of `q6_near` (see [`ClosedForm::needle`]; a tool off the flange axis is solved
    /// by [`offset`]).
    pub fn needle<'a>(
        &'a self,
        chain: &'a DhChain,
        tool: &Tool,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        q6_near: f64,
    ) -> NeedleSolver<'a> {
        match (self, tool.on_flange_axis()) {
            (Self::Opw(k), Some(length)) => NeedleSolver::Opw(k.needle(chain, length, tip, axis, q6_near)),
            (Self::Ur(k), Some(length)) => NeedleSolver::Ur(k.needle(chain, length, tip, axis, q6_near)),
            (_, None) => {
                NeedleSolver::Offset(offset::OffsetNeedle::new(self, chain, tool, tip, axis, q6_near))
            }
        }
    }

    /// See [`ClosedForm::pose`].
    pub fn pose(&self, chain: &DhChain, flange: &Isometry3<f64>) -> Branches {
        match self {
            Self::Opw(k) => k.pose(chain, flange),
            Self::Ur(k) => k.pose(chain, flange),
        }
    }

    /// See [`ClosedForm::wrist_reach`].
    pub fn wrist_reach(&self) -> WristReach {
        match self {
            Self::Opw(k) => k.wrist_reach(),
            Self::Ur(k) => k.wrist_reach(),
        }
    }

    /// See [`ClosedForm::pose_branch`].
    pub fn pose_branch(&self, chain: &DhChain, flange: &Isometry3<f64>, branch: usize) -> Option<Joints> {
        match self {
            Self::Opw(k) => k.pose_branch(chain, flange, branch),
            Self::Ur(k) => k.pose_branch(chain, flange, branch),
        }
    }
}

/// Angle wrapped to (−π, π].
pub(crate) fn wrap(q: f64) -> f64 {
    let w = (q + PI).rem_euclid(TAU) - PI;
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// `q` (any turn) as the equivalent inside `range` when there is one, else wrapped to (−π, π].
pub(crate) fn in_range_equivalent(range: &JointRange, q: f64) -> f64 {
    let w = wrap(q);
    [w, w - TAU, w + TAU].into_iter().find(|&c| range.contains(c)).unwrap_or(w)
}

/// The q6 every branch of a needle target takes: the equivalent of `q6_near` inside the q6 range
/// nearest to it (0 when not finite).
pub(crate) fn needle_roll(chain: &DhChain, q6_near: f64) -> f64 {
    let near = if q6_near.is_finite() { q6_near } else { 0.0 };
    chain.joints[5].range.best_equivalent(near, near)
}

/// First joint (0-based) outside its range, for reasons like `range:q3` (index 2).
pub(crate) fn first_out_of_range(chain: &DhChain, q: &Joints) -> Option<usize> {
    chain.joints.iter().zip(q).position(|(j, &v)| !j.range.contains(v))
}

/// Whether `value` is `want` to within `eps`, for the spherical-wrist structure check; the message
/// names the joint (1-based) and the parameter.
pub(crate) fn require(
    joint: usize,
    what: &str,
    value: f64,
    want: f64,
    eps: f64,
    shown: &str,
) -> Result<(), String> {
    if (value - want).abs() <= eps {
        Ok(())
    } else {
        Err(format!("joint {}: {what} = {value:.4}, the opw family needs {shown}", joint + 1))
    }
}
