//! Placing the object in the robot's world. The object is scaled uniformly so its largest
//! bounding-box edge is `size` metres, or kept at its own size in the file's units; its
//! *canonical* frame has the volume centroid at the origin and the file's axes. A placement turns
//! it about the vertical by `yaw` and puts the centroid at `centre` in the robot base frame:
//! `x_robot = Rz(yaw)·(scale·(x_file − centroid)) + centre = Rz(yaw)·(scale·x_file) + translation`.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::ObjectSize;
use crate::cut::CutLoop;
use crate::mesh::volume::bounding_box;
use crate::mesh::PreparedMesh;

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

    /// Canonical frame → robot frame.
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.centre.coords),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw),
        )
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
