//! Shells oriented by nesting. An outermost shell faces out, a shell inside it is a cavity and
//! faces in, an island inside the cavity faces out again: even nesting depth positive, odd depth
//! negative. Flipping every negative shell instead would fill hollow objects' cavities. Shells
//! that cross each other (overlap without nesting) cannot be fixed by orientation; they are
//! reported, since the signed sum counts their overlap twice.
//!
//! Two closed surfaces either cross (an edge of one passes through a face of the other), or one
//! lies wholly inside the other, or they are apart. So crossing is decided first, on the surfaces
//! themselves, and for shells that do not cross one point tells the rest: shell `a` is inside `b`
//! when a point of `a` is. Both questions go through bounding-volume hierarchies (one per shell,
//! one over shell boxes, one over all triangles), so a thousand shells whose boxes all overlap
//! cost pairs × a tree query, not pairs × triangles × samples. Every sign is an exact `orient3d`:
//! a determinant of −2e-18 between two parallel plates is parallel, not a crossing.

use nalgebra::{Point3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy, BvhNode, TraversalAction};
use rayon::prelude::*;

use super::volume::{mass_properties, tet6, MassProperties};
use super::Mesh;

/// How nesting changed the shells.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Nesting {
    /// Nesting depth of each shell (0 = outermost).
    pub depth: Vec<usize>,
    /// The innermost shell containing each shell, if any.
    pub parent: Vec<Option<usize>>,
    /// Shells whose triangles were all turned.
    pub flipped: Vec<usize>,
    /// Pairs of shells that cross each other, `(a, b)` with `a < b`, sorted.
    pub crossing: Vec<(usize, usize)>,
    /// The solid's mass properties, when deciding the orientation measured them as they stand:
    /// for a lone shell that needed no turn.
    pub mass: Option<MassProperties>,
}

/// One shell's triangles, extent and tree.
struct Shell {
    triangles: Vec<u32>,
    /// The shell's distinct vertices, for a shell of at most [`FACE_TEST_BUDGET`] triangles (else
    /// none: see [`clear_of_faces`]).
    vertices: Vec<u32>,
    aabb: Aabb,
    /// Over the shell's triangles; leaf `k` is `triangles[k]`.
    tree: Bvh,
    /// Six times the signed volume, about the mesh's box centre.
    volume6: f64,
    /// Centre of the shell's box.
    centre: Point3<f64>,
    /// No vertex is farther from `centre` than this.
    outer_radius: f64,
    /// No face comes nearer to `centre` than this (the nearest face plane): the ball of this
    /// radius holds no part of the surface.
    inner_radius: f64,
}

/// Orients every closed shell by its nesting depth (see the module docs); with `turn` false, only
/// finds the nesting (for a surface whose orientation is known right, such as the robust engine's
/// rebuilt solid, where a touch that rounding makes look like a crossing must not turn a shell).
pub(crate) fn orient_by_nesting(mesh: &mut Mesh, shell_of: &[u32], shells: usize, turn: bool) -> Nesting {
    let mut nesting = Nesting { depth: vec![0; shells], parent: vec![None; shells], ..Default::default() };
    if shells == 1 {
        // A lone shell has nothing to nest in: only its volume's sign counts, so no boxes, radii
        // or trees are built (for a large mesh they cost more than all the rest of this module).
        // The volume comes with the other mass properties, which stand if nothing turns.
        let mass = mass_properties(mesh);
        if turn && faces_wrong_way(mass.volume, 0) {
            mesh.triangles.iter_mut().for_each(|t| t.swap(1, 2));
            nesting.flipped.push(0);
        } else {
            nesting.mass = Some(mass);
        }
        return nesting;
    }
    let list = collect_shells(mesh, shell_of, shells);
    let everything = Bvh::from_leaves(
        BvhBuildStrategy::Binned,
        &(0..mesh.triangles.len()).map(|t| triangle_aabb(&mesh.corners(t))).collect::<Vec<_>>(),
    );
    let boxes = Bvh::from_leaves(BvhBuildStrategy::Binned, &list.iter().map(|s| s.aabb).collect::<Vec<_>>());
    let span = (everything.root_aabb().maxs - everything.root_aabb().mins).norm();
    // Per shell: the shells it lies in, and the later shells it crosses.
    let found: Vec<(Vec<usize>, Vec<usize>)> = (0..shells)
        .into_par_iter()
        .map(|a| {
            let (mesh, list) = (&*mesh, &list);
            let inside = shells_around(mesh, shell_of, &everything, span, &list[a], a);
            let (mut containers, mut crosses) = (Vec::new(), Vec::new());
            for b in boxes.intersect_aabb(&list[a].aabb).map(|b| b as usize) {
                if b == a {
                    continue;
                }
                let may_nest = inside.binary_search(&(b as u32)).is_ok() && box_inside(&list[a], &list[b]);
                if !may_nest && b < a {
                    continue; // the pair's crossing is decided from `b`'s side
                }
                let (nested, crossing) = match surfaces_contact(mesh, &list[a], &list[b]) {
                    Contact::Cross => (false, true),
                    Contact::Apart => (may_nest, false),
                    Contact::Touch => touching_verdict(mesh, &list[a], &list[b], span),
                };
                if crossing && a < b {
                    crosses.push(b);
                } else if nested {
                    containers.push(b);
                }
            }
            (containers, crosses)
        })
        .collect();
    for (a, (containers, crosses)) in found.iter().enumerate() {
        nesting.depth[a] = containers.len();
        nesting.crossing.extend(crosses.iter().map(|&b| (a, b)));
    }
    // The innermost container is the one nested deepest itself.
    for (a, (containers, _)) in found.iter().enumerate() {
        nesting.parent[a] =
            containers.iter().copied().max_by_key(|&b| (nesting.depth[b], std::cmp::Reverse(b)));
    }
    for (s, shell) in list.iter().enumerate() {
        if turn && faces_wrong_way(shell.volume6, nesting.depth[s]) {
            for &t in &shell.triangles {
                mesh.triangles[t as usize].swap(1, 2);
            }
            nesting.flipped.push(s);
        }
    }
    nesting.crossing.sort_unstable();
    nesting
}

/// Whether a shell of signed volume `volume` (or any positive multiple of it) at nesting `depth`
/// must be turned (a NaN volume is turned like a negative one; a zero one is left alone).
fn faces_wrong_way(volume: f64, depth: usize) -> bool {
    volume != 0.0 && (volume > 0.0) != depth.is_multiple_of(2)
}

fn collect_shells(mesh: &Mesh, shell_of: &[u32], shells: usize) -> Vec<Shell> {
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); shells];
    for (t, &s) in shell_of.iter().enumerate() {
        members[s as usize].push(t as u32);
    }
    let reference = super::volume::bbox_centre(&mesh.positions);
    members
        .into_par_iter()
        .map(|triangles| {
            let aabbs: Vec<Aabb> =
                triangles.iter().map(|&t| triangle_aabb(&mesh.corners(t as usize))).collect();
            let aabb = aabbs.iter().fold(Aabb::new_invalid(), |all, b| all.merged(b));
            let volume6 = triangles
                .iter()
                .map(|&t| {
                    let [a, b, c] = mesh.corners(t as usize);
                    tet6(&reference, &a, &b, &c)
                })
                .sum();
            let centre = aabb.center();
            let (mut outer, mut inner) = (0.0f64, f64::INFINITY);
            for &t in &triangles {
                let [a, b, c] = mesh.corners(t as usize);
                outer = outer.max((a - centre).norm()).max((b - centre).norm()).max((c - centre).norm());
                let normal = (b - a).cross(&(c - a));
                inner = inner.min((centre - a).dot(&normal).abs() / normal.norm());
            }
            // Margins far above the rounding of the sums above.
            let (outer_radius, inner_radius) = (outer * (1.0 + 1e-9), inner * (1.0 - 1e-9));
            let tree = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
            let mut vertices = Vec::new();
            if triangles.len() <= FACE_TEST_BUDGET {
                vertices.extend(triangles.iter().flat_map(|&t| mesh.triangles[t as usize]));
                vertices.sort_unstable();
                vertices.dedup();
            }
            Shell { tree, triangles, vertices, aabb, volume6, centre, outer_radius, inner_radius }
        })
        .collect()
}

fn triangle_aabb(corners: &[Point3<f64>; 3]) -> Aabb {
    Aabb::from_points(corners.iter().copied())
}

fn box_inside(inner: &Shell, outer: &Shell) -> bool {
    (0..3).all(|i| outer.aabb.mins[i] <= inner.aabb.mins[i] && inner.aabb.maxs[i] <= outer.aabb.maxs[i])
}

/// How two surfaces meet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Contact {
    /// An edge of one passes through the inside of a face of the other.
    Cross,
    /// They touch without passing through (a corner or an edge on the other surface, faces in
    /// one plane): only points of each can tell whether one is inside the other.
    Touch,
    /// No face of one meets a face of the other.
    Apart,
}

fn surfaces_contact(mesh: &Mesh, a: &Shell, b: &Shell) -> Contact {
    let Some(overlap) = a.aabb.intersection(&b.aabb) else { return Contact::Apart };
    // One shell within the other's empty ball, or the two balls apart: the surfaces cannot meet.
    let distance = (a.centre - b.centre).norm();
    if distance + a.outer_radius < b.inner_radius
        || distance + b.outer_radius < a.inner_radius
        || distance > a.outer_radius + b.outer_radius
    {
        return Contact::Apart;
    }
    // Nested boxes (otherwise the test nearly always fails, at a cost): the inner shell's vertices
    // against the outer one's face planes.
    if (box_inside(a, b) && clear_of_faces(mesh, a, b)) || (box_inside(b, a) && clear_of_faces(mesh, b, a)) {
        return Contact::Apart;
    }
    // Both trees descended together: only pairs of nodes whose boxes meet (and meet the
    // overlap of the shells' boxes) are opened.
    let within = |n: &BvhNode| n.aabb().intersects(&overlap);
    let pairs = a.tree.leaf_pairs(&b.tree, |x: &BvhNode, y: &BvhNode| x.intersects(y) && within(x));
    let mut contact = Contact::Apart;
    for (i, j) in pairs {
        let (face, near) =
            (mesh.corners(a.triangles[i as usize] as usize), mesh.corners(b.triangles[j as usize] as usize));
        match triangles_contact(&face, &near) {
            Contact::Cross => return Contact::Cross,
            Contact::Touch => contact = Contact::Touch,
            Contact::Apart => {}
        }
    }
    contact
}

/// Most vertex × face products [`clear_of_faces`] takes on (about the work of the two trees'
/// descent for small shells).
const FACE_TEST_BUDGET: usize = 1 << 16;

/// Whether every face plane of `b` has all of `a`'s vertices clearly on one side: then `a`'s
/// surface (in their convex hull) meets no face of `b`, and every pair of faces would be found
/// apart. This settles nested shells whose faces are far larger than the gap between them
/// (concentric spheres), where boxes and balls cannot: it takes O(vertices × faces), so it is
/// tried only on small shells and nested boxes. Rounding: the margin, a billionth of the
/// shells' reach, is far above the error of the float products, so a vertex counted on one side
/// is on it exactly. Shells too large for the budget are left to the trees.
fn clear_of_faces(mesh: &Mesh, a: &Shell, b: &Shell) -> bool {
    if a.vertices.is_empty() || a.vertices.len() * b.triangles.len() > FACE_TEST_BUDGET {
        return false;
    }
    let reach = [a.aabb.mins, a.aabb.maxs, b.aabb.mins, b.aabb.maxs]
        .iter()
        .fold(0.0f64, |r, p| r.max(p.coords.amax()));
    b.triangles.iter().all(|&t| {
        let [p, q, r] = mesh.corners(t as usize);
        let normal = (q - p).cross(&(r - p));
        let margin = 1e-9 * reach * normal.norm();
        let (mut above, mut below) = (false, false);
        for &v in &a.vertices {
            let side = normal.dot(&(mesh.positions[v as usize] - p));
            if side > margin {
                above = true;
            } else if side < -margin {
                below = true;
            } else {
                return false; // near the plane (or NaN)
            }
            if above && below {
                return false;
            }
        }
        true
    })
}

/// For shells that touch: `(a lies in b, they cross)`, from up to 64 points of each tested
/// against the other's faces. All of `a`'s points inside `b` (and its box in `b`'s) is nesting;
/// some points of either inside the other is an overlap, reported as crossing.
fn touching_verdict(mesh: &Mesh, a: &Shell, b: &Shell, span: f64) -> (bool, bool) {
    let inside = |p: &Shell, q: &Shell| {
        let points = sample_points(mesh, p);
        let count = points
            .iter()
            .filter(|point| {
                let around = ray_parity(mesh, &q.tree, |k| Some((q.triangles[k as usize], 0)), point, span);
                !around.is_empty()
            })
            .count();
        (count, points.len())
    };
    let ((a_in, a_all), (b_in, b_all)) = (inside(a, b), inside(b, a));
    if a_in == a_all && box_inside(a, b) {
        return (true, false);
    }
    if b_in == b_all && box_inside(b, a) {
        return (false, false);
    }
    (false, a_in > 0 || b_in > 0)
}

/// Points of the shell to test against another shell: up to 64 spread over its triangle list,
/// each a corner nudged toward its triangle's centroid, then just inside the shell's own solid
/// (a millionth of its size), so that a point on a face another shell only touches is not taken
/// for a point inside that shell.
fn sample_points(mesh: &Mesh, shell: &Shell) -> Vec<Point3<f64>> {
    const SAMPLES: usize = 64;
    let n = shell.triangles.len();
    let k = SAMPLES.min(n);
    (0..k).map(|i| point_within(mesh, shell, shell.triangles[i * n / k], 0.9)).collect()
}

/// A point of triangle `t` (`weight` of its first corner, the rest its centroid) moved a millionth
/// of the shell's size into the shell's solid.
fn point_within(mesh: &Mesh, shell: &Shell, t: u32, weight: f64) -> Point3<f64> {
    let [a, b, c] = mesh.corners(t as usize);
    let centroid = (a.coords + b.coords + c.coords) / 3.0;
    let on_face = a.coords * weight + centroid * (1.0 - weight);
    let outward =
        (b - a).cross(&(c - a)).try_normalize(0.0).unwrap_or_else(Vector3::zeros) * shell.volume6.signum();
    let size = (shell.aabb.maxs - shell.aabb.mins).norm();
    Point3::from(on_face - outward * (1e-6 * size))
}

fn triangles_contact(t: &[Point3<f64>; 3], u: &[Point3<f64>; 3]) -> Contact {
    if clearly_apart(t, u) {
        return Contact::Apart;
    }
    // All three corners of one strictly on one side of the other's plane: apart. This settles
    // almost every pair of near faces (parallel ones too) on the fast path of `orient3d`.
    let one_side = |t: &[Point3<f64>; 3], u: &[Point3<f64>; 3]| {
        let s = u.map(|p| orient(&t[0], &t[1], &t[2], &p));
        s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0)
    };
    if one_side(t, u) || one_side(u, t) {
        return Contact::Apart;
    }
    // An edge through a face only rounding away from the face's plane or from one of its edges
    // (faces of two shells that share a plane or an edge, turned) touches. A crossing must leave
    // the plane clearly and pass clearly inside the face.
    let reach = t.iter().chain(u).fold(0.0f64, |r, p| r.max(p.coords.amax()));
    let tolerance = 1e-9 * reach;
    let clearly_through = |p: &Point3<f64>, q: &Point3<f64>, u: &[Point3<f64>; 3]| {
        let n = (u[1] - u[0]).cross(&(u[2] - u[0]));
        let off = |x: &Point3<f64>| (x - u[0]).dot(&n).abs() > tolerance * n.norm();
        let inside = (0..3).all(|k| {
            let (a, b) = (&u[k], &u[(k + 1) % 3]);
            orient(p, q, a, b).abs() > tolerance * (q - p).cross(&(b - a)).norm()
        });
        off(p) && off(q) && inside
    };
    let edge_through = |t: &[Point3<f64>; 3], u: &[Point3<f64>; 3]| {
        (0..3).any(|k| {
            let (p, q) = (&t[k], &t[(k + 1) % 3]);
            segment_crosses_triangle(p, q, u) == Crossing::Through && clearly_through(p, q, u)
        })
    };
    if edge_through(t, u) || edge_through(u, t) {
        Contact::Cross
    } else {
        Contact::Touch
    }
}

/// A floating-point separating-axis test with a margin far above its rounding: the 17 axes of
/// two triangles (both normals, the in-plane normals of all six edges, the nine edge × edge
/// directions). When it finds a gap the triangles are apart for sure; faces in one plane and
/// faces that touch are left to the exact test, whose degenerate cases are slow.
fn clearly_apart(t: &[Point3<f64>; 3], u: &[Point3<f64>; 3]) -> bool {
    let edges = |x: &[Point3<f64>; 3]| [x[1] - x[0], x[2] - x[1], x[0] - x[2]];
    let (et, eu) = (edges(t), edges(u));
    let (nt, nu) = (et[0].cross(&et[1]), eu[0].cross(&eu[1]));
    let mut reach = 0.0f64;
    for p in t.iter().chain(u) {
        reach = reach.max(p.coords.amax());
    }
    let gap_along = |axis: Vector3<f64>| {
        let span = |x: &[Point3<f64>; 3]| {
            let d = x.map(|p| axis.dot(&p.coords));
            (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]))
        };
        let ((tlo, thi), (ulo, uhi)) = (span(t), span(u));
        let slack = 1e-12 * axis.amax() * reach;
        thi + slack < ulo || uhi + slack < tlo
    };
    gap_along(nt)
        || gap_along(nu)
        || et.iter().any(|e| gap_along(nt.cross(e)))
        || eu.iter().any(|e| gap_along(nu.cross(e)))
        || et.iter().any(|a| eu.iter().any(|b| gap_along(a.cross(b))))
}

/// How a segment meets a triangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Crossing {
    /// Through the open triangle, from one side to the other.
    Through,
    /// Not at all.
    Misses,
    /// Through an edge or a corner, or an end on the triangle's plane: no clear answer.
    Grazes,
}

fn orient(a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>, d: &Point3<f64>) -> f64 {
    let c3 = |p: &Point3<f64>| robust::Coord3D { x: p.x, y: p.y, z: p.z };
    robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Exact: does the segment `p`–`q` pass through the triangle `u`?
fn segment_crosses_triangle(p: &Point3<f64>, q: &Point3<f64>, [a, b, c]: &[Point3<f64>; 3]) -> Crossing {
    let (sp, sq) = (orient(a, b, c, p), orient(a, b, c, q));
    if (sp > 0.0 && sq > 0.0) || (sp < 0.0 && sq < 0.0) {
        return Crossing::Misses;
    }
    let sides = [orient(p, q, a, b), orient(p, q, b, c), orient(p, q, c, a)];
    if sides.iter().any(|&s| s > 0.0) && sides.iter().any(|&s| s < 0.0) {
        return Crossing::Misses;
    }
    if sp == 0.0 || sq == 0.0 || sides.contains(&0.0) {
        Crossing::Grazes
    } else {
        Crossing::Through
    }
}

/// The shells (other than `me`) that contain a point of `shell` (just inside its first face's
/// centroid), sorted.
fn shells_around(
    mesh: &Mesh,
    shell_of: &[u32],
    everything: &Bvh,
    span: f64,
    shell: &Shell,
    me: usize,
) -> Vec<u32> {
    let start = point_within(mesh, shell, shell.triangles[0], 0.0);
    let leaf = |t: u32| {
        let s = shell_of[t as usize];
        (s as usize != me).then_some((t, s))
    };
    ray_parity(mesh, everything, leaf, &start, span)
}

/// The tags of the surfaces that enclose `start`: the parity of a ray's crossings with each, the
/// ray cast through `tree`, whose leaf `k` is the triangle and tag `leaf(k)` (none: skip it). A ray
/// that grazes an edge is cast again in another fixed direction. `span` bounds the mesh's size.
fn ray_parity(
    mesh: &Mesh,
    tree: &Bvh,
    leaf: impl Fn(u32) -> Option<(u32, u32)>,
    start: &Point3<f64>,
    span: f64,
) -> Vec<u32> {
    const DIRECTIONS: [[f64; 3]; 3] =
        [[0.589_70, 0.553_89, 0.580_71], [-0.312_47, 0.771_03, 0.554_81], [0.703_11, -0.281_90, 0.652_77]];
    let mut hits: Vec<u32> = Vec::new();
    for (attempt, d) in DIRECTIONS.iter().enumerate() {
        let end = start + Vector3::from(*d) * (2.0 * span + 1.0);
        hits.clear();
        let mut grazed = false;
        tree.traverse(|node: &BvhNode| {
            if !segment_meets_box(start, &end, node) {
                return TraversalAction::Prune;
            }
            if let Some((t, tag)) = node.leaf_data().and_then(&leaf) {
                match segment_crosses_triangle(start, &end, &mesh.corners(t as usize)) {
                    Crossing::Through => hits.push(tag),
                    Crossing::Grazes => grazed = true,
                    Crossing::Misses => {}
                }
            }
            TraversalAction::Continue
        });
        if !grazed || attempt + 1 == DIRECTIONS.len() {
            break;
        }
    }
    hits.sort_unstable();
    hits.chunk_by(|x, y| x == y).filter(|run| run.len() % 2 == 1).map(|run| run[0]).collect()
}

/// Slab test of a segment against a node's box (conservative: rounding only lets more through).
fn segment_meets_box(p: &Point3<f64>, q: &Point3<f64>, node: &BvhNode) -> bool {
    let (lo, hi) = (node.mins(), node.maxs());
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for i in 0..3 {
        let d = q[i] - p[i];
        if d == 0.0 {
            if p[i] < lo[i] || p[i] > hi[i] {
                return false;
            }
            continue;
        }
        let (a, b) = ((lo[i] - p[i]) / d, (hi[i] - p[i]) / d);
        let (near, far) = if a < b { (a, b) } else { (b, a) };
        t0 = t0.max(near - 1e-12);
        t1 = t1.min(far + 1e-12);
        if t0 > t1 {
            return false;
        }
    }
    true
}

#[cfg(test)]
#[path = "nesting_tests.rs"]
mod tests;
