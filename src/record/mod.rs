//! The results of a run as data: one [`Row`] per object and the [`RunRecord`] around them. This is
//! the output contract: `eval` fills rows, `report` formats them, `check` judges them, and none of
//! those three knows the others. Field names come from `Row`'s own serde form ([`row_field_names`]),
//! so CSV columns, JSON keys and `check` metric names cannot drift apart.

mod fields;
mod merge;
mod row;
mod seal;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub(crate) use fields::{row_field_names, row_fields, without_negative_zeros};
pub(crate) use merge::merge_runs;
pub(crate) use row::{Row, SkippedReason, Stage, Status};
#[cfg(test)]
pub(crate) use seal::SEAL_KEY;
pub(crate) use seal::{sealed_line, JournalRow};

/// The name every `metrics.json` carries in its `tool` field.
pub(crate) const TOOL: &str = "cutsim";

/// The layout of `metrics.json` this build writes. 1 is the layout before the field existed
/// (`tool`, `version`, `config`, `objects`); 2 added `complete`, the start and end times, `shard`
/// and the inputs' sizes and hashes. A reader refuses a newer schema than its own.
pub(crate) const SCHEMA_VERSION: u32 = 2;

/// Everything one `eval` run writes to `metrics.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RunRecord {
    /// Always [`TOOL`].
    pub tool: String,
    /// [`SCHEMA_VERSION`] of the writer; 1 when the file predates the field.
    #[serde(default = "legacy_schema")]
    pub schema_version: u32,
    /// The cutsim version that wrote the run.
    pub version: String,
    /// True only in the file written after the last object: a run that was killed, or is still
    /// going, says `false`. Absent (an old file) reads as `false`.
    #[serde(default)]
    pub complete: bool,
    /// When the run started and ended, RFC 3339 UTC; `finished` is `None` until it is complete.
    #[serde(default)]
    pub started: Option<String>,
    /// When the last object was written.
    #[serde(default)]
    pub finished: Option<String>,
    /// The evaluation settings, as the `EvalConfig` serialises them.
    pub config: serde_json::Value,
    /// Which part of a sharded batch this run is (`--shard I/N`); absent for a whole batch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<ShardRecord>,
    /// The folders whose `<object>.glb` scenes `report.html` embeds, searched in order: the run's
    /// `--export`, then, with `--resume`, the earlier run's (for the rows it reused). Absent when
    /// nothing was exported.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scenes: Vec<String>,
    /// One row per input, in input order.
    pub objects: Vec<Row>,
}

/// What `merge` needs to know about one shard of a batch.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct ShardRecord {
    /// This shard's number, from 0.
    pub index: u32,
    /// How many shards the batch has.
    pub count: u32,
    /// How many inputs the whole batch has.
    pub inputs: u64,
    /// For each row of `objects`, its place among the whole batch's inputs.
    pub positions: Vec<u64>,
}

fn legacy_schema() -> u32 {
    1
}

impl RunRecord {
    /// An incomplete record of this cutsim build with `config` and `objects` and no times.
    pub(crate) fn new(config: serde_json::Value, objects: Vec<Row>) -> Self {
        Self {
            tool: TOOL.into(),
            schema_version: SCHEMA_VERSION,
            version: env!("CARGO_PKG_VERSION").into(),
            complete: false,
            started: None,
            finished: None,
            config,
            shard: None,
            scenes: Vec::new(),
            objects,
        }
    }

    /// This record with other rows: the same run, a different moment.
    pub(crate) fn with_objects(&self, objects: Vec<Row>) -> Self {
        Self {
            tool: self.tool.clone(),
            schema_version: self.schema_version,
            version: self.version.clone(),
            complete: self.complete,
            started: self.started.clone(),
            finished: self.finished.clone(),
            config: self.config.clone(),
            shard: self.shard.clone(),
            scenes: self.scenes.clone(),
            objects,
        }
    }
}

/// Now as RFC 3339 UTC to the second (`2026-12-12T18:08:41Z`).
pub(crate) fn now_utc() -> String {
    humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string()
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
    /// The file is a JSON record of another tool, or of a newer cutsim.
    #[error("{} {message}", path.display())]
    Foreign {
        /// The file.
        path: PathBuf,
        /// Whose it is.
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
    let run: RunRecord = serde_json::from_str(&text)
        .map_err(|e| ReadRunError::NotARun { path: path.to_path_buf(), message: e.to_string() })?;
    let foreign = |message: String| ReadRunError::Foreign { path: path.to_path_buf(), message };
    if run.tool != TOOL {
        return Err(foreign(format!(
            "was written by `{}`, not by {TOOL}; give the metrics.json of a `cutsim eval` run",
            run.tool
        )));
    }
    if run.schema_version > SCHEMA_VERSION {
        return Err(foreign(format!(
            "has schema_version {}, newer than this cutsim {} reads ({SCHEMA_VERSION}); use a newer cutsim",
            run.schema_version,
            env!("CARGO_PKG_VERSION")
        )));
    }
    Ok(run)
}

/// The rows of a `metrics.jsonl` journal, in the order they were written, each with whether its
/// seal verifies for `config` (see [`seal`]). A torn last line (the writer was killed mid-line)
/// is left out: it is an object that was in flight.
pub(crate) fn read_journal(path: &Path, config: &serde_json::Value) -> std::io::Result<Vec<JournalRow>> {
    let text = std::fs::read_to_string(path)?;
    Ok(text.lines().filter_map(|line| seal::open_line(line, config)).collect())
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
    fn another_tools_json_and_a_newer_schema_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.json");
        let mut run = RunRecord::new(serde_json::json!({}), Vec::new());
        run.tool = "othertool".into();
        std::fs::write(&path, serde_json::to_vec(&run).unwrap()).unwrap();
        let message = read_run(&path).unwrap_err().to_string();
        assert!(message.contains("`othertool`, not by cutsim"), "{message}");
        run.tool = TOOL.into();
        run.schema_version = SCHEMA_VERSION + 1;
        std::fs::write(&path, serde_json::to_vec(&run).unwrap()).unwrap();
        assert!(read_run(&path).unwrap_err().to_string().contains("newer"));
    }

    #[test]
    fn an_old_record_reads_as_schema_1_and_incomplete() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.json");
        std::fs::write(&path, r#"{"tool": "cutsim", "version": "0.1.0", "config": null, "objects": []}"#)
            .unwrap();
        let run = read_run(&path).unwrap();
        assert_eq!((run.schema_version, run.complete, run.started), (1, false, None));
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
