//! The metrics of an executed plan: at the targets (the thesis' mean tool distance, eq. 5,
//! `d̄ = Σ d_i / n`, and the needle's orientation), along every straight move at each sample and
//! midway between two (path, plane and direction deviations), over every sample of the motion
//! (limit violations, colliding poses, time, speeds and accelerations), and the skipped targets
//! and split moves by reason. Files: [`tracking`] (what is recorded), [`along`] (the straight
//! moves' deviations).

mod along;
mod tracking;

pub(crate) use tracking::{MotionRecord, MotionSample, Splits, Tracking};

use crate::record::SkippedReason;

use super::feasibility::Infeasible;
use super::plan::{CutTarget, Plan, Planner, Pose, Waypoint, WaypointKind};
use super::timing::{difference_ratios, AXES};
use along::AlongCut;

/// A cut target counts as reached within this distance, metres (1 mm).
pub(crate) const REACHED_DISTANCE: f64 = 1e-3;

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
    let sample = |time_s: f64, kind: &'static str, segment: usize, straight: bool, pose: Pose| {
        let frames = robot.chain.forward(&pose.q);
        MotionSample {
            time_s,
            kind,
            segment,
            straight,
            pose,
            tip: frames.tool_tip(&robot.tool),
            axis: frames.tool_axis(&robot.tool),
        }
    };
    for (k, w) in plan.waypoints.iter().enumerate() {
        if k == 0 {
            samples.push(sample(0.0, "home", 0, false, w.pose));
        } else {
            let from = &plan.waypoints[k - 1];
            let kind = move_kind(from, w, w.line.is_some());
            match plan.line_to(k) {
                Some(motion) => {
                    let times = planner.linear_times(motion);
                    for (m, t) in times.iter().enumerate().skip(1) {
                        samples.push(sample(time + t, kind, k, true, motion.pose(m)));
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
                        samples.push(sample(time + at(m), kind, k, false, pose));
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
        let tip = frames.tool_tip(&robot.tool);
        let goal = (w.kind == WaypointKind::Cut)
            .then(|| {
                w.target.map(|i| planner.target_at(&targets[i], planner.angle_index(&w.pose.positioner)))
            })
            .flatten();
        let distance = goal.map(|(p, _)| (tip - p).norm());
        let orientation =
            goal.map(|(_, d)| frames.tool_axis(&robot.tool).dot(&d).clamp(-1.0, 1.0).acos().to_degrees());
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
