//! The pipeline for one object: load and repair, find the halving plane, and fill in a [`Row`].
//! Any failure becomes the row's error (prefixed with the file), never a panic of the batch.

use std::path::Path;
use std::time::Instant;

use nalgebra::Point3;

use super::{EvalConfig, Placement, RobotSettings};
use crate::cut::{cut_mesh, CutLoop, CutResult, LoopKind};
use crate::mesh;
use crate::mesh::PreparedMesh;
use crate::path::{build_path, PathOptions};
use crate::plane::find_halving_plane;
use crate::plane::Plane;
use crate::record::{without_negative_zeros, Row};
use crate::report::{export_cut, export_robot};
use crate::robot::{track_path, Collider, IkOptions, Robot, RobotConfig};

/// Evaluates the object in `path` under the name `object`.
pub(crate) fn evaluate_object(path: &Path, object: &str, config: &EvalConfig) -> Row {
    let started = Instant::now();
    let file = path.display().to_string();
    let mut row = Row::new(object, &file);
    // A bug must cost one row, not the batch: a panic becomes this object's error.
    let outcome =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_pipeline(path, config, &mut row)));
    match outcome {
        Ok(Ok(())) => {}
        Ok(Err(message)) => row.fail(format!("{file}: {message}")),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown");
            row.fail(format!("{file}: internal error ({what}); please report it with this file"));
        }
    }
    row.total_ms = Some(started.elapsed().as_secs_f64() * 1e3);
    without_negative_zeros(row)
}

fn run_pipeline(path: &Path, config: &EvalConfig, row: &mut Row) -> Result<(), String> {
    let started = Instant::now();
    let prepared = mesh::load(path).map_err(|e| e.to_string())?;
    row.load_ms = Some(started.elapsed().as_secs_f64() * 1e3);
    row.triangles = Some(prepared.mesh.triangles.len() as u64);
    row.vertices = Some(prepared.mesh.positions.len() as u64);
    row.shells = Some(prepared.shells as u64);
    row.closed = Some(prepared.closed);
    row.repaired = Some(prepared.repaired);
    row.volume = Some(prepared.mass.volume);
    row.warnings.extend(prepared.warnings.iter().cloned());

    let search = find_halving_plane(&prepared.mesh, &prepared.mass, config.plane, config.seed);
    row.plane_method = Some(config.plane.name());
    row.plane_nx = Some(search.plane.normal.x);
    row.plane_ny = Some(search.plane.normal.y);
    row.plane_nz = Some(search.plane.normal.z);
    row.plane_d = Some(search.plane.offset);
    row.plane_evaluations = Some(search.evaluations as u64);
    row.plane_ms = Some(search.elapsed_ms);
    row.re_v_pct = Some(search.relative_error * 100.0);

    let started = Instant::now();
    let cut = cut_mesh(&prepared, &search.plane, config.on_plane_epsilon).map_err(|e| e.to_string())?;
    row.cut_ms = Some(started.elapsed().as_secs_f64() * 1e3);
    let volume = prepared.mass.volume;
    // RE_V (eq. 4) from the two closed halves, not from the search.
    row.re_v_pct = Some((cut.volume_above - cut.volume_below).abs() / volume * 100.0);
    row.volume_balance = Some((cut.volume_above + cut.volume_below - volume) / volume);
    row.loops = Some(cut.loops.len() as u64);
    row.holes = Some(cut.loops.iter().filter(|l| l.kind == LoopKind::Hole).count() as u64);
    row.cap_triangles = Some(cut.cap_triangles as u64);
    row.cap_area = Some(cut.cap_area);
    let inside = cut.loops.iter().filter(|l| l.kind == LoopKind::Inside).count();
    if inside > 0 {
        row.warnings
            .push(format!("{inside} cut loops lie inside other shells' material and cannot be reached"));
    }
    if let Some(dir) = &config.export_dir {
        export_cut(dir, &row.object, &search.plane, &cut).map_err(|e| format!("{e:#}"))?;
    }
    if let Some(settings) = &config.robot {
        run_robot(&prepared, &search.plane, &cut, settings, config.export_dir.as_deref(), row)?;
    }
    Ok(())
}

/// Places the object, builds the needle path from the loops and tracks it with CCD.
fn run_robot(
    prepared: &PreparedMesh,
    plane: &Plane,
    cut: &CutResult,
    settings: &RobotSettings,
    export_dir: Option<&Path>,
    row: &mut Row,
) -> Result<(), String> {
    let started = Instant::now();
    let placement = Placement::new(prepared, settings.size, Point3::from(settings.at));
    row.transform_scale = Some(placement.scale);
    let translation = placement.translation();
    row.transform_tx = Some(translation.x);
    row.transform_ty = Some(translation.y);
    row.transform_tz = Some(translation.z);
    let loops: Vec<CutLoop> = cut
        .loops
        .iter()
        .map(|l| CutLoop { points: l.points.iter().map(|p| placement.apply(p)).collect(), ..l.clone() })
        .collect();
    let robot_config = RobotConfig {
        robot: Robot::irb120(settings.tool_length),
        ik: IkOptions {
            tol: settings.ik_tol,
            max_sweeps: settings.ik_max_sweeps as usize,
            ..IkOptions::default()
        },
        ..RobotConfig::default()
    };
    let options = PathOptions { spacing: settings.spacing, ..PathOptions::default() };
    let path = build_path(&loops, &plane.normal, &robot_config.robot.home_pose(), &options);
    // The prepared mesh is closed and outward with a known centroid: no second validation.
    let canonical: Vec<Point3<f64>> =
        prepared.mesh.positions.iter().map(|p| placement.canonical(p)).collect();
    let collider = Collider::of_outward_solid(&canonical, &prepared.mesh.triangles, Point3::origin())
        .map_err(|e| format!("collision model: {e}"))?
        .placed(&placement.isometry());
    let tracking = track_path(&path, &robot_config, Some(&collider));
    row.ik_ms = Some(started.elapsed().as_secs_f64() * 1e3);
    let finite = |x: f64| x.is_finite().then_some(x);
    row.dropped_loops = Some(path.dropped_loops as u64);
    row.targets = Some(tracking.targets as u64);
    row.mean_tool_distance_mm = finite(tracking.mean_tool_distance_mm);
    row.max_tool_distance_mm = finite(tracking.max_tool_distance_mm);
    row.p95_tool_distance_mm = finite(tracking.p95_tool_distance_mm);
    row.reached_pct = finite(tracking.reached_pct);
    row.mean_orientation_error_deg = finite(tracking.mean_orientation_error_deg);
    row.limit_violations = Some(tracking.limit_violations as u64);
    row.collisions = Some(tracking.collisions as u64);
    row.cycle_time_s = finite(tracking.cycle_time_s);
    if let Some(dir) = export_dir {
        export_robot(dir, &row.object, &path, &tracking).map_err(|e| format!("{e:#}"))?;
    }
    Ok(())
}
