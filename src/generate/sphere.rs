//! Round closed shells: the icosphere (an icosahedron whose faces are split in four and pushed
//! onto the sphere, children of a face kept consecutive so the triangle order stays spatially
//! coherent), the star-shaped bumpy blob (a radial function of direction, always positive, so
//! every ray from the centre crosses the surface once) and superellipsoids, whose exponent runs
//! from a rounded box (≪ 1) through the sphere (1) and octahedron (2) to a pinched star (> 2).

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};

use super::build::capped_grid;
use super::quadrature;
use crate::mesh::Mesh;
use crate::rng::SplitMix64;

/// An icosphere of `radius` about the origin: 20·4^subdivisions triangles, all vertices on the
/// sphere. The children of every face are consecutive in the triangle list.
pub fn icosphere(subdivisions: u32, radius: f64) -> Mesh {
    let mut mesh = icosahedron();
    for _ in 0..subdivisions {
        mesh = subdivide(&mesh);
    }
    for p in &mut mesh.positions {
        *p = Point3::from(p.coords * radius);
    }
    mesh
}

/// The regular icosahedron on the unit sphere, faces counter-clockwise from outside.
fn icosahedron() -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let raw = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let positions = raw.iter().map(|&[x, y, z]| Point3::from(Vector3::new(x, y, z).normalize())).collect();
    let triangles = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    Mesh::new(positions, triangles)
}

/// Splits every triangle of a unit-sphere mesh into four, the new edge midpoints pushed onto the
/// sphere. A midpoint is created once per edge (looked up by its sorted end indices), so the
/// result is welded; new indices follow the triangle order, which keeps it deterministic.
fn subdivide(mesh: &Mesh) -> Mesh {
    let mut positions = mesh.positions.clone();
    let mut midpoints: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.triangles.len() * 3 / 2);
    let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Point3<f64>>| {
        *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let m = (positions[a as usize].coords + positions[b as usize].coords).normalize();
            positions.push(Point3::from(m));
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::with_capacity(mesh.triangles.len() * 4);
    for &[a, b, c] in &mesh.triangles {
        let ab = midpoint(a, b, &mut positions);
        let bc = midpoint(b, c, &mut positions);
        let ca = midpoint(c, a, &mut positions);
        triangles.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    Mesh::new(positions, triangles)
}

/// Relative volume deficit bound of a mesh whose vertices lie on the sphere of `radius` and
/// whose faces tile it radially: each face's tetrahedron with the centre lies between the cones
/// of radius `h` (its plane's distance) and `radius` over its solid angle, so
/// `(h_min/R)³ V ≤ V_mesh ≤ V` and the relative error is at most `1 − (h_min/R)³`.
pub(crate) fn inscribed_sphere_bound(mesh: &Mesh, radius: f64) -> f64 {
    let h_min = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            let normal = (b - a).cross(&(c - a)).normalize();
            normal.dot(&a.coords).abs()
        })
        .fold(f64::INFINITY, f64::min);
    1.0 - (h_min / radius).powi(3)
}

/// Smooth seeded dents and bulges on a sphere: `r(d) = R (1 + Σ a_k exp((d·c_k − 1)/σ_k²))`, a
/// Gaussian in the chord distance `|d − c_k|² = 2(1 − d·c_k)`. The amplitudes are scaled so that
/// `Σ|a_k| = relief < 1`, hence `r ≥ R(1 − relief) > 0`: the blob stays star-shaped and closed.
#[derive(Debug, Clone)]
pub(crate) struct Bumps {
    radius: f64,
    bumps: Vec<(Vector3<f64>, f64, f64)>,
}

impl Bumps {
    pub(crate) fn new(seed: u64, count: usize, relief: f64, radius: f64) -> Self {
        assert!((0.0..1.0).contains(&relief), "relief must stay below 1 to keep r > 0");
        let mut rng = SplitMix64::new(seed);
        let mut bumps: Vec<(Vector3<f64>, f64, f64)> = (0..count)
            .map(|_| {
                // Uniform on the sphere: z uniform and the azimuth uniform (Archimedes).
                let z = rng.range(-1.0, 1.0);
                let phi = rng.range(0.0, std::f64::consts::TAU);
                let s = (1.0 - z * z).sqrt();
                let centre = Vector3::new(s * phi.cos(), s * phi.sin(), z);
                let amplitude = rng.range(-1.0, 1.0);
                let width = rng.range(0.3, 0.7);
                (centre, amplitude, width)
            })
            .collect();
        let total: f64 = bumps.iter().map(|b| b.1.abs()).sum();
        for b in &mut bumps {
            b.1 *= relief / total;
        }
        Self { radius, bumps }
    }

    /// Distance of the surface from the centre in the unit direction `d`.
    pub(crate) fn radius_at(&self, d: &Vector3<f64>) -> f64 {
        let relief: f64 = self.bumps.iter().map(|(c, a, w)| a * ((d.dot(c) - 1.0) / (w * w)).exp()).sum();
        self.radius * (1.0 + relief)
    }

    /// The enclosed volume `∫ r³/3 dω` by quadrature (bumps are at least 0.3 rad wide, so 160
    /// Gauss nodes in z and 320 azimuths resolve them to ~1e-14).
    pub(crate) fn volume(&self) -> f64 {
        quadrature::sphere(160, 320, |d| {
            let r = self.radius_at(&Vector3::new(d[0], d[1], d[2]));
            r * r * r / 3.0
        })
    }

    /// Moves every vertex of a unit-sphere mesh to the bumpy surface along its direction.
    pub(crate) fn displace(&self, mut mesh: Mesh) -> Mesh {
        for p in &mut mesh.positions {
            let d = p.coords.normalize();
            *p = Point3::from(d * self.radius_at(&d));
        }
        mesh
    }
}

/// Number of smooth bumps on a blob: enough to make it irregular, few enough that each is wide.
pub(crate) const BLOB_BUMPS: usize = 7;

/// A unit blob with at least `target_triangles` triangles (an icosphere, the smallest level that
/// reaches the target, so 20·4^k), radially displaced by seeded smooth bumps of total relief 0.4.
/// The triangle order is the icosphere's: spatially coherent. Used by benchmarks for large inputs.
pub fn bumpy_sphere(target_triangles: usize, seed: u64) -> Mesh {
    let mut level = 0;
    while 20 * 4usize.pow(level) < target_triangles {
        level += 1;
    }
    Bumps::new(seed, BLOB_BUMPS, 0.4, 1.0).displace(icosphere(level, 1.0))
}

/// `sgn(x)·|x|^e`, the signed power of superquadrics.
fn signed_pow(x: f64, e: f64) -> f64 {
    x.signum() * x.abs().powf(e)
}

/// The superellipsoid `|x/a|^{2/e} + |y/b|^{2/e} + |z/c|^{2/e} = 1` (one exponent `e` for both
/// angles), parametrised as `x = a C(η)C(ω)`, `y = b C(η)S(ω)`, `z = c S(η)` with
/// `C(θ) = sgn(cos θ)|cos θ|^e`.
/// `n` points per ring and `n/2` latitude steps; the poles are single vertices.
pub(crate) fn superellipsoid(axes: [f64; 3], e: f64, n: usize) -> Mesh {
    let m = (n / 2).max(2);
    let [a, b, c] = axes;
    let rings: Vec<Vec<Point3<f64>>> = (1..m)
        .map(|j| {
            let eta = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * j as f64 / m as f64;
            let (ce, se) = (signed_pow(eta.cos(), e), signed_pow(eta.sin(), e));
            (0..n)
                .map(|i| {
                    let omega = std::f64::consts::TAU * i as f64 / n as f64;
                    let (cw, sw) = (signed_pow(omega.cos(), e), signed_pow(omega.sin(), e));
                    Point3::new(a * ce * cw, b * ce * sw, c * se)
                })
                .collect()
        })
        .collect();
    capped_grid(Point3::new(0.0, 0.0, -c), &rings, Point3::new(0.0, 0.0, c))
}

/// The superellipsoid's volume `2abc·e²·B(e/2 + 1, e)·B(e/2, e/2)` (Jaklič, Leonardis, Solina,
/// "Segmentation and Recovery of Superquadrics", 2000, with ε₁ = ε₂ = e).
pub(crate) fn superellipsoid_volume(axes: [f64; 3], e: f64) -> f64 {
    let [a, b, c] = axes;
    2.0 * a * b * c * e * e * quadrature::beta(e / 2.0 + 1.0, e) * quadrature::beta(e / 2.0, e / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::volume::signed_volume;
    use approx::assert_relative_eq;

    #[test]
    fn icosphere_counts_and_radius() {
        for k in 0..4 {
            let mesh = icosphere(k, 2.0);
            assert_eq!(mesh.triangles.len(), 20 * 4usize.pow(k));
            assert_eq!(mesh.positions.len(), 10 * 4usize.pow(k) + 2);
            for p in &mesh.positions {
                assert_relative_eq!(p.coords.norm(), 2.0, max_relative = 1e-15);
            }
        }
    }

    #[test]
    fn icosphere_children_stay_together() {
        // The four children of each parent face share the parent's corners.
        let parent = icosphere(1, 1.0);
        let child = icosphere(2, 1.0);
        for (t, corners) in parent.triangles.iter().enumerate() {
            for (k, &corner) in corners.iter().enumerate() {
                assert!(child.triangles[4 * t + k].contains(&corner));
            }
        }
    }

    #[test]
    fn superellipsoid_volume_special_cases() {
        assert_relative_eq!(
            superellipsoid_volume([1.0; 3], 1.0),
            4.0 / 3.0 * std::f64::consts::PI,
            max_relative = 1e-13
        );
        assert_relative_eq!(superellipsoid_volume([1.0; 3], 2.0), 4.0 / 3.0, max_relative = 1e-13);
        assert_relative_eq!(superellipsoid_volume([1.0; 3], 1e-6), 8.0, max_relative = 1e-4);
    }

    #[test]
    fn bumpy_sphere_reaches_its_target_and_stays_positive() {
        let mesh = bumpy_sphere(20_000, 3);
        assert_eq!(mesh.triangles.len(), 20 * 4usize.pow(5));
        assert!(signed_volume(&mesh) > 0.0);
        for p in &mesh.positions {
            assert!(p.coords.norm() >= 0.6 - 1e-12);
        }
    }
}
