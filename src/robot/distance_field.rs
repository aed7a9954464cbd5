//! The object's signed distance field: parry's `TriMesh` (with pseudo-normals, so it knows inside
//! from outside) sampled once on a regular grid, the sign from the parity of surface crossings on
//! each vertical grid line. A capsule overlaps the solid when the distance along its axis drops
//! below its radius; the field is 1-Lipschitz, so the axis is walked by sphere tracing, and its
//! proven error bound lets it settle capsules clearly apart or clearly inside on its own.

use nalgebra::{Point3, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;

/// Cells along the longest side of the object's bounding box.
const FIELD_CELLS: f64 = 32.0;
/// Cells of margin around the bounding box; beyond it the distance is extrapolated.
const FIELD_MARGIN: usize = 3;

/// Signed distance (negative inside) sampled on a regular grid.
#[derive(Debug, Clone)]
pub(super) struct DistanceField {
    origin: Point3<f64>,
    cell: f64,
    dims: [usize; 3],
    values: Vec<f64>,
    /// Bounding box of the mesh: every surface point lies inside it.
    lo: Point3<f64>,
    hi: Point3<f64>,
}

/// What the field alone can prove about a capsule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Proximity {
    Clear,
    Touching,
    /// Within the field's error of the surface between these distances along the axis (the rest
    /// is proven clear): only an exact test of that piece can tell.
    Near(f64, f64),
}

impl DistanceField {
    /// Samples the distance to `mesh` (outward, closed) at every grid point; the sign comes from
    /// the parity of surface crossings below each point on its vertical grid line, found once per
    /// line by rasterising the triangles (one point query per grid point instead of two).
    pub(super) fn new(mesh: &TriMesh, vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Self {
        let (lo, hi) = crate::mesh::volume::bounding_box(vertices);
        let cell = ((hi - lo).max() / FIELD_CELLS).max(1e-9);
        let margin = FIELD_MARGIN as f64 * cell;
        let origin = lo - Vector3::repeat(margin);
        let dims = [0, 1, 2].map(|i| ((hi[i] - lo[i] + 2.0 * margin) / cell).ceil() as usize + 1);
        let crossings = column_crossings(vertices, triangles, &origin, cell, dims);
        let mut values = vec![0.0; dims[0] * dims[1] * dims[2]];
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let column = &crossings[j * dims[0] + i];
                let mut below = 0;
                for k in 0..dims[2] {
                    let p = origin + Vector3::new(i as f64, j as f64, k as f64) * cell;
                    while below < column.len() && column[below] < p.z {
                        below += 1;
                    }
                    let d = mesh.distance_to_local_point(&p, false);
                    values[(k * dims[1] + j) * dims[0] + i] = if below % 2 == 1 { -d } else { d };
                }
            }
        }
        Self { origin, cell, dims, values, lo, hi }
    }

    fn at(&self, i: usize, j: usize, k: usize) -> f64 {
        self.values[(k * self.dims[1] + j) * self.dims[0] + i]
    }

    /// Signed distance at `p`: trilinear inside the grid, plus the distance to the grid outside.
    pub(super) fn distance(&self, p: &Point3<f64>) -> f64 {
        let local = (p - self.origin) / self.cell;
        let mut outside = 0.0;
        let mut index = [0usize; 3];
        let mut frac = [0.0; 3];
        for a in 0..3 {
            let top = (self.dims[a] - 1) as f64;
            let x = local[a].clamp(0.0, top);
            outside += ((local[a] - x) * self.cell).powi(2);
            let i = (x.floor() as usize).min(self.dims[a].saturating_sub(2));
            index[a] = i;
            frac[a] = x - i as f64;
        }
        let [i, j, k] = index;
        let [u, v, w] = frac;
        let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
        let plane = |k: usize| {
            lerp(
                lerp(self.at(i, j, k), self.at(i + 1, j, k), u),
                lerp(self.at(i, j + 1, k), self.at(i + 1, j + 1, k), u),
                v,
            )
        };
        lerp(plane(k), plane(k + 1), w) + outside.sqrt()
    }

    /// Least signed distance along the segment `a → b`. Where the value is above `stop`, the next
    /// `value − stop` of the segment cannot go below `stop` (1-Lipschitz), so the walk jumps ahead.
    pub(super) fn min_along(&self, a: &Point3<f64>, b: &Point3<f64>, stop: f64) -> f64 {
        let ab = b - a;
        let length = ab.norm();
        let step_min = 0.5 * self.cell;
        let mut t = 0.0;
        let mut least = f64::INFINITY;
        loop {
            let p = if length > 0.0 { a + ab * (t / length) } else { *a };
            let d = self.distance(&p);
            least = least.min(d);
            if t >= length {
                return least;
            }
            t = (t + (d - stop).max(step_min)).min(length);
        }
    }
}

impl DistanceField {
    /// Largest |trilinear value − true signed distance| inside the grid. Each corner holds the
    /// exact distance there, which differs from the distance at `p` by at most |p − corner|
    /// (1-Lipschitz); the trilinear weights average that to at most √(Σ w·|p − corner|²) =
    /// cell·√(Σ u(1−u)) ≤ cell·√3/2. A hair more covers rounding.
    fn error_bound(&self) -> f64 {
        0.8661 * self.cell
    }

    fn in_grid(&self, p: &Point3<f64>) -> bool {
        (0..3).all(|a| {
            let x = (p[a] - self.origin[a]) / self.cell;
            x >= 0.0 && x <= (self.dims[a] - 1) as f64
        })
    }

    /// Distance from `p` to the mesh's bounding box: a lower bound of its distance to the surface.
    fn box_distance(&self, p: &Point3<f64>) -> f64 {
        (0..3).map(|a| (self.lo[a] - p[a]).max(p[a] - self.hi[a]).max(0.0).powi(2)).sum::<f64>().sqrt()
    }

    /// Sphere tracing on a proven lower bound of the true distance: from a point whose bound
    /// exceeds `radius` by `c`, the next `c` of the axis is clear, so every point the walk skips is
    /// covered. Where the bound comes within half a cell of `radius` the walk goes on in half-cell
    /// steps, looking for a point that proves contact (a capsule crossing into the solid); without
    /// one the answer is `Near` with the stretch of the axis those half-cell steps left unproven.
    pub(super) fn classify(&self, a: &Point3<f64>, b: &Point3<f64>, radius: f64) -> Proximity {
        let ab = b - a;
        let length = ab.norm();
        let error = self.error_bound();
        let step_min = 0.5 * self.cell;
        let mut t = 0.0;
        let mut near: Option<(f64, f64)> = None;
        loop {
            let p = if length > 0.0 { a + ab * (t / length) } else { *a };
            let outside = self.box_distance(&p);
            let lower = if self.in_grid(&p) {
                let d = self.distance(&p);
                if d + error < radius {
                    return Proximity::Touching;
                }
                (d - error).max(outside)
            } else {
                outside
            };
            let clear = lower - radius;
            if clear < step_min {
                let end = (t + step_min).min(length);
                near = Some(near.map_or((t, end), |(start, _)| (start, end)));
            }
            let step = clear.max(step_min);
            if t + step >= length {
                // The last point is checked too: segments end where links end.
                if t < length {
                    t = length;
                    continue;
                }
                return near.map_or(Proximity::Clear, |(start, end)| Proximity::Near(start, end));
            }
            t += step;
        }
    }
}

/// The grid lines are nudged by this fraction of a cell in x and y for the crossing count, so that
/// they do not run exactly along the edges of meshes built on the same grid (a box, say).
const LINE_NUDGE: [f64; 2] = [1.234_567e-5, 0.765_432_1e-5];

/// For every vertical grid line `(i, j)`, the sorted heights at which it crosses the surface.
fn column_crossings(
    vertices: &[Point3<f64>],
    triangles: &[[u32; 3]],
    origin: &Point3<f64>,
    cell: f64,
    dims: [usize; 3],
) -> Vec<Vec<f64>> {
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); dims[0] * dims[1]];
    let line = |axis: usize, index: usize| origin[axis] + (index as f64 + LINE_NUDGE[axis]) * cell;
    for t in triangles {
        let [a, b, c] = t.map(|i| vertices[i as usize]);
        let det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        if det == 0.0 {
            continue; // vertical in z: no vertical line crosses it
        }
        // Grid lines whose nudged position lies within the triangle's extent along `axis`.
        let range = |axis: usize| {
            let (min, max) = (a[axis].min(b[axis]).min(c[axis]), a[axis].max(b[axis]).max(c[axis]));
            let first = ((min - origin[axis]) / cell - LINE_NUDGE[axis]).ceil().max(0.0) as usize;
            let last = ((max - origin[axis]) / cell - LINE_NUDGE[axis]).floor().max(-1.0) as i64;
            first..(last + 1).clamp(0, dims[axis] as i64) as usize
        };
        for j in range(1) {
            for i in range(0) {
                let (x, y) = (line(0, i), line(1, j));
                let u = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) / det;
                let v = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
                if u >= 0.0 && v >= 0.0 && u + v <= 1.0 {
                    columns[j * dims[0] + i].push(a.z + u * (b.z - a.z) + v * (c.z - a.z));
                }
            }
        }
    }
    for column in &mut columns {
        column.sort_by(f64::total_cmp);
    }
    columns
}
