//! What holds the object: nothing, a turntable (one axis about the vertical through the placed
//! centroid) or a tilt-and-turn positioner (a horizontal tilt axis through the centroid, facing the
//! robot, carrying a turn axis along the plate's normal, like ABB's IRBP A). Its axes are the
//! cell's q7 (and q8). It moves only while the needle is out of the material, and the planner
//! tries its angles on a grid: every `step` of each axis.

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::robot::JointRange;

/// Positioner axis angles, q7 then q8, radians (0 where the positioner has no such axis).
pub type PositionerAngles = [f64; 2];

/// One positioner axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PositionerAxis {
    /// Allowed angles, radians.
    pub range: JointRange,
    /// Speed, rad/s.
    pub speed: f64,
    /// Acceleration, rad/s².
    pub accel: f64,
    /// Angles tried per target: every `step` radians over the range, radians.
    pub step: f64,
}

impl PositionerAxis {
    /// The angles tried, ascending, 0 among them.
    pub(crate) fn angles(&self) -> Vec<f64> {
        let below = (-self.range.min / self.step).floor() as i64;
        let above = (self.range.max / self.step).floor() as i64;
        // A full turn's two ends are the same pose: keep one of them.
        let full = self.range.max - self.range.min >= std::f64::consts::TAU - 1e-9;
        let first = if full { -below + 1 } else { -below };
        (first..=above).map(|k| k as f64 * self.step).collect()
    }
}

/// What holds the object, with its axes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Positioner {
    /// A fixed table.
    #[default]
    None,
    /// A rotary table: q7 turns the object about the vertical through its placed centroid.
    Turntable {
        /// The turn axis.
        turn: PositionerAxis,
    },
    /// A two-axis positioner: q7 tilts the plate about the horizontal axis through the placed
    /// centroid that is square to the line from the robot's waist axis to it, q8 turns the object
    /// about the plate's normal (the vertical at q7 = 0).
    TiltTurn {
        /// The tilt axis (q7).
        tilt: PositionerAxis,
        /// The turn axis (q8).
        turn: PositionerAxis,
    },
}

/// A turn axis for objects of a few kilograms: ±180°, 90 °/s reached in half a second (180 °/s²,
/// a choice: makers of positioners publish speeds, not accelerations), angles tried every 15°.
const TURN: PositionerAxis =
    PositionerAxis { range: JointRange::symmetric(PI), speed: FRAC_PI_2, accel: PI, step: PI / 12.0 };

/// A rotary table (`--positioner turntable`).
pub const TURNTABLE: Positioner = Positioner::Turntable { turn: TURN };

/// A tilt-and-turn positioner (`--positioner tilt-turn`) in the style of ABB's IRBP A: tilt ±90°
/// at 60 °/s reached in half a second (120 °/s²), tried every 30°; turn as the turntable's. The
/// speeds are below a small industrial positioner's rating (IRBP A-250: 150 °/s tilt, 180 °/s
/// turn), as for a fixture carrying a part that must not shift.
pub const TILT_TURN: Positioner = Positioner::TiltTurn {
    tilt: PositionerAxis {
        range: JointRange::symmetric(FRAC_PI_2),
        speed: PI / 3.0,
        accel: 2.0 * PI / 3.0,
        step: PI / 6.0,
    },
    turn: TURN,
};

impl Positioner {
    /// Lower-case name, as on the command line.
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Turntable { .. } => "turntable",
            Self::TiltTurn { .. } => "tilt-turn",
        }
    }

    /// Whether an axis turns the object about the vertical at zero tilt, so a placement search
    /// need not search the yaw.
    pub(crate) fn turns(&self) -> bool {
        !matches!(self, Self::None)
    }

    /// Whether the object can be tilted, so its lowest point depends on the angles.
    pub(crate) fn tilts(&self) -> bool {
        matches!(self, Self::TiltTurn { .. })
    }

    /// The angle combinations the planner tries: the grid of every axis' angles. The untilted
    /// ones come first, then tilts by size, so ties go to the least tilt; turn angles ascending.
    pub(crate) fn settings(&self) -> Vec<PositionerAngles> {
        match *self {
            Self::None => vec![[0.0, 0.0]],
            Self::Turntable { turn } => turn.angles().into_iter().map(|a| [a, 0.0]).collect(),
            Self::TiltTurn { tilt, turn } => {
                let mut tilts = tilt.angles();
                tilts.sort_by(|a, b| a.abs().total_cmp(&b.abs()).then(a.total_cmp(b)));
                let turns = turn.angles();
                tilts.iter().flat_map(|&t| turns.iter().map(move |&u| [t, u])).collect()
            }
        }
    }

    /// Speed (rad/s) and acceleration (rad/s²) limits of q7 and q8; infinite for an axis it does
    /// not have (which never moves).
    pub(crate) fn limits(&self) -> ([f64; 2], [f64; 2]) {
        let none = f64::INFINITY;
        match self {
            Self::None => ([none; 2], [none; 2]),
            Self::Turntable { turn } => ([turn.speed, none], [turn.accel, none]),
            Self::TiltTurn { tilt, turn } => ([tilt.speed, turn.speed], [tilt.accel, turn.accel]),
        }
    }

    /// The largest turn of any object point about the centroid when the axes move from `a` to `b`,
    /// radians (an upper bound: the sum of the axes' turns).
    pub(crate) fn sweep_angle(&self, a: &PositionerAngles, b: &PositionerAngles) -> f64 {
        (b[0] - a[0]).abs() + (b[1] - a[1]).abs()
    }

    /// The object's turn in the robot frame at `angles` for an object placed at `centre` turned by
    /// `yaw` about the vertical.
    pub(crate) fn rotation(
        &self,
        centre: &Point3<f64>,
        yaw: f64,
        angles: &PositionerAngles,
    ) -> UnitQuaternion<f64> {
        match self {
            Self::None => UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            Self::Turntable { .. } => UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw + angles[0]),
            Self::TiltTurn { .. } => {
                let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw + angles[1]);
                UnitQuaternion::from_axis_angle(&tilt_axis(centre), angles[0]) * turn
            }
        }
    }
}

/// The tilt axis of a positioner whose centre is at `centre`: horizontal and square to the line
/// from the waist axis to the centre (so tilting turns the object's top toward the robot), the y
/// axis for a centre on the waist axis.
pub(crate) fn tilt_axis(centre: &Point3<f64>) -> Unit<Vector3<f64>> {
    Unit::try_new(Vector3::new(-centre.y, centre.x, 0.0), 1e-12).unwrap_or_else(Vector3::y_axis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn a_turntable_tries_every_fifteen_degrees_once_around() {
        let angles = TURNTABLE.settings();
        assert_eq!(angles.len(), 24);
        assert!(angles.contains(&[0.0, 0.0]));
        assert!(angles.windows(2).all(|w| w[0][0] < w[1][0]));
    }

    #[test]
    fn a_tilt_turn_positioner_tries_untilted_angles_first() {
        let settings = TILT_TURN.settings();
        assert_eq!(settings.len(), 7 * 24);
        assert!(settings[..24].iter().all(|s| s[0] == 0.0));
        assert!(settings.windows(2).all(|w| w[0][0].abs() <= w[1][0].abs()));
        assert_relative_eq!(settings.iter().map(|s| s[0]).fold(0.0, f64::max), FRAC_PI_2, epsilon = 1e-12);
    }

    #[test]
    fn the_tilt_turns_the_top_toward_the_robot() {
        let centre = Point3::new(0.4, 0.0, 0.3);
        let r = TILT_TURN.rotation(&centre, 0.0, &[FRAC_PI_2 / 3.0, 0.0]);
        // The object's top leans towards the waist axis (−x) or away, never sideways.
        let top = r * Vector3::z();
        assert_relative_eq!(top.y, 0.0, epsilon = 1e-12);
        assert!(top.x.abs() > 0.4);
        // Turning about the plate's normal keeps the normal where the tilt put it.
        let turned = TILT_TURN.rotation(&centre, 0.3, &[FRAC_PI_2 / 3.0, 1.0]);
        assert_relative_eq!(turned * Vector3::z(), top, epsilon = 1e-12);
        // Without a tilt it is the turntable.
        let flat = TILT_TURN.rotation(&centre, 0.3, &[0.0, 1.0]);
        assert_relative_eq!(flat, TURNTABLE.rotation(&centre, 0.3, &[1.0, 0.0]), epsilon = 1e-15);
    }

    #[test]
    fn each_axis_has_its_limits_and_absent_ones_never_bind() {
        assert_eq!(Positioner::None.limits().0, [f64::INFINITY; 2]);
        assert_eq!(TURNTABLE.limits(), ([FRAC_PI_2, f64::INFINITY], [PI, f64::INFINITY]));
        let (speed, accel) = TILT_TURN.limits();
        assert_relative_eq!(speed[0], PI / 3.0);
        assert_relative_eq!(accel[0], 2.0 * PI / 3.0);
        assert_eq!((speed[1], accel[1]), (FRAC_PI_2, PI));
    }
}
