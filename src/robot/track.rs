//! Tracking a whole path: CCD target after target, each warm-started from the previous solution,
//! starting at home, then the thesis metrics over the cut targets.
//!
//! The mean tool distance is thesis eq. 5, `d̄ = Σ d_i / n` over cut targets; collisions are counted
//! as poses with any capsule in the object, at targets and along the joint-space moves between them.

use super::ccd::solve;
use super::collision::Collider;
use super::dh::Joints;
use super::motion::{cycle_time, interpolation_samples};
use super::RobotConfig;
use crate::path::{NeedlePath, TargetKind};
use nalgebra::{Point3, Vector3};

/// A cut target counts as reached within this distance, metres (1 mm).
pub(crate) const REACHED_DISTANCE: f64 = 1e-3;

/// The outcome at one target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TargetRecord {
    pub kind: TargetKind,
    pub q: Joints,
    pub target: Point3<f64>,
    pub direction: Option<Vector3<f64>>,
    /// Forward kinematics of `q`.
    pub tip: Point3<f64>,
    /// `|tip − target|`, metres.
    pub distance: f64,
    pub orientation_error_deg: Option<f64>,
    pub sweeps: usize,
    /// True when a link or the needle shaft is in the object at `q`.
    pub collides: bool,
}

/// Per-target records and the aggregates the metrics table reports.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tracking {
    pub records: Vec<TargetRecord>,
    /// Number of cut targets.
    pub targets: usize,
    /// Over cut targets, millimetres; NaN when there are none.
    pub mean_tool_distance_mm: f64,
    pub max_tool_distance_mm: f64,
    pub p95_tool_distance_mm: f64,
    /// Share of cut targets within [`REACHED_DISTANCE`], percent; NaN without cut targets.
    pub reached_pct: f64,
    /// Mean needle-axis error over cut targets with a direction, degrees; NaN without any.
    pub mean_orientation_error_deg: f64,
    /// Joints outside their range summed over all solutions (CCD clamps, so this must be 0).
    pub limit_violations: usize,
    /// Colliding poses: targets plus interpolation samples (0 without a collider).
    pub collisions: usize,
    /// Time of the whole joint-space motion at full joint speed, seconds.
    pub cycle_time_s: f64,
    /// CCD sweeps summed over all targets.
    pub sweeps: usize,
}

/// Nearest-rank percentile of sorted values.
fn percentile(sorted: &[f64], pct: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((pct / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// Runs CCD over every target of `path` in order, from the home pose of `config.robot`.
pub(crate) fn track_path(path: &NeedlePath, config: &RobotConfig, collider: Option<&Collider>) -> Tracking {
    let robot = &config.robot;
    let mut q = robot.home;
    let mut joints_path = vec![q];
    let mut records = Vec::with_capacity(path.targets.len());
    let mut collisions = 0;
    for target in &path.targets {
        let s = solve(robot, &q, &target.position, target.direction.as_ref(), &config.ik, collider);
        let collides = collider.is_some_and(|c| c.collision_count(robot, &s.q) > 0);
        if let Some(c) = collider {
            collisions += usize::from(collides);
            collisions += interpolation_samples(&q, &s.q, config.interpolation_step)
                .filter(|p| c.collision_count(robot, p) > 0)
                .count();
        }
        records.push(TargetRecord {
            kind: target.kind,
            q: s.q,
            target: target.position,
            direction: target.direction,
            tip: s.tip,
            distance: s.distance,
            orientation_error_deg: s.orientation_error_deg,
            sweeps: s.sweeps,
            collides,
        });
        q = s.q;
        joints_path.push(q);
    }

    let cut: Vec<&TargetRecord> = records.iter().filter(|r| r.kind == TargetKind::Cut).collect();
    let mut mm: Vec<f64> = cut.iter().map(|r| r.distance * 1e3).collect();
    mm.sort_by(f64::total_cmp);
    let n = mm.len();
    let mean = if n == 0 { f64::NAN } else { mm.iter().sum::<f64>() / n as f64 };
    let reached = cut.iter().filter(|r| r.distance <= REACHED_DISTANCE).count();
    let orientation: Vec<f64> = cut.iter().filter_map(|r| r.orientation_error_deg).collect();
    Tracking {
        targets: n,
        mean_tool_distance_mm: mean,
        max_tool_distance_mm: mm.last().copied().unwrap_or(f64::NAN),
        p95_tool_distance_mm: percentile(&mm, 95.0),
        reached_pct: if n == 0 { f64::NAN } else { 100.0 * reached as f64 / n as f64 },
        mean_orientation_error_deg: if orientation.is_empty() {
            f64::NAN
        } else {
            orientation.iter().sum::<f64>() / orientation.len() as f64
        },
        limit_violations: records.iter().map(|r| robot.chain.violations(&r.q)).sum(),
        collisions,
        cycle_time_s: cycle_time(&robot.chain, &joints_path),
        sweeps: records.iter().map(|r| r.sweeps).sum(),
        records,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::{build_path, CutLoop, LoopKind, PathOptions};
    use crate::robot::collision::tests::sphere_mesh;
    use crate::robot::DEFAULT_OBJECT_CENTRE;
    use nalgebra::{Rotation3, Unit};

    /// Counter-clockwise circle about `n` (radius `r`, `m` points).
    fn circle(centre: Point3<f64>, n: &Vector3<f64>, r: f64, m: usize) -> Vec<Point3<f64>> {
        let n = n.normalize();
        let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let u = n.cross(&helper).normalize();
        let v = n.cross(&u);
        (0..m)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / m as f64;
                centre + (u * t.cos() + v * t.sin()) * r
            })
            .collect()
    }

    fn plane_normals() -> Vec<(&'static str, Vector3<f64>)> {
        let tilt = |axis: Vector3<f64>, deg: f64, n: Vector3<f64>| {
            Rotation3::from_axis_angle(&Unit::new_normalize(axis), deg.to_radians()) * n
        };
        vec![
            ("z", Vector3::z()),
            ("x", Vector3::x()),
            ("y", Vector3::y()),
            ("xz45", tilt(Vector3::y(), 45.0, Vector3::z())),
            ("yz45", tilt(Vector3::x(), 45.0, Vector3::z())),
            ("xyz", Vector3::new(1.0, 1.0, 1.0).normalize()),
            ("xy-z", Vector3::new(1.0, -1.0, 0.5).normalize()),
        ]
    }

    #[test]
    fn circles_at_the_default_centre_are_tracked_in_every_plane() {
        let centre = Point3::from(DEFAULT_OBJECT_CENTRE);
        let (v, t) = sphere_mesh(centre, 0.075, 48);
        let collider = Collider::new(&v, &t).expect("closed sphere");
        let config = RobotConfig::default();
        let opts = PathOptions::default();
        let mut all = Vec::new();
        for (name, n) in plane_normals() {
            // Exactly on the sphere the needle tip touches the collider; the loop of the real cut is
            // on the surface too.
            let lp = CutLoop { kind: LoopKind::Outer, solid: 0, points: circle(centre, &n, 0.075, 96) };
            let path = build_path(&[lp], &n, &config.robot.home_pose(), &opts);
            let tr = track_path(&path, &config, Some(&collider));
            println!(
                "plane {name:5}: targets {} mean {:.4} mm p95 {:.4} mm max {:.3} mm reached {:.1} % orient {:.3}° collisions {} cycle {:.2} s sweeps {}",
                tr.targets, tr.mean_tool_distance_mm, tr.p95_tool_distance_mm, tr.max_tool_distance_mm, tr.reached_pct,
                tr.mean_orientation_error_deg, tr.collisions, tr.cycle_time_s, tr.sweeps
            );
            assert_eq!(tr.limit_violations, 0);
            all.push((name, tr));
        }
        for (name, tr) in &all {
            assert!(tr.mean_tool_distance_mm <= 0.1, "plane {name}: mean {} mm", tr.mean_tool_distance_mm);
        }
    }
}
