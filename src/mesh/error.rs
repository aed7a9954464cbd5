//! Why a mesh could not be loaded or repaired. Every variant says what is wrong and what to do;
//! the evaluation row prefixes the file name.

use thiserror::Error;

/// Why a mesh file gives no solid to cut. The fields are the numbers the message quotes.
#[derive(Debug, Clone, PartialEq, Error)]
#[allow(missing_docs)] // Each field is named in its variant's message.
pub enum MeshError {
    /// The path does not exist.
    #[error("file not found; check the path")]
    NotFound,
    /// The operating system refused to read it.
    #[error("cannot read the file: {reason}")]
    Unreadable { reason: String },
    /// Not a regular file: a directory, a FIFO, a socket or a device, which could block or never end.
    #[error("not a regular file (it is a {kind}); give a mesh file, cutsim does not read pipes or devices")]
    NotRegular { kind: &'static str },
    /// Bigger than the input cap, refused before reading.
    #[error("the file is {megabytes} MB, over the input cap of {limit} MB; raise it with --max-input-mb")]
    TooLarge { megabytes: u64, limit: u64 },
    /// A glTF buffer URI cutsim will not follow: absolute, with a scheme, leading out of the glTF's
    /// folder, or naming something that is not a regular file there.
    #[error("glTF buffer URI '{uri}' {reason}; a glTF may read only regular files in its own folder (relative URIs) and data: URIs: move the buffer beside the .gltf or pack the file into a .glb")]
    BufferUri { uri: String, reason: String },
    /// The glTF file and the external buffers it needs are together over the input cap.
    #[error("the glTF and its buffer files are {megabytes} MB, over the input cap of {limit} MB; raise it with --max-input-mb")]
    BuffersTooLarge { megabytes: u64, limit: u64 },
    /// Read as OBJ (nothing in it says another format), but it is not OBJ text.
    #[error(
        "not an OBJ file ({reason}); cutsim reads OBJ, STL, PLY, OFF and glTF/GLB, told apart by their content"
    )]
    NotObj { reason: String },
    /// A file of a known format that breaks that format's rules.
    #[error("not a valid {format} file ({reason}); re-export it")]
    Malformed { format: &'static str, reason: String },
    /// A valid file that uses a feature cutsim does not read; the text says what to do.
    #[error("{reason}")]
    Unsupported { reason: String },
    /// Vertices but no faces.
    #[error("the file has no faces (found {vertices} vertices); a solid needs faces ('f' lines in OBJ)")]
    NoFaces { vertices: usize },
    /// A NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite coordinate ({x}, {y}, {z}); fix or remove it in the file")]
    NonFinite { vertex: usize, x: f64, y: f64, z: f64 },
    /// A face index past the vertex list.
    #[error("a face refers to a vertex that does not exist (index out of range); re-export the file")]
    IndexOutOfRange,
    /// Every triangle had zero area.
    #[error("no triangle with non-zero area is left after removing {dropped} degenerate ones")]
    AllDegenerate { dropped: usize },
    /// The surface encloses no volume.
    #[error("the enclosed volume is zero ({volume:e}) — the mesh is flat or its faces cancel; a solid object is needed")]
    ZeroVolume { volume: f64 },
    /// A shell with no consistent orientation.
    #[error("{shells} shell(s) cannot be oriented consistently (a Möbius-like surface); such a surface bounds no solid")]
    NonOrientable { shells: usize },
    /// A mesh-sized buffer could not be allocated.
    #[error(
        "not enough memory for the {what} ({} MB); split the mesh or evaluate it on a larger machine",
        .bytes.div_ceil(1_000_000)
    )]
    OutOfMemory { what: &'static str, bytes: usize },
    /// Coordinates whose size, or the object's volume, f64 cannot carry.
    #[error("{reason}; rescale the file's coordinates (to metres or millimetres, say)")]
    OutOfRange { reason: String },
    /// An open surface whose holes are too big to be a solid's missing patches.
    #[error(
        "not a closed solid: an open surface with {boundary_edges} boundary edges in {loops} loops, whose holes \
         would need {invented_pct:.1} % of its area invented to close (cutsim fills holes up to {limit_pct} %); a \
         range scan, a cloth or a single sheet bounds no volume to halve: give a closed solid, or close it in a \
         modelling tool"
    )]
    NotASolid { boundary_edges: usize, loops: usize, invented_pct: f64, limit_pct: f64 },
    /// The solid of a self-intersecting or overlapping surface could not be rebuilt.
    #[error("the surface intersects itself and its solid could not be resolved: {reason}; repair the mesh in a modelling tool")]
    Unresolvable { reason: String },
    /// A boundary loop that hole filling cannot close.
    #[error("a hole cannot be closed: {reason}; close the mesh in a modelling tool")]
    HoleNotClosable { reason: String },
}
