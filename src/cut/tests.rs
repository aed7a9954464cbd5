//! The cut's contract on exact shapes whose sections are known in closed form, on the shipped test
//! set, on random planes through generated shapes, and on hostile input that must give a clear
//! error instead of a wrong half or a panic.

use std::f64::consts::{PI, TAU};
use std::path::Path;

use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

use super::*;
use crate::generate::{family_names, generate_family};
use crate::mesh::test_shapes::{box_mesh, cube, merge, uv_sphere};
use crate::mesh::topology::analyse;
use crate::mesh::volume::signed_volume;
use crate::mesh::{self, prepare};
use crate::plane::{find_halving_plane, PlaneMethod};

fn plane(normal: [f64; 3], offset: f64) -> Plane {
    Plane { normal: Vector3::from(normal).normalize(), offset }
}

fn point(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}

/// Area of a regular `n`-gon with circumradius `r`.
fn ngon_area(n: usize, r: f64) -> f64 {
    n as f64 / 2.0 * r * r * (TAU / n as f64).sin()
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Everything every cut must satisfy; `Err` says which property broke and by how much.
fn check_cut(prepared: &PreparedMesh, plane: &Plane, cut: &CutResult) -> Result<(), String> {
    let input_non_manifold = analyse(&prepared.mesh).non_manifold_edges;
    for (name, half) in [("above", &cut.above), ("below", &cut.below)] {
        let topology = analyse(half);
        if !topology.is_closed() {
            return Err(format!("{name} half has {} open edges", topology.boundary_edges));
        }
        if topology.non_manifold_edges > input_non_manifold {
            return Err(format!(
                "{name} half has {} non-manifold edges, the input {input_non_manifold}",
                topology.non_manifold_edges
            ));
        }
    }
    let volume = prepared.mass.volume;
    let balance = (cut.volume_above + cut.volume_below - volume) / volume;
    if balance.abs() > 1e-12 {
        return Err(format!("volume balance {balance:e}"));
    }
    for (name, half, reported) in
        [("above", &cut.above, cut.volume_above), ("below", &cut.below, cut.volume_below)]
    {
        let measured = signed_volume(half);
        if (measured - reported).abs() > 1e-9 * volume.abs() {
            return Err(format!("{name} half encloses {measured}, reported {reported}"));
        }
    }
    if relative(cut.cap_area, cut.section_area) > 1e-9 {
        return Err(format!("cap area {} but section area {}", cut.cap_area, cut.section_area));
    }
    let (lo, hi) = crate::mesh::volume::bounding_box(&prepared.mesh.positions);
    let epsilon = DEFAULT_ON_PLANE_EPSILON * (hi - lo).norm();
    for p in &cut.above.positions {
        if plane.distance(p) < -epsilon {
            return Err(format!("above half has {p:?} at {:e} from the plane", plane.distance(p)));
        }
    }
    for p in &cut.below.positions {
        if plane.distance(p) > epsilon {
            return Err(format!("below half has {p:?} at {:e} from the plane", plane.distance(p)));
        }
    }
    let frame = PlaneFrame::new(Point3::origin(), &plane.normal);
    for (i, lp) in cut.loops.iter().enumerate() {
        if lp.points.len() < 3 {
            return Err(format!("loop {i} has {} points", lp.points.len()));
        }
        let area = super::signed_area_about(&lp.points, &plane.normal);
        let counter_clockwise = area > 0.0;
        if !counter_clockwise {
            return Err(format!("loop {i} ({}) has signed area {area:e} about n", lp.kind));
        }
        let key = |p: &Point3<f64>| {
            let q = frame.project(p);
            (q.x, q.y)
        };
        let first = key(&lp.points[0]);
        if lp.points.iter().map(key).any(|k| k.0 < first.0 || (k.0 == first.0 && k.1 < first.1)) {
            return Err(format!("loop {i} does not start at its point of least (u, v)"));
        }
        for p in &lp.points {
            if plane.distance(p).abs() > epsilon {
                return Err(format!("loop {i} has {p:?} off the plane"));
            }
        }
    }
    Ok(())
}

fn cut_checked(raw: &Mesh, plane: &Plane) -> (PreparedMesh, CutResult) {
    let prepared = prepare(raw.clone()).expect("a valid solid");
    let cut = cut_mesh(&prepared, plane, DEFAULT_ON_PLANE_EPSILON).expect("cuts");
    check_cut(&prepared, plane, &cut).unwrap();
    (prepared, cut)
}

fn kinds(cut: &CutResult) -> Vec<LoopKind> {
    let mut kinds: Vec<LoopKind> = cut.loops.iter().map(|l| l.kind).collect();
    kinds.sort_by_key(|k| *k as u8);
    kinds
}

fn assert_area(cut: &CutResult, expected: f64) {
    assert!(relative(cut.section_area, expected) < 1e-12, "section {} vs {expected}", cut.section_area);
    assert!(relative(cut.cap_area, expected) < 1e-12, "cap {} vs {expected}", cut.cap_area);
}

fn family(name: &str, resolution: u32) -> Vec<crate::generate::Generated> {
    generate_family(name, 1, resolution).unwrap()
}

fn variant(family_name: &str, name: &str, resolution: u32) -> Mesh {
    family(family_name, resolution).into_iter().find(|g| g.name == name).unwrap().mesh
}

/// A prism over an outline that is star-shaped from its first point, `z` in `[z0, z1]`.
fn fan_prism(outline: &[[f64; 2]], z0: f64, z1: f64) -> Mesh {
    let n = outline.len() as u32;
    let mut positions: Vec<Point3<f64>> = outline.iter().map(|&[x, y]| point(x, y, z0)).collect();
    positions.extend(outline.iter().map(|&[x, y]| point(x, y, z1)));
    let mut triangles = Vec::new();
    for k in 1..n - 1 {
        triangles.push([0, k + 1, k]);
        triangles.push([n, n + k, n + k + 1]);
    }
    for k in 0..n {
        let j = (k + 1) % n;
        triangles.push([k, j, n + j]);
        triangles.push([k, n + j, n + k]);
    }
    Mesh::new(positions, triangles)
}

fn rotated_about_z(mut mesh: Mesh, angle: f64, pivot: Point3<f64>) -> Mesh {
    let (s, c) = angle.sin_cos();
    for p in &mut mesh.positions {
        let (x, y) = (p.x, p.y);
        *p = point(pivot.x + c * x - s * y, pivot.y + s * x + c * y, pivot.z + p.z);
    }
    mesh
}

// --- Sections with known areas and loop counts ---------------------------------------------

#[test]
fn torus_cut_through_its_hole_gives_two_profile_loops() {
    // torus_r3: R = 1.5, r = 0.5; at resolution 24 the tube has 8 segments, so the plane y = 0
    // (lathe angles 0 and π) passes through two rings of profile vertices.
    let (_, cut) = cut_checked(&variant("torus", "torus_r3", 24), &plane([0.0, 1.0, 0.0], 0.0));
    assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Outer]);
    assert_area(&cut, 2.0 * ngon_area(8, 0.5));
    assert!(cut.loops.iter().all(|l| l.points.len() == 8));
}

#[test]
fn torus_cut_across_its_hole_gives_one_ring() {
    let (_, cut) = cut_checked(&variant("torus", "torus_r3", 24), &plane([0.0, 0.0, 1.0], 0.0));
    assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Hole]);
    assert_area(&cut, ngon_area(24, 2.0) - ngon_area(24, 1.0));
    let outer = cut.loops.iter().find(|l| l.kind == LoopKind::Outer).unwrap();
    let hole = cut.loops.iter().find(|l| l.kind == LoopKind::Hole).unwrap();
    assert_eq!(outer.solid, hole.solid);
    assert!(outer.points.iter().all(|p| (p.coords.xy().norm() - 2.0).abs() < 1e-12));
    assert!(hole.points.iter().all(|p| (p.coords.xy().norm() - 1.0).abs() < 1e-12));
}

#[test]
fn hollow_sphere_equator_is_a_ring() {
    let (_, cut) =
        cut_checked(&variant("hollow_sphere", "hollow_sphere_t0_4", 16), &plane([0.0, 0.0, 1.0], 0.0));
    assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Hole]);
    assert_area(&cut, ngon_area(16, 1.0) - ngon_area(16, 0.6));
}

#[test]
fn hollow_sphere_off_centre_cut_is_a_ring_too() {
    let (p, cut) =
        cut_checked(&variant("hollow_sphere", "hollow_sphere_t0_1", 32), &plane([0.3, -0.2, 1.0], 0.1));
    assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Hole]);
    assert_eq!(p.shells, 2);
}

#[test]
fn u_shape_arms_give_two_loops() {
    // u_shape: 2 × 2 outline, walls 0.5, depth 0.8, centred; the arms span y ∈ [−0.5, 1].
    let (_, cut) = cut_checked(&variant("u_shape", "u_shape", 8), &plane([0.0, 1.0, 0.0], 0.25));
    assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Outer]);
    assert_area(&cut, 2.0 * 0.5 * 0.8);
}

#[test]
fn star_prism_section_is_the_concave_star() {
    let (_, cut) = cut_checked(&variant("star_prism", "star_prism", 8), &plane([0.0, 0.0, 1.0], 0.0));
    assert_eq!(kinds(&cut), [LoopKind::Outer]);
    assert_area(&cut, 5.0 * 1.0 * 0.4 * (PI / 5.0).sin());
}

#[test]
fn touching_boxes_give_two_loops_through_one_shared_vertex() {
    // The boxes share the vertical edge x = y = 1: after welding it is one non-manifold edge,
    // and its cut vertex lies on both loops.
    let raw = merge(&[cube(), box_mesh(point(1.0, 1.0, 0.0), point(2.5, 2.0, 1.0))]);
    let (_, cut) = cut_checked(&raw, &plane([0.0, 0.0, 1.0], 0.5));
    assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Outer]);
    assert_area(&cut, 1.0 + 1.5);
    let shared = point(1.0, 1.0, 0.5);
    for lp in &cut.loops {
        assert_eq!(lp.points.iter().filter(|p| **p == shared).count(), 1, "{:?}", lp.points);
    }
    let mut areas: Vec<f64> =
        cut.loops.iter().map(|l| super::signed_area_about(&l.points, &Vector3::z())).collect();
    areas.sort_by(f64::total_cmp);
    assert!(relative(areas[0], 1.0) < 1e-12 && relative(areas[1], 1.5) < 1e-12, "{areas:?}");
}

#[test]
fn plane_through_a_ring_of_vertices_cuts_only_at_vertices() {
    let raw = uv_sphere(point(0.2, -0.1, 0.0), 1.5, 16);
    let (p, cut) = cut_checked(&raw, &plane([0.0, 0.0, 1.0], 0.0));
    assert_eq!(kinds(&cut), [LoopKind::Outer]);
    assert_area(&cut, ngon_area(16, 1.5));
    // Every loop point is an input vertex: nothing new was made.
    assert_eq!(cut.loops[0].points.len(), 16);
    assert!(cut.loops[0].points.iter().all(|q| p.mesh.positions.contains(q)));
}

#[test]
fn plane_containing_the_bottom_face_of_a_cube_leaves_one_side_empty() {
    let prepared = prepare(cube()).unwrap();
    let error = cut_mesh(&prepared, &plane([0.0, 0.0, 1.0], 0.0), DEFAULT_ON_PLANE_EPSILON).unwrap_err();
    assert!(matches!(error, CutError::OneSideEmpty { side: "below", .. }), "{error}");
    let error = cut_mesh(&prepared, &plane([0.0, 0.0, 1.0], 1.0), DEFAULT_ON_PLANE_EPSILON).unwrap_err();
    assert!(matches!(error, CutError::OneSideEmpty { side: "above", .. }), "{error}");
}

#[test]
fn plane_that_misses_the_mesh_leaves_one_side_empty() {
    let prepared = prepare(cube()).unwrap();
    let error = cut_mesh(&prepared, &plane([1.0, 1.0, 0.0], 5.0), DEFAULT_ON_PLANE_EPSILON).unwrap_err();
    assert_eq!(
        error,
        CutError::OneSideEmpty {
            side: "above",
            plane: "0.707107x + 0.707107y + 0.000000z = 5.000000".into()
        }
    );
}

/// An L-shaped prism: a 2 × 1 foot and a 1 × 1 arm on its left, 0.7 deep. Its step face lies in
/// the plane y = 1.
fn stepped_solid() -> Mesh {
    fan_prism(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]], 0.0, 0.7)
}

#[test]
fn plane_containing_a_step_face_caps_only_the_neck() {
    for (normal, offset, volume_above) in [([0.0, 1.0, 0.0], 1.0, 0.7), ([0.0, -1.0, 0.0], -1.0, 1.4)] {
        let (p, cut) = cut_checked(&stepped_solid(), &plane(normal, offset));
        assert!((p.mass.volume - 2.1).abs() < 1e-14);
        assert_eq!(kinds(&cut), [LoopKind::Outer]);
        assert_area(&cut, 0.7);
        assert!((cut.volume_above - volume_above).abs() < 1e-14, "{}", cut.volume_above);
        assert!((cut.volume_below - (2.1 - volume_above)).abs() < 1e-14);
    }
}

#[test]
fn loops_run_counter_clockwise_from_plus_n_and_holes_are_marked() {
    // The same ring seen from both sides: it must come out counter-clockwise either way.
    let raw = variant("torus", "torus_r3", 24);
    for normal in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]] {
        let (_, cut) = cut_checked(&raw, &plane(normal, 0.0));
        assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Hole]);
        let n = Vector3::from(normal);
        let area = |k| {
            let lp = cut.loops.iter().find(|l| l.kind == k).unwrap();
            super::signed_area_about(&lp.points, &n)
        };
        assert!(relative(area(LoopKind::Outer), ngon_area(24, 2.0)) < 1e-12);
        assert!(relative(area(LoopKind::Hole), ngon_area(24, 1.0)) < 1e-12);
    }
}

#[test]
fn loops_do_not_depend_on_the_triangle_order() {
    let raw = variant("star_prism", "star_prism", 8);
    let plane = plane([0.2, 0.1, 1.0], 0.01);
    let (_, first) = cut_checked(&raw, &plane);
    let mut shuffled = raw.clone();
    shuffled.triangles.reverse();
    for t in shuffled.triangles.iter_mut().step_by(2) {
        t.rotate_left(1);
    }
    let (_, second) = cut_checked(&shuffled, &plane);
    assert_eq!(first.loops, second.loops);
}

#[test]
fn loop_inside_another_solid_is_marked_inside() {
    // A rod through a big box, as separate shells that cross: the rod's section lies within the
    // box's material. `prepare` resolves such shells into their union (next test); the cut
    // itself, given them unresolved, still marks the rod's loop as unreachable.
    let raw = merge(&[
        box_mesh(point(0.0, 0.0, 0.0), point(2.0, 2.0, 2.0)),
        box_mesh(point(0.8, 0.7, -1.0), point(1.2, 1.3, 3.0)),
    ]);
    let p = mesh::prepare::prepare_surface(raw).unwrap();
    let cut = cut_mesh(&p, &plane([0.0, 0.0, 1.0], 1.0), DEFAULT_ON_PLANE_EPSILON).unwrap();
    assert_eq!(p.crossing_shells, [(0, 1)]);
    assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Inside]);
    let inside = cut.loops.iter().find(|l| l.kind == LoopKind::Inside).unwrap();
    let outer = cut.loops.iter().find(|l| l.kind == LoopKind::Outer).unwrap();
    assert_ne!(inside.solid, outer.solid);
    // Each solid is capped on its own: the overlap counts twice, as in the volume.
    assert_area(&cut, 4.0 + 0.4 * 0.6);
}

#[test]
fn bodies_of_one_solid_that_touch_are_capped_as_one() {
    // A rebuilt solid keeps the vertices of bodies that touch apart. Here a bar rests against a
    // box's side, its two edges on the box's face: the section has the bar's corners on the box's
    // edge and a stretch the two loops run both ways. (Taken as one solid, as `prepare` takes
    // shells a rebuild leaves touching.)
    let raw = merge(&[
        box_mesh(point(0.0, 0.0, 0.0), point(1.0, 1.0, 1.0)),
        box_mesh(point(1.0, 0.25, 0.0), point(2.0, 0.75, 1.0)),
    ]);
    let mut p = mesh::prepare::prepare_rebuilt(raw).unwrap();
    p.solid_of_shell = vec![0, 0];
    let z = plane([0.0, 0.0, 1.0], 0.5);
    let cut = cut_mesh(&p, &z, DEFAULT_ON_PLANE_EPSILON).unwrap();
    check_cut(&p, &z, &cut).unwrap();
    assert!(relative(cut.cap_area, 1.5) < 1e-12, "cap {}", cut.cap_area);
    assert_eq!(kinds(&cut), [LoopKind::Outer, LoopKind::Outer]);
}

#[test]
fn a_rod_through_a_box_is_cut_as_their_union() {
    let raw = merge(&[
        box_mesh(point(0.0, 0.0, 0.0), point(2.0, 2.0, 2.0)),
        box_mesh(point(0.8, 0.7, -1.0), point(1.2, 1.3, 3.0)),
    ]);
    let (p, cut) = cut_checked(&raw, &plane([0.0, 0.0, 1.0], 1.0));
    assert!(p.resolved && p.crossing_shells.is_empty());
    assert!(relative(p.mass.volume, 8.0 + 2.0 * 0.4 * 0.6) < 1e-12, "{}", p.mass.volume);
    assert_eq!(kinds(&cut), [LoopKind::Outer]);
    assert_area(&cut, 4.0);
}

#[test]
fn crossing_loops_of_one_shell_are_self_intersecting_and_name_the_plane() {
    // A second box hinged on the cube's vertical edge x = y = 1 and turned into it: one shell
    // (joined at that edge) whose section has two crossing loops.
    let wing = rotated_about_z(
        box_mesh(Point3::origin(), point(0.8, 0.6, 1.0)),
        200f64.to_radians(),
        point(1.0, 1.0, 0.0),
    );
    // Unresolved, as the surface is: `prepare` would resolve it (a non-manifold edge is checked
    // for self-intersections), and its union cuts.
    let raw = merge(&[cube(), wing]);
    let prepared = mesh::prepare::prepare_surface(raw.clone()).unwrap();
    assert_eq!(prepared.shells, 1);
    let (resolved, _) = cut_checked(&raw, &plane([0.0, 0.0, 1.0], 0.5));
    assert!(resolved.resolved);
    let error = cut_mesh(&prepared, &plane([0.0, 0.0, 1.0], 0.5), DEFAULT_ON_PLANE_EPSILON).unwrap_err();
    match &error {
        CutError::SelfIntersecting { plane, conflicts, .. } => {
            assert_eq!(plane, "0.000000x + 0.000000y + 1.000000z = 0.500000");
            assert!(*conflicts > 0);
        }
        other => panic!("expected SelfIntersecting, got {other:?}"),
    }
    assert!(error.to_string().contains("0.000000x + 0.000000y + 1.000000z = 0.500000"));
}

// --- The shipped test set -------------------------------------------------------------------

fn objects() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("objects");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    paths.sort();
    paths
}

#[test]
fn every_object_of_the_test_set_cuts_into_closed_halves_at_its_halving_plane() {
    let paths = objects();
    assert!(paths.len() >= 30, "{} objects", paths.len());
    let mut failures = Vec::new();
    for path in &paths {
        let prepared = mesh::load(path).unwrap();
        let search = find_halving_plane(&prepared.mesh, &prepared.mass, PlaneMethod::Exact, 1);
        let outcome = cut_mesh(&prepared, &search.plane, DEFAULT_ON_PLANE_EPSILON)
            .map_err(|e| e.to_string())
            .and_then(|cut| check_cut(&prepared, &search.plane, &cut));
        if let Err(why) = outcome {
            failures.push(format!("{}: {why}", path.display()));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn every_object_of_the_test_set_cuts_along_each_axis() {
    let mut failures = Vec::new();
    for path in objects() {
        let prepared = mesh::load(&path).unwrap();
        let c = prepared.mass.centroid;
        for (k, normal) in [Vector3::x(), Vector3::y(), Vector3::z()].into_iter().enumerate() {
            // A little off the centroid, so that symmetric objects are not cut through vertex rings.
            let plane = Plane { normal, offset: c.coords.dot(&normal) + 1e-3 * (k as f64 + 1.0) };
            let outcome = cut_mesh(&prepared, &plane, DEFAULT_ON_PLANE_EPSILON)
                .map_err(|e| e.to_string())
                .and_then(|cut| check_cut(&prepared, &plane, &cut));
            if let Err(why) = outcome {
                failures.push(format!("{} along {normal:?}: {why}", path.display()));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

// --- Properties -----------------------------------------------------------------------------

fn unit_normal() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, 0.0..TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn random_planes_through_generated_shapes_give_closed_balanced_halves(
        family_index in 0..family_names().count(),
        variant_index in 0..3usize,
        resolution in 6u32..28,
        normal in unit_normal(),
        at in -0.45..0.45f64,
    ) {
        let variants = family(family_names().nth(family_index).unwrap_or("cube"), resolution);
        let g = &variants[variant_index % variants.len()];
        let prepared = prepare(g.mesh.clone()).unwrap();
        let (lo, hi) = prepared
            .mesh
            .positions
            .iter()
            .map(|p| p.coords.dot(&normal))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| (lo.min(s), hi.max(s)));
        let plane = Plane { normal, offset: 0.5 * (lo + hi) + at * (hi - lo) };
        let cut = cut_mesh(&prepared, &plane, DEFAULT_ON_PLANE_EPSILON);
        prop_assert!(cut.is_ok(), "{}: {:?}", g.name, cut.err());
        let cut = cut.unwrap();
        let checked = check_cut(&prepared, &plane, &cut);
        prop_assert!(checked.is_ok(), "{}: {}", g.name, checked.unwrap_err());
    }
}

/// Random triangle soups on a coarse grid, so that on-plane vertices, in-plane triangles,
/// duplicates, slivers and non-manifold edges are common.
fn soup() -> impl Strategy<Value = Mesh> {
    let coordinate = prop_oneof![(-2i32..=2).prop_map(f64::from), -2.0..2.0f64];
    let position = (coordinate.clone(), coordinate.clone(), coordinate).prop_map(|(x, y, z)| point(x, y, z));
    (prop::collection::vec(position, 4..9), prop::collection::vec([0u32..9, 0u32..9, 0u32..9], 4..16))
        .prop_map(|(positions, triangles)| {
            let n = positions.len() as u32;
            Mesh::new(positions, triangles.into_iter().map(|t| t.map(|i| i % n)).collect())
        })
}

/// A few overlapping or touching boxes on an integer grid.
fn boxes() -> impl Strategy<Value = Mesh> {
    let corner = (-2i32..=2, -2i32..=2, -2i32..=2);
    let size = (1i32..=3, 1i32..=3, 1i32..=3);
    prop::collection::vec((corner, size), 1..4).prop_map(|list| {
        let meshes: Vec<Mesh> = list
            .into_iter()
            .map(|((x, y, z), (a, b, c))| {
                let lo = point(f64::from(x), f64::from(y), f64::from(z));
                box_mesh(lo, lo + Vector3::new(f64::from(a), f64::from(b), f64::from(c)))
            })
            .collect();
        merge(&meshes)
    })
}

fn grid_plane() -> impl Strategy<Value = Plane> {
    let axis = (-2i32..=2, -2i32..=2, -2i32..=2)
        .prop_filter("not all zero", |&(a, b, c)| a != 0 || b != 0 || c != 0);
    let offset = prop_oneof![(-4i32..=4).prop_map(|k| f64::from(k) / 2.0), -3.0..3.0f64];
    (axis, offset).prop_map(|((a, b, c), d)| {
        let n = Vector3::new(f64::from(a), f64::from(b), f64::from(c));
        let length = n.norm();
        // Offsets in units of the integer normal keep grid points exactly on the plane.
        Plane { normal: n / length, offset: d / length }
    })
}

/// Whatever the input, the cut answers with closed halves or an error, never a panic.
fn never_panics(raw: &Mesh, plane: &Plane) -> Result<(), TestCaseError> {
    let Ok(prepared) = prepare(raw.clone()) else { return Ok(()) };
    if let Ok(cut) = cut_mesh(&prepared, plane, DEFAULT_ON_PLANE_EPSILON) {
        for half in [&cut.above, &cut.below] {
            let topology = analyse(half);
            prop_assert!(
                topology.is_closed(),
                "{} open edges in {raw:?} cut by {plane:?}",
                topology.boundary_edges
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_triangle_soups_never_panic(raw in soup(), plane in grid_plane()) {
        never_panics(&raw, &plane)?;
    }

    #[test]
    fn random_box_clusters_never_panic(raw in boxes(), plane in grid_plane()) {
        never_panics(&raw, &plane)?;
    }
}
