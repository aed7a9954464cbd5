//! The mesh file formats cutsim reads ([`FORMATS`], one row each), and how it tells them apart.
//! The content decides first (a GLB's `glTF` magic with its length field equal to the file's, a
//! binary STL's size of exactly 84 + 50·n bytes, then `ply`, `OFF`, `solid … facet`, a glTF JSON
//! object), because extensions lie: binary STLs often begin with `solid`, and datasets rename
//! files. Only a file the content does not settle goes by its extension, and anything else is read
//! as OBJ. Each reader turns bytes into a raw [`Mesh`] and nothing more.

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

/// Everything cutsim knows of one format. A new format is its reader's file plus a variant of
/// [`Format`] and a row of [`FORMATS`]; detection, the extension list of the directory search,
/// messages and parsing all read the table.
pub(crate) struct FormatSpec {
    pub(crate) format: Format,
    /// The name messages use.
    pub(crate) name: &'static str,
    /// File extensions, lower case (a directory is searched for them, compared without case).
    pub(crate) extensions: &'static [&'static str],
    /// The up axis the format's files have unless told otherwise.
    pub(crate) up: Axis,
    /// Bytes parsing holds per file byte besides the file (measured on the 327,680-triangle
    /// icosphere: 3.9 for GLB, whose f32 positions become f64, 1.55 for OBJ, at most 1.7 for the
    /// rest), with a margin.
    pub(crate) parse_bytes_per_byte: usize,
    /// A test on the whole file that settles the format before any header text is read: a length
    /// or size field that matches the file's size exactly.
    pub(crate) settles: Option<fn(&[u8]) -> bool>,
    /// A test of the file's start (byte-order mark stripped) by its header text.
    pub(crate) header: Option<fn(&[u8]) -> bool>,
    /// The reader: bytes, the file's path (a glTF's external buffers are found from it) and the
    /// input cap in MB, which those buffers share.
    pub(crate) read: fn(&[u8], &Path, u64) -> Result<Mesh, MeshError>,
}

/// The formats, in detection order. The `settles` tests run first, in this order, then the
/// `header` tests (their header texts exclude one another), then the extension; anything else is
/// read as OBJ. A GLB's length field or a binary STL's size of exactly 84 + 50·n settles the format
/// before any header text does: an STL's 80 free header bytes may begin with `ply`, `OFF` or `glTF`.
pub(crate) const FORMATS: [FormatSpec; 5] = [
    FormatSpec {
        format: Format::Gltf,
        name: "glTF",
        extensions: &["gltf", "glb"],
        // Its specification says y is up.
        up: Axis::Y,
        parse_bytes_per_byte: 5,
        settles: Some(gltf::is_glb),
        header: Some(gltf::has_json_header),
        read: gltf::parse_gltf,
    },
    FormatSpec {
        format: Format::Stl,
        name: "STL",
        extensions: &["stl"],
        // The formats without a rule: CAD tools and scanners write z-up.
        up: Axis::Z,
        parse_bytes_per_byte: 2,
        settles: Some(stl::is_binary_stl),
        header: Some(stl::has_ascii_header),
        read: |bytes, _, _| stl::parse_stl(bytes),
    },
    FormatSpec {
        format: Format::Ply,
        name: "PLY",
        extensions: &["ply"],
        up: Axis::Z,
        parse_bytes_per_byte: 2,
        settles: None,
        header: Some(ply::has_ply_header),
        read: |bytes, _, _| ply::parse_ply(bytes),
    },
    FormatSpec {
        format: Format::Off,
        name: "OFF",
        extensions: &["off"],
        up: Axis::Z,
        parse_bytes_per_byte: 2,
        settles: None,
        header: Some(|start| off::has_off_header(start.trim_ascii_start())),
        read: |bytes, _, _| off::parse_off(bytes),
    },
    FormatSpec {
        format: Format::Obj,
        name: "OBJ",
        extensions: &["obj"],
        up: Axis::Z,
        parse_bytes_per_byte: 2,
        settles: None,
        header: None,
        read: |bytes, _, _| obj::parse_obj(bytes),
    },
];

impl Format {
    /// The format's row of [`FORMATS`].
    pub(crate) fn spec(self) -> &'static FormatSpec {
        FORMATS.iter().find(|f| f.format == self).expect("every format has a row")
    }

    /// The up axis the format's files have unless told otherwise.
    pub(crate) fn up(self) -> Axis {
        self.spec().up
    }

    /// The name messages use.
    pub(crate) fn name(self) -> &'static str {
        self.spec().name
    }
}

/// Every file extension of [`FORMATS`], lower case.
pub(crate) fn extensions() -> impl Iterator<Item = &'static str> {
    FORMATS.iter().flat_map(|f| f.extensions.iter().copied())
}

/// The format of `bytes`, from their content first and then from `path`'s extension.
pub(crate) fn detect(bytes: &[u8], path: &Path) -> Format {
    let start = text::strip_bom(bytes);
    let by_content = FORMATS
        .iter()
        .find(|f| f.settles.is_some_and(|settles| settles(bytes)))
        .or_else(|| FORMATS.iter().find(|f| f.header.is_some_and(|header| header(start))));
    by_content.map(|f| f.format).or_else(|| from_extension(path)).unwrap_or(Format::Obj)
}

/// The format an extension names, if it names one.
pub(crate) fn from_extension(path: &Path) -> Option<Format> {
    let extension = path.extension()?.to_str()?.to_ascii_lowercase();
    FORMATS.iter().find(|f| f.extensions.contains(&extension.as_str())).map(|f| f.format)
}

/// Reads `bytes` as `format`. `path` locates a glTF's external buffers, which share the cap of
/// `max_input_mb` with `bytes`.
pub(crate) fn parse(bytes: &[u8], format: Format, path: &Path, max_input_mb: u64) -> Result<Mesh, MeshError> {
    let spec = format.spec();
    super::buffer::headroom(bytes.len().saturating_mul(spec.parse_bytes_per_byte), "parse of the file")?;
    (spec.read)(bytes, path, max_input_mb)
}

/// The error of a file that claims `format` but breaks its rules.
pub(crate) fn malformed(format: Format, reason: impl Into<String>) -> MeshError {
    MeshError::Malformed { format: format.name(), reason: reason.into() }
}

#[cfg(test)]
mod tests;
