//! Tracking the cut: the plan by the closed form, the same plan re-solved by CCD (the thesis'
//! method) for comparison, the executed motion by the chosen method, and the metrics over it.
//!
//! The feasible share counts cut targets executed with the needle within the allowed cone, no
//! link touching the object and the needle in it only in the slit; the figures are measured in
//! `measure`, at the targets and along the whole sampled motion.

use std::time::Instant;

use nalgebra::Vector3;
use serde::Serialize;

use super::ccd::solve;
use super::feasibility::{pose_reason, FeasibilityOptions, Infeasible};
use super::measure::measure;
pub(crate) use super::measure::{MotionSample, Tracking};
use super::plan::{Candidate, CutTarget, Plan, Planner, Pose, TimedPlan};
use super::IkOptions;

/// Which solver's answers the robot executes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum IkMethod {
    /// The closed form's planned poses (exact, every branch known).
    #[default]
    Analytic,
    /// CCD from the pose planned before each target, where it passes the feasibility test.
    Ccd,
}

impl IkMethod {
    /// Lower-case name, as on the command line.
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Self::Analytic => "analytic",
            Self::Ccd => "ccd",
        }
    }
}

/// CCD's answer for every target the closed-form `plan` executes, seeded from the pose planned
/// before it (home for the first), kept only where it passes the same feasibility test.
fn ccd_choices(
    planner: &Planner,
    targets: &[CutTarget],
    plan: &Plan,
    home: &Pose,
    ik: &IkOptions,
) -> Vec<Result<Vec<Candidate>, Infeasible>> {
    let robot = planner.robot();
    let feasibility = FeasibilityOptions { reach_tol: ik.tol, ..planner.options().feasibility };
    let mut seed = home.q;
    plan.outcomes
        .iter()
        .enumerate()
        .map(|(i, outcome)| {
            let index = (*outcome)?;
            let w = &plan.waypoints[index];
            let angle = planner.angle_index(&w.pose.positioner);
            // The planned needle axis: the target's direction, or a tilt inside the cone.
            let tip = planner.target_at(&targets[i], angle).0;
            let axis = robot.chain.forward(&w.pose.q).tool_axis(&robot.tool);
            let solid = planner.solid(angle);
            let s = solve(
                robot,
                &seed,
                &tip,
                Some(&axis),
                &IkOptions { push_out: false, ..ik.clone() },
                Some(solid),
            );
            seed = w.pose.q;
            match pose_reason(robot, Some(solid), &s.q, &tip, &axis, &feasibility) {
                None => Ok(vec![Candidate {
                    branch: w.branch.unwrap_or(0),
                    angle,
                    direction: planner.cell_direction(&axis, angle),
                    pose: Pose { q: s.q, positioner: w.pose.positioner },
                }]),
                Some(reason) => Err(reason),
            }
        })
        .collect()
}

/// Executes the cut of `targets` (canonical frame) from `home` by `method`, given the closed-form
/// plan `analytic` that `planner` made of them, and measures it. `lift_normal` is the cutting
/// plane's normal in the canonical frame.
pub(crate) fn track(
    planner: &Planner,
    targets: &[CutTarget],
    analytic: TimedPlan,
    home: &Pose,
    lift_normal: &Vector3<f64>,
    method: IkMethod,
    ik: &IkOptions,
) -> Tracking {
    let per_target = |started: Instant, count: usize| {
        if count == 0 {
            f64::NAN
        } else {
            started.elapsed().as_secs_f64() * 1e3 / count as f64
        }
    };
    let analytic_per_target_ms =
        if targets.is_empty() { f64::NAN } else { analytic.ms / targets.len() as f64 };
    let analytic = analytic.plan;
    let analytic_executed = analytic.outcomes.iter().filter(|o| o.is_ok()).count();

    let started = Instant::now();
    let ccd = ccd_choices(planner, targets, &analytic, home, ik);
    let ccd_per_target_ms = per_target(started, analytic_executed);
    let ccd_feasible = ccd.iter().filter(|c| c.is_ok()).count();
    let ccd_loss = analytic.outcomes.iter().zip(&ccd).filter(|(a, c)| a.is_ok() && c.is_err()).count();

    let plan = match method {
        IkMethod::Analytic => analytic,
        IkMethod::Ccd => planner.execute(targets, &ccd, &home.q, lift_normal),
    };
    let mut tracking = measure(planner, targets, &plan);
    tracking.analytic_executed = analytic_executed;
    tracking.ccd_feasible = ccd_feasible;
    tracking.ccd_loss = ccd_loss;
    tracking.analytic_per_target_ms = analytic_per_target_ms;
    tracking.ccd_per_target_ms = ccd_per_target_ms;
    tracking
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::robot::cell::{Cell, Positioner};
    use crate::robot::collision::tests::{box_mesh, sphere_mesh};
    use crate::robot::measure::MotionRecord;
    use crate::robot::plan::{PlanOptions, Waypoint, WaypointKind};
    use crate::robot::{Collider, Robot};
    use nalgebra::Point3;

    /// A vertical circle of `m` targets on a sphere of radius `r` about the canonical origin, the
    /// needle pointing at the centre.
    fn circle_targets(r: f64, m: usize) -> Vec<CutTarget> {
        (0..=m)
            .map(|i| {
                let t = std::f64::consts::TAU * (i % m) as f64 / m as f64;
                let p = Point3::new(r * t.cos(), 0.0, r * t.sin());
                CutTarget { position: p, direction: -p.coords.normalize(), loop_id: 0 }
            })
            .collect()
    }

    /// A 0.15 m sphere at (0.35, 0.1, 0.25), cut around a vertical circle, tracked by the plan.
    pub(crate) fn tracked_sphere() -> (Vec<CutTarget>, Tracking) {
        let (v, t) = sphere_mesh(Point3::origin(), 0.075, 32);
        // Cut along y = 0, the plane of the circle.
        let solid = Collider::new(&v, &t).expect("closed sphere").with_slit(&Vector3::y(), 0.0);
        let robot = Robot::default();
        let cell = Cell {
            robot: &robot,
            solid,
            centre: Point3::new(0.35, 0.1, 0.25),
            yaw: 0.0,
            positioner: Positioner::None,
        };
        let planner = Planner::new(cell, PlanOptions::default());
        let targets = circle_targets(0.075, 96);
        let home = Pose { q: Robot::default().home, positioner: [0.0, 0.0] };
        let tracking = track(
            &planner,
            &targets,
            planner.timed_plan(&targets, &home.q, &Vector3::y()),
            &home,
            &Vector3::y(),
            IkMethod::Analytic,
            &IkOptions::default(),
        );
        (targets, tracking)
    }

    #[test]
    fn the_executed_cut_is_exact_and_touches_nothing() {
        let (targets, tr) = tracked_sphere();
        assert_eq!(tr.targets, targets.len());
        assert!(tr.executed > 0, "nothing executed");
        assert_eq!(tr.colliding_poses, 0);
        assert_eq!(tr.collisions, 0);
        assert_eq!(tr.limit_violations, 0);
        assert!(tr.max_tool_distance_mm < 1e-6, "{} mm", tr.max_tool_distance_mm);
        assert!(tr.max_orientation_error_deg < 0.1, "{}°", tr.max_orientation_error_deg);
        assert_eq!(
            tr.executed
                + tr.infeasible_reach
                + tr.infeasible_range
                + tr.infeasible_collision
                + tr.infeasible_access,
            tr.targets
        );
        assert_eq!(tr.executed + tr.skipped_by_family.iter().sum::<usize>(), tr.targets);
        // Between the targets too: the straight moves keep the tip on the segments, the needle in
        // the cut plane and on its direction (at every sample and midway between two).
        assert!(tr.max_path_deviation_mm < 1e-3, "{} mm", tr.max_path_deviation_mm);
        assert!(tr.mean_path_deviation_mm <= tr.max_path_deviation_mm);
        assert!(tr.max_plane_deviation_mm < 1e-3, "{} mm", tr.max_plane_deviation_mm);
        assert!(tr.max_direction_error_deg < 0.01, "{}°", tr.max_direction_error_deg);
        assert!(
            tr.ccd_loss * 50 <= tr.analytic_executed,
            "CCD loses {} of {}",
            tr.ccd_loss,
            tr.analytic_executed
        );
    }

    #[test]
    fn the_branch_choice_stays_continuous_around_a_circle() {
        let (_, tr) = tracked_sphere();
        let cuts: Vec<&MotionRecord> =
            tr.records.iter().filter(|r| r.kind == "cut" && r.pose.is_some()).collect();
        let mut continuous = 0;
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b.target != a.target.map(|t| t + 1) {
                continue; // a reconnect
            }
            continuous += 1;
            assert_eq!(a.branch, b.branch, "branch switch between adjacent targets {:?}", b.target);
            let (qa, qb) = (a.pose.unwrap().q, b.pose.unwrap().q);
            let step = (0..6).map(|j| (qa[j] - qb[j]).abs()).fold(0.0, f64::max);
            assert!(step < 0.3, "joint jump of {step} rad at target {:?}", b.target);
        }
        assert!(continuous >= 10, "only {continuous} continuous steps");
    }

    fn cube_planner<'a>(robot: &'a Robot, solid: &'a Collider) -> Planner<'a> {
        Planner::new(
            Cell {
                robot,
                solid: solid.clone(),
                centre: Point3::new(0.3, 0.0, 0.3),
                yaw: 0.0,
                positioner: Positioner::None,
            },
            PlanOptions::default(),
        )
    }

    #[test]
    fn the_cube_bottom_with_the_needle_up_is_infeasible_for_a_reason() {
        let (v, t) = box_mesh(Point3::origin(), Vector3::repeat(0.075));
        let solid = Collider::new(&v, &t).expect("closed cube").with_slit(&Vector3::y(), 0.0);
        let robot = Robot::default();
        let planner = cube_planner(&robot, &solid);
        for x in [-0.05, 0.0, 0.05] {
            let target =
                CutTarget { position: Point3::new(x, 0.0, -0.075), direction: Vector3::z(), loop_id: 0 };
            let reason = planner.candidates(&target).expect_err("no pose reaches under the cube");
            // The arm can reach under it only through the cube or the floor, or past its ranges.
            assert!(
                matches!(reason, Infeasible::Collision(_) | Infeasible::Floor(_) | Infeasible::Range(_)),
                "{reason}"
            );
        }
        // The top face from above is feasible.
        let top = CutTarget { position: Point3::new(0.0, 0.0, 0.075), direction: -Vector3::z(), loop_id: 0 };
        assert!(planner.candidates(&top).is_ok());
    }

    #[test]
    fn a_move_through_the_object_is_caught_between_clear_poses() {
        let (v, t) = box_mesh(Point3::origin(), Vector3::repeat(0.075));
        let solid = Collider::new(&v, &t).expect("closed cube");
        let robot = Robot::default();
        let planner = cube_planner(&robot, &solid);
        // Two clear poses on either side of the cube, needle level, tips 2 cm off its faces.
        let near = |y: f64| {
            let target = CutTarget {
                position: Point3::new(0.0, y, 0.0),
                direction: Vector3::new(0.0, -y.signum(), 0.0),
                loop_id: 0,
            };
            let c = planner.candidates(&target).expect("a side of the cube is reachable");
            c[0].pose
        };
        let (a, b) = (near(0.095), near(-0.095));
        assert!(!planner.pose_collides(&a) && !planner.pose_collides(&b));
        let hit = planner.sweep(&a, &b).expect("the straight joint move crosses the cube");
        assert!(matches!(hit, Infeasible::Collision(_)), "{hit}");
        assert!(
            planner.colliding_poses(&Plan {
                waypoints: vec![
                    Waypoint::joint(a, WaypointKind::Retract, None, None),
                    Waypoint::joint(b, WaypointKind::Retract, None, None),
                ],
                outcomes: Vec::new(),
                lines: Vec::new(),
            }) > 0
        );
    }
}
