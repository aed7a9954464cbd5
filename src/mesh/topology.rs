//! Edge topology of a triangle mesh: which triangles share an edge, the shells (connected
//! components through shared edges), boundary and non-manifold edges, and a consistent orientation
//! within each shell. A mesh is *closed* when every edge is traversed as often in one direction as
//! in the other (for a manifold edge: exactly two triangles, opposite directions); then the signed
//! volume is well defined even where more than two triangles meet at an edge.

use super::Mesh;

/// Half-edge `h` is the edge of triangle `h / 3` from corner `h % 3` to the next corner.
type HalfEdge = u32;

/// The edge-sharing structure of a mesh, computed by sorting half-edges by their endpoints.
#[derive(Debug, Clone)]
pub(crate) struct Topology {
    /// Shell index of every triangle, numbered in order of each shell's first triangle.
    pub shell_of: Vec<u32>,
    pub shells: usize,
    /// Undirected edges whose two directions are not used equally often.
    pub boundary_edges: usize,
    /// Undirected edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Manifold edges whose two triangles run along it the same way (one of them must turn).
    pub same_way_edges: usize,
    /// Some two triangles use the same three vertices.
    pub repeated_triangles: bool,
}

impl Topology {
    pub(crate) fn is_closed(&self) -> bool {
        self.boundary_edges == 0
    }
}

fn half_edge_ends(mesh: &Mesh, h: HalfEdge) -> (u32, u32) {
    let t = mesh.triangles[(h / 3) as usize];
    let k = (h % 3) as usize;
    (t[k], t[(k + 1) % 3])
}

/// The corner of half-edge `h`'s triangle that is not on it.
fn opposite_corner(mesh: &Mesh, h: HalfEdge) -> u32 {
    mesh.triangles[(h / 3) as usize][((h + 2) % 3) as usize]
}

/// The most vertices a mesh may have: a vertex index and a direction bit share 32 bits. The
/// triangle cap implies it: a welded mesh has at most three vertices per triangle, and hole filling
/// adds one per hole.
pub(crate) const MAX_VERTICES: usize = 1 << 31;

/// The most triangles a welded mesh may have. Half-edge ids are 32 bits, and hole filling and
/// T-junction splits add triangles, so this leaves them room to grow fivefold.
pub(crate) const MAX_TRIANGLES: usize = 1 << 28;

/// The half-edges grouped by undirected edge: bucket `v` (`entries[start[v]..start[v + 1]]`)
/// holds the half-edges whose smaller end is `v`, each as `hi << 33 | forward << 32 | h` (`hi` its
/// larger end, `forward` whether it runs from `v` to `hi`), sorted. So the half-edges of one edge
/// are adjacent, backward ones first, each direction in order of id, and the edges come in order
/// of `(lo, hi)`. Carrying the direction spares the triangle reads in the passes over the groups.
struct EdgeBuckets {
    start: Vec<usize>,
    entries: Vec<u64>,
}

impl EdgeBuckets {
    /// Runs of one undirected edge's half-edges.
    fn groups(&self) -> impl Iterator<Item = &[u64]> {
        self.start.windows(2).flat_map(|w| self.entries[w[0]..w[1]].chunk_by(|a, b| a >> 33 == b >> 33))
    }
}

/// The half-edge of a bucket entry.
fn half_edge(entry: u64) -> HalfEdge {
    entry as u32
}

/// Whether a bucket entry's half-edge runs from the smaller end to the larger.
fn is_forward(entry: u64) -> bool {
    entry & FORWARD != 0
}

/// The direction bit of a bucket entry.
const FORWARD: u64 = 1 << 32;

/// Half-edges bucketed by their smaller end (a counting sort, linear), then each bucket sorted.
/// Buckets hold a few entries each in a usual mesh, and a sort keeps even a fan of a million
/// triangles around one vertex at O(n log n). No hashing: the vertex indices come from the file.
fn sorted_half_edges(mesh: &Mesh) -> EdgeBuckets {
    let vertices = mesh.positions.len();
    assert!(vertices <= MAX_VERTICES, "weld refuses more vertices");
    let half_edges = u32::try_from(mesh.triangles.len() * 3).expect("weld refuses more triangles");
    let (start, entries) = super::buckets::bucket_sort(vertices, || {
        (0..half_edges).map(|h| {
            let (a, b) = half_edge_ends(mesh, h);
            let (lo, hi, direction) = if a < b { (a, b, FORWARD) } else { (b, a, 0) };
            (lo as usize, (u64::from(hi) << 33) | direction | u64::from(h))
        })
    });
    EdgeBuckets { start, entries }
}

/// Finds shells, boundary, non-manifold and same-way edges, and whether any triangle repeats.
pub(crate) fn analyse(mesh: &Mesh) -> Topology {
    let n = mesh.triangles.len();
    let edges = sorted_half_edges(mesh);
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let (mut boundary_edges, mut non_manifold_edges, mut same_way_edges) = (0, 0, 0);
    // Copies of a triangle share their three edges. On an edge of two half-edges they are either
    // the same way round (a same-way edge, checked here) or opposite, and then each is the
    // other's only neighbour: a shell of two triangles, checked below.
    let mut repeated_triangles = false;
    let mut opposite_corners = Vec::new();
    for group in edges.groups() {
        if let &[one, other] = group {
            if is_forward(one) == is_forward(other) {
                boundary_edges += 1;
                same_way_edges += 1;
                repeated_triangles |=
                    opposite_corner(mesh, half_edge(one)) == opposite_corner(mesh, half_edge(other));
            }
        } else {
            let forward = group.iter().filter(|&&e| is_forward(e)).count();
            if 2 * forward != group.len() {
                boundary_edges += 1;
            }
            if group.len() > 2 {
                non_manifold_edges += 1;
                opposite_corners.clear();
                opposite_corners.extend(group.iter().map(|&e| opposite_corner(mesh, half_edge(e))));
                opposite_corners.sort_unstable();
                repeated_triangles |= opposite_corners.windows(2).any(|w| w[0] == w[1]);
            }
        }
        let first = half_edge(group[0]) / 3;
        for &e in &group[1..] {
            union(&mut parent, first, half_edge(e) / 3);
        }
    }
    // Number shells by their first triangle so the numbering follows the file. Every link points
    // to a smaller triangle (unions hang the larger root under the smaller, path halving skips to
    // an ancestor), so in increasing order a root is the first of its shell and takes the next
    // number, and any other triangle's parent is already numbered: the array becomes `shell_of`.
    let mut shell_of = parent;
    let mut shells = 0;
    for t in 0..n {
        let up = shell_of[t] as usize;
        shell_of[t] = if up == t {
            shells += 1;
            shells - 1
        } else {
            shell_of[up]
        };
    }
    let shells = shells as usize;
    repeated_triangles = repeated_triangles || pair_shell_repeats(mesh, &shell_of, shells);
    Topology { shell_of, shells, boundary_edges, non_manifold_edges, same_way_edges, repeated_triangles }
}

/// Whether some shell is two triangles on the same three vertices.
fn pair_shell_repeats(mesh: &Mesh, shell_of: &[u32], shells: usize) -> bool {
    let mut size = vec![0u32; shells];
    for &s in shell_of {
        size[s as usize] += 1;
    }
    if !size.contains(&2) {
        return false;
    }
    let mut first = vec![u32::MAX; shells];
    let sorted = |t: usize| {
        let mut v = mesh.triangles[t];
        v.sort_unstable();
        v
    };
    shell_of.iter().enumerate().any(|(t, &s)| {
        let s = s as usize;
        if size[s] != 2 {
            return false;
        }
        if first[s] == u32::MAX {
            first[s] = t as u32;
            return false;
        }
        sorted(first[s] as usize) == sorted(t)
    })
}

/// For each half-edge, its partner across a manifold edge (exactly two users), or `u32::MAX`.
fn partners(mesh: &Mesh) -> Vec<HalfEdge> {
    let mut partner = vec![u32::MAX; mesh.triangles.len() * 3];
    for group in sorted_half_edges(mesh).groups() {
        if let &[one, other] = group {
            partner[half_edge(one) as usize] = half_edge(other);
            partner[half_edge(other) as usize] = half_edge(one);
        }
    }
    partner
}

/// The root of `x` in a union-find forest (path halving).
pub(crate) fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// Joins the sets of `a` and `b`; the smaller root becomes the root of both.
pub(crate) fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller root wins, so the result does not depend on visiting order.
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi as usize] = lo;
    }
}

/// What [`orient_consistently`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Orientation {
    /// Triangles turned to agree with their shell's first triangle.
    pub flipped: usize,
    /// Shells with no consistent orientation (a Möbius strip or worse).
    pub non_orientable: usize,
}

/// Turns triangles so that across every manifold edge the two triangles traverse it in opposite
/// directions, spreading from each shell's first triangle. Non-manifold edges do not propagate.
pub(crate) fn orient_consistently(mesh: &mut Mesh, topology: &Topology) -> Orientation {
    let mut report = Orientation::default();
    if topology.same_way_edges == 0 {
        // Every triangle already agrees with its neighbours: the spread would turn none.
        return report;
    }
    let n = mesh.triangles.len();
    let partner = partners(mesh);
    let mut flip = vec![None::<bool>; n];
    let mut conflicted = vec![false; topology.shells];
    let mut stack = Vec::new();
    for seed in 0..n {
        if flip[seed].is_some() {
            continue;
        }
        flip[seed] = Some(false);
        stack.push(seed as u32);
        while let Some(t) = stack.pop() {
            let flip_t = flip[t as usize].unwrap_or(false);
            for k in 0..3 {
                let h = t * 3 + k;
                let p = partner[h as usize];
                if p == u32::MAX {
                    continue;
                }
                let same_direction = half_edge_ends(mesh, h) == half_edge_ends(mesh, p);
                let want = flip_t ^ same_direction;
                let u = (p / 3) as usize;
                match flip[u] {
                    None => {
                        flip[u] = Some(want);
                        stack.push(u as u32);
                    }
                    Some(f) if f != want => conflicted[topology.shell_of[u] as usize] = true,
                    Some(_) => {}
                }
            }
        }
    }
    for (t, f) in flip.iter().enumerate() {
        if *f == Some(true) {
            mesh.triangles[t].swap(1, 2);
            report.flipped += 1;
        }
    }
    report.non_orientable = conflicted.iter().filter(|&&c| c).count();
    report
}

/// The half-edges no opposite half-edge matches, as `(triangle, from, to)`, in order of their
/// undirected edge. Where an edge is used more often one way than the other, the excess ones.
pub(crate) fn boundary_half_edges(mesh: &Mesh) -> Vec<(u32, u32, u32)> {
    let edges = sorted_half_edges(mesh);
    let mut unmatched = Vec::new();
    for group in edges.groups() {
        let (mut forward, mut backward) = (Vec::new(), Vec::new());
        for &e in group {
            let h = half_edge(e);
            let (a, b) = half_edge_ends(mesh, h);
            if a < b {
                forward.push((h / 3, a, b));
            } else {
                backward.push((h / 3, a, b));
            }
        }
        let excess = if forward.len() > backward.len() { forward } else { backward };
        let matched = group.len() - excess.len();
        unmatched.extend(excess.into_iter().skip(matched));
    }
    unmatched
}

/// The boundary of an open mesh as closed vertex loops, each following its unmatched half-edges
/// (so a cap that closes it must run the other way). Fails if the unmatched half-edges do not
/// chain into loops.
pub(crate) fn boundary_loops(mesh: &Mesh) -> Result<Vec<Vec<u32>>, String> {
    let unmatched = boundary_half_edges(mesh).into_iter().map(|(_, a, b)| (a, b)).collect();
    // The smallest end vertex first: any choice closes the loops, this one is deterministic.
    chain_loops(unmatched, |_, _, _| 0)
}

/// Chains directed edges `(a, b)` into closed vertex loops that follow them, starting from the
/// smallest edge not yet used. Where several unused edges leave a vertex, `choose(previous, at,
/// ends)` picks which to follow from their end vertices (ascending). Fails if the edges do not
/// close up.
pub(crate) fn chain_loops(
    mut edges: Vec<(u32, u32)>,
    mut choose: impl FnMut(u32, u32, &[u32]) -> usize,
) -> Result<Vec<Vec<u32>>, String> {
    edges.sort_unstable();
    let mut used = vec![false; edges.len()];
    let mut loops = Vec::new();
    let (mut candidates, mut ends) = (Vec::new(), Vec::new());
    for start in 0..edges.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let (first, mut at) = edges[start];
        let mut previous = first;
        let mut lp = vec![first];
        while at != first {
            lp.push(at);
            let from = edges.partition_point(|&(a, _)| a < at);
            candidates.clear();
            candidates.extend((from..edges.len()).take_while(|&i| edges[i].0 == at).filter(|&i| !used[i]));
            if candidates.is_empty() {
                return Err(format!("the edges around vertex {} do not form a loop", at + 1));
            }
            ends.clear();
            ends.extend(candidates.iter().map(|&i| edges[i].1));
            let next = candidates[choose(previous, at, &ends).min(candidates.len() - 1)];
            used[next] = true;
            previous = at;
            at = edges[next].1;
        }
        loops.push(lp);
    }
    Ok(loops)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_shapes::{cube, with_open_top};

    #[test]
    fn cube_is_one_closed_shell() {
        let t = analyse(&cube());
        assert_eq!((t.shells, t.boundary_edges, t.non_manifold_edges), (1, 0, 0));
        assert!(t.is_closed());
    }

    #[test]
    fn a_flipped_face_is_turned_back() {
        let mut mesh = cube();
        mesh.triangles[5].swap(0, 1);
        let t = analyse(&mesh);
        assert!(!t.is_closed());
        let o = orient_consistently(&mut mesh, &t);
        assert_eq!(o, Orientation { flipped: 1, non_orientable: 0 });
        assert!(analyse(&mesh).is_closed());
    }

    #[test]
    fn open_box_has_one_square_boundary_loop() {
        let mesh = with_open_top(cube());
        let loops = boundary_loops(&mesh).unwrap();
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 4);
        assert_eq!(analyse(&mesh).boundary_edges, 4);
    }

    #[test]
    fn two_cubes_sharing_an_edge_are_closed_but_non_manifold() {
        let a = cube();
        let mut b = cube();
        // Second cube at (1,1,0)-(2,2,1): shares the edge x=1,y=1 with the first.
        for p in &mut b.positions {
            p.x += 1.0;
            p.y += 1.0;
        }
        let mesh = crate::mesh::test_shapes::merge(&[a, b]);
        let (_, t, _) = crate::mesh::weld::weld(mesh).unwrap();
        assert_eq!(t.non_manifold_edges, 1);
        assert!(t.is_closed());
        assert_eq!(t.shells, 1, "an edge shared by four triangles joins the cubes into one shell");
    }

    #[test]
    fn shells_are_numbered_by_their_first_triangle() {
        // Two cubes with their triangles interleaved, the second cube's first: 1, 0, 1, 0, …
        let a = cube();
        let mut b = cube();
        b.positions.iter_mut().for_each(|p| p.x += 3.0);
        let mesh = crate::mesh::test_shapes::merge(&[a, b]);
        let (half, all) = (mesh.triangles.len() / 2, mesh.triangles.clone());
        let interleaved: Vec<[u32; 3]> = (0..half).flat_map(|k| [all[half + k], all[k]]).collect();
        let t = analyse(&Mesh::new(mesh.positions, interleaved));
        assert_eq!(t.shells, 2);
        assert_eq!(t.shell_of, (0..2 * half).map(|k| (k % 2) as u32).collect::<Vec<_>>());
    }

    #[test]
    fn repeated_triangles_are_found_whichever_way_they_face() {
        let p = |x: f64, y: f64| nalgebra::Point3::new(x, y, 0.0);
        let pair = |t: [u32; 3], u: [u32; 3]| {
            let positions =
                vec![p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0), p(1.0, 1.0), p(5.0, 0.0), p(6.0, 0.0)];
            analyse(&Mesh::new(positions, vec![t, u, [3, 4, 5]]))
        };
        // Sharing edges only with each other (beside a triangle that shares none): the same way
        // round, opposite ways round, and two different triangles.
        assert!(pair([0, 1, 2], [1, 2, 0]).repeated_triangles);
        assert!(pair([0, 1, 2], [0, 2, 1]).repeated_triangles);
        assert!(!pair([0, 1, 2], [0, 1, 3]).repeated_triangles);
        // In a closed cube, where the copy makes its edges non-manifold, either way round.
        assert!(!analyse(&cube()).repeated_triangles);
        for copy in [[0, 1, 2], [0, 2, 1]] {
            let mut mesh = cube();
            let t = mesh.triangles[4];
            mesh.triangles.push(copy.map(|k| t[k]));
            let topology = analyse(&mesh);
            assert!(topology.repeated_triangles && topology.non_manifold_edges == 3, "{copy:?}");
        }
    }

    #[test]
    fn buckets_give_the_order_of_a_full_sort() {
        // Random triangles over few vertices (many shared and non-manifold edges, empty buckets).
        let mut rng = crate::rng::SplitMix64::new(3);
        let mut pick = || (rng.next_u64() % 40) as u32;
        let triangles: Vec<[u32; 3]> = (0..500).map(|_| [pick(), pick(), pick()]).collect();
        let positions = vec![nalgebra::Point3::origin(); 45];
        let mesh = Mesh::new(positions, triangles);
        let key = |h: u32| {
            let (a, b) = half_edge_ends(&mesh, h);
            (a.min(b), a.max(b), a < b, h)
        };
        let mut expected: Vec<(u32, u32, bool, u32)> = (0..1500).map(key).collect();
        expected.sort_unstable();
        let buckets = sorted_half_edges(&mesh);
        let got: Vec<(u32, u32, bool, u32)> =
            buckets.groups().flatten().map(|&e| key(half_edge(e))).collect();
        assert_eq!(got, expected);
        let directions: Vec<bool> = buckets.groups().flatten().map(|&e| is_forward(e)).collect();
        assert_eq!(directions, expected.iter().map(|k| k.2).collect::<Vec<_>>());
        let mut groups: Vec<(u32, u32)> = expected.iter().map(|&(a, b, _, _)| (a, b)).collect();
        groups.dedup();
        assert_eq!(buckets.groups().count(), groups.len());
    }

    #[test]
    fn a_wide_fan_is_one_closed_shell() {
        // A bipyramid: two fans of 200 000 triangles around its apices.
        let n = 200_000u32;
        let mut positions: Vec<nalgebra::Point3<f64>> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / f64::from(n);
                nalgebra::Point3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        positions.extend([nalgebra::Point3::new(0.0, 0.0, 1.0), nalgebra::Point3::new(0.0, 0.0, -1.0)]);
        let triangles =
            (0..n).flat_map(|k| [[k, (k + 1) % n, n], [(k + 1) % n, k, n + 1]]).collect::<Vec<_>>();
        let mesh = Mesh::new(positions, triangles);
        let t = analyse(&mesh);
        assert_eq!((t.shells, t.boundary_edges, t.non_manifold_edges), (1, 0, 0));
        assert!(!t.repeated_triangles && t.same_way_edges == 0);
        assert!(partners(&mesh).iter().all(|&p| p != u32::MAX));
    }
}
