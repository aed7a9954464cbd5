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
