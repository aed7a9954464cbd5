//! The feasible poses of one cut target: every branch of the closed form (and with a positioner
//! every angle setting) with the exact needle direction, checked for reach, range, tilt, the
//! singularity and collisions; only when none exists, needles tilted inside the allowed cone.

use nalgebra::{Point3, Vector3};

use super::{Candidate, CutTarget, Planner, Pose};
use crate::robot::dh::Joints;
use crate::robot::feasibility::{pose_reason, Infeasible};
use crate::robot::ik::{NeedleBranches, BRANCHES};

/// Azimuths per ring of tilted needle directions tried inside the allowed cone.
const CONE_AZIMUTHS: usize = 8;

/// The reason that says the most about a target none of whose poses works: a collision means
/// reach and range were fine for that pose, so it wins over a range, which wins over reach.
fn most_telling(reasons: impl IntoIterator<Item = Infeasible>) -> Infeasible {
    let rank = |r: &Infeasible| match r {
        Infeasible::Reach => 0,
        Infeasible::Tilt | Infeasible::Range(_) => 1,
        Infeasible::Singular | Infeasible::Branch => 1,
        Infeasible::Floor(_) | Infeasible::Collision(_) | Infeasible::Access(_) => 2,
    };
    reasons.into_iter().max_by_key(|r| rank(r)).unwrap_or(Infeasible::Reach)
}

impl Planner<'_> {
    /// The pose of branch `branch` that puts the tip at `tip` with the needle along `axis`, if it is
    /// feasible against the solid at `angle`.
    pub(super) fn pose(
        &self,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        branch: usize,
        angle: usize,
    ) -> Result<Joints, Infeasible> {
        let robot = self.robot();
        let q = robot.needle_solver(tip, axis, 0.0).branch(branch).ok_or(Infeasible::Reach)?;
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
                                pose: Pose { q, positioner: self.angles[angle] },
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

    /// Tip and needle axis, robot frame at positioner setting `angle`, for `target` approached
    /// along `direction` (canonical frame).
    pub(super) fn aim_at(
        &self,
        target: &CutTarget,
        direction: &Vector3<f64>,
        angle: usize,
    ) -> (Point3<f64>, Vector3<f64>) {
        let iso = self.isometry(&self.angles[angle]);
        (iso * target.position, iso * direction)
    }
}
