//! The halving plane: the plane `n·x = d` that splits the object's volume into two equal parts.
//! Three methods here: `exact` (default) roots `V_above − V/2` on a great circle of normals
//! through the centroid; `box` is the thesis' Box complex search, the baseline, run as the thesis
//! ran it (a clipping pass over all triangles per evaluation); `normal:x,y,z` keeps a given
//! direction and solves the offset, `V_above(d)` being monotone in `d` with `dV_above/dd =
//! −section area`. `exact` and `normal` query a [`VolumeTree`], which also gives the derivatives
//! for Newton steps. Every normal has one halving plane, so a fourth method, `robot`, chooses
//! among them by what the robot executes; it needs the robot and lives with the evaluation
//! (`eval`), using [`HalvingPlanes`] for the offsets.

pub(crate) mod box_complex;
pub(crate) mod clip;
pub(crate) mod exact;
pub mod retry;
pub(crate) mod root;
pub(crate) mod volume_tree;

use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::mesh::volume::MassProperties;
use crate::mesh::{Frame, Mesh};
use root::Sample;
use volume_tree::VolumeTree;

/// How to choose the halving plane.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlaneMethod {
    /// Root of `V_above − V/2` through the centroid, starting from the axis of least inertia.
    #[default]
    Exact,
    /// The thesis' Box complex method (seeded).
    Box,
    /// Halve the volume with this cutting direction (need not be unit).
    Normal([f64; 3]),
    /// The halving plane whose plan the robot executes best, searched over the normals by the
    /// evaluation's robot stage (`--plane robot`); without a robot it is `Exact`, where that search
    /// starts.
    Robot,
}

impl PlaneMethod {
    /// The name in the `plane_method` column.
    pub fn name(&self) -> String {
        match self {
            Self::Exact => "exact".into(),
            Self::Box => "box".into(),
            Self::Normal(n) => format!("normal:{},{},{}", n[0], n[1], n[2]),
            Self::Robot => "robot".into(),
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
            "robot" => Ok(Self::Robot),
            _ => {
                let Some(rest) = s.strip_prefix("normal:") else {
                    return Err(format!("unknown plane method '{s}'; use exact, box, robot or normal:x,y,z"));
                };
                match crate::text::parse_xyz(rest) {
                    Some([x, y, z]) if x * x + y * y + z * z > 0.0 => Ok(Self::Normal([x, y, z])),
                    _ => Err(format!("'{s}' is not normal:x,y,z with three finite numbers, not all zero")),
                }
            }
        }
    }
}

/// A plane `normal·x = offset` in the input file's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal; "above" is the side it points to.
    pub normal: Vector3<f64>,
    /// `d` of `n·x = d`.
    pub offset: f64,
}

impl Plane {
    /// Signed distance of `p` from the plane (positive above).
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) - self.offset
    }

    /// The plane of file coordinates in unit coordinates (the inverse of [`Plane::to_file`]).
    pub fn to_unit(&self, frame: &Frame) -> Self {
        let centre = frame.to_file(&Point3::origin()).coords;
        Self { normal: self.normal, offset: (self.offset - self.normal.dot(&centre)) / frame.length(1.0) }
    }

    /// The plane of unit coordinates in file coordinates: `n·u = d` is `n·x = scale·d + n·centre`.
    pub fn to_file(&self, frame: &Frame) -> Self {
        let offset = frame.length(self.offset) + self.normal.dot(&frame.to_file(&Point3::origin()).coords);
        Self { normal: self.normal, offset }
    }
}

/// The answer of a plane search.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneSearch {
    /// The halving plane found.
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
    let origin = mass.centroid;
    let (normal, d_rel, evaluations, tree) = match method {
        PlaneMethod::Exact | PlaneMethod::Robot => {
            let tree = VolumeTree::new(mesh, origin);
            let (n, k) = exact::exact_normal(&tree, mass);
            (exact::upward(n), 0.0, k, Some(tree))
        }
        PlaneMethod::Box => {
            let (n, k) = box_complex::box_normal(mesh, origin, mass.volume, seed);
            (exact::upward(n), 0.0, k, None)
        }
        PlaneMethod::Normal(n) => {
            let tree = VolumeTree::new(mesh, origin);
            let n = Vector3::from(n).normalize();
            let (d, k) = halving_offset(&tree, &n);
            (n, d, k, Some(tree))
        }
    };
    let elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
    // Measured after the clock stopped, with the same kind of volume pass the search used.
    let (above, total) = match &tree {
        Some(tree) => (tree.volume_above(&normal, d_rel), tree.volume()),
        None => (clip::volume_above_full_pass(mesh, origin, &normal, d_rel), mass.volume),
    };
    let relative_error = ((2.0 * above - total) / total).abs();
    let plane = Plane { normal, offset: d_rel + normal.dot(&origin.coords) };
    PlaneSearch { plane, evaluations, elapsed_ms, relative_error }
}

/// The halving planes of one mesh for many normals, on one volume tree: what `--plane robot`
/// compares. Each is exact, as `normal:x,y,z` is.
pub(crate) struct HalvingPlanes<'m> {
    tree: VolumeTree<'m>,
    origin: Point3<f64>,
}

impl<'m> HalvingPlanes<'m> {
    /// The tree of `mesh` about its volume centroid.
    pub(crate) fn new(mesh: &'m Mesh, mass: &MassProperties) -> Self {
        Self { tree: VolumeTree::new(mesh, mass.centroid), origin: mass.centroid }
    }

    /// The halving plane with unit normal `normal`, timed from its call.
    pub(crate) fn along(&self, normal: &Vector3<f64>) -> PlaneSearch {
        let start = Instant::now();
        let (d, evaluations) = halving_offset(&self.tree, normal);
        let elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
        let total = self.tree.volume();
        let relative_error = ((2.0 * self.tree.volume_above(normal, d) - total) / total).abs();
        let plane = Plane { normal: *normal, offset: d + normal.dot(&self.origin.coords) };
        PlaneSearch { plane, evaluations, elapsed_ms, relative_error }
    }
}

/// Newton steps in `d` below this share of the mesh's extent are the last.
const FINAL_OFFSET_STEP: f64 = 1e-9;

/// The offset `d` (relative to the tree's origin) at which the plane with unit normal `n` halves
/// the volume, and the evaluations made. `V_above(d) − V/2` falls monotonically from `V/2` to
/// `−V/2` across the mesh's extent with slope `−(section area)`: safeguarded Newton from `d = 0`
/// (the origin is the centroid, usually near the answer), bisecting where the section vanishes.
pub fn halving_offset(tree: &VolumeTree, n: &Vector3<f64>) -> (f64, usize) {
    let (lo, hi) = tree.extent_along(n);
    let half = tree.volume() / 2.0;
    let mut evaluations = 0;
    let mut g = |d: f64| {
        evaluations += 1;
        let slice = tree.slice(n, d);
        (slice.volume_above - half, -slice.section_area)
    };
    let x = if lo < 0.0 && 0.0 < hi { 0.0 } else { lo + 0.5 * (hi - lo) };
    let (f, df) = g(x);
    let guess = Sample { x, f, df };
    // Nothing of the mesh lies beyond the ends: no section there.
    let (below, above) = (Sample { x: lo, f: half, df: 0.0 }, Sample { x: hi, f: -half, df: 0.0 });
    let other = if f > 0.0 { above } else { below };
    let (root, _) = root::newton_bracketed(g, guess, other, FINAL_OFFSET_STEP * (hi - lo));
    (root.x, evaluations)
}

#[cfg(test)]
mod tests;
