//! One object's file as the user has it: read and turned z-up from its up axis (`--up`, else its
//! format's: y for glTF, z for the rest), with the axis recorded in the row, so that the same model
//! written y-up as GLB and z-up as STL gives the same row.

use crate::mesh::MeshError;
use std::path::Path;

use super::EvalConfig;
use crate::mesh::{read_mesh_z_up, Mesh};
use crate::record::Row;

/// The raw mesh of `path`, z-up; sets `row.input_up`.
pub(super) fn read_z_up(path: &Path, config: &EvalConfig, row: &mut Row) -> Result<Mesh, MeshError> {
    let (mesh, up) = read_mesh_z_up(path, config.max_input_mb, config.up)?;
    row.input_up = Some(up.as_str().into());
    Ok(mesh)
}
