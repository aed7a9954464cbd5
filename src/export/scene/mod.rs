//! `<object>.glb`: one glTF 2.0 scene per object, in the robot frame (metres; a root node turns the
//! robot's z-up into glTF's y-up). It holds the two closed halves with their caps as a primitive
//! and material of their own (the cut face), the cut loops and the needle path as lines, the
//! skipped cut targets as points, and the arm as a node chain that mirrors the DH product
//! `T_i = Rz(q_i + offset_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)`: a *joint* node carries the animated
//! `Rz(q_i + offset_i)`, a *link* node under it the fixed rest, and the link's collision capsules
//! hang on its link node. The animation turns each joint node (and the positioner) through the
//! executed motion at its real timing, so a viewer replays exactly what `joints.csv` lists.

mod glb;
mod motion;
mod shapes;

use std::path::Path;

use anyhow::Context;
use gltf_json::mesh::Mode;
use gltf_json::Index;
use nalgebra::{Point3, UnitQuaternion, Vector3};

use self::glb::{node, GlbWriter, Part};
use crate::cut::{CutResult, LoopKind};
use crate::files::write_replacing;
use crate::path::{NeedlePath, TargetKind};
use crate::robot::cell::Positioner;
use crate::robot::feasibility::REASON_FAMILIES;
use crate::robot::{Robot, Tracking};

/// Colours `[r, g, b, a]` of the scene's materials, shared with the HTML viewer's legend.
pub(crate) mod colours {
    /// The half above the plane.
    pub(crate) const ABOVE: [f32; 4] = [0.25, 0.50, 0.90, 1.0];
    /// The half below the plane.
    pub(crate) const BELOW: [f32; 4] = [0.95, 0.60, 0.15, 1.0];
    /// The cap triangles of both halves: the cut face.
    pub(crate) const CUT_FACE: [f32; 4] = [0.85, 0.10, 0.45, 1.0];
    /// Reachable cut loops.
    pub(crate) const LOOPS: [f32; 4] = [0.10, 0.10, 0.10, 1.0];
    /// Loops inside another shell's material (unreachable).
    pub(crate) const INSIDE_LOOPS: [f32; 4] = [0.60, 0.60, 0.60, 1.0];
    /// The needle path, all targets in order.
    pub(crate) const PATH: [f32; 4] = [0.10, 0.65, 0.25, 1.0];
    /// Skipped (infeasible) cut targets, by reason family in the order of `REASON_FAMILIES`
    /// (reach, range, singular, collision, access).
    pub(crate) const SKIPPED: [[f32; 4]; 5] = [
        [0.90, 0.05, 0.05, 1.0],
        [0.55, 0.15, 0.85, 1.0],
        [0.95, 0.80, 0.05, 1.0],
        [0.45, 0.25, 0.10, 1.0],
        [0.00, 0.70, 0.80, 1.0],
    ];
    /// The robot's link capsules, see-through so the cut stays visible.
    pub(crate) const LINKS: [f32; 4] = [0.35, 0.40, 0.48, 0.5];
    /// The needle.
    pub(crate) const NEEDLE: [f32; 4] = [0.15, 0.15, 0.15, 1.0];
}

/// Radius the needle is drawn with, metres: thicker than its 1 mm collision radius so it shows.
const NEEDLE_DRAWN_RADIUS: f64 = 0.0025;

/// What one object's scene shows.
pub(crate) struct ObjectScene<'a> {
    /// Object name: the file name and the scene's name.
    pub(crate) object: &'a str,
    /// The halves and loops, file coordinates.
    pub(crate) cut: &'a CutResult,
    /// File coordinates → robot frame with the positioner at zero (identity without the robot stage).
    pub(crate) to_robot: &'a dyn Fn(&Point3<f64>) -> Point3<f64>,
    /// The robot and its motion; `None` with `--no-robot`.
    pub(crate) motion: Option<SceneMotion<'a>>,
}

/// The robot's part of a scene.
pub(crate) struct SceneMotion<'a> {
    pub(crate) robot: &'a Robot,
    /// Needle targets, robot frame with the positioner at zero (path.csv).
    pub(crate) path: &'a NeedlePath,
    /// The executed motion (joints.csv).
    pub(crate) tracking: &'a Tracking,
    /// The positioner and its centre (the placed centroid) when there is one.
    pub(crate) positioner: Option<(Positioner, Point3<f64>)>,
}

/// Writes `<object>.glb` into `dir`.
pub(crate) fn export_scene(dir: &Path, scene: &ObjectScene) -> anyhow::Result<()> {
    let bytes =
        scene_glb(scene).with_context(|| format!("cannot build the glTF scene of {}", scene.object))?;
    write_replacing(&dir.join(format!("{}.glb", super::stem::export_stem(scene.object))), &bytes)
}

/// The GLB bytes of `scene`.
pub(crate) fn scene_glb(scene: &ObjectScene) -> anyhow::Result<Vec<u8>> {
    let mut gltf = GlbWriter::new();
    // Robot frame (z up) → glTF (y up): a turn of −90° about x.
    let z_up = quaternion(&UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2));
    let frame = gltf.node(node("robot_frame", None, None, Some(z_up)));

    let object = gltf.node(node(scene.object, None, None, None));
    add_halves(&mut gltf, object, scene);
    add_loops(&mut gltf, object, scene);
    if let Some(motion) = &scene.motion {
        add_path(&mut gltf, object, motion);
        motion::add_robot_and_animation(&mut gltf, frame, object, motion, scene)?;
    } else {
        gltf.adopt(frame, object);
    }
    gltf.finish(scene.object, vec![frame])
}

fn to_f32(p: &Point3<f64>) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// `[x, y, z, w]` of a rotation, as glTF orders it.
fn quaternion(q: &UnitQuaternion<f64>) -> [f32; 4] {
    [q.i as f32, q.j as f32, q.k as f32, q.w as f32]
}

/// Each half as one node with two primitives sharing its vertices: the surface and the cap.
/// The cap triangles are the last `cap_triangles` of each half (see `cut_mesh`).
fn add_halves(gltf: &mut GlbWriter, parent: Index<gltf_json::Node>, scene: &ObjectScene) {
    let cut_face = gltf.material("cut_face", colours::CUT_FACE);
    for (side, mesh, colour) in
        [("above", &scene.cut.above, colours::ABOVE), ("below", &scene.cut.below, colours::BELOW)]
    {
        if mesh.triangles.is_empty() {
            continue;
        }
        let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| to_f32(&(scene.to_robot)(p))).collect();
        let positions = gltf.positions(&positions);
        let surface_material = gltf.material(side, colour);
        let body = mesh.triangles.len().saturating_sub(scene.cut.cap_triangles);
        let mut parts = Vec::new();
        for (triangles, material) in
            [(&mesh.triangles[..body], surface_material), (&mesh.triangles[body..], cut_face)]
        {
            if !triangles.is_empty() {
                let indices: Vec<u32> = triangles.iter().flatten().copied().collect();
                parts.push(Part {
                    positions,
                    indices: Some(gltf.indices(&indices)),
                    material,
                    mode: Mode::Triangles,
                });
            }
        }
        let name = format!("{}.{side}", scene.object);
        let mesh = gltf.mesh(&name, parts);
        let half = gltf.node(node(&name, Some(mesh), None, None));
        gltf.adopt(parent, half);
    }
}

/// The cut loops as closed line segments: reachable loops black, loops inside material grey.
fn add_loops(gltf: &mut GlbWriter, parent: Index<gltf_json::Node>, scene: &ObjectScene) {
    let mut positions = Vec::new();
    let mut reachable = Vec::new();
    let mut inside = Vec::new();
    for lp in &scene.cut.loops {
        let first = positions.len() as u32;
        positions.extend(lp.points.iter().map(|p| to_f32(&(scene.to_robot)(p))));
        let n = lp.points.len() as u32;
        let segments = if lp.kind == LoopKind::Inside { &mut inside } else { &mut reachable };
        if n >= 2 {
            segments.extend((0..n).flat_map(|i| [first + i, first + (i + 1) % n]));
        }
    }
    if positions.is_empty() {
        return;
    }
    let positions = gltf.positions(&positions);
    let mut parts = Vec::new();
    for (segments, name, colour) in
        [(reachable, "cut_loops", colours::LOOPS), (inside, "unreachable_loops", colours::INSIDE_LOOPS)]
    {
        if !segments.is_empty() {
            let material = gltf.material(name, colour);
            parts.push(Part {
                positions,
                indices: Some(gltf.indices(&segments)),
                material,
                mode: Mode::Lines,
            });
        }
    }
    if !parts.is_empty() {
        let mesh = gltf.mesh("cut_loops", parts);
        let loops = gltf.node(node("cut_loops", Some(mesh), None, None));
        gltf.adopt(parent, loops);
    }
}

/// The needle path as one line strip through every target, and the skipped cut targets as points,
/// one primitive and colour (material `skipped_<family>`) per reason family.
fn add_path(gltf: &mut GlbWriter, parent: Index<gltf_json::Node>, motion: &SceneMotion) {
    let targets = &motion.path.targets;
    if targets.is_empty() {
        return;
    }
    let points: Vec<[f32; 3]> = targets.iter().map(|t| to_f32(&t.position)).collect();
    let positions = gltf.positions(&points);
    let strip: Vec<u32> = (0..points.len() as u32).collect();
    let material = gltf.material("needle_path", colours::PATH);
    let mut parts =
        vec![Part { positions, indices: Some(gltf.indices(&strip)), material, mode: Mode::LineStrip }];
    // joints.csv numbers cut targets among path.csv's `cut` rows, in order.
    let cut_rows: Vec<usize> =
        targets.iter().enumerate().filter(|(_, t)| t.kind == TargetKind::Cut).map(|(i, _)| i).collect();
    for (family, name) in REASON_FAMILIES.iter().enumerate() {
        let skipped: Vec<u32> = motion
            .tracking
            .records
            .iter()
            .filter(|r| r.reason.is_some_and(|reason| reason.family() == family))
            .filter_map(|r| r.target.and_then(|k| cut_rows.get(k)).map(|&i| i as u32))
            .collect();
        if !skipped.is_empty() {
            let material = gltf.material(&format!("skipped_{name}"), colours::SKIPPED[family]);
            parts.push(Part {
                positions,
                indices: Some(gltf.indices(&skipped)),
                material,
                mode: Mode::Points,
            });
        }
    }
    let mesh = gltf.mesh("needle_path", parts);
    let path = gltf.node(node("needle_path", Some(mesh), None, None));
    gltf.adopt(parent, path);
}
