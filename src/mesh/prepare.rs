//! From a raw file mesh to a solid the pipeline can trust: weld, clean, check the topology, make
//! each shell's orientation consistent, close holes, orient shells by nesting, and measure the
//! volume. Every change is counted and put into a warning; what cannot be made a solid is an error.

use std::path::Path;

use super::nesting::orient_by_nesting;
use super::repair::fill_holes;
use super::t_junction::split_t_junctions;
use super::topology::{analyse, orient_consistently};
use super::volume::{mass_properties, MassProperties};
use super::weld::{weld, NEAR_DUPLICATE_TOLERANCE};
use super::{load::read_mesh, load::DEFAULT_MAX_INPUT_MB, Mesh, MeshError};

/// A closed, consistently oriented mesh and what it took to get there.
#[derive(Debug, Clone)]
pub struct PreparedMesh {
    /// The welded, repaired, outward mesh.
    pub mesh: Mesh,
    /// Connected components.
    pub shells: usize,
    /// Closed as loaded (after welding), before any hole was filled.
    pub closed: bool,
    /// Holes were filled or triangles/shells turned.
    pub repaired: bool,
    /// Volume, centroid and inertia of the solid.
    pub mass: MassProperties,
    /// Every repair and suspicion, one sentence each.
    pub warnings: Vec<String>,
    /// Pairs of shells that overlap without nesting (their overlap counts twice).
    pub crossing_shells: Vec<(usize, usize)>,
    /// Shell of every triangle.
    pub shell_of: Vec<u32>,
    /// The solid each shell bounds: an outer shell (even nesting depth) is its own solid, a cavity
    /// belongs to the shell that contains it. Sections are capped per solid.
    pub solid_of_shell: Vec<u32>,
}

/// Reads (any format, under the default input cap) and prepares the mesh file at `path`.
pub fn load(path: &Path) -> Result<PreparedMesh, MeshError> {
    prepare(read_mesh(path, DEFAULT_MAX_INPUT_MB)?)
}

/// Prepares a raw mesh (see the module docs). It takes the mesh to weld it in place: its buffers
/// become the prepared mesh's, so a million-triangle file costs no second copy.
pub fn prepare(raw: Mesh) -> Result<PreparedMesh, MeshError> {
    let mut warnings = Vec::new();
    let (mut mesh, topology, welded) = weld(raw)?;
    if mesh.triangles.is_empty() {
        return Err(MeshError::AllDegenerate { dropped: welded.degenerate + welded.duplicate });
    }
    if welded.welded > 0 {
        warnings.push(format!("welded {} coincident positions (seams or a triangle soup)", welded.welded));
    }
    if welded.near_duplicates > 0 {
        warnings.push(format!(
            "{} positions lie within {NEAR_DUPLICATE_TOLERANCE:e} of the size from another one and were kept apart",
            welded.near_duplicates
        ));
    }
    if welded.degenerate > 0 {
        warnings.push(format!("dropped {} degenerate triangles (zero area)", welded.degenerate));
    }
    if welded.duplicate > 0 {
        warnings.push(format!("dropped {} duplicate triangles", welded.duplicate));
    }

    let orientation = orient_consistently(&mut mesh, &topology);
    if orientation.non_orientable > 0 {
        return Err(MeshError::NonOrientable { shells: orientation.non_orientable });
    }
    let mut repaired = orientation.flipped > 0;
    if orientation.flipped > 0 {
        warnings.push(format!("turned {} triangles to agree with their neighbours", orientation.flipped));
    }
    if topology.non_manifold_edges > 0 {
        warnings.push(format!(
            "{} non-manifold edges (used by more than two triangles)",
            topology.non_manifold_edges
        ));
    }

    // Turning triangles changes edge directions, so closedness is known only after it.
    let closed = if orientation.flipped == 0 { topology.is_closed() } else { analyse(&mesh).is_closed() };
    let mut topology = topology;
    if !closed {
        let inserted = split_t_junctions(&mut mesh);
        if inserted > 0 {
            repaired = true;
            warnings.push(format!(
                "split edges at {inserted} T-junctions (vertices lying on another face's edge)"
            ));
            topology = analyse(&mesh);
        }
    }
    let topology = if closed || topology.is_closed() {
        topology
    } else {
        let lengths = fill_holes(&mut mesh).map_err(|reason| MeshError::HoleNotClosable { reason })?;
        let after = analyse(&mesh);
        if !after.is_closed() {
            return Err(MeshError::HoleNotClosable {
                reason: format!("{} edges are still open after filling", after.boundary_edges),
            });
        }
        repaired = true;
        warnings.push(format!(
            "open mesh: filled {} holes (boundary loops of {} edges)",
            lengths.len(),
            list(&lengths)
        ));
        after
    };

    let nesting = orient_by_nesting(&mut mesh, &topology.shell_of, topology.shells);
    if !nesting.flipped.is_empty() {
        repaired = true;
        warnings.push(format!(
            "turned {} to face the way their nesting requires (outer shells out, cavities in)",
            counted(&nesting.flipped.iter().map(|s| s + 1).collect::<Vec<_>>(), "shell", "shells")
        ));
    }
    if !nesting.crossing.is_empty() {
        let pairs: Vec<String> =
            nesting.crossing.iter().map(|(a, b)| format!("{}&{}", a + 1, b + 1)).collect();
        warnings.push(format!(
            "{} cross each other: their overlap is counted twice in the volume",
            counted(&pairs, "the pair of shells", "pairs of shells")
        ));
    }

    let mass = match nesting.mass {
        Some(mass) => mass,
        None => mass_properties(&mesh),
    };
    let (lo, hi) = super::volume::bounding_box(&mesh.positions);
    let extent = hi - lo;
    // Relative to the box's own volume, so that a long thin bar (1 × 1e-7 × 1e-7) is a solid while
    // a flat surface (a box of no volume) is not. Written so that a NaN volume is refused too.
    let has_volume = mass.volume.abs() > 1e-12 * extent.x * extent.y * extent.z;
    if !has_volume {
        return Err(MeshError::ZeroVolume { volume: mass.volume });
    }
    let solid_of_shell = (0..topology.shells)
        .map(|s| match (nesting.depth[s] % 2, nesting.parent[s]) {
            (1, Some(outer)) => outer as u32,
            _ => s as u32,
        })
        .collect();
    Ok(PreparedMesh {
        mesh,
        shells: topology.shells,
        closed,
        repaired,
        mass,
        warnings,
        crossing_shells: nesting.crossing,
        shell_of: topology.shell_of,
        solid_of_shell,
    })
}

/// How many items a list names in full; the rest are counted. A warning stays one readable
/// sentence (and a CSV cell stays far below spreadsheet limits) however many shells a file has.
const NAMED: usize = 6;

/// "3, 4 and 12", or "3, 4, 12, 15, 20, 21 and 994 more".
fn list<T: std::fmt::Display>(values: &[T]) -> String {
    let text: Vec<String> = values.iter().take(NAMED).map(|v| v.to_string()).collect();
    if values.len() > NAMED {
        return format!("{} and {} more", text.join(", "), values.len() - NAMED);
    }
    match text.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => text.join(""),
    }
}

/// "shell 3", "2 shells (3 and 7)", "1000 shells (1, 3, 5, 7, 9, 11 and 994 more)".
fn counted<T: std::fmt::Display>(values: &[T], one: &str, many: &str) -> String {
    match values {
        [only] => format!("{one} {only}"),
        _ => format!("{} {many} ({})", values.len(), list(values)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{cube, with_open_top};
    use approx::assert_relative_eq;

    #[test]
    fn inward_cube_is_turned_out() {
        let mut mesh = cube();
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
        let p = prepare(mesh).unwrap();
        assert!(p.closed && p.repaired);
        assert_relative_eq!(p.mass.volume, 1.0, epsilon = 1e-15);
    }

    #[test]
    fn open_cube_is_filled_with_a_warning() {
        let p = prepare(with_open_top(cube())).unwrap();
        assert!(!p.closed && p.repaired);
        assert_relative_eq!(p.mass.volume, 1.0, epsilon = 1e-15);
        assert!(
            p.warnings.iter().any(|w| w == "open mesh: filled 1 holes (boundary loops of 4 edges)"),
            "{:?}",
            p.warnings
        );
    }

    #[test]
    fn flattened_cube_cancels_to_nothing() {
        let mut mesh = cube();
        for p in &mut mesh.positions {
            p.z = 0.0;
        }
        // Flattened, the side faces become degenerate and the top and bottom copies cancel.
        assert_eq!(prepare(mesh).err(), Some(MeshError::AllDegenerate { dropped: 12 }));
    }

    #[test]
    fn flat_closed_surface_has_zero_volume() {
        // A tetrahedron squashed into the plane z = 0: four proper triangles, no volume.
        let p = |x: f64, y: f64| nalgebra::Point3::new(x, y, 0.0);
        let mesh = Mesh::new(
            vec![p(0.0, 0.0), p(4.0, 0.0), p(0.0, 4.0), p(1.0, 1.0)],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
        );
        assert!(
            matches!(prepare(mesh.clone()), Err(MeshError::ZeroVolume { .. })),
            "{:?}",
            prepare(mesh.clone()).err()
        );
    }

    #[test]
    fn warnings_name_a_few_and_count_the_rest() {
        // 600 separate inward cubes: every shell is turned, and one warning says so briefly.
        let cubes: Vec<Mesh> = (0..600)
            .map(|k| {
                let lo = nalgebra::Point3::new(2.0 * f64::from(k % 30), 2.0 * f64::from(k / 30), 0.0);
                let mut m =
                    crate::mesh::test_shapes::box_mesh(lo, lo + nalgebra::Vector3::new(1.0, 1.0, 1.0));
                m.triangles.iter_mut().for_each(|t| t.swap(1, 2));
                m
            })
            .collect();
        let p = prepare(crate::mesh::test_shapes::merge(&cubes)).unwrap();
        let turned = p.warnings.iter().find(|w| w.starts_with("turned 600 shells")).expect("a turn warning");
        assert_eq!(
            turned,
            "turned 600 shells (1, 2, 3, 4, 5, 6 and 594 more) to face the way their nesting requires \
             (outer shells out, cavities in)"
        );
        assert!(p.warnings.iter().all(|w| w.len() <= 1000), "{:?}", p.warnings);
    }
}
