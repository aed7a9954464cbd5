//! The way out of the material along the needle: a retract pulls the needle back along its axis,
//! on its branch, until it is wholly out of the solid (a needle across a hole's rim lies in its own
//! slit, where no joint move can start). Several distances are tried, the full clearance first,
//! then shorter ones (near a joint limit a shorter way out may exist), then past the depth at which
//! the needle's axis leaves the material ([`exit_depth`]), from where a way in may be clear.

use nalgebra::{Point3, Vector3};

use super::{Candidate, CutTarget, Line, LinearMove, Planner, Pose};
use crate::robot::collision::Collider;
use crate::robot::dh::Joints;
use crate::robot::feasibility::{Infeasible, NEEDLE};

/// Shares of the clearance tried for a retract, in order: the full one; shorter ones, since near a
/// joint limit or the wrist singularity a shorter way out may exist where the full one does not;
/// then (after the depth at which the needle leaves the material, see [`exit_depth`]) farther
/// ones, from where a way in may be clear where none is from nearer.
const RETRACT_SHARES: [f64; 5] = [1.0, 1.0 / 3.0, 1.0 / 10.0, 2.5, 4.0];

/// Step of the search for where the needle's axis leaves the material, metres.
const EXIT_STEP: f64 = 0.002;

/// How far back along the needle axis the tip at `tip` (robot frame) must go to be out of `solid`
/// for good: the last point of the ray `tip − s·axis` inside it, found at steps of [`EXIT_STEP`]
/// back from where the ray leaves the solid's bounding ball; 0 when none is inside. A needle lying
/// in the cut plane, with its tip on a loop inside another (a hole's rim), reaches across the
/// material in its slit: pulled back less than this it is still in the material, and no joint move
/// can start from there.
fn exit_depth(solid: &Collider, tip: &Point3<f64>, axis: &Vector3<f64>) -> f64 {
    let w = tip - solid.centre();
    let along = axis.dot(&w);
    let disc = along * along - w.norm_squared() + solid.bound() * solid.bound();
    if disc <= 0.0 {
        return 0.0;
    }
    let far = along + disc.sqrt();
    if far <= 0.0 {
        return 0.0;
    }
    let steps = (far / EXIT_STEP).ceil() as usize;
    (0..=steps)
        .rev()
        .map(|k| far * k as f64 / steps as f64)
        .find(|&s| solid.contains_point(&(tip - axis * s)))
        .unwrap_or(0.0)
}

impl Planner<'_> {
    /// The distances tried for a retract of candidate `c` of `target`, in order: the shares of
    /// [`RETRACT_SHARES`] of the clearance, with the depth at which the needle leaves the material
    /// plus the clearance after the shorter ones when the needle's axis crosses material.
    pub(super) fn retract_distances(&self, target: &CutTarget, c: &Candidate) -> Vec<f64> {
        let clearance = self.options.clearance;
        let (tip, axis) = self.aim_at(target, &c.direction, c.angle);
        let mut distances: Vec<f64> = RETRACT_SHARES.iter().map(|s| s * clearance).collect();
        let depth = exit_depth(self.solid(c.angle), &tip, &axis);
        if depth > 0.0 {
            distances.insert(3, depth + clearance);
        }
        distances
    }

    /// The pose of `c`'s branch `distance` back along the needle axis from the tip, with the needle
    /// wholly out of the material, and the straight move out to it; or why there is none.
    pub(super) fn retract(
        &self,
        target: &CutTarget,
        c: &Candidate,
        distance: f64,
    ) -> Result<(Pose, LinearMove), Infeasible> {
        let (tip, axis) = self.aim_at(target, &c.direction, c.angle);
        let goal = self.target_at(target, c.angle).1;
        let out = tip - axis * distance;
        let q = self.pose(&out, &axis, c.branch, c.angle)?;
        if !self.needle_out(&q, c.angle) {
            return Err(Infeasible::Collision(NEEDLE));
        }
        let pose = Pose { q, positioner: c.pose.positioner };
        let line =
            Line { from: tip, to: out, from_axis: axis, to_axis: axis, from_goal: goal, to_goal: goal };
        self.linear_move(&line, &c.pose, &pose, c.branch).map(|m| (pose, m))
    }

    /// Whether no point of the needle at `q` is in the solid at positioner setting `angle`, slit or
    /// not: only then can a joint-space move start.
    fn needle_out(&self, q: &Joints, angle: usize) -> bool {
        let robot = self.robot();
        let frames = robot.chain.forward(q);
        let needle = robot.posed_capsules(&frames, true).last().expect("the needle comes last");
        !self.solid(angle).capsule_touches(&needle.capsule)
    }

    /// The first retract of `c` (see [`Planner::retract_distances`]), or the first reason.
    pub(super) fn first_retract(
        &self,
        target: &CutTarget,
        c: &Candidate,
    ) -> Result<(Pose, LinearMove), Infeasible> {
        let mut first = None;
        for d in self.retract_distances(target, c) {
            match self.retract(target, c, d) {
                Ok(found) => return Ok(found),
                Err(reason) => {
                    first.get_or_insert(reason);
                }
            }
        }
        Err(first.unwrap_or(Infeasible::Reach))
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Point3;

    use super::*;

    #[test]
    fn the_exit_depth_is_where_the_needle_axis_leaves_the_material() {
        let (v, t) = crate::robot::collision::tests::sphere_mesh(Point3::origin(), 0.05, 48);
        let ball = Collider::new(&v, &t).expect("closed ball");
        // A tip inside, the needle pointing out along +x: pulled back, its axis crosses the whole
        // ball and leaves it at x = −0.05 (the mesh's polygon a little inside the sphere).
        let depth = exit_depth(&ball, &Point3::new(0.03, 0.0, 0.0), &Vector3::x());
        assert!((0.08 - EXIT_STEP..=0.08).contains(&depth), "{depth}");
        // A tip on the surface with the needle pointing in: nothing of the ball behind it.
        assert_eq!(exit_depth(&ball, &Point3::new(0.05, 0.0, 0.0), &-Vector3::x()), 0.0);
        // A needle whose axis misses the ball.
        assert_eq!(exit_depth(&ball, &Point3::new(0.0, 0.2, 0.0), &Vector3::x()), 0.0);
    }
}
