//! The solid a surface bounds, when the surface does not say it plainly: shells that cross each
//! other, a shell that passes through itself, a filled hole whose fan cuts through the part. The
//! solid is the region of nonzero winding number (`w ≠ 0`: inside at least one shell, whichever
//! way it is wound; a cavity turned inwards brings `w` back to 0), rebuilt as one closed
//! 2-manifold by manifold-rust's robust engine: exact rationals, the arrangement of every triangle
//! against every other it meets, winding numbers per cell (Zhou, Grinspun, Zorin & Jacobson 2016).
//! Clean meshes never come here: `prepare` resolves only what its own checks flag.

use manifold_rust::manifold::Manifold;
use manifold_rust::types::{Error as ManifoldError, MeshGL64, WindingRule};
use nalgebra::Point3;

use super::Mesh;

/// A mesh as the robust engine holds it: imported once, then asked whether it intersects itself
/// and, if so, rebuilt.
pub(crate) struct Soup(Manifold);

impl Soup {
    /// Imports a closed mesh; an error if the engine does not find it geometrically closed.
    pub(crate) fn new(mesh: &Mesh) -> Result<Self, String> {
        let soup = Manifold::from_mesh_gl64_robust(&mesh_gl(mesh));
        match soup.status() {
            ManifoldError::NoError => Ok(Self(soup)),
            status => Err(format!("the robust engine refuses the surface ({status:?})")),
        }
    }

    /// Whether two triangles of the mesh cross, overlap or coincide (beyond sharing edges and
    /// vertices), decided with exact predicates.
    pub(crate) fn intersects_itself(&self) -> bool {
        self.0.has_self_intersections()
    }

    /// The solid of nonzero winding number as a fresh closed mesh.
    pub(crate) fn solid(&self) -> Result<Mesh, String> {
        let solid = self.0.rebuild_solid(WindingRule::Nonzero);
        if solid.status() != ManifoldError::NoError {
            return Err(format!("the robust engine could not rebuild the solid ({:?})", solid.status()));
        }
        let gl = solid.get_mesh_gl64(-1);
        let stride = gl.num_prop as usize;
        if stride < 3 {
            return Err("the rebuilt solid has no positions".to_string());
        }
        let positions =
            gl.vert_properties.chunks_exact(stride).map(|p| Point3::new(p[0], p[1], p[2])).collect();
        let vertices = gl.vert_properties.len() / stride;
        let index = |v: u64| u32::try_from(v).ok().filter(|&v| (v as usize) < vertices);
        let triangles = gl
            .tri_verts
            .chunks_exact(3)
            .map(|t| Some([index(t[0])?, index(t[1])?, index(t[2])?]))
            .collect::<Option<Vec<[u32; 3]>>>()
            .ok_or("the rebuilt solid refers to a vertex it does not have")?;
        Ok(Mesh::new(positions, triangles))
    }
}

/// `mesh` in manifold-rust's interchange form, positions only.
pub(crate) fn mesh_gl(mesh: &Mesh) -> MeshGL64 {
    MeshGL64 {
        num_prop: 3,
        vert_properties: mesh.positions.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
        tri_verts: mesh.triangles.iter().flat_map(|t| t.map(u64::from)).collect(),
        ..MeshGL64::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{box_mesh, cube, merge};
    use crate::mesh::topology::analyse;
    use crate::mesh::volume::signed_volume;
    use approx::assert_relative_eq;

    #[test]
    fn two_crossing_boxes_become_their_union() {
        // [0,2]×[0,1]×[0,1] and [1,3]×[0.5,1.5]×[0,1]: 2 + 2 − 0.5 overlap.
        let a = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(2.0, 1.0, 1.0));
        let b = box_mesh(Point3::new(1.0, 0.5, 0.0), Point3::new(3.0, 1.5, 1.0));
        let both = merge(&[a, b]);
        assert_relative_eq!(signed_volume(&both), 4.0, epsilon = 1e-12);
        let soup = Soup::new(&both).unwrap();
        assert!(soup.intersects_itself());
        let union = soup.solid().unwrap();
        assert!(analyse(&union).is_closed());
        assert_relative_eq!(signed_volume(&union), 3.5, epsilon = 1e-12);
    }

    #[test]
    fn a_clean_cube_does_not_intersect_itself_and_an_open_one_is_refused() {
        assert!(!Soup::new(&cube()).unwrap().intersects_itself());
        let open = crate::mesh::test_shapes::with_open_top(cube());
        assert!(Soup::new(&open).is_err());
    }
}
