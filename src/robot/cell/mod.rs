//! The robot cell: where the object is and what holds it. The object is scaled uniformly so its
//! largest bounding-box edge is `size` metres, or kept at its own size in the file's units; its
//! *canonical* frame has the volume centroid at the origin and the file's axes. A placement turns
//! it about the vertical by `yaw` and puts the centroid at `centre` in the robot base frame:
//! `x_robot = Rz(yaw)·(scale·(x_file − centroid)) + centre = Rz(yaw)·(scale·x_file) + translation`;
//! a positioner then turns it about the centroid ([`object_to_robot`], the one place this
//! transform is built). [`placement`] searches the centre and yaw.

pub mod placement;
mod positioner;

pub(crate) use positioner::tilt_axis;
pub use positioner::{Positioner, PositionerAngles, PositionerAxis, TILT_TURN, TURNTABLE};

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use serde::Serialize;

use super::{Collider, Robot};
use crate::cut::CutLoop;
use crate::mesh::volume::bounding_box;
use crate::mesh::PreparedMesh;

/// Canonical frame → robot frame for an object whose centroid is at `centre`, turned by `yaw`
/// about the vertical, held by `positioner` at `angles`.
pub fn object_to_robot(
    centre: &Point3<f64>,
    yaw: f64,
    positioner: &Positioner,
    angles: &PositionerAngles,
) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(centre.coords), positioner.rotation(centre, yaw, angles))
}

/// The object in the cell, as the planner sees it: its solid (canonical frame) with the centroid
/// at `centre`, turned by `yaw`, held by `positioner`.
#[derive(Debug, Clone)]
pub(crate) struct Cell<'a> {
    /// The arm.
    pub(crate) robot: &'a Robot,
    /// The object's solid, canonical frame.
    pub(crate) solid: Collider,
    /// The placed centroid, robot frame: the positioner's axes pass through it.
    pub(crate) centre: Point3<f64>,
    /// Turn of the object about the vertical with the positioner at zero, radians.
    pub(crate) yaw: f64,
    /// What holds the object.
    pub(crate) positioner: Positioner,
}

impl Cell<'_> {
    /// Canonical frame → robot frame with the positioner at `angles`.
    pub(crate) fn isometry(&self, angles: &PositionerAngles) -> Isometry3<f64> {
        object_to_robot(&self.centre, self.yaw, &self.positioner, angles)
    }
}

/// How big the object is in the cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ObjectSize {
    /// Scaled so that its largest bounding-box edge is this many metres (`--size M`).
    Fit(f64),
    /// The file's own size, one file unit being one `keep` (`--size keep --units U`).
    Keep {
        /// What one file unit is.
        keep: Units,
    },
}

impl ObjectSize {
    /// Metres per file unit for an object whose largest bounding-box edge is `extent` file units.
    pub fn scale(self, extent: f64) -> f64 {
        match self {
            Self::Fit(size) if extent > 0.0 => size / extent,
            Self::Fit(_) => 1.0,
            Self::Keep { keep } => keep.metres(),
        }
    }
}

impl std::fmt::Display for ObjectSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Fit(size) => write!(f, "{size}"),
            Self::Keep { .. } => f.write_str("keep"),
        }
    }
}

/// What one file unit is, for `--size keep`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Metres (what exporters of real-size models write).
    #[default]
    M,
    /// Centimetres.
    Cm,
    /// Millimetres (most CAD parts).
    Mm,
    /// Inches.
    In,
}

impl Units {
    /// Lower-case name, as on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::M => "m",
            Self::Cm => "cm",
            Self::Mm => "mm",
            Self::In => "in",
        }
    }

    /// Metres in one unit.
    pub fn metres(self) -> f64 {
        match self {
            Self::M => 1.0,
            Self::Cm => 0.01,
            Self::Mm => 0.001,
            Self::In => 0.0254,
        }
    }
}

/// The file → robot transform of one placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Metres per file unit.
    pub scale: f64,
    /// Volume centroid, file coordinates.
    pub centroid: Point3<f64>,
    /// Turn about the vertical through the centroid, radians.
    pub yaw: f64,
    /// Where the centroid goes, robot frame, metres.
    pub centre: Point3<f64>,
}

impl Placement {
    /// Scales the object's largest box edge to `size` and puts its centroid at `centre`, unturned.
    pub fn new(prepared: &PreparedMesh, size: f64, centre: Point3<f64>) -> Self {
        Self::sized(prepared, ObjectSize::Fit(size), centre)
    }

    /// Sizes the object as `size` says and puts its centroid at `centre`, unturned.
    pub(crate) fn sized(prepared: &PreparedMesh, size: ObjectSize, centre: Point3<f64>) -> Self {
        let (lo, hi) = bounding_box(&prepared.mesh.positions);
        let scale = size.scale((hi - lo).max());
        Self { scale, centroid: prepared.mass.centroid, yaw: 0.0, centre }
    }

    /// The same scale, at another centre and yaw.
    pub fn moved(&self, centre: Point3<f64>, yaw: f64) -> Self {
        Self { centre, yaw, ..*self }
    }

    /// A file point in the canonical frame (scaled, centroid at the origin).
    pub fn canonical(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from((p - self.centroid) * self.scale)
    }

    /// The cut loops of the file in the canonical frame.
    pub(crate) fn canonical_loops(&self, loops: &[CutLoop]) -> Vec<CutLoop> {
        loops
            .iter()
            .map(|l| CutLoop { points: l.points.iter().map(|p| self.canonical(p)).collect(), ..l.clone() })
            .collect()
    }

    /// Canonical frame → robot frame, held by `positioner` at `angles`.
    pub fn object_to_robot(&self, positioner: &Positioner, angles: &PositionerAngles) -> Isometry3<f64> {
        object_to_robot(&self.centre, self.yaw, positioner, angles)
    }

    /// Canonical frame → robot frame on a fixed table.
    pub fn isometry(&self) -> Isometry3<f64> {
        self.object_to_robot(&Positioner::None, &[0.0, 0.0])
    }

    /// A file point in the robot frame.
    pub fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        self.isometry() * self.canonical(p)
    }

    /// `translation` of `x_robot = Rz(yaw)·(scale·x_file) + translation`.
    pub fn translation(&self) -> Vector3<f64> {
        self.apply(&Point3::origin()).coords
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::UnitQuaternion;

    #[test]
    fn the_row_transform_reproduces_every_point() {
        let placement = Placement {
            scale: 0.5,
            centroid: Point3::new(1.0, 2.0, 3.0),
            yaw: 0.3,
            centre: Point3::new(0.3, 0.0, 0.3),
        };
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), placement.yaw);
        for p in [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 2.0, 3.0), Point3::new(-4.0, 5.5, 0.25)] {
            let by_row = rz * (p.coords * placement.scale) + placement.translation();
            assert_relative_eq!(placement.apply(&p).coords, by_row, epsilon = 1e-14);
        }
        assert_relative_eq!(placement.apply(&placement.centroid), placement.centre, epsilon = 1e-15);
    }
}
