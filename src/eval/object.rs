//! The pipeline for one object: load and repair, find the halving plane, and fill in a [`Row`].
//! Any failure becomes the row's error (prefixed with the file), never a panic of the batch.

use std::path::Path;
use std::time::Instant;

use super::{EvalConfig, Row};
use crate::mesh;
use crate::plane::find_halving_plane;

/// Evaluates the object in `path` under the name `object`.
pub fn evaluate_object(path: &Path, object: &str, config: &EvalConfig) -> Row {
    let started = Instant::now();
    let file = path.display().to_string();
    let mut row = Row::new(object, &file);
    if let Err(message) = run_pipeline(path, config, &mut row) {
        row.fail(format!("{file}: {message}"));
    }
    row.total_ms = Some(started.elapsed().as_secs_f64() * 1e3);
    row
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
    Ok(())
}
