//! Every family, at several resolutions, must be closed, welded, free of degenerate triangles,
//! outward, and within its stated volume tolerance; curved ones must converge; output must be
//! byte-identical for a seed. The checks are written out here, independent of the mesh module's
//! own validation, so the generator is tested against first principles.

use std::collections::HashMap;
use std::f64::consts::TAU;

use super::families::{KNOT, KNOT_TUBE};
use super::*;
use crate::mesh::volume::{bounding_box, signed_volume};

const LOW: u32 = 16;

fn all(resolution: u32) -> Vec<Generated> {
    generate_all(&[], 7, resolution).unwrap()
}

/// Each directed edge (a, b) occurs once and its twin (b, a) occurs once.
fn assert_closed(g: &Generated) {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &g.mesh.triangles {
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &count) in &directed {
        assert_eq!(count, 1, "{}: edge {a}->{b} used {count} times", g.name);
        assert_eq!(directed.get(&(b, a)), Some(&1), "{}: edge {a}->{b} has no twin", g.name);
    }
}

fn assert_welded_and_clean(g: &Generated) {
    let mesh = &g.mesh;
    let mut keys: Vec<[u64; 3]> = mesh.positions.iter().map(|p| [p.x, p.y, p.z].map(f64::to_bits)).collect();
    keys.sort_unstable();
    assert!(keys.windows(2).all(|w| w[0] != w[1]), "{}: duplicate vertex", g.name);
    assert!(mesh.positions.iter().all(|p| p.coords.iter().all(|c| c.is_finite())));
    let mut used = vec![false; mesh.positions.len()];
    for (t, &[a, b, c]) in mesh.triangles.iter().enumerate() {
        assert!(a != b && b != c && c != a, "{}: triangle {t} repeats a vertex", g.name);
        let [p, q, r] = mesh.corners(t);
        let longest = (q - p).norm().max((r - q).norm()).max((p - r).norm());
        let doubled_area = (q - p).cross(&(r - p)).norm();
        assert!(doubled_area > 1e-12 * longest * longest, "{}: triangle {t} is degenerate", g.name);
        for i in [a, b, c] {
            used[i as usize] = true;
        }
    }
    assert!(used.iter().all(|&u| u), "{}: unused vertex", g.name);
}

/// Connected components of triangles sharing vertices, as lists of triangle indices.
fn shells(mesh: &Mesh) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..mesh.positions.len()).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for &[a, b, c] in &mesh.triangles {
        for (x, y) in [(a, b), (b, c)] {
            let (rx, ry) = (find(&mut parent, x as usize), find(&mut parent, y as usize));
            parent[rx] = ry;
        }
    }
    let mut by_root: Vec<(usize, Vec<usize>)> = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let root = find(&mut parent, tri[0] as usize);
        match by_root.iter_mut().find(|(r, _)| *r == root) {
            Some((_, list)) => list.push(t),
            None => by_root.push((root, vec![t])),
        }
    }
    by_root.into_iter().map(|(_, list)| list).collect()
}

fn shell_volume(mesh: &Mesh, triangles: &[usize]) -> f64 {
    let sub = Mesh::new(mesh.positions.clone(), triangles.iter().map(|&t| mesh.triangles[t]).collect());
    signed_volume(&sub)
}

fn relative_error(g: &Generated) -> f64 {
    ((signed_volume(&g.mesh) - g.analytic_volume) / g.analytic_volume).abs()
}

fn check_family_set(resolution: u32, check_volume: bool) {
    for g in all(resolution) {
        assert_closed(&g);
        assert_welded_and_clean(&g);
        let volume = signed_volume(&g.mesh);
        assert!(volume > 0.0, "{}: signed volume {volume} is not positive", g.name);
        let parts = shells(&g.mesh);
        let expected_shells = if g.family == "hollow_sphere" || g.family == "two_spheres" { 2 } else { 1 };
        assert_eq!(parts.len(), expected_shells, "{}", g.name);
        if check_volume {
            let error = relative_error(&g);
            assert!(
                error <= g.volume_tolerance,
                "{} at resolution {resolution}: relative volume error {error:e} exceeds tolerance {:e}",
                g.name,
                g.volume_tolerance
            );
        }
    }
}

#[test]
fn every_family_is_closed_clean_outward_and_accurate_at_default_resolution() {
    check_family_set(DEFAULT_RESOLUTION, true);
}

#[test]
fn every_family_is_closed_clean_outward_and_accurate_at_low_resolution() {
    check_family_set(LOW, true);
}

#[test]
fn every_family_is_closed_and_outward_at_the_minimum_resolution() {
    check_family_set(MIN_RESOLUTION, false);
}

#[test]
fn hollow_sphere_cavity_faces_inward() {
    for g in generate_family("hollow_sphere", 0, DEFAULT_RESOLUTION).unwrap() {
        let mut volumes: Vec<f64> = shells(&g.mesh).iter().map(|s| shell_volume(&g.mesh, s)).collect();
        volumes.sort_by(f64::total_cmp);
        assert!(volumes[0] < 0.0 && volumes[1] > 0.0, "{}: {volumes:?}", g.name);
        assert!((volumes[0] + volumes[1] - signed_volume(&g.mesh)).abs() < 1e-12);
    }
}

#[test]
fn polyhedra_are_exact_and_the_cube_is_the_thesis_cube() {
    for g in all(DEFAULT_RESOLUTION) {
        if ["cube", "box", "star_prism", "u_shape"].contains(&g.family) {
            assert!(relative_error(&g) < 1e-12, "{}", g.name);
            assert_eq!(g.volume_tolerance, 1e-12);
        }
    }
    let cube = &generate_family("cube", 0, 4).unwrap()[0];
    assert_eq!(cube.mesh.triangles.len(), 12);
    let (lo, hi) = bounding_box(&cube.mesh.positions);
    assert_eq!(hi - lo, nalgebra::Vector3::new(1.0, 1.0, 1.0));
}

#[test]
fn curved_shapes_converge_when_resolution_doubles() {
    let coarse = all(32);
    let fine = all(64);
    for (c, f) in coarse.iter().zip(&fine) {
        assert_eq!(c.name, f.name);
        if ["cube", "box", "star_prism", "u_shape"].contains(&c.family) {
            continue;
        }
        let (ec, ef) = (relative_error(c), relative_error(f));
        // Second-order methods shrink by ~4; demand at least 2.5 to leave room for
        // pre-asymptotic behaviour on the sharpest shapes.
        assert!(ef < ec / 2.5, "{}: error {ec:e} at 32 but {ef:e} at 64", c.name);
        assert!(f.volume_tolerance < c.volume_tolerance, "{}: tolerance did not shrink", c.name);
    }
}

#[test]
fn tolerances_are_useful_at_the_default_resolution() {
    for g in all(DEFAULT_RESOLUTION) {
        assert!(g.volume_tolerance < 0.05, "{}: tolerance {}", g.name, g.volume_tolerance);
    }
}

#[test]
fn names_are_unique_and_sizes_fit_the_shipped_set() {
    let set = all(DEFAULT_RESOLUTION);
    let mut names: Vec<&str> = set.iter().map(|g| g.name.as_str()).collect();
    names.sort_unstable();
    let before = names.len();
    names.dedup();
    assert_eq!(names.len(), before, "duplicate object names");
    let mut bytes = 0;
    for g in &set {
        let triangles = g.mesh.triangles.len();
        assert!((12..=50_000).contains(&triangles), "{}: {triangles} triangles", g.name);
        let mut text = Vec::new();
        write_obj(&g.mesh, &provenance(g, 7, DEFAULT_RESOLUTION), &mut text).unwrap();
        bytes += text.len();
    }
    assert!(bytes <= 15_000_000, "the default set is {bytes} bytes of OBJ");
    for family in family_names() {
        let n = set.iter().filter(|g| g.family == family).count();
        assert!((1..=3).contains(&n), "{family}: {n} variants");
    }
}

fn scratch_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cutsim-generate-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn output_is_byte_identical_for_a_seed() {
    let (a, b) = (scratch_dir("a"), scratch_dir("b"));
    let families = vec!["blob".to_string(), "torus".to_string(), "fish".to_string()];
    let first = write_set(&a, &generate_all(&families, 99, 24).unwrap(), 99, 24).unwrap();
    let second = write_set(&b, &generate_all(&families, 99, 24).unwrap(), 99, 24).unwrap();
    assert_eq!(first.len(), second.len());
    for (p, q) in first.iter().zip(&second) {
        assert_eq!(p.file_name(), q.file_name());
        let (x, y) = (std::fs::read(p).unwrap(), std::fs::read(q).unwrap());
        assert_eq!(x, y, "{} differs between runs", p.display());
        let head = String::from_utf8_lossy(&x[..400]).to_string();
        assert!(head.contains("family") && head.contains("seed 99") && head.contains("resolution 24"));
        assert!(head.contains("cutsim generate DIR --family"), "{head}");
    }
    // A different seed changes the blobs, and only them.
    let other = generate_all(&families, 100, 24).unwrap();
    let same = generate_all(&families, 99, 24).unwrap();
    for (o, s) in other.iter().zip(&same) {
        assert_eq!(o.mesh == s.mesh, o.family != "blob", "{}", o.name);
    }
    std::fs::remove_dir_all(&a).unwrap();
    std::fs::remove_dir_all(&b).unwrap();
}

#[test]
fn unknown_family_lists_the_known_ones() {
    let error = generate_all(&["cube".into(), "dodecahedron".into()], 0, 16).unwrap_err();
    let known: Vec<String> = family_names().map(str::to_string).collect();
    assert_eq!(error, GenerateError::UnknownFamily { name: "dodecahedron".into(), known });
    let message = error.to_string();
    assert!(message.contains("dodecahedron") && message.contains("torus_knot") && message.contains("cube"));
}

#[test]
fn resolution_out_of_range_is_rejected() {
    for value in [0, 3, 2049] {
        assert_eq!(
            generate_family("uv_sphere", 0, value).unwrap_err(),
            GenerateError::ResolutionOutOfRange { value, min: 4, max: 2048 }
        );
    }
    assert!(generate_family("cube", 0, 4).is_ok());
}

#[test]
fn writing_into_a_file_is_not_a_directory() {
    let dir = scratch_dir("file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("taken");
    std::fs::write(&file, b"x").unwrap();
    let set = generate_family("cube", 0, 4).unwrap();
    assert_eq!(write_set(&file, &set, 0, 4).unwrap_err(), GenerateError::NotADirectory(file.clone()));
    // A directory below a file cannot be created: an IO error that names the path.
    let below = file.join("sub");
    match write_set(&below, &set, 0, 4).unwrap_err() {
        GenerateError::Io { path, .. } => assert_eq!(path, below),
        other => panic!("expected an IO error, got {other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn knot_tube_clears_itself() {
    // Sample the centre curve: points more than four tube radii apart along the curve must stay
    // more than a tube diameter apart, and the curvature radius must stay above the tube radius.
    let n = 1200;
    let points: Vec<_> = (0..n).map(|i| KNOT.point(TAU * i as f64 / n as f64)).collect();
    let step = KNOT.length() / n as f64;
    let min_gap = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            let along = (j - i).min(n - (j - i)) as f64 * step;
            along > 4.0 * KNOT_TUBE
        })
        .map(|(i, j)| (points[i] - points[j]).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(min_gap > 2.0 * KNOT_TUBE * 1.2, "closest strands {min_gap}");
    for i in 0..n {
        let t = TAU * i as f64 / n as f64;
        let h = 1e-4;
        let (d0, d1) = (KNOT.derivative(t - h), KNOT.derivative(t + h));
        let speed = KNOT.derivative(t).norm();
        let curvature = ((d1 / d1.norm() - d0 / d0.norm()) / (2.0 * h)).norm() / speed;
        assert!(curvature * KNOT_TUBE < 0.8, "curvature {curvature} at t = {t}");
    }
}

#[test]
fn fish_is_thin() {
    let g = &generate_family("fish", 0, DEFAULT_RESOLUTION).unwrap()[0];
    let (lo, hi) = bounding_box(&g.mesh.positions);
    let (length, thickness) = (hi.x - lo.x, hi.z - lo.z);
    let ratio = thickness / length;
    assert!((1.0 / 25.0..=1.0 / 15.0).contains(&ratio), "thickness/length = {ratio}");
}

#[test]
fn bumpy_sphere_sizes_for_benchmarks() {
    for (target, expected) in [(20_000, 20_480), (200_000, 327_680)] {
        let mesh = bumpy_sphere(target, 1);
        assert_eq!(mesh.triangles.len(), expected);
    }
}
