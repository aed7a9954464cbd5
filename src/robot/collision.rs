//! The object as a solid for collision checks, at a pose in the robot frame. Queries first ask the
//! signed distance field (`distance_field`), a few trilinear look-ups, which settles capsules
//! clearly apart or clearly inside with a proven error bound; only capsules within about a cell of
//! the surface go to parry's exact segment–mesh distance. [`Collider::capsule_touches`] is that
//! exact answer; the field alone ([`Collider::capsule_penetration`]) serves CCD's push-out.
//!
//! The needle is a line from the flange to its tip, and it may be inside the object only in the
//! slit it cuts: within [`SLIT_HALF_WIDTH`] of the cut plane ([`Collider::with_slit`]). So the
//! needle is tested by its parts farther than that from the plane ([`Collider::needle_touches`]).

use super::dh::{Frames, Joints};
use super::Robot;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::PointQuery;
use std::sync::Arc;

use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use super::distance_field::{DistanceField, Proximity};
use super::segment_mesh::TriangleGrid;
use thiserror::Error;

/// Why a mesh cannot serve as a collision solid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CollisionError {
    #[error("the collision mesh has no triangles")]
    Empty,
    #[error("triangle {triangle} uses vertex {index}, but the mesh has only {vertices} vertices")]
    IndexOutOfRange { triangle: usize, index: u32, vertices: usize },
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite { vertex: usize },
    #[error("the collision mesh encloses no volume (signed volume {volume:e} m³); it must be closed")]
    NoVolume { volume: f64 },
    #[error("parry rejected the collision mesh: {reason}")]
    Rejected { reason: String },
}

/// A capsule in the base frame: segment `a → b` swept by a ball of `radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    pub a: Point3<f64>,
    pub b: Point3<f64>,
    pub radius: f64,
}

impl Capsule {
    /// Point of the segment nearest to `p`.
    pub fn nearest_segment_point(&self, p: &Point3<f64>) -> Point3<f64> {
        let ab = self.b - self.a;
        let len2 = ab.norm_squared();
        if len2 <= f64::MIN_POSITIVE {
            return self.a;
        }
        let t = ((p - self.a).dot(&ab) / len2).clamp(0.0, 1.0);
        self.a + ab * t
    }
}

/// One capsule of the robot posed for a joint vector: which link, and which DH frame carries it
/// (joints `1..=frame` move it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PosedCapsule {
    /// Index into [`Robot::capsules`], or `robot.capsules.len()` for the needle.
    pub link: usize,
    pub frame: usize,
    pub capsule: Capsule,
}

/// The object as a solid for collision checks, at a pose in the robot frame. The field and the
/// mesh are built once in the frame the vertices were given in (the solid's own frame) and shared;
/// [`Collider::placed`] puts the same solid elsewhere at no cost, which the placement search and
/// the turntable use for every pose they try. Queries take robot-frame shapes and move them into
/// the solid's frame.
#[derive(Debug, Clone)]
pub struct Collider {
    solid: Arc<Solid>,
    /// Robot frame → the solid's own frame.
    robot_to_solid: Isometry3<f64>,
    /// The cut plane in the solid's own frame, where the needle may be inside the object.
    slit: Option<Slit>,
}

/// How far from the cut plane a needle point inside the object may be, metres (0.1 mm): the slit
/// the needle cuts. Farther is a collision, as a link's is.
pub(crate) const SLIT_HALF_WIDTH: f64 = 1e-4;

/// The cut plane `normal · x = offset` (unit normal, the solid's own frame).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Slit {
    normal: Vector3<f64>,
    offset: f64,
}

impl Slit {
    /// Signed distance of `p` (the solid's own frame) from the plane.
    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) - self.offset
    }
}

/// The parts of segment `a → b` farther than `width` from the plane (`sa`, `sb` the signed
/// distances of the ends): at most one on each side, as parameter intervals of the segment.
fn off_plane_parts(sa: f64, sb: f64, width: f64) -> impl Iterator<Item = (f64, f64)> {
    // s(t) = sa + (sb − sa)·t is linear: {t : s > w} and {t : s < −w} are intervals.
    let part = move |sign: f64| {
        let (ua, ub) = (sign * sa - width, sign * sb - width);
        match (ua > 0.0, ub > 0.0) {
            (true, true) => Some((0.0, 1.0)),
            (false, false) => None,
            (true, false) => Some((0.0, ua / (ua - ub))),
            (false, true) => Some((ua / (ua - ub), 1.0)),
        }
    };
    [part(1.0), part(-1.0)].into_iter().flatten()
}

#[derive(Debug)]
struct Solid {
    field: DistanceField,
    /// The oriented mesh itself, for the point-in-solid test.
    mesh: TriMesh,
    /// The triangles binned for the exact segment–surface distance.
    grid: TriangleGrid,
    centre: Point3<f64>,
    /// Radius of a ball about `centre` that holds every vertex: a cheap first rejection.
    bound: f64,
}

impl Collider {
    /// Builds the solid from vertices and triangles (robot frame, metres). The mesh must be closed;
    /// its winding may be inward or outward (inward meshes are flipped).
    pub fn new(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Result<Self, CollisionError> {
        if triangles.is_empty() {
            return Err(CollisionError::Empty);
        }
        if let Some(vertex) = vertices.iter().position(|p| !p.coords.iter().all(|c| c.is_finite())) {
            return Err(CollisionError::NonFinite { vertex });
        }
        for (triangle, t) in triangles.iter().enumerate() {
            if let Some(&index) = t.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(CollisionError::IndexOutOfRange { triangle, index, vertices: vertices.len() });
            }
        }
        // Signed volume and volume centroid by tetrahedra against the first vertex (thesis eq. 1).
        let o = vertices[triangles[0][0] as usize].coords;
        let (mut volume, mut moment) = (0.0, Vector3::zeros());
        for t in triangles {
            let [a, b, c] = t.map(|i| vertices[i as usize].coords - o);
            let v = a.dot(&b.cross(&c)) / 6.0;
            volume += v;
            moment += (a + b + c) * (v / 4.0);
        }
        let scale = vertices.iter().map(|p| (p.coords - o).norm()).fold(0.0, f64::max);
        // Finite vertices give a finite volume, so a plain comparison is enough.
        if volume.abs() <= 1e-12 * scale.powi(3) {
            return Err(CollisionError::NoVolume { volume });
        }
        let centre = Point3::from(o + moment / volume);
        if volume > 0.0 {
            Self::of_outward_solid(vertices, triangles, centre)
        } else {
            let flipped: Vec<[u32; 3]> = triangles.iter().map(|&[a, b, c]| [a, c, b]).collect();
            Self::of_outward_solid(vertices, &flipped, centre)
        }
    }

    /// Builds the solid from a mesh that is already closed and outward, with its volume centroid
    /// known (a prepared mesh): no second validation or volume pass.
    pub(crate) fn of_outward_solid(
        vertices: &[Point3<f64>],
        triangles: &[[u32; 3]],
        centre: Point3<f64>,
    ) -> Result<Self, CollisionError> {
        let bound = vertices.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
        let mesh = TriMesh::with_flags(vertices.to_vec(), triangles.to_vec(), TriMeshFlags::ORIENTED)
            .map_err(|e| CollisionError::Rejected { reason: e.to_string() })?;
        let field = DistanceField::new(&mesh, vertices, triangles);
        let grid = TriangleGrid::new(vertices, triangles);
        let solid = Solid { field, mesh, grid, centre, bound };
        Ok(Self { solid: Arc::new(solid), robot_to_solid: Isometry3::identity(), slit: None })
    }

    /// The same solid with its own frame moved to `solid_to_robot` (the frame its vertices were
    /// given in, placed in the robot frame); the slit moves with it.
    pub(crate) fn placed(&self, solid_to_robot: &Isometry3<f64>) -> Self {
        Self { solid: Arc::clone(&self.solid), robot_to_solid: solid_to_robot.inverse(), slit: self.slit }
    }

    /// The same solid cut along `normal · x = offset` (the solid's own frame; `normal` unit): the
    /// needle may be inside it within [`SLIT_HALF_WIDTH`] of that plane.
    pub fn with_slit(&self, normal: &Vector3<f64>, offset: f64) -> Self {
        Self { slit: Some(Slit { normal: *normal, offset }), ..self.clone() }
    }

    /// The parts of the needle `capsule` (robot frame) that must be clear of the solid: farther
    /// than `width` from the slit's plane; the whole needle when there is no slit.
    fn needle_parts(&self, needle: &Capsule, width: f64) -> impl Iterator<Item = Capsule> {
        let local = self.local_capsule(needle);
        let (sa, sb, width) = match self.slit {
            Some(s) => (s.distance(&local.a), s.distance(&local.b), width),
            // No plane: the whole needle is off it.
            None => (1.0, 1.0, 0.0),
        };
        let ab = local.b - local.a;
        off_plane_parts(sa, sb, width).map(move |(t0, t1)| Capsule {
            a: local.a + ab * t0,
            b: local.a + ab * t1,
            radius: local.radius,
        })
    }

    /// Exact: true when a part of the needle (`capsule`, robot frame, from the flange to the tip)
    /// farther than [`SLIT_HALF_WIDTH`] from the cut plane touches the solid.
    pub fn needle_touches(&self, needle: &Capsule) -> bool {
        self.needle_parts(needle, SLIT_HALF_WIDTH).any(|part| self.solid.capsule_touches(&part))
    }

    /// [`Collider::needle_touches`] as far as the field proves it (see
    /// [`Collider::capsule_touches_by_field`]).
    pub(crate) fn needle_touches_by_field(&self, needle: &Capsule) -> Option<bool> {
        let mut open = false;
        for part in self.needle_parts(needle, SLIT_HALF_WIDTH) {
            match self.solid.touches_by_field(&part) {
                Some(true) => return Some(true),
                Some(false) => {}
                None => open = true,
            }
        }
        (!open).then_some(false)
    }

    /// The largest distance from the cut plane of a needle point inside (or on) the solid,
    /// metres, resolved to [`DEVIATION_RESOLUTION`]; 0 when no point of it is, or without a slit.
    /// `tip_in` says that the tip counts as inside (it is on the cut by design).
    pub fn needle_plane_deviation(&self, needle: &Capsule, tip_in: bool) -> f64 {
        let Some(slit) = self.slit else { return 0.0 };
        let local = self.local_capsule(needle);
        let tip = slit.distance(&local.b).abs();
        let clear = |w: f64| self.needle_parts(needle, w).all(|part| !self.solid.capsule_touches(&part));
        let known = if tip_in { tip } else { 0.0 };
        if clear(known.max(DEVIATION_RESOLUTION)) {
            return known;
        }
        // Some point farther than `low` is inside and none farther than `high`: bisect.
        let far = slit.distance(&local.a).abs().max(tip);
        let (mut low, mut high) = (known.max(DEVIATION_RESOLUTION), far);
        while high - low > DEVIATION_RESOLUTION {
            let mid = 0.5 * (low + high);
            if clear(mid) {
                high = mid;
            } else {
                low = mid;
            }
        }
        high
    }

    fn local_point(&self, p: &Point3<f64>) -> Point3<f64> {
        self.robot_to_solid * p
    }

    fn local_capsule(&self, capsule: &Capsule) -> Capsule {
        Capsule { a: self.local_point(&capsule.a), b: self.local_point(&capsule.b), radius: capsule.radius }
    }

    /// Radius about the centroid of a ball that holds the whole solid, metres.
    pub(crate) fn bound(&self) -> f64 {
        self.solid.bound
    }

    /// Volume centroid, robot frame: the push-out moves link points away from it.
    pub fn centre(&self) -> Point3<f64> {
        self.robot_to_solid.inverse_transform_point(&self.solid.centre)
    }

    /// True when `p` (robot frame) lies inside the solid.
    pub fn contains_point(&self, p: &Point3<f64>) -> bool {
        self.solid.contains_point(&self.local_point(p))
    }

    /// How deep a capsule reaches into the solid: `None` when it is clear, else the depth in metres
    /// (radius minus the least signed distance of its axis, so a capsule inside counts deeper).
    pub fn capsule_penetration(&self, capsule: &Capsule) -> Option<f64> {
        self.solid.capsule_penetration(&self.local_capsule(capsule))
    }

    /// True when the capsule touches or enters the solid.
    pub fn capsule_intersects(&self, capsule: &Capsule) -> bool {
        self.capsule_penetration(capsule).is_some()
    }

    /// Exact: true when the capsule touches the surface or lies inside the solid. The field settles
    /// capsules farther than its error bound from the surface; the rest get parry's segment–mesh
    /// distance against the radius, plus a point-in-solid test for a capsule wholly inside.
    pub fn capsule_touches(&self, capsule: &Capsule) -> bool {
        self.solid.capsule_touches(&self.local_capsule(capsule))
    }

    /// What the field alone proves: `Some(touches)`, or `None` for a capsule within the field's
    /// error of the surface, which only [`Collider::capsule_touches`] can settle. Lets a caller
    /// with many poses to choose from try the exact tests only where no pose is settled.
    pub(crate) fn capsule_touches_by_field(&self, capsule: &Capsule) -> Option<bool> {
        self.solid.touches_by_field(&self.local_capsule(capsule))
    }

    /// The exact test alone, without the field: the distance from the axis to the mesh surface
    /// against the radius (a best-first descent of the mesh tree that stops at the nearest
    /// triangle; an intersection test would visit every triangle near a fat capsule), and a
    /// point-in-solid test (pseudo-normals) for an axis wholly inside.
    pub fn capsule_touches_mesh(&self, capsule: &Capsule) -> bool {
        self.solid.touches_mesh(&self.local_capsule(capsule), true)
    }

    /// Number of colliding capsules at `q` (0 means the pose is clear).
    pub fn collision_count(&self, robot: &Robot, q: &Joints) -> usize {
        let frames = robot.chain.forward(q);
        robot.posed_capsules(&frames, true).filter(|c| self.capsule_intersects(&c.capsule)).count()
    }
}

impl Solid {
    fn contains_point(&self, p: &Point3<f64>) -> bool {
        if (p - self.centre).norm() > self.bound {
            return false;
        }
        self.field.distance(p) < 0.0
    }

    fn capsule_penetration(&self, capsule: &Capsule) -> Option<f64> {
        let nearest = capsule.nearest_segment_point(&self.centre);
        if (nearest - self.centre).norm() > self.bound + capsule.radius {
            return None;
        }
        let least = self.field.min_along(&capsule.a, &capsule.b, capsule.radius);
        (least < capsule.radius).then_some(capsule.radius - least)
    }

    fn touches_by_field(&self, capsule: &Capsule) -> Option<bool> {
        let nearest = capsule.nearest_segment_point(&self.centre);
        if (nearest - self.centre).norm() > self.bound + capsule.radius {
            return Some(false);
        }
        match self.field.classify(&capsule.a, &capsule.b, capsule.radius) {
            Proximity::Clear => Some(false),
            Proximity::Touching => Some(true),
            Proximity::Near(..) => None,
        }
    }

    fn capsule_touches(&self, capsule: &Capsule) -> bool {
        let nearest = capsule.nearest_segment_point(&self.centre);
        if (nearest - self.centre).norm() > self.bound + capsule.radius {
            return false;
        }
        match self.field.classify(&capsule.a, &capsule.b, capsule.radius) {
            Proximity::Clear => false,
            Proximity::Touching => true,
            Proximity::Near(start, end) => {
                // Only the unproven stretch goes to the mesh: a short capsule overlaps few
                // triangles' boxes, where the whole upper arm would overlap hundreds.
                let ab = capsule.b - capsule.a;
                let length = ab.norm();
                let at = |t: f64| if length > 0.0 { capsule.a + ab * (t / length) } else { capsule.a };
                // A piece joined to a proven-clear stretch is outside unless it meets the surface,
                // so only an axis unproven end to end needs the point-in-solid test.
                let whole = start <= 0.0 && end >= length;
                self.touches_mesh(&Capsule { a: at(start), b: at(end), radius: capsule.radius }, whole)
            }
        }
    }

    fn touches_mesh(&self, capsule: &Capsule, may_be_inside: bool) -> bool {
        self.grid.within(&capsule.a, &capsule.b, capsule.radius)
            || (may_be_inside && self.mesh.contains_local_point(&capsule.a))
    }
}

/// What [`Collider::needle_plane_deviation`] resolves, metres (1 nm).
pub(crate) const DEVIATION_RESOLUTION: f64 = 1e-9;

/// Link capsules (and optionally the needle) of `robot` posed by `frames`.
pub(crate) fn posed_capsules<'a>(
    robot: &'a Robot,
    frames: &'a Frames,
    with_needle: bool,
) -> impl Iterator<Item = PosedCapsule> + 'a {
    let links = robot.capsules.iter().enumerate().map(move |(link, c)| PosedCapsule {
        link,
        frame: c.frame,
        capsule: Capsule {
            a: frames.frames[c.frame] * c.a,
            b: frames.frames[c.frame] * c.b,
            radius: c.radius,
        },
    });
    // The whole needle, its base to its tip: the object decides where it may be inside (the slit).
    // A holder between the flange and an offset base is the arm file's to give, as a capsule on
    // the flange (frame 6).
    let needle = (with_needle && robot.tool.length > 0.0).then(|| {
        let flange = frames.flange();
        PosedCapsule {
            link: robot.capsules.len(),
            frame: frames.frames.len() - 1,
            capsule: Capsule {
                a: flange * robot.tool.base(),
                b: flange * robot.tool.tip(),
                radius: robot.needle_radius,
            },
        }
    });
    links.chain(needle)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Axis-aligned box `centre ± half`, outward winding.
    /// The shared test shapes as (vertices, triangles).
    pub(crate) fn box_mesh(centre: Point3<f64>, half: Vector3<f64>) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        let m = crate::mesh::test_shapes::box_mesh(centre - half, centre + half);
        (m.positions, m.triangles)
    }

    pub(crate) fn sphere_mesh(
        centre: Point3<f64>,
        radius: f64,
        segments: u32,
    ) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
        let m = crate::mesh::test_shapes::uv_sphere(centre, radius, segments);
        (m.positions, m.triangles)
    }

    #[test]
    fn containment_and_capsules_against_a_box() {
        let (v, t) = box_mesh(Point3::new(0.4, 0.0, 0.2), Vector3::new(0.05, 0.05, 0.05));
        let c = Collider::new(&v, &t).expect("closed box");
        assert!((c.centre() - Point3::new(0.4, 0.0, 0.2)).norm() < 1e-12);
        assert!(c.contains_point(&Point3::new(0.41, 0.01, 0.22)));
        assert!(!c.contains_point(&Point3::new(0.46, 0.0, 0.2)));
        // Wholly inside: hollow distance would say clear.
        let inside =
            Capsule { a: Point3::new(0.39, 0.0, 0.2), b: Point3::new(0.41, 0.0, 0.2), radius: 0.001 };
        assert!(c.capsule_intersects(&inside));
        let p = c.capsule_penetration(&inside).expect("inside");
        // The deepest axis point is the box centre, 0.05 m inside; there the distance has a ridge
        // that the trilinear field rounds off by up to a quarter cell (0.1 m / 32 cells).
        assert!((p - (0.001 + 0.05)).abs() < 0.25 * 0.1 / 32.0, "depth {p}");
        // Crossing the surface.
        let crossing =
            Capsule { a: Point3::new(0.3, 0.0, 0.2), b: Point3::new(0.5, 0.0, 0.2), radius: 0.001 };
        assert!(c.capsule_intersects(&crossing));
        // Grazing: 1 cm above the top face with a 2 cm radius penetrates 1 cm.
        let above =
            Capsule { a: Point3::new(0.38, 0.0, 0.26), b: Point3::new(0.42, 0.0, 0.26), radius: 0.02 };
        assert!((c.capsule_penetration(&above).expect("grazes") - 0.01).abs() < 1e-9);
        let clear = Capsule { radius: 0.005, ..above };
        assert!(!c.capsule_intersects(&clear));
    }

    #[test]
    fn exact_touch_test_agrees_with_the_mesh_everywhere() {
        // Random capsules around a sphere and a box, many of them grazing: the field may only
        // settle the ones it can prove, so every answer must equal the mesh-only answer.
        let shapes = [
            sphere_mesh(Point3::new(0.3, 0.0, 0.3), 0.075, 24),
            box_mesh(Point3::new(0.3, 0.0, 0.3), Vector3::new(0.075, 0.075, 0.075)),
        ];
        let mut rng = crate::rng::SplitMix64::new(7);
        let (mut near, mut total) = (0, 0);
        for (v, t) in &shapes {
            let c = Collider::new(v, t).expect("closed");
            for _ in 0..4000 {
                let mut point =
                    || Point3::new(rng.range(0.15, 0.45), rng.range(-0.15, 0.15), rng.range(0.15, 0.45));
                let (a, b) = (point(), point());
                let capsule = Capsule { a, b, radius: rng.range(0.0005, 0.06) };
                let fast = c.capsule_touches(&capsule);
                assert_eq!(fast, c.capsule_touches_mesh(&capsule), "{capsule:?}");
                // And the distance-based mesh test agrees with parry's capsule intersection test.
                let shape = parry3d_f64::shape::Capsule::new(a, b, capsule.radius);
                let id = Isometry3::identity();
                let touches = parry3d_f64::query::intersection_test(&id, &shape, &id, &c.solid.mesh).unwrap()
                    || c.solid.mesh.contains_local_point(&a);
                assert_eq!(fast, touches, "{capsule:?}");
                total += 1;
                near += usize::from(matches!(
                    c.solid.field.classify(&a, &b, capsule.radius),
                    Proximity::Near(..)
                ));
            }
        }
        // Most capsules are settled by the field alone.
        println!("{near} of {total} random capsules needed the mesh");
        assert!(near * 4 < total, "{near} of {total} needed the mesh");
    }

    #[test]
    fn a_placed_solid_answers_as_one_built_there() {
        use nalgebra::{Translation3, UnitQuaternion};
        let (v, t) = box_mesh(Point3::origin(), Vector3::new(0.075, 0.05, 0.03));
        let canonical = Collider::new(&v, &t).expect("closed box");
        let pose = Isometry3::from_parts(
            Translation3::new(0.3, -0.05, 0.3),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7),
        );
        let moved: Vec<Point3<f64>> = v.iter().map(|p| pose * p).collect();
        let built_there = Collider::new(&moved, &t).expect("closed box");
        let placed = canonical.placed(&pose);
        assert!((placed.centre() - built_there.centre()).norm() < 1e-12);
        let mut rng = crate::rng::SplitMix64::new(3);
        let mut touching = 0;
        for _ in 0..2000 {
            let mut p =
                || pose * Point3::new(rng.range(-0.15, 0.15), rng.range(-0.15, 0.15), rng.range(-0.1, 0.1));
            let capsule = Capsule { a: p(), b: p(), radius: 0.01 };
            assert_eq!(placed.capsule_touches(&capsule), built_there.capsule_touches(&capsule));
            touching += usize::from(placed.capsule_touches(&capsule));
        }
        assert!(touching > 200, "{touching} of 2000 random capsules touch");
        assert!(placed.contains_point(&(pose * Point3::new(0.07, 0.0, 0.0))));
        assert!(!placed.contains_point(&(pose * Point3::new(0.0, 0.06, 0.0))));
    }

    #[test]
    fn inward_winding_is_flipped() {
        let (v, t) = box_mesh(Point3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 1.0, 1.0));
        let flipped: Vec<[u32; 3]> = t.iter().map(|&[a, b, c]| [a, c, b]).collect();
        let c = Collider::new(&v, &flipped).expect("closed box");
        assert!(c.contains_point(&Point3::new(0.5, 0.5, 0.5)));
        assert!(!c.contains_point(&Point3::new(1.5, 0.5, 0.5)));
    }

    #[test]
    fn bad_meshes_are_errors() {
        let (v, t) = box_mesh(Point3::origin(), Vector3::new(1.0, 1.0, 1.0));
        assert_eq!(Collider::new(&v, &[]).err(), Some(CollisionError::Empty));
        assert_eq!(
            Collider::new(&v[..4], &t).err().map(|e| matches!(e, CollisionError::IndexOutOfRange { .. })),
            Some(true)
        );
        assert!(matches!(Collider::new(&v, &t[..1]), Err(CollisionError::NoVolume { .. })));
        let mut nan = v.clone();
        nan[3].x = f64::NAN;
        assert_eq!(Collider::new(&nan, &t).err(), Some(CollisionError::NonFinite { vertex: 3 }));
    }

    #[test]
    fn sphere_contains_its_centre() {
        let (v, t) = sphere_mesh(Point3::new(0.35, 0.0, 0.25), 0.075, 32);
        let c = Collider::new(&v, &t).expect("closed sphere");
        assert!(c.contains_point(&Point3::new(0.35, 0.0, 0.25)));
        assert!(c.contains_point(&Point3::new(0.35, 0.07, 0.25)));
        assert!(!c.contains_point(&Point3::new(0.35, 0.08, 0.25)));
    }
}
