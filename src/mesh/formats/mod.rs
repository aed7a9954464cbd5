//! The mesh file formats cutsim reads, and how it tells them apart. The content decides first
//! (a GLB's `glTF` magic with its length field equal to the file's, a binary STL's size of
//! exactly 84 + 50·n bytes, then `ply`, `OFF`, `solid … facet`, a glTF JSON object), because extensions lie: binary STLs often begin with `solid`, and
//! datasets rename files. Only a file the content does not settle goes by its extension, and
//! anything else is read as OBJ. Each reader turns bytes into a raw [`Mesh`] and nothing more.

use std::path::Path;

use super::{Axis, Mesh, MeshError};

mod gltf;
mod gltf_buffers;
pub(crate) mod obj;
mod off;
mod ply;
mod stl;
pub(crate) mod text;
pub mod write;

/// The file extensions a directory is searched for (compared without case).
pub(crate) const EXTENSIONS: [&str; 6] = ["obj", "stl", "ply", "off", "gltf", "glb"];

/// A format cutsim reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    /// Wavefront OBJ text.
    Obj,
    /// STL, binary or ASCII.
    Stl,
    /// PLY, ASCII or binary of either byte order.
    Ply,
    /// Object File Format (ModelNet).
    Off,
    /// glTF 2.0, JSON (`.gltf`) or binary (`.glb`).
    Gltf,
}

impl Format {
    /// The up axis the format's files have unless told otherwise: y for glTF (its specification
    /// says so), z for the rest (they have no rule; CAD tools and scanners write z-up).
    pub(crate) fn up(self) -> Axis {
        if self == Self::Gltf {
            Axis::Y
        } else {
            Axis::Z
        }
    }

    /// The name messages use.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Self::Obj => "OBJ",
            Self::Stl => "STL",
            Self::Ply => "PLY",
            Self::Off => "OFF",
            Self::Gltf => "glTF",
        }
    }
}

/// The format of `bytes`, from their content first and then from `path`'s extension.
pub(crate) fn detect(bytes: &[u8], path: &Path) -> Format {
    let start = text::strip_bom(bytes);
    let text_start = start.trim_ascii_start();
    // A GLB's length field is the file's length; a binary STL's size is exactly 84 + 50·n for the
    // count n it declares. Either settles the format before any header text does: an STL's 80
    // free header bytes may begin with `ply`, `OFF` or `glTF`.
    let glb_length = bytes.get(8..12).map(|l| u32::from_le_bytes([l[0], l[1], l[2], l[3]]) as usize);
    if bytes.starts_with(b"glTF") && glb_length == Some(bytes.len()) {
        Format::Gltf
    } else if stl::is_binary_stl(bytes) {
        Format::Stl
    } else if start.starts_with(b"ply") && matches!(start.get(3), Some(b'\n' | b'\r')) {
        Format::Ply
    } else if off::has_off_header(text_start) {
        Format::Off
    } else if text_start.starts_with(b"solid")
        && memchr::memmem::find(&start[..start.len().min(4096)], b"facet").is_some()
    {
        Format::Stl
    } else if text_start.starts_with(b"{") && memchr::memmem::find(start, b"\"asset\"").is_some() {
        Format::Gltf
    } else {
        from_extension(path).unwrap_or(Format::Obj)
    }
}

/// The format an extension names, if it names one.
pub(crate) fn from_extension(path: &Path) -> Option<Format> {
    let extension = path.extension()?.to_str()?.to_ascii_lowercase();
    Some(match extension.as_str() {
        "obj" => Format::Obj,
        "stl" => Format::Stl,
        "ply" => Format::Ply,
        "off" => Format::Off,
        "gltf" | "glb" => Format::Gltf,
        _ => return None,
    })
}

/// Reads `bytes` as `format`. `path` locates a glTF's external buffers, which share the cap of
/// `max_input_mb` with `bytes`.
pub(crate) fn parse(bytes: &[u8], format: Format, path: &Path, max_input_mb: u64) -> Result<Mesh, MeshError> {
    // Parsing holds up to this many bytes per file byte besides the file (measured on the
    // 327,680-triangle icosphere: 3.9 for GLB, whose f32 positions become f64, 1.55 for OBJ, at
    // most 1.7 for the rest), with a margin.
    let per_byte = if format == Format::Gltf { 5 } else { 2 };
    super::buffer::headroom(bytes.len().saturating_mul(per_byte), "parse of the file")?;
    match format {
        Format::Obj => obj::parse_obj(bytes),
        Format::Stl => stl::parse_stl(bytes),
        Format::Ply => ply::parse_ply(bytes),
        Format::Off => off::parse_off(bytes),
        Format::Gltf => gltf::parse_gltf(bytes, path, max_input_mb),
    }
}

/// The error of a file that claims `format` but breaks its rules.
pub(crate) fn malformed(format: Format, reason: impl Into<String>) -> MeshError {
    MeshError::Malformed { format: format.name(), reason: reason.into() }
}

#[cfg(test)]
mod tests;
