//! The tool: a straight needle held by the flange. The needle's base sits at an offset from the
//! flange and may be turned (`--tool-offset X,Y,Z,RX,RY,RZ`, or the arm file's `tool_offset`), both
//! given in the controller's flange frame (ABB's tool0, UR's tool flange) as a program's tooldata
//! gives them; from its base the needle runs its length along its own z to the tip. The tool frame
//! (a program's TCP) is at the tip, z along the needle. Without an offset the needle lies on the
//! flange axis, and the roll about it is joint 6 alone; with one, the closed forms solve the flange
//! pose for the roll the planner's rule gives (see [`super::ik::offset`]).

use std::fmt;
use std::str::FromStr;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// Largest offset of the needle's base from the flange, metres, on each axis: a holder longer than
/// this is an arm of its own.
pub const MAX_OFFSET: f64 = 1.0;

/// Largest angle between the needle and the flange axis, degrees. The planner keeps joint 6 at
/// its rule's angle and solves the roll about the needle with the other joints; near a needle
/// square to the flange axis that roll no longer turns with the flange, and the solve would be
/// ill-conditioned.
pub const MAX_TILT_DEG: f64 = 60.0;

/// The needle's mount as a user gives it: its base in the controller's flange frame, metres, and
/// its turn, degrees, as fixed-axis rotations about x, then y, then z (`R = Rz·Ry·Rx`, RAPID's and
/// ROS' roll-pitch-yaw). All zero: the needle starts at the flange centre along its axis.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ToolOffset {
    /// Base of the needle, metres.
    pub xyz: [f64; 3],
    /// Turn of the needle, degrees.
    pub rxyz_deg: [f64; 3],
}

impl ToolOffset {
    /// Whether this is no offset at all.
    pub fn is_zero(&self) -> bool {
        self.xyz.iter().chain(&self.rxyz_deg).all(|&v| v == 0.0)
    }

    /// The mount as an isometry of the controller's flange frame.
    pub fn isometry(&self) -> Isometry3<f64> {
        let [rx, ry, rz] = self.rxyz_deg.map(f64::to_radians);
        Isometry3::from_parts(Translation3::from(self.xyz), UnitQuaternion::from_euler_angles(rx, ry, rz))
    }

    /// The offset of `X,Y,Z` (metres) or `X,Y,Z,RX,RY,RZ` (and degrees), checked.
    pub fn from_values(values: &[f64]) -> Result<Self, String> {
        let offset = match *values {
            [x, y, z] => Self { xyz: [x, y, z], rxyz_deg: [0.0; 3] },
            [x, y, z, rx, ry, rz] => Self { xyz: [x, y, z], rxyz_deg: [rx, ry, rz] },
            _ => {
                return Err(format!(
                    "{} numbers; give X,Y,Z in metres, or X,Y,Z,RX,RY,RZ with the turn in degrees",
                    values.len()
                ))
            }
        };
        offset.checked()
    }

    /// The offset, or what is out of its range (finite; within ±[`MAX_OFFSET`] m; the needle
    /// within [`MAX_TILT_DEG`] of the flange axis).
    pub fn checked(self) -> Result<Self, String> {
        if let Some(v) = self.xyz.iter().find(|v| !(v.is_finite() && v.abs() <= MAX_OFFSET)) {
            return Err(format!(
                "the needle's base {v} m from the flange is not within ±{MAX_OFFSET} m (give metres)"
            ));
        }
        if let Some(v) = self.rxyz_deg.iter().find(|v| !(v.is_finite() && v.abs() <= 360.0)) {
            return Err(format!("the turn {v}° is not an angle within ±360°"));
        }
        let axis = self.isometry().rotation * Vector3::z();
        let tilt = axis.z.clamp(-1.0, 1.0).acos().to_degrees();
        if tilt > MAX_TILT_DEG + 1e-9 {
            return Err(format!(
                "the needle is turned {tilt:.1}° from the flange axis; at most {MAX_TILT_DEG}° is supported \
                 (joint 6 keeps its angle and the other joints turn the needle about itself)"
            ));
        }
        Ok(self)
    }
}

impl FromStr for ToolOffset {
    type Err = String;

    /// `X,Y,Z` (metres) or `X,Y,Z,RX,RY,RZ` (and degrees).
    fn from_str(s: &str) -> Result<Self, String> {
        let values: Vec<f64> = s
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("'{s}' is not X,Y,Z[,RX,RY,RZ]: {e}"))?;
        Self::from_values(&values).map_err(|e| format!("'{s}': {e}"))
    }
}

impl fmt::Display for ToolOffset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [x, y, z] = self.xyz;
        let [rx, ry, rz] = self.rxyz_deg;
        write!(f, "{x},{y},{z},{rx},{ry},{rz}")
    }
}

/// The needle the arm holds, in the DH flange frame (where the kinematics put it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tool {
    /// Length of the needle from its base to its tip, metres.
    pub length: f64,
    /// The mount as given, in the controller's flange frame.
    pub offset: ToolOffset,
    /// The tool frame (tip, z along the needle) in the DH flange frame.
    tcp: Isometry3<f64>,
    /// The needle's base in the DH flange frame.
    base: Point3<f64>,
}

impl Tool {
    /// A needle of `length` mounted at `offset` on an arm whose controller's flange frame is the DH
    /// flange frame turned by `flange_turn` about z.
    pub fn new(length: f64, offset: ToolOffset, flange_turn: f64) -> Self {
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), flange_turn);
        let mount = Isometry3::from_parts(Translation3::identity(), turn) * offset.isometry();
        let tcp = mount * Isometry3::translation(0.0, 0.0, length);
        Self { length, offset, tcp, base: mount * Point3::origin() }
    }

    /// The tool frame in the controller's flange frame: a program's tooldata.
    pub fn in_controller_flange(&self) -> Isometry3<f64> {
        self.offset.isometry() * Isometry3::translation(0.0, 0.0, self.length)
    }

    /// The tool frame in the DH flange frame.
    pub fn tcp(&self) -> &Isometry3<f64> {
        &self.tcp
    }

    /// The needle's base in the DH flange frame.
    pub fn base(&self) -> Point3<f64> {
        self.base
    }

    /// The tip in the DH flange frame.
    pub fn tip(&self) -> Point3<f64> {
        self.tcp.translation.vector.into()
    }

    /// The needle's direction (unit) in the DH flange frame.
    pub fn axis(&self) -> Vector3<f64> {
        self.tcp.rotation * Vector3::z()
    }

    /// The tip's distance along the flange axis when the needle lies on it pointing away from the
    /// flange (the roll about the needle is then joint 6 alone); `None` for any other mount.
    pub fn on_flange_axis(&self) -> Option<f64> {
        let (tip, axis) = (self.tip(), self.axis());
        (tip.x == 0.0 && tip.y == 0.0 && axis == Vector3::z()).then_some(tip.z)
    }

    /// Largest distance of a point of the needle from the flange centre, metres.
    pub fn reach(&self) -> f64 {
        self.base.coords.norm().max(self.tip().coords.norm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn no_offset_is_the_needle_on_the_flange_axis_whatever_the_turn() {
        for turn in [0.0, PI, 1.0] {
            let tool = Tool::new(0.15, ToolOffset::default(), turn);
            assert_eq!(tool.on_flange_axis(), Some(0.15));
            assert_eq!((tool.base(), tool.reach()), (Point3::origin(), 0.15));
        }
    }

    #[test]
    fn a_turn_about_z_alone_keeps_the_needle_on_the_axis() {
        let offset: ToolOffset = "0,0,0.02,0,0,30".parse().unwrap();
        let length = Tool::new(0.1, offset, PI).on_flange_axis().expect("on the axis");
        assert!((length - 0.12).abs() < 1e-15, "{length}");
    }

    #[test]
    fn the_offset_is_in_the_controller_flange_frame() {
        // ABB's tool0 is the DH flange turned half a turn: x in tool0 is −x in the DH frame.
        let offset: ToolOffset = "0.05,0,0,0,30,0".parse().unwrap();
        let tool = Tool::new(0.1, offset, PI);
        assert!((tool.base() - Point3::new(-0.05, 0.0, 0.0)).norm() < 1e-15);
        let tilt = 30f64.to_radians();
        let tip = Point3::new(-0.05 - 0.1 * tilt.sin(), 0.0, 0.1 * tilt.cos());
        assert!((tool.tip() - tip).norm() < 1e-15, "{}", tool.tip());
        assert_eq!(tool.on_flange_axis(), None);
        assert!((tool.reach() - tip.coords.norm()).abs() < 1e-15);
    }

    #[test]
    fn offsets_parse_and_are_refused_outside_their_ranges() {
        let o: ToolOffset = "0.01, -0.02, 0.03".parse().unwrap();
        assert_eq!((o.xyz, o.rxyz_deg), ([0.01, -0.02, 0.03], [0.0; 3]));
        assert_eq!(o.to_string().parse::<ToolOffset>(), Ok(o));
        for (bad, says) in [
            ("1,2", "'1,2': 2 numbers"),
            ("0,0,0,0,0", "5 numbers; give X,Y,Z"),
            ("0,0,x", "not X,Y,Z"),
            ("0,0,150", "within ±1 m (give metres)"),
            ("0,0,NaN", "within ±1 m"),
            ("0,0,0,0,0,1e9", "within ±360°"),
            ("0,0,0,90,0,0", "turned 90.0°"),
            ("0,0,0,0,5e-324,inf", "within ±360°"),
        ] {
            let e = bad.parse::<ToolOffset>().unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }
}
