//! From a raw file mesh to a solid the pipeline can trust: weld, clean, check the topology, make
//! each shell's orientation consistent, close holes, orient shells by nesting, and measure the
//! volume. Every change is counted and put into a warning; what cannot be made a solid is an error.

use std::path::Path;

use super::boundary_weld::snap_near_boundary_vertices;
use super::nesting::{orient_by_nesting, Nesting};
use super::repair::{fill_holes, Filled};
use super::resolve::Soup;
use super::t_junction::split_t_junctions;
use super::topology::{analyse, find, orient_consistently, union, Topology};
use super::volume::{mass_properties, MassProperties};
use super::weld::{keep_indices, weld, WeldReport, NEAR_DUPLICATE_TOLERANCE};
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
    /// Pairs of shells that overlap without nesting (their overlap counts twice); empty once
    /// resolved.
    pub crossing_shells: Vec<(usize, usize)>,
    /// The surface was resolved into the solid it bounds (see `resolve`).
    pub resolved: bool,
    /// The surface was repaired (seams merged, T-junctions split, holes filled) or has
    /// non-manifold edges, so it may intersect itself and is checked.
    pub(crate) check_intersections: bool,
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
/// become the prepared mesh's, so a million-triangle file costs no second copy. Crossing shells,
/// and a repaired or non-manifold surface that intersects itself, are resolved into the solid
/// they bound ([`resolve`]); a clean closed mesh is never sent there.
pub fn prepare(raw: Mesh) -> Result<PreparedMesh, MeshError> {
    let surface = prepare_surface(raw)?;
    if !surface.crossing_shells.is_empty() {
        return resolve(surface);
    }
    if !surface.check_intersections {
        return Ok(surface);
    }
    match Soup::new(&surface.mesh) {
        Ok(soup) if soup.intersects_itself() => resolve_soup(surface, &soup),
        Ok(_) => Ok(surface),
        Err(reason) => {
            let mut surface = surface;
            surface
                .warnings
                .push(format!("could not check the repaired surface for self-intersections: {reason}"));
            Ok(surface)
        }
    }
}

/// The solid that `prepared`'s surface bounds, by winding number (see `resolve`), prepared
/// afresh: its volume is the union's, and the warnings say what was resolved. For a mesh whose
/// shells cross, or whose section at a plane shows that it intersects itself.
pub fn resolve(prepared: PreparedMesh) -> Result<PreparedMesh, MeshError> {
    let soup = Soup::new(&prepared.mesh).map_err(|reason| MeshError::Unresolvable { reason })?;
    resolve_soup(prepared, &soup)
}

fn resolve_soup(surface: PreparedMesh, soup: &Soup) -> Result<PreparedMesh, MeshError> {
    let what = if surface.crossing_shells.is_empty() {
        "the surface intersects itself".to_string()
    } else {
        let pairs: Vec<String> =
            surface.crossing_shells.iter().map(|(a, b)| format!("{}&{}", a + 1, b + 1)).collect();
        format!("{} cross each other", counted(&pairs, "the pair of shells", "pairs of shells"))
    };
    let solid = soup.solid().map_err(|reason| MeshError::Unresolvable { reason })?;
    // Shells of the rebuilt solid that still seem to cross only touch (the engine's union has no
    // overlap; rounding its vertices to f64 can make a touch look like a crossing): they are capped
    // together, see `solids`.
    let mut resolved = prepare_rebuilt(solid)?;
    let change = (resolved.mass.volume / surface.mass.volume - 1.0) * 100.0;
    let mut warnings: Vec<String> =
        surface.warnings.into_iter().filter(|w| !w.ends_with(COUNTED_TWICE)).collect();
    warnings.push(format!(
        "{what}: resolved into the solid the surface bounds (winding number, one union), {} triangles \
         instead of {}; its volume is {change:+.4} % from the surface's signed volume",
        resolved.mesh.triangles.len(),
        surface.mesh.triangles.len()
    ));
    // What preparing the rebuilt mesh itself reports (its own rounding) is not about the file.
    resolved.warnings = warnings;
    resolved.closed = surface.closed;
    resolved.repaired = true;
    resolved.resolved = true;
    Ok(resolved)
}

/// A solid as the robust engine rebuilds it, prepared: its vertices kept as the engine numbered
/// them (two bodies that touch keep theirs apart), its orientation trusted.
pub(crate) fn prepare_rebuilt(solid: Mesh) -> Result<PreparedMesh, MeshError> {
    prepare_welded(keep_indices(solid)?, true)
}

/// The largest share of a surface's area its holes may miss, each hole measured by its vector
/// area (`repair::Filled::hole_area`: a slit left by a seam that did not weld misses almost
/// nothing, however long). A CAD part or a scanned object with a few missing patches misses
/// about 1 % or less; the Utah teapot, which has no bottom, 23 %. A flat sheet or a cloth misses
/// as much as it has (100 %), an open bowl or a one-sided range scan about half of it or more:
/// none of these is a solid whose volume could be halved.
pub const MAX_INVENTED_SURFACE: f64 = 0.4;

/// The area of `mesh`'s triangles.
fn area(mesh: &Mesh) -> f64 {
    (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            (b - a).cross(&(c - a)).norm() / 2.0
        })
        .sum()
}

/// The end of the warning for crossing shells that are not resolved.
const COUNTED_TWICE: &str = "their overlap is counted twice in the volume";

/// Weld, clean, orient, close and nest: the surface as the file gives it, made consistent, with
/// crossing shells flagged but not resolved.
pub(crate) fn prepare_surface(raw: Mesh) -> Result<PreparedMesh, MeshError> {
    prepare_welded(weld(raw)?, false)
}

/// [`prepare_surface`] after the weld. A `rebuilt` solid (the robust engine's) keeps the
/// orientation its winding numbers gave it.
fn prepare_welded(welded: (Mesh, Topology, WeldReport), rebuilt: bool) -> Result<PreparedMesh, MeshError> {
    let mut warnings = Vec::new();
    let (mut mesh, mut topology, mut welded) = welded;
    if mesh.triangles.is_empty() {
        return Err(MeshError::AllDegenerate { dropped: welded.degenerate + welded.duplicate });
    }
    // Before any other repair: an exporter's rounding seams are no holes to fill.
    let snapped = if topology.is_closed() { 0 } else { snap_near_boundary_vertices(&mut mesh) };
    if snapped > 0 {
        let first = welded;
        (mesh, topology, welded) = weld(mesh)?;
        // The snapped vertices are reported as seams, not as coincident positions.
        welded.welded = first.welded + welded.welded.saturating_sub(snapped);
        welded.degenerate += first.degenerate;
        welded.duplicate += first.duplicate;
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
    if snapped > 0 {
        warnings.push(format!(
            "closed seams by merging {snapped} boundary vertices lying within {NEAR_DUPLICATE_TOLERANCE:e} of the size of another one (exporter rounding)"
        ));
    }

    let orientation = orient_consistently(&mut mesh, &topology);
    if orientation.non_orientable > 0 {
        return Err(MeshError::NonOrientable { shells: orientation.non_orientable });
    }
    let mut repaired = orientation.flipped > 0 || snapped > 0;
    let mut check_intersections = snapped > 0 || topology.non_manifold_edges > 0;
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
    // Seams closed by merging count as open: the file itself was not closed.
    let closed_as_loaded = closed && snapped == 0;
    if !closed {
        let inserted = split_t_junctions(&mut mesh);
        if inserted > 0 {
            repaired = true;
            check_intersections = true;
            warnings.push(format!(
                "split edges at {inserted} T-junctions (vertices lying on another face's edge)"
            ));
            topology = analyse(&mesh);
        }
    }
    let topology = if closed || topology.is_closed() {
        topology
    } else {
        let surface = area(&mesh);
        let Filled { lengths, hole_area } =
            fill_holes(&mut mesh).map_err(|reason| MeshError::HoleNotClosable { reason })?;
        let after = analyse(&mesh);
        if !after.is_closed() {
            return Err(MeshError::HoleNotClosable {
                reason: format!("{} edges are still open after filling", after.boundary_edges),
            });
        }
        let invented = hole_area / surface;
        // A NaN share (no area left) is refused too.
        if invented.is_nan() || invented > MAX_INVENTED_SURFACE {
            return Err(MeshError::NotASolid {
                boundary_edges: lengths.iter().sum(),
                loops: lengths.len(),
                invented_pct: invented * 100.0,
                limit_pct: MAX_INVENTED_SURFACE * 100.0,
            });
        }
        repaired = true;
        check_intersections = true;
        warnings.push(format!(
            "open mesh: filled {} holes (boundary loops of {} edges) that missed {:.2} % of the surface",
            lengths.len(),
            list(&lengths),
            invented * 100.0
        ));
        after
    };

    let nesting = orient_by_nesting(&mut mesh, &topology.shell_of, topology.shells, !rebuilt);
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
            "{} cross each other: {COUNTED_TWICE}",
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
    let solid_of_shell = solids(&nesting, topology.shells, rebuilt);
    Ok(PreparedMesh {
        mesh,
        shells: topology.shells,
        closed: closed_as_loaded,
        repaired,
        mass,
        warnings,
        crossing_shells: nesting.crossing,
        resolved: false,
        check_intersections,
        shell_of: topology.shell_of,
        solid_of_shell,
    })
}

/// The solid of each shell: a cavity belongs to the shell around it. In a `rebuilt` solid, shells
/// that still seem to cross only touch (rounding), and each such group is one solid, named by its
/// smallest, so that their section is capped as one; elsewhere crossing shells stay apart.
fn solids(nesting: &Nesting, shells: usize, rebuilt: bool) -> Vec<u32> {
    let solid = |s: usize| match (nesting.depth[s] % 2, nesting.parent[s]) {
        (1, Some(outer)) => outer as u32,
        _ => s as u32,
    };
    let mut parent: Vec<u32> = (0..shells as u32).collect();
    if rebuilt {
        for &(a, b) in &nesting.crossing {
            union(&mut parent, solid(a), solid(b));
        }
    }
    (0..shells).map(|s| find(&mut parent, solid(s))).collect()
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
            p.warnings
                .iter()
                .any(|w| w == "open mesh: filled 1 holes (boundary loops of 4 edges) that missed 20.00 % of the surface"),
            "{:?}",
            p.warnings
        );
    }

    /// Prepares `file` (under the crate root) and checks that its volume is the union that an
    /// independent boolean finds, and that the warning names the crossing shells as `pairs` begins.
    fn assert_resolved_into_the_union(file: &str, pairs: &str) {
        use manifold_rust::manifold::Manifold;
        let raw = read_mesh(&Path::new(env!("CARGO_MANIFEST_DIR")).join(file), DEFAULT_MAX_INPUT_MB).unwrap();
        let surface = prepare_surface(raw.clone()).unwrap();
        assert!(!surface.crossing_shells.is_empty());
        // Independent of the robust rebuild: Manifold's exact boolean (symbolic perturbation),
        // shell by shell.
        let union = (0..surface.shells as u32)
            .map(|s| {
                let triangles = (0..surface.mesh.triangles.len())
                    .filter(|&t| surface.shell_of[t] == s)
                    .map(|t| surface.mesh.triangles[t])
                    .collect();
                let shell = Mesh::new(surface.mesh.positions.clone(), triangles);
                let manifold = Manifold::from_mesh_gl64(&crate::mesh::resolve::mesh_gl(&shell));
                assert_eq!(manifold.status(), manifold_rust::types::Error::NoError, "{file}: shell {s}");
                manifold
            })
            .reduce(|a, b| a.union(&b))
            .unwrap();
        let prepared = prepare(raw).unwrap();
        assert!(prepared.resolved);
        assert!(prepared.mass.volume < surface.mass.volume, "{file}");
        assert_relative_eq!(prepared.mass.volume, union.volume(), max_relative = 1e-9);
        let warning = prepared.warnings.iter().find(|w| w.contains("resolved")).expect("a warning");
        assert!(warning.starts_with(pairs), "{warning}");
        assert!(prepared.warnings.iter().all(|w| !w.contains("counted twice")), "{:?}", prepared.warnings);
    }

    #[test]
    fn crossing_shells_are_resolved_into_the_union_an_independent_boolean_finds() {
        assert_resolved_into_the_union(
            "objects/teapot.obj",
            "2 pairs of shells (1&2 and 1&3) cross each other",
        );
        // pyvista's ant: 15 shells, legs through the body.
        assert_resolved_into_the_union("tests/fixtures/real/ant.ply", "7 pairs of shells (1&4, 1&5, 1&6");
    }

    #[test]
    fn a_clean_closed_mesh_is_not_resolved() {
        let p = prepare(cube()).unwrap();
        assert!(!p.resolved && !p.check_intersections);
    }

    #[test]
    fn a_sheet_or_an_open_bowl_is_not_a_solid() {
        let p = |x: f64, y: f64, z: f64| nalgebra::Point3::new(x, y, z);
        let sheet = Mesh::new(
            vec![p(0.0, 0.0, 0.0), p(1.0, 0.0, 0.0), p(1.0, 1.0, 0.0), p(0.0, 1.0, 0.0)],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        // An open hemisphere, a bowl: its hole misses π r² of its 2π r², half.
        let mut bowl = crate::generate::hostile::uv_sphere(nalgebra::Point3::origin(), 1.0, 64);
        bowl.triangles.retain(|t| t.iter().all(|&v| bowl.positions[v as usize].z <= 1e-12));
        for (mesh, invented) in [(sheet, 100.0), (bowl, 50.0)] {
            match prepare(mesh) {
                Err(MeshError::NotASolid { invented_pct, limit_pct, .. }) => {
                    assert_relative_eq!(invented_pct, invented, max_relative = 2e-3);
                    assert_eq!(limit_pct, 40.0);
                }
                other => panic!("expected NotASolid, got {other:?}"),
            }
        }
        let message =
            MeshError::NotASolid { boundary_edges: 4, loops: 1, invented_pct: 100.0, limit_pct: 40.0 }
                .to_string();
        assert!(
            message.starts_with("not a closed solid") && !message.contains("repair the mesh"),
            "{message}"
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
