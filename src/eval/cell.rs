//! The robot stage of one object: place it in the cell (fixed, or searched for the largest robust
//! feasible share), turn its cut loops into needle targets, plan and execute a feasible cut, and
//! fill in the robot's columns of the row. Everything is computed in the object's canonical frame
//! (scaled, centroid at the origin) and moved into the robot frame by the placement, so the
//! collision solid is built once however many placements and table angles are tried.

use std::time::Instant;

use nalgebra::{Point3, Vector3};

use super::error::EvalError;
use super::{ObjectSize, PlacementMode, RobotSettings};
use crate::cut::CutResult;
use crate::export::RobotArtifacts;
use crate::mesh::PreparedMesh;
use crate::path::{build_path, check_target_count, CutTarget, NeedlePath, PathOptions, ToolPose};
use crate::plane::Plane;
use crate::record::{Row, Stage};
use crate::robot::cell::placement::{
    rank_placements, NeedleTarget, PlacementChoice, PlacementOptions, SearchObject,
};
use crate::robot::cell::{Cell, Placement};
use crate::robot::{track, FeasibilityOptions, IkOptions, PlanOptions, Planner, Pose, Robot, TimedPlan};

/// `path` (canonical frame) in the robot frame of `placement`.
fn placed_path(path: &NeedlePath, placement: &Placement) -> NeedlePath {
    let iso = placement.isometry();
    let mut placed = path.clone();
    for t in &mut placed.targets {
        t.position = iso * t.position;
        t.direction = t.direction.map(|d| iso * d);
    }
    placed
}

/// Executed share (of all targets, %) at which a placement's plan is taken without planning the
/// next-ranked ones: within this of the share the search found feasible there.
const PLAN_SHORTFALL_PCT: f64 = 10.0;

/// Of the `ranked` placements (most robust first), the first whose plan executes all but
/// [`PLAN_SHORTFALL_PCT`] of what the search found feasible there; failing that, the one whose
/// plan executes the most (the more robust of equals). Plans are made lazily, most robust first,
/// so an object whose first plan executes is planned once.
fn executed_best<P>(
    ranked: &[PlacementChoice],
    plan_at: impl Fn(&Placement) -> (P, TimedPlan),
) -> Option<(PlacementChoice, P, TimedPlan)> {
    let executed = |plan: &TimedPlan| plan.plan.outcomes.iter().filter(|o| o.is_ok()).count();
    let mut best: Option<(PlacementChoice, P, TimedPlan)> = None;
    for choice in ranked {
        let (planner, plan) = plan_at(&choice.placement);
        let done = executed(&plan);
        let short = 100.0 * (choice.feasible as f64 - done as f64);
        let enough = short <= PLAN_SHORTFALL_PCT * choice.targets as f64;
        if best.as_ref().is_none_or(|b| done > executed(&b.2)) {
            best = Some((*choice, planner, plan));
        }
        if enough {
            break;
        }
    }
    best
}

/// Where the object goes and the plan there: at the search object's own placement, `--at` (with
/// `--placement fixed`, or when no searched placement meets the constraints), or the most robust
/// searched placement whose plan executes what the search found feasible there
/// ([`executed_best`]). Fills the placement search's columns; `extent` (the largest box edge,
/// metres, measured only when asked) is for the warning when nothing meets the constraints.
fn place<'a>(
    object: &'a SearchObject,
    targets: &[CutTarget],
    normal: &Vector3<f64>,
    settings: &'a RobotSettings,
    plan_options: &PlanOptions,
    extent: &dyn Fn() -> f64,
    row: &mut Row,
) -> (Placement, Planner<'a>, TimedPlan) {
    let robot: &Robot = &settings.arm;
    let solid = &object.collider;
    // The search object was built at the fixed placement (`--at`).
    let fixed = object.base;
    let home = Pose { q: robot.home, positioner: [0.0, 0.0] };
    let plan_at = |placement: &Placement| {
        let cell = Cell {
            robot,
            solid,
            centre: placement.centre,
            yaw: placement.yaw,
            positioner: settings.positioner,
        };
        let planner = Planner::new(cell, plan_options.clone());
        let plan = planner.timed_plan(targets, &home.q, normal);
        (planner, plan)
    };
    match settings.placement {
        PlacementMode::Fixed => {
            let (planner, plan) = plan_at(&fixed);
            (fixed, planner, plan)
        }
        PlacementMode::Auto => {
            let needles: Vec<NeedleTarget> = targets.iter().map(|t| (t.position, t.direction)).collect();
            let search =
                PlacementOptions { feasibility: plan_options.feasibility, ..PlacementOptions::default() };
            let ranked = rank_placements(robot, object, &needles, &search, &settings.positioner, None);
            match executed_best(&ranked, plan_at) {
                Some((choice, planner, plan)) => {
                    row.placement_share_pct = Some(choice.share_pct);
                    row.placement_worst_pct = Some(choice.worst_pct);
                    (choice.placement, planner, plan)
                }
                None => {
                    let size = match settings.size {
                        ObjectSize::Fit(size) => size.to_string(),
                        ObjectSize::Keep { .. } => format!("{:.3}", extent()),
                    };
                    row.warnings.push(format!(
                        "no placement keeps the whole {size} m object in reach, above the floor and clear of \
                         the base; placed at --at"
                    ));
                    let (planner, plan) = plan_at(&fixed);
                    (fixed, planner, plan)
                }
            }
        }
    }
}

/// What the robot stage holds at its peak per triangle of the object (the collision model's
/// mesh, trees, pseudo-normals and grid), with a margin: measured 404 B on a 327,680-triangle
/// icosphere.
const ROBOT_BYTES_PER_TRIANGLE: usize = 600;

/// Places the object, plans the cut and tracks it; fills the robot's columns of `row`. With
/// `keep`, returns what the per-object exports need: the path in the robot frame and the motion.
pub(crate) fn run_robot(
    prepared: &PreparedMesh,
    plane: &Plane,
    cut: &CutResult,
    settings: &RobotSettings,
    keep: bool,
    row: &mut Row,
    stage: &std::cell::Cell<Stage>,
) -> Result<Option<RobotArtifacts>, EvalError> {
    let started = Instant::now();
    let fixed = Placement::sized(prepared, settings.size, Point3::from(settings.at));
    let loops = fixed.canonical_loops(&cut.loops);
    check_target_count(&loops, settings.spacing).map_err(EvalError::Path)?;
    stage.set(Stage::Robot);
    crate::mesh::headroom(
        ROBOT_BYTES_PER_TRIANGLE * prepared.mesh.triangles.len(),
        "robot's collision model",
    )
    .map_err(|e| EvalError::Robot(e.to_string()))?;
    let robot: &Robot = &settings.arm;
    let object = SearchObject::from_prepared(prepared, fixed, plane).map_err(EvalError::Robot)?;
    // The canonical frame keeps the file's axes, so the plane normal is the same in it.
    let normal = plane.normal;
    let options = PathOptions { spacing: settings.spacing, ..PathOptions::default() };
    let probe = build_path(&loops, &normal, &ToolPose { tip: Point3::origin(), axis: None }, &options);
    let targets = probe.cut_targets();
    let plan_options = PlanOptions {
        feasibility: FeasibilityOptions { max_tilt: settings.max_tilt, ..FeasibilityOptions::default() },
        cut_speed: settings.cut_speed,
        ..PlanOptions::default()
    };

    let placement_started = Instant::now();
    let home = Pose { q: robot.home, positioner: [0.0, 0.0] };
    let extent = || {
        let (lo, hi) = crate::mesh::bounding_box(&prepared.mesh.positions);
        (hi - lo).max() * fixed.scale
    };
    let (placement, planner, plan) = place(&object, &targets, &normal, settings, &plan_options, &extent, row);
    // The placement's time is its search; the plan of the chosen one is the IK's.
    row.placement_ms = Some((placement_started.elapsed().as_secs_f64() * 1e3 - plan.ms).max(0.0));
    row.placement = Some(settings.placement.as_str().into());
    row.positioner = Some(settings.positioner.as_str().into());
    row.ik = Some(settings.ik.as_str().into());
    row.transform_scale = Some(placement.scale);
    row.transform_yaw_deg = Some(placement.yaw.to_degrees());
    let translation = placement.translation();
    row.transform_tx = Some(translation.x);
    row.transform_ty = Some(translation.y);
    row.transform_tz = Some(translation.z);

    let ik = IkOptions {
        tol: settings.ik_tol,
        max_sweeps: settings.ik_max_sweeps as usize,
        ..IkOptions::default()
    };
    let tracking = track(&planner, &targets, plan, &home, &normal, settings.ik, &ik);
    row.ik_ms = Some(started.elapsed().as_secs_f64() * 1e3);

    row.dropped_loops = Some(probe.dropped_loops as u64);
    tracking.write_columns(row);
    if !keep {
        return Ok(None);
    }
    let home_tip = robot.home_pose();
    let to_canonical = placement.isometry().inverse();
    let home = ToolPose { tip: to_canonical * home_tip.tip, axis: home_tip.axis.map(|a| to_canonical * a) };
    let path = placed_path(&build_path(&loops, &normal, &home, &options), &placement);
    Ok(Some(RobotArtifacts {
        arm: std::sync::Arc::clone(&settings.arm),
        placement,
        positioner: settings.positioner,
        path,
        tracking,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::plan::Plan;
    use crate::robot::Infeasible;

    /// A ranked choice at x = `x` with `feasible` of 100 targets, and a plan executing `executed`.
    fn choice(x: f64, feasible: usize) -> PlacementChoice {
        let base =
            Placement { scale: 1.0, centroid: Point3::origin(), centre: Point3::new(x, 0.0, 0.3), yaw: 0.0 };
        PlacementChoice {
            placement: base,
            feasible,
            targets: 100,
            share_pct: feasible as f64,
            worst_pct: feasible as f64,
            best_pct: feasible as f64,
            candidates_evaluated: 1,
            coarse_evaluated: 1,
        }
    }

    fn plan_executing(executed: usize) -> TimedPlan {
        let outcomes = (0..100).map(|i| if i < executed { Ok(i) } else { Err(Infeasible::Reach) }).collect();
        TimedPlan { plan: Plan { waypoints: Vec::new(), outcomes, lines: Vec::new() }, ms: 1.0 }
    }

    #[test]
    fn a_placement_whose_plan_falls_short_is_passed_over() {
        let ranked = [choice(0.30, 99), choice(0.31, 97), choice(0.32, 97)];
        let planned = std::cell::Cell::new(0);
        let run = |executes: &dyn Fn(f64) -> usize| {
            planned.set(0);
            let plan_at = |p: &Placement| {
                planned.set(planned.get() + 1);
                ((), plan_executing(executes(p.centre.x)))
            };
            let (chosen, (), plan) = executed_best(&ranked, plan_at).expect("a choice");
            (chosen.placement.centre.x, plan.plan.outcomes.iter().filter(|o| o.is_ok()).count())
        };
        // The first falls 43 points short, the second executes within 10 points: it is taken
        // without planning the third.
        let first_short = |x: f64| if x < 0.305 { 56 } else { 94 };
        assert_eq!(run(&first_short), (0.31, 94));
        assert_eq!(planned.get(), 2);
        // None is good enough: every one is planned and the one executing most wins.
        let all_short = |x: f64| {
            if x < 0.305 {
                56
            } else if x < 0.315 {
                70
            } else {
                80
            }
        };
        assert_eq!(run(&all_short), (0.32, 80));
        assert_eq!(planned.get(), 3);
    }

    #[test]
    fn a_plan_that_executes_what_the_search_found_is_planned_once() {
        let ranked = [choice(0.30, 99), choice(0.31, 97)];
        let planned = std::cell::Cell::new(0);
        let plan_at = |_: &Placement| {
            planned.set(planned.get() + 1);
            ((), plan_executing(98))
        };
        let (chosen, (), _) = executed_best(&ranked, plan_at).expect("a choice");
        assert_eq!(chosen.placement.centre.x, 0.30);
        assert_eq!(planned.get(), 1);
        assert!(executed_best(&[], |_: &Placement| ((), plan_executing(0))).is_none());
    }
}
