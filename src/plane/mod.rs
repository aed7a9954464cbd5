//! The halving plane: the plane `n·x = d` that splits the object's volume into two equal parts.
//! Three methods: `exact` (default) roots `V_above − V/2` on a great circle of normals through
//! the centroid; `box` is the thesis' Box complex search, the baseline; `normal:x,y,z` keeps a
//! given direction and solves the offset, `V_above(d)` being monotone in `d`.

pub mod box_complex;
pub mod exact;
pub mod root;
pub mod volume_tree;

use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::mesh::volume::MassProperties;
use crate::mesh::Mesh;
use volume_tree::VolumeTree;

/// How to choose the halving plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlaneMethod {
    /// Root of `V_above − V/2` through the centroid, starting from the axis of least inertia.
    Exact,
    /// The thesis' Box complex method (seeded).
    Box,
    /// Halve the volume with this cutting direction (need not be unit).
    Normal([f64; 3]),
}

impl PlaneMethod {
    /// The name in the `plane_method` column.
    pub fn name(&self) -> String {
        match self {
            Self::Exact => "exact".into(),
            Self::Box => "box".into(),
            Self::Normal(n) => format!("normal:{},{},{}", n[0], n[1], n[2]),
        }
    }
}

impl fmt::Display for PlaneMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for PlaneMethod {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "exact" => Ok(Self::Exact),
            "box" => Ok(Self::Box),
            _ => {
                let Some(rest) = s.strip_prefix("normal:") else {
                    return Err(format!("unknown plane method '{s}'; use exact, box or normal:x,y,z"));
                };
                let parts: Vec<&str> = rest.split(',').collect();
                let values: Result<Vec<f64>, _> = parts.iter().map(|p| p.trim().parse::<f64>()).collect();
                match values.as_deref() {
                    Ok([x, y, z])
                        if [x, y, z].iter().all(|v| v.is_finite()) && (x * x + y * y + z * z) > 0.0 =>
                    {
                        Ok(Self::Normal([*x, *y, *z]))
                    }
                    _ => Err(format!("'{s}' is not normal:x,y,z with three finite numbers, not all zero")),
                }
            }
        }
    }
}

/// A plane `normal·x = offset` in the input file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub normal: Vector3<f64>,
    pub offset: f64,
}

impl Plane {
    /// Signed distance of `p` from the plane (positive above).
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) - self.offset
    }
}

/// The answer of a plane search.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneSearch {
    pub plane: Plane,
    /// How many times the volume on one side was computed.
    pub evaluations: usize,
    /// Wall time of the search alone, from its call to its answer (tree building included).
    pub elapsed_ms: f64,
    /// |V_above − V_below| / V of the plane, as the search measured it.
    pub relative_error: f64,
}

/// Finds the halving plane of a closed, oriented mesh with the given method.
pub fn find_halving_plane(mesh: &Mesh, mass: &MassProperties, method: PlaneMethod, seed: u64) -> PlaneSearch {
    let start = Instant::now();
    let tree = VolumeTree::new(mesh, mass.centroid);
    let (normal, d_rel, evaluations) = match method {
        PlaneMethod::Exact => {
            let (n, k) = exact::exact_normal(&tree, mass);
            (exact::upward(n), 0.0, k)
        }
        PlaneMethod::Box => {
            let (n, k) = box_complex::box_normal(&tree, seed);
            (exact::upward(n), 0.0, k)
        }
        PlaneMethod::Normal(n) => {
            let n = Vector3::from(n).normalize();
            let (d, k) = halving_offset(&tree, &n);
            (n, d, k)
        }
    };
    let elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
    let above = tree.volume_above(&normal, d_rel);
    let total = tree.volume();
    let relative_error = ((2.0 * above - total) / total).abs();
    let plane = Plane { normal, offset: d_rel + normal.dot(&mass.centroid.coords) };
    PlaneSearch { plane, evaluations, elapsed_ms, relative_error }
}

/// The offset `d` (relative to the tree's origin) at which the plane with unit normal `n` halves
/// the volume, found by Brent's method on `V_above(d) − V/2`, which falls monotonically from
/// `V/2` to `−V/2` across the mesh's extent.
pub fn halving_offset(tree: &VolumeTree, n: &Vector3<f64>) -> (f64, usize) {
    let (lo, hi) = tree.extent_along(n);
    let half = tree.volume() / 2.0;
    let mut evaluations = 0;
    let (d, _) = root::brent(
        |d| {
            evaluations += 1;
            tree.volume_above(n, d) - half
        },
        lo,
        half,
        hi,
        -half,
    );
    (d, evaluations)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{box_mesh, uv_sphere};
    use crate::mesh::volume::mass_properties;

    #[test]
    fn parses_methods() {
        assert_eq!("exact".parse::<PlaneMethod>(), Ok(PlaneMethod::Exact));
        assert_eq!("normal:0,0,2".parse::<PlaneMethod>(), Ok(PlaneMethod::Normal([0.0, 0.0, 2.0])));
        assert!("normal:0,0,0".parse::<PlaneMethod>().is_err());
        assert!("normal:1,nan,0".parse::<PlaneMethod>().is_err());
        assert!("fast".parse::<PlaneMethod>().unwrap_err().contains("exact, box or normal"));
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
}
