//! `--resume`: finish a batch that was killed (or extend one) without evaluating again what is
//! already done. A previous row is reused when it is `ok`, its journal line's seal verifies (the
//! line is as this config's run wrote it), its input's path, size and SHA-256 are unchanged, and
//! the previous run had the same config; every other input is evaluated. The rows come from the
//! journal (`metrics.jsonl`), which a killed run leaves whole up to its last finished object; the
//! config from `metrics.json`, which every run writes before its first object. Reused rows keep
//! their old timings; everything else is what a fresh run writes. Their 3D views stay: the report
//! embeds a reused row's scene from the earlier run's export folder when this run writes none.

use std::path::{Path, PathBuf};

use anyhow::Result;
use rustc_hash::FxHashMap;
use serde_json::Value;

use super::batch::Input;
use super::identity::InputIdentity;
use crate::record::{read_journal, read_run, JournalRow, Row, Status};
use crate::report::Format;

/// The reusable rows of an earlier run in the same folder.
#[derive(Debug, Default)]
pub(crate) struct Resume {
    /// The earlier ok rows, one per object, in journal order.
    carried: Vec<Row>,
    by_object: FxHashMap<String, usize>,
    /// Why nothing can be reused, when that is so.
    pub note: Option<String>,
    /// The objects whose journal rows do not verify (edited, or of an older cutsim): they are
    /// evaluated again.
    pub unverified: Vec<String>,
    /// The earlier run's scene folders (`scenes` in its metrics.json), for the reused rows.
    pub scenes: Vec<PathBuf>,
}

impl Resume {
    /// The reusable rows in `dir` for a run with `config`. No earlier run, or one with another
    /// config, gives nothing to reuse and says why in `note`.
    pub(crate) fn load(dir: &Path, config: &Value) -> Result<Self> {
        let metrics = dir.join(Format::Json.file_name());
        if !metrics.exists() {
            return Ok(Self::nothing(format!("no earlier run in {}", dir.display())));
        }
        let previous = read_run(&metrics)?;
        if &previous.config != config {
            let views = if previous.scenes.is_empty() { "" } else { " (and none of its 3D views)" };
            return Ok(Self::nothing(format!(
                "the earlier run in {} had another config; evaluating every object{views}",
                dir.display()
            )));
        }
        let scenes = previous.scenes.iter().map(PathBuf::from).collect();
        let journal = dir.join(Format::Jsonl.file_name());
        let Ok(rows) = read_journal(&journal, config) else {
            // Only the journal's rows carry seals: metrics.json alone gives nothing to reuse.
            return Ok(Self::nothing(format!(
                "no journal {} to reuse rows from; evaluating every object",
                journal.display()
            )));
        };
        // Later lines win: a journal carried through an earlier resume may have an object twice.
        let mut latest: Vec<JournalRow> = Vec::new();
        let mut place: FxHashMap<String, usize> = FxHashMap::default();
        for read in rows {
            match place.get(&read.row.object) {
                Some(&k) => latest[k] = read,
                None => {
                    place.insert(read.row.object.clone(), latest.len());
                    latest.push(read);
                }
            }
        }
        let mut carried: Vec<Row> = Vec::new();
        let mut unverified: Vec<String> = Vec::new();
        for read in latest.into_iter().filter(|r| r.row.status == Status::Ok) {
            if read.verified {
                carried.push(read.row);
            } else {
                unverified.push(read.row.object);
            }
        }
        let by_object = carried.iter().enumerate().map(|(k, row)| (row.object.clone(), k)).collect();
        Ok(Self { carried, by_object, note: None, unverified, scenes })
    }

    /// The earlier rows that may be reused, to keep in the new journal from its start.
    pub(crate) fn carried(&self) -> &[Row] {
        &self.carried
    }

    fn nothing(note: String) -> Self {
        Self { note: Some(note), ..Self::default() }
    }

    /// The earlier row of `input`, if it can stand for a new evaluation.
    pub(crate) fn reuse(&self, input: &Input, identity: Option<&InputIdentity>) -> Option<Row> {
        let identity = identity?;
        let row = &self.carried[*self.by_object.get(&input.object)?];
        let same = row.file == input.path.display().to_string()
            && row.input_bytes == Some(identity.bytes)
            && row.input_sha256.as_deref() == Some(identity.sha256.as_str());
        same.then(|| row.clone())
    }
}
