//! One solid's section and its cap. The cap is the Delaunay triangulation of the loops
//! ([`cap`](super::cap)); when that fails because loops *touch*, the touch is made exact and the
//! section triangulated again.
//!
//! Loops touch where a solid touches itself: the bodies of a rebuilt union that meet along an
//! edge, closed shells that share a vertex. Where the plane crosses such a contact, the section
//! has two cut vertices a rounding apart, or one loop's vertex on another loop's edge. The
//! Delaunay cap cannot hold two points that close and reads the touch as a crossing. So:
//! - a vertex on another loop's edge splits that edge, and the triangles of both halves along it,
//!   at a copy of the vertex;
//! - vertices within a rounding of each other are triangulated as one point;
//! - the halves keep the vertices apart, as a closed 2-manifold must: each cap triangle's corner
//!   goes to the vertex whose material wedge (left of its outgoing loop edge) the triangle lies in.
//!
//! Clean sections never come here: the first triangulation succeeds.

use std::collections::{BTreeMap, HashMap};

use nalgebra::Vector2;

use super::cap::{bounds, triangulate_section, CapError, PlaneFrame};
use super::split::Split;
use crate::mesh::topology::{find, union};

/// Points of a section closer than this fraction of its extent touch: far above the rounding of
/// a cut point (an ulp, 1e-16 of the extent), far below any feature a file holds (float32
/// coordinates resolve 6e-8).
const TOUCH_TOLERANCE: f64 = 1e-12;

/// One solid's loop edges in the plane's 2D frame: `ids` are the split mesh's vertex ids (sorted),
/// `points` their projections and `edges` the directed loop edges as indices into both.
pub(crate) struct Section {
    pub ids: Vec<u32>,
    pub points: Vec<Vector2<f64>>,
    pub edges: Vec<[usize; 2]>,
    /// The larger side of the points' bounding box.
    extent: f64,
}

impl Section {
    pub(crate) fn new(edges: &[(u32, u32)], split: &Split, frame: &PlaneFrame) -> Self {
        let mut ids: Vec<u32> = edges.iter().flat_map(|&(a, b)| [a, b]).collect();
        ids.sort_unstable();
        ids.dedup();
        let local = |v: u32| ids.binary_search(&v).unwrap_or(0);
        let edges = edges.iter().map(|&(a, b)| [local(a), local(b)]).collect();
        let points = ids.iter().map(|&v| frame.project(&split.position(v))).collect();
        Self::from_parts(ids, points, edges)
    }

    fn from_parts(ids: Vec<u32>, points: Vec<Vector2<f64>>, edges: Vec<[usize; 2]>) -> Self {
        let (lo, hi) = bounds(&points);
        Self { ids, points, edges, extent: (hi - lo).max() }
    }

    /// The index of split vertex `v` in `ids`.
    pub(crate) fn local(&self, v: u32) -> usize {
        self.ids.binary_search(&v).unwrap_or(0)
    }

    /// Whether a loop of these points lies within one touching point: a sliver grazing the
    /// plane, capped (by a fan of no area) but no loop to cut.
    pub(crate) fn is_speck(&self, points: &[Vector2<f64>]) -> bool {
        let (lo, hi) = bounds(points);
        (hi - lo).max() <= TOUCH_TOLERANCE * self.extent
    }
}

/// The cap of one solid's section, as triangles (counter-clockwise in 2D) of `section`'s indices.
/// `edges` (split vertex ids) and `split` are changed only where loops touch (see the module).
/// A failure is the first triangulation's error.
pub(crate) fn cap_solid(
    split: &mut Split,
    edges: &mut Vec<(u32, u32)>,
    frame: &PlaneFrame,
) -> Result<(Section, Vec<[usize; 3]>), CapError> {
    let section = Section::new(edges, split, frame);
    match triangulate_section(&section.points, &section.edges) {
        Ok(triangles) => Ok((section, triangles)),
        Err(first @ (CapError::Crossing { .. } | CapError::CoincidentVertices { .. })) => {
            let tolerance = TOUCH_TOLERANCE * section.extent;
            let section = match split_touched_edges(split, edges, &section, tolerance) {
                0 => section,
                _ => Section::new(edges, split, frame),
            };
            match cap_touching(&section, tolerance) {
                Ok(triangles) => Ok((section, triangles)),
                Err(_) => Err(first),
            }
        }
        Err(e) => Err(e),
    }
}

/// Splits every loop edge that a vertex of the section (not its own ends) lies on, within
/// `tolerance`, at a copy of that vertex, in `edges` and in every triangle of both halves that has
/// the edge. Returns how many vertices were inserted.
fn split_touched_edges(
    split: &mut Split,
    edges: &mut Vec<(u32, u32)>,
    section: &Section,
    tolerance: f64,
) -> usize {
    let on_edge = vertices_on_edges(section, tolerance);
    if on_edge.is_empty() {
        return 0;
    }
    // Each split edge, as (lower id, higher id), and the copies along it from the lower end.
    let mut chains: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    let mut inserted = 0;
    // Last edge first, so that splicing an edge's pieces in leaves the indices still to come.
    for (edge, mut along) in on_edge {
        along.sort_by(|x, y| x.0.total_cmp(&y.0));
        let (a, b) = edges[edge];
        let mut copies: Vec<u32> = along
            .iter()
            .map(|&(_, point)| {
                let v = section.ids[point];
                split.add_vertex(split.position(v))
            })
            .collect();
        inserted += copies.len();
        let mut chain = vec![a];
        chain.extend(&copies);
        chain.push(b);
        edges.splice(edge..=edge, chain.windows(2).map(|w| (w[0], w[1])).collect::<Vec<_>>());
        if a > b {
            copies.reverse();
        }
        chains.insert((a.min(b), a.max(b)), copies);
    }
    for half in [&mut split.above, &mut split.below] {
        let mut out = Vec::with_capacity(half.len() + 2 * inserted);
        let mut work: Vec<[u32; 3]> = Vec::new();
        for &triangle in half.iter() {
            work.push(triangle);
            while let Some(t) = work.pop() {
                let split_edge = (0..3).find_map(|k| {
                    let (x, y) = (t[k], t[(k + 1) % 3]);
                    chains.get(&(x.min(y), x.max(y))).map(|copies| (k, copies))
                });
                let Some((k, copies)) = split_edge else {
                    out.push(t);
                    continue;
                };
                let (x, y, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let mut run = vec![x];
                if x < y {
                    run.extend(copies);
                } else {
                    run.extend(copies.iter().rev());
                }
                run.push(y);
                work.extend(run.windows(2).map(|w| [w[0], w[1], c]));
            }
        }
        *half = out;
    }
    inserted
}

/// For each loop edge that some section vertex lies on (within `tolerance` of the segment and
/// farther than that from both ends), the vertices as (parameter along the edge, index), keyed by
/// edge index, last edge first.
fn vertices_on_edges(section: &Section, tolerance: f64) -> Vec<(usize, Vec<(f64, usize)>)> {
    let points = &section.points;
    let grid = Grid::new(points);
    let mut found: Vec<(usize, Vec<(f64, usize)>)> = Vec::new();
    for (k, &[a, b]) in section.edges.iter().enumerate() {
        let (pa, pb) = (points[a], points[b]);
        let d = pb - pa;
        let length = d.norm();
        if length <= 2.0 * tolerance {
            continue;
        }
        let mut along = Vec::new();
        grid.visit(&pa.inf(&pb), &pb.sup(&pa), tolerance, |p| {
            if p == a || p == b {
                return;
            }
            let w = points[p] - pa;
            let t = w.dot(&d) / (length * length);
            let off_line = d.perp(&w).abs() / length;
            if off_line <= tolerance && t * length > tolerance && (1.0 - t) * length > tolerance {
                along.push((t, p));
            }
        });
        if !along.is_empty() {
            found.push((k, along));
        }
    }
    found.reverse();
    found
}

/// A uniform grid over the section's points, about one point per cell.
struct Grid {
    lo: Vector2<f64>,
    cell: f64,
    side: usize,
    cells: Vec<Vec<usize>>,
}

impl Grid {
    fn new(points: &[Vector2<f64>]) -> Self {
        let (lo, hi) = bounds(points);
        let side = ((points.len() as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let cell = ((hi - lo).max() / side as f64).max(f64::MIN_POSITIVE);
        let mut grid = Self { lo, cell, side, cells: vec![Vec::new(); side * side] };
        for (i, p) in points.iter().enumerate() {
            let (x, y) = grid.coordinates(p);
            grid.cells[y * side + x].push(i);
        }
        grid
    }

    fn coordinates(&self, p: &Vector2<f64>) -> (usize, usize) {
        let cell = |v: f64| (((v / self.cell).floor().max(0.0)) as usize).min(self.side - 1);
        (cell(p.x - self.lo.x), cell(p.y - self.lo.y))
    }

    /// Calls `f` with every point in the cells that the box `lo..hi`, grown by `margin`, covers.
    fn visit(&self, lo: &Vector2<f64>, hi: &Vector2<f64>, margin: f64, mut f: impl FnMut(usize)) {
        let (x0, y0) = self.coordinates(&lo.add_scalar(-margin));
        let (x1, y1) = self.coordinates(&hi.add_scalar(margin));
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.cells[y * self.side + x].iter().for_each(|&p| f(p));
            }
        }
    }
}

/// The cap of a section whose loops touch. Vertices within `tolerance` of each other are one
/// point of the triangulation, and a loop edge within one point is *collapsed*. At a point, each
/// edge in is paired with the edge out just clockwise of it: between them lies the material wedge
/// of one passage of a loop through the point. The triangles in that wedge take the vertex the
/// edge out leaves, and a fan of zero area from the edge in's start closes the collapsed edges
/// between the two. Collapsed edges left over form loops within one point (a sliver grazing the
/// plane), each closed by a fan of its own.
fn cap_touching(section: &Section, tolerance: f64) -> Result<Vec<[usize; 3]>, CapError> {
    let crossing = || CapError::Crossing { conflicts: 0 };
    let points = &section.points;
    let n = points.len();
    let cluster = touching_clusters(points, tolerance);
    let (collapsed, proper): (Vec<[usize; 2]>, Vec<[usize; 2]>) =
        section.edges.iter().partition(|&&[a, b]| cluster[a] == cluster[b]);

    // Points with a proper edge, numbered by their smallest vertex.
    let mut point_of = vec![usize::MAX; n];
    let mut cap_points = Vec::new();
    let mut members = vec![0usize; n];
    (0..n).for_each(|v| members[cluster[v]] += 1);
    let mut ends: Vec<usize> = proper.iter().flatten().copied().collect();
    ends.sort_unstable();
    ends.dedup();
    let mut only = Vec::new();
    for &v in &ends {
        if point_of[cluster[v]] == usize::MAX {
            point_of[cluster[v]] = cap_points.len();
            cap_points.push(points[v]);
            only.push(v);
        }
    }
    let point = |v: usize| point_of[cluster[v]];
    let cap_edges: Vec<[usize; 2]> = proper.iter().map(|&[a, b]| [point(a), point(b)]).collect();
    let mut directed = cap_edges.clone();
    directed.sort_unstable();
    if directed.windows(2).any(|w| w[0] == w[1]) {
        // Two loops along one stretch the same way: material over material, no touch.
        return Err(crossing());
    }

    // Around each point of several vertices: its proper edges by angle, as (angle, the vertex at
    // the point, the vertex at the other end, whether the edge leaves the point).
    let mut around: BTreeMap<usize, Vec<(f64, usize, usize, bool)>> = BTreeMap::new();
    for &[a, b] in &proper {
        for (at, other, out) in [(a, b, true), (b, a, false)] {
            if members[cluster[at]] > 1 {
                let d = cap_points[point(other)] - cap_points[point(at)];
                around.entry(point(at)).or_default().push((d.y.atan2(d.x), at, other, out));
            }
        }
    }
    let mut unused: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &[a, b] in &collapsed {
        unused.entry(a).or_default().push(b);
    }
    let mut triangles = Vec::new();
    for edges in around.values_mut() {
        // Where two loops run along one stretch both ways (bodies a rounding apart), the edge in
        // comes first, so each passage's wedge is bounded by its own edges.
        edges.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.3.cmp(&y.3)));
        for (k, &(_, into, from, out)) in edges.iter().enumerate() {
            if out {
                continue;
            }
            let (_, leaves, _, clockwise_out) = edges[(k + edges.len() - 1) % edges.len()];
            if !clockwise_out {
                return Err(crossing());
            }
            let path = collapsed_path(&mut unused, into, leaves).ok_or_else(crossing)?;
            triangles.extend(path.windows(2).map(|w| [from, w[0], w[1]]));
        }
    }
    // What is left: loops within one point.
    while let Some((&start, _)) = unused.iter().find(|(_, ends)| !ends.is_empty()) {
        let cycle = collapsed_path(&mut unused, start, start).ok_or_else(crossing)?;
        if cycle.len() < 4 {
            return Err(crossing());
        }
        triangles.extend((1..cycle.len() - 2).map(|k| [cycle[0], cycle[k], cycle[k + 1]]));
    }

    // Each corner at a point of several vertices goes to the vertex whose edge out bounds the
    // triangle's wedge clockwise.
    let corner = |p: usize, triangle: &[usize; 3]| -> Result<usize, CapError> {
        let Some(edges) = around.get(&p) else { return Ok(only[p]) };
        let centre = triangle.iter().map(|&q| cap_points[q]).sum::<Vector2<f64>>() / 3.0;
        let d = centre - cap_points[p];
        let angle = d.y.atan2(d.x);
        match edges.iter().rev().find(|e| e.0 < angle).or(edges.last()) {
            Some(&(_, leaves, _, true)) => Ok(leaves),
            _ => Err(crossing()),
        }
    };
    for t in &triangulate_section(&cap_points, &cap_edges)? {
        triangles.push([corner(t[0], t)?, corner(t[1], t)?, corner(t[2], t)?]);
    }
    Ok(triangles)
}

/// A path of unused collapsed edges from `from` to `to` (just `[from]` when they are one vertex,
/// unless asked for a loop, `from == to` with edges left at `from`), found breadth-first and
/// marked used; `None` if there is none.
fn collapsed_path(unused: &mut BTreeMap<usize, Vec<usize>>, from: usize, to: usize) -> Option<Vec<usize>> {
    if from == to && unused.get(&from).is_none_or(|ends| ends.is_empty()) {
        return Some(vec![from]);
    }
    // Each vertex reached, with the one it was reached from; `last` reaches `to`.
    let mut previous: BTreeMap<usize, usize> = BTreeMap::new();
    let mut queue = std::collections::VecDeque::from([from]);
    let mut last = None;
    'search: while let Some(v) = queue.pop_front() {
        for &w in unused.get(&v).into_iter().flatten() {
            if w == to {
                last = Some(v);
                break 'search;
            }
            if w != from && !previous.contains_key(&w) {
                previous.insert(w, v);
                queue.push_back(w);
            }
        }
    }
    let mut path = vec![to];
    let mut v = last?;
    while v != from {
        path.push(v);
        v = previous[&v];
    }
    path.push(from);
    path.reverse();
    for w in path.windows(2) {
        let ends = unused.get_mut(&w[0])?;
        let k = ends.iter().position(|&e| e == w[1])?;
        ends.remove(k);
    }
    Some(path)
}

/// Union-find roots of `points`: points within `tolerance` of each other are one.
fn touching_clusters(points: &[Vector2<f64>], tolerance: f64) -> Vec<usize> {
    let mut parent: Vec<u32> = (0..points.len() as u32).collect();
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| points[i].x.total_cmp(&points[j].x));
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if points[j].x - points[i].x > tolerance {
                break;
            }
            if (points[j] - points[i]).norm() <= tolerance {
                union(&mut parent, i as u32, j as u32);
            }
        }
    }
    (0..points.len() as u32).map(|v| find(&mut parent, v) as usize).collect()
}

#[cfg(test)]
mod tests {
    use super::super::cap::triangle_area;
    use super::super::open_edges;
    use super::*;

    /// A section of counter-clockwise loops given as their corners; ids are the indices.
    fn section(loops: &[&[[f64; 2]]]) -> Section {
        let mut points = Vec::new();
        let mut edges = Vec::new();
        for corners in loops {
            let start = points.len();
            points.extend(corners.iter().map(|&[x, y]| Vector2::new(x, y)));
            edges.extend((0..corners.len()).map(|k| [start + k, start + (k + 1) % corners.len()]));
        }
        Section::from_parts((0..points.len() as u32).collect(), points, edges)
    }

    /// The cap's area, after checking that it closes every loop edge.
    fn closed_area(section: &Section) -> f64 {
        let triangles = cap_touching(section, 1e-12).unwrap();
        assert_eq!(open_edges(&triangles, &section.edges), 0, "{triangles:?}");
        let p = &section.points;
        triangles.iter().map(|t| triangle_area(&p[t[0]], &p[t[1]], &p[t[2]])).sum()
    }

    fn square(x: f64, y: f64) -> [[f64; 2]; 4] {
        [[x, y], [x + 1.0, y], [x + 1.0, y + 1.0], [x, y + 1.0]]
    }

    #[test]
    fn squares_touching_at_a_corner_get_one_cap_that_closes_both() {
        let s = section(&[&square(0.0, 0.0), &square(1.0, 1.0)]);
        // Two vertices on one point: the Delaunay cap alone refuses it.
        assert!(triangulate_section(&s.points, &s.edges).is_err());
        assert!((closed_area(&s) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn a_side_two_loops_run_both_ways_a_rounding_apart_is_capped_on_both_sides() {
        let x = f64::from_bits(1.0f64.to_bits() + 1);
        let b = [[x, 0.0], [2.0, 0.0], [2.0, 1.0], [x, 1.0]];
        let s = section(&[&square(0.0, 0.0), &b]);
        assert!((closed_area(&s) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn a_corner_made_of_tiny_edges_and_a_speck_of_a_loop_are_closed_by_fans() {
        // The first square's corner at (1, 1) is three vertices a few ulps apart, joined by
        // collapsed edges, where the second square touches; far off lies a loop of no size.
        let e = 4e-16;
        let a = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0 - e], [1.0 + e, 1.0 - e], [1.0, 1.0], [0.0, 1.0]];
        let speck = [[5.0, 5.0], [5.0 + e, 5.0], [5.0, 5.0 + e]];
        let s = section(&[&a, &square(1.0, 1.0), &speck]);
        assert!((closed_area(&s) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn loops_that_really_cross_are_still_refused() {
        let s = section(&[&square(0.0, 0.0), &square(0.5, 0.5)]);
        assert!(cap_touching(&s, 1e-12).is_err());
    }
}
