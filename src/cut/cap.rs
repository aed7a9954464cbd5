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

/// Triangulates the region bounded by the directed `edges` (indices into `points`, 2D), keeping the
/// faces inside by even–odd parity. Triangles are counter-clockwise in 2D, as indices into `points`.
pub(crate) fn triangulate_section(
    points: &[Vector2<f64>],
    edges: &[[usize; 2]],
) -> Result<Vec<[usize; 3]>, CapError> {
    let vertices: Vec<CapVertex> =
        points.iter().map(|p| CapVertex { position: Point2::new(p.x, p.y) }).collect();
    let mut conflicts = 0;
    let cdt =
        ConstrainedDelaunayTriangulation::<CapVertex>::try_bulk_load_cdt(vertices, edges.to_vec(), |_| {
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
        neighbours[e.face().fix().index()].push((e.rev().face().fix().index(), e.is_constraint_edge()));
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

    #[test]
    fn crossing_loops_are_an_error() {
        let (mut points, mut edges) = (Vec::new(), Vec::new());
        square(&mut points, &mut edges, 0.0, 1.0, true);
        square(&mut points, &mut edges, 1.0, 1.0, true);
        assert!(matches!(triangulate_section(&points, &edges), Err(CapError::Crossing { .. })));
    }
}
