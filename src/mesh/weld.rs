//! Welding and clean-up of a raw mesh. OBJ seams and triangle soups repeat positions, so exactly
//! equal positions become one vertex (bit patterns, with −0 read as +0 and coordinates below
//! 1e-270 as 0). Positions that are only *nearly* equal are counted, not merged: merging them
//! would move geometry. Triangles that use a vertex twice or have exactly zero area are dropped,
//! and so are repeated copies of a triangle (two copies facing opposite ways cancel, so both go).
//! Coordinates beyond 1e100 are refused: the pipeline prepares in the unit frame.
//!
//! Every grouping here sorts instead of probing a hash table: a sort of the keys costs
//! O(n log n) whatever the keys are, while a hash table fed keys that collide (a file can be made
//! of them) costs O(n²). Positions are bucketed by a hash of their bits and each bucket sorted;
//! triangles are grouped by a bucket sort on their smallest vertex (see `buckets`). The keys
//! carry their original index, so the order is fully determined.

use nalgebra::Point3;
use rayon::prelude::*;

use super::buckets::{bucket_sort, first_copies};
use super::buffer::{buffer, filled};
use super::topology::{analyse, Topology, MAX_TRIANGLES};
use super::{Mesh, MeshError};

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

/// Welds identical positions, drops degenerate and duplicate triangles, and drops unused vertices,
/// all in the mesh's own buffers; with the welded mesh comes its topology, which is where repeated
/// triangles show.
pub(crate) fn weld(mut mesh: Mesh) -> Result<(Mesh, Topology, WeldReport), MeshError> {
    within_triangle_cap(mesh.triangles.len())?;
    let mut report = WeldReport::default();
    let remap = merge_identical_positions(&mut mesh.positions, &mut report)?;
    drop_degenerate(&mut mesh.triangles, &remap, &mesh.positions, &mut report);
    drop(remap);
    let mut welded = compact(mesh.positions, mesh.triangles);
    // The two are independent, and much of the topology is sequential: side by side, the
    // near-duplicate search fills the other core.
    let (mut topology, near) = rayon::join(|| analyse(&welded), || count_near_duplicates(&welded.positions));
    report.near_duplicates = near?;
    // Copies of a triangle share their edges, so a mesh whose edges show none needs no search.
    if topology.repeated_triangles {
        let triangles = distinct_triangles(&welded.triangles, welded.positions.len(), &mut report)?;
        let vertices = welded.positions.len();
        welded = compact(welded.positions, triangles);
        topology = analyse(&welded);
        // Copies that cancelled may have taken the last use of a vertex with them.
        if welded.positions.len() < vertices {
            report.near_duplicates = count_near_duplicates(&welded.positions)?;
        }
    }
    welded.positions.shrink_to_fit();
    Ok((welded, topology, report))
}

/// The mesh as its indices say, for a mesh whose vertices are already its topology (the robust
/// engine's rebuilt solid): it keeps two bodies that touch apart on vertices at one position, and
/// needs its triangles of zero area to stay closed. Only triangles that repeat a vertex and unused
/// vertices go.
pub(crate) fn keep_indices(mesh: Mesh) -> Result<(Mesh, Topology, WeldReport), MeshError> {
    within_triangle_cap(mesh.triangles.len())?;
    let mut report = WeldReport::default();
    let mut triangles = mesh.triangles;
    let before = triangles.len();
    triangles.retain(|&[a, b, c]| a != b && b != c && a != c);
    report.degenerate = before - triangles.len();
    let mesh = compact(mesh.positions, triangles);
    let topology = analyse(&mesh);
    Ok((mesh, topology, report))
}

/// Refuses more triangles than the topology's 32-bit ids leave room for.
fn within_triangle_cap(triangles: usize) -> Result<(), MeshError> {
    if triangles <= MAX_TRIANGLES {
        return Ok(());
    }
    Err(MeshError::Unsupported {
        reason: format!(
            "the mesh has {triangles} triangles, more than the {MAX_TRIANGLES} cutsim handles; decimate or split it"
        ),
    })
}

/// Keeps each distinct position once, in order of first appearance (in place, with its tiny
/// coordinates flushed to zero), and returns each input position's index among them. The pass
/// that moves the kept positions also finds the largest coordinate, which is refused beyond
/// [`LARGEST_COORDINATE`].
fn merge_identical_positions(
    positions: &mut Vec<Point3<f64>>,
    report: &mut WeldReport,
) -> Result<Vec<u32>, MeshError> {
    let bits = |c: f64| flushed(c).to_bits();
    let key = |i: usize| positions[i].coords.data.0[0].map(bits);
    // Each position's first copy in the file (the smallest index of its group), then, visiting
    // the positions in order, its new index: a first copy moves down to the next free slot, and
    // a later copy takes the new index its first copy (earlier, so already renumbered) got.
    let mut map = first_copies(positions.len(), key, |&[x, y, z]| mix(x ^ mix(y ^ mix(z))))?;
    let (mut kept, mut largest) = (0, 0.0f64);
    for i in 0..positions.len() {
        let first = map[i] as usize;
        map[i] = if first == i {
            positions[kept] = positions[i].map(flushed);
            largest = largest.max(positions[kept].coords.amax());
            kept += 1;
            kept as u32 - 1
        } else {
            report.welded += 1;
            map[first]
        };
    }
    positions.truncate(kept);
    if largest > LARGEST_COORDINATE {
        return Err(MeshError::OutOfRange {
            reason: format!(
                "a coordinate of {largest:e} is beyond the {LARGEST_COORDINATE:e} that repair can sum and multiply; move the mesh into its unit frame first (mesh::Frame)"
            ),
        });
    }
    Ok(map)
}

/// The largest coordinate `weld` accepts. The pipeline works in the unit frame (between 1 and 2
/// across); a caller that prepares file coordinates beyond this overflows repair's products (an
/// edge's length squares its coordinates: at 1e222 it was infinite, and parry's BVH build
/// panicked on the infinite box it gave).
const LARGEST_COORDINATE: f64 = 1e100;

/// Coordinates nearer zero than this are read as zero (and −0 as +0): far below any object the
/// unit frame leaves (at least 2^-20 across), and far enough above the denormals that two triangle
/// boxes' centres differ by zero or by more than 1e-300. Over a span below about 1e-307, parry's
/// BVH build divides into infinity and indexes out of bounds (a corrupted coordinate of 1e-310
/// made it panic).
const FLUSHED_BELOW: f64 = 1e-270;

fn flushed(c: f64) -> f64 {
    if c.abs() < FLUSHED_BELOW {
        0.0
    } else {
        c
    }
}

/// A 64-bit finaliser (MurmurHash3's `fmix64`): every input bit moves every output bit, so the
/// top bits that pick a bucket depend on the whole position.
fn mix(mut h: u64) -> u64 {
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    h ^ (h >> 33)
}

/// Renumbers the triangles onto the welded vertices and drops the degenerate ones, in place.
fn drop_degenerate(
    triangles: &mut Vec<[u32; 3]>,
    remap: &[u32],
    positions: &[Point3<f64>],
    report: &mut WeldReport,
) {
    // No vertex has this index, so it marks a dropped triangle.
    const DROPPED: [u32; 3] = [u32::MAX; 3];
    triangles.par_iter_mut().for_each(|t| {
        let welded = t.map(|i| remap[i as usize]);
        let [a, b, c] = welded.map(|i| positions[i as usize]);
        let degenerate = welded[0] == welded[1]
            || welded[1] == welded[2]
            || welded[0] == welded[2]
            || (b - a).cross(&(c - a)) == nalgebra::Vector3::zeros();
        *t = if degenerate { DROPPED } else { welded };
    });
    let before = triangles.len();
    triangles.retain(|t| *t != DROPPED);
    report.degenerate += before - triangles.len();
}

/// Each distinct vertex triple of `proper` once, in the order of its first copy, facing the way
/// the majority of its copies face (none if they cancel).
fn distinct_triangles(
    proper: &[[u32; 3]],
    vertices: usize,
    report: &mut WeldReport,
) -> Result<Vec<[u32; 3]>, MeshError> {
    // Copies of a triple share its smallest vertex: a counting sort on it (linear), then each
    // bucket sorted by the other two and the index, gives the order of a full sort of
    // `(triple, index)` (each group's first entry is its first copy) without hashing.
    // Bucket `a`: `[b, c, k]` of each triple `[a, b, c]`.
    let (start, keys) = bucket_sort(vertices, || {
        proper.iter().enumerate().map(|(k, &t)| {
            let [a, b, c] = sort3(t).0;
            (a as usize, [b, c, k as u32])
        })
    });
    // Per distinct triple: its first copy and the orientation it ends with, if any.
    let mut verdict: Vec<Option<[u32; 3]>> = filled(proper.len(), None, "triangle map")?;
    for (a, bucket) in start.windows(2).enumerate() {
        for group in keys[bucket[0]..bucket[1]].chunk_by(|x, y| x[..2] == y[..2]) {
            let first = group[0][2] as usize;
            if group.len() == 1 {
                verdict[first] = Some(proper[first]);
                continue;
            }
            report.duplicate += group.len() - 1;
            let net: i32 = group.iter().map(|&[_, _, k]| sort3(proper[k as usize]).1).sum();
            let (_, parity) = sort3(proper[first]);
            let [b, c] = [group[0][0], group[0][1]];
            let a = a as u32;
            verdict[first] = match net {
                0 => {
                    report.duplicate += 1;
                    None
                }
                _ if net.signum() == parity => Some(proper[first]),
                _ if net > 0 => Some([a, b, c]),
                _ => Some([a, c, b]),
            };
        }
    }
    Ok(verdict.into_iter().flatten().collect())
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

/// Drops vertices no triangle uses, keeping the order of the rest (in place).
pub(crate) fn compact(mut positions: Vec<Point3<f64>>, mut triangles: Vec<[u32; 3]>) -> Mesh {
    let mut new_index = vec![u32::MAX; positions.len()];
    for t in &triangles {
        for &i in t {
            new_index[i as usize] = 0;
        }
    }
    let mut kept = 0;
    for i in 0..positions.len() {
        if new_index[i] == 0 {
            new_index[i] = kept as u32;
            positions[kept] = positions[i];
            kept += 1;
        }
    }
    // With every vertex used, every index stays what it was.
    if kept < positions.len() {
        positions.truncate(kept);
        triangles.par_iter_mut().for_each(|t| *t = t.map(|i| new_index[i as usize]));
    }
    Mesh::new(positions, triangles)
}

/// Counts positions within `NEAR_DUPLICATE_TOLERANCE × diagonal` of another one. Positions are
/// sorted into cubic cells of that size; a position's near neighbours lie in its own cell or the
/// 26 around it, that is in nine columns `(x + dx, y + dy, z − 1 ..= z + 1)` of the sorted cells.
/// Shifting a cell by `(dx, dy, −1)` keeps the sorted order, so each column's start only moves
/// forward as the positions are visited in order: nine pointers walk the list once (a binary
/// search places them at the start of each parallel chunk). No coordinate is special, so a face
/// that is an axis-aligned grid (thousands of positions sharing an x) costs what any face does.
fn count_near_duplicates(positions: &[Point3<f64>]) -> Result<usize, MeshError> {
    // Positions per parallel chunk: enough to make the chunk-start searches negligible.
    near_duplicates_in_chunks(positions, 1 << 14)
}

fn near_duplicates_in_chunks(positions: &[Point3<f64>], chunk: usize) -> Result<usize, MeshError> {
    let (lo, hi) = super::volume::bounding_box(positions);
    let tol = NEAR_DUPLICATE_TOLERANCE * (hi - lo).norm();
    if tol == 0.0 || !tol.is_finite() {
        return Ok(0);
    }
    // Cells count from the box's low corner and a box side is at most the diagonal, so each
    // coordinate is below 1e9 + 1 and fits 30 bits: a cell and the position's index pack into one
    // `u128` (`x, y, z, index`, 32 bits each), which sorts and compares in two machine words.
    let cell_of = |p: &Point3<f64>| ((p - lo) / tol).map(|c| c.floor() as u32);
    let pack = |[x, y, z]: [u32; 3]| (u128::from(x) << 96) | (u128::from(y) << 64) | (u128::from(z) << 32);
    let mut cells: Vec<u128> = buffer(positions.len(), "near-duplicate cells")?;
    cells.par_extend(positions.par_iter().enumerate().map(|(i, p)| {
        let c = cell_of(p);
        pack([c.x, c.y, c.z]) | i as u128
    }));
    cells.par_sort_unstable();
    let index = |entry: u128| entry as u32;
    let columns: [(i64, i64); 9] = std::array::from_fn(|k| (k as i64 / 3 - 1, k as i64 % 3 - 1));
    // Column `(dx, dy)` of a cell: the packed keys from its lowest cell's first entry to its
    // highest cell's last, none if it lies below zero (a lowest z below zero is the same as
    // zero). Both ends grow with the cell in sorted order.
    let column = |entry: u128, (dx, dy): (i64, i64)| {
        let [x, y, z] = [(entry >> 96) as u32, (entry >> 64) as u32, (entry >> 32) as u32];
        let (x, y) = (u32::try_from(i64::from(x) + dx).ok()?, u32::try_from(i64::from(y) + dy).ok()?);
        Some((pack([x, y, z.saturating_sub(1)]), pack([x, y, z.saturating_add(1)]) | u128::from(u32::MAX)))
    };
    let near = cells
        .par_chunks(chunk)
        .map(|chunk| {
            // `from[k]`: the first entry not below column `k`'s lowest cell for the current position.
            let mut from = columns.map(|d| match column(chunk[0], d) {
                Some((low, _)) => cells.partition_point(|&e| e < low),
                None => 0,
            });
            chunk
                .iter()
                .filter(|&&entry| {
                    let i = index(entry);
                    let p = positions[i as usize];
                    let mut found = false;
                    for (from, &d) in from.iter_mut().zip(&columns) {
                        let Some((low, top)) = column(entry, d) else { continue };
                        while *from < cells.len() && cells[*from] < low {
                            *from += 1;
                        }
                        // Every pointer must advance, so the search goes on only while none is found.
                        found = found
                            || cells[*from..].iter().take_while(|&&e| e <= top).any(|&e| {
                                let j = index(e);
                                j != i && (positions[j as usize] - p).norm() <= tol
                            });
                    }
                    found
                })
                .count()
        })
        .sum();
    Ok(near)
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
        let (mesh, _, report) = weld(Mesh::new(positions, triangles)).unwrap();
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(mesh.triangles.len(), 2);
        assert_eq!(report, WeldReport { welded: 3, near_duplicates: 0, degenerate: 1, duplicate: 1 });
    }

    #[test]
    fn meshes_over_the_triangle_cap_are_refused_with_the_count() {
        assert!(within_triangle_cap(MAX_TRIANGLES).is_ok());
        let refused = within_triangle_cap(300_000_000).unwrap_err().to_string();
        assert_eq!(
            refused,
            "the mesh has 300000000 triangles, more than the 268435456 cutsim handles; decimate or split it"
        );
    }

    #[test]
    fn opposite_copies_cancel() {
        let positions = vec![p(0., 0., 0.), p(1., 0., 0.), p(0., 1., 0.)];
        let (mesh, _, report) = weld(Mesh::new(positions, vec![[0, 1, 2], [0, 2, 1]])).unwrap();
        assert!(mesh.triangles.is_empty());
        assert_eq!(report.duplicate, 2);
    }

    #[test]
    fn near_duplicates_are_counted_among_the_vertices_that_remain() {
        // Vertex 3 is within the tolerance of vertex 0, whose only triangles cancel.
        let positions =
            vec![p(0., 0., 0.), p(1., 0., 0.), p(0., 1., 0.), p(1e-12, 0., 0.), p(2., 0., 0.), p(0., 2., 0.)];
        let triangles = vec![[0, 1, 2], [0, 2, 1], [3, 4, 5]];
        let (mesh, _, report) = weld(Mesh::new(positions, triangles)).unwrap();
        assert_eq!((mesh.positions.len(), report.duplicate, report.near_duplicates), (3, 2, 0));
    }

    #[test]
    fn near_duplicates_are_counted_not_merged() {
        let positions = vec![p(0., 0., 0.), p(1., 0., 0.), p(0., 1., 0.), p(1e-12, 0., 0.)];
        let (mesh, _, report) = weld(Mesh::new(positions, vec![[0, 1, 2], [3, 2, 1]])).unwrap();
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(report.near_duplicates, 2);
    }

    #[test]
    fn near_duplicates_are_found_across_cells_of_a_grid() {
        // A 30 × 30 axis-aligned grid plus two near copies: one just across a cell boundary of
        // its original, one at a tolerance and a half (not near).
        let mut positions: Vec<Point3<f64>> =
            (0..900).map(|k| p(f64::from(k % 30), f64::from(k / 30), 0.0)).collect();
        let diagonal = (29.0f64 * 29.0 * 2.0).sqrt();
        let tol = NEAR_DUPLICATE_TOLERANCE * diagonal;
        positions.push(p(3.0 - 0.5 * tol, 4.0, 0.0));
        positions.push(p(7.0, 8.0 + 1.5 * tol, 0.0));
        assert_eq!(count_near_duplicates(&positions).unwrap(), 2);
    }

    #[test]
    fn near_duplicates_match_all_pairs_across_chunks() {
        // Clusters of positions at distances around the tolerance, cut into chunks of 7 so that
        // clusters straddle chunk starts; the count must be what comparing all pairs gives.
        let mut rng = crate::rng::SplitMix64::new(7);
        let mut uniform = || rng.next_f64();
        let mut positions = vec![p(0., 0., 0.), p(1., 1., 1.)];
        let tol = NEAR_DUPLICATE_TOLERANCE * 3f64.sqrt();
        for k in 0..600 {
            let base = p(f64::from(k % 10) * 0.1, f64::from(k / 10 % 10) * 0.1, f64::from(k / 100) * 0.1);
            let jitter = p(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).coords * 3.0 * tol;
            positions.push(base);
            positions.push(base + jitter);
        }
        let brute = (0..positions.len())
            .filter(|&i| (0..positions.len()).any(|j| j != i && (positions[j] - positions[i]).norm() <= tol))
            .count();
        assert!(brute > 100 && brute < positions.len() - 100, "{brute}");
        assert_eq!(near_duplicates_in_chunks(&positions, 7).unwrap(), brute);
        assert_eq!(count_near_duplicates(&positions).unwrap(), brute);
    }
}
