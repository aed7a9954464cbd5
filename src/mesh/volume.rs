//! Volume integrals of a closed triangle mesh (thesis eq. 1): every triangle forms a tetrahedron
//! with a reference point, of signed volume `det(a−o, b−o, c−o)/6`; their sum is the enclosed
//! volume whatever `o` is. Taking `o` near the mesh (its bounding-box centre) keeps the terms
//! small, so far-from-origin files lose no digits to cancellation.

use nalgebra::{Matrix3, Point3, Vector3};

use super::Mesh;

/// Volume, volume centroid and inertia of the solid bounded by a mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Signed volume: positive for an outward-oriented closed mesh.
    pub volume: f64,
    /// Centre of the enclosed volume (uniform density).
    pub centroid: Point3<f64>,
    /// Inertia tensor about the centroid, for unit density.
    pub inertia: Matrix3<f64>,
}

/// Six times the signed volume of the tetrahedron (o, a, b, c).
#[inline]
pub(crate) fn tet6(o: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>) -> f64 {
    (a - o).dot(&(b - o).cross(&(c - o)))
}

/// Centre of the axis-aligned bounding box, a good reference point for the tetrahedron sums.
pub(crate) fn bbox_centre(positions: &[Point3<f64>]) -> Point3<f64> {
    let (lo, hi) = bounding_box(positions);
    nalgebra::center(&lo, &hi)
}

/// Axis-aligned bounding box `(min, max)`; the origin twice for no points.
pub fn bounding_box(positions: &[Point3<f64>]) -> (Point3<f64>, Point3<f64>) {
    let Some(first) = positions.first() else {
        return (Point3::origin(), Point3::origin());
    };
    // Plain per-coordinate comparisons, which the compiler turns into vector min/max (nalgebra's
    // `inf`/`sup` on points are several times slower on a million vertices).
    let (mut lo, mut hi) = ([first.x, first.y, first.z], [first.x, first.y, first.z]);
    for p in positions {
        for k in 0..3 {
            lo[k] = if p[k] < lo[k] { p[k] } else { lo[k] };
            hi[k] = if p[k] > hi[k] { p[k] } else { hi[k] };
        }
    }
    (Point3::from(lo), Point3::from(hi))
}

/// Signed volume of the mesh.
pub(crate) fn signed_volume(mesh: &Mesh) -> f64 {
    signed_volume_about(mesh, &bbox_centre(&mesh.positions))
}

/// Signed volume of the mesh as the sum of the tetrahedra from `o` to its triangles, in triangle
/// order (so the same triangles give the same rounding).
pub(crate) fn signed_volume_about(mesh: &Mesh, o: &Point3<f64>) -> f64 {
    (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            tet6(o, &a, &b, &c)
        })
        .sum::<f64>()
        / 6.0
}

/// Volume, centroid and inertia tensor (about the centroid) of the enclosed solid.
///
/// Each signed tetrahedron (o, a, b, c) contributes its volume, first and second moments; the
/// second moment of a tetrahedron with one vertex at the origin is
/// `det/120 · (Σ v vᵀ + (Σ v)(Σ v)ᵀ)` over its three other vertices.
pub(crate) fn mass_properties(mesh: &Mesh) -> MassProperties {
    let o = bbox_centre(&mesh.positions);
    let mut volume6 = 0.0;
    let mut first = Vector3::zeros();
    let mut second = Matrix3::zeros();
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t);
        let (a, b, c) = (a - o, b - o, c - o);
        let det = a.dot(&b.cross(&c));
        volume6 += det;
        let sum = a + b + c;
        first += det * sum;
        second += det * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
    }
    let volume = volume6 / 6.0;
    // First moment: Σ det/6 · (a+b+c)/4.
    let centroid_rel = if volume != 0.0 { first / (24.0 * volume) } else { Vector3::zeros() };
    // Second moment about o, then shifted to the centroid (parallel axis theorem).
    let covariance_o = second / 120.0;
    let covariance = covariance_o - volume * centroid_rel * centroid_rel.transpose();
    let inertia = Matrix3::identity() * covariance.trace() - covariance;
    MassProperties { volume, centroid: o + centroid_rel, inertia }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::cube as unit_cube;
    use approx::assert_relative_eq;

    #[test]
    fn unit_cube_volume_centroid_inertia() {
        let m = mass_properties(&unit_cube());
        assert_relative_eq!(m.volume, 1.0, epsilon = 1e-15);
        assert_relative_eq!(m.centroid, Point3::new(0.5, 0.5, 0.5), epsilon = 1e-15);
        // A unit cube about its centre: I = (1/6)·identity.
        assert_relative_eq!(m.inertia, Matrix3::identity() / 6.0, epsilon = 1e-14);
    }

    #[test]
    fn box_far_from_origin_keeps_its_digits() {
        let mut mesh = unit_cube();
        for p in &mut mesh.positions {
            *p = Point3::new(p.x * 3.0 + 1e6, p.y * 2.0 - 1e6, p.z + 5e5);
        }
        let m = mass_properties(&mesh);
        assert_relative_eq!(m.volume, 6.0, max_relative = 1e-12);
        assert_relative_eq!(m.centroid, Point3::new(1e6 + 1.5, -1e6 + 1.0, 5e5 + 0.5), epsilon = 1e-9);
        // Box a×b×c: Ixx = V(b²+c²)/12.
        assert_relative_eq!(m.inertia[(0, 0)], 6.0 * (4.0 + 1.0) / 12.0, max_relative = 1e-9);
        assert_relative_eq!(m.inertia[(2, 2)], 6.0 * (9.0 + 4.0) / 12.0, max_relative = 1e-9);
    }

    #[test]
    fn inward_copy_has_negative_volume() {
        let mut mesh = unit_cube();
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
        assert_relative_eq!(signed_volume(&mesh), -1.0, epsilon = 1e-15);
    }
}
