//! The cut around high-valence vertices: a closed cone whose base is a fan of N triangles around
//! one centre vertex, halved by its exact plane. The plane crosses the base fan along a straight
//! chord (every cut point on one line) and the side along a dense convex arc, the two inputs that
//! made the cap's triangulation quadratic (1.0 s at 50k triangles, 15.6 s at 200k). The halves
//! must be closed and the time must grow about linearly: 8× the triangles may cost at most 24×
//! the time (quadratic would be 64×), measured as the best of three.

use std::time::{Duration, Instant};

use cutsim::cut::{cut_mesh, DEFAULT_ON_PLANE_EPSILON};
use cutsim::generate::hostile::fan_cone;
use cutsim::mesh::{self, PreparedMesh};
use cutsim::plane::{find_halving_plane, Plane, PlaneMethod};

fn prepared_cone(triangles: u32) -> (PreparedMesh, Plane) {
    let prepared = mesh::prepare(fan_cone(triangles / 2)).expect("the cone is closed");
    let plane = find_halving_plane(&prepared.mesh, &prepared.mass, PlaneMethod::Exact, 1).plane;
    (prepared, plane)
}

/// The best of three cuts, checking each result.
fn best_cut(prepared: &PreparedMesh, plane: &Plane) -> Duration {
    (0..3)
        .map(|_| {
            let start = Instant::now();
            let cut = cut_mesh(prepared, plane, DEFAULT_ON_PLANE_EPSILON).expect("the cone cuts");
            let took = start.elapsed();
            let volume = prepared.mass.volume;
            assert!(((cut.volume_above + cut.volume_below) - volume).abs() <= 1e-9 * volume);
            assert!((cut.volume_above - cut.volume_below).abs() <= 1e-6 * volume, "halved");
            assert_eq!(cut.loops.len(), 1);
            took
        })
        .min()
        .expect("three cuts")
}

#[test]
fn the_cut_of_a_fan_grows_linearly_with_its_size() {
    let small = prepared_cone(25_000);
    let large = prepared_cone(200_000);
    // The large section really is long: the chord and the arc hold tens of thousands of points.
    let cut = cut_mesh(&large.0, &large.1, DEFAULT_ON_PLANE_EPSILON).unwrap();
    assert!(cut.loops[0].points.len() > 50_000, "{} section points", cut.loops[0].points.len());
    for half in [cut.above, cut.below] {
        let half = mesh::prepare(half).expect("a half prepares");
        assert!(half.closed && !half.repaired, "each half is closed as cut");
    }
    let (t_small, t_large) = (best_cut(&small.0, &small.1), best_cut(&large.0, &large.1));
    let ratio = t_large.as_secs_f64() / t_small.as_secs_f64().max(1e-4);
    assert!(ratio <= 24.0, "8x the triangles took {ratio:.1}x the time ({t_small:?} -> {t_large:?})");
}
