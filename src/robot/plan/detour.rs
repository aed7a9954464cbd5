//! A way around the object when no simple route between two poses outside it is clear:
//! RRT-Connect (Kuffner and LaValle, 2000) in the arm's joint space. Two trees grow from the
//! ends towards random poses and towards each other, each edge a joint-space move swept as every
//! travel is ([`Planner::sweep`]); when they meet, the path is shortened by joining the farthest
//! poses that see each other. Distances are the sweep's own bound, Σ |Δq_j|·r_j (metres that
//! any robot point may move), so a step is as long for the waist as for the wrist. Seeded by the
//! two ends, so a query always gets the same answer.

use super::{Planner, Pose};
use crate::rng::SplitMix64;
use crate::robot::dh::{Joints, JOINTS};

/// Longest edge a tree grows by in one step, metres of the sweep bound. Long: around one
/// hand-sized object the joint space is mostly free, and long edges meet sooner (OMPL's default
/// range is a fifth of the space's extent). The cone's waist swing from the back to the front
/// took 657 extensions (457 ms) at 0.25 m and 17 (17 ms) at 2 m.
const STEP: f64 = 2.0;

/// Extensions of both trees together before the search gives up.
const MAX_EXTENSIONS: usize = 400;

/// A tree: poses and the index of each one's parent (the root is its own).
struct Tree {
    nodes: Vec<(Joints, usize)>,
}

/// What one extension did.
#[derive(PartialEq)]
enum Grown {
    /// The tree reached the pose asked for.
    Reached,
    /// It grew one step towards it.
    Advanced,
    /// The step was blocked.
    Trapped,
}

impl Tree {
    fn new(root: Joints) -> Self {
        Self { nodes: vec![(root, 0)] }
    }

    /// The node nearest `q` by `distance`.
    fn nearest(&self, q: &Joints, distance: impl Fn(&Joints, &Joints) -> f64) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, (n, _)) in self.nodes.iter().enumerate() {
            let d = distance(n, q);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    /// The poses from node `i` back to the root.
    fn to_root(&self, mut i: usize) -> Vec<Joints> {
        let mut path = vec![self.nodes[i].0];
        while self.nodes[i].1 != i {
            i = self.nodes[i].1;
            path.push(self.nodes[i].0);
        }
        path
    }
}

impl Planner<'_> {
    /// The sweep bound between two arm poses, metres.
    fn joint_distance(&self, a: &Joints, b: &Joints) -> f64 {
        (0..JOINTS).map(|j| (a[j] - b[j]).abs() * self.radii[j]).sum()
    }

    /// The poses between `from` and `to` (both clear of the object and the floor, the positioner
    /// at `to`'s setting for the whole way) of a clear joint-space path, or `None` when the
    /// search found none within its budget.
    pub(super) fn detour(&self, from: &Joints, to: &Joints, positioner: [f64; 2]) -> Option<Vec<Joints>> {
        let pose = |q: Joints| Pose { q, positioner };
        let clear = |a: &Joints, b: &Joints| self.sweep(&pose(*a), &pose(*b)).is_none();
        if !clear(from, from) || !clear(to, to) {
            return None;
        }
        // The roll about the needle moves no capsule: it is interpolated, not searched.
        let chain = &self.robot().chain;
        let bounds: [(f64, f64); JOINTS] = std::array::from_fn(|j| {
            if j + 1 == JOINTS {
                (from[j].min(to[j]), from[j].max(to[j]))
            } else {
                (chain.joints[j].range.min, chain.joints[j].range.max)
            }
        });
        let seed = from.iter().chain(to).fold(0x5EED_u64, |h, x| h.rotate_left(7) ^ x.to_bits());
        let mut rng = SplitMix64::new(seed);
        let distance = |a: &Joints, b: &Joints| self.joint_distance(a, b);
        let extend = |tree: &mut Tree, goal: &Joints| -> Grown {
            let near = tree.nearest(goal, distance);
            let start = tree.nodes[near].0;
            let d = distance(&start, goal);
            let (end, grown) = if d <= STEP {
                (*goal, Grown::Reached)
            } else {
                let t = STEP / d;
                (std::array::from_fn(|j| start[j] + (goal[j] - start[j]) * t), Grown::Advanced)
            };
            if !clear(&start, &end) {
                return Grown::Trapped;
            }
            tree.nodes.push((end, near));
            grown
        };
        let (mut a, mut b) = (Tree::new(*from), Tree::new(*to));
        let mut a_is_from = true;
        for _ in 0..MAX_EXTENSIONS / 2 {
            let sample: Joints = std::array::from_fn(|j| rng.range(bounds[j].0, bounds[j].1));
            if extend(&mut a, &sample) != Grown::Trapped {
                let reached = a.nodes.last().expect("a root").0;
                let mut grown = Grown::Advanced;
                while grown == Grown::Advanced {
                    grown = extend(&mut b, &reached);
                }
                if grown == Grown::Reached {
                    let (mut head, tail) = (a.to_root(a.nodes.len() - 1), b.to_root(b.nodes.len() - 1));
                    head.reverse();
                    // `head` ends where `tail` begins.
                    head.extend_from_slice(&tail[1..]);
                    if !a_is_from {
                        head.reverse();
                    }
                    return Some(self.shortened(head, positioner));
                }
            }
            std::mem::swap(&mut a, &mut b);
            a_is_from = !a_is_from;
        }
        None
    }

    /// `path` (ends included) with every pose left out that a clear move from an earlier one
    /// skips: from each pose, on to the farthest later one it sees. Returns the poses between
    /// the ends.
    fn shortened(&self, path: Vec<Joints>, positioner: [f64; 2]) -> Vec<Joints> {
        let pose = |q: Joints| Pose { q, positioner };
        let mut kept = Vec::new();
        let mut at = 0;
        while at + 1 < path.len() {
            let next = (at + 1..path.len())
                .rev()
                .find(|&k| k == at + 1 || self.sweep(&pose(path[at]), &pose(path[k])).is_none())
                .expect("the next pose is always reachable");
            if next + 1 < path.len() {
                kept.push(path[next]);
            }
            at = next;
        }
        kept
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Point3;

    use super::*;
    use crate::robot::cell::{Cell, Positioner};
    use crate::robot::collision::tests::sphere_mesh;
    use crate::robot::plan::PlanOptions;
    use crate::robot::{Collider, Robot};

    /// The arm reaching out low to its left and to its right, a ball in front of it between the
    /// two: swinging the waist straight across sweeps the forearm through the ball.
    fn ball_between_two_reaches() -> (Robot, Collider, Joints, Joints) {
        let (v, t) = sphere_mesh(Point3::origin(), 0.09, 24);
        let ball = Collider::new(&v, &t).expect("closed ball");
        let deg = |q: [f64; 6]| q.map(f64::to_radians);
        let left = deg([90.0, 40.0, 10.0, 0.0, 60.0, 0.0]);
        let right = deg([-90.0, 40.0, 10.0, 0.0, 60.0, 0.0]);
        (Robot::default(), ball, left, right)
    }

    #[test]
    fn a_detour_goes_around_what_the_straight_move_hits_and_is_the_same_every_time() {
        let (robot, ball, left, right) = ball_between_two_reaches();
        let cell = Cell {
            robot: &robot,
            solid: ball.clone(),
            centre: Point3::new(0.45, 0.0, 0.25),
            yaw: 0.0,
            positioner: Positioner::None,
        };
        let planner = Planner::new(cell, PlanOptions::default());
        let pose = |q: Joints| Pose { q, positioner: [0.0, 0.0] };
        assert!(
            planner.sweep(&pose(left), &pose(left)).is_none()
                && planner.sweep(&pose(right), &pose(right)).is_none()
        );
        assert!(planner.sweep(&pose(left), &pose(right)).is_some(), "the straight swing must hit the ball");
        let via = planner.detour(&left, &right, [0.0, 0.0]).expect("a way around");
        assert!(!via.is_empty());
        let mut at = left;
        for q in via.iter().chain(std::iter::once(&right)) {
            assert_eq!(planner.sweep(&pose(at), &pose(*q)), None, "{at:?} → {q:?}");
            let range = |j: usize| robot.chain.joints[j].range;
            assert!((0..JOINTS).all(|j| range(j).contains(q[j])), "{q:?} out of range");
            at = *q;
        }
        // A fresh planner (no memo) answers the same.
        let again = Planner::new(planner.cell.clone(), PlanOptions::default());
        assert_eq!(again.detour(&left, &right, [0.0, 0.0]), Some(via));
    }

    #[test]
    fn no_detour_starts_from_a_pose_in_the_object() {
        let (robot, ball, left, _) = ball_between_two_reaches();
        let cell = Cell {
            robot: &robot,
            solid: ball.clone(),
            centre: robot.tip(&left),
            yaw: 0.0,
            positioner: Positioner::None,
        };
        let planner = Planner::new(cell, PlanOptions::default());
        assert_eq!(planner.detour(&left, &robot.home, [0.0, 0.0]), None);
    }
}
