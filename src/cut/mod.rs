//! The cut: split a closed mesh by the halving plane into two *closed* halves. The crossed
//! triangles are split ([`split`]), the cut edges of each solid are chained into loops and the
//! region inside them is triangulated into a cap ([`cap`]) that closes both halves, facing out of
//! each. Because the caps use exactly the cut vertices, `V_above + V_below = V` to rounding, and
//! RE_V is measured on the halves themselves.

pub(crate) mod cap;
mod section;
pub(crate) mod split;

use std::collections::BTreeMap;
use std::fmt;

use nalgebra::{Point3, Vector2, Vector3};
use serde::Serialize;
use thiserror::Error;

use crate::mesh::topology::chain_loops;
use crate::mesh::volume::{bounding_box, signed_volume_about};
use crate::mesh::{Frame, Mesh, PreparedMesh};
use crate::plane::Plane;
use cap::{triangle_area, CapError, PlaneFrame};
use section::cap_solid;
use split::{split_mesh, Split};

/// Vertices closer to the plane than this fraction of the bounding-box diagonal count as on it.
/// A cut point nearer than that to a vertex would only make a sliver triangle; a larger value
/// would let visible geometry sit on the plane. Choose it above the rounding of the file's
/// coordinates (1e-12 suits f64 meshes up to ~10⁴ units across).
pub const DEFAULT_ON_PLANE_EPSILON: f64 = 1e-12;

/// What a cut loop is to the needle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LoopKind {
    /// The outer boundary of a region of the section.
    Outer,
    /// The boundary of a hole in a region.
    Hole,
    /// A loop that lies inside another solid's material (overlapping shells): unreachable.
    Inside,
}

impl fmt::Display for LoopKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Outer => "outer",
            Self::Hole => "hole",
            Self::Inside => "inside",
        })
    }
}

/// A closed loop of the cut, first point not repeated, counter-clockwise seen from the `+n` side
/// (clockwise seen along the normal, the thesis' order). For `Outer` loops the material is on the
/// left of travel, for `Hole` loops on the right. Starts at its point of least plane coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct CutLoop {
    /// Outer boundary, hole, or inside other material.
    pub kind: LoopKind,
    /// The solid (outer shell with its cavities) this loop bounds.
    pub solid: u32,
    /// The loop's points, file coordinates (robot frame once placed).
    pub points: Vec<Point3<f64>>,
}

/// Two closed halves and their section.
#[derive(Debug, Clone)]
pub struct CutResult {
    /// The part with `n·x ≥ d`, closed by its cap.
    pub above: Mesh,
    /// The part with `n·x ≤ d`, closed by its cap.
    pub below: Mesh,
    /// The section's loops, ordered.
    pub loops: Vec<CutLoop>,
    /// Volume of `above`, file units³.
    pub volume_above: f64,
    /// Volume of `below`, file units³.
    pub volume_below: f64,
    /// Triangles of one cap (both halves get the same, mirrored); they are the last this many
    /// triangles of each half, which is how the scene export gives the cut face its own material.
    pub cap_triangles: usize,
    /// Area of one cap, file units².
    pub cap_area: f64,
    /// Area enclosed by the loops (shoelace), computed without the caps.
    pub section_area: f64,
}

impl CutResult {
    /// The cut of unit coordinates in file units. The volumes are a part of the object's, which
    /// the caller has found f64 can hold ([`PreparedMesh::to_file`]).
    pub fn to_file(&mut self, frame: &Frame) {
        if frame.is_identity() {
            return;
        }
        frame.mesh_to_file(&mut self.above);
        frame.mesh_to_file(&mut self.below);
        for l in &mut self.loops {
            l.points.iter_mut().for_each(|p| *p = frame.to_file(p));
        }
        (self.volume_above, self.volume_below) =
            (frame.volume(self.volume_above), frame.volume(self.volume_below));
        (self.cap_area, self.section_area) = (frame.area(self.cap_area), frame.area(self.section_area));
    }
}

/// Why a plane gives no closed cut. The fields are the numbers the message quotes.
#[derive(Debug, Clone, PartialEq, Error)]
#[allow(missing_docs)] // Each field is named in its variant's message.
pub enum CutError {
    /// Every triangle lies on one side.
    #[error("the plane {plane} leaves the {side} side empty; give a plane that crosses the object")]
    OneSideEmpty { side: &'static str, plane: String },
    #[error(
        "the section of solid {solid} in the plane {plane} has loops that cross each other ({conflicts} \
         conflicting edges): the shell intersects itself; repair the mesh"
    )]
    /// The section's loops cross: the shell intersects itself.
    SelfIntersecting { solid: u32, plane: String, conflicts: usize },
    /// Distinct cut vertices fall on one point.
    #[error("the section of solid {solid} in the plane {plane} has {vertices} cut vertices on only {distinct} distinct points")]
    CoincidentVertices { solid: u32, plane: String, vertices: usize, distinct: usize },
    /// The cap leaves edges of the loops open.
    #[error("the cap of solid {solid} does not close the cut ({open} open edges); the section is not a set of simple loops")]
    CapNotClosed { solid: u32, open: usize },
    /// The triangulation library refused the section.
    #[error("the section cannot be triangulated: {0}")]
    Triangulation(String),
}

fn plane_text(plane: &Plane) -> String {
    let n = plane.normal;
    format!("{:.6}x + {:.6}y + {:.6}z = {:.6}", n.x, n.y, n.z, plane.offset)
}

/// Cuts a prepared (closed, oriented) mesh by `plane`.
pub fn cut_mesh(prepared: &PreparedMesh, plane: &Plane, epsilon_rel: f64) -> Result<CutResult, CutError> {
    let mesh = &prepared.mesh;
    let (lo, hi) = bounding_box(&mesh.positions);
    let mut split = split_mesh(mesh, plane, epsilon_rel * (hi - lo).norm());
    for (side, triangles) in [("above", &split.above), ("below", &split.below)] {
        if triangles.is_empty() {
            return Err(CutError::OneSideEmpty { side, plane: plane_text(plane) });
        }
    }
    let solid_of = |src: u32| prepared.solid_of_shell[prepared.shell_of[src as usize] as usize];

    // The above half's open edges: its edges in the plane that no other above triangle cancels.
    let mut in_plane: BTreeMap<(u32, u32, u32), i32> = BTreeMap::new();
    for &(src, [a, b]) in &split.above_in_plane {
        let key = (solid_of(src), a.min(b), a.max(b));
        *in_plane.entry(key).or_default() += if a < b { 1 } else { -1 };
    }
    let mut boundary: BTreeMap<u32, Vec<(u32, u32)>> = BTreeMap::new();
    for ((solid, a, b), net) in in_plane {
        let edge = if net > 0 { (a, b) } else { (b, a) };
        for _ in 0..net.abs() {
            boundary.entry(solid).or_default().push(edge);
        }
    }

    let origin =
        Point3::from(prepared.mass.centroid - plane.normal * plane.distance(&prepared.mass.centroid));
    let frame = PlaneFrame::new(origin, &plane.normal);
    let mut cap: Vec<[u32; 3]> = Vec::new();
    let mut cap_area = 0.0;
    let mut loops_2d: Vec<(u32, Vec<u32>, f64)> = Vec::new();
    for (&solid, edges) in boundary.iter_mut() {
        let (section, triangles) = cap_solid(&mut split, edges, &frame).map_err(|e| match e {
            CapError::Crossing { conflicts } => {
                CutError::SelfIntersecting { solid, plane: plane_text(plane), conflicts }
            }
            CapError::CoincidentVertices { vertices, distinct } => {
                CutError::CoincidentVertices { solid, plane: plane_text(plane), vertices, distinct }
            }
            CapError::Coordinates(message) => CutError::Triangulation(message),
        })?;
        let open = open_edges(&triangles, &section.edges);
        if open > 0 {
            return Err(CutError::CapNotClosed { solid, open });
        }
        let points = &section.points;
        for [a, b, c] in &triangles {
            cap_area += triangle_area(&points[*a], &points[*b], &points[*c]);
            cap.push([section.ids[*a], section.ids[*b], section.ids[*c]]);
        }
        let p2 = |v: u32| points[section.local(v)];
        for lp in chain_loops_leftmost(edges, &p2).map_err(CutError::Triangulation)? {
            let corners: Vec<Vector2<f64>> = lp.iter().map(|&v| p2(v)).collect();
            if !section.is_speck(&corners) {
                loops_2d.push((solid, lp, signed_area(&corners)));
            }
        }
    }

    let section_area = loops_2d.iter().map(|(_, _, a)| a).sum::<f64>();
    let loops = classify_loops(&loops_2d, &boundary, &split, &frame);

    // CDT triangles are counter-clockwise seen from +n: they face up, out of the lower half.
    let mut above = std::mem::take(&mut split.above);
    let mut below = std::mem::take(&mut split.below);
    above.extend(cap.iter().map(|&[a, b, c]| [a, c, b]));
    below.extend(cap.iter().copied());
    let (above, below) = (split.gather(above), split.gather(below));
    let reference = prepared.mass.centroid;
    let (volume_above, volume_below) =
        (signed_volume_about(&above, &reference), signed_volume_about(&below, &reference));
    Ok(CutResult {
        above,
        below,
        loops,
        volume_above,
        volume_below,
        cap_triangles: cap.len(),
        cap_area,
        section_area,
    })
}

/// Chains directed loop edges into closed loops. Where loops touch at a vertex, the edge that
/// turns most to the left is taken, so each loop traces one region's boundary and stays simple.
fn chain_loops_leftmost(
    edges: &[(u32, u32)],
    p2: &impl Fn(u32) -> Vector2<f64>,
) -> Result<Vec<Vec<u32>>, String> {
    chain_loops(edges.to_vec(), |previous, at, ends| {
        if ends.len() == 1 {
            return 0;
        }
        let incoming = p2(at) - p2(previous);
        let turn = |end: u32| {
            let out = p2(end) - p2(at);
            incoming.perp(&out).atan2(incoming.dot(&out))
        };
        // The first of equal turns, so ties go to the smaller end vertex.
        (0..ends.len()).fold(0, |best, k| if turn(ends[k]) > turn(ends[best]) { k } else { best })
    })
    .map_err(|e| format!("cut loops: {e}"))
}

/// Directed edges of the counter-clockwise cap triangles that are not cancelled inside the cap
/// must be exactly the loop edges; returns how many edges break that.
fn open_edges(triangles: &[[usize; 3]], loop_edges: &[[usize; 2]]) -> usize {
    // Sorted rather than a map: the cone's section has 10⁵ edges, and this runs on every cut.
    let mut signed: Vec<(usize, usize, i32)> = Vec::with_capacity(3 * triangles.len() + loop_edges.len());
    let mut add = |a: usize, b: usize, w: i32| signed.push(if a < b { (a, b, w) } else { (b, a, -w) });
    for t in triangles {
        for k in 0..3 {
            add(t[k], t[(k + 1) % 3], 1);
        }
    }
    for &[a, b] in loop_edges {
        add(a, b, -1);
    }
    // In parallel only where it pays for handing work to other threads.
    if signed.len() > 1 << 16 {
        rayon::slice::ParallelSliceMut::par_sort_unstable(&mut signed[..]);
    } else {
        signed.sort_unstable();
    }
    signed
        .chunk_by(|x, y| (x.0, x.1) == (y.0, y.1))
        .filter(|g| g.iter().map(|e| e.2).sum::<i32>() != 0)
        .count()
}

/// Signed area of a closed polygon about unit `n` (positive: counter-clockwise seen from `+n`),
/// by a fan from its first point; the closing point may be repeated or not.
pub(crate) fn signed_area_about(points: &[Point3<f64>], n: &Vector3<f64>) -> f64 {
    let Some(o) = points.first() else { return 0.0 };
    let mut sum = Vector3::zeros();
    for w in points.windows(2).skip(1) {
        sum += (w[0] - o).cross(&(w[1] - o));
    }
    sum.dot(n) / 2.0
}

/// Signed area of a polygon in plane coordinates (shoelace).
fn signed_area(points: &[Vector2<f64>]) -> f64 {
    let n = points.len();
    (0..n).map(|i| points[i].perp(&points[(i + 1) % n])).sum::<f64>() / 2.0
}

/// Marks loops outer or hole by their orientation, inside if most of their points lie within the
/// section of another solid, turns holes to run counter-clockwise too, and starts each loop at its
/// point of least (u, v).
fn classify_loops(
    loops: &[(u32, Vec<u32>, f64)],
    boundary: &BTreeMap<u32, Vec<(u32, u32)>>,
    split: &Split,
    frame: &PlaneFrame,
) -> Vec<CutLoop> {
    let p2 = |v: u32| frame.project(&split.position(v));
    let mut out = Vec::with_capacity(loops.len());
    for (solid, lp, area) in loops {
        let others = boundary.iter().filter(|(s, _)| *s != solid);
        let inside_other = others.into_iter().any(|(_, edges)| {
            let inside = lp.iter().filter(|&&v| point_in_edges(&p2(v), edges, &p2)).count();
            2 * inside > lp.len()
        });
        let kind = if inside_other {
            LoopKind::Inside
        } else if *area > 0.0 {
            LoopKind::Outer
        } else {
            LoopKind::Hole
        };
        let mut ordered: Vec<u32> = lp.clone();
        if *area < 0.0 {
            ordered.reverse();
        }
        let start = (0..ordered.len())
            .min_by(|&i, &j| {
                let (a, b) = (p2(ordered[i]), p2(ordered[j]));
                a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y))
            })
            .unwrap_or(0);
        ordered.rotate_left(start);
        out.push(CutLoop {
            kind,
            solid: *solid,
            points: ordered.iter().map(|&v| split.position(v)).collect(),
        });
    }
    out
}

/// Even–odd test of `p` against a set of closed loops given as edges (ray toward +u).
fn point_in_edges(p: &Vector2<f64>, edges: &[(u32, u32)], p2: &impl Fn(u32) -> Vector2<f64>) -> bool {
    let mut inside = false;
    for &(a, b) in edges {
        let (a, b) = (p2(a), p2(b));
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if x > p.x {
                inside = !inside;
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests;
