//! The figures along the straight moves, at every sample and midway between two (where the arm
//! interpolates in joint space): the tip's distance from its segment, the needle's distance from
//! the cut plane inside the object, and its angle from the desired direction.

use nalgebra::Point3;

use crate::robot::collision::Capsule;
use crate::robot::dh::Joints;
use crate::robot::plan::{LinearMove, Planner};

/// The figures of the executed straight moves, measured at every sample and midway between two.
#[derive(Debug, Default)]
pub(super) struct AlongCut {
    pub(super) max_path: f64,
    /// Σ deviation × length and Σ length of the tip's segments.
    pub(super) weighted_path: f64,
    pub(super) length: f64,
    pub(super) max_plane: f64,
    pub(super) max_direction: f64,
    pub(super) measured: bool,
}

/// What one pose of a straight move gives: the tip's distance from the segment, the needle's
/// largest distance from the cut plane inside the object, and the needle's angle from the
/// desired direction (radians).
struct Deviation {
    path: f64,
    plane: f64,
    direction: f64,
}

impl AlongCut {
    /// Adds `motion`, whose tip is on the cut (cut and back moves: `tip_in`) or goes in and out
    /// of it (plunge and retract).
    pub(super) fn add(&mut self, planner: &Planner, motion: &LinearMove, tip_in: bool) {
        let robot = planner.robot();
        let solid = planner.solid(planner.angle_index(&motion.positioner));
        let line = &motion.line;
        let at = |q: &Joints, s: f64| {
            let frames = robot.chain.forward(q);
            let tip = frames.tool_tip(&robot.tool);
            let needle =
                Capsule { a: frames.flange() * Point3::origin(), b: tip, radius: robot.needle_radius };
            Deviation {
                path: (tip - Capsule { a: line.from, b: line.to, radius: 0.0 }.nearest_segment_point(&tip))
                    .norm(),
                plane: solid.needle_plane_deviation(&needle, tip_in),
                direction: frames.tool_axis(&robot.tool).dot(&line.goal(s)).clamp(-1.0, 1.0).acos(),
            }
        };
        let length = line.length();
        let mut previous = at(&motion.q[0], 0.0);
        self.note(&previous);
        for k in 1..motion.q.len() {
            let (q0, q1) = (motion.q[k - 1], motion.q[k]);
            let (s0, s1) = (motion.s[k - 1], motion.s[k]);
            // Midway in joint space: where the arm is between two samples.
            let middle = at(&std::array::from_fn(|j| 0.5 * (q0[j] + q1[j])), 0.5 * (s0 + s1));
            let next = at(&q1, s1);
            let step = (s1 - s0) * length;
            self.weighted_path += step * (previous.path + 2.0 * middle.path + next.path) / 4.0;
            self.length += step;
            self.note(&middle);
            self.note(&next);
            previous = next;
        }
        self.measured = true;
    }

    fn note(&mut self, d: &Deviation) {
        self.max_path = self.max_path.max(d.path);
        self.max_plane = self.max_plane.max(d.plane);
        self.max_direction = self.max_direction.max(d.direction);
    }
}
