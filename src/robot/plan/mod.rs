//! Planning a cut the robot can really do. Every cut target gets its feasible poses from the
//! closed form (8 branches, and with a positioner every angle setting): exact needle direction, joints
//! in range, no link in the object and the needle in it only in the slit. Dynamic programming
//! along each loop picks one pose per target for the least motion time, a branch or positioner
//! change costing a reconnect. The motion is then built: adjacent targets are joined by a straight cut
//! ([`linear`], solved in closed form at samples no robot point moves more than 1 mm between);
//! otherwise the needle retracts straight along its axis until it is out of the material, travels
//! outside in joint space (swept so that no robot point moves more than 2 mm between checks;
//! lifted, over home or around the object by a sampling search if the direct move hits), and
//! plunges straight again. A target without a feasible pose is skipped with its reason, one
//! without a clear way in or out as `access`. Nothing is ever reached by driving through the
//! object or by giving up the direction. Files: [`candidates`] (the poses of a target),
//! [`programme`] (the choice along a loop), [`execute`] (the motion), [`retract`] (the way out
//! along the needle), [`detour`] (the way around the object), [`linear`] and [`sweep`] (the moves and their checks).

mod candidates;
mod detour;
mod execute;
mod linear;
mod programme;
mod retract;
mod sweep;

pub(crate) use linear::{Line, LinearMove};

use std::cell::RefCell;

use nalgebra::{Isometry3, Point3, Vector3};
use rustc_hash::FxHashMap;

use super::cell::{Cell, Positioner, PositionerAngles};
use super::collision::Collider;
use super::dh::{Joints, JOINTS};
use super::feasibility::{sweep_radii, FeasibilityOptions, Infeasible};
use super::timing::{AxisLimits, PathLimit, AXES};
use super::Robot;
pub(crate) use crate::path::CutTarget;

/// Tip speed of straight moves when none is configured, m/s: 50 mm/s, ABB's predefined `v50`, a
/// moderate speed for a blade or needle in foam and soft material.
pub(crate) const DEFAULT_CUT_SPEED: f64 = 0.05;

/// Tip acceleration of straight moves when none is configured, m/s²: 1 m/s² takes the tip to v50
/// in 50 ms and 1.25 mm, a moderate ramp for a needle in soft material (ABB and UR publish no
/// Cartesian acceleration limit; on the IRB 120 the joints' limits bind before it on most moves).
pub(crate) const DEFAULT_CUT_ACCEL: f64 = 1.0;

/// How the plan is made.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlanOptions {
    /// What a feasible pose is.
    pub(crate) feasibility: FeasibilityOptions,
    /// Largest step of any robot point between two collision checks of a joint-space move, metres.
    pub(crate) max_step: f64,
    /// Largest step of any robot point between two samples of a straight move, metres.
    pub(crate) max_linear_step: f64,
    /// Speed of the tip along a straight move, m/s; a move is slower where a joint's speed limit
    /// needs it.
    pub(crate) cut_speed: f64,
    /// Largest acceleration of the tip along a straight move, m/s².
    pub(crate) cut_accel: f64,
    /// Retract distance along the needle, metres.
    pub(crate) clearance: f64,
    /// Lift along the plane normal (and then up) when a move outside the object hits it, metres.
    pub(crate) lift: f64,
    /// Extra cost of a reconnect (retract, travel, plunge) in the dynamic programme, seconds: it
    /// keeps cuts continuous unless a branch change saves more than this.
    pub(crate) reconnect_cost: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            feasibility: FeasibilityOptions::default(),
            max_step: 0.002,
            max_linear_step: 0.001,
            cut_speed: DEFAULT_CUT_SPEED,
            cut_accel: DEFAULT_CUT_ACCEL,
            clearance: crate::path::DEFAULT_CLEARANCE,
            lift: crate::path::DEFAULT_LIFT,
            reconnect_cost: 1.0,
        }
    }
}

/// The arm's joints and the positioner's angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    /// Arm joints, radians.
    pub(crate) q: Joints,
    /// Positioner angles q7, q8, radians (0 without one).
    pub(crate) positioner: PositionerAngles,
}

impl Pose {
    /// The cell's axes: the arm's joints, then the positioner's angles.
    pub(crate) fn axes(&self) -> [f64; AXES] {
        std::array::from_fn(|j| if j < JOINTS { self.q[j] } else { self.positioner[j - JOINTS] })
    }
}

/// What the robot does at a waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum WaypointKind {
    /// The home pose, first and last.
    Home,
    /// On a cut target, needle in the material.
    Cut,
    /// Outside, on the needle axis of a target: before a plunge or after a retract.
    Retract,
    /// Lifted away from the object for a move outside it.
    Lift,
    /// Back along the slit already cut, on the way to a clear retract.
    Back,
    /// Back the way the motion came, to a pose with a clear way home.
    Return,
}

impl WaypointKind {
    /// Lower-case name used in the CSV files.
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Self::Home => "home",
            Self::Cut => "cut",
            Self::Retract => "retract",
            Self::Lift => "lift",
            Self::Back => "back",
            Self::Return => "return",
        }
    }
}

/// One pose of the executed motion. The robot moves to it from the waypoint before by the
/// straight move `line` names, or else by joint-space interpolation (the positioner moves while
/// the arm holds still).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Waypoint {
    /// Where the arm and the positioner are.
    pub(crate) pose: Pose,
    /// What the robot does there.
    pub(crate) kind: WaypointKind,
    /// The cut target this waypoint belongs to.
    pub(crate) target: Option<usize>,
    /// IK branch of the arm pose (see `analytic`); `None` at home.
    pub(crate) branch: Option<usize>,
    /// Index into [`Plan::lines`] of the straight move that ends here; `None` for a joint move.
    pub(crate) line: Option<usize>,
    /// Why this cut target was entered by a plunge although the target before it on the loop was
    /// just cut: the straight move between them failed for this reason.
    pub(crate) split: Option<Infeasible>,
}

impl Waypoint {
    /// A waypoint reached by a joint-space move.
    pub(crate) fn joint(
        pose: Pose,
        kind: WaypointKind,
        target: Option<usize>,
        branch: Option<usize>,
    ) -> Self {
        Self { pose, kind, target, branch, line: None, split: None }
    }
}

/// The executed motion and what became of every cut target.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Plan {
    /// In execution order, from home to home.
    pub(crate) waypoints: Vec<Waypoint>,
    /// Per cut target: `Ok(waypoint index)` where it is cut, or why it is skipped.
    pub(crate) outcomes: Vec<Result<usize, Infeasible>>,
    /// The straight moves the waypoints name.
    pub(crate) lines: Vec<LinearMove>,
}

impl Plan {
    /// The straight move that ends at waypoint `k`, if it is one.
    pub(crate) fn line_to(&self, k: usize) -> Option<&LinearMove> {
        self.waypoints[k].line.map(|i| &self.lines[i])
    }
}

/// A plan and the wall time it took to make, milliseconds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TimedPlan {
    /// The plan.
    pub(crate) plan: Plan,
    /// Planning time, milliseconds.
    pub(crate) ms: f64,
}

/// A feasible pose of one target: branch, positioner setting index and pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Candidate {
    /// IK branch.
    pub(crate) branch: usize,
    /// Index into the positioner settings.
    pub(crate) angle: usize,
    /// Needle direction, canonical frame: the target's, or one tilted inside the allowed cone.
    pub(crate) direction: Vector3<f64>,
    /// The pose.
    pub(crate) pose: Pose,
}

/// A sample by the bit patterns of its joints and positioner angles.
pub(crate) type SampleKey = ([u64; 6], [u64; 2]);

/// Everything the planner reuses: placed solids per positioner setting and the sweep radii.
pub(crate) struct Planner<'a> {
    cell: Cell<'a>,
    options: PlanOptions,
    /// The positioner settings tried, see [`Positioner::settings`].
    angles: Vec<PositionerAngles>,
    solids: Vec<Collider>,
    radii: Joints,
    /// Speed and acceleration limits of the arm's joints and the positioner's axes.
    limits: AxisLimits,
    /// The same for a straight move's path: the arm's joints and the tip along its segment.
    path_limits: [PathLimit; JOINTS + 1],
    /// Collision answers by joints and positioner angles (bit patterns), see [`Planner::check`].
    memo: RefCell<FxHashMap<SampleKey, Option<Infeasible>>>,
    /// Answers of [`Planner::sweep`] by the poses at both ends.
    sweeps: RefCell<FxHashMap<(SampleKey, SampleKey), Option<Infeasible>>>,
}

impl<'a> Planner<'a> {
    /// A planner for `cell`.
    pub(crate) fn new(cell: Cell<'a>, options: PlanOptions) -> Self {
        let angles = cell.positioner.settings();
        let solids = angles.iter().map(|a| cell.solid.placed(&cell.isometry(a))).collect();
        let radii = sweep_radii(cell.robot);
        let (table_speed, table_accel) = cell.positioner.limits();
        let arm = &cell.robot.chain.joints;
        let limits = AxisLimits {
            speed: std::array::from_fn(|j| if j < JOINTS { arm[j].speed } else { table_speed[j - JOINTS] }),
            accel: std::array::from_fn(|j| if j < JOINTS { arm[j].accel } else { table_accel[j - JOINTS] }),
        };
        let path_limits = std::array::from_fn(|j| match j {
            j if j < JOINTS => PathLimit { speed: arm[j].speed, accel: arm[j].accel },
            _ => PathLimit { speed: options.cut_speed, accel: options.cut_accel },
        });
        Self {
            cell,
            options,
            angles,
            solids,
            radii,
            limits,
            path_limits,
            memo: RefCell::default(),
            sweeps: RefCell::default(),
        }
    }

    /// The arm.
    pub(crate) fn robot(&self) -> &Robot {
        self.cell.robot
    }

    /// Canonical frame → robot frame with the positioner at `angles`.
    pub(crate) fn isometry(&self, angles: &PositionerAngles) -> Isometry3<f64> {
        self.cell.isometry(angles)
    }

    /// What holds the object.
    pub(crate) fn positioner(&self) -> &Positioner {
        &self.cell.positioner
    }

    /// Index of the positioner setting `angles` (0 if it is not one of them).
    pub(crate) fn angle_index(&self, angles: &PositionerAngles) -> usize {
        self.angles.iter().position(|a| a == angles).unwrap_or(0)
    }

    /// `target` at positioner setting `angle`: tip and direction in the robot frame.
    pub(crate) fn target_at(&self, target: &CutTarget, angle: usize) -> (Point3<f64>, Vector3<f64>) {
        let iso = self.isometry(&self.angles[angle]);
        (iso * target.position, iso * target.direction)
    }

    /// A robot-frame direction at positioner setting `angle` in the canonical frame.
    pub(crate) fn cell_direction(&self, axis: &Vector3<f64>, angle: usize) -> Vector3<f64> {
        self.isometry(&self.angles[angle]).inverse_transform_vector(axis)
    }

    /// The placed solid at positioner setting `angle`.
    pub(crate) fn solid(&self, angle: usize) -> &Collider {
        &self.solids[angle]
    }

    /// Speed and acceleration limits of the cell's axes.
    pub(crate) fn limits(&self) -> &AxisLimits {
        &self.limits
    }

    /// Feasibility options of this plan.
    pub(crate) fn options(&self) -> &PlanOptions {
        &self.options
    }
}
