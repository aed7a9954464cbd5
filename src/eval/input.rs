//! One object's file as the user has it: read and turned z-up from its up axis (`--up`, else its
//! format's: y for glTF, z for the rest), with the axis recorded in the row, so that the same model
//! written y-up as GLB and z-up as STL gives the same row.

use super::object::Source;
use super::EvalConfig;
use crate::mesh::load::check_raw;
use crate::mesh::{read_mesh_z_up, Axis, Mesh, MeshError};
use crate::record::Row;

/// The raw mesh of `source`, z-up; sets `row.input_up`. A mesh in memory is checked as a file's
/// mesh is (faces, indices, finite coordinates) and taken as z-up unless `--up` says otherwise.
pub(super) fn read_z_up(source: Source, config: &EvalConfig, row: &mut Row) -> Result<Mesh, MeshError> {
    let (mesh, up) = match source {
        Source::File(path) => read_mesh_z_up(path, config.max_input_mb, config.up)?,
        Source::Mesh(mut mesh) => {
            check_raw(&mesh)?;
            let up = config.up.unwrap_or(Axis::Z);
            up.turn_to_z_up(&mut mesh);
            (mesh, up)
        }
    };
    row.input_up = Some(up.as_str().into());
    Ok(mesh)
}
