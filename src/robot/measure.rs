//! The metrics of an executed plan: at the targets (the thesis' mean tool distance, eq. 5,
//! `d̄ = Σ d_i / n`, and the needle's orientation), along every straight move at each sample and
//! midway between two (path, plane and direction deviations), over every sample of the motion
//! (limit violations, colliding poses, time), and the skipped targets and split moves by reason.

use nalgebra::Point3;

use super::collision::Capsule;
use super::dh::Joints;
use super::feasibility::Infeasible;
use super::plan::{CutTarget, LinearMove, Plan, Planner, Pose, Waypoint, WaypointKind};
use super::track::{MotionRecord, MotionSample, Splits, Tracking, REACHED_DISTANCE};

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

/// The metrics of an executed plan.
pub(super) fn measure(planner: &Planner, targets: &[CutTarget], plan: &Plan) -> Tracking {
    let robot = planner.robot();
    let mut records = Vec::with_capacity(plan.waypoints.len());
    let mut samples: Vec<MotionSample> = Vec::new();
    let mut along = AlongCut::default();
    let mut time = 0.0;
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
    let sample = |time_s: f64, kind: &'static str, segment: usize, pose: Pose, key: bool| {
        let frames = robot.chain.forward(&pose.q);
        MotionSample {
            time_s,
            kind,
            segment,
            pose,
            tip: frames.tool_tip(robot.tool_length),
            axis: frames.tool_axis(),
            key,
        }
    };
    for (k, w) in plan.waypoints.iter().enumerate() {
        if k == 0 {
            samples.push(sample(0.0, "home", 0, w.pose, true));
        } else {
            let from = &plan.waypoints[k - 1];
            let kind = move_kind(from, w, w.line.is_some());
            match plan.line_to(k) {
                Some(motion) => {
                    let steps = planner.linear_steps(motion);
                    for (m, dt) in steps.iter().enumerate() {
                        time += dt;
                        samples.push(sample(time, kind, k, motion.pose(m + 1), true));
                    }
                    along.add(planner, motion, matches!(kind, "cut" | "back"));
                }
                None => {
                    let poses = planner.ordered_samples(&from.pose, &w.pose);
                    let duration = planner.move_time(&from.pose, &w.pose);
                    let n = poses.len() - 1;
                    for (m, pose) in poses.into_iter().enumerate().skip(1) {
                        samples.push(sample(time + duration * m as f64 / n as f64, kind, k, pose, m == n));
                    }
                    time += duration;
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
    Tracking {
        targets: n,
        executed: executed.len(),
        infeasible_reach: count(|r| matches!(r, Infeasible::Reach)),
        infeasible_range: count(|r| {
            matches!(r, Infeasible::Range(_) | Infeasible::Tilt | Infeasible::Singular | Infeasible::Branch)
        }),
        infeasible_collision: count(|r| matches!(r, Infeasible::Collision(_) | Infeasible::Floor(_))),
        infeasible_access: count(|r| matches!(r, Infeasible::Access(_))),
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
        records,
        samples,
        analytic_executed: 0,
        ccd_feasible: 0,
        ccd_loss: 0,
        analytic_per_target_ms: f64::NAN,
        ccd_per_target_ms: f64::NAN,
    }
}
