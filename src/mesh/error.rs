//! Why a mesh could not be loaded or repaired. Every variant says what is wrong and what to do;
//! the evaluation row prefixes the file name.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum MeshError {
    #[error("file not found; check the path")]
    NotFound,
    #[error("cannot read the file: {reason}")]
    Unreadable { reason: String },
    #[error("not an OBJ file ({reason}); cutsim reads Wavefront OBJ text with 'v' and 'f' lines")]
    NotObj { reason: String },
    #[error("the file has no faces (found {vertices} vertices); an OBJ mesh needs 'f' lines")]
    NoFaces { vertices: usize },
    #[error("vertex {vertex} has a non-finite coordinate ({x}, {y}, {z}); fix or remove it in the file")]
    NonFinite { vertex: usize, x: f64, y: f64, z: f64 },
    #[error("a face refers to a vertex that does not exist (index out of range); re-export the file")]
    IndexOutOfRange,
    #[error("no triangle with non-zero area is left after removing {dropped} degenerate ones")]
    AllDegenerate { dropped: usize },
    #[error("the enclosed volume is zero ({volume:e}) — the mesh is flat or its faces cancel; a solid object is needed")]
    ZeroVolume { volume: f64 },
    #[error("{shells} shell(s) cannot be oriented consistently (a Möbius-like surface); such a surface bounds no solid")]
    NonOrientable { shells: usize },
    #[error("a hole cannot be closed: {reason}; close the mesh in a modelling tool")]
    HoleNotClosable { reason: String },
}
