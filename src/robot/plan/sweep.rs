//! Swept checks: a move is sampled so that no robot point (arm moves) or object point (the
//! positioner moves, the arm holding still) moves more than `max_step` between two checks, every sample is
//! checked (coarse to fine, so a hit is found early), and every answer is kept, since a plan
//! asks for the same samples again (fallback candidates, the final count of colliding poses).

use super::{Plan, Planner, Pose, SampleKey};
use crate::robot::cell::PositionerAngles;
use crate::robot::dh::Joints;
use crate::robot::feasibility::{collision_reason, sweep_intervals, Infeasible};

/// A pose by the bit patterns of its joints and positioner angles.
fn sample_key(pose: &Pose) -> SampleKey {
    (pose.q.map(f64::to_bits), pose.positioner.map(f64::to_bits))
}

/// `0..=n` in coarse-to-fine order: both ends, then the midpoints of ever finer halvings. Each
/// index comes exactly once.
pub(super) fn coarse_to_fine(n: usize) -> impl Iterator<Item = usize> {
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

impl Planner<'_> {
    /// Whether the arm at `q` touches the object with the positioner at `angles` (or the floor), with
    /// the first reason. Every answer is kept: the sweeps of a plan ask for the same samples
    /// again (fallback candidates, the final count), and a check near the surface costs tens of
    /// microseconds.
    pub(super) fn check(&self, q: &Joints, angles: &PositionerAngles) -> Option<Infeasible> {
        let key = sample_key(&Pose { q: *q, positioner: *angles });
        if let Some(&known) = self.memo.borrow().get(&key) {
            return known;
        }
        let robot = self.robot();
        let frames = robot.chain.forward(q);
        let answer = match self.angles.iter().position(|a| a == angles) {
            Some(i) => collision_reason(robot, Some(&self.solids[i]), &frames, 0.0),
            None => {
                let solid = self.cell.solid.placed(&self.isometry(angles));
                collision_reason(robot, Some(&solid), &frames, 0.0)
            }
        };
        self.memo.borrow_mut().insert(key, answer);
        answer
    }

    /// Number of intervals of the joint-space move `a → b`: no robot point (arm moves) or object
    /// point (the positioner moves, the arm holding still) moves more than `max_step` within one.
    fn intervals(&self, a: &Pose, b: &Pose) -> usize {
        if a.positioner != b.positioner {
            let turn = self.positioner().sweep_angle(&a.positioner, &b.positioner);
            ((turn * self.cell.solid.bound() / self.options.max_step).ceil() as usize).max(1)
        } else {
            sweep_intervals(&self.radii, &a.q, &b.q, self.options.max_step)
        }
    }

    /// Sample `k` of `n` of the joint-space move `a → b`.
    fn sample(a: &Pose, b: &Pose, k: usize, n: usize) -> Pose {
        let t = k as f64 / n as f64;
        if a.positioner != b.positioner {
            let (p, r) = (a.positioner, b.positioner);
            Pose { q: a.q, positioner: std::array::from_fn(|i| p[i] + (r[i] - p[i]) * t) }
        } else {
            Pose { q: std::array::from_fn(|j| a.q[j] + (b.q[j] - a.q[j]) * t), positioner: a.positioner }
        }
    }

    /// The samples of the joint-space move `a → b`, coarse to fine: a move that hits usually hits
    /// in its middle, so a search finds it after a few samples.
    fn samples(&self, a: &Pose, b: &Pose) -> impl Iterator<Item = Pose> + '_ {
        let (a, b) = (*a, *b);
        let n = self.intervals(&a, &b);
        coarse_to_fine(n).map(move |k| Self::sample(&a, &b, k, n))
    }

    /// The samples of the joint-space move `a → b` in the order they are passed, both ends
    /// included: what the motion export and the metrics replay.
    pub(crate) fn ordered_samples(&self, a: &Pose, b: &Pose) -> Vec<Pose> {
        let n = self.intervals(a, b);
        (0..=n).map(|k| Self::sample(a, b, k, n)).collect()
    }

    /// The first colliding sample found on the move `a → b`, or `None` when every sample is clear.
    pub(crate) fn sweep(&self, a: &Pose, b: &Pose) -> Option<Infeasible> {
        if a.positioner != b.positioner && a.q != b.q {
            // The positioner only moves while the arm holds; a plan never asks for both at once.
            return Some(Infeasible::Collision("positioner"));
        }
        // A route search asks for the same legs again and again (every fallback candidate and
        // staging pose starts from the same pose): one look-up instead of thousands of samples.
        let key = (sample_key(a), sample_key(b));
        if let Some(&known) = self.sweeps.borrow().get(&key) {
            return known;
        }
        let answer = self.samples(a, b).find_map(|p| self.check(&p.q, &p.positioner));
        self.sweeps.borrow_mut().insert(key, answer);
        answer
    }

    /// Colliding samples over the whole motion, every sample of every move counted (straight
    /// moves at their solved samples): the figure that must be 0.
    pub(crate) fn colliding_poses(&self, plan: &Plan) -> usize {
        (1..plan.waypoints.len())
            .map(|k| match plan.line_to(k) {
                Some(line) => line.q.iter().filter(|q| self.check(q, &line.positioner).is_some()).count(),
                None => self
                    .samples(&plan.waypoints[k - 1].pose, &plan.waypoints[k].pose)
                    .filter(|p| self.check(&p.q, &p.positioner).is_some())
                    .count(),
            })
            .sum()
    }

    /// True when a link or the needle (off the slit) touches the object, or the floor, at `pose`.
    pub(crate) fn pose_collides(&self, pose: &Pose) -> bool {
        self.check(&pose.q, &pose.positioner).is_some()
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
