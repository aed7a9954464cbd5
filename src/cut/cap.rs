//! Caps: the triangulation of the section's region inside the cut loops. All loops of one solid
//! (an outer shell with its cavities) are triangulated at once as a constrained Delaunay
//! triangulation (`spade`), and the faces inside the material are kept by even–odd parity: a walk
//! from the outside flips parity at every loop edge, so outer boundaries, holes and islands in
//! holes all come out right. Every cut vertex is a CDT vertex, so no vertex is moved or dropped.
//! The thesis' centre fan is only right for convex loops.

use nalgebra::{Point3, Vector2, Vector3};
use spade::{ConstrainedDelaunayTriangulation, HasPosition, Point2, Triangulation};

/// A cut vertex in the plane's 2D frame, with its index in the split mesh.
#[derive(Debug, Clone, Copy)]
struct CapVertex {
    position: Point2<f64>,
}

impl HasPosition for CapVertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// An orthonormal frame of the plane: `u × v = n`, so counter-clockwise in (u, v) is
/// counter-clockwise seen from the `+n` side.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlaneFrame {
    pub origin: Point3<f64>,
    pub u: Vector3<f64>,
    pub v: Vector3<f64>,
}

impl PlaneFrame {
    pub(crate) fn new(origin: Point3<f64>, n: &Vector3<f64>) -> Self {
        let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let u = n.cross(&helper).normalize();
        let v = n.cross(&u);
        Self { origin, u, v }
    }

    pub(crate) fn project(&self, p: &Point3<f64>) -> Vector2<f64> {
        let d = p - self.origin;
        Vector2::new(d.dot(&self.u), d.dot(&self.v))
    }
}

/// Why a section could not be capped.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CapError {
    /// Loop edges of one solid cross each other.
    Crossing { conflicts: usize },
    /// Two distinct cut vertices fall on the same point of the plane.
    CoincidentVertices { vertices: usize, distinct: usize },
    /// spade refused a coordinate.
    Coordinates(String),
}

/// Points closer than this fraction of the section's extent to the segment between two other loop
/// points count as on it: far above the rounding of cut points on one flat face (a few ulps), far
/// below any feature (the cut itself treats 1e-12 of the object's size as on the plane).
const STRAIGHT_TOLERANCE: f64 = 1e-12;

/// Straight runs with fewer inner points than this stay separate edges: spade handles them in
/// about linear time, and the caps of ordinary meshes stay the Delaunay ones.
const MIN_RUN_POINTS: usize = 32;

/// A single convex loop of at least this many points is triangulated as a zigzag strip: spade's
/// Delaunay triangulation of points dense on a convex curve grows faster than linearly (12 s for
/// the 10⁶ points of a 2M-triangle cone's section). Smaller sections keep their Delaunay caps.
const CONVEX_LOOP_POINTS: usize = 10_000;

/// Triangulates the region bounded by the directed `edges` (indices into `points`, 2D), keeping the
/// faces inside by even–odd parity. Triangles are counter-clockwise in 2D, as indices into `points`.
///
/// Straight runs of a loop (where the plane crosses a flat face, such as a cone's base fan, all
/// its cut points lie on one line) are triangulated as their end points and then fanned back in:
/// spade's triangulation of n nearly collinear points takes O(n²) flips (a 200k-triangle cone
/// took seconds), the fan O(n). Every cut point is still a cap vertex; a fan that would not be
/// counter-clockwise exactly, or a shortened section spade refuses, falls back to triangulating
/// every point, which also gives the errors their numbers.
pub(crate) fn triangulate_section(
    points: &[Vector2<f64>],
    edges: &[[usize; 2]],
) -> Result<Vec<[usize; 3]>, CapError> {
    let runs = straight_runs(points, edges);
    let shortened = runs.len() < edges.len();
    if shortened || points.len() >= CONVEX_LOOP_POINTS {
        if let Some(triangles) = triangulate_shortened(points, &runs) {
            return Ok(triangles);
        }
    }
    triangulate_all(points, edges)
}

/// A loop edge `from → to` of the shortened section and the points `between` them, in order, that
/// it stands for.
#[derive(Debug)]
struct Run {
    from: usize,
    to: usize,
    between: Vec<usize>,
}

/// The loop edges as runs: each chain of points with one edge in and one out is split, from its
/// first point, into the longest pieces whose inner points all lie within the tolerance of the
/// segment between the piece's ends and move away from its start. Points where loops meet (more
/// edges) end chains; a loop without one starts at its smallest point.
fn straight_runs(points: &[Vector2<f64>], edges: &[[usize; 2]]) -> Vec<Run> {
    let n = points.len();
    let (mut ins, mut outs) = (vec![0u32; n], vec![0u32; n]);
    let mut next = vec![usize::MAX; n];
    for &[a, b] in edges {
        outs[a] += 1;
        ins[b] += 1;
        next[a] = b;
    }
    let simple = |v: usize| ins[v] == 1 && outs[v] == 1;
    let (lo, hi) = bounds(points);
    let tolerance = STRAIGHT_TOLERANCE * (hi - lo).max();
    let mut runs = Vec::with_capacity(edges.len());
    let mut visited = vec![false; n];
    let mut chain = Vec::new();
    let mut follow = |visited: &mut [bool], from: usize, mut at: usize, runs: &mut Vec<Run>| {
        chain.clear();
        chain.push(from);
        while simple(at) && !visited[at] {
            visited[at] = true;
            chain.push(at);
            at = next[at];
        }
        chain.push(at);
        split_chain(points, &chain, tolerance, runs);
    };
    // Chains from the points where loops meet, then the loops of simple points only.
    for &[a, b] in edges.iter().filter(|&&[a, _]| !simple(a)) {
        follow(&mut visited, a, b, &mut runs);
    }
    // Such a loop starts at its sharpest corner, so that no straight run is cut in two there.
    let mut members = Vec::new();
    for v in 0..n {
        if simple(v) && !visited[v] {
            members.clear();
            let mut at = v;
            loop {
                members.push(at);
                at = next[at];
                if at == v || members.len() > n {
                    break;
                }
            }
            let sharpness = |k: usize| {
                let m = members.len();
                let (a, b, c) =
                    (points[members[(k + m - 1) % m]], points[members[k]], points[members[(k + 1) % m]]);
                let (u, w) = (b - a, c - b);
                (u.perp(&w) / (u.norm() * w.norm())).abs()
            };
            let corner =
                (0..members.len()).fold(0, |best, k| if sharpness(k) > sharpness(best) { k } else { best });
            let start = members[corner];
            visited[start] = true;
            follow(&mut visited, start, next[start], &mut runs);
        }
    }
    runs
}

/// Splits the chain `points[chain[0]] → … → points[chain[last]]` into runs: from each run's start
/// `a`, the next points are taken while each is farther from `a` than the last, and the line from
/// `a` to it passes within `tolerance` of every point before it (kept as a wedge of directions,
/// so the chain is split in one pass).
fn split_chain(points: &[Vector2<f64>], chain: &[usize], tolerance: f64, runs: &mut Vec<Run>) {
    let mut k = 0;
    while k + 1 < chain.len() {
        let a = points[chain[k]];
        let reference = points[chain[k + 1]] - a;
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let (mut end, mut last_r) = (k + 1, 0.0);
        for (j, &v) in chain.iter().enumerate().skip(k + 1) {
            let d = points[v] - a;
            let r = d.norm();
            let angle = reference.perp(&d).atan2(reference.dot(&d));
            if !(r > last_r && angle >= lo && angle <= hi) {
                break;
            }
            end = j;
            let half = (tolerance / r).min(1.0).asin();
            (lo, hi) = (lo.max(angle - half), hi.min(angle + half));
            last_r = r;
        }
        if end - k > MIN_RUN_POINTS {
            runs.push(Run { from: chain[k], to: chain[end], between: chain[k + 1..end].to_vec() });
        } else {
            runs.extend(chain[k..=end].windows(2).map(|e| Run { from: e[0], to: e[1], between: Vec::new() }));
        }
        k = end;
    }
}

/// The section triangulated with each run as one edge, then each run's points fanned into the
/// cap triangle on it; `None` when spade refuses the shortened section or a fan would not be
/// counter-clockwise (the caller then triangulates every point).
fn triangulate_shortened(points: &[Vector2<f64>], runs: &[Run]) -> Option<Vec<[usize; 3]>> {
    let mut local = vec![usize::MAX; points.len()];
    let mut kept: Vec<usize> = Vec::new();
    for run in runs {
        for v in [run.from, run.to] {
            if local[v] == usize::MAX {
                local[v] = kept.len();
                kept.push(v);
            }
        }
    }
    let kept_points: Vec<Vector2<f64>> = kept.iter().map(|&v| points[v]).collect();
    let kept_edges: Vec<[usize; 2]> = runs.iter().map(|r| [local[r.from], local[r.to]]).collect();
    let shortened = runs.iter().any(|r| !r.between.is_empty());
    let triangles = match convex_strip(&kept_points, &kept_edges) {
        Some(strip) => strip,
        None if shortened => triangulate_all(&kept_points, &kept_edges).ok()?,
        // Nothing shortened and not convex: the caller triangulates the points as given.
        None => return None,
    };
    // The runs with inner points, by their end points (in `points`' numbering).
    let mut fans: rustc_hash::FxHashMap<(usize, usize), usize> = rustc_hash::FxHashMap::default();
    for (i, run) in runs.iter().enumerate().filter(|(_, r)| !r.between.is_empty()) {
        if fans.insert((run.from.min(run.to), run.from.max(run.to)), i).is_some() {
            return None;
        }
    }
    let mut used = vec![false; runs.len()];
    let mut out = Vec::with_capacity(points.len() * 2);
    for t in triangles {
        let t = t.map(|k| kept[k]);
        // The points on each side of `t`, in the side's direction.
        let side = |from: usize, to: usize, used: &mut Vec<bool>| -> Option<Vec<usize>> {
            let &i = fans.get(&(from.min(to), from.max(to)))?;
            used[i] = true;
            let mut between = runs[i].between.clone();
            if runs[i].from != from {
                between.reverse();
            }
            Some(between)
        };
        let sides: [Vec<usize>; 3] =
            std::array::from_fn(|k| side(t[k], t[(k + 1) % 3], &mut used).unwrap_or_default());
        fill(points, t, sides, &mut out)?;
    }
    let all_used = runs.iter().zip(&used).all(|(run, &u)| u || run.between.is_empty());
    all_used.then_some(out)
}

/// When `edges` form one loop of at least [`CONVEX_LOOP_POINTS`] points that turns left at every
/// point (exactly, after reversing a clockwise loop) and once around, its triangulation as a strip
/// that zigzags between the two ends of the loop: each triangle's sides are sides or diagonals of
/// the convex polygon.
fn convex_strip(points: &[Vector2<f64>], edges: &[[usize; 2]]) -> Option<Vec<[usize; 3]>> {
    let m = points.len();
    if m < CONVEX_LOOP_POINTS || edges.len() != m {
        return None;
    }
    let mut next = vec![usize::MAX; m];
    for &[a, b] in edges {
        if next[a] != usize::MAX {
            return None;
        }
        next[a] = b;
    }
    let mut order = Vec::with_capacity(m);
    let mut at = 0;
    for _ in 0..m {
        order.push(at);
        at = next[at];
        if at == usize::MAX {
            return None;
        }
    }
    if at != 0 || order.iter().skip(1).any(|&v| v == 0) {
        return None;
    }
    let c = |i: usize| robust::Coord { x: points[i].x, y: points[i].y };
    let turn = |k: usize| robust::orient2d(c(order[k]), c(order[(k + 1) % m]), c(order[(k + 2) % m]));
    let first = turn(0);
    if first == 0.0 || (1..m).any(|k| turn(k) * first <= 0.0) {
        return None;
    }
    if first < 0.0 {
        order.reverse();
    }
    // Once around: the exterior angles sum to 2π (all left turns could wind twice).
    let total: f64 = (0..m)
        .map(|k| {
            let (a, b, d) = (points[order[k]], points[order[(k + 1) % m]], points[order[(k + 2) % m]]);
            let (u, w) = (b - a, d - b);
            u.perp(&w).atan2(u.dot(&w))
        })
        .sum();
    if (total - std::f64::consts::TAU).abs() > 1.0 {
        return None;
    }
    let (mut left, mut right) = (0, m - 1);
    let mut triangles = Vec::with_capacity(m - 2);
    while right - left >= 2 {
        if triangles.len() % 2 == 0 {
            triangles.push([order[left], order[left + 1], order[right]]);
            left += 1;
        } else {
            triangles.push([order[left], order[right - 1], order[right]]);
            right -= 1;
        }
    }
    Some(triangles)
}

/// Triangles of the counter-clockwise triangle `t` whose sides carry the points `sides` (side `k`
/// runs from `t[k]` to `t[k + 1]`): fanned from the corner opposite a side with points, and the
/// fan's first and last triangles filled again for the two other sides. `None` if a triangle
/// would not be exactly counter-clockwise.
fn fill(
    points: &[Vector2<f64>],
    t: [usize; 3],
    mut sides: [Vec<usize>; 3],
    out: &mut Vec<[usize; 3]>,
) -> Option<()> {
    let Some(k) = (0..3).find(|&k| !sides[k].is_empty()) else {
        let c = |i: usize| robust::Coord { x: points[i].x, y: points[i].y };
        return (robust::orient2d(c(t[0]), c(t[1]), c(t[2])) > 0.0).then(|| out.push(t));
    };
    // Turned so that the side with points runs from x to y.
    let (x, y, z) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
    let along = std::mem::take(&mut sides[k]);
    let (mut yz, mut zx) =
        (Some(std::mem::take(&mut sides[(k + 1) % 3])), Some(std::mem::take(&mut sides[(k + 2) % 3])));
    let polyline: Vec<usize> = std::iter::once(x).chain(along).chain(std::iter::once(y)).collect();
    let last = polyline.len() - 2;
    for (i, pair) in polyline.windows(2).enumerate() {
        let to_z = if i == last { yz.take().unwrap_or_default() } else { Vec::new() };
        let from_z = if i == 0 { zx.take().unwrap_or_default() } else { Vec::new() };
        fill(points, [pair[0], pair[1], z], [Vec::new(), to_z, from_z], out)?;
    }
    Some(())
}

/// Triangulates every point of the section at once (spade's constrained Delaunay bulk load).
fn triangulate_all(points: &[Vector2<f64>], edges: &[[usize; 2]]) -> Result<Vec<[usize; 3]>, CapError> {
    let vertices: Vec<CapVertex> =
        points.iter().map(|p| CapVertex { position: Point2::new(p.x, p.y) }).collect();
    // An edge the loops run both ways (where two bodies lie a rounding apart) is one constraint
    // that does not flip parity: material lies on both sides.
    let mut undirected: Vec<[usize; 2]> = edges.iter().map(|&[a, b]| [a.min(b), a.max(b)]).collect();
    undirected.sort_unstable();
    // Every copy of each edge, kept only when some edge repeats.
    let mut copies = Vec::new();
    if undirected.windows(2).any(|w| w[0] == w[1]) {
        copies.clone_from(&undirected);
        undirected.dedup();
    }
    let both_ways = |a: usize, b: usize| {
        let key = [a.min(b), a.max(b)];
        let count = copies.partition_point(|e| *e <= key) - copies.partition_point(|e| *e < key);
        count % 2 == 0
    };
    let mut conflicts = 0;
    let cdt = ConstrainedDelaunayTriangulation::<CapVertex>::try_bulk_load_cdt(vertices, undirected, |_| {
        conflicts += 1
    })
    .map_err(|e| CapError::Coordinates(e.to_string()))?;
    if conflicts > 0 {
        return Err(CapError::Crossing { conflicts });
    }
    if cdt.num_vertices() != points.len() {
        return Err(CapError::CoincidentVertices { vertices: points.len(), distinct: cdt.num_vertices() });
    }
    // Parity walk over faces: crossing a constraint edge flips inside/outside.
    let mut neighbours: Vec<Vec<(usize, bool)>> = vec![Vec::new(); cdt.num_all_faces()];
    for e in cdt.directed_edges() {
        let [from, to] = [e.from().fix().index(), e.to().fix().index()];
        let flip = e.is_constraint_edge() && (copies.is_empty() || !both_ways(from, to));
        neighbours[e.face().fix().index()].push((e.rev().face().fix().index(), flip));
    }
    let mut inside = vec![None::<bool>; cdt.num_all_faces()];
    let outer = cdt.outer_face().fix().index();
    inside[outer] = Some(false);
    let mut stack = vec![outer];
    while let Some(f) = stack.pop() {
        let parity = inside[f].unwrap_or(false);
        for &(neighbour, constraint) in &neighbours[f] {
            if inside[neighbour].is_none() {
                inside[neighbour] = Some(parity ^ constraint);
                stack.push(neighbour);
            }
        }
    }
    let mut triangles = Vec::new();
    for face in cdt.inner_faces() {
        if inside[face.fix().index()] == Some(true) {
            let [a, b, c] = face.vertices().map(|v| v.fix().index());
            let (pa, pb, pc) = (points[a], points[b], points[c]);
            let area2 = (pb - pa).perp(&(pc - pa));
            triangles.push(if area2 >= 0.0 { [a, b, c] } else { [a, c, b] });
        }
    }
    Ok(triangles)
}

/// The corners of the box around `points`.
pub(crate) fn bounds(points: &[Vector2<f64>]) -> (Vector2<f64>, Vector2<f64>) {
    points.iter().fold((Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY)), |(lo, hi), p| {
        (lo.inf(p), hi.sup(p))
    })
}

/// Area of a 2D triangle.
pub(crate) fn triangle_area(a: &Vector2<f64>, b: &Vector2<f64>, c: &Vector2<f64>) -> f64 {
    0.5 * (b - a).perp(&(c - a)).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn square(points: &mut Vec<Vector2<f64>>, edges: &mut Vec<[usize; 2]>, c: f64, h: f64, ccw: bool) {
        let base = points.len();
        points.extend([
            Vector2::new(c - h, c - h),
            Vector2::new(c + h, c - h),
            Vector2::new(c + h, c + h),
            Vector2::new(c - h, c + h),
        ]);
        for i in 0..4 {
            let (a, b) = (base + i, base + (i + 1) % 4);
            edges.push(if ccw { [a, b] } else { [b, a] });
        }
    }

    fn area(points: &[Vector2<f64>], tris: &[[usize; 3]]) -> f64 {
        tris.iter().map(|[a, b, c]| triangle_area(&points[*a], &points[*b], &points[*c])).sum()
    }

    #[test]
    fn square_with_hole_and_island() {
        let (mut points, mut edges) = (Vec::new(), Vec::new());
        square(&mut points, &mut edges, 0.0, 3.0, true);
        square(&mut points, &mut edges, 0.0, 2.0, false);
        square(&mut points, &mut edges, 0.0, 1.0, true);
        let tris = triangulate_section(&points, &edges).unwrap();
        assert_relative_eq!(area(&points, &tris), 36.0 - 16.0 + 4.0, epsilon = 1e-12);
    }

    /// The polygon's area by the shoelace formula, and whether every point is a cap vertex.
    fn check_cap(points: &[Vector2<f64>], edges: &[[usize; 2]], tris: &[[usize; 3]]) {
        let shoelace: f64 = edges.iter().map(|&[a, b]| points[a].perp(&points[b])).sum::<f64>() / 2.0;
        assert_relative_eq!(area(points, tris), shoelace.abs(), epsilon = 1e-9 * shoelace.abs());
        let mut used = vec![false; points.len()];
        tris.iter().flatten().for_each(|&v| used[v] = true);
        assert!(used.iter().all(|&u| u), "every cut point is a cap vertex");
        for &[a, b, c] in tris {
            assert!((points[b] - points[a]).perp(&(points[c] - points[a])) > 0.0, "counter-clockwise");
        }
    }

    #[test]
    fn straight_runs_are_fanned_and_convex_loops_stripped() {
        // A square with 200 points on each side, and an L with 100 on each of its six sides.
        for corners in [
            vec![(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)],
            vec![(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)],
        ] {
            let mut points = Vec::new();
            for k in 0..corners.len() {
                let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
                points.extend((0..200).map(|i| {
                    let t = f64::from(i) / 200.0;
                    Vector2::new(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                }));
            }
            let edges: Vec<[usize; 2]> = (0..points.len()).map(|i| [i, (i + 1) % points.len()]).collect();
            let runs = straight_runs(&points, &edges);
            assert_eq!(runs.len(), corners.len(), "one run per side");
            let tris = triangulate_section(&points, &edges).unwrap();
            check_cap(&points, &edges, &tris);
        }
        // A circle of 12,000 points, either way round.
        let n = 12_000;
        let circle: Vec<Vector2<f64>> = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * f64::from(i) / f64::from(n);
                Vector2::new(a.cos(), a.sin())
            })
            .collect();
        for reversed in [false, true] {
            let edges: Vec<[usize; 2]> = (0..n as usize)
                .map(|i| if reversed { [(i + 1) % n as usize, i] } else { [i, (i + 1) % n as usize] })
                .collect();
            assert!(convex_strip(&circle, &edges).is_some());
            let tris = triangulate_section(&circle, &edges).unwrap();
            check_cap(&circle, &edges, &tris);
        }
    }

    #[test]
    fn crossing_loops_are_an_error() {
        let (mut points, mut edges) = (Vec::new(), Vec::new());
        square(&mut points, &mut edges, 0.0, 1.0, true);
        square(&mut points, &mut edges, 1.0, 1.0, true);
        assert!(matches!(triangulate_section(&points, &edges), Err(CapError::Crossing { .. })));
    }
}
