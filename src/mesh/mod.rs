//! The triangle mesh and everything about it that does not depend on a plane: reading OBJ, STL,
//! PLY, OFF and glTF (turned z-up), saving OBJ, welding and repairing real-world files, and the
//! volume integrals (eq. 1 of the thesis).

use nalgebra::Point3;

mod boundary_weld;
pub(crate) mod buckets;
mod buffer;
mod error;
pub mod formats;
mod frame;
pub(crate) mod load;
pub(crate) mod nesting;
pub(crate) mod obj;
pub(crate) mod prepare;
pub(crate) mod repair;
pub(crate) mod resolve;
pub(crate) mod t_junction;
pub(crate) mod topology;
mod up;
pub(crate) mod volume;
pub(crate) mod weld;

#[cfg(test)]
pub(crate) mod test_shapes;

pub(crate) use buffer::headroom;
pub use error::MeshError;
pub use frame::Frame;
pub use load::{parse_bytes, read_mesh, read_mesh_z_up, DEFAULT_MAX_INPUT_MB};
pub use obj::save_obj;
pub use prepare::{load, prepare, resolve, PreparedMesh, MAX_INVENTED_SURFACE};
pub use up::Axis;
pub use volume::bounding_box;

/// An indexed triangle mesh. Triangles are counter-clockwise seen from outside when the mesh
/// is oriented (the signed volume is then positive).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Point3<f64>>,
    /// Corner indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// A mesh of these vertices and triangles.
    pub fn new(positions: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Self {
        Self { positions, triangles }
    }

    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [Point3<f64>; 3] {
        let [a, b, c] = self.triangles[t];
        [self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]]
    }
}
