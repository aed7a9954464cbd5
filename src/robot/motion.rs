//! Joint-space motion between targets: timing and sampling.
//!
//! The arm moves from one joint vector to the next by linear interpolation in joint space with all
//! joints arriving together, so a segment lasts as long as its slowest joint needs:
//! `max_i |Δq_i| / speed_i`. The cycle time is the sum over segments.

use super::dh::{DhChain, Joints};

/// Duration of the move `from → to` at full joint speed, seconds.
pub(crate) fn segment_time(chain: &DhChain, from: &Joints, to: &Joints) -> f64 {
    chain
        .joints
        .iter()
        .zip(from.iter().zip(to))
        .map(|(j, (a, b))| (b - a).abs() / j.speed)
        .fold(0.0, f64::max)
}

/// Total time of visiting `path` in order, seconds.
pub(crate) fn cycle_time(chain: &DhChain, path: &[Joints]) -> f64 {
    path.windows(2).map(|w| segment_time(chain, &w[0], &w[1])).sum()
}

/// Interior joint vectors of `from → to`, one every `step` radians of the largest joint change
/// (the endpoints are not included: they are checked as targets).
pub(crate) fn interpolation_samples<'a>(
    from: &'a Joints,
    to: &Joints,
    step: f64,
) -> impl Iterator<Item = Joints> + 'a {
    let largest = from.iter().zip(to).map(|(a, b)| (b - a).abs()).fold(0.0, f64::max);
    let count = if step > 0.0 && largest.is_finite() { (largest / step).ceil() as usize } else { 1 };
    let to = *to;
    (1..count).map(move |k| {
        let t = k as f64 / count as f64;
        std::array::from_fn(|i| from[i] + (to[i] - from[i]) * t)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::irb120::IRB120;

    #[test]
    fn the_slowest_joint_sets_the_segment_time() {
        let a = [0.0; 6];
        let mut b = [0.0; 6];
        b[0] = 250f64.to_radians(); // one second at 250 °/s
        b[5] = 210f64.to_radians(); // half a second at 420 °/s
        assert!((segment_time(&IRB120, &a, &b) - 1.0).abs() < 1e-12);
        assert!((cycle_time(&IRB120, &[a, b, a]) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn samples_are_spaced_by_the_step() {
        let a = [0.0; 6];
        let b = [0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
        let s: Vec<_> = interpolation_samples(&a, &b, 0.02).collect();
        assert_eq!(s.len(), 4);
        assert!((s[0][0] - 0.02).abs() < 1e-15 && (s[3][0] - 0.08).abs() < 1e-15);
        assert_eq!(interpolation_samples(&a, &a, 0.02).count(), 0);
    }
}
