//! The results of a run as data: one [`Row`] per object and the [`RunRecord`] around them. This is
//! the output contract: `eval` fills rows, `report` formats them, `check` judges them, and none of
//! those three knows the others. Field names come from `Row`'s own serde form ([`row_field_names`]),
//! so CSV columns, JSON keys and `check` metric names cannot drift apart.

mod fields;
mod row;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub(crate) use fields::{row_field_names, row_fields, without_negative_zeros};
pub(crate) use row::{Row, Status};

/// The name every `metrics.json` carries in its `tool` field.
pub(crate) const TOOL: &str = "cutsim";

/// Everything one `eval` run writes to `metrics.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RunRecord {
    /// Always [`TOOL`].
    pub tool: String,
    /// The cutsim version that wrote the run.
    pub version: String,
    /// The evaluation settings, as the `EvalConfig` serialises them.
    pub config: serde_json::Value,
    /// One row per input, in input order.
    pub objects: Vec<Row>,
}

impl RunRecord {
    /// A record of this cutsim build with `config` and `objects`.
    pub(crate) fn new(config: serde_json::Value, objects: Vec<Row>) -> Self {
        Self { tool: TOOL.into(), version: env!("CARGO_PKG_VERSION").into(), config, objects }
    }
}

/// Why a `metrics.json` could not be read back.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum ReadRunError {
    /// The file could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        message: String,
    },
    /// The file is not a run record.
    #[error(
        "{} is not a cutsim metrics.json (expected {{\"tool\", \"version\", \"config\", \"objects\"}}): {message}",
        path.display()
    )]
    NotARun {
        /// The file.
        path: PathBuf,
        /// What the JSON parser said.
        message: String,
    },
}

/// Reads a `metrics.json` written by `eval`; errors name the file.
pub(crate) fn read_run(path: &Path) -> Result<RunRecord, ReadRunError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ReadRunError::Read { path: path.to_path_buf(), message: e.to_string() })?;
    serde_json::from_str(&text)
        .map_err(|e| ReadRunError::NotARun { path: path.to_path_buf(), message: e.to_string() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn read_run_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.json");
        std::fs::write(&path, "{\"tool\": 1}").unwrap();
        let message = format!("{:#}", read_run(&path).unwrap_err());
        assert!(message.contains(&path.display().to_string()), "{message}");
        let missing = dir.path().join("absent.json");
        let message = format!("{:#}", read_run(&missing).unwrap_err());
        assert!(message.contains("absent.json"), "{message}");
    }

    #[test]
    fn a_record_round_trips_through_json() {
        let mut row = Row::new("cube", "objects/cube.obj");
        row.re_v_pct = Some(1.2345678901234e-13);
        let run = RunRecord::new(serde_json::json!({"plane": "exact"}), vec![row]);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.json");
        std::fs::write(&path, serde_json::to_vec(&run).unwrap()).unwrap();
        assert_eq!(read_run(&path).unwrap(), run);
        assert_eq!(run.tool, TOOL);
    }
}
