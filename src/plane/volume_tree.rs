//! Fast `V_above` for any plane: the volume of the part of a closed mesh on the positive side of
//! `n·x = d`. Put the apex of the tetrahedron sum (eq. 1) on the plane at `p = d·n`: the cut cap
//! then adds nothing, and `V_above` is the sum over triangles of the cone from `p` over each
//! triangle's part above the plane.
//!
//! A triangle wholly above contributes `det(a−p, b−p, c−p)/6 = (det(a,b,c) − p·(a×b+b×c+c×a))/6`,
//! which is linear in `p`; so a group of triangles contributes `(S − p·A)/6` from two stored sums.
//! The tree groups consecutive triangles into leaves and leaves into a balanced binary tree with
//! bounding boxes. Most files store nearby triangles together, and their order is kept; where the
//! leaves come out scattered (a scan's triangles in capture order), the triangles are first put
//! in the Morton order of their centroids, by a counting sort (see [`VolumeTree::scattered`]). An
//! evaluation descends only into nodes the plane crosses and clips only their triangles; their cut
//! segments give the cross-section's area and first moment, the volume's derivatives. The tree
//! borrows the mesh (no copy of the triangles) and building it is one parallel pass over the
//! leaves, so it pays off from the first few evaluations.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::clip::{clip_triangle, Clipped};
use crate::mesh::buckets::bucket_sort;
use crate::mesh::Mesh;

/// Triangles per leaf: small enough that crossed leaves clip few extra triangles, large enough
/// that the tree stays shallow.
const LEAF: usize = 16;
/// Meshes smaller than this are summed on one thread: below it, handing out the work costs more
/// than it saves.
const PARALLEL_FROM: usize = 100_000;
/// Leaves per parallel task of the build.
const LEAVES_PER_TASK: usize = 256;

/// Triangles per cell of the spatial order: fewer than a leaf, so leaves rarely straddle far cells.
const CELL: usize = 8;
/// Meshes smaller than this keep the file's order: a plane clips most of them anyway.
const SPATIAL_FROM: usize = 256;
/// How many times more triangles than leaves of compact patches would make a plane clip, before
/// the triangles are put in spatial order (see [`VolumeTree::scattered`]).
const SCATTERED: f64 = 4.0;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    centre: Vector3<f64>,
    half: Vector3<f64>,
    /// Σ det(a, b, c) over the node's triangles.
    det: f64,
    /// Σ (a×b + b×c + c×a) over the node's triangles.
    area2: Vector3<f64>,
    /// Σ of the node's triangles' own bounding-box widths (x + y + z each): the narrowest any
    /// grouping of them into leaves could be.
    widths: f64,
}

/// A closed mesh's triangles relative to a reference point, grouped for fast plane queries. It
/// borrows the mesh and reads the corners through its indices.
#[derive(Debug, Clone)]
pub struct VolumeTree<'a> {
    mesh: &'a Mesh,
    origin: Point3<f64>,
    /// The triangles in leaf order, where the file's order was too scattered to group.
    order: Option<Vec<u32>>,
    /// `levels[0]` are the leaves; node `i` of level `k+1` covers nodes `2i`, `2i+1` of level `k`.
    levels: Vec<Vec<Node>>,
    volume: f64,
}

/// What one query measures about a plane `n·(x − origin) = d`: the volume above it and the
/// cross-section's area and first moment, which are the volume's derivatives when the plane moves
/// (`dV_above/dd = −area`) or turns (`dV_above/dt = ṅ·moment` for `ṅ ⊥ n`, `d` fixed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slice {
    pub volume_above: f64,
    /// Area of the material's cross-section (holes subtracted).
    pub section_area: f64,
    /// `∫ (x − origin) dA` over the cross-section.
    pub section_moment: Vector3<f64>,
}

/// Counts of the work one evaluation did, for the docs' claim that it touches few triangles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Touched {
    pub nodes: usize,
    pub clipped_triangles: usize,
}

impl<'a> VolumeTree<'a> {
    /// Builds the tree with coordinates taken relative to `origin` (choose the centroid, so the
    /// planes through it have `d = 0` and no digits are lost). The leaves are summed in parallel,
    /// each sequentially and collected in order, so the tree is the same for any thread count.
    pub fn new(mesh: &'a Mesh, origin: Point3<f64>) -> Self {
        let tree = Self::build(mesh, origin, None);
        match tree.levels.last().and_then(|l| l.first()) {
            Some(root) if tree.scattered() => {
                let order = spatial_order(mesh, origin.coords + root.centre - root.half, 2.0 * root.half);
                Self::build(mesh, origin, Some(order))
            }
            _ => tree,
        }
    }

    /// The tree over the triangles in `order` (file order if `None`).
    fn build(mesh: &'a Mesh, origin: Point3<f64>, order: Option<Vec<u32>>) -> Self {
        let leaf = |k: usize| {
            let range = k * LEAF..((k + 1) * LEAF).min(mesh.triangles.len());
            match &order {
                None => leaf_node(mesh, origin, mesh.triangles[range].iter()),
                Some(order) => {
                    leaf_node(mesh, origin, order[range].iter().map(|&t| &mesh.triangles[t as usize]))
                }
            }
        };
        let count = mesh.triangles.len().div_ceil(LEAF);
        let leaves: Vec<Node> = if mesh.triangles.len() < PARALLEL_FROM {
            (0..count).map(leaf).collect()
        } else {
            (0..count).into_par_iter().with_min_len(LEAVES_PER_TASK).map(leaf).collect()
        };
        let mut levels = vec![leaves];
        while levels.last().is_some_and(|l| l.len() > 1) {
            let below = levels.last().map(Vec::as_slice).unwrap_or_default();
            let up =
                below.chunks(2).map(|pair| pair.iter().skip(1).fold(pair[0], |a, b| merge(&a, b))).collect();
            levels.push(up);
        }
        let volume = levels.last().and_then(|l| l.first()).map_or(0.0, |root| root.det / 6.0);
        Self { mesh, origin, order, levels, volume }
    }

    /// Whether a plane would clip several times more triangles than leaves of nearby triangles
    /// would make it. A plane through the box clips a leaf about as often as the leaf's width is
    /// a share of the box's; summed, that is the share of triangles it clips. Leaves of nearby
    /// triangles are at least one triangle wide and about `√(LEAF/N)` of the box (a compact
    /// patch of the surface): what spatial order can reach.
    fn scattered(&self) -> bool {
        let n = self.len() as f64;
        let Some(root) = self.levels.last().and_then(|l| l.first()) else { return false };
        let box_width = 2.0 * root.half.sum();
        if self.len() < SPATIAL_FROM || box_width == 0.0 {
            return false;
        }
        let leaf_share: f64 =
            self.levels[0].iter().map(|leaf| (2.0 * leaf.half.sum() / box_width).min(1.0)).sum::<f64>()
                * LEAF as f64
                / n;
        let reachable = (LEAF as f64 / n).sqrt() + root.widths / box_width / n;
        leaf_share > SCATTERED * reachable
    }

    /// The reference point all coordinates are relative to.
    pub fn origin(&self) -> Point3<f64> {
        self.origin
    }

    /// The mesh volume.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.mesh.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.mesh.triangles.is_empty()
    }

    /// An interval of `n·(x − origin)` (unit `n`) that holds every vertex: the projection of the
    /// root's bounding box, so the planes at its ends leave all the volume on one side.
    pub fn extent_along(&self, n: &Vector3<f64>) -> (f64, f64) {
        match self.levels.last().and_then(|l| l.first()) {
            Some(root) if !self.is_empty() => {
                let (c, r) = (n.dot(&root.centre), n.abs().dot(&root.half));
                (c - r, c + r)
            }
            _ => (0.0, 0.0),
        }
    }

    /// Volume above the plane `n·(x − origin) = d` (unit `n`).
    pub fn volume_above(&self, n: &Vector3<f64>, d: f64) -> f64 {
        self.slice(n, d).volume_above
    }

    /// Volume above the plane `n·(x − origin) = d` (unit `n`) and its cross-section.
    pub fn slice(&self, n: &Vector3<f64>, d: f64) -> Slice {
        self.slice_counted(n, d).0
    }

    /// [`Self::slice`] with a count of the nodes and triangles it touched.
    pub fn slice_counted(&self, n: &Vector3<f64>, d: f64) -> (Slice, Touched) {
        let mut touched = Touched::default();
        let p = n * d;
        let mut sums = Clipped::default();
        if !self.is_empty() {
            self.node_above(self.levels.len() - 1, 0, n, d, &p, &mut sums, &mut touched);
        }
        let section_area = sums.section2 / 2.0;
        let slice = Slice {
            volume_above: sums.cone6 / 6.0,
            section_area,
            section_moment: sums.moment6 / 6.0 + p * section_area,
        };
        (slice, touched)
    }

    /// Adds the node's part above to `sums` (only crossed triangles have a cut segment).
    #[allow(clippy::too_many_arguments)]
    fn node_above(
        &self,
        level: usize,
        index: usize,
        n: &Vector3<f64>,
        d: f64,
        p: &Vector3<f64>,
        sums: &mut Clipped,
        touched: &mut Touched,
    ) {
        touched.nodes += 1;
        let node = &self.levels[level][index];
        let s = n.dot(&node.centre) - d;
        let r = n.abs().dot(&node.half);
        if s > r {
            sums.cone6 += node.det - p.dot(&node.area2);
            return;
        }
        if s < -r {
            return;
        }
        if level == 0 {
            let start = index * LEAF;
            let end = (start + LEAF).min(self.len());
            touched.clipped_triangles += end - start;
            for k in start..end {
                let t = self.order.as_ref().map_or(k, |order| order[k] as usize);
                *sums += clip_triangle(&self.corners(t), n, d, p);
            }
            return;
        }
        self.node_above(level - 1, 2 * index, n, d, p, sums, touched);
        if 2 * index + 1 < self.levels[level - 1].len() {
            self.node_above(level - 1, 2 * index + 1, n, d, p, sums, touched);
        }
    }

    /// Corners of triangle `t` relative to the origin.
    #[inline]
    fn corners(&self, t: usize) -> [Vector3<f64>; 3] {
        self.mesh.triangles[t].map(|i| self.mesh.positions[i as usize] - self.origin)
    }
}

/// The triangles in the Morton order of their centroids' cells in the box at `corner` of `size`,
/// about `CELL` triangles a cell, file order within a cell: consecutive triangles are then near
/// each other, whatever the file's order. A counting sort, linear in the triangles.
fn spatial_order(mesh: &Mesh, corner: Vector3<f64>, size: Vector3<f64>) -> Vec<u32> {
    let bits = ((mesh.triangles.len() as f64 / CELL as f64).log2() / 3.0).ceil().clamp(1.0, 7.0) as u32;
    let cells = 1u32 << bits;
    let scale = size.map(|e| if e > 0.0 { f64::from(cells) / e } else { 0.0 });
    let cell: Vec<u32> = mesh
        .triangles
        .iter()
        .map(|t| {
            let c = t.iter().fold(Vector3::zeros(), |sum, &i| sum + mesh.positions[i as usize].coords) / 3.0;
            let axis = |k: usize| (((c[k] - corner[k]) * scale[k]) as u32).min(cells - 1);
            morton(axis(0)) | morton(axis(1)) << 1 | morton(axis(2)) << 2
        })
        .collect();
    let (_, order) =
        bucket_sort(1 << (3 * bits), || cell.iter().enumerate().map(|(t, &c)| (c as usize, t as u32)));
    order
}

/// The low 7 bits of `x` spread to every third bit.
fn morton(x: u32) -> u32 {
    let x = x & 0x7f;
    let x = (x | x << 8) & 0x0000_f00f;
    let x = (x | x << 4) & 0x000c_30c3;
    (x | x << 2) & 0x0024_9249
}

/// A leaf over `triangles` (indices into `mesh`): bounding box and sums in one pass.
fn leaf_node<'t>(mesh: &Mesh, origin: Point3<f64>, triangles: impl Iterator<Item = &'t [u32; 3]>) -> Node {
    // Coordinates as plain arrays: the bounding box is a min/max per axis, which the compiler
    // keeps in registers (nalgebra's generic inf/sup did not), and this loop is the whole build.
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut det = 0.0;
    let mut area2 = Vector3::zeros();
    let mut widths = 0.0;
    let o = origin.coords;
    let at = |i: u32| mesh.positions.get(i as usize).map_or(Vector3::zeros(), |p| p.coords - o);
    for &[i, j, k] in triangles {
        let (a, b, c) = (at(i), at(j), at(k));
        for axis in 0..3 {
            let (x, y, z) = (a[axis], b[axis], c[axis]);
            let (min, max) = if x < y { (x, y) } else { (y, x) };
            let (min, max) = (if z < min { z } else { min }, if z > max { z } else { max });
            lo[axis] = lo[axis].min(min);
            hi[axis] = hi[axis].max(max);
            widths += max - min;
        }
        det += a.dot(&b.cross(&c));
        // a×b + b×c + c×a = (b − a)×(c − a), twice the area vector.
        area2 += (b - a).cross(&(c - a));
    }
    let (lo, hi) = (Vector3::from(lo), Vector3::from(hi));
    Node { centre: (lo + hi) / 2.0, half: (hi - lo) / 2.0, det, area2, widths }
}

fn merge(a: &Node, b: &Node) -> Node {
    let lo = (a.centre - a.half).inf(&(b.centre - b.half));
    let hi = (a.centre + a.half).sup(&(b.centre + b.half));
    Node {
        centre: (lo + hi) / 2.0,
        half: (hi - lo) / 2.0,
        det: a.det + b.det,
        area2: a.area2 + b.area2,
        widths: a.widths + b.widths,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::bumpy_sphere;
    use crate::mesh::test_shapes::{box_mesh, uv_sphere};
    use crate::plane::clip::volume_above_full_pass;
    use approx::assert_relative_eq;

    #[test]
    fn box_volume_above_axis_planes() {
        let mesh = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(3.0, 2.0, 1.0));
        let tree = VolumeTree::new(&mesh, Point3::new(1.5, 1.0, 0.5));
        assert_relative_eq!(tree.volume(), 6.0, epsilon = 1e-14);
        let x = Vector3::x();
        assert_relative_eq!(tree.volume_above(&x, 0.0), 3.0, epsilon = 1e-14);
        assert_relative_eq!(tree.volume_above(&x, 1.0), 1.0, epsilon = 1e-14);
        assert_relative_eq!(tree.volume_above(&-x, 1.0), 1.0, epsilon = 1e-14);
        assert_relative_eq!(tree.volume_above(&x, -5.0), 6.0, epsilon = 1e-14);
        assert_relative_eq!(tree.volume_above(&x, 5.0), 0.0, epsilon = 1e-14);
        // A diagonal plane through the centre halves a box by symmetry.
        let diag = Vector3::new(1.0, 1.0, 1.0).normalize();
        assert_relative_eq!(tree.volume_above(&diag, 0.0), 3.0, epsilon = 1e-13);
    }

    #[test]
    fn box_section_area_and_moment() {
        let mesh = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(3.0, 2.0, 1.0));
        let tree = VolumeTree::new(&mesh, Point3::new(1.5, 1.0, 0.5));
        // The section x = 1.3 (d = −0.2 from the centre) is the 2 × 1 rectangle centred on the axis.
        let s = tree.slice(&Vector3::x(), -0.2);
        assert_relative_eq!(s.section_area, 2.0, epsilon = 1e-14);
        assert_relative_eq!(s.section_moment, Vector3::new(-0.4, 0.0, 0.0), epsilon = 1e-14);
        assert_relative_eq!(s.volume_above, 3.4, epsilon = 1e-14);
    }

    #[test]
    fn sphere_cap_volume_matches_brute_force_clipping() {
        let mesh = uv_sphere(Point3::new(0.3, -0.2, 0.1), 1.0, 64);
        let tree = VolumeTree::new(&mesh, Point3::origin());
        for (k, d) in [-0.7, -0.2, 0.0, 0.35, 0.9].iter().enumerate() {
            let n = Vector3::new(1.0, 2.0 + k as f64, -0.5).normalize();
            let brute = volume_above_full_pass(&mesh, Point3::origin(), &n, *d);
            let (fast, touched) = tree.slice_counted(&n, *d);
            assert_relative_eq!(fast.volume_above, brute, max_relative = 1e-12);
            assert!(touched.clipped_triangles < mesh.triangles.len() / 2, "{touched:?}");
        }
    }

    #[test]
    fn section_area_and_moment_are_the_derivatives_of_the_volume() {
        let mesh = bumpy_sphere(5000, 3);
        let tree = VolumeTree::new(&mesh, Point3::new(0.05, -0.02, 0.01));
        let h = 1e-5;
        for (k, d) in [-0.4, 0.0, 0.25].iter().enumerate() {
            let n = Vector3::new(0.3, -1.0 + k as f64, 0.6).normalize();
            // A direction in the plane to turn the normal toward.
            let w = n.cross(&Vector3::new(1.0, 0.2, -0.1)).normalize();
            let turned = |t: f64| tree.volume_above(&(n * t.cos() + w * t.sin()), *d);
            let s = tree.slice(&n, *d);
            let by_turning = (turned(h) - turned(-h)) / (2.0 * h);
            let by_moving = (tree.volume_above(&n, d + h) - tree.volume_above(&n, d - h)) / (2.0 * h);
            assert!(s.section_area > 0.5, "{s:?}");
            assert_relative_eq!(-s.section_area, by_moving, max_relative = 1e-6);
            assert_relative_eq!(w.dot(&s.section_moment), by_turning, epsilon = 1e-6, max_relative = 1e-6);
        }
    }

    #[test]
    fn triangles_stored_in_scattered_order_are_grouped_by_place() {
        // The icosphere's own order groups nearby triangles; shuffled, every leaf spans the sphere.
        let mesh = crate::generate::icosphere(5, 1.0);
        let mut shuffled = mesh.clone();
        let mut rng = crate::rng::SplitMix64::new(7);
        for i in (1..shuffled.triangles.len()).rev() {
            shuffled.triangles.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
        }
        let origin = Point3::new(0.01, -0.02, 0.03);
        let (kept, grouped) = (VolumeTree::new(&mesh, origin), VolumeTree::new(&shuffled, origin));
        assert!(kept.order.is_none(), "a coherent mesh keeps its order");
        assert!(grouped.order.is_some(), "a shuffled mesh is put in spatial order");
        let file_order = VolumeTree::build(&shuffled, origin, None);
        for (k, d) in [-0.5, 0.0, 0.3].iter().enumerate() {
            let n = Vector3::new(0.2 + k as f64, -1.0, 0.7).normalize();
            let brute = volume_above_full_pass(&shuffled, origin, &n, *d);
            let (fast, touched) = grouped.slice_counted(&n, *d);
            let (_, unsorted) = file_order.slice_counted(&n, *d);
            let (_, coherent) = kept.slice_counted(&n, *d);
            assert_relative_eq!(fast.volume_above, brute, max_relative = 1e-12);
            assert!(unsorted.clipped_triangles > shuffled.triangles.len() * 3 / 4, "{unsorted:?}");
            // Within twice what the mesh's own (subdivision) order gives.
            assert!(
                touched.clipped_triangles < 2 * coherent.clipped_triangles,
                "{touched:?} vs {coherent:?}"
            );
        }
    }

    #[test]
    fn the_tree_is_the_same_for_any_thread_count() {
        let mesh = bumpy_sphere(20_000, 5);
        let origin = Point3::new(0.01, 0.02, -0.03);
        let build = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a thread pool");
            pool.install(|| VolumeTree::new(&mesh, origin))
        };
        let (one, four) = (build(1), build(4));
        assert!(one.levels[0].len() > 2 * LEAVES_PER_TASK, "the build must split into several tasks");
        assert_eq!(one.levels, four.levels);
        assert_eq!(one.volume.to_bits(), four.volume.to_bits());
    }
}
