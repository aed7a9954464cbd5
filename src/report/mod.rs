//! Output formats for one run: every exporter turns a whole [`RunRecord`] into bytes and knows
//! nothing of files. [`write_all`] writes all formats beside each other and is called after each
//! finished object, so each file is replaced by rename from a temporary in the same directory: a
//! crash mid-write leaves the previous complete file, never half of a new one.
//! A new format is one file here plus one arm in [`Format`].

pub(crate) mod csv;
pub(crate) mod html;
pub(crate) mod json;
pub(crate) mod markdown;
mod objects;
pub(crate) mod plot;
mod scene;
pub(crate) mod thesis;

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::record::RunRecord;

pub(crate) use objects::{export_cut, export_robot};
pub(crate) use scene::{export_scene, ObjectScene, SceneMotion};

/// Turns a run into the bytes of one output file.
pub(crate) trait Exporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>>;
}

/// The formats cutsim writes, each with its fixed file name under the results directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    Csv,
    Json,
    Markdown,
    Svg,
}

impl Format {
    /// All formats, in the order [`write_all`] writes them.
    pub(crate) const ALL: [Format; 4] = [Format::Csv, Format::Json, Format::Markdown, Format::Svg];

    /// The file name inside the results directory (docs/design.md, "Outputs").
    pub(crate) fn file_name(self) -> &'static str {
        match self {
            Format::Csv => "metrics.csv",
            Format::Json => "metrics.json",
            Format::Markdown => "report.md",
            Format::Svg => "plane_time.svg",
        }
    }

    pub(crate) fn exporter(self) -> Box<dyn Exporter> {
        match self {
            Format::Csv => Box::new(csv::CsvExporter),
            Format::Json => Box::new(json::JsonExporter),
            Format::Markdown => Box::new(markdown::MarkdownExporter),
            Format::Svg => Box::new(plot::PlaneTimePlot),
        }
    }
}

/// Writes `metrics.csv`, `metrics.json`, `report.md` and `plane_time.svg` into `out_dir`
/// (created if missing), each replaced whole.
pub(crate) fn write_all(run: &RunRecord, out_dir: &Path) -> anyhow::Result<()> {
    fs::create_dir_all(out_dir)
        .with_context(|| format!("cannot create the results directory {}", out_dir.display()))?;
    for format in Format::ALL {
        let path = out_dir.join(format.file_name());
        let bytes =
            format.exporter().serialize(run).with_context(|| format!("cannot format {}", path.display()))?;
        write_replacing(&path, &bytes)?;
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, which
/// is atomic on one file system: readers and a later crash see the old file or the new one.
/// No fsync: the guard is against a crashed batch, not a power cut, and a sync per object per
/// file would dominate small batches.
pub(crate) fn write_replacing(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = temporary_sibling(path);
    fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    fs::rename(&tmp, path).with_context(|| {
        let _ = fs::remove_file(&tmp);
        format!("cannot move {} to {}", tmp.display(), path.display())
    })
}

/// `dir/.name.tmp-PID`: hidden, unique per process, and on the same file system as `path`.
fn temporary_sibling(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

#[cfg(test)]
pub(crate) mod tests;
