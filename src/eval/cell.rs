//! The robot stage of one object: place it in the cell (fixed, or searched), turn a cut's loops
//! into needle targets, plan a feasible cut and track it, and fill in the robot's columns of the
//! row. Everything is computed in the object's canonical frame (scaled, centroid at the origin)
//! and moved into the robot frame by the placement, so the collision solid is built once however
//! many planes, placements and table angles are tried.
//!
//! A placement is judged by what its plan executes, not by the share of targets feasible one at a
//! time. A wider choice (a tilt cone, a turntable, a tilt-turn positioner) is planned beside every
//! narrower one it contains (the needle held straight, the table held still) and keeps whichever
//! plan executes the most, so it never executes less.

use std::time::Instant;

use nalgebra::Point3;

use super::error::EvalError;
use super::{ObjectSize, PlacementMode, RobotSettings};
use crate::cut::{CutLoop, CutResult};
use crate::export::RobotArtifacts;
use crate::mesh::{Frame, PreparedMesh};
use crate::path::{build_path, check_target_count, CutTarget, NeedlePath, PathOptions, ToolPose};
use crate::plane::Plane;
use crate::record::Row;
use crate::robot::cell::placement::{
    feasible_count, rank_placements, NeedleTarget, PlacementChoice, PlacementOptions, Screen, SearchObject,
};
use crate::robot::cell::{Cell, Placement, Positioner};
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

/// What the robot stage holds at its peak per triangle of the object (the collision model's
/// mesh, trees, pseudo-normals and grid), with a margin: measured 404 B on a 327,680-triangle
/// icosphere.
const ROBOT_BYTES_PER_TRIANGLE: usize = 600;

/// The object as every robot stage of it sees it: sized and centred as the settings say, with its
/// collision solid in the canonical frame.
pub(crate) struct RobotObject<'s> {
    settings: &'s RobotSettings,
    /// Scale and centroid, the centroid at `--at`, unturned.
    fixed: Placement,
    /// The solid with no slit; each cut gets its own at no cost.
    object: SearchObject,
    /// Largest box edge of the placed object, metres.
    extent: f64,
    /// The lattice that screens its cuts (`auto`), laid once.
    screen: std::sync::OnceLock<Screen>,
}

/// A cut as the robot stage takes it: the plane (file coordinates), its loops in the canonical
/// frame and the needle's cut targets along them.
pub(crate) struct CutPath {
    pub(crate) plane: Plane,
    loops: Vec<CutLoop>,
    pub(crate) targets: Vec<CutTarget>,
    dropped_loops: usize,
}

/// A plan of one cut, before its motion is measured: where the object was put, what held it,
/// how it was judged, and the plan.
pub(crate) struct Planned<'s> {
    placement: Placement,
    /// The placement search's choice (`auto`), `None` at the fixed placement.
    choice: Option<PlacementChoice>,
    /// Cut targets feasible one at a time at `placement`, %.
    screened_pct: f64,
    /// What held the object and the tilt cone of this plan: the settings', or a narrower choice
    /// whose plan executed more.
    positioner: Positioner,
    max_tilt: f64,
    planner: Planner<'s>,
    plan: TimedPlan,
    /// Targets the plan executes, and the motion's duration in seconds.
    pub(crate) executed: usize,
    pub(crate) cycle_s: f64,
    /// The placement search's wall time, milliseconds.
    placement_ms: f64,
    warnings: Vec<String>,
}

/// `count` of `n` targets in % (100 without targets).
fn share_pct(count: usize, n: usize) -> f64 {
    if n == 0 {
        100.0
    } else {
        100.0 * count as f64 / n as f64
    }
}

impl Planned<'_> {
    /// Executed share of the cut's targets, % (100 without targets).
    pub(crate) fn executed_pct(&self) -> f64 {
        share_pct(self.executed, self.plan.plan.outcomes.len())
    }

    /// Whether this plan is better than `other` of the same cut or another: a larger executed
    /// share, then a shorter cycle.
    pub(crate) fn beats(&self, other: &Planned) -> bool {
        let (a, b) = (self.executed_pct(), other.executed_pct());
        a > b || (a == b && self.cycle_s < other.cycle_s)
    }
}

/// The choices a setting contains, widest (the setting itself) first: every positioner it
/// reduces to (a tilt-turn positioner held untilted is a turntable; a turntable held still is a
/// fixed table) with every tilt cone down to the straight needle.
fn narrower_choices(positioner: Positioner, max_tilt: f64) -> Vec<(Positioner, f64)> {
    let positioners = match positioner {
        Positioner::TiltTurn { turn, .. } => {
            vec![positioner, Positioner::Turntable { turn }, Positioner::None]
        }
        Positioner::Turntable { .. } => vec![positioner, Positioner::None],
        Positioner::None => vec![Positioner::None],
    };
    let tilts = if max_tilt > 0.0 { vec![max_tilt, 0.0] } else { vec![0.0] };
    positioners.iter().flat_map(|&p| tilts.iter().map(move |&t| (p, t))).collect()
}

impl<'s> RobotObject<'s> {
    /// The object of `prepared` (unit coordinates of `frame`) for the robot stage, and the path
    /// of its first cut (along `plane`, file coordinates; `cut` in file coordinates), which is
    /// checked before the collision solid is built.
    pub(crate) fn new(
        prepared: &PreparedMesh,
        frame: &Frame,
        settings: &'s RobotSettings,
        plane: &Plane,
        cut: &CutResult,
    ) -> Result<(Self, CutPath), EvalError> {
        // The box of the file's points is the box of the unit points mapped: the map is monotone.
        let (lo, hi) = crate::mesh::bounding_box(&prepared.mesh.positions);
        let (lo, hi) = (frame.to_file(&lo), frame.to_file(&hi));
        let scale = settings.size.scale((hi - lo).max());
        let centroid = frame.to_file(&prepared.mass.centroid);
        let fixed = Placement { scale, centroid, yaw: 0.0, centre: Point3::from(settings.at) };
        let path = cut_path(&fixed, settings, plane, &cut.loops)?;
        crate::mesh::headroom(
            ROBOT_BYTES_PER_TRIANGLE * prepared.mesh.triangles.len(),
            "robot's collision model",
        )
        .map_err(|e| EvalError::Robot(e.to_string()))?;
        let vertices: Vec<Point3<f64>> =
            prepared.mesh.positions.iter().map(|p| fixed.canonical(&frame.to_file(p))).collect();
        let object =
            SearchObject::uncut(fixed, &vertices, &prepared.mesh.triangles).map_err(EvalError::Robot)?;
        let extent = (hi - lo).max() * scale;
        Ok((Self { settings, fixed, object, extent, screen: std::sync::OnceLock::new() }, path))
    }

    /// The cut along `plane` with `loops` (both file coordinates) as needle targets; an error when
    /// its loops would need more targets than a plan can hold.
    pub(crate) fn cut_path(&self, plane: &Plane, loops: &[CutLoop]) -> Result<CutPath, EvalError> {
        cut_path(&self.fixed, self.settings, plane, loops)
    }

    fn plan_options(&self, max_tilt: f64) -> PlanOptions {
        PlanOptions {
            feasibility: FeasibilityOptions { max_tilt, ..FeasibilityOptions::default() },
            cut_speed: self.settings.cut_speed,
            cut_accel: self.settings.cut_accel,
            ..PlanOptions::default()
        }
    }

    /// A quick estimate of the share of `cut`'s targets the placement search would find feasible,
    /// % (see [`Screen`]); at the fixed placement, the share feasible there.
    pub(crate) fn screen(&self, cut: &CutPath) -> f64 {
        let object = self.object.cut_along(&cut.plane);
        let needles: Vec<NeedleTarget> = cut.targets.iter().map(|t| (t.position, t.direction)).collect();
        let feasibility = self.plan_options(self.settings.max_tilt).feasibility;
        let robot: &Robot = &self.settings.arm;
        match self.settings.placement {
            PlacementMode::Fixed => {
                let positioner = &self.settings.positioner;
                let n = feasible_count(robot, &object, &needles, &self.fixed, &feasibility, positioner);
                share_pct(n, needles.len())
            }
            PlacementMode::Auto => {
                let screen = self.screen.get_or_init(|| {
                    let opts = PlacementOptions { feasibility, ..PlacementOptions::default() };
                    Screen::new(robot, &self.object, &opts, &self.settings.positioner)
                });
                screen.share(robot, &object, &needles)
            }
        }
    }

    /// The best plan of `cut` the settings allow: of the settings' own choice and every narrower
    /// one it contains ([`narrower_choices`]), the one that executes most, then the shortest.
    pub(crate) fn plan(&self, cut: &CutPath) -> Planned<'s> {
        let mut choices = narrower_choices(self.settings.positioner, self.settings.max_tilt).into_iter();
        let (positioner, max_tilt) = choices.next().expect("a setting contains itself");
        let asked = self.plan_with(cut, positioner, max_tilt);
        let mut best: Option<Planned<'s>> = None;
        for (positioner, max_tilt) in choices {
            let planned = self.plan_with(cut, positioner, max_tilt);
            if planned.beats(best.as_ref().unwrap_or(&asked)) {
                best = Some(planned);
            }
        }
        let Some(mut best) = best else { return asked };
        best.warnings.push(self.narrower_note(&best, &asked));
        best
    }

    /// The warning that says the plan of a narrower choice than asked was kept, and why.
    fn narrower_note(&self, kept: &Planned, asked: &Planned) -> String {
        let mut held = Vec::new();
        if kept.positioner != self.settings.positioner {
            held.push(match kept.positioner {
                Positioner::None => format!("the {} held still", self.settings.positioner),
                _ => "the tilt-turn positioner held untilted".to_owned(),
            });
        }
        if kept.max_tilt != self.settings.max_tilt {
            held.push("the needle held straight".to_owned());
        }
        let why = if kept.executed_pct() > asked.executed_pct() {
            format!(
                "executes {:.1} % of the targets against {:.1} %",
                kept.executed_pct(),
                asked.executed_pct()
            )
        } else {
            format!(
                "executes as much ({:.1} %) in {:.1} s against {:.1} s",
                kept.executed_pct(),
                kept.cycle_s,
                asked.cycle_s
            )
        };
        format!("kept the plan with {}: it {why}", held.join(" and "))
    }

    /// The plan of `cut` with `positioner` and the tilt cone `max_tilt`: at the fixed placement,
    /// or (`auto`) at the ranked placement whose plan executes most ([`executed_best`]); at the
    /// fixed one, with a warning, when no searched placement meets the constraints.
    fn plan_with(&self, cut: &CutPath, positioner: Positioner, max_tilt: f64) -> Planned<'s> {
        let started = Instant::now();
        let robot: &'s Robot = &self.settings.arm;
        let object = self.object.cut_along(&cut.plane);
        let options = self.plan_options(max_tilt);
        let needles: Vec<NeedleTarget> = cut.targets.iter().map(|t| (t.position, t.direction)).collect();
        let home = robot.home;
        let plan_at = |placement: &Placement| {
            let cell = Cell {
                robot,
                solid: object.collider.clone(),
                centre: placement.centre,
                yaw: placement.yaw,
                positioner,
            };
            let planner = Planner::new(cell, options.clone());
            let plan = planner.timed_plan(&cut.targets, &home, &cut.plane.normal);
            (planner, plan)
        };
        let at_fixed = |warnings: Vec<String>| {
            let screened =
                feasible_count(robot, &object, &needles, &self.fixed, &options.feasibility, &positioner);
            let (planner, plan) = plan_at(&self.fixed);
            (self.fixed, None, share_pct(screened, needles.len()), planner, plan, warnings)
        };
        let (placement, choice, screened_pct, planner, plan, warnings) = match self.settings.placement {
            PlacementMode::Fixed => at_fixed(Vec::new()),
            PlacementMode::Auto => {
                let search =
                    PlacementOptions { feasibility: options.feasibility, ..PlacementOptions::default() };
                let ranked = rank_placements(robot, &object, &needles, &search, &positioner, None);
                match executed_best(&ranked, plan_at) {
                    Some((choice, planner, plan)) => {
                        (choice.placement, Some(choice), choice.share_pct, planner, plan, Vec::new())
                    }
                    None => {
                        let size = match self.settings.size {
                            ObjectSize::Fit(size) => size.to_string(),
                            ObjectSize::Keep { .. } => format!("{:.3}", self.extent),
                        };
                        at_fixed(vec![format!(
                            "no placement keeps the whole {size} m object in reach, above the floor and clear \
                             of the base; placed at --at"
                        )])
                    }
                }
            }
        };
        let executed = plan.plan.outcomes.iter().filter(|o| o.is_ok()).count();
        let cycle_s = planner.duration(&plan.plan);
        // The placement's time is its search; the plan of the chosen one is the IK's.
        let placement_ms = (started.elapsed().as_secs_f64() * 1e3 - plan.ms).max(0.0);
        Planned {
            placement,
            choice,
            screened_pct,
            positioner,
            max_tilt,
            planner,
            plan,
            executed,
            cycle_s,
            placement_ms,
            warnings,
        }
    }

    /// Tracks `planned` (a plan of `cut`), fills the robot's columns of `row`, and with `keep`
    /// returns what the per-object exports need: the path in the robot frame and the motion.
    pub(crate) fn finish(
        &self,
        cut: &CutPath,
        planned: Planned<'s>,
        keep: bool,
        row: &mut Row,
    ) -> Option<RobotArtifacts> {
        let started = Instant::now();
        let settings = self.settings;
        let robot: &Robot = &settings.arm;
        let placement = planned.placement;
        row.placement_ms = Some(planned.placement_ms);
        row.placement = Some(settings.placement.as_str().into());
        row.positioner = Some(planned.positioner.as_str().into());
        row.ik = Some(settings.ik.as_str().into());
        row.transform_scale = Some(placement.scale);
        row.transform_yaw_deg = Some(placement.yaw.to_degrees());
        let translation = placement.translation();
        row.transform_tx = Some(translation.x);
        row.transform_ty = Some(translation.y);
        row.transform_tz = Some(translation.z);
        if let Some(choice) = planned.choice {
            row.placement_share_pct = Some(choice.share_pct);
            row.placement_worst_pct = Some(choice.worst_pct);
        }
        row.placement_feasible_pct = Some(planned.screened_pct);
        row.warnings.extend(planned.warnings);
        let ik = IkOptions {
            tol: settings.ik_tol,
            max_sweeps: settings.ik_max_sweeps as usize,
            ..IkOptions::default()
        };
        let home = Pose { q: robot.home, positioner: [0.0, 0.0] };
        let normal = cut.plane.normal;
        let plan_ms = planned.plan.ms;
        let tracking = track(&planned.planner, &cut.targets, planned.plan, &home, &normal, settings.ik, &ik);
        row.ik_ms = Some(planned.placement_ms + plan_ms + started.elapsed().as_secs_f64() * 1e3);
        row.dropped_loops = Some(cut.dropped_loops as u64);
        tracking.write_columns(row);
        if !keep {
            return None;
        }
        let home_tip = robot.home_pose();
        let to_canonical = placement.isometry().inverse();
        let home =
            ToolPose { tip: to_canonical * home_tip.tip, axis: home_tip.axis.map(|a| to_canonical * a) };
        let path = placed_path(&build_path(&cut.loops, &normal, &home, &path_options(settings)), &placement);
        Some(RobotArtifacts {
            arm: std::sync::Arc::clone(&settings.arm),
            placement,
            positioner: planned.positioner,
            path,
            tracking,
            cut_speed: settings.cut_speed,
            cut_accel: settings.cut_accel,
            programs: settings.programs,
        })
    }
}

/// The needle options of the settings.
fn path_options(settings: &RobotSettings) -> PathOptions {
    PathOptions { spacing: settings.spacing, ..PathOptions::default() }
}

/// [`RobotObject::cut_path`] for the object sized and centred as `fixed` says.
fn cut_path(
    fixed: &Placement,
    settings: &RobotSettings,
    plane: &Plane,
    loops: &[CutLoop],
) -> Result<CutPath, EvalError> {
    let loops = fixed.canonical_loops(loops);
    check_target_count(&loops, settings.spacing).map_err(EvalError::Path)?;
    // The canonical frame keeps the file's axes, so the plane normal is the same in it.
    let start = ToolPose { tip: Point3::origin(), axis: None };
    let probe = build_path(&loops, &plane.normal, &start, &path_options(settings));
    Ok(CutPath { plane: *plane, loops, targets: probe.cut_targets(), dropped_loops: probe.dropped_loops })
}

/// A ranked placement is planned when the targets feasible there exceed what the best plan so far
/// executes by more than this share of all targets, %: a plan executes only feasible targets, and
/// a point more is worth a plan (0 would plan 30 % more on `objects/` for +0.05 points pooled).
const PLAN_PROMISE_PCT: f64 = 1.0;

/// Of the `ranked` placements (most robust first), the one whose plan executes the most, the more
/// robust of equals; a placement that cannot beat the best plan so far by [`PLAN_PROMISE_PCT`] is
/// not planned, so an object whose first plan executes what was feasible there is planned once.
fn executed_best<P>(
    ranked: &[PlacementChoice],
    plan_at: impl Fn(&Placement) -> (P, TimedPlan),
) -> Option<(PlacementChoice, P, TimedPlan)> {
    let executed = |plan: &TimedPlan| plan.plan.outcomes.iter().filter(|o| o.is_ok()).count();
    let mut best: Option<(PlacementChoice, P, TimedPlan)> = None;
    for choice in ranked {
        let promise = |b: &TimedPlan| executed(b) as f64 + PLAN_PROMISE_PCT / 100.0 * choice.targets as f64;
        if best.as_ref().is_some_and(|b| choice.feasible as f64 <= promise(&b.2)) {
            continue;
        }
        let (planner, plan) = plan_at(&choice.placement);
        if best.as_ref().is_none_or(|b| executed(&plan) > executed(&b.2)) {
            best = Some((*choice, planner, plan));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::cell::{TILT_TURN, TURNTABLE};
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
        let ranked = [choice(0.30, 99), choice(0.31, 97), choice(0.32, 95)];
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
        // The first falls 43 points short; the second executes 96, which the third (95 feasible)
        // cannot beat by a point: it is not planned.
        let first_short = |x: f64| if x < 0.305 { 56 } else { 96 };
        assert_eq!(run(&first_short), (0.31, 96));
        assert_eq!(planned.get(), 2);
        // Each could still beat the best so far: every one is planned and the one executing most
        // wins.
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
        // A less robust placement that executes more is found even when the first is close to
        // what was feasible at it.
        let second_better = |x: f64| {
            if x < 0.305 {
                92
            } else if x < 0.315 {
                97
            } else {
                90
            }
        };
        assert_eq!(run(&second_better), (0.31, 97));
        assert_eq!(planned.get(), 2);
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

    #[test]
    fn a_setting_contains_every_narrower_choice_widest_first() {
        let straight = narrower_choices(Positioner::None, 0.0);
        assert_eq!(straight, vec![(Positioner::None, 0.0)]);
        let cone = narrower_choices(Positioner::None, 0.3);
        assert_eq!(cone, vec![(Positioner::None, 0.3), (Positioner::None, 0.0)]);
        let table = narrower_choices(TURNTABLE, 0.0);
        assert_eq!(table, vec![(TURNTABLE, 0.0), (Positioner::None, 0.0)]);
        let wide = narrower_choices(TILT_TURN, 0.3);
        assert_eq!(wide.len(), 6);
        assert_eq!(wide[0], (TILT_TURN, 0.3));
        assert!(wide.contains(&(TURNTABLE, 0.0)) && wide.contains(&(Positioner::None, 0.3)));
    }
}
