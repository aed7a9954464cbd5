//! Standard Denavit–Hartenberg chain: link `i` is `T_i = Rz(θ_i + offset_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)`.
//!
//! Frame `i` (after link `i`) carries joint `i + 1`: its z axis is that joint's axis and its origin a
//! point on it, so frame 0 (the base) carries the waist. Forward kinematics multiplies the links in
//! order and keeps every intermediate frame, because CCD needs each joint's axis and collision
//! checks need each link's pose.

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::tool::Tool;

/// Number of revolute joints of the arm.
pub(crate) const JOINTS: usize = 6;

/// Joint angles in radians, waist first.
pub type Joints = [f64; JOINTS];

/// Closed interval of allowed joint angles, radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointRange {
    /// Smallest allowed angle, radians.
    pub min: f64,
    /// Largest allowed angle, radians.
    pub max: f64,
}

impl JointRange {
    /// The range `min ..= max`.
    pub const fn new(min: f64, max: f64) -> Self {
        Self { min, max }
    }

    /// Symmetric range `±half`.
    pub const fn symmetric(half: f64) -> Self {
        Self { min: -half, max: half }
    }

    /// Whether `q` is allowed.
    pub fn contains(&self, q: f64) -> bool {
        q >= self.min && q <= self.max
    }

    /// Nearest allowed angle; NaN becomes `min`, so a solution never leaves the range.
    pub fn clamp(&self, q: f64) -> f64 {
        q.max(self.min).min(self.max)
    }

    /// The allowed angle that realises the rotation `q` best: `q` itself or `q ± 2π` when one of
    /// them is in range (the smallest move from `from` wins), otherwise the bound nearest to `q`
    /// measured around the circle, since a turn of 2π is the same pose.
    pub fn best_equivalent(&self, q: f64, from: f64) -> f64 {
        let tau = std::f64::consts::TAU;
        let mut best: Option<f64> = None;
        for candidate in [q, q - tau, q + tau] {
            if self.contains(candidate) && best.is_none_or(|b| (candidate - from).abs() < (b - from).abs()) {
                best = Some(candidate);
            }
        }
        best.unwrap_or_else(|| {
            if circular_distance(self.min, q) < circular_distance(self.max, q) {
                self.min
            } else {
                self.max
            }
        })
    }
}

/// Angular distance between two angles, in `[0, π]`.
pub(crate) fn circular_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// One revolute joint with its standard-DH link parameters and its limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DhJoint {
    /// Added to the joint angle before the `Rz` rotation, radians.
    pub offset: f64,
    /// Translation along the previous z, metres.
    pub d: f64,
    /// Translation along the new x, metres.
    pub a: f64,
    /// Twist about the new x, radians.
    pub alpha: f64,
    /// Allowed joint angles.
    pub range: JointRange,
    /// Maximum joint speed, rad/s.
    pub speed: f64,
    /// Maximum joint acceleration, rad/s².
    pub accel: f64,
}

impl DhJoint {
    /// `Rz(q + offset)·Tz(d)·Tx(a)·Rx(α)` as one isometry.
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        // Rz(θ)·Rx(α) as one quaternion from the half angles: (cos θ/2 + k sin θ/2)(cos α/2 +
        // i sin α/2). sin θ and cos θ follow from the half angle, so a joint costs two sin_cos
        // calls instead of three (forward kinematics is the planner's innermost loop).
        let (sh, ch) = ((q + self.offset) * 0.5).sin_cos();
        let (sa, ca) = half_twist(self.alpha);
        let rotation = UnitQuaternion::new_unchecked(Quaternion::new(ch * ca, ch * sa, sh * sa, sh * ca));
        let (s, c) = (2.0 * sh * ch, ch * ch - sh * sh);
        // Tz(d)·Tx(a) expressed after Rz: x has turned by θ, z has not.
        let translation = Translation3::new(self.a * c, self.a * s, self.d);
        Isometry3::from_parts(translation, rotation)
    }
}

/// `sin_cos(α/2)` of a link twist. Industrial arms' twists are 0 and ±90°: those are constants
/// here (the values `sin_cos` returns, see the test), which halves the trigonometry of forward
/// kinematics; any other twist is computed.
fn half_twist(alpha: f64) -> (f64, f64) {
    // sin(π/4) rounds one unit in the last place below cos(π/4), which is 1/√2 rounded.
    const SIN_PI_4: f64 = 0.7071067811865475;
    const COS_PI_4: f64 = std::f64::consts::FRAC_1_SQRT_2;
    if alpha == 0.0 {
        (0.0, 1.0)
    } else if alpha == std::f64::consts::FRAC_PI_2 {
        (SIN_PI_4, COS_PI_4)
    } else if alpha == -std::f64::consts::FRAC_PI_2 {
        (-SIN_PI_4, COS_PI_4)
    } else {
        (alpha * 0.5).sin_cos()
    }
}

/// All frames of one forward-kinematics evaluation: `frames[0]` is the base, `frames[i]` the frame
/// after link `i`, `frames[6]` the flange.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frames {
    pub frames: [Isometry3<f64>; JOINTS + 1],
}

impl Frames {
    pub fn flange(&self) -> &Isometry3<f64> {
        &self.frames[JOINTS]
    }

    /// Axis of joint `j` (0-based): a point on it and its unit direction, base frame.
    pub fn joint_axis(&self, j: usize) -> (Point3<f64>, Vector3<f64>) {
        let f = &self.frames[j];
        (f.translation.vector.into(), f.rotation * Vector3::z())
    }

    /// The tip of `tool`, base frame.
    pub fn tool_tip(&self, tool: &Tool) -> Point3<f64> {
        self.flange() * tool.tip()
    }

    /// The unit direction of `tool`'s needle, base frame.
    pub fn tool_axis(&self, tool: &Tool) -> Vector3<f64> {
        self.flange().rotation * tool.axis()
    }
}

/// A serial chain of six revolute DH joints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DhChain {
    /// Waist first.
    pub joints: [DhJoint; JOINTS],
}

impl DhChain {
    /// Every frame from the base to the flange for joint angles `q`.
    pub fn forward(&self, q: &Joints) -> Frames {
        let mut frames = [Isometry3::identity(); JOINTS + 1];
        for (i, joint) in self.joints.iter().enumerate() {
            frames[i + 1] = frames[i] * joint.transform(q[i]);
        }
        Frames { frames }
    }

    /// The flange pose only.
    pub fn flange(&self, q: &Joints) -> Isometry3<f64> {
        *self.forward(q).flange()
    }

    /// True when every joint is inside its range.
    pub fn contains(&self, q: &Joints) -> bool {
        self.joints.iter().zip(q).all(|(j, &v)| j.range.contains(v))
    }

    /// Number of joints outside their range.
    pub fn violations(&self, q: &Joints) -> usize {
        self.joints.iter().zip(q).filter(|(j, &v)| !j.range.contains(v)).count()
    }

    /// Every joint clamped into its range.
    pub fn clamp(&self, q: &Joints) -> Joints {
        std::array::from_fn(|i| self.joints[i].range.clamp(q[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn the_constant_twists_are_what_sin_cos_gives() {
        for alpha in [0.0, PI / 2.0, -PI / 2.0, 0.3, -2.0] {
            assert_eq!(half_twist(alpha), (alpha * 0.5).sin_cos(), "α = {alpha}");
        }
    }

    #[test]
    fn range_contains_and_clamps() {
        let r = JointRange::new(-1.0, 2.0);
        assert!(r.contains(-1.0) && r.contains(2.0) && !r.contains(2.1));
        assert_eq!(r.clamp(3.0), 2.0);
        assert_eq!(r.clamp(-3.0), -1.0);
        assert_eq!(r.clamp(0.5), 0.5);
    }

    #[test]
    fn best_equivalent_wraps_and_picks_circular_nearest_bound() {
        let r = JointRange::symmetric(165f64.to_radians());
        // 200° is -160°, which is allowed.
        assert_relative_eq!(
            r.best_equivalent(200f64.to_radians(), 0.0),
            -160f64.to_radians(),
            epsilon = 1e-12
        );
        let r = JointRange::new(-PI / 2.0, PI / 2.0);
        // 170° is nearer to +90° than to -90° around the circle.
        assert_eq!(r.best_equivalent(170f64.to_radians(), 0.0), PI / 2.0);
        assert_eq!(r.best_equivalent(-100f64.to_radians(), 0.0), -PI / 2.0);
    }

    #[test]
    fn link_transform_matches_matrix_product() {
        let j = DhJoint {
            offset: 0.3,
            d: 0.2,
            a: 0.1,
            alpha: -0.7,
            range: JointRange::symmetric(PI),
            speed: 1.0,
            accel: 1.0,
        };
        let q = 0.4;
        let expected = Isometry3::rotation(Vector3::z() * (q + j.offset))
            * Isometry3::translation(0.0, 0.0, j.d)
            * Isometry3::translation(j.a, 0.0, 0.0)
            * Isometry3::rotation(Vector3::x() * j.alpha);
        assert_relative_eq!(j.transform(q).to_homogeneous(), expected.to_homogeneous(), epsilon = 1e-14);
    }
}
