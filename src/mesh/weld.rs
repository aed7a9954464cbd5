//! Welding and clean-up of a raw mesh. OBJ seams and triangle soups repeat positions, so exactly
//! equal positions become one vertex (bit patterns, with −0 read as +0). Positions that are only
//! *nearly* equal are counted, not merged: merging them would move geometry. Triangles that use a
//! vertex twice or have exactly zero area are dropped, and so are repeated copies of a triangle
//! (two copies facing opposite ways cancel, so both go).

use nalgebra::Point3;
use rayon::slice::ParallelSliceMut;
use rustc_hash::FxHashMap as HashMap;

use super::Mesh;

/// What welding changed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct WeldReport {
    /// Positions merged into an earlier identical one.
    pub welded: usize,
    /// Distinct positions closer than the near-duplicate tolerance to another one.
    pub near_duplicates: usize,
    /// Triangles with a repeated vertex or zero area.
    pub degenerate: usize,
    /// Repeated copies of a triangle (same three vertices).
    pub duplicate: usize,
}

/// Relative tolerance (of the bounding-box diagonal) under which distinct positions count as
/// near-duplicates in the report.
pub(crate) const NEAR_DUPLICATE_TOLERANCE: f64 = 1e-9;

/// Welds identical positions, drops degenerate and duplicate triangles, and drops unused vertices.
pub(crate) fn weld(mesh: &Mesh) -> (Mesh, WeldReport) {
    let mut report = WeldReport::default();
    let key = |p: &Point3<f64>| p.coords.map(|c| if c == 0.0 { 0.0f64.to_bits() } else { c.to_bits() });
    // FxHash: a fast, deterministic hash for keys that come from the file, not from an attacker.
    let mut first_index: HashMap<_, u32> = HashMap::default();
    first_index.reserve(mesh.positions.len());
    let mut remap = Vec::with_capacity(mesh.positions.len());
    let mut positions = Vec::with_capacity(mesh.positions.len());
    for p in &mesh.positions {
        let next = positions.len() as u32;
        let index = *first_index.entry(key(p)).or_insert(next);
        if index == next {
            positions.push(*p);
        } else {
            report.welded += 1;
        }
        remap.push(index);
    }

    // Keep each distinct vertex triple once, with the net orientation of its copies.
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(mesh.triangles.len());
    let mut seen: HashMap<[u32; 3], (usize, i32)> = HashMap::default();
    seen.reserve(mesh.triangles.len());
    for t in &mesh.triangles {
        let t = t.map(|i| remap[i as usize]);
        let [a, b, c] = t.map(|i| positions[i as usize]);
        if t[0] == t[1]
            || t[1] == t[2]
            || t[0] == t[2]
            || (b - a).cross(&(c - a)) == nalgebra::Vector3::zeros()
        {
            report.degenerate += 1;
            continue;
        }
        let (sorted, parity) = sort3(t);
        match seen.get_mut(&sorted) {
            Some((_, net)) => {
                report.duplicate += 1;
                *net += parity;
            }
            None => {
                seen.insert(sorted, (triangles.len(), parity));
                triangles.push(t);
            }
        }
    }
    if report.duplicate > 0 {
        // A triangle survives once if its copies do not cancel, facing the majority's way.
        let mut keep = vec![true; triangles.len()];
        for (sorted, (i, net)) in &seen {
            let (_, parity) = sort3(triangles[*i]);
            if *net == 0 {
                keep[*i] = false;
                report.duplicate += 1;
            } else if net.signum() != parity {
                let [a, b, c] = *sorted;
                triangles[*i] = if *net > 0 { [a, b, c] } else { [a, c, b] };
            }
        }
        let mut k = keep.iter();
        triangles.retain(|_| *k.next().unwrap_or(&true));
    }
    let mut welded = compact(positions, triangles);
    report.near_duplicates = count_near_duplicates(&welded.positions);
    welded.positions.shrink_to_fit();
    (welded, report)
}

/// Sorted vertex triple and +1/−1 for whether the cyclic order matches the sorted one.
fn sort3(t: [u32; 3]) -> ([u32; 3], i32) {
    // Rotate so the smallest comes first; the cyclic order then decides the parity.
    let r = (0..3).min_by_key(|&i| t[i]).unwrap_or(0);
    let (a, b, c) = (t[r], t[(r + 1) % 3], t[(r + 2) % 3]);
    if b < c {
        ([a, b, c], 1)
    } else {
        ([a, c, b], -1)
    }
}

/// Drops vertices no triangle uses, keeping the order of the rest.
pub(crate) fn compact(positions: Vec<Point3<f64>>, mut triangles: Vec<[u32; 3]>) -> Mesh {
    let mut new_index = vec![u32::MAX; positions.len()];
    for t in &triangles {
        for &i in t {
            new_index[i as usize] = 0;
        }
    }
    let mut kept = Vec::with_capacity(positions.len());
    for (i, p) in positions.into_iter().enumerate() {
        if new_index[i] == 0 {
            new_index[i] = kept.len() as u32;
            kept.push(p);
        }
    }
    for t in &mut triangles {
        *t = t.map(|i| new_index[i as usize]);
    }
    Mesh::new(kept, triangles)
}

/// Counts positions within `NEAR_DUPLICATE_TOLERANCE × diagonal` of another one (sweep along x).
fn count_near_duplicates(positions: &[Point3<f64>]) -> usize {
    let (lo, hi) = super::volume::bounding_box(positions);
    let tol = NEAR_DUPLICATE_TOLERANCE * (hi - lo).norm();
    if tol == 0.0 {
        return 0;
    }
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.par_sort_unstable_by(|&a, &b| {
        positions[a as usize].x.total_cmp(&positions[b as usize].x).then(a.cmp(&b))
    });
    let mut near = vec![false; positions.len()];
    for (k, &i) in order.iter().enumerate() {
        let p = positions[i as usize];
        for &j in &order[k + 1..] {
            let q = positions[j as usize];
            if q.x - p.x > tol {
                break;
            }
            if (q - p).norm() <= tol {
                near[i as usize] = true;
                near[j as usize] = true;
            }
        }
    }
    near.iter().filter(|&&n| n).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    #[test]
    fn soup_is_welded_and_duplicates_dropped() {
        // Two triangles as a soup (six positions, one shared edge), one repeated, one degenerate.
        let positions = vec![
            p(0., 0., 0.),
            p(1., 0., 0.),
            p(0., 1., 0.),
            p(1., 0., 0.),
            p(1., 1., 0.),
            p(0., 1., 0.),
            p(-0.0, 0., 0.),
        ];
        let triangles = vec![[0, 1, 2], [3, 4, 5], [6, 1, 2], [0, 0, 1]];
        let (mesh, report) = weld(&Mesh::new(positions, triangles));
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(mesh.triangles.len(), 2);
        assert_eq!(report, WeldReport { welded: 3, near_duplicates: 0, degenerate: 1, duplicate: 1 });
    }

    #[test]
    fn opposite_copies_cancel() {
        let positions = vec![p(0., 0., 0.), p(1., 0., 0.), p(0., 1., 0.)];
        let (mesh, report) = weld(&Mesh::new(positions, vec![[0, 1, 2], [0, 2, 1]]));
        assert!(mesh.triangles.is_empty());
        assert_eq!(report.duplicate, 2);
    }

    #[test]
    fn near_duplicates_are_counted_not_merged() {
        let positions = vec![p(0., 0., 0.), p(1., 0., 0.), p(0., 1., 0.), p(1e-12, 0., 0.)];
        let (mesh, report) = weld(&Mesh::new(positions, vec![[0, 1, 2], [3, 2, 1]]));
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(report.near_duplicates, 2);
    }
}
