//! Building the executed motion from the chosen poses: along the cut where consecutive poses
//! join directly; otherwise back along the slit to a clear retract, out along the needle, a
//! travel outside the object (direct, lifted, over home, or over a staging pose), and a plunge.
//! Every move is swept before it is taken; a target with no clear way in is skipped with the
//! reason of the first hit.

use nalgebra::Vector3;

use super::{Candidate, CutTarget, Plan, Planner, Pose, Waypoint, WaypointKind};
use crate::robot::ccd::restart_seed;
use crate::robot::dh::Joints;
use crate::robot::feasibility::Infeasible;

/// Candidates tried per target when the programme's pick finds no way in: the pick and the
/// nearest others. More rarely help and each costs swept moves.
const FALLBACK_CANDIDATES: usize = 3;

/// Staging poses tried between two arm configurations when no simpler route is clear.
const STAGING_POSES: usize = 24;

impl Planner<'_> {
    /// The feasible pose of the same branch on the needle axis `distance` behind the tip, and
    /// that the move between the two is clear.
    fn retract(&self, target: &CutTarget, c: &Candidate) -> Result<Pose, Infeasible> {
        let (tip, axis) = self.aim_at(target, &c.direction, c.angle);
        let mut first = None;
        // The full clearance, else a third of it: near a joint limit the shorter way out may exist.
        for distance in [self.options.clearance, self.options.clearance / 3.0] {
            let attempt = self.pose(&(tip - axis * distance), &axis, c.branch, c.angle).and_then(|q| {
                let pose = Pose { q, table: c.pose.table };
                self.sweep(&c.pose, &pose).map_or(Ok(pose), Err)
            });
            match attempt {
                Ok(pose) => return Ok(pose),
                Err(reason) => {
                    first.get_or_insert(reason);
                }
            }
        }
        Err(first.unwrap_or(Infeasible::Reach))
    }

    /// A pose lifted from `from` (a retract pose of `target`) by `lift` along `direction`.
    /// The first of these away from the object with a feasible pose and a clear move from the
    /// retract pose: lifted by `lift` along `direction`, straight up, or further back along the
    /// needle.
    fn lifted(&self, target: &CutTarget, c: &Candidate, direction: &Vector3<f64>) -> Option<Pose> {
        let (tip, axis) = self.aim_at(target, &c.direction, c.angle);
        let out = tip - axis * self.options.clearance;
        let lift = self.options.lift;
        let retract = self.pose(&out, &axis, c.branch, c.angle).ok().map(|q| Pose { q, table: c.pose.table });
        [direction * lift, Vector3::z() * lift, -axis * lift].iter().find_map(|away| {
            let q = self.pose(&(out + away), &axis, c.branch, c.angle).ok()?;
            let pose = Pose { q, table: c.pose.table };
            match retract {
                Some(r) if self.sweep(&r, &pose).is_some() => None,
                _ => Some(pose),
            }
        })
    }

    /// Moves from `from` (outside the object) to `to` (outside): directly, else over the lifted
    /// poses, else over home; the waypoints after `from`, or the first hit of the direct move.
    fn travel(
        &self,
        from: &Waypoint,
        from_lift: Option<Pose>,
        to: &Waypoint,
        to_lift: Option<Pose>,
        home: &Joints,
    ) -> Result<Vec<Waypoint>, Infeasible> {
        // The table turns only while the arm holds still.
        let hold = |w: &Waypoint, table: f64| Waypoint { pose: Pose { table, ..w.pose }, ..*w };
        let route = |stops: &[Waypoint]| -> Vec<Waypoint> {
            let mut out: Vec<Waypoint> = Vec::new();
            let mut at = *from;
            for w in stops {
                if w.pose.table != at.pose.table {
                    let held = hold(&at, w.pose.table);
                    out.push(held);
                    at = held;
                }
                if w.pose != at.pose {
                    out.push(*w);
                }
                at = *w;
            }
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
        let home_stop = Waypoint {
            pose: Pose { q: *home, table: from.pose.table },
            kind: WaypointKind::Home,
            target: None,
            branch: None,
        };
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
        let (start, end) = (up_from.unwrap_or(*from), up_to.unwrap_or(*to));
        for k in 0..STAGING_POSES {
            let q = restart_seed(self.robot(), k, &from.pose.q);
            let stage = Waypoint {
                pose: Pose { q, table: from.pose.table },
                kind: WaypointKind::Lift,
                target: None,
                branch: None,
            };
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

    /// The first hit along `from → steps[0] → steps[1] …`.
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

    /// The way out of the material at the end of a continuous `run` of cut poses (each with its
    /// waypoint index): back along the cut to the last pose whose retract is clear, then out. The
    /// first pose of a run was entered by a plunge, so its way out always exists.
    fn exit(&self, targets: &[CutTarget], run: &[(usize, Candidate)], entry: &Waypoint) -> Vec<Waypoint> {
        let mut back = Vec::new();
        for (k, &(i, c)) in run.iter().enumerate().rev() {
            if k == 0 {
                back.push(*entry);
                return back;
            }
            if let Ok(out) = self.retract(&targets[i], &c) {
                back.push(Waypoint {
                    pose: out,
                    kind: WaypointKind::Retract,
                    target: Some(i),
                    branch: Some(c.branch),
                });
                return back;
            }
            // Back along the slit already cut, to the pose before.
            let (j, pc) = run[k - 1];
            back.push(Waypoint {
                pose: pc.pose,
                kind: WaypointKind::Back,
                target: Some(j),
                branch: Some(pc.branch),
            });
        }
        back.push(*entry);
        back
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
        let home_waypoint = Waypoint {
            pose: Pose { q: *home, table: 0.0 },
            kind: WaypointKind::Home,
            target: None,
            branch: None,
        };
        let mut waypoints = vec![home_waypoint];
        let mut outcomes: Vec<Result<usize, Infeasible>> = vec![Err(Infeasible::Reach); targets.len()];
        let lift_dir = |angle: usize| -> Vector3<f64> {
            let n = self.cell.isometry(self.angles[angle]) * lift_normal;
            // Up and along the normal: over the object's top for every cut plane.
            (n + Vector3::z()).try_normalize(1e-9).unwrap_or_else(Vector3::z)
        };
        // The continuous run of cut poses the needle is in, and the retract pose it entered by.
        let mut run: Vec<(usize, Candidate)> = Vec::new();
        let mut entry: Option<Waypoint> = None;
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
            let cut_of = |c: &Candidate| Waypoint {
                pose: c.pose,
                kind: WaypointKind::Cut,
                target: Some(i),
                branch: Some(c.branch),
            };
            // On along the cut, when a candidate continues the run.
            if let Some(&(j, pc)) = run.last() {
                let adjacent = j + 1 == i && targets[j].loop_id == target.loop_id;
                let next = options
                    .iter()
                    .filter(|c| adjacent && pc.branch == c.branch && pc.angle == c.angle)
                    .find(|c| self.sweep(&pc.pose, &c.pose).is_none());
                if let Some(c) = next {
                    outcomes[i] = Ok(waypoints.len());
                    waypoints.push(cut_of(c));
                    run.push((i, *c));
                    continue;
                }
            }
            // Reconnect: out of the material (if in it), travel outside, plunge.
            let (way_out, from_lift) = match (run.last(), entry) {
                (Some(&(j, pc)), Some(entry)) => {
                    let out = self.exit(targets, &run, &entry);
                    let last = out.last().copied().unwrap_or(entry);
                    let (k, kc) = last
                        .target
                        .map_or((j, pc), |t| run.iter().copied().find(|(r, _)| *r == t).unwrap_or((j, pc)));
                    (out, self.lifted(&targets[k], &kc, &lift_dir(kc.angle)))
                }
                _ => (Vec::new(), Some(waypoints.last().expect("home is first").pose)),
            };
            let from = way_out.last().copied().unwrap_or(*waypoints.last().expect("home is first"));
            let mut first_reason = None;
            for c in options.iter().take(FALLBACK_CANDIDATES) {
                let attempt = self.retract(target, c).and_then(|p| {
                    let plunge_from = Waypoint {
                        pose: p,
                        kind: WaypointKind::Retract,
                        target: Some(i),
                        branch: Some(c.branch),
                    };
                    let to_lift = self.lifted(target, c, &lift_dir(c.angle));
                    self.travel(&from, from_lift, &plunge_from, to_lift, home)
                        .map(|route| (plunge_from, route))
                });
                match attempt {
                    Ok((plunge_from, route)) => {
                        waypoints.extend(way_out.iter().copied());
                        waypoints.extend(route);
                        outcomes[i] = Ok(waypoints.len());
                        waypoints.push(cut_of(c));
                        run = vec![(i, *c)];
                        entry = Some(plunge_from);
                        first_reason = None;
                        break;
                    }
                    Err(reason) => {
                        first_reason.get_or_insert(reason);
                    }
                }
            }
            if let Some(reason) = first_reason {
                outcomes[i] = Err(reason);
            }
        }
        // Out and home.
        if let (Some(&(j, pc)), Some(entry)) = (run.last(), entry) {
            let out = self.exit(targets, &run, &entry);
            let last = out.last().copied().unwrap_or(entry);
            let (k, kc) = last
                .target
                .map_or((j, pc), |t| run.iter().copied().find(|(r, _)| *r == t).unwrap_or((j, pc)));
            waypoints.extend(out);
            let from = *waypoints.last().expect("home is first");
            let home_end = Waypoint { pose: Pose { q: *home, table: from.pose.table }, ..home_waypoint };
            let from_lift = self.lifted(&targets[k], &kc, &lift_dir(kc.angle));
            if let Ok(route) = self.travel(&from, from_lift, &home_end, Some(home_end.pose), home) {
                waypoints.extend(route);
            }
        }
        Plan { waypoints, outcomes }
    }
}
