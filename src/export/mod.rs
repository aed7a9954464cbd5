//! Per-object files written with `--export DIR`: the two closed halves as OBJ (file coordinates;
//! "above" is n·x > d), and as CSV the cut loops, the needle path (robot frame) and the joints per
//! target, whose tips are forward kinematics of the written joints. Every CSV goes through the
//! `csv` crate from a serde record, so a header is the record's field names and cannot drift from
//! its columns. Floats are written in shortest round-trip form, so they read back bit for bit.

use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;

pub mod program;
mod scene;
pub(crate) mod stem;

use program::{export_programs, ProgramCell, ProgramChoice};
use scene::{export_scene, ObjectScene, SceneMotion};

use crate::cut::CutResult;
use crate::files::write_replacing;
use crate::mesh::obj::write_obj;
use crate::path::NeedlePath;
use crate::plane::Plane;
use crate::robot::cell::{Placement, Positioner};
use crate::robot::{Robot, Tracking};
use stem::export_stem;

/// What the pipeline made for one object besides its row: what `--export` writes.
pub(crate) struct Artifacts {
    /// The halving plane, file coordinates.
    pub(crate) plane: Plane,
    /// The two closed halves and the loops, file coordinates.
    pub(crate) cut: CutResult,
    /// The robot stage's, when it ran.
    pub(crate) robot: Option<RobotArtifacts>,
}

/// The robot stage's part of [`Artifacts`].
pub(crate) struct RobotArtifacts {
    /// The arm.
    pub(crate) arm: std::sync::Arc<Robot>,
    /// Where the object was placed.
    pub(crate) placement: Placement,
    /// What held it.
    pub(crate) positioner: Positioner,
    /// The needle path, robot frame with the positioner at zero.
    pub(crate) path: NeedlePath,
    /// The executed motion.
    pub(crate) tracking: Tracking,
    /// Tip speed (m/s) and acceleration (m/s²) of the straight moves.
    pub(crate) cut_speed: f64,
    pub(crate) cut_accel: f64,
    /// The programs to write (`--program`).
    pub(crate) programs: ProgramChoice,
}

/// Writes every per-object file of `object` into `dir`: the halves and loops, and with the robot
/// stage the path, joints, motion, the programs and the scene (in file coordinates without it).
pub(crate) fn export_object(dir: &Path, object: &str, artifacts: &Artifacts) -> Result<()> {
    export_cut(dir, object, &artifacts.plane, &artifacts.cut)?;
    let Some(robot) = &artifacts.robot else {
        let scene = ObjectScene { object, cut: &artifacts.cut, to_robot: &|p| *p, motion: None };
        return export_scene(dir, &scene);
    };
    export_robot(dir, object, &robot.path, &robot.tracking)?;
    let cell = ProgramCell {
        object,
        arm: &robot.arm,
        placement: &robot.placement,
        positioner: robot.positioner,
        cut_speed: robot.cut_speed,
        cut_accel: robot.cut_accel,
    };
    export_programs(dir, &export_stem(object), &cell, &robot.tracking.samples, &robot.programs)?;
    let motion = SceneMotion {
        robot: &robot.arm,
        path: &robot.path,
        tracking: &robot.tracking,
        positioner: (robot.positioner != Positioner::None)
            .then_some((robot.positioner, robot.placement.centre)),
    };
    let placement = robot.placement;
    let scene =
        ObjectScene { object, cut: &artifacts.cut, to_robot: &|p| placement.apply(p), motion: Some(motion) };
    export_scene(dir, &scene)
}

/// Writes `<object>.above.obj`, `<object>.below.obj` and `<object>.loops.csv` into `dir`.
fn export_cut(dir: &Path, object: &str, plane: &Plane, cut: &CutResult) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the export directory {}", dir.display()))?;
    let n = plane.normal;
    for (side, mesh, relation) in [("above", &cut.above, ">"), ("below", &cut.below, "<")] {
        let comment = format!(
            "{object}: the half with n·x {relation}= d, n = ({:?}, {:?}, {:?}), d = {:?}; closed, written by cutsim",
            n.x, n.y, n.z, plane.offset
        );
        let mut bytes = Vec::new();
        write_obj(mesh, &comment, &mut bytes)?;
        write_replacing(&dir.join(format!("{}.{side}.obj", export_stem(object))), &bytes)?;
    }
    write_replacing(&dir.join(format!("{}.loops.csv", export_stem(object))), &loops_csv(cut)?)
}

/// Writes `<object>.path.csv`, `<object>.joints.csv` and `<object>.motion.csv` into `dir`.
fn export_robot(dir: &Path, object: &str, path: &NeedlePath, tracking: &Tracking) -> Result<()> {
    let stem = export_stem(object);
    write_replacing(&dir.join(format!("{stem}.path.csv")), &path_csv(path)?)?;
    write_replacing(&dir.join(format!("{stem}.joints.csv")), &joints_csv(tracking)?)?;
    write_replacing(&dir.join(format!("{stem}.motion.csv")), &motion_csv(tracking)?)
}

/// One point of a cut loop (`loops.csv`), file coordinates.
#[derive(Serialize)]
struct LoopPoint {
    #[serde(rename = "loop")]
    loop_index: usize,
    kind: String,
    solid: u32,
    point: usize,
    x: f64,
    y: f64,
    z: f64,
}

/// One needle target (`path.csv`), robot frame, metres; the direction is empty when the target
/// has none.
#[derive(Serialize)]
struct PathTarget {
    index: usize,
    kind: &'static str,
    x: f64,
    y: f64,
    z: f64,
    dx: Option<f64>,
    dy: Option<f64>,
    dz: Option<f64>,
}

/// One waypoint of the executed motion, or one skipped cut target (`joints.csv`): joints in
/// radians (q7, q8 the positioner's axes: the turntable's turn, or tilt and turn; 0 without
/// one), points in metres (robot frame), time in seconds.
#[derive(Serialize)]
struct JointsRow {
    index: usize,
    time_s: f64,
    kind: &'static str,
    /// Index among the path's cut targets (path.csv rows of kind `cut`, in order).
    cut_target: Option<usize>,
    feasible: Option<bool>,
    reason: Option<String>,
    /// Why a cut target was entered by a plunge although the one before it was just cut.
    split: Option<String>,
    branch: Option<usize>,
    q1: Option<f64>,
    q2: Option<f64>,
    q3: Option<f64>,
    q4: Option<f64>,
    q5: Option<f64>,
    q6: Option<f64>,
    q7: Option<f64>,
    q8: Option<f64>,
    target_x: Option<f64>,
    target_y: Option<f64>,
    target_z: Option<f64>,
    tip_x: Option<f64>,
    tip_y: Option<f64>,
    tip_z: Option<f64>,
    distance_m: Option<f64>,
    orientation_error_deg: Option<f64>,
}

/// One sample of the whole executed motion (`motion.csv`): what a controller would be sent.
/// Joints in radians (q7, q8 the positioner), points in metres (robot frame), time in seconds.
#[derive(Serialize)]
struct MotionRow {
    time_s: f64,
    kind: &'static str,
    segment: usize,
    q1: f64,
    q2: f64,
    q3: f64,
    q4: f64,
    q5: f64,
    q6: f64,
    q7: f64,
    q8: f64,
    tip_x: f64,
    tip_y: f64,
    tip_z: f64,
    axis_x: f64,
    axis_y: f64,
    axis_z: f64,
}

pub(crate) fn motion_csv(tracking: &Tracking) -> Result<Vec<u8>> {
    csv_bytes(tracking.samples.iter().map(|s| {
        let q = s.pose.q;
        MotionRow {
            time_s: s.time_s,
            kind: s.kind,
            segment: s.segment,
            q1: q[0],
            q2: q[1],
            q3: q[2],
            q4: q[3],
            q5: q[4],
            q6: q[5],
            q7: s.pose.positioner[0],
            q8: s.pose.positioner[1],
            tip_x: s.tip.x,
            tip_y: s.tip.y,
            tip_z: s.tip.z,
            axis_x: s.axis.x,
            axis_y: s.axis.y,
            axis_z: s.axis.z,
        }
    }))
}

fn csv_bytes<R: Serialize>(records: impl IntoIterator<Item = R>) -> Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for record in records {
        writer.serialize(record)?;
    }
    Ok(writer.into_inner()?)
}

fn loops_csv(cut: &CutResult) -> Result<Vec<u8>> {
    csv_bytes(cut.loops.iter().enumerate().flat_map(|(loop_index, lp)| {
        lp.points.iter().enumerate().map(move |(point, p)| LoopPoint {
            loop_index,
            kind: lp.kind.to_string(),
            solid: lp.solid,
            point,
            x: p.x,
            y: p.y,
            z: p.z,
        })
    }))
}

fn path_csv(path: &NeedlePath) -> Result<Vec<u8>> {
    csv_bytes(path.targets.iter().enumerate().map(|(index, t)| PathTarget {
        index,
        kind: t.kind.as_str(),
        x: t.position.x,
        y: t.position.y,
        z: t.position.z,
        dx: t.direction.map(|d| d.x),
        dy: t.direction.map(|d| d.y),
        dz: t.direction.map(|d| d.z),
    }))
}

fn joints_csv(tracking: &Tracking) -> Result<Vec<u8>> {
    csv_bytes(tracking.records.iter().enumerate().map(|(index, r)| {
        let q = |j: usize| r.pose.map(|p| p.q[j]);
        let is_cut = r.kind == "cut";
        JointsRow {
            index,
            time_s: r.time_s,
            kind: r.kind,
            cut_target: r.target,
            feasible: is_cut.then_some(r.reason.is_none()),
            reason: r.reason.map(|reason| reason.to_string()),
            split: r.split.map(|reason| reason.to_string()),
            branch: r.branch,
            q1: q(0),
            q2: q(1),
            q3: q(2),
            q4: q(3),
            q5: q(4),
            q6: q(5),
            q7: r.pose.map(|p| p.positioner[0]),
            q8: r.pose.map(|p| p.positioner[1]),
            target_x: r.goal.map(|(p, _)| p.x),
            target_y: r.goal.map(|(p, _)| p.y),
            target_z: r.goal.map(|(p, _)| p.z),
            tip_x: r.tip.map(|p| p.x),
            tip_y: r.tip.map(|p| p.y),
            tip_z: r.tip.map(|p| p.z),
            distance_m: r.distance,
            orientation_error_deg: r.orientation_error_deg,
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{build_path, CutLoop, LoopKind, PathOptions, TargetKind};
    use crate::robot::track::tests::tracked_sphere;
    use crate::robot::{Joints, Robot};
    use nalgebra::{Point3, Vector3};

    #[test]
    fn path_csv_has_a_row_per_target_and_empty_cells_without_direction() {
        let robot = Robot::default();
        let points = (0..24)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / 24.0;
                Point3::new(0.3 + 0.05 * t.cos(), 0.0, 0.3 + 0.05 * t.sin())
            })
            .collect();
        let lp = CutLoop { kind: LoopKind::Outer, solid: 0, points };
        let mut path = build_path(&[lp], &Vector3::y(), &robot.home_pose(), &PathOptions::default());
        path.targets[0].direction = None;
        let text = String::from_utf8(path_csv(&path).unwrap()).unwrap();
        assert_eq!(text.lines().count(), path.targets.len() + 1);
        assert!(text.starts_with("index,kind,x,y,z,dx,dy,dz\n0,home,"), "{text}");
        assert!(text.lines().nth(1).unwrap().ends_with(",,,"));
        assert_eq!(
            path.targets.iter().filter(|t| t.kind == TargetKind::Cut).count(),
            path.cut_target_count()
        );
    }

    #[test]
    fn joints_csv_tips_are_forward_kinematics_of_the_written_joints() {
        let (targets, tracking) = tracked_sphere();
        let text = String::from_utf8(joints_csv(&tracking).unwrap()).unwrap();
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let headers = reader.headers().unwrap().clone();
        let col = |name: &str| headers.iter().position(|h| h == name).unwrap_or_else(|| panic!("no {name}"));
        for name in ["time_s", "feasible", "reason", "branch", "q7", "orientation_error_deg"] {
            col(name);
        }
        let robot = Robot::default();
        let (mut cut, mut skipped, mut last_time) = (0, 0, 0.0);
        for record in reader.records().map(Result::unwrap) {
            let num = |name: &str| record[col(name)].parse::<f64>().unwrap_or(f64::NAN);
            let time = num("time_s");
            assert!(time >= last_time, "time runs backwards");
            last_time = time;
            if &record[col("feasible")] == "false" {
                skipped += 1;
                assert!(!record[col("reason")].is_empty());
                continue;
            }
            let q: Joints = std::array::from_fn(|i| num(&format!("q{}", i + 1)));
            let tip = robot.tip(&q);
            assert_eq!([tip.x, tip.y, tip.z], [num("tip_x"), num("tip_y"), num("tip_z")]);
            if &record[col("kind")] == "cut" {
                cut += 1;
                assert!(num("distance_m") < 1e-9 && num("orientation_error_deg") < 0.1);
            }
        }
        assert_eq!(cut, tracking.executed);
        assert_eq!(cut + skipped, targets.len());
    }
}
