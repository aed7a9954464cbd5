//! Writing Wavefront OBJ (reading is in `formats::obj`): a plain `v`/`f` listing with full f64
//! precision, so a saved half loads back bit for bit.

use std::io::{self, Write};
use std::path::Path;

use super::Mesh;

/// Writes `mesh` as OBJ text (1-based indices) with a comment line on top.
pub(crate) fn write_obj(mesh: &Mesh, comment: &str, out: &mut impl Write) -> io::Result<()> {
    for line in comment.lines() {
        writeln!(out, "# {line}")?;
    }
    for p in &mesh.positions {
        writeln!(out, "v {:?} {:?} {:?}", p.x, p.y, p.z)?;
    }
    for [a, b, c] in &mesh.triangles {
        writeln!(out, "f {} {} {}", a + 1, b + 1, c + 1)?;
    }
    Ok(())
}

/// Writes `mesh` to the file `path` as OBJ.
pub fn save_obj(mesh: &Mesh, comment: &str, path: &Path) -> io::Result<()> {
    let mut out = io::BufWriter::new(std::fs::File::create(path)?);
    write_obj(mesh, comment, &mut out)?;
    out.flush()
}
