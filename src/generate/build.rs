//! Building blocks that every family is made of: grids of rings closed by poles (sphere topology)
//! or wrapped around (torus topology), lathes that turn a profile about the z axis, and prisms that
//! extrude a planar outline. Each block emits one closed, outward shell by construction, so a family
//! only has to place points; orientation follows from "rings run counter-clockwise about the
//! direction in which the rows advance".

use nalgebra::{Point2, Point3};

use crate::mesh::Mesh;

/// Sphere topology: a `south` pole, rows of rings (each of the same length, counter-clockwise
/// about the direction from south to north), and a `north` pole. Rows are emitted in order, so
/// the triangle list sweeps the surface from south to north (spatially coherent).
pub(crate) fn capped_grid(south: Point3<f64>, rings: &[Vec<Point3<f64>>], north: Point3<f64>) -> Mesh {
    let n = rings[0].len();
    debug_assert!(rings.iter().all(|r| r.len() == n));
    let mut positions = Vec::with_capacity(2 + n * rings.len());
    positions.push(south);
    for ring in rings {
        positions.extend_from_slice(ring);
    }
    positions.push(north);
    let ring_start = |j: usize| (1 + j * n) as u32;
    let north_index = (positions.len() - 1) as u32;
    let mut triangles = Vec::with_capacity(2 * n * rings.len());
    for i in 0..n {
        let next = (i + 1) % n;
        triangles.push([0, ring_start(0) + next as u32, ring_start(0) + i as u32]);
    }
    for j in 0..rings.len() - 1 {
        push_band(&mut triangles, ring_start(j), ring_start(j + 1), n);
    }
    let last = ring_start(rings.len() - 1);
    for i in 0..n {
        let next = (i + 1) % n;
        triangles.push([last + i as u32, last + next as u32, north_index]);
    }
    Mesh::new(positions, triangles)
}

/// Torus topology: rows of rings where the last row connects back to the first.
pub(crate) fn periodic_grid(rings: &[Vec<Point3<f64>>]) -> Mesh {
    let n = rings[0].len();
    debug_assert!(rings.iter().all(|r| r.len() == n));
    let positions: Vec<Point3<f64>> = rings.iter().flatten().copied().collect();
    let mut triangles = Vec::with_capacity(2 * n * rings.len());
    for j in 0..rings.len() {
        let next = (j + 1) % rings.len();
        push_band(&mut triangles, (j * n) as u32, (next * n) as u32, n);
    }
    Mesh::new(positions, triangles)
}

/// The quads between two consecutive rings, split along the same diagonal each time.
fn push_band(triangles: &mut Vec<[u32; 3]>, lower: u32, upper: u32, n: usize) {
    for i in 0..n as u32 {
        let next = (i + 1) % n as u32;
        let (a, b, c, d) = (lower + i, lower + next, upper + next, upper + i);
        triangles.push([a, b, c]);
        triangles.push([a, c, d]);
    }
}

/// Points of a profile in the (ρ, z) half-plane, ρ ≥ 0 the distance from the z axis.
pub(crate) type Profile = Vec<[f64; 2]>;

/// The ring of `n` points that a profile point `[ρ, z]` sweeps about the z axis.
fn lathe_ring(rho: f64, z: f64, n: usize) -> Vec<Point3<f64>> {
    (0..n)
        .map(|i| {
            let u = std::f64::consts::TAU * i as f64 / n as f64;
            Point3::new(rho * u.cos(), rho * u.sin(), z)
        })
        .collect()
}

/// Turns an open profile about the z axis with `n` segments. The profile runs from a point on
/// the axis (south pole) through points with ρ > 0 to a point on the axis (north pole), with the
/// material on its left (counter-clockwise in the (ρ, z) plane).
pub(crate) fn lathe(profile: &[[f64; 2]], n: usize) -> Mesh {
    let (first, last) = (profile[0], profile[profile.len() - 1]);
    debug_assert!(first[0] == 0.0 && last[0] == 0.0);
    let rings: Vec<_> = profile[1..profile.len() - 1].iter().map(|&[rho, z]| lathe_ring(rho, z, n)).collect();
    capped_grid(Point3::new(0.0, 0.0, first[1]), &rings, Point3::new(0.0, 0.0, last[1]))
}

/// Turns a closed profile loop (no point on the axis, counter-clockwise in the (ρ, z) plane)
/// about the z axis: a ring-shaped solid such as a torus.
pub(crate) fn lathe_loop(profile: &[[f64; 2]], n: usize) -> Mesh {
    let rings: Vec<_> = profile.iter().map(|&[rho, z]| lathe_ring(rho, z, n)).collect();
    periodic_grid(&rings)
}

/// The exact volume of the polyhedron that [`lathe`] or [`lathe_loop`] builds from `profile`.
///
/// Between two consecutive angles the mesh is the solid swept by chords: each profile point at
/// distance ρ moves along a straight chord, and that solid's volume is `sin(2π/n) ∫_P ρ dA`
/// (the Jacobian of the chord map is `ρ sin(2π/n)`; the side quads are planar isosceles
/// trapezoids, so their triangulation adds nothing). Summed over `n` wedges this is
/// `sinc(2π/n)` times the Pappus volume `2π ∫_P ρ dA` of the profile polygon P — so the
/// discretisation error of every lathe object is known in closed form, not estimated.
pub(crate) fn lathe_polyhedron_volume(profile: &[[f64; 2]], n: usize) -> f64 {
    let step = std::f64::consts::TAU / n as f64;
    n as f64 * step.sin() * profile_first_moment(profile)
}

/// `∫_P ρ dA` of the closed polygon through the profile points (the closing edge of an open
/// profile runs along the axis, where ρ = 0, and so adds nothing): Green's theorem per edge.
fn profile_first_moment(profile: &[[f64; 2]]) -> f64 {
    let mut sum = 0.0;
    for i in 0..profile.len() {
        let [x0, y0] = profile[i];
        let [x1, y1] = profile[(i + 1) % profile.len()];
        sum += (x0 + x1) * (x0 * y1 - x1 * y0);
    }
    sum / 6.0
}

/// Inserts points on each straight profile segment so that no step exceeds `max_step`. Collinear
/// points change neither the shape nor the volume; they keep triangles from becoming long
/// slivers on flat caps and straight sides, which gives cuts there a well-sampled section.
pub(crate) fn densify(profile: &[[f64; 2]], max_step: f64) -> Profile {
    let mut out = vec![profile[0]];
    for w in profile.windows(2) {
        let ([x0, y0], [x1, y1]) = (w[0], w[1]);
        let len = (x1 - x0).hypot(y1 - y0);
        let pieces = (len / max_step).ceil().max(1.0) as usize;
        for k in 1..=pieces {
            let t = k as f64 / pieces as f64;
            out.push([x0 + t * (x1 - x0), y0 + t * (y1 - y0)]);
        }
    }
    out
}

/// A circular arc of the profile from angle `from` to `to` (radians, about `centre`), both
/// ends included, in `pieces` equal steps.
pub(crate) fn arc(centre: [f64; 2], radius: f64, from: f64, to: f64, pieces: usize) -> Profile {
    (0..=pieces)
        .map(|k| {
            let a = from + (to - from) * k as f64 / pieces as f64;
            [centre[0] + radius * a.cos(), centre[1] + radius * a.sin()]
        })
        .collect()
}

/// Extrudes a simple polygon (counter-clockwise seen from +z) from `z0` up to `z1`. The caps are
/// ear-clipped, so concave outlines (stars, a U) get valid caps without extra vertices.
pub(crate) fn prism(outline: &[Point2<f64>], z0: f64, z1: f64) -> Mesh {
    let n = outline.len();
    let mut positions: Vec<Point3<f64>> = outline.iter().map(|p| Point3::new(p.x, p.y, z0)).collect();
    positions.extend(outline.iter().map(|p| Point3::new(p.x, p.y, z1)));
    let cap = ear_clip(outline);
    let mut triangles = Vec::with_capacity(2 * cap.len() + 2 * n);
    // Bottom faces down: reverse the counter-clockwise cap.
    triangles.extend(cap.iter().map(|&[a, b, c]| [a, c, b]));
    let top = n as u32;
    triangles.extend(cap.iter().map(|&[a, b, c]| [a + top, b + top, c + top]));
    push_band(&mut triangles, 0, top, n);
    Mesh::new(positions, triangles)
}

/// Ear clipping of a simple counter-clockwise polygon: repeatedly cut off a convex corner whose
/// triangle contains no other polygon vertex. O(n³) in the worst case, fine for outlines of a
/// few dozen points; it scans from the lowest index so the result is deterministic.
pub(crate) fn ear_clip(outline: &[Point2<f64>]) -> Vec<[u32; 3]> {
    let cross = |o: Point2<f64>, a: Point2<f64>, b: Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut left: Vec<usize> = (0..outline.len()).collect();
    let mut triangles = Vec::with_capacity(outline.len().saturating_sub(2));
    while left.len() > 3 {
        let m = left.len();
        let ear = (0..m).find(|&i| {
            let (ia, ib, ic) = (left[(i + m - 1) % m], left[i], left[(i + 1) % m]);
            let (a, b, c) = (outline[ia], outline[ib], outline[ic]);
            cross(a, b, c) > 0.0
                && left.iter().all(|&j| {
                    j == ia
                        || j == ib
                        || j == ic
                        || !(cross(a, b, outline[j]) >= 0.0
                            && cross(b, c, outline[j]) >= 0.0
                            && cross(c, a, outline[j]) >= 0.0)
                })
        });
        let i = ear.expect("a simple polygon always has an ear");
        triangles.push([left[(i + m - 1) % m] as u32, left[i] as u32, left[(i + 1) % m] as u32]);
        left.remove(i);
    }
    triangles.push([left[0] as u32, left[1] as u32, left[2] as u32]);
    triangles
}

/// Signed area of a polygon (positive when counter-clockwise): the shoelace formula.
pub(crate) fn polygon_area(outline: &[Point2<f64>]) -> f64 {
    let n = outline.len();
    (0..n)
        .map(|i| {
            let (a, b) = (outline[i], outline[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        / 2.0
}

/// Appends `other` to `mesh` as a further shell.
pub(crate) fn append(mesh: &mut Mesh, other: &Mesh) {
    let offset = mesh.positions.len() as u32;
    mesh.positions.extend_from_slice(&other.positions);
    mesh.triangles.extend(other.triangles.iter().map(|t| t.map(|i| i + offset)));
}

/// Turns every triangle around, so the shell faces inward (a cavity).
pub(crate) fn reversed(mut mesh: Mesh) -> Mesh {
    for t in &mut mesh.triangles {
        t.swap(1, 2);
    }
    mesh
}

/// Applies `f` to every position.
pub(crate) fn mapped(mut mesh: Mesh, f: impl Fn(Point3<f64>) -> Point3<f64>) -> Mesh {
    for p in &mut mesh.positions {
        *p = f(*p);
    }
    mesh
}
