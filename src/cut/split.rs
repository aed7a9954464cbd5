//! Splitting a mesh by a plane (thesis eqs. 2–3). Each vertex is above, below or on the plane
//! (within `epsilon`, where a cut point would only make a sliver). A crossed triangle becomes one
//! triangle on its lone vertex's side and two on the other; with a vertex on the plane it becomes
//! two. A cut vertex belongs to the mesh *edge*, not the triangle, so the two triangles of an edge
//! share it, computed once from the edge's lower-numbered end. A triangle lying in the plane
//! belongs to the half whose material it bounds (facing `+n`: below).

use nalgebra::Point3;

use crate::mesh::Mesh;
use crate::plane::Plane;

/// Which side of the plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    Above,
    Below,
}

/// The split mesh before capping.
#[derive(Debug, Clone, Default)]
pub(crate) struct Split {
    /// The input positions followed by the cut vertices.
    pub positions: Vec<Point3<f64>>,
    /// Triangles of each half with the index of the input triangle they came from.
    pub above: Vec<([u32; 3], u32)>,
    pub below: Vec<([u32; 3], u32)>,
    /// Whether each position lies on the plane (a cut vertex, or an input vertex within epsilon).
    pub on_plane: Vec<bool>,
    /// Number of cut vertices made (crossed edges).
    pub cut_vertices: usize,
}

/// Splits `mesh` by `plane`; vertices within `epsilon` of the plane count as on it.
pub(crate) fn split_mesh(mesh: &Mesh, plane: &Plane, epsilon: f64) -> Split {
    let distance: Vec<f64> = mesh.positions.iter().map(|p| plane.distance(p)).collect();
    let class: Vec<i8> = distance
        .iter()
        .map(|&s| {
            if s > epsilon {
                1
            } else if s < -epsilon {
                -1
            } else {
                0
            }
        })
        .collect();
    let mut split = Split {
        positions: mesh.positions.clone(),
        on_plane: class.iter().map(|&c| c == 0).collect(),
        above: Vec::with_capacity(mesh.triangles.len() / 2 + 16),
        below: Vec::with_capacity(mesh.triangles.len() / 2 + 16),
        cut_vertices: 0,
    };
    // Only looked up, never iterated: the cut vertices are numbered in triangle order.
    let mut cut_of_edge: rustc_hash::FxHashMap<(u32, u32), u32> = rustc_hash::FxHashMap::default();
    let mut cut = |split: &mut Split, a: u32, b: u32| -> u32 {
        let (a, b) = if a < b { (a, b) } else { (b, a) };
        *cut_of_edge.entry((a, b)).or_insert_with(|| {
            let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            let (sa, sb) = (distance[a as usize], distance[b as usize]);
            let t = sa / (sa - sb);
            split.positions.push(pa + (pb - pa) * t);
            split.on_plane.push(true);
            split.cut_vertices += 1;
            (split.positions.len() - 1) as u32
        })
    };
    for (index, tri) in mesh.triangles.iter().enumerate() {
        let src = index as u32;
        let c = tri.map(|v| class[v as usize]);
        let (plus, minus) = (c.iter().filter(|&&x| x > 0).count(), c.iter().filter(|&&x| x < 0).count());
        let push = |split: &mut Split, side: Side, t: [u32; 3]| match side {
            Side::Above => split.above.push((t, src)),
            Side::Below => split.below.push((t, src)),
        };
        let side_of = |class: i8| if class > 0 { Side::Above } else { Side::Below };
        match (plus, minus) {
            (0, 0) => {
                let [a, b, c] = mesh.corners(index);
                let faces_up = (b - a).cross(&(c - a)).dot(&plane.normal) > 0.0;
                push(&mut split, if faces_up { Side::Below } else { Side::Above }, *tri);
            }
            (_, 0) => push(&mut split, Side::Above, *tri),
            (0, _) => push(&mut split, Side::Below, *tri),
            (1, 1) => {
                // One vertex on the plane: cut the opposite edge only.
                let z = (0..3).find(|&i| c[i] == 0).unwrap_or(0);
                let (u, w) = (tri[(z + 1) % 3], tri[(z + 2) % 3]);
                let x = cut(&mut split, u, w);
                push(&mut split, side_of(c[(z + 1) % 3]), [tri[z], u, x]);
                push(&mut split, side_of(c[(z + 2) % 3]), [tri[z], x, w]);
            }
            _ => {
                let lone_class = if plus == 1 { 1 } else { -1 };
                let i = (0..3).find(|&i| c[i] == lone_class).unwrap_or(0);
                let (a, b, d) = (tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3]);
                let (xb, xd) = (cut(&mut split, a, b), cut(&mut split, a, d));
                let (lone, other) =
                    if lone_class > 0 { (Side::Above, Side::Below) } else { (Side::Below, Side::Above) };
                push(&mut split, lone, [a, xb, xd]);
                push(&mut split, other, [xb, b, d]);
                push(&mut split, other, [xb, d, xd]);
            }
        }
    }
    split
}
