//! Placing the object in the robot's world: scaled uniformly so its largest bounding-box edge is
//! `size` metres, with its volume centroid moved to `at` in the robot base frame. No rotation, so
//! the plane normal is the same in both frames and `x_robot = scale·x_file + translation`.

use nalgebra::{Point3, Vector3};

use crate::mesh::volume::bounding_box;
use crate::mesh::PreparedMesh;

/// The file → robot transform `x_robot = scale·x_file + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placement {
    pub scale: f64,
    pub translation: Vector3<f64>,
}

impl Placement {
    /// Scales the object's largest box edge to `size` and puts its centroid at `at`.
    pub(crate) fn new(prepared: &PreparedMesh, size: f64, at: Point3<f64>) -> Self {
        let (lo, hi) = bounding_box(&prepared.mesh.positions);
        let extent = (hi - lo).max();
        let scale = if extent > 0.0 { size / extent } else { 1.0 };
        Self { scale, translation: at.coords - prepared.mass.centroid.coords * scale }
    }

    pub(crate) fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(p.coords * self.scale + self.translation)
    }
}
