//! One triangle against one plane: the cone from an apex `p` on the plane over the triangle's part
//! above it (the triangle's share of `V_above`, eq. 1 with the apex on the plane so the cap adds
//! nothing), and the triangle's cut segment, whose fan from `p` gives the cross-section's area
//! and first moment by Green's theorem. A full pass over all triangles is the thesis' way of
//! computing one half's volume; [`super::volume_tree`] visits only the triangles near the plane.

use nalgebra::{Point3, Vector3};

use crate::mesh::Mesh;

/// A triangle's part above a plane, as sums that add up over triangles.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Clipped {
    /// Six times the cone volume from the apex over the part above.
    pub cone6: f64,
    /// Twice the signed area of the triangle (apex, cut start, cut end), counter-clockwise seen
    /// along `n`: summed over a closed mesh, twice the cross-section's area.
    pub section2: f64,
    /// `section2 · (start + end − 2p)`: summed and divided by 6, `∫ (x − p) dA` over the section.
    pub moment6: Vector3<f64>,
}

impl std::ops::AddAssign for Clipped {
    fn add_assign(&mut self, other: Self) {
        self.cone6 += other.cone6;
        self.section2 += other.section2;
        self.moment6 += other.moment6;
    }
}

#[inline]
fn det6(a: &Vector3<f64>, b: &Vector3<f64>, c: &Vector3<f64>) -> f64 {
    a.dot(&b.cross(c))
}

/// Clips triangle `t` against `n·x = d` with the apex `p = d·n`. Vertices exactly on the plane
/// count as below; the results are continuous there.
///
/// The part above of an outward triangle runs along its cut segment counter-clockwise seen along
/// `n` (the cap that closes the part above faces `−n` and runs the other way), so the segments'
/// fans from `p` sum to the section with holes subtracted, whatever the nesting.
#[inline]
pub(crate) fn clip_triangle(t: &[Vector3<f64>; 3], n: &Vector3<f64>, d: f64, p: &Vector3<f64>) -> Clipped {
    let s = [n.dot(&t[0]) - d, n.dot(&t[1]) - d, n.dot(&t[2]) - d];
    let above = [s[0] > 0.0, s[1] > 0.0, s[2] > 0.0];
    let count = above.iter().filter(|&&x| x).count();
    let rel = |v: &Vector3<f64>| v - p;
    match count {
        0 => Clipped::default(),
        3 => Clipped { cone6: det6(&rel(&t[0]), &rel(&t[1]), &rel(&t[2])), ..Clipped::default() },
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
            // Above a lone vertex the part runs ab → ac; above the other two it runs ac → ab.
            let fan2 = n.dot(&ab.cross(&ac));
            let (cone6, section2) = if lone_is_above {
                (lone_piece, fan2)
            } else {
                (det6(&rel(&t[0]), &rel(&t[1]), &rel(&t[2])) - lone_piece, -fan2)
            };
            Clipped { cone6, section2, moment6: (ab + ac) * section2 }
        }
    }
}

/// Six times the cone volume from apex `p` (on the plane) over the part of triangle `t` above
/// `n·x = d`.
#[inline]
pub(crate) fn clipped_cone6(t: &[Vector3<f64>; 3], n: &Vector3<f64>, d: f64, p: &Vector3<f64>) -> f64 {
    clip_triangle(t, n, d, p).cone6
}

/// Volume above `n·(x − origin) = d` (unit `n`) by clipping every triangle of the mesh: the
/// thesis' cost model, linear in the triangle count, and the reference the tree is tested against.
pub(crate) fn volume_above_full_pass(mesh: &Mesh, origin: Point3<f64>, n: &Vector3<f64>, d: f64) -> f64 {
    let p = n * d;
    let six: f64 = (0..mesh.triangles.len())
        .map(|t| clipped_cone6(&mesh.corners(t).map(|v| v - origin), n, d, &p))
        .sum();
    six / 6.0
}
