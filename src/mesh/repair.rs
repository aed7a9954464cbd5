//! Repairs that make a welded mesh closed: holes are closed by fanning each boundary loop from its
//! centroid. (Orienting shells by their nesting is in `nesting`.)

use nalgebra::{Point3, Vector3};

use super::topology::boundary_loops;
use super::Mesh;

/// The holes a fill closed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Filled {
    /// The length of each loop closed, in edges.
    pub lengths: Vec<usize>,
    /// The sum over the loops of their vector area `|½ Σ pᵢ × pᵢ₊₁|`: the area of a flat hole,
    /// the least area any fill of a curved one can have across its best plane, and close to 0
    /// for a slit whose two sides run back along each other (a seam that did not weld). It is
    /// how much surface the holes really miss, whatever the fan added.
    pub hole_area: f64,
}

/// Closes every boundary loop with a fan from a new vertex at the loop's centroid (one triangle
/// for a three-edge loop).
pub(crate) fn fill_holes(mesh: &mut Mesh) -> Result<Filled, String> {
    let loops = boundary_loops(mesh)?;
    let mut lengths = Vec::with_capacity(loops.len());
    let mut hole_area = 0.0;
    for lp in loops {
        lengths.push(lp.len());
        let at = |i: usize| mesh.positions[lp[i % lp.len()] as usize].coords;
        let origin = at(0);
        let vector: Vector3<f64> = (1..lp.len()).map(|i| (at(i) - origin).cross(&(at(i + 1) - origin))).sum();
        hole_area += vector.norm() / 2.0;
        match lp.len() {
            0..=2 => return Err(format!("a boundary loop has only {} edges", lp.len())),
            3 => mesh.triangles.push([lp[0], lp[2], lp[1]]),
            k => {
                let centre = lp.iter().fold(Vector3::zeros(), |s, &i| s + mesh.positions[i as usize].coords)
                    / k as f64;
                let c = mesh.positions.len() as u32;
                mesh.positions.push(Point3::from(centre));
                for i in 0..k {
                    // The fill runs against the boundary: edge v(i+1) → v(i).
                    mesh.triangles.push([c, lp[(i + 1) % k], lp[i]]);
                }
            }
        }
    }
    Ok(Filled { lengths, hole_area })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{cube, with_open_top};
    use crate::mesh::topology::analyse;
    use crate::mesh::volume::signed_volume;
    use approx::assert_relative_eq;

    #[test]
    fn open_top_is_closed_by_a_fan() {
        let mut mesh = with_open_top(cube());
        let filled = fill_holes(&mut mesh).unwrap();
        assert_eq!(filled, Filled { lengths: vec![4], hole_area: 1.0 });
        assert!(analyse(&mesh).is_closed());
        assert_relative_eq!(signed_volume(&mesh), 1.0, epsilon = 1e-15);
    }
}
