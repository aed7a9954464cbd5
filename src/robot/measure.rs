//! The metrics of an executed plan: at the targets (the thesis' mean tool distance, eq. 5,
//! `d̄ = Σ d_i / n`, and the needle's orientation), along every straight move at each sample and
//! midway between two (path, plane and direction deviations), over every sample of the motion
//! (limit violations, colliding poses, time, speeds and accelerations), and the skipped targets and split moves by reason.

use nalgebra::{Point3, Vector3};

use crate::record::{Row, SkippedReason};

use super::collision::Capsule;
use super::dh::Joints;
use super::feasibility::{Infeasible, REASON_FAMILIES};
use super::plan::{CutTarget, LinearMove, Plan, Planner, Pose, Waypoint, WaypointKind};
use super::timing::{difference_ratios, AXES};

/// A cut target counts as reached within this distance, metres (1 mm).
pub(crate) const REACHED_DISTANCE: f64 = 1e-3;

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

/// Nearest-rank percentile of sorted values.
fn percentile(sorted: &[f64], pct: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((pct / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        f64::NAN
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

/// The move that ends at waypoint `to` from `from`, by what the two are: a straight move with
/// the needle in the material, or a joint move outside it.
fn move_kind(from: &Waypoint, to: &Waypoint, straight: bool) -> &'static str {
    match (straight, from.kind, to.kind) {
        (true, WaypointKind::Retract, WaypointKind::Cut) => "plunge",
        (true, _, WaypointKind::Cut) => "cut",
        (true, _, WaypointKind::Back) => "back",
        (_, _, WaypointKind::Return) => "return",
        (true, _, _) => "retract",
        (false, _, _) if from.pose.positioner != to.pose.positioner => "turn",
        (false, _, _) => "transit",
    }
}

/// The figures of the executed straight moves, measured at every sample and midway between two.
#[derive(Debug, Default)]
struct AlongCut {
    max_path: f64,
    /// Σ deviation × length and Σ length of the tip's segments.
    weighted_path: f64,
    length: f64,
    max_plane: f64,
    max_direction: f64,
    measured: bool,
}

/// What one pose of a straight move gives: the tip's distance from the segment, the needle's
/// largest distance from the cut plane inside the object, and the needle's angle from the
/// desired direction (radians).
struct Deviation {
    path: f64,
    plane: f64,
    direction: f64,
}

impl AlongCut {
    /// Adds `motion`, whose tip is on the cut (cut and back moves: `tip_in`) or goes in and out
    /// of it (plunge and retract).
    fn add(&mut self, planner: &Planner, motion: &LinearMove, tip_in: bool) {
        let robot = planner.robot();
        let solid = planner.solid(planner.angle_index(&motion.positioner));
        let line = &motion.line;
        let at = |q: &Joints, s: f64| {
            let frames = robot.chain.forward(q);
            let tip = frames.tool_tip(robot.tool_length);
            let needle =
                Capsule { a: frames.flange() * Point3::origin(), b: tip, radius: robot.needle_radius };
            Deviation {
                path: (tip - Capsule { a: line.from, b: line.to, radius: 0.0 }.nearest_segment_point(&tip))
                    .norm(),
                plane: solid.needle_plane_deviation(&needle, tip_in),
                direction: frames.tool_axis().dot(&line.goal(s)).clamp(-1.0, 1.0).acos(),
            }
        };
        let length = line.length();
        let mut previous = at(&motion.q[0], 0.0);
        self.note(&previous);
        for k in 1..motion.q.len() {
            let (q0, q1) = (motion.q[k - 1], motion.q[k]);
            let (s0, s1) = (motion.s[k - 1], motion.s[k]);
            // Midway in joint space: where the arm is between two samples.
            let middle = at(&std::array::from_fn(|j| 0.5 * (q0[j] + q1[j])), 0.5 * (s0 + s1));
            let next = at(&q1, s1);
            let step = (s1 - s0) * length;
            self.weighted_path += step * (previous.path + 2.0 * middle.path + next.path) / 4.0;
            self.length += step;
            self.note(&middle);
            self.note(&next);
            previous = next;
        }
        self.measured = true;
    }

    fn note(&mut self, d: &Deviation) {
        self.max_path = self.max_path.max(d.path);
        self.max_plane = self.max_plane.max(d.plane);
        self.max_direction = self.max_direction.max(d.direction);
    }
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

/// Skipped targets of `plan` whose reason is in family `family` (see [`Infeasible::family`]).
fn count_family(plan: &Plan, family: usize) -> usize {
    plan.outcomes.iter().filter(|o| o.as_ref().err().is_some_and(|r| r.family() == family)).count()
}

/// The skipped targets of `plan` grouped by their loop and reason.
fn skipped_by_reason(targets: &[CutTarget], plan: &Plan) -> Vec<SkippedReason> {
    let mut groups = std::collections::BTreeMap::<(usize, String), u64>::new();
    for (target, outcome) in targets.iter().zip(&plan.outcomes) {
        if let Err(reason) = outcome {
            *groups.entry((target.loop_id, reason.to_string())).or_default() += 1;
        }
    }
    groups
        .into_iter()
        .map(|((loop_id, reason), targets)| SkippedReason { loop_index: loop_id as u64, reason, targets })
        .collect()
}

/// The highest speed and acceleration of any axis over the samples, as shares of their limits, by
/// the finite differences a reader of `motion.csv` takes; `steps` are the times between the
/// samples within their moves.
fn axis_ratios(planner: &Planner, samples: &[MotionSample], steps: &[f64]) -> (f64, f64) {
    let axes: Vec<[f64; AXES]> = samples.iter().map(|s| s.pose.axes()).collect();
    let limits = planner.limits();
    difference_ratios(steps, &axes, &limits.speed, &limits.accel)
}

/// The metrics of an executed plan.
pub(super) fn measure(planner: &Planner, targets: &[CutTarget], plan: &Plan) -> Tracking {
    let robot = planner.robot();
    let mut records = Vec::with_capacity(plan.waypoints.len());
    let mut samples: Vec<MotionSample> = Vec::new();
    let mut along = AlongCut::default();
    let mut time = 0.0;
    let mut cut_time = 0.0;
    // The time from each sample to the next, from the times within each move.
    let mut steps = vec![0.0];
    let mut next_target = 0;
    let skipped_record = |i: usize, reason: Infeasible, time_s: f64| MotionRecord {
        kind: "cut",
        target: Some(i),
        pose: None,
        branch: None,
        goal: None,
        tip: None,
        distance: None,
        orientation_error_deg: None,
        reason: Some(reason),
        split: None,
        time_s,
    };
    let sample = |time_s: f64, kind: &'static str, segment: usize, pose: Pose| {
        let frames = robot.chain.forward(&pose.q);
        MotionSample {
            time_s,
            kind,
            segment,
            pose,
            tip: frames.tool_tip(robot.tool_length),
            axis: frames.tool_axis(),
        }
    };
    for (k, w) in plan.waypoints.iter().enumerate() {
        if k == 0 {
            samples.push(sample(0.0, "home", 0, w.pose));
        } else {
            let from = &plan.waypoints[k - 1];
            let kind = move_kind(from, w, w.line.is_some());
            match plan.line_to(k) {
                Some(motion) => {
                    let times = planner.linear_times(motion);
                    for (m, t) in times.iter().enumerate().skip(1) {
                        samples.push(sample(time + t, kind, k, motion.pose(m)));
                        steps.push(t - times[m - 1]);
                    }
                    let duration = times.last().copied().unwrap_or(0.0);
                    time += duration;
                    cut_time += duration;
                    along.add(planner, motion, matches!(kind, "cut" | "back"));
                }
                None => {
                    // Samples evenly along the joint-space line, timed by its profile.
                    let poses = planner.ordered_samples(&from.pose, &w.pose);
                    let profile = planner.joint_profile(&from.pose, &w.pose);
                    let n = poses.len() - 1;
                    let at = |m: usize| profile.time_at(m as f64 / n as f64);
                    for (m, pose) in poses.into_iter().enumerate().skip(1) {
                        samples.push(sample(time + at(m), kind, k, pose));
                        steps.push(at(m) - at(m - 1));
                    }
                    time += profile.duration;
                }
            }
        }
        if let Some(i) = w.target.filter(|_| w.kind == WaypointKind::Cut) {
            // Skipped targets before this one take their place in path order.
            while next_target < i {
                if let Err(reason) = plan.outcomes[next_target] {
                    records.push(skipped_record(next_target, reason, time));
                }
                next_target += 1;
            }
            next_target = i + 1;
        }
        let frames = robot.chain.forward(&w.pose.q);
        let tip = frames.tool_tip(robot.tool_length);
        let goal = (w.kind == WaypointKind::Cut)
            .then(|| {
                w.target.map(|i| planner.target_at(&targets[i], planner.angle_index(&w.pose.positioner)))
            })
            .flatten();
        let distance = goal.map(|(p, _)| (tip - p).norm());
        let orientation = goal.map(|(_, d)| frames.tool_axis().dot(&d).clamp(-1.0, 1.0).acos().to_degrees());
        records.push(MotionRecord {
            kind: w.kind.as_str(),
            target: w.target,
            pose: Some(w.pose),
            branch: w.branch,
            goal,
            tip: Some(tip),
            distance,
            orientation_error_deg: orientation,
            reason: None,
            split: w.split,
            time_s: time,
        });
    }
    for (i, outcome) in plan.outcomes.iter().enumerate().skip(next_target) {
        if let Err(reason) = outcome {
            records.push(skipped_record(i, *reason, time));
        }
    }

    let executed: Vec<&MotionRecord> = records.iter().filter(|r| r.distance.is_some()).collect();
    let mut mm: Vec<f64> = executed.iter().filter_map(|r| r.distance).map(|d| d * 1e3).collect();
    mm.sort_by(f64::total_cmp);
    let orientation: Vec<f64> = executed.iter().filter_map(|r| r.orientation_error_deg).collect();
    let count =
        |f: fn(&Infeasible) -> bool| plan.outcomes.iter().filter(|o| o.as_ref().err().is_some_and(f)).count();
    let reached = executed.iter().filter(|r| r.distance.is_some_and(|d| d <= REACHED_DISTANCE)).count();
    let mut splits = Splits::default();
    for reason in plan.waypoints.iter().filter_map(|w| w.split) {
        splits.total += 1;
        match reason {
            Infeasible::Singular => splits.singular += 1,
            Infeasible::Branch => splits.branch += 1,
            Infeasible::Range(_) | Infeasible::Tilt => splits.range += 1,
            Infeasible::Collision(_) | Infeasible::Floor(_) | Infeasible::Access(_) => splits.collision += 1,
            Infeasible::Reach => splits.reach += 1,
        }
    }
    let n = targets.len();
    let measured = |x: f64| if along.measured { x } else { f64::NAN };
    let (max_joint_speed_ratio, max_joint_accel_ratio) = axis_ratios(planner, &samples, &steps);
    Tracking {
        targets: n,
        executed: executed.len(),
        infeasible_reach: count(|r| matches!(r, Infeasible::Reach)),
        infeasible_range: count(|r| {
            matches!(r, Infeasible::Range(_) | Infeasible::Tilt | Infeasible::Singular | Infeasible::Branch)
        }),
        infeasible_collision: count(|r| matches!(r, Infeasible::Collision(_) | Infeasible::Floor(_))),
        infeasible_access: count(|r| matches!(r, Infeasible::Access(_))),
        skipped_by_family: std::array::from_fn(|family| count_family(plan, family)),
        skipped_by_reason: skipped_by_reason(targets, plan),
        mean_tool_distance_mm: mean(&mm),
        max_tool_distance_mm: mm.last().copied().unwrap_or(f64::NAN),
        p95_tool_distance_mm: percentile(&mm, 95.0),
        reached_pct: if n == 0 { f64::NAN } else { 100.0 * reached as f64 / n as f64 },
        mean_orientation_error_deg: mean(&orientation),
        max_orientation_error_deg: orientation.iter().copied().fold(f64::NAN, f64::max),
        max_path_deviation_mm: measured(along.max_path * 1e3),
        mean_path_deviation_mm: measured(if along.length > 0.0 {
            1e3 * along.weighted_path / along.length
        } else {
            0.0
        }),
        max_plane_deviation_mm: measured(along.max_plane * 1e3),
        max_direction_error_deg: measured(along.max_direction.to_degrees()),
        splits,
        limit_violations: samples.iter().map(|s| robot.chain.violations(&s.pose.q)).sum(),
        collisions: plan
            .waypoints
            .iter()
            .filter(|w| w.kind == WaypointKind::Cut)
            .filter(|w| planner.pose_collides(&w.pose))
            .count(),
        colliding_poses: planner.colliding_poses(plan),
        cycle_time_s: time,
        cut_time_s: cut_time,
        max_joint_speed_ratio,
        max_joint_accel_ratio,
        records,
        samples,
        analytic_executed: 0,
        ccd_feasible: 0,
        ccd_loss: 0,
        analytic_per_target_ms: f64::NAN,
        ccd_per_target_ms: f64::NAN,
    }
}
