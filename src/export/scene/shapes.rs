//! Procedural meshes for the robot's links: a capsule (the segment `a → b` swept by a ball, the
//! shape the collision checks use) as rings of latitude on two hemispheres joined by a cylinder,
//! with one vertex at each pole so that no triangle is degenerate. Triangles wind counter-clockwise
//! seen from outside, as glTF asks.

use nalgebra::{Point3, Vector3};

/// Vertices around each ring.
const SEGMENTS: usize = 20;
/// Rings per hemisphere, the equator included.
const STACKS: usize = 5;

/// Positions and triangle indices of the capsule around `a → b` with `radius`.
pub(super) fn capsule(a: &Point3<f64>, b: &Point3<f64>, radius: f64) -> (Vec<Point3<f64>>, Vec<u32>) {
    let w = (b - a).try_normalize(1e-12).unwrap_or_else(Vector3::z);
    let helper = if w.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let u = helper.cross(&w).normalize();
    let v = w.cross(&u);
    // Rings from the pole below `a` to the pole above `b`: polar angles in (-90°, 90°).
    let mut rings: Vec<(Point3<f64>, f64)> = Vec::new();
    for i in 1..=STACKS {
        rings.push((*a, -std::f64::consts::FRAC_PI_2 * (1.0 - i as f64 / STACKS as f64)));
    }
    for i in 0..STACKS {
        rings.push((*b, std::f64::consts::FRAC_PI_2 * (i as f64 / STACKS as f64)));
    }
    let mut positions = vec![a - w * radius];
    for (centre, latitude) in &rings {
        for k in 0..SEGMENTS {
            let theta = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
            let radial = u * theta.cos() + v * theta.sin();
            positions.push(centre + (radial * latitude.cos() + w * latitude.sin()) * radius);
        }
    }
    positions.push(b + w * radius);
    let top = (positions.len() - 1) as u32;
    let at = |ring: usize, k: usize| (1 + ring * SEGMENTS + k % SEGMENTS) as u32;
    let mut indices = Vec::new();
    for k in 0..SEGMENTS {
        indices.extend([0, at(0, k + 1), at(0, k)]);
        let last = rings.len() - 1;
        indices.extend([at(last, k), at(last, k + 1), top]);
    }
    for ring in 0..rings.len() - 1 {
        for k in 0..SEGMENTS {
            indices.extend([at(ring, k), at(ring, k + 1), at(ring + 1, k + 1)]);
            indices.extend([at(ring, k), at(ring + 1, k + 1), at(ring + 1, k)]);
        }
    }
    (positions, indices)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::volume::signed_volume;
    use crate::mesh::Mesh;

    #[test]
    fn a_capsule_is_closed_outward_and_nearly_its_exact_volume() {
        let (a, b, r) = (Point3::new(0.1, 0.2, 0.3), Point3::new(0.4, -0.1, 0.5), 0.05);
        let (positions, indices) = capsule(&a, &b, r);
        let triangles: Vec<[u32; 3]> = indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
        let mesh = Mesh::new(positions, triangles);
        let volume = signed_volume(&mesh);
        let exact = std::f64::consts::PI * r * r * ((b - a).norm() + 4.0 / 3.0 * r);
        // Outward winding gives a positive volume; the polygonal rings lose a few percent.
        assert!(volume > 0.9 * exact && volume < exact, "{volume} vs {exact}");
        for p in &mesh.positions {
            let t = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            assert!(((p - (a + (b - a) * t)).norm() - r).abs() < 1e-12);
        }
    }
}
