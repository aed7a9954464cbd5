//! How long a motion takes on a controller: every axis within its speed and acceleration limits,
//! and every move from rest to rest (an exact stop between moves, ABB's `fine` zone, URScript's
//! blend radius 0).
//!
//! - A joint move (transit, turn, return) is a straight line in joint space: every axis follows
//!   one trapezoidal profile of the move's share, so all of them start and end together and the
//!   line that was checked for collisions is the line driven ([`JointProfile`]).
//! - A straight move (cut, back, plunge, retract) is a fixed path through its solved samples,
//!   the joints and the tip's distance along its segment. It is timed by TOPP-RA's two passes
//!   ([`time_optimal`]): backwards, the largest squared path speed at each grid point from which
//!   the end is still reached at rest; forwards, the largest acceleration that stays inside.
//!
//! The samples a reader gets are checkable by finite differences: between two samples every axis
//! moves at most its speed limit, and the difference of two such speeds over their mean step is
//! at most its acceleration limit, the moves' ends at rest included ([`difference_ratios`]).

mod path;
mod profile;

pub(crate) use path::{time_optimal, PathLimit};
pub(crate) use profile::JointProfile;

use super::dh::JOINTS;

/// The cell's axes: the arm's six joints, then the positioner's two.
pub(crate) const AXES: usize = JOINTS + 2;

/// Speed (rad/s) and acceleration (rad/s²) limits of the cell's axes; an axis the cell does not
/// have has infinite limits (it never moves).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AxisLimits {
    pub(crate) speed: [f64; AXES],
    pub(crate) accel: [f64; AXES],
}

/// The highest speed and acceleration over `points` as shares of `limits` (per coordinate, the
/// highest share), `steps[k]` the time from point `k − 1` to point `k` (`steps[0]` unused): the
/// speed between two points is their difference over their step, the acceleration at a point the
/// difference of the speeds on either side over the mean of the two steps. The motion starts and
/// ends at rest: before the first point and after the last the speed is 0 over a step of 0. Steps
/// of no time (a point repeated) are passed over. (Steps, not times: the differences of a long
/// motion's times would lose digits that the steps within a move keep.)
pub(crate) fn difference_ratios<const N: usize>(
    steps: &[f64],
    points: &[[f64; N]],
    speed: &[f64; N],
    accel: &[f64; N],
) -> (f64, f64) {
    let mut speeds: Vec<([f64; N], f64)> = vec![([0.0; N], 0.0)];
    let mut speed_ratio = 0.0_f64;
    for k in 1..points.len().min(steps.len()) {
        let dt = steps[k];
        if dt <= 0.0 {
            continue;
        }
        let v: [f64; N] = std::array::from_fn(|j| (points[k][j] - points[k - 1][j]) / dt);
        for j in 0..N {
            speed_ratio = speed_ratio.max(v[j].abs() / speed[j]);
        }
        speeds.push((v, dt));
    }
    speeds.push(([0.0; N], 0.0));
    let mut accel_ratio = 0.0_f64;
    for pair in speeds.windows(2) {
        let ((v0, dt0), (v1, dt1)) = (pair[0], pair[1]);
        let mean = 0.5 * (dt0 + dt1);
        if mean <= 0.0 {
            continue;
        }
        for j in 0..N {
            accel_ratio = accel_ratio.max((v1[j] - v0[j]).abs() / mean / accel[j]);
        }
    }
    (speed_ratio, accel_ratio)
}

/// The steps between consecutive `times` (the first 0).
pub(crate) fn steps(times: &[f64]) -> Vec<f64> {
    std::iter::once(0.0).chain(times.windows(2).map(|w| w[1] - w[0])).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_acceleration_from_rest_is_at_its_limit_and_no_more() {
        // q = t² (acceleration 2) sampled every 0.1 s up to 1 s, then held: the last step's
        // speed 1.9 stops in one step of 0.1 s, which is what the end at rest asks.
        let times: Vec<f64> = (0..=10).map(|k| k as f64 * 0.1).collect();
        let points: Vec<[f64; 1]> = times.iter().map(|t| [t * t]).collect();
        let (speed, accel) = difference_ratios(&steps(&times), &points, &[2.0], &[2.0]);
        assert!((speed - 0.95).abs() < 1e-12, "{speed}");
        // The stop at the end: 1.9 over half a step of 0.1 s.
        assert!((accel - 19.0).abs() < 1e-9, "{accel}");
        let stopped: Vec<[f64; 1]> = vec![[0.0], [0.01], [0.03], [0.04]];
        let (_, accel) = difference_ratios(&[0.0, 0.1, 0.1, 0.1], &stopped, &[1.0], &[2.0]);
        // 0.1 m/s reached from rest within half a step: 2 m/s², the limit.
        assert!((accel - 1.0).abs() < 1e-12, "{accel}");
    }
}
