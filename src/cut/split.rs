//! Splitting a mesh by a plane (thesis eqs. 2–3). Each vertex is above, below or on the plane
//! (within `epsilon`, where a cut point would only make a sliver). A crossed triangle becomes one
//! triangle on its lone vertex's side and two on the other; with a vertex on the plane it becomes
//! two. A cut vertex belongs to the mesh *edge*, not the triangle, so the two triangles of an edge
//! share it, computed once from the edge's lower-numbered end. A triangle lying in the plane
//! belongs to the half whose material it bounds (facing `+n`: below).
//!
//! The split borrows the input's positions and numbers its new vertices after them, so the cut
//! costs no copy of the mesh: each half is gathered once, at the end, from the vertices it uses.

use nalgebra::Point3;

use crate::mesh::Mesh;
use crate::plane::Plane;

/// The split mesh before capping. Vertex ids below the input's vertex count are the input's
/// vertices; the rest are the vertices the split made (cut vertices, and copies where loops touch).
#[derive(Debug)]
pub(crate) struct Split<'m> {
    input: &'m [Point3<f64>],
    /// Each input vertex's side: 1 above, -1 below, 0 within epsilon of the plane.
    input_side: Vec<i8>,
    /// The vertices made by the split, all in the plane, ids from `input.len()`.
    added: Vec<Point3<f64>>,
    /// Triangles of each half.
    pub above: Vec<[u32; 3]>,
    pub below: Vec<[u32; 3]>,
    /// The above half's edges in the plane, each with the input triangle it came from: the edges
    /// the section's loops are made of (where no other above triangle cancels them).
    pub above_in_plane: Vec<(u32, [u32; 2])>,
}

impl Split<'_> {
    /// The position of vertex `v`.
    pub(crate) fn position(&self, v: u32) -> Point3<f64> {
        match self.input.get(v as usize) {
            Some(p) => *p,
            None => self.added[v as usize - self.input.len()],
        }
    }

    fn on_plane(&self, v: u32) -> bool {
        self.input_side.get(v as usize).is_none_or(|&side| side == 0)
    }

    /// A new vertex in the plane at `p`; returns its id.
    pub(crate) fn add_vertex(&mut self, p: Point3<f64>) -> u32 {
        self.added.push(p);
        (self.input.len() + self.added.len() - 1) as u32
    }

    /// One half as a mesh of the vertices its triangles use, kept in id order (the input's
    /// order, then the cut's), and the triangles renumbered to them. Capacity left over by the
    /// split is returned to the allocator.
    pub(crate) fn gather(&self, mut triangles: Vec<[u32; 3]>) -> Mesh {
        let mut new_id = vec![u32::MAX; self.input.len() + self.added.len()];
        for t in &triangles {
            for &v in t {
                new_id[v as usize] = 0;
            }
        }
        let mut positions = Vec::with_capacity(new_id.iter().filter(|&&id| id == 0).count());
        for (v, id) in new_id.iter_mut().enumerate() {
            if *id == 0 {
                *id = positions.len() as u32;
                positions.push(self.position(v as u32));
            }
        }
        for t in &mut triangles {
            *t = t.map(|v| new_id[v as usize]);
        }
        triangles.shrink_to_fit();
        Mesh::new(positions, triangles)
    }
}

/// Splits `mesh` by `plane`; vertices within `epsilon` of the plane count as on it.
pub(crate) fn split_mesh<'m>(mesh: &'m Mesh, plane: &Plane, epsilon: f64) -> Split<'m> {
    let input_side: Vec<i8> = mesh
        .positions
        .iter()
        .map(|p| {
            let s = plane.distance(p);
            if s > epsilon {
                1
            } else if s < -epsilon {
                -1
            } else {
                0
            }
        })
        .collect();
    // A half holds its side's triangles and two pieces of at most each crossed one, which is
    // rarely more than the whole mesh: reserving the triangle count (address space, not memory,
    // until written) spares the regrowth copies, and a half past it just grows.
    let reserve = mesh.triangles.len() + 16;
    let mut split = Split {
        input: &mesh.positions,
        input_side,
        added: Vec::new(),
        above: Vec::with_capacity(reserve),
        below: Vec::with_capacity(reserve),
        above_in_plane: Vec::new(),
    };
    // Only looked up, never iterated: the cut vertices are numbered in triangle order.
    let mut cut_of_edge: rustc_hash::FxHashMap<(u32, u32), u32> = rustc_hash::FxHashMap::default();
    let mut cut = |split: &mut Split, a: u32, b: u32| -> u32 {
        let (a, b) = if a < b { (a, b) } else { (b, a) };
        *cut_of_edge.entry((a, b)).or_insert_with(|| {
            let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
            let (sa, sb) = (plane.distance(&pa), plane.distance(&pb));
            let t = sa / (sa - sb);
            split.add_vertex(pa + (pb - pa) * t)
        })
    };
    for (index, tri) in mesh.triangles.iter().enumerate() {
        let src = index as u32;
        let c = tri.map(|v| split.input_side[v as usize]);
        let (plus, minus) = (c.iter().filter(|&&x| x > 0).count(), c.iter().filter(|&&x| x < 0).count());
        // A piece with two corners in the plane may have an edge in it.
        let push = |split: &mut Split, above: bool, t: [u32; 3]| {
            if !above {
                split.below.push(t);
                return;
            }
            split.above.push(t);
            if plus + minus < 3 || minus > 0 {
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    if split.on_plane(a) && split.on_plane(b) {
                        split.above_in_plane.push((src, [a, b]));
                    }
                }
            }
        };
        match (plus, minus) {
            (0, 0) => {
                let [a, b, c] = mesh.corners(index);
                let faces_up = (b - a).cross(&(c - a)).dot(&plane.normal) > 0.0;
                push(&mut split, !faces_up, *tri);
            }
            (_, 0) => push(&mut split, true, *tri),
            (0, _) => push(&mut split, false, *tri),
            (1, 1) => {
                // One vertex on the plane: cut the opposite edge only.
                let z = (0..3).find(|&i| c[i] == 0).unwrap_or(0);
                let (u, w) = (tri[(z + 1) % 3], tri[(z + 2) % 3]);
                let x = cut(&mut split, u, w);
                push(&mut split, c[(z + 1) % 3] > 0, [tri[z], u, x]);
                push(&mut split, c[(z + 2) % 3] > 0, [tri[z], x, w]);
            }
            _ => {
                let lone_class = if plus == 1 { 1 } else { -1 };
                let i = (0..3).find(|&i| c[i] == lone_class).unwrap_or(0);
                let (a, b, d) = (tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3]);
                let (xb, xd) = (cut(&mut split, a, b), cut(&mut split, a, d));
                push(&mut split, lone_class > 0, [a, xb, xd]);
                push(&mut split, lone_class < 0, [xb, b, d]);
                push(&mut split, lone_class < 0, [xb, d, xd]);
            }
        }
    }
    split
}
