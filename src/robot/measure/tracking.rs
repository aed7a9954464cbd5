//! What the tracking of one object records: the executed motion's waypoints (`joints.csv`) and
//! samples (`motion.csv`), and its figures, which it writes into a row's robot columns.

use nalgebra::{Point3, Vector3};

use crate::record::{Row, SkippedReason};
use crate::robot::feasibility::{Infeasible, REASON_FAMILIES};
use crate::robot::plan::Pose;

/// One row of `joints.csv`: a waypoint of the executed motion, or a skipped cut target.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MotionRecord {
    /// `home`, `cut`, `retract`, `lift`, `back`.
    pub(crate) kind: &'static str,
    /// Index of the cut target among the path's cut targets.
    pub(crate) target: Option<usize>,
    /// Arm and positioner; `None` for a skipped target.
    pub(crate) pose: Option<Pose>,
    /// IK branch.
    pub(crate) branch: Option<usize>,
    /// Where the tip should be (cut targets, robot frame at the executed positioner angles).
    pub(crate) goal: Option<(Point3<f64>, Vector3<f64>)>,
    /// Forward kinematics of the pose.
    pub(crate) tip: Option<Point3<f64>>,
    /// `|tip − goal|`, metres.
    pub(crate) distance: Option<f64>,
    /// Angle between the needle axis and the goal direction, degrees.
    pub(crate) orientation_error_deg: Option<f64>,
    /// Why a cut target is skipped.
    pub(crate) reason: Option<Infeasible>,
    /// Why a cut target was entered by a plunge although the one before it was just cut.
    pub(crate) split: Option<Infeasible>,
    /// Seconds from the start of the motion.
    pub(crate) time_s: f64,
}

/// One sample of the whole executed motion (`motion.csv`, and the keys of the scene's animation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MotionSample {
    /// Seconds from the start of the motion.
    pub(crate) time_s: f64,
    /// The move it belongs to: `cut`, `back`, `retract`, `plunge` (straight, needle in the
    /// material), `transit` (joint space, outside) or `turn` (the positioner); `home` for the start.
    pub(crate) kind: &'static str,
    /// The move's number, 1 the first move from home (0 the start).
    pub(crate) segment: usize,
    /// Whether the move is straight in Cartesian space (a controller's linear move), not a line
    /// in joint space.
    pub(crate) straight: bool,
    /// Arm and positioner.
    pub(crate) pose: Pose,
    /// Needle tip and axis, robot frame.
    pub(crate) tip: Point3<f64>,
    pub(crate) axis: Vector3<f64>,
}

/// Straight moves that could not be taken between targets cut one after the other, by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Splits {
    /// Every such split.
    pub(crate) total: usize,
    /// Through the wrist singularity.
    pub(crate) singular: usize,
    /// Off the branch: a jump of the joints, or no pose of the run's branch at the next target.
    pub(crate) branch: usize,
    /// A joint out of range.
    pub(crate) range: usize,
    /// A link or the needle in the object, or the floor.
    pub(crate) collision: usize,
    /// Out of reach.
    pub(crate) reach: usize,
}

/// The tracking of one object: the metrics and the executed motion.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tracking {
    /// The executed motion, skipped targets in path order among it.
    pub(crate) records: Vec<MotionRecord>,
    /// Every sample of the executed motion, in order.
    pub(crate) samples: Vec<MotionSample>,
    /// Number of cut targets.
    pub(crate) targets: usize,
    /// Cut targets executed.
    pub(crate) executed: usize,
    /// Skipped cut targets by reason: reach, range (tilt and singular too), collision (and floor)
    /// at the target, and access (feasible at the target, no clear way in or out).
    pub(crate) infeasible_reach: usize,
    /// See `infeasible_reach`.
    pub(crate) infeasible_range: usize,
    /// See `infeasible_reach`.
    pub(crate) infeasible_collision: usize,
    /// See `infeasible_reach`.
    pub(crate) infeasible_access: usize,
    /// Skipped cut targets by reason family, in the order of [`REASON_FAMILIES`]; they sum to
    /// the skipped targets.
    pub(crate) skipped_by_family: [usize; REASON_FAMILIES.len()],
    /// Skipped cut targets by loop and reason, in loop order and then by reason.
    pub(crate) skipped_by_reason: Vec<SkippedReason>,
    /// Over executed cut targets, millimetres; NaN when there are none.
    pub(crate) mean_tool_distance_mm: f64,
    /// See `mean_tool_distance_mm`.
    pub(crate) max_tool_distance_mm: f64,
    /// See `mean_tool_distance_mm`.
    pub(crate) p95_tool_distance_mm: f64,
    /// Share of all cut targets executed within [`REACHED_DISTANCE`], percent.
    pub(crate) reached_pct: f64,
    /// Over executed cut targets, degrees.
    pub(crate) mean_orientation_error_deg: f64,
    /// See `mean_orientation_error_deg`.
    pub(crate) max_orientation_error_deg: f64,
    /// Over every straight move, at its samples and midway between them (where the arm
    /// interpolates in joint space), millimetres: the tip's largest distance from the segment.
    pub(crate) max_path_deviation_mm: f64,
    /// The same, weighted by the length of the tip's segment.
    pub(crate) mean_path_deviation_mm: f64,
    /// The same points: the largest distance from the cut plane of a needle point inside the
    /// object, millimetres.
    pub(crate) max_plane_deviation_mm: f64,
    /// The same points: the largest angle between the needle and the desired direction (the
    /// targets' directions turned uniformly between them), degrees.
    pub(crate) max_direction_error_deg: f64,
    /// Straight moves between consecutive targets that split the loop.
    pub(crate) splits: Splits,
    /// Joints outside their range over the samples of the executed motion.
    pub(crate) limit_violations: usize,
    /// Executed cut poses with a link or the needle in the object.
    pub(crate) collisions: usize,
    /// Colliding samples over the executed motion.
    pub(crate) colliding_poses: usize,
    /// Duration of the sampled motion, seconds: every move from rest to rest, straight moves
    /// time-optimal along their path, joint moves on one trapezoidal profile of all axes (see
    /// [`crate::robot::timing`]).
    pub(crate) cycle_time_s: f64,
    /// The part of it spent in straight moves (cut, back, plunge, retract), seconds.
    pub(crate) cut_time_s: f64,
    /// The highest speed of any axis between two samples, as a share of its limit.
    pub(crate) max_joint_speed_ratio: f64,
    /// The highest acceleration of any axis at a sample (finite differences, the ends at rest),
    /// as a share of its limit.
    pub(crate) max_joint_accel_ratio: f64,
    /// Cut targets that the closed form executes (whichever method is executed).
    pub(crate) analytic_executed: usize,
    /// Cut targets whose CCD answer passes the feasibility test.
    pub(crate) ccd_feasible: usize,
    /// Targets the closed form executes and CCD cannot.
    pub(crate) ccd_loss: usize,
    /// Planning time per cut target by the closed form, milliseconds.
    pub(crate) analytic_per_target_ms: f64,
    /// CCD time per re-solved target, milliseconds.
    pub(crate) ccd_per_target_ms: f64,
}

impl Tracking {
    /// Writes the robot's columns of `row` (non-finite figures, of a plan without targets or
    /// moves, as empty cells).
    pub(crate) fn write_columns(&self, row: &mut Row) {
        let finite = |x: f64| x.is_finite().then_some(x);
        let pct = |count: usize| finite(100.0 * count as f64 / self.targets as f64);
        row.targets = Some(self.targets as u64);
        row.feasible_pct = pct(self.executed);
        row.skipped_targets = Some((self.targets - self.executed) as u64);
        row.infeasible_reach = Some(self.infeasible_reach as u64);
        row.infeasible_range = Some(self.infeasible_range as u64);
        row.infeasible_collision = Some(self.infeasible_collision as u64);
        row.infeasible_access = Some(self.infeasible_access as u64);
        let [reach, range, singular, collision, access] = self.skipped_by_family.map(|n| Some(n as u64));
        (row.skipped_reach, row.skipped_range, row.skipped_singular) = (reach, range, singular);
        (row.skipped_collision, row.skipped_access) = (collision, access);
        row.skipped_reasons = self.skipped_by_reason.clone();
        row.mean_tool_distance_mm = finite(self.mean_tool_distance_mm);
        row.max_tool_distance_mm = finite(self.max_tool_distance_mm);
        row.p95_tool_distance_mm = finite(self.p95_tool_distance_mm);
        row.reached_pct = finite(self.reached_pct);
        row.mean_orientation_error_deg = finite(self.mean_orientation_error_deg);
        row.max_orientation_error_deg = finite(self.max_orientation_error_deg);
        row.max_path_deviation_mm = finite(self.max_path_deviation_mm);
        row.mean_path_deviation_mm = finite(self.mean_path_deviation_mm);
        row.max_plane_deviation_mm = finite(self.max_plane_deviation_mm);
        row.max_direction_error_deg = finite(self.max_direction_error_deg);
        let splits = self.splits;
        row.split_moves = Some(splits.total as u64);
        row.split_singular = Some(splits.singular as u64);
        row.split_branch = Some(splits.branch as u64);
        row.split_range = Some(splits.range as u64);
        row.split_collision = Some(splits.collision as u64);
        row.split_reach = Some(splits.reach as u64);
        row.limit_violations = Some(self.limit_violations as u64);
        row.collisions = Some(self.collisions as u64);
        row.colliding_poses = Some(self.colliding_poses as u64);
        row.cycle_time_s = finite(self.cycle_time_s);
        row.cut_time_s = finite(self.cut_time_s);
        row.max_joint_speed_ratio = finite(self.max_joint_speed_ratio);
        row.max_joint_accel_ratio = finite(self.max_joint_accel_ratio);
        row.analytic_feasible_pct = pct(self.analytic_executed);
        row.ccd_feasible_pct = pct(self.ccd_feasible);
        row.ccd_loss_pct = pct(self.ccd_loss);
        row.analytic_per_target_ms = finite(self.analytic_per_target_ms);
        row.ccd_per_target_ms = finite(self.ccd_per_target_ms);
    }
}
