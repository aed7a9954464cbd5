//! Fast `V_above` for any plane: the volume of the part of a closed mesh on the positive side of
//! `n·x = d`. Put the apex of the tetrahedron sum (eq. 1) on the plane at `p = d·n`: the cut cap
//! then adds nothing, and `V_above` is the sum over triangles of the cone from `p` over each
//! triangle's part above the plane.
//!
//! A triangle wholly above contributes `det(a−p, b−p, c−p)/6 = (det(a,b,c) − p·(a×b+b×c+c×a))/6`,
//! which is linear in `p`; so a group of triangles contributes `(S − p·A)/6` from two stored sums.
//! The tree groups consecutive triangles of the file (meshes are mostly stored in spatially
//! coherent order) into leaves and leaves into a balanced binary tree with bounding boxes; an
//! evaluation descends only into nodes the plane crosses and clips only their triangles. Building
//! it is one linear pass, so it pays off from the first few evaluations.

use nalgebra::{Point3, Vector3};

use crate::mesh::Mesh;

/// Triangles per leaf: small enough that crossed leaves clip few extra triangles, large enough
/// that the tree stays shallow.
const LEAF: usize = 16;

#[derive(Debug, Clone, Copy)]
struct Node {
    center: Vector3<f64>,
    half: Vector3<f64>,
    /// Σ det(a, b, c) over the node's triangles.
    det: f64,
    /// Σ (a×b + b×c + c×a) over the node's triangles.
    area2: Vector3<f64>,
}

/// The mesh's triangles relative to a reference point, grouped for fast plane queries.
#[derive(Debug, Clone)]
pub struct VolumeTree {
    origin: Point3<f64>,
    triangles: Vec<[Vector3<f64>; 3]>,
    /// `levels[0]` are the leaves; node `i` of level `k+1` covers nodes `2i`, `2i+1` of level `k`.
    levels: Vec<Vec<Node>>,
    volume: f64,
}

/// Counts of the work one evaluation did, for the docs' claim that it touches few triangles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Touched {
    pub nodes: usize,
    pub clipped_triangles: usize,
}

impl VolumeTree {
    /// Builds the tree with coordinates taken relative to `origin` (choose the centroid, so the
    /// planes through it have `d = 0` and no digits are lost).
    pub fn new(mesh: &Mesh, origin: Point3<f64>) -> Self {
        let triangles: Vec<[Vector3<f64>; 3]> =
            (0..mesh.triangles.len()).map(|t| mesh.corners(t).map(|p| p - origin)).collect();
        let leaves: Vec<Node> = triangles.chunks(LEAF).map(leaf_node).collect();
        let mut levels = vec![leaves];
        while levels.last().is_some_and(|l| l.len() > 1) {
            let below = levels.last().map(Vec::as_slice).unwrap_or_default();
            let up =
                below.chunks(2).map(|pair| pair.iter().skip(1).fold(pair[0], |a, b| merge(&a, b))).collect();
            levels.push(up);
        }
        let volume = levels.last().and_then(|l| l.first()).map_or(0.0, |root| root.det / 6.0);
        Self { origin, triangles, levels, volume }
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
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Extent of the mesh along unit `n`: `(min, max)` of `n·(x − origin)` over the vertices.
    pub fn extent_along(&self, n: &Vector3<f64>) -> (f64, f64) {
        self.triangles.iter().flatten().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            let s = n.dot(v);
            (lo.min(s), hi.max(s))
        })
    }

    /// Volume above the plane `n·(x − origin) = d` (unit `n`).
    pub fn volume_above(&self, n: &Vector3<f64>, d: f64) -> f64 {
        self.volume_above_counted(n, d).0
    }

    /// [`Self::volume_above`] with a count of the nodes and triangles it touched.
    pub fn volume_above_counted(&self, n: &Vector3<f64>, d: f64) -> (f64, Touched) {
        let mut touched = Touched::default();
        let p = n * d;
        let top = self.levels.len() - 1;
        let sum =
            if self.triangles.is_empty() { 0.0 } else { self.node_above(top, 0, n, d, &p, &mut touched) };
        (sum / 6.0, touched)
    }

    /// Six times the volume above within node `index` of `level`.
    fn node_above(
        &self,
        level: usize,
        index: usize,
        n: &Vector3<f64>,
        d: f64,
        p: &Vector3<f64>,
        touched: &mut Touched,
    ) -> f64 {
        touched.nodes += 1;
        let node = &self.levels[level][index];
        let s = n.dot(&node.center) - d;
        let r = n.abs().dot(&node.half);
        if s > r {
            return node.det - p.dot(&node.area2);
        }
        if s < -r {
            return 0.0;
        }
        if level == 0 {
            let start = index * LEAF;
            let end = (start + LEAF).min(self.triangles.len());
            touched.clipped_triangles += end - start;
            return self.triangles[start..end].iter().map(|t| clipped_cone6(t, n, d, p)).sum();
        }
        let below = &self.levels[level - 1];
        let mut sum = self.node_above(level - 1, 2 * index, n, d, p, touched);
        if 2 * index + 1 < below.len() {
            sum += self.node_above(level - 1, 2 * index + 1, n, d, p, touched);
        }
        sum
    }
}

fn leaf_node(triangles: &[[Vector3<f64>; 3]]) -> Node {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    let mut det = 0.0;
    let mut area2 = Vector3::zeros();
    for [a, b, c] in triangles {
        for v in [a, b, c] {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        let bc = b.cross(c);
        det += a.dot(&bc);
        area2 += a.cross(b) + bc + c.cross(a);
    }
    Node { center: (lo + hi) / 2.0, half: (hi - lo) / 2.0, det, area2 }
}

fn merge(a: &Node, b: &Node) -> Node {
    let lo = (a.center - a.half).inf(&(b.center - b.half));
    let hi = (a.center + a.half).sup(&(b.center + b.half));
    Node { center: (lo + hi) / 2.0, half: (hi - lo) / 2.0, det: a.det + b.det, area2: a.area2 + b.area2 }
}

#[inline]
fn det6(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
    a.dot(&b.cross(c))
}

/// Six times the cone volume from apex `p` (on the plane) over the part of triangle `t` above
/// `n·x = d`. Vertices exactly on the plane count as below; the result is continuous there.
#[inline]
pub fn clipped_cone6(t: &[Vector3<f64>; 3], n: &Vector3<f64>, d: f64, p: &Vector3<f64>) -> f64 {
    let s = [n.dot(&t[0]) - d, n.dot(&t[1]) - d, n.dot(&t[2]) - d];
    let above = [s[0] > 0.0, s[1] > 0.0, s[2] > 0.0];
    let count = above.iter().filter(|&&x| x).count();
    let rel = |v: &Vector3<f64>| v - p;
    match count {
        0 => 0.0,
        3 => det6(&rel(&t[0]), &rel(&t[1]), &rel(&t[2])),
        _ => {
            // The lone vertex on its side, and the other two in the triangle's cyclic order.
            let lone_is_above = count == 1;
            let i = (0..3).find(|&i| above[i] == lone_is_above).unwrap_or(0);
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let cut = |from: usize, to: usize| {
                let tt = s[from] / (s[from] - s[to]);
                t[from] + (t[to] - t[from]) * tt
            };
            let (a, ab, ac) = (rel(&t[i]), rel(&cut(i, j)), rel(&cut(i, k)));
            let lone_piece = det6(&a, &ab, &ac);
            if lone_is_above {
                lone_piece
            } else {
                det6(&rel(&t[0]), &rel(&t[1]), &rel(&t[2])) - lone_piece
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{box_mesh, uv_sphere};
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
    fn sphere_cap_volume_matches_brute_force_clipping() {
        let mesh = uv_sphere(Point3::new(0.3, -0.2, 0.1), 1.0, 64);
        let tree = VolumeTree::new(&mesh, Point3::origin());
        for (k, d) in [-0.7, -0.2, 0.0, 0.35, 0.9].iter().enumerate() {
            let n = Vector3::new(1.0, 2.0 + k as f64, -0.5).normalize();
            let p = n * *d;
            let brute: f64 = (0..mesh.triangles.len())
                .map(|t| clipped_cone6(&mesh.corners(t).map(|v| v.coords), &n, *d, &p))
                .sum();
            let (fast, touched) = tree.volume_above_counted(&n, *d);
            assert_relative_eq!(fast, brute / 6.0, max_relative = 1e-12);
            assert!(touched.clipped_triangles < mesh.triangles.len() / 2, "{touched:?}");
        }
    }
}
