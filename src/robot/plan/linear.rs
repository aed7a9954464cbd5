//! Straight moves with the needle in the material (cut, back along the slit, plunge, retract), as
//! an industrial controller's linear move: the tip runs on the segment between two points and the
//! needle direction turns uniformly (slerp) between two directions. The closed form solves the
//! move on the branch its ends were planned on, at samples halved until no robot point moves more
//! than `max_linear_step` between two (the bound `Σ |Δq_j|·r_j` of the sweep). A move that
//! cannot stay on its branch is refused with its reason: out of reach or range, through the wrist
//! singularity ([`wrist_singular`]), a jump of the joints ([`MAX_JOINT_JUMP`], or halving that
//! never closes the gap), or (tilted needles) out of the allowed cone of the desired direction.

use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};

use super::{Planner, Pose};
use crate::robot::cell::PositionerAngles;
use crate::robot::dh::{Joints, JOINTS};
use crate::robot::feasibility::{sweep_intervals, wrist_singular, Infeasible, MIN_TILT};
use crate::robot::ik::{first_out_of_range, NeedleBranches};
use crate::robot::timing::time_optimal;

/// Largest change of any joint between two samples of a straight move, radians (5°).
pub(crate) const MAX_JOINT_JUMP: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Halving stops below this share of a move: a gap that does not close by then is a jump.
const MIN_PARAMETER_STEP: f64 = 1e-9;

/// The tip's segment and the needle's turn of a straight move, robot frame at its positioner setting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Line {
    /// Tip at the start and at the end.
    pub(crate) from: Point3<f64>,
    pub(crate) to: Point3<f64>,
    /// Needle axis executed at the start and the end (unit): the targets' directions, or tilted
    /// inside the allowed cone.
    pub(crate) from_axis: Vector3<f64>,
    pub(crate) to_axis: Vector3<f64>,
    /// The desired directions at the two ends (unit): the errors are measured against their slerp.
    pub(crate) from_goal: Vector3<f64>,
    pub(crate) to_goal: Vector3<f64>,
}

/// Unit `a` turned toward unit `b` by the share `s` of the angle between them.
pub(crate) fn slerp(a: &Vector3<f64>, b: &Vector3<f64>, s: f64) -> Vector3<f64> {
    let (ua, ub) = (Unit::new_unchecked(*a), Unit::new_unchecked(*b));
    match UnitQuaternion::rotation_between_axis(&ua, &ub) {
        Some(turn) => UnitQuaternion::identity().slerp(&turn, s) * a,
        // Opposite directions: no unique turn. A straight move never asks for one (its ends are
        // neighbouring targets), so the start direction holds until the end.
        None if s < 1.0 => *a,
        None => *b,
    }
}

impl Line {
    /// Tip and executed needle axis at share `s` of the move.
    pub(crate) fn at(&self, s: f64) -> (Point3<f64>, Vector3<f64>) {
        (self.from + (self.to - self.from) * s, slerp(&self.from_axis, &self.to_axis, s))
    }

    /// The desired direction at share `s`.
    pub(crate) fn goal(&self, s: f64) -> Vector3<f64> {
        slerp(&self.from_goal, &self.to_goal, s)
    }

    /// The same move backwards.
    pub(crate) fn reversed(&self) -> Self {
        Self {
            from: self.to,
            to: self.from,
            from_axis: self.to_axis,
            to_axis: self.from_axis,
            from_goal: self.to_goal,
            to_goal: self.from_goal,
        }
    }

    /// Length of the tip's segment, metres.
    pub(crate) fn length(&self) -> f64 {
        (self.to - self.from).norm()
    }
}

/// A straight move solved: its line and the samples, from the start pose to the end pose.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LinearMove {
    /// What the move follows.
    pub(crate) line: Line,
    /// Share of the move at each sample, from 0 to 1 ascending.
    pub(crate) s: Vec<f64>,
    /// Arm joints at each sample; the positioner holds still.
    pub(crate) q: Vec<Joints>,
    /// The positioner angles, radians.
    pub(crate) positioner: PositionerAngles,
}

impl LinearMove {
    /// The same move backwards (back along a cut, or a plunge from its retract).
    pub(crate) fn reversed(&self) -> Self {
        Self {
            line: self.line.reversed(),
            s: self.s.iter().rev().map(|s| 1.0 - s).collect(),
            q: self.q.iter().rev().copied().collect(),
            positioner: self.positioner,
        }
    }

    /// The pose at sample `k`.
    pub(crate) fn pose(&self, k: usize) -> Pose {
        Pose { q: self.q[k], positioner: self.positioner }
    }
}

impl Planner<'_> {
    /// The pose of `branch` at share `s` of `line`, or why there is none on the branch.
    fn line_pose(&self, line: &Line, s: f64, branch: usize) -> Result<Joints, Infeasible> {
        let robot = self.robot();
        let (tip, axis) = line.at(s);
        // Two needles tilted inside their targets' cones, turned uniformly, can leave the cone of
        // the desired direction between them (around a corner of the loop).
        let cone = self.options.feasibility.max_tilt.max(MIN_TILT);
        if axis.dot(&line.goal(s)).clamp(-1.0, 1.0).acos() > cone {
            return Err(Infeasible::Tilt);
        }
        let q = robot.needle_solver(&tip, &axis, 0.0).branch(branch).ok_or(Infeasible::Reach)?;
        if let Some(j) = first_out_of_range(&robot.chain, &q) {
            return Err(Infeasible::Range(j));
        }
        if wrist_singular(&q) {
            return Err(Infeasible::Singular);
        }
        Ok(q)
    }

    /// The straight move along `line` from pose `from` to pose `to` (both on `branch`, the positioner
    /// still), sampled and checked: every sample in range, off the singularity, clear of the object
    /// and the floor; or the first reason it fails.
    pub(crate) fn linear_move(
        &self,
        line: &Line,
        from: &Pose,
        to: &Pose,
        branch: usize,
    ) -> Result<LinearMove, Infeasible> {
        if from.positioner != to.positioner {
            return Err(Infeasible::Branch);
        }
        let step = self.options.max_linear_step;
        let (mut s, mut q) = (vec![0.0], vec![from.q]);
        // Right ends still to reach, nearest last.
        let mut pending = vec![(1.0, to.q)];
        while let Some(&(s1, q1)) = pending.last() {
            let (s0, q0) = (s[s.len() - 1], q[q.len() - 1]);
            if sweep_intervals(&self.radii, &q0, &q1, step) <= 1 {
                if (0..q0.len()).any(|j| (q1[j] - q0[j]).abs() > MAX_JOINT_JUMP) {
                    return Err(Infeasible::Branch);
                }
                s.push(s1);
                q.push(q1);
                pending.pop();
                continue;
            }
            if s1 - s0 < MIN_PARAMETER_STEP {
                return Err(Infeasible::Branch);
            }
            let mid = 0.5 * (s0 + s1);
            pending.push((mid, self.line_pose(line, mid, branch)?));
        }
        let solved = LinearMove { line: *line, s, q, positioner: from.positioner };
        let n = solved.q.len() - 1;
        match super::sweep::coarse_to_fine(n).find_map(|k| self.check(&solved.q[k], &solved.positioner)) {
            Some(hit) => Err(hit),
            None => Ok(solved),
        }
    }

    /// The times of the samples of a straight move from its start, seconds: time-optimal from
    /// rest to rest along the path of its samples, each joint within its speed and acceleration
    /// limits and the tip within the cut speed and acceleration along its segment.
    pub(crate) fn linear_times(&self, motion: &LinearMove) -> Vec<f64> {
        let length = motion.line.length();
        let points: Vec<[f64; JOINTS + 1]> = motion
            .q
            .iter()
            .zip(&motion.s)
            .map(|(q, s)| std::array::from_fn(|j| if j < JOINTS { q[j] } else { s * length }))
            .collect();
        time_optimal(&motion.s, &points, &self.path_limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slerp_turns_uniformly_and_keeps_unit_length() {
        let (a, b) = (Vector3::x(), Vector3::y());
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let v = slerp(&a, &b, s);
            assert!((v.norm() - 1.0).abs() < 1e-15);
            assert!((v.dot(&a).clamp(-1.0, 1.0).acos() - s * std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        }
        assert_eq!(slerp(&a, &a, 0.5), a);
    }
}
