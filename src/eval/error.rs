//! Why one object failed, typed by stage: the stages' own error types where they have them, their
//! messages otherwise. The stage becomes the row's `error_stage` and the message its `error`
//! (a failed export is the batch's, stage `export`).

use thiserror::Error;

use crate::cut::CutError;
use crate::mesh::MeshError;
use crate::record::Stage;

/// An object's failure, by the pipeline stage it happened in.
#[derive(Debug, Error)]
pub(crate) enum EvalError {
    /// Reading, welding or repairing the mesh.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// No halving plane gives a closed cut.
    #[error("{0}")]
    Plane(String),
    /// The cut along the plane failed.
    #[error(transparent)]
    Cut(#[from] CutError),
    /// The loops give no usable needle path.
    #[error("{0}")]
    Path(String),
    /// Placement, planning or tracking failed.
    #[error("{0}")]
    Robot(String),
    /// A bug: a panic caught in `stage`, with its message.
    #[error("internal error ({message}); please report it with this file")]
    Internal {
        /// Where it happened.
        stage: Stage,
        /// The panic's message.
        message: String,
    },
}

impl EvalError {
    /// The stage the object failed in.
    pub(crate) fn stage(&self) -> Stage {
        match self {
            Self::Mesh(_) => Stage::Load,
            Self::Plane(_) => Stage::Plane,
            Self::Cut(_) => Stage::Cut,
            Self::Path(_) => Stage::Path,
            Self::Robot(_) => Stage::Robot,
            Self::Internal { stage, .. } => *stage,
        }
    }
}
