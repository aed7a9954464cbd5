use proptest::prelude::*;

use super::*;
use crate::generate::{icosphere, Bumps};
use crate::mesh::test_shapes::{box_mesh, uv_sphere};
use crate::mesh::volume::mass_properties;

#[test]
fn parses_methods() {
    assert_eq!("exact".parse::<PlaneMethod>(), Ok(PlaneMethod::Exact));
    assert_eq!("normal:0,0,2".parse::<PlaneMethod>(), Ok(PlaneMethod::Normal([0.0, 0.0, 2.0])));
    assert!("normal:0,0,0".parse::<PlaneMethod>().is_err());
    assert!("normal:1,nan,0".parse::<PlaneMethod>().is_err());
    assert!("fast".parse::<PlaneMethod>().unwrap_err().contains("exact, box, robot or normal"));
    // `robot` names itself; on its own (no robot) it is the exact plane.
    assert_eq!("robot".parse::<PlaneMethod>(), Ok(PlaneMethod::Robot));
    assert_eq!(PlaneMethod::Robot.to_string(), "robot");
    let mesh = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(3.0, 2.0, 1.0));
    let mass = mass_properties(&mesh);
    let (exact, robot) = (PlaneMethod::Exact, PlaneMethod::Robot);
    assert_eq!(
        find_halving_plane(&mesh, &mass, robot, 1).plane,
        find_halving_plane(&mesh, &mass, exact, 1).plane
    );
}

#[test]
fn the_planes_of_many_normals_share_a_tree_and_each_halves_the_volume() {
    let mesh = icosphere(3, 1.0);
    let mass = mass_properties(&mesh);
    let planes = HalvingPlanes::new(&mesh, &mass);
    for n in [Vector3::x(), Vector3::new(0.3, -0.4, 0.866).normalize(), Vector3::z()] {
        let alone = find_halving_plane(&mesh, &mass, PlaneMethod::Normal(n.into()), 1);
        let shared = planes.along(&n);
        assert!(shared.relative_error <= 1e-12, "{n}: {}", shared.relative_error);
        assert_eq!(shared.plane, alone.plane);
    }
}

#[test]
fn every_method_halves_an_off_centre_box() {
    let mesh = box_mesh(Point3::new(10.0, -4.0, 2.0), Point3::new(13.0, -2.0, 3.0));
    let mass = mass_properties(&mesh);
    for method in [PlaneMethod::Exact, PlaneMethod::Normal([0.3, -1.0, 0.2])] {
        let s = find_halving_plane(&mesh, &mass, method, 1);
        assert!(s.relative_error <= 1e-12, "{method}: {}", s.relative_error);
    }
    // The exact search cuts across the longest (x) direction.
    let s = find_halving_plane(&mesh, &mass, PlaneMethod::Exact, 1);
    assert!((s.plane.normal - Vector3::x()).norm() < 1e-9, "{:?}", s.plane);
    assert!((s.plane.offset - 11.5).abs() < 1e-9);
    let boxed = find_halving_plane(&mesh, &mass, PlaneMethod::Box, 1);
    assert!(boxed.relative_error < 0.05, "{}", boxed.relative_error);
}

#[test]
fn exact_on_an_asymmetric_shape() {
    // Two spheres of different size: no symmetry plane, the root must really be found.
    let mesh = crate::mesh::test_shapes::merge(&[
        uv_sphere(Point3::origin(), 1.0, 48),
        uv_sphere(Point3::new(2.5, 0.4, 0.1), 0.6, 48),
    ]);
    let mass = mass_properties(&mesh);
    let s = find_halving_plane(&mesh, &mass, PlaneMethod::Exact, 1);
    assert!(s.relative_error <= 1e-12, "{}", s.relative_error);
    assert!(s.evaluations < 40, "{}", s.evaluations);
}

/// |V_above − V_below| / V of `plane`, by clipping every triangle (independent of the tree).
fn relative_error_by_full_pass(mesh: &Mesh, mass: &MassProperties, plane: &Plane) -> f64 {
    let d = plane.offset - plane.normal.dot(&mass.centroid.coords);
    let above = clip::volume_above_full_pass(mesh, mass.centroid, &plane.normal, d);
    ((2.0 * above - mass.volume) / mass.volume).abs()
}

#[test]
fn halving_offset_takes_few_newton_steps() {
    let mesh = crate::generate::bumpy_sphere(5000, 4);
    let mass = mass_properties(&mesh);
    let s = find_halving_plane(&mesh, &mass, PlaneMethod::Normal([0.2, 1.0, -0.4]), 1);
    assert!(s.relative_error <= 1e-13, "{}", s.relative_error);
    assert!(relative_error_by_full_pass(&mesh, &mass, &s.plane) <= 1e-13);
    assert!(s.evaluations <= 8, "{}", s.evaluations);
}

#[test]
fn exact_is_a_thousand_times_closer_than_box() {
    let bunny =
        crate::mesh::load(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/objects/bunny.obj")))
            .expect("objects/bunny.obj loads");
    let mut cases = vec![("bunny".to_string(), bunny.mesh, bunny.mass)];
    for seed in [1, 2, 3] {
        let mesh = crate::generate::bumpy_sphere(5000, seed);
        let mass = mass_properties(&mesh);
        cases.push((format!("bumpy sphere {seed}"), mesh, mass));
    }
    for (name, mesh, mass) in &cases {
        let re = |method| {
            relative_error_by_full_pass(mesh, mass, &find_halving_plane(mesh, mass, method, 1).plane)
        };
        let (exact, boxed) = (re(PlaneMethod::Exact), re(PlaneMethod::Box));
        assert!(
            boxed > 0.0 && (exact == 0.0 || boxed / exact >= 1000.0),
            "{name}: exact {exact:e}, box {boxed:e}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn exact_halves_random_bumpy_blobs(
        seed in any::<u64>(),
        bumps in 1usize..12,
        relief in 0.05f64..0.9,
        level in 2u32..=5,
        shift in prop::array::uniform3(-50.0f64..50.0),
    ) {
        let mut mesh = Bumps::new(seed, bumps, relief, 1.0).displace(icosphere(level, 1.0));
        for p in &mut mesh.positions {
            *p += Vector3::from(shift);
        }
        let mass = mass_properties(&mesh);
        let s = find_halving_plane(&mesh, &mass, PlaneMethod::Exact, 1);
        let tree = VolumeTree::new(&mesh, mass.centroid);
        let d = s.plane.offset - s.plane.normal.dot(&mass.centroid.coords);
        let by_tree = ((2.0 * tree.volume_above(&s.plane.normal, d) - tree.volume()) / tree.volume()).abs();
        prop_assert!(by_tree <= 1e-12, "tree: {by_tree:e}");
        let by_pass = relative_error_by_full_pass(&mesh, &mass, &s.plane);
        prop_assert!(by_pass <= 1e-12, "full pass: {by_pass:e}");
        prop_assert!(s.evaluations <= 30, "{} evaluations", s.evaluations);
    }
}
