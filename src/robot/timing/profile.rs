//! A joint move as a controller drives it: the straight line in joint space from one pose to the
//! next, its share `s ∈ [0, 1]` on a trapezoidal profile (accelerate, cruise, decelerate) whose
//! top speed and acceleration are the largest every axis allows: `ṡ ≤ min_j v_j/|Δq_j|`,
//! `s̈ ≤ min_j a_j/|Δq_j|`. Every axis starts and ends together, and the fastest such move
//! along the line is this one (a bang-bang profile under a speed cap).

use super::{AxisLimits, AXES};

/// The timing of one joint move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointProfile {
    /// Largest acceleration of the share, 1/s².
    accel: f64,
    /// Largest speed of the share reached, 1/s.
    peak: f64,
    /// Duration of each ramp, seconds.
    ramp: f64,
    /// Duration of the whole move, seconds.
    pub(crate) duration: f64,
}

impl JointProfile {
    /// The move by `delta` (every axis' change) under `limits`; a move that changes nothing
    /// takes no time.
    pub(crate) fn new(delta: &[f64; AXES], limits: &AxisLimits) -> Self {
        let (mut speed, mut accel) = (f64::INFINITY, f64::INFINITY);
        for ((d, v), a) in delta.iter().zip(&limits.speed).zip(&limits.accel) {
            if *d != 0.0 {
                speed = speed.min(v / d.abs());
                accel = accel.min(a / d.abs());
            }
        }
        if !accel.is_finite() {
            return Self { accel: 0.0, peak: 0.0, ramp: 0.0, duration: 0.0 };
        }
        // The share covered by both ramps at full speed is speed²/accel; a short move turns
        // back at its middle before it reaches the speed.
        let (ramp, peak, cruise) = if speed * speed / accel >= 1.0 {
            let ramp = accel.recip().sqrt();
            (ramp, accel * ramp, 0.0)
        } else {
            (speed / accel, speed, (1.0 - speed * speed / accel) / speed)
        };
        Self { accel, peak, ramp, duration: 2.0 * ramp + cruise }
    }

    /// The time at which the move has covered the share `s`.
    pub(crate) fn time_at(&self, s: f64) -> f64 {
        if self.duration == 0.0 {
            return 0.0;
        }
        let ramp_share = 0.5 * self.peak * self.ramp;
        if s <= ramp_share {
            (2.0 * s.max(0.0) / self.accel).sqrt()
        } else if s <= 1.0 - ramp_share {
            self.ramp + (s - ramp_share) / self.peak
        } else {
            self.duration - (2.0 * (1.0 - s).max(0.0) / self.accel).sqrt()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{difference_ratios, steps};
    use super::*;

    fn limits() -> AxisLimits {
        AxisLimits { speed: [2.0; AXES], accel: [1.0; AXES] }
    }

    #[test]
    fn long_moves_cruise_and_short_ones_turn_back_halfway() {
        let mut delta = [0.0; AXES];
        // 10 rad at 2 rad/s and 1 rad/s²: 2 s up, 3 s at speed, 2 s down.
        delta[0] = 10.0;
        let long = JointProfile::new(&delta, &limits());
        assert!((long.duration - 7.0).abs() < 1e-12, "{}", long.duration);
        assert!((long.time_at(0.2) - 2.0).abs() < 1e-12);
        assert!((long.time_at(0.5) - 3.5).abs() < 1e-12);
        // 1 rad: 1 s up, 1 s down, never at speed.
        delta[0] = -1.0;
        let short = JointProfile::new(&delta, &limits());
        assert!((short.duration - 2.0).abs() < 1e-12, "{}", short.duration);
        assert!((short.time_at(0.5) - 1.0).abs() < 1e-12);
        assert_eq!(JointProfile::new(&[0.0; AXES], &limits()).duration, 0.0);
    }

    #[test]
    fn every_axis_ends_together_within_its_limits() {
        let mut delta = [0.0; AXES];
        (delta[0], delta[3], delta[6]) = (3.0, -0.5, 1.0);
        let mut limits = limits();
        limits.accel[6] = 0.1;
        let profile = JointProfile::new(&delta, &limits);
        // The positioner axis is the slowest: √(4·1/0.1) = 6.32 s.
        assert!((profile.duration - 40f64.sqrt()).abs() < 1e-12, "{}", profile.duration);
        let n = 400;
        let times: Vec<f64> = (0..=n).map(|k| profile.time_at(k as f64 / n as f64)).collect();
        let points: Vec<[f64; AXES]> =
            (0..=n).map(|k| std::array::from_fn(|j| delta[j] * k as f64 / n as f64)).collect();
        let (speed, accel) = difference_ratios(&steps(&times), &points, &limits.speed, &limits.accel);
        assert!(speed <= 1.0 + 1e-9 && accel <= 1.0 + 1e-9, "{speed} {accel}");
        assert!(accel > 0.99, "the slowest axis runs at its limit: {accel}");
    }
}
