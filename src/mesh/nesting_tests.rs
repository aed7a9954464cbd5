use super::*;
use crate::mesh::test_shapes::{box_mesh, cube, merge, tilted_plates, uv_sphere};
use crate::mesh::topology::analyse;
use crate::mesh::volume::signed_volume;
use approx::assert_relative_eq;

fn nest(mesh: &mut Mesh) -> Nesting {
    let topology = analyse(mesh);
    orient_by_nesting(mesh, &topology.shell_of, topology.shells, true)
}

#[test]
fn hollow_sphere_keeps_its_cavity_and_islands_face_out() {
    // Outer sphere, a cavity, an island in the cavity — all given facing outward.
    let outer = uv_sphere(Point3::origin(), 3.0, 32);
    let cavity = uv_sphere(Point3::origin(), 2.0, 32);
    let island = box_mesh(Point3::new(-0.5, -0.5, -0.5), Point3::new(0.5, 0.5, 0.5));
    let mut mesh = merge(&[outer.clone(), cavity.clone(), island]);
    let nesting = nest(&mut mesh);
    assert_eq!(nesting.depth, vec![0, 1, 2]);
    assert_eq!(nesting.parent, vec![None, Some(0), Some(1)]);
    assert_eq!(nesting.flipped, vec![1]);
    assert!(nesting.crossing.is_empty());
    let expected = signed_volume(&outer) - signed_volume(&cavity) + 1.0;
    assert_relative_eq!(signed_volume(&mesh), expected, max_relative = 1e-12);
}

#[test]
fn crossing_shells_are_reported() {
    let b = box_mesh(Point3::new(0.5, 0.25, 0.25), Point3::new(1.5, 0.75, 0.75));
    let mut mesh = merge(&[cube(), b]);
    let nesting = nest(&mut mesh);
    assert_eq!(nesting.crossing, vec![(0, 1)]);
    assert_eq!(nesting.depth, vec![0, 0]);
}

#[test]
fn rod_through_a_box_with_no_vertex_inside_is_crossing() {
    // Neither shell has a vertex inside the other; only their surfaces cross.
    let big = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(2.0, 2.0, 2.0));
    let rod = box_mesh(Point3::new(0.8, 0.7, -1.0), Point3::new(1.2, 1.3, 3.0));
    let mut mesh = merge(&[big, rod]);
    let nesting = nest(&mut mesh);
    assert_eq!(nesting.crossing, vec![(0, 1)]);
    assert_eq!(nesting.depth, vec![0, 0]);
}

#[test]
fn a_box_poking_out_of_a_sphere_is_crossing_not_nested() {
    // Every vertex of the sphere but the box's corner region is outside the box, and the box's
    // centre is inside the sphere: only the surfaces show that neither contains the other.
    let sphere = uv_sphere(Point3::origin(), 1.0, 32);
    let poking = box_mesh(Point3::new(-0.2, -0.2, -0.2), Point3::new(0.2, 0.2, 1.3));
    let mut mesh = merge(&[sphere, poking]);
    let nesting = nest(&mut mesh);
    assert_eq!(nesting.crossing, vec![(0, 1)]);
    assert_eq!(nesting.depth, vec![0, 0]);
}

#[test]
fn boxes_that_only_touch_do_not_cross() {
    let b = box_mesh(Point3::new(1.0, 0.25, 0.25), Point3::new(2.0, 0.75, 0.75));
    let mut mesh = merge(&[cube(), b]);
    let nesting = nest(&mut mesh);
    assert!(nesting.crossing.is_empty(), "{:?}", nesting.crossing);
}

#[test]
fn parallel_tilted_plates_do_not_cross() {
    // Rounding makes the plates' parallel faces meet at determinants like -2e-18; only an exact
    // sign says they are parallel.
    let mut mesh = tilted_plates(60);
    let nesting = nest(&mut mesh);
    assert!(
        nesting.crossing.is_empty(),
        "{} false crossings, e.g. {:?}",
        nesting.crossing.len(),
        &nesting.crossing[..nesting.crossing.len().min(3)]
    );
    assert!(nesting.depth.iter().all(|&d| d == 0));
    assert!(nesting.flipped.is_empty());
}

#[test]
fn concentric_spheres_alternate_from_the_outside_in() {
    let count = 25;
    let spheres: Vec<Mesh> = (1..=count).map(|r| uv_sphere(Point3::origin(), f64::from(r), 12)).collect();
    let mut mesh = merge(&spheres);
    let nesting = nest(&mut mesh);
    let depth: Vec<usize> = (0..count as usize).map(|i| count as usize - 1 - i).collect();
    assert_eq!(nesting.depth, depth);
    assert_eq!(nesting.parent[0], Some(1));
    assert_eq!(nesting.parent[count as usize - 1], None);
    assert!(nesting.crossing.is_empty());
    let flipped: Vec<usize> = (0..count as usize).filter(|&i| depth[i] % 2 == 1).collect();
    assert_eq!(nesting.flipped, flipped);
}

#[test]
fn an_exact_sign_tells_parallel_from_crossing() {
    // An edge parallel to a tilted face, a hair above it: the floating-point determinant of
    // Möller–Trumbore is not exactly zero, the exact orientation says "misses".
    let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_4);
    let face = [Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, -1.0, 0.0), Point3::new(0.0, 1.0, 0.0)]
        .map(|p| turn * p);
    let (p, q) = (turn * Point3::new(-0.5, 0.0, 1e-9), turn * Point3::new(0.5, 0.1, 1e-9));
    assert_eq!(segment_crosses_triangle(&p, &q, &face), Crossing::Misses);
    let (p, q) = (turn * Point3::new(0.0, 0.0, -1.0), turn * Point3::new(0.1, 0.0, 1.0));
    assert_eq!(segment_crosses_triangle(&p, &q, &face), Crossing::Through);
}

#[test]
fn turned_boxes_that_share_a_face_do_not_cross() {
    // Turned, the shared face is no longer exactly one plane in floating point; its corners lie
    // 1e-17 off either side. That is touching, not crossing.
    let turn = nalgebra::Rotation3::from_euler_angles(0.3, 0.5, 0.7);
    let mut a = cube();
    let mut b = box_mesh(Point3::new(1.0, 0.25, 0.25), Point3::new(2.0, 0.75, 0.75));
    for p in a.positions.iter_mut().chain(b.positions.iter_mut()) {
        *p = turn * *p;
    }
    let mut mesh = merge(&[a, b]);
    let nesting = nest(&mut mesh);
    assert!(nesting.crossing.is_empty(), "{:?}", nesting.crossing);
    assert_eq!(nesting.depth, vec![0, 0]);
}

#[test]
fn nested_spheres_closer_than_their_facets_are_told_from_crossing_ones() {
    // Radii 1000 and 1000.5: the gap is a thousandth of a facet, so neither balls nor boxes tell
    // the surfaces apart; the inner one's vertices against the outer one's planes do.
    let outer = uv_sphere(Point3::origin(), 1000.5, 12);
    let mut mesh = merge(&[uv_sphere(Point3::origin(), 1000.0, 12), outer.clone()]);
    let nesting = nest(&mut mesh);
    assert_eq!((nesting.depth.clone(), nesting.crossing.clone()), (vec![1, 0], vec![]));
    // Turned half a segment, the inner sphere's vertices poke through the outer one's facets.
    let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI / 12.0);
    let mut inner = uv_sphere(Point3::origin(), 1000.0, 12);
    inner.positions.iter_mut().for_each(|p| *p = turn * *p);
    let mut mesh = merge(&[inner, outer]);
    assert_eq!(nest(&mut mesh).crossing, vec![(0, 1)]);
}
