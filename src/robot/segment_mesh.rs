//! Exact "does a segment pass within `r` of the mesh surface", the question every capsule test
//! near the object asks. The triangles are binned once into a uniform grid; a query visits the
//! cells of the segment's box grown by `r` and measures each triangle there in closed form
//! (Ericson, *Real-Time Collision Detection*, §5.1): zero if the segment pierces it, else the
//! least of its endpoints' distances to the triangle and its distances to the triangle's edges.
//! This replaces a GJK run per triangle, which took most of the planning time.

use nalgebra::{Point3, Vector3};

/// Triangles binned by the cells their boxes overlap (compressed rows).
#[derive(Debug)]
pub(super) struct TriangleGrid {
    origin: Point3<f64>,
    cell: f64,
    dims: [usize; 3],
    /// `starts[c]..starts[c + 1]` indexes `items` for cell `c`.
    starts: Vec<u32>,
    items: Vec<u32>,
    corners: Vec<[Point3<f64>; 3]>,
    /// Lowest and highest cell of each triangle's box, so that a query tests each triangle once.
    cells_of: Vec<([usize; 3], [usize; 3])>,
    /// Each triangle's box: most triangles of a visited cell are rejected by it.
    boxes: Vec<(Point3<f64>, Point3<f64>)>,
}

/// Cells along the longest side of the mesh's box.
const GRID_CELLS: f64 = 32.0;

impl TriangleGrid {
    pub(super) fn new(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Self {
        let (lo, hi) = crate::mesh::volume::bounding_box(vertices);
        let cell = ((hi - lo).max() / GRID_CELLS).max(1e-12);
        let dims = [0, 1, 2].map(|i| (((hi[i] - lo[i]) / cell).floor() as usize + 1).max(1));
        let corners: Vec<[Point3<f64>; 3]> =
            triangles.iter().map(|t| t.map(|i| vertices[i as usize])).collect();
        let boxes = corners.iter().map(bounds).collect();
        let grid = Self {
            origin: lo,
            cell,
            dims,
            starts: Vec::new(),
            items: Vec::new(),
            corners,
            cells_of: Vec::new(),
            boxes,
        };
        let ranges: Vec<([usize; 3], [usize; 3])> =
            grid.boxes.iter().map(|b| grid.box_cells(b, 0.0)).collect();
        let index = |[i, j, k]: [usize; 3]| (k * dims[1] + j) * dims[0] + i;
        let mut counts = vec![0u32; dims[0] * dims[1] * dims[2] + 1];
        for (lo, hi) in &ranges {
            for_cells(*lo, *hi, |c| counts[index(c) + 1] += 1);
        }
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; *counts.last().unwrap_or(&0) as usize];
        for (t, (lo, hi)) in ranges.iter().enumerate() {
            for_cells(*lo, *hi, |c| {
                let slot = &mut fill[index(c)];
                items[*slot as usize] = t as u32;
                *slot += 1;
            });
        }
        Self { starts: counts, items, cells_of: ranges, ..grid }
    }

    /// The cells overlapped by the box `lo..hi` grown by `grow`, clamped to the grid.
    fn box_cells(&self, (lo, hi): &(Point3<f64>, Point3<f64>), grow: f64) -> ([usize; 3], [usize; 3]) {
        let cell_of = |x: f64, i: usize| {
            let c = ((x - self.origin[i]) / self.cell).floor();
            (c.max(0.0) as usize).min(self.dims[i] - 1)
        };
        ([0, 1, 2].map(|i| cell_of(lo[i] - grow, i)), [0, 1, 2].map(|i| cell_of(hi[i] + grow, i)))
    }

    /// True when some point of the segment `a → b` lies within `r` of a triangle. Only the cells
    /// of the segment's box that the segment passes within `r` of are visited: a thin diagonal
    /// segment (the needle) crosses a few dozen of the thousands of cells in its box.
    pub(super) fn within(&self, a: &Point3<f64>, b: &Point3<f64>, r: f64) -> bool {
        let seg = (Point3::from(a.coords.inf(&b.coords)), Point3::from(a.coords.sup(&b.coords)));
        // Entirely outside the grid's box grown by r: nothing there.
        for i in 0..3 {
            let top = self.origin[i] + self.dims[i] as f64 * self.cell;
            if seg.1[i] + r < self.origin[i] || seg.0[i] - r > top {
                return false;
            }
        }
        let (lo, hi) = self.box_cells(&seg, r);
        let r2 = r * r;
        // A cell is near when the segment passes within r of its box: a point of the box within
        // r of the segment is within r plus half the cell's diagonal of the cell's centre.
        let reach = r + self.cell * 0.5 * 3f64.sqrt();
        let near = |c: [usize; 3]| {
            let centre = Point3::from([0, 1, 2].map(|i| self.origin[i] + (c[i] as f64 + 0.5) * self.cell));
            point_segment_distance_squared(&centre, a, b) <= reach * reach
        };
        let mut hit = false;
        for_cells(lo, hi, |c| {
            if hit || !near(c) {
                return;
            }
            let id = (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0];
            for &t in &self.items[self.starts[id] as usize..self.starts[id + 1] as usize] {
                let t = t as usize;
                let (blo, bhi) = &self.boxes[t];
                if (0..3).any(|i| blo[i] > seg.1[i] + r || bhi[i] < seg.0[i] - r) {
                    continue;
                }
                // Test a triangle only in the first near cell of its own that the query visits.
                let (first, last) = self.cells_of[t];
                let from = [0, 1, 2].map(|i| first[i].max(lo[i]));
                let to = [0, 1, 2].map(|i| last[i].min(hi[i]));
                if from != c && near_before(from, to, c, &near) {
                    continue;
                }
                let [p, q, s] = &self.corners[t];
                if segment_triangle_distance_squared(a, b, p, q, s) <= r2 {
                    hit = true;
                    return;
                }
            }
        });
        hit
    }
}

/// True when some cell of `from..=to` that [`for_cells`] visits before `c` is `near`.
fn near_before(from: [usize; 3], to: [usize; 3], c: [usize; 3], near: &impl Fn([usize; 3]) -> bool) -> bool {
    for k in from[2]..=to[2] {
        for j in from[1]..=to[1] {
            for i in from[0]..=to[0] {
                if [i, j, k] == c {
                    return false;
                }
                if near([i, j, k]) {
                    return true;
                }
            }
        }
    }
    false
}

/// Squared distance from `p` to the segment `a → b`.
fn point_segment_distance_squared(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let ab = b - a;
    let length2 = ab.norm_squared();
    let t = if length2 > 0.0 { ((p - a).dot(&ab) / length2).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * t - p).norm_squared()
}

fn bounds(c: &[Point3<f64>; 3]) -> (Point3<f64>, Point3<f64>) {
    let lo = c[0].coords.inf(&c[1].coords).inf(&c[2].coords);
    let hi = c[0].coords.sup(&c[1].coords).sup(&c[2].coords);
    (Point3::from(lo), Point3::from(hi))
}

fn for_cells(lo: [usize; 3], hi: [usize; 3], mut f: impl FnMut([usize; 3])) {
    for k in lo[2]..=hi[2] {
        for j in lo[1]..=hi[1] {
            for i in lo[0]..=hi[0] {
                f([i, j, k]);
            }
        }
    }
}

/// Squared distance between the segment `p0 → p1` and the triangle `a b c`.
fn segment_triangle_distance_squared(
    p0: &Point3<f64>,
    p1: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> f64 {
    if segment_pierces_triangle(p0, p1, a, b, c) {
        return 0.0;
    }
    [
        point_triangle_distance_squared(p0, a, b, c),
        point_triangle_distance_squared(p1, a, b, c),
        segment_segment_distance_squared(p0, p1, a, b),
        segment_segment_distance_squared(p0, p1, b, c),
        segment_segment_distance_squared(p0, p1, c, a),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

/// The segment crosses the triangle's plane at a point inside the triangle.
fn segment_pierces_triangle(
    p0: &Point3<f64>,
    p1: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> bool {
    let n = (b - a).cross(&(c - a));
    let (d0, d1) = (n.dot(&(p0 - a)), n.dot(&(p1 - a)));
    if d0 * d1 > 0.0 || d0 == d1 {
        // Both on one side, or in the plane (then an endpoint or an edge distance finds contact).
        return false;
    }
    let x = p0 + (p1 - p0) * (d0 / (d0 - d1));
    let inside = |u: &Point3<f64>, v: &Point3<f64>| n.dot(&(v - u).cross(&(x - u))) >= 0.0;
    inside(a, b) && inside(b, c) && inside(c, a)
}

/// Squared distance from `p` to the triangle `a b c` (Ericson's closest point by Voronoi regions).
fn point_triangle_distance_squared(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    let closest: Point3<f64> = if d1 <= 0.0 && d2 <= 0.0 {
        *a
    } else {
        let bp = p - b;
        let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
        let cp = p - c;
        let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
        let vc = d1 * d4 - d3 * d2;
        let vb = d5 * d2 - d1 * d6;
        let va = d3 * d6 - d5 * d4;
        if d3 >= 0.0 && d4 <= d3 {
            *b
        } else if d6 >= 0.0 && d5 <= d6 {
            *c
        } else if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            a + ab * (d1 / (d1 - d3))
        } else if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            a + ac * (d2 / (d2 - d6))
        } else if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))
        } else {
            let denom = 1.0 / (va + vb + vc);
            a + ab * (vb * denom) + ac * (vc * denom)
        }
    };
    (p - closest).norm_squared()
}

/// Squared distance between the segments `p1 → q1` and `p2 → q2` (Ericson §5.1.9).
fn segment_segment_distance_squared(
    p1: &Point3<f64>,
    q1: &Point3<f64>,
    p2: &Point3<f64>,
    q2: &Point3<f64>,
) -> f64 {
    let (d1, d2): (Vector3<f64>, Vector3<f64>) = (q1 - p1, q2 - p2);
    let r = p1 - p2;
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let tiny = f64::EPSILON * f64::EPSILON;
    let (s, t) = if a <= tiny && e <= tiny {
        (0.0, 0.0)
    } else if a <= tiny {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= tiny {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > 0.0 { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::collision::tests::sphere_mesh;
    use parry3d_f64::math::Isometry;
    use parry3d_f64::shape::{Segment, TriMesh};

    #[test]
    fn the_grid_answers_as_parrys_exact_distance() {
        let (v, t) = sphere_mesh(Point3::new(0.1, -0.2, 0.3), 0.075, 24);
        let grid = TriangleGrid::new(&v, &t);
        let mesh = TriMesh::new(v.clone(), t.clone()).expect("a mesh");
        let mut rng = crate::rng::SplitMix64::new(11);
        let (mut near, mut checked) = (0, 0);
        for _ in 0..4000 {
            let mut p = || {
                Point3::new(
                    0.1 + rng.range(-0.12, 0.12),
                    -0.2 + rng.range(-0.12, 0.12),
                    0.3 + rng.range(-0.12, 0.12),
                )
            };
            let (a, b) = (p(), p());
            let r = rng.range(0.0, 0.03);
            let d = parry3d_f64::query::distance(
                &Isometry::identity(),
                &Segment::new(a, b),
                &Isometry::identity(),
                &mesh,
            )
            .expect("supported");
            if (d - r).abs() < 1e-9 {
                continue; // a tie decided by rounding either way
            }
            checked += 1;
            near += usize::from(d <= r);
            assert_eq!(grid.within(&a, &b, r), d <= r, "segment {a} → {b}, r {r}, parry distance {d}");
        }
        assert!(checked > 3900 && near > 300, "{near} near of {checked}");
    }

    #[test]
    fn closed_forms_on_known_cases() {
        let (a, b, c) = (Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0));
        // Above the interior, above a vertex, beside an edge.
        assert!(
            (point_triangle_distance_squared(&Point3::new(0.2, 0.2, 0.5), &a, &b, &c) - 0.25).abs() < 1e-15
        );
        assert!(
            (point_triangle_distance_squared(&Point3::new(-1.0, -1.0, 0.0), &a, &b, &c) - 2.0).abs() < 1e-15
        );
        assert!(
            (point_triangle_distance_squared(&Point3::new(0.5, -2.0, 0.0), &a, &b, &c) - 4.0).abs() < 1e-15
        );
        // A segment through the interior pierces it; one parallel above does not.
        assert!(segment_pierces_triangle(
            &Point3::new(0.2, 0.2, -1.0),
            &Point3::new(0.2, 0.2, 1.0),
            &a,
            &b,
            &c
        ));
        let d = segment_triangle_distance_squared(
            &Point3::new(0.1, 0.1, 0.3),
            &Point3::new(0.3, 0.1, 0.3),
            &a,
            &b,
            &c,
        );
        assert!((d - 0.09).abs() < 1e-15);
        // Crossed segments at height 1 apart.
        let d = segment_segment_distance_squared(
            &Point3::new(-1.0, 0.0, 0.0),
            &Point3::new(1.0, 0.0, 0.0),
            &Point3::new(0.0, -1.0, 1.0),
            &Point3::new(0.0, 1.0, 1.0),
        );
        assert!((d - 1.0).abs() < 1e-15);
    }
}
