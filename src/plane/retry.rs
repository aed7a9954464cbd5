//! The planes to try when the chosen one cannot be cut: its section is degenerate even for the
//! resolved solid (a plane through an edge where two shells touch, through a vertex fan that
//! folds). They come in a fixed order, each halving the volume:
//! 1. the next root of `V_above − V/2` on the exact search's great circle (through the centroid),
//!    going on from the chosen plane's angle;
//! 2. the planes across the other two axes of inertia (middle, then greatest), offset solved;
//! 3. the chosen plane's normal tilted by [`TILT`] about each of two perpendicular in-plane
//!    directions, offset solved: a plane off the vertices and edges the first one ran through.
//!
//! With `--plane normal:x,y,z` the direction is the user's, so only the tilts (3) are tried.

use nalgebra::Vector3;

use super::exact::{canonical_sign, principal_axes, root_between, upward, GreatCircle};
use super::volume_tree::VolumeTree;
use super::{find_halving_plane, Plane, PlaneMethod, PlaneSearch};
use crate::mesh::volume::MassProperties;
use crate::mesh::Mesh;

/// The tilt of the last candidates, radians (0.57°).
pub const TILT: f64 = 0.01;

/// Sign samples along the half great circle when looking for the next root.
const CIRCLE_SAMPLES: usize = 32;

/// One plane to try, and what it is (for the error that lists what was tried).
#[derive(Debug, Clone)]
pub struct Candidate {
    /// "the next root on the great circle", "the plane across the middle inertia axis", ...
    pub what: &'static str,
    /// The plane and its search.
    pub search: PlaneSearch,
}

/// The retry candidates after `first` (see the module docs), in order. Each one's offset is
/// solved only when the iterator reaches it, so a caller that stops at the first plane that
/// cuts pays for no other.
pub fn retry_planes<'a>(
    mesh: &'a Mesh,
    mass: &'a MassProperties,
    method: PlaneMethod,
    first: &Plane,
) -> impl Iterator<Item = Candidate> + 'a {
    let mut normals: Vec<(&'static str, Vector3<f64>)> = Vec::new();
    let (least, greatest) = principal_axes(mass);
    if !matches!(method, PlaneMethod::Normal(_)) {
        let tree = VolumeTree::new(mesh, mass.centroid);
        if let Some(n) = next_root_on_circle(&tree, least, greatest, &first.normal) {
            normals.push(("the next root on the great circle", n));
        }
        let middle = canonical_sign(greatest.cross(&least));
        normals.push(("the plane across the middle inertia axis", middle));
        normals.push(("the plane across the greatest inertia axis", greatest));
    }
    // Two directions in the first plane: any fixed rule will do, this one is deterministic.
    let n = first.normal;
    let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let a = n.cross(&helper).normalize();
    let b = n.cross(&a);
    for (what, axis) in [("the chosen normal tilted by 0.01 rad one way", a), ("tilted the other way", b)] {
        normals.push((what, n * TILT.cos() + axis * TILT.sin()));
    }
    normals.into_iter().map(move |(what, n)| {
        let n = upward(n.normalize());
        Candidate { what, search: find_halving_plane(mesh, mass, PlaneMethod::Normal(n.into()), 0) }
    })
}

/// The first root of `g(θ) = V_above(n(θ)) − V/2` on the circle `n(θ) = cos θ·n0 + sin θ·u`
/// strictly after the angle of `after` and before the half turn (where `n(θ + π) = −n(θ)`
/// gives the same plane again), found by sampling signs and then bracketed Newton steps.
fn next_root_on_circle(
    tree: &VolumeTree,
    n0: Vector3<f64>,
    u: Vector3<f64>,
    after: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    let start = after.dot(&u).atan2(after.dot(&n0));
    let circle = GreatCircle { tree, n0, u };
    let normal = |theta: f64| circle.normal(theta);
    let g = |theta: f64| circle.sample(theta);
    let step = std::f64::consts::PI / CIRCLE_SAMPLES as f64;
    let mut previous = g(start + step);
    for k in 2..CIRCLE_SAMPLES {
        let next = g(start + step * k as f64);
        if next.f == 0.0 {
            return Some(normal(next.x));
        }
        if next.f.signum() != previous.f.signum() {
            return Some(normal(root_between(g, previous, next).x));
        }
        previous = next;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::prepare;
    use crate::mesh::test_shapes::box_mesh;
    use nalgebra::Point3;

    #[test]
    fn every_candidate_halves_the_volume_and_they_differ_from_the_first() {
        let mesh = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(4.0, 2.0, 1.0));
        let prepared = prepare(mesh).unwrap();
        let first = find_halving_plane(&prepared.mesh, &prepared.mass, PlaneMethod::Exact, 0);
        let candidates: Vec<Candidate> =
            retry_planes(&prepared.mesh, &prepared.mass, PlaneMethod::Exact, &first.plane).collect();
        let names: Vec<&str> = candidates.iter().map(|c| c.what).collect();
        assert_eq!(
            names[names.len() - 4..],
            [
                "the plane across the middle inertia axis",
                "the plane across the greatest inertia axis",
                "the chosen normal tilted by 0.01 rad one way",
                "tilted the other way"
            ]
        );
        for c in &candidates {
            assert!(c.search.relative_error < 1e-12, "{}: {}", c.what, c.search.relative_error);
            assert!((c.search.plane.normal - first.plane.normal).norm() > 1e-3, "{}", c.what);
        }
        let fixed =
            retry_planes(&prepared.mesh, &prepared.mass, PlaneMethod::Normal([1.0, 0.0, 0.0]), &first.plane)
                .count();
        assert_eq!(fixed, 2, "a user's direction is only tilted");
    }
}
