//! Planning a cut the robot can really do. Every cut target gets its feasible poses from the
//! closed form (8 branches, and with a turntable every table angle): exact needle direction, joints
//! in range, no link in the object and the needle in it only in the slit. Dynamic programming
//! along each loop picks one pose per target for the least motion time, a branch or angle change
//! costing a reconnect. The motion is then built: adjacent targets are joined by a straight cut
//! ([`linear`], solved in closed form at samples no robot point moves more than 1 mm between);
//! otherwise the needle retracts straight along its axis, travels outside in joint space (swept
//! so that no robot point moves more than 2 mm between checks; lifted if the direct move hits),
//! and plunges straight again. A target without a feasible pose is skipped with its reason, one
//! without a clear way in or out as `access`. Nothing is ever reached by driving through the
//! object or by giving up the direction. Files: [`candidates`] (the poses of a target),
//! [`programme`] (the choice along a loop), [`execute`] (the motion), [`linear`] and [`sweep`]
//! (the moves and their checks).

mod candidates;
mod execute;
mod linear;
mod programme;
mod sweep;

pub(crate) use linear::{Line, LinearMove};

use std::cell::RefCell;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rustc_hash::FxHashMap;

use super::collision::Collider;
use super::dh::{JointRange, Joints};
use super::feasibility::{sweep_radii, FeasibilityOptions, Infeasible};
use super::Robot;

/// A seventh axis: the object turns about the vertical through its placed centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Turntable {
    /// Allowed table angles, radians.
    pub(crate) range: JointRange,
    /// Table speed, rad/s.
    pub(crate) speed: f64,
    /// Angles tried per target: every `step` radians over the range.
    pub(crate) step: f64,
}

/// A rotary table for objects of a few kilograms: ±180°, 90 °/s, angles tried every 15°.
pub(crate) const TURNTABLE: Turntable = Turntable {
    range: JointRange::symmetric(std::f64::consts::PI),
    speed: std::f64::consts::FRAC_PI_2,
    step: std::f64::consts::PI / 12.0,
};

impl Turntable {
    /// The angles tried, ascending, 0 among them.
    pub(crate) fn angles(&self) -> Vec<f64> {
        let below = (-self.range.min / self.step).floor() as i64;
        let above = (self.range.max / self.step).floor() as i64;
        // A full turn's two ends are the same pose: keep one of them.
        let full = self.range.max - self.range.min >= std::f64::consts::TAU - 1e-9;
        let first = if full { -below + 1 } else { -below };
        (first..=above).map(|k| k as f64 * self.step).collect()
    }
}

/// Tip speed of straight moves when none is configured, m/s: 50 mm/s, ABB's predefined `v50`, a
/// moderate speed for a blade or needle in foam and soft material.
pub(crate) const DEFAULT_CUT_SPEED: f64 = 0.05;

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
    /// Retract distance along the needle, metres.
    pub(crate) clearance: f64,
    /// Lift along the plane normal (and then up) when a move outside the object hits it, metres.
    pub(crate) lift: f64,
    /// Extra cost of a reconnect (retract, travel, plunge) in the dynamic programme, seconds: it
    /// keeps cuts continuous unless a branch change saves more than this.
    pub(crate) reconnect_cost: f64,
    /// `Some` with a turntable.
    pub(crate) turntable: Option<Turntable>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            feasibility: FeasibilityOptions::default(),
            max_step: 0.002,
            max_linear_step: 0.001,
            cut_speed: DEFAULT_CUT_SPEED,
            clearance: crate::path::DEFAULT_CLEARANCE,
            lift: crate::path::DEFAULT_LIFT,
            reconnect_cost: 1.0,
            turntable: None,
        }
    }
}

/// The object in the cell: a solid built in its canonical frame, placed at `centre` turned by
/// `yaw`; a turntable adds its angle to `yaw`.
#[derive(Debug, Clone)]
pub(crate) struct Cell<'a> {
    /// The arm.
    pub(crate) robot: &'a Robot,
    /// The object's solid, canonical frame.
    pub(crate) solid: &'a Collider,
    /// The placed centroid, robot frame: the table axis passes through it.
    pub(crate) centre: Point3<f64>,
    /// Turn of the object about the vertical at table angle 0, radians.
    pub(crate) yaw: f64,
}

impl Cell<'_> {
    /// Canonical frame → robot frame at table angle `table`.
    pub(crate) fn isometry(&self, table: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.centre.coords),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw + table),
        )
    }
}

/// One cut target in the object's canonical frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CutTarget {
    /// Tip position, canonical frame.
    pub(crate) position: Point3<f64>,
    /// Needle direction into the material, unit, canonical frame.
    pub(crate) direction: Vector3<f64>,
    /// Which loop of the path it lies on.
    pub(crate) loop_id: usize,
}

/// The arm's joints and the table's angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    /// Arm joints, radians.
    pub(crate) q: Joints,
    /// Table angle, radians (0 without a turntable).
    pub(crate) table: f64,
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
/// straight move `line` names, or else by joint-space interpolation (the table turns while the arm
/// holds still).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Waypoint {
    /// Where the arm and the table are.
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

/// A feasible pose of one target: branch, table angle index and pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Candidate {
    /// IK branch.
    pub(crate) branch: usize,
    /// Index into the table angles.
    pub(crate) angle: usize,
    /// Needle direction, canonical frame: the target's, or one tilted inside the allowed cone.
    pub(crate) direction: Vector3<f64>,
    /// The pose.
    pub(crate) pose: Pose,
}

/// A sample by the bit patterns of its joints and table angle.
pub(crate) type SampleKey = ([u64; 6], u64);

/// Everything the planner reuses: placed solids per table angle and the sweep radii.
pub(crate) struct Planner<'a> {
    cell: Cell<'a>,
    options: PlanOptions,
    angles: Vec<f64>,
    solids: Vec<Collider>,
    radii: Joints,
    /// Collision answers by joints and table angle (bit patterns), see [`Planner::check`].
    memo: RefCell<FxHashMap<SampleKey, Option<Infeasible>>>,
    /// Answers of [`Planner::sweep`] by the poses at both ends.
    sweeps: RefCell<FxHashMap<(SampleKey, SampleKey), Option<Infeasible>>>,
}

impl<'a> Planner<'a> {
    /// A planner for `cell`.
    pub(crate) fn new(cell: Cell<'a>, options: PlanOptions) -> Self {
        let angles = options.turntable.map_or_else(|| vec![0.0], |t| t.angles());
        let solids = angles.iter().map(|&a| cell.solid.placed(&cell.isometry(a))).collect();
        let radii = sweep_radii(cell.robot);
        Self { cell, options, angles, solids, radii, memo: RefCell::default(), sweeps: RefCell::default() }
    }

    /// The arm.
    pub(crate) fn robot(&self) -> &Robot {
        self.cell.robot
    }

    /// Index of table angle `table` among [`Planner::angles`] (0 if it is not one of them).
    pub(crate) fn angle_index(&self, table: f64) -> usize {
        self.angles.iter().position(|&a| a == table).unwrap_or(0)
    }

    /// `target` at table angle index `angle`: tip and direction in the robot frame.
    pub(crate) fn target_at(&self, target: &CutTarget, angle: usize) -> (Point3<f64>, Vector3<f64>) {
        let iso = self.cell.isometry(self.angles[angle]);
        (iso * target.position, iso * target.direction)
    }

    /// A robot-frame direction at table angle index `angle` in the canonical frame.
    pub(crate) fn cell_direction(&self, axis: &Vector3<f64>, angle: usize) -> Vector3<f64> {
        self.cell.isometry(self.angles[angle]).inverse_transform_vector(axis)
    }

    /// The placed solid at table angle index `angle`.
    pub(crate) fn solid(&self, angle: usize) -> &Collider {
        &self.solids[angle]
    }

    /// Feasibility options of this plan.
    pub(crate) fn options(&self) -> &PlanOptions {
        &self.options
    }
}
