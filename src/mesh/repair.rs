//! Repairs that make a welded mesh a solid: holes are closed by fanning each boundary loop from its
//! centroid, and shells are oriented by nesting. An outermost shell faces out, a shell inside it is
//! a cavity and faces in, an island inside the cavity faces out again: even nesting depth positive,
//! odd depth negative. Flipping every negative shell instead would fill hollow objects' cavities.
//! Shells that cross each other (overlap without nesting) cannot be fixed by orientation; they are
//! reported, since the signed sum counts their overlap twice.

use nalgebra::{Point3, Vector3};

use super::topology::boundary_loops;
use super::volume::{bounding_box, tet6};
use super::Mesh;

/// Closes every boundary loop with a fan from a new vertex at the loop's centroid (one triangle
/// for a three-edge loop). Returns the length of each loop closed.
pub(crate) fn fill_holes(mesh: &mut Mesh) -> Result<Vec<usize>, String> {
    let loops = boundary_loops(mesh)?;
    let mut lengths = Vec::with_capacity(loops.len());
    for lp in loops {
        lengths.push(lp.len());
        match lp.len() {
            0..=2 => return Err(format!("a boundary loop has only {} edges", lp.len())),
            3 => mesh.triangles.push([lp[0], lp[2], lp[1]]),
            k => {
                let centre = lp.iter().fold(Vector3::zeros(), |s, &i| s + mesh.positions[i as usize].coords)
                    / k as f64;
                let c = mesh.positions.len() as u32;
                mesh.positions.push(Point3::from(centre));
                for i in 0..k {
                    // The fill runs against the boundary: edge v(i+1) → v(i).
                    mesh.triangles.push([c, lp[(i + 1) % k], lp[i]]);
                }
            }
        }
    }
    Ok(lengths)
}

/// One shell's triangles and extent.
struct Shell {
    triangles: Vec<u32>,
    lo: Point3<f64>,
    hi: Point3<f64>,
    volume6: f64,
}

/// How nesting changed the shells.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct Nesting {
    /// Nesting depth of each shell (0 = outermost).
    pub depth: Vec<usize>,
    /// The innermost shell containing each shell, if any.
    pub parent: Vec<Option<usize>>,
    /// Shells whose triangles were all turned.
    pub flipped: Vec<usize>,
    /// Pairs of shells that cross each other.
    pub crossing: Vec<(usize, usize)>,
}

/// Orients every closed shell by its nesting depth (see the module docs).
pub(crate) fn orient_by_nesting(mesh: &mut Mesh, shell_of: &[u32], shells: usize) -> Nesting {
    let mut list: Vec<Shell> = (0..shells)
        .map(|_| Shell { triangles: Vec::new(), lo: Point3::origin(), hi: Point3::origin(), volume6: 0.0 })
        .collect();
    for (t, &s) in shell_of.iter().enumerate() {
        list[s as usize].triangles.push(t as u32);
    }
    let reference = super::volume::bbox_centre(&mesh.positions);
    for shell in &mut list {
        let points: Vec<Point3<f64>> =
            shell.triangles.iter().flat_map(|&t| mesh.corners(t as usize)).collect();
        (shell.lo, shell.hi) = bounding_box(&points);
        shell.volume6 = shell
            .triangles
            .iter()
            .map(|&t| {
                let [a, b, c] = mesh.corners(t as usize);
                tet6(&reference, &a, &b, &c)
            })
            .sum();
    }
    let mut nesting = Nesting { depth: vec![0; shells], parent: vec![None; shells], ..Default::default() };
    let mut containers: Vec<Vec<usize>> = vec![Vec::new(); shells];
    if shells > 1 {
        for a in 0..shells {
            for b in 0..shells {
                if a == b || !boxes_overlap(&list[a], &list[b]) {
                    continue;
                }
                let samples = sample_points(mesh, &list[a]);
                let inside = samples.iter().filter(|p| contains(mesh, &list[b], p)).count();
                if inside == samples.len() && box_inside(&list[a], &list[b]) {
                    nesting.depth[a] += 1;
                    containers[a].push(b);
                } else if inside > 0 && a < b {
                    nesting.crossing.push((a, b));
                } else if inside == 0 && a < b {
                    // `b` may still poke into `a`; the pair is tested the other way round too.
                    let back = sample_points(mesh, &list[b]);
                    let back_inside = back.iter().filter(|p| contains(mesh, &list[a], p)).count();
                    // Vertex samples miss a rod through a box with all its vertices outside:
                    // then only the surfaces themselves can tell.
                    let crossing = if back_inside == 0 {
                        surfaces_cross(mesh, &list[a], &list[b]) || surfaces_cross(mesh, &list[b], &list[a])
                    } else {
                        back_inside < back.len()
                    };
                    if crossing {
                        nesting.crossing.push((a, b));
                    }
                }
            }
        }
    }
    // The innermost container is the one nested deepest itself.
    for (a, found) in containers.iter().enumerate() {
        nesting.parent[a] = found.iter().copied().max_by_key(|&b| (nesting.depth[b], std::cmp::Reverse(b)));
    }
    for (s, shell) in list.iter().enumerate() {
        let want_positive = nesting.depth[s].is_multiple_of(2);
        if shell.volume6 != 0.0 && (shell.volume6 > 0.0) != want_positive {
            for &t in &shell.triangles {
                mesh.triangles[t as usize].swap(1, 2);
            }
            nesting.flipped.push(s);
        }
    }
    nesting.crossing.sort_unstable();
    nesting.crossing.dedup();
    nesting
}

fn boxes_overlap(a: &Shell, b: &Shell) -> bool {
    (0..3).all(|i| a.lo[i] <= b.hi[i] && b.lo[i] <= a.hi[i])
}

fn box_inside(inner: &Shell, outer: &Shell) -> bool {
    (0..3).all(|i| outer.lo[i] <= inner.lo[i] && inner.hi[i] <= outer.hi[i])
}

/// Whether an edge of shell `a` passes through the interior of a triangle of shell `b`. Only the
/// parts inside both boxes are compared; touching (an end or an edge on the other surface) is
/// not crossing.
fn surfaces_cross(mesh: &Mesh, a: &Shell, b: &Shell) -> bool {
    let lo = Point3::from(a.lo.coords.sup(&b.lo.coords));
    let hi = Point3::from(a.hi.coords.inf(&b.hi.coords));
    let near = |points: &[Point3<f64>]| {
        (0..3).all(|i| points.iter().any(|p| p[i] >= lo[i]) && points.iter().any(|p| p[i] <= hi[i]))
    };
    let targets: Vec<[Point3<f64>; 3]> =
        b.triangles.iter().map(|&t| mesh.corners(t as usize)).filter(|c| near(c)).collect();
    if targets.is_empty() {
        return false;
    }
    a.triangles.iter().any(|&t| {
        let corners = mesh.corners(t as usize);
        (0..3).any(|k| {
            let (p, q) = (corners[k], corners[(k + 1) % 3]);
            near(&[p, q]) && targets.iter().any(|[u, v, w]| segment_crosses_triangle(&p, &q, u, v, w))
        })
    })
}

/// Does the open segment `p`–`q` pass through the open triangle `a b c`?
fn segment_crosses_triangle(
    p: &Point3<f64>,
    q: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> bool {
    let (dir, e1, e2) = (q - p, b - a, c - a);
    let h = dir.cross(&e2);
    let det = e1.dot(&h);
    if det == 0.0 {
        return false;
    }
    let s = p - a;
    let u = s.dot(&h) / det;
    let r = s.cross(&e1);
    let v = dir.dot(&r) / det;
    let along = e2.dot(&r) / det;
    u > 0.0 && v > 0.0 && u + v < 1.0 && along > 0.0 && along < 1.0
}

/// Points on the shell's surface to test against other shells: up to 64 vertices spread over its
/// triangle list, enough to see a spout that pokes into a body.
fn sample_points(mesh: &Mesh, shell: &Shell) -> Vec<Point3<f64>> {
    const SAMPLES: usize = 64;
    let n = shell.triangles.len();
    let k = SAMPLES.min(n);
    (0..k)
        .map(|i| {
            let t = shell.triangles[i * n / k] as usize;
            // Nudge off the vertex toward the triangle centroid so the ray starts inside a face.
            let [a, b, c] = mesh.corners(t);
            let centroid = (a.coords + b.coords + c.coords) / 3.0;
            Point3::from(a.coords * 0.9 + centroid * 0.1)
        })
        .collect()
}

/// Whether `p` is inside the closed shell, by the parity of a ray's crossings. The ray direction
/// is fixed and deliberately skew to the axes so it rarely grazes an edge of a modelled mesh.
fn contains(mesh: &Mesh, shell: &Shell, p: &Point3<f64>) -> bool {
    let dir = Vector3::new(0.577_350_269_189_625_8, 0.577_350_269_189_625_7, 0.577_350_269_189_626)
        + Vector3::new(0.0123456789, -0.0234567891, 0.0034567891);
    let mut crossings = 0;
    for &t in &shell.triangles {
        let [a, b, c] = mesh.corners(t as usize);
        if ray_hits_triangle(p, &dir, &a, &b, &c) {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

/// Möller–Trumbore: does the ray `p + s·dir`, `s > 0`, pass through the triangle?
fn ray_hits_triangle(
    p: &Point3<f64>,
    dir: &Vector3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> bool {
    let (e1, e2) = (b - a, c - a);
    let q = dir.cross(&e2);
    let det = e1.dot(&q);
    if det == 0.0 {
        return false;
    }
    let s = p - a;
    let u = s.dot(&q) / det;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let r = s.cross(&e1);
    let v = dir.dot(&r) / det;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    e2.dot(&r) / det > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{box_mesh, cube, merge, uv_sphere, with_open_top};
    use crate::mesh::topology::analyse;
    use crate::mesh::volume::signed_volume;
    use approx::assert_relative_eq;

    #[test]
    fn open_top_is_closed_by_a_fan() {
        let mut mesh = with_open_top(cube());
        let lengths = fill_holes(&mut mesh).unwrap();
        assert_eq!(lengths, vec![4]);
        assert!(analyse(&mesh).is_closed());
        assert_relative_eq!(signed_volume(&mesh), 1.0, epsilon = 1e-15);
    }

    #[test]
    fn hollow_sphere_keeps_its_cavity_and_islands_face_out() {
        // Outer sphere, a cavity, an island in the cavity — all given facing outward.
        let outer = uv_sphere(Point3::origin(), 3.0, 32);
        let cavity = uv_sphere(Point3::origin(), 2.0, 32);
        let island = box_mesh(Point3::new(-0.5, -0.5, -0.5), Point3::new(0.5, 0.5, 0.5));
        let mut mesh = merge(&[outer.clone(), cavity.clone(), island]);
        let topology = analyse(&mesh);
        let nesting = orient_by_nesting(&mut mesh, &topology.shell_of, topology.shells);
        assert_eq!(nesting.depth, vec![0, 1, 2]);
        assert_eq!(nesting.parent, vec![None, Some(0), Some(1)]);
        assert_eq!(nesting.flipped, vec![1]);
        assert!(nesting.crossing.is_empty());
        let expected = signed_volume(&outer) - signed_volume(&cavity) + 1.0;
        assert_relative_eq!(signed_volume(&mesh), expected, max_relative = 1e-12);
    }

    #[test]
    fn crossing_shells_are_reported() {
        let a = cube();
        let b = box_mesh(Point3::new(0.5, 0.25, 0.25), Point3::new(1.5, 0.75, 0.75));
        let mut mesh = merge(&[a, b]);
        let topology = analyse(&mesh);
        let nesting = orient_by_nesting(&mut mesh, &topology.shell_of, topology.shells);
        assert_eq!(nesting.crossing, vec![(0, 1)]);
        assert_eq!(nesting.depth, vec![0, 0]);
    }

    #[test]
    fn rod_through_a_box_with_no_vertex_inside_is_crossing() {
        // Neither shell has a vertex inside the other; only their surfaces cross.
        let big = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(2.0, 2.0, 2.0));
        let rod = box_mesh(Point3::new(0.8, 0.7, -1.0), Point3::new(1.2, 1.3, 3.0));
        let mut mesh = merge(&[big, rod]);
        let topology = analyse(&mesh);
        let nesting = orient_by_nesting(&mut mesh, &topology.shell_of, topology.shells);
        assert_eq!(nesting.crossing, vec![(0, 1)]);
        assert_eq!(nesting.depth, vec![0, 0]);
    }

    #[test]
    fn boxes_that_only_touch_do_not_cross() {
        let a = cube();
        let b = box_mesh(Point3::new(1.0, 0.25, 0.25), Point3::new(2.0, 0.75, 0.75));
        let mut mesh = merge(&[a, b]);
        let topology = analyse(&mesh);
        let nesting = orient_by_nesting(&mut mesh, &topology.shell_of, topology.shells);
        assert!(nesting.crossing.is_empty(), "{:?}", nesting.crossing);
    }
}
