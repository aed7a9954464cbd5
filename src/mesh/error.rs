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
    /// It is not OBJ text.
    #[error("not an OBJ file ({reason}); cutsim reads Wavefront OBJ text with 'v' and 'f' lines")]
    NotObj { reason: String },
    /// Vertices but no faces.
    #[error("the file has no faces (found {vertices} vertices); an OBJ mesh needs 'f' lines")]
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
        "not enough memory for the {what} ({bytes} bytes); split the mesh or evaluate it on a larger machine"
    )]
    OutOfMemory { what: &'static str, bytes: usize },
    /// A boundary loop that hole filling cannot close.
    #[error("a hole cannot be closed: {reason}; close the mesh in a modelling tool")]
    HoleNotClosable { reason: String },
}
