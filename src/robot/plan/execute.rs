//! Building the executed motion from the chosen poses: a straight cut ([`super::linear`]) where
//! consecutive targets of a loop join on one branch; otherwise back along the slit to a clear
//! retract, straight out along the needle until it is wholly out of the material, a travel
//! outside the object in joint space (direct, lifted, over home, or around the object by
//! [`super::detour`]), and a straight plunge. Every move is checked before it is taken. A target
//! feasible in itself with no clear way in is skipped as `access`, naming what blocked the way.
//! The plan always ends at home: when no way home is clear from the end of the last cut, the
//! motion goes back the way it came to the latest pose that has one. The ways out along the
//! needle are [`super::retract`]'s.

use nalgebra::Vector3;

use super::{Candidate, CutTarget, Line, LinearMove, Plan, Planner, Pose, Waypoint, WaypointKind};
use crate::robot::cell::PositionerAngles;
use crate::robot::dh::Joints;
use crate::robot::feasibility::Infeasible;

/// Candidates tried per target when the programme's pick finds no way in: the pick and the
/// nearest others. More rarely help and each costs swept moves.
const FALLBACK_CANDIDATES: usize = 3;

/// Detour searches per target at most: each that finds nothing costs its whole budget.
const DETOURS_PER_TARGET: usize = 2;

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

/// A way into a cut target: the pose taken, the retract pose the plunge starts from, the route
/// there (after the way out of the run before) and the plunge.
struct WayIn {
    candidate: Candidate,
    plunge_from: Waypoint,
    route: Vec<Waypoint>,
    plunge: LinearMove,
}

impl Planner<'_> {
    /// The straight line between two cut targets with their poses.
    fn cut_line(&self, a: (&CutTarget, &Candidate), b: (&CutTarget, &Candidate)) -> Line {
        let (from, from_axis) = self.aim_at(a.0, &a.1.direction, a.1.angle);
        let (to, to_axis) = self.aim_at(b.0, &b.1.direction, b.1.angle);
        let (from_goal, to_goal) = (self.target_at(a.0, a.1.angle).1, self.target_at(b.0, b.1.angle).1);
        Line { from, to, from_axis, to_axis, from_goal, to_goal }
    }

    /// A pose lifted from `retract` (on `branch` at positioner setting `angle`, the tip at the end of
    /// `line`), away from the object with a feasible pose and a clear move from `retract`: by `lift`
    /// along `direction`, straight up, or further back along the needle.
    fn lifted(
        &self,
        retract: &Pose,
        line: &Line,
        branch: usize,
        angle: usize,
        direction: &Vector3<f64>,
    ) -> Option<Pose> {
        let (out, axis) = (line.to, line.to_axis);
        let lift = self.options.lift;
        [direction * lift, Vector3::z() * lift, -axis * lift].iter().find_map(|away| {
            let q = self.pose(&(out + away), &axis, branch, angle).ok()?;
            let pose = Pose { q, positioner: retract.positioner };
            self.sweep(retract, &pose).is_none().then_some(pose)
        })
    }

    /// Moves from `from` (outside the object) to `to` (outside): directly, else over the lifted
    /// poses, else over home, else (with `detour`) around the object by [`Planner::detour`]; the
    /// waypoints after `from`, or the first hit of the direct move.
    fn travel(
        &self,
        from: &Waypoint,
        from_lift: Option<Pose>,
        to: &Waypoint,
        to_lift: Option<Pose>,
        home: &Joints,
        detour: bool,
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
        // A change of arm configuration can sweep the arm through the object whichever simple way
        // it takes (the waist swinging a folded arm past it, the wrist flipping the needle through
        // it): search the joint space around it. The positioner turns first, at `from`.
        let blocked = first_hit.unwrap_or(Infeasible::Reach);
        if !detour {
            return Err(blocked);
        }
        let positioner = to.pose.positioner;
        let via = self.detour(&from.pose.q, &to.pose.q, positioner).ok_or(blocked)?;
        let mut stops: Vec<Waypoint> = via
            .into_iter()
            .map(|q| Waypoint::joint(Pose { q, positioner }, WaypointKind::Lift, None, None))
            .collect();
        stops.push(*to);
        let steps = route(&stops);
        match self.chain_hit(from, &steps) {
            None => Ok(steps),
            Some(_) => Err(blocked),
        }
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
            if let Ok((out, line)) = self.first_retract(&targets[i], &c) {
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
        let (Some(&(_, pc, _)), Some(entry)) = (run.last(), entry) else {
            return (Vec::new(), Some(motion.last().pose));
        };
        let out = self.exit(targets, run, &entry, motion);
        // A run keeps one branch and positioner setting, its entry and exit too.
        let direction = self.lift_direction(lift_normal, pc.angle);
        let lift = out
            .last()
            .and_then(|(w, line)| self.lifted(&w.pose, &line.line, pc.branch, pc.angle, &direction));
        (out, lift)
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
        // The pose from which the last targets tried found no way in, and how many of them.
        let mut blocked: Option<(Pose, usize)> = None;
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
            // After a target with no way in from here, its neighbours get the cheap search (the
            // programme's pick, no detour) but for the full one at every doubling of the streak:
            // tried for every one of them, the full search was most of a plan's time and rarely
            // found a way the first target's search had not.
            let full = match blocked {
                Some((pose, failed)) if pose == from.pose => failed.is_power_of_two(),
                _ => true,
            };
            match self.way_in(target, i, options, &from, from_lift, full, home, lift_normal) {
                Ok(way) => {
                    for (w, line) in &way_out {
                        motion.push(*w, Some(line.clone()));
                    }
                    for w in way.route {
                        motion.push(w, None);
                    }
                    let w = motion.push(cut_of(&way.candidate, split), Some(way.plunge));
                    outcomes[i] = Ok(w);
                    run = vec![(i, way.candidate, w)];
                    entry = Some(way.plunge_from);
                    blocked = None;
                }
                Err(reason) => {
                    outcomes[i] = Err(reason.on_the_way());
                    let failed = blocked.filter(|(pose, _)| *pose == from.pose).map_or(0, |(_, n)| n);
                    blocked = Some((from.pose, failed + 1));
                }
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

    /// A way into `target` (the `i`-th; `options` its poses, the programme's pick first) from
    /// `from`, outside the object (`from_lift` a pose lifted from it): for every option (with
    /// `full` the first [`FALLBACK_CANDIDATES`], else the pick) and every retract of it, the simple
    /// routes; then, with `full`, up to [`DETOURS_PER_TARGET`] of the same around the object. Or
    /// the first reason none was clear.
    #[allow(clippy::too_many_arguments)]
    fn way_in(
        &self,
        target: &CutTarget,
        i: usize,
        options: &[Candidate],
        from: &Waypoint,
        from_lift: Option<Pose>,
        full: bool,
        home: &Joints,
        lift_normal: &Vector3<f64>,
    ) -> Result<WayIn, Infeasible> {
        let mut first_reason = None;
        let mut blocked = Vec::new();
        for c in options.iter().take(if full { FALLBACK_CANDIDATES } else { 1 }) {
            let direction = self.lift_direction(lift_normal, c.angle);
            for distance in self.retract_distances(target, c) {
                let (p, out) = match self.retract(target, c, distance) {
                    Ok(found) => found,
                    Err(reason) => {
                        first_reason.get_or_insert(reason);
                        continue;
                    }
                };
                let plunge_from = Waypoint::joint(p, WaypointKind::Retract, Some(i), Some(c.branch));
                let to_lift = self.lifted(&p, &out.line, c.branch, c.angle, &direction);
                match self.travel(from, from_lift, &plunge_from, to_lift, home, false) {
                    Ok(route) => {
                        return Ok(WayIn { candidate: *c, plunge_from, route, plunge: out.reversed() })
                    }
                    Err(reason) => {
                        first_reason.get_or_insert(reason);
                        blocked.push((*c, plunge_from, to_lift, out));
                    }
                }
            }
        }
        let detours = if full { DETOURS_PER_TARGET } else { 0 };
        for (c, plunge_from, to_lift, out) in blocked.into_iter().take(detours) {
            if let Ok(route) = self.travel(from, from_lift, &plunge_from, to_lift, home, true) {
                return Ok(WayIn { candidate: c, plunge_from, route, plunge: out.reversed() });
            }
        }
        Err(first_reason.unwrap_or(Infeasible::Reach))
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
            // detour only from the end, where the plan is.
            let (lift, detour) = if k == end { (from_lift, true) } else { (None, false) };
            let Ok(route) = self.travel(&from, lift, &home_end, None, home, detour) else { continue };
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
            solid,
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
