//! T-junctions: a vertex that lies on another face's edge without being one of its corners. CAD
//! exporters write them where a face was split and its neighbour was not. The surface is closed as
//! a shape but not as a mesh: the long edge and the two short ones beside it are each used from
//! one side only. The repair splits the long edge at every such vertex (the triangle becomes a fan
//! from its opposite corner), which adds no area and moves nothing, so the edges pair up again.
//!
//! Only boundary edges and boundary vertices take part, found through a tree of edge boxes. A
//! vertex counts as on an edge when its distance from the segment is below a tolerance relative to
//! the edge's length, and it lies strictly between the ends.

use nalgebra::Point3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};

use super::topology::boundary_half_edges;
use super::Mesh;

/// Relative (to the edge's length) distance under which a vertex lies on an edge.
const ON_EDGE_TOLERANCE: f64 = 1e-9;

/// Splits every boundary edge at the boundary vertices that lie on it. Returns how many vertices
/// were put into edges.
pub(crate) fn split_t_junctions(mesh: &mut Mesh) -> usize {
    let edges = boundary_half_edges(mesh);
    if edges.len() < 3 {
        return 0;
    }
    let mut vertices: Vec<u32> = edges.iter().flat_map(|&(_, a, b)| [a, b]).collect();
    vertices.sort_unstable();
    vertices.dedup();
    let boxes: Vec<Aabb> = edges
        .iter()
        .map(|&(_, a, b)| {
            let (p, q) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            let margin = ON_EDGE_TOLERANCE * (q - p).norm();
            let mut aabb = Aabb::from_points([p, q]);
            aabb.mins -= nalgebra::Vector3::repeat(margin);
            aabb.maxs += nalgebra::Vector3::repeat(margin);
            aabb
        })
        .collect();
    let tree = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes);
    // Per boundary edge, the vertices on it with their parameter along it.
    let mut on_edge: Vec<Vec<(f64, u32)>> = vec![Vec::new(); edges.len()];
    for &v in &vertices {
        let point = mesh.positions[v as usize];
        let probe = Aabb::new(point, point);
        for e in tree.intersect_aabb(&probe) {
            let (_, a, b) = edges[e as usize];
            if v == a || v == b {
                continue;
            }
            if let Some(t) =
                parameter_on_segment(&mesh.positions[a as usize], &mesh.positions[b as usize], &point)
            {
                on_edge[e as usize].push((t, v));
            }
        }
    }
    let mut inserted = 0;
    let mut replaced = vec![false; mesh.triangles.len()];
    let mut fans = Vec::new();
    for (e, found) in on_edge.iter_mut().enumerate() {
        if found.is_empty() {
            continue;
        }
        let (triangle, a, b) = edges[e];
        if replaced[triangle as usize] {
            continue; // a second split edge of one triangle waits for the next pass
        }
        found.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let t = mesh.triangles[triangle as usize];
        let apex = t.into_iter().find(|&i| i != a && i != b).unwrap_or(t[0]);
        let chain: Vec<u32> = std::iter::once(a).chain(found.iter().map(|&(_, v)| v)).chain([b]).collect();
        for w in chain.windows(2) {
            fans.push([w[0], w[1], apex]);
        }
        replaced[triangle as usize] = true;
        inserted += found.len();
    }
    if inserted == 0 {
        return 0;
    }
    let mut k = replaced.iter();
    mesh.triangles.retain(|_| !*k.next().unwrap_or(&false));
    mesh.triangles.extend(fans);
    // A triangle with two split edges gets its second edge on the next pass.
    inserted + split_t_junctions(mesh)
}

/// `t` in (0, 1) with `v ≈ p + t (q − p)` when `v` lies on the open segment within the tolerance.
fn parameter_on_segment(p: &Point3<f64>, q: &Point3<f64>, v: &Point3<f64>) -> Option<f64> {
    let d = q - p;
    let length2 = d.norm_squared();
    if length2 == 0.0 {
        return None;
    }
    let t = (v - p).dot(&d) / length2;
    let off = (v - (p + d * t)).norm();
    let interior = t > ON_EDGE_TOLERANCE && t < 1.0 - ON_EDGE_TOLERANCE;
    (interior && off <= ON_EDGE_TOLERANCE * length2.sqrt()).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube;
    use crate::mesh::topology::analyse;
    use crate::mesh::volume::signed_volume;

    /// The unit cube with its +x face split at the midpoint of its bottom edge, which the bottom
    /// face still uses whole: a T-junction at (1, 0.5, 0).
    fn cube_with_t_junction() -> Mesh {
        let mut mesh = cube();
        let m = mesh.positions.len() as u32;
        mesh.positions.push(Point3::new(1.0, 0.5, 0.0));
        // The +x face was [1, 2, 6] and [1, 6, 5]; the edge 1–2 is split at m.
        let face = mesh.triangles.iter().position(|t| *t == [1, 2, 6]).unwrap();
        mesh.triangles[face] = [1, m, 6];
        mesh.triangles.push([m, 2, 6]);
        mesh
    }

    #[test]
    fn a_vertex_on_a_neighbours_edge_splits_that_edge() {
        let mut mesh = cube_with_t_junction();
        assert!(!analyse(&mesh).is_closed());
        assert_eq!(split_t_junctions(&mut mesh), 1);
        assert!(analyse(&mesh).is_closed());
        assert_eq!(mesh.triangles.len(), 14);
        assert!((signed_volume(&mesh) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_vertex_off_the_edge_is_left_alone() {
        let mut mesh = cube_with_t_junction();
        let last = mesh.positions.len() - 1;
        mesh.positions[last].x += 1e-6;
        assert_eq!(split_t_junctions(&mut mesh), 0);
    }
}
