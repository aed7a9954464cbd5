//! Replaying a program against the plan: what a controller would do with each target, compared
//! with `motion.csv`. A linear target is a pose; it is turned back into joints through the arm's
//! closed form, choosing the branch a controller would choose (RAPID: the one its confdata names;
//! URScript: the one reached by following the line from the previous target, each step's branch
//! the one nearest the step before), and that pose's needle tip and axis, and its
//! joints, must be the plan's at the end of the move. A joint target must be the plan's joints to
//! its printed digits, and every move's time its planned duration. The program's own `tooldata`,
//! work object and `set_tcp` are used, so a program that misstates them fails too.

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Deserialize;

use super::rapid::confdata;
use super::read::{RapidMove, RapidProgram, Trajectory, UrMove, UrProgram};
use super::{controller_flange, ros::positioner_joints};
use crate::robot::cell::{Positioner, TILT_TURN, TURNTABLE};
use crate::robot::{Joints, Robot};

/// The largest distance of a replayed needle tip from the plan's at a linear target, mm.
pub const TIP_MM: f64 = 1e-3;
/// The largest angle between a replayed needle axis and the plan's, degrees.
pub const AXIS_DEG: f64 = 1e-3;
/// The largest difference of a replayed joint from the plan's at a linear target, degrees: a
/// different branch differs by far more.
pub const JOINT_DEG: f64 = 1e-3;

/// One row of `motion.csv` (see its header): time in s, joints in rad (q7, q8 the positioner),
/// tip and axis in the robot frame.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[allow(missing_docs)]
pub struct MotionRow {
    pub time_s: f64,
    pub kind: String,
    pub segment: usize,
    pub q1: f64,
    pub q2: f64,
    pub q3: f64,
    pub q4: f64,
    pub q5: f64,
    pub q6: f64,
    pub q7: f64,
    pub q8: f64,
    pub tip_x: f64,
    pub tip_y: f64,
    pub tip_z: f64,
    pub axis_x: f64,
    pub axis_y: f64,
    pub axis_z: f64,
}

impl MotionRow {
    fn q(&self) -> Joints {
        [self.q1, self.q2, self.q3, self.q4, self.q5, self.q6]
    }

    fn tip(&self) -> Point3<f64> {
        Point3::new(self.tip_x, self.tip_y, self.tip_z)
    }

    fn axis(&self) -> Vector3<f64> {
        Vector3::new(self.axis_x, self.axis_y, self.axis_z)
    }
}

/// The rows of a `motion.csv`.
pub fn read_motion_csv(text: &str) -> Result<Vec<MotionRow>, String> {
    csv::Reader::from_reader(text.as_bytes())
        .deserialize()
        .collect::<Result<_, _>>()
        .map_err(|e| format!("motion.csv: {e}"))
}

/// How closely a program replays the plan: the largest differences over its targets.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Replay {
    /// Linear targets replayed.
    pub linear_targets: usize,
    /// Joint targets (and positioner moves, and trajectory points) compared.
    pub joint_targets: usize,
    /// Needle tip from the plan's, mm, over linear targets (and trajectory points).
    pub tip_mm: f64,
    /// Needle axis from the plan's, degrees, the same.
    pub axis_deg: f64,
    /// Replayed joints from the plan's at linear targets, degrees.
    pub joint_deg: f64,
    /// Printed joint targets (and positioner axes) from the plan's, degrees.
    pub joint_target_deg: f64,
    /// Printed durations (or times from the start) from the plan's, seconds.
    pub time_s: f64,
}

impl Replay {
    /// Whether the replay reproduces the plan: every linear target within [`TIP_MM`],
    /// [`AXIS_DEG`] and [`JOINT_DEG`], every joint target within `printed_deg` (half the last
    /// printed digit) and every time within `printed_s`; or what is off.
    pub fn check(&self, printed_deg: f64, printed_s: f64) -> Result<(), String> {
        let checks = [
            ("needle tip", self.tip_mm, TIP_MM, "mm"),
            ("needle axis", self.axis_deg, AXIS_DEG, "°"),
            ("joints at a linear target", self.joint_deg, JOINT_DEG, "°"),
            ("joint target", self.joint_target_deg, printed_deg, "°"),
            ("time", self.time_s, printed_s, "s"),
        ];
        let off: Vec<String> = checks
            .iter()
            .filter(|(_, value, limit, _)| value.is_nan() || value > limit)
            .map(|(what, value, limit, unit)| format!("{what} off by {value:e} {unit} (at most {limit:e})"))
            .collect();
        if off.is_empty() {
            Ok(())
        } else {
            Err(off.join("; "))
        }
    }

    fn joint_target(&mut self, printed: &[f64], planned: &[f64]) {
        for (p, q) in printed.iter().zip(planned) {
            self.joint_target_deg = self.joint_target_deg.max((p - q).abs().to_degrees());
        }
        self.joint_targets += 1;
    }

    /// The needle's tip and axis at `q` against the plan's at `row`.
    fn needle(&mut self, arm: &Robot, q: &Joints, row: &MotionRow) {
        let frames = arm.chain.forward(q);
        self.tip_mm = self.tip_mm.max((frames.tool_tip(&arm.tool) - row.tip()).norm() * 1e3);
        let cos = frames.tool_axis(&arm.tool).normalize().dot(&row.axis().normalize()).clamp(-1.0, 1.0);
        self.axis_deg = self.axis_deg.max(cos.acos().to_degrees());
    }

    fn linear_target(&mut self, arm: &Robot, q: &Joints, row: &MotionRow) {
        self.needle(arm, q, row);
        for (a, b) in q.iter().zip(row.q()) {
            self.joint_deg = self.joint_deg.max((a - b).abs().to_degrees());
        }
        self.linear_targets += 1;
    }

    fn time(&mut self, printed: Option<f64>, planned: f64) {
        let error = printed.map_or(f64::INFINITY, |t| (t - planned).abs());
        self.time_s = self.time_s.max(error);
    }
}

/// The motion's start (its first row) and the last row of each move after it, in order.
fn move_ends(motion: &[MotionRow]) -> Vec<&MotionRow> {
    let mut ends: Vec<&MotionRow> = motion.first().into_iter().collect();
    for (k, row) in motion.iter().enumerate().skip(1) {
        if motion.get(k + 1).is_none_or(|next| next.segment != row.segment) {
            ends.push(row);
        }
    }
    ends
}

/// The moves of a program against the motion's: the same number, the first going home.
fn paired<'a, M>(
    moves: &'a [M],
    motion: &'a [MotionRow],
) -> Result<Vec<(&'a M, &'a MotionRow, f64)>, String> {
    let ends = move_ends(motion);
    if moves.len() != ends.len() {
        return Err(format!(
            "the program has {} moves, the motion {} (its start and {} moves)",
            moves.len(),
            ends.len(),
            ends.len().saturating_sub(1)
        ));
    }
    Ok(moves
        .iter()
        .zip(&ends)
        .enumerate()
        .map(|(k, (m, end))| (m, *end, if k == 0 { f64::NAN } else { end.time_s - ends[k - 1].time_s }))
        .collect())
}

/// The flange (DH frame 6) that puts the controller's tool frame `tcp` (base frame) at `tool`'s
/// TCP.
fn flange_of(arm: &Robot, tcp: &Isometry3<f64>, tool: &Isometry3<f64>) -> Isometry3<f64> {
    tcp * tool.inverse() * controller_flange(arm).inverse()
}

/// Replays a RAPID program: each `MoveL` target through the closed form on the branch its
/// confdata names.
pub fn replay_rapid(program: &RapidProgram, arm: &Robot, motion: &[MotionRow]) -> Result<Replay, String> {
    let mut replay = Replay::default();
    for (k, (m, row, planned)) in paired(&program.moves, motion)?.into_iter().enumerate() {
        let time = match m {
            RapidMove::Joint { joints_deg, external_deg, time } => {
                let mut printed: Vec<f64> = joints_deg.iter().map(|d| d.to_radians()).collect();
                let mut planned_axes = row.q().to_vec();
                for (i, axis) in external_deg.iter().enumerate().take(2) {
                    printed.push(axis.map_or(0.0, f64::to_radians));
                    planned_axes.push([row.q7, row.q8][i]);
                }
                replay.joint_target(&printed, &planned_axes);
                time
            }
            RapidMove::Linear { position_mm, quaternion, conf, external_deg, time } => {
                let [x, y, z] = *position_mm;
                let tcp = program.wobj * super::read::rapid_pose([x, y, z], *quaternion);
                let flange = flange_of(arm, &tcp, &program.tool);
                let q = branch_of_confdata(arm, &flange, conf)
                    .ok_or_else(|| format!("move {k}: no pose of the {} has confdata {conf:?}", arm.name))?;
                replay.linear_target(arm, &q, row);
                let axes: Vec<f64> =
                    external_deg.iter().take(2).map(|a| a.map_or(0.0, f64::to_radians)).collect();
                for (a, b) in axes.iter().zip([row.q7, row.q8]) {
                    replay.joint_target_deg = replay.joint_target_deg.max((a - b).abs().to_degrees());
                }
                time
            }
        };
        if k == 0 {
            if time.is_some() {
                return Err("the first move (to home) has a planned time; it has none".into());
            }
        } else {
            replay.time(*time, planned);
        }
    }
    Ok(replay)
}

/// The pose of `flange` whose confdata is `conf`: cf1, cf4, cf6 choose the turn of axes 1, 4 and
/// 6 (a target on a quadrant's edge, within [`JOINT_DEG`], matches either side), cfx the branch.
fn branch_of_confdata(arm: &Robot, flange: &Isometry3<f64>, conf: &[i32; 4]) -> Option<Joints> {
    let in_quadrant = |q: f64, cf: i32| {
        let deg = q.to_degrees();
        [deg - JOINT_DEG, deg + JOINT_DEG].iter().any(|d| (d / 90.0).floor() as i32 == cf)
    };
    arm.solve_pose(flange).into_iter().flatten().find_map(|mut q| {
        for (j, cf) in [(0, conf[0]), (3, conf[1]), (5, conf[2])] {
            let turn = (-3..=3)
                .map(|k| q[j] + f64::from(k) * std::f64::consts::TAU)
                .find(|&v| in_quadrant(v, cf))?;
            q[j] = turn;
        }
        (confdata(arm, &q)[3] == conf[3]).then_some(q)
    })
}

/// Replays a URScript program: each `movel` target through the closed form on the branch
/// nearest the joints of the target before it.
pub fn replay_urscript(program: &UrProgram, arm: &Robot, motion: &[MotionRow]) -> Result<Replay, String> {
    let mut replay = Replay::default();
    let mut previous: Option<Joints> = None;
    for (k, (m, row, planned)) in paired(&program.moves, motion)?.into_iter().enumerate() {
        let time = match m {
            UrMove::Joint { q, t } => {
                replay.joint_target(q, &row.q());
                previous = Some(*q);
                *t
            }
            UrMove::Positioner { q, t } => {
                replay.joint_target(q, &[row.q7, row.q8]);
                Some(*t)
            }
            UrMove::Linear { pose, t } => {
                let from =
                    previous.ok_or_else(|| format!("move {k}: a linear move before any joint target"))?;
                let q = follow_line(arm, &program.tcp, &from, pose).ok_or_else(|| {
                    format!("move {k}: the {} cannot follow the line to the pose", arm.name)
                })?;
                replay.linear_target(arm, &q, row);
                previous = Some(q);
                *t
            }
        };
        if k == 0 {
            if time.is_some() {
                return Err("the first move (to home) has a planned time; it has none".into());
            }
        } else {
            replay.time(time, planned);
        }
    }
    Ok(replay)
}

/// The joints at the end of a linear move from the joints `from` to the TCP pose `to`, as a
/// controller finds them: along the line (the tip straight, the orientation turned uniformly) in
/// steps of at most 1 mm and 1°, each step's pose the branch nearest the step before.
fn follow_line(arm: &Robot, tool: &Isometry3<f64>, from: &Joints, to: &Isometry3<f64>) -> Option<Joints> {
    let start = arm.chain.flange(from) * controller_flange(arm) * tool;
    let distance = (to.translation.vector - start.translation.vector).norm();
    let angle = start.rotation.angle_to(&to.rotation);
    let steps = ((distance / 1e-3).max(angle.to_degrees())).ceil().max(1.0) as usize;
    let mut q = *from;
    for k in 1..=steps {
        let s = k as f64 / steps as f64;
        let position = start.translation.vector.lerp(&to.translation.vector, s);
        let rotation = start.rotation.try_slerp(&to.rotation, s, 1e-12).unwrap_or(to.rotation);
        let tcp = Isometry3::from_parts(position.into(), rotation);
        q = nearest_branch(arm, &flange_of(arm, &tcp, tool), &q)?;
    }
    Some(q)
}

/// The pose of `flange` nearest `from` (largest joint difference), each joint the equivalent
/// in its range nearest `from`'s.
fn nearest_branch(arm: &Robot, flange: &Isometry3<f64>, from: &Joints) -> Option<Joints> {
    let joints = &arm.chain.joints;
    let near =
        |q: Joints| -> Joints { std::array::from_fn(|j| joints[j].range.best_equivalent(q[j], from[j])) };
    let distance = |q: &Joints| q.iter().zip(from).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    arm.solve_pose(flange).into_iter().flatten().map(near).min_by(|a, b| distance(a).total_cmp(&distance(b)))
}

/// Replays a trajectory: its joint names the arm's (then the positioner's, if it held the object),
/// and every point the motion's sample, its positions to their digits and its time to the
/// nanosecond.
pub fn replay_trajectory(
    trajectory: &Trajectory,
    arm: &Robot,
    motion: &[MotionRow],
) -> Result<Replay, String> {
    let arm_names: Vec<&str> = arm.joint_names.iter().map(String::as_str).collect();
    let (names, extra) = trajectory.joint_names.split_at(arm_names.len().min(trajectory.joint_names.len()));
    let positioners = [Positioner::None, TURNTABLE, TILT_TURN];
    if names != arm_names || !positioners.iter().any(|p| positioner_joints(p) == extra) {
        return Err(format!(
            "joint_names {:?}: the {}'s {arm_names:?}, then a positioner's axes if any",
            trajectory.joint_names, arm.name
        ));
    }
    let names = &trajectory.joint_names;
    if trajectory.points.len() != motion.len() {
        return Err(format!("{} points, the motion {} samples", trajectory.points.len(), motion.len()));
    }
    let mut replay = Replay::default();
    for (point, row) in trajectory.points.iter().zip(motion) {
        let planned = [row.q1, row.q2, row.q3, row.q4, row.q5, row.q6, row.q7, row.q8];
        replay.joint_target(&point.positions, &planned[..names.len()]);
        replay.needle(arm, &std::array::from_fn(|j| point.positions[j]), row);
        replay.time(Some(point.nanos as f64 * 1e-9), row.time_s);
    }
    Ok(replay)
}
