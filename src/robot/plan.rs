//! Planning a cut the robot can really do. Every cut target gets its feasible poses from the
//! closed form (8 branches, and with a turntable every table angle): exact needle direction, joints
//! in range, no link or needle shaft in the object. Dynamic programming along each loop picks one
//! pose per target for the least motion time, a branch or angle change costing a reconnect. The
//! motion is then built and every move is swept (no robot point moves more than 2 mm between
//! checks): adjacent targets are joined directly; otherwise the needle retracts along its axis,
//! travels outside (lifted if the direct move hits), and plunges again. A target without a
//! feasible pose, or without a clear way in and out, is skipped with one reason. Nothing is ever
//! reached by driving through the object or by giving up the direction.

use std::cell::RefCell;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rustc_hash::FxHashMap;

use super::analytic::{solve_needle, BRANCHES};
use super::ccd::restart_seed;
use super::collision::Collider;
use super::dh::{JointRange, Joints};
use super::feasibility::{
    collision_reason, pose_reason, sweep_intervals, sweep_radii, FeasibilityOptions, Infeasible,
};
use super::motion::segment_time;
use super::Robot;

/// A seventh axis: the object turns about the vertical through its placed centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Turntable {
    /// Allowed table angles, radians.
    pub(crate) range: JointRange,
    /// Table speed, rad/s.
    pub(crate) speed: f64,
    /// Angles tried per target: every `step` radians over the range.
    pub(crate) step: f64,
}

/// A rotary table for objects of a few kilograms: ±180°, 90 °/s, angles tried every 15°.
pub(crate) const TURNTABLE: Turntable = Turntable {
    range: JointRange::symmetric(std::f64::consts::PI),
    speed: std::f64::consts::FRAC_PI_2,
    step: std::f64::consts::PI / 12.0,
};

impl Turntable {
    /// The angles tried, ascending, 0 among them.
    pub(crate) fn angles(&self) -> Vec<f64> {
        let below = (-self.range.min / self.step).floor() as i64;
        let above = (self.range.max / self.step).floor() as i64;
        // A full turn's two ends are the same pose: keep one of them.
        let full = self.range.max - self.range.min >= std::f64::consts::TAU - 1e-9;
        let first = if full { -below + 1 } else { -below };
        (first..=above).map(|k| k as f64 * self.step).collect()
    }
}

/// How the plan is made.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlanOptions {
    /// What a feasible pose is.
    pub(crate) feasibility: FeasibilityOptions,
    /// Largest step of any robot point between two collision checks of a move, metres.
    pub(crate) max_step: f64,
    /// Retract distance along the needle, metres.
    pub(crate) clearance: f64,
    /// Lift along the plane normal (and then up) when a move outside the object hits it, metres.
    pub(crate) lift: f64,
    /// Extra cost of a reconnect (retract, travel, plunge) in the dynamic programme, seconds: it
    /// keeps cuts continuous unless a branch change saves more than this.
    pub(crate) reconnect_cost: f64,
    /// `Some` with a turntable.
    pub(crate) turntable: Option<Turntable>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            feasibility: FeasibilityOptions::default(),
            max_step: 0.002,
            clearance: crate::path::DEFAULT_CLEARANCE,
            lift: crate::path::DEFAULT_LIFT,
            reconnect_cost: 1.0,
            turntable: None,
        }
    }
}

/// The object in the cell: a solid built in its canonical frame, placed at `centre` turned by
/// `yaw`; a turntable adds its angle to `yaw`.
#[derive(Debug, Clone)]
pub(crate) struct Cell<'a> {
    /// The arm.
    pub(crate) robot: &'a Robot,
    /// The object's solid, canonical frame.
    pub(crate) solid: &'a Collider,
    /// The placed centroid, robot frame: the table axis passes through it.
    pub(crate) centre: Point3<f64>,
    /// Turn of the object about the vertical at table angle 0, radians.
    pub(crate) yaw: f64,
}

impl Cell<'_> {
    /// Canonical frame → robot frame at table angle `table`.
    pub(crate) fn isometry(&self, table: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.centre.coords),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw + table),
        )
    }
}

/// One cut target in the object's canonical frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CutTarget {
    /// Tip position, canonical frame.
    pub(crate) position: Point3<f64>,
    /// Needle direction into the material, unit, canonical frame.
    pub(crate) direction: Vector3<f64>,
    /// Which loop of the path it lies on.
    pub(crate) loop_id: usize,
}

/// The arm's joints and the table's angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    /// Arm joints, radians.
    pub(crate) q: Joints,
    /// Table angle, radians (0 without a turntable).
    pub(crate) table: f64,
}

/// What the robot does at a waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum WaypointKind {
    /// The home pose, first and last.
    Home,
    /// On a cut target, needle in the material.
    Cut,
    /// Outside, on the needle axis of a target: before a plunge or after a retract.
    Retract,
    /// Lifted away from the object for a move outside it.
    Lift,
    /// Back along the slit already cut, on the way to a clear retract.
    Back,
}

impl WaypointKind {
    /// Lower-case name used in the CSV files.
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Self::Home => "home",
            Self::Cut => "cut",
            Self::Retract => "retract",
            Self::Lift => "lift",
            Self::Back => "back",
        }
    }
}

/// One pose of the executed motion; the robot moves between consecutive waypoints by joint-space
/// interpolation (the table turns while the arm holds still).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Waypoint {
    /// Where the arm and the table are.
    pub(crate) pose: Pose,
    /// What the robot does there.
    pub(crate) kind: WaypointKind,
    /// The cut target this waypoint belongs to.
    pub(crate) target: Option<usize>,
    /// IK branch of the arm pose (see `analytic`); `None` at home.
    pub(crate) branch: Option<usize>,
}

/// The executed motion and what became of every cut target.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Plan {
    /// In execution order, from home to home.
    pub(crate) waypoints: Vec<Waypoint>,
    /// Per cut target: `Ok(waypoint index)` where it is cut, or why it is skipped.
    pub(crate) outcomes: Vec<Result<usize, Infeasible>>,
}

/// A feasible pose of one target: branch, table angle index and pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Candidate {
    /// IK branch.
    pub(crate) branch: usize,
    /// Index into the table angles.
    pub(crate) angle: usize,
    /// Needle direction, canonical frame: the target's, or one tilted inside the allowed cone.
    pub(crate) direction: Vector3<f64>,
    /// The pose.
    pub(crate) pose: Pose,
}

/// A sample by the bit patterns of its joints and table angle.
type SampleKey = ([u64; 6], u64);

/// Least cost of a plan ending at a candidate, and the (target, candidate) it came from.
type Step = (f64, Option<(usize, usize)>);

/// Everything the planner reuses: placed solids per table angle and the sweep radii.
pub(crate) struct Planner<'a> {
    cell: Cell<'a>,
    options: PlanOptions,
    angles: Vec<f64>,
    solids: Vec<Collider>,
    radii: Joints,
    /// Collision answers by joints and table angle (bit patterns), see [`Planner::check`].
    memo: RefCell<FxHashMap<SampleKey, Option<Infeasible>>>,
}

/// `0..=n` in coarse-to-fine order: both ends, then the midpoints of ever finer halvings. Each
/// index comes exactly once.
fn coarse_to_fine(n: usize) -> impl Iterator<Item = usize> {
    let mut seen = vec![false; n + 1];
    let mut order = Vec::with_capacity(n + 1);
    let mut push = |k: usize, order: &mut Vec<usize>| {
        if !seen[k] {
            seen[k] = true;
            order.push(k);
        }
    };
    push(0, &mut order);
    push(n, &mut order);
    let mut step = n.next_power_of_two();
    while step > 1 {
        let half = step / 2;
        let mut k = half;
        while k < n {
            push(k, &mut order);
            k += step;
        }
        step = half;
    }
    order.into_iter()
}

/// Candidates tried per target when the programme's pick finds no way in: the pick and the
/// nearest others. More rarely help and each costs swept moves.
const FALLBACK_CANDIDATES: usize = 3;

/// Staging poses tried between two arm configurations when no simpler route is clear.
const STAGING_POSES: usize = 24;

/// Azimuths per ring of tilted needle directions tried inside the allowed cone.
const CONE_AZIMUTHS: usize = 8;

/// The reason that says the most about a target none of whose poses works: a collision means
/// reach and range were fine for that pose, so it wins over a range, which wins over reach.
fn most_telling(reasons: impl IntoIterator<Item = Infeasible>) -> Infeasible {
    let rank = |r: &Infeasible| match r {
        Infeasible::Reach => 0,
        Infeasible::Tilt | Infeasible::Range(_) => 1,
        Infeasible::Floor(_) | Infeasible::Collision(_) => 2,
    };
    reasons.into_iter().max_by_key(|r| rank(r)).unwrap_or(Infeasible::Reach)
}

impl<'a> Planner<'a> {
    /// A planner for `cell`.
    pub(crate) fn new(cell: Cell<'a>, options: PlanOptions) -> Self {
        let angles = options.turntable.map_or_else(|| vec![0.0], |t| t.angles());
        let solids = angles.iter().map(|&a| cell.solid.placed(&cell.isometry(a))).collect();
        let radii = sweep_radii(cell.robot);
        Self { cell, options, angles, solids, radii, memo: RefCell::default() }
    }

    /// The arm.
    pub(crate) fn robot(&self) -> &Robot {
        self.cell.robot
    }

    /// Index of table angle `table` among [`Planner::angles`] (0 if it is not one of them).
    pub(crate) fn angle_index(&self, table: f64) -> usize {
        self.angles.iter().position(|&a| a == table).unwrap_or(0)
    }

    /// True when a link or the needle shaft touches the object (or the floor) at `pose`.
    pub(crate) fn pose_collides(&self, pose: &Pose) -> bool {
        self.check(&pose.q, pose.table).is_some()
    }

    /// `target` at table angle index `angle`: tip and direction in the robot frame.
    pub(crate) fn target_at(&self, target: &CutTarget, angle: usize) -> (Point3<f64>, Vector3<f64>) {
        let iso = self.cell.isometry(self.angles[angle]);
        (iso * target.position, iso * target.direction)
    }

    /// The pose of branch `branch` that puts the tip at `tip` with the needle along `axis`, if it is
    /// feasible against the solid at `angle`.
    fn pose(
        &self,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        branch: usize,
        angle: usize,
    ) -> Result<Joints, Infeasible> {
        let robot = self.robot();
        let q =
            solve_needle(&robot.chain, robot.tool_length, tip, axis, 0.0)[branch].ok_or(Infeasible::Reach)?;
        match pose_reason(robot, Some(&self.solids[angle]), &q, tip, axis, &self.options.feasibility) {
            None => Ok(q),
            Some(reason) => Err(reason),
        }
    }

    /// Every feasible pose of `target` with the exact needle direction; only when there is none,
    /// those with the needle tilted inside the allowed cone (half and all of `max_tilt`, 8
    /// azimuths each). Or the most telling reason why there is none at all.
    pub(crate) fn candidates(&self, target: &CutTarget) -> Result<Vec<Candidate>, Infeasible> {
        let mut reasons = Vec::new();
        let tilt = self.options.feasibility.max_tilt;
        // Rings of directions: the exact one, then half the cone, then all of it.
        let mut rings = vec![vec![target.direction]];
        if tilt > 0.0 {
            let d = target.direction;
            let helper = if d.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            let u = d.cross(&helper).normalize();
            let v = d.cross(&u);
            for theta in [tilt / 2.0, tilt] {
                rings.push(
                    (0..CONE_AZIMUTHS)
                        .map(|k| {
                            let phi = std::f64::consts::TAU * k as f64 / CONE_AZIMUTHS as f64;
                            d * theta.cos() + (u * phi.cos() + v * phi.sin()) * theta.sin()
                        })
                        .collect(),
                );
            }
        }
        for ring in &rings {
            let mut found = Vec::new();
            for direction in ring {
                for angle in 0..self.angles.len() {
                    let (tip, axis) = self.aim_at(target, direction, angle);
                    for branch in 0..BRANCHES {
                        match self.pose(&tip, &axis, branch, angle) {
                            Ok(q) => found.push(Candidate {
                                branch,
                                angle,
                                direction: *direction,
                                pose: Pose { q, table: self.angles[angle] },
                            }),
                            Err(reason) => reasons.push(reason),
                        }
                    }
                }
            }
            if !found.is_empty() {
                return Ok(found);
            }
        }
        Err(most_telling(reasons))
    }

    /// Tip and needle axis, robot frame at table angle index `angle`, for `target` approached
    /// along `direction` (canonical frame).
    fn aim_at(
        &self,
        target: &CutTarget,
        direction: &Vector3<f64>,
        angle: usize,
    ) -> (Point3<f64>, Vector3<f64>) {
        let iso = self.cell.isometry(self.angles[angle]);
        (iso * target.position, iso * direction)
    }

    /// Motion time between two poses: the arm's slowest joint, or the table.
    pub(crate) fn move_time(&self, a: &Pose, b: &Pose) -> f64 {
        let arm = segment_time(&self.robot().chain, &a.q, &b.q);
        let table = self.options.turntable.map_or(0.0, |t| (b.table - a.table).abs() / t.speed);
        arm.max(table)
    }

    /// Whether the arm at `q` touches the object with the table at `table` (or the floor), with
    /// the first reason. Every answer is kept: the sweeps of a plan ask for the same samples
    /// again (fallback candidates, the final count), and a check near the surface costs tens of
    /// microseconds.
    fn check(&self, q: &Joints, table: f64) -> Option<Infeasible> {
        let key = (q.map(f64::to_bits), table.to_bits());
        if let Some(&known) = self.memo.borrow().get(&key) {
            return known;
        }
        let robot = self.robot();
        let frames = robot.chain.forward(q);
        let answer = match self.angles.iter().position(|&a| a == table) {
            Some(i) => collision_reason(robot, Some(&self.solids[i]), &frames, 0.0),
            None => {
                let solid = self.cell.solid.placed(&self.cell.isometry(table));
                collision_reason(robot, Some(&solid), &frames, 0.0)
            }
        };
        self.memo.borrow_mut().insert(key, answer);
        answer
    }

    /// The samples of the move `a → b`: no robot point (arm moves) or object point (table turns,
    /// the arm holding still) moves more than `max_step` between two of them. Coarse to fine: a
    /// move that hits usually hits in its middle, so a search finds it after a few samples.
    fn samples(&self, a: &Pose, b: &Pose) -> impl Iterator<Item = (Joints, f64)> + '_ {
        let (a, b) = (*a, *b);
        let turn = a.table != b.table;
        let n = if turn {
            (((b.table - a.table).abs() * self.cell.solid.bound() / self.options.max_step).ceil() as usize)
                .max(1)
        } else {
            sweep_intervals(&self.radii, &a.q, &b.q, self.options.max_step)
        };
        coarse_to_fine(n).map(move |k| {
            let t = k as f64 / n as f64;
            if turn {
                (a.q, a.table + (b.table - a.table) * t)
            } else {
                (std::array::from_fn(|j| a.q[j] + (b.q[j] - a.q[j]) * t), a.table)
            }
        })
    }

    /// The first colliding sample found on the move `a → b`, or `None` when every sample is clear.
    pub(crate) fn sweep(&self, a: &Pose, b: &Pose) -> Option<Infeasible> {
        if a.table != b.table && a.q != b.q {
            // The table only turns while the arm holds; a plan never asks for both at once.
            return Some(Infeasible::Collision("table"));
        }
        self.samples(a, b).find_map(|(q, table)| self.check(&q, table))
    }

    /// Colliding samples over the whole motion, every sample of every move counted: the figure
    /// that must be 0.
    pub(crate) fn colliding_poses(&self, waypoints: &[Waypoint]) -> usize {
        waypoints
            .windows(2)
            .map(|w| {
                self.samples(&w[0].pose, &w[1].pose)
                    .filter(|(q, table)| self.check(q, *table).is_some())
                    .count()
            })
            .sum()
    }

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

    /// Branch and angle per target of one loop by dynamic programming: least motion time, a
    /// reconnect (a gap of skipped targets, or a change of branch or angle) costing its travel
    /// plus [`PlanOptions::reconnect_cost`]. `candidates[i]` belongs to the loop's `i`-th target.
    pub(crate) fn choose(&self, candidates: &[Option<Vec<Candidate>>]) -> Vec<Option<Candidate>> {
        // best[i][k]: least cost of a plan ending at candidate k of target i, with its predecessor.
        let mut best: Vec<Vec<Step>> = Vec::with_capacity(candidates.len());
        let mut last: Option<usize> = None;
        for (i, cands) in candidates.iter().enumerate() {
            let Some(cands) = cands else {
                best.push(Vec::new());
                continue;
            };
            let row = cands
                .iter()
                .map(|c| {
                    let Some(p) = last else { return (0.0, None) };
                    let previous = candidates[p].as_ref().map_or(&[][..], Vec::as_slice);
                    previous
                        .iter()
                        .enumerate()
                        .map(|(k, pc)| {
                            let continuous = p + 1 == i && pc.branch == c.branch && pc.angle == c.angle;
                            let step = self.move_time(&pc.pose, &c.pose)
                                + if continuous { 0.0 } else { self.options.reconnect_cost };
                            (best[p][k].0 + step, Some((p, k)))
                        })
                        .fold((f64::INFINITY, None), |acc, x| if x.0 < acc.0 { x } else { acc })
                })
                .collect();
            best.push(row);
            last = Some(i);
        }
        let mut chosen = vec![None; candidates.len()];
        let Some(end) = last else { return chosen };
        let mut at = best[end]
            .iter()
            .enumerate()
            .fold((f64::INFINITY, 0), |acc, (k, x)| if x.0 < acc.0 { (x.0, k) } else { acc })
            .1;
        let mut i = end;
        loop {
            chosen[i] = candidates[i].as_ref().map(|c| c[at]);
            match best[i][at].1 {
                Some((p, k)) => (i, at) = (p, k),
                None => break,
            }
        }
        chosen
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

    /// The plan by the closed form: candidates, dynamic programming per loop, execution.
    pub(crate) fn plan(&self, targets: &[CutTarget], home: &Joints, lift_normal: &Vector3<f64>) -> Plan {
        let found: Vec<Result<Vec<Candidate>, Infeasible>> =
            targets.iter().map(|t| self.candidates(t)).collect();
        let mut chosen: Vec<Result<Vec<Candidate>, Infeasible>> = Vec::with_capacity(targets.len());
        let mut start = 0;
        while start < targets.len() {
            let id = targets[start].loop_id;
            let end = (start..targets.len()).find(|&k| targets[k].loop_id != id).unwrap_or(targets.len());
            let per_target: Vec<Option<Vec<Candidate>>> =
                found[start..end].iter().map(|f| f.as_ref().ok().cloned()).collect();
            let picks = self.choose(&per_target);
            for (k, pick) in picks.into_iter().enumerate() {
                chosen.push(match (&found[start + k], pick) {
                    (Err(reason), _) => Err(*reason),
                    // The programme's pick first, then the others nearest to it, as fallbacks.
                    (Ok(all), Some(c)) => {
                        let mut order = all.clone();
                        order.sort_by(|a, b| {
                            let key = |x: &Candidate| (x != &c, self.move_time(&c.pose, &x.pose));
                            let (ka, kb) = (key(a), key(b));
                            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
                        });
                        Ok(order)
                    }
                    (Ok(all), None) => Ok(all.clone()),
                });
            }
            start = end;
        }
        self.execute(targets, &chosen, home, lift_normal)
    }

    /// A robot-frame direction at table angle index `angle` in the canonical frame.
    pub(crate) fn cell_direction(&self, axis: &Vector3<f64>, angle: usize) -> Vector3<f64> {
        self.cell.isometry(self.angles[angle]).inverse_transform_vector(axis)
    }

    /// The placed solid at table angle index `angle`.
    pub(crate) fn solid(&self, angle: usize) -> &Collider {
        &self.solids[angle]
    }

    /// Feasibility options of this plan.
    pub(crate) fn options(&self) -> &PlanOptions {
        &self.options
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarse_to_fine_visits_every_sample_once() {
        for n in [1, 2, 3, 7, 8, 100, 1023] {
            let mut order: Vec<usize> = coarse_to_fine(n).collect();
            assert_eq!(&order[..2], &[0, n]);
            order.sort_unstable();
            assert_eq!(order, (0..=n).collect::<Vec<_>>(), "n = {n}");
        }
    }
}
