//! Meshes built to hit the worst case of a load phase: vertex keys that all collide in FxHash,
//! axis-aligned grids (many positions share a coordinate), and many shells whose bounding boxes
//! overlap (concentric spheres, tilted plates in a row). Each comes with its benign twin, so a
//! bench can quote the ratio of the two in the same run (`benches/prepare.rs`), and the unit
//! tests build their multi-shell cases from the same pieces.

use nalgebra::{Point3, Rotation3, Vector3};

use crate::mesh::Mesh;

/// FxHasher's multiplier (rustc-hash 2).
const FX_K: u64 = 0xf135_7aea_2e62_a9c5;

/// Inverse of an odd `k` modulo 2^64 (Newton's iteration doubles the correct bits each step).
fn inverse_mod_2_64(k: u64) -> u64 {
    let mut x = k;
    for _ in 0..6 {
        x = x.wrapping_mul(2u64.wrapping_sub(k.wrapping_mul(x)));
    }
    x
}

/// A closed height field over an `n × n` grid: top vertices `(x_i, y_j, z_ij)` with `z` in
/// `[2^-31, 2)`, a flat bottom at `z = -1`, and walls. With `colliding`, every top vertex's key
/// `[x, y, z]` (bit patterns, hashed by FxHasher one word after the other, h = ((h + w)·K) per word)
/// agrees with every other in the low 57 bits of the hash state, so all land in one probe sequence
/// of a hashbrown table with one tag: `z` is solved from `x` and `y` so that `x·K³ + y·K² + z·K`
/// is the same modulo 2^57, and its top 7 bits are fixed to `0b0011111` (a finite number below 2).
/// Without, `z` takes the same range from a fixed pseudo-random sequence.
pub fn height_field(n: u32, colliding: bool) -> Mesh {
    let k_inv = inverse_mod_2_64(FX_K);
    let low57 = (1u64 << 57) - 1;
    let top = 0b001_1111u64 << 57;
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut positions = Vec::with_capacity((n * n * 2) as usize);
    let coordinate = |i: u32| 1.0 + f64::from(i) / f64::from(n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (coordinate(i), coordinate(j));
            let low = if colliding {
                let (xb, yb) = (x.to_bits(), y.to_bits());
                let rest = xb.wrapping_mul(FX_K).wrapping_mul(FX_K).wrapping_add(yb.wrapping_mul(FX_K));
                0u64.wrapping_sub(rest.wrapping_mul(FX_K)).wrapping_mul(k_inv) & low57
            } else {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                state & low57
            };
            positions.push(Point3::new(x, y, f64::from_bits(top | low)));
        }
    }
    let top_index = |i: u32, j: u32| j * n + i;
    let base = positions.len() as u32;
    // The bottom ring: the grid's boundary dropped to z = -1, plus its centre for a fan.
    let ring: Vec<(u32, u32)> = (0..n - 1)
        .map(|i| (i, 0))
        .chain((0..n - 1).map(|j| (n - 1, j)))
        .chain((1..n).rev().map(|i| (i, n - 1)))
        .chain((1..n).rev().map(|j| (0, j)))
        .collect();
    for &(i, j) in &ring {
        positions.push(Point3::new(coordinate(i), coordinate(j), -1.0));
    }
    let centre = positions.len() as u32;
    positions.push(Point3::new(coordinate(n - 1) / 2.0 + 0.5, coordinate(n - 1) / 2.0 + 0.5, -1.0));
    let mut triangles = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let (a, b, c, d) =
                (top_index(i, j), top_index(i + 1, j), top_index(i + 1, j + 1), top_index(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    let m = ring.len() as u32;
    for k in 0..m {
        let (i0, j0) = ring[k as usize];
        let (i1, j1) = ring[((k + 1) % m) as usize];
        let (t0, t1, b0, b1) = (top_index(i0, j0), top_index(i1, j1), base + k, base + (k + 1) % m);
        // The ring runs counter-clockwise seen from above: walls face out, the bottom faces down.
        triangles.push([t0, b0, b1]);
        triangles.push([t0, b1, t1]);
        triangles.push([centre, b1, b0]);
    }
    Mesh::new(positions, triangles)
}

/// A box `[0,1]³` whose six faces are `n × n` grids of squares (`12 n²` triangles), turned by
/// `rotation`.
pub fn grid_box(n: u32, rotation: &Rotation3<f64>) -> Mesh {
    let mut mesh = Mesh::default();
    let s = |i: u32| f64::from(i) / f64::from(n);
    // Each face: a fixed axis and side, two in-plane axes ordered so the face points out.
    for (axis, side) in [(0usize, 0.0), (0, 1.0), (1, 0.0), (1, 1.0), (2, 0.0), (2, 1.0)] {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let base = mesh.positions.len() as u32;
        for j in 0..=n {
            for i in 0..=n {
                let mut p = Point3::origin();
                p[axis] = side;
                p[u] = s(i);
                p[v] = s(j);
                mesh.positions.push(rotation * p);
            }
        }
        let at = |i: u32, j: u32| base + j * (n + 1) + i;
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                if side > 0.5 {
                    mesh.triangles.extend([[a, b, c], [a, c, d]]);
                } else {
                    mesh.triangles.extend([[a, c, b], [a, d, c]]);
                }
            }
        }
    }
    mesh
}

/// A generic rotation for the benign twin of [`grid_box`].
pub fn skew() -> Rotation3<f64> {
    Rotation3::from_euler_angles(0.3, 0.5, 0.7)
}

/// A UV sphere about `centre` with `segments` around and `segments / 2` rings (at least 2),
/// outward.
pub fn uv_sphere(centre: Point3<f64>, radius: f64, segments: u32) -> Mesh {
    let rings = (segments / 2).max(2);
    let mut positions = vec![centre + Vector3::new(0.0, 0.0, radius)];
    for r in 1..rings {
        let theta = std::f64::consts::PI * f64::from(r) / f64::from(rings);
        for s in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * f64::from(s) / f64::from(segments);
            positions.push(
                centre + radius * Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()),
            );
        }
    }
    positions.push(centre - Vector3::new(0.0, 0.0, radius));
    let south = positions.len() as u32 - 1;
    let ring = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let mut triangles = Vec::new();
    for s in 0..segments {
        triangles.push([0, ring(1, s), ring(1, s + 1)]);
        triangles.push([south, ring(rings - 1, s + 1), ring(rings - 1, s)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            triangles.push([ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)]);
            triangles.push([ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)]);
        }
    }
    Mesh::new(positions, triangles)
}

/// All meshes in one, indices offset.
pub fn merge(meshes: &[Mesh]) -> Mesh {
    let mut out = Mesh::default();
    for m in meshes {
        let base = out.positions.len() as u32;
        out.positions.extend_from_slice(&m.positions);
        out.triangles.extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    out
}

/// `count` concentric UV spheres of radius 1, 2, …, all facing out (every inner one is a cavity
/// or an island of the next).
pub fn concentric_shells(count: u32) -> Mesh {
    let spheres: Vec<Mesh> = (1..=count).map(|r| uv_sphere(Point3::origin(), f64::from(r), 12)).collect();
    merge(&spheres)
}

/// `count` thin square plates (1 × 1 × 0.004) in a row along x, 0.02 apart, each turned 45° about
/// y, so that each plate's bounding box overlaps those of about 35 neighbours while no two touch.
pub fn tilted_plates(count: u32) -> Mesh {
    let turn = Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_4);
    let plates: Vec<Mesh> = (0..count)
        .map(|k| {
            let mut plate = grid_box(1, &Rotation3::identity());
            for p in &mut plate.positions {
                *p = Point3::new(p.x - 0.5, p.y - 0.5, (p.z - 0.5) * 0.004);
                *p = turn * *p + Vector3::new(0.02 * f64::from(k), 0.0, 0.0);
            }
            plate
        })
        .collect();
    merge(&plates)
}

/// A cone of `2n` triangles: `n` around the base centre, `n` around the apex. Both the centre and
/// the apex have valence `n`: a cut plane through them crosses a fan of `n` triangles.
pub fn fan_cone(n: u32) -> Mesh {
    let step = std::f64::consts::TAU / f64::from(n);
    let mut positions: Vec<Point3<f64>> =
        (0..n).map(|i| Point3::new((f64::from(i) * step).cos(), (f64::from(i) * step).sin(), 0.0)).collect();
    positions.push(Point3::new(0.0, 0.0, 0.0));
    positions.push(Point3::new(0.0, 0.0, 1.5));
    let (centre, apex) = (n, n + 1);
    let triangles = (0..n)
        .flat_map(|i| {
            let j = (i + 1) % n;
            [[i, j, apex], [centre, j, i]]
        })
        .collect();
    Mesh::new(positions, triangles)
}
