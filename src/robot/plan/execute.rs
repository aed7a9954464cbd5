//! Building the executed motion from the chosen poses: a straight cut ([`super::linear`]) where
//! consecutive targets of a loop join on one branch; otherwise back along the slit to a clear
//! retract, straight out along the needle, a travel outside the object in joint space (direct,
//! lifted, over home, or over a staging pose), and a straight plunge. Every move is checked before
//! it is taken. A target feasible in itself with no clear way in is skipped as `access`, naming
//! what blocked the way. The plan always ends at home: when no way home is clear from the end of
//! the last cut, the motion goes back the way it came to the latest pose that has one.

use nalgebra::Vector3;

use super::{Candidate, CutTarget, Line, LinearMove, Plan, Planner, Pose, Waypoint, WaypointKind};
use crate::robot::ccd::restart_seed;
use crate::robot::cell::PositionerAngles;
use crate::robot::dh::Joints;
use crate::robot::feasibility::Infeasible;

/// Candidates tried per target when the programme's pick finds no way in: the pick and the
/// nearest others. More rarely help and each costs swept moves.
const FALLBACK_CANDIDATES: usize = 3;

/// Staging poses tried between two arm configurations when no simpler route is clear.
const STAGING_POSES: usize = 24;

/// Shares of the clearance tried for a retract, longest first: near a joint limit or the wrist
/// singularity a shorter way out may exist where the full one does not.
const RETRACT_SHARES: [f64; 3] = [1.0, 1.0 / 3.0, 1.0 / 10.0];

/// Shares of the clearance tried for the plunge when no way in is clear from the usual retract:
/// with the needle in the cut plane it may slide in along its slit from farther out.
const THROUGH_SHARES: [f64; 2] = [2.5, 4.0];

/// The motion as it is built: waypoints and the straight moves they name.
#[derive(Default)]
struct Motion {
    waypoints: Vec<Waypoint>,
    lines: Vec<LinearMove>,
}

impl Motion {
    /// Appends `w`, reached by `line` (a straight move) or else by a joint move; its index.
    fn push(&mut self, mut w: Waypoint, line: Option<LinearMove>) -> usize {
        w.line = line.map(|l| {
            self.lines.push(l);
            self.lines.len() - 1
        });
        self.waypoints.push(w);
        self.waypoints.len() - 1
    }

    fn last(&self) -> Waypoint {
        *self.waypoints.last().expect("home is first")
    }

    /// The straight move that ends at waypoint `k`.
    fn line_to(&self, k: usize) -> Option<&LinearMove> {
        self.waypoints[k].line.map(|i| &self.lines[i])
    }
}

/// One cut of a continuous run: the target, its pose, and its waypoint index.
type RunStep = (usize, Candidate, usize);

impl Planner<'_> {
    /// The straight line between two cut targets with their poses.
    fn cut_line(&self, a: (&CutTarget, &Candidate), b: (&CutTarget, &Candidate)) -> Line {
        let (from, from_axis) = self.aim_at(a.0, &a.1.direction, a.1.angle);
        let (to, to_axis) = self.aim_at(b.0, &b.1.direction, b.1.angle);
        let (from_goal, to_goal) = (self.target_at(a.0, a.1.angle).1, self.target_at(b.0, b.1.angle).1);
        Line { from, to, from_axis, to_axis, from_goal, to_goal }
    }

    /// The feasible pose of the same branch on the needle axis behind the tip, the first of
    /// `shares` of the clearance that has one, and the straight move out to it.
    fn retract(
        &self,
        target: &CutTarget,
        c: &Candidate,
        shares: &[f64],
    ) -> Result<(Pose, LinearMove), Infeasible> {
        let (tip, axis) = self.aim_at(target, &c.direction, c.angle);
        let goal = self.target_at(target, c.angle).1;
        let mut first = None;
        for &share in shares {
            let out = tip - axis * (self.options.clearance * share);
            let attempt = self.pose(&out, &axis, c.branch, c.angle).and_then(|q| {
                let pose = Pose { q, positioner: c.pose.positioner };
                let line = Line {
                    from: tip,
                    to: out,
                    from_axis: axis,
                    to_axis: axis,
                    from_goal: goal,
                    to_goal: goal,
                };
                self.linear_move(&line, &c.pose, &pose, c.branch).map(|m| (pose, m))
            });
            match attempt {
                Ok(found) => return Ok(found),
                Err(reason) => {
                    first.get_or_insert(reason);
                }
            }
        }
        Err(first.unwrap_or(Infeasible::Reach))
    }

    /// A pose lifted from the retract pose of `target` (candidate `c`), away from the object with
    /// a feasible pose and a clear move from the retract pose: by `lift` along `direction`,
    /// straight up, or further back along the needle.
    fn lifted(&self, target: &CutTarget, c: &Candidate, direction: &Vector3<f64>) -> Option<Pose> {
        let (tip, axis) = self.aim_at(target, &c.direction, c.angle);
        let out = tip - axis * self.options.clearance;
        let lift = self.options.lift;
        let retract =
            self.pose(&out, &axis, c.branch, c.angle).ok().map(|q| Pose { q, positioner: c.pose.positioner });
        [direction * lift, Vector3::z() * lift, -axis * lift].iter().find_map(|away| {
            let q = self.pose(&(out + away), &axis, c.branch, c.angle).ok()?;
            let pose = Pose { q, positioner: c.pose.positioner };
            match retract {
                Some(r) if self.sweep(&r, &pose).is_some() => None,
                _ => Some(pose),
            }
        })
    }

    /// Moves from `from` (outside the object) to `to` (outside): directly, else over the lifted
    /// poses, else over home, else (with `staging`) over one of the staging poses; the waypoints
    /// after `from`, or the first hit of the direct move.
    fn travel(
        &self,
        from: &Waypoint,
        from_lift: Option<Pose>,
        to: &Waypoint,
        to_lift: Option<Pose>,
        home: &Joints,
        staging: bool,
    ) -> Result<Vec<Waypoint>, Infeasible> {
        // The positioner moves only while the arm holds still.
        let hold = |w: &Waypoint, positioner: PositionerAngles| Waypoint {
            pose: Pose { positioner, ..w.pose },
            ..*w
        };
        let route = |stops: &[Waypoint]| -> Vec<Waypoint> {
            let mut out: Vec<Waypoint> = Vec::new();
            let mut at = *from;
            for w in stops {
                if w.pose.positioner != at.pose.positioner {
                    let held = hold(&at, w.pose.positioner);
                    out.push(held);
                    at = held;
                }
                if w.pose != at.pose {
                    out.push(*w);
                }
                at = *w;
            }
            // Joint moves only: none of these waypoints is reached by a straight move.
            out.iter_mut().for_each(|w| (w.line, w.split) = (None, None));
            out
        };
        let direct = route(&[*to]);
        let first_hit = self.chain_hit(from, &direct);
        if first_hit.is_none() {
            return Ok(direct);
        }
        let lift = |pose: Option<Pose>, w: &Waypoint| {
            pose.map(|p| Waypoint { pose: p, kind: WaypointKind::Lift, ..*w })
        };
        let (up_from, up_to) = (lift(from_lift, from), lift(to_lift, to));
        let home_stop = Waypoint::joint(
            Pose { q: *home, positioner: from.pose.positioner },
            WaypointKind::Home,
            None,
            None,
        );
        let mut tries: Vec<Vec<Waypoint>> = Vec::new();
        if let (Some(a), Some(b)) = (up_from, up_to) {
            tries.push(vec![a, b, *to]);
        }
        let mut over_home: Vec<Waypoint> = up_from.into_iter().collect();
        over_home.push(home_stop);
        over_home.extend(up_to);
        over_home.push(*to);
        tries.push(over_home);
        for stops in tries {
            let steps = route(&stops);
            if self.chain_hit(from, &steps).is_none() {
                return Ok(steps);
            }
        }
        // A change of arm configuration can sweep the arm through the object whichever way it
        // starts: try one staging pose in between, from a fixed spread over the joint space.
        if !staging {
            return Err(first_hit.unwrap_or(Infeasible::Reach));
        }
        let (start, end) = (up_from.unwrap_or(*from), up_to.unwrap_or(*to));
        for k in 0..STAGING_POSES {
            let q = restart_seed(self.robot(), k, &from.pose.q);
            let stage =
                Waypoint::joint(Pose { q, positioner: from.pose.positioner }, WaypointKind::Lift, None, None);
            if self.pose_collides(&stage.pose) {
                continue;
            }
            let mut stops = Vec::new();
            if start.pose != from.pose {
                stops.push(start);
            }
            stops.push(stage);
            if end.pose != to.pose {
                stops.push(end);
            }
            stops.push(*to);
            let steps = route(&stops);
            if self.chain_hit(from, &steps).is_none() {
                return Ok(steps);
            }
        }
        Err(first_hit.unwrap_or(Infeasible::Reach))
    }

    /// The first hit along `from → steps[0] → steps[1] …` (joint moves).
    fn chain_hit(&self, from: &Waypoint, steps: &[Waypoint]) -> Option<Infeasible> {
        let mut at = from.pose;
        for w in steps {
            if let Some(hit) = self.sweep(&at, &w.pose) {
                return Some(hit);
            }
            at = w.pose;
        }
        None
    }

    /// The way out of the material at the end of a continuous `run` of cuts: back along the cut
    /// to the last pose whose retract is clear, then out; the waypoints with the straight moves
    /// that reach them. The first cut of a run was entered by a plunge from `entry`, so the way
    /// out always exists: the plunge backwards.
    fn exit(
        &self,
        targets: &[CutTarget],
        run: &[RunStep],
        entry: &Waypoint,
        motion: &Motion,
    ) -> Vec<(Waypoint, LinearMove)> {
        let mut back = Vec::new();
        for (k, &(i, c, w)) in run.iter().enumerate().rev() {
            let arrived = motion.line_to(w).expect("cuts are reached by straight moves");
            if k == 0 {
                back.push((*entry, arrived.reversed()));
                return back;
            }
            if let Ok((out, line)) = self.retract(&targets[i], &c, &RETRACT_SHARES) {
                back.push((Waypoint::joint(out, WaypointKind::Retract, Some(i), Some(c.branch)), line));
                return back;
            }
            // Back along the slit already cut, to the pose before.
            let (j, pc, _) = run[k - 1];
            back.push((
                Waypoint::joint(pc.pose, WaypointKind::Back, Some(j), Some(pc.branch)),
                arrived.reversed(),
            ));
        }
        back
    }

    /// The way out of `run` (if the needle is in the material) and a pose to lift to from its end.
    fn leave(
        &self,
        targets: &[CutTarget],
        run: &[RunStep],
        entry: Option<Waypoint>,
        motion: &Motion,
        lift_normal: &Vector3<f64>,
    ) -> (Vec<(Waypoint, LinearMove)>, Option<Pose>) {
        let (Some(&(j, pc, _)), Some(entry)) = (run.last(), entry) else {
            return (Vec::new(), Some(motion.last().pose));
        };
        let out = self.exit(targets, run, &entry, motion);
        let last = out.last().map_or(entry, |(w, _)| *w);
        let (k, kc) = last
            .target
            .and_then(|t| run.iter().find(|(r, _, _)| *r == t).map(|&(r, c, _)| (r, c)))
            .unwrap_or((j, pc));
        (out, self.lifted(&targets[k], &kc, &self.lift_direction(lift_normal, kc.angle)))
    }

    /// Up and along the cut plane's normal (`lift_normal`, canonical frame) at table angle index
    /// `angle`: over the object's top for every cut plane.
    fn lift_direction(&self, lift_normal: &Vector3<f64>, angle: usize) -> Vector3<f64> {
        let n = self.isometry(&self.angles[angle]) * lift_normal;
        (n + Vector3::z()).try_normalize(1e-9).unwrap_or_else(Vector3::z)
    }

    /// The whole plan for `targets` (in path order, loops contiguous), from `home` back to it.
    /// `lift_normal` is the cutting plane's normal in the canonical frame. `chosen` holds the pose
    /// to execute per target (from [`Planner::choose`], or CCD's answers), or why it is skipped.
    pub(crate) fn execute(
        &self,
        targets: &[CutTarget],
        chosen: &[Result<Vec<Candidate>, Infeasible>],
        home: &Joints,
        lift_normal: &Vector3<f64>,
    ) -> Plan {
        let home_waypoint =
            Waypoint::joint(Pose { q: *home, positioner: [0.0, 0.0] }, WaypointKind::Home, None, None);
        let mut motion = Motion::default();
        motion.push(home_waypoint, None);
        let mut outcomes: Vec<Result<usize, Infeasible>> = vec![Err(Infeasible::Reach); targets.len()];
        // The continuous run of cuts the needle is in, and the retract pose it entered by.
        let mut run: Vec<RunStep> = Vec::new();
        let mut entry: Option<Waypoint> = None;
        // The pose from which the last target tried found no way in.
        let mut blocked_from: Option<Pose> = None;
        for (i, choice) in chosen.iter().enumerate() {
            let options = match choice {
                Ok(options) if !options.is_empty() => options,
                Ok(_) => continue,
                Err(reason) => {
                    outcomes[i] = Err(*reason);
                    continue;
                }
            };
            let target = &targets[i];
            let cut_of = |c: &Candidate, split: Option<Infeasible>| Waypoint {
                split,
                ..Waypoint::joint(c.pose, WaypointKind::Cut, Some(i), Some(c.branch))
            };
            // On along the cut, straight, when a candidate continues the run on its branch.
            let mut split = None;
            if let Some(&(j, pc, _)) = run.last() {
                if j + 1 == i && targets[j].loop_id == target.loop_id {
                    let mut first_failure = None;
                    let next =
                        options.iter().filter(|c| pc.branch == c.branch && pc.angle == c.angle).find_map(
                            |c| match self.linear_move(
                                &self.cut_line((&targets[j], &pc), (target, c)),
                                &pc.pose,
                                &c.pose,
                                c.branch,
                            ) {
                                Ok(line) => Some((c, line)),
                                Err(reason) => {
                                    first_failure.get_or_insert(reason);
                                    None
                                }
                            },
                        );
                    if let Some((c, line)) = next {
                        let w = motion.push(cut_of(c, None), Some(line));
                        outcomes[i] = Ok(w);
                        run.push((i, *c, w));
                        continue;
                    }
                    // No pose on the run's branch and positioner setting: the plan changes branch here.
                    split = Some(first_failure.unwrap_or(Infeasible::Branch));
                }
            }
            // Reconnect: out of the material (if in it), travel outside, plunge.
            let (way_out, from_lift) = self.leave(targets, &run, entry, &motion, lift_normal);
            let from = way_out.last().map_or_else(|| motion.last(), |(w, _)| *w);
            // After a target with no way in from here, its neighbours get the cheaper search only
            // (no staging poses, no fallback candidates): tried for every one of them, these were
            // most of a plan's time and rarely found a way the first target's search had not.
            let staging = blocked_from != Some(from.pose);
            let mut first_reason = None;
            // In a blocked streak only the programme's pick is tried.
            for c in options.iter().take(if staging { FALLBACK_CANDIDATES } else { 1 }) {
                let way_in = |shares: &[f64]| {
                    self.retract(target, c, shares).and_then(|(p, out)| {
                        let plunge_from = Waypoint::joint(p, WaypointKind::Retract, Some(i), Some(c.branch));
                        let to_lift = self.lifted(target, c, &self.lift_direction(lift_normal, c.angle));
                        self.travel(&from, from_lift, &plunge_from, to_lift, home, staging)
                            .map(|route| (plunge_from, route, out.reversed()))
                    })
                };
                // A needle lying in the cut plane may enter through material along its slit: from
                // farther out, a way in may exist where none does from the usual retract.
                let attempt =
                    way_in(&RETRACT_SHARES).or_else(|first| way_in(&THROUGH_SHARES).map_err(|_| first));
                match attempt {
                    Ok((plunge_from, route, plunge)) => {
                        for (w, line) in &way_out {
                            motion.push(*w, Some(line.clone()));
                        }
                        for w in route {
                            motion.push(w, None);
                        }
                        let w = motion.push(cut_of(c, split), Some(plunge));
                        outcomes[i] = Ok(w);
                        run = vec![(i, *c, w)];
                        entry = Some(plunge_from);
                        blocked_from = None;
                        first_reason = None;
                        break;
                    }
                    Err(reason) => {
                        first_reason.get_or_insert(reason);
                    }
                }
            }
            if let Some(reason) = first_reason {
                outcomes[i] = Err(reason.on_the_way());
                blocked_from = Some(from.pose);
            }
        }
        // Out and home.
        let (way_out, from_lift) = self.leave(targets, &run, entry, &motion, lift_normal);
        for (w, line) in way_out {
            motion.push(w, Some(line));
        }
        self.go_home(&mut motion, from_lift, home);
        Plan { waypoints: motion.waypoints, outcomes, lines: motion.lines }
    }

    /// Ends `motion` at home: from its last pose, or else back the way it came (every move
    /// reversed, each checked when it was made) to the latest earlier pose outside the material
    /// with a clear way home, and home from there. The start is home, so a way always exists.
    fn go_home(&self, motion: &mut Motion, from_lift: Option<Pose>, home: &Joints) {
        let end = motion.waypoints.len() - 1;
        let outside =
            |w: &Waypoint| matches!(w.kind, WaypointKind::Home | WaypointKind::Retract | WaypointKind::Lift);
        let starts = std::iter::once(end).chain((0..end).rev().filter(|&k| outside(&motion.waypoints[k])));
        for k in starts {
            let from = motion.waypoints[k];
            let home_end = Waypoint::joint(
                Pose { q: *home, positioner: from.pose.positioner },
                WaypointKind::Home,
                None,
                None,
            );
            // Home needs no lift of its own (a lifted home would end the plan on a `lift`); the
            // staging poses only from the end, where the plan is.
            let (lift, staging) = if k == end { (from_lift, true) } else { (None, false) };
            let Ok(route) = self.travel(&from, lift, &home_end, None, home, staging) else { continue };
            for m in (k..end).rev() {
                let back = motion.line_to(m + 1).map(LinearMove::reversed);
                let w = motion.waypoints[m];
                motion.push(Waypoint { kind: WaypointKind::Return, split: None, ..w }, back);
            }
            for w in route {
                motion.push(w, None);
            }
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Point3;

    use super::*;
    use crate::robot::cell::{Cell, Positioner};
    use crate::robot::collision::tests::box_mesh;
    use crate::robot::plan::PlanOptions;
    use crate::robot::{Collider, Robot};

    /// A small cube far behind the robot: nothing in front of it to touch.
    fn far_cube() -> Collider {
        let (v, t) = box_mesh(Point3::origin(), Vector3::repeat(0.01));
        Collider::new(&v, &t).expect("closed cube")
    }

    #[test]
    fn a_target_feasible_in_itself_is_skipped_only_for_access() {
        // Targets whose chosen pose bends the wrist to 118–120° (q5's limit is 120°): retracting
        // along the needle bends it further. Such a target was skipped as `range:q5`, though its
        // own pose is in range and touches nothing: now it is cut over a shorter retract, or
        // skipped as `access`.
        let robot = Robot::default();
        let solid = far_cube();
        let cell = Cell {
            robot: &robot,
            solid: &solid,
            centre: Point3::new(-0.6, 0.0, 0.3),
            yaw: 0.0,
            positioner: Positioner::None,
        };
        let to_cell = cell.isometry(&[0.0, 0.0]).inverse();
        let planner = Planner::new(cell, PlanOptions::default());
        let (mut bent, mut cut, mut access) = (0, 0, 0);
        let mut rng = crate::rng::SplitMix64::new(5);
        for _ in 0..5_000 {
            let tip = Point3::new(rng.range(0.15, 0.5), rng.range(-0.3, 0.3), rng.range(0.05, 0.6));
            let d = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let Some(d) = d.try_normalize(1e-9) else { continue };
            let target = CutTarget { position: to_cell * tip, direction: to_cell * d, loop_id: 0 };
            let Ok(found) = planner.candidates(&target) else { continue };
            if !found.iter().all(|c| c.pose.q[4].abs() > 118f64.to_radians()) {
                continue;
            }
            bent += 1;
            let plan = planner.plan(&[target], &Robot::default().home, &Vector3::z());
            match plan.outcomes[0] {
                Ok(_) => cut += 1,
                Err(Infeasible::Access(_)) => access += 1,
                Err(reason) => panic!("a target with {} feasible poses skipped as {reason}", found.len()),
            }
            assert_eq!(plan.waypoints.last().map(|w| w.kind), Some(WaypointKind::Home));
        }
        println!("{bent} targets with the wrist bent to 118–120°: {cut} cut, {access} skipped for access");
        assert!(bent >= 5, "only {bent} targets with the wrist bent to 118–120°");
    }
}
