//! Output formats for one run: every exporter turns a whole [`RunRecord`] into bytes and knows
//! nothing of files. A run's folder ([`RunOutput`]) grows `metrics.jsonl` and `metrics.csv` by a
//! line per finished object ([`journal`]) and rewrites the whole-run files (`metrics.json`,
//! `report.md`, the plots) only now and then and at the end, so a batch costs the same per object
//! whatever its length. Whole files are replaced by rename from a temporary in the same
//! directory: a crash mid-write leaves the previous complete file, never half of a new one.
//! A new format is one file here plus one arm in [`Format`].

pub(crate) mod csv;
pub(crate) mod html;
mod journal;
pub(crate) mod json;
pub(crate) mod jsonl;
mod lock;
pub(crate) mod markdown;
mod objects;
mod output;
pub(crate) mod plot;
mod scene;
pub(crate) mod thesis;

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::record::RunRecord;

pub(crate) use lock::FolderLock;
pub(crate) use objects::{export_cut, export_robot};
pub(crate) use output::RunOutput;
pub(crate) use scene::{export_scene, ObjectScene, SceneMotion};

/// Turns a run into the bytes of one output file.
pub(crate) trait Exporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>>;
}

/// The formats cutsim writes, each with its fixed file name under the results directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    Csv,
    Jsonl,
    Json,
    Markdown,
    Svg,
}

impl Format {
    /// All formats, in the order [`write_all`] writes them: `metrics.json` last, so that a
    /// `complete: true` there means every other file is complete too.
    pub(crate) const ALL: [Format; 5] =
        [Format::Csv, Format::Jsonl, Format::Markdown, Format::Svg, Format::Json];

    /// The formats appended row by row during a run; the others are written whole.
    pub(crate) fn is_appended(self) -> bool {
        matches!(self, Format::Csv | Format::Jsonl)
    }

    /// The file name inside the results directory (docs/design.md, "Outputs").
    pub(crate) fn file_name(self) -> &'static str {
        match self {
            Format::Csv => "metrics.csv",
            Format::Jsonl => "metrics.jsonl",
            Format::Json => "metrics.json",
            Format::Markdown => "report.md",
            Format::Svg => "plane_time.svg",
        }
    }

    pub(crate) fn exporter(self) -> Box<dyn Exporter> {
        match self {
            Format::Csv => Box::new(csv::CsvExporter),
            Format::Jsonl => Box::new(jsonl::JsonlExporter),
            Format::Json => Box::new(json::JsonExporter),
            Format::Markdown => Box::new(markdown::MarkdownExporter),
            Format::Svg => Box::new(plot::PlaneTimePlot),
        }
    }
}

/// Writes every format into `out_dir` (created if missing), each replaced whole.
pub(crate) fn write_all(run: &RunRecord, out_dir: &Path) -> anyhow::Result<()> {
    write_formats(run, out_dir, &Format::ALL)
}

/// Writes `formats` of `run` into `out_dir` (created if missing), each replaced whole, in order.
pub(crate) fn write_formats(run: &RunRecord, out_dir: &Path, formats: &[Format]) -> anyhow::Result<()> {
    fs::create_dir_all(out_dir).map_err(|e| io_failure("create the results directory", out_dir, e))?;
    for format in formats {
        let path = out_dir.join(format.file_name());
        let bytes = format
            .exporter()
            .serialize(run)
            .map_err(|e| e.context(format!("cannot format {}", path.display())))?;
        write_replacing(&path, &bytes)?;
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, which
/// is atomic on one file system: readers and a later crash see the old file or the new one.
/// A failed write removes its temporary. No fsync: the guard is against a crashed batch, not a
/// power cut, and a sync per file would dominate small batches.
pub(crate) fn write_replacing(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = temporary_sibling(path);
    let written = fs::write(&tmp, bytes)
        .map_err(|e| io_failure("write", &tmp, e))
        .and_then(|()| fs::rename(&tmp, path).map_err(|e| io_failure("replace", path, e)));
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written
}

/// `dir/.name.tmp-PID`: hidden, unique per process, and on the same file system as `path`.
fn temporary_sibling(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Removes the temporaries of killed writers (`.metrics.json.tmp-PID`) from `dir`; call it only
/// while holding the folder's [`FolderLock`], when no other writer can own one.
pub(crate) fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_ours = Format::ALL.iter().any(|f| name.starts_with(&format!(".{}.tmp-", f.file_name())));
        if is_ours {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// An I/O error as a message that names the path and says what to do about it:
/// `cannot write results/metrics.csv: no space left on the device; free some space or give
/// another --out`.
pub(crate) fn io_failure(action: &str, path: &Path, error: io::Error) -> anyhow::Error {
    let fix = match error.kind() {
        io::ErrorKind::StorageFull | io::ErrorKind::QuotaExceeded => {
            "; free some space or give another --out"
        }
        io::ErrorKind::PermissionDenied | io::ErrorKind::ReadOnlyFilesystem => {
            "; give a folder you can write to with --out"
        }
        _ => "",
    };
    anyhow::anyhow!("cannot {action} {}: {error}{fix}", path.display())
}

#[cfg(test)]
pub(crate) mod tests;
