//! Gaps narrower than the near-duplicate tolerance. CAD exporters write the same corner twice
//! with different rounding (`0` and `5e-18`, both float32 noise around a true zero), so an
//! otherwise watertight part reads as open, with slivers of holes along those seams. Merging two
//! *boundary* vertices that close to each other moves geometry by at most the tolerance and closes
//! such a gap; vertices inside the surface are never moved, so a closed mesh does not change.

use nalgebra::Point3;

use super::topology::{boundary_half_edges, find, union};
use super::weld::NEAR_DUPLICATE_TOLERANCE;
use super::Mesh;

/// Moves every boundary vertex that lies within `NEAR_DUPLICATE_TOLERANCE × diagonal` of a
/// lower-numbered boundary vertex onto that one (chains collapse onto their lowest vertex), so
/// that exact welding merges them. Returns how many vertices moved.
pub(crate) fn snap_near_boundary_vertices(mesh: &mut Mesh) -> usize {
    let mut boundary: Vec<u32> = boundary_half_edges(mesh).into_iter().flat_map(|(_, a, b)| [a, b]).collect();
    boundary.sort_unstable();
    boundary.dedup();
    if boundary.len() < 2 {
        return 0;
    }
    let (lo, hi) = super::volume::bounding_box(&mesh.positions);
    let tol = NEAR_DUPLICATE_TOLERANCE * (hi - lo).norm();
    if tol == 0.0 || !tol.is_finite() {
        return 0;
    }
    let cell_of = |p: &Point3<f64>| ((p - lo) / tol).map(|c| c.floor() as i64);
    // Sorted by cell, then slot (a vertex's place in `boundary`): the vertices of a cell are one
    // run, found by binary search. Slots keep the vertex order, so the lowest one wins a chain.
    let mut cells: Vec<([i64; 3], u32)> = boundary
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            let c = cell_of(&mesh.positions[v as usize]);
            ([c.x, c.y, c.z], k as u32)
        })
        .collect();
    cells.sort_unstable();
    let mut parent: Vec<u32> = (0..boundary.len() as u32).collect();
    let position = |k: u32| mesh.positions[boundary[k as usize] as usize];
    for &(cell, k) in &cells {
        let p = position(k);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [cell[0] + dx, cell[1] + dy, cell[2] + dz];
                    let from = cells.partition_point(|&(c, _)| c < key);
                    for &(_, j) in cells[from..].iter().take_while(|&&(c, _)| c == key) {
                        if j < k && (position(j) - p).norm() <= tol {
                            union(&mut parent, j, k);
                        }
                    }
                }
            }
        }
    }
    let mut moved = 0;
    for k in 0..boundary.len() as u32 {
        let root = find(&mut parent, k);
        if root != k {
            mesh.positions[boundary[k as usize] as usize] = mesh.positions[boundary[root as usize] as usize];
            moved += 1;
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube;
    use crate::mesh::topology::analyse;
    use crate::mesh::weld::weld;

    /// A cube whose top corners are written twice, the second copy off by float32 noise, as a CAD
    /// exporter writes a part: the top face uses the copies, so the mesh is open along four edges.
    fn cube_with_noisy_top() -> Mesh {
        let mut mesh = cube();
        let n = mesh.positions.len() as u32;
        // x = 0 becomes 5e-18, x = 1 its next float up: distinct positions, the same point.
        let noisy = |x: f64| if x == 0.0 { 5e-18 } else { x * (1.0 + f64::EPSILON) };
        let copies: Vec<Point3<f64>> =
            mesh.positions.iter().map(|p| Point3::new(noisy(p.x), p.y, p.z)).collect();
        mesh.positions.extend(copies);
        for t in &mut mesh.triangles {
            let top = t.iter().all(|&v| mesh.positions[v as usize].z == 1.0);
            if top {
                t.iter_mut().for_each(|v| *v += n);
            }
        }
        mesh
    }

    #[test]
    fn boundary_vertices_a_rounding_apart_merge_and_close_the_mesh() {
        let mut mesh = cube_with_noisy_top();
        let (welded, topology, _) = weld(mesh.clone()).unwrap();
        assert!(!topology.is_closed(), "the copies leave it open");
        mesh = welded;
        assert_eq!(snap_near_boundary_vertices(&mut mesh), 4);
        let (closed, topology, report) = weld(mesh).unwrap();
        assert!(topology.is_closed() && analyse(&closed).is_closed());
        assert_eq!((closed.positions.len(), report.welded), (8, 4));
    }

    #[test]
    fn vertices_farther_apart_or_inside_the_surface_stay() {
        let mut far = cube();
        let mut mesh = cube_with_noisy_top();
        // 1e-6 of the size apart: a real gap, not rounding.
        let n = far.positions.len();
        for p in &mut mesh.positions[n..] {
            p.x += 1e-6;
        }
        let (mut welded, _, _) = weld(mesh).unwrap();
        assert_eq!(snap_near_boundary_vertices(&mut welded), 0);
        // A closed mesh has no boundary: nothing moves.
        assert_eq!(snap_near_boundary_vertices(&mut far), 0);
    }
}
